#!/usr/bin/python3
"""Generate reference answers from ROS tf2's BufferCore for the frame-audit tests.

Run from the repository root with the *system* interpreter (the one that can
import Debian's ROS Noetic packages):

    /usr/bin/python3 tests/tf2/generate_fixtures.py

It writes tests/fixtures/tf2_reference.json.  Every scenario creates a fresh
tf2.BufferCore with a 10 s cache, feeds it transforms (recording whether tf2
stored each one and any warning it printed) and then records tf2's answer to a
list of queries.  The output is fully deterministic: all randomness comes from
random.Random with fixed seeds and every stamp is an integer number of
nanoseconds, handed to tf2 as rospy.Time(secs, nsecs).

Non-finite floats cannot be written as strict JSON; wherever one occurs (the
NaN / infinity insert cases and answers derived from them) it is written as the
string "NaN", "Infinity" or "-Infinity".
"""

import ctypes
import json
import math
import os
import random
import sys
import tempfile

import rospy
import tf2_py as tf2
from geometry_msgs.msg import TransformStamped

GENERATOR = "tests/tf2/generate_fixtures.py"
TF2_PACKAGE_XML = "/usr/share/tf2/package.xml"
EXPECTED_TF2_VERSION = "0.7.6"


def installed_tf2_version():
    """Version of the installed tf2 (Debian ships ROS package.xml files)."""
    try:
        with open(TF2_PACKAGE_XML, encoding="utf-8") as f:
            text = f.read()
        return text.split("<version>", 1)[1].split("</version>", 1)[0].strip()
    except (OSError, IndexError):
        return EXPECTED_TF2_VERSION


TF2_VERSION = installed_tf2_version()
CACHE_TIME_NS = 10_000_000_000
NS = 1_000_000_000
BASE_NS = 1_000_000_000  # first stamp of edge 0
PHASE_NS = 1_234_567  # per-edge phase offset
PERIOD_NS = 10_000_000  # 100 Hz

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
OUT_PATH = os.path.join(REPO, "tests", "fixtures", "tf2_reference.json")


# ---------------------------------------------------------------------------
# Capturing what tf2 prints on file descriptor 2 (console_bridge, from C++).
# ---------------------------------------------------------------------------

_libc = ctypes.CDLL(None)


class Fd2Capture:
    """Redirect fd 2 into a temporary file for the duration of one call."""

    def __init__(self):
        self._tmp = tempfile.TemporaryFile(mode="w+b")

    def run(self, fn):
        """Call fn(); return (result, exception, captured_text)."""
        sys.stderr.flush()
        _libc.fflush(None)
        self._tmp.seek(0)
        self._tmp.truncate()
        saved = os.dup(2)
        os.dup2(self._tmp.fileno(), 2)
        result = None
        error = None
        try:
            try:
                result = fn()
            except tf2.TransformException as e:  # base of every tf2 exception
                error = e
        finally:
            sys.stderr.flush()
            _libc.fflush(None)
            os.dup2(saved, 2)
            os.close(saved)
        self._tmp.seek(0)
        text = self._tmp.read().decode("utf-8", "replace").strip()
        return result, error, text


CAPTURE = Fd2Capture()


# ---------------------------------------------------------------------------
# Small maths helpers (only used to *produce* input values; tf2 computes every
# answer).
# ---------------------------------------------------------------------------

def normalise(q):
    n = math.sqrt(sum(c * c for c in q))
    q = tuple(c / n for c in q)
    # One refinement pass: usually brings |q|^2 to within an ulp of 1.
    n2 = sum(c * c for c in q)
    if n2 != 1.0:
        n = math.sqrt(n2)
        q2 = tuple(c / n for c in q)
        if abs(sum(c * c for c in q2) - 1.0) <= abs(n2 - 1.0):
            q = q2
    return q


def quat_mul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def axis_angle(axis, angle):
    s = math.sin(angle / 2.0)
    return (axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle / 2.0))


def rand_axis(rng):
    while True:
        v = [rng.gauss(0.0, 1.0) for _ in range(3)]
        n = math.sqrt(sum(c * c for c in v))
        if n > 1e-6:
            return [c / n for c in v]


def rand_quat(rng, max_angle=math.pi):
    return normalise(axis_angle(rand_axis(rng), rng.uniform(0.0, max_angle)))


def rand_trans(rng, scale=3.0):
    return [rng.uniform(-scale, scale) for _ in range(3)]


class Motion:
    """A smooth, non-trivial trajectory for one edge."""

    def __init__(self, rng, rot_rate=1.5, trans_scale=2.5, speed=1.0, amp=0.3):
        self.q0 = rand_quat(rng)
        self.axis = rand_axis(rng)
        self.rate = rng.uniform(-rot_rate, rot_rate)
        self.t0 = rand_trans(rng, trans_scale)
        self.v = [rng.uniform(-speed, speed) for _ in range(3)]
        self.amp = [rng.uniform(0.0, amp) for _ in range(3)]
        self.freq = [rng.uniform(1.0, 8.0) for _ in range(3)]
        self.ph = [rng.uniform(0.0, 2 * math.pi) for _ in range(3)]

    def at(self, stamp_ns):
        t = (stamp_ns - BASE_NS) * 1e-9  # only used to make values, never a stamp
        q = normalise(quat_mul(self.q0, axis_angle(self.axis, self.rate * t)))
        tr = [
            self.t0[i] + self.v[i] * t + self.amp[i] * math.sin(self.freq[i] * t + self.ph[i])
            for i in range(3)
        ]
        return tr, q


def edge_stamps(k, n, rng=None, jitter_ns=0, period_ns=PERIOD_NS, start_ns=BASE_NS):
    """Stamps of edge k: start + k*phase, then every period, optional jitter."""
    out = []
    for i in range(n):
        s = start_ns + k * PHASE_NS + i * period_ns
        if jitter_ns and rng is not None:
            s += rng.randint(-jitter_ns, jitter_ns)
        out.append(s)
    return out


def rt(ns):
    return rospy.Time(ns // NS, ns % NS)


def stamp_to_ns(stamp):
    return int(stamp.secs) * NS + int(stamp.nsecs)


def jsonable(x):
    """Replace non-finite floats by strings so the output stays strict JSON."""
    if isinstance(x, float):
        if math.isnan(x):
            return "NaN"
        if math.isinf(x):
            return "Infinity" if x > 0 else "-Infinity"
        return x
    if isinstance(x, dict):
        return {k: jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    return x


# ---------------------------------------------------------------------------
# Scenario recorder.
# ---------------------------------------------------------------------------

REFUSAL_MARKERS = ("ignoring", "Ignoring")


def classify_error(e):
    name = type(e).__name__
    msg = str(e)
    if name == "ExtrapolationException":
        if "into the past" in msg:
            return "extrapolation_past"
        if "into the future" in msg:
            return "extrapolation_future"
        if "extrapolation at time" in msg:
            return "extrapolation"
        return "other"
    if name == "LookupException":
        return "lookup"
    if name == "ConnectivityException":
        return "connectivity"
    if name == "InvalidArgumentException":
        return "invalid_argument"
    # get_latest_common_time raises the base TransformException for a
    # disconnected pair; classify it by its text (the "exception" field keeps
    # the real class name).
    if "not part of the same tree" in msg:
        return "connectivity"
    return "other"


class Scenario:
    def __init__(self, name, description, seed):
        self.name = name
        self.description = description
        self.rng = random.Random(seed)
        self.buf = tf2.BufferCore(rospy.Duration(CACHE_TIME_NS // NS))
        self.inserts = []
        self.queries = []
        # Our own bookkeeping, only used to choose interesting query times.
        self.parent = {}  # child -> parent of its latest accepted sample
        self.stamps = {}  # child -> list of accepted dynamic stamps
        self.static = {}  # child -> True if its first accepted sample was static

    # -- inserting ---------------------------------------------------------
    def insert(self, parent, child, stamp_ns, translation, rotation, static=False,
               authority="gen", note=None):
        msg = TransformStamped()
        msg.header.frame_id = parent
        msg.child_frame_id = child
        msg.header.stamp = rt(stamp_ns)
        tr = msg.transform.translation
        tr.x, tr.y, tr.z = (float(v) for v in translation)
        ro = msg.transform.rotation
        ro.x, ro.y, ro.z, ro.w = (float(v) for v in rotation)
        fn = self.buf.set_transform_static if static else self.buf.set_transform
        _, err, text = CAPTURE.run(lambda: fn(msg, authority))
        if err is not None:
            raise RuntimeError("set_transform raised %r" % err)
        accepted = not any(m in text for m in REFUSAL_MARKERS)
        if text and accepted:
            print("note: tf2 printed while accepting %s->%s: %s" % (parent, child, text))
        rec = {
            "parent": parent,
            "child": child,
            "static": bool(static),
            "stamp_ns": int(stamp_ns),
            "translation": [float(v) for v in translation],
            "rotation_xyzw": [float(v) for v in rotation],
            "authority": authority,
            "accepted": accepted,
            "tf2_message": text if text else None,
        }
        if note:
            rec["note"] = note
        self.inserts.append(rec)
        if accepted:
            p = parent[1:] if parent.startswith("/") else parent
            c = child[1:] if child.startswith("/") else child
            self.parent[c] = p
            if c not in self.static:
                self.static[c] = bool(static)
            if not self.static[c]:
                self.stamps.setdefault(c, []).append(int(stamp_ns))
        return accepted

    def insert_motion(self, edges, interleave=True):
        """edges: list of (parent, child, stamps, value_fn, static)."""
        items = []
        for order, (parent, child, stamps, fn, static) in enumerate(edges):
            for s in stamps:
                items.append((s, order, parent, child, fn, static))
        if interleave:
            items.sort(key=lambda x: (x[0], x[1]))
        for s, _, parent, child, fn, static in items:
            tr, q = fn(s)
            self.insert(parent, child, s, tr, q, static=static)

    # -- topology helpers (our model, for choosing query times) ------------
    def ancestors(self, f):
        out = [f]
        seen = {f}
        while f in self.parent:
            f = self.parent[f]
            if f in seen:
                break
            seen.add(f)
            out.append(f)
        return out

    def path_edges(self, a, b):
        A = self.ancestors(a)
        B = self.ancestors(b)
        common = next((f for f in A if f in B), None)
        if common is None:
            return None
        return A[: A.index(common)] + B[: B.index(common)]

    def common_range(self, a, b):
        edges = self.path_edges(a, b)
        if edges is None:
            return None
        dyn = [e for e in edges if not self.static.get(e, False) and self.stamps.get(e)]
        if not dyn:
            return None
        lo = max(min(self.stamps[e]) for e in dyn)
        hi = min(max(self.stamps[e]) for e in dyn)
        if lo > hi:
            return None
        return lo, hi

    def rand_time(self, a, b):
        r = self.common_range(a, b)
        if r is None:
            return self.rng.randint(BASE_NS, 3 * NS)
        return self.rng.randint(r[0], r[1])

    # -- queries -----------------------------------------------------------
    @staticmethod
    def _transform_expect(r):
        t = r.transform.translation
        q = r.transform.rotation
        return {
            "ok": True,
            "stamp_ns": stamp_to_ns(r.header.stamp),
            "translation": [t.x, t.y, t.z],
            "rotation_xyzw": [q.x, q.y, q.z, q.w],
            "frame_id": r.header.frame_id,
            "child_frame_id": r.child_frame_id,
        }

    @staticmethod
    def _error_expect(e):
        return {
            "ok": False,
            "error": classify_error(e),
            "exception": type(e).__name__,
            "message": str(e),
        }

    def _record(self, query, fn, conv, note):
        res, err, text = CAPTURE.run(fn)
        query["expect"] = self._error_expect(err) if err is not None else conv(res)
        if text:
            query["tf2_stderr"] = text
        if note:
            query["note"] = note
        self.queries.append(query)
        return query["expect"]

    def lookup(self, target, source, time_ns, note=None):
        return self._record(
            {"kind": "lookup", "target": target, "source": source, "time_ns": int(time_ns)},
            lambda: self.buf.lookup_transform_core(target, source, rt(time_ns)),
            self._transform_expect, note)

    def lookup_full(self, target, target_time_ns, source, source_time_ns, fixed, note=None):
        return self._record(
            {"kind": "lookup_full", "target": target, "target_time_ns": int(target_time_ns),
             "source": source, "source_time_ns": int(source_time_ns), "fixed": fixed},
            lambda: self.buf.lookup_transform_full_core(
                target, rt(target_time_ns), source, rt(source_time_ns), fixed),
            self._transform_expect, note)

    def latest_common_time(self, target, source, note=None):
        return self._record(
            {"kind": "latest_common_time", "target": target, "source": source},
            lambda: self.buf.get_latest_common_time(target, source),
            lambda r: {"ok": True, "stamp_ns": int(r.to_nsec())}, note)

    def can_transform(self, target, source, time_ns, note=None):
        def conv(r):
            value, message = r
            return {"ok": True, "value": bool(value), "message": message}
        return self._record(
            {"kind": "can_transform", "target": target, "source": source, "time_ns": int(time_ns)},
            lambda: self.buf.can_transform_core(target, source, rt(time_ns)),
            conv, note)

    # -- composite query helpers -------------------------------------------
    def lookups_in_range(self, target, source, n, note="random time inside common range"):
        for _ in range(n):
            self.lookup(target, source, self.rand_time(target, source), note)

    def range_edges(self, target, source):
        r = self.common_range(target, source)
        if r is None:
            return
        lo, hi = r
        self.lookup(target, source, lo, "start of common range")
        self.lookup(target, source, hi, "end of common range")
        self.lookup(target, source, lo - 1, "1 ns before common range")
        self.lookup(target, source, hi + 1, "1 ns after common range")

    def exact_stamps(self, target, source, n):
        edges = [e for e in (self.path_edges(target, source) or []) if self.stamps.get(e)]
        r = self.common_range(target, source)
        if not edges or r is None:
            return
        for _ in range(n):
            e = self.rng.choice(edges)
            cands = [s for s in self.stamps[e] if r[0] <= s <= r[1]]
            if cands:
                self.lookup(target, source, self.rng.choice(cands), "exact sample stamp of edge ->%s" % e)

    def to_json(self):
        return {
            "name": self.name,
            "description": self.description,
            "inserts": self.inserts,
            "queries": self.queries,
        }


# ---------------------------------------------------------------------------
# Scenarios.
# ---------------------------------------------------------------------------

def scenario_chain(n_frames, seed):
    names = [chr(ord("a") + i) for i in range(n_frames)]
    sc = Scenario(
        "chain_%d" % n_frames,
        "Single dynamic chain %s, %d edge%s at 100 Hz for 2 s, edge k starting at "
        "1 s + k*1.234567 ms; inserts interleaved by stamp."
        % ("->".join(names), n_frames - 1, "" if n_frames == 2 else "s"),
        seed)
    edges = []
    for k in range(n_frames - 1):
        m = Motion(sc.rng)
        edges.append((names[k], names[k + 1], edge_stamps(k, 200), m.at, False))
    sc.insert_motion(edges)
    root, leaf = names[0], names[-1]
    sc.lookups_in_range(root, leaf, 10)
    sc.exact_stamps(root, leaf, 4)
    sc.range_edges(root, leaf)
    sc.lookup(root, leaf, 0, "time 0 = latest common time")
    sc.lookups_in_range(leaf, root, 6)
    sc.lookup(leaf, root, 0, "time 0 = latest common time")
    for _ in range(8):
        i, j = sorted(sc.rng.sample(range(n_frames), 2)) if n_frames > 2 else (0, 1)
        a, b = names[i], names[j]
        if sc.rng.random() < 0.5:
            a, b = b, a
        sc.lookup(a, b, sc.rand_time(a, b), "pair inside chain")
    if n_frames > 2:
        mid = names[n_frames // 2]
        sc.lookup(mid, leaf, 0, "time 0, middle to leaf")
        sc.lookup(root, mid, 0, "time 0, root to middle")
        sc.exact_stamps(mid, root, 2)
    sc.lookup(leaf, leaf, sc.rand_time(root, leaf), "self lookup")
    sc.lookup(root, root, 0, "self lookup of root at time 0")
    sc.lookup(leaf, leaf, 0, "self lookup of leaf at time 0")
    sc.latest_common_time(root, leaf)
    sc.latest_common_time(leaf, root)
    sc.latest_common_time(names[0], names[1])
    sc.latest_common_time(leaf, leaf)
    sc.latest_common_time(root, root)
    if n_frames > 2:
        sc.latest_common_time(names[1], names[-2])
    sc.can_transform(root, leaf, sc.rand_time(root, leaf))
    sc.can_transform(root, leaf, 0)
    lo, hi = sc.common_range(root, leaf)
    sc.can_transform(root, leaf, hi + PERIOD_NS)
    sc.can_transform(leaf, root, lo - 1)
    return sc


def scenario_branching():
    sc = Scenario(
        "branching_tree",
        "map->odom->base_link->{arm1->arm2->gripper, camera_link->camera_optical_frame, lidar}; "
        "camera_link->camera_optical_frame and base_link->lidar static, the rest dynamic "
        "(100 Hz, camera_link 50 Hz) with +-2 ms jitter.",
        2002)
    rng = sc.rng
    dyn = [
        ("map", "odom", 100),
        ("odom", "base_link", 100),
        ("base_link", "arm1", 100),
        ("arm1", "arm2", 100),
        ("arm2", "gripper", 100),
        ("base_link", "camera_link", 50),
    ]
    edges = []
    for k, (p, c, hz) in enumerate(dyn):
        m = Motion(rng)
        period = NS // hz
        n = 2 * hz
        edges.append((p, c, edge_stamps(k, n, rng, 2_000_000, period_ns=period), m.at, False))
    # Static edges (stamp values are what a robot_state_publisher might send).
    optical_q = normalise((-0.5, 0.5, -0.5, 0.5))
    edges.append(("camera_link", "camera_optical_frame", [0], lambda s: ([0.0, 0.0, 0.0], optical_q), True))
    lidar_q = rand_quat(rng)
    lidar_t = rand_trans(rng, 0.5)
    edges.append(("base_link", "lidar", [BASE_NS + 500_000_000], lambda s: (lidar_t, lidar_q), True))
    # Static edges go in first, as a latched topic would deliver them.
    statics = [e for e in edges if e[4]]
    sc.insert_motion(statics, interleave=False)
    sc.insert_motion([e for e in edges if not e[4]])

    pairs = [
        ("gripper", "camera_optical_frame"),
        ("camera_optical_frame", "gripper"),
        ("gripper", "lidar"),
        ("lidar", "camera_optical_frame"),
        ("map", "gripper"),
        ("gripper", "map"),
        ("map", "camera_optical_frame"),
        ("odom", "lidar"),
        ("arm1", "camera_link"),
    ]
    for a, b in pairs:
        sc.lookups_in_range(a, b, 3)
        sc.lookup(a, b, 0, "time 0")
    sc.exact_stamps("gripper", "camera_optical_frame", 3)
    sc.range_edges("gripper", "camera_optical_frame")
    sc.range_edges("map", "lidar")
    # Purely static paths hold at every time.
    for t in (0, 1, BASE_NS, 5 * NS, 123 * NS + 456):
        sc.lookup("camera_link", "camera_optical_frame", t, "static-only path")
    sc.lookup("lidar", "base_link", 0, "static-only path")
    sc.lookup("base_link", "lidar", 7 * NS, "static-only path, far outside dynamic data")
    for a, b in [("gripper", "camera_optical_frame"), ("map", "lidar"), ("camera_link", "camera_optical_frame"),
                 ("base_link", "lidar"), ("lidar", "camera_optical_frame"), ("arm2", "arm1")]:
        sc.latest_common_time(a, b)
    sc.can_transform("gripper", "camera_optical_frame", sc.rand_time("gripper", "camera_optical_frame"))
    sc.can_transform("camera_link", "camera_optical_frame", 42 * NS)
    sc.can_transform("map", "gripper", 42 * NS)
    return sc


def scenario_static_only():
    sc = Scenario(
        "static_only",
        "A tree of static transforms only (various header stamps, including 0). Static edges hold at "
        "every time; one edge is re-sent with a new value (the later one replaces it).",
        3003)
    rng = sc.rng
    edges = [
        ("world", "building", 0),
        ("building", "floor1", 5 * NS),
        ("floor1", "room_a", 17),
        ("floor1", "room_b", 2 * NS + 345_678_901),
        ("room_a", "shelf", 0),
        ("shelf", "box", 999 * NS),
        ("building", "roof", 1),
        ("roof", "antenna", 0),
    ]
    for p, c, s in edges:
        sc.insert(p, c, s, rand_trans(rng), rand_quat(rng), static=True)
    sc.insert("floor1", "room_b", 3 * NS, rand_trans(rng), rand_quat(rng), static=True,
              note="re-sent static edge with a new value and stamp")
    times = [0, 1, 17, 5 * NS, 5 * NS - 1, 1_500_000_000, 999 * NS, 10_000 * NS + 123]
    pairs = [("world", "box"), ("box", "world"), ("box", "antenna"), ("room_b", "shelf"),
             ("antenna", "room_a"), ("floor1", "room_b"), ("world", "world")]
    for a, b in pairs:
        for t in rng.sample(times, 3) + [0]:
            sc.lookup(a, b, t)
    for a, b in pairs + [("box", "box"), ("world", "building")]:
        sc.latest_common_time(a, b)
    sc.can_transform("box", "antenna", 0)
    sc.can_transform("box", "antenna", 77 * NS)
    return sc


def scenario_interpolation():
    sc = Scenario(
        "interpolation",
        "Two-sample edges with large rotations between samples (170, 179.9, 190 degrees), a "
        "neighbour with negative quaternion dot product (-q of a 20 degree step), an exact q/-q "
        "pair, and a multi-sample edge; queries at fractions 0.0..1.0 of each gap. Also a chain "
        "composing two interpolated edges.",
        4004)
    rng = sc.rng
    gap = 123_456_789
    cases = []

    def two_sample(child, k, q1_fn, desc):
        q0 = rand_quat(rng)
        t0 = rand_trans(rng)
        t1 = rand_trans(rng)
        q1 = normalise(q1_fn(q0))
        s0 = BASE_NS + k * PHASE_NS
        sc.insert("base", child, s0, t0, q0, note=desc + " (sample 0)")
        sc.insert("base", child, s0 + gap, t1, q1, note=desc + " (sample 1)")
        cases.append((child, s0, s0 + gap))

    two_sample("rot170", 0, lambda q: quat_mul(q, axis_angle(rand_axis(rng), math.radians(170))),
               "170 degree rotation between samples")
    two_sample("rot179_9", 1, lambda q: quat_mul(q, axis_angle(rand_axis(rng), math.radians(179.9))),
               "179.9 degree rotation between samples")
    two_sample("rot190", 2, lambda q: quat_mul(q, axis_angle(rand_axis(rng), math.radians(190))),
               "190 degree rotation (quaternion dot < 0; shortest path is 170 degrees the other way)")
    two_sample("negdot20", 3,
               lambda q: tuple(-c for c in quat_mul(q, axis_angle(rand_axis(rng), math.radians(20)))),
               "second quaternion is the negated 20 degree neighbour (dot < 0)")
    two_sample("negexact", 4, lambda q: tuple(-c for c in q), "second quaternion is exactly -q")
    two_sample("rot90", 5, lambda q: quat_mul(q, axis_angle(rand_axis(rng), math.radians(90))),
               "90 degree rotation between samples")
    two_sample("tiny", 6, lambda q: quat_mul(q, axis_angle(rand_axis(rng), 1e-7)),
               "1e-7 rad rotation between samples")

    # Multi-sample edge with irregular gaps and big jumps.
    s = BASE_NS + 7 * PHASE_NS
    multi = []
    for i in range(8):
        q = rand_quat(rng)
        if i % 3 == 2:
            q = tuple(-c for c in q)
        sc.insert("base", "multi", s, rand_trans(rng), q, note="irregular multi-sample edge")
        multi.append(s)
        s += rng.randint(5_000_000, 80_000_000)

    # A second level so interpolations compose: rot170 -> grand (dynamic).
    s0 = cases[0][1]
    m = Motion(rng, rot_rate=3.0)
    for i in range(4):
        st = s0 - 7_654_321 + i * 50_000_000
        tr, q = m.at(st)
        sc.insert("rot170", "grand", st, tr, q, note="child of rot170")

    fracs = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
    for child, a, b in cases:
        for f in fracs:
            sc.lookup("base", child, a + (b - a) * f // 10, "fraction %d/10" % f)
        sc.lookup(child, "base", a + (b - a) * 3 // 10, "inverse, fraction 3/10")
        sc.lookup("base", child, a + 1, "1 ns after first sample")
        sc.lookup("base", child, b - 1, "1 ns before second sample")
    for i in range(len(multi) - 1):
        for f in (1, 5, 9):
            sc.lookup("base", "multi", multi[i] + (multi[i + 1] - multi[i]) * f // 10,
                      "multi-sample edge, gap %d fraction %d/10" % (i, f))
    for i, st in enumerate(multi):
        sc.lookup("base", "multi", st, "multi-sample edge, exact stamp of sample %d" % i)
    for i in range(8):
        sc.lookup("base", "grand", sc.rand_time("base", "grand"), "composition of two interpolated edges")
    sc.lookup("grand", "base", sc.rand_time("base", "grand"), "inverse composition")
    sc.lookup("rot190", "negdot20", sc.rand_time("rot190", "negdot20"), "cousins")
    sc.lookup("multi", "grand", 0, "time 0 across cousins")
    sc.latest_common_time("base", "grand")
    sc.latest_common_time("multi", "rot170")
    return sc


def scenario_time_travel():
    sc = Scenario(
        "time_travel",
        "Moving robot: map->odom (slow drift), odom->base_link (driving), base_link->laser static, "
        "base_link->camera (panning). lookup_full with target_time != source_time through fixed "
        "frames odom / map / base_link, including time 0 on one or both sides; plus a "
        "disconnected tree for error cases.",
        5005)
    rng = sc.rng
    drift = Motion(rng, rot_rate=0.05, trans_scale=1.0, speed=0.05, amp=0.01)
    drive = Motion(rng, rot_rate=0.8, trans_scale=3.0, speed=1.2, amp=0.05)
    pan = Motion(rng, rot_rate=2.5, trans_scale=0.3, speed=0.0, amp=0.02)
    laser_t, laser_q = rand_trans(rng, 0.4), rand_quat(rng)
    sc.insert("base_link", "laser", 0, laser_t, laser_q, static=True)
    sc.insert_motion([
        ("map", "odom", edge_stamps(0, 100, rng, 3_000_000, period_ns=20_000_000), drift.at, False),
        ("odom", "base_link", edge_stamps(1, 200, rng, 2_000_000), drive.at, False),
        ("base_link", "camera", edge_stamps(2, 200, rng, 2_000_000), pan.at, False),
    ])
    sc.insert("island", "island_child", BASE_NS, rand_trans(rng), rand_quat(rng))
    sc.insert("island", "island_child", BASE_NS + NS, rand_trans(rng), rand_quat(rng))

    def t_in(a, b):
        return sc.rand_time(a, b)

    for _ in range(6):
        sc.lookup_full("laser", t_in("odom", "laser"), "laser", t_in("odom", "laser"), "odom",
                       "same frame, two times, via odom")
    for _ in range(6):
        sc.lookup_full("camera", t_in("odom", "camera"), "laser", t_in("odom", "laser"), "odom",
                       "camera then vs laser now, via odom")
    for _ in range(4):
        sc.lookup_full("base_link", t_in("map", "base_link"), "camera", t_in("map", "camera"), "map",
                       "via map")
    for _ in range(3):
        sc.lookup_full("camera", t_in("base_link", "camera"), "laser", t_in("base_link", "camera"),
                       "base_link", "fixed frame on the robot")
    for _ in range(2):
        sc.lookup_full("odom", t_in("odom", "camera"), "camera", t_in("odom", "camera"), "odom",
                       "fixed frame equals target")
        sc.lookup_full("camera", t_in("odom", "camera"), "odom", t_in("odom", "camera"), "odom",
                       "fixed frame equals source")
    t = t_in("odom", "camera")
    sc.lookup_full("camera", t, "laser", t, "odom", "equal times (compare with plain lookup)")
    sc.lookup("camera", "laser", t, "plain lookup at the same time")
    sc.lookup_full("camera", 0, "laser", t_in("odom", "laser"), "odom", "target time 0")
    sc.lookup_full("camera", t_in("odom", "camera"), "laser", 0, "odom", "source time 0")
    sc.lookup_full("camera", 0, "laser", 0, "odom", "both times 0")
    sc.lookup_full("laser", 0, "laser", 0, "map", "both times 0, via map")
    sc.lookup_full("laser", 0, "camera", 0, "base_link", "both times 0, fixed on robot")
    lo, hi = sc.common_range("odom", "camera")
    sc.lookup_full("camera", lo - 5_000_000, "laser", t, "odom", "target time before data")
    sc.lookup_full("camera", t, "laser", hi + 5_000_000, "odom", "source time after data")
    sc.lookup_full("camera", t, "laser", t, "nowhere", "unknown fixed frame")
    sc.lookup_full("camera", t, "laser", t, "island", "disconnected fixed frame")
    sc.lookup_full("island_child", BASE_NS + 500_000_000, "laser", t, "odom", "disconnected target")
    sc.lookup_full("island_child", BASE_NS + 500_000_000, "island_child", BASE_NS + 100, "island",
                   "time travel in the island tree")
    sc.lookup_full("camera", t, "camera", t + 1_000_000, "camera", "fixed frame equals both")
    sc.lookup_full("ghost", t, "ghost", t + 1_000_000, "ghost", "unknown frame everywhere")
    return sc


def scenario_errors():
    sc = Scenario(
        "errors",
        "Error cases: extrapolation into past/future, single-sample edge, unknown frames, "
        "disconnected trees, self lookups (known and unknown frames), leading '/' in lookups and "
        "inserts, empty names.",
        6006)
    rng = sc.rng
    robot = Motion(rng)
    sensor = Motion(rng)
    sc.insert("world", "static_s", 0, rand_trans(rng), rand_quat(rng), static=True)
    sc.insert_motion([
        ("world", "robot", edge_stamps(0, 21, period_ns=50_000_000), robot.at, False),  # 1.0 .. 2.0 s, 20 Hz
        ("robot", "sensor", edge_stamps(1, 21, period_ns=50_000_000, start_ns=1_500_000_000), sensor.at, False),
    ])
    single_stamp = 1_300_000_000 + 777
    sc.insert("world", "single", single_stamp, rand_trans(rng), rand_quat(rng), note="only sample of this edge")
    sc.insert("island", "island_child", BASE_NS, rand_trans(rng), rand_quat(rng))
    sc.insert("island", "island_child", 2 * BASE_NS, rand_trans(rng), rand_quat(rng))
    # Leading slashes in inserted names.
    sc.insert("/slashed_parent", "/slashed_child", BASE_NS, rand_trans(rng), rand_quat(rng),
              note="leading '/' on both names")
    sc.insert("world", "/slashed_parent", BASE_NS, rand_trans(rng), rand_quat(rng), static=True,
              note="leading '/' on child name, static")
    sc.insert("//double_slash", "dchild", BASE_NS, rand_trans(rng), rand_quat(rng),
              note="two leading slashes")
    sc.insert("", "no_parent", BASE_NS, rand_trans(rng), rand_quat(rng), note="empty parent")
    sc.insert("world", "", BASE_NS, rand_trans(rng), rand_quat(rng), note="empty child")
    sc.insert("/", "root_slash_child", BASE_NS, rand_trans(rng), rand_quat(rng), note="parent is just '/'")

    r0, r1 = sc.stamps["robot"][0], sc.stamps["robot"][-1]
    s0, s1 = sc.stamps["sensor"][0], sc.stamps["sensor"][-1]
    mid = (s0 + r1) // 2
    # Extrapolation.
    sc.lookup("world", "robot", r0 - 1, "1 ns before first sample")
    sc.lookup("world", "robot", 500_000_000, "well before data")
    sc.lookup("world", "robot", r1 + 1, "1 ns after last sample")
    sc.lookup("world", "robot", 3 * NS, "well after data")
    sc.lookup("robot", "world", 3 * NS, "inverse, after data")
    sc.lookup("world", "sensor", 1_200_000_000, "robot edge ok, sensor edge in the past")
    sc.lookup("world", "sensor", 2_200_000_000, "sensor ok, robot edge in the future")
    sc.lookup("sensor", "world", 2_200_000_000, "inverse of the previous")
    sc.lookup("world", "sensor", mid, "inside overlap (ok)")
    sc.lookup("world", "sensor", 0, "time 0 (latest common)")
    sc.lookup("world", "sensor", 1, "time 1 ns")
    sc.lookup("sensor", "single", mid, "cousins with single-sample edge")
    sc.lookup("world", "single", single_stamp + 100_000_000, "single-sample edge, later time")
    sc.lookup("world", "single", single_stamp - 1, "single-sample edge, 1 ns earlier")
    sc.lookup("world", "single", single_stamp, "single-sample edge at its stamp")
    sc.lookup("world", "single", 0, "single-sample edge, time 0")
    sc.lookup("robot", "single", 0, "time 0 with single-sample cousin")
    sc.lookup("robot", "single", single_stamp, "at single stamp, via robot")
    sc.latest_common_time("robot", "single")
    sc.lookup("static_s", "sensor", 2_400_000_000, "static + dynamic, after robot data")
    # Unknown frames.
    sc.lookup("world", "nonexistent", 0, "unknown source")
    sc.lookup("nonexistent", "world", 0, "unknown target")
    sc.lookup("ghost1", "ghost2", 0, "both unknown")
    sc.lookup("ghost1", "ghost1", 0, "unknown frame against itself, time 0")
    sc.lookup("ghost1", "ghost1", 1_234_567_891, "unknown frame against itself, some time")
    sc.lookup("robot", "robot", 0, "known frame against itself, time 0")
    sc.lookup("world", "world", 0, "root frame against itself, time 0")
    sc.lookup("robot", "robot", 5 * NS, "known frame against itself, outside data")
    sc.lookup("robot", "robot", mid, "known frame against itself")
    sc.lookup("no_parent", "world", 0, "frame whose only insert was refused")
    sc.lookup("world", "island_child", 0, "disconnected, time 0")
    sc.lookup("world", "island_child", 1_500_000_000, "disconnected")
    sc.lookup("island_child", "sensor", mid, "disconnected, other direction")
    sc.lookup("island", "island_child", 1_500_000_000, "inside island (ok)")
    # Leading slashes / empty names in queries.
    sc.lookup("/world", "robot", mid, "leading '/' on target")
    sc.lookup("world", "/robot", mid, "leading '/' on source")
    sc.lookup("/world", "/robot", mid, "leading '/' on both")
    sc.lookup("/ghost", "/ghost", 0, "leading '/', unknown, self")
    sc.lookup("/robot", "/robot", 0, "leading '/', known, self")
    sc.lookup("", "robot", 0, "empty target")
    sc.lookup("world", "", 0, "empty source")
    sc.lookup("", "", 0, "both empty")
    sc.lookup("slashed_parent", "slashed_child", 0, "frames inserted with leading '/'")
    sc.lookup("world", "slashed_child", 0, "through frames inserted with leading '/'")
    sc.lookup("double_slash", "dchild", 0, "inserted as '//double_slash'")
    sc.lookup("/double_slash", "dchild", 0, "inserted as '//double_slash', asked with one '/'")
    sc.lookup("world", "root_slash_child", 0, "child of '/'")
    sc.lookup_full("robot", mid, "sensor", mid, "/world", "leading '/' on fixed")
    sc.lookup_full("robot", mid, "sensor", mid, "", "empty fixed")
    sc.lookup_full("robot", 500_000_000, "sensor", mid, "world", "target time in the past")
    sc.lookup_full("robot", mid, "sensor", 3 * NS, "world", "source time in the future")
    sc.lookup_full("robot", mid, "sensor", mid, "island", "fixed frame in another tree")
    sc.lookup_full("robot", mid, "ghost", mid, "world", "unknown source")
    sc.lookup_full("ghost", mid, "robot", mid, "world", "unknown target")
    sc.lookup_full("robot", mid, "sensor", mid, "ghost", "unknown fixed")
    sc.lookup_full("world", single_stamp, "single", single_stamp + 1, "world", "single-sample edge at other time")
    # latest_common_time errors.
    sc.latest_common_time("world", "island_child", "disconnected")
    sc.latest_common_time("world", "ghost", "unknown source")
    sc.latest_common_time("ghost", "world", "unknown target")
    sc.latest_common_time("ghost", "ghost", "unknown self")
    sc.latest_common_time("/world", "robot", "leading '/'")
    sc.latest_common_time("", "robot", "empty target")
    sc.latest_common_time("world", "sensor")
    sc.latest_common_time("world", "static_s", "static edge only")
    sc.latest_common_time("robot", "robot", "self, dynamic frame")
    sc.latest_common_time("world", "world", "self, root frame")
    # can_transform with errors.
    sc.can_transform("world", "robot", 3 * NS, "future")
    sc.can_transform("world", "robot", 500_000_000, "past")
    sc.can_transform("world", "single", single_stamp + 1, "single-sample")
    sc.can_transform("world", "ghost", 0, "unknown source")
    sc.can_transform("ghost", "world", 0, "unknown target")
    sc.can_transform("ghost", "ghost", 0, "unknown self")
    sc.can_transform("world", "island_child", 0, "disconnected")
    sc.can_transform("/world", "robot", mid, "leading '/'")
    sc.can_transform("", "robot", mid, "empty target")
    sc.can_transform("world", "sensor", mid, "ok")
    return sc


def scenario_insert_edge_cases():
    sc = Scenario(
        "insert_edge_cases",
        "Insert edge cases, each on its own frames: duplicate stamp, out-of-order inserts, data "
        "older than the cache window, pruning of a >10 s history, the pruning/refusal boundary at "
        "exactly cache_time, reparenting, parent == child, NaN and infinite values, static then "
        "dynamic (and dynamic then static) on the same child.",
        7007)
    rng = sc.rng
    R = "root"
    q = lambda: rand_quat(rng)
    t = lambda: rand_trans(rng)

    # Duplicate stamp.
    d0 = BASE_NS + 11
    sc.insert(R, "dup", d0, t(), q())
    sc.insert(R, "dup", d0 + 50_000_000, t(), q())
    sc.insert(R, "dup", d0, t(), q(), note="same stamp as the first sample, different value")
    sc.insert(R, "dup", d0, t(), q(), authority="other_authority", note="same stamp, other authority")
    sc.lookup(R, "dup", d0, "at the duplicated stamp: which value did tf2 keep?")
    sc.lookup(R, "dup", d0 + 20_000_000, "between the duplicated and the next sample")

    # Out-of-order inserts.
    m = Motion(rng)
    order = [5, 0, 9, 3, 7, 1, 8, 2, 6, 4]
    oo = [BASE_NS + 1_234_567 + i * 10_000_000 for i in range(10)]
    for i in order:
        tr, qq = m.at(oo[i])
        sc.insert(R, "ooo", oo[i], tr, qq, note="out-of-order insert #%d" % i)
    for i in range(9):
        sc.lookup(R, "ooo", oo[i] + rng.randint(1, 9_999_999), "between out-of-order samples %d and %d" % (i, i + 1))
    sc.lookup(R, "ooo", oo[4], "exact out-of-order stamp")
    sc.lookup(R, "ooo", 0, "time 0")

    # Data older than the window relative to the newest sample of that frame.
    w_new = 20 * NS + 333
    sc.insert(R, "window", w_new, t(), q(), note="newest sample")
    sc.insert(R, "window", w_new - CACHE_TIME_NS, t(), q(), note="exactly cache_time older than newest")
    sc.insert(R, "window", w_new - CACHE_TIME_NS - 1, t(), q(), note="cache_time + 1 ns older than newest")
    sc.insert(R, "window", w_new - CACHE_TIME_NS - 5 * NS, t(), q(), note="15 s older than newest")
    sc.insert(R, "window", w_new - 3 * NS, t(), q(), note="3 s older than newest (inside window)")
    sc.lookup(R, "window", w_new - CACHE_TIME_NS, "at the sample exactly cache_time older")
    sc.lookup(R, "window", w_new - CACHE_TIME_NS - 1, "just before it")
    sc.lookup(R, "window", w_new - 5 * NS, "between kept samples")
    sc.lookup(R, "window", w_new - 3 * NS, "at the in-window late arrival")
    sc.latest_common_time(R, "window")

    # Same as above, but then one newer sample pushes the boundary sample out.
    sc.insert(R, "window2", w_new, t(), q())
    sc.insert(R, "window2", w_new - CACHE_TIME_NS, t(), q(), note="exactly cache_time older than newest")
    sc.insert(R, "window2", w_new + 1, t(), q(), note="1 ns newer: boundary sample is now cache_time + 1 ns old")
    sc.lookup(R, "window2", w_new - CACHE_TIME_NS, "at the (pruned?) boundary sample")
    sc.lookup(R, "window2", w_new, "newest-but-one")
    sc.lookup(R, "window2", w_new - 1, "between pruned boundary sample and the next")

    # Long history (12.5 s at 4 Hz): oldest samples pruned.
    m = Motion(rng)
    p0 = BASE_NS + 4_321
    long_stamps = [p0 + i * 250_000_000 for i in range(51)]  # p0 .. p0 + 12.5 s
    for s in long_stamps:
        tr, qq = m.at(s)
        sc.insert(R, "long", s, tr, qq)
    newest = long_stamps[-1]
    edge = newest - CACHE_TIME_NS  # == long_stamps[10]
    sc.lookup(R, "long", edge, "exactly cache_time before newest (sample kept?)")
    sc.lookup(R, "long", edge - 1, "1 ns before that")
    sc.lookup(R, "long", edge + 1, "1 ns after that")
    sc.lookup(R, "long", edge + 125_000_000, "midway after boundary")
    sc.lookup(R, "long", edge - 125_000_000, "midway before boundary (pruned region)")
    sc.lookup(R, "long", p0, "first ever sample (pruned)")
    sc.lookup(R, "long", p0 + 5 * NS, "5 s after first (pruned region)")
    sc.lookup(R, "long", newest, "newest")
    sc.lookup(R, "long", 0, "time 0")
    for _ in range(4):
        sc.lookup(R, "long", rng.randint(edge, newest), "random inside window")
    sc.latest_common_time(R, "long")
    sc.can_transform(R, "long", edge - 1, "just outside window")
    sc.can_transform(R, "long", edge, "boundary")

    # Reparenting: c under pa, then under pb at later stamps.
    sc.insert(R, "pa", 0, t(), q(), static=True)
    sc.insert(R, "pb", 0, t(), q(), static=True)
    rp = [BASE_NS + 5_555 + i * 100_000_000 for i in range(10)]
    for i, s in enumerate(rp):
        parent = "pa" if i < 5 else "pb"
        sc.insert(parent, "c", s, t(), q(), note="reparent: sample %d under %s" % (i, parent))
    for who in ("pa", "pb", R):
        sc.lookup(who, "c", rp[2] + 30_000_000, "old (pa) era")
        sc.lookup(who, "c", rp[7] + 30_000_000, "new (pb) era")
        sc.lookup(who, "c", rp[4] + 50_000_000, "between last pa sample and first pb sample")
        sc.lookup(who, "c", rp[4], "last pa sample")
        sc.lookup(who, "c", rp[5], "first pb sample")
        sc.lookup(who, "c", 0, "time 0")
        sc.latest_common_time(who, "c")
    sc.lookup("c", "pa", rp[1] + 1, "inverse, old era")
    sc.lookup_full("c", rp[2], "c", rp[8], R, "same frame across the reparenting")

    # Parent equals child.
    sc.insert("selfie", "selfie", BASE_NS, t(), q(), note="frame_id == child_frame_id")
    sc.insert(R, "selfie2", BASE_NS, t(), q())
    sc.insert("selfie2", "selfie2", BASE_NS + 10_000_000, t(), q(), note="frame_id == child_frame_id on an existing frame")
    sc.lookup(R, "selfie", 0, "frame only ever sent as its own parent")
    sc.lookup("selfie", "selfie", 0, "self lookup of it")
    sc.lookup(R, "selfie2", BASE_NS, "existing frame, at its real sample")

    # NaN and infinities.
    nan = float("nan")
    inf = float("inf")
    sc.insert(R, "nan_t", BASE_NS, [nan, 0.5, 0.25], q(), note="NaN translation")
    qn = list(q())
    qn[1] = nan
    sc.insert(R, "nan_q", BASE_NS, t(), qn, note="NaN rotation")
    sc.insert(R, "nan_later", BASE_NS, t(), q())
    sc.insert(R, "nan_later", BASE_NS + 10_000_000, [0.0, nan, 0.0], q(), note="NaN on an existing frame")
    sc.insert(R, "inf_t", BASE_NS, [inf, 0.0, -1.0], q(), note="+inf translation (not NaN)")
    sc.lookup(R, "nan_t", 0, "frame whose only sample was NaN")
    sc.lookup(R, "nan_later", BASE_NS + 10_000_000, "at the refused NaN stamp")
    sc.lookup(R, "nan_later", 0, "time 0")
    sc.lookup(R, "inf_t", BASE_NS, "infinite translation")
    sc.lookup("inf_t", R, BASE_NS, "infinite translation, inverse")

    # Static and dynamic on the same child.
    sc.insert(R, "st_then_dyn", BASE_NS, t(), q(), static=True, note="static first")
    sc.insert(R, "st_then_dyn", BASE_NS + 500_000_000, t(), q(), note="then dynamic")
    sc.insert(R, "st_then_dyn", BASE_NS + 600_000_000, t(), q(), note="then dynamic again")
    sc.lookup(R, "st_then_dyn", 0, "time 0")
    sc.lookup(R, "st_then_dyn", BASE_NS, "at the static stamp")
    sc.lookup(R, "st_then_dyn", 9 * NS, "far later")
    sc.insert(R, "dyn_then_st", BASE_NS, t(), q(), note="dynamic first")
    sc.insert(R, "dyn_then_st", BASE_NS + 100_000_000, t(), q(), note="dynamic")
    sc.insert(R, "dyn_then_st", BASE_NS + 200_000_000, t(), q(), static=True, note="then static")
    sc.lookup(R, "dyn_then_st", 0, "time 0")
    sc.lookup(R, "dyn_then_st", BASE_NS + 150_000_000, "between dynamic sample and static one")
    sc.lookup(R, "dyn_then_st", BASE_NS + 300_000_000, "after the static stamp")
    sc.latest_common_time(R, "dyn_then_st")
    return sc


def scenario_denormalised():
    sc = Scenario(
        "denormalised_quaternion",
        "The only scenario with non-unit quaternions: tf2 accepts |q|^2 within 0.01 of 1 and uses "
        "them unnormalised; larger errors (and zero quaternions) are refused.",
        8008)
    rng = sc.rng
    R = "root"

    def scaled(n2):
        qq = rand_quat(rng)
        s = math.sqrt(n2)
        return [c * s for c in qq]

    def tr():
        return rand_trans(rng)

    s0 = BASE_NS + 999
    sc.insert(R, "d1005", s0, tr(), scaled(1.005), note="|q|^2 = 1.005 (accepted?)")
    sc.insert("d1005", "d1005_child", s0, tr(), rand_quat(rng), note="normal child of a denormalised edge")
    sc.insert(R, "d0995", s0, tr(), scaled(0.995), note="|q|^2 = 0.995")
    sc.insert(R, "d1050", s0, tr(), scaled(1.05), note="|q|^2 = 1.05 (refused?)")
    sc.insert(R, "d0950", s0, tr(), scaled(0.95), note="|q|^2 = 0.95")
    sc.insert(R, "d10099", s0, tr(), scaled(1.0099), note="|q|^2 = 1.0099 (just inside tolerance)")
    sc.insert(R, "d10101", s0, tr(), scaled(1.0101), note="|q|^2 = 1.0101 (just outside tolerance)")
    sc.insert(R, "dzero", s0, tr(), [0.0, 0.0, 0.0, 0.0], note="zero quaternion")
    # Interpolation involving denormalised samples.
    sc.insert(R, "dinterp", s0, tr(), scaled(1.005), note="denormalised sample 0")
    sc.insert(R, "dinterp", s0 + 100_000_000, tr(), scaled(1.008), note="denormalised sample 1")
    sc.insert(R, "dmixed", s0, tr(), rand_quat(rng), note="unit sample 0")
    sc.insert(R, "dmixed", s0 + 100_000_000, tr(), scaled(1.005), note="denormalised sample 1")

    sc.lookup(R, "d1005", s0, "raw answer for a denormalised edge")
    sc.lookup(R, "d1005", 0, "time 0")
    sc.lookup("d1005", R, s0, "inverse of a denormalised edge")
    sc.lookup(R, "d1005_child", s0, "composition through a denormalised edge")
    sc.lookup("d1005_child", R, s0, "inverse composition")
    sc.lookup("d1005_child", "d0995", s0, "cousins, both denormalised")
    sc.lookup(R, "d0995", s0)
    sc.lookup(R, "d1050", s0, "refused edge")
    sc.lookup(R, "d0950", s0, "refused edge?")
    sc.lookup(R, "d10099", s0)
    sc.lookup(R, "d10101", s0)
    sc.lookup(R, "dzero", s0)
    for f in (0, 2, 5, 8, 10):
        sc.lookup(R, "dinterp", s0 + 10_000_000 * f, "interpolating two denormalised samples, %d/10" % f)
        sc.lookup(R, "dmixed", s0 + 10_000_000 * f, "interpolating unit and denormalised, %d/10" % f)
    sc.lookup("dinterp", "dmixed", s0 + 37_000_000, "cousins, both interpolated")
    return sc


def scenario_wide_tree():
    sc = Scenario(
        "wide_tree",
        "58 frames with random parents (depth <= 8); 100 samples per dynamic edge at 100 Hz with per-edge "
        "phase and +-2 ms jitter; 8 static edges; random-pair lookups inside the common range.",
        9009)
    rng = sc.rng
    names = ["w%02d" % i for i in range(58)]
    depth = {names[0]: 0}
    edges = []
    static_edges = set(rng.sample(range(1, 58), 8))
    for i in range(1, 58):
        cands = [names[j] for j in range(i) if depth[names[j]] < 8]
        p = rng.choice(cands)
        depth[names[i]] = depth[p] + 1
        if i in static_edges:
            tr_, q_ = rand_trans(rng), rand_quat(rng)
            edges.append((p, names[i], [0], (lambda a, b: (lambda s: (a, b)))(tr_, q_), True))
        else:
            m = Motion(rng)
            edges.append((p, names[i], edge_stamps(i - 1, 100, rng, 2_000_000), m.at, False))
    sc.insert_motion([e for e in edges if e[4]], interleave=False)
    sc.insert_motion([e for e in edges if not e[4]])
    for _ in range(60):
        a, b = rng.sample(names, 2)
        sc.lookup(a, b, sc.rand_time(a, b), "random pair")
    for _ in range(8):
        a, b = rng.sample(names, 2)
        sc.lookup(a, b, 0, "random pair, time 0")
    for _ in range(4):
        a, b = rng.sample(names, 2)
        sc.exact_stamps(a, b, 1)
    deepest = max(names, key=lambda n: depth[n])
    sc.lookup(names[0], deepest, sc.rand_time(names[0], deepest), "root to deepest")
    sc.lookup(deepest, names[0], 0, "deepest to root, time 0")
    sc.range_edges(names[0], deepest)
    for _ in range(6):
        a, b = rng.sample(names, 2)
        sc.latest_common_time(a, b)
    for _ in range(3):
        a, b = rng.sample(names, 2)
        sc.can_transform(a, b, sc.rand_time(a, b))
    return sc


def main():
    if TF2_VERSION != EXPECTED_TF2_VERSION:
        print("WARNING: installed tf2 is %s, the fixtures were made with %s; review the diff"
              % (TF2_VERSION, EXPECTED_TF2_VERSION))
    scenarios = [
        scenario_chain(2, 1002),
        scenario_chain(5, 1005),
        scenario_chain(10, 1010),
        scenario_branching(),
        scenario_static_only(),
        scenario_interpolation(),
        scenario_time_travel(),
        scenario_errors(),
        scenario_insert_edge_cases(),
        scenario_denormalised(),
        scenario_wide_tree(),
    ]
    doc = {
        "generator": GENERATOR,
        "tf2_version": TF2_VERSION,
        "cache_time_ns": CACHE_TIME_NS,
        "scenarios": [jsonable(s.to_json()) for s in scenarios],
    }
    write_json(doc, OUT_PATH)
    summarise(doc)


def write_json(doc, path):
    """Strict JSON, one insert / query per line so diffs stay readable."""
    dump = lambda x: json.dumps(x, allow_nan=False, ensure_ascii=False, separators=(",", ":"))
    out = ["{"]
    out.append('"generator":%s,' % dump(doc["generator"]))
    out.append('"tf2_version":%s,' % dump(doc["tf2_version"]))
    out.append('"cache_time_ns":%s,' % dump(doc["cache_time_ns"]))
    out.append('"scenarios":[')
    for si, sc in enumerate(doc["scenarios"]):
        out.append("{")
        out.append('"name":%s,' % dump(sc["name"]))
        out.append('"description":%s,' % dump(sc["description"]))
        for key, tail in (("inserts", ","), ("queries", "")):
            out.append('"%s":[' % key)
            items = sc[key]
            for i, item in enumerate(items):
                out.append(dump(item) + ("," if i + 1 < len(items) else ""))
            out.append("]" + tail)
        out.append("}" + ("," if si + 1 < len(doc["scenarios"]) else ""))
    out.append("]")
    out.append("}")
    text = "\n".join(out) + "\n"
    assert json.loads(text) == doc
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)


def summarise(doc):
    size = os.path.getsize(OUT_PATH)
    print("wrote %s (%.2f MB)" % (os.path.relpath(OUT_PATH, REPO), size / 1e6))
    total_i = total_q = 0
    kinds_all = {}
    for sc in doc["scenarios"]:
        ins = sc["inserts"]
        qs = sc["queries"]
        total_i += len(ins)
        total_q += len(qs)
        refused = sum(1 for i in ins if not i["accepted"])
        kinds = {}
        for q in qs:
            e = q["expect"]
            k = q["kind"] + ":" + ("ok" if e["ok"] else e["error"])
            kinds[k] = kinds.get(k, 0) + 1
            if not e["ok"]:
                kinds_all[e["error"]] = kinds_all.get(e["error"], 0) + 1
        print("  %-24s inserts=%5d (refused %2d)  queries=%3d  %s" % (
            sc["name"], len(ins), refused, len(qs),
            ", ".join("%s=%d" % kv for kv in sorted(kinds.items()))))
    print("total: %d scenarios, %d inserts, %d queries" % (len(doc["scenarios"]), total_i, total_q))
    print("error kinds: %s" % ", ".join("%s=%d" % kv for kv in sorted(kinds_all.items())))
    if "other" in kinds_all:
        print("WARNING: some errors could not be classified")


if __name__ == "__main__":
    main()
