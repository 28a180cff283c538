"""The library's checks of transforms and chains.

Every function returns the findings as a list of **dicts**, the library's JSON for a
finding (``docs/json.md``), most relevant first as the library orders them:

``check`` (the check's snake_case name, e.g. ``"determinant"``), ``severity``
(``"info"``, ``"warn"`` or ``"error"``), ``subject`` (the edge: ``into``, ``from``, ``unit``,
``stamp``, ``is_static``, ``authority``), ``hop`` (the edge's index in a chain, or None),
``stamp`` (int nanoseconds), ``measured`` and ``threshold`` (in the unit the message
states), ``message`` (what happened and what to do) and ``hint`` (extra typed data, or None).

A correct transform gets an empty list.
"""

from __future__ import annotations

import json
from typing import Any, Dict, Iterable, List, Optional, Sequence, Union

from . import _native
from ._native import Transform
from ._options import Tolerances, tolerance_kwargs

__all__ = ["audit_transform", "audit_chain"]

Finding = Dict[str, Any]


def audit_transform(
    transform: Transform,
    *,
    tolerances: Tolerances = None,
    robot_extent_m: Optional[float] = None,
    world_frames: Union[None, str, Iterable[str]] = None,
) -> List[Finding]:
    """Every check of one transform: finite values, quaternion norm, determinant (+1),
    orthonormality, the inverse round trip, distance preservation, unit plausibility and
    the optical convention (REP 103) when a frame is named as optical.

    ``tolerances``: a tolerances file or a dict of the fields to change (e.g.
    ``{"determinant": 1e-6}``); ``robot_extent_m`` and ``world_frames`` as the CLI's
    ``--robot-extent`` and ``--world-frame``.
    """
    text = _native.audit_transform_json(
        transform, judged=tolerance_kwargs(tolerances, robot_extent_m, world_frames)
    )
    return json.loads(text)


def audit_chain(
    chain: Sequence[Transform],
    query: Union[None, int, float] = None,
    *,
    tolerances: Tolerances = None,
    robot_extent_m: Optional[float] = None,
    world_frames: Union[None, str, Iterable[str]] = None,
) -> List[Finding]:
    """Every check of a chain given in composition order (``chain[0] @ chain[1] @ ...``):
    each edge's checks (``hop`` set to its index), mixed units, and, with ``query`` (a time:
    int nanoseconds or float seconds), the stamps' age, future and skew against it.

    Raises :class:`frame_audit.TransformError` (``kind == "frame_mismatch"``) when the
    chain's frames do not meet.
    """
    text = _native.audit_chain_json(
        list(chain), query, judged=tolerance_kwargs(tolerances, robot_extent_m, world_frames)
    )
    return json.loads(text)
