#!/usr/bin/env bash
# Renders the CMU clips under cameras, bodies and images the accuracy set
# (accuracy.sh) does not use, tracks each with `posture evaluate` (default
# seed, scored after the T-pose prefix, or from the first frame for the
# cases rendered without one) and prints one line per case: a
# check that nothing breaks away from the views the defaults were measured
# on, not a tuning set.
# Usage: benches/scripts/robustness.sh [out-dir]   (needs ../shared/data/cmu-mocap)
set -euo pipefail
cd "$(dirname "$0")/../.."
# shellcheck source=render_setup.sh
. benches/scripts/render_setup.sh robustness "$@"
# name | clip | render options
cases=(
  "vga-640x480|001_08|--width 640 --height 480 --focal 575 --frames 150 --start 100"
  "qvga-same-clip|001_08|--frames 150 --start 100"
  "close-2.2m|002_02|--distance 2.2 --frames 120"
  "far-6.5m|002_02|--distance 6.5 --frames 120"
  "high-camera-2.6m-pitch-35|002_06|--camera-height 2.6 --pitch 35 --distance 3.5 --frames 150"
  "no-noise|007_12|--noise none --frames 120"
  "small-thin-body|001_08|--girth-scale 0.8 --body-scale 0.85 --frames 150 --start 300"
  "tall-wide-body|002_06|--girth-scale 1.3 --body-scale 1.1 --frames 150"
  "tall-wide-body-side|002_06|--girth-scale 1.3 --body-scale 1.1 --yaw 90 --frames 150"
  "side-view-left-walk-across|002_01|--yaw 90 --distance 5"
  "side-view-right|002_06|--yaw -90 --frames 150"
  "back-view|002_06|--yaw 180 --frames 150"
  "no-floor|002_06|--no-floor --frames 120"
  "wall-0.3m-behind|007_01|--wall 0.3 --frames 100"
  "no-t-pose-bend|002_06|--hold 0 --blend 0 --frames 150"
  "no-t-pose-walk|007_12|--hold 0 --blend 0 --distance 4.5 --yaw 30 --body-scale 0.9 --camera-height 0.8"
  "no-t-pose-climb-sit|001_08|--hold 0 --blend 0 --frames 150 --start 100"
)
for c in "${cases[@]}"; do
  IFS='|' read -r name clip opts <<<"$c"
  # shellcheck disable=SC2086
  "$bin" render "$data/$clip.bvh" --out "$out/$name" $opts > /dev/null
  skip=30
  [[ "$opts" == *"--hold 0"* ]] && skip=0
  line="$("$bin" evaluate "$out/$name" --skip "$skip" --quiet)"
  python3 - "$name" "$clip" "$opts" "$line" <<'PY'
import json, sys
name, clip, opts, line = sys.argv[1:]
d = json.loads(line)
print(f"| {name} | {clip} {opts} | {d['frames']} | {d['mpjpe_cm']:.1f} cm | {d['pck10']:.2f} | {d['ms_per_frame_median']:.1f} | {d['falls']} |")
PY
done
