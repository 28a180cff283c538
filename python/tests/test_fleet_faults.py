"""A worker killed mid-run costs a retry, not a bag.

The fleet audits a folder of small bags and one big one (tests/bags/make_bags.py's fleet
bag: 12,001 messages of 200 transforms, 2.4 M transforms). While a worker process runs the
big bag's task (Ray titles it ``ray::audit big.mcap``), the test kills it by its pid; the
report must still cover every bag, name the big one as retried with the killed pid among
its attempts, and equal the CLI's report.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from fleet_cluster import (
    REPO,
    RUN_TIMEOUT_S,
    cli_report,
    cluster_or_skip,
    fleet_command,
    fleet_tests_required,
    normalised,
)

SMALL = ["clean.mcap", "clean_db3.db3", "split_statics_first", "fault_two_parents.mcap", "truncated.mcap"]


def wait_until_open(process, path: Path, timeout_s: float) -> bool:
    """Whether ``process`` opens (or maps) ``path`` within ``timeout_s``."""
    wanted = str(path)
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            if any(f.path == wanted for f in process.open_files()) or any(
                m.path == wanted for m in process.memory_maps()
            ):
                return True
        except Exception:  # the process ended: it can no longer open anything
            return False
        time.sleep(0.002)
    return False


@pytest.fixture(scope="module")
def big_bag(tmp_path_factory) -> Path:
    """``FRAME_AUDIT_BIG_BAG``, or the fleet bag made here (about 40 s; needs rosbags and
    mcap, which CI's fleet venv installs; missing, they skip the test, or fail it when
    FRAME_AUDIT_FLEET_TESTS=1)."""
    given = os.environ.get("FRAME_AUDIT_BIG_BAG")
    if given:
        return Path(given)
    try:
        import mcap  # noqa: F401
        import rosbags  # noqa: F401
    except ImportError as e:
        message = f"making the big bag needs rosbags and mcap ({e})"
        if fleet_tests_required():
            pytest.fail(message, pytrace=False)
        pytest.skip(message)
    path = tmp_path_factory.mktemp("big") / "big.mcap"
    subprocess.run(
        [sys.executable, str(REPO / "tests/bags/make_bags.py"), "--fleet", str(path)],
        check=True,
        timeout=600,
    )
    return path


@pytest.fixture(scope="module")
def cluster():
    c = cluster_or_skip(workers=2)
    try:
        yield c
    finally:
        c.stop()


def test_a_worker_killed_mid_audit_costs_a_retry_not_a_bag(cluster, big_bag, tmp_path):
    folder = tmp_path / "bags"
    folder.mkdir()
    for name in SMALL:
        source = REPO / "tests/data/bags" / name
        (shutil.copytree if source.is_dir() else shutil.copy)(source, folder / name)
    os.symlink(big_bag, folder / "big.mcap")
    out = tmp_path / "report.json"

    # The GCS address, as a driver on a node of the cluster connects (test_fleet.py goes
    # through Ray Client's ray://).
    driver = cluster.popen(
        fleet_command([str(folder)], "--address", cluster.address, "--out", str(out)),
        cwd=tmp_path,
    )
    worker = cluster.worker_running("audit big.mcap", timeout_s=120)
    assert worker is not None, "no worker ever ran the big bag's task"
    # Kill it once the Rust audit has the bag open: the attempt registers before that
    # (importing the package on a fresh worker burns CPU too, so CPU time tells nothing).
    # The pid is a process of this cluster (worker_running looks nowhere else).
    assert wait_until_open(worker, big_bag.resolve(), timeout_s=60), "the task never opened the bag"
    killed_pid = worker.pid
    os.kill(killed_pid, signal.SIGKILL)
    assert driver.wait(timeout=RUN_TIMEOUT_S) in (0, 1)

    report = json.loads(out.read_text())
    expected, _ = cli_report([str(folder)], tmp_path)
    # Every bag is covered, with the numbers the single-process audit gives.
    assert normalised(report) == normalised(expected)
    assert len(report["bags"]) == len(SMALL) + 1 and not report["errors"]

    # And the report says which bag was retried, and that the killed worker was its first try.
    big = str(folder / "big.mcap")
    assert report["ray"]["retried"] == [big]
    (entry,) = [b for b in report["ray"]["bags"] if b["bag"] == big]
    assert entry["attempts"] >= 2
    assert entry["pids"][0] == killed_pid and killed_pid not in entry["pids"][1:]
    others = [b for b in report["ray"]["bags"] if b["bag"] != big]
    assert all(b["attempts"] == 1 for b in others)
