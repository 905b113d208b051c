#!/usr/bin/python3
"""Builds samples/comma2k19/: two short comma2k19 segments written from the dataset's public
description (commaai/comma2k19 README, utils/camera.py, openpilot common/transformations), not by
dgkit's reader.

  camera_intrinsics.txt        the 3x3 matrix as NumPy prints it, for these 256x128 frames
  Chunk_1/b0c9d2329ad1606b|2018-08-02--08-34-47/40/   the RAV4: 40 frames heading NNE
  Chunk_3/99c94dc769b5d96e_2018-05-01--08-13-53/12/   the Civic: 30 frames in a gentle left
                               curve; '_' for '|' as utils/unzip_msft_fs.py writes it
Each segment: video.hevc (raw HEVC elementary stream, 20 Hz, 256x128, through OpenCV's FFmpeg
writer and libx265); global_pose/frame_times (boot time, s), frame_gps_times ([week, tow]),
frame_positions (ECEF, m), frame_orientations (Hamilton w, x, y, z: ECEF from the device frame
x forward, y right, z down), frame_velocities (ECEF, m/s), all .npy without extension;
processed_log/CAN/speed/{t,value}; expected.csv, the truth the tests compare with: per frame
the camera position (lat, lon, alt), the vehicle's heading (ENU yaw, deg, 0 = east,
counter-clockwise) and speed. The camera is mounted 1.5 deg right and 2 deg down of the
direction of travel. Frame k shows its number at its top: a 16-pixel band of six blocks, block b
white when bit b of k is set, else black (the tests read it back to check that video frame k is
paired with pose k).

Usage: /usr/bin/python3 samples/comma2k19/make_sample.py
"""
import math
import os

import cv2
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
A, F = 6378137.0, 1 / 298.257223563  # WGS84
E2 = F * (2 - F)
W, H, FPS = 256, 128, 20.0
MOUNT_YAW, MOUNT_PITCH = math.radians(1.5), math.radians(-2.0)  # right of, and below, the travel direction


def ecef(lat, lon, h):
    phi, lam = math.radians(lat), math.radians(lon)
    n = A / math.sqrt(1 - E2 * math.sin(phi) ** 2)
    return np.array([(n + h) * math.cos(phi) * math.cos(lam), (n + h) * math.cos(phi) * math.sin(lam),
                     (n * (1 - E2) + h) * math.sin(phi)])


def enu_axes(lat, lon):
    """Columns: east, north, up in ECEF."""
    phi, lam = math.radians(lat), math.radians(lon)
    e = [-math.sin(lam), math.cos(lam), 0.0]
    n = [-math.sin(phi) * math.cos(lam), -math.sin(phi) * math.sin(lam), math.cos(phi)]
    u = [math.cos(phi) * math.cos(lam), math.cos(phi) * math.sin(lam), math.sin(phi)]
    return np.array([e, n, u]).T


def quat_from_matrix(r):
    """Hamilton quaternion (w, x, y, z), w >= 0, of a rotation matrix."""
    t = np.trace(r)
    if t > 0:
        s = math.sqrt(t + 1.0) * 2
        q = [0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s]
    else:
        i = int(np.argmax(np.diag(r)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = math.sqrt(1.0 + r[i, i] - r[j, j] - r[k, k]) * 2
        q = [0.0] * 4
        q[0] = (r[k, j] - r[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (r[j, i] + r[i, j]) / s
        q[1 + k] = (r[k, i] + r[i, k]) / s
    q = np.array(q)
    return q if q[0] >= 0 else -q


def save_npy(path, array):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:  # np.save adds ".npy" to a name without it
        np.save(f, array)


def render(k):
    y, x = np.mgrid[0:H, 0:W]
    img = np.empty((H, W, 3), np.uint8)
    img[:] = (200, 170, 130)  # sky (BGR)
    road = y > H // 2
    stripes = ((x - W // 2) * (H // 2) / np.maximum(y - H // 2, 1) + 6 * k) % 40 < 20
    img[road] = (90, 90, 90)
    img[road & stripes & (abs(x - W // 2) < (y - H // 2) * 0.1 + 2)] = (230, 230, 230)
    for b in range(6):  # the frame-number band: bit b of k, white or black, least significant first
        img[:16, b * W // 6:(b + 1) * W // 6] = 255 if k >> b & 1 else 0
    return img


def segment(folder, n, lat0, lon0, alt0, heading0_deg, turn_deg_s, speed, boot0, gps_tow0):
    d = os.path.join(HERE, folder)
    os.makedirs(d, exist_ok=True)
    m0 = enu_axes(lat0, lon0)
    p0 = ecef(lat0, lon0, alt0)
    t = boot0 + np.arange(n) / FPS + 0.0004 * np.sin(np.arange(n))  # a little jitter, as logged
    pos, quat, vel, rows = [], [], [], []
    east = north = 0.0
    for k in range(n):
        if k > 0:
            dt = t[k] - t[k - 1]
            h_mid = math.radians(heading0_deg + turn_deg_s * (t[k] + t[k - 1]) / 2 - turn_deg_s * boot0)
            east += speed * dt * math.sin(h_mid)
            north += speed * dt * math.cos(h_mid)
        p = p0 + m0 @ np.array([east, north, 0.0])
        # the tangent axes at the camera itself (the reader must not use the first pose's)
        phi = math.atan2(p[2], math.hypot(p[0], p[1]))  # geocentric, refined below
        lam = math.atan2(p[1], p[0])
        for _ in range(10):
            nn = A / math.sqrt(1 - E2 * math.sin(phi) ** 2)
            hh = math.hypot(p[0], p[1]) / math.cos(phi) - nn
            phi = math.atan2(p[2], math.hypot(p[0], p[1]) * (1 - E2 * nn / (nn + hh)))
        lat, lon = math.degrees(phi), math.degrees(lam)
        m = enu_axes(lat, lon)
        heading = math.radians(heading0_deg + turn_deg_s * (t[k] - boot0))  # compass, clockwise from north
        # the car's axes (forward, right, down) in local ENU, then the camera turned by the mount
        v_enu = speed * np.array([math.sin(heading), math.cos(heading), 0.0])
        hc, pc = heading + MOUNT_YAW, MOUNT_PITCH
        fwd = np.array([math.sin(hc) * math.cos(pc), math.cos(hc) * math.cos(pc), math.sin(pc)])
        right = np.array([math.cos(hc), -math.sin(hc), 0.0])
        down = np.cross(fwd, right)
        r_ecef_dev = m @ np.array([fwd, right, down]).T
        pos.append(p)
        quat.append(quat_from_matrix(r_ecef_dev))
        vel.append(m @ v_enu)
        rows.append("%d,%.10f,%.10f,%.4f,%.6f,%.6f" % (k, lat, lon, hh, 90.0 - math.degrees(heading), speed))
    gp = os.path.join(d, "global_pose")
    save_npy(os.path.join(gp, "frame_times"), t)
    save_npy(os.path.join(gp, "frame_gps_times"), np.stack([np.full(n, 2012.0), gps_tow0 + (t - boot0)], 1))
    save_npy(os.path.join(gp, "frame_positions"), np.array(pos))
    save_npy(os.path.join(gp, "frame_orientations"), np.array(quat))
    save_npy(os.path.join(gp, "frame_velocities"), np.array(vel))
    save_npy(os.path.join(d, "processed_log/CAN/speed/t"), t + 0.01)
    save_npy(os.path.join(d, "processed_log/CAN/speed/value"), np.full((n, 1), speed))
    with open(os.path.join(d, "expected.csv"), "w") as f:
        f.write("index,lat,lon,alt,yaw_deg,speed\n" + "\n".join(rows) + "\n")
    video = os.path.join(d, "video.hevc")
    w = cv2.VideoWriter(video, cv2.VideoWriter_fourcc(*"hev1"), FPS, (W, H))
    assert w.isOpened(), "OpenCV has no HEVC writer (FFmpeg with libx265)"
    for k in range(n):
        w.write(render(k))
    w.release()


def main():
    with open(os.path.join(HERE, "camera_intrinsics.txt"), "w") as f:
        f.write("[[220, 0, 128],\n [0, 220, 64],\n [0,   0,   1]]\n")
    segment("Chunk_1/b0c9d2329ad1606b|2018-08-02--08-34-47/40", 40, 37.3894, -122.0819, 20.0, 20.0, 0.0, 27.0,
            1523.31, 399651.2)
    segment("Chunk_3/99c94dc769b5d96e_2018-05-01--08-13-53/12", 30, 37.4012, -122.1101, 35.0, 300.0, -6.0, 24.0,
            811.05, 227003.7)


if __name__ == "__main__":
    main()
