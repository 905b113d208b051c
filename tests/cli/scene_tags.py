"""Checks dgsynth's traffic ground truth against the converted dataset of the same log: every
scene.csv row names a frame of the dataset's frames.csv by (sequence, index) with the same
t_ns (so that dgeval --tags joins it either way), tags are light, lead or free, and traffic.csv
has every light at every frame. Usage: scene_tags.py RAW DATASET; prints a summary, exit 1 on a
mismatch."""
import csv
import sys
from collections import Counter
from pathlib import Path

raw, ds = Path(sys.argv[1]), Path(sys.argv[2])
frames = {(r["sequence"], int(r["index"])): int(r["t_ns"]) for r in csv.DictReader(open(ds / "frames.csv"))}
scene = list(csv.DictReader(open(raw / "scene.csv")))
if len(scene) != len(frames):
    sys.exit(f"scene.csv has {len(scene)} rows, the dataset {len(frames)} frames")
for r in scene:
    key = (r["sequence"], int(r["index"]))
    if key not in frames:
        sys.exit(f"scene.csv frame {key} is not in {ds}/frames.csv (sequences there: {sorted({k[0] for k in frames})})")
    if frames[key] != int(r["t_ns"]):
        sys.exit(f"scene.csv frame {key}: t_ns {r['t_ns']}, frames.csv {frames[key]}")
    if r["tag"] not in ("light", "lead", "free"):
        sys.exit(f"scene.csv frame {key}: tag {r['tag']!r}")
    if r["tag"] == "light" and not r["light_phase"] in ("red", "amber", "green"):
        sys.exit(f"scene.csv frame {key}: a light frame without a phase")
traffic = list(csv.DictReader(open(raw / "traffic.csv")))
lights = Counter(int(t["index"]) for t in traffic if t["kind"] == "light")
if len(set(lights.values())) != 1 or len(lights) != len(scene):
    sys.exit("traffic.csv: not every light at every frame")
kinds = Counter(t["kind"] for t in traffic)
tags = Counter(r["tag"] for r in scene)
print(f"{len(scene)} frames joined; lights {next(iter(lights.values()))}; vehicles "
      f"{'yes' if kinds['lead'] + kinds['oncoming'] else 'no'}; tags {' '.join(sorted(tags))}")
