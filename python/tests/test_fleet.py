"""The fleet on a Ray cluster of a head and two workers, on loopback only: its report is the
CLI's, its findings table reads back, and a local instance stops exactly its processes.

The cluster (fleet_cluster.py) starts once for this module; each test runs the fleet as a
person does, ``python -m frame_audit.fleet``, inside the cluster's network namespace.
"""

from __future__ import annotations

import json
import time

import pytest

from fleet_cluster import (
    REPO,
    RUN_TIMEOUT_S,
    cli_report,
    cluster_or_skip,
    fleet_command,
    normalised,
)

# Every test bag, readable or not, plus a path that stands for no bag: the fleet must list
# the unreadable ones in `errors` exactly as the CLI does, and still audit the rest.
BAGS = "tests/data/bags"
MISSING = "tests/data/bags/no_such_bag.mcap"


@pytest.fixture(scope="module")
def cluster():
    c = cluster_or_skip(workers=2)
    try:
        yield c
    finally:
        c.stop()


def test_the_fleet_report_is_the_clis_on_every_test_bag(cluster, tmp_path):
    out = tmp_path / "report.json"
    findings = tmp_path / "findings.parquet"
    # A folder that holds no bag: the CLI lists it in `errors` without auditing anything.
    empty = tmp_path / "no_bags_here"
    empty.mkdir()
    paths = [BAGS, MISSING, str(empty)]
    done = cluster.run(
        fleet_command(
            paths,
            "--address",
            cluster.client_address,
            "--out",
            str(out),
            "--findings",
            str(findings),
        ),
        timeout_s=RUN_TIMEOUT_S,
        cwd=REPO,
        capture_output=True,
        text=True,
    )
    expected, expected_status = cli_report(paths, REPO)
    assert done.returncode == expected_status, done.stderr[-3000:]
    report = json.loads(out.read_text())

    assert normalised(report) == normalised(expected)
    # The comparison covers something: readable bags with findings, and unreadable ones.
    assert len(report["bags"]) >= 30 and report["findings"]
    errored = [e["bag"] for e in report["errors"]]
    assert {MISSING, f"{BAGS}/garbage.mcap"} <= set(errored)
    assert errored[-1] == str(empty)
    # A split rosbag2 directory is one bag, not one per file.
    assert f"{BAGS}/split_statics_first" in [b["bag"]["path"] for b in report["bags"]]

    # One task per bag the paths stand for; the empty folder never reached Ray.
    ray_facts = report["ray"]
    audited = [b["bag"] for b in ray_facts["bags"]]
    readable = [b["bag"]["path"] for b in report["bags"]]
    assert sorted(audited) == sorted(readable + errored[:-1])
    assert [b["bag"] for b in ray_facts["bags"] if b["error"]] == errored[:-1]
    assert all(b["attempts"] == 1 for b in ray_facts["bags"]), ray_facts["bags"]
    assert ray_facts["retried"] == []
    # Three nodes, all on loopback; the head has no CPU, so the two workers audited it all.
    assert len(ray_facts["nodes"]) == 3
    assert {n["address"] for n in ray_facts["nodes"]} == {"127.0.0.1"}
    workers = {n["node_id"] for n in ray_facts["nodes"] if n["cpus"] > 0}
    assert len(workers) == 2
    assert {b["node_id"] for b in ray_facts["bags"]} <= workers
    assert sum(n["bags"] for n in ray_facts["nodes"]) == len(ray_facts["bags"])

    # The findings table: one row per finding of the report, with its fields.
    import pyarrow.parquet as pq

    table = pq.read_table(findings)
    assert table.column_names == [
        "bag",
        "check",
        "severity",
        "parent",
        "child",
        "count",
        "first_log_time_ns",
        "last_log_time_ns",
        "message",
    ]
    rows = table.to_pylist()
    assert len(rows) == len(expected["findings"])
    for row, finding in zip(rows, expected["findings"]):
        assert row == {name: finding.get(name) for name in table.column_names}
    # Queryable as a table: the bags with an error-severity finding.
    with_errors = {r["bag"] for r in rows if r["severity"] == "error"}
    assert with_errors == {f["bag"] for f in expected["findings"] if f["severity"] == "error"}
    assert with_errors


def test_without_an_address_it_starts_a_local_instance_and_stops_exactly_it(cluster, tmp_path):
    import psutil

    paths = [f"{BAGS}/clean.mcap", f"{BAGS}/split_db3", f"{BAGS}/garbage.mcap"]
    out = tmp_path / "report.json"
    # In the cluster's namespace too, so that the local instance stays on loopback.
    driver = cluster.popen(fleet_command(paths, "--out", str(out)), cwd=REPO)
    seen: dict[int, psutil.Process] = {}
    deadline = time.monotonic() + RUN_TIMEOUT_S
    while driver.poll() is None and time.monotonic() < deadline:
        try:
            for child in psutil.Process(driver.pid).children(recursive=True):
                seen[child.pid] = child
        except psutil.NoSuchProcess:
            pass
        time.sleep(0.1)
    assert driver.wait(timeout=10) == 2  # garbage.mcap is unreadable, as for the CLI
    # It started its own Ray processes (a GCS and a raylet at least)...
    names = " ".join(p.name() for p in seen.values() if p.is_running())
    assert len(seen) >= 2, names
    # ...and none is left once it has exited, while the cluster it did not start runs on.
    _, alive = psutil.wait_procs(list(seen.values()), timeout=30)
    assert alive == [], [(p.pid, p.name()) for p in alive]
    assert cluster.nodes_alive()

    expected, _ = cli_report(paths, REPO)
    report = json.loads(out.read_text())
    assert normalised(report) == normalised(expected)
    assert report["ray"]["address"] == "local"
