#!/usr/bin/python3
"""Compares the poses of two datasets at the times they share (e.g. one drive converted by two
readers): prints "N common times, position max D m, yaw max Y rad" (D, Y in %.1e).

  same_poses.py A/frames.csv B/frames.csv
"""
import csv
import math
import sys


def rows(path):
    return {int(r["t_ns"]): r for r in csv.DictReader(open(path))}


a, b = rows(sys.argv[1]), rows(sys.argv[2])
common = sorted(set(a) & set(b))
dp = max(math.hypot(float(a[t]["x"]) - float(b[t]["x"]), float(a[t]["y"]) - float(b[t]["y"])) for t in common)
dy = max(abs(math.remainder(float(a[t]["yaw"]) - float(b[t]["yaw"]), 2 * math.pi)) for t in common)
print("%d common times, position max %.1e m, yaw max %.1e rad" % (len(common), dp, dy))
