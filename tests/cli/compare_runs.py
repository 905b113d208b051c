#!/usr/bin/env python3
"""Compares two dgtrain run folders (a reference and a killed-and-resumed run into the same
path) for what --resume promises: the same files; in metrics.jsonl the same values on every
line but the timings (step_ms, wait_ms); config.json equal but for the provenance (a resumed
run's command line has --resume); in every checkpoint (.pt) the same tensors, byte for byte
(libtorch stores the Adam state in no fixed order, so the multiset of tensor blobs is compared),
and the same metadata but for the provenance. Other files must be byte-identical.
Usage: compare_runs.py REF RUN. Exit 0 when equal, else 1 with the first difference."""
import hashlib
import json
import os
import pickletools
import sys
import zipfile


def files(root):
    out = set()
    for d, _, fs in os.walk(root):
        for f in fs:
            out.add(os.path.relpath(os.path.join(d, f), root))
    return out


def checkpoint(path):
    """(sorted tensor blob digests, metadata without provenance) of a libtorch archive."""
    z = zipfile.ZipFile(path)
    blobs, meta = [], None
    for name in z.namelist():
        rel = name.split("/", 1)[1] if "/" in name else name
        if rel.startswith("data/"):
            blobs.append(hashlib.sha256(z.read(name)).hexdigest())
        elif rel == "data.pkl":
            for op, arg, _ in pickletools.genops(z.read(name)):
                if isinstance(arg, str) and arg.startswith("{") and '"method"' in arg:
                    m = json.loads(arg)
                    m.pop("provenance", None)
                    meta = m
    return sorted(blobs), meta


def fail(msg):
    print("compare_runs: " + msg, file=sys.stderr)
    sys.exit(1)


def main():
    ref, run = sys.argv[1], sys.argv[2]
    a, b = files(ref), files(run)
    if a != b:
        fail("files differ: only in %s: %s; only in %s: %s" % (ref, sorted(a - b), run, sorted(b - a)))
    for rel in sorted(a):
        p, q = os.path.join(ref, rel), os.path.join(run, rel)
        if rel.endswith(".pt"):
            (ba, ma), (bb, mb) = checkpoint(p), checkpoint(q)
            if ma is None and not rel.startswith("cache/"):  # (the latent cache has none)
                fail(rel + ": no metadata found")
            if ba != bb:
                fail(rel + ": tensors differ")
            if ma != mb:
                fail(rel + ": metadata differ: %s vs %s" % (ma, mb))
        elif rel == "metrics.jsonl":
            la, lb = open(p).read().splitlines(), open(q).read().splitlines()
            if len(la) != len(lb):
                fail("metrics.jsonl: %d lines vs %d" % (len(la), len(lb)))
            for i, (x, y) in enumerate(zip(la, lb)):
                x, y = json.loads(x), json.loads(y)
                for k in ("step_ms", "wait_ms", "seconds"):
                    x.pop(k, None)
                    y.pop(k, None)
                if x != y:
                    fail("metrics.jsonl line %d: %s vs %s" % (i + 1, x, y))
        elif rel == "config.json":
            x, y = json.load(open(p)), json.load(open(q))
            x.pop("provenance", None)
            y.pop("provenance", None)
            if x != y:
                fail("config.json differs")
        elif open(p, "rb").read() != open(q, "rb").read():
            fail(rel + " differs")
    print("runs match: %d files" % len(a))


main()
