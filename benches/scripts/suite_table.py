#!/usr/bin/env python3
"""Scores the runs of suite.sh and prints the suite's tables (Markdown).

Usage: suite_table.py OUT_DIR

Per run: the tracked joints (track/joints.csv) against the rendered truth
(seq/joints.csv), frames before the T-pose's end (30) not scored in the
tpose, gap, mesh and frame-rate variants (mesh: the T-pose start on the
MakeHuman mesh body; fps15 and fps7.5: the CMU clips at those frame
rates). A joint of the truth with no estimate counts as a miss for
PCK@10cm and is left out of the mean error, as `posture evaluate` scores.
Every run is listed; none is dropped.
"""
import csv
import json
import math
import os
import statistics
import sys

out = sys.argv[1]
# the 15 scored joints (all but the head)
JOINTS = ["center_shoulder", "left_shoulder", "right_shoulder", "left_elbow",
          "left_hand", "right_elbow", "right_hand", "center_torso", "center_hip",
          "left_hip", "right_hip", "left_knee", "right_knee", "left_foot", "right_foot"]



def read_joints(path):
    d = {}
    if not os.path.exists(path):
        return d
    with open(path) as f:
        for r in csv.DictReader(f):
            d.setdefault(int(r["frame"]), {})[r["joint"]] = (float(r["x"]), float(r["y"]), float(r["z"]))
    return d


def read_labels(path):
    d = {}
    if not os.path.exists(path):
        return d
    with open(path) as f:
        for r in csv.DictReader(f):
            d[int(r["frame"])] = r["label"]
    return d


def run_stats(variant, name):
    base = os.path.join(out, variant, name)
    truth = read_joints(os.path.join(base, "seq", "joints.csv"))
    est = read_joints(os.path.join(base, "track", "joints.csv"))
    skip = 0 if variant == "notpose" else 30
    per_frame = {}
    errs = {j: [] for j in JOINTS}
    scored = correct = 0
    for f, tj in truth.items():
        if f < skip:
            continue
        e = est.get(f, {})
        fe = []
        for j, t in tj.items():
            if j not in errs:
                continue
            scored += 1
            if j in e:
                d = math.dist(t, e[j])
                errs[j].append(d)
                fe.append(d)
                correct += d <= 0.10
        if fe:
            per_frame[f] = sum(fe) / len(fe)
    lt = read_labels(os.path.join(base, "seq", "labels.csv"))
    le = read_labels(os.path.join(base, "track", "labels.csv"))
    lab = [(lt[f], le.get(f)) for f in lt if f >= skip and lt[f] != "falling"]
    try:
        ev = json.load(open(os.path.join(base, "eval.json")))
    except ValueError:
        ev = {"failed": True}
    if ev.get("failed"):
        print(f"| {variant} | {name} | the tool failed: scored as nobody found |")
    return {"errs": errs, "scored": scored, "correct": correct, "per_frame": per_frame,
            "labels": lab, "ms": ev.get("ms_per_frame_median"), "p95": ev.get("ms_per_frame_p95"),
            "falls": len(ev.get("falls", [])), "frames": len(per_frame)}


def summary(runs):
    allerr = [d for r in runs for j in JOINTS for d in r["errs"][j]]
    scored = sum(r["scored"] for r in runs)
    correct = sum(r["correct"] for r in runs)
    hands = [d for r in runs for j in ("left_hand", "right_hand") for d in r["errs"][j]]
    lab = [x for r in runs for x in r["labels"]]
    ms = [r["ms"] for r in runs if r["ms"] is not None]
    p95 = [r["p95"] for r in runs if r["p95"] is not None]
    return {
        "runs": len(runs), "frames": sum(r["frames"] for r in runs),
        "mpjpe": 100 * statistics.fmean(allerr) if allerr else float("nan"),
        "pck": correct / scored if scored else float("nan"),
        "hands": 100 * statistics.fmean(hands) if hands else float("nan"),
        "labels": (sum(a == b for a, b in lab) / len(lab)) if lab else None,
        "ms": statistics.median(ms) if ms else float("nan"),
        "p95": statistics.median(p95) if p95 else float("nan"),
        "p95max": max(p95) if p95 else float("nan"),
        "falls": sum(r["falls"] for r in runs),
    }


runs = {}
for variant in ("tpose", "notpose", "gap", "mesh", "fps15", "fps7.5"):
    vdir = os.path.join(out, variant)
    if not os.path.isdir(vdir):
        continue
    for name in sorted(os.listdir(vdir)):
        try:
            runs[(variant, name)] = run_stats(variant, name)
        except (OSError, ValueError, KeyError) as e:
            print(f"| {variant} | {name} | FAILED: {e} |")

print("| variant | source | runs | frames | MPJPE cm | PCK@10cm | hands cm | labels | ms median (p95 median, max) | fall alerts |")
print("|---|---|---|---|---|---|---|---|---|---|")
for variant in ("tpose", "notpose", "mesh", "fps15", "fps7.5"):
    present = {n[:3] for (v, n) in runs if v == variant}
    for src in ("msr", "utk", "cmu", "all"):
        rs = [r for (v, n), r in runs.items() if v == variant and (src == "all" or n.startswith(src))]
        if not rs or (src == "all" and len(present) < 2):
            continue
        s = summary(rs)
        lab = f"{s['labels']:.3f}" if s["labels"] is not None else "-"
        print(f"| {variant} | {src} | {s['runs']} | {s['frames']} | {s['mpjpe']:.2f} | {s['pck']:.3f} | "
              f"{s['hands']:.1f} | {lab} | {s['ms']:.1f} ({s['p95']:.1f}, {s['p95max']:.1f}) | {s['falls']} |")
print()
print("Per joint, cm (T-pose start, all sources; capsule body, and the mesh body):")
print()
print("| body | " + " | ".join(JOINTS) + " |")
print("|---|" + "---|" * len(JOINTS))
for variant, body in (("tpose", "capsule"), ("mesh", "mesh")):
    rs = [r for (v, n), r in runs.items() if v == variant]
    if not rs:
        continue
    print(f"| {body} | " + " | ".join(
        f"{100 * statistics.fmean([d for r in rs for d in r['errs'][j]]):.1f}" if any(r['errs'][j] for r in rs) else "-"
        for j in JOINTS) + " |")
print()
print("Person leaves the view for 60 frames and comes back (frames 90-149): from 30 frames after the return,")
print("the share of frames within 10 cm of the clean run's error, and both runs' MPJPE there:")
print()
print("| sequence | frames | within 10 cm | gap run cm | clean run cm |")
print("|---|---|---|---|---|")
for (v, n), r in sorted(runs.items()):
    if v != "gap" or ("tpose", n) not in runs:
        continue
    g0, g1 = map(int, open(os.path.join(out, "gap", n, "seq", "gap.txt")).read().split())
    clean = runs[("tpose", n)]["per_frame"]
    fs = [f for f in r["per_frame"] if f >= g1 + 30 and f in clean]
    if not fs:
        print(f"| {n} | 0 | - | - | - |")
        continue
    ok = sum(abs(r["per_frame"][f] - clean[f]) <= 0.10 for f in fs) / len(fs)
    print(f"| {n} | {len(fs)} | {ok:.2f} | {100 * statistics.fmean(r['per_frame'][f] for f in fs):.1f} | "
          f"{100 * statistics.fmean(clean[f] for f in fs):.1f} |")
print()
print("Every run (variant, sequence: frames, MPJPE cm, PCK, hands cm):")
print()
for (v, n), r in sorted(runs.items()):
    s = summary([r])
    print(f"- {v} {n}: {s['frames']}, {s['mpjpe']:.1f}, {s['pck']:.2f}, {s['hands']:.1f}")
