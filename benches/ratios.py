#!/usr/bin/env python3
"""Prints the benchmark targets as ratios, from the estimates criterion saved in the last
`cargo bench` run (target/criterion/<group>/<bench>/<param>/new/estimates.json).

    cargo bench --bench tree && python3 benches/ratios.py
    cargo bench --bench recorder && python3 benches/ratios.py

The estimates are read from $CARGO_TARGET_DIR/criterion when CARGO_TARGET_DIR is set.

Each line shows the mean time with its 95% confidence interval, the ratio to the floor
measured in the same run, and the target.
"""
import json
import os
import sys

ROOT = os.path.join(
    os.environ.get("CARGO_TARGET_DIR") or os.path.join(os.path.dirname(__file__), "..", "target"),
    "criterion",
)

OTHERS = ("schiebung", "transforms")


def estimate(*path):
    file = os.path.join(ROOT, *path, "new", "estimates.json")
    if not os.path.exists(file):
        return None
    mean = json.load(open(file))["mean"]
    ci = mean["confidence_interval"]
    return mean["point_estimate"], ci["lower_bound"], ci["upper_bound"]


def fmt(e):
    value, low, high = e
    return f"{value:9.1f} ns [{low:.1f}, {high:.1f}]"


def ratio_line(label, measured, floor, target):
    if measured is None or floor is None:
        return f"{label:44} (not measured in this run)"
    ratio = measured[0] / floor[0]
    verdict = "meets" if ratio <= target else "MISSES"
    return f"{label:44} {fmt(measured)}  floor {floor[0]:8.1f} ns  ratio {ratio:5.2f}x  target <= {target}x  {verdict}"


def side_by_side():
    """The `side_by_side` group: frame-audit beside schiebung and transforms, one run."""
    lines = []
    for n in (2, 5, 10, 20):
        floor = estimate("side_by_side", "interpolation_floor", str(n))
        if floor is None:
            continue
        ids = estimate("side_by_side", "frame_audit_lookup_pose_ids", str(n))
        lines.append(ratio_line(f"side by side: id lookup_pose, {n} edges", ids, floor, 1.5 if n == 2 else 1.3))
        for what, unit in (("lookup", 1), ("insert", n * 1000)):
            ours = estimate("side_by_side", f"frame_audit_{what}_str" if what == "lookup" else "frame_audit_insert", str(n))
            theirs = {o: estimate("side_by_side", f"{o}_{what}", str(n)) for o in OTHERS}
            if ours is None:
                continue
            per = ours[0] / unit
            measured = {o: e[0] / unit for o, e in theirs.items() if e is not None}
            others = "  ".join(f"{o} {v:7.1f} ns ({per / v:4.2f}x)" for o, v in measured.items())
            verdict = ""
            if measured:
                fastest = min(measured.values())
                verdict = "  target <= fastest other  " + ("meets" if per <= fastest else "MISSES")
            lines.append(f"side by side: by-name {what:6} {n:2} edges  frame-audit {per:7.1f} ns  {others}{verdict}")
    return lines


def main():
    lines = []
    for n in (2, 5, 10, 20):
        target = 1.5 if n == 2 else 1.3
        floor = estimate("lookup_random", "interpolation_floor", str(n))
        for bench in ("lookup", "lookup_pose"):
            lines.append(ratio_line(f"random-time {bench}, {n} edges", estimate("lookup_random", bench, str(n)), floor, target))
    for n in (2, 5, 10, 20):
        floor = estimate("lookup_latest", "composition_floor", str(n))
        for bench in ("lookup", "lookup_pose"):
            lines.append(ratio_line(f"latest-time {bench}, {n} edges", estimate("lookup_latest", bench, str(n)), floor, 4.0))
    floor = estimate("wide_tree", "interpolation_floor")
    for bench in ("lookup", "lookup_pose"):
        lines.append(ratio_line(f"wide tree {bench}", estimate("wide_tree", bench), floor, 1.5))
    for n in (5, 20):
        samples = n * 1000
        for bench in ("by_handle", "by_handle_batch", "by_name", "by_name_resolve_only"):
            e = estimate("insert", bench, str(n))
            if e is None:
                continue
            per = e[0] / samples
            note = ""
            if bench.startswith("by_handle"):
                note = "  target <= 20 ns  " + ("meets" if per <= 20 else "MISSES")
            lines.append(f"insert {bench:22} {n:2} edges  {per:7.1f} ns per sample [{e[1] / samples:.1f}, {e[2] / samples:.1f}]{note}")
    lines.extend(side_by_side())
    base = estimate("recorder", "no_recorder")
    if base is not None:
        for bench in ("disabled", "memory", "file"):
            e = estimate("recorder", bench)
            if e is None:
                continue
            extra = e[0] - base[0]
            line = f"recorder {bench:10} {fmt(e)}  +{extra:7.1f} ns over no recorder ({e[0] / base[0]:.3f}x)"
            if bench == "disabled":
                allowed = max(0.02 * base[0], 2.0)
                line += f"  target <= +{allowed:.1f} ns  " + ("meets" if extra <= allowed else "MISSES")
            else:
                per_second = 1e9 / e[0]
                line += f"  {per_second:,.0f} audited lookups/s"
                if bench == "file":
                    line += "  target >= 100,000/s  " + ("meets" if per_second >= 100_000 else "MISSES")
            lines.append(line)
        lines.append(f"recorder no_recorder  {fmt(base)}")
    print("\n".join(lines))


if __name__ == "__main__":
    sys.exit(main())
