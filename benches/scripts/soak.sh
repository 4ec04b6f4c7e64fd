#!/usr/bin/env bash
# Soak test of `posture track` (not in CI; about 1-2 minutes per 1,000
# frames on one core): a 10,000-frame sequence, memory and speed sampled
# every second from outside the process.
#
#   benches/scripts/soak.sh [FRAMES] [WORKDIR]
#
# It renders the bundled CMU walk once, links its frames into a sequence of
# FRAMES frames (default 10000) played forwards and backwards so that the
# motion stays continuous, tracks it with --quiet, and reads the process's
# VmRSS and the rows of labels.csv written so far (rows are written as
# frames finish). It prints the frames per second over the first and the
# last thousand frames and the resident memory at frame 1,000 and at the
# end, and fails when memory grows by more than 20 % or the last thousand
# frames are more than 20 % slower than the first.
set -euo pipefail
cd "$(dirname "$0")/../.."
frames="${1:-10000}"
work="${2:-$(mktemp -d)}"
cargo build --release -q -p posture-examples --bin posture
bin="$PWD/target/release/posture"
base="$work/base"
if [ ! -d "$base" ]; then
  "$bin" render examples/data/cmu_002_01.bvh --out "$base" >/dev/null
fi
seq="$work/seq"
rm -rf "$seq" "$work/out"
mkdir -p "$seq/depth"
cp "$base/intrinsics.json" "$seq/"
[ -f "$base/sequence.json" ] && cp "$base/sequence.json" "$seq/"
[ -f "$base/background.png" ] && cp "$base/background.png" "$seq/"
n=$(ls "$base/depth" | wc -l)
period=$(( 2 * n - 2 ))
for ((i = 0; i < frames; i++)); do
  k=$(( i % period )); (( k >= n )) && k=$(( period - k ))
  ln -s "$base/depth/$(printf %06d $k).png" "$seq/depth/$(printf %06d $i).png"
done
echo "soak: $frames frames (ping-pong over $n rendered) in $seq"
"$bin" track "$seq" --out "$work/out" -q > "$work/run.json" &
pid=$!
log="$work/samples.csv"
echo "seconds,frames,rss_kb" > "$log"
t0=$(date +%s.%N)
while kill -0 "$pid" 2>/dev/null; do
  rss=$(awk '/VmRSS/ {print $2}' "/proc/$pid/status" 2>/dev/null || echo 0)
  part=$(ls "$work/out"/.labels.csv.partial-* 2>/dev/null | head -1 || true)
  rows=0
  [ -n "$part" ] && rows=$(( $(wc -l < "$part") - 1 ))
  now=$(date +%s.%N)
  echo "$(echo "$now - $t0" | bc),$rows,${rss:-0}" >> "$log"
  sleep 1
done
wait "$pid"
cat "$work/run.json"
awk -F, -v total="$frames" '
  NR == 1 { next }
  $2 > 0 && first_t == "" { first_t = $1; first_f = $2 }
  $2 >= 1000 && t1k == "" { t1k = $1; f1k = $2; rss1k = $3 }
  $2 >= total - 1000 && tl == "" { tl = $1; fl = $2 }
  $2 > 0 { last_t = $1; last_f = $2; last_rss = $3 }
  END {
    if (t1k == "" || tl == "" || last_f <= fl) { print "soak: too few samples"; exit 1 }
    r1 = (f1k - first_f) / (t1k - first_t); r2 = (last_f - fl) / (last_t - tl)
    printf "soak: first 1000 frames %.1f fps, last 1000 %.1f fps; RSS %d kB at frame %d, %d kB at %d\n", r1, r2, rss1k, f1k, last_rss, last_f
    bad = 0
    if (last_rss > 1.2 * rss1k) { print "soak: FAIL memory grew"; bad = 1 }
    if (r2 < 0.8 * r1) { print "soak: FAIL slower at the end"; bad = 1 }
    if (!bad) print "soak: PASS"
    exit bad
  }' "$log"
echo "samples: $log"
