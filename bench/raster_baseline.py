#!/usr/bin/python3
"""The Python-tools baseline of bench_raster (docs/dgraster.md#speed).

Draws the same crops the way l5kit's SemanticRasterizer and trajdata's map rasteriser do:
the bounding boxes of all map polylines are kept in one NumPy array and culled against the
ego window with one vectorised test (l5kit's elements_within_bounds), each visible polyline
is transformed to pixels with a 3x3 raster-from-world matrix, and cv2.polylines draws it
anti-aliased with sub-pixel shift, one layer for roads and one for the route.

  raster_baseline.py DIR   (files written by bench_raster) -> JSON on stdout
"""
import json
import os
import sys
import time

import cv2
import numpy as np

SHIFT = 4


def lround(a):
    """C's lround (halves away from zero), which the C++ transcription uses."""
    return (np.sign(a) * np.floor(np.abs(a) + 0.5)).astype(np.int64)


def main(d):
    meta = json.load(open(f"{d}/meta.json"))
    pts = np.fromfile(f"{d}/poly_pts.f64").reshape(-1, 2)
    off = np.fromfile(f"{d}/poly_off.i64", dtype=np.int64)
    widths = np.fromfile(f"{d}/poly_w.f64")
    poses = np.fromfile(f"{d}/poses.f64").reshape(-1, 3)
    rpts = np.fromfile(f"{d}/route_pts.f64").reshape(-1, 2)
    roff = np.fromfile(f"{d}/route_off.i64", dtype=np.int64)
    w, h, res = meta["width"], meta["height"], meta["resolution"]
    eu, ev, radius = meta["ego_u"], meta["ego_v"], meta["radius"]
    route_th = max(1, int(lround(np.array(meta["route_width_m"] / res))))
    polys = [pts[off[i]:off[i + 1]] for i in range(len(widths))]
    bounds = np.stack([np.array([p[:, 0].min(), p[:, 1].min(), p[:, 0].max(), p[:, 1].max()]) for p in polys])
    thick = np.maximum(1, lround(widths / res))
    routes = [rpts[roff[i]:roff[i + 1]] for i in range(len(poses))]

    def crop(i):
        x, y, yaw = poses[i]
        road = np.zeros((h, w), np.uint8)
        rt = np.zeros((h, w), np.uint8)
        c, s = np.cos(yaw), np.sin(yaw)
        scale = (1 << SHIFT)
        # raster_from_world: rotate into the ego frame, metres to pixels (v down), ego offset.
        m = np.array([[c / res, s / res, 0.0], [s / res, -c / res, 0.0], [0.0, 0.0, 1.0]])
        m[:2, 2] = -m[:2, :2] @ np.array([x, y]) + np.array([eu * w, ev * h])
        m[:2] *= scale
        visible = np.nonzero((bounds[:, 2] >= x - radius) & (bounds[:, 0] <= x + radius) &
                             (bounds[:, 3] >= y - radius) & (bounds[:, 1] <= y + radius))[0]
        for k in visible:
            p = polys[k] @ m[:2, :2].T + m[:2, 2]
            cv2.polylines(road, [lround(p).astype(np.int32)], False, 255, int(thick[k]), cv2.LINE_AA, SHIFT)
        r = routes[i]
        if len(r) >= 2:
            p = r @ m[:2, :2].T + m[:2, 2]
            cv2.polylines(rt, [lround(p).astype(np.int32)], False, 255, route_th, cv2.LINE_AA, SHIFT)
        return road, rt

    checksum = 0
    for i in range(len(poses)):
        road, rt = crop(i)
        checksum += int(road.sum(dtype=np.int64)) + int(rt.sum(dtype=np.int64))
    best = float("inf")
    for _ in range(meta["repeat"]):
        t0 = time.perf_counter()
        for i in range(len(poses)):
            crop(i)
        best = min(best, (time.perf_counter() - t0) * 1e3 / len(poses))
    # What a Python batch tool does per frame: draw, then cv2.imwrite the crop (road, an empty
    # edge layer and the route as the three channels, as dgraster's files hold them).
    out_dir = f"{d}/png"
    os.makedirs(out_dir, exist_ok=True)
    empty = np.zeros((h, w), np.uint8)
    best_written = float("inf")
    for _ in range(meta["repeat"]):
        t0 = time.perf_counter()
        for i in range(len(poses)):
            road, rt = crop(i)
            cv2.imwrite(f"{out_dir}/{i:06d}.png", cv2.merge([rt, empty, road]))
        best_written = min(best_written, (time.perf_counter() - t0) * 1e3 / len(poses))
    json.dump({"ms_per_crop": best, "ms_per_crop_written": best_written, "checksum": checksum, "cv2": cv2.__version__,
               "numpy": np.__version__, "threads": cv2.getNumThreads()}, sys.stdout)


if __name__ == "__main__":
    cv2.setNumThreads(1)
    main(sys.argv[1])
