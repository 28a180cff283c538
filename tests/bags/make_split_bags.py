#!/usr/bin/env python3
"""Make the bags of the tree audit's second part (issue 17), with independent tooling.

Messages are serialized to CDR and written by `rosbags` (its rosbag2 writer, MCAP and
sqlite3 storage), as in make_bags.py (whose clean robot and helpers this reuses). Nothing
here uses frame-audit's own code. It writes, into the folder given:

- split bags: rosbag2 directories of several files, the way `ros2 bag record
  --max-bag-size` cuts one (`NAME_0.mcap`, `NAME_1.mcap`, ... by log time, a
  metadata.yaml listing them):
  - `split_statics_first/` (3 .mcap files): /tf_static only in the first file, as a
    recorder that sees the latched statics once writes them;
  - `split_statics_resent/` (3 .mcap files): the statics again at the start of every file,
    as a latched (transient local) /tf_static re-delivered to each file;
  - `split_db3/` (2 .db3 files): statics only in the first file.
- `two_publishers.mcap`: odom -> base_link from two nodes at once (an odometry at 20 Hz
  and a second localisation source at 10 Hz, 0.4 m and 0.2 rad apart), and
  `two_publishers_identity.mcap`: map -> odom from a localisation node (10 Hz) and a
  stray static publisher of the identity on /tf (5 Hz).
- `fast_noisy.mcap`: one publisher per edge, a robot driving at 2 m/s and turning at
  1.5 rad/s, its odometry with 5 mm / 0.01 rad of noise at 50 Hz: no second publisher.
- `chain_delay.mcap`: map -> odom at 10 Hz stamped 30 ms before it is logged, odom ->
  base_link at 50 Hz 5 ms before, static camera mount: what tf2_monitor would measure.

and `split_expected.json`: for each split bag, per later file, the static edges playing
that file alone loses; for each two-publisher bag, its edge and the samples of each
publisher; for the chain bag, the net delay tf2_monitor's rule gives (log time minus the
oldest of the chain's newest stamps, at every sample of a chain edge), computed here from
the messages written.

    python3 tests/bags/make_split_bags.py tests/data/bags
"""

import argparse
import json
import math
import random
import shutil
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from make_bags import (  # noqa: E402
    CAMERA, DELAY_NS, LASER, OPTICAL, TF, TFMessage, Scenario, StoragePlugin, clean, ns, tf,
    write_rosbag2, yaw_xyzw,
)

STATICS = [CAMERA, OPTICAL, LASER]


def edge_name(edge):
    return f"{edge[0]} -> {edge[1]}"


def split(events, parts):
    """Cuts events (sorted by log time) into `parts` runs of log time, as --max-bag-size
    (by size) cuts a steady stream: equal spans of log time."""
    first, last = events[0][0], events[-1][0]
    span = (last - first) / parts
    runs = [[] for _ in range(parts)]
    for event in events:
        k = min(parts - 1, int((event[0] - first) / span)) if span > 0 else 0
        runs[k].append(event)
    return runs


def write_split(out, name, scenario, parts, storage, resend_statics):
    """A rosbag2 directory of `parts` files; returns the statics each later file lacks."""
    suffix = ".mcap" if storage == StoragePlugin.MCAP else ".db3"
    events = sorted(scenario.events, key=lambda e: e[0])
    runs = split(events, parts)
    statics = [e for e in events if e[1] == "/tf_static"]
    bag_dir = out / name
    shutil.rmtree(bag_dir, ignore_errors=True)
    bag_dir.mkdir(parents=True)
    files, sent_in = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for k, run in enumerate(runs):
            if resend_statics and k > 0:
                # The latched statics again, at the new file's first log time.
                start = run[0][0]
                run = [(start, topic, msgtype, msg) for _, topic, msgtype, msg in statics] + run
            part = Scenario()
            part.events = run
            d = Path(tmp) / f"{name}_{k}"
            write_rosbag2(d, part, storage)
            file_name = f"{name}_{k}{suffix}"
            shutil.copy(next(d.glob(f"*{suffix}")), bag_dir / file_name)
            files.append((file_name, run))
            sent_in.append({edge_name((t.header.frame_id, t.child_frame_id))
                            for _, topic, _, msg in run if topic == "/tf_static"
                            for t in msg.transforms})
    write_metadata(bag_dir, files, "mcap" if storage == StoragePlugin.MCAP else "sqlite3")
    lost = {}
    for k in range(1, parts):
        before = set().union(*sent_in[:k])
        missing = sorted(before - sent_in[k])
        if missing:
            lost[files[k][0]] = missing
    return lost


def write_metadata(bag_dir, files, storage_identifier):
    """metadata.yaml as rosbag2 (version 8) writes it for a split bag."""
    first = min(run[0][0] for _, run in files)
    last = max(run[-1][0] for _, run in files)
    topics = {}
    for _, run in files:
        for _, topic, msgtype, _ in run:
            topics.setdefault(topic, [msgtype, 0])[1] += 1
    lines = [
        "rosbag2_bagfile_information:",
        "  version: 8",
        f"  storage_identifier: {storage_identifier}",
        "  duration:",
        f"    nanoseconds: {last - first}",
        "  starting_time:",
        f"    nanoseconds_since_epoch: {first}",
        f"  message_count: {sum(len(run) for _, run in files)}",
        "  topics_with_message_count:",
    ]
    for topic, (msgtype, count) in topics.items():
        lines += [
            "    - topic_metadata:",
            f"        name: {topic}",
            f"        type: {msgtype}",
            "        serialization_format: cdr",
            "        offered_qos_profiles: ''",
            f"      message_count: {count}",
        ]
    lines += ["  compression_format: ''", "  compression_mode: ''", "  relative_file_paths:"]
    lines += [f"    - {file_name}" for file_name, _ in files]
    lines += ["  files:"]
    for file_name, run in files:
        lines += [
            f"    - path: {file_name}",
            "      starting_time:",
            f"        nanoseconds_since_epoch: {run[0][0]}",
            "      duration:",
            f"        nanoseconds: {run[-1][0] - run[0][0]}",
            f"      message_count: {len(run)}",
        ]
    lines += ["  custom_data: ~", "  ros_distro: humble", ""]
    (bag_dir / "metadata.yaml").write_text("\n".join(lines))


def write_single(out, name, scenario):
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp) / name
        write_rosbag2(d, scenario, StoragePlugin.MCAP)
        shutil.copy(next(d.glob("*.mcap")), out / f"{name}.mcap")


def two_publishers():
    """odom -> base_link from an odometry (20 Hz) and a localisation source (10 Hz, its
    own stamps, 0.4 m and 0.2 rad apart): samples A A B A A B ... on one edge."""
    s = clean()
    offset_t = (0.4, 0.1, 0.0)
    for i in range(40):
        t = i / 10 + 0.025  # between the odometry's samples
        log = ns(t)
        xyz = (0.1 * t + offset_t[0], offset_t[1], 0.0)
        msg = TFMessage(transforms=[tf("odom", "base_link", log - 7_000_000, xyz, yaw_xyzw(0.05 * t + 0.2))])
        s.add(log, "/tf", TF, msg)
    return s, ("odom", "base_link"), (80, 40)


def two_publishers_identity():
    """map -> odom from a localisation node (10 Hz) and a stray publisher of the identity
    on /tf (5 Hz)."""
    s = clean()
    for i in range(20):
        t = i / 5 + 0.03
        log = ns(t)
        s.add(log, "/tf", TF, TFMessage(transforms=[tf("map", "odom", log - DELAY_NS, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))]))
    return s, ("map", "odom"), (40, 20)


def fast_noisy():
    """One publisher per edge: a fast robot with a noisy odometry (no second publisher)."""
    rng = random.Random(17)
    s = Scenario()
    s.static(0.0, STATICS)
    s.dynamic("map", "odom", 10, value=lambda t: ((5.0 + 0.01 * t, 2.0, 0.0), yaw_xyzw(0.3)))

    def value(t):
        # A circle at 1.5 rad/s of radius 1.333 m: 2 m/s.
        yaw = 1.5 * t
        r = 2.0 / 1.5
        x = r * math.sin(yaw) + rng.gauss(0.0, 0.005)
        y = r * (1.0 - math.cos(yaw)) + rng.gauss(0.0, 0.005)
        return (x, y, 0.0), yaw_xyzw(yaw + rng.gauss(0.0, 0.01))

    s.dynamic("odom", "base_link", 50, value=value)
    # A joint flapping fast: a wheel's steering at 3 Hz, 0.5 rad each way, 50 Hz samples.
    s.dynamic("base_link", "steering_link", 50,
              value=lambda t: ((0.3, 0.0, 0.0), yaw_xyzw(0.5 * math.sin(2 * math.pi * 3 * t))))
    return s


def chain_delay():
    """map -> odom 10 Hz, 30 ms late; odom -> base_link 50 Hz, 5 ms late; statics."""
    s = Scenario()
    s.static(0.0, STATICS)
    s.dynamic("map", "odom", 10, stamp=lambda t, log: log - 30_000_000,
              value=lambda t: ((5.0, 2.0, 0.0), yaw_xyzw(0.3)))
    s.dynamic("odom", "base_link", 50, stamp=lambda t, log: log - 5_000_000)
    return s


def net_delay(scenario, chain_edges):
    """tf2_monitor's net delay from the messages: at each sample of a dynamic chain edge
    (in log order), log time minus the oldest newest-stamp of the chain's dynamic edges,
    once each has one; per edge, its own log time minus stamp."""
    newest, per_edge, nets = {}, {e: [] for e in chain_edges}, []
    events = sorted(((log, i, msg) for i, (log, topic, _, msg) in enumerate(scenario.events)
                     if topic == "/tf"), key=lambda e: (e[0], e[1]))
    for log, _, msg in events:
        for t in msg.transforms:
            edge = (t.header.frame_id, t.child_frame_id)
            if edge not in per_edge:
                continue
            stamp = t.header.stamp.sec * 10**9 + t.header.stamp.nanosec
            newest[edge] = max(newest.get(edge, stamp), stamp)
            per_edge[edge].append(log - stamp)
            if len(newest) == len(chain_edges):
                nets.append(log - min(newest.values()))
    ms = lambda v: v * 1e-6  # noqa: E731
    return {
        "evaluations": len(nets),
        "net_avg_ms": ms(sum(nets) / len(nets)),
        "net_max_ms": ms(max(nets)),
        "edges": {edge_name(e): {"avg_ms": ms(sum(d) / len(d)), "max_ms": ms(max(d))} for e, d in per_edge.items()},
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("out", nargs="?", default="tests/data/bags", type=Path)
    args = parser.parse_args()
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    expected = {"split": {}, "two_publishers": {}, "chain": {}}
    for name, parts, storage, resend in [
        ("split_statics_first", 3, StoragePlugin.MCAP, False),
        ("split_statics_resent", 3, StoragePlugin.MCAP, True),
        ("split_db3", 2, StoragePlugin.SQLITE3, False),
    ]:
        expected["split"][name] = write_split(out, name, clean(), parts, storage, resend)
    for name, make in [("two_publishers", two_publishers), ("two_publishers_identity", two_publishers_identity)]:
        scenario, edge, counts = make()
        write_single(out, name, scenario)
        expected["two_publishers"][name] = {"parent": edge[0], "child": edge[1], "samples": list(counts)}
    write_single(out, "fast_noisy", fast_noisy())
    chain = chain_delay()
    write_single(out, "chain_delay", chain)
    # The chain camera_link -> map: camera_link -> base_link (static), base_link -> odom,
    # odom -> map; only the dynamic edges carry a delay.
    expected["chain"]["chain_delay"] = {
        "source": "camera_link", "target": "map",
        **net_delay(chain, [("odom", "base_link"), ("map", "odom")]),
    }
    (out / "split_expected.json").write_text(json.dumps(expected, indent=1, sort_keys=True) + "\n")


if __name__ == "__main__":
    main()
