#!/usr/bin/env bash
# Renders a set of CMU clips with varied bodies and cameras at 320x240 and
# scores `posture evaluate` on each (after the 30-frame T-pose prefix).
# Usage: benches/scripts/accuracy.sh [out-dir]   (needs ../shared/data/cmu-mocap)
# SEEDS="1 2 3" runs each clip once per tracker seed (default: the tool's
# default seed only) and ends with the mean over all runs: the tracker is
# stochastic and one run per clip varies by several centimetres.
# EVAL_OPTS="--starts 2" passes further options to `posture evaluate`.
set -euo pipefail
cd "$(dirname "$0")/../.."
# shellcheck source=render_setup.sh
. benches/scripts/render_setup.sh accuracy "$@"
# name | clip | render options
sets=(
  "walk-02_01|$data/002_01.bvh|--distance 4.5 --yaw -30"
  "walk-07_01|$data/007_01.bvh|--distance 5 --yaw 20 --body-scale 0.92 --camera-height 1.4 --pitch 10"
  "bend-02_06|$data/002_06.bvh|--distance 3 --body-scale 1.05 --frames 200"
  "walk-07_12|$data/007_12.bvh|--distance 4.5 --yaw 30 --body-scale 0.9 --camera-height 0.8 --seed 4"
)
results="$out/results.txt"
: > "$results"
for s in "${sets[@]}"; do
  IFS='|' read -r name clip opts <<<"$s"
  # shellcheck disable=SC2086
  "$bin" render "$clip" --out "$out/$name" $opts > /dev/null
  for seed in ${SEEDS:-default}; do
    seed_opt=()
    [ "$seed" = default ] || seed_opt=(--seed "$seed")
    # shellcheck disable=SC2086
    line="$("$bin" evaluate "$out/$name" --skip 30 --quiet "${seed_opt[@]}" ${EVAL_OPTS:-})"
    printf '%s seed=%s %s\n' "$name" "$seed" "$line" | tee -a "$results"
  done
done
# Mean over every run (frame-weighted within a run, run-weighted across).
python3 - "$results" <<'PY'
import json, sys
runs = [json.loads(l.split(' ', 2)[2]) for l in open(sys.argv[1]) if l.strip()]
m = sum(r["mpjpe_cm"] for r in runs) / len(runs)
p = sum(r["pck10"] for r in runs) / len(runs)
t = sorted(r["ms_per_frame_median"] for r in runs)[len(runs) // 2]
print(json.dumps({"runs": len(runs), "mean_mpjpe_cm": round(m, 2), "mean_pck10": round(p, 3), "median_of_ms_per_frame_median": t}))
PY
