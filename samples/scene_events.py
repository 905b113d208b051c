#!/usr/bin/env python3
"""Frame tags by what the ego faces and does, from dgsynth's scene.csv files.

    samples/scene_events.py OUT_DIR SCENE.csv...

Writes OUT_DIR/<drive>.csv (columns sequence, index, tag: what `dgeval --tags` reads) for each
scene.csv, the drive being the name of its folder. Each frame's tag refines scene.csv's own:
  L-red-move, L-red-stop, L-green-move, L-green-stop   a light is the nearest thing ahead
      (amber counts as red), the ego moving (> 1 m/s) or standing; "-chg" is added when that
      light's phase changes within the next 3 s (the horizon);
  lead-move, lead-stop, free-move, free-stop           a lead vehicle, or nothing, is.
"""
import csv
import os
import sys

HORIZON_NS = 3_000_000_000


def tag_of(rows, i):
    r = rows[i]
    moving = "move" if float(r["speed"]) > 1.0 else "stop"
    if r["tag"] != "light":
        return f"{r['tag']}-{moving}"
    colour = "red" if r["light_phase"] in ("red", "amber") else "green"
    t0, change = int(r["t_ns"]), False
    for later in rows[i + 1:]:
        if int(later["t_ns"]) - t0 > HORIZON_NS:
            break
        if later["light_id"] == r["light_id"] and later["light_phase"] != r["light_phase"]:
            change = True
            break
    return f"L-{colour}-{moving}" + ("-chg" if change else "")


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    out = argv[1]
    os.makedirs(out, exist_ok=True)
    for path in argv[2:]:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
        name = os.path.basename(os.path.dirname(os.path.abspath(path)))
        tmp = os.path.join(out, name + ".csv.tmp")
        with open(tmp, "w", newline="") as f:
            w = csv.writer(f, lineterminator="\n")
            w.writerow(["sequence", "index", "tag"])
            for i, r in enumerate(rows):
                w.writerow([r["sequence"], r["index"], tag_of(rows, i)])
        os.replace(tmp, os.path.join(out, name + ".csv"))


if __name__ == "__main__":
    main(sys.argv)
