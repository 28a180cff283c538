# %% [markdown]
# # frame-audit from Python: a walkthrough
#
# A notebook-style tour (run it as a script, or cell by cell in an editor that knows `# %%`):
# the checklist's checks on one transform, a tree with time, a chain audit, the diagnosis
# of a wrong mount from one known point, a robot's URDF, a bag audit and a recording.
#
#     python python/examples/walkthrough.py [OUT_DIR]

# %%
import sys
import tempfile
from pathlib import Path

import numpy as np

import frame_audit
from frame_audit import FrameTree, Transform, bag, check, diagnose, spec

REPO = Path(__file__).resolve().parents[2]
OUT = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp(prefix="frame-audit-"))

# %% [markdown]
# ## 1. One transform, the checklist's invariants
# The optical-to-body rotation of REP 103: columns are the optical axes in body coordinates.

# %%
body_from_optical = np.eye(4)
body_from_optical[:3, :3] = [[0, 0, 1], [-1, 0, 0], [0, -1, 0]]
camera = Transform("camera_link", "camera_optical_frame", body_from_optical)
print("forward in body frame:", camera.apply([0, 0, 1]).round(3).tolist())
print("det:", round(float(np.linalg.det(camera.matrix()[:3, :3])), 6))
print("findings:", check.audit_transform(camera))  # [] : a correct edge gets no finding

# The same edge stored as the identity (the optical array read as body axes):
for finding in check.audit_transform(Transform("camera_link", "camera_optical_frame")):
    print(f"[{finding['severity']}] {finding['check']}: {finding['message']}")

# %% [markdown]
# ## 2. A tree with time: tf2's semantics from numpy

# %%
tree = FrameTree()
tree.set_static_transform(Transform("map", "odom", translation=[2.0, 1.0, 0.0], quat_xyzw=[0, 0, 0, 1]))
for stamp_s, x in [(1.0, 0.0), (2.0, 2.0)]:
    tree.set_transform(Transform("odom", "base_link", translation=[x, 0, 0], quat_xyzw=[0, 0, 0, 1], stamp=stamp_s))
tree.set_static_transform(
    Transform("base_link", "camera_link", translation=[120.75, 0.0, 310.0], quat_xyzw=[0, 0, 0, 1], unit="mm")
)
tree.set_static_transform(camera)
map_from_optical = tree.lookup("map", "camera_optical_frame", 1.5)  # float: seconds
print(map_from_optical)
track = tree.lookup_at_times("map", "base_link", np.linspace(1.0, 2.0, 5))  # (5, 4, 4)
print("base_link x in map:", track[:, 0, 3].tolist())
try:
    tree.lookup("map", "base_link", 3_000_000_000)  # int: nanoseconds, past the buffer
except frame_audit.TreeError as e:
    print(f"{e.kind} on {e.parent} -> {e.child}: {e}")

# %% [markdown]
# ## 3. A chain, audited as the program composes it

# %%
chain = [tree.lookup("map", "base_link", 1.5), tree.lookup("base_link", "camera_link")]
print("chain findings:", check.audit_chain(chain, query=1.5))  # consistent: []
# The same chain asked about a time 5 s later: both edges are stale for that query.
for finding in check.audit_chain(chain, query=6.5):
    print(f"[{finding['severity']}] {finding['check']} (hop {finding['hop']}): {finding['message'][:90]}...")

# %% [markdown]
# ## 4. Diagnosis: a lidar mount typed in millimetres, declared as metres

# %%
wrong = FrameTree()
wrong.set_static_transform(Transform("base_link", "lidar", translation=[250.0, 0.0, 400.0], quat_xyzw=[0, 0, 0, 1]))
found = diagnose(wrong, "base_link", "lidar", [([2.0, 1.0, 0.0], [2.25, 1.0, 0.4])], at=0)
best = found["hypotheses"][0]
print("explained:", found["explained"], "| mistake:", best["mistake"], "| residual after:", best["residual_after_m"])

# %% [markdown]
# ## 5. A real robot's URDF: every link against its root, no warning

# %%
panda = spec.read(REPO / "tests/data/urdf/real/panda.urdf")
hand = panda.lookup("panda_link0", "panda_hand")
print("panda_hand in panda_link0:", hand.translation_m().round(4).tolist())
print("findings:", check.audit_transform(hand))

# %% [markdown]
# ## 6. A bag, as `frame-audit bag --json`, and a fleet of them

# %%
report = bag.audit(REPO / "tests/data/bags/fault_cycle.mcap")
for finding in report["findings"]:
    print(f"[{finding['severity']}] {finding['check']} x{finding['count']}: {finding['message'][:90]}...")
results = []
for path in bag.expand_paths(REPO / "tests/data/bags"):
    try:
        results.append((path, bag.audit(path)))
    except frame_audit.BagError as error:
        results.append((path, error))
fleet = bag.fleet_report(results)
print(f"fleet: {len(fleet['bags'])} bags read, {len(fleet['errors'])} unreadable, {len(fleet['findings'])} findings")

# %% [markdown]
# ## 7. A recording of this program's lookups (open it with `rerun`)

# %%
if frame_audit.HAS_RECORDER:
    rrd = OUT / "walkthrough.rrd"
    with frame_audit.Recorder.to_file(rrd) as recorder:
        tree.attach(recorder)
        for at in np.linspace(1.0, 2.0, 11):
            tree.lookup("map", "camera_optical_frame", float(at))
        tree.detach()
    print("recording:", rrd, "- read it back with `frame-audit inspect", rrd, "`")
