"""ROS 2 bag audits: one bag as the CLI's ``frame-audit bag PATH --json``, the bags a path
stands for, and the combined report of many bags (``frame-audit bag DIR --json``).

Every function returns plain Python objects (dicts, lists, str, int, float, None) parsed
from the JSON the Rust library writes, so they equal the CLI's JSON field for field.
"""

from __future__ import annotations

import json
import os
from typing import Any, Dict, Iterable, List, Mapping, Optional, Tuple, Union

from . import _native
from ._options import PathLike, Tolerances, names as _names, pair, tolerance_kwargs

__all__ = ["audit", "expand_paths", "fleet_report"]

def audit(
    path: PathLike,
    *,
    topics: Union[None, str, Iterable[str]] = None,
    target_frames: Union[None, str, Iterable[str]] = None,
    cache_s: Optional[float] = None,
    wait_ms: Optional[float] = None,
    sensor_topics: Union[None, str, Iterable[str]] = None,
    chain: Optional[Tuple[str, str]] = None,
    robot_extent_m: Optional[float] = None,
    world_frames: Union[None, str, Iterable[str]] = None,
    tolerances: Tolerances = None,
) -> Dict[str, Any]:
    """Audit one bag (an ``.mcap`` or ``.db3`` file, or a rosbag2 directory).

    Returns exactly what ``frame-audit bag PATH --json`` prints, as Python objects: the keys
    ``bag``, ``edges``, ``sensors``, ``findings`` (and ``chain`` when ``chain=`` is given).
    The keyword arguments are the CLI's flags: ``topics`` (``--topic``), ``target_frames``
    (``--target-frame``), ``cache_s`` (``--cache``, seconds), ``wait_ms`` (``--wait``,
    milliseconds), ``sensor_topics`` (``--sensor-topic``), ``chain=(source, target)``
    (``--chain``), ``robot_extent_m`` (``--robot-extent``, metres), ``world_frames``
    (``--world-frame``) and ``tolerances`` (``--tolerances FILE``: a file path, or a dict of
    the fields to change, e.g. ``{"max_age_ns": 50_000_000}``).

    An unknown keyword raises ``TypeError``; a bag that cannot be read raises
    :class:`frame_audit.BagError` (``e.path``, ``e.kind``, the library's message). The GIL is
    released while the bag is read, so threads audit bags in parallel.
    """
    if chain is not None:
        chain = pair(chain, "chain")
    text = _native.bag_audit_json(
        os.fspath(path),
        topics=_names(topics, "topics"),
        target_frames=_names(target_frames, "target_frames"),
        cache_s=None if cache_s is None else float(cache_s),
        wait_ms=None if wait_ms is None else float(wait_ms),
        sensor_topics=_names(sensor_topics, "sensor_topics"),
        chain=chain,
        judged=tolerance_kwargs(tolerances, robot_extent_m, world_frames),
    )
    return json.loads(text)


def expand_paths(path: PathLike) -> List[str]:
    """The bags ``path`` stands for, as ``frame-audit bag PATH`` expands it: a bag file or a
    rosbag2 directory is itself; a folder of bags is each bag in it, sorted.

    Raises :class:`frame_audit.BagError` for a path that holds no bag.
    """
    return _native.expand_bag_paths(os.fspath(path))


ReportOrError = Union[Mapping[str, Any], str, BaseException]


def fleet_report(results: Iterable[Tuple[str, ReportOrError]]) -> Dict[str, Any]:
    """The combined report of many bags, as ``frame-audit bag DIR --json`` prints it (the
    keys ``bags``, ``errors``, ``findings``), from ``(bag_path, result)`` pairs in the order
    the bags were given.

    ``result`` is a bag's report (the dict :func:`audit` returned) or, for a bag that could
    not be read, its error message (a str, or the :class:`frame_audit.BagError` itself). The
    combining is the Rust library's own (``FleetReport::from_results``), the one the CLI uses.

    To match the CLI on arguments that hold no bag at all (:func:`expand_paths` raised
    :class:`frame_audit.BagError` for them), give those ``(path, error)`` pairs last, after
    the bags: the CLI lists them after the bags it audited.
    """
    triples: List[Tuple[str, Optional[str], Optional[str]]] = []
    for bag, result in results:
        bag = os.fspath(bag)
        if isinstance(result, BaseException):
            triples.append((bag, None, str(result)))
        elif isinstance(result, str):
            triples.append((bag, None, result))
        elif isinstance(result, Mapping):
            triples.append((bag, json.dumps(result, allow_nan=False), None))
        else:
            raise TypeError(
                f"{bag}: expected a report dict or an error message, got {type(result).__name__}"
            )
    return json.loads(_native.fleet_report_json(triples))
