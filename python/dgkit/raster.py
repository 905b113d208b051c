"""Road maps and route-map crops, drawn by dgraster's renderer (docs/dgraster.md)."""
from ._dgkit.raster import Map, crop, load_map  # noqa: F401

__all__ = ["Map", "crop", "load_map"]
