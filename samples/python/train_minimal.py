#!/usr/bin/python3
"""A minimal trajectory predictor in plain PyTorch on dgkit's samples: copy it and change it.

    PYTHONPATH=build/release/python samples/python/train_minimal.py \\
        --dataset out/demo/rc --test out/demo/heldout --out out/demo/pred_minimal.csv

What it does, and nothing else (no dgkit trainer):
  - reads the training samples dgtrain trains on (dgkit.torch.TrajectoryDataset: camera RGB and
    route map stacked into 6 channels at 100x50, the speed, the 16-point ground-truth future
    over 3 s in the ego frame and its valid mask) through a standard DataLoader;
  - a small CNN encodes the image, an MLP decodes the encoding and the speed into a correction of
    the constant-velocity guess x = v t, y = 0 (the network starts at that guess, so it only has
    to learn how the future deviates from it);
  - masked L2 loss (mean squared distance over valid points), Adam;
  - predicts every frame of --test, writes the predictions CSV with dgkit.write_predictions and
    scores it with dgkit.evaluate (the numbers `dgeval --ade` prints), next to the CV baseline.

About a minute on two cores with the defaults on the demo data (scripts/quickstart.sh demo).
"""
import argparse
import time

import numpy as np
import torch
from torch import nn
from torch.utils.data import DataLoader

import dgkit
import dgkit.torch

POINTS, HORIZON_S = 16, 3.0  # dgkit's default future: t_k = 3 s * k / 16


class Predictor(nn.Module):
    """CNN encoder of the 6-channel input + MLP decoder of (encoding, speed) -> K x 2 residual."""

    def __init__(self, points=POINTS, horizon_s=HORIZON_S):
        super().__init__()
        self.encoder = nn.Sequential(                            # 6 x 50 x 100 in
            nn.Conv2d(6, 16, 4, stride=4), nn.ReLU(),              # 16 x 12 x 25
            nn.Conv2d(16, 32, 3, stride=2, padding=1), nn.ReLU(),  # 32 x 6 x 13
            nn.Conv2d(32, 32, 3, padding=1), nn.ReLU(),            # 32 x 6 x 13
            nn.AdaptiveAvgPool2d((3, 6)), nn.Flatten())            # 576: keeps where things are
        self.decoder = nn.Sequential(
            nn.Linear(32 * 3 * 6 + 1, 256), nn.ReLU(),
            nn.Linear(256, 256), nn.ReLU(),
            nn.Linear(256, points * 2))
        nn.init.zeros_(self.decoder[-1].weight)  # start at constant velocity
        nn.init.zeros_(self.decoder[-1].bias)
        t = torch.arange(1, points + 1, dtype=torch.float32) * horizon_s / points
        self.register_buffer("t", t)

    def forward(self, image, speed):
        z = self.encoder(image)
        residual = self.decoder(torch.cat([z, speed[:, None] / 10.0], dim=1))
        residual = residual.view(-1, self.t.numel(), 2) * 5.0  # metres
        cv = torch.stack([speed[:, None] * self.t, torch.zeros_like(speed[:, None] * self.t)], -1)
        return cv + residual


def masked_l2(pred, future, mask):
    """Mean squared distance (m^2) over the valid points."""
    return (((pred - future) ** 2).sum(-1) * mask).sum() / mask.sum().clamp(min=1.0)


def train(model, dataset, args):
    # With workers=0 the samples are decoded once and then served from dgkit's in-memory cache
    # (cache=True): the fastest for a dataset that fits in memory, as the demo's does. Worker
    # processes (--workers 2) each keep their own cache and are started again every epoch.
    if args.per_env:  # dgtrain's rule: batch / E samples from each environment every step
        sampler = dgkit.torch.EnvironmentBatchSampler(dataset, args.batch, args.steps, seed=args.seed)
        loader = DataLoader(dataset, batch_sampler=sampler, num_workers=args.workers)
    else:
        loader = DataLoader(dataset, batch_size=args.batch, shuffle=True, drop_last=True,
                            num_workers=args.workers,
                            generator=torch.Generator().manual_seed(args.seed))
    opt = torch.optim.Adam(model.parameters(), lr=args.lr)
    model.train()
    step, epoch, start, running = 0, 0, time.time(), []
    while step < args.steps:
        # Workers start per epoch and copy the dataset then, so they see its epoch (the jitter
        # draw of live route maps; nothing changes with the PNG crops of the demo).
        dataset.set_epoch(epoch)
        for batch in loader:
            pred = model(batch["image"], batch["speed"])
            loss = masked_l2(pred, batch["future"], batch["mask"])
            opt.zero_grad()
            loss.backward()
            opt.step()
            running.append(loss.item())
            step += 1
            if step % args.log_every == 0 or step == args.steps:
                print(f"step {step:5d}  epoch {epoch:3d}  loss {np.mean(running):8.3f} m^2  "
                      f"{time.time() - start:6.1f} s", flush=True)
                running = []
            if step == args.steps:
                break
        epoch += 1


@torch.no_grad()
def predict(model, test_dir, batch):
    """Predictions of every frame of test_dir in the predictions schema (dgeval's CSV columns)."""
    samples = dgkit.Samples(test_dir, all_frames=True)  # every frame, partial futures too
    model.eval()
    cols = {"sequence": [], "index": [], "t": [], "x": [], "y": []}
    t = model.t.numpy().astype(np.float64)
    for start in range(0, len(samples), batch):
        items = [samples[i] for i in range(start, min(start + batch, len(samples)))]
        image = torch.from_numpy(np.stack([it["image"] for it in items]))
        speed = torch.from_numpy(np.stack([it["speed"] for it in items]))
        xy = model(image, speed).numpy().astype(np.float64)
        for it, p in zip(items, xy):
            cols["sequence"] += [it["sequence"]] * len(t)
            cols["index"] += [int(it["index"])] * len(t)
            cols["t"].append(t)
            cols["x"].append(p[:, 0])
            cols["y"].append(p[:, 1])
    return {"sequence": np.array(cols["sequence"]), "index": np.array(cols["index"], dtype=np.int64),
            "t": np.concatenate(cols["t"]), "x": np.concatenate(cols["x"]),
            "y": np.concatenate(cols["y"])}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dataset", default="out/demo/rc", help="training dataset folder")
    ap.add_argument("--test", default="out/demo/heldout", help="test dataset folder")
    ap.add_argument("--out", default="out/demo/pred_minimal.csv", help="predictions CSV to write")
    ap.add_argument("--steps", type=int, default=600)
    ap.add_argument("--batch", type=int, default=32)
    ap.add_argument("--lr", type=float, default=1e-3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=0, help="DataLoader worker processes")
    ap.add_argument("--per-env", action="store_true",
                    help="draw batch/E samples per environment (dgkit.torch.EnvironmentBatchSampler)")
    ap.add_argument("--log-every", type=int, default=100)
    args = ap.parse_args()

    torch.set_num_threads(2)
    torch.manual_seed(args.seed)
    train_set = dgkit.torch.TrajectoryDataset(args.dataset)
    for w in train_set.warnings:
        print("warning:", w)
    print(f"{len(train_set)} training samples, environments {train_set.envs}")
    model = Predictor()
    train(model, train_set, args)

    preds = predict(model, args.test, args.batch)
    dgkit.write_predictions(args.out, preds)
    print(f"wrote {len(preds['t'])} predicted points to {args.out}")
    print(f"\n{'method':<10} {'ADE (m)':>8} {'95 % CI':>15} {'FDE (m)':>8} {'scored':>7}   on {args.test}")
    for name, source in (("minimal", args.out), ("cv", "cv")):
        r = dgkit.evaluate(args.test, source, bootstrap=500)  # percentile bootstrap over frames
        lo, hi = r["ci95"]["ade"]
        print(f"{name:<10} {r['ade']:8.3f} {f'[{lo:.3f}, {hi:.3f}]':>15} {r['fde']:8.3f} {r['scored']:7d}")


if __name__ == "__main__":
    main()
