"""frame_audit.Transform: built from a matrix or a translation and a named quaternion, with
a unit; .matrix(), .inverse(), @ checking the inner frames; bad input raises typed errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

import frame_audit
from frame_audit import Transform


def rot_z(angle_rad: float) -> np.ndarray:
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def homogeneous(rotation: np.ndarray, translation) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = rotation
    m[:3, 3] = translation
    return m


def test_from_matrix_keeps_frames_and_values():
    m = homogeneous(rot_z(0.3), [0.5, -0.2, 1.0])
    t = Transform("base_link", "camera_link", m, stamp=1_500_000_000)
    assert (t.parent, t.child) == ("base_link", "camera_link")
    assert t.stamp == 1_500_000_000
    assert t.stamp_s == pytest.approx(1.5)
    np.testing.assert_allclose(t.matrix(), m, atol=1e-15)
    assert t.matrix().shape == (4, 4) and t.matrix().dtype == np.float64


def test_unit_scales_the_translation_into_metres():
    t = Transform("base_link", "lidar", translation=[250.0, 0.0, 400.0], quat_xyzw=[0, 0, 0, 1], unit="mm")
    assert t.unit == "mm"
    np.testing.assert_allclose(t.translation_m(), [0.25, 0.0, 0.4])
    np.testing.assert_allclose(t.matrix()[:3, 3], [0.25, 0.0, 0.4])
    m = homogeneous(np.eye(3), [120.0, 0.0, 0.0])
    np.testing.assert_allclose(Transform("a", "b", m, unit="cm").matrix()[0, 3], 1.2)


def test_quaternion_orders_are_named_and_agree():
    half = 0.5 * 0.7
    xyzw = [0.0, 0.0, math.sin(half), math.cos(half)]
    wxyz = [xyzw[3], xyzw[0], xyzw[1], xyzw[2]]
    a = Transform("a", "b", translation=[1, 2, 3], quat_xyzw=xyzw)
    b = Transform("a", "b", translation=[1, 2, 3], quat_wxyz=wxyz)
    np.testing.assert_allclose(a.matrix(), b.matrix(), atol=1e-15)
    np.testing.assert_allclose(a.matrix()[:3, :3], rot_z(0.7), atol=1e-15)
    np.testing.assert_allclose(a.quat_xyzw(), xyzw, atol=1e-15)
    np.testing.assert_allclose(a.quat_wxyz(), wxyz, atol=1e-15)
    # The same four numbers read in the other order are another rotation.
    c = Transform("a", "b", quat_wxyz=xyzw)
    assert not np.allclose(a.matrix()[:3, :3], c.matrix()[:3, :3])


def test_stamp_int_is_nanoseconds_float_is_seconds():
    assert Transform("a", "b", stamp=2).stamp == 2
    assert Transform("a", "b", stamp=2.0).stamp == 2_000_000_000
    assert Transform("a", "b", stamp=np.int64(7)).stamp == 7
    with pytest.raises(TypeError):
        Transform("a", "b", stamp=True)


def test_inverse_and_round_trip():
    t = Transform("world", "tool", homogeneous(rot_z(1.1), [0.3, 0.2, -0.1]))
    inv = t.inverse()
    assert (inv.parent, inv.child) == ("tool", "world")
    np.testing.assert_allclose(inv.matrix(), np.linalg.inv(t.matrix()), atol=1e-12)
    identity = t @ inv
    assert (identity.parent, identity.child) == ("world", "world")
    np.testing.assert_allclose(identity.matrix(), np.eye(4), atol=1e-12)


def test_composition_is_a_from_b_at_b_from_c():
    a_from_b = Transform("a", "b", homogeneous(rot_z(0.5), [1, 0, 0]))
    b_from_c = Transform("b", "c", homogeneous(rot_z(-0.2), [0, 2, 0]))
    a_from_c = a_from_b @ b_from_c
    assert (a_from_c.parent, a_from_c.child) == ("a", "c")
    np.testing.assert_allclose(a_from_c.matrix(), a_from_b.matrix() @ b_from_c.matrix(), atol=1e-12)


def test_composition_of_frames_that_do_not_meet_raises_naming_them():
    a_from_b = Transform("a", "b")
    c_from_d = Transform("c", "d")
    with pytest.raises(frame_audit.TransformError) as raised:
        a_from_b @ c_from_d
    e = raised.value
    assert e.kind == "frame_mismatch"
    assert (e.left_parent, e.left_child, e.right_parent, e.right_child) == ("a", "b", "c", "d")
    assert '"b"' in str(e) and '"c"' in str(e)
    with pytest.raises(TypeError):
        a_from_b @ np.eye(4)  # type: ignore[operator]


def test_apply_maps_points_child_to_parent():
    t = Transform("a", "b", homogeneous(rot_z(math.pi / 2), [1, 0, 0]))
    np.testing.assert_allclose(t.apply([1.0, 0.0, 0.0]), [1.0, 1.0, 0.0], atol=1e-12)
    many = t.apply(np.array([[1.0, 0, 0], [0, 0, 0]]))
    assert many.shape == (2, 3)
    np.testing.assert_allclose(many[1], [1.0, 0.0, 0.0])


@pytest.mark.parametrize(
    "kwargs,shape",
    [
        ({"matrix": np.eye(3)}, [3, 3]),
        ({"quat_xyzw": [0, 0, 1]}, [3]),
        ({"quat_xyzw": [0, 0, 0, 1], "translation": [1, 2]}, [2]),
    ],
)
def test_wrong_array_shape_raises_a_typed_error(kwargs, shape):
    with pytest.raises(frame_audit.TransformError) as raised:
        Transform("a", "b", **kwargs)
    assert raised.value.kind == "shape"
    assert raised.value.shape == shape


def test_nan_raises_non_finite_with_the_frames():
    m = np.eye(4)
    m[0, 3] = float("nan")
    with pytest.raises(frame_audit.TransformError) as raised:
        Transform("base_link", "camera", m)
    e = raised.value
    assert e.kind == "non_finite"
    assert (e.parent, e.child) == ("base_link", "camera")
    assert isinstance(e, frame_audit.FrameAuditError)


def test_other_bad_inputs_are_typed_errors():
    with pytest.raises(frame_audit.TransformError) as raised:
        Transform("a", "b", unit="furlong")
    assert raised.value.kind == "unknown_unit"
    with pytest.raises(frame_audit.FrameError) as raised:
        Transform("", "b")
    assert raised.value.kind == "empty_name"
    with pytest.raises(frame_audit.TransformError) as raised:
        Transform("a", "a")
    assert raised.value.kind == "same_frame"
    projective = np.eye(4)
    projective[3, 0] = 0.1
    with pytest.raises(frame_audit.TransformError) as raised:
        Transform("a", "b", projective)
    assert raised.value.kind == "not_affine"
    with pytest.raises(frame_audit.TransformError) as raised:
        Transform("a", "b", quat_xyzw=[0, 0, 0, 0])
    assert raised.value.kind == "zero_rotation"
    with pytest.raises(frame_audit.TransformError):
        Transform("a", "b", [["x"] * 4] * 4)
    with pytest.raises(TypeError):
        Transform("a", "b", np.eye(4), quat_xyzw=[0, 0, 0, 1])


def test_a_singular_matrix_is_refused_with_its_determinant():
    m = np.eye(4)
    m[2, 2] = 0.0
    with pytest.raises(frame_audit.TransformError) as raised:
        Transform("a", "b", m)
    assert raised.value.kind == "singular"
    assert raised.value.determinant == 0.0
    assert (raised.value.parent, raised.value.child) == ("a", "b")
