"""Helpers of the dgkit Python tests: the tools, frames.csv, an independent ground-truth future.

Environment (set by ctest):

  DGKIT_BIN   folder of the built tools (build/release/tools)
  DGKIT_SRC   repository root (for samples/osm/oxford.osm.bz2)
  PYTHONPATH  the build's python folder (build/release/python), so that `import dgkit` works

Without DGKIT_SRC/DGKIT_BIN the repository root is taken from this file's location and the
tools from build/release/tools under it.
"""
import csv
import hashlib
import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

SRC = Path(os.environ.get("DGKIT_SRC", Path(__file__).resolve().parents[2])).resolve()
BIN = Path(os.environ.get("DGKIT_BIN", SRC / "build" / "release" / "tools")).resolve()
MAP = SRC / "samples" / "osm" / "oxford.osm.bz2"
ORIGIN = "51.7520,-1.2577,0"

# Two synthetic RobotCar runs, converted into one dataset with two environments, so that the
# per-environment behaviour (by_env, EnvironmentBatchSampler, --by env) has something to split.
RUNS = (
    # (run folder, style, frames, seed, env label)
    ("2014-12-09-13-21-02", "robotcar", 112, 3, "sun"),
    ("2015-05-19-14-06-38", "robotcar-dusk", 80, 4, "dusk"),
)


def tool(name):
    """Path of a built tool: DGKIT_BIN/NAME, or DGKIT_BIN/NAME/NAME in a per-tool layout."""
    for p in (BIN / name, BIN / name / name):
        if p.is_file() and os.access(p, os.X_OK):
            return str(p)
    raise FileNotFoundError(f"tool {name!r} not found under {BIN} (set DGKIT_BIN)")


def run_tool(name, *args, check=True, cwd=None):
    """Runs a tool; returns the CompletedProcess. With check, a non-zero exit fails the test
    with the command line and the tool's stderr."""
    cmd = [tool(name)] + [str(a) for a in args]
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=cwd)
    if check and p.returncode != 0:
        pytest.fail(f"{' '.join(cmd)} exited {p.returncode}:\n{p.stderr}")
    return p


def read_frames_csv(path):
    """frames.csv read with the csv module: (header, list of row dicts)."""
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        rows = list(reader)
        return reader.fieldnames, rows


def _quat_from_rpy(roll, pitch, yaw):
    """Quaternion (w, x, y, z) of R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = np.cos(roll / 2), np.sin(roll / 2)
    cp, sp = np.cos(pitch / 2), np.sin(pitch / 2)
    cy, sy = np.cos(yaw / 2), np.sin(yaw / 2)
    return np.array([cy * cp * cr + sy * sp * sr,
                     cy * cp * sr - sy * sp * cr,
                     cy * sp * cr + sy * cp * sr,
                     sy * cp * cr - cy * sp * sr])


def _slerp(qa, qb, w):
    d = float(np.dot(qa, qb))
    if abs(d) >= 1 - 1e-12:
        sa, sb = 1 - w, w
    else:
        th = np.arccos(abs(d))
        sa, sb = np.sin((1 - w) * th) / np.sin(th), np.sin(w * th) / np.sin(th)
    if d < 0:
        sb = -sb
    return sa * qa + sb * qb


def _forward(q):
    """First column of the rotation matrix of unit quaternion q = (w, x, y, z)."""
    w, x, y, z = q
    return np.array([1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)])


def reference_future(rows, points=16, horizon_s=3.0, max_gap_s=0.3):
    """The ground-truth future of docs/format.md, computed here from frames.csv rows alone.

    Query times t_k = horizon * k / points (k = 1..points), target time t_ns(i) + t_k rounded
    to the nanosecond; position interpolated linearly in time between the frames around it,
    orientation by slerp; expressed in frame i's ego frame (rotation by -yaw_i); invalid past
    the sequence end or between frames more than max_gap_s apart.

    Returns {(sequence, index): (future K x 2, valid K, heading K, t K)}."""
    qt = np.array([horizon_s * k / points for k in range(1, points + 1)])
    q_ns = np.array([int(round(t * 1e9)) for t in qt], dtype=np.int64)
    gap_ns = int(round(max_gap_s * 1e9))
    by_seq = {}
    for r in rows:
        by_seq.setdefault(r["sequence"], []).append(r)
    out = {}
    for name, seq in by_seq.items():
        t = np.array([int(r["t_ns"]) for r in seq], dtype=np.int64)
        x = np.array([float(r["x"]) for r in seq])
        y = np.array([float(r["y"]) for r in seq])
        quats = [_quat_from_rpy(float(r["roll"]), float(r["pitch"]), float(r["yaw"])) for r in seq]
        yaw = np.array([float(r["yaw"]) for r in seq])
        for i in range(len(seq)):
            c, s = np.cos(yaw[i]), np.sin(yaw[i])
            fut = np.zeros((points, 2))
            head = np.zeros(points)
            valid = np.zeros(points, dtype=bool)
            for k in range(points):
                target = t[i] + q_ns[k]
                j = int(np.searchsorted(t, target, side="right")) - 1  # t[j] <= target
                if t[j] == target:
                    p, q = (x[j], y[j]), quats[j]
                elif j + 1 < len(t) and t[j + 1] - t[j] <= gap_ns:
                    w = float(target - t[j]) / float(t[j + 1] - t[j])
                    p = (x[j] + w * (x[j + 1] - x[j]), y[j] + w * (y[j + 1] - y[j]))
                    q = _slerp(quats[j], quats[j + 1], w)
                else:
                    continue
                dx, dy = p[0] - x[i], p[1] - y[i]
                fut[k] = (c * dx + s * dy, -s * dx + c * dy)
                f = _forward(q)
                head[k] = np.arctan2(-s * f[0] + c * f[1], c * f[0] + s * f[1])
                valid[k] = True
            out[(name, int(seq[i]["index"]))] = (fut, valid, head, qt.copy())
    return out



def rewrite_frames_csv(ds, edit):
    """Applies edit(list of lines) to DS/frames.csv and updates the manifest's size and SHA-256
    of it, so that the reader gets past the checksum to the content."""
    path = Path(ds) / "frames.csv"
    lines = path.read_text().split("\n")
    edit(lines)
    body = "\n".join(lines).encode()
    path.write_bytes(body)
    man_path = Path(ds) / "dataset.json"
    man = json.loads(man_path.read_text())
    man["files"]["frames.csv"] = {"bytes": len(body), "sha256": hashlib.sha256(body).hexdigest()}
    man_path.write_text(json.dumps(man, indent=2))
