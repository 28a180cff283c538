"""Keyword arguments shared by the functions that judge transforms: the tolerances."""

from __future__ import annotations

import json
import os
from typing import Any, Dict, Iterable, List, Mapping, Optional, Tuple, Union

PathLike = Union[str, "os.PathLike[str]"]
Tolerances = Union[None, PathLike, Mapping[str, Any]]


def names(value: Union[None, str, Iterable[str]], name: str) -> List[str]:
    """A list of names; one str is a list of one."""
    if value is None:
        return []
    if isinstance(value, str):
        return [value]
    result = list(value)
    for item in result:
        if not isinstance(item, str):
            raise TypeError(f"{name}: expected names (str), got {type(item).__name__}")
    return result


def tolerance_kwargs(
    tolerances: Tolerances,
    robot_extent_m: Optional[float],
    world_frames: Union[None, str, Iterable[str]],
) -> Dict[str, Any]:
    """The native functions' `judged` argument: a file path or a dict of fields (as
    JSON), then the two flags, which win over both."""
    tolerances_file: Optional[str] = None
    tolerances_json: Optional[str] = None
    if isinstance(tolerances, Mapping):
        tolerances_json = json.dumps(dict(tolerances))
    elif tolerances is not None:
        tolerances_file = os.fspath(tolerances)
    return {
        "robot_extent_m": None if robot_extent_m is None else float(robot_extent_m),
        "world_frames": names(world_frames, "world_frames"),
        "tolerances_file": tolerances_file,
        "tolerances_json": tolerances_json,
    }


def pair(value: Any, name: str) -> Tuple[str, str]:
    """Two frame names, `(source, target)`."""
    frames = tuple(value)
    if len(frames) != 2 or not all(isinstance(c, str) for c in frames):
        raise TypeError(f"{name}: expected (source, target), two frame names")
    return frames  # type: ignore[return-value]
