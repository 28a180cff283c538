"""Type stubs of frame_audit._native, the Rust extension (re-exported by frame_audit)."""

from __future__ import annotations

import os
from types import TracebackType
from typing import Any, Dict, List, Optional, Sequence, Tuple, Type, TypedDict, Union

import numpy as np
import numpy.typing as npt

_PathLike = Union[str, os.PathLike[str]]
#: A time: ``int`` nanoseconds or ``float`` seconds.
Time = Union[int, float]
_ArrayLike = npt.ArrayLike

HAS_RECORDER: bool

class FrameAuditError(Exception):
    """Every error frame-audit raises. ``str(e) == e.message``, the library's words;
    ``e.kind`` names the case (``"unknown_frame"``, ``"frame_mismatch"``...); the library
    error's fields are attributes (``e.frame``, ``e.parent``, ``e.child``, ``e.path``...)."""

    message: str
    kind: str
    def __getattr__(self, name: str) -> Any: ...

class BagError(FrameAuditError):
    """A bag that cannot be read: ``e.path``; ``e.kind`` is ``io``, ``empty``,
    ``unknown_format`` (``e.first_bytes``), ``mcap`` (``e.offset``, ``e.reason``),
    ``sqlite``, ``metadata``, ``no_bag`` or ``no_chain`` (``e.source_frame``,
    ``e.target_frame``)."""

    path: str

class TransformError(FrameAuditError):
    """A transform that cannot be built or composed. ``kind``: ``shape`` (``e.argument``,
    ``e.shape``, ``e.expected_shape``), ``non_finite``, ``singular``, ``not_affine``,
    ``zero_rotation``, ``same_frame``, ``frame_mismatch`` (``e.left_parent``,
    ``e.left_child``, ``e.right_parent``, ``e.right_child``), ``not_rigid``,
    ``unknown_unit``, ``bad_time``..."""

class FrameError(FrameAuditError):
    """A frame name refused: ``e.given``; ``kind`` ``empty_name`` or ``whitespace``."""

    given: str

class TreeError(FrameAuditError):
    """A lookup the tree cannot answer or an edge it refuses. ``kind``: ``unknown_frame``
    (``e.frame``, ``e.suggestions``), ``no_path`` (``e.target``, ``e.source``,
    ``e.target_root``, ``e.source_root``), ``extrapolation`` (``e.parent``, ``e.child``,
    ``e.side``, ``e.requested_ns``, ``e.oldest_ns``, ``e.newest_ns``), ``no_data``,
    ``cycle`` (``e.path``), ``reparent``, ``static_dynamic_conflict``, ``unit_conflict``,
    ``repeated_stamp``... From :meth:`FrameTree.lookup_at_times`, ``e.index`` too."""

class SpecError(FrameAuditError):
    """A tree file or URDF that cannot be read: ``e.path``, ``e.line``, ``e.column``."""

    path: str

class ToleranceError(FrameAuditError):
    """Tolerances refused: ``e.file``, ``e.field``; ``kind`` ``unknown``, ``value``,
    ``syntax`` or ``io``."""

class DiagnoseError(FrameAuditError):
    """A diagnosis that cannot be made: ``kind`` ``no_points``, ``non_finite_point``
    (``e.index``, ``e.field``, ``e.values``) or ``bad_tolerance`` (``e.tolerance_m``)."""

class RecordError(FrameAuditError):
    """A recording that cannot be written: ``kind`` ``open`` (``e.path``), ``sink_failed``,
    ``writer_gone``, ``timeout``."""

class Transform:
    """``parent_from_child``: ``p_parent = T @ p_child``."""

    def __init__(
        self,
        parent: str,
        child: str,
        matrix: Optional[_ArrayLike] = None,
        *,
        translation: Optional[_ArrayLike] = None,
        quat_xyzw: Optional[_ArrayLike] = None,
        quat_wxyz: Optional[_ArrayLike] = None,
        unit: str = "m",
        stamp: Optional[Time] = None,
        is_static: bool = False,
    ) -> None:
        """A 4x4 homogeneous ``matrix`` (translation in ``unit``), or a ``translation`` (in
        ``unit``) and a rotation given as ``quat_xyzw`` or ``quat_wxyz``; identity rotation
        when none is given. ``stamp``: int nanoseconds or float seconds."""
    @property
    def parent(self) -> str: ...
    @property
    def child(self) -> str: ...
    @property
    def stamp(self) -> int:
        """The timestamp, int nanoseconds."""
    @property
    def stamp_s(self) -> float:
        """The timestamp, float seconds."""
    @property
    def unit(self) -> str: ...
    @property
    def is_static(self) -> bool: ...
    def matrix(self) -> npt.NDArray[np.float64]:
        """The 4x4 homogeneous matrix, translation in metres (a new array)."""
    def translation_m(self) -> npt.NDArray[np.float64]: ...
    def quat_xyzw(self) -> npt.NDArray[np.float64]: ...
    def quat_wxyz(self) -> npt.NDArray[np.float64]: ...
    def inverse(self) -> Transform:
        """``child_from_parent``."""
    def apply(self, points_m: _ArrayLike) -> npt.NDArray[np.float64]:
        """Points in ``child`` (shape (3,) or (N, 3), metres) mapped into ``parent``."""
    def __matmul__(self, other: Transform) -> Transform:
        """``a_from_b @ b_from_c`` is ``a_from_c``; frames that do not meet raise
        :class:`TransformError` (``kind == "frame_mismatch"``)."""

class FrameTree:
    """A tree of frames with tf2's semantics (interpolation, no extrapolation, latest
    common time)."""

    def __init__(self) -> None: ...
    def set_transform(self, transform: Transform) -> None: ...
    def set_static_transform(self, transform: Transform) -> None: ...
    def lookup(self, target: str, source: str, at: Optional[Time] = None) -> Transform:
        """``target_from_source`` at ``at``: ``None`` for the latest common time, an
        ``int`` for nanoseconds, a ``float`` for seconds."""
    def lookup_at_times(self, target: str, source: str, times: _ArrayLike) -> npt.NDArray[np.float64]:
        """``target_from_source`` at each time of a 1-D array (integer dtype: nanoseconds;
        float dtype: seconds), as an (N, 4, 4) array, metres."""
    def can_transform(self, target: str, source: str, at: Optional[Time] = None) -> bool: ...
    def frames(self) -> List[str]: ...
    def text_tree(self) -> str: ...
    def attach(self, recorder: Recorder) -> None:
        """Record every call on this tree with ``recorder``."""
    def detach(self) -> None: ...

class Recorder:
    """The Rerun recorder (only when ``HAS_RECORDER``)."""

    @staticmethod
    def to_file(
        path: _PathLike,
        *,
        probe_m: Optional[_ArrayLike] = None,
        world_frame: Optional[str] = None,
        evidence_json: Optional[_PathLike] = None,
        application_id: Optional[str] = None,
        robot_extent_m: Optional[float] = None,
        world_frames: Sequence[str] = ...,
        tolerances_file: Optional[_PathLike] = None,
        tolerances_json: Optional[str] = None,
    ) -> Recorder: ...
    def flush(self) -> None: ...
    def close(self) -> None: ...
    def __enter__(self) -> Recorder: ...
    def __exit__(
        self,
        exc_type: Optional[Type[BaseException]],
        exc: Optional[BaseException],
        tb: Optional[TracebackType],
    ) -> bool: ...

class _Judged(TypedDict):
    """The tolerances a native function judges with (`_options.tolerance_kwargs`)."""

    robot_extent_m: Optional[float]
    world_frames: List[str]
    tolerances_file: Optional[str]
    tolerances_json: Optional[str]

def bag_audit_json(
    path: _PathLike,
    *,
    topics: List[str],
    target_frames: List[str],
    cache_s: Optional[float],
    wait_ms: Optional[float],
    sensor_topics: List[str],
    chain: Optional[Tuple[str, str]],
    judged: _Judged,
) -> str: ...
def expand_bag_paths(path: _PathLike) -> List[str]: ...
def fleet_report_json(results: List[Tuple[str, Optional[str], Optional[str]]]) -> str: ...
def audit_transform_json(
    transform: Transform,
    *,
    judged: _Judged,
) -> str: ...
def audit_chain_json(
    chain: List[Transform],
    query: Optional[Time],
    *,
    judged: _Judged,
) -> str: ...
def diagnose_json(
    tree: FrameTree,
    target: str,
    source: str,
    points: List[Tuple[_ArrayLike, _ArrayLike, Optional[_ArrayLike]]],
    at: Optional[Time],
    *,
    tolerance_m: float,
    max_hypotheses: int,
) -> str: ...
def spec_read(path: _PathLike, *, format: Optional[str], joints: Dict[str, float]) -> FrameTree: ...
def time_rust_lookups(
    tree: FrameTree, target: str, source: str, times_ns: List[int], iterations: int
) -> float:
    """Seconds for ``iterations`` Rust ``FrameTree::lookup`` calls (the benchmark's baseline)."""
