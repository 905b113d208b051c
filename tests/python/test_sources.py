"""The three newer sources (comma2k19, Bench2Drive, nuScenes) through the Python module: their
converted datasets open, keep each sequence's environment, and give training samples beside a
KITTI dataset with every environment distinct."""
import numpy as np
import pytest

import dgkit
from helpers import SRC, run_tool

SAMPLES = SRC / "samples"


def convert(tmp_path, name, *args):
    out = tmp_path / name
    run_tool("dgconvert", *args, "-o", out)
    return out


@pytest.fixture(scope="module")
def converted(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("sources")
    b2d = sorted(str(p) for p in (SAMPLES / "bench2drive").iterdir() if p.is_dir())
    comma = sorted(str(p) for p in (SAMPLES / "comma2k19").glob("Chunk_*/*/*") if p.is_dir())
    return {
        "bench2drive": convert(tmp, "b2d", "bench2drive", *b2d),
        "nuscenes": convert(tmp, "ns", "nuscenes", SAMPLES / "nuscenes", "--version", "v1.0-mini",
                            "--location", "singapore-onenorth", "--location", "singapore-queenstown"),
        "comma2k19": convert(tmp, "comma", "comma2k19", *comma),
        "kitti": convert(tmp, "kitti", "kitti", SAMPLES / "kitti" / "2011_09_26" / "2011_09_26_drive_0000_sync"),
    }


EXPECTED_ENVS = {
    "bench2drive": ["Weather3", "Weather9"],
    "nuscenes": ["singapore-onenorth", "singapore-queenstown"],
    "comma2k19": ["civic", "rav4"],
}


@pytest.mark.parametrize("source", sorted(EXPECTED_ENVS))
def test_each_sequence_keeps_its_environment(converted, source):
    ds = dgkit.open_dataset(converted[source])
    assert sorted(ds.envs) == EXPECTED_ENVS[source]
    by_sequence = {s["name"]: s["env"] for s in ds.sequences}
    assert sorted(set(by_sequence.values())) == EXPECTED_ENVS[source]
    # Every frame row carries its sequence's environment.
    for seq, env in zip(ds.frames["sequence"], ds.frames["env"]):
        assert by_sequence[seq] == env
    assert np.all(np.diff(ds.frames["t_ns"][ds.frames["sequence"] == ds.frames["sequence"][0]]) > 0)


@pytest.mark.parametrize("source", sorted(EXPECTED_ENVS))
def test_samples_beside_kitti_keep_every_environment(converted, source):
    s = dgkit.Samples([converted["kitti"], converted[source]], all_frames=True)
    assert sorted(s.envs) == sorted(["kitti"] + EXPECTED_ENVS[source])
    item = s[len(s) - 1]  # a frame of the new source (datasets in order)
    assert item["dataset"] == 1
    assert s.envs[item["env"]] in EXPECTED_ENVS[source]
    assert item["image"].shape[0] == 6 and np.isfinite(item["image"]).all()
