#!/usr/bin/env python3
"""How much of the future do the vehicle's own past motion and no image predict?

An independent check of the inputs dgtrain's `kinematics "history"` gives the encoder, computed
from frames.csv with NumPy and a small PyTorch MLP (no dgkit code): for every frame with 2 s of
past and a complete 3 s future (16 points every 0.1875 s, the 16 Hz RobotCar rate), fit an MLP
from past speeds and heading changes to the future in the ego frame on the first 80 % of each
training sequence, and score ADE on the last 20 % and on a test dataset, beside x = v·t (CV) and
constant acceleration (CA, the last 0.5 s, braking to rest).

    samples/python/motion_probe.py TRAIN/frames.csv TEST/frames.csv

docs/experiment.md (2026-12-21, evening) reports what it printed. Frames must be at 16 Hz.
"""
import sys

import numpy as np
import pandas as pd
import torch

HISTORY = 32  # frames of past kept per sample (2 s at 16 Hz)
K = 16        # future points, every 3 frames


def sequences(path):
    df = pd.read_csv(path)
    return [g.sort_values("t_ns") for _, g in df.groupby("sequence", sort=False)]


def samples(g):
    """Features (past speeds at lags 0..HISTORY, heading changes at lags 0..HISTORY), the ego-frame
    future [K, 2], and the CV and CA predictions of every usable frame of one sequence."""
    x, y, v = g.x.values, g.y.values, g.speed.values
    yaw = np.unwrap(g.yaw.values)
    t = 3 * np.arange(1, K + 1) / 16.0
    feats, fut, cv, ca = [], [], [], []
    for i in range(HISTORY, len(g) - 3 * K):
        c, s = np.cos(yaw[i]), np.sin(yaw[i])
        idx = i + 3 * np.arange(1, K + 1)
        dx, dy = x[idx] - x[i], y[idx] - y[i]
        fut.append(np.stack([c * dx + s * dy, -s * dx + c * dy], 1))
        lags = np.arange(HISTORY + 1)
        feats.append(np.concatenate([v[i - lags], 10.0 * (yaw[i] - yaw[i - lags])]))
        a = (v[i] - v[i - 8]) / 0.5
        tt = np.minimum(t, v[i] / -a) if a < 0 else t
        ca.append(np.stack([v[i] * tt + 0.5 * a * tt * tt, 0 * t], 1))
        cv.append(np.stack([v[i] * t, 0 * t], 1))
    return [np.array(a) for a in (feats, fut, cv, ca)]


def ade(pred, truth):
    return float(np.linalg.norm(pred - truth, axis=2).mean())


def fit_and_score(cols, train, tests, epochs=60, seed=0):
    torch.manual_seed(seed)
    xs = torch.tensor(train[0][:, cols], dtype=torch.float32)
    ys = torch.tensor(train[1].reshape(len(train[1]), -1), dtype=torch.float32)
    mu, sd = xs.mean(0), xs.std(0) + 1e-3
    net = torch.nn.Sequential(torch.nn.Linear(len(cols), 128), torch.nn.ReLU(), torch.nn.Linear(128, 128),
                              torch.nn.ReLU(), torch.nn.Linear(128, 2 * K))
    opt = torch.optim.Adam(net.parameters(), 1e-3, weight_decay=1e-4)
    for _ in range(epochs):
        perm = torch.randperm(len(xs))
        for b in range(0, len(xs), 64):
            j = perm[b:b + 64]
            loss = (net((xs[j] - mu) / sd) - ys[j]).view(-1, K, 2).norm(dim=2).mean()  # ADE
            opt.zero_grad()
            loss.backward()
            opt.step()
    with torch.no_grad():
        return [ade(net((torch.tensor(f[:, cols], dtype=torch.float32) - mu) / sd).view(-1, K, 2).numpy(), y)
                for f, y, _, _ in tests]


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    torch.set_num_threads(1)
    fit, val = [[] for _ in range(4)], [[] for _ in range(4)]
    for g in sequences(sys.argv[1]):
        parts = samples(g)
        cut = int(0.8 * len(parts[0]))
        for k, a in enumerate(parts):
            fit[k].append(a[:cut])
            val[k].append(a[cut:])
    fit = [np.concatenate(a) for a in fit]
    val = [np.concatenate(a) for a in val]
    test = [np.concatenate(a) for a in zip(*(samples(g) for g in sequences(sys.argv[2])))]
    print(f"frames: fit {len(fit[0])}, validation {len(val[0])}, test {len(test[0])}")
    cvs = [ade(d[2], d[1]) for d in (val, test)]
    print("CV          validation %.3f  test %.3f" % tuple(cvs))
    print("CA          validation %.3f  test %.3f" % (ade(val[3], val[1]), ade(test[3], test[1])))
    speeds = list(range(HISTORY + 1))
    turns = list(range(HISTORY + 1, 2 * HISTORY + 2))
    probes = {"v, v(t-0.5 s)": [0, 8],
              "speeds 1 s": speeds[:17:2],
              "speeds + heading changes 1 s": speeds[:17:2] + turns[2:17:2],
              "speeds + heading changes 2 s": speeds[::2] + turns[2::2]}
    for name, cols in probes.items():
        got = fit_and_score(cols, fit, [val, test])
        print("%-30s validation %.3f (%.2f x CV)  test %.3f (%.2f x CV)" %
              (name, got[0], got[0] / cvs[0], got[1], got[1] / cvs[1]))


if __name__ == "__main__":
    main()
