"""frame_audit.Recorder: a Python program's lookups recorded into the .rrd the Rust recorder
writes, read back by `frame-audit inspect` and verified by the Rerun CLI."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

import frame_audit
from frame_audit import FrameTree, Transform

pytestmark = pytest.mark.skipif(
    not frame_audit.HAS_RECORDER, reason="built without the package's rerun feature"
)

REPO = Path(__file__).resolve().parents[2]


def _rerun_cli():
    """The official Rerun CLI, found as the Rust tests find it: FRAME_AUDIT_RERUN_CLI, else
    the project's shared copy beside the repository, else one on PATH."""
    candidates = [os.environ.get("FRAME_AUDIT_RERUN_CLI"), REPO.parent / "shared" / "tools" / "rerun",
                  "/work/shared/tools/rerun", shutil.which("rerun")]
    return next((str(c) for c in candidates if c and Path(c).is_file()), None)


RERUN = _rerun_cli()


def record_a_program(path: Path, evidence: Path) -> None:
    tree = FrameTree()
    with frame_audit.Recorder.to_file(path, evidence_json=evidence) as recorder:
        tree.attach(recorder)
        tree.set_static_transform(Transform("map", "odom", translation=[2.0, 1.0, 0.0], quat_xyzw=[0, 0, 0, 1]))
        for stamp_s, x in [(1.0, 0.0), (1.5, 0.5), (2.0, 1.0)]:
            tree.set_transform(Transform("odom", "base_link", translation=[x, 0, 0], quat_xyzw=[0, 0, 0, 1], stamp=stamp_s))
        # A camera mount typed in millimetres, declared as metres: the recording shows it.
        tree.set_static_transform(Transform("base_link", "camera_link", translation=[120.0, 0.0, 310.0], quat_xyzw=[0, 0, 0, 1]))
        for at in (1.2, 1.7, 2.0):
            tree.lookup("map", "camera_link", at)
        with pytest.raises(frame_audit.TreeError):
            tree.lookup("map", "camera_link", 9.0)
        tree.detach()
        tree.lookup("map", "odom")  # after detach: not recorded


def test_lookups_are_recorded_and_read_back(cli, tmp_path):
    rrd = tmp_path / "program.rrd"
    evidence = tmp_path / "evidence.json"
    record_a_program(rrd, evidence)
    assert rrd.stat().st_size > 0
    code, summary = cli("inspect", str(rrd), "--json")
    assert code == 1, "the millimetre mount is a warning or an error"
    text = json.dumps(summary)
    assert "camera_link" in text and "base_link" in text
    assert "unit_plausibility" in text
    record = json.loads(evidence.read_text())
    # Three answered lookups and the failed one; the one after detach is not there.
    assert len(record["lookups"]) == 4


def test_the_rerun_cli_verifies_the_recording(tmp_path):
    if not RERUN:
        pytest.skip("the Rerun CLI is not installed: set FRAME_AUDIT_RERUN_CLI")
    rerun = RERUN
    rrd = tmp_path / "program.rrd"
    record_a_program(rrd, tmp_path / "evidence.json")
    done = subprocess.run([rerun, "rrd", "verify", str(rrd)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr + done.stdout


def test_a_recorder_that_cannot_open_raises(tmp_path):
    with pytest.raises(frame_audit.RecordError) as raised:
        frame_audit.Recorder.to_file(tmp_path / "no_such_dir" / "x.rrd")
    assert raised.value.kind == "open"
