# ---------------------------------------------------------------------------------------
# The comparison, the same in every exported case (frame-audit's src/export/tf2_case.py).
#
# Each lookup gets a BufferCore of its own holding exactly the samples the lookup used
# (static edges with set_transform_static, each dynamic sample at its stamp, under the
# edge's authority), so tf2 answers from what frame-audit answered from. SciPy composes the
# same edges in the order they were applied, source side first, each inverted when the
# hop goes from parent to child, and interpolates a hop between two samples with Slerp
# and a linear translation at the recorded factor. frame-audit's column is the recorded
# answer.
#
# Exit status: 0 when the three agree to TOLERANCE on every lookup, 1 when any lookup
# disagrees (or tf2 refuses it), 2 when tf2 or SciPy cannot be imported.

import json
import math
import struct
import sys

NS = 1_000_000_000


def _need(what, how):
    print(f"error: this case needs {what}: {how}", file=sys.stderr)
    sys.exit(2)


def _rotate(q, v):
    """v turned by the unit quaternion q = (x, y, z, w)."""
    x, y, z, w = q
    cx, cy, cz = y * v[2] - z * v[1], z * v[0] - x * v[2], x * v[1] - y * v[0]
    ccx, ccy, ccz = y * cz - z * cy, z * cx - x * cz, x * cy - y * cx
    return (v[0] + 2.0 * (w * cx + ccx), v[1] + 2.0 * (w * cy + ccy), v[2] + 2.0 * (w * cz + ccz))


def _ros_time(rospy, ns):
    """rospy.Time(0) (tf2's latest common time) for None, else the stamp."""
    if ns is None:
        return rospy.Time(0)
    return rospy.Time(ns // NS, ns % NS)


def tf2_answer(case):
    """(point, direction) in the target frame from tf2's BufferCore, or the exception text."""
    try:
        import rospy
        import tf2_py as tf2
        from geometry_msgs.msg import TransformStamped
    except ImportError as error:
        _need("ROS tf2's Python bindings (tf2_py, rospy, geometry_msgs)",
              f"{error}; on Debian `apt-get install python3-tf2` and run this with /usr/bin/python3")
    stamps = [s[0] for e in case["edges"] for s in e["samples"]]
    # tf2 drops samples older than its cache behind the newest one: keep them all.
    span_s = (max(stamps) - min(stamps)) // NS + 10
    buffer = tf2.BufferCore(rospy.Duration(span_s))
    inserted = set()
    for edge in case["edges"]:
        for stamp, quat_xyzw, translation_m in edge["samples"]:
            key = (edge["parent"], edge["child"], stamp)
            if key in inserted:
                continue  # a sample two hops share goes in once
            inserted.add(key)
            m = TransformStamped()
            m.header.frame_id = edge["parent"]
            m.child_frame_id = edge["child"]
            m.header.stamp = _ros_time(rospy, stamp)
            t, r = m.transform.translation, m.transform.rotation
            t.x, t.y, t.z = translation_m
            r.x, r.y, r.z, r.w = quat_xyzw
            authority = edge["authority"] or "frame-audit export"
            (buffer.set_transform_static if edge["static"] else buffer.set_transform)(m, authority)
    try:
        if case["time_travel"] is None:
            found = buffer.lookup_transform_core(case["target"], case["source"],
                                                 _ros_time(rospy, case["time_ns"]))
        else:
            source_time_ns, fixed = case["time_travel"]
            found = buffer.lookup_transform_full_core(
                case["target"], _ros_time(rospy, case["time_ns"]),
                case["source"], _ros_time(rospy, source_time_ns), fixed)
    except tf2.TransformException as error:
        return f"{type(error).__name__}: {error}"
    t, r = found.transform.translation, found.transform.rotation
    q = (r.x, r.y, r.z, r.w)
    turned = _rotate(q, case["point"])
    point = (turned[0] + t.x, turned[1] + t.y, turned[2] + t.z)
    return point, _rotate(q, case["direction"])


def scipy_answer(case):
    """(point, direction) in the target frame from SciPy Rotation compositions of the edges."""
    try:
        import numpy as np
        from scipy.spatial.transform import Rotation, Slerp
    except ImportError as error:
        _need("NumPy and SciPy", f"{error}; on Debian `apt-get install python3-scipy python3-numpy`")
    # target_from_source, built hop by hop from the source side: starts as the identity.
    rotation, translation = Rotation.identity(), np.zeros(3)
    for edge in case["edges"]:
        if edge["factor"] is None:
            (_, quat_xyzw, translation_m), = edge["samples"]
            hop_rotation, hop_translation = Rotation.from_quat(quat_xyzw), np.array(translation_m)
        else:
            (_, q0, t0), (_, q1, t1) = edge["samples"]
            f = edge["factor"]
            hop_rotation = Slerp([0.0, 1.0], Rotation.from_quat([q0, q1]))([f])[0]
            hop_translation = np.array(t0) + (np.array(t1) - np.array(t0)) * f
        if not edge["up"]:  # parent to child: child_from_parent
            hop_rotation = hop_rotation.inv()
            hop_translation = -hop_rotation.apply(hop_translation)
        # next_from_source = next_from_here * here_from_source
        translation = hop_rotation.apply(translation) + hop_translation
        rotation = hop_rotation * rotation
    point = rotation.apply(np.array(case["point"])) + translation
    direction = rotation.apply(np.array(case["direction"]))
    return tuple(float(v) for v in point), tuple(float(v) for v in direction)


def _vector(v):
    return "[" + ", ".join(f"{x:.12f}" for x in v) + "]"


def _largest_difference(a, b):
    return max(abs(x - y) for x, y in zip(a, b))


def _when(ns):
    return "latest" if ns is None else f"{ns / NS:.9f} s"


def compare(case):
    """Prints the lookup's three answers side by side; the disagreements, as sentences."""
    name = f"lookup #{case['number']} ({case['kind']}, seq {case['seq']}) {case['target']}_from_{case['source']}"
    when = f"at {_when(case['time_ns'])}"
    if case["time_travel"] is not None:
        when = (f"target at {_when(case['time_ns'])}, source at {_when(case['time_travel'][0])}, "
                f"fixed frame {case['time_travel'][1]}")
    print(f"{name}, {when}, {len(case['edges'])} edges")
    answers = {"tf2": tf2_answer(case), "scipy": scipy_answer(case),
               "frame-audit": (case["frame_audit"]["point"], case["frame_audit"]["direction"])}
    problems = []
    if isinstance(answers["tf2"], str):
        problems.append(f"{name}: tf2 refuses it: {answers['tf2']}")
        answers["tf2"] = None
    for index, (what, unit) in enumerate([("point", "m"), ("direction", "")]):
        given = case["point"] if index == 0 else case["direction"]
        print(f"  {what:<9} in {case['source']}: {_vector(given)}")
        for who, answer in answers.items():
            if answer is not None:
                print(f"    {who:<11} {_vector(answer[index])}")
        ours = answers["frame-audit"][index]
        for who in ("tf2", "scipy"):
            if answers[who] is None:
                continue
            difference = _largest_difference(answers[who][index], ours)
            if not difference <= TOLERANCE:
                problems.append(
                    f"{name}: the {what} from {who} {_vector(answers[who][index])} and from "
                    f"frame-audit {_vector(ours)} differ by {difference:.3e}{' ' + unit if unit else ''} "
                    f"(more than {TOLERANCE:g})")
    if problems:
        for problem in problems:
            print(f"  DISAGREE: {problem}")
    else:
        worst = max(_largest_difference(answers[w][i], answers["frame-audit"][i])
                    for w in ("tf2", "scipy") for i in (0, 1))
        print(f"  agree to {TOLERANCE:g} (largest difference {worst:.1e})")
    return problems


def _bits(v):
    return struct.unpack("<Q", struct.pack("<d", v))[0]


def sample_bits():
    """Every number of the case as the IEEE-754 bits Python holds, one JSON line per sample
    (what the export test checks against the record, bit for bit)."""
    for case in LOOKUPS:
        for edge in case["edges"]:
            for stamp, quat_xyzw, translation_m in edge["samples"]:
                print(json.dumps({"lookup": case["number"], "parent": edge["parent"],
                                  "child": edge["child"], "stamp_ns": stamp,
                                  "bits": [_bits(v) for v in tuple(quat_xyzw) + tuple(translation_m)],
                                  "factor_bits": None if edge["factor"] is None else _bits(edge["factor"])}))
        fa = case["frame_audit"]
        print(json.dumps({"lookup": case["number"], "point_bits": [_bits(v) for v in case["point"]],
                          "answer_bits": [_bits(v) for v in tuple(fa["point"]) + tuple(fa["direction"])]}))


def main():
    if sys.argv[1:] == ["--sample-bits"]:
        sample_bits()
        return 0
    if sys.argv[1:]:
        print(__doc__)
        return 2
    disagreeing = []
    for case in LOOKUPS:
        if compare(case):
            disagreeing.append(case["number"])
    for number, kind, reason in NOT_EXPORTED:
        print(f"not compared: record #{number} ({kind}): {reason}")
    if disagreeing:
        listed = ", ".join(f"#{n}" for n in disagreeing)
        print(f"{len(disagreeing)} of {len(LOOKUPS)} lookups disagree: {listed}")
        return 1
    print(f"all {len(LOOKUPS)} lookups agree: tf2, SciPy and frame-audit to {TOLERANCE:g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
