"""Writes other_program.rrd: a Rerun recording made by another program (the Python
rerun-sdk, not frame-audit), for `frame-audit inspect` to name as not its own.

    python3 -m venv /work/venvs/rerun && /work/venvs/rerun/bin/pip install rerun-sdk==0.36.3
    /work/venvs/rerun/bin/python tests/data/rrd/make_other_program.py
"""

from pathlib import Path

import rerun as rr

out = Path(__file__).with_name("other_program.rrd")
rec = rr.RecordingStream("some_python_app", recording_id="frame-audit-test-data")
rec.save(str(out))
for k in range(3):
    rec.set_time("frame", sequence=k)
    rec.log("points", rr.Points3D([[k, 0.0, 0.0], [0.0, k, 1.0]]))
    rec.log("log", rr.TextLog(f"step {k}"))
rec.flush()
print(f"{out}: {out.stat().st_size} bytes, rerun-sdk {rr.__version__}")
