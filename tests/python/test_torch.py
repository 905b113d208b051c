"""dgkit.torch: the samples through torch.utils.data, workers, pickling, per-environment batches."""
import collections
import json
import hashlib
import pickle

from types import SimpleNamespace

import numpy as np
import pytest
import torch
from torch.utils.data import DataLoader

import dgkit
import dgkit.torch
from helpers import run_tool

torch.set_num_threads(1)

TENSOR_KEYS = {"image": (torch.float32, (6, 50, 100)), "speed": (torch.float32, ()),
               "future": (torch.float32, (16, 2)), "heading": (torch.float32, (16,)),
               "mask": (torch.float32, (16,)), "env": (torch.int64, ())}


@pytest.fixture(scope="module")
def tds(data):
    return dgkit.torch.TrajectoryDataset(str(data.ds))


@pytest.fixture(scope="module")
def ref(data):
    """The same samples through dgkit.Samples, keyed by a digest of image and future."""
    s = dgkit.Samples(str(data.ds))
    items = [s[i] for i in range(len(s))]
    by_digest = {digest(it["image"], it["future"]): i for i, it in enumerate(items)}
    assert len(by_digest) == len(items), "samples must be distinguishable by their content"
    return SimpleNamespace(samples=s, items=items, by_digest=by_digest)


def digest(image, future):
    image, future = (np.ascontiguousarray(np.asarray(a, dtype=np.float32)) for a in (image, future))
    return hashlib.sha1(image.tobytes() + future.tobytes()).hexdigest()


def assert_item_equals(item, want):
    for key in TENSOR_KEYS:
        assert np.array_equal(item[key].numpy(), np.asarray(want[key])), key


def test_item_is_a_dict_of_tensors(tds, ref):
    items = ref.items
    assert len(tds) == len(items) == 96
    assert isinstance(tds, torch.utils.data.Dataset)
    item = tds[10]
    for key, (dtype, shape) in TENSOR_KEYS.items():
        assert isinstance(item[key], torch.Tensor), key
        assert item[key].dtype == dtype and tuple(item[key].shape) == shape, key
    assert_item_equals(item, items[10])
    assert tds.envs == ["dusk", "sun"]
    assert [len(p) for p in tds.by_env] == [32, 64]
    assert np.array_equal(np.asarray(tds.env_of), ref.samples.env_of)


def test_a_batch_of_items_is_the_items(tds, ref):
    # __getitems__ (what torch's fetcher calls for a batch) reads the batch's files ahead and
    # gives the items __getitem__ gives, in the order asked; an index out of range is an error.
    batch = tds.__getitems__([7, 3, 7, 95])
    assert len(batch) == 4
    for item, i in zip(batch, [7, 3, 7, 95]):
        assert_item_equals(item, ref.items[i])
    with pytest.raises(IndexError):
        tds.__getitems__([0, 96])


@pytest.mark.parametrize("context", ["fork", "spawn"])
def test_dataloader_epoch_sees_every_sample_once(tds, ref, context):
    items, by_digest = ref.items, ref.by_digest
    loader = DataLoader(tds, batch_size=8, shuffle=True, num_workers=2,
                        multiprocessing_context=context,
                        generator=torch.Generator().manual_seed(0))
    seen = []
    batches = 0
    for batch in loader:
        batches += 1
        n = batch["image"].shape[0]
        assert n == 8
        for key, (dtype, shape) in TENSOR_KEYS.items():
            assert batch[key].dtype == dtype and tuple(batch[key].shape) == (n,) + shape, key
        for j in range(n):
            i = by_digest[digest(batch["image"][j], batch["future"][j])]
            if "sample" in batch:  # the position in the dataset, where the item carries it
                assert int(batch["sample"][j]) == i
            assert_item_equals({k: batch[k][j] for k in TENSOR_KEYS}, items[i])
            seen.append(i)
    assert batches == 12
    assert sorted(seen) == list(range(len(items)))
    assert seen != sorted(seen)  # shuffled


def test_pickle_round_trip_keeps_options_and_items(data):
    tds = dgkit.torch.TrajectoryDataset(str(data.ds), width=64, height=32, future_points=8)
    back = pickle.loads(pickle.dumps(tds))
    assert len(back) == len(tds) and back.envs == tds.envs
    for i in (0, 17, len(tds) - 1):
        a, b = tds[i], back[i]
        assert a["image"].shape == (6, 32, 64) and a["future"].shape == (8, 2)
        assert sorted(a) == sorted(b)
        for key in TENSOR_KEYS:
            assert torch.equal(a[key], b[key]), key


def test_environment_batch_sampler_draws_evenly_from_each_env(tds):
    env_of = np.asarray(tds.env_of)
    sampler = dgkit.torch.EnvironmentBatchSampler(tds, batch_size=8, num_batches=200, seed=0)
    batches = [list(b) for b in sampler]
    assert len(sampler) == len(batches) == 200
    drawn = collections.Counter()
    for b in batches:
        assert len(b) == 8
        assert collections.Counter(env_of[b].tolist()) == {0: 4, 1: 4}  # batch / E from each
        drawn.update(b)
    assert set(drawn) == set(range(len(tds)))  # 800 draws per env reach every sample
    assert [list(b) for b in dgkit.torch.EnvironmentBatchSampler(tds, 8, 200, seed=0)] == batches
    assert [list(b) for b in dgkit.torch.EnvironmentBatchSampler(tds, 8, 200, seed=1)] != batches


def test_environment_batch_sampler_draws_what_dgtrain_draws(data, tds, tmp_path):
    # dgtrain's own draws for its first stage (turn balancing on, as its cpu-small preset has it).
    out = tmp_path / "draws.json"
    run_tool("dgtrain", "samples", "--dataset", data.ds, "--batches", 30, "--preset", "cpu-small", "-o", out)
    doc = json.loads(out.read_text())
    assert doc["loader"]["turn_balance"] is True and doc["samples_total"] == len(tds)
    seed, batch = doc["loader"]["seed"], doc["loader"]["batch"]
    got = [list(b) for b in dgkit.torch.EnvironmentBatchSampler(tds, batch, 30, seed=seed)]
    assert got == doc["batches"]
    # Without turn balancing, as dgtrain without it.
    config = tmp_path / "flat.json"
    config.write_text('{"turn_balance": false}')
    out_flat = tmp_path / "draws_flat.json"
    run_tool("dgtrain", "samples", "--dataset", data.ds, "--batches", 30, "--preset", "cpu-small",
             "--config", config, "-o", out_flat)
    doc_flat = json.loads(out_flat.read_text())
    assert doc_flat["loader"]["turn_balance"] is False
    flat = dgkit.torch.TrajectoryDataset(str(data.ds), turn_balance=False)
    assert [list(b) for b in dgkit.torch.EnvironmentBatchSampler(flat, batch, 30, seed=seed)] == doc_flat["batches"]
    # A resumed run's batches: the same from batch 10 on.
    assert [list(b) for b in dgkit.torch.EnvironmentBatchSampler(tds, batch, 20, seed=seed, first=10)] == got[10:]


def test_environment_batch_sampler_in_a_dataloader(tds):
    sampler = dgkit.torch.EnvironmentBatchSampler(tds, batch_size=8, num_batches=3, seed=5)
    loader = DataLoader(tds, batch_sampler=sampler, num_workers=0)
    envs = [b["env"].tolist() for b in loader]
    assert len(envs) == 3
    assert all(sorted(e) == [0, 0, 0, 0, 1, 1, 1, 1] for e in envs)


def test_set_epoch_changes_the_jitter(data):
    tds = dgkit.torch.TrajectoryDataset(str(data.ds), routemaps="live", map=str(data.map),
                                        route="gt-future", jitter_heading_deg=10.0, seed=3)
    first = tds[4]["image"]
    assert torch.equal(first, tds[4]["image"])
    tds.set_epoch(1)
    assert not torch.equal(first[3:], tds[4]["image"][3:])
    assert torch.equal(first[:3], tds[4]["image"][:3])


def test_preloaded_uint8_dataset_in_two_workers(data, ref):
    """A preloaded uint8 dataset through two forked workers: every sample once, and
    image.float() / 255 equals the float32 items."""
    ds = dgkit.torch.TrajectoryDataset(str(data.ds), image_dtype="uint8").preload(2)
    loader = DataLoader(ds, batch_size=8, shuffle=True, num_workers=2,
                        multiprocessing_context="fork", generator=torch.Generator().manual_seed(1))
    seen = []
    for batch in loader:
        assert batch["image"].dtype == torch.uint8
        for j, i in enumerate(batch["sample"].tolist()):
            want = torch.from_numpy(ref.items[i]["image"])
            assert torch.equal(batch["image"][j].float() / 255, want)
            seen.append(i)
    assert sorted(seen) == list(range(len(ds)))
