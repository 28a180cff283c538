"""frame_audit.check, frame_audit.diagnose and frame_audit.spec on the repository's data,
real robot descriptions included: a correct robot gets no warning."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import frame_audit
from frame_audit import FrameTree, Transform, check, diagnose, spec

from conftest import DATA

REAL_URDFS = sorted((DATA / "urdf" / "real").glob("*.urdf"))


def test_audit_transform_names_millimetres_declared_as_metres():
    mount = Transform("base_link", "camera_link", translation=[120.75, 0.0, 310.0], quat_xyzw=[0, 0, 0, 1])
    findings = check.audit_transform(mount)
    assert findings[0]["check"] == "unit_plausibility"
    assert findings[0]["subject"]["into"] == "base_link"
    assert findings[0]["subject"]["from"] == "camera_link"
    # Declared in millimetres, the same numbers are a plausible mount.
    right = Transform("base_link", "camera_link", translation=[120.75, 0.0, 310.0], quat_xyzw=[0, 0, 0, 1], unit="mm")
    assert check.audit_transform(right) == []
    # A robot that is 500 m long takes them as metres: the flag changes the verdict.
    assert check.audit_transform(mount, robot_extent_m=500.0) == []


def test_audit_chain_checks_hops_units_and_stamps():
    a = Transform("map", "odom", translation=[1, 0, 0], quat_xyzw=[0, 0, 0, 1], stamp=1.0)
    b = Transform("odom", "base_link", translation=[100, 0, 0], quat_xyzw=[0, 0, 0, 1], unit="mm", stamp=1.0)
    findings = check.audit_chain([a, b])
    assert [f["check"] for f in findings] == ["mixed_units"]
    aged = check.audit_chain([a, b], query=5.0)
    stale = [f for f in aged if f["check"] == "stamp_age"]
    assert stale and {f["hop"] for f in stale} == {0, 1}
    with pytest.raises(frame_audit.TransformError) as raised:
        check.audit_chain([b, a])
    assert raised.value.kind == "frame_mismatch"
    with pytest.raises(frame_audit.ToleranceError):
        check.audit_transform(a, tolerances={"no_such_tolerance": 1})


def test_diagnose_names_the_edge_and_the_mistake():
    tree = FrameTree()
    tree.set_static_transform(Transform("base_link", "lidar", translation=[250.0, 0.0, 400.0], quat_xyzw=[0, 0, 0, 1]))
    found = diagnose(tree, "base_link", "lidar", [([2.0, 1.0, 0.0], [2.25, 1.0, 0.4])], at=0)
    assert found["explained"] is True
    best = found["hypotheses"][0]
    assert best["mistake"] == "translation_mm_as_m"
    assert best["residual_after_m"] < 1e-9


def test_diagnose_errors_are_typed():
    tree = FrameTree()
    tree.set_static_transform(Transform("base_link", "lidar"))
    with pytest.raises(frame_audit.DiagnoseError) as raised:
        diagnose(tree, "base_link", "lidar", [])
    assert raised.value.kind == "no_points"
    with pytest.raises(frame_audit.DiagnoseError) as raised:
        diagnose(tree, "base_link", "lidar", [([float("nan"), 0, 0], [0, 0, 0])])
    assert raised.value.kind == "non_finite_point"
    assert raised.value.index == 0
    with pytest.raises(frame_audit.TreeError) as raised:
        diagnose(tree, "base_link", "lidr", [([0, 0, 0], [0, 0, 0])])
    assert raised.value.frame == "lidr"
    with pytest.raises(frame_audit.TransformError):
        diagnose(tree, "base_link", "lidar", [([0, 0], [0, 0, 0])])


def test_spec_reads_a_tree_file():
    tree = spec.read(DATA / "robot.yaml")
    assert {"map", "odom", "base_link", "camera_link", "camera_optical_frame"} <= set(tree.frames())
    mount = tree.lookup("base_link", "camera_link", 1.0)
    # Declared in millimetres in the file: metres in the tree.
    np.testing.assert_allclose(mount.matrix()[:3, 3], [0.12075, 0.0, 0.31])


@pytest.mark.parametrize("urdf", REAL_URDFS, ids=[p.stem for p in REAL_URDFS])
def test_real_robots_get_no_warning(urdf: Path):
    tree = spec.read(urdf)
    frames = tree.frames()
    assert len(frames) > 5
    warned = []
    for frame in frames:
        for parent in frames:
            if parent != frame and tree.can_transform(parent, frame):
                edge = tree.lookup(parent, frame)
                warned += [f for f in check.audit_transform(edge) if f["severity"] != "info"]
                break
    assert warned == []


def test_urdf_joints_move_the_arm():
    urdf = DATA / "urdf" / "arm.urdf"
    tree = spec.read(urdf)
    frames = tree.frames()
    root = "world"
    assert root in frames
    moved = spec.read(urdf, joints={"shoulder_pan_joint": 0.5})
    tips = [f for f in frames if f != root]
    assert any(
        not np.allclose(tree.lookup(root, f).matrix(), moved.lookup(root, f).matrix()) for f in tips
    )


@pytest.mark.parametrize(
    "name,kind", [("malformed.yaml", "syntax"), ("unknown_unit.yaml", "syntax"), ("not_xml.urdf", "syntax"), ("cycle.yaml", "edge")]
)
def test_bad_files_raise_spec_errors_naming_the_file(name, kind):
    path = DATA / "bad" / name
    with pytest.raises(frame_audit.SpecError) as raised:
        spec.read(path)
    e = raised.value
    assert e.path == str(path)
    assert str(path) in str(e)
    assert e.kind in (kind, "syntax", "edge", "joint")


def test_missing_file_is_an_io_spec_error(tmp_path):
    with pytest.raises(frame_audit.SpecError) as raised:
        spec.read(tmp_path / "robot.yaml")
    assert raised.value.kind == "io"
