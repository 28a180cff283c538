"""The fleet audit: many bags on a Ray cluster, one combined report.

    python -m frame_audit.fleet PATHS... [--address ray://HOST:PORT] [--out report.json]
                                         [--findings findings.parquet]

Each bag is one Ray task that runs the Rust audit (``frame_audit.bag.audit``, which releases
the GIL). A split rosbag2 directory (a folder with ``metadata.yaml``) is ONE bag and one
task: its files share the statics that only the first file holds, so a file audited alone
would lose them. Paths expand exactly as ``frame-audit bag PATHS`` expands them
(``frame_audit.bag.expand_paths``).

The results stream back as tasks finish (``ray.wait``) and are combined in Rust by
``frame_audit.bag.fleet_report``, the same code ``frame-audit bag PATHS --json`` uses, so
the report's ``bags``, ``errors`` and ``findings`` are that command's. Ray's own facts go
under one more key, ``"ray"`` (docs/fleet.md describes it): the nodes, each bag's
attempts, and which bags were retried.

A bag that cannot be read is a line in ``errors``, as in the CLI. A worker process that dies
while it audits a bag costs a retry of that bag's task (Ray retries a task whose worker died
up to ``MAX_RETRIES`` times); each attempt registers itself with a small actor first, so
the report can say which bags needed more than one.

Without ``--address`` it starts a local Ray instance (``ray.init(address="local")``, never
an existing cluster) and ``ray.shutdown()`` stops exactly that instance.

Memory: each task reserves ``TASK_MEMORY_BYTES`` of Ray's ``memory`` resource, so Ray
schedules no more audits on a node than its memory holds. The audit itself streams a bag
chunk by chunk: its resident memory is 15-20 MB for bags of 66 MB (docs/performance.md),
plus 24 bytes per transform and per sensor message for bags that carry sensor data (85 MB
for 2.4 M transforms and a camera); a Ray worker process adds about 100 MB. The reservation
is a scheduling bound, not a hard limit: Ray's memory monitor kills a task that takes a
node's memory, which then counts as a retry.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import secrets
import sys
import time
from typing import Any, Iterable, Optional, Sequence

from . import bag as _bag

log = logging.getLogger("frame_audit.fleet")

# Ray's `memory` resource each audit task reserves, bytes (see the module's docstring).
TASK_MEMORY_BYTES = 512 * 1024 * 1024
# How often Ray re-runs a task whose worker process died.
MAX_RETRIES = 3
# How many times a driver tries to connect to a cluster (see _connect).
CONNECT_ATTEMPTS = 3
# Tasks in flight per CPU of the cluster: enough to keep every CPU busy while results
# stream back, few enough that thousands of bags do not queue thousands of results.
IN_FLIGHT_PER_CPU = 4
# The columns of the findings table, in order (docs/fleet.md).
FINDING_COLUMNS = (
    "bag",
    "check",
    "severity",
    "parent",
    "child",
    "count",
    "first_log_time_ns",
    "last_log_time_ns",
    "message",
)


def _import_ray():
    try:
        import ray
    except ImportError as e:  # pragma: no cover - the message is the point
        raise SystemExit(
            "frame_audit.fleet needs Ray: pip install 'ray[default]==2.60.0' ('pyarrow==26.0.1' "
            f"for --findings) ({e})"
        ) from e
    return ray


class _Attempts:
    """Ray actor: every attempt of every task registers here before it audits, so a
    retried bag shows as two attempts, with the node and pid of each."""

    def __init__(self) -> None:
        self._by_bag: dict[int, list[dict[str, Any]]] = {}

    def begin(self, index: int, node_id: str, pid: int) -> int:
        attempts = self._by_bag.setdefault(index, [])
        attempts.append({"node_id": node_id, "pid": pid})
        return len(attempts)

    def all(self) -> dict[int, list[dict[str, Any]]]:
        return self._by_bag


def _audit_task(index: int, bag_path: str, cwd: str, options: dict, attempts) -> tuple:
    """One bag, on a worker: the report as a dict, or the library's error message."""
    import ray

    from . import BagError
    from . import bag as bag_module

    context = ray.get_runtime_context()
    registering = time.perf_counter()
    attempt = ray.get(attempts.begin.remote(index, context.get_node_id(), os.getpid()))
    register_s = time.perf_counter() - registering
    # The path is the user's, relative to the driver's directory as in the CLI, so the
    # report names it as `frame-audit bag` does (on a cluster, paths are on shared storage).
    if os.path.isdir(cwd):
        os.chdir(cwd)
    started = time.perf_counter()
    try:
        outcome: Any = bag_module.audit(bag_path, **options)
    except BagError as e:
        outcome = str(e)
    audit_s = time.perf_counter() - started
    return index, outcome, {"attempt": attempt, "audit_s": audit_s, "register_s": register_s}


def expand(paths: Iterable[str]) -> tuple[list[str], list[tuple[str, str]]]:
    """The bags the paths stand for, as the CLI expands them, and the paths that stand for
    none (path, the library's message)."""
    from . import BagError

    bags: list[str] = []
    unreadable: list[tuple[str, str]] = []
    for path in paths:
        try:
            bags.extend(_bag.expand_paths(str(path)))
        except BagError as e:
            unreadable.append((str(getattr(e, "path", path)), str(e)))
    return bags, unreadable


def _local_auth_env() -> None:
    """Ray >= 2.5x turns token authentication on for a new local instance and, without a
    token, writes one to ~/.ray/auth_token. The local instance here gets a fresh token in
    this process's environment instead (its own processes inherit it), unless the user
    chose a mode or a token."""
    if any(v in os.environ for v in ("RAY_AUTH_MODE", "RAY_AUTH_TOKEN", "RAY_AUTH_TOKEN_PATH")):
        return
    os.environ["RAY_AUTH_MODE"] = "token"
    os.environ["RAY_AUTH_TOKEN"] = secrets.token_hex(32)
    if "ray" in sys.modules:
        # Ray reads its configuration when imported: re-read it, as Ray itself does when it
        # turns token authentication on (authentication_token_setup._enable_token_auth).
        from ray._raylet import Config

        Config.initialize("")


def _connect(ray, address: str) -> None:
    """Connects to a running cluster. Ray Client (ray://) sometimes fails a new driver's
    first connection ("Starting Ray client server failed": the per-driver server process
    exits at once, and the next connection works), so a refused connection is tried again,
    CONNECT_ATTEMPTS times in all."""
    for attempt in range(1, CONNECT_ATTEMPTS + 1):
        try:
            ray.init(address=address, logging_level="ERROR")
            return
        except ConnectionError as e:
            if attempt == CONNECT_ATTEMPTS:
                raise
            log.warning("connecting to %s failed (%s), trying again", address, str(e).splitlines()[0])
            ray.shutdown()
            time.sleep(1.0)


def run(
    paths: Sequence[str],
    address: Optional[str] = None,
    options: Optional[dict] = None,
    progress=None,
) -> dict:
    """Audits the bags ``paths`` stand for on Ray and returns the combined report.

    ``address``: a running cluster (``ray://HOST:PORT`` or ``HOST:PORT``); ``None`` starts
    a local Ray instance and stops it afterwards. ``options``: ``frame_audit.bag.audit``'s
    keyword arguments, the same for every bag. ``progress``: called with a line per
    finished bag (``None``: logged).
    """
    owned = address is None
    if owned:
        _local_auth_env()
    ray = _import_ray()
    options = dict(options or {})
    bags, unreadable = expand(paths)
    started = time.perf_counter()
    if owned:
        ray.init(address="local", include_dashboard=False, logging_level="ERROR")
    else:
        _connect(ray, address)
    try:
        facts = _run_tasks(ray, bags, options, progress)
    finally:
        # Disconnects from a cluster it was given; stops the local instance it started.
        ray.shutdown()
    results: list[tuple[str, Any]] = [(bag, facts["outcomes"][i]) for i, bag in enumerate(bags)]
    # The CLI lists paths that expand to no bag after the audited bags' errors.
    results.extend(unreadable)
    report = _bag.fleet_report(results)
    report["ray"] = {
        "ray_version": ray.__version__,
        "address": address if address is not None else "local",
        "task_memory_bytes": TASK_MEMORY_BYTES,
        "max_retries": MAX_RETRIES,
        "wall_s": time.perf_counter() - started,
        "nodes": facts["nodes"],
        "bags": facts["bags"],
        "retried": [b["bag"] for b in facts["bags"] if b["attempts"] > 1],
    }
    return report


def _run_tasks(ray, bags: list[str], options: dict, progress) -> dict:
    task = ray.remote(
        num_cpus=1,
        memory=TASK_MEMORY_BYTES,
        max_retries=MAX_RETRIES,
        retry_exceptions=False,
    )(_audit_task)
    attempts = ray.remote(num_cpus=0)(_Attempts).remote()
    # Wait for the actor's process: a first attempt must not spend its time (and so risk
    # its worker) waiting for the actor to start before it has registered.
    ray.get(attempts.all.remote())
    cwd = os.getcwd()
    cpus = max(1, int(ray.cluster_resources().get("CPU", 1)))
    in_flight_max = cpus * IN_FLIGHT_PER_CPU
    outcomes: list[Any] = [None] * len(bags)
    per_bag: list[dict[str, Any]] = [{} for _ in bags]
    submitted_at: dict[int, float] = {}
    pending: dict[Any, int] = {}
    queue = list(range(len(bags)))
    queue.reverse()
    done_count = 0
    while queue or pending:
        while queue and len(pending) < in_flight_max:
            i = queue.pop()
            # The task's name is its process title while it runs (`ray::audit NAME`): a
            # person (or the fault test) finds the worker of a bag by it.
            ref = task.options(name=f"audit {os.path.basename(bags[i].rstrip('/'))}").remote(
                i, bags[i], cwd, options, attempts
            )
            pending[ref] = i
            submitted_at[i] = time.perf_counter()
        ready, _ = ray.wait(list(pending), num_returns=1)
        for ref in ready:
            i = pending.pop(ref)
            try:
                _, outcome, fact = ray.get(ref)
            except (
                ray.exceptions.WorkerCrashedError,
                ray.exceptions.OutOfMemoryError,
                ray.exceptions.NodeDiedError,
                ray.exceptions.ObjectLostError,
            ) as e:
                # Every retry lost its worker: the bag is a line in the report, the job goes on.
                outcome = (
                    f"{bags[i]}: not audited: Ray lost the task's worker "
                    f"{MAX_RETRIES + 1} times ({type(e).__name__})"
                )
                fact = {"attempt": None, "audit_s": None, "register_s": None}
            outcomes[i] = outcome
            per_bag[i] = {
                "bag": bags[i],
                "audit_s": fact["audit_s"],
                "register_s": fact["register_s"],
                "task_s": time.perf_counter() - submitted_at[i],
                "error": isinstance(outcome, str),
            }
            done_count += 1
            line = f"[{done_count}/{len(bags)}] {bags[i]}: " + (
                "unreadable" if isinstance(outcome, str) else f"{fact['audit_s']:.3f} s"
            )
            if progress is not None:
                progress(line)
            else:
                log.info(line)
    registered = ray.get(attempts.all.remote()) if bags else {}
    nodes = {n["NodeID"]: n for n in ray.nodes() if n.get("Alive")}
    bags_on_node: dict[str, int] = {}
    for i, entry in enumerate(per_bag):
        tries = registered.get(i, [])
        entry["attempts"] = len(tries)
        entry["node_id"] = tries[-1]["node_id"] if tries else None
        entry["pids"] = [t["pid"] for t in tries]
        entry["nodes"] = [t["node_id"] for t in tries]
        if entry["node_id"]:
            bags_on_node[entry["node_id"]] = bags_on_node.get(entry["node_id"], 0) + 1
    node_facts = [
        {
            "node_id": node_id,
            "address": node.get("NodeManagerAddress"),
            "cpus": node.get("Resources", {}).get("CPU", 0.0),
            "bags": bags_on_node.get(node_id, 0),
        }
        for node_id, node in sorted(nodes.items())
    ]
    return {"outcomes": outcomes, "bags": per_bag, "nodes": node_facts}


def write_findings(report: dict, path: str) -> int:
    """Writes the report's findings to Parquet, one row per finding; returns the rows."""
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError as e:
        raise SystemExit(f"--findings needs pyarrow: pip install 'pyarrow==26.0.1' ({e})") from e
    schema = pa.schema(
        [
            ("bag", pa.string()),
            ("check", pa.string()),
            ("severity", pa.string()),
            ("parent", pa.string()),
            ("child", pa.string()),
            ("count", pa.int64()),
            ("first_log_time_ns", pa.int64()),
            ("last_log_time_ns", pa.int64()),
            ("message", pa.string()),
        ]
    )
    findings = report["findings"]
    columns = {name: [f.get(name) for f in findings] for name in FINDING_COLUMNS}
    pq.write_table(pa.table(columns, schema=schema), path)
    return len(findings)


def exit_status(report: dict) -> int:
    """The CLI's: 2 when a bag could not be read, 1 when a finding is a warning or an
    error, else 0."""
    if report["errors"]:
        return 2
    if any(f["severity"] in ("warn", "error") for f in report["findings"]):
        return 1
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m frame_audit.fleet",
        description="Audit many bags on a Ray cluster into one report "
        "(the bags, errors and findings of `frame-audit bag PATHS --json`, plus \"ray\").",
    )
    parser.add_argument(
        "paths", nargs="+", metavar="PATHS", help=".mcap/.db3 files, rosbag2 directories, folders of bags"
    )
    parser.add_argument(
        "--address", help="a running Ray cluster, ray://HOST:PORT (default: start a local Ray instance)"
    )
    parser.add_argument("--out", help="write the JSON report here (default: standard output)")
    parser.add_argument("--findings", help="write the findings table here, as Parquet")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s", stream=sys.stderr)
    report = run(args.paths, address=args.address)
    text = json.dumps(report, indent=2)
    if args.out:
        with open(args.out, "w") as f:
            f.write(text + "\n")
    else:
        print(text)
    if args.findings:
        rows = write_findings(report, args.findings)
        log.info("findings: %d rows in %s", rows, args.findings)
    for error in report["errors"]:
        print(f"frame_audit.fleet: {error['error']}", file=sys.stderr)
    retried = report["ray"]["retried"]
    if retried:
        log.info("retried after a lost worker: %s", ", ".join(retried))
    return exit_status(report)


if __name__ == "__main__":
    sys.exit(main())
