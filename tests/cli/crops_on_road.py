#!/usr/bin/python3
"""Every crop of a route-map set has road (R) and route (B) at the ego pixel.

  crops_on_road.py DATASET [NAME]   -> "N crops, ego on road N, on route N"; exit 1 unless all
"""
import csv
import json
import sys
from pathlib import Path

import cv2

ds = Path(sys.argv[1])
name = sys.argv[2] if len(sys.argv) > 2 else "default"
rows = list(csv.DictReader(open(ds / "routemaps" / name / "index.csv")))
crop = json.load(open(ds / "routemaps" / name / "options.json"))["crop"]
u, v = int(crop["ego_u"] * crop["width"]), int(crop["ego_v"] * crop["height"])
road = route = 0
for r in rows:
    bgr = cv2.imread(str(ds / r["image"]))
    road += int(bgr[v, u, 2] > 200)
    route += int(bgr[v, u, 0] > 200)
print(f"{len(rows)} crops, ego on road {road}, on route {route}")
sys.exit(0 if rows and road == len(rows) and route == len(rows) else 1)
