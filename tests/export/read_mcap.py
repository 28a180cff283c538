"""Reads an MCAP case written by `frame-audit export --mcap` with PyPI's `mcap` and
`mcap-ros2-support` (an implementation independent of frame-audit's), decoding every
message through its ros2msg schema, and prints one JSON line per transform: topic,
parent, child, stamp_ns and the seven numbers (quaternion xyzw, then translation) as
IEEE-754 bits, which tests/export_tf2.rs compares with the record.

    $VENV/bin/python tests/export/read_mcap.py case.mcap

Fails (exit 1) on a channel whose QoS is not what `ros2 bag play` needs: /tf_static must be
offered transient-local (durability 1), /tf volatile (durability 2).
"""

import json
import struct
import sys

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory


def bits(v):
    return struct.unpack("<Q", struct.pack("<d", v))[0]


def main(path):
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            assert schema.name == "tf2_msgs/msg/TFMessage", schema.name
            qos = channel.metadata.get("offered_qos_profiles", "")
            want = "durability: 1" if channel.topic == "/tf_static" else "durability: 2"
            if want not in qos:
                print(f"{channel.topic}: offered_qos_profiles lacks {want!r}: {qos!r}", file=sys.stderr)
                return 1
            for t in decoded.transforms:
                stamp_ns = t.header.stamp.sec * 1_000_000_000 + t.header.stamp.nanosec
                if channel.topic == "/tf" and message.log_time != stamp_ns:
                    print(f"/tf message logged at {message.log_time}, stamped {stamp_ns}", file=sys.stderr)
                    return 1
                r, v = t.transform.rotation, t.transform.translation
                print(json.dumps({
                    "topic": channel.topic,
                    "parent": t.header.frame_id,
                    "child": t.child_frame_id,
                    "stamp_ns": stamp_ns,
                    "bits": [bits(x) for x in (r.x, r.y, r.z, r.w, v.x, v.y, v.z)],
                }))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
