#!/usr/bin/env python3
"""Takes the person out of view of a rendered sequence for a while.

Usage: suite_gap.py SEQUENCE_DIR START LENGTH

Frames START .. START+LENGTH-1 become the background frame (the scene
without the person) and lose their ground-truth rows.
"""
import os
import shutil
import sys

seq, start, length = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
frames = sorted(os.listdir(os.path.join(seq, "depth")))
gap = set(range(start, min(start + length, len(frames))))
for f in gap:
    shutil.copyfile(os.path.join(seq, "background.png"), os.path.join(seq, "depth", frames[f]))
path = os.path.join(seq, "joints.csv")
lines = open(path).read().splitlines()
keep = [lines[0]] + [l for l in lines[1:] if int(l.split(",")[0]) not in gap]
open(path, "w").write("\n".join(keep) + "\n")
open(os.path.join(seq, "gap.txt"), "w").write(f"{start} {start + len(gap)}\n")
