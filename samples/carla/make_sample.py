#!/usr/bin/python3
"""Builds samples/carla/: a synthetic CARLA drive in both layouts dgconvert carla reads.

Made by this script (no simulator involved): a 5 s drive at 20 Hz in Town01 world coordinates
(left-handed: x forward, y right, z up; yaw clockwise), a gentle right turn at 7 m/s.
  Town01_route0/measurements/NNNN.json[.gz]  carla_garage-style measurements (ego_matrix as
                                             carla.Transform.get_matrix(), speed, steer, ...);
                                             odd frames gzip-compressed
  Town01_route0/rgb/NNNN.png                 flat-shaded 320x160 renderings
  recorder/Town01_run.log                    the same drive as a CARLA recorder file (header,
                                             FrameStart, EventAdd with role_name=hero, Position
                                             in cm/degrees, FrameCounter, FrameEnd packets)
  recorder/images/NNNNNN.png                 the images, numbered by recorder frame
Deterministic: re-running gives identical files (gzip mtime fixed at 0).

Usage: /usr/bin/python3 samples/carla/make_sample.py
"""
import gzip
import json
import math
import os
import struct

import cv2
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
N, FPS, FRAME0 = 100, 20.0, 4000


def pose(t):
    """CARLA world pose: location (m), rotation (roll, pitch, yaw) in degrees."""
    v, r = 7.0, 120.0
    a = v * t / r  # turning right = yaw increasing (clockwise) in CARLA
    x, y = 150.0 + r * math.sin(a), 55.0 + r * (1 - math.cos(a))
    return (x, y, 0.2), (0.0, 0.0, math.degrees(a))


def matrix(loc, rot):
    r, p, y = (math.radians(v) for v in rot)
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return [[cp * cy, cy * sp * sr - sy * cr, -cy * sp * cr - sy * sr, loc[0]],
            [cp * sy, sy * sp * sr + cy * cr, -sy * sp * cr + cy * sr, loc[1]],
            [sp, -cp * sr, cp * cr, loc[2]], [0.0, 0.0, 0.0, 1.0]]


def render(i, w=320, h=160):
    img = np.empty((h, w, 3), np.uint8)
    img[: h // 2] = (200, 170, 120)
    img[h // 2:] = (60, 100, 60)
    cv2.fillConvexPoly(img, np.array([[w // 2 - 10 + i % 20, h // 2], [w // 2 + 10 + i % 20, h // 2],
                                      [w - 20, h - 1], [20, h - 1]], np.int32), (80, 80, 80))
    return img


def fstring(s):
    b = s.encode()
    return struct.pack("<H", len(b)) + b


def packet(pid, payload):
    return struct.pack("<BI", pid, len(payload)) + payload


def main():
    route = os.path.join(HERE, "Town01_route0")
    os.makedirs(os.path.join(route, "measurements"), exist_ok=True)
    os.makedirs(os.path.join(route, "rgb"), exist_ok=True)
    rec_images = os.path.join(HERE, "recorder", "images")
    os.makedirs(rec_images, exist_ok=True)
    log = struct.pack("<H", 1) + fstring("CARLA_RECORDER") + struct.pack("<q", 1700000000) + \
        fstring("/Game/Carla/Maps/Town01")
    for i in range(N):
        t = i / FPS
        loc, rot = pose(t)
        m = {"x": loc[0], "y": loc[1], "theta": math.radians(rot[2]) + math.pi / 2, "speed": 7.0,
             "ego_matrix": matrix(loc, rot), "steer": 0.05, "throttle": 0.4, "brake": 0.0, "command": 4}
        text = json.dumps(m, sort_keys=True)
        name = os.path.join(route, "measurements", "%04d.json" % i)
        if i % 2:
            with open(name + ".gz", "wb") as f:
                f.write(gzip.compress(text.encode(), mtime=0))
        else:
            with open(name, "w") as f:
                f.write(text)
        img = render(i)
        cv2.imwrite(os.path.join(route, "rgb", "%04d.png" % i), img)
        cv2.imwrite(os.path.join(rec_images, "%06d.png" % (FRAME0 + i)), img)
        log += packet(0, struct.pack("<Qdd", FRAME0 + i, 1 / FPS, 100.0 + t))
        if i == 0:
            ev = struct.pack("<H", 1) + struct.pack("<IB6fI", 24, 1, 0, 0, 0, 0, 0, 0, 124) + \
                fstring("vehicle.lincoln.mkz_2017") + struct.pack("<H", 1) + b"\x05" + fstring("role_name") + \
                fstring("hero")
            log += packet(2, ev)
        log += packet(15, struct.pack("<Q", i))
        log += packet(6, struct.pack("<H", 1) + struct.pack("<I6f", 24, loc[0] * 100, loc[1] * 100,
                                                            loc[2] * 100, *rot))
        log += packet(1, b"")
    with open(os.path.join(HERE, "recorder", "Town01_run.log"), "wb") as f:
        f.write(log)


if __name__ == "__main__":
    main()
