#!/usr/bin/env bash
# Regenerates the example recordings from examples/robot_loop.rs (the loop of
# frame_audit::demo with a recorder attached to its tree).
#   bash recordings/regenerate.sh            # into recordings/
#   bash recordings/regenerate.sh /tmp/out   # somewhere else (CI does this)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-recordings}
mkdir -p "$out"
cargo build --quiet --release --example robot_loop
run() { cargo run --quiet --release --example robot_loop -- --mistake "$1" --out "$out/$2"; }
run mm demo.rrd
run none correct.rrd
run optical optical_as_body.rrd
run inverted inverted_mount.rrd
run stale stale_odometry.rrd
run wxyz wxyz_quaternion.rrd
cargo run --quiet --release --example reach_diagnosis -- "$out/reach_diagnosis.rrd"
