#!/usr/bin/python3
"""Builds samples/bench2drive/: two synthetic Bench2Drive clips that dgconvert bench2drive reads.

Made by this script (no simulator involved), in the layout and field names of Bench2Drive's
docs/anno.md and tools/data_collect.py: per frame anno/NNNNN.json.gz (gzip of Python's
json.dump with indent=4) and camera/rgb_front/NNNNN.jpg, 10 Hz, Town01 world coordinates
(CARLA: left-handed, x forward, y right, z up; yaw clockwise seen from above; compass theta
0 = north = -y, clockwise). Both clips drive the right turn of samples/carla (radius 120 m):
  AccidentTwoWays_Town01_Route101_Weather3/   7 m/s, 50 frames
  ParkingExit_Town01_Route102_Weather9/       5 m/s, 50 frames
Each annotation has x, y, theta, speed, the control and command keys, weather (the parameters of
tools/weather.xml's case), acceleration, angular_velocity, sensors.CAM_FRONT (location, rotation
[pitch, roll, yaw], intrinsic of fov 70, world2cam, cam2ego, fov, image_size_x/y) and
bounding_boxes (the ego_vehicle with location, rotation, extent, speed and world2ego = the inverse
of the actor transform; one other vehicle with world2vehicle). Images are 320x180 (Bench2Drive:
1600x900, JPEG quality 20), flat-shaded.
Deterministic: re-running gives identical files (gzip mtime 0, fixed JPEG settings).

Usage: /usr/bin/python3 samples/bench2drive/make_sample.py
"""
import gzip
import io
import json
import math
import os

import cv2
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
N, FPS, W, H, FOV = 50, 10.0, 320, 180, 70.0
CAM = {"x": 0.80, "y": 0.0, "z": 1.60}  # data_collect.py's CAM_FRONT mount
WEATHER = {  # tools/weather.xml, route_percentage 0
    3: dict(cloudiness=60.0, precipitation=60.0, precipitation_deposits=60.0, wetness=0.0, wind_intensity=60.0,
            sun_azimuth_angle=-1.0, sun_altitude_angle=45.0, fog_density=3.0),
    9: dict(cloudiness=70.0, precipitation=60.0, precipitation_deposits=60.0, wetness=0.0, wind_intensity=60.0,
            sun_azimuth_angle=-1.0, sun_altitude_angle=45.0, fog_density=50.0),
}
CLIPS = [("AccidentTwoWays_Town01_Route101_Weather3", 7.0, 3), ("ParkingExit_Town01_Route102_Weather9", 5.0, 9)]


def pose(t, v):
    """CARLA world pose: location (m), rotation (pitch, roll, yaw) in degrees, as Bench2Drive lists it."""
    r = 120.0
    a = v * t / r  # turning right = yaw increasing (clockwise)
    return [150.0 + r * math.sin(a), 55.0 + r * (1 - math.cos(a)), 0.2], [0.0, 0.0, math.degrees(a)]


def transform(loc, pry):
    """carla.Transform.get_matrix(): world from body, rotation columns = body axes."""
    p, r, y = (math.radians(v) for v in pry)
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cp * cy, cy * sp * sr - sy * cr, -cy * sp * cr - sy * sr, loc[0]],
                     [cp * sy, sy * sp * sr + cy * cr, -sy * sp * cr + cy * sr, loc[1]],
                     [sp, -cp * sr, cp * cr, loc[2]], [0.0, 0.0, 0.0, 1.0]])


def intrinsic():
    """data_collect.py's build_projection_matrix: f = w / (2 tan(fov / 2)), centre w/2, h/2."""
    f = W / (2.0 * math.tan(math.radians(FOV) / 2))
    return [[f, 0.0, W / 2.0], [0.0, f, H / 2.0], [0.0, 0.0, 1.0]]


def sensors(ego):
    cam2ego = transform([CAM["x"], CAM["y"], CAM["z"]], [0.0, 0.0, 0.0])
    cam = ego @ cam2ego
    yaw = math.degrees(math.atan2(cam[1, 0], cam[0, 0]))
    return {"CAM_FRONT": {"location": cam[:3, 3].tolist(), "rotation": [0.0, 0.0, yaw], "intrinsic": intrinsic(),
                          "world2cam": np.linalg.inv(cam).tolist(), "cam2ego": cam2ego.tolist(), "fov": FOV,
                          "image_size_x": W, "image_size_y": H}}


def boxes(loc, pry, ego, v, i):
    other = transform([loc[0] + 12.0, loc[1] - 3.5, 0.2], [0.0, 0.0, pry[2] + 180.0])
    return [{"class": "ego_vehicle", "id": "2741", "type_id": "vehicle.lincoln.mkz_2020", "base_type": "car",
             "location": loc, "rotation": pry, "bbx_loc": [0.0, 0.0, 0.75], "extent": [2.44, 1.06, 0.75],
             "speed": v, "brake": 0.0, "road_id": 12, "lane_id": -1, "section_id": 0,
             "world2ego": np.linalg.inv(ego).tolist()},
            {"class": "vehicle", "state": "dynamic", "id": "2800", "location": other[:3, 3].tolist(),
             "rotation": [0.0, 0.0, pry[2] + 180.0], "extent": [2.3, 1.0, 0.75], "speed": 6.0, "distance": 12.5,
             "num_points": 40 + i, "world2vehicle": np.linalg.inv(other).tolist()}]


def anno(i, v, weather):
    t = i / FPS
    loc, pry = pose(t, v)
    ego = transform(loc, pry)
    far, _ = pose(t + 40.0 / v, v)
    near, _ = pose(t + 10.0 / v, v)
    return {"x": loc[0], "y": loc[1], "throttle": 0.4, "steer": 0.05, "brake": 0.0, "reverse": False,
            "theta": math.radians(pry[2]) + math.pi / 2, "speed": v,
            "x_command_far": far[0], "y_command_far": far[1], "command_far": 4,
            "x_command_near": near[0], "y_command_near": near[1], "command_near": 4,
            "should_brake": 0, "only_ap_brake": False, "x_target": near[0], "y_target": near[1],
            "next_command": 4, "weather": weather, "acceleration": [0.0, v * v / 120.0, 9.81],
            "angular_velocity": [0.0, 0.0, v / 120.0], "bounding_boxes": boxes(loc, pry, ego, v, i),
            "sensors": sensors(ego)}


def render(i, tint):
    img = np.empty((H, W, 3), np.uint8)
    img[: H // 2] = tint
    img[H // 2:] = (60, 100, 60)
    cv2.fillConvexPoly(img, np.array([[W // 2 - 10 + i % 20, H // 2], [W // 2 + 10 + i % 20, H // 2],
                                      [W - 20, H - 1], [20, H - 1]], np.int32), (80, 80, 80))
    return img


def write_gz_json(path, obj):
    buf = io.BytesIO()
    with gzip.GzipFile(fileobj=buf, mode="wb", mtime=0) as g:
        g.write(json.dumps(obj, indent=4).encode())
    with open(path, "wb") as f:
        f.write(buf.getvalue())


def main():
    for name, v, wid in CLIPS:
        clip = os.path.join(HERE, name)
        os.makedirs(os.path.join(clip, "anno"), exist_ok=True)
        os.makedirs(os.path.join(clip, "camera", "rgb_front"), exist_ok=True)
        tint = (200, 170, 120) if wid == 3 else (150, 150, 150)
        for i in range(N):
            write_gz_json(os.path.join(clip, "anno", "%05d.json.gz" % i), anno(i, v, WEATHER[wid]))
            cv2.imwrite(os.path.join(clip, "camera", "rgb_front", "%05d.jpg" % i), render(i, tint),
                        [cv2.IMWRITE_JPEG_QUALITY, 60])


if __name__ == "__main__":
    main()
