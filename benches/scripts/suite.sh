#!/usr/bin/env bash
# The broad accuracy suite: real recorded motion nobody tuned the tracker to,
# rendered at 320x240 with Kinect v1 noise and tracked with the defaults.
#   msr  MSR Action3D skeletons (Li et al. 2010), subjects 1-5, all 20 actions,
#        two subjects each, camera where the Kinect was
#        (UTKinect: 1.5 m behind it, so that a subject who comes close stays
#        in view)
#   utk  UTKinect-Action3D skeletons (Xia et al. 2012), subjects 1-5, all 10
#        sequences, posture labels from actionLabel.txt
#   cmu  the thirteen CMU clips (BVH)
# Each sequence is run with a 30-frame T-pose prefix (scored after it) and
# without one (scored from the first frame); a few also with the person
# leaving the view for 60 frames and coming back ("gap"); and every one with
# the T-pose start on the MakeHuman mesh body instead of the capsules
# ("mesh": --body mesh, the mesh from $MESH_DIR, default $root/makehuman).
# The CMU clips are also rendered at the frame rates of the Kinect
# recordings, 15 fps (MSR Action3D's) and 7.5 fps (UTKinect's), the same
# motion with fewer frames ("fps15", "fps7.5", T-pose start): what the frame
# rate alone costs, on motion whose truth is clean.
# Usage: benches/scripts/suite.sh [out-dir]      (needs ../shared/data)
# JOBS=N runs N sequences at once (default 2). SUBSET=quick runs a fifth of
# the sequences; VARIANTS=a,b,.. only those of tpose, notpose, gap, mesh,
# fps15 and fps7.5 (default all; VARIANTS=tpose only the T-pose start).
# BIN=path uses that posture binary instead of building one.
set -euo pipefail
cd "$(dirname "$0")/../.."
root="${POSTURE_DATA_DIR:-$(cd .. && pwd)/shared/data}"
mesh_dir="${MESH_DIR:-$root/makehuman}"
wanted="${VARIANTS:-all}"
[ "$wanted" = all ] && wanted=tpose,notpose,gap,mesh,fps15,fps7.5
want() { case ",$wanted," in *",$1,"*) return 0 ;; *) return 1 ;; esac; }
out="${1:-target/suite}"
rm -rf "$out"; mkdir -p "$out"
if [ -z "${BIN:-}" ]; then
  cargo build --release -q -p posture-examples --bin posture
fi
bin="${BIN:-${CARGO_TARGET_DIR:-target}/release/posture}"
# TRACK_BIN=path tracks with another binary (an earlier tracker on the same
# renders)
track_bin="${TRACK_BIN:-$bin}"
cases="$out/cases.txt"
: > "$cases"
# name | source | motion file | render options
for a in $(seq -w 1 20); do
  n=0
  for s in 01 02 03 04 05; do
    f=$(ls "$root/msr-action3d/a${a}_s${s}_e0"*_skeleton3D.txt 2>/dev/null | head -1 || true)
    [ -n "$f" ] || continue
    echo "msr-a${a}-s${s}|msr|$f|--sensor-camera 0" >> "$cases"
    n=$((n + 1)); [ $n -lt 2 ] || break
  done
done
for f in "$root"/utkinect/joints_s*_e*.txt; do
  b=$(basename "$f" .txt)
  echo "utk-${b#joints_}|utk|$f|--sensor-camera 1.5" >> "$cases"
done
for c in 001_08 002_01 002_02 002_05 002_06 002_07 002_10 005_02 005_12 006_02 006_15 007_01 007_12; do
  case $c in
    002_01|002_02|007_01|007_12) opts="--distance 4.5 --yaw -30" ;;
    *) opts="--frames 330" ;;
  esac
  echo "cmu-$c|cmu|$root/cmu-mocap/$c.bvh|$opts" >> "$cases"
done
if [ "${SUBSET:-}" = quick ]; then
  awk 'NR % 5 == 1' "$cases" > "$cases.q" && mv "$cases.q" "$cases"
fi
# the variants: tpose, notpose, gap for every other UTKinect and CMU case
# (the MSR recordings are too short to leave and come back), and mesh
variants="$out/variants.txt"
: > "$variants"
i=0
while IFS='|' read -r name src file opts; do
  want tpose && echo "$name|$src|$file|$opts|tpose" >> "$variants"
  want notpose && echo "$name|$src|$file|$opts --hold 0 --blend 0|notpose" >> "$variants"
  if [ "$src" != msr ]; then
    want gap && [ $((i % 2)) -eq 0 ] && echo "$name|$src|$file|$opts|gap" >> "$variants"
    i=$((i + 1))
  fi
  want mesh && echo "$name|$src|$file|$opts --body mesh --mesh-dir $mesh_dir|mesh" >> "$variants"
  if [ "$src" = cmu ]; then
    # BVH frames (60 fps) per output frame, and the same motion's length:
    # the 30-frame T-pose and 300 frames at 30 fps
    for rate in 15:4 7.5:8; do
      step=${rate#*:}
      slow="${opts/--frames 330/--frames $((30 + 600 / step))} --step $step"
      want "fps${rate%:*}" && echo "$name|$src|$file|$slow|fps${rate%:*}" >> "$variants"
    done
  fi
done < "$cases"
run_one() {
  IFS='|' read -r name src file opts variant <<<"$1"
  dir="$out/$variant/$name"
  # shellcheck disable=SC2086
  "$bin" render "$file" --out "$dir/seq" $opts > /dev/null
  if [ "$src" = utk ]; then
    python3 benches/scripts/suite_labels.py "$file" "$root/utkinect/actionLabel.txt" \
      "$dir/seq" "$([ "$variant" = notpose ] && echo 0 || echo 30)"
  fi
  if [ "$variant" = gap ]; then
    python3 benches/scripts/suite_gap.py "$dir/seq" 90 60
  fi
  skip=30; [ "$variant" = notpose ] && skip=0
  # a run that fails is scored as one that found nobody (every joint a miss)
  "$track_bin" evaluate "$dir/seq" --out "$dir/track" --skip "$skip" --quiet > "$dir/eval.json" \
    || echo '{"failed": true}' > "$dir/eval.json"
}
export -f run_one
export out bin track_bin root
tr '\n' '\0' < "$variants" | xargs -0 -P "${JOBS:-2}" -I{} bash -c 'run_one "$1"' _ {} || true
python3 benches/scripts/suite_table.py "$out" | tee "$out/table.md"
