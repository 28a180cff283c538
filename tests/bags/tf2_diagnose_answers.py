#!/usr/bin/python3
"""What Debian's tf2 (ROS Noetic's BufferCore, python3-tf2) answers on the samples of
tests/data/bags/diagnose_stale_odom.mcap, for `diagnose BAG` to be checked against.

Run with the system interpreter (the one that imports tf2_py; it need not have rosbags):

    /usr/bin/python3 tests/bags/tf2_diagnose_answers.py tests/fixtures/diagnose_bag_tf2.json

The samples come from make_diagnose_bag.py's own edges(), fed to a BufferCore with a 10 s
cache in log-time order: for a stamp, every sample of the bag, then a lookup at that
stamp; for a log time, the samples logged up to it, then a lookup at Time(0) (the latest
common time); for `latest`, every sample and Time(0). Each answer is where the point lands
in map and the stamp tf2 reports (tf2_py carries stamps as double seconds, so near 1.7e9 s
they are off by up to a few hundred nanoseconds), or the exception tf2 raises.
"""

import json
import sys
from pathlib import Path

import rospy
import tf2_py as tf2
from geometry_msgs.msg import TransformStamped

sys.path.insert(0, str(Path(__file__).resolve().parent))
from make_diagnose_bag import MOUNT_M, ODOM_END_S, START, edges  # noqa: E402

POINT = [0.2, -0.1, 2.0]
CASES = [
    ("stamp", START + 1_234_500_000),
    ("stamp", START + 1_000_000),
    ("stamp", START + 2_947_000_000),
    ("stamp", START + 3_800_000_000),  # past the odometry's data
    ("log", START + 1_500_000_000),
    ("log", START + 3_899_000_000),
    ("log", START + 500_000),  # before any odometry was logged
    ("log", None),  # latest
]


def messages():
    out = []
    for parent, child, is_static, samples in edges(MOUNT_M, ODOM_END_S):
        for log, stamp, xyz, q in samples:
            out.append((log, is_static, parent, child, stamp, xyz, q))
    out.sort(key=lambda m: m[0])
    return out


def apply(t, p):
    x, y, z, w = t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w
    r = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
         [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
         [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    tr = [t.translation.x, t.translation.y, t.translation.z]
    return [sum(r[i][j] * p[j] for j in range(3)) + tr[i] for i in range(3)]


def answer(clock, at_ns):
    buffer = tf2.BufferCore(rospy.Duration(10))
    for log, is_static, parent, child, stamp, xyz, q in messages():
        if clock == "log" and at_ns is not None and log > at_ns:
            continue
        t = TransformStamped()
        t.header.frame_id, t.child_frame_id = parent, child
        t.header.stamp = rospy.Time(stamp // 10**9, stamp % 10**9)
        t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = xyz
        (t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z,
         t.transform.rotation.w) = q
        (buffer.set_transform_static if is_static else buffer.set_transform)(t, "bag")
    when = rospy.Time(0) if clock == "log" else rospy.Time(at_ns // 10**9, at_ns % 10**9)
    case = {"clock": clock, "at_ns": at_ns}
    try:
        found = buffer.lookup_transform_core("map", "camera_optical_frame", when)
    except tf2.TransformException as error:
        case["error"] = type(error).__name__
        return case
    case["stamp_ns"] = found.header.stamp.secs * 10**9 + found.header.stamp.nsecs
    case["landed_m"] = apply(found.transform, POINT)
    return case


def main():
    out = {
        "generator": "tests/bags/tf2_diagnose_answers.py",
        "bag": "bags/diagnose_stale_odom.mcap",
        "target": "map",
        "source": "camera_optical_frame",
        "point_m": POINT,
        "cases": [answer(clock, at) for clock, at in CASES],
    }
    Path(sys.argv[1]).write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
