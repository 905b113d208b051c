#!/usr/bin/python3
"""Builds samples/kitti/ from the real OXTS packets of KITTI tracking sequence 0000.

Real: the 154 OXTS packets (one per file, unchanged values) and the camera calibration
values (P_rect, R_rect from the real 2011-09-26 tracking calibration, rewritten in the raw
calib_cam_to_cam.txt layout). Made by this script: the timestamps (10 Hz with a fixed
pseudo-random jitter of +-2 ms, since the tracking release ships none) and the camera
images (flat-shaded synthetic renderings of the road ahead, drawn from the real future
path; not KITTI photographs). Deterministic: re-running gives identical files.

Usage: /usr/bin/python3 samples/kitti/make_sample.py ../shared/data/kitti
"""
import math
import os
import sys

import cv2
import numpy as np

DATE = "2011_09_26"
DRIVE = DATE + "_drive_0000_sync"
T0_NS = (((15243 * 24 + 11) * 60 + 2) * 60 + 25) * 10**9 + 964389445  # 2011-09-26 11:02:25.964389445


def stamp(ns):
    s, frac = divmod(ns, 10**9)
    d, s = divmod(s, 86400)
    h, s = divmod(s, 3600)
    m, s = divmod(s, 60)
    # days since epoch -> date (2011-09-26 is day 15243)
    assert d == 15243
    return "2011-09-26 %02d:%02d:%02d.%09d" % (h, m, s, frac)


def enu(lat, lon, alt, lat0, lon0, alt0):
    # Small-area approximation, only for drawing pictures (dgkit itself uses GeographicLib).
    r = 6378137.0
    x = math.radians(lon - lon0) * r * math.cos(math.radians(lat0))
    y = math.radians(lat - lat0) * r
    return x, y, alt - alt0


def render(i, poses, P, w=1242, h=375):
    img = np.empty((h, w, 3), np.uint8)
    horizon = int(P[1][2])
    img[:horizon] = (235, 206, 160)  # sky (BGR)
    img[horizon:] = (70, 110, 80)    # grass
    x0, y0, z0, yaw0 = poses[i]
    c, s = math.cos(yaw0), math.sin(yaw0)
    fx, cx, fy, cy = P[0][0], P[0][2], P[1][1], P[1][2]
    cam_h = 1.65

    def project(px, py):
        dx, dy = px - x0, py - y0
        fwd = c * dx + s * dy
        left = -s * dx + c * dy
        if fwd < 1.0:
            return None
        return (cx - fx * left / fwd, cy + fy * cam_h / fwd)

    left_edge, right_edge, centre = [], [], []
    for j in range(i, len(poses)):
        px, py, _, yaw = poses[j]
        nx, ny = -math.sin(yaw), math.cos(yaw)
        for lst, off in ((left_edge, 3.5), (right_edge, -3.5), (centre, 0.0)):
            p = project(px + off * nx, py + off * ny)
            if p:
                lst.append(p)
    # extend straight ahead past the logged path so the road reaches the horizon
    px, py, _, yaw = poses[-1]
    for k in range(1, 40):
        qx, qy = px + 5 * k * math.cos(yaw), py + 5 * k * math.sin(yaw)
        nx, ny = -math.sin(yaw), math.cos(yaw)
        for lst, off in ((left_edge, 3.5), (right_edge, -3.5), (centre, 0.0)):
            p = project(qx + off * nx, qy + off * ny)
            if p:
                lst.append(p)
    if len(left_edge) > 1 and len(right_edge) > 1:
        poly = np.array([(cx - fx * 3.5, h * 4)] + left_edge + right_edge[::-1] + [(cx + fx * 3.5, h * 4)],
                        np.float64)
        cv2.fillPoly(img, [np.round(poly * 16).astype(np.int32)], (90, 90, 90), cv2.LINE_AA, 4)
        pts = np.array(centre, np.float64)
        for k in range(0, len(pts) - 1, 2):
            a = tuple(np.round(pts[k] * 16).astype(int))
            b = tuple(np.round(pts[k + 1] * 16).astype(int))
            cv2.line(img, a, b, (240, 240, 240), 2, cv2.LINE_AA, 4)
    cv2.putText(img, "dgkit synthetic frame %03d (not a KITTI photograph)" % i, (10, 24),
                cv2.FONT_HERSHEY_SIMPLEX, 0.6, (40, 40, 40), 1, cv2.LINE_AA)
    return img


def main():
    src = sys.argv[1]
    here = os.path.dirname(os.path.abspath(__file__))
    drive = os.path.join(here, DATE, DRIVE)
    lines = [l.rstrip("\n") for l in open(os.path.join(src, "tracking_training_oxts_0000.txt"))]
    lines = [l for l in lines if l.strip()]
    rng = np.random.RandomState(20110926)
    jitter = rng.randint(-2000000, 2000001, size=len(lines))
    stamps = [T0_NS + 100000000 * i + int(jitter[i]) for i in range(len(lines))]
    for sub in ("oxts/data", "image_02/data"):
        os.makedirs(os.path.join(drive, sub), exist_ok=True)
    with open(os.path.join(drive, "oxts", "timestamps.txt"), "w") as f:
        f.writelines(stamp(t) + "\n" for t in stamps)
    with open(os.path.join(drive, "image_02", "timestamps.txt"), "w") as f:
        f.writelines(stamp(t) + "\n" for t in stamps)
    vals = [list(map(float, l.split())) for l in lines]
    for i, l in enumerate(lines):
        with open(os.path.join(drive, "oxts", "data", "%010d.txt" % i), "w") as f:
            f.write(l + "\n")  # the real packet, byte for byte (with its trailing space)
    lat0, lon0, alt0 = vals[0][0], vals[0][1], vals[0][2]
    poses = [enu(v[0], v[1], v[2], lat0, lon0, alt0) + (v[5],) for v in vals]

    calib = {}
    for l in open(os.path.join(src, "tracking_training_calib_0000.txt")):
        if ":" in l:
            k, v = l.split(":", 1)
            calib[k.strip()] = v.split()
        elif l.strip():
            k, *v = l.split()
            calib[k] = v
    with open(os.path.join(here, DATE, "calib_cam_to_cam.txt"), "w") as f:
        f.write("calib_time: 09-Jan-2012 13:57:47\n")
        f.write("corner_dist: 9.950000e-02\n")
        for c in range(4):
            f.write("S_rect_%02d: 1.242000e+03 3.750000e+02\n" % c)
            f.write("R_rect_%02d: %s\n" % (c, " ".join(calib["R_rect"])))
            f.write("P_rect_%02d: %s\n" % (c, " ".join(calib["P%d" % c])))
    P2 = np.array(list(map(float, calib["P2"]))).reshape(3, 4)
    for i in range(len(lines)):
        cv2.imwrite(os.path.join(drive, "image_02", "data", "%010d.png" % i), render(i, poses, P2),
                    [cv2.IMWRITE_PNG_COMPRESSION, 9])


if __name__ == "__main__":
    main()
