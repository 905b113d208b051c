"""Checks `dgeval plot gap` against ratios of `dgeval ade` figures (test cli.eval.plot_gap).

Run in a folder holding the datasets sun (environment sunny) and fog (the same drive converted
again, environment fog) with the cv and ca baseline predictions of both (cv_sun.csv, ...). Each
method's ratio must equal ADE(domain frames) / ADE(reference frames) computed by `dgeval ade` on
the frames the rule of docs/dgeval.md ("plot gap") pairs: a domain whose every frame the
reference scores is paired and divides by the reference on those frames; otherwise both whole.
Usage: gap_check.py DGEVAL"""
import csv
import json
import subprocess
import sys

dgeval = sys.argv[1]
HEAD = 60  # frames 0..59


def subset(src, dst, keep):
    with open(src) as f, open(dst, "w") as out:
        rows = list(csv.reader(f))
        out.write(",".join(rows[0]) + "\n")
        for r in rows[1:]:
            if keep(int(r[1])):
                out.write(",".join(r) + "\n")


def ade(dataset, pred):
    out = subprocess.run([dgeval, "ade", "--dataset", dataset, "--pred", pred, "--format", "json"],
                         check=True, capture_output=True, text=True).stdout
    j = json.loads(out)
    return j["ade"], j["scored"]


def close(a, b, what):
    if abs(a - b) > 1e-12 * max(1.0, abs(b)):
        sys.exit(f"{what}: {a!r} != {b!r}")


for m in ("cv", "ca"):
    for d in ("sun", "fog"):
        subset(f"{m}_{d}.csv", f"{m}_{d}_head.csv", lambda i: i < HEAD)

runs = ["CV,sun,cv_sun.csv", "CV,fog,cv_fog.csv",
        "CA,sun,ca_sun.csv", "CA,fog,ca_fog.csv",
        "Half,sun,cv_sun.csv", "Half,fog,cv_fog_head.csv",    # domain on part of the reference: paired
        "Sub,sun,cv_sun_head.csv", "Sub,fog,cv_fog.csv",      # domain frames the reference lacks: unpaired
        "CAh,sun,ca_sun.csv", "CAh,fog,ca_fog_head.csv"]
res = subprocess.run([dgeval, "plot", "gap", *runs, "--reference", "sunny", "--vs", "CV", "--bootstrap", "300",
                      "-o", "g.png"], capture_output=True, text=True)
if res.returncode != 0 or res.stderr:
    sys.exit(f"plot gap: exit {res.returncode}\n{res.stderr}")
print(res.stdout, end="")
with open("g.png", "rb") as f:
    if f.read(8) != b"\x89PNG\r\n\x1a\n":
        sys.exit("g.png is no PNG")
with open("g.csv") as f:
    rows = {r["method"]: r for r in csv.DictReader(f)}
expected_header = ("method,domain,reference,metric,ratio,ci_lo,ci_hi,paired,frames,seeds,"
                   "vs,diff,diff_lo,diff_hi,diff_frames,diff_paired,diff_excludes_zero")
with open("g.csv") as f:
    if f.readline().strip() != expected_header:
        sys.exit("g.csv: unexpected header")

r = {k: ade(*k) for k in [("sun", "cv_sun.csv"), ("fog", "cv_fog.csv"), ("sun", "ca_sun.csv"),
                          ("fog", "ca_fog.csv"), ("sun", "cv_sun_head.csv"), ("fog", "cv_fog_head.csv"),
                          ("sun", "ca_sun_head.csv"), ("fog", "ca_fog_head.csv")]}


def ratio(dom, ref):
    return r[("fog", dom)][0] / r[("sun", ref)][0]


want = {  # method: ratio, paired, frames
    "CV": (ratio("cv_fog.csv", "cv_sun.csv"), "1", r[("fog", "cv_fog.csv")][1]),
    "CA": (ratio("ca_fog.csv", "ca_sun.csv"), "1", r[("fog", "ca_fog.csv")][1]),
    "Half": (ratio("cv_fog_head.csv", "cv_sun_head.csv"), "1", r[("fog", "cv_fog_head.csv")][1]),
    "Sub": (ratio("cv_fog.csv", "cv_sun_head.csv"), "0", r[("fog", "cv_fog.csv")][1]),
    "CAh": (ratio("ca_fog_head.csv", "ca_sun_head.csv"), "1", r[("fog", "ca_fog_head.csv")][1]),
}
for m, (value, paired, frames) in want.items():
    row = rows[m]
    if (row["domain"], row["reference"], row["metric"], row["seeds"]) != ("fog", "sunny", "ade", "1"):
        sys.exit(f"{m}: unexpected row {row}")
    close(float(row["ratio"]), value, f"{m} ratio")
    if row["paired"] != paired or int(row["frames"]) != frames:
        sys.exit(f"{m}: paired {row['paired']} frames {row['frames']}, expected {paired} {frames}")
    if not float(row["ci_lo"]) <= value <= float(row["ci_hi"]):
        sys.exit(f"{m}: {value} outside [{row['ci_lo']}, {row['ci_hi']}]")
    print(f"{m}: ratio {value:.6f} [{float(row['ci_lo']):.4f}, {float(row['ci_hi']):.4f}] paired {paired}")

# The same drive on both sides: the paired interval is far narrower than the unpaired one.
width = {m: float(rows[m]["ci_hi"]) - float(rows[m]["ci_lo"]) for m in ("CV", "Sub")}
if not width["CV"] * 10 < width["Sub"]:
    sys.exit(f"paired width {width['CV']} not far below unpaired {width['Sub']}")

# Differences to CV: each method's ratio minus CV's, both on the frames both score.
diffs = {  # method: diff, paired, frames
    "CA": (ratio("ca_fog.csv", "ca_sun.csv") - ratio("cv_fog.csv", "cv_sun.csv"), "1", 123),
    "Half": (0.0, "1", HEAD),   # Half is CV on the first 60 frames: CV there is the same
    "Sub": (0.0, "0", 123),     # both on fog's 123 frames over the reference's first 60
    "CAh": (ratio("ca_fog_head.csv", "ca_sun_head.csv") - ratio("cv_fog_head.csv", "cv_sun_head.csv"), "1", HEAD),
}
if any(rows["CV"][k] for k in ("vs", "diff", "diff_lo", "diff_hi", "diff_frames")):
    sys.exit("CV (the --vs method) has a difference")
for m, (value, paired, frames) in diffs.items():
    row = rows[m]
    close(float(row["diff"]), value, f"{m} diff")
    if row["vs"] != "CV" or row["diff_paired"] != paired or int(row["diff_frames"]) != frames:
        sys.exit(f"{m}: unexpected difference columns {row}")
    lo, hi = float(row["diff_lo"]), float(row["diff_hi"])
    if not lo - 1e-12 <= value <= hi + 1e-12:
        sys.exit(f"{m}: difference {value} outside [{lo}, {hi}]")
    if row["diff_excludes_zero"] != ("1" if lo > 0 or hi < 0 else "0"):
        sys.exit(f"{m}: diff_excludes_zero {row['diff_excludes_zero']} for [{lo}, {hi}]")
    if value == 0.0 and (lo, hi) != (0.0, 0.0):
        sys.exit(f"{m}: identical sides, interval [{lo}, {hi}]")
    print(f"{m} - CV: {value:+.6f} [{lo:+.4f}, {hi:+.4f}] frames {frames}")
print("gap: ratios and differences as dgeval ade gives them")
