"""Robot descriptions: tree files (YAML, JSON; ``docs/tree-file-format.md``) and URDF."""

from __future__ import annotations

import os
from typing import Mapping, Optional

from . import _native
from ._native import FrameTree
from ._options import PathLike

__all__ = ["read"]


def read(
    path: PathLike,
    *,
    format: Optional[str] = None,
    joints: Optional[Mapping[str, float]] = None,
) -> FrameTree:
    """The :class:`frame_audit.FrameTree` a tree file or a URDF describes, as the CLI reads
    ``--tree``. The format comes from the extension (``.yaml``, ``.yml``, ``.json``,
    ``.urdf``) unless ``format`` names it. A URDF's movable joints take ``joints`` (radians
    for revolute, metres for prismatic, by joint name), zero otherwise.

    Raises :class:`frame_audit.SpecError` naming the file (``e.path``) and, where known, the
    line and column (``e.line``, ``e.column``).
    """
    values = {str(k): float(v) for k, v in (joints or {}).items()}
    return _native.spec_read(os.fspath(path), format=format, joints=values)
