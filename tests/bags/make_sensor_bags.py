#!/usr/bin/env python3
"""Make the sensor bags of the bag audit's sensor section (issue 17), with independent tooling.

Messages are real ROS 2 messages (`rosbags`' Humble typestore: sensor_msgs/msg/Image,
CameraInfo, LaserScan, PointCloud2, tf2_msgs/msg/TFMessage, std_msgs/msg/String), serialized
to CDR by `rosbags` and written either by the `rosbags` rosbag2 writer (MCAP and sqlite3
storage) or by the `mcap` package's writer (zstd chunks). Nothing here uses frame-audit's code.

Each bag is a small robot whose sensor header stamps lead, lag or jump relative to `/tf` in a
way a real driver does (see BAGS and tests/data/bags/sensors/README.md). After writing a bag,
this script reads the *file* back (MCAP with the `mcap` package's reader, .db3 with sqlite3)
and writes what it read to `tests/data/bags/sensors/dumps/<file name>.json.gz`: every `/tf` and
`/tf_static` message's transforms and every sensor message's header, in log-time order (ties:
file order). `tf2_sensor_reference.py` runs under the system interpreter (Debian's tf2), which
cannot import `rosbags` or `mcap`; it reads those dumps.

    python3 tests/bags/make_sensor_bags.py          # from the repository root
    /usr/bin/python3 tests/bags/tf2_sensor_reference.py

A sensor topic is one whose message definition starts with a `std_msgs/Header` field (what
the MCAP schema text says; for .db3 the same types by name).
"""

import gzip
import json
import math
import shutil
import sqlite3
import sys
import tempfile
from pathlib import Path

import numpy as np
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer as McapWriter
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore
from rosbags.typesys.base import Nodetype

TS = get_typestore(Stores.ROS2_HUMBLE)
T = TS.types
Header = T["std_msgs/msg/Header"]
Time = T["builtin_interfaces/msg/Time"]

TF = "tf2_msgs/msg/TFMessage"
IMAGE = "sensor_msgs/msg/Image"
CAMERA_INFO = "sensor_msgs/msg/CameraInfo"
SCAN = "sensor_msgs/msg/LaserScan"
CLOUD = "sensor_msgs/msg/PointCloud2"
STRING = "std_msgs/msg/String"
ODOMETRY = "nav_msgs/msg/Odometry"
IMU = "sensor_msgs/msg/Imu"
FIX = "sensor_msgs/msg/NavSatFix"
MARKER = "visualization_msgs/msg/Marker"

START_NS = 1_700_000_000 * 10**9  # log time 0 of every bag (wall clock, ns)
MS = 1_000_000
HZ30_NS = 10**9 // 30  # 33_333_333 ns
TF_DELAY_NS = 2 * MS  # a healthy tf publisher stamps 2 ms before it is logged

REPO = Path(__file__).resolve().parents[2]
OUT = REPO / "tests" / "data" / "bags" / "sensors"

# REP 103: camera_link_from_camera_color_optical_frame, quaternion xyzw.
OPTICAL_XYZW = (-0.5, 0.5, -0.5, 0.5)
IDENTITY = (0.0, 0.0, 0.0, 1.0)

CAMERA_LINK = ("base_link", "camera_link", (0.12, 0.0, 0.31), IDENTITY)
CAMERA_OPTICAL = ("camera_link", "camera_color_optical_frame", (0.0, 0.015, 0.0), OPTICAL_XYZW)
LASER = ("base_link", "laser", (0.2, 0.0, 0.15), IDENTITY)
VELODYNE = ("base_link", "velodyne", (0.0, 0.0, 0.6), IDENTITY)
IMU_LINK = ("base_link", "imu_link", (0.0, 0.0, 0.2), IDENTITY)
GPS = ("base_link", "gps", (-0.1, 0.0, 0.8), IDENTITY)
WRIST_CAMERA = ("tool0", "wrist_camera_optical_frame", (0.0, 0.05, 0.04), OPTICAL_XYZW)


def stamp(ns):
    sec, nanosec = divmod(ns, 10**9)
    return Time(sec=sec, nanosec=nanosec)


def header(stamp_ns, frame_id):
    return Header(stamp=stamp(stamp_ns), frame_id=frame_id)


def yaw_xyzw(yaw):
    return (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


def transform(parent, child, stamp_ns, xyz, xyzw):
    return T["geometry_msgs/msg/TransformStamped"](
        header=header(stamp_ns, parent),
        child_frame_id=child,
        transform=T["geometry_msgs/msg/Transform"](
            translation=T["geometry_msgs/msg/Vector3"](x=xyz[0], y=xyz[1], z=xyz[2]),
            rotation=T["geometry_msgs/msg/Quaternion"](x=xyzw[0], y=xyzw[1], z=xyzw[2], w=xyzw[3]),
        ),
    )


def image(stamp_ns, frame_id, seq):
    data = np.array([(seq * 7 + i) % 256 for i in range(4 * 4 * 3)], dtype=np.uint8)
    return T[IMAGE](header=header(stamp_ns, frame_id), height=4, width=4, encoding="rgb8",
                    is_bigendian=0, step=12, data=data)


def camera_info(stamp_ns, frame_id):
    f, c = 3.2, 2.0
    return T[CAMERA_INFO](
        header=header(stamp_ns, frame_id), height=4, width=4, distortion_model="plumb_bob",
        d=np.zeros(5, dtype=np.float64),
        k=np.array([f, 0, c, 0, f, c, 0, 0, 1], dtype=np.float64),
        r=np.array([1, 0, 0, 0, 1, 0, 0, 0, 1], dtype=np.float64),
        p=np.array([f, 0, c, 0, 0, f, c, 0, 0, 0, 1, 0], dtype=np.float64),
        binning_x=0, binning_y=0,
        roi=T["sensor_msgs/msg/RegionOfInterest"](x_offset=0, y_offset=0, height=0, width=0,
                                                 do_rectify=False))


def laser_scan(stamp_ns, frame_id, seq):
    beams = 16
    ranges = np.array([2.0 + 0.1 * ((seq + i) % 5) for i in range(beams)], dtype=np.float32)
    return T[SCAN](header=header(stamp_ns, frame_id), angle_min=-math.pi,
                   angle_max=math.pi - 2 * math.pi / beams, angle_increment=2 * math.pi / beams,
                   time_increment=0.1 / beams, scan_time=0.1, range_min=0.1, range_max=30.0,
                   ranges=ranges, intensities=np.zeros(0, dtype=np.float32))


def point_cloud(stamp_ns, frame_id, seq):
    points = np.array([[1.0 + 0.01 * seq, 0.0, 0.2], [0.0, 1.0, 0.2], [-1.0, 0.0, 0.3],
                       [0.0, -1.0, 0.1]], dtype="<f4")
    field = T["sensor_msgs/msg/PointField"]
    fields = [field(name=n, offset=4 * i, datatype=7, count=1) for i, n in enumerate("xyz")]
    return T[CLOUD](header=header(stamp_ns, frame_id), height=1, width=len(points), fields=fields,
                    is_bigendian=False, point_step=12, row_step=12 * len(points),
                    data=np.frombuffer(points.tobytes(), dtype=np.uint8), is_dense=True)


def odometry(stamp_ns, frame_id, seq):
    g = T
    return g[ODOMETRY](
        header=header(stamp_ns, frame_id), child_frame_id="base_link",
        pose=g["geometry_msgs/msg/PoseWithCovariance"](
            pose=g["geometry_msgs/msg/Pose"](
                position=g["geometry_msgs/msg/Point"](x=0.05 * seq, y=0.0, z=0.0),
                orientation=g["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0)),
            covariance=np.zeros(36, dtype=np.float64)),
        twist=g["geometry_msgs/msg/TwistWithCovariance"](
            twist=g["geometry_msgs/msg/Twist"](
                linear=g["geometry_msgs/msg/Vector3"](x=0.5, y=0.0, z=0.0),
                angular=g["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.1)),
            covariance=np.zeros(36, dtype=np.float64)))


def imu(stamp_ns, frame_id, seq):
    v3 = T["geometry_msgs/msg/Vector3"]
    cov = np.zeros(9, dtype=np.float64)
    return T[IMU](header=header(stamp_ns, frame_id),
                  orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
                  orientation_covariance=cov, angular_velocity=v3(x=0.0, y=0.0, z=0.1),
                  angular_velocity_covariance=cov,
                  linear_acceleration=v3(x=0.0, y=0.0, z=9.81), linear_acceleration_covariance=cov)


def nav_sat_fix(stamp_ns, frame_id, seq):
    return T[FIX](header=header(stamp_ns, frame_id),
                  status=T["sensor_msgs/msg/NavSatStatus"](status=0, service=1),
                  latitude=48.1 + 1e-6 * seq, longitude=11.5, altitude=520.0,
                  position_covariance=np.zeros(9, dtype=np.float64), position_covariance_type=0)


NUMPY_OF = {"int8": np.int8, "uint8": np.uint8, "int16": np.int16, "uint16": np.uint16,
            "int32": np.int32, "uint32": np.uint32, "int64": np.int64, "uint64": np.uint64,
            "float32": np.float32, "float64": np.float64}


def default_of(typename):
    """A message of this type with every field zero / empty (nested messages too)."""
    _, fields = TS.fielddefs[typename]
    return TS.types[typename](**{name: _default_value(nt, desc) for name, (nt, desc) in fields})


def _default_value(nodetype, desc):
    if nodetype == Nodetype.BASE:
        return "" if desc[0] == "string" else False if desc[0] == "bool" else \
            0.0 if desc[0].startswith("float") else 0
    if nodetype == Nodetype.NAME:
        return default_of(desc)
    (sub_type, sub_desc), length = desc
    numeric = sub_type == Nodetype.BASE and sub_desc[0] in NUMPY_OF
    if nodetype == Nodetype.ARRAY:
        return np.zeros(length, dtype=NUMPY_OF[sub_desc[0]]) if numeric else \
            [_default_value(sub_type, sub_desc) for _ in range(length)]
    return np.zeros(0, dtype=NUMPY_OF[sub_desc[0]]) if numeric else []


def marker(stamp_ns, frame_id, seq):
    """visualization_msgs/msg/Marker: its definition has constants before its header."""
    m = default_of(MARKER)
    m.header = header(stamp_ns, frame_id)
    m.ns, m.id, m.type = "obstacles", seq, 2  # SPHERE
    m.pose.position.x, m.pose.orientation.w = 1.5, 1.0
    m.scale.x = m.scale.y = m.scale.z = 0.3
    m.color.g = m.color.a = 1.0
    return m


class Bag:
    """Messages as (log_ns, topic, type, message); written sorted by log time (stable)."""

    def __init__(self):
        self.events = []

    def add(self, log_ns, topic, msgtype, message):
        self.events.append((START_NS + log_ns, topic, msgtype, message))

    def statics(self, log_ns, edges):
        self.add(log_ns, "/tf_static", TF, T[TF](transforms=[
            transform(p, c, START_NS + log_ns, xyz, q) for p, c, xyz, q in edges]))

    def dynamic(self, parent, child, period_ns, start_ns, end_ns, offset_ns=0,
                value=None, delay_ns=TF_DELAY_NS):
        """One edge on /tf, one TFMessage per sample, logged at start + k*period + offset."""
        log = start_ns + offset_ns
        while log < end_ns:
            t_s = log / 1e9
            xyz, xyzw = value(t_s) if value else ((0.5 * t_s, 0.02 * t_s, 0.0), yaw_xyzw(0.1 * t_s))
            self.add(log, "/tf", TF, T[TF](transforms=[
                transform(parent, child, START_NS + log - delay_ns, xyz, xyzw)]))
            log += period_ns

    def base(self, end_ns, start_ns=0, hz=50, map_start_ns=None):
        """map -> odom (localization) and odom -> base_link (odometry) on /tf."""
        period = 10**9 // hz
        self.dynamic("odom", "base_link", period, start_ns, end_ns)
        self.dynamic("map", "odom", period, start_ns if map_start_ns is None else map_start_ns,
                     end_ns, offset_ns=7 * MS,
                     value=lambda t: ((1.0 + 0.001 * t, 2.0, 0.0), yaw_xyzw(0.2)))

    def periodic(self, topic, msgtype, make, start_ns, end_ns, period_ns, stamp_of):
        """make(stamp_ns, seq) -> message; stamp_of(log_ns, seq) -> header stamp (bag ns)."""
        log, seq = start_ns, 0
        while log < end_ns:
            s = stamp_of(log, seq)
            if s is not None:
                self.add(log, topic, msgtype, make(START_NS + s, seq))
            log = start_ns + (seq + 1) * period_ns
            seq += 1

    def camera(self, start_ns, end_ns, stamp_of, frame="camera_color_optical_frame",
               ns="/camera/color", info_frame=None, period_ns=HZ30_NS):
        """Image + CameraInfo (same stamp, info logged 0.1 ms after the image)."""
        self.periodic(f"{ns}/image_raw", IMAGE, lambda s, q: image(s, frame, q),
                      start_ns, end_ns, period_ns, stamp_of)
        info = info_frame or frame
        self.periodic(f"{ns}/camera_info", CAMERA_INFO, lambda s, q: camera_info(s, info),
                      start_ns + 100_000, end_ns + 100_000, period_ns,
                      lambda log, q: stamp_of(log - 100_000, q))

    def chatter(self, end_ns):
        """A topic without a header: never a sensor topic."""
        log = 0
        while log < end_ns:
            self.add(log + 300 * MS, "/chatter", STRING, T[STRING](data="alive"))
            log += 10**9


def lag(ns):
    return lambda log, seq: log - ns


# ---------------------------------------------------------------------------
# The bags. Times are ns of log time from START_NS.
# ---------------------------------------------------------------------------

def robot_statics(bag, log_ns=0, extra=()):
    bag.statics(log_ns, [CAMERA_LINK, CAMERA_OPTICAL, LASER] + list(extra))


def b_clean():
    """Every sensor message stamped behind the tf already logged: all ready at wait 0. One
    topic, /odometry/filtered, sits on the boundary: logged at the same time as the map ->
    odom transform with its stamp, before it in the file."""
    end = 3000 * MS
    b = Bag()
    robot_statics(b)
    # A boundary: odometry in `odom` logged in the same nanosecond as a map -> odom transform and
    # before it in the file, stamped exactly as that transform. tf2 can place it at arrival
    # only if everything logged up to that time counts (and the newest sample's own stamp).
    b.periodic("/odometry/filtered", ODOMETRY, lambda s, q: odometry(s, "odom", q),
               207 * MS, end - 50 * MS, 100 * MS, lag(TF_DELAY_NS))
    b.base(end)
    # A camera: exposure 25 ms before the message is logged; tf is 2 ms behind and at 50 Hz,
    # so at arrival tf already holds a sample on each edge newer than the image's stamp.
    b.camera(200 * MS, end - 50 * MS, lag(25 * MS))
    # A 2D lidar stamped at the start of its 100 ms sweep.
    b.periodic("/scan", SCAN, lambda s, q: laser_scan(s, "laser", q), 250 * MS, end - 50 * MS,
               100 * MS, lag(105 * MS))
    b.periodic("/camera/depth/points", CLOUD,
               lambda s, q: point_cloud(s, "camera_color_optical_frame", q),
               230 * MS, end - 50 * MS, 10**9 // 15, lag(40 * MS))
    # A cloud in the root frame itself: tf2 answers identity at once.
    b.periodic("/map_points", CLOUD, lambda s, q: point_cloud(s, "map", q), 500 * MS, end,
               10**9, lag(100 * MS))
    b.chatter(end)
    return b


def b_camera_ahead():
    """A camera whose clock runs 5 ms ahead of the robot's (every 10th image 60 ms ahead):
    its images wait for the next tf (late at wait 0, ready at 50 ms except the 60 ms ones),
    and the images after the last /tf never become ready (extrapolation into the future)."""
    end_tf = 3000 * MS
    b = Bag()
    robot_statics(b)
    b.base(end_tf)
    b.camera(200 * MS, end_tf + 120 * MS,
             lambda log, seq: log + (60 * MS if seq % 10 == 9 else 5 * MS))
    b.periodic("/scan", SCAN, lambda s, q: laser_scan(s, "laser", q), 250 * MS, end_tf - 50 * MS,
               100 * MS, lag(105 * MS))
    return b


def b_lidar_jump():
    """A 2D lidar and a 3D lidar stamped at the start of their sweep (ready), and one scan whose
    stamp jumps 2 s ahead (a time sync step): late by about 2 s."""
    end = 4000 * MS
    b = Bag()
    robot_statics(b, extra=[VELODYNE])
    b.base(end)
    b.periodic("/scan", SCAN, lambda s, q: laser_scan(s, "laser", q), 250 * MS, end - 50 * MS,
               100 * MS, lambda log, seq: log + 2000 * MS if seq == 8 else log - 103 * MS)
    b.periodic("/velodyne_points", CLOUD, lambda s, q: point_cloud(s, "velodyne", q),
               270 * MS, end - 50 * MS, 100 * MS, lag(104 * MS))
    return b


def b_stale():
    """tf from 0.4 s to 12 s at 20 Hz. A 10 Hz camera (images 60 ms old when logged: ready) whose
    first logged image was exposed at 0.2 s, before the first tf sample (extrapolation into
    the past); keyframe clouds stamped 1.5 s
    old (ready with the 10 s cache, into the past with --cache 1); two loop-closure clouds
    logged at 11.5 s, one stamped 10.6 s old (pruned from the 10 s cache: into the past) and
    one 9 s old (still in the cache: ready)."""
    end = 12_000 * MS
    b = Bag()
    robot_statics(b)
    b.base(end, start_ns=400 * MS, hz=20)
    b.camera(1000 * MS, end, lambda log, seq: 200 * MS if seq == 0 else log - 60 * MS,
             period_ns=100 * MS)
    b.periodic("/keyframe/points", CLOUD, lambda s, q: point_cloud(s, "camera_color_optical_frame", q),
               2000 * MS, end, 10**9, lag(1500 * MS))
    b.add(11_500 * MS, "/loop_closure/points", CLOUD,
          point_cloud(START_NS + 900 * MS, "base_link", 0))
    b.add(11_500 * MS + 1000, "/loop_closure/points", CLOUD,
          point_cloud(START_NS + 2500 * MS, "base_link", 1))
    return b


def b_startup():
    """Sensor drivers logging before the tf publishers start: camera and lidar from 0 s,
    /tf_static at 0.3 s, map -> odom from 0.6 s, odom -> base_link from 1.0 s. tf2 first does
    not know the frames (unknown_frame), then cannot connect base_link to map (no_path), then
    holds one odometry sample (no_data), then is asked about stamps before its first sample
    (extrapolation_past); after that every message is ready."""
    end = 2500 * MS
    b = Bag()
    robot_statics(b, log_ns=300 * MS)
    period = 20 * MS
    b.dynamic("odom", "base_link", period, 1000 * MS, end)
    b.dynamic("map", "odom", period, 600 * MS, end, offset_ns=7 * MS,
              value=lambda t: ((1.0, 2.0, 0.0), yaw_xyzw(0.2)))
    b.camera(0, end - 50 * MS, lag(25 * MS))
    b.periodic("/scan", SCAN, lambda s, q: laser_scan(s, "laser", q), 50 * MS, end - 50 * MS,
               100 * MS, lag(105 * MS))
    # A cloud in `map` itself: identity once tf2 knows `map` (from 0.607 s), whatever its stamp.
    b.periodic("/map_points", CLOUD, lambda s, q: point_cloud(s, "map", q), 100 * MS, end,
               500 * MS, lag(100 * MS))
    return b


def b_localization_lag():
    """A localization that publishes map -> odom at 10 Hz stamped 150 ms old and dies at 2.5 s,
    an odometry (odom -> base_link, 50 Hz) that starts at 1.0 s, and an arm whose joint states
    give base_link -> tool0 at 10 Hz stamped 50 ms old (a 15 Hz wrist camera under tool0).
    The camera's images wait 125-225 ms for map -> odom (late), never get it after it dies
    (extrapolation_future), and those logged from 1.0 s stamped before odometry's first sample
    fail on two edges: odom -> base_link into the past and map -> odom into the future; tf2
    names the one nearer the source (extrapolation_past). With --target-frame odom tf2 walks
    up from odom first and names map -> odom's future, even before odometry exists."""
    end = 4000 * MS
    b = Bag()
    robot_statics(b, extra=[WRIST_CAMERA])
    b.dynamic("map", "odom", 100 * MS, 0, 2500 * MS, offset_ns=7 * MS, delay_ns=150 * MS,
              value=lambda t: ((1.0, 2.0, 0.0), yaw_xyzw(0.2)))
    b.dynamic("odom", "base_link", 20 * MS, 1000 * MS, end)
    b.dynamic("base_link", "tool0", 100 * MS, 0, end, offset_ns=3 * MS, delay_ns=50 * MS,
              value=lambda t: ((0.3, 0.0, 0.5 + 0.01 * t), IDENTITY))
    b.camera(200 * MS, end - 100 * MS, lag(25 * MS))
    b.camera(210 * MS, end - 100 * MS, lag(25 * MS), frame="wrist_camera_optical_frame",
             ns="/wrist_camera", period_ns=10**9 // 15)
    b.periodic("/scan", SCAN, lambda s, q: laser_scan(s, "laser", q), 250 * MS, end - 50 * MS,
               100 * MS, lag(105 * MS))
    return b


def b_unknown_frames():
    """The clean robot, but the lidar driver says `base_scan` (a frame no transform names) and
    the camera driver writes `/camera_color_optical_frame` (leading slash) in its images, while
    its camera_info says `camera_color_optical_frame`."""
    end = 3000 * MS
    b = Bag()
    robot_statics(b)
    b.base(end)
    b.camera(200 * MS, end - 50 * MS, lag(25 * MS), frame="/camera_color_optical_frame",
             info_frame="camera_color_optical_frame")
    b.periodic("/scan", SCAN, lambda s, q: laser_scan(s, "base_scan", q), 250 * MS, end - 50 * MS,
               100 * MS, lag(105 * MS))
    return b


def b_two_trees():
    """The robot, and an arm whose driver publishes arm_base_link -> tool0 but nobody publishes
    base_link -> arm_base_link: the wrist camera is in a second tree (root arm_base_link)."""
    end = 3000 * MS
    b = Bag()
    robot_statics(b, extra=[WRIST_CAMERA])
    b.base(end)
    b.dynamic("arm_base_link", "tool0", 20 * MS, 0, end, offset_ns=11 * MS,
              value=lambda t: ((0.3, 0.0, 0.5 + 0.01 * t), IDENTITY))
    b.camera(200 * MS, end - 50 * MS, lag(25 * MS))
    b.camera(210 * MS, end - 50 * MS, lag(25 * MS), frame="wrist_camera_optical_frame",
             ns="/wrist_camera", period_ns=10**9 // 15)
    # One topic in both trees (a merged cloud alternating its frame): by default two entries,
    # one per root; against one target, one entry with both frame_ids.
    b.periodic("/merged/points", CLOUD,
               lambda s, q: point_cloud(s, ("camera_color_optical_frame", "wrist_camera_optical_frame")[q % 2], q),
               260 * MS, end - 50 * MS, 100 * MS, lag(40 * MS))
    return b


def b_header_mistakes():
    """Header mistakes of real drivers on the clean robot: an IMU driver that leaves frame_id
    empty (/imu/data; /imu/data_raw says imu_link), a camera driver whose camera_info is never
    stamped (stamp 0: tf2 then uses the latest common time), and a GPS receiver that stamps
    in GPS time, 18 s ahead of UTC (/gps/fix: extrapolation into the future, never ready).
    NavSatFix (as rosbags writes it) and Marker (as every ROS 2 recorder writes it) define
    constants before their header field: sensor topics all the same."""
    end = 3000 * MS
    b = Bag()
    robot_statics(b, extra=[IMU_LINK, GPS])
    b.base(end)
    b.periodic("/camera/color/image_raw", IMAGE,
               lambda s, q: image(s, "camera_color_optical_frame", q), 200 * MS, end - 50 * MS,
               HZ30_NS, lag(25 * MS))
    b.periodic("/camera/color/camera_info", CAMERA_INFO,
               lambda s, q: camera_info(s, "camera_color_optical_frame"), 200 * MS + 100_000,
               end - 50 * MS, HZ30_NS, lambda log, q: -START_NS)
    b.periodic("/imu/data", IMU, lambda s, q: imu(s, "", q), 203 * MS, end - 50 * MS,
               20 * MS, lag(5 * MS))
    b.periodic("/imu/data_raw", IMU, lambda s, q: imu(s, "imu_link", q), 204 * MS, end - 50 * MS,
               20 * MS, lag(5 * MS))
    b.periodic("/gps/fix", FIX, lambda s, q: nav_sat_fix(s, "gps", q), 250 * MS, end - 50 * MS,
               200 * MS, lambda log, q: log + 18 * 10**9)
    # Marker's definition, in real bags too, lists its constants before `std_msgs/Header header`.
    b.periodic("/visualization_marker", MARKER, lambda s, q: marker(s, "base_link", q), 270 * MS,
               end - 50 * MS, 500 * MS, lag(30 * MS))
    return b


def b_single_sample():
    """A calibration node that published base_link -> tool0 once on /tf (at 0.5 s, stamp
    0.498 s) instead of /tf_static: the wrist camera's images are judged against an edge holding
    one sample ("only time ... is in the buffer"), except one image stamped exactly then."""
    end = 3000 * MS
    b = Bag()
    robot_statics(b, extra=[WRIST_CAMERA])
    b.base(end)
    b.dynamic("base_link", "tool0", 10 * end, 500 * MS, 501 * MS,
              value=lambda t: ((0.3, 0.0, 0.5), IDENTITY))
    b.camera(200 * MS, end - 50 * MS, lag(25 * MS))
    b.camera(210 * MS, end - 50 * MS,
             lambda log, seq: 498 * MS if seq == 5 else log - 25 * MS,
             frame="wrist_camera_optical_frame", ns="/wrist_camera", period_ns=10**9 // 15)
    return b


# (file name, scenario, writer): "rosbags-mcap" / "rosbags-sqlite3" (rosbags' rosbag2 writer,
# the storage file copied out of its directory) or "mcap-zstd" (the mcap package's writer).
BAGS = [
    ("clean.mcap", b_clean, "rosbags-mcap"),
    ("clean.db3", b_clean, "rosbags-sqlite3"),
    ("camera_ahead.mcap", b_camera_ahead, "rosbags-mcap"),
    ("camera_ahead.db3", b_camera_ahead, "rosbags-sqlite3"),
    ("lidar_jump.mcap", b_lidar_jump, "mcap-zstd"),
    ("stale.mcap", b_stale, "mcap-zstd"),
    ("startup.mcap", b_startup, "rosbags-mcap"),
    ("localization_lag.mcap", b_localization_lag, "mcap-zstd"),
    ("unknown_frames.mcap", b_unknown_frames, "rosbags-mcap"),
    ("two_trees.mcap", b_two_trees, "rosbags-mcap"),
    ("header_mistakes.mcap", b_header_mistakes, "mcap-zstd"),
    ("single_sample.mcap", b_single_sample, "mcap-zstd"),
]


def serialize(message, msgtype):
    return bytes(TS.serialize_cdr(message, msgtype))


def sorted_events(bag):
    return sorted(bag.events, key=lambda e: e[0])  # stable: ties keep the order of add()


def write_rosbag2(path, bag, storage):
    with tempfile.TemporaryDirectory() as tmp:
        bag_dir = Path(tmp) / "bag"
        with Writer(bag_dir, version=8, storage_plugin=storage) as writer:
            connections = {}
            for log_ns, topic, msgtype, message in sorted_events(bag):
                if topic not in connections:
                    connections[topic] = writer.add_connection(topic, msgtype, typestore=TS)
                writer.write(connections[topic], log_ns, serialize(message, msgtype))
        shutil.copy(next(bag_dir.glob(f"*{path.suffix}")), path)


def write_mcap_zstd(path, bag):
    with open(path, "wb") as f:
        writer = McapWriter(f, compression=CompressionType.ZSTD, chunk_size=1 << 15)
        writer.start(profile="ros2", library="make_sensor_bags.py (mcap + rosbags)")
        schemas, channels = {}, {}
        for log_ns, topic, msgtype, message in sorted_events(bag):
            if msgtype not in schemas:
                text, _ = TS.generate_msgdef(msgtype, ros_version=2)
                schemas[msgtype] = writer.register_schema(msgtype, "ros2msg", text.encode())
            if topic not in channels:
                channels[topic] = writer.register_channel(topic, "cdr", schemas[msgtype])
            writer.add_message(channels[topic], log_time=log_ns, publish_time=log_ns,
                               data=serialize(message, msgtype))
        writer.finish()


# ---------------------------------------------------------------------------
# Reading the files back (not with the writer that made them).
# ---------------------------------------------------------------------------

def starts_with_header(schema_text):
    """Whether the first field of the (top-level) definition is a std_msgs/Header. Constants
    (`uint8 COVARIANCE_TYPE_UNKNOWN=0`, which rosbags writes before the fields of NavSatFix)
    are no fields; comments and blank lines are skipped."""
    for line in schema_text.splitlines():
        text = line.split("#", 1)[0].strip()
        if not text or "=" in text:
            continue
        if text.startswith("MSG:") or text.startswith("==="):
            return False
        return text.split()[0] in ("std_msgs/Header", "std_msgs/msg/Header", "Header")
    return False


def read_mcap(path):
    """(log_ns, topic, type, schema text, cdr bytes) in file order."""
    with open(path, "rb") as f:
        reader = make_reader(f)
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            yield message.log_time, channel.topic, schema.name, schema.data.decode(), message.data


def read_db3(path):
    con = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        topics = {i: (name, ty) for i, name, ty in con.execute("SELECT id, name, type FROM topics")}
        for topic_id, ts, data in con.execute(
                "SELECT topic_id, timestamp, data FROM messages ORDER BY id"):
            name, ty = topics[topic_id]
            yield ts, name, ty, TS.generate_msgdef(ty, ros_version=2)[0], bytes(data)
    finally:
        con.close()


def ns_of(t):
    return t.sec * 10**9 + t.nanosec


def dump(path):
    """What the file holds, in log-time order (ties: file order)."""
    rows = list(read_mcap(path) if path.suffix == ".mcap" else read_db3(path))
    rows.sort(key=lambda r: r[0])
    out = []
    for log_ns, topic, msgtype, schema_text, data in rows:
        if topic in ("/tf", "/tf_static") and msgtype == TF:
            msg = TS.deserialize_cdr(data, msgtype)
            out.append({"log_ns": log_ns, "topic": topic, "transforms": [
                [t.header.frame_id, t.child_frame_id, ns_of(t.header.stamp),
                 [t.transform.translation.x, t.transform.translation.y, t.transform.translation.z],
                 [t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z,
                  t.transform.rotation.w]] for t in msg.transforms]})
        elif starts_with_header(schema_text):
            msg = TS.deserialize_cdr(data, msgtype)
            out.append({"log_ns": log_ns, "topic": topic, "type": msgtype,
                        "frame_id": msg.header.frame_id, "stamp_ns": ns_of(msg.header.stamp)})
    return out


def check_dump(name, bag, rows):
    """The file holds what the scenario meant, no more, no less."""
    want = [(log, topic) for log, topic, _, _ in sorted_events(bag)
            if topic != "/chatter"]
    got = [(r["log_ns"], r["topic"]) for r in rows]
    if sorted(want) != sorted(got):
        sys.exit(f"{name}: read back {len(got)} tf/sensor messages, wrote {len(want)}")


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    shutil.rmtree(OUT / "dumps", ignore_errors=True)
    (OUT / "dumps").mkdir()
    total = 0
    for name, make, how in BAGS:
        bag = make()
        path = OUT / name
        if how == "rosbags-mcap":
            write_rosbag2(path, bag, StoragePlugin.MCAP)
        elif how == "rosbags-sqlite3":
            write_rosbag2(path, bag, StoragePlugin.SQLITE3)
        else:
            write_mcap_zstd(path, bag)
        rows = dump(path)
        check_dump(name, bag, rows)
        text = json.dumps({"file": name, "writer": how, "messages": rows}, separators=(",", ":"))
        # gzip with mtime 0: the same bag gives the same bytes.
        with open(OUT / "dumps" / f"{name}.json.gz", "wb") as raw:
            with gzip.GzipFile(filename="", mode="wb", fileobj=raw, mtime=0, compresslevel=9) as gz:
                gz.write((text + "\n").encode())
        size = path.stat().st_size
        total += size
        sensors = sum(1 for r in rows if "stamp_ns" in r)
        print(f"{name:24} {size:7} bytes  {len(rows) - sensors:4} tf  {sensors:4} sensor messages  ({how})")
        if size > 200_000:
            sys.exit(f"{name} is {size} bytes: keep each bag under 200 kB")
    print(f"total {total} bytes")
    if total > 1_500_000:
        sys.exit("the set is over 1.5 MB")


if __name__ == "__main__":
    main()
