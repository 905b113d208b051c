"""dgkit.open_dataset: the frames, the images and the ground-truth future a user reads."""
import itertools
import os

import cv2
import numpy as np
import pytest

import dgkit
from helpers import reference_future, rewrite_frames_csv

INT_COLUMNS = ("index", "t_ns")
STR_COLUMNS = ("sequence", "image", "env")


@pytest.fixture(scope="module")
def ds(data):
    return dgkit.open_dataset(data.ds)


def test_length_is_the_rows_of_frames_csv(ds, data):
    assert len(data.rows) == 192
    assert len(ds) == len(data.rows)


def test_frames_are_frames_csv_read_with_the_csv_module(ds, data):
    assert sorted(ds.frames) == sorted(data.header)
    for col in data.header:
        got = ds.frames[col]
        assert isinstance(got, np.ndarray) and got.shape == (len(data.rows),), col
        values = [r[col] for r in data.rows]
        if col in STR_COLUMNS:
            assert got.dtype.kind == "U", col
            assert got.tolist() == values, col
        elif col in INT_COLUMNS:
            assert got.dtype.kind == "i", col
            assert got.tolist() == [int(v) for v in values], col
        else:  # shortest round-trip floats: the parsed doubles are exact
            assert got.dtype == np.float64, col
            assert np.array_equal(got, np.array([float(v) for v in values])), col


def test_metadata_is_the_manifest(ds, data):
    man = data.manifest
    assert os.path.samefile(ds.root, data.ds)
    assert ds.envs == sorted({s["env"] for s in man["sequences"]}) == ["dusk", "sun"]
    assert [(s["name"], s["env"], s["frames"]) for s in ds.sequences] == \
        [(s["name"], s["env"], s["frames"]) for s in man["sequences"]]
    assert [s["source"] for s in ds.sequences] == [s["source"] for s in man["sequences"]]
    o = man["frame"]["origin"]
    assert tuple(ds.origin) == (o["lat"], o["lon"], o["alt"])


def test_the_documented_defaults_can_be_passed(data):
    ds = dgkit.open_dataset(str(data.ds), poses=None, verify_checksums=True, check_images=True,
                            future_points=16, horizon_s=3.0, max_gap_s=0.3)
    assert len(ds) == len(data.rows)
    fast = dgkit.open_dataset(data.ds, verify_checksums=False, check_images=False)
    assert len(fast) == len(data.rows)


@pytest.mark.parametrize("i", [0, 1, 111, 112, 191])
def test_item_is_the_row(ds, data, i):
    item, row = ds[i], data.rows[i]
    assert item["sequence"] == row["sequence"]
    assert item["index"] == int(row["index"])
    assert item["t_ns"] == int(row["t_ns"])
    assert item["env"] == row["env"]
    assert item["speed"] == float(row["speed"])


def test_future_equals_an_independent_computation(ds, data, future_ref):
    assert len(future_ref) == len(ds)
    partial = 0
    for i in range(len(ds)):
        item = ds[i]
        fut, valid, head, t = future_ref[(item["sequence"], item["index"])]
        assert item["future"].shape == (16, 2) and item["future"].dtype == np.float64
        assert item["future_valid"].dtype == np.bool_
        assert np.array_equal(item["future_valid"], valid), i
        np.testing.assert_allclose(item["future"], fut, rtol=0, atol=1e-9, err_msg=str(i))
        assert not item["future"][~valid].any(), "invalid points must be 0"
        np.testing.assert_allclose(item["future_heading"][valid], head[valid], rtol=0, atol=1e-9)
        np.testing.assert_allclose(item["future_t"], t, rtol=0, atol=1e-15)
        partial += not valid.all()
    # The last 3 s of each sequence (48 frames at 16 Hz) lack a full future: both cases occur.
    assert partial == 2 * 48


def test_future_options(data):
    # 16 Hz frames, max gap 50 ms: only query times that fall on a frame (t = 1 s, 2 s) are
    # valid, the others lie between frames 62.5 ms apart, a gap.
    ds = dgkit.open_dataset(data.ds, future_points=10, horizon_s=2.0, max_gap_s=0.05)
    ref = reference_future(data.rows, points=10, horizon_s=2.0, max_gap_s=0.05)
    for i in (0, 40, 150):
        item = ds[i]
        fut, valid, _, t = ref[(item["sequence"], item["index"])]
        assert valid.any() and not valid.all()
        assert item["future"].shape == (10, 2)
        assert np.array_equal(item["future_valid"], valid)
        np.testing.assert_allclose(item["future"], fut, rtol=0, atol=1e-9)
        np.testing.assert_allclose(item["future_t"], t, rtol=0, atol=1e-15)


@pytest.mark.parametrize("i", [0, 57, 191])
def test_image_is_the_stored_png_in_rgb(ds, data, i):
    expected = cv2.cvtColor(cv2.imread(str(data.ds / data.rows[i]["image"])), cv2.COLOR_BGR2RGB)
    img = ds[i]["image"]
    assert img.dtype == np.uint8 and img.shape == (50, 100, 3)
    assert np.array_equal(img, expected)


def test_negative_index_counts_from_the_end(ds):
    n = len(ds)
    for neg, pos in ((-1, n - 1), (-n, 0), (-80, n - 80)):
        a, b = ds[neg], ds[pos]
        assert (a["sequence"], a["index"], a["t_ns"]) == (b["sequence"], b["index"], b["t_ns"])
        assert np.array_equal(a["future"], b["future"])


@pytest.mark.parametrize("bad", [192, 1000, -193])
def test_index_out_of_range_is_index_error(ds, bad):
    with pytest.raises(IndexError):
        ds[bad]


def test_iteration_stops_at_the_end(ds):
    # Python's sequence protocol relies on IndexError: iter(ds) must end after len(ds) items.
    items = list(itertools.islice(iter(ds), len(ds) + 1))
    assert len(items) == len(ds)
    assert items[-1]["t_ns"] == ds[-1]["t_ns"]


def test_broken_frames_csv_names_file_and_line(copy_dataset):
    broken = copy_dataset("broken")

    def corrupt(lines):  # lines[4] is line 5 of the file (the header is line 1)
        fields = lines[4].split(",")
        fields[2] = "abc"  # t_ns
        lines[4] = ",".join(fields)

    rewrite_frames_csv(broken, corrupt)
    with pytest.raises(dgkit.DataError) as e:
        dgkit.open_dataset(broken)
    assert isinstance(e.value, ValueError)
    assert "frames.csv" in str(e.value) and "line 5" in str(e.value), str(e.value)
    assert e.value.line == 5
    assert os.path.basename(e.value.file) == "frames.csv"


def test_checksum_mismatch_is_data_error(copy_dataset):
    broken = copy_dataset("checksum")
    with open(broken / "frames.csv", "a") as f:
        f.write("\n")
    with pytest.raises(dgkit.DataError, match="frames.csv"):
        dgkit.open_dataset(broken)


def test_missing_folder_is_os_error(tmp_path):
    with pytest.raises(OSError):
        dgkit.open_dataset(tmp_path / "no-such-dataset")


def test_unknown_pose_set_is_an_error(data):
    with pytest.raises((dgkit.DataError, dgkit.UsageError), match="nope"):
        dgkit.open_dataset(data.ds, poses="nope")
