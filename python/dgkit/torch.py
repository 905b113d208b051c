"""PyTorch datasets over dgkit's training samples (the tensors dgtrain trains on).

    from torch.utils.data import DataLoader
    from dgkit.torch import TrajectoryDataset
    ds = TrajectoryDataset("out/demo/rc")
    for batch in DataLoader(ds, batch_size=32, shuffle=True, num_workers=2):
        batch["image"]   # [B, 6, H, W] float32: camera RGB, route map road/edges/route
        batch["future"]  # [B, K, 2] metres, ego frame; batch["mask"] [B, K]
"""
import torch as _torch
from torch.utils.data import Dataset as _Dataset
from torch.utils.data import Sampler as _Sampler

from ._dgkit import Samples

__all__ = ["TrajectoryDataset", "EnvironmentBatchSampler"]


class TrajectoryDataset(_Dataset):
    """A torch Dataset of dgkit.Samples (same options; see help(dgkit.Samples)).

    preset, config: dgtrain's --preset and --config, the keyword options over them, as for
    dgkit.Samples: TrajectoryDataset(path, preset="cpu") holds the samples `dgtrain ... --preset
    cpu` trains on.

    Item: dict of tensors image float32 [6, H, W] (uint8 with image_dtype="uint8": convert with
    batch["image"].float() / 255, bit-identical), speed float32 [], future float32 [K, 2],
    heading float32 [K], mask float32 [K], env int64 [] (index into .envs), dataset int64 []
    (which of several paths), sample int64 []. path: a dataset folder or a list of them.
    Picklable: a spawned DataLoader worker re-opens the dataset with the same options.
    """

    def __init__(self, path, preset=None, config=None, **options):
        paths = [str(p) for p in path] if isinstance(path, (list, tuple)) else str(path)
        options.update(preset=preset, config=config)
        self._args = (paths, dict(options))
        self._samples = Samples(paths, **options)

    def __getstate__(self):
        return {"args": self._args, "epoch": self._samples.epoch}

    def __setstate__(self, state):
        path, options = state["args"]
        self._args = (path, options)
        self._samples = Samples(path, **options)
        self._samples.set_epoch(state["epoch"])

    def __len__(self):
        return len(self._samples)

    def __getitem__(self, i):
        s = self._samples[int(i)]
        out = {
            "image": _torch.from_numpy(s["image"]),
            "speed": _torch.from_numpy(s["speed"]),
            "accel": _torch.from_numpy(s["accel"]),
            "future": _torch.from_numpy(s["future"]),
            "heading": _torch.from_numpy(s["heading"]),
            "mask": _torch.from_numpy(s["mask"]),
            "env": _torch.tensor(s["env"], dtype=_torch.int64),
            "dataset": _torch.tensor(s["dataset"], dtype=_torch.int64),
            "sample": _torch.tensor(s["sample"], dtype=_torch.int64),
        }
        if "history" in s:
            out["history"] = _torch.from_numpy(s["history"])
        return out

    def __getitems__(self, indices):
        """The items of one DataLoader batch (torch's fetcher passes the batch's indices): the
        camera files of all of them are asked for at once (Samples.prefetch), then each item
        decodes as __getitem__ does, so a cold batch waits on its files in parallel."""
        self._samples.prefetch([int(i) for i in indices])
        return [self[i] for i in indices]

    def preload(self, threads=0):
        """Decodes every sample into the cache now, on C++ threads (0 = all cores): workers that
        the DataLoader forks afterwards share it (needs cache=True, the default)."""
        self._samples.preload(int(threads))
        return self

    @property
    def samples(self):
        """The underlying dgkit.Samples."""
        return self._samples

    @property
    def envs(self):
        return self._samples.envs

    @property
    def env_of(self):
        return self._samples.env_of

    @property
    def by_env(self):
        return self._samples.by_env

    @property
    def warnings(self):
        return self._samples.warnings

    def set_epoch(self, epoch):
        """Selects the jitter draw of live route-map crops (call before each epoch)."""
        self._samples.set_epoch(int(epoch))


class EnvironmentBatchSampler(_Sampler):
    """Batches drawn per environment exactly as dgtrain's loader draws them (sample::batch_draw):
    each batch takes batch_size // E samples (at least 1) uniformly with replacement from each of
    the E environments that have samples, from the environment's draw pool, which repeats its left
    and right turns up to its straight samples when the dataset was made with turn_balance=True
    (the default, as dgtrain's). Yields num_batches lists of indices, batches first, first + 1, ...;
    a function of seed only (dgtrain's loader seed of a stage: `dgtrain samples --batches N` prints
    it). Pass it as DataLoader(ds, batch_sampler=...)."""

    def __init__(self, dataset, batch_size, num_batches, seed=0, first=0):
        if batch_size < 1 or num_batches < 0 or first < 0:
            raise ValueError("batch_size must be >= 1, num_batches and first >= 0")
        self._samples = dataset.samples if isinstance(dataset, TrajectoryDataset) else dataset
        if len(self._samples) == 0:
            raise ValueError("the dataset has no samples")
        self._batch = int(batch_size)
        self._n = int(num_batches)
        self._first = int(first)
        self._seed = int(seed)

    def __len__(self):
        return self._n

    def __iter__(self):
        for k in range(self._first, self._first + self._n):
            yield self._samples.draw(k, self._batch, self._seed)
