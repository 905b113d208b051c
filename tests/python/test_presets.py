"""dgkit.Samples(preset=, config=): dgtrain's presets and config files, bit for bit.

Samples reads dgtrain's options through the same code (dgkit::train_options): the preset, the
config over it, then the keyword arguments given, as `dgtrain samples --preset P --config F`
applies its flags over both. Each test compares with what `dgtrain samples` writes; without the
dgtrain binary (a build without LibTorch) those comparisons are skipped.
"""
import json
import pickle
import re

import numpy as np
import pytest

import dgkit
from helpers import MAP, run_tool, tool

PRESETS = ("cpu-small", "cpu", "paper")

# A config of data fields that each change the samples: the image size, the future's points and
# horizon, the hold-out split (fewer training samples), the acceleration window, the inputs.
CONFIG = {"image_width": 80, "image_height": 40, "future_points": 8, "horizon_s": 2.0,
          "val_fraction": 0.25, "accel_window_s": 1.0, "inputs": "route"}


def dgtrain_samples(ds, tmp_path, indices, *args):
    """`dgtrain samples --index ...` of ds with args (JSON), or skip without dgtrain."""
    try:
        tool("dgtrain")
    except FileNotFoundError:
        pytest.skip("dgtrain is not built (LibTorch left out): nothing to compare with")
    out = tmp_path / "samples.json"
    run_tool("dgtrain", "samples", "--dataset", ds, "--index", ",".join(map(str, indices)), *args,
             "-o", out)
    return json.loads(out.read_text())


def f32(values, key):
    """JSON doubles that must be float32 values exactly (dgtrain writes the float32 it built)."""
    w = np.array(values, dtype=np.float64)
    assert np.array_equal(w.astype(np.float32), w), f"{key}: not float32 values in the JSON"
    return w.astype(np.float32)


def assert_equals_dgtrain(samples, want, indices):
    """samples (dgkit.Samples) against `dgtrain samples`' JSON: the same sample set, shape and
    environments, and each listed sample bit for bit (image, future, heading, mask, speed,
    accel, env, sequence, frame)."""
    assert want["samples_total"] == len(samples)
    assert tuple(want["shape"]) == samples.shape
    assert want["envs"] == samples.envs
    assert want["routemap_set"] == samples.routemap_set
    assert [w["sample"] for w in want["samples"]] == list(indices)
    for i, w in zip(indices, want["samples"]):
        got = samples[i]
        assert (got["sequence"], got["index"], got["env"]) == (w["sequence"], w["index"], w["env"])
        for key in ("image", "future", "heading", "mask"):
            assert got[key].dtype == np.float32, key
            assert np.array_equal(got[key].ravel(), f32(w[key], key)), (key, i)
        for key in ("speed", "accel"):
            assert got[key].dtype == np.float32 and got[key] == f32(w[key], key), (key, i)


def spread(samples, k=4):
    """k sample indices from the first to the last."""
    return sorted({int(round(j * (len(samples) - 1) / (k - 1))) for j in range(k)})


@pytest.mark.parametrize("preset", PRESETS)
def test_preset_samples_equal_dgtrain_samples(data, tmp_path, preset):
    s = dgkit.Samples(data.ds, preset=preset)
    # The preset's image size, not Samples' old 100 x 50 default, for the two that differ.
    assert s.shape == {"cpu-small": (6, 50, 100), "cpu": (6, 32, 64), "paper": (6, 200, 400)}[preset]
    indices = spread(s, 2 if preset == "paper" else 4)  # paper: 480 000 values a sample in JSON
    assert_equals_dgtrain(s, dgtrain_samples(data.ds, tmp_path, indices, "--preset", preset), indices)


def test_the_presets_are_dgtrains(data):
    """PRESETS is every preset dgtrain knows: the error for an unknown one lists them."""
    with pytest.raises(dgkit.UsageError, match="unknown preset 'fast'") as e:
        dgkit.Samples(data.ds, preset="fast")
    known = re.search(r"known: ([^)]*)\)", str(e.value)).group(1).split(", ")
    assert tuple(known) == PRESETS


def test_cpu_preset_gives_the_history_its_encoder_reads(data):
    """The cpu preset's kinematics "history" (8 points over 1 s): every sample has it, as
    Samples(history_points=8) gives it; history_points=0 drops it."""
    s = dgkit.Samples(data.ds, preset="cpu")
    plain = dgkit.Samples(data.ds, width=64, height=32, history_points=8, history_s=1.0)
    for i in (0, 40, len(s) - 1):
        assert s[i]["history"].shape == (16,)
        assert np.array_equal(s[i]["history"], plain[i]["history"])
        assert np.array_equal(s[i]["image"], plain[i]["image"])
    assert "history" not in dgkit.Samples(data.ds, preset="cpu", history_points=0)[0]
    assert "history" not in dgkit.Samples(data.ds)[0]


def test_config_file_and_dict_equal_dgtrain_config(data, tmp_path):
    """A config file gives what `dgtrain samples --config F` gives, over the default preset and
    over another one; the same object as a dict gives the same samples."""
    cfg = tmp_path / "run.json"
    cfg.write_text(json.dumps(CONFIG))
    s = dgkit.Samples(data.ds, config=cfg)
    assert s.shape == (6, 40, 80) and s.future_times[-1] == 2.0 and len(s[0]["future"]) == 8
    assert len(s) < len(dgkit.Samples(data.ds))  # the validation quarter is held out
    indices = spread(s)
    assert_equals_dgtrain(s, dgtrain_samples(data.ds, tmp_path, indices, "--config", cfg), indices)
    d = dgkit.Samples(data.ds, config=dict(CONFIG))
    assert len(d) == len(s)
    for i in indices:
        for key in ("image", "future", "accel"):
            assert np.array_equal(d[i][key], s[i][key]), key
    # dgtrain takes the object inline too (--config '{...}', as --grid does).
    assert_equals_dgtrain(d, dgtrain_samples(data.ds, tmp_path, indices, "--config", json.dumps(CONFIG)), indices)
    over_cpu = dgkit.Samples(data.ds, preset="cpu", config=str(cfg))
    want = dgtrain_samples(data.ds, tmp_path, indices, "--preset", "cpu", "--config", cfg)
    assert_equals_dgtrain(over_cpu, want, indices)
    assert "history" in over_cpu[0]  # the preset's kinematics, which the config leaves alone


def test_a_runs_options_give_its_samples(data, tmp_path):
    """The options of a dgtrain run (config.json's "options": every field, method, preset and
    loss_scale included, as the trainer writes them) are a config: as a file or a dict they give
    the run's samples, which are its preset's."""
    dgtrain_samples(data.ds, tmp_path, [0], "--preset", "cpu")  # skips without dgtrain
    run = tmp_path / "run"
    run_tool("dgtrain", "e2e-nt", "--dataset", data.ds, "-o", run, "--preset", "cpu", "--steps", 1,
             "--no-progress")
    options = json.loads((run / "config.json").read_text())["options"]
    assert options["method"] == "e2e-nt" and options["preset"] == "cpu"
    cfg = tmp_path / "options.json"
    cfg.write_text(json.dumps(options))
    s = dgkit.Samples(data.ds, config=cfg)
    indices = spread(s)
    assert_equals_dgtrain(s, dgtrain_samples(data.ds, tmp_path, indices, "--config", cfg), indices)
    cpu, d = dgkit.Samples(data.ds, preset="cpu"), dgkit.Samples(data.ds, config=options)
    for i in indices:
        for key in ("image", "future", "history"):
            assert np.array_equal(s[i][key], cpu[i][key]), key
            assert np.array_equal(s[i][key], d[i][key]), key


def test_keyword_arguments_win_over_preset_and_config(data, tmp_path):
    """A keyword argument given goes over the config and the preset, as dgtrain's flags do:
    inputs and live route maps as with `dgtrain samples --inputs / --routemaps live --map`, and
    the other fields as a config that sets them."""
    s = dgkit.Samples(data.ds, preset="cpu", inputs="camera")
    assert s.shape == (3, 32, 64)
    indices = spread(s)
    want = dgtrain_samples(data.ds, tmp_path, indices, "--preset", "cpu", "--inputs", "camera")
    assert_equals_dgtrain(s, want, indices)
    live = dgkit.Samples(data.ds, preset="cpu", routemaps="live", map=MAP, route="gt-future")
    want = dgtrain_samples(data.ds, tmp_path, indices, "--preset", "cpu", "--routemaps", "live",
                           "--map", MAP, "--route", "gt-future")
    assert live.routemap_set == "live"
    assert_equals_dgtrain(live, want, indices)
    cfg = tmp_path / "over.json"
    cfg.write_text(json.dumps({"future_points": 4, "horizon_s": 1.0, "image_width": 72,
                               "image_height": 36}))
    over = dgkit.Samples(data.ds, preset="cpu", config={"future_points": 8, "image_width": 80},
                         future_points=4, horizon_s=1.0, width=72, height=36)
    assert over.shape == (6, 36, 72) and len(over[0]["future"]) == 4
    want = dgtrain_samples(data.ds, tmp_path, indices, "--preset", "cpu", "--config", cfg)
    assert_equals_dgtrain(over, want, indices)
    assert dgkit.Samples(data.ds, config={"inputs": "camera"}, camera=True).shape[0] == 3
    assert dgkit.Samples(data.ds, config={"inputs": "camera+route"}, camera=False).shape[0] == 6
    assert not dgkit.Samples(data.ds, preset="cpu", camera=False)[3]["image"][:3].any()


def test_without_preset_or_config_nothing_changes(data):
    """No preset and no config: the keyword defaults are cpu-small's (the same samples as
    preset='cpu-small'), and Samples' own rules hold (a 16 x 8 input, smaller than any dgtrain
    encoder takes, is fine), while with a preset the options are checked as dgtrain's."""
    plain, small = dgkit.Samples(data.ds), dgkit.Samples(data.ds, preset="cpu-small")
    assert len(plain) == len(small) and plain.shape == small.shape
    for i in (0, 50):
        for key in ("image", "future", "speed", "accel"):
            assert np.array_equal(plain[i][key], small[i][key]), key
    assert dgkit.Samples(data.ds, width=16, height=8).shape == (6, 8, 16)
    with pytest.raises(dgkit.UsageError, match="shrink a 16x8 image to nothing"):
        dgkit.Samples(data.ds, preset="cpu-small", width=16, height=8)


def test_keywords_are_fields_read_as_a_config_reads_them(data, tmp_path):
    """The keyword arguments are TrainOptions fields (Samples.keywords): each sets its field as
    the same key of a config would, so kinematics and accel_window_s, read by dgtrain's samples,
    are keywords too; a wrong value is a UsageError naming the keyword, as is an unknown one."""
    kw = dgkit.Samples.keywords
    assert kw["width"] == "image_width" and kw["resolution"] == "crop_resolution"
    assert kw["cache"] == "cache_images" and kw["kinematics"] == "kinematics"
    assert len(set(kw.values())) == len(kw)
    by_keyword = dgkit.Samples(data.ds, kinematics="history", accel_window_s=1.0, width=80, height=40)
    by_config = dgkit.Samples(data.ds, config={"kinematics": "history", "accel_window_s": 1.0,
                                               "image_width": 80, "image_height": 40})
    assert by_keyword[0]["history"].shape == (16,)
    for i in (0, 40):
        for key in ("image", "history", "accel", "future"):
            assert np.array_equal(by_keyword[i][key], by_config[i][key]), key
    indices = spread(by_keyword)
    want = dgtrain_samples(data.ds, tmp_path, indices, "--config",
                           json.dumps({"kinematics": "history", "accel_window_s": 1.0,
                                       "image_width": 80, "image_height": 40}))
    assert_equals_dgtrain(by_keyword, want, indices)
    with pytest.raises(dgkit.UsageError, match="keyword width: option 'image_width': wrong type"):
        dgkit.Samples(data.ds, width=72.5)
    with pytest.raises(dgkit.UsageError, match="kinematics = fast: expected"):
        dgkit.Samples(data.ds, kinematics="fast")
    with pytest.raises(dgkit.UsageError, match="unknown keyword argument 'widht'"):
        dgkit.Samples(data.ds, widht=80)
    with pytest.raises(dgkit.UsageError, match="seed = "):
        dgkit.Samples(data.ds, seed=2**70)


# Bad configs: each key or value dgtrain refuses, with the part of its message after the source.
BAD = (
    ({"image_wdth": 80}, "unknown option 'image_wdth'"),
    ({"image_width": "wide"}, "option 'image_width': wrong type or out of range"),
    ({"future_points": 2.5}, "option 'future_points': wrong type or out of range"),
    ({"inputs": "lidar"}, "inputs = lidar: expected camera+route, route, camera or none"),
    ({"image_width": 4}, "image_width x image_height = 4x50: must be at least 8x8"),
    ({"routemaps": "live"}, "routemaps = live: needs a map file"),
    ([1, 2], "expected a JSON object of options"),
)


@pytest.mark.parametrize("config,message", BAD, ids=("key", "type", "integer", "inputs", "size", "live",
                                                     "list"))
def test_bad_config_is_a_usage_error_as_in_dgtrain(data, tmp_path, config, message):
    cfg = tmp_path / "bad.json"
    cfg.write_text(json.dumps(config))
    with pytest.raises(dgkit.UsageError) as e:
        dgkit.Samples(data.ds, config=cfg)
    assert message in str(e.value)
    if isinstance(config, dict):  # the same as a dict (with "config" for the file's name)
        with pytest.raises(dgkit.UsageError, match=re.escape(message)):
            dgkit.Samples(data.ds, config=config)
    if message.startswith(("unknown", "option", "expected")):  # read errors name the file
        assert str(e.value).startswith(f"config {cfg}: ")
    try:
        tool("dgtrain")
    except FileNotFoundError:
        pytest.skip("dgtrain is not built (LibTorch left out): its message not compared")
    p = run_tool("dgtrain", "samples", "--dataset", data.ds, "--index", "0", "--config", cfg,
                 "-o", tmp_path / "x.json", check=False)
    assert p.returncode == 2 and message in p.stderr, p.stderr


def test_unreadable_configs(data, tmp_path):
    """Not JSON: a UsageError naming the file, as dgtrain's; a missing file: a DataError whose
    .file is it; a dict JSON cannot hold, or NaN: a UsageError naming the key."""
    cfg = tmp_path / "broken.json"
    cfg.write_text('{"image_width": 80,')
    with pytest.raises(dgkit.UsageError, match=f"config {re.escape(str(cfg))}: not valid JSON"):
        dgkit.Samples(data.ds, config=cfg)
    with pytest.raises(dgkit.DataError, match="cannot open") as e:
        dgkit.Samples(data.ds, config=tmp_path / "missing.json")
    assert e.value.file == str(tmp_path / "missing.json")
    with pytest.raises(dgkit.UsageError, match=re.escape("config: map = {1, 2}: expected a bool, number")):
        dgkit.Samples(data.ds, config={"map": {1, 2}})
    # NaN and infinity, which no JSON file holds, are refused as a dict's values and as keywords
    # (one conversion: the keywords' and the dict's values go through the same code).
    with pytest.raises(dgkit.UsageError, match="config: horizon_s = nan: expected a finite number"):
        dgkit.Samples(data.ds, config={"horizon_s": float("nan")})
    with pytest.raises(dgkit.UsageError, match="horizon_s = inf: expected a finite number"):
        dgkit.Samples(data.ds, horizon_s=float("inf"))
    with pytest.raises(dgkit.UsageError, match="config: key 3: expected a string"):
        dgkit.Samples(data.ds, config={3: 80})
    # None in a dict is a file's null: the same refusal as the file's.
    cfg.write_text('{"image_width": null}')
    with pytest.raises(dgkit.UsageError) as from_file:
        dgkit.Samples(data.ds, config=cfg)
    with pytest.raises(dgkit.UsageError) as from_dict:
        dgkit.Samples(data.ds, config={"image_width": None})
    assert str(from_dict.value) == str(from_file.value).replace(f"config {cfg}", "config")
    with pytest.raises(TypeError):
        dgkit.Samples(data.ds, config=3)


def test_trajectory_dataset_takes_preset_and_config(data, tmp_path):
    """dgkit.torch.TrajectoryDataset forwards preset and config to Samples, and a pickled copy
    (what a spawned DataLoader worker gets) re-opens the same samples."""
    pytest.importorskip("torch")
    from dgkit.torch import TrajectoryDataset

    cfg = tmp_path / "run.json"
    cfg.write_text(json.dumps({"future_points": 8}))
    ds = TrajectoryDataset(data.ds, preset="cpu", config=cfg, width=72, height=36)
    want = dgkit.Samples(data.ds, preset="cpu", config=cfg, width=72, height=36)
    copy = pickle.loads(pickle.dumps(ds))
    assert len(ds) == len(want) == len(copy)
    for i in (0, len(want) - 1):
        for key in ("image", "future", "history"):
            assert np.array_equal(ds[i][key].numpy(), want[i][key]), key
            assert np.array_equal(copy[i][key].numpy(), want[i][key]), key
    assert tuple(ds[0]["image"].shape) == (6, 36, 72) and tuple(ds[0]["future"].shape) == (8, 2)
    with pytest.raises(dgkit.UsageError, match="unknown preset"):
        TrajectoryDataset(data.ds, preset="gpu")
