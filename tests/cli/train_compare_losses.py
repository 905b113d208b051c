"""Compares the loss columns of two dgtrain metrics.jsonl files (relative tolerance 1e-4)."""
import json
import sys

a = [json.loads(l)["loss"] for l in open(sys.argv[1]) if l.strip()]
b = [json.loads(l)["loss"] for l in open(sys.argv[2]) if l.strip()]
if len(a) != len(b) or not a:
    sys.exit(f"different lengths: {len(a)} vs {len(b)}")
for i, (x, y) in enumerate(zip(a, b)):
    if abs(x - y) > 1e-4 * max(1.0, abs(y)):
        sys.exit(f"step {i}: {x} vs {y}")
print(f"losses match: {len(a)} steps")
