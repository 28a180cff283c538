#!/usr/bin/env python3
"""The fleet's throughput and per-bag overhead against the single-process CLI.

    python python/benches/fleet.py --bag /tmp/fa-fleet-bench/robot50.mcap --bags 40 \\
        --cli /work/target-bench/release/frame-audit

On a local cluster of a head (no CPU) and two workers of one CPU each, all on loopback
(python/tests/fleet_cluster.py), it measures in turns, after one warm-up of each:

- **throughput**: ``frame-audit bag DIR --json`` on a folder of ``--bags`` bags (one
  process, rayon across the cores) against ``python -m frame_audit.fleet DIR --address
  ray://...`` on the same folder (the whole command: interpreter, connecting to the cluster,
  the tasks, the combining, writing the report). Both read the same page-cached file (the
  folder holds links to one bag), so neither waits on the disk;
- **per-bag overhead of the Ray path**: one bag at a time, the round trip of one Ray task
  (submit to result in the driver) against the same audit called in-process in the driver
  (``frame_audit.bag.audit``). The overhead is their difference: scheduling, the attempt
  registration, returning the report through the object store, and deserialising it.

It prints medians with min/max and the load average before and after; the bags are made by
benches/make_bench_bags.py and stay out of the repository.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))

from fleet_cluster import REPO, LoopbackCluster  # noqa: E402

# Driver code run inside the cluster's namespace for the per-bag overhead.
OVERHEAD = r"""
import json, os, sys, time
import ray
from frame_audit import bag, fleet
path, rounds, address = sys.argv[1], int(sys.argv[2]), sys.argv[3]
ray.init(address=address, logging_level="ERROR")
task = ray.remote(num_cpus=1, memory=fleet.TASK_MEMORY_BYTES, max_retries=fleet.MAX_RETRIES,
                  retry_exceptions=False)(fleet._audit_task)
attempts = ray.remote(num_cpus=0)(fleet._Attempts).remote()
cwd = os.getcwd()
ray.get(task.remote(0, path, cwd, {}, attempts))  # warm-up: a worker with the module loaded
rows = []
for i in range(rounds):
    t = time.perf_counter(); bag.audit(path); direct = time.perf_counter() - t
    t = time.perf_counter(); _, _, fact = ray.get(task.remote(i + 1, path, cwd, {}, attempts))
    trip = time.perf_counter() - t
    rows.append({"direct_s": direct, "task_s": trip, "audit_in_task_s": fact["audit_s"]})
print(json.dumps(rows))
"""


def load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def summary(values: list[float]) -> str:
    return f"median {statistics.median(values):.3f} s (min {min(values):.3f}, max {max(values):.3f})"


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--bag", type=Path, required=True, help="the bag each of the --bags entries links to")
    parser.add_argument("--bags", type=int, default=40)
    parser.add_argument("--cli", default=str(REPO / "target/release/frame-audit"))
    parser.add_argument("-n", "--rounds", type=int, default=3, help="rounds of the throughput runs")
    parser.add_argument("--overhead-rounds", type=int, default=7)
    parser.add_argument(
        "--worker-niceness",
        type=int,
        default=0,
        help="RAY_worker_niceness for the cluster: Ray runs its workers at nice 15 by default, "
        "so on a machine shared with other work they lose the CPU that the CLI (nice 0) gets; "
        "0 compares like with like",
    )
    args = parser.parse_args()

    folder = Path(tempfile.mkdtemp(prefix="fa-fleet-bags-"))
    for i in range(args.bags):
        os.symlink(args.bag.resolve(), folder / f"bag{i:03d}.mcap")
    size_mb = args.bag.stat().st_size / 1e6
    print(f"{args.bags} links to {args.bag} ({size_mb:.1f} MB) in {folder}")
    print(f"load average before: {load()}")
    started = time.monotonic()
    cluster = LoopbackCluster(workers=2, extra_env={"RAY_worker_niceness": str(args.worker_niceness)})
    print(f"workers at nice {args.worker_niceness}, the CLI at nice {os.nice(0)}")
    print(f"cluster of a head and two 1-CPU workers up in {time.monotonic() - started:.1f} s")
    try:
        cli_times, fleet_times = [], []
        out = folder.parent / (folder.name + "-report.json")
        fleet_argv = [sys.executable, "-m", "frame_audit.fleet", str(folder), "--address",
                      cluster.address, "--out", str(out)]
        for round_ in range(args.rounds + 1):
            t = time.perf_counter()
            cli = subprocess.run([args.cli, "bag", str(folder), "--json"], capture_output=True, text=True)
            cli_s = time.perf_counter() - t
            t = time.perf_counter()
            done = cluster.run(fleet_argv, timeout_s=1800, capture_output=True, text=True)
            fleet_s = time.perf_counter() - t
            if done.returncode not in (0, 1):
                print(done.stderr[-3000:])
                return 1
            report = json.loads(out.read_text())
            same = {k: report[k] for k in ("bags", "errors", "findings")} == json.loads(cli.stdout)
            print(f"round {round_}{' (warm-up)' if round_ == 0 else ''}: cli {cli_s:.3f} s, fleet {fleet_s:.3f} s"
                  f" (tasks and combining {report['ray']['wall_s']:.3f} s), same report: {same}")
            if not same:
                return 1
            if round_:
                cli_times.append(cli_s)
                fleet_times.append(fleet_s)
            # Where the fleet's time went: each worker's audits against the tasks' wall time.
            ray_facts = report["ray"]
            for node in ray_facts["nodes"]:
                if node["bags"]:
                    mine = [b for b in ray_facts["bags"] if b["node_id"] == node["node_id"]]
                    busy = sum(b["audit_s"] for b in mine)
                    register = statistics.median(b["register_s"] for b in mine)
                    print(f"  node {node['node_id'][:8]}: {node['bags']} bags, audits {busy:.3f} s"
                          f" of {ray_facts['wall_s']:.3f} s ({100 * busy / ray_facts['wall_s']:.0f} % busy),"
                          f" registering an attempt: median {1000 * register:.1f} ms")
        cli_m, fleet_m = statistics.median(cli_times), statistics.median(fleet_times)
        print(f"cli   bag DIR: {summary(cli_times)}: {args.bags / cli_m:.2f} bags/s, {args.bags * size_mb / cli_m:.0f} MB/s")
        print(f"fleet on Ray : {summary(fleet_times)}: {args.bags / fleet_m:.2f} bags/s, {args.bags * size_mb / fleet_m:.0f} MB/s")
        print(f"fleet / cli time: {fleet_m / cli_m:.2f}")

        done = cluster.run([sys.executable, "-c", OVERHEAD, str(args.bag), str(args.overhead_rounds),
                            cluster.address], timeout_s=1800, capture_output=True, text=True)
        if done.returncode != 0:
            print(done.stderr[-3000:])
            return 1
        rows = json.loads(done.stdout.strip().splitlines()[-1])
        direct = [r["direct_s"] for r in rows]
        trip = [r["task_s"] for r in rows]
        inside = [r["audit_in_task_s"] for r in rows]
        over = [r["task_s"] - r["audit_in_task_s"] for r in rows]
        over_direct = statistics.median(trip) - statistics.median(direct)
        print(f"one bag, in-process bag.audit: {summary(direct)}")
        print(f"one bag, the audit inside the Ray task: {summary(inside)}")
        print(f"one bag, the Ray task's round trip: {summary(trip)}")
        print(f"per-bag overhead, round trip - audit in the task: {summary(over)}, "
              f"{100 * statistics.median(over) / statistics.median(inside):.1f} % of the audit")
        print(f"per-bag overhead, round trip - in-process audit: {over_direct:.3f} s, "
              f"{100 * over_direct / statistics.median(direct):.1f} % of the audit")
    finally:
        cluster.stop()
        for link in folder.iterdir():
            link.unlink()
        folder.rmdir()
    print(f"load average after: {load()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
