"""dgkit.raster: route-map crops equal to what dgraster writes."""
import shutil
import warnings

import cv2
import numpy as np
import pytest

import dgkit
import dgkit.raster
import helpers
from helpers import run_tool

# (lat, lon, yaw): docs/dgraster.md's example, and the first pose of the synthetic drive.
POSES = [(51.7598, -1.2617, 0.5), (51.757575211203374, -1.2652668875914734, -2.0)]


def cli_crop(tmp_path, map_path, *args):
    out = tmp_path / "cli.png"
    run_tool("dgraster", "crop", "--map", map_path, *args, "-o", out)
    return cv2.cvtColor(cv2.imread(str(out)), cv2.COLOR_BGR2RGB)


@pytest.fixture(scope="module")
def oxford(data):
    lat, lon, yaw = POSES[0]
    return dgkit.raster.load_map(str(data.map), origin=(lat, lon, 0.0))


@pytest.mark.parametrize("pose", POSES)
def test_crop_from_path_equals_dgraster_crop(data, tmp_path, pose):
    lat, lon, yaw = pose
    want = cli_crop(tmp_path, data.map, f"--lat={lat!r}", f"--lon={lon!r}", f"--yaw={yaw!r}",
                    "--route", "none")
    got = dgkit.raster.crop(str(data.map), lat, lon, yaw)
    assert got.dtype == np.uint8 and got.shape == (200, 400, 3)
    assert got[..., 0].any() and got[..., 1].any()  # road and edges in view
    assert not got[..., 2].any()  # no route layer
    assert np.array_equal(got, want)


def test_crop_options_equal_dgraster_flags(data, tmp_path):
    lat, lon, yaw = POSES[0]
    want = cli_crop(tmp_path, data.map, f"--lat={lat!r}", f"--lon={lon!r}", f"--yaw={yaw!r}",
                    "--width", 120, "--height", 90, "--resolution", 0.8, "--ego", "0.5,0.4",
                    "--edge-width", 0, "--subsamples", 2)
    got = dgkit.raster.crop(data.map, lat, lon, yaw, width=120, height=90, resolution=0.8,
                            ego_u=0.5, ego_v=0.4, edge_width=0, subsamples=2)
    assert got.shape == (90, 120, 3)
    assert got[..., 0].any() and not got[..., 1].any()  # edge width 0: no edges
    assert np.array_equal(got, want)


def test_loaded_map_gives_the_path_form_crop(data, oxford):
    lat, lon, yaw = POSES[0]
    assert tuple(oxford.origin)[:2] == (lat, lon)
    # At most what the file holds (docs/dgraster.md: 13 414 nodes, 2 240 ways in the extract).
    assert 0 < oxford.nodes <= 13414 and 0 < oxford.ways <= 2240
    from_path = dgkit.raster.crop(data.map, lat, lon, yaw)
    assert np.array_equal(dgkit.raster.crop(oxford, lat, lon, yaw), from_path)
    assert np.array_equal(oxford.crop_xy(0.0, 0.0, yaw), from_path)


def test_map_in_the_dataset_frame_equals_dgraster_at_a_frame(data, tmp_path):
    row = data.rows[40]
    want = cli_crop(tmp_path, data.map, "--dataset", data.ds, "--sequence", row["sequence"],
                    "--index", row["index"])
    for m in (dgkit.raster.load_map(data.map, dataset=str(data.ds)),
              dgkit.raster.load_map(data.map, dataset=dgkit.open_dataset(data.ds))):
        o = data.manifest["frame"]["origin"]
        assert tuple(m.origin) == (o["lat"], o["lon"], o["alt"])
        got = m.crop_xy(float(row["x"]), float(row["y"]), float(row["yaw"]))
        assert got[..., 0].any()
        assert np.array_equal(got, want)


def test_crop_xy_moves_with_the_pose(oxford):
    a = oxford.crop_xy(0.0, 0.0, 0.5)
    assert not np.array_equal(a, oxford.crop_xy(0.0, 0.0, 0.6))
    assert not np.array_equal(a, oxford.crop_xy(5.0, 0.0, 0.5))


@pytest.mark.parametrize("options", [{"width": 0}, {"width": -4}, {"height": 0},
                                     {"resolution": 0.0}, {"resolution": float("nan")},
                                     {"subsamples": 0}])
def test_bad_crop_option_is_usage_error(data, oxford, options):
    lat, lon, yaw = POSES[0]
    with pytest.raises(dgkit.UsageError):
        dgkit.raster.crop(oxford, lat, lon, yaw, **options)
    with pytest.raises(dgkit.UsageError):
        oxford.crop_xy(0.0, 0.0, yaw, **options)


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_pose_is_usage_error_as_in_the_cli(oxford, bad):
    lat, lon, yaw = POSES[0]
    for args, name in (((lat, lon, bad), "yaw"), ((bad, lon, yaw), "lat"), ((lat, bad, yaw), "lon")):
        with pytest.raises(dgkit.UsageError, match=f"^{name} = .*: expected a finite number"):
            dgkit.raster.crop(oxford, *args)
        with pytest.raises(dgkit.UsageError, match=f"^{name} = "):
            oxford.crop(*args)
    for args, name in (((bad, 0.0, 0.5), "x"), ((0.0, bad, 0.5), "y"), ((0.0, 0.0, bad), "yaw")):
        with pytest.raises(dgkit.UsageError, match=f"^{name} = "):
            oxford.crop_xy(*args)


def test_missing_map_is_os_error(tmp_path):
    with pytest.raises(OSError):
        dgkit.raster.crop(str(tmp_path / "none.osm"), 51.7598, -1.2617, 0.0)
    with pytest.raises(OSError):
        dgkit.raster.load_map(tmp_path / "none.osm.bz2", origin=(51.7598, -1.2617, 0.0))


def test_malformed_map_is_data_error_naming_the_file(tmp_path):
    bad = tmp_path / "bad.osm"
    bad.write_text("<?xml version='1.0'?>\n<osm version='0.6'>\n<node id='1' lat='51.7'\n")
    with pytest.raises(dgkit.DataError) as e:
        dgkit.raster.load_map(bad, origin=(51.7598, -1.2617, 0.0))
    assert "bad.osm" in str(e.value)


def test_load_map_needs_a_frame(data):
    with pytest.raises(dgkit.UsageError):
        dgkit.raster.load_map(data.map)  # neither origin= nor dataset=: no silent default frame


def test_map_cache_is_written_then_read_and_never_changes_a_crop(data, tmp_path):
    lat, lon, yaw = POSES[0]
    fresh = dgkit.raster.load_map(data.map, origin=(lat, lon, 0.0)).crop_xy(0.0, 0.0, yaw)
    cache = tmp_path / "oxford.graph"
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a usable cache warns about nothing
        first = dgkit.raster.load_map(data.map, origin=(lat, lon, 0.0), map_cache=str(cache))
        assert cache.stat().st_size > 0
        mtime = cache.stat().st_mtime_ns
        second = dgkit.raster.load_map(data.map, origin=(lat, lon, 0.0), map_cache=str(cache))
    assert cache.stat().st_mtime_ns == mtime  # read, not rewritten
    assert first.ways == second.ways
    assert np.array_equal(first.crop_xy(0.0, 0.0, yaw), fresh)
    assert np.array_equal(second.crop_xy(0.0, 0.0, yaw), fresh)
    # 'auto': next to the map (a copy here), as dgraster --map-cache auto.
    local = tmp_path / "copy.osm.bz2"
    shutil.copy(data.map, local)
    dgkit.raster.load_map(local, origin=(lat, lon, 0.0), map_cache="auto")
    assert (tmp_path / "copy.osm.bz2.dgkit-graph").is_file()


def test_corrupt_map_cache_warns_and_is_rewritten(data, tmp_path):
    lat, lon, yaw = POSES[0]
    cache = tmp_path / "bad.graph"
    cache.write_bytes(b"not a cache")
    with pytest.warns(RuntimeWarning, match="map_cache"):
        m = dgkit.raster.load_map(data.map, origin=(lat, lon, 0.0), map_cache=cache)
    assert np.array_equal(m.crop_xy(0.0, 0.0, yaw), dgkit.raster.crop(data.map, lat, lon, yaw))
    assert cache.stat().st_size > len(b"not a cache")
    with pytest.raises(dgkit.UsageError):
        dgkit.raster.load_map(data.map, origin=(lat, lon, 0.0), map_cache="")


def test_cut_extract_warns_as_the_tools_do():
    # dgkit::map words the warning once: dgraster and dgalign print it, load_map warns it.
    cut = helpers.SRC / "tests" / "fixtures" / "osm" / "missing_node.osm"
    expected = (r"map '[^']*missing_node\.osm': 1 drivable way\(s\) reference 1 node\(s\) not in the file "
                r"\(first: way 20 -> node 99\); kept their known parts \(0 way\(s\) dropped\)$")
    with pytest.warns(RuntimeWarning, match=expected):
        m = dgkit.raster.load_map(cut, origin=(51.76, -1.262))
    assert m.ways > 0
    with pytest.raises(dgkit.DataError, match="way 20 references node 99"):
        dgkit.raster.load_map(cut, origin=(51.76, -1.262), strict=True)
    with pytest.raises(dgkit.DataError, match="way 20 references node 99"):
        dgkit.raster.load_map(cut, origin=(51.76, -1.262), strict_map=True)  # the tools' and Samples' name
    with pytest.raises(dgkit.UsageError, match="give one of them"):
        dgkit.raster.load_map(cut, origin=(51.76, -1.262), strict=True, strict_map=False)
