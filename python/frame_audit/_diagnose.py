"""Diagnosis from known points: which edge and which mistake explain where a point landed."""

from __future__ import annotations

import json
from typing import Any, Dict, Iterable, Optional, Sequence, Tuple, Union

from . import _native
from ._native import FrameTree

Point = Union[
    Tuple[Sequence[float], Sequence[float]],
    Tuple[Sequence[float], Sequence[float], Optional[Sequence[float]]],
]


def diagnose(
    tree: FrameTree,
    target: str,
    source: str,
    points: Iterable[Point],
    at: Union[None, int, float] = None,
    *,
    tolerance_m: float = 0.02,
    max_hypotheses: int = 5,
) -> Dict[str, Any]:
    """Names the edge of ``target_from_source`` and the mistake (a swapped direction,
    millimetres read as metres, a quaternion in the wrong order...) that best explain
    where known points landed.

    ``points``: ``(source_m, expected_m)`` pairs, or ``(source_m, expected_m, observed_m)``
    triples, each a 3-vector in metres: the point in ``source``, where it really is in
    ``target``, and where the failing program put it. ``at``: ``None`` for the latest common
    time, an int for nanoseconds, a float for seconds.

    Returns the library's diagnosis as a **dict** (``docs/diagnosis.md``): ``explained``,
    ``hypotheses`` (best first, each with ``mistake``, ``edge``, ``residual_after_m``...),
    the chain and the points used. Raises :class:`frame_audit.DiagnoseError` (bad points or
    tolerance) or :class:`frame_audit.TreeError` (unknown frame, no path).
    """
    triples = []
    for point in points:
        point = tuple(point)
        if len(point) == 2:
            triples.append((point[0], point[1], None))
        elif len(point) == 3:
            triples.append((point[0], point[1], point[2]))
        else:
            raise TypeError("a known point is (source_m, expected_m[, observed_m])")
    text = _native.diagnose_json(
        tree,
        target,
        source,
        triples,
        at,
        tolerance_m=float(tolerance_m),
        max_hypotheses=int(max_hypotheses),
    )
    return json.loads(text)
