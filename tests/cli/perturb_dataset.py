#!/usr/bin/python3
"""Moves every pose of a dgkit dataset by a known rigid 2-D transform, for the dgalign map tests:
x, y rotated by DEG degrees about the poses' centroid, then offset by (DX, DY) metres; yaw and the
velocity turned by DEG. lat/lon/alt are left as they were (dgalign map reads x, y, z and yaw).
Rewrites frames.csv and its size and SHA-256 in dataset.json, so the dataset stays valid.

Usage: perturb_dataset.py DATASET DEG DX DY"""
import hashlib
import json
import math
import sys


def main():
    root, deg, dx, dy = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
    lines = open(root + "/frames.csv").read().split("\n")
    head = lines[0].split(",")
    col = {n: i for i, n in enumerate(head)}
    rows = [l.split(",") for l in lines[1:] if l]
    cx = sum(float(r[col["x"]]) for r in rows) / len(rows)
    cy = sum(float(r[col["y"]]) for r in rows) / len(rows)
    a = math.radians(deg)
    c, s = math.cos(a), math.sin(a)
    for r in rows:
        x, y = float(r[col["x"]]) - cx, float(r[col["y"]]) - cy
        r[col["x"]] = repr(c * x - s * y + cx + dx)
        r[col["y"]] = repr(s * x + c * y + cy + dy)
        vx, vy = float(r[col["vx"]]), float(r[col["vy"]])
        r[col["vx"]] = repr(c * vx - s * vy)
        r[col["vy"]] = repr(s * vx + c * vy)
        r[col["yaw"]] = repr(math.atan2(math.sin(float(r[col["yaw"]]) + a), math.cos(float(r[col["yaw"]]) + a)))
    body = ",".join(head) + "\n" + "".join(",".join(r) + "\n" for r in rows)
    open(root + "/frames.csv", "w").write(body)
    m = json.load(open(root + "/dataset.json"))
    m["files"]["frames.csv"] = {"bytes": len(body.encode()), "sha256": hashlib.sha256(body.encode()).hexdigest()}
    open(root + "/dataset.json", "w").write(json.dumps(m, indent=2) + "\n")


main()
