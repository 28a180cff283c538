"""frame_audit.bag: one bag's audit equals `frame-audit bag PATH --json`, the combined
report equals `frame-audit bag DIR --json`, errors are typed, the GIL is released."""

from __future__ import annotations

import threading
import time

import pytest

import frame_audit
from frame_audit import bag

from conftest import BAGS


@pytest.mark.parametrize(
    "name", ["clean.mcap", "fault_cycle.mcap", "clean_db3.db3", "clean_dir", "truncated.mcap"]
)
def test_audit_is_the_cli_json(cli, name):
    path = str(BAGS / name)
    _, expected = cli("bag", path, "--json")
    assert bag.audit(path) == expected


def test_options_are_the_cli_flags(cli):
    path = str(BAGS / "chain_delay.mcap")
    report = bag.audit(path, chain=("base_link", "map"), cache_s=2.5, wait_ms=20)
    _, expected = cli(
        "bag", path, "--chain", "base_link", "map", "--cache", "2.5", "--wait", "20", "--json"
    )
    assert report == expected
    assert report["chain"]["source"] == "base_link"
    # The flags change the audit: without the chain there is no chain report.
    assert "chain" not in bag.audit(path)


def test_tolerances_as_file_dict_and_flags(cli, tmp_path):
    path = str(BAGS / "fault_unit_plausibility.mcap")
    default = bag.audit(path)
    assert any(f["check"] == "unit_plausibility" for f in default["findings"])
    loose = bag.audit(path, robot_extent_m=1000.0)
    _, expected = cli("bag", path, "--robot-extent", "1000", "--json")
    assert loose == expected
    assert not any(f["check"] == "unit_plausibility" for f in loose["findings"])
    tolerances = tmp_path / "t.yaml"
    tolerances.write_text("robot_extent_m: 1000\n")
    assert bag.audit(path, tolerances=tolerances) == loose
    assert bag.audit(path, tolerances={"robot_extent_m": 1000}) == loose
    with pytest.raises(frame_audit.ToleranceError) as raised:
        bag.audit(path, tolerances={"robot_extend_m": 1000})
    assert raised.value.kind == "unknown"
    assert raised.value.field == "robot_extend_m"


def test_unknown_keyword_is_a_type_error():
    with pytest.raises(TypeError, match="wait_s"):
        bag.audit(str(BAGS / "clean.mcap"), wait_s=1.0)  # type: ignore[call-arg]


def test_bad_durations_are_refused_as_the_cli_does():
    with pytest.raises(ValueError, match="cache_s=-1"):
        bag.audit(str(BAGS / "clean.mcap"), cache_s=-1)
    with pytest.raises(ValueError, match="wait_ms=NaN"):
        bag.audit(str(BAGS / "clean.mcap"), wait_ms=float("nan"))


@pytest.mark.parametrize(
    "name,kind", [("garbage.mcap", "mcap"), ("empty.mcap", "empty"), ("no_such.mcap", "io")]
)
def test_unreadable_bag_raises_bag_error(name, kind):
    path = str(BAGS / name)
    with pytest.raises(frame_audit.BagError) as raised:
        bag.audit(path)
    error = raised.value
    assert isinstance(error, frame_audit.FrameAuditError)
    assert error.kind == kind
    assert error.path == path
    assert str(error) == error.message
    assert path in str(error)


def test_missing_chain_is_a_bag_error_with_the_frames():
    with pytest.raises(frame_audit.BagError) as raised:
        bag.audit(str(BAGS / "clean.mcap"), chain=("base_link", "no_such_frame"))
    assert raised.value.kind == "no_chain"
    assert raised.value.source_frame == "base_link"
    assert raised.value.target_frame == "no_such_frame"


def test_expand_paths_is_the_clis_expansion(cli, tmp_path):
    paths = bag.expand_paths(BAGS)
    _, fleet = cli("bag", str(BAGS), "--json")
    named = [b["bag"]["path"] for b in fleet["bags"]] + [e["bag"] for e in fleet["errors"]]
    assert sorted(paths) == sorted(named)
    assert str(BAGS / "clean_dir") in paths  # a rosbag2 directory is one bag
    assert bag.expand_paths(BAGS / "clean.mcap") == [str(BAGS / "clean.mcap")]
    # A path that does not exist stands for itself: its audit says why it is unreadable.
    assert bag.expand_paths(BAGS / "no_such.mcap") == [str(BAGS / "no_such.mcap")]
    with pytest.raises(frame_audit.BagError) as raised:
        bag.expand_paths(tmp_path)
    assert raised.value.kind == "no_bag"
    assert raised.value.path == str(tmp_path)


def test_fleet_report_is_the_clis_combined_report(cli):
    """The combined report from per-bag results, including unreadable bags, is the CLI's."""
    results = []
    for path in bag.expand_paths(BAGS):
        try:
            results.append((path, bag.audit(path)))
        except frame_audit.BagError as error:
            results.append((path, error))
    assert any(isinstance(r, frame_audit.BagError) for _, r in results)
    _, expected = cli("bag", str(BAGS), "--json")
    combined = bag.fleet_report(results)
    assert combined == expected
    assert len(combined["errors"]) >= 2  # garbage.mcap and empty.mcap
    severities = [f["severity"] for f in combined["findings"]]
    order = {"error": 0, "warn": 1, "info": 2}
    assert severities == sorted(severities, key=order.__getitem__)


def test_fleet_report_refuses_what_is_not_a_report():
    with pytest.raises(TypeError):
        bag.fleet_report([("a.mcap", 42)])  # type: ignore[list-item]
    with pytest.raises(ValueError, match="not a bag report"):
        bag.fleet_report([("a.mcap", {"bag": {}})])


def test_the_gil_is_released_during_an_audit():
    """Another Python thread runs while bags are audited. With a long switch interval a
    thread holding the GIL keeps it: this thread could then tick only when the worker
    gives the GIL away, which it does only inside the audit if the audit releases it."""
    import sys

    path = str(BAGS / "fast_noisy.mcap")
    window = {}

    def audit():
        window["start"] = time.perf_counter()
        while time.perf_counter() - window["start"] < 0.5:
            bag.audit(path)
        window["end"] = time.perf_counter()

    ticks = []
    interval = sys.getswitchinterval()
    sys.setswitchinterval(1.0)
    try:
        worker = threading.Thread(target=audit)
        worker.start()
        while worker.is_alive():
            ticks.append(time.perf_counter())
            time.sleep(0.001)
        worker.join()
    finally:
        sys.setswitchinterval(interval)
    inside = [t for t in ticks if window["start"] < t < window["end"]]
    assert len(inside) > 50, (len(inside), window["end"] - window["start"])
