#!/usr/bin/python3
"""Builds samples/robotcar/2014-12-09-13-21-02/, a small synthetic run in the Oxford RobotCar layout.

Everything here is made by this script (no RobotCar recordings): a 7 s drive through a gentle
left curve in central Oxford, written as the SDK's files would hold it:
  gps/ins.csv          50 Hz INS solution (NED, radians; the INS pose, i.e. the vehicle pose
                       times the SDK's ins.txt extrinsics), all INS_SOLUTION_GOOD
  vo/vo.csv            16 Hz visual odometry: pose of each frame in the previous one (SDK axes
                       x forward, y right, z down), chained source-in-destination
  stereo.timestamps    'TIMESTAMP CHUNK' per image (UNIX microseconds)
  stereo/centre/*.png  1280x960 raw GBRG Bayer images of a flat-shaded synthetic scene
The camera model and extrinsics are the SDK's (convert/data/robotcar/, CC BY-NC-SA 4.0).
Deterministic: re-running gives identical files.

Usage: /usr/bin/python3 samples/robotcar/make_sample.py
"""
import math
import os

import cv2
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
RUN = os.path.join(HERE, "2014-12-09-13-21-02")
T0_US = 1418131262000000  # 2014-12-09 13:21:02 UTC
LAT0, LON0, ALT0 = 51.7520, -1.2577, 110.0
SECONDS = 7.0
A, B = 6378137.0, 6356752.314245179  # WGS84
E2 = 1 - (B / A) ** 2


def rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1.0, 0], [-s, 0, c]])


def rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])


def rpy_of(R):
    pitch = math.asin(max(-1.0, min(1.0, -R[2, 0])))
    return math.atan2(R[2, 1], R[2, 2]), pitch, math.atan2(R[1, 0], R[0, 0])


def se3(R, p):
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


FLIP = np.diag([1.0, -1.0, -1.0])  # SDK axes (FRD) <-> dgkit axes (FLU)


def ecef(lat, lon, h):
    la, lo = math.radians(lat), math.radians(lon)
    n = A / math.sqrt(1 - E2 * math.sin(la) ** 2)
    return np.array([(n + h) * math.cos(la) * math.cos(lo), (n + h) * math.cos(la) * math.sin(lo),
                     (n * (1 - E2) + h) * math.sin(la)])


def enu_basis(lat, lon):
    la, lo = math.radians(lat), math.radians(lon)
    e = np.array([-math.sin(lo), math.cos(lo), 0.0])
    n = np.array([-math.sin(la) * math.cos(lo), -math.sin(la) * math.sin(lo), math.cos(la)])
    u = np.array([math.cos(la) * math.cos(lo), math.cos(la) * math.sin(lo), math.sin(la)])
    return np.stack([e, n, u], axis=1)  # columns: local E, N, U in ECEF


ORIGIN = ecef(LAT0, LON0, ALT0)
BASIS0 = enu_basis(LAT0, LON0)


def geodetic(p_enu):
    x, y, z = ORIGIN + BASIS0 @ p_enu
    lon = math.atan2(y, x)
    r = math.hypot(x, y)
    lat = math.atan2(z, r * (1 - E2))
    for _ in range(10):
        n = A / math.sqrt(1 - E2 * math.sin(lat) ** 2)
        h = r / math.cos(lat) - n
        lat = math.atan2(z, r * (1 - E2 * n / (n + h)))
    n = A / math.sqrt(1 - E2 * math.sin(lat) ** 2)
    return math.degrees(lat), math.degrees(lon), r / math.cos(lat) - n


def vehicle(t):
    """Vehicle pose (dgkit axes) in ENU at the origin: 8 m/s on a 150 m radius left curve."""
    v, r, h0 = 8.0, 150.0, math.radians(60.0)
    a = v * t / r
    p = np.array([r * (math.sin(h0 + a) - math.sin(h0)), r * (math.cos(h0) - math.cos(h0 + a)), 0.05 * t])
    vel = v * np.array([math.cos(h0 + a), math.sin(h0 + a), 0.0]) + np.array([0, 0, 0.05])
    return se3(rz(h0 + a) @ ry(-0.01) @ rx(0.005), p), vel


def g(x):
    return repr(float(x))


def extrinsics(name):
    path = os.path.join(HERE, "..", "..", "convert", "data", "robotcar", "extrinsics", name)
    x, y, z, r, p, yw = (float(v) for v in open(path).read().split())
    T = se3(rz(yw) @ ry(p) @ rx(r), [x, y, z])
    return se3(FLIP @ T[:3, :3] @ FLIP, FLIP @ T[:3, 3])


def render(i, w=1280, h=960):
    img = np.empty((h, w, 3), np.uint8)
    img[: h // 2] = (235, 206, 160)  # sky (BGR)
    img[h // 2:] = (70, 110, 80)  # grass
    shift = (i * 23) % 400
    road = np.array([[w // 2 - 60 - shift // 8, h // 2], [w // 2 + 60 - shift // 8, h // 2],
                     [w - 100, h - 1], [100, h - 1]], np.int32)
    cv2.fillConvexPoly(img, road, (90, 90, 90))
    for k in range(4):  # lane marks moving towards the camera
        y = h // 2 + ((k * 120 + i * 30) % 480)
        cv2.rectangle(img, (w // 2 - 6, y), (w // 2 + 6, y + 40), (230, 230, 230), -1)
    cv2.rectangle(img, (900 - 3 * i % 500, 260), (1000 - 3 * i % 500, 480), (40, 40, 160), -1)  # a building
    return img


def bayer_gbrg(bgr):
    """Row 0: G B, row 1: R G (the stereo camera's filter from the top-left pixel)."""
    raw = np.empty(bgr.shape[:2], np.uint8)
    raw[0::2, 0::2] = bgr[0::2, 0::2, 1]
    raw[0::2, 1::2] = bgr[0::2, 1::2, 0]
    raw[1::2, 0::2] = bgr[1::2, 0::2, 2]
    raw[1::2, 1::2] = bgr[1::2, 1::2, 1]
    return raw


def main():
    for d in ("gps", "vo", os.path.join("stereo", "centre")):
        os.makedirs(os.path.join(RUN, d), exist_ok=True)
    G_veh_ins = extrinsics("ins.txt")
    with open(os.path.join(RUN, "gps", "ins.csv"), "w") as f:
        f.write("timestamp,ins_status,latitude,longitude,altitude,northing,easting,down,utm_zone,"
                "velocity_north,velocity_east,velocity_down,roll,pitch,yaw\n")
        for i in range(int(SECONDS * 50) + 1):
            t = i / 50.0
            T, vel = vehicle(t)
            T_ins = T @ G_veh_ins
            lat, lon, alt = geodetic(T_ins[:3, 3])
            Et = enu_basis(lat, lon).T @ BASIS0  # origin ENU -> local ENU at the point
            r, p, y = rpy_of(Et @ T_ins[:3, :3])
            v = Et @ vel
            # NED: roll, -pitch, pi/2 - yaw (wrapped); northing/easting/down are not read by dgkit
            yaw = math.atan2(math.sin(math.pi / 2 - y), math.cos(math.pi / 2 - y))
            f.write("%d,INS_SOLUTION_GOOD,%s,%s,%s,%s,%s,%s,30U,%s,%s,%s,%s,%s,%s\n" % (
                T0_US + i * 20000, g(lat), g(lon), g(alt), g(5735500.0 + T_ins[1, 3]),
                g(620100.0 + T_ins[0, 3]), g(-alt), g(v[1]), g(v[0]), g(-v[2]), g(r), g(-p), g(yaw)))
    n = int(SECONDS * 16)
    with open(os.path.join(RUN, "vo", "vo.csv"), "w") as f:
        f.write("source_timestamp,destination_timestamp,x,y,z,roll,pitch,yaw\n")
        for i in range(n):
            Ta, _ = vehicle(i * 0.0625)
            Tb, _ = vehicle((i + 1) * 0.0625)
            rel = np.linalg.inv(Ta) @ Tb
            R, p = FLIP @ rel[:3, :3] @ FLIP, FLIP @ rel[:3, 3]
            r, pt, y = rpy_of(R)
            f.write("%d,%d,%s,%s,%s,%s,%s,%s\n" % (T0_US + (i + 1) * 62500, T0_US + i * 62500,
                                                   g(p[0]), g(p[1]), g(p[2]), g(r), g(pt), g(y)))
    with open(os.path.join(RUN, "stereo.timestamps"), "w") as f:
        for i in range(n):
            ts = T0_US + 31250 + i * 62500
            f.write("%d %d\n" % (ts, 1 + i // 56))
            cv2.imwrite(os.path.join(RUN, "stereo", "centre", "%d.png" % ts), bayer_gbrg(render(i)),
                        [cv2.IMWRITE_PNG_COMPRESSION, 9])


if __name__ == "__main__":
    main()
