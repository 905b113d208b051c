#!/usr/bin/python3
"""Checks a dataset converted from samples/comma2k19 against the truth the sample script wrote
(expected.csv beside each segment: camera lat/lon/alt, vehicle heading and speed), and each stored
image's frame-number band (six blocks, bit b of the video frame number) against its frame index.

  comma2k19_check.py DATASET SAMPLE_DIR
Prints "N sequences, M frames: poses, headings and video frames match"; exits 1 on a mismatch.
"""
import csv
import glob
import json
import math
import os
import sys

import cv2
import numpy as np


def fail(msg):
    print("comma2k19_check: " + msg)
    sys.exit(1)


def enu_axes(lat, lon):
    """Columns: east, north, up in ECEF."""
    phi, lam = math.radians(lat), math.radians(lon)
    return np.array([[-math.sin(lam), math.cos(lam), 0.0],
                     [-math.sin(phi) * math.cos(lam), -math.sin(phi) * math.sin(lam), math.cos(phi)],
                     [math.cos(phi) * math.cos(lam), math.cos(phi) * math.sin(lam), math.sin(phi)]]).T


def rz(a):
    return np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])


def ry(a):
    return np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])


def rx(a):
    return np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])


def band_number(png):
    img = cv2.imread(png, cv2.IMREAD_GRAYSCALE)
    h, w = img.shape
    rows = img[: max(1, h * 12 // 128)]  # the top 16 of 128 rows, a margin left
    n = 0
    for b in range(6):
        block = rows[:, b * w // 6 + w // 48:(b + 1) * w // 6 - w // 48]
        n |= (block.mean() > 128) << b
    return n


def main():
    ds, sample = sys.argv[1], sys.argv[2]
    with open(os.path.join(ds, "frames.csv")) as f:
        frames = list(csv.DictReader(f))
    truth = {}
    for path in glob.glob(os.path.join(sample, "Chunk_*", "*", "*", "expected.csv")):
        seg = os.path.dirname(path)
        route = os.path.basename(os.path.dirname(seg))
        name = route[:16] + "_" + route[17:] + "_" + os.path.basename(seg)
        with open(path) as f:
            truth[name] = {int(r["index"]): r for r in csv.DictReader(f)}
    with open(os.path.join(ds, "dataset.json")) as f:
        origin = json.load(f)["frame"]["origin"]
    to_origin = enu_axes(origin["lat"], origin["lon"]).T  # origin ENU from ECEF
    seqs = set()
    for fr in frames:
        seq, i = fr["sequence"], int(fr["index"])
        seqs.add(seq)
        if seq not in truth or i not in truth[seq]:
            fail("no truth for %s frame %d" % (seq, i))
        t = truth[seq][i]
        lat, lon, alt = float(fr["lat"]), float(fr["lon"]), float(fr["alt"])
        if abs(lat - float(t["lat"])) > 1e-8 or abs(lon - float(t["lon"])) > 1e-8 or abs(alt - float(t["alt"])) > 1e-3:
            fail("%s frame %d: position %.9f %.9f %.4f, expected %s %s %s" % (seq, i, lat, lon, alt, t["lat"], t["lon"], t["alt"]))
        # the level vehicle at its heading in its own ENU axes, turned into the origin's
        truth_r = to_origin @ enu_axes(lat, lon) @ rz(math.radians(float(t["yaw_deg"])))
        got = rz(float(fr["yaw"])) @ ry(float(fr["pitch"])) @ rx(float(fr["roll"]))
        rel = truth_r.T @ got
        angle = math.acos(max(-1.0, min(1.0, (np.trace(rel) - 1) / 2)))
        fwd_t, fwd_g = truth_r[:, 0], got[:, 0]
        dyaw = math.atan2(fwd_t[0] * fwd_g[1] - fwd_t[1] * fwd_g[0], fwd_t[0] * fwd_g[0] + fwd_t[1] * fwd_g[1])
        # (velocity gives the mount's yaw and pitch; its roll about the travel direction stays the
        # camera's: 1.5 x 2 degrees of mount leave 0.9 mrad)
        if abs(dyaw) > 1e-5 or angle > 1.5e-3:
            fail("%s frame %d: attitude off by %.2e rad (heading %.2e rad)" % (seq, i, angle, dyaw))
        if abs(float(fr["speed"]) - float(t["speed"])) > 1e-6:
            fail("%s frame %d: speed %s, expected %s" % (seq, i, fr["speed"], t["speed"]))
        n = band_number(os.path.join(ds, fr["image"]))
        if n != i:
            fail("%s frame %d: its image shows video frame %d" % (seq, i, n))
    print("%d sequences, %d frames: poses, headings and video frames match" % (len(seqs), len(frames)))


if __name__ == "__main__":
    main()
