"""frame_audit.FrameTree: inserts, lookups (latest, float seconds, int nanoseconds), batched
lookups into an (N, 4, 4) array, can_transform; errors carry the frames."""

from __future__ import annotations

import sys
import threading
import time

import numpy as np
import pytest

import frame_audit
from frame_audit import FrameTree, Transform


def odom_tree() -> FrameTree:
    tree = FrameTree()
    tree.set_static_transform(Transform("map", "odom", translation=[2.0, 1.0, 0.0], quat_xyzw=[0, 0, 0, 1]))
    for stamp_s, x in [(1.0, 0.0), (2.0, 2.0)]:
        tree.set_transform(Transform("odom", "base_link", translation=[x, 0, 0], quat_xyzw=[0, 0, 0, 1], stamp=stamp_s))
    tree.set_static_transform(Transform("base_link", "camera", translation=[0.1, 0, 0.3], quat_xyzw=[0, 0, 0, 1]))
    return tree


def test_lookup_interpolates_at_seconds_and_nanoseconds():
    tree = odom_tree()
    at_s = tree.lookup("odom", "base_link", 1.5)
    at_ns = tree.lookup("odom", "base_link", 1_500_000_000)
    np.testing.assert_allclose(at_s.matrix()[:3, 3], [1.0, 0.0, 0.0])
    np.testing.assert_allclose(at_ns.matrix(), at_s.matrix())
    assert (at_s.parent, at_s.child) == ("odom", "base_link")


def test_lookup_latest_walks_the_chain():
    tree = odom_tree()
    map_from_camera = tree.lookup("map", "camera")
    # Latest common time: 2 s, base at x = 2 in odom, odom at (2, 1) in map.
    np.testing.assert_allclose(map_from_camera.matrix()[:3, 3], [4.1, 1.0, 0.3])
    inverse = tree.lookup("camera", "map")
    np.testing.assert_allclose(inverse.matrix() @ map_from_camera.matrix(), np.eye(4), atol=1e-12)


def test_unknown_frame_raises_with_the_frame_and_suggestions():
    with pytest.raises(frame_audit.TreeError) as raised:
        odom_tree().lookup("odom", "base_lnk", 1.5)
    e = raised.value
    assert e.kind == "unknown_frame"
    assert e.frame == "base_lnk"
    assert "base_link" in e.suggestions
    assert "base_lnk" in str(e)


def test_extrapolation_names_the_edge_and_the_times():
    with pytest.raises(frame_audit.TreeError) as raised:
        odom_tree().lookup("map", "camera", 3.0)
    e = raised.value
    assert e.kind == "extrapolation"
    assert (e.parent, e.child) == ("odom", "base_link")
    assert e.requested_ns == 3_000_000_000
    assert e.newest_ns == 2_000_000_000


def test_disconnected_frames_have_no_path():
    tree = odom_tree()
    tree.set_static_transform(Transform("other_root", "gripper"))
    with pytest.raises(frame_audit.TreeError) as raised:
        tree.lookup("map", "gripper")
    assert raised.value.kind == "no_path"
    assert raised.value.source_root == "other_root"


def test_refused_edges_raise_tree_errors():
    tree = odom_tree()
    with pytest.raises(frame_audit.TreeError) as raised:
        tree.set_static_transform(Transform("camera", "map"))
    assert raised.value.kind in ("cycle", "reparent")
    with pytest.raises(frame_audit.TreeError) as raised:
        tree.set_transform(Transform("map", "odom", stamp=1.0))
    assert raised.value.kind == "static_dynamic_conflict"
    assert (raised.value.parent, raised.value.child) == ("map", "odom")


def test_lookup_at_times_is_the_lookups_stacked():
    tree = odom_tree()
    times_s = np.linspace(1.0, 2.0, 11)
    stacked = tree.lookup_at_times("map", "camera", times_s)
    assert stacked.shape == (11, 4, 4) and stacked.dtype == np.float64
    for i, t in enumerate(times_s):
        np.testing.assert_allclose(stacked[i], tree.lookup("map", "camera", float(t)).matrix())
    as_ns = tree.lookup_at_times("map", "camera", (times_s * 1e9).round().astype(np.int64))
    np.testing.assert_allclose(as_ns, stacked)
    np.testing.assert_allclose(stacked[:, 0, 3], 2.0 + 2.0 * (times_s - 1.0) + 0.1)


def test_lookup_at_times_reports_the_failing_index():
    with pytest.raises(frame_audit.TreeError) as raised:
        odom_tree().lookup_at_times("map", "camera", np.array([1.0, 1.5, 2.5, 1.2]))
    assert raised.value.kind == "extrapolation"
    assert raised.value.index == 2
    with pytest.raises(frame_audit.TransformError) as raised:
        odom_tree().lookup_at_times("map", "camera", np.ones((2, 2)))
    assert raised.value.kind == "shape"
    with pytest.raises(frame_audit.TransformError):
        odom_tree().lookup_at_times("map", "camera", np.array([1.0, float("nan")]))


def test_can_transform():
    tree = odom_tree()
    assert tree.can_transform("map", "camera", 1.5)
    assert tree.can_transform("map", "camera")
    assert not tree.can_transform("map", "camera", 2.5)
    assert not tree.can_transform("map", "no_such_frame")


def test_frames():
    assert odom_tree().frames() == ["base_link", "camera", "map", "odom"]


def test_the_gil_is_released_during_batched_lookups():
    tree = odom_tree()
    times = np.linspace(1.0, 2.0, 200_000)
    window = {}

    def work():
        window["start"] = time.perf_counter()
        while time.perf_counter() - window["start"] < 0.5:
            tree.lookup_at_times("map", "camera", times)
        window["end"] = time.perf_counter()

    ticks = []
    interval = sys.getswitchinterval()
    sys.setswitchinterval(1.0)
    try:
        worker = threading.Thread(target=work)
        worker.start()
        while worker.is_alive():
            ticks.append(time.perf_counter())
            time.sleep(0.001)
        worker.join()
    finally:
        sys.setswitchinterval(interval)
    inside = [t for t in ticks if window["start"] < t < window["end"]]
    assert len(inside) > 50, len(inside)
