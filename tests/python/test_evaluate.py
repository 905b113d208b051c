"""dgkit.evaluate and the predictions helpers give what dgeval gives."""
import csv
import json
import math

import numpy as np
import pytest

import dgkit
from helpers import run_tool

# Keys that name the inputs rather than measure them (the CLI writes the paths as given).
INPUT_KEYS = ("dataset", "predictions")

# Python keyword -> dgeval flag.
FLAGS = {"by": "--by", "mask": "--mask", "minade": "--minade", "miss": "--miss",
         "miss_threshold": "--miss-threshold", "turn_deg": "--turn-deg",
         "bootstrap": "--bootstrap", "seed": "--seed", "future_points": "--points",
         "horizon_s": "--horizon", "max_gap_s": "--max-gap", "t_tolerance": "--t-tolerance",
         "interval": "--interval", "block_s": "--block-s", "grid": "--grid"}

CASES = [
    {},
    {"by": "env"},
    {"by": "sequence"},
    {"by": "turn"},
    {"mask": "l5kit"},
    {"by": "env", "mask": "l5kit", "bootstrap": 50, "seed": 7},
    {"miss": "max", "miss_threshold": 1.0, "minade": "nuscenes"},
    {"by": "env", "bootstrap": 40, "interval": "iid"},
    {"bootstrap": 40, "block_s": 1.5},
    {"grid": "paper", "bootstrap": 30},
]


@pytest.fixture(scope="module")
def cv_csv(data, tmp_path_factory):
    path = tmp_path_factory.mktemp("eval") / "cv.csv"
    run_tool("dgeval", "predict", "--baseline", "cv", "--dataset", data.ds, "-o", path)
    return path


def dgeval_json(ds, *source, **options):
    args = ["--ade", "--dataset", ds, *source, "--format", "json"]
    for key, value in options.items():
        args += [FLAGS[key], value]
    return json.loads(run_tool("dgeval", *args).stdout)


def assert_same(got, want, where="$"):
    """Equal JSON values; floats equal to 1e-12 relative (the CLI prints shortest round-trip
    doubles, so equal computations compare exactly)."""
    if isinstance(want, dict):
        assert isinstance(got, dict), where
        assert sorted(got) == sorted(want), where
        for k in want:
            assert_same(got[k], want[k], f"{where}.{k}")
    elif isinstance(want, list):
        assert isinstance(got, (list, tuple)) and len(got) == len(want), where
        for i, (g, w) in enumerate(zip(got, want)):
            assert_same(g, w, f"{where}[{i}]")
    elif isinstance(want, float) and not isinstance(got, bool):
        assert isinstance(got, (int, float)), where
        assert math.isclose(got, want, rel_tol=1e-12, abs_tol=0), f"{where}: {got!r} != {want!r}"
    elif isinstance(want, int) and not isinstance(want, bool):
        assert isinstance(got, int) and not isinstance(got, bool), f"{where}: {got!r}"
        assert got == want, f"{where}: {got!r} != {want!r}"
    else:  # str, bool, None
        assert got == want and type(got) is type(want), f"{where}: {got!r} != {want!r}"


def measures(result):
    return {k: v for k, v in result.items() if k not in INPUT_KEYS}


def read_predictions(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {"sequence": np.array([r["sequence"] for r in rows]),
            "index": np.array([int(r["index"]) for r in rows], dtype=np.int64),
            "t": np.array([float(r["t"]) for r in rows]),
            "x": np.array([float(r["x"]) for r in rows]),
            "y": np.array([float(r["y"]) for r in rows])}


@pytest.mark.parametrize("options", CASES, ids=lambda o: ",".join(f"{k}={v}" for k, v in o.items()) or "default")
def test_evaluate_file_equals_dgeval_json(data, cv_csv, options):
    want = dgeval_json(data.ds, "--pred", cv_csv, **options)
    got = dgkit.evaluate(str(data.ds), str(cv_csv), **options)
    assert want["scored"] > 0 and want["ade"] > 0  # not a vacuous comparison
    assert_same(measures(got), measures(want))
    assert got["predictions"] == str(cv_csv)
    assert got["dataset"] == str(data.ds)


def test_evaluate_cv_baseline_equals_dgeval_baseline(data, cv_csv):
    want = dgeval_json(data.ds, "--baseline", "cv", by="env")
    got = dgkit.evaluate(data.ds, "cv", by="env")
    assert_same(measures(got), measures(want))
    assert got["predictions"] == "baseline cv"
    # ... and equals scoring the file `dgeval predict` wrote.
    assert_same(measures(got), measures(dgkit.evaluate(data.ds, cv_csv, by="env")))


def test_evaluate_takes_an_open_dataset(data, cv_csv):
    ds = dgkit.open_dataset(data.ds)
    assert_same(measures(dgkit.evaluate(ds, cv_csv, by="env")),
                measures(dgkit.evaluate(data.ds, cv_csv, by="env")))


def test_dict_of_arrays_equals_the_file(data, cv_csv):
    preds = read_predictions(cv_csv)
    from_file = dgkit.evaluate(data.ds, cv_csv, by="env")
    got = dgkit.evaluate(data.ds, preds, by="env")
    assert_same(measures(got), measures(from_file))
    assert got["predictions"] == "<memory>"
    # Plain lists work too.
    lists = {k: v.tolist() for k, v in preds.items()}
    assert_same(measures(dgkit.evaluate(data.ds, lists)), measures(dgkit.evaluate(data.ds, cv_csv)))


def test_predict_constant_velocity_equals_dgeval_predict(data, cv_csv):
    want = read_predictions(cv_csv)
    got = dgkit.predict_constant_velocity(dgkit.open_dataset(data.ds))
    for key in ("sequence", "index", "t", "x", "y"):
        assert np.array_equal(np.asarray(got[key]), want[key]), key


def test_write_predictions_round_trips(data, cv_csv, tmp_path):
    preds = read_predictions(cv_csv)
    out = tmp_path / "written.csv"
    dgkit.write_predictions(out, preds)
    back = read_predictions(out)
    for key in preds:
        assert np.array_equal(back[key], preds[key]), key
    assert not list(tmp_path.glob("*.dgkit-tmp"))  # atomic: no temporary left
    assert_same(measures(dgkit.evaluate(data.ds, out)), measures(dgkit.evaluate(data.ds, cv_csv)))


def test_multimodal_predictions_equal_dgeval(data, cv_csv, tmp_path):
    # Two modes: the CV prediction (prob 0.7) and the same shifted 1 m to the left (prob 0.3).
    p = read_predictions(cv_csv)
    n = len(p["t"])
    modes = {"sequence": np.concatenate([p["sequence"]] * 2),
             "index": np.concatenate([p["index"]] * 2),
             "t": np.concatenate([p["t"]] * 2),
             "x": np.concatenate([p["x"]] * 2),
             "y": np.concatenate([p["y"], p["y"] + 1.0]),
             "mode": np.repeat(np.array([0, 1], dtype=np.int64), n),
             "prob": np.repeat(np.array([0.7, 0.3]), n)}
    path = tmp_path / "modes.csv"
    dgkit.write_predictions(path, modes)
    want = dgeval_json(data.ds, "--pred", path, by="env")
    assert want["k"] == 2
    assert_same(measures(dgkit.evaluate(data.ds, path, by="env")), measures(want))
    assert_same(measures(dgkit.evaluate(data.ds, modes, by="env")), measures(want))


def test_time_matching_no_query_time_is_data_error(data, tmp_path):
    seq = data.rows[0]["sequence"]
    bad = tmp_path / "bad.csv"
    bad.write_text("sequence,index,t,x,y\n"
                   f"{seq},0,0.1875,0,0\n"
                   f"{seq},0,0.375,0,0\n"
                   f"{seq},0,0.2,0,0\n")  # line 4: 0.2 s is no query time
    cli = run_tool("dgeval", "--ade", "--dataset", data.ds, "--pred", bad, check=False)
    assert cli.returncode == 1 and "line 4" in cli.stderr
    with pytest.raises(dgkit.DataError) as e:
        dgkit.evaluate(data.ds, bad)
    assert e.value.line == 4
    assert "bad.csv" in str(e.value) and "line 4" in str(e.value), str(e.value)
    with pytest.raises(dgkit.DataError):
        dgkit.evaluate(data.ds, {"sequence": [seq], "index": [0], "t": [0.2], "x": [0.0], "y": [0.0]})


def test_unknown_frame_is_data_error(data):
    with pytest.raises(dgkit.DataError, match="no-such-sequence"):
        dgkit.evaluate(data.ds, {"sequence": ["no-such-sequence"], "index": [0], "t": [0.1875],
                                 "x": [0.0], "y": [0.0]})


@pytest.mark.parametrize("options", [{"by": "nope"}, {"mask": "nope"}, {"minade": "nope"},
                                     {"miss": "nope"}, {"bootstrap": -1}, {"future_points": 0},
                                     {"interval": "nope"}, {"grid": "nope"}, {"block_s": -1.0}])
def test_bad_option_is_usage_error(data, cv_csv, options):
    with pytest.raises(dgkit.UsageError) as e:
        dgkit.evaluate(data.ds, cv_csv, **options)
    assert isinstance(e.value, ValueError)
    (key, value), = options.items()
    msg = str(e.value)
    assert key.split("_")[0] in msg or str(value) in msg, msg  # names the option or the value


def test_unequal_columns_are_an_error(data):
    with pytest.raises((dgkit.UsageError, dgkit.DataError)):
        dgkit.evaluate(data.ds, {"sequence": ["a", "b"], "index": [0], "t": [0.1875],
                                 "x": [0.0], "y": [0.0]})


def test_missing_predictions_file_is_os_error(data, tmp_path):
    with pytest.raises(OSError):
        dgkit.evaluate(data.ds, tmp_path / "none.csv")


@pytest.fixture(scope="module")
def ca_csv(data, tmp_path_factory):
    path = tmp_path_factory.mktemp("eval_ca") / "ca.csv"
    run_tool("dgeval", "predict", "--baseline", "ca", "--dataset", data.ds, "-o", path)
    return path


def test_compare_with_seeds_and_vs_equals_dgeval_compare(data, cv_csv, ca_csv):
    # CV and CA stand in for two training seeds of one method
    want = json.loads(run_tool("dgeval", "compare", f"cv,{data.ds},{cv_csv}",
                               f"mix,{data.ds},{cv_csv}+{ca_csv}", "--vs", "cv", "--bootstrap", "200",
                               "--format", "json").stdout)
    got = dgkit.compare([("cv", data.ds, cv_csv), ("mix", str(data.ds), [cv_csv, ca_csv])], vs="cv",
                        bootstrap=200)
    assert_same(got, want)
    env = want["domains"][0]
    mix = got["cells"]["mix"][env]
    assert mix["seeds"] == 2 and mix["seed_sd"] > 0
    cv = got["cells"]["cv"][env]["value"]
    ca = dgkit.evaluate(data.ds, ca_csv, by="env")["by"][env]["ade"]
    assert math.isclose(mix["value"], (cv + ca) / 2, rel_tol=1e-12)
    assert math.isclose(mix["vs"]["diff"], (ca - cv) / 2, rel_tol=1e-9, abs_tol=1e-12)
    lo, hi = mix["vs"]["ci95"]
    assert lo <= mix["vs"]["diff"] <= hi
    # the string form of a run is the CLI's
    assert_same(dgkit.compare([f"cv,{data.ds},{cv_csv}", f"mix,{data.ds},{cv_csv}+{ca_csv}"], vs="cv",
                              bootstrap=200), want)


def test_compare_bad_arguments_are_usage_errors(data, cv_csv):
    with pytest.raises(dgkit.UsageError, match="unknown option 'by'"):
        dgkit.compare([("cv", data.ds, cv_csv)], by="env")
    with pytest.raises(dgkit.UsageError, match="vs"):
        dgkit.compare([("cv", data.ds, cv_csv)], vs="nobody")
    with pytest.raises(dgkit.UsageError):
        dgkit.compare([("cv", data.ds)])


def test_by_tag_equals_dgeval_by_tag(data, cv_csv, tmp_path):
    """by="tag" with tags files scores each tag's frames as `dgeval --by tag --tags` does; the
    tags are the frames' index parity, so both groups hold frames."""
    with open(f"{data.ds}/frames.csv", newline="") as f:
        frames = list(csv.DictReader(f))
    tags = tmp_path / "tags.csv"
    with open(tags, "w", newline="") as f:
        f.write("sequence,index,tag,extra\n")
        for r in frames:
            f.write(f"{r['sequence']},{r['index']},{'even' if int(r['index']) % 2 == 0 else 'odd'},x\n")
    want = json.loads(run_tool("dgeval", "--ade", "--dataset", data.ds, "--pred", cv_csv, "--by", "tag",
                               "--tags", tags, "--format", "json").stdout)
    got = dgkit.evaluate(data.ds, cv_csv, by="tag", tags=[str(tags)])
    assert sorted(want["by"]) == ["even", "odd"] and want["by"]["even"]["scored"] > 0
    assert_same(measures(got), measures(want))
    with pytest.raises(dgkit.UsageError, match="by = tag: needs the frames' tags"):
        dgkit.evaluate(data.ds, cv_csv, by="tag")
    with pytest.raises(dgkit.UsageError, match="need by = tag"):
        dgkit.evaluate(data.ds, cv_csv, by="env", tags=[str(tags)])
