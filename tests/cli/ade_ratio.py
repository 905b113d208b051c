"""Checks that a model's ADE is below a fraction of a baseline's: two `dgeval --ade --format
json` outputs (model, baseline) and the largest allowed ratio. Prints both and the ratio."""
import json
import sys

model, base, limit = json.load(open(sys.argv[1])), json.load(open(sys.argv[2])), float(sys.argv[3])
if model["scored"] != base["scored"] or model["scored"] == 0:
    sys.exit(f"scored frames differ or none: {model['scored']} vs {base['scored']}")
ratio = model["ade"] / base["ade"]
print(f"model ADE {model['ade']:.3f} m, baseline {base['ade']:.3f} m, ratio {ratio:.3f} (limit {limit})")
if not ratio < limit:
    sys.exit(f"ratio {ratio:.3f} is not below {limit}")
