#!/usr/bin/python3
"""Builds samples/nuscenes/: a synthetic nuScenes DATAROOT that dgconvert nuscenes reads.

Made by this script, in the layout and field names of nuscenes-devkit's docs/schema_nuscenes.md:
v1.0-mini/{log,scene,sample,sample_data,ego_pose,calibrated_sensor,sensor}.json (JSON arrays of
records, tokens 32 hex digits), samples/CAM_FRONT/*.jpg (key frames) and sweeps/CAM_FRONT/*.jpg.
Three scenes of 4 s in three logs (locations):
  scene-0001  boston-seaport         a left curve at 8 m/s
  scene-0002  singapore-onenorth     a straight drive at 6 m/s with a gentle weave
  scene-0003  singapore-queenstown   the left curve of scene-0001 in its own map
Each scene: key frames (sample) at 2 Hz, CAM_FRONT at ~12 Hz (key frames and sweeps; timestamps
in microseconds with a few ms of jitter, as the real camera's), one LIDAR_TOP sample_data per key
frame (not read), one ego_pose per sample_data at its timestamp (map frame: x east, y north,
metres; z 0; rotation w, x, y, z), a CAM_FRONT and a LIDAR_TOP calibrated_sensor per log (the
lidar's camera_intrinsic empty, as in the real tables). Images 320x180 (nuScenes: 1600x900), the
intrinsic scaled to that size.
Deterministic: re-running gives identical files.

Usage: /usr/bin/python3 samples/nuscenes/make_sample.py
"""
import hashlib
import json
import math
import os

import cv2
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
VERSION, W, H = "v1.0-mini", 320, 180
K = [[1266.417203046554 * 0.2, 0.0, (816.2670197447984 + 0.5) * 0.2 - 0.5],
     [0.0, 1266.417203046554 * 0.2, (491.50706579294757 + 0.5) * 0.2 - 0.5], [0.0, 0.0, 1.0]]
CAM_T = [1.70079118954, 0.0159456324149, 1.51095763913]
CAM_Q = [0.4998015430569128, -0.5030316162024876, 0.4997798114386805, -0.49737083824542755]


def token(*parts):
    return hashlib.md5("/".join(str(p) for p in parts).encode()).hexdigest()


def curve(t):  # boston-seaport: left curve, radius 80 m, 8 m/s
    r, v = 80.0, 8.0
    a = v * t / r
    return 600.0 + r * math.sin(a), 1600.0 + r * (1 - math.cos(a)), a


def weave(t):  # singapore-onenorth: north-east at 6 m/s with a 0.4 m weave
    h = math.radians(40.0)
    s, d = 6.0 * t, 0.4 * math.sin(2 * math.pi * t / 1.5)
    x, y = 300.0 + s * math.cos(h) - d * math.sin(h), 900.0 + s * math.sin(h) + d * math.cos(h)
    dd = 0.4 * 2 * math.pi / 1.5 * math.cos(2 * math.pi * t / 1.5)
    return x, y, h + math.atan2(dd, 6.0)


SCENES = [("scene-0001", "boston-seaport", "n008-2018-08-01-15-16-36-0400", 1533151603512404, curve),
          ("scene-0002", "singapore-onenorth", "n015-2018-07-24-11-22-45+0800", 1532402927612460, weave),
          ("scene-0003", "singapore-queenstown", "n015-2018-08-02-17-16-37+0800", 1533201470412460, curve)]


def quat_z(yaw):
    return [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]


def render(i, tint):
    img = np.empty((H, W, 3), np.uint8)
    img[: H // 2] = tint
    img[H // 2:] = (70, 70, 70)
    cv2.line(img, (W // 2 + (i * 7) % 40 - 20, H // 2), (W // 2, H - 1), (230, 230, 230), 3)
    return img


def link(rows):
    for k, r in enumerate(rows):
        r["prev"] = rows[k - 1]["token"] if k > 0 else ""
        r["next"] = rows[k + 1]["token"] if k + 1 < len(rows) else ""


def build_scene(tables, name, location, logname, t0, path):
    log_tok = token("log", name)
    tables["log"].append({"token": log_tok, "logfile": logname, "vehicle": logname[:4],
                          "date_captured": logname[5:15], "location": location})
    cam_cs, lid_cs = token("cs", name, "cam"), token("cs", name, "lidar")
    tables["calibrated_sensor"] += [
        {"token": cam_cs, "sensor_token": token("sensor", "CAM_FRONT"), "translation": CAM_T, "rotation": CAM_Q,
         "camera_intrinsic": K},
        {"token": lid_cs, "sensor_token": token("sensor", "LIDAR_TOP"), "translation": [0.985, 0.0, 1.84],
         "rotation": [0.7068, -0.0128, 0.0109, -0.7071], "camera_intrinsic": []}]
    samples = [{"token": token("sample", name, k), "timestamp": t0 + k * 500000, "scene_token": token("scene", name)}
               for k in range(9)]  # 4 s at 2 Hz
    link(samples)
    cams, lidars = [], []
    for j in range(49):  # 12 Hz: key frame every 6th image
        key = j % 6 == 0
        ts = samples[j // 6]["timestamp"] if key else t0 + round(j * 500000 / 6) + (j * 3797) % 7000 - 3500
        owner = samples[j // 6] if key else samples[min(j // 6 + 1, 8)]  # the sample that follows
        fname = "%s__CAM_FRONT__%d.jpg" % (logname, ts)
        folder = "samples" if key else "sweeps"
        sd = {"token": token("sd", name, "cam", j), "sample_token": owner["token"], "ego_pose_token": token("ep", name, "cam", j),
              "calibrated_sensor_token": cam_cs, "timestamp": ts, "fileformat": "jpg", "is_key_frame": key,
              "height": H, "width": W, "filename": "%s/CAM_FRONT/%s" % (folder, fname)}
        cams.append(sd)
        x, y, yaw = path((ts - t0) * 1e-6)
        tables["ego_pose"].append({"token": sd["ego_pose_token"], "timestamp": ts, "rotation": quat_z(yaw),
                                   "translation": [x, y, 0.0]})
        os.makedirs(os.path.join(HERE, folder, "CAM_FRONT"), exist_ok=True)
        cv2.imwrite(os.path.join(HERE, sd["filename"]), render(j, {"scene-0001": (200, 160, 110), "scene-0002": (160, 160, 160)}.get(name, (120, 140, 170))),
                    [cv2.IMWRITE_JPEG_QUALITY, 60])
    for k, s in enumerate(samples):
        x, y, yaw = path((s["timestamp"] - t0) * 1e-6)
        sd = {"token": token("sd", name, "lidar", k), "sample_token": s["token"], "ego_pose_token": token("ep", name, "lidar", k),
              "calibrated_sensor_token": lid_cs, "timestamp": s["timestamp"] + 1500, "fileformat": "pcd",
              "is_key_frame": True, "height": 0, "width": 0,
              "filename": "samples/LIDAR_TOP/%s__LIDAR_TOP__%d.pcd.bin" % (logname, s["timestamp"] + 1500)}
        lidars.append(sd)
        tables["ego_pose"].append({"token": sd["ego_pose_token"], "timestamp": sd["timestamp"], "rotation": quat_z(yaw),
                                   "translation": [x, y, 0.0]})
    link(cams)
    link(lidars)
    tables["sample"] += samples
    tables["sample_data"] += cams + lidars
    tables["scene"].append({"token": token("scene", name), "log_token": log_tok, "nbr_samples": len(samples),
                            "first_sample_token": samples[0]["token"], "last_sample_token": samples[-1]["token"],
                            "name": name, "description": "synthetic, dgkit samples/nuscenes"})


def main():
    tables = {k: [] for k in ("log", "scene", "sample", "sample_data", "ego_pose", "calibrated_sensor", "sensor")}
    tables["sensor"] = [{"token": token("sensor", "CAM_FRONT"), "channel": "CAM_FRONT", "modality": "camera"},
                        {"token": token("sensor", "LIDAR_TOP"), "channel": "LIDAR_TOP", "modality": "lidar"}]
    for s in SCENES:
        build_scene(tables, *s)
    os.makedirs(os.path.join(HERE, VERSION), exist_ok=True)
    for k, rows in tables.items():
        with open(os.path.join(HERE, VERSION, k + ".json"), "w") as f:
            json.dump(rows, f, indent=0)


if __name__ == "__main__":
    main()
