"""frame-audit: find coordinate-frame bugs in robotics code.

The Rust library, from Python: typed transforms (:class:`Transform`), the time-buffered
tree (:class:`FrameTree`), the checks (:mod:`frame_audit.check`), diagnosis
(:func:`diagnose`), tree files and URDF (:mod:`frame_audit.spec`), ROS 2 bag audits
(:mod:`frame_audit.bag`) and Rerun recordings (:class:`Recorder`).

Conventions (the library's): ``a_from_b`` maps coordinates in frame ``b`` into frame ``a``;
lengths carry a unit, metres inside; times are int nanoseconds or float seconds, as each
function says; quaternion order is in the keyword (``quat_xyzw=``, ``quat_wxyz=``).
"""

from ._native import (
    BagError,
    DiagnoseError,
    FrameAuditError,
    FrameError,
    RecordError,
    SpecError,
    ToleranceError,
    TransformError,
    TreeError,
)
from . import bag

__all__ = [
    "BagError",
    "DiagnoseError",
    "FrameAuditError",
    "FrameError",
    "RecordError",
    "SpecError",
    "ToleranceError",
    "TransformError",
    "TreeError",
    "bag",
]
