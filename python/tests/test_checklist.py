"""The checklist's own numpy fragments (the optical-to-body rotation, the determinant, the
round trip), rewritten here and run against the package: numpy's answer and the
package's agree, and the package's checks say what the fragments check by hand."""

from __future__ import annotations

import numpy as np

from frame_audit import FrameTree, Transform, check

# Columns: the optical axes (x right, y down, z forward) in body coordinates (x forward,
# y left, z up): optical x -> body -y, optical y -> body -z, optical z -> body x.
BODY_FROM_OPTICAL = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


def homogeneous(rotation, translation=(0.0, 0.0, 0.0)):
    m = np.eye(4)
    m[:3, :3] = rotation
    m[:3, 3] = translation
    return m


def checks_of(findings, at_least="warn"):
    rank = {"info": 0, "warn": 1, "error": 2}
    return {f["check"] for f in findings if rank[f["severity"]] >= rank[at_least]}


def test_optical_forward_is_body_forward():
    t = Transform("camera_link", "camera_optical_frame", homogeneous(BODY_FROM_OPTICAL))
    straight_ahead_optical = np.array([0.0, 0.0, 1.0])
    np.testing.assert_allclose(BODY_FROM_OPTICAL @ straight_ahead_optical, [1.0, 0.0, 0.0])
    # The package maps points: the same answer through the translation-free transform.
    np.testing.assert_allclose(t.apply(straight_ahead_optical), [1.0, 0.0, 0.0], atol=1e-15)
    assert round(float(np.linalg.det(t.matrix()[:3, :3])), 6) == 1.0
    # REP 103's rotation between a body frame and its optical frame: no finding.
    assert check.audit_transform(t) == []


def test_the_optical_frame_fed_as_a_body_frame_is_named():
    """The fragment's mistake: the optical frame's array read as if it were body axes."""
    silent = Transform("camera_link", "camera_optical_frame", homogeneous(np.eye(3)))
    assert "optical_convention" in checks_of(check.audit_transform(silent))


def test_determinant_of_a_rotation_is_one_and_a_reflection_is_caught():
    rotation = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    t = Transform("world", "tool", homogeneous(rotation, [0.5, 0.0, 1.0]))
    assert round(float(np.linalg.det(t.matrix()[:3, :3])), 6) == 1.0
    assert check.audit_transform(t) == []
    mirrored = rotation @ np.diag([1.0, 1.0, -1.0])  # a left-handed frame
    assert round(float(np.linalg.det(mirrored)), 6) == -1.0
    findings = check.audit_transform(Transform("world", "tool", homogeneous(mirrored, [0.5, 0.0, 1.0])))
    determinant = [f for f in findings if f["check"] == "determinant"]
    assert determinant and determinant[0]["severity"] == "error"
    assert determinant[0]["measured"] == -1.0 or abs(determinant[0]["measured"] + 1.0) < 1e-9


def test_round_trip_of_a_known_point():
    rotation = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    world_from_local = Transform("world", "local", homogeneous(rotation, [0.5, 0.0, 1.0]))
    point_local = np.array([0.2, 0.1, 0.0])
    point_world = world_from_local.apply(point_local)
    np.testing.assert_allclose(point_world, homogeneous(rotation, [0.5, 0.0, 1.0])[:3, :3] @ point_local + [0.5, 0.0, 1.0])
    recovered = world_from_local.inverse().apply(point_world)
    assert round(float(np.linalg.norm(point_local - recovered)), 12) == 0.0
    # Through a tree, both directions, as a program would look them up.
    tree = FrameTree()
    tree.set_static_transform(world_from_local)
    there = tree.lookup("world", "local").apply(point_local)
    back = tree.lookup("local", "world").apply(there)
    np.testing.assert_allclose(back, point_local, atol=1e-15)


def test_a_scale_fails_the_round_trip_and_distance_checks():
    scaled = np.diag([1.001, 1.0, 1.0])
    findings = check.audit_transform(Transform("world", "tool", homogeneous(scaled, [0.5, 0.0, 1.0])))
    assert {"inverse_round_trip", "distance_preservation"} <= checks_of(findings)
