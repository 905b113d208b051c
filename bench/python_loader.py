#!/usr/bin/python3
"""Samples per second through a PyTorch DataLoader: dgkit.torch.TrajectoryDataset against a
plain-Python Dataset that reads the same files the way a user would write it.

    PYTHONPATH=build/release/python bench/python_loader.py [--dataset out/demo/rc] [--json]
        [--routemaps SET] [--dgkit-routemaps SET]

Both loaders: DataLoader(batch_size=32, shuffle=True, num_workers=2, persistent_workers=True),
the same samples (frames with a whole 3 s future), the same tensors (image float32 [6, 50, 100]
= camera RGB then route map road/edges/route, / 255; speed; future [16, 2]; heading; mask; env).

The plain-Python Dataset: frames.csv with the csv module, the route-map set's index.csv, each
item's camera PNG and route-map PNG with cv2.imread, BGR -> RGB, cv2.resize INTER_AREA to 100x50,
/ 255 float32, CHW; the futures by NumPy interpolation of frames.csv (np.interp of x, y in time
at t + 3 s k / 16, rotated into the ego frame; invalid past the sequence end or across a gap
over 0.3 s), computed once in __init__ as dgkit computes them once when it opens the dataset.

Phases, each from iter(loader) to the last batch (the first includes starting the workers):
  cold  epoch 1 of a new DataLoader, after evicting every file of the dataset from the page
        cache (os.posix_fadvise(POSIX_FADV_DONTNEED) on each file);
  warm  the next --warm-epochs epochs (files in the page cache).
Each loader runs --repeat times (interleaved with the others); the medians are reported, with
the CPU seconds each phase took (this process, its threads and the DataLoader workers), which
other work on a shared machine changes far less than the samples per second.
Loaders, each with float32 images (what dgtrain trains on) and uint8 images (the same 8-bit
values before the / 255: a quarter of the bytes the DataLoader moves between processes):
  python DTYPE         the plain reader above;
  dgkit DTYPE          TrajectoryDataset(cache=False): decodes every item, as the plain reader;
  dgkit DTYPE preload  TrajectoryDataset(cache=True) and .preload(): every sample decoded once
                       on C++ threads before the workers fork (the preload counts in the cold
                       time); the workers then serve every epoch from the shared cache.
  zero DTYPE           zero tensors of the same shapes: the DataLoader's own cost, the floor.
Ratios compare dgkit with the plain reader of the same dtype.

Route maps: both loaders read the set --routemaps (default: the dataset's only set), PNG crops.
--dgkit-routemaps SET has dgkit read another set of the same crops instead, e.g. a packed one
(`dgraster batch --name packed --store packed` with the PNG set's options: the same pixels, in
one file per 256 crops), while the plain reader keeps the PNGs. Every sample of the two loaders
is compared (max_abs_difference; 0 = bit for bit) before anything is timed.
Opening the dataset (validation, index, futures) is timed separately and not in samples/s.
"""
import argparse
import csv
import json
import os
import statistics
import sys
import time
from pathlib import Path

import cv2
import numpy as np
import torch
from torch.utils.data import DataLoader, Dataset

import dgkit
import dgkit.torch

ROOT = Path(__file__).resolve().parents[1]
POINTS, HORIZON_S, MAX_GAP_S = 16, 3.0, 0.3


def evict(folder):
    """Drops every file under folder from the page cache; returns the number of files."""
    n = 0
    for dirpath, _, files in os.walk(folder):
        for name in files:
            fd = os.open(os.path.join(dirpath, name), os.O_RDONLY)
            try:
                os.posix_fadvise(fd, 0, 0, os.POSIX_FADV_DONTNEED)
            finally:
                os.close(fd)
            n += 1
    return n


class PlainDataset(Dataset):
    """The samples dgkit.Samples gives, read with csv, cv2 and NumPy."""

    def __init__(self, root, routemaps=None, width=100, height=50, uint8=False):
        self.root = Path(root)
        self.uint8 = uint8
        self.size = (width, height)
        with open(self.root / "frames.csv", newline="") as f:
            rows = list(csv.DictReader(f))
        sets = sorted(p.name for p in (self.root / "routemaps").glob("*") if (p / "index.csv").is_file())
        routemaps = routemaps or (sets[0] if len(sets) == 1 else None)
        self.crops = {}
        if routemaps:
            with open(self.root / "routemaps" / routemaps / "index.csv", newline="") as f:
                self.crops = {(r["sequence"], int(r["index"])): r["image"] for r in csv.DictReader(f)}
        self.envs = sorted({r["env"] for r in rows})
        q = HORIZON_S * np.arange(1, POINTS + 1) / POINTS
        self.items = []
        by_seq = {}
        for r in rows:
            by_seq.setdefault(r["sequence"], []).append(r)
        for seq, rs in by_seq.items():
            t_ns = np.array([int(r["t_ns"]) for r in rs], dtype=np.int64)
            t = (t_ns - t_ns[0]) * 1e-9
            x, y, yaw = (np.array([float(r[c]) for r in rs]) for c in ("x", "y", "yaw"))
            uyaw = np.unwrap(yaw)
            T = t[:, None] + q[None, :]
            j = np.clip(np.searchsorted(t, T, side="right") - 1, 0, len(t) - 1)
            on_frame = np.isclose(t[j], T, rtol=0, atol=1e-9)
            nxt = np.minimum(j + 1, len(t) - 1)
            valid = on_frame | ((j + 1 < len(t)) & (t[nxt] - t[j] <= MAX_GAP_S + 1e-9))
            dx = np.interp(T, t, x) - x[:, None]
            dy = np.interp(T, t, y) - y[:, None]
            c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
            fut = np.stack([c * dx + s * dy, -s * dx + c * dy], -1) * valid[..., None]
            head = (np.interp(T, t, uyaw) - uyaw[:, None]) * valid
            for i, r in enumerate(rs):
                if not valid[i].all():  # dgkit.Samples' default: whole futures only
                    continue
                self.items.append({
                    "camera": r["image"], "crop": self.crops.get((seq, int(r["index"]))),
                    "speed": np.float32(float(r["speed"])),
                    "future": fut[i].astype(np.float32), "heading": head[i].astype(np.float32),
                    "mask": valid[i].astype(np.float32), "env": self.envs.index(r["env"]),
                    "sequence": seq, "index": int(r["index"])})

    def _read(self, rel):
        img = cv2.cvtColor(cv2.imread(str(self.root / rel)), cv2.COLOR_BGR2RGB)
        if (img.shape[1], img.shape[0]) != self.size:
            img = cv2.resize(img, self.size, interpolation=cv2.INTER_AREA)
        chw = np.ascontiguousarray(img.transpose(2, 0, 1))
        return chw if self.uint8 else chw.astype(np.float32) / 255.0

    def __len__(self):
        return len(self.items)

    def __getitem__(self, i):
        it = self.items[i]
        cam = self._read(it["camera"])
        crop = self._read(it["crop"]) if it["crop"] else np.zeros_like(cam)
        return {"image": torch.from_numpy(np.concatenate([cam, crop])),
                "speed": torch.tensor(it["speed"]), "future": torch.from_numpy(it["future"]),
                "heading": torch.from_numpy(it["heading"]), "mask": torch.from_numpy(it["mask"]),
                "env": torch.tensor(it["env"], dtype=torch.int64)}


def cpu_seconds(loader):
    """CPU seconds so far of this process (all its threads) and of the loader's worker processes
    (Linux /proc; 0 for workers not started yet): the work, whatever else the machine runs."""
    total = time.process_time()
    for w in getattr(getattr(loader, "_iterator", None), "_workers", None) or []:
        try:
            with open(f"/proc/{w.pid}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
            total += (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
        except (OSError, ValueError, IndexError):
            pass
    return total


def run_epochs(make, folder, args):
    """([cold s, warm s...], [their CPU s]) for a freshly made dataset and one persistent
    DataLoader. make() returns (dataset, preload or None); a preload (dgkit's decode of every
    sample into its cache, before the workers fork) runs after the eviction and counts in the
    cold epoch."""
    dataset, preload = make()
    loader = DataLoader(dataset, batch_size=args.batch, shuffle=True, num_workers=args.workers,
                        persistent_workers=args.workers > 0,
                        generator=torch.Generator().manual_seed(0))
    times, cpus = [], []
    evict(folder)
    for epoch in range(1 + args.warm_epochs):
        start, cpu0, n = time.perf_counter(), cpu_seconds(loader), 0
        if epoch == 0 and preload:
            preload()
        for batch in loader:
            n += batch["image"].shape[0]
        times.append(time.perf_counter() - start)
        cpus.append(cpu_seconds(loader) - cpu0)
        assert n == len(dataset), (n, len(dataset))
    del loader
    return times, cpus


class ZeroDataset(Dataset):
    """Zero tensors of the loaders' shapes: what the DataLoader alone costs (workers, collation,
    the shared-memory batches), the floor under both readers."""

    def __init__(self, n, uint8=False):
        self.n, self.dtype = n, torch.uint8 if uint8 else torch.float32

    def __len__(self):
        return self.n

    def __getitem__(self, i):
        return {"image": torch.zeros(6, 50, 100, dtype=self.dtype), "speed": torch.tensor(0.0),
                "future": torch.zeros(16, 2), "heading": torch.zeros(16), "mask": torch.zeros(16),
                "env": torch.tensor(0, dtype=torch.int64)}


def agreement(plain, dg):
    """Largest differences between the two loaders' items, over every sample (same order)."""
    diff = {"camera": 0.0, "route_map": 0.0, "future_m": 0.0, "heading_rad": 0.0}
    for i in range(len(plain)):
        a, b = plain[i], dg[i]
        diff["camera"] = max(diff["camera"], float((a["image"][:3] - b["image"][:3]).abs().max()))
        diff["route_map"] = max(diff["route_map"], float((a["image"][3:] - b["image"][3:]).abs().max()))
        diff["future_m"] = max(diff["future_m"], float((a["future"] - b["future"]).abs().max()))
        diff["heading_rad"] = max(diff["heading_rad"], float((a["heading"] - b["heading"]).abs().max()))
    return diff


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    default = ROOT / "out" / "demo" / "rc"
    ap.add_argument("--dataset", default=str(default), help=f"dataset folder (default {default})")
    ap.add_argument("--batch", type=int, default=32)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--warm-epochs", type=int, default=2, help="epochs after the cold one")
    ap.add_argument("--repeat", type=int, default=3,
                    help="runs of cold + warm epochs per loader (medians are reported)")
    ap.add_argument("--routemaps", help="route-map set (PNG) both loaders read (default: the only set)")
    ap.add_argument("--dgkit-routemaps",
                    help="set dgkit reads instead, with the same crops (e.g. a --store packed copy)")
    ap.add_argument("--json", action="store_true", help="print the results as JSON")
    args = ap.parse_args()
    if args.warm_epochs < 1 or args.repeat < 1:
        sys.exit("python_loader: --warm-epochs and --repeat must be >= 1")
    if not (Path(args.dataset) / "dataset.json").is_file():
        sys.exit(f"python_loader: {args.dataset} is not a dgkit dataset "
                 "(scripts/quickstart.sh demo makes out/demo/rc)")
    torch.set_num_threads(1)

    dg_set = args.dgkit_routemaps or args.routemaps or ""

    def plain(uint8):
        return lambda: (PlainDataset(args.dataset, routemaps=args.routemaps, uint8=uint8), None)

    def dg(dtype, cache):
        def make():
            d = dgkit.torch.TrajectoryDataset(args.dataset, cache=cache, image_dtype=dtype,
                                              routemaps=dg_set)
            return d, ((lambda: d.preload(args.workers)) if cache else None)
        return make

    makers = {"python float32": plain(False), "python uint8": plain(True),
              "dgkit float32": dg("float32", False), "dgkit float32 preload": dg("float32", True),
              "dgkit uint8": dg("uint8", False), "dgkit uint8 preload": dg("uint8", True)}
    ref, dg32 = makers["python float32"]()[0], makers["dgkit float32"]()[0]
    n = len(ref)
    if len(dg32) != n:
        sys.exit(f"python_loader: sample counts differ: {n} / {len(dg32)}")
    diff = agreement(ref, dg32)
    makers["zero float32"] = lambda: (ZeroDataset(n), None)
    makers["zero uint8"] = lambda: (ZeroDataset(n, uint8=True), None)
    open_s = {}
    for name, make in makers.items():
        start = time.perf_counter()
        d, _ = make()
        open_s[name] = time.perf_counter() - start

    names = list(makers)
    runs = {name: [] for name in names}
    for r in range(args.repeat):  # interleaved, the order rotated, so drifting load hits all
        k = r % len(names)
        for name in names[k:] + names[:k]:
            runs[name].append(run_epochs(makers[name], args.dataset, args))
    results = []
    for name in names:
        times, cpus = [t for t, _ in runs[name]], [c for _, c in runs[name]]
        cold = statistics.median(t[0] for t in times)
        warm = statistics.median(w for t in times for w in t[1:])
        results.append({"loader": name, "open_s": open_s[name], "cold_s": cold, "warm_s": warm,
                        "epochs_s": times, "epochs_cpu_s": cpus,
                        "cold_cpu_s": statistics.median(c[0] for c in cpus),
                        "warm_cpu_s": statistics.median(w for c in cpus for w in c[1:]),
                        "cold_samples_per_s": n / cold, "warm_samples_per_s": n / warm})
    by = {r["loader"]: r for r in results}

    def ratio(a, b, phase):
        return by[a][phase + "_samples_per_s"] / by[b][phase + "_samples_per_s"]

    ratios, cpu_ratios = {}, {}  # dgkit over the plain reader of the same image dtype
    for dtype in ("float32", "uint8"):
        for variant in ("", " preload"):
            for phase in ("cold", "warm"):
                key, a, b = f"{dtype}{variant.replace(' ', '_')}_{phase}", f"dgkit {dtype}{variant}", f"python {dtype}"
                ratios[key] = ratio(a, b, phase)
                cpu_ratios[key] = by[b][phase + "_cpu_s"] / by[a][phase + "_cpu_s"]
    report = {"dataset": args.dataset, "samples": n, "routemaps": args.routemaps,
              "dgkit_routemaps": dg_set or args.routemaps, "batch": args.batch, "workers": args.workers,
              "warm_epochs": args.warm_epochs, "repeat": args.repeat, "torch": torch.__version__, "opencv": cv2.__version__,
              "dgkit": dgkit.__version__, "cpus": os.cpu_count(), "results": results,
              "ratios_dgkit_over_python": ratios, "cpu_ratios_python_over_dgkit": cpu_ratios,
              "load_average": os.getloadavg(), "max_abs_difference": diff}
    if args.json:
        print(json.dumps(report, indent=2))
        return
    print(f"{n} samples of {args.dataset}, DataLoader(batch_size={args.batch}, shuffle=True, "
          f"num_workers={args.workers}), {os.cpu_count()} CPUs, medians of {args.repeat} runs")
    if args.dgkit_routemaps:
        print(f"route maps: plain reader set '{args.routemaps or 'the only one'}', "
              f"dgkit set '{args.dgkit_routemaps}'")
    print(f"{'loader':<24} {'open s':>7} {'cold samples/s':>15} {'warm samples/s':>15} "
          f"{'cold CPU s':>11} {'warm CPU s':>11}")
    for r in results:
        print(f"{r['loader']:<24} {r['open_s']:7.2f} {r['cold_samples_per_s']:15.0f} "
              f"{r['warm_samples_per_s']:15.0f} {r['cold_cpu_s']:11.2f} {r['warm_cpu_s']:11.2f}")
    print("dgkit / plain Python reader of the same dtype (samples/s; CPU seconds, plain / dgkit):")
    for key, v in ratios.items():
        print(f"  {key:<24} {v:5.2f}x   CPU {cpu_ratios[key]:5.2f}x")
    print("load average (1, 5, 15 min) at the end: " + ", ".join(f"{x:.2f}" for x in os.getloadavg()))
    print("largest difference between the loaders' items: " +
          ", ".join(f"{k} {v:.2g}" for k, v in diff.items()))


if __name__ == "__main__":
    main()
