#!/usr/bin/env python3
"""Make the big bags the bag audit's speed is measured on (not committed), with the same
independent tooling as tests/bags/make_bags.py: `rosbags` serializes the CDR, the `mcap`
package writes the file (zstd chunks). Nothing here uses frame-audit's own code.

    python3 -m venv /work/venvs/bag && /work/venvs/bag/bin/pip install rosbags mcap numpy
    /work/venvs/bag/bin/python benches/make_bench_bags.py --robot /tmp/robot.mcap
    /work/venvs/bag/bin/python benches/make_bench_bags.py --sensors /tmp/sensors.mcap

`--robot`: a bag like a real robot's, many small /tf messages: a mobile manipulator whose
robot_state_publisher sends 22 joints in one message at 200 Hz, and five more publishers of
one or two transforms each (odometry, localization, an IMU-levelled base, a gimbal, a
spinning lidar mount), 480 s: 336,001 messages, 2.4 M transforms, noisy float64 values as
real joints and filters give (they do not compress away), 768 KiB zstd chunks as
`ros2 bag record` writes them: 66 MB. The fleet bag of `tests/bags/make_bags.py --fleet` is the
other kind: 12,000 messages of 200 transforms.

`--sensors`: a sensor-heavy bag: 640x480 rgb8 images and camera info at 15 Hz, 16-beam
point clouds at 10 Hz, a laser scan at 40 Hz, an IMU at 200 Hz, and a small /tf tree,
6 s: 2,041 messages, 75 MB of zstd chunks holding 101 MB of records, nearly all of it
pixels and points (noisy, as a sensor's are, so zstd gains little). The audit reads only
the header of a sensor message, so its time is mostly the chunks' decompression.

Both robots are healthy: `frame-audit bag` reports no finding on either.
"""

import argparse
import heapq
import math
import random
import sys
from pathlib import Path

import numpy as np
from mcap.writer import CompressionType, Writer as McapWriter
from rosbags.typesys import Stores, get_typestore

TS = get_typestore(Stores.ROS2_HUMBLE)
T = TS.types
TF = "tf2_msgs/msg/TFMessage"
START = 1_700_000_000 * 10**9  # log time of the first message, ns (wall clock)
CHUNK_BYTES = 768 * 1024  # rosbag2's MCAP default
IDENTITY = (0.0, 0.0, 0.0, 1.0)
OPTICAL_XYZW = (-0.5, 0.5, -0.5, 0.5)  # REP 103: camera_link_from_camera_optical_frame


def header(stamp_ns, frame_id):
    sec, nanosec = divmod(stamp_ns, 10**9)
    return T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec),
                                    frame_id=frame_id)


def tf(parent, child, stamp_ns, xyz, xyzw):
    return T["geometry_msgs/msg/TransformStamped"](
        header=header(stamp_ns, parent),
        child_frame_id=child,
        transform=T["geometry_msgs/msg/Transform"](
            translation=T["geometry_msgs/msg/Vector3"](x=xyz[0], y=xyz[1], z=xyz[2]),
            rotation=T["geometry_msgs/msg/Quaternion"](x=xyzw[0], y=xyzw[1], z=xyzw[2], w=xyzw[3]),
        ),
    )


def axis_xyzw(axis, angle):
    s, c = math.sin(angle / 2), math.cos(angle / 2)
    return {"x": (s, 0.0, 0.0, c), "y": (0.0, s, 0.0, c), "z": (0.0, 0.0, s, c)}[axis]


def publisher(topic, msgtype, hz, duration_s, make, rng, delay_ms=(1.0, 4.0)):
    """Messages of one publisher in log-time order: (log_ns, topic, type, message). The stamp
    is the tick; the log time follows it by a random 1-4 ms, as a recorder's does."""
    period_ns = round(1e9 / hz)
    for k in range(int(duration_s * hz)):
        stamp = START + k * period_ns
        log = stamp + round(rng.uniform(*delay_ms) * 1e6)
        yield log, topic, msgtype, make(k, k / hz, stamp)


def noisy(rng, scale):
    return rng.gauss(0.0, scale)


# The mobile manipulator's moving joints: (parent, child, xyz, axis or "prismatic_z").
JOINTS = [
    ("base_link", "torso_lift_link", (-0.086, 0.0, 0.377), "prismatic_z"),
    ("torso_lift_link", "shoulder_pan_link", (0.119, 0.0, 0.348), "z"),
    ("shoulder_pan_link", "shoulder_lift_link", (0.117, 0.0, 0.060), "y"),
    ("shoulder_lift_link", "upperarm_roll_link", (0.219, 0.0, 0.0), "x"),
    ("upperarm_roll_link", "elbow_flex_link", (0.133, 0.0, 0.0), "y"),
    ("elbow_flex_link", "forearm_roll_link", (0.197, 0.0, 0.0), "x"),
    ("forearm_roll_link", "wrist_flex_link", (0.125, 0.0, 0.0), "y"),
    ("wrist_flex_link", "wrist_roll_link", (0.139, 0.0, 0.0), "x"),
    ("wrist_roll_link", "l_gripper_finger_link", (0.166, 0.05, 0.0), "prismatic_y"),
    ("wrist_roll_link", "r_gripper_finger_link", (0.166, -0.05, 0.0), "prismatic_y"),
    ("torso_lift_link", "head_pan_link", (0.053, 0.0, 0.603), "z"),
    ("head_pan_link", "head_tilt_link", (0.143, 0.0, 0.058), "y"),
    ("base_link", "wheel_fl_link", (0.25, 0.2, 0.06), "y"),
    ("base_link", "wheel_fr_link", (0.25, -0.2, 0.06), "y"),
    ("base_link", "wheel_rl_link", (-0.25, 0.2, 0.06), "y"),
    ("base_link", "wheel_rr_link", (-0.25, -0.2, 0.06), "y"),
    ("base_link", "caster_fl_link", (0.3, 0.15, 0.03), "z"),
    ("base_link", "caster_fr_link", (0.3, -0.15, 0.03), "z"),
    ("base_link", "caster_rl_link", (-0.3, 0.15, 0.03), "z"),
    ("base_link", "caster_rr_link", (-0.3, -0.15, 0.03), "z"),
    ("torso_lift_link", "bellows_link", (0.0, 0.0, 0.2), "prismatic_z"),
    ("base_link", "laser_tilt_link", (0.235, 0.0, 0.29), "y"),
]

ROBOT_STATICS = [
    ("base_link", "laser_link", (0.235, 0.0, 0.35), IDENTITY),
    ("base_link", "imu_link", (0.0, 0.0, 0.2), IDENTITY),
    ("head_tilt_link", "head_camera_link", (0.055, 0.0, 0.022), IDENTITY),
    ("head_camera_link", "head_camera_rgb_optical_frame", (0.0, 0.02, 0.0), OPTICAL_XYZW),
    ("head_camera_link", "head_camera_depth_optical_frame", (0.0, 0.045, 0.0), OPTICAL_XYZW),
    ("wrist_roll_link", "gripper_link", (0.166, 0.0, 0.0), IDENTITY),
    ("gimbal_pitch_link", "gimbal_camera_link", (0.03, 0.0, 0.0), IDENTITY),
    ("gimbal_camera_link", "gimbal_camera_optical_frame", (0.0, 0.0, 0.0), OPTICAL_XYZW),
    ("lidar_spin_link", "velodyne", (0.0, 0.0, 0.05), IDENTITY),
    ("base_link", "bumper_link", (0.35, 0.0, 0.1), IDENTITY),
]


def robot_messages(duration_s, seed=17):
    rng = random.Random(seed)
    phase = [rng.uniform(0, 2 * math.pi) for _ in JOINTS]

    def joints(k, t, stamp):
        out = []
        for (parent, child, xyz, axis), p in zip(JOINTS, phase):
            q = 0.6 * math.sin(0.3 * t + p) + noisy(rng, 1e-4)  # encoder noise
            if axis.startswith("prismatic"):
                d = 0.05 * (1 + math.sin(0.1 * t + p)) + noisy(rng, 1e-5)
                offset = (xyz[0], xyz[1] + d, xyz[2]) if axis.endswith("y") else (xyz[0], xyz[1], xyz[2] + d)
                out.append(tf(parent, child, stamp, offset, IDENTITY))
            else:
                # A joint's axis wobbles by a few microradians (bearing play, calibration).
                x, y, z, w = axis_xyzw(axis, q)
                wobble = noisy(rng, 5e-6)
                x, y = (x + wobble, y) if axis != "x" else (x, y + wobble)
                norm = math.sqrt(x * x + y * y + z * z + w * w)
                out.append(tf(parent, child, stamp, xyz, (x / norm, y / norm, z / norm, w / norm)))
        return T[TF](transforms=out)

    def odom(k, t, stamp):
        x, y = 2.0 * math.sin(0.02 * t) + noisy(rng, 1e-4), 1.5 * math.sin(0.013 * t) + noisy(rng, 1e-4)
        return T[TF](transforms=[tf("odom", "base_footprint", stamp, (x, y, 0.0),
                                    axis_xyzw("z", 0.4 * math.sin(0.01 * t) + noisy(rng, 1e-4)))])

    def localization(k, t, stamp):
        return T[TF](transforms=[tf("map", "odom", stamp, (10.0 + noisy(rng, 1e-3), 4.0 + noisy(rng, 1e-3), 0.0),
                                    axis_xyzw("z", 0.3 + noisy(rng, 1e-4)))])

    def levelled(k, t, stamp):
        roll, pitch = noisy(rng, 2e-3), noisy(rng, 2e-3)
        q = (math.sin(roll / 2), math.sin(pitch / 2), 0.0, 0.0)
        w = math.sqrt(1.0 - q[0] ** 2 - q[1] ** 2)
        return T[TF](transforms=[tf("base_footprint", "base_link", stamp, (0.0, 0.0, 0.1), (q[0], q[1], 0.0, w))])

    def gimbal(k, t, stamp):
        return T[TF](transforms=[
            tf("base_link", "gimbal_yaw_link", stamp, (0.1, 0.0, 0.5), axis_xyzw("z", math.sin(0.5 * t) + noisy(rng, 1e-4))),
            tf("gimbal_yaw_link", "gimbal_pitch_link", stamp, (0.0, 0.0, 0.05),
               axis_xyzw("y", 0.3 * math.sin(0.7 * t) + noisy(rng, 1e-4))),
        ])

    def spin(k, t, stamp):
        return T[TF](transforms=[tf("base_link", "lidar_spin_link", stamp, (0.0, 0.0, 0.6),
                                    axis_xyzw("z", (2 * math.pi * 10 * t) % (2 * math.pi) - math.pi))])

    statics = T[TF](transforms=[tf(p, c, START, xyz, q) for p, c, xyz, q in ROBOT_STATICS])
    streams = [
        iter([(START, "/tf_static", TF, statics)]),
        publisher("/tf", TF, 200, duration_s, joints, random.Random(seed + 1)),
        publisher("/tf", TF, 100, duration_s, odom, random.Random(seed + 2)),
        publisher("/tf", TF, 20, duration_s, localization, random.Random(seed + 3)),
        publisher("/tf", TF, 200, duration_s, levelled, random.Random(seed + 4)),
        publisher("/tf", TF, 100, duration_s, gimbal, random.Random(seed + 5)),
        publisher("/tf", TF, 80, duration_s, spin, random.Random(seed + 6)),
    ]
    return heapq.merge(*streams, key=lambda e: e[0])


SENSOR_STATICS = [
    ("base_link", "camera_link", (0.2, 0.0, 0.4), IDENTITY),
    ("camera_link", "camera_optical_frame", (0.0, 0.0, 0.0), OPTICAL_XYZW),
    ("base_link", "lidar_link", (0.0, 0.0, 0.6), IDENTITY),
    ("base_link", "laser", (0.25, 0.0, 0.2), IDENTITY),
    ("base_link", "imu_link", (0.0, 0.0, 0.15), IDENTITY),
]


def sensor_messages(duration_s, seed=23):
    rng = random.Random(seed)
    nrng = np.random.default_rng(seed)
    width, height = 640, 480
    # A scene with structure (what zstd finds in real images) plus sensor noise.
    yy, xx = np.mgrid[0:height, 0:width]
    scene = np.stack([(xx // 2) % 256, (yy // 2) % 256, ((xx + yy) // 4) % 256], axis=-1).astype(np.int16)

    def image(k, t, stamp):
        shifted = np.roll(scene, k * 3, axis=1)
        noise = nrng.integers(0, 2, size=shifted.shape, dtype=np.int16)  # the last bit flickers
        pixels = np.clip(shifted + noise, 0, 255).astype(np.uint8)
        return T["sensor_msgs/msg/Image"](
            header=header(stamp, "camera_optical_frame"), height=height, width=width, encoding="rgb8",
            is_bigendian=0, step=width * 3, data=pixels.reshape(-1))

    def camera_info(k, t, stamp):
        roi = T["sensor_msgs/msg/RegionOfInterest"](x_offset=0, y_offset=0, height=0, width=0, do_rectify=False)
        return T["sensor_msgs/msg/CameraInfo"](
            header=header(stamp, "camera_optical_frame"), height=height, width=width, distortion_model="plumb_bob",
            d=np.zeros(5), k=np.array([525.0, 0, 319.5, 0, 525.0, 239.5, 0, 0, 1]),
            r=np.eye(3).reshape(-1), p=np.array([525.0, 0, 319.5, 0, 0, 525.0, 239.5, 0, 0, 0, 1, 0]),
            binning_x=0, binning_y=0, roi=roi)

    beams, columns = 16, 1024
    fields = [T["sensor_msgs/msg/PointField"](name=n, offset=4 * i, datatype=7, count=1)
              for i, n in enumerate(["x", "y", "z", "intensity"])]
    azimuth = np.linspace(-np.pi, np.pi, columns, endpoint=False)
    elevation = np.deg2rad(np.linspace(-15, 15, beams))

    def cloud(k, t, stamp):
        ranges = 8.0 + 2.0 * np.sin(3 * azimuth[None, :] + 0.1 * k) + nrng.normal(0, 0.02, (beams, columns))
        points = np.empty((beams, columns, 4), dtype=np.float32)
        points[..., 0] = ranges * np.cos(elevation[:, None]) * np.cos(azimuth[None, :])
        points[..., 1] = ranges * np.cos(elevation[:, None]) * np.sin(azimuth[None, :])
        points[..., 2] = ranges * np.sin(elevation[:, None])
        points[..., 3] = nrng.integers(0, 100, (beams, columns))
        return T["sensor_msgs/msg/PointCloud2"](
            header=header(stamp, "lidar_link"), height=beams, width=columns, fields=fields, is_bigendian=False,
            point_step=16, row_step=16 * columns, data=points.reshape(-1).view(np.uint8), is_dense=True)

    def scan(k, t, stamp):
        n = 720
        return T["sensor_msgs/msg/LaserScan"](
            header=header(stamp, "laser"), angle_min=-math.pi, angle_max=math.pi, angle_increment=2 * math.pi / n,
            time_increment=0.0, scan_time=0.025, range_min=0.1, range_max=30.0,
            ranges=(5.0 + nrng.normal(0, 0.01, n)).astype(np.float32), intensities=np.zeros(n, dtype=np.float32))

    def imu(k, t, stamp):
        return T["sensor_msgs/msg/Imu"](
            header=header(stamp, "imu_link"),
            orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
            orientation_covariance=np.zeros(9),
            angular_velocity=T["geometry_msgs/msg/Vector3"](x=rng.gauss(0, 0.01), y=rng.gauss(0, 0.01), z=0.1),
            angular_velocity_covariance=np.zeros(9),
            linear_acceleration=T["geometry_msgs/msg/Vector3"](x=rng.gauss(0, 0.05), y=0.0, z=9.81),
            linear_acceleration_covariance=np.zeros(9))

    def odom(k, t, stamp):
        return T[TF](transforms=[tf("odom", "base_link", stamp, (0.5 * t, 0.0, 0.0), axis_xyzw("z", 0.01 * t))])

    def localization(k, t, stamp):
        return T[TF](transforms=[tf("map", "odom", stamp, (3.0, 1.0, 0.0), axis_xyzw("z", 0.2))])

    statics = T[TF](transforms=[tf(p, c, START, xyz, q) for p, c, xyz, q in SENSOR_STATICS])
    streams = [
        iter([(START, "/tf_static", TF, statics)]),
        publisher("/tf", TF, 50, duration_s, odom, random.Random(seed + 1)),
        publisher("/tf", TF, 10, duration_s, localization, random.Random(seed + 2)),
        # A camera driver stamps at exposure and logs after readout; clouds after a sweep.
        publisher("/camera/image_raw", "sensor_msgs/msg/Image", 15, duration_s, image, random.Random(seed + 3),
                  delay_ms=(20.0, 30.0)),
        publisher("/camera/camera_info", "sensor_msgs/msg/CameraInfo", 15, duration_s, camera_info,
                  random.Random(seed + 4), delay_ms=(20.0, 30.0)),
        publisher("/points", "sensor_msgs/msg/PointCloud2", 10, duration_s, cloud, random.Random(seed + 5),
                  delay_ms=(50.0, 60.0)),
        publisher("/scan", "sensor_msgs/msg/LaserScan", 40, duration_s, scan, random.Random(seed + 6)),
        publisher("/imu", "sensor_msgs/msg/Imu", 200, duration_s, imu, random.Random(seed + 7)),
    ]
    return heapq.merge(*streams, key=lambda e: e[0])


def write(path, events):
    """Writes `events` (in log-time order) as an MCAP file with zstd chunks."""
    counts = {"messages": 0, "transforms": 0}
    with open(path, "wb") as f:
        writer = McapWriter(f, compression=CompressionType.ZSTD, chunk_size=CHUNK_BYTES)
        writer.start(profile="ros2", library="make_bench_bags.py (mcap + rosbags)")
        schemas, channels = {}, {}
        for log_ns, topic, msgtype, message in events:
            if msgtype not in schemas:
                text, _ = TS.generate_msgdef(msgtype, ros_version=2)
                schemas[msgtype] = writer.register_schema(msgtype, "ros2msg", text.encode())
            if topic not in channels:
                channels[topic] = writer.register_channel(topic, "cdr", schemas[msgtype])
            data = bytes(TS.serialize_cdr(message, msgtype))
            writer.add_message(channels[topic], log_time=log_ns, data=data, publish_time=log_ns)
            counts["messages"] += 1
            if msgtype == TF:
                counts["transforms"] += len(message.transforms)
        writer.finish()
    size_mb = Path(path).stat().st_size / 1e6
    print(f"{path}: {counts['messages']} messages, {counts['transforms']} transforms, {size_mb:.1f} MB",
          file=sys.stderr)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robot", type=Path, help="write the many-small-messages robot bag here")
    parser.add_argument("--robot-seconds", type=float, default=480.0)
    parser.add_argument("--sensors", type=Path, help="write the sensor-heavy bag here")
    parser.add_argument("--sensors-seconds", type=float, default=6.0)
    args = parser.parse_args()
    if not (args.robot or args.sensors):
        parser.error("give --robot PATH and/or --sensors PATH")
    if args.robot:
        write(args.robot, robot_messages(args.robot_seconds))
    if args.sensors:
        write(args.sensors, sensor_messages(args.sensors_seconds))


if __name__ == "__main__":
    main()
