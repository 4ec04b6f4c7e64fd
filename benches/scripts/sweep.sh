#!/usr/bin/env bash
# Runs the tracker_sweep example over the four clips of accuracy.sh (rendered
# there first: run benches/scripts/accuracy.sh once) and several tracker
# seeds, two at a time, and prints the mean per clip and over all runs.
# Usage: SEEDS="1 2 3" benches/scripts/sweep.sh <accuracy-dir> [name=value ...]
# e.g.   benches/scripts/sweep.sh target/accuracy collision_weight=0
set -euo pipefail
cd "$(dirname "$0")/../.."
dir="${1:?usage: sweep.sh <accuracy-dir> [name=value ...]}"
shift
cargo build --release -q -p posture-examples --example tracker_sweep
bin="${CARGO_TARGET_DIR:-target}/release/examples/tracker_sweep"
seeds="${SEEDS:-$(seq 1 16)}"
for seed in $seeds; do
  for clip in walk-02_01 walk-07_01 bend-02_06 walk-07_12; do
    echo "$dir/$clip seed=$seed"
  done
done | xargs -P2 -L1 sh -c '"$0" "$@" '"$*" "$bin" |
  awk '{ n++; m += $3; p += $5; t += $7; split($1, a, "/"); c = a[length(a)];
         cm[c] += $3; cp[c] += $5; cn[c]++ }
       END { for (c in cm) printf "%s %.1f cm / %.2f   ", c, cm[c] / cn[c], cp[c] / cn[c];
             printf "\nmean over %d runs: MPJPE %.2f cm, PCK@10cm %.3f, median ms/frame %.2f (two runs at a time)\n", n, m / n, p / n, t / n }'
