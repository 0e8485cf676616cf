"""Planning (seed 004 sec V): the cubic paths (plane, space), their time law, the replanner."""

from interact.planning.path import CubicPath, Path, StraightSegment
from interact.planning.path3d import SpatialCubicPath, SpatialStraightSegment
from interact.planning.replanner import Mode, Reference, ReplanEvent, Replanner
from interact.planning.time_law import PathSample, TimeLaw, TrapezoidalSpeed

__all__ = [
    "CubicPath",
    "Mode",
    "Path",
    "PathSample",
    "Reference",
    "ReplanEvent",
    "Replanner",
    "SpatialCubicPath",
    "SpatialStraightSegment",
    "StraightSegment",
    "TimeLaw",
    "TrapezoidalSpeed",
]
