#!/usr/bin/python3
"""NumPy ADE/FDE baseline for bench_eval: the same ground-truth futures (linear interpolation of
positions at t + k*horizon/points, ego frame of the current pose, samples whose last point is past
the sequence end skipped) and the same ADE/FDE, vectorised per sequence. Times the compute only.

Usage: eval_baseline.py DIR   (files written by bench_eval)"""
import json
import sys
import time

import numpy as np


def main():
    d = sys.argv[1]
    meta = json.load(open(d + "/meta.json"))
    S, F, P, H = meta["sequences"], meta["frames"], meta["points"], meta["horizon"]
    load = lambda n, shape: np.fromfile(d + "/" + n + ".f64", dtype=np.float64).reshape(shape)
    t, x, y, yaw = (load(n, (S, F)) for n in ("t", "x", "y", "yaw"))
    pred = load("pred", (S, F, P, 2))
    q = H * np.arange(1, P + 1) / P
    best = None
    for _ in range(3):
        start = time.perf_counter()
        ade_sum = fde_sum = 0.0
        n = 0
        for s in range(S):
            tt = t[s]
            T = tt[:, None] + q[None, :]
            valid = T <= tt[-1] + 1e-9
            dx = np.interp(T, tt, x[s]) - x[s][:, None]
            dy = np.interp(T, tt, y[s]) - y[s][:, None]
            c = np.cos(yaw[s])[:, None]
            sn = np.sin(yaw[s])[:, None]
            ex = c * dx + sn * dy
            ey = -sn * dx + c * dy
            err = np.hypot(pred[s, :, :, 0] - ex, pred[s, :, :, 1] - ey)
            ok = valid[:, -1]
            ade = (err * valid).sum(1) / np.maximum(valid.sum(1), 1)
            ade_sum += ade[ok].sum()
            fde_sum += err[ok, -1].sum()
            n += int(ok.sum())
        elapsed = time.perf_counter() - start
        best = elapsed if best is None else min(best, elapsed)
    print(json.dumps({"points_per_s": S * F * P / best, "seconds": best, "ade": ade_sum / n,
                      "fde": fde_sum / n, "scored": n}))


if __name__ == "__main__":
    main()
