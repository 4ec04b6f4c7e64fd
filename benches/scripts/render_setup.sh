# Sourced by accuracy.sh and robustness.sh: from the workspace root, sets
# `data` (the CMU clips: $POSTURE_DATA_DIR or ../shared/data), empties
# `out` (the script's first argument, else target/<default>), builds the
# `posture` tool and sets `bin` to it.
# Usage: . benches/scripts/render_setup.sh <default-out-name> "$@"
data="${POSTURE_DATA_DIR:-$(cd .. && pwd)/shared/data}/cmu-mocap"
out="${2:-target/$1}"
rm -rf "$out"; mkdir -p "$out"
cargo build --release -q -p posture-examples --bin posture
bin="${CARGO_TARGET_DIR:-target}/release/posture"
