"""dgkit.Samples: the training samples dgtrain trains on, bit for bit."""
import json
import re
import shutil
import struct

import cv2
import numpy as np
import pytest

import dgkit
import helpers
from helpers import MAP, run_tool

KEYS = ("image", "speed", "future", "heading", "mask", "env", "sequence", "index")
INDICES = (0, 7, 20, 95)

# The crops `dgraster batch` made in conftest.py: its defaults (400x200 px at 0.5 m/px),
# route gt-future.
LIVE = dict(routemaps="live", route="gt-future", crop_width=400, crop_height=200, resolution=0.5)


@pytest.fixture(scope="module")
def samples(data):
    return dgkit.Samples(str(data.ds))


@pytest.fixture(scope="module")
def live(data):
    return dgkit.Samples(data.ds, map=str(data.map), **LIVE)


def dgtrain_samples(data, tmp_path, indices, *args):
    out = tmp_path / "samples.json"
    run_tool("dgtrain", "samples", "--dataset", data.ds, "--index", ",".join(map(str, indices)),
             "--preset", "cpu-small", *args, "-o", out)
    return json.loads(out.read_text())


def assert_same_sample(got, want, envs):
    """One sample of dgkit.Samples against one of `dgtrain samples`' JSON, bit for bit in float32
    (JSON doubles of float32 values read back to the same float32)."""
    assert got["sequence"] == want["sequence"] and got["index"] == want["index"]
    env = want["env"]
    assert (envs[got["env"]] if isinstance(env, str) else got["env"]) == env
    for key in ("image", "future", "heading", "mask"):
        g = got[key]
        assert g.dtype == np.float32, key
        w = np.array(want[key], dtype=np.float64)
        assert np.array_equal(w.astype(np.float32), w), f"{key}: not float32 values in the JSON"
        assert np.array_equal(g.ravel(), w.astype(np.float32)), key
    assert got["speed"].dtype == np.float32 and got["speed"] == np.float32(want["speed"])


def test_length_is_the_frames_with_a_whole_future(samples, future_ref):
    full = sorted(k for k, (_, valid, _, _) in future_ref.items() if valid.all())
    assert len(samples) == len(full) == 96
    assert sorted((samples[i]["sequence"], samples[i]["index"]) for i in range(len(samples))) == full


def test_sample_layout(samples, future_ref):
    s = samples[5]
    assert set(KEYS) <= set(s), sorted(s)
    assert s.get("sample", 5) == 5  # an extra key "sample", where present, is the position
    assert s["image"].shape == (6, 50, 100) and s["image"].dtype == np.float32
    assert 0.0 <= s["image"].min() and s["image"].max() <= 1.0
    assert s["future"].shape == (16, 2) and s["heading"].shape == (16,) and s["mask"].shape == (16,)
    assert s["speed"].shape == ()
    fut, valid, head, _ = future_ref[(s["sequence"], s["index"])]
    np.testing.assert_allclose(s["future"], fut, rtol=0, atol=1e-4)  # float32 of the future
    np.testing.assert_allclose(s["heading"], head, rtol=0, atol=1e-6)
    assert np.array_equal(s["mask"], valid.astype(np.float32))


def test_channels_are_the_stored_images(samples, data):
    """Camera: the stored 100x50 image / 255 in RGB. Route map: the 400x200 crop of the set,
    resized to 100x50 by cv2.resize INTER_AREA on the 8-bit image, / 255 — exactly (to float32
    rounding), so a user's OpenCV pipeline and dgtrain see the same inputs."""
    rows = {(r["sequence"], int(r["index"])): r for r in data.rows}
    index = {}
    for line in (data.ds / "routemaps" / "default" / "index.csv").read_text().splitlines()[1:]:
        seq, idx, image = line.split(",")
        index[(seq, int(idx))] = image
    for i in (0, 50, 90):
        s = samples[i]
        key = (s["sequence"], s["index"])
        cam = cv2.cvtColor(cv2.imread(str(data.ds / rows[key]["image"])), cv2.COLOR_BGR2RGB)
        np.testing.assert_allclose(s["image"][:3], cam.transpose(2, 0, 1) / 255.0, rtol=0, atol=1e-6)
        crop = cv2.cvtColor(cv2.imread(str(data.ds / index[key])), cv2.COLOR_BGR2RGB)
        crop = cv2.resize(crop, (100, 50), interpolation=cv2.INTER_AREA)
        np.testing.assert_allclose(s["image"][3:], crop.transpose(2, 0, 1) / 255.0, rtol=0, atol=1e-6)
        assert s["image"][3].any() and s["image"][5].any()  # road and route


def test_samples_equal_dgtrain_samples(samples, data, tmp_path):
    want = dgtrain_samples(data, tmp_path, INDICES)
    assert want["envs"] == samples.envs
    assert [w["sample"] for w in want["samples"]] == list(INDICES)
    for i, w in zip(INDICES, want["samples"]):
        assert_same_sample(samples[i], w, samples.envs)


def test_live_route_maps_equal_dgtrain_live(data, tmp_path):
    live = dgkit.Samples(data.ds, routemaps="live", map=data.map)  # route "graph", the default
    want = dgtrain_samples(data, tmp_path, INDICES, "--routemaps", "live", "--map", data.map)
    for i, w in zip(INDICES, want["samples"]):
        assert_same_sample(live[i], w, live.envs)


def test_live_route_maps_equal_the_png_set(samples, live):
    """Live crops are rendered by the rasteriser dgraster batch uses, with the same options, into
    the same 8-bit crop, then resized as the PNG's: equal, not merely close."""
    assert len(live) == len(samples)
    for i in range(0, len(samples), 5):
        a, b = live[i], samples[i]
        assert np.array_equal(a["image"][3:], b["image"][3:]), i
        assert np.array_equal(a["image"][:3], b["image"][:3]), i
        assert np.array_equal(a["future"], b["future"]), i


def test_jitter_is_seeded_by_seed_sample_and_epoch(data, live):
    opts = dict(map=data.map, jitter_heading_deg=10.0, jitter_offset_m=2.0, **LIVE)
    a = dgkit.Samples(data.ds, seed=1, **opts)
    b = dgkit.Samples(data.ds, seed=1, **opts)
    c = dgkit.Samples(data.ds, seed=2, **opts)
    i = 30
    first = a[i]["image"]
    assert np.array_equal(first, b[i]["image"])  # same seed, same epoch: same crop
    assert not np.array_equal(first[3:], live[i]["image"][3:])  # jitter moved the crop
    assert np.array_equal(first[:3], live[i]["image"][:3])  # ... and not the camera
    assert np.array_equal(a[i]["future"], live[i]["future"])  # ... nor the target
    assert not np.array_equal(first[3:], c[i]["image"][3:])  # another seed
    a.set_epoch(1)
    assert not np.array_equal(first[3:], a[i]["image"][3:])  # another epoch
    a.set_epoch(0)
    assert np.array_equal(first, a[i]["image"])  # a function of (seed, sample, epoch) only


def test_by_env_partitions_the_samples(samples, data):
    assert samples.envs == ["dusk", "sun"]
    env_of = samples.env_of
    assert env_of.dtype == np.int64 and env_of.shape == (len(samples),)
    parts = samples.by_env
    assert len(parts) == len(samples.envs)
    assert all(p.dtype == np.int64 and len(p) > 0 for p in parts)
    assert np.array_equal(np.sort(np.concatenate(parts)), np.arange(len(samples)))
    seq_env = {s["name"]: s["env"] for s in data.manifest["sequences"]}
    for e, part in enumerate(parts):
        assert (env_of[part] == e).all()
        for i in part[:: max(1, len(part) // 5)]:
            s = samples[int(i)]
            assert s["env"] == e and samples.envs[e] == seq_env[s["sequence"]]
    assert [len(p) for p in parts] == [80 - 48, 112 - 48]  # dusk, sun: frames minus the last 3 s


def test_batch_stacks_the_items(samples):
    idx = [3, 0, 95, 3]
    b = samples.batch(idx)
    assert b["image"].shape == (4, 6, 50, 100) and b["future"].shape == (4, 16, 2)
    for j, i in enumerate(idx):
        s = samples[i]
        for key in ("image", "speed", "future", "heading", "mask", "env", "index"):
            assert np.array_equal(np.asarray(b[key][j]), np.asarray(s[key])), key
        assert b["sequence"][j] == s["sequence"]


def test_cache_does_not_change_the_samples(samples, data):
    uncached = dgkit.Samples(data.ds, cache=False)
    for i in (0, 0, 61):
        for key in ("image", "speed", "future", "mask"):
            assert np.array_equal(uncached[i][key], samples[i][key])


def test_all_frames_includes_partial_futures(data, future_ref):
    s = dgkit.Samples(data.ds, full_future_only=False, all_frames=True)
    assert len(s) == len(data.rows)
    partial = [i for i in range(len(s)) if not s[i]["mask"].all()]
    assert len(partial) == 2 * 48
    for i in partial[:3]:
        _, valid, _, _ = future_ref[(s[i]["sequence"], s[i]["index"])]
        assert np.array_equal(s[i]["mask"], valid.astype(np.float32))
        assert not s[i]["future"][~valid].any()


def test_without_route_maps_warns_and_zeroes_the_route_channels(copy_dataset):
    s = dgkit.Samples(copy_dataset())
    assert s.warnings and all(isinstance(w, str) for w in s.warnings)
    assert not s[0]["image"][3:].any()
    assert s[0]["image"][:3].any()


def test_inputs_select_the_channels_dgtrain_reads(samples, data, copy_dataset):
    """inputs='camera': the camera's 3 channels of the full input, no route map read (the copy
    has none and no warning says so); 'route' = camera=False; 'none': no channel and no image
    file read (the copy's images are deleted)."""
    cam = dgkit.Samples(copy_dataset("CAM"), inputs="camera")
    assert cam.shape[0] == 3 and not cam.warnings and cam.routemap_set == ""
    assert np.array_equal(cam[7]["image"], samples[7]["image"][:3])
    route = dgkit.Samples(data.ds, inputs="route")
    assert np.array_equal(route[7]["image"], dgkit.Samples(data.ds, camera=False)[7]["image"])
    bare = copy_dataset("BARE")
    shutil.rmtree(bare / "images")
    none = dgkit.Samples(bare, inputs="none")
    assert none.shape[0] == 0 and none[7]["image"].shape == (0,) + samples[7]["image"].shape[1:]
    assert np.array_equal(none[7]["future"], samples[7]["future"])
    assert none.batch([0, 1])["image"].shape[:2] == (2, 0)
    with pytest.raises(dgkit.UsageError, match="inputs"):
        dgkit.Samples(data.ds, inputs="lidar")
    with pytest.raises(dgkit.UsageError, match="contradicts"):
        dgkit.Samples(data.ds, inputs="camera", camera=False)


def test_index_errors_and_option_errors(samples, data):
    with pytest.raises(IndexError):
        samples[len(samples)]
    assert samples[-1]["index"] == samples[len(samples) - 1]["index"]
    with pytest.raises(dgkit.UsageError):
        dgkit.Samples(data.ds, width=0)
    with pytest.raises(dgkit.UsageError):
        dgkit.Samples(data.ds, routemaps="live")  # live crops need map=
    with pytest.raises(dgkit.UsageError):
        dgkit.Samples(data.ds, routemaps="live", map=data.map, route="nope")


def test_uint8_images_are_the_float_input_times_255(data):
    """image_dtype='uint8' gives the 8-bit planes; / 255 in float32 is the float input bit for bit,
    for single items and batches, from files and from live crops with jitter."""
    for opts in ({}, dict(LIVE, map=str(data.map), jitter_heading_deg=4.0, jitter_offset_m=1.0, seed=3)):
        f32 = dgkit.Samples(str(data.ds), **opts)
        u8 = dgkit.Samples(str(data.ds), image_dtype="uint8", **opts)
        assert u8.image_dtype == "uint8" and f32.image_dtype == "float32"
        for i in (0, 33, 95):
            a, b = f32[i], u8[i]
            assert b["image"].dtype == np.uint8 and b["image"].shape == a["image"].shape
            assert np.array_equal(b["image"].astype(np.float32) / np.float32(255), a["image"])
            assert np.array_equal(a["future"], b["future"])
        ba, bb = f32.batch([4, 2, 4]), u8.batch([4, 2, 4])
        assert bb["image"].dtype == np.uint8
        assert np.array_equal(bb["image"].astype(np.float32) / np.float32(255), ba["image"])
    with pytest.raises(dgkit.UsageError, match="image_dtype"):
        dgkit.Samples(str(data.ds), image_dtype="float16")


def test_preload_fills_the_cache_with_the_same_samples(data, copy_dataset):
    """preload() decodes every sample once: afterwards the items are served from memory (still
    equal to a fresh reader's) even when the image files are gone."""
    root = copy_dataset("pre", routemaps=True)
    s = dgkit.Samples(str(root))
    s.preload(threads=2)
    fresh = dgkit.Samples(str(data.ds), cache=False)
    import shutil
    shutil.rmtree(root / "images")
    shutil.rmtree(root / "routemaps")
    for i in (0, 50, 95):
        assert np.array_equal(s[i]["image"], fresh[i]["image"])
    nocache = dgkit.Samples(str(data.ds), cache=False)
    nocache.preload()  # a no-op without the cache
    with pytest.raises(dgkit.DataError):  # without the cache the files are needed again
        dgkit.Samples(str(root), cache=False)[0]


def test_several_datasets_keep_their_samples_and_distinct_environments(samples, data, copy_dataset, tmp_path):
    """Samples([A, B]) is A's samples then B's, each as the dataset gives it alone; the same
    environment in both datasets becomes two, qualified by the folder names; the module and
    `dgtrain samples --dataset A --dataset B` agree bit for bit."""
    a, b = copy_dataset("A", routemaps=True), copy_dataset("B", routemaps=True)
    both = dgkit.Samples([a, b])
    n = len(samples)
    assert len(both) == 2 * n
    assert both.envs == sorted([f"A/{e}" for e in samples.envs] + [f"B/{e}" for e in samples.envs])
    for i in (0, 7, n - 1):
        for part, folder in ((0, "A"), (1, "B")):
            got, want = both[part * n + i], samples[i]
            assert got["dataset"] == part
            assert both.envs[got["env"]] == f"{folder}/{samples.envs[want['env']]}"
            for key in ("image", "future", "heading", "mask", "speed"):
                assert np.array_equal(got[key], want[key]), (key, part, i)
    batch = both.batch([0, n])
    assert list(batch["dataset"]) == [0, 1]
    out = tmp_path / "two.json"
    run_tool("dgtrain", "samples", "--dataset", a, "--dataset", b, "--index", f"3,{n + 3}",
             "--preset", "cpu-small", "-o", out)
    want = json.loads(out.read_text())
    assert want["envs"] == both.envs
    for i, w in zip((3, n + 3), want["samples"]):
        assert w["dataset"] == (0 if i < n else 1)
        assert_same_sample(both[i], w, both.envs)
    # Live crops: one map for both datasets, or one each; a wrong count is an error.
    live2 = dgkit.Samples([a, b], routemaps="live", map=[data.map, data.map], **{k: v for k, v in LIVE.items() if k != "routemaps"})
    assert np.array_equal(live2[n + 7]["image"], both[n + 7]["image"])
    with pytest.raises(dgkit.UsageError, match="3 maps for 2 datasets"):
        dgkit.Samples([a, b], routemaps="live", map=[data.map] * 3)


def test_packed_crop_set_gives_the_png_sets_arrays(data, copy_dataset):
    """A set written with `dgraster batch --store packed` (docs/format.md#packed-route-map-crops)
    reads to the same arrays as the PNG set of the same options, bit for bit; dgconvert validate
    accepts it and names the pack and record when one is corrupt."""
    root = copy_dataset("packed", routemaps=True)
    run_tool("dgraster", "batch", "--dataset", root, "--map", MAP, "--route", "gt-future",
             "--store", "packed", "--name", "packed", "--no-progress")
    png = dgkit.Samples(str(root), routemaps="default", cache=False)
    packed = dgkit.Samples(str(root), routemaps="packed", cache=False)
    assert len(png) == len(packed)
    for i in range(len(png)):
        assert np.array_equal(png[i]["image"], packed[i]["image"]), i
    run_tool("dgconvert", "validate", root)
    pack = sorted((root / "routemaps" / "packed").glob("*/*.dgcrops"))[0]
    b = bytearray(pack.read_bytes())
    offset = struct.unpack_from("<qQII", b, 40)[1]  # record 0 (format version 1)
    b[offset + 2] ^= 0xFF
    pack.write_bytes(bytes(b))
    broken = dgkit.Samples(str(root), routemaps="packed", cache=False)
    with pytest.raises(dgkit.DataError, match=r"\.dgcrops'.*record 0 \(frame 0\): CRC-32 mismatch"):
        for i in range(len(broken)):
            broken[i]


def test_history_is_the_past_speed_and_heading_change(data):
    """history_points=P: the speeds and heading changes at t - history_s * k / P, against np.interp
    of frames.csv (the dataset has no gaps; times before a sequence's first frame take its state)."""
    s = dgkit.Samples(data.ds, history_points=4, history_s=1.0)
    plain = dgkit.Samples(data.ds)
    assert "history" not in plain[0] and "history" not in plain.batch([0])
    by_seq = {}
    for r in data.rows:
        by_seq.setdefault(r["sequence"], []).append(r)
    for i in (0, 7, 40, 95):
        got = s[i]["history"]
        assert got.shape == (8,) and got.dtype == np.float32
        rows = by_seq[s[i]["sequence"]]
        t = np.array([int(r["t_ns"]) for r in rows], dtype=np.int64)
        v = np.array([float(r["speed"]) for r in rows])
        yaw = np.unwrap(np.array([float(r["yaw"]) for r in rows]))
        j = [int(r["index"]) for r in rows].index(s[i]["index"])
        lag_ns = np.array([250_000_000 * k for k in range(1, 5)])
        then = ((t[j] - lag_ns) - t[0]) * 1e-9
        tt = (t - t[0]) * 1e-9
        np.testing.assert_allclose(got[:4], np.interp(then, tt, v), rtol=0, atol=1e-5)
        np.testing.assert_allclose(got[4:], yaw[j] - np.interp(then, tt, yaw), rtol=0, atol=1e-5)
        assert np.array_equal(s.batch([i])["history"][0], got)
    with pytest.raises(dgkit.UsageError):
        dgkit.Samples(data.ds, history_points=-1)


def test_every_image_is_cv2s_bit_for_bit(data):
    """The samples' PNG decoder (libdeflate; sample/include/dgkit/sample/image.hpp) against the
    plain OpenCV reader it replaced: every sample's 8-bit planes are cv2.imread, BGR -> RGB and
    cv2.resize INTER_AREA of the camera image and the crop, and every dgkit.Dataset frame's image
    is cv2.imread's, exactly."""
    rows = {(r["sequence"], int(r["index"])): r for r in data.rows}
    crops = {}
    for line in (data.ds / "routemaps" / "default" / "index.csv").read_text().splitlines()[1:]:
        seq, idx, image = line.split(",")
        crops[(seq, int(idx))] = image

    def cv2_planes(rel):
        img = cv2.cvtColor(cv2.imread(str(data.ds / rel)), cv2.COLOR_BGR2RGB)
        return cv2.resize(img, (100, 50), interpolation=cv2.INTER_AREA).transpose(2, 0, 1)

    s = dgkit.Samples(str(data.ds), image_dtype="uint8", cache=False)
    for i in range(len(s)):
        item = s[i]
        key = (item["sequence"], item["index"])
        want = np.concatenate([cv2_planes(rows[key]["image"]), cv2_planes(crops[key])])
        assert np.array_equal(item["image"], want), i
    ds = dgkit.open_dataset(str(data.ds))
    for i in range(len(ds)):
        want = cv2.cvtColor(cv2.imread(str(data.ds / ds.frames["image"][i])), cv2.COLOR_BGR2RGB)
        assert np.array_equal(ds[i]["image"], want), i


def test_damaged_images_raise_data_errors_naming_the_file(copy_dataset):
    """A truncated PNG and one with a wrong signature are dgkit.DataError naming the file, from
    Samples (camera and crop) and from Dataset, never a crash."""
    root = copy_dataset("damaged", routemaps=True)
    s = dgkit.Samples(str(root), cache=False)
    ds = dgkit.open_dataset(str(root), verify_checksums=False)
    rows = {(seq, int(idx)): img for seq, idx, img in zip(ds.frames["sequence"], ds.frames["index"], ds.frames["image"])}
    camera = root / rows[(s[3]["sequence"], s[3]["index"])]
    camera.write_bytes(camera.read_bytes()[:200])
    crop_rel = [line.split(",")[2] for line in
                (root / "routemaps" / "default" / "index.csv").read_text().splitlines()[1:]
                if line.startswith(f"{s[4]['sequence']},{s[4]['index']},")][0]
    crop = root / crop_rel
    b = bytearray(crop.read_bytes())
    b[1:4] = b"JPG"
    crop.write_bytes(bytes(b))
    with pytest.raises(dgkit.DataError, match=re.escape(str(camera))):
        s[3]
    with pytest.raises(dgkit.DataError, match=re.escape(str(crop))):
        s[4]
    with pytest.raises(dgkit.DataError, match=re.escape(str(camera))):
        ds[list(ds.frames["image"]).index(rows[(s[3]["sequence"], s[3]["index"])])]
    assert s[5]["image"].shape == (6, 50, 100)  # the others still read


def test_prefetch_checks_its_indices_and_changes_nothing(data):
    """Samples.prefetch(indices) only asks the kernel to read the files ahead: the items are the
    same afterwards, and an index out of range is an IndexError as for s[i]."""
    s = dgkit.Samples(str(data.ds), cache=False)
    before = s[7]["image"]
    s.prefetch([7, 0, -1, 7])
    assert np.array_equal(s[7]["image"], before)
    with pytest.raises(IndexError):
        s.prefetch([0, len(s)])


def test_item_images_stay_valid_while_held_and_after_their_buffers_are_reused(data):
    """Item images live on reused buffers (python/src/pooled_array.hpp): items held together
    never share one, a view keeps its buffer, and a freed one serves later items correctly."""
    s = dgkit.Samples(str(data.ds), cache=False)
    n = min(len(s), 90)  # more than the pool keeps free
    want = [s[i]["image"].copy() for i in range(n)]
    held = [s[i]["image"] for i in range(n)]
    assert len({a.ctypes.data for a in held}) == n
    view = s[0]["image"][3:]  # the array itself is gone; its view holds the buffer
    for _ in range(3):
        for i in range(n):
            assert np.array_equal(s[i]["image"], want[i]), i
    assert all(np.array_equal(a, w) for a, w in zip(held, want))
    assert np.array_equal(view, want[0][3:])
    assert view.flags.writeable and s[1]["image"].flags.writeable


def test_live_map_options_are_dgtrains(data, tmp_path):
    """strict_map and map_cache are dgtrain's --strict-map and --map-cache: a cut extract is kept
    with the tools' warning in s.warnings, the cache file is written, strict_map refuses it."""
    cut = helpers.SRC / "tests" / "fixtures" / "osm" / "missing_node.osm"
    cache = tmp_path / "g.bin"
    s = dgkit.Samples(data.ds, routemaps="live", map=cut, map_cache=cache)
    expected = (r"map '[^']*missing_node\.osm': 1 drivable way\(s\) reference 1 node\(s\) not in the file "
                r"\(first: way 20 -> node 99\); kept their known parts \(0 way\(s\) dropped\)$")
    assert any(re.match(expected, w) for w in s.warnings), s.warnings
    assert cache.stat().st_size > 0
    with pytest.raises(dgkit.DataError, match="way 20 references node 99"):
        dgkit.Samples(data.ds, routemaps="live", map=cut, strict_map=True)
    with pytest.raises(dgkit.UsageError, match="map_cache"):
        dgkit.Samples(data.ds, routemaps="live", map=cut, map_cache="")
