#!/usr/bin/env python3
"""Writes labels.csv for a rendered UTKinect sequence from actionLabel.txt.

Usage: suite_labels.py JOINTS_FILE ACTION_LABEL_TXT SEQUENCE_DIR PREFIX_FRAMES

Output frame PREFIX + k shows the k-th distinct frame id of the joints file
(the renderer keeps the first line of a repeated id). Labels: walk, carry,
throw, push, pull, waveHands and clapHands are standing; pickUp bending; the
frames between the end of sitDown and the start of standUp sitting; the
sitDown and standUp transitions themselves and frames outside every range are
left unlabelled. The prefix (the T-pose) is standing.
"""
import os
import sys

joints, labels_txt, seq, prefix = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
name = os.path.basename(joints)[len("joints_"):-len(".txt")]
ids = []
for line in open(joints):
    parts = line.split()
    if not parts:
        continue
    i = float(parts[0])
    if ids and i <= ids[-1]:
        continue
    ids.append(i)
ranges = {}
cur = None
for line in open(labels_txt):
    line = line.strip()
    if not line:
        continue
    if ":" not in line:
        cur = line
        ranges[cur] = {}
        continue
    act, rest = line.split(":", 1)
    vals = rest.split()
    if len(vals) == 2 and all(v.lstrip("-").isdigit() for v in vals):
        ranges[cur][act.strip()] = (int(vals[0]), int(vals[1]))
acts = ranges.get(name, {})
STANDING = ["walk", "carry", "throw", "push", "pull", "waveHands", "clapHands"]


def label(i):
    for a in STANDING:
        r = acts.get(a)
        if r and r[0] <= i <= r[1]:
            return "standing"
    r = acts.get("pickUp")
    if r and r[0] <= i <= r[1]:
        return "bending"
    sd, su = acts.get("sitDown"), acts.get("standUp")
    if sd and su and sd[1] < i < su[0]:
        return "sitting"
    return None


rows = ["frame,label"]
rows += [f"{f},standing" for f in range(prefix)]
for k, i in enumerate(ids):
    lab = label(i)
    if lab:
        rows.append(f"{prefix + k},{lab}")
open(os.path.join(seq, "labels.csv"), "w").write("\n".join(rows) + "\n")
