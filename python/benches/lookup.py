"""How long a lookup through 5 edges takes from Python, next to the Rust lookup on the
same tree: the median per call over repeated timeit runs.

    python python/benches/lookup.py            # against a release build of the package

The tree: a chain e0 <- e1 <- ... <- e5 of 5 dynamic edges holding 1000 samples each (the
Rust benchmarks' workload, benches/tree.rs), looked up as e0_from_e5 at times inside the
buffer. Build the package in release first (python/README.md says how); a debug build
measures the debug build.
"""

from __future__ import annotations

import argparse
import math
import random
import statistics
import timeit

import numpy as np

import frame_audit
from frame_audit import FrameTree, Transform

EDGES = 5
SAMPLES = 1000


def chain_tree() -> FrameTree:
    rng = random.Random(7)
    tree = FrameTree()
    for edge in range(EDGES):
        for i in range(SAMPLES):
            angle = rng.uniform(-math.pi, math.pi)
            tree.set_transform(
                Transform(
                    f"e{edge}",
                    f"e{edge + 1}",
                    translation=[rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)],
                    quat_xyzw=[0.0, 0.0, math.sin(angle / 2), math.cos(angle / 2)],
                    stamp=1_000_000_000 + i * 10_000_000,
                )
            )
    return tree


def median_per_call_us(stmt, number: int, repeat: int) -> float:
    runs = timeit.repeat(stmt, number=number, repeat=repeat)
    return statistics.median(runs) / number * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--number", type=int, default=20_000, help="lookups per timeit run")
    parser.add_argument("--repeat", type=int, default=15, help="timeit runs (the median is reported)")
    args = parser.parse_args()

    tree = chain_tree()
    lookup = tree.lookup
    at_s = 1.0 + (SAMPLES - 1) * 0.01 * 0.5 + 0.003  # between two samples
    at_ns = int(round(at_s * 1e9))
    times_ns = [1_000_000_000 + random.Random(1).randrange(0, (SAMPLES - 1) * 10_000_000) for _ in range(1000)]
    times_iter = iter(times_ns * (args.number * args.repeat // len(times_ns) + 2))

    results = {
        "lookup(target, source, float seconds)": median_per_call_us(
            lambda: lookup("e0", "e5", at_s), args.number, args.repeat
        ),
        "lookup(target, source, int nanoseconds)": median_per_call_us(
            lambda: lookup("e0", "e5", at_ns), args.number, args.repeat
        ),
        "lookup(target, source) latest": median_per_call_us(
            lambda: lookup("e0", "e5"), args.number, args.repeat
        ),
        "lookup at random times (int ns)": median_per_call_us(
            lambda: lookup("e0", "e5", next(times_iter)), args.number, args.repeat
        ),
    }
    times = np.array(times_ns, dtype=np.int64)
    batch = median_per_call_us(lambda: tree.lookup_at_times("e0", "e5", times), 20, args.repeat)
    results["lookup_at_times, per time (1000 random times)"] = batch / len(times_ns)
    rust_runs = [
        frame_audit._native.time_rust_lookups(tree, "e0", "e5", times_ns, args.number) / args.number * 1e6
        for _ in range(args.repeat)
    ]
    results["Rust FrameTree::lookup, random times (same tree)"] = statistics.median(rust_runs)

    print(f"lookup through {EDGES} edges, {SAMPLES} samples each; median of {args.repeat} runs")
    for name, us in results.items():
        print(f"  {name:52s} {us:7.3f} us")


if __name__ == "__main__":
    main()
