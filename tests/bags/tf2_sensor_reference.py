#!/usr/bin/python3
"""The expected sensor audit of the sensor bags, decided by ROS tf2's BufferCore.

Run from the repository root with the *system* interpreter (Debian's ROS tf2 0.7.6:
`apt-get install -y python3-tf2`), after tests/bags/make_sensor_bags.py:

    /usr/bin/python3 tests/bags/tf2_sensor_reference.py [--verify] [--table]

It writes tests/data/bags/sensors/expected.json in the format of the sensor spec (the
`"sensors"` entries of `frame-audit bag FILE --json`). The system interpreter cannot import
`rosbags` or `mcap`, so the bags are read from the dumps make_sensor_bags.py wrote by
reading each bag file back (tests/data/bags/sensors/dumps/<file name>.json.gz: the `/tf` and
`/tf_static` transforms and every sensor message's header, in log-time order, ties in file
order).

For each sensor message (frame F, header stamp S, log time L) and target T, tf2 decides
everything: one BufferCore (cache C) is fed the transform messages in log order, each with
setTransform(t, "bag", is_static); after the transforms logged up to X are in it, every
message logged at or before X that is not yet ready is asked lookup_transform_core(T, F, S).
The first X >= L at which that succeeds is the ready time R (wait R - L). A message without
R by L + W gets the reason of the exception tf2 raised with the transforms logged up to
L + W; it is used when the message never becomes ready. The default target is the root of
F's tree (F without one leading '/') in the tree of the whole bag (each child's parent in
its last sample); F in no transform at all has target null and is never ready
(unknown_frame) without asking tf2. The output is deterministic (no randomness, integer ns).
--verify also checks every answer against BufferCores built from scratch for each state;
--table prints the totals per run as the Markdown table of the README.
"""

import bisect
import ctypes
import gzip
import json
import os
import re
import sys
import tempfile
import time

import rospy
import tf2_py as tf2
from geometry_msgs.msg import TransformStamped

GENERATOR = "tests/bags/tf2_sensor_reference.py"
TF2_PACKAGE_XML = "/usr/share/tf2/package.xml"
EXPECTED_TF2_VERSION = "0.7.6"
NS = 1_000_000_000
MS = 1_000_000

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
SENSORS = os.path.join(REPO, "tests", "data", "bags", "sensors")
OUT_PATH = os.path.join(SENSORS, "expected.json")

# (bag file, --wait MS, --cache SECONDS, --target-frame list). Every bag with the defaults,
# some again with other options.
DEFAULT = (0, 10, [])
RUNS = [
    ("clean.mcap",) + DEFAULT,
    ("clean.mcap", 0, 10, ["odom"]),
    ("clean.db3",) + DEFAULT,
    ("camera_ahead.mcap",) + DEFAULT,
    ("camera_ahead.mcap", 50, 10, []),
    ("camera_ahead.mcap", 20, 10, []),
    ("camera_ahead.db3",) + DEFAULT,
    ("lidar_jump.mcap",) + DEFAULT,
    ("lidar_jump.mcap", 50, 2, ["odom"]),
    ("stale.mcap",) + DEFAULT,
    ("stale.mcap", 0, 1, []),
    ("stale.mcap", 0, 1.5, []),
    ("startup.mcap",) + DEFAULT,
    ("startup.mcap", 50, 10, []),
    ("localization_lag.mcap",) + DEFAULT,
    ("localization_lag.mcap", 0, 10, ["odom"]),
    ("localization_lag.mcap", 300, 10, []),
    ("unknown_frames.mcap",) + DEFAULT,
    ("unknown_frames.mcap", 0, 10, ["map"]),
    ("two_trees.mcap",) + DEFAULT,
    ("two_trees.mcap", 0, 10, ["map"]),
    ("two_trees.mcap", 0, 10, ["map", "arm_base_link"]),
    ("header_mistakes.mcap",) + DEFAULT,
    ("header_mistakes.mcap", 0, 10, ["map"]),
    ("single_sample.mcap",) + DEFAULT,
]

REASONS = ("unknown_frame", "no_path", "extrapolation_past", "extrapolation_future", "no_data")


def installed_tf2_version():
    try:
        with open(TF2_PACKAGE_XML, encoding="utf-8") as f:
            text = f.read()
        return text.split("<version>", 1)[1].split("</version>", 1)[0].strip()
    except (OSError, IndexError):
        return "unknown"


def rt(ns):
    return rospy.Time(ns // NS, ns % NS)


def number(x):
    """50 -> 50, 0.5 -> 0.5: how an option is spelled in a key and in the file."""
    return int(x) if float(x).is_integer() else float(x)


def run_key(name, wait_ms, cache_s, targets):
    if (wait_ms, cache_s, targets) == DEFAULT:
        return name
    key = f"{name}?wait_ms={number(wait_ms)}&cache_s={number(cache_s)}"
    return key + "".join(f"&target={t}" for t in targets)


# ---------------------------------------------------------------------------
# What tf2 prints on file descriptor 2 (console_bridge, from C++) while fed.
# ---------------------------------------------------------------------------

_libc = ctypes.CDLL(None)


class Fd2Capture:
    def __init__(self):
        self._tmp = tempfile.TemporaryFile(mode="w+b")
        self._saved = None

    def __enter__(self):
        sys.stderr.flush()
        _libc.fflush(None)
        self._tmp.seek(0)
        self._tmp.truncate()
        self._saved = os.dup(2)
        os.dup2(self._tmp.fileno(), 2)
        return self

    def __exit__(self, *exc):
        sys.stderr.flush()
        _libc.fflush(None)
        os.dup2(self._saved, 2)
        os.close(self._saved)
        self._tmp.seek(0)
        self.text = self._tmp.read().decode("utf-8", "replace").strip()
        return False


# ---------------------------------------------------------------------------
# The bag, as make_sensor_bags.py read it back.
# ---------------------------------------------------------------------------

def load(name):
    with gzip.open(os.path.join(SENSORS, "dumps", name + ".json.gz"), "rt", encoding="utf-8") as f:
        data = json.load(f)
    tfs, sensors = [], []
    for row in data["messages"]:  # already in log order, ties in file order
        if "transforms" in row:
            tfs.append((row["log_ns"], row["topic"] == "/tf_static", row["transforms"]))
        else:
            sensors.append((row["log_ns"], row["topic"], row["type"], row["frame_id"], row["stamp_ns"]))
    return tfs, sensors


def tree_roots(tfs):
    """Frame -> root of its tree in the tree of the whole bag (last sample's parent)."""
    parent = {}
    frames = set()
    for _, _, transforms in tfs:
        for p, c, _, _, _ in transforms:
            parent[c] = p
            frames.update((p, c))

    def root(f):
        seen = set()
        while f in parent and f not in seen:
            seen.add(f)
            f = parent[f]
        return f

    return {f: root(f) for f in frames}


def stamped(parent, child, stamp_ns, xyz, xyzw):
    m = TransformStamped()
    m.header.frame_id = parent
    m.child_frame_id = child
    m.header.stamp = rt(stamp_ns)
    m.transform.translation.x, m.transform.translation.y, m.transform.translation.z = xyz
    r = m.transform.rotation
    r.x, r.y, r.z, r.w = xyzw
    return m


def template(text):
    """An exception text without its frame names and numbers: one sample per template."""
    return re.sub(r"\"[^\"]*\"|\[[^\]]*\]|'[^']*'|[0-9][0-9.]*", "_", text)


def reason_of(e):
    name = type(e).__name__
    text = str(e)
    if name in ("LookupException", "InvalidArgumentException"):
        return "unknown_frame"
    if name == "ConnectivityException":
        return "no_path"
    if name == "ExtrapolationException":
        if "into the past" in text:
            return "extrapolation_past"
        if "into the future" in text:
            return "extrapolation_future"
        return "no_data"
    raise RuntimeError(f"tf2 raised {name} ({text}): not in the spec's mapping")


VERIFY = "--verify" in sys.argv[1:]
VERIFIED = []
SAMPLES = {}  # (exception class, reason) -> (bag key, target, frame, stamp, text): one of each
TF2_PRINTED = []


def replay(key, tfs, queries, cache_ns, wait_ns):
    """queries: [(L, S, F, T)] with T not None. Returns [(R or None, reason or None)]."""
    buf = tf2.BufferCore(rospy.Duration(cache_ns // NS, cache_ns % NS))
    n = len(queries)
    ready = [None] * n
    reason = [None] * n
    by_arrival = sorted(range(n), key=lambda i: queries[i][0])
    by_deadline = sorted(range(n), key=lambda i: queries[i][0] + wait_ns)
    times = sorted({t[0] for t in tfs} | {q[0] for q in queries} | {q[0] + wait_ns for q in queries})
    fed = arrived = judged = 0
    pending = []

    def attempt(i):
        _, s, f, t = queries[i]
        try:
            buf.lookup_transform_core(t, f, rt(s))
            return None
        except tf2.TransformException as e:
            return e

    for x in times:
        changed = False
        with Fd2Capture() as cap:
            while fed < len(tfs) and tfs[fed][0] <= x:
                _, static, transforms = tfs[fed]
                for p, c, s, xyz, xyzw in transforms:
                    m = stamped(p, c, s, xyz, xyzw)
                    if static:
                        buf.set_transform_static(m, "bag")
                    else:
                        buf.set_transform(m, "bag")
                fed += 1
                changed = True
        if cap.text:
            TF2_PRINTED.append((key, x, cap.text))
        fresh = []
        while arrived < n and queries[by_arrival[arrived]][0] <= x:
            fresh.append(by_arrival[arrived])
            arrived += 1
        # The buffer changes only when fed: older pending messages need asking again then.
        to_check, still = (pending + fresh, []) if changed else (fresh, list(pending))
        errors = {}
        for i in to_check:
            e = attempt(i)
            if e is None:
                ready[i] = x
            else:
                errors[i] = e
                still.append(i)
        pending = sorted(still)
        while judged < n and queries[by_deadline[judged]][0] + wait_ns <= x:
            i = by_deadline[judged]
            judged += 1
            if ready[i] is not None:
                continue
            e = errors.get(i) or attempt(i)
            r = reason_of(e)
            reason[i] = r
            l, s, f, t = queries[i]
            SAMPLES.setdefault((type(e).__name__, r, template(str(e))), (key, t, f, s, str(e)))
    return list(zip(ready, reason))


def verify(key, tfs, queries, answers, cache_ns, wait_ns):
    """Check replay() against fresh BufferCores, one built from scratch per buffer state (the
    transforms logged up to a time): a ready message fails at its log time and at the
    candidate before R and succeeds at R; a never message fails at its log time and at the end
    of the bag, with the reason replay() gave at L + wait."""
    logs = [t[0] for t in tfs]
    built = {}

    def state(upto_ns):
        k = bisect.bisect_right(logs, upto_ns)
        if k not in built:
            buf = tf2.BufferCore(rospy.Duration(cache_ns // NS, cache_ns % NS))
            with Fd2Capture():
                for _, static, transforms in tfs[:k]:
                    for p, c, s, xyz, xyzw in transforms:
                        m = stamped(p, c, s, xyz, xyzw)
                        (buf.set_transform_static if static else buf.set_transform)(m, "bag")
            built[k] = buf
        return built[k]

    def error(upto_ns, q):
        try:
            state(upto_ns).lookup_transform_core(q[3], q[2], rt(q[1]))
            return None
        except tf2.TransformException as e:
            return e

    for q, (r, why) in zip(queries, answers):
        l = q[0]
        if r is None:
            e_wait, e_end = error(l + wait_ns, q), error(logs[-1] if logs else l, q)
            ok = (error(l, q) is not None and e_wait is not None and e_end is not None
                  and reason_of(e_wait) == why)
        else:
            earlier = [x for x in logs if l <= x < r]
            ok = error(r, q) is None and (r == l or (
                error(l, q) is not None and error(max(earlier, default=l), q) is not None))
        if not ok:
            raise RuntimeError(f"{key}: fresh buffers disagree on {q} -> {(r, why)}")
    return len(queries)


def nearest_rank(sorted_values, p):
    n = len(sorted_values)
    return sorted_values[(p * n + 99) // 100 - 1]


def audit(name, wait_ms, cache_s, targets):
    key = run_key(name, wait_ms, cache_s, targets)
    tfs, sensors = load(name)
    wait_ns = round(wait_ms * MS)
    cache_ns = round(cache_s * NS)
    roots = tree_roots(tfs)
    # (message index, target) pairs; target None: unknown frame, never asked.
    pairs = []
    for i, (_, _, _, f, _) in enumerate(sensors):
        if targets:
            pairs.extend((i, t) for t in targets)
        else:
            pairs.append((i, roots.get(f[1:] if f.startswith("/") else f)))
    asked = [(i, t) for i, t in pairs if t is not None]
    answers = replay(key, tfs, [(sensors[i][0], sensors[i][4], sensors[i][3], t) for i, t in asked],
                     cache_ns, wait_ns)
    outcome = dict(zip(asked, answers))
    if VERIFY:
        VERIFIED.append(verify(key, tfs, [(sensors[i][0], sensors[i][4], sensors[i][3], t)
                                          for i, t in asked], answers, cache_ns, wait_ns))
    groups = {}
    for i, t in pairs:
        l, topic, msgtype, f, _ = sensors[i]
        r, why = outcome.get((i, t), (None, "unknown_frame"))
        g = groups.setdefault((topic, t), {"type": msgtype, "frames": set(), "messages": 0,
                                           "ready": 0, "late": 0, "never": {}, "waits": [],
                                           "failures": []})
        if g["type"] != msgtype:
            raise RuntimeError(f"{name}: {topic} has two types")
        g["frames"].add(f)
        g["messages"] += 1
        if r is None:
            g["never"][why] = g["never"].get(why, 0) + 1
            g["failures"].append(l)
        else:
            g["waits"].append(r - l)
            if r - l <= wait_ns:
                g["ready"] += 1
            else:
                g["late"] += 1
                g["failures"].append(l)
    entries = []
    for (topic, t) in sorted(groups, key=lambda k: (k[0], k[1] is None, k[1] or "")):
        g = groups[(topic, t)]
        waits = sorted(g["waits"])
        wait_stats = None
        if waits:
            wait_stats = {"p50": nearest_rank(waits, 50) / 1e6, "p99": nearest_rank(waits, 99) / 1e6,
                          "max": waits[-1] / 1e6}
        entries.append({
            "topic": topic, "type": g["type"], "frame_ids": sorted(g["frames"]), "target": t,
            "messages": g["messages"], "ready": g["ready"], "late": g["late"],
            "never": {r: g["never"][r] for r in sorted(g["never"])},
            "wait_ms": wait_stats,
            "suggested_wait_ms": waits[-1] / 1e6 if waits else 0.0,
            "first_failure_log_time_ns": min(g["failures"]) if g["failures"] else None,
            "last_failure_log_time_ns": max(g["failures"]) if g["failures"] else None,
        })
    return key, {"wait_ms": number(wait_ms), "cache_s": number(cache_s),
                 "target_frames": list(targets), "sensors": entries}


def check(key, run):
    for e in run["sensors"]:
        if e["messages"] != e["ready"] + e["late"] + sum(e["never"].values()):
            raise RuntimeError(f"{key} {e['topic']}: counts do not add up")
        if set(e["never"]) - set(REASONS):
            raise RuntimeError(f"{key} {e['topic']}: unknown reason")


def main():
    started = time.monotonic()
    version = installed_tf2_version()
    if version != EXPECTED_TF2_VERSION:
        print(f"warning: tf2 {version} installed; the committed file was made with "
              f"{EXPECTED_TF2_VERSION}", file=sys.stderr)
    bags = {}
    for name, wait_ms, cache_s, targets in RUNS:
        key, run = audit(name, wait_ms, cache_s, targets)
        check(key, run)
        bags[key] = run
    # What the set must show.
    for key in ("clean.mcap", "clean.db3", "clean.mcap?wait_ms=0&cache_s=10&target=odom"):
        for e in bags[key]["sensors"]:
            if e["ready"] != e["messages"]:
                raise RuntimeError(f"{key} {e['topic']}: not all ready")
    seen = {r for run in bags.values() for e in run["sensors"] for r in e["never"]}
    missing = set(REASONS) - seen
    if missing:
        raise RuntimeError(f"no bag shows {sorted(missing)}")
    out = {"generator": GENERATOR, "tf2_version": version, "bags": bags}
    with open(OUT_PATH, "w", encoding="utf-8") as f:
        json.dump(out, f, indent=1)
        f.write("\n")

    for key, run in bags.items():
        print(key)
        for e in run["sensors"]:
            never = ", ".join(f"{r} {c}" for r, c in e["never"].items()) or "-"
            w = e["wait_ms"]
            waits = f"p50 {w['p50']:.3f} p99 {w['p99']:.3f} max {w['max']:.3f} ms" if w else "no wait"
            print(f"  {e['topic']:28} -> {str(e['target']):14} {e['messages']:4} msgs: "
                  f"ready {e['ready']:4} late {e['late']:4} never {never}; {waits}")
    if "--table" in sys.argv[1:]:
        print("| run (key of `expected.json`) | messages | ready | late | never |")
        print("|---|---|---|---|---|")
        for key, run in bags.items():
            tot = {f: sum(e[f] for e in run["sensors"]) for f in ("messages", "ready", "late")}
            never = {}
            for e in run["sensors"]:
                for r, c in e["never"].items():
                    never[r] = never.get(r, 0) + c
            text = ", ".join(f"{r} {c}" for r, c in sorted(never.items())) or "-"
            print(f"| `{key}` | {tot['messages']} | {tot['ready']} | {tot['late']} | {text} |")
    print("tf2 exception texts (one per kind of text):")
    for (cls, reason, _), (key, t, f, s, text) in sorted(SAMPLES.items(), key=lambda kv: kv[0]):
        print(f"  {reason} <- {cls} [{key}: target {t}, frame {f}, stamp {s}]:\n    {text}")
    for key, x, text in TF2_PRINTED[:5]:
        print(f"tf2 printed while fed ({key}, log {x}): {text}")
    if VERIFY:
        print(f"--verify: fresh BufferCores agree on all {sum(VERIFIED)} (message, target) pairs")
    print(f"wrote {os.path.relpath(OUT_PATH, REPO)} ({len(bags)} runs) in "
          f"{time.monotonic() - started:.1f} s")


if __name__ == "__main__":
    main()
