"""Compares two `dgtrain samples` JSON files sample by sample: every tensor bit-identical.
Prints what it found; exits 1 on any difference (naming the sample and the first value)."""
import json
import sys


def main(a_path, b_path):
    a, b = (json.load(open(p)) for p in (a_path, b_path))
    if a["shape"] != b["shape"] or len(a["samples"]) != len(b["samples"]):
        print(f"shapes differ: {a['shape']} / {b['shape']}, {len(a['samples'])} / {len(b['samples'])} samples")
        return 1
    c, h, w = a["shape"]
    plane = h * w
    route_max = 0.0
    for sa, sb in zip(a["samples"], b["samples"]):
        for key in ("sample", "sequence", "index", "env", "speed", "image", "future", "heading", "mask"):
            if sa[key] != sb[key]:
                where = ""
                if isinstance(sa[key], list):
                    k = next(i for i, (x, y) in enumerate(zip(sa[key], sb[key])) if x != y)
                    where = f" at [{k}] (channel {k // plane}): {sa[key][k]} vs {sb[key][k]}"
                print(f"sample {sa['sample']}: '{key}' differs{where}")
                return 1
        route_max = max(route_max, max(sa["image"][3 * plane:]))
    print(f"{len(a['samples'])} samples identical ({c}x{h}x{w} input, future, mask); "
          f"route channels {'non-empty' if route_max > 0 else 'EMPTY'}")
    return 0 if route_max > 0 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
