#!/usr/bin/env python3
"""Make the pairs `frame-audit diff` is tested on, with independent tooling.

URDF poses come from `yourdfpy` (its forward kinematics of each URDF this script writes);
bags are written by the `rosbags` rosbag2 writer (MCAP storage) from those poses, as a
robot_state_publisher would publish them. Nothing here uses frame-audit's own code. The
numbers each test asserts (the camera's move and turn, the publisher's rates, the laser's
offset) are computed here from what yourdfpy and the bag writer were given, and written to
expected.json.

    python3 -m pip install rosbags yourdfpy
    python3 tests/diff/make_pairs.py tests/data/diff

The robot: base_link -> camera_link -> camera_color_optical_frame, base_link -> laser
(fixed joints), base_link -> pan_link (a revolute joint); a bag adds map -> odom ->
base_link (the drivers' frames, which the URDF lacks).
"""

import io
import json
import math
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np
import yourdfpy
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

TS = get_typestore(Stores.ROS2_HUMBLE)
TFMessage = TS.types["tf2_msgs/msg/TFMessage"]
TransformStamped = TS.types["geometry_msgs/msg/TransformStamped"]
Transform = TS.types["geometry_msgs/msg/Transform"]
Vector3 = TS.types["geometry_msgs/msg/Vector3"]
Quaternion = TS.types["geometry_msgs/msg/Quaternion"]
Header = TS.types["std_msgs/msg/Header"]
Time = TS.types["builtin_interfaces/msg/Time"]
TF = "tf2_msgs/msg/TFMessage"

START = 1_700_000_000 * 10**9  # log time of the first message, ns
DURATION_S = 2.0
DELAY_NS = 2_000_000  # stamp-to-log delay of a healthy publisher

# Joints: name -> (type, parent, child, xyz, rpy).
NOMINAL = {
    "camera_joint": ("fixed", "base_link", "camera_link", (0.12, 0.0, 0.31), (0.0, 0.0, 0.0)),
    "optical_joint": ("fixed", "camera_link", "camera_color_optical_frame", (0.0, 0.0, 0.0),
                      (-math.pi / 2, 0.0, -math.pi / 2)),
    "laser_joint": ("fixed", "base_link", "laser", (0.2, 0.0, 0.15), (0.0, 0.0, 0.0)),
    "pan_joint": ("revolute", "base_link", "pan_link", (0.0, 0.0, 0.4), (0.0, 0.0, 0.0)),
}


def variant(**changes):
    joints = dict(NOMINAL)
    joints.update(changes)
    return joints


VARIANTS = {
    "robot": NOMINAL,
    # Recalibrated: the camera 3 mm further forward and turned 0.5 degrees about z.
    "robot_recalibrated": variant(camera_joint=(
        "fixed", "base_link", "camera_link", (0.123, 0.0, 0.31), (0.0, 0.0, math.radians(0.5)))),
    # A driver update that spells the optical frame the British way.
    "robot_renamed": variant(optical_joint=(
        "fixed", "camera_link", "camera_colour_optical_frame", (0.0, 0.0, 0.0),
        (-math.pi / 2, 0.0, -math.pi / 2))),
    # The laser mounted on the camera bracket instead of the base.
    "robot_reparented": variant(laser_joint=(
        "fixed", "camera_link", "laser", (0.08, 0.0, -0.16), (0.0, 0.0, 0.0))),
    # A URDF from another branch: the laser 5 mm to the left of where /tf_static has it.
    "robot_laser_off": variant(laser_joint=(
        "fixed", "base_link", "laser", (0.2, 0.005, 0.15), (0.0, 0.0, 0.0))),
}


def urdf_text(name, joints):
    links = sorted({j[1] for j in joints.values()} | {j[2] for j in joints.values()})
    lines = [f'<robot name="{name}">']
    lines += [f'  <link name="{link}"/>' for link in links]
    for joint, (kind, parent, child, xyz, rpy) in joints.items():
        lines.append(f'  <joint name="{joint}" type="{kind}">')
        lines.append(f'    <parent link="{parent}"/>')
        lines.append(f'    <child link="{child}"/>')
        lines.append('    <origin xyz="{} {} {}" rpy="{!r} {!r} {!r}"/>'.format(*xyz, *rpy))
        if kind == "revolute":
            lines.append('    <axis xyz="0 0 1"/>')
            lines.append('    <limit lower="-3.1" upper="3.1" effort="1" velocity="1"/>')
        lines.append("  </joint>")
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


def quat_xyzw(matrix):
    """The unit quaternion of a rotation matrix (Shepperd's method), w >= 0."""
    m = matrix
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0:
        s = 2.0 * math.sqrt(1.0 + trace)
        q = ((m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, s / 4)
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = (s / 4, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s)
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = ((m[0, 1] + m[1, 0]) / s, s / 4, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = ((m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, s / 4, (m[1, 0] - m[0, 1]) / s)
    q = np.array(q)
    q /= np.linalg.norm(q)
    return tuple(float(v) for v in (q if q[3] >= 0 else -q))


def edge_poses(robot, joints, pan_rad=0.0):
    """parent_from_child of every joint, from yourdfpy's forward kinematics."""
    robot.update_cfg({"pan_joint": pan_rad})
    poses = {}
    for joint, (kind, parent, child, _, _) in joints.items():
        m = robot.get_transform(child, parent)  # parent_from_child, 4x4
        poses[joint] = (parent, child, tuple(float(v) for v in m[:3, 3]), quat_xyzw(m[:3, :3]), m)
    return poses


def move_and_turn(a, b):
    """How far b is from a: translation in mm, rotation angle in degrees."""
    mm = float(np.linalg.norm(b[:3, 3] - a[:3, 3]) * 1e3)
    r = a[:3, :3].T @ b[:3, :3]
    deg = math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(r) - 1.0) / 2.0))))
    return mm, deg


def tf(parent, child, stamp_ns, xyz, xyzw):
    sec, nanosec = divmod(stamp_ns, 10**9)
    return TransformStamped(
        header=Header(stamp=Time(sec=sec, nanosec=nanosec), frame_id=parent),
        child_frame_id=child,
        transform=Transform(
            translation=Vector3(x=xyz[0], y=xyz[1], z=xyz[2]),
            rotation=Quaternion(x=xyzw[0], y=xyzw[1], z=xyzw[2], w=xyzw[3]),
        ),
    )


def pan_at(t_s):
    return 0.5 * math.sin(t_s)


def odom_at(t_s):
    yaw = 0.05 * t_s
    return (0.1 * t_s, 0.0, 0.0), (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


def publications(robot, joints, odom_hz, pan="dynamic"):
    """(log_ns, topic, TransformStamped list) of the robot running for DURATION_S; the pan
    joint's edge published on /tf ("dynamic"), once on /tf_static ("static", a driver
    that took the joint for fixed) or not at all ("absent")."""
    events = []
    statics = edge_poses(robot, joints)
    events.append((START, "/tf_static", [
        tf(p, c, START, xyz, q) for j, (p, c, xyz, q, _) in statics.items()
        if joints[j][0] == "fixed" or (j == "pan_joint" and pan == "static")]))
    edges = [(10, "map"), (odom_hz, "odom")] + ([(50, "pan")] if pan == "dynamic" else [])
    for hz, edge in edges:
        for i in range(int(round(DURATION_S * hz))):
            t = i / hz
            log = START + round(t * 1e9) + 1_000_000  # after the statics
            stamp = log - DELAY_NS
            if edge == "map":
                msg = tf("map", "odom", stamp, (5.0, 2.0, 0.0), (0.0, 0.0, 0.0, 1.0))
            elif edge == "odom":
                msg = tf("odom", "base_link", stamp, *odom_at(t))
            else:
                _, _, xyz, q, _ = edge_poses(robot, joints, pan_at(t))["pan_joint"]
                msg = tf("base_link", "pan_link", stamp, xyz, q)
            events.append((log, "/tf", [msg]))
    events.sort(key=lambda e: e[0])
    return events


def write_bag(path, events):
    with tempfile.TemporaryDirectory() as tmp:
        bag_dir = Path(tmp) / "bag"
        with Writer(bag_dir, version=8, storage_plugin=StoragePlugin.MCAP) as writer:
            connections = {}
            for log_ns, topic, transforms in events:
                if topic not in connections:
                    connections[topic] = writer.add_connection(topic, TF, typestore=TS)
                payload = TS.serialize_cdr(TFMessage(transforms=transforms), TF)
                writer.write(connections[topic], log_ns, bytes(payload))
        shutil.copy(next(bag_dir.glob("*.mcap")), path)


def tree_file(events):
    """The tree file of what a bag publishes: its statics, and every dynamic sample."""
    statics, dynamic = [], {}
    for _, topic, transforms in events:
        for m in transforms:
            t, r = m.transform.translation, m.transform.rotation
            stamp = m.header.stamp.sec * 10**9 + m.header.stamp.nanosec
            value = {"quat_xyzw": [r.x, r.y, r.z, r.w], "translation": [t.x, t.y, t.z]}
            if topic == "/tf_static":
                statics.append({"parent": m.header.frame_id, "child": m.child_frame_id,
                                "static": True, **value})
            else:
                key = (m.header.frame_id, m.child_frame_id)
                dynamic.setdefault(key, []).append({"stamp_ns": stamp, **value})
    edges = statics + [{"parent": p, "child": c, "samples": s} for (p, c), s in dynamic.items()]
    # JSON is YAML: the tree file reader reads it as either.
    return json.dumps({"schema_version": 1, "edges": edges}, indent=1) + "\n"


def rate_of(events, parent, child):
    logs = [log for log, topic, ts in events for m in ts
            if topic == "/tf" and (m.header.frame_id, m.child_frame_id) == (parent, child)]
    return (len(logs) - 1) / ((logs[-1] - logs[0]) * 1e-9), max(
        b - a for a, b in zip(logs, logs[1:])) * 1e-9


def main():
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "tests/data/diff")
    out.mkdir(parents=True, exist_ok=True)
    robots = {}
    for name, joints in VARIANTS.items():
        text = urdf_text(name, joints)
        (out / f"{name}.urdf").write_text(text)
        robots[name] = (yourdfpy.URDF.load(io.StringIO(text)), joints)
    nominal_robot, _ = robots["robot"]
    events = publications(nominal_robot, NOMINAL, odom_hz=50)
    slowed = publications(nominal_robot, NOMINAL, odom_hz=20)
    write_bag(out / "robot.mcap", events)
    write_bag(out / "robot_slowed.mcap", slowed)
    write_bag(out / "robot_pan_static.mcap", publications(nominal_robot, NOMINAL, 50, "static"))
    write_bag(out / "robot_pan_absent.mcap", publications(nominal_robot, NOMINAL, 50, "absent"))
    (out / "robot_published.json").write_text(tree_file(events))
    # A laser driver that republished /tf_static twice, with the laser moved each time: 5 mm
    # left (robot_laser_off's joint) at 0.5 s, then 10 mm left at 1.0 s.
    laser_10mm = variant(laser_joint=(
        "fixed", "base_link", "laser", (0.2, 0.01, 0.15), (0.0, 0.0, 0.0)))
    republished = [(START, NOMINAL, nominal_robot)]
    for at_s, (robot, joints) in [(0.5, robots["robot_laser_off"]),
                                  (1.0, (yourdfpy.URDF.load(io.StringIO(
                                      urdf_text("laser_10mm", laser_10mm))), laser_10mm))]:
        republished.append((START + round(at_s * 1e9), joints, robot))
    laser_events = list(events)
    laser_history = []
    for log_ns, joints, robot in republished:
        parent, child, xyz, q, _ = edge_poses(robot, joints)["laser_joint"]
        laser_history.append({"log_time_ns": log_ns, "translation_m": list(xyz),
                              "rotation_xyzw": list(q)})
        if log_ns != START:
            laser_events.append((log_ns, "/tf_static", [tf(parent, child, log_ns, xyz, q)]))
    laser_events.sort(key=lambda e: e[0])
    write_bag(out / "robot_laser_republished.mcap", laser_events)

    def pose(name, joint):
        robot, joints = robots[name]
        return edge_poses(robot, joints)[joint][4]

    camera_mm, camera_deg = move_and_turn(pose("robot", "camera_joint"),
                                          pose("robot_recalibrated", "camera_joint"))
    laser_mm, laser_deg = move_and_turn(pose("robot_laser_off", "laser_joint"),
                                        pose("robot", "laser_joint"))
    rate_50, gap_50 = rate_of(events, "odom", "base_link")
    rate_20, gap_20 = rate_of(slowed, "odom", "base_link")
    expected = {
        "recalibrated": {"parent": "base_link", "child": "camera_link",
                         "translation_mm": camera_mm, "rotation_deg": camera_deg},
        "renamed": {"parent": "camera_link", "left": "camera_color_optical_frame",
                    "right": "camera_colour_optical_frame"},
        "reparented": {"child": "laser", "left": "base_link", "right": "camera_link"},
        "slowed": {"parent": "odom", "child": "base_link", "left_rate_hz": rate_50,
                   "right_rate_hz": rate_20, "left_max_gap_s": gap_50, "right_max_gap_s": gap_20},
        "laser_off": {"parent": "base_link", "child": "laser",
                      "translation_mm": laser_mm, "rotation_deg": laser_deg},
        # What the drivers publish that the URDF lacks.
        "driver_frames": ["map", "odom"],
        # The laser's /tf_static values in robot_laser_republished.mcap: the first and the
        # two changes, in log-time order.
        "laser_republished": laser_history,
    }
    (out / "expected.json").write_text(json.dumps(expected, indent=2) + "\n")


if __name__ == "__main__":
    main()
