"""Paths in the task space ``P = [x, y, phi]`` (seed 004 eq 10-12 and sec V-A).

The a-priori cubic of eq 10-12 and the straight temporary segments of the replanner.

A path maps a scalar parameter ``s`` to a pose; the time law (time_law.py) decides how
``s`` moves with time. Each path gives the pose and its first two derivatives in ``s``,
as arrays (``pose``, ``tangent``, ``second_derivative``) and, for the control loop, as
one tuple of floats (``values``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import partial
from typing import Protocol

import numpy as np

from interact.errors import ConfigurationError

__all__ = ["CubicPath", "Path", "PathValues", "StraightSegment"]

Triple = tuple[float, float, float]
PathValues = tuple[Triple, Triple, Triple]
"""``(P(s), dP/ds, d^2P/ds^2)``, each ``(x, y, phi)`` as floats."""


class Path(Protocol):
    """A task-space path ``P(s)`` for ``s`` in ``[s_start, s_end]``."""

    @property
    def s_start(self) -> float:
        """First value of the parameter."""
        ...

    @property
    def s_end(self) -> float:
        """Last value of the parameter."""
        ...

    def pose(self, s: float) -> np.ndarray:
        """``P(s)`` (m, m, rad)."""
        ...

    def tangent(self, s: float) -> np.ndarray:
        """``dP/ds``."""
        ...

    def second_derivative(self, s: float) -> np.ndarray:
        """``d^2 P / ds^2``."""
        ...


def values_function(path: Path) -> Callable[[float], PathValues]:
    """``s -> (P, dP/ds, d^2P/ds^2)`` as floats: ``path.values`` if it has one."""
    values = getattr(path, "values", None)
    return values if values is not None else partial(_values_from_arrays, path)


def _values_from_arrays(path: Path, s: float) -> PathValues:
    pose, tangent, second = path.pose(s), path.tangent(s), path.second_derivative(s)
    return (
        (float(pose[0]), float(pose[1]), float(pose[2])),
        (float(tangent[0]), float(tangent[1]), float(tangent[2])),
        (float(second[0]), float(second[1]), float(second[2])),
    )


@dataclass(frozen=True)
class CubicPath:
    """The a-priori path of eq 10: one cubic in ``s`` per task coordinate.

    Attributes:
        coefficients: ``(3, 4)``: rows ``a, b, c`` of eq 11 (x, y, phi), columns the
            powers ``s^0 .. s^3``.
        s_start, s_end: The parameter range (``s_0`` and ``s_3`` of the points).
    """

    coefficients: np.ndarray
    s_start: float
    s_end: float
    _rows: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        coefficients = np.asarray(self.coefficients, dtype=float)
        if coefficients.shape != (3, 4):
            raise ConfigurationError("coefficients", coefficients.shape, "must be (3, 4)")
        object.__setattr__(self, "_rows", tuple(tuple(row) for row in coefficients.tolist()))

    @classmethod
    def through(cls, points: Sequence[Sequence[float]]) -> CubicPath:
        """Solve eq 12: the cubic through four points ``(s_i, x_i, y_i, phi_i)``.

        Raises:
            ConfigurationError: Not four points, or repeated ``s_i``.
        """
        table = np.asarray(points, dtype=float)
        if table.shape != (4, 4):
            raise ConfigurationError("points", table.shape, "need four rows (s, x, y, phi)")
        s = table[:, 0]
        if np.any(np.diff(s) <= 0.0):
            raise ConfigurationError("points", s.tolist(), "the s_i must increase strictly")
        vandermonde = np.vander(s, 4, increasing=True)
        # eq 12: for each coordinate, sum_j a_j s_i^j = x(s_i), i = 0..3.
        coefficients = np.linalg.solve(vandermonde, table[:, 1:]).T
        return cls(coefficients, float(s[0]), float(s[-1]))

    def pose(self, s: float) -> np.ndarray:
        """Eq 10."""
        return self.coefficients @ np.array([1.0, s, s * s, s * s * s])

    def tangent(self, s: float) -> np.ndarray:
        """``dPd/ds``."""
        return self.coefficients[:, 1:] @ np.array([1.0, 2.0 * s, 3.0 * s * s])

    def second_derivative(self, s: float) -> np.ndarray:
        """``d^2 Pd / ds^2``."""
        return self.coefficients[:, 2:] @ np.array([2.0, 6.0 * s])

    def values(self, s: float) -> PathValues:
        """Eq 10 and its two derivatives in ``s``, as floats (Horner's rule per row)."""
        (a0, a1, a2, a3), (b0, b1, b2, b3), (c0, c1, c2, c3) = self._rows
        return (
            (
                a0 + s * (a1 + s * (a2 + s * a3)),
                b0 + s * (b1 + s * (b2 + s * b3)),
                c0 + s * (c1 + s * (c2 + s * c3)),
            ),
            (
                a1 + s * (2.0 * a2 + s * 3.0 * a3),
                b1 + s * (2.0 * b2 + s * 3.0 * b3),
                c1 + s * (2.0 * c2 + s * 3.0 * c3),
            ),
            (2.0 * a2 + 6.0 * a3 * s, 2.0 * b2 + 6.0 * b3 * s, 2.0 * c2 + 6.0 * c3 * s),
        )

    def planar_speed(self, s: float) -> float:
        """``v(dPd/ds)`` of eq 14 (the x-y norm of the tangent), per unit ``s``."""
        (_, a1, a2, a3), (_, b1, b2, b3), _ = self._rows
        return math.hypot(a1 + s * (2.0 * a2 + s * 3.0 * a3), b1 + s * (2.0 * b2 + s * 3.0 * b3))

    def length(self, samples: int = 2001) -> float:
        """Length of the x-y part (m), by the trapezoid rule on ``samples`` points."""
        s = np.linspace(self.s_start, self.s_end, samples)
        speed = np.array([np.hypot(*self.tangent(si)[:2]) for si in s])
        return float(np.trapezoid(speed, s))


@dataclass(frozen=True)
class StraightSegment:
    """A straight temporary trajectory ``P'(s_r) = start + s_r (end - start)``, ``s_r`` in [0, 1].

    Used by the replanner from the current pose ``P(T)`` back to ``Pd(s(T))``
    (sec V-A.1, V-A.3) or ahead to ``Pd(s(T + delta))`` (sec V-A.2).
    """

    start: np.ndarray
    end: np.ndarray
    s_start: float = 0.0
    s_end: float = 1.0

    _floats: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", np.asarray(self.start, dtype=float).reshape(3))
        object.__setattr__(self, "end", np.asarray(self.end, dtype=float).reshape(3))
        start = tuple(self.start.tolist())
        delta = tuple((self.end - self.start).tolist())
        object.__setattr__(self, "_floats", (start, delta))

    def pose(self, s: float) -> np.ndarray:
        """``P'(s_r)``."""
        return self.start + s * (self.end - self.start)

    def tangent(self, s: float) -> np.ndarray:
        """Constant: ``end - start``."""
        return self.end - self.start

    def second_derivative(self, s: float) -> np.ndarray:
        """Zero."""
        return np.zeros(3)

    def values(self, s: float) -> PathValues:
        """Pose, tangent and (zero) second derivative as floats."""
        (x0, y0, phi0), (dx, dy, dphi) = self._floats
        return (x0 + s * dx, y0 + s * dy, phi0 + s * dphi), (dx, dy, dphi), (0.0, 0.0, 0.0)

    def planar_speed(self, s: float) -> float:
        """``v(dP'/ds)`` of eq 14: the segment's x-y length (constant)."""
        (_, (dx, dy, _)) = self._floats
        return math.hypot(dx, dy)

    def length(self) -> float:
        """Length of the x-y part (m)."""
        return float(np.hypot(*(self.end - self.start)[:2]))
