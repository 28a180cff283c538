#!/usr/bin/env python3
"""Make the bags `diagnose BAG` is tested on, and their equivalent tree files, with
independent tooling (`rosbags`: CDR serialisation and the rosbag2 MCAP and sqlite3
writers). Nothing here uses frame-audit's own code.

A robot with a camera: map -> odom (10 Hz, a slow drift), odom -> base_link (20 Hz,
driving at 0.5 m/s and turning at 0.2 rad/s; its data ends at 3 s while map -> odom goes
on to 4 s), and on /tf_static base_link -> camera_link and camera_link ->
camera_optical_frame (REP 103). Log times run from START over 4 s; each stamp is 2 ms
before its log time.

- diagnose_mm_mount.{mcap,db3}: the camera mount's translation typed in millimetres and
  declared as metres (120, 0, 310 instead of 0.12, 0, 0.31): diagnose must name
  base_link -> camera_link: translation_mm_as_m, as it does on bag_mm_mount.yaml.
- diagnose_stale_odom.mcap: the same robot with the mount right; a query past 3 s is past
  the odometry's data.
- bag_mm_mount.yaml: the tree file holding exactly the samples of diagnose_mm_mount.
- bag_truth.yaml: what the robot really did (mount right, odometry on to 4 s), for the
  expected points.

tests/bags/tf2_diagnose_answers.py replays the same samples into Debian's tf2 for the
answers `diagnose BAG` is checked against.

    python3 tests/bags/make_diagnose_bag.py tests/data/bags tests/data/diagnose
"""

import argparse
import math
import shutil
import tempfile
from pathlib import Path

TF = "tf2_msgs/msg/TFMessage"

START = 1_700_000_000 * 10**9  # log time of the first message, ns
DURATION_S = 4.0
ODOM_END_S = 3.0
DELAY_NS = 2_000_000
MOUNT_M = (0.12, 0.0, 0.31)
MOUNT_RPY = (0.0, 0.3, 0.1)
OPTICAL_XYZW = (-0.5, 0.5, -0.5, 0.5)  # camera_link_from_camera_optical_frame, REP 103


def rpy_xyzw(roll, pitch, yaw):
    """ROS fixed-axis roll-pitch-yaw as a quaternion [x, y, z, w]."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    )


def map_odom(t):
    return (5.0 + 0.01 * t, 2.0, 0.0), rpy_xyzw(0.0, 0.0, 0.3)


def odom_base(t):
    return (0.5 * t, 0.1, 0.0), rpy_xyzw(0.0, 0.0, 0.2 * t)


def edges(mount_m, odom_end_s):
    """[(parent, child, is_static, [(log_ns, stamp_ns, xyz, xyzw)])]."""
    def dynamic(parent, child, hz, end_s, value):
        samples = []
        for i in range(int(round(end_s * hz))):
            t = i / hz
            log = START + round(t * 1e9)
            xyz, q = value(t)
            samples.append((log, log - DELAY_NS, xyz, q))
        return (parent, child, False, samples)

    statics = [
        ("base_link", "camera_link", True, [(START, START, mount_m, rpy_xyzw(*MOUNT_RPY))]),
        ("camera_link", "camera_optical_frame", True, [(START, START, (0.0, 0.0, 0.0), OPTICAL_XYZW)]),
    ]
    return statics + [
        dynamic("map", "odom", 10, DURATION_S, map_odom),
        dynamic("odom", "base_link", 20, odom_end_s, odom_base),
    ]


def typestore():
    # Imported here so that tests/bags/tf2_diagnose_answers.py, run by the interpreter
    # that has Debian's tf2 but not rosbags, can import edges() from this file.
    from rosbags.typesys import Stores, get_typestore
    return get_typestore(Stores.ROS2_HUMBLE)


def message(ts, parent, child, stamp_ns, xyz, q):
    TFMessage = ts.types["tf2_msgs/msg/TFMessage"]
    TransformStamped = ts.types["geometry_msgs/msg/TransformStamped"]
    Transform = ts.types["geometry_msgs/msg/Transform"]
    Vector3 = ts.types["geometry_msgs/msg/Vector3"]
    Quaternion = ts.types["geometry_msgs/msg/Quaternion"]
    Header = ts.types["std_msgs/msg/Header"]
    Time = ts.types["builtin_interfaces/msg/Time"]
    sec, nanosec = divmod(stamp_ns, 10**9)
    return TFMessage(transforms=[TransformStamped(
        header=Header(stamp=Time(sec=sec, nanosec=nanosec), frame_id=parent),
        child_frame_id=child,
        transform=Transform(
            translation=Vector3(x=xyz[0], y=xyz[1], z=xyz[2]),
            rotation=Quaternion(x=q[0], y=q[1], z=q[2], w=q[3]),
        ),
    )])


def write_bag(path, tree, storage):
    from rosbags.rosbag2 import StoragePlugin, Writer
    ts = typestore()
    events = []
    for parent, child, is_static, samples in tree:
        topic = "/tf_static" if is_static else "/tf"
        for log, stamp, xyz, q in samples:
            events.append((log, topic, message(ts, parent, child, stamp, xyz, q)))
    events.sort(key=lambda e: e[0])
    suffix = ".mcap" if storage == StoragePlugin.MCAP else ".db3"
    with tempfile.TemporaryDirectory() as tmp:
        bag_dir = Path(tmp) / "bag"
        with Writer(bag_dir, version=8, storage_plugin=storage) as writer:
            connections = {}
            for log, topic, msg in events:
                if topic not in connections:
                    connections[topic] = writer.add_connection(topic, TF, typestore=ts)
                writer.write(connections[topic], log, bytes(ts.serialize_cdr(msg, TF)))
        shutil.copy(next(bag_dir.glob(f"*{suffix}")), path)


def write_tree_file(path, tree, note):
    lines = [f"# {note}", "# Written by tests/bags/make_diagnose_bag.py.", "schema_version: 1", "edges:"]
    for parent, child, is_static, samples in tree:
        lines.append(f"  - parent: {parent}")
        lines.append(f"    child: {child}")
        if is_static:
            _, stamp, xyz, q = samples[0]
            lines.append("    static: true")
            lines.append(f"    quat_xyzw: [{', '.join(repr(v) for v in q)}]")
            lines.append(f"    translation: [{', '.join(repr(v) for v in xyz)}]")
        else:
            lines.append("    samples:")
            for _, stamp, xyz, q in samples:
                lines.append(
                    f"      - {{stamp_ns: {stamp}, quat_xyzw: [{', '.join(repr(v) for v in q)}], "
                    f"translation: [{', '.join(repr(v) for v in xyz)}]}}"
                )
    Path(path).write_text("\n".join(lines) + "\n")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bags", type=Path, help="where the bags go (tests/data/bags)")
    parser.add_argument("trees", type=Path, help="where the tree files go (tests/data/diagnose)")
    args = parser.parse_args()
    args.bags.mkdir(parents=True, exist_ok=True)
    args.trees.mkdir(parents=True, exist_ok=True)
    from rosbags.rosbag2 import StoragePlugin
    mm = edges(tuple(v * 1000.0 for v in MOUNT_M), ODOM_END_S)
    write_bag(args.bags / "diagnose_mm_mount.mcap", mm, StoragePlugin.MCAP)
    write_bag(args.bags / "diagnose_mm_mount.db3", mm, StoragePlugin.SQLITE3)
    write_bag(args.bags / "diagnose_stale_odom.mcap", edges(MOUNT_M, ODOM_END_S), StoragePlugin.MCAP)
    write_tree_file(args.trees / "bag_mm_mount.yaml", mm,
                    "The tree of tests/data/bags/diagnose_mm_mount.{mcap,db3}: the camera mount in mm declared as m.")
    write_tree_file(args.trees / "bag_truth.yaml", edges(MOUNT_M, DURATION_S),
                    "What the robot of tests/data/bags/diagnose_*.mcap really did: the mount in metres, odometry to 4 s.")


if __name__ == "__main__":
    main()
