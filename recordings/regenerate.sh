#!/usr/bin/env bash
# Regenerates the example recordings from examples/robot_loop.rs (the loop of
# frame_audit::demo with a recorder attached to its tree).
#   bash recordings/regenerate.sh            # into recordings/
#   bash recordings/regenerate.sh /tmp/out   # somewhere else (CI does this)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-recordings}
mkdir -p "$out"
# The executable cargo reports, not target/release/examples/robot_loop: a target folder
# shared between checkouts may hold another checkout's copy there.
exe=$(cargo build --quiet --release --example robot_loop --message-format=json |
  python3 -c 'import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m.get("executable") and m["target"]["name"] == "robot_loop":
        print(m["executable"])')
run() { "$exe" --mistake "$1" --out "$out/$2"; }
run mm demo.rrd
run none correct.rrd
run optical optical_as_body.rrd
run inverted inverted_mount.rrd
run stale stale_odometry.rrd
cargo run --quiet --release --example reach_diagnosis -- "$out/reach_diagnosis.rrd"
