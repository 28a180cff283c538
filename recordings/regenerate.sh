#!/usr/bin/env bash
# Regenerates the example recordings from examples/robot_loop.rs (the loop of
# frame_audit::demo with a recorder attached to its tree).
#   bash recordings/regenerate.sh            # into recordings/
#   bash recordings/regenerate.sh /tmp/out   # somewhere else (CI does this)
# With FRAME_AUDIT_EXAMPLES set to a directory of built examples (CI uses the ones
# `cargo test` left in target/debug/examples), those run and nothing is built; unset, the
# examples are built and run in release.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-recordings}
mkdir -p "$out"
if [ -n "${FRAME_AUDIT_EXAMPLES:-}" ]; then
  example() { local name=$1; shift; "$FRAME_AUDIT_EXAMPLES/$name" "$@"; }
else
  cargo build --quiet --release --example robot_loop --example reach_diagnosis
  example() { local name=$1; shift; cargo run --quiet --release --example "$name" -- "$@"; }
fi
run() { example robot_loop --mistake "$1" --out "$out/$2"; }
run mm demo.rrd
run none correct.rrd
run optical optical_as_body.rrd
run inverted inverted_mount.rrd
run stale stale_odometry.rrd
run wxyz wxyz_quaternion.rrd
example reach_diagnosis "$out/reach_diagnosis.rrd"
