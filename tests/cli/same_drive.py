"""Compares two dgsynth outputs of one drive in two appearances: every log file (text, CSV,
timestamps, ground truth, CARLA measurements without their weather field) must be byte for byte
or value for value the same, and the images must differ. Prints what it found; exit 1 if not."""
import json
import sys
from pathlib import Path

a, b = Path(sys.argv[1]), Path(sys.argv[2])
same = images = differ = 0
for fa in sorted(p for p in a.rglob("*") if p.is_file()):
    rel = fa.relative_to(a)
    fb = b / rel
    if fa.name == "synth.json" or fa.suffix in (".log", ".xodr"):
        continue  # the recipe names the appearance; the recorder and map name the environment
    if not fb.is_file():
        sys.exit(f"{rel}: missing in {b}")
    if fa.suffix == ".png":
        images += 1
        differ += fa.read_bytes() != fb.read_bytes()
        continue
    if "measurements" in rel.parts:
        ja, jb = json.loads(fa.read_text()), json.loads(fb.read_text())
        ja.pop("weather"), jb.pop("weather")
        ok = ja == jb
    else:
        ok = fa.read_bytes() == fb.read_bytes()
    if not ok:
        sys.exit(f"{rel}: differs between {a} and {b}")
    same += 1
print(f"{same} log files the same, {differ} of {images} images differ")
sys.exit(0 if same > 0 and images > 0 and differ == images else 1)
