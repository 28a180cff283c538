#!/usr/bin/env python3
"""Make the small ROS 2 bags the bag-audit tests read, with independent tooling.

Messages are serialized to CDR by `rosbags` (its typestore, both byte orders) and written
either by the `rosbags` rosbag2 writer (MCAP and sqlite3 storage, bag directories with
metadata.yaml) or by the `mcap` package's writer (zstd / lz4 chunks). Nothing here uses
frame-audit's own code.

Every bag shares one clean robot (map -> odom -> base_link -> {camera_link ->
camera_optical_frame, laser}, plus a PointStamped topic in base_link) over 4 s of log time
from START; each fault bag changes one thing at a known edge and time (see FAULTS).

    python3 -m venv /work/venvs/bag && /work/venvs/bag/bin/pip install rosbags mcap
    /work/venvs/bag/bin/python tests/bags/make_bags.py tests/data/bags
    /work/venvs/bag/bin/python tests/bags/make_bags.py --fleet /tmp/fleet.mcap   # big, not committed
"""

import argparse
import math
import random
import shutil
import sys
import tempfile
from pathlib import Path

from mcap.writer import CompressionType, Writer as McapWriter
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
PointStamped = TS.types["geometry_msgs/msg/PointStamped"]
Point = TS.types["geometry_msgs/msg/Point"]
String = TS.types["std_msgs/msg/String"]

TF = "tf2_msgs/msg/TFMessage"
START = 1_700_000_000 * 10**9  # log time of the first message, ns (wall clock)
DURATION_S = 4.0
DELAY_NS = 2_000_000  # stamp-to-log delay of a healthy publisher
# REP 103: camera_link_from_camera_optical_frame, quaternion xyzw.
OPTICAL_XYZW = (-0.5, 0.5, -0.5, 0.5)
IDENTITY = (0.0, 0.0, 0.0, 1.0)


def ns(t_s):
    return START + round(t_s * 1e9)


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


def yaw_xyzw(yaw):
    return (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


class Scenario:
    """Messages as (log_ns, topic, type, payload object or raw bytes), in any order."""

    def __init__(self):
        self.events = []

    def add(self, log_ns, topic, msgtype, message):
        self.events.append((log_ns, topic, msgtype, message))

    def dynamic(self, parent, child, hz, start_s=0.0, end_s=DURATION_S, topic="/tf",
                stamp=None, value=None, skip=None):
        """One edge at `hz`; stamp(t_s, log_ns) -> stamp_ns; value(t_s) -> (xyz, xyzw)."""
        n = int(round((end_s - start_s) * hz))
        for i in range(n):
            t = start_s + i / hz
            if skip and skip(t):
                continue
            log = ns(t)
            stamp_ns = stamp(t, log) if stamp else log - DELAY_NS
            xyz, xyzw = value(t) if value else ((0.1 * t, 0.0, 0.0), yaw_xyzw(0.05 * t))
            self.add(log, topic, TF, TFMessage(transforms=[tf(parent, child, stamp_ns, xyz, xyzw)]))

    def static(self, t_s, edges, topic="/tf_static"):
        log = ns(t_s)
        self.add(log, topic, TF, TFMessage(transforms=[tf(p, c, log, xyz, q) for p, c, xyz, q in edges]))


CAMERA = ("base_link", "camera_link", (0.12, 0.0, 0.31), IDENTITY)
OPTICAL = ("camera_link", "camera_optical_frame", (0.0, 0.0, 0.0), OPTICAL_XYZW)
LASER = ("base_link", "laser", (0.2, 0.0, 0.15), IDENTITY)


def clean(skip_statics=False, odom=None, map_odom=None, points_frame="base_link", laser=True):
    """The healthy robot. `odom` / `map_odom` override dynamic() keyword arguments."""
    s = Scenario()
    if not skip_statics:
        s.static(0.0, [CAMERA, OPTICAL] + ([LASER] if laser else []))
    s.dynamic("map", "odom", 10, value=lambda t: ((5.0 + 0.01 * t, 2.0, 0.0), yaw_xyzw(0.3)),
              **(map_odom or {}))
    s.dynamic("odom", "base_link", 20, **(odom or {}))
    for i in range(int(DURATION_S * 5)):
        t = i / 5 + 0.01
        log = ns(t)
        sec, nanosec = divmod(log - DELAY_NS, 10**9)
        s.add(log, "/target", "geometry_msgs/msg/PointStamped", PointStamped(
            header=Header(stamp=Time(sec=sec, nanosec=nanosec), frame_id=points_frame),
            point=Point(x=1.0, y=0.0, z=0.0)))
    return s


def at(t_target, hz=20):
    """The sample time of a `hz` edge closest to t_target."""
    return round(t_target * hz) / hz


def odom_value_at(t_fault, xyz=None, xyzw=None):
    def value(t):
        if abs(t - t_fault) < 1e-9:
            return (xyz or (0.1 * t, 0.0, 0.0)), (xyzw or yaw_xyzw(0.05 * t))
        return (0.1 * t, 0.0, 0.0), yaw_xyzw(0.05 * t)
    return value


def extra_tf(s, t_s, edges, topic="/tf"):
    log = ns(t_s)
    s.add(log, topic, TF, TFMessage(transforms=[tf(p, c, log - DELAY_NS, xyz, q) for p, c, xyz, q in edges]))


def f_non_finite():
    return clean(odom={"value": odom_value_at(2.0, xyz=(float("nan"), 0.0, 0.0))})


def f_quaternion_invalid():
    return clean(odom={"value": odom_value_at(2.0, xyzw=(0.0, 0.0, 0.0, 1.1))})


def f_quaternion_untrusted():
    w = 1.0 + 1e-4  # |q| - 1 = 1e-4: tf2 accepts (|q|^2 - 1 = 2e-4 < 0.01)
    return clean(odom={"value": odom_value_at(2.0, xyzw=(0.0, 0.0, 0.0, w))})


def f_empty_frame():
    s = clean()
    extra_tf(s, 2.0, [("base_link", "", (0.1, 0.0, 0.0), IDENTITY)])
    return s


def f_self_parent():
    s = clean()
    extra_tf(s, 2.0, [("base_link", "base_link", (0.1, 0.0, 0.0), IDENTITY)])
    return s


def f_two_parents():
    # From 2.0 s a second node publishes laser under odom.
    s = clean()
    s.dynamic("odom", "laser", 10, start_s=2.0, end_s=3.0,
              value=lambda t: ((0.3, 0.0, 0.15), IDENTITY))
    return s


def f_cycle():
    # From 2.0 s base_link is also published as a child of camera_link:
    # base_link -> camera_link -> base_link.
    s = clean()
    s.dynamic("camera_link", "base_link", 10, start_s=2.0, end_s=3.0,
              value=lambda t: ((-0.12, 0.0, -0.31), IDENTITY))
    return s


def f_disconnected():
    # A second robot's tree, never joined to map, from 1.0 s.
    s = clean()
    s.dynamic("robot2/odom", "robot2/base_link", 10, start_s=1.0, end_s=3.0)
    return s


def f_leading_slash():
    # The laser's static publisher says "/base_link".
    s = clean(laser=False)
    s.static(0.0, [("/base_link", "laser", (0.2, 0.0, 0.15), IDENTITY)])
    return s


def f_frame_not_in_tree():
    return clean(points_frame="imu_link")


def f_stall():
    # odom -> base_link (20 Hz) publishes nothing from 2.0 s to 3.0 s.
    return clean(odom={"skip": lambda t: 2.0 + 1e-9 < t < 3.0 - 1e-9})


def f_stamp_backwards():
    def stamp(t, log):
        if abs(t - 2.0) < 1e-9:
            return log - DELAY_NS - 200_000_000
        return log - DELAY_NS
    return clean(odom={"stamp": stamp})


def f_repeated_stamp():
    def stamp(t, log):
        if abs(t - 2.0) < 1e-9:
            return ns(1.95) - DELAY_NS  # the stamp of the previous sample
        return log - DELAY_NS
    return clean(odom={"stamp": stamp})


def f_stamp_ahead_of_log():
    # map -> odom comes from a machine whose clock runs 0.2 s ahead, the whole bag.
    return clean(map_odom={"stamp": lambda t, log: log + 200_000_000})


def f_delay():
    # map -> odom is stamped 0.8 s before it is logged, the whole bag.
    return clean(map_odom={"stamp": lambda t, log: log - 800_000_000})


def f_clock_domain():
    # map -> odom is stamped in sim time (seconds since 0), the rest in wall time.
    return clean(map_odom={"stamp": lambda t, log: round(t * 1e9) + 1})


def f_static_changed():
    s = clean()
    s.static(2.0, [("base_link", "laser", (0.3, 0.0, 0.15), IDENTITY)])
    return s


def f_static_late():
    s = clean(laser=False)
    s.static(2.0, [LASER])
    return s


def f_static_and_dynamic():
    s = clean()
    s.dynamic("base_link", "laser", 10, start_s=2.0, end_s=3.0,
              value=lambda t: (LASER[2], IDENTITY))
    return s


def f_optical_convention():
    s = clean(skip_statics=True)
    s.static(0.0, [CAMERA, ("camera_link", "camera_optical_frame", (0.0, 0.0, 0.0), IDENTITY), LASER])
    return s


def f_unit_plausibility():
    # The laser mount typed in millimetres, declared as metres.
    s = clean(laser=False)
    s.static(0.0, [("base_link", "laser", (200.0, 0.0, 150.0), IDENTITY)])
    return s


def f_unknown_schema():
    # /tf_static carries std_msgs/String: the statics are missing, the rest is clean.
    s = clean(skip_statics=True)
    s.add(ns(0.0), "/tf_static", "std_msgs/msg/String", String(data="base_link camera_link"))
    return s


def f_undecodable():
    s = clean()
    good = bytes(TS.serialize_cdr(TFMessage(transforms=[tf("odom", "base_link", ns(2.0), (0, 0, 0), IDENTITY)]), TF))
    s.add(ns(2.0) + 1_000_000, "/tf", TF, good[: len(good) // 2])  # cut in half
    return s


def f_no_transforms():
    s = clean()
    s.events = [e for e in s.events if e[1] not in ("/tf", "/tf_static")]
    return s


FAULTS = {
    "non_finite": f_non_finite,
    "quaternion_invalid": f_quaternion_invalid,
    "quaternion_untrusted": f_quaternion_untrusted,
    "empty_frame": f_empty_frame,
    "self_parent": f_self_parent,
    "two_parents": f_two_parents,
    "cycle": f_cycle,
    "disconnected": f_disconnected,
    "leading_slash": f_leading_slash,
    "frame_not_in_tree": f_frame_not_in_tree,
    "stall": f_stall,
    "stamp_backwards": f_stamp_backwards,
    "repeated_stamp": f_repeated_stamp,
    "stamp_ahead_of_log": f_stamp_ahead_of_log,
    "delay": f_delay,
    "clock_domain": f_clock_domain,
    "static_changed": f_static_changed,
    "static_late": f_static_late,
    "static_and_dynamic": f_static_and_dynamic,
    "optical_convention": f_optical_convention,
    "unit_plausibility": f_unit_plausibility,
    "unknown_schema": f_unknown_schema,
    "undecodable": f_undecodable,
    "no_transforms": f_no_transforms,
}


def payload(message, msgtype, little_endian=True):
    if isinstance(message, (bytes, bytearray)):
        return bytes(message)
    return bytes(TS.serialize_cdr(message, msgtype, little_endian=little_endian))


def write_rosbag2(bag_dir, scenario, storage, little_endian=True):
    """A rosbag2 directory (metadata.yaml + one storage file) by the rosbags writer."""
    events = sorted(scenario.events, key=lambda e: e[0])
    with Writer(bag_dir, version=8, storage_plugin=storage) as writer:
        connections = {}
        for _, topic, msgtype, _ in events:
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, msgtype, typestore=TS)
        for log_ns, topic, msgtype, message in events:
            writer.write(connections[topic], log_ns, payload(message, msgtype, little_endian))


def write_mcap(path, scenario, compression, chunk_size=1 << 14, little_endian=True):
    """An MCAP file with compressed chunks by the `mcap` package's writer."""
    events = sorted(scenario.events, key=lambda e: e[0])
    with open(path, "wb") as f:
        writer = McapWriter(f, compression=compression, chunk_size=chunk_size)
        writer.start(profile="ros2", library="make_bags.py (mcap + rosbags)")
        schemas, channels = {}, {}
        for log_ns, topic, msgtype, message in events:
            if msgtype not in schemas:
                text, _ = TS.generate_msgdef(msgtype, ros_version=2)
                schemas[msgtype] = writer.register_schema(msgtype, "ros2msg", text.encode())
            if topic not in channels:
                channels[topic] = writer.register_channel(topic, "cdr", schemas[msgtype])
            writer.add_message(channels[topic], log_time=log_ns, data=payload(message, msgtype, little_endian),
                               publish_time=log_ns)
        writer.finish()


def storage_file(bag_dir, suffix):
    return next(Path(bag_dir).glob(f"*{suffix}"))


def make_small(out):
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        # The clean robot as a whole rosbag2 directory (metadata.yaml + .mcap).
        clean_dir = out / "clean_dir"
        shutil.rmtree(clean_dir, ignore_errors=True)
        write_rosbag2(clean_dir, clean(), StoragePlugin.MCAP)
        # Single files from rosbags directories.
        for name, make, storage, little in [
            ("clean", clean, StoragePlugin.MCAP, True),
            ("clean_big_endian", clean, StoragePlugin.MCAP, False),
            ("clean_db3", clean, StoragePlugin.SQLITE3, True),
            ("static_changed_db3", f_static_changed, StoragePlugin.SQLITE3, True),
        ] + [(f"fault_{k}", v, StoragePlugin.MCAP, True) for k, v in FAULTS.items()]:
            d = tmp / name
            write_rosbag2(d, make(), storage, little)
            suffix = ".mcap" if storage == StoragePlugin.MCAP else ".db3"
            shutil.copy(storage_file(d, suffix), out / f"{name}{suffix}")
        # Compressed chunks by the mcap writer.
        write_mcap(out / "clean_zstd.mcap", clean(), CompressionType.ZSTD)
        write_mcap(out / "clean_lz4.mcap", clean(), CompressionType.LZ4)
        # A recorder that crashed: the zstd file cut inside its data section.
        data = (out / "clean_zstd.mcap").read_bytes()
        (out / "truncated.mcap").write_bytes(data[: len(data) * 6 // 10])
        # MCAP magic followed by random bytes; an empty file.
        rng = random.Random(11)
        (out / "garbage.mcap").write_bytes(b"\x89MCAP0\r\n" + bytes(rng.randrange(256) for _ in range(4096)))
        (out / "empty.mcap").write_bytes(b"")


def make_fleet(path, frames=200, hz=100, duration_s=120.0):
    """A fleet robot's bag: `frames` dynamic edges at `hz` in one /tf message per tick, ten
    statics, zstd chunks: 200 edges x 100 Hz x 120 s = 2.4 M transforms."""
    statics = 10
    dynamic = frames
    # A bushy tree, as a robot's is: each link carries three more.
    edges = [("map", "odom")] + [(("odom" if i == 0 else f"link_{(i - 1) // 3}"), f"link_{i}")
                                 for i in range(dynamic - 1)]
    static_edges = [(f"link_{i}", f"sensor_{i}") for i in range(statics)]
    text, _ = TS.generate_msgdef(TF, ros_version=2)
    with open(path, "wb") as f:
        writer = McapWriter(f, compression=CompressionType.ZSTD, chunk_size=1 << 20)
        writer.start(profile="ros2", library="make_bags.py (mcap + rosbags)")
        schema = writer.register_schema(TF, "ros2msg", text.encode())
        tf_channel = writer.register_channel("/tf", "cdr", schema)
        static_channel = writer.register_channel("/tf_static", "cdr", schema)
        static_msg = TFMessage(transforms=[tf(p, c, START, (0.1, 0.0, 0.05), IDENTITY) for p, c in static_edges])
        writer.add_message(static_channel, log_time=START, data=payload(static_msg, TF), publish_time=START)
        ticks = int(duration_s * hz)
        for k in range(ticks):
            log = START + k * (10**9 // hz)
            stamp = log - DELAY_NS
            yaw = yaw_xyzw(0.001 * k)
            msg = TFMessage(transforms=[tf(p, c, stamp, (0.1, 0.01 * (k % 7), 0.0), yaw) for p, c in edges])
            writer.add_message(tf_channel, log_time=log, data=payload(msg, TF), publish_time=log)
        writer.finish()
    print(f"{path}: {ticks * len(edges) + statics} transforms", file=sys.stderr)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("out", nargs="?", default="tests/data/bags", type=Path)
    parser.add_argument("--fleet", type=Path, help="write the big fleet bag here instead")
    args = parser.parse_args()
    if args.fleet:
        make_fleet(args.fleet)
    else:
        make_small(args.out)


if __name__ == "__main__":
    main()
