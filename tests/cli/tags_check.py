"""Checks `dgeval ade --tags F --by tag` and `dgeval compare --by tag --vs` against `dgeval ade` on
the predictions of each tag's frames alone (test cli.eval.tags).

Run in a folder holding the dataset sun (environment sunny) with cv_sun.csv and ca_sun.csv. Writes
two tags files: one by frame index, one by t_ns (read from sun/frames.csv) with an extra column
and rows of a sequence the dataset does not have, as dgsynth's scene.csv has them.
Usage: tags_check.py DGEVAL"""
import csv
import json
import subprocess
import sys

dgeval = sys.argv[1]
with open("sun/frames.csv") as f:
    frames = [(r["sequence"], int(r["index"]), r["t_ns"]) for r in csv.DictReader(f)]
seq = frames[0][0]
tag_of = {}
with open("idx.csv", "w") as f:
    f.write("tag,index,sequence\n")
    for _, i, _ in frames[:80]:
        tag_of[i] = "light" if i < 40 else "lead"
        f.write(f"{tag_of[i]},{i},{seq}\n")
with open("scene.csv", "w") as f:
    f.write("sequence,t_ns,tag,lead_distance_m\n")
    for _, i, t in frames[80:110]:
        tag_of[i] = "free"
        f.write(f"{seq},{t},free,12.5\n")
    for i in range(5):
        f.write(f"other_drive,{1000 + i},free,3\n")
    f.write(f"{seq},{frames[3][2]},light,1\n")  # frame 3 again by time, with the same tag: fine


def run(*args):
    res = subprocess.run([dgeval, *args], capture_output=True, text=True)
    if res.returncode != 0:
        sys.exit(f"{' '.join(args)}: exit {res.returncode}\n{res.stderr}")
    return res.stdout, res.stderr


def subset(src, dst, tag):
    with open(src) as f, open(dst, "w") as out:
        rows = list(csv.reader(f))
        out.write(",".join(rows[0]) + "\n")
        for r in rows[1:]:
            if tag_of.get(int(r[1]), "untagged") == tag:
                out.write(",".join(r) + "\n")


out, err = run("ade", "--dataset", "sun", "--pred", "cv_sun.csv", "--tags", "idx.csv", "--tags", "scene.csv",
               "--by", "tag", "--format", "json")
warning = ("dgeval: warning: tags: 111 of 116 tagged frames matched a frame of the dataset; the other 5 are "
           "ignored (tags of another dataset, or of frames it does not have?)\n")
if err != warning:
    sys.exit(f"unexpected stderr: {err!r}")
j = json.loads(out)
if j["group_by"] != "tag" or j["tags"] != {"files": ["idx.csv", "scene.csv"], "rows": 116, "matched": 111}:
    sys.exit(f"unexpected group_by/tags: {j['group_by']} {j['tags']}")
if sorted(j["by"]) != ["free", "lead", "light", "untagged"]:
    sys.exit(f"unexpected groups {sorted(j['by'])}")
keys = ("ade", "fde", "long_err", "lat_err", "minade", "minfde", "miss_rate", "scored", "skipped")
alone = {}
for tag, g in j["by"].items():
    for m in ("cv", "ca"):
        subset(f"{m}_sun.csv", f"{m}_{tag}.csv", tag)
    alone[tag] = json.loads(run("ade", "--dataset", "sun", "--pred", f"cv_{tag}.csv", "--format", "json")[0])
    for k in keys:
        a, b = g[k], alone[tag][k]
        if (a is None) != (b is None) or (a is not None and abs(a - b) > 1e-12 * max(1.0, abs(b))):
            sys.exit(f"tag {tag} {k}: {a!r} by tag, {b!r} scored alone")
    print(f"{tag}: ADE {g['ade']:.6f} over {g['scored']} frames, as scored alone")

# compare --by tag --vs: columns ENV/TAG, each difference the two methods' ADE on the tag's frames.
out, err = run("compare", "CV,sun,cv_sun.csv", "CA,sun,ca_sun.csv", "--tags", "idx.csv", "--tags", "scene.csv",
               "--by", "tag", "--vs", "CV", "--bootstrap", "200", "--format", "csv")
if err != warning.replace("of the dataset", "of the runs' datasets"):
    sys.exit(f"unexpected stderr: {err!r}")
rows = {(r["method"], r["domain"]): r for r in csv.DictReader(out.splitlines())}
for tag in alone:
    cv = alone[tag]
    ca = json.loads(run("ade", "--dataset", "sun", "--pred", f"ca_{tag}.csv", "--format", "json")[0])
    c = rows[("CV", "sunny/" + tag)]
    d = rows[("CA", "sunny/" + tag)]
    if abs(float(c["value"]) - cv["ade"]) > 1e-12 or int(c["scored"]) != cv["scored"]:
        sys.exit(f"compare CV sunny/{tag}: {c['value']} {c['scored']} vs {cv['ade']} {cv['scored']}")
    want = ca["ade"] - cv["ade"]
    if abs(float(d["diff"]) - want) > 1e-12 or int(d["diff_frames"]) != cv["scored"]:
        sys.exit(f"compare CA - CV sunny/{tag}: {d['diff']} over {d['diff_frames']}, expected {want}")
    if not float(d["diff_lo"]) - 1e-12 <= want <= float(d["diff_hi"]) + 1e-12:
        sys.exit(f"compare CA - CV sunny/{tag}: {want} outside [{d['diff_lo']}, {d['diff_hi']}]")
    print(f"CA - CV on sunny/{tag}: {want:+.6f} over {d['diff_frames']} frames")
print("tags: every tag's figures as its frames scored alone")
