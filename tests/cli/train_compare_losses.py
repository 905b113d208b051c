"""Compares the loss columns of two dgtrain metrics.jsonl files (relative tolerance 1e-4)."""
import json
import sys

def step_losses(path):  # the step lines (eval and latent lines carry no loss)
    rows = [json.loads(l) for l in open(path) if l.strip()]
    return [r["loss"] for r in rows if "loss" in r]


a = step_losses(sys.argv[1])
b = step_losses(sys.argv[2])
if len(a) != len(b) or not a:
    sys.exit(f"different lengths: {len(a)} vs {len(b)}")
for i, (x, y) in enumerate(zip(a, b)):
    if abs(x - y) > 1e-4 * max(1.0, abs(y)):
        sys.exit(f"step {i}: {x} vs {y}")
print(f"losses match: {len(a)} steps")
