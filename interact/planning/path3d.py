"""A path in space for the tip position ``P = [x, y, z]`` (seed 004 eq 10-12 in 3-D).

:class:`SpatialCubicPath` is eq 10 with the planar pose's third coordinate ``phi``
replaced by ``z``: one cubic in ``s`` per coordinate through four points (eq 12);
:class:`SpatialStraightSegment` is the replanner's temporary trajectory in space. Both
declare ``speed_axes = 3``, so :class:`~interact.planning.time_law.TimeLaw` measures
the speed of eq 14 on all three coordinates and the
:class:`~interact.planning.time_law.TrapezoidalSpeed` profile is met in space. The
orientation is not part of the path (the spatial controller holds a fixed tool
orientation). Units m.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from interact.errors import ConfigurationError
from interact.planning.path import CubicPath, PathValues, StraightSegment

__all__ = ["SpatialCubicPath", "SpatialStraightSegment"]


class SpatialCubicPath:
    """Eq 10-12 in space: ``P(s) = [x(s), y(s), z(s)]``, each a cubic in ``s``.

    Args:
        coefficients: ``(3, 4)``: rows x, y, z; columns the powers ``s^0 .. s^3``.
        s_start, s_end: The parameter range.
    """

    speed_axes = 3  # seed 004 eq 14's v on x, y and z (read by TimeLaw)

    def __init__(self, coefficients: np.ndarray, s_start: float, s_end: float):
        self._cubic = CubicPath(coefficients, s_start, s_end)
        self.coefficients = self._cubic.coefficients
        self.s_start, self.s_end = float(s_start), float(s_end)

    @classmethod
    def through(cls, points: Sequence[Sequence[float]]) -> SpatialCubicPath:
        """Solve eq 12 for four points ``(s_i, x_i, y_i, z_i)`` (m).

        Raises:
            ConfigurationError: Not four rows of four numbers, or ``s_i`` not increasing.
        """
        table = np.asarray(points, dtype=float)
        if table.shape != (4, 4):
            raise ConfigurationError("points", table.shape, "need four rows (s, x, y, z)")
        cubic = CubicPath.through(table.tolist())
        return cls(cubic.coefficients, cubic.s_start, cubic.s_end)

    def pose(self, s: float) -> np.ndarray:
        """Eq 10: ``P(s)`` (m)."""
        return self._cubic.pose(s)

    def tangent(self, s: float) -> np.ndarray:
        """``dP/ds``."""
        return self._cubic.tangent(s)

    def second_derivative(self, s: float) -> np.ndarray:
        """``d^2 P / ds^2``."""
        return self._cubic.second_derivative(s)

    def values(self, s: float) -> PathValues:
        """``P``, ``dP/ds``, ``d^2P/ds^2`` as floats."""
        return self._cubic.values(s)

    def planar_speed(self, s: float) -> float:
        """Eq 14's ``v(dP/ds)`` in space: the 3-D norm of the tangent, per unit ``s``."""
        return math.hypot(*self._cubic.values(s)[1])

    def length(self, samples: int = 2001) -> float:
        """Arc length (m), by the trapezoid rule on ``samples`` points."""
        s = np.linspace(self.s_start, self.s_end, samples)
        speed = np.array([np.linalg.norm(self.tangent(si)) for si in s])
        return float(np.trapezoid(speed, s))


class SpatialStraightSegment(StraightSegment):
    """A straight temporary trajectory ``P'(s_r) = start + s_r (end - start)`` in space (m).

    :class:`~interact.planning.path.StraightSegment` with its speed and length measured
    on x, y and z: the replanner's RETURN and DETOUR segments (seed 004 sec V-A) in 3-D.
    """

    speed_axes = 3

    def planar_speed(self, s: float) -> float:
        """Eq 14's ``v(dP'/ds)`` in space: the segment's 3-D length (constant).

        The name is the time law's (:class:`~interact.planning.time_law.TimeLaw` reads
        ``planar_speed``); with ``speed_axes = 3`` it is the speed on x, y and z.
        """
        return math.hypot(*self._floats[1])

    def length(self) -> float:
        """Length (m)."""
        return math.hypot(*self._floats[1])
