#!/usr/bin/env python3
"""`frame-audit bag` against `rerun mcap convert`, side by side in one run: on each bag the
two programs take turns N times (after one warm-up run each, so both read the bag from the
page cache), and the script prints each one's median, min and max wall time and the ratio
of the medians. Builds nothing: give it the binaries.

    python3 benches/bag_vs_rerun.py --frame-audit /work/target-bench/release/frame-audit \\
        --rerun /work/shared/tools/rerun -n 7 /tmp/robot.mcap /tmp/fleet.mcap

`--frame-audit` may be given more than once, as LABEL=PATH (`--frame-audit before=/tmp/old
--frame-audit after=target/release/frame-audit`): every binary takes its turn in the same
rounds, so a before/after comparison shares the machine's load.

The two kinds of bag the audit is held to (3x faster than the convert on both):
  many small /tf messages: benches/make_bench_bags.py --robot /tmp/robot.mcap
  few large ones:          tests/bags/make_bags.py --fleet /tmp/fleet.mcap

With `--baseline BIN` (the `chunk_decompression` example: it only decompresses the bag's
chunks, with the zstd and lz4 crates the library uses, on every core) it takes a third
turn and prints the audit's time as a multiple of it, the sensor-topic target (at most
1.5x); a sensor-heavy bag is made by benches/make_bench_bags.py --sensors.

The load average (`/proc/loadavg`) is printed before and after: other builds on a shared
machine change every number, so run it when the load is lowest and quote the load.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time


def load():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def run(argv, stdout=subprocess.DEVNULL):
    """Wall seconds, peak resident MB, exit code and stdout (when captured) of one run."""
    start = time.perf_counter()
    child = subprocess.Popen(argv, stdout=stdout, stderr=subprocess.DEVNULL)
    out = child.stdout.read() if stdout == subprocess.PIPE else b""
    _, status, usage = os.wait4(child.pid, 0)
    seconds = time.perf_counter() - start
    child.returncode = os.waitstatus_to_exitcode(status)
    return seconds, usage.ru_maxrss / 1024, child.returncode, out


def spread(times):
    return f"{statistics.median(times):7.3f} s  [{min(times):.3f} - {max(times):.3f}]"


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--frame-audit", required=True, action="append",
                        help="a frame-audit binary (release), as PATH or LABEL=PATH; repeatable")
    parser.add_argument("--rerun", default="/work/shared/tools/rerun", help="the rerun CLI")
    parser.add_argument("--baseline", help="the chunk_decompression example binary (release)")
    parser.add_argument("--no-rerun", action="store_true", help="skip rerun (only the audit and the baseline)")
    parser.add_argument("-n", type=int, default=7, help="turns per program and bag (default 7)")
    parser.add_argument("bags", nargs="+")
    args = parser.parse_args()

    print(f"load average before: {load()}")
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        rrd = os.path.join(tmp, "convert.rrd")
        for bag in args.bags:
            audits = {}
            for given in args.frame_audit:
                label, _, path = given.rpartition("=")
                name = f"bag ({label})" if label else ("frame-audit bag" if len(args.frame_audit) == 1
                                                       else f"bag ({path})")
                audits[name] = [path, "bag", "--json", bag]
            programs = dict(audits)
            if not args.no_rerun:
                programs["rerun mcap convert"] = [args.rerun, "mcap", "convert", bag, "-o", rrd]
            if args.baseline:
                programs["chunk decompression"] = [args.baseline, bag]
            # Warm-up: the page cache, and what the bag holds.
            first = next(iter(audits))
            _, _, code, out = run(audits[first], stdout=subprocess.PIPE)
            try:
                summary = json.loads(out)["bag"]
                what = f"{summary['messages']} messages, {summary['transforms']} transforms"
            except (ValueError, KeyError):
                what = f"(no JSON report: exit {code})"
            for name, argv in programs.items():
                if name != first:
                    run(argv)
            times = {name: [] for name in programs}
            rss = {name: 0.0 for name in programs}
            codes = {name: set() for name in programs}
            for _ in range(args.n):
                for name, argv in programs.items():
                    seconds, mb, code, _ = run(argv)
                    times[name].append(seconds)
                    rss[name] = max(rss[name], mb)
                    codes[name].add(code)
            size_mb = os.path.getsize(bag) / 1e6
            print(f"\n{bag}: {size_mb:.1f} MB, {what}; {args.n} turns each")
            for name in programs:
                print(f"  {name:22} {spread(times[name])}  {rss[name]:6.0f} MB resident  "
                      f"exit {sorted(codes[name])}")
            for name in audits:
                audit = statistics.median(times[name])
                if "rerun mcap convert" in times:
                    convert = statistics.median(times["rerun mcap convert"])
                    worst = min(times["rerun mcap convert"]) / max(times[name])
                    best = max(times["rerun mcap convert"]) / min(times[name])
                    print(f"  {name} faster than the convert: {convert / audit:.2f}x (medians; "
                          f"{worst:.2f}x - {best:.2f}x from the extremes)")
                    results.append((bag, name, convert / audit))
                if "chunk decompression" in times:
                    base = statistics.median(times["chunk decompression"])
                    print(f"  {name} / chunk decompression: {audit / base:.2f}x (medians)")
    print(f"\nload average after: {load()}")
    for bag, name, ratio in results:
        print(f"{ratio:5.2f}x  {name} against the convert  {bag}")


if __name__ == "__main__":
    sys.exit(main())
