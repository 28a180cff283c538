"""frame-audit: find coordinate-frame bugs in robotics code.

The Rust library, from Python: typed transforms (:class:`Transform`), the time-buffered
tree (:class:`FrameTree`), the checks (:mod:`frame_audit.check`), diagnosis
(:func:`diagnose`), tree files and URDF (:mod:`frame_audit.spec`), ROS 2 bag audits
(:mod:`frame_audit.bag`) and Rerun recordings (:class:`Recorder`).

Conventions (the library's): ``a_from_b`` maps coordinates in frame ``b`` into frame ``a``;
lengths carry a unit, metres inside; times are int nanoseconds or float seconds, as each
function says; quaternion order is in the keyword (``quat_xyzw=``, ``quat_wxyz=``).
"""

from . import _native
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
from ._native import FrameTree, Transform
from . import bag, check, spec
from ._diagnose import diagnose

#: Whether this build has the Rerun recorder (the package's default ``rerun`` feature).
HAS_RECORDER: bool = _native.HAS_RECORDER
if HAS_RECORDER:
    from ._native import Recorder

__all__ = [
    "FrameTree",
    "HAS_RECORDER",
    "Recorder",
    "Transform",
    "check",
    "diagnose",
    "spec",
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
