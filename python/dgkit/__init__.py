"""dgkit from Python: the same C++ code as the dgkit tools.

    import dgkit
    ds = dgkit.open_dataset("out/demo/rc")          # validated as `dgconvert validate`
    ds[0]["future"]                                   # 16 x 2, ego frame, metres
    dgkit.evaluate(ds, "pred.csv", by="env")         # == dgeval --ade --format json
    dgkit.compare([("ours", "ds", ["s1.csv", "s2.csv"]), "cv,ds,cv.csv"], vs="cv")  # == dgeval compare --vs
    s = dgkit.Samples("out/demo/rc")                  # what dgtrain trains on
    s = dgkit.Samples("out/demo/rc", preset="cpu")    # ... with --preset cpu (config= for --config)
    crop = dgkit.raster.crop("map.osm", 51.75, -1.26, 0.3)
    dgkit.view("out/demo/rc", predictions={"ours": "pred.csv"}, out="rc-view")  # == dgeval view

PyTorch: dgkit.torch.TrajectoryDataset (imports torch). Reference: docs/python.md.
"""
from ._dgkit import (  # noqa: F401
    DataError,
    Dataset,
    Samples,
    UsageError,
    __version__,
    compare,
    evaluate,
    open_dataset,
    predict_constant_velocity,
    read_predictions,
    write_predictions,
)
from . import raster  # noqa: F401
from .viewer import View, view  # noqa: F401

__all__ = [
    "DataError", "Dataset", "Samples", "UsageError", "__version__", "compare", "evaluate", "open_dataset",
    "predict_constant_velocity", "read_predictions", "write_predictions", "raster", "View", "view",
]
