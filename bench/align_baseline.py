#!/usr/bin/python3
"""NumPy Umeyama SE(3) baseline for bench_align: the same least-squares rotation + translation
(centroids, 3x3 cross-covariance, SVD, reflection fix; Umeyama 1991, as Eigen::umeyama), on the
positions bench_align wrote. Times the compute only, best of 5; prints JSON.

Usage: align_baseline.py DIR   (ref.f64 and est.f64: N x 3 float64)"""
import json
import sys
import time

import numpy as np


def umeyama(src, dst):
    mu_s, mu_d = src.mean(0), dst.mean(0)
    a, b = src - mu_s, dst - mu_d
    cov = b.T @ a / len(src)
    u, _, vt = np.linalg.svd(cov)
    s = np.eye(3)
    if np.linalg.det(u) * np.linalg.det(vt) < 0:
        s[2, 2] = -1
    r = u @ s @ vt
    return r, mu_d - r @ mu_s


def main():
    d = sys.argv[1]
    ref = np.fromfile(d + "/ref.f64", dtype=np.float64).reshape(-1, 3)
    est = np.fromfile(d + "/est.f64", dtype=np.float64).reshape(-1, 3)
    best = None
    for _ in range(5):
        start = time.perf_counter()
        r, t = umeyama(est, ref)
        ms = (time.perf_counter() - start) * 1e3
        best = ms if best is None else min(best, ms)
    print(json.dumps({"ms": best, "R": r.tolist(), "t": t.tolist(), "n": len(ref)}))


main()
