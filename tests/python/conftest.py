"""Shared fixtures of the dgkit Python tests.

The data is synthesised once per session with the real tools (dgsynth -> dgconvert ->
dgraster batch) into pytest's temporary folder, so that every test compares the module with
the command-line tools on the same files (about two seconds). Environment: see helpers.py.
"""
import json
import shutil
from types import SimpleNamespace

import pytest

from helpers import MAP, ORIGIN, RUNS, read_frames_csv, reference_future, run_tool


@pytest.fixture(scope="session")
def data(tmp_path_factory):
    """The session's dataset: SimpleNamespace(ds (Path), map (Path), rows, header, manifest)."""
    root = tmp_path_factory.mktemp("data")
    runs = []
    for folder, style, frames, seed, _ in RUNS:
        raw = root / ("raw-" + folder)
        run_tool("dgsynth", "--map", MAP, "--origin", ORIGIN, "--width", 64, "--style", style,
                 "--frames", frames, "--seed", seed, "--name", folder, "-o", raw)
        runs.append(raw / folder)
    ds = root / "DS"
    envs = [a for folder, *_, env in RUNS for a in ("--env", f"{folder}={env}")]
    run_tool("dgconvert", "robotcar", *runs, "--origin", ORIGIN, "--width", 100, "--height", 50,
             *envs, "--no-progress", "-o", ds)
    run_tool("dgraster", "batch", "--dataset", ds, "--map", MAP, "--route", "gt-future",
             "--no-progress")
    header, rows = read_frames_csv(ds / "frames.csv")
    manifest = json.loads((ds / "dataset.json").read_text())
    return SimpleNamespace(ds=ds, map=MAP, rows=rows, header=header, manifest=manifest,
                           root=root)


@pytest.fixture(scope="session")
def future_ref(data):
    """reference_future of the session's dataset with the default options."""
    return reference_future(data.rows)


@pytest.fixture
def copy_dataset(data, tmp_path):
    """Returns a function that copies the session's dataset (without route maps unless asked)
    into this test's temporary folder and returns the copy's path."""

    def copy(name="DS", routemaps=False):
        dst = tmp_path / name
        ignore = None if routemaps else shutil.ignore_patterns("routemaps")
        shutil.copytree(data.ds, dst, ignore=ignore)
        return dst

    return copy


