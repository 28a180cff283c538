"""Shared fixtures: the repository's test data and the frame-audit CLI to compare with."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "tests" / "data"
BAGS = DATA / "bags"


def _cli_path() -> Path | None:
    """The CLI: $FRAME_AUDIT_CLI, else the debug binary of $CARGO_TARGET_DIR or target/."""
    given = os.environ.get("FRAME_AUDIT_CLI")
    if given:
        # Absolute: the tests run the CLI from other working directories.
        return Path(given).resolve()
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target")).resolve()
    candidate = target / "debug" / "frame-audit"
    if candidate.exists():
        return candidate
    found = shutil.which("frame-audit")
    return Path(found) if found else None


@pytest.fixture(scope="session")
def cli():
    """Runs the CLI with arguments and returns (exit code, parsed --json stdout)."""
    path = _cli_path()
    if path is None or not path.exists():
        pytest.skip("the frame-audit CLI is not built: set FRAME_AUDIT_CLI or build it with cargo")

    def run(*args: str):
        done = subprocess.run(
            [str(path), *args], capture_output=True, text=True, timeout=300, check=False
        )
        assert done.stdout, f"no output from frame-audit {' '.join(args)}: {done.stderr}"
        return done.returncode, json.loads(done.stdout)

    return run
