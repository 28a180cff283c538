"""The walkthrough example runs to the end and says what it shows."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "walkthrough.py"


def test_walkthrough_runs(tmp_path):
    done = subprocess.run(
        [sys.executable, str(EXAMPLE), str(tmp_path)], capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr
    out = done.stdout
    assert "forward in body frame: [1.0, 0.0, 0.0]" in out
    assert "optical_convention" in out
    assert "mistake: translation_mm_as_m" in out
    assert "stamp_age" in out
    assert "fleet: " in out and " 2 unreadable" in out
