"""Membership functions and Takagi-Sugeno consequents, as in MATLAB's Fuzzy Logic Toolbox.

Each class is a frozen value whose constructor takes the toolbox's parameters in the
toolbox's order (the numbers after ``'trimf',`` in a ``.fis`` file), validates them and
evaluates vectorised over an array of any shape. The piecewise-linear ones
(:class:`Triangular`, :class:`Trapezoidal`) also expose their vertices, which lets the
Mamdani engine compute an exact centroid (see :mod:`interact.fuzzy.defuzz`).

:class:`Constant` and :class:`Linear` are not membership functions: they are the
zero- and first-order consequents ``z = c`` and ``z = p . x + c`` of Takagi-Sugeno rules
(seed 000 eq 15 uses constant consequents, the sliding-surface gains of Table 1).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass, fields
from functools import cached_property
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import expit

from interact.errors import ConfigurationError

__all__ = [
    "Constant",
    "Gaussian",
    "GeneralizedBell",
    "Linear",
    "MembershipFunction",
    "SugenoOutput",
    "Sigmoid",
    "Trapezoidal",
    "Triangular",
    "MEMBERSHIP_TYPES",
    "SUGENO_OUTPUT_TYPES",
]

FloatArray = NDArray[np.float64]


def _coerce(function: MembershipFunction | SugenoOutput) -> None:
    """Store every scalar field of a frozen dataclass as a finite float."""
    for item in fields(function):  # type: ignore[arg-type]
        value = getattr(function, item.name)
        try:
            value = tuple(float(v) for v in value) if item.name == "gains" else float(value)
        except (TypeError, ValueError):
            raise ConfigurationError(
                f"{function.kind} {item.name}", value, "must be a number"
            ) from None
        object.__setattr__(function, item.name, value)
    if not all(math.isfinite(p) for p in function.params):
        raise ConfigurationError(
            f"{function.kind} params", function.params, "must all be finite numbers"
        )


class MembershipFunction(ABC):
    """A membership function ``mu(x) -> [0, 1]`` of a fuzzy set on a real universe."""

    kind: ClassVar[str]
    """The toolbox's name of the type (``'trimf'``...), as written in ``.fis`` files."""

    @property
    @abstractmethod
    def params(self) -> tuple[float, ...]:
        """The toolbox's parameter vector, in the toolbox's order."""

    @abstractmethod
    def __call__(self, x: ArrayLike) -> FloatArray:
        """Membership degree of ``x`` (any shape), in [0, 1], same shape as ``x``."""

    @abstractmethod
    def at(self, x: float) -> float:
        """Membership degree of one number: ``float(self(x))``, without NumPy's overhead."""

    @property
    def vertices(self) -> tuple[tuple[float, float], ...] | None:
        """Vertices ``(x, mu)`` of a piecewise-linear function, ``None`` if it is smooth.

        The ``x`` are strictly increasing; between vertices the function is linear, and
        left of the first and right of the last it is 0 (a shoulder such as
        ``trimf [a a c]`` starts at its peak, so ``mu`` jumps there from 0 to 1).
        """
        return None

    @classmethod
    def from_params(cls, params: Sequence[float]) -> MembershipFunction:
        """Build from the toolbox's parameter vector (raises ConfigurationError)."""
        expected = len(fields(cls))  # type: ignore[arg-type]
        if len(params) != expected:
            raise ConfigurationError(
                f"{cls.kind} params", tuple(params), f"needs exactly {expected} numbers"
            )
        return cls(*params)


class _PiecewiseLinear(MembershipFunction):
    """Shared vectorised evaluation of the piecewise-linear functions through their vertices."""

    @cached_property
    def _table(self) -> tuple[FloatArray, FloatArray]:
        vertices = self.vertices or ()
        return np.array([v[0] for v in vertices]), np.array([v[1] for v in vertices])

    def __call__(self, x: ArrayLike) -> FloatArray:
        """Membership degree of ``x`` (any shape), in [0, 1], same shape as ``x``."""
        xs, ys = self._table
        return np.interp(np.asarray(x, dtype=float), xs, ys, left=0.0, right=0.0)


def _trapezoid(x: ArrayLike, a: Any, b: Any, c: Any, d: Any) -> FloatArray:
    """Evaluate a trapezoid on arrays by the same arithmetic as ``at``, entry by entry.

    So an array and a scalar evaluation agree to the last bit (a batch of trials and
    the scalar trial it stands for stay identical). The corners broadcast against ``x``
    (a ``(sets, 1)`` column each evaluates several sets on a ``(sets, batch)`` block).
    """
    x = np.asarray(x, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        rising = np.where(x > a, (x - a) / (b - a), 0.0)
        falling = np.where(x < d, (d - x) / (d - c), 0.0)
    return np.where(x < b, rising, np.where(x > c, falling, 1.0))


@dataclass(frozen=True)
class Triangular(_PiecewiseLinear):
    """Triangle ``trimf [a b c]``: 0 at ``a``, 1 at ``b``, 0 at ``c``.

    ``mu(x) = max(min((x - a) / (b - a), (c - x) / (c - b)), 0)``, with ``a = b`` (left
    shoulder) or ``b = c`` (right shoulder) allowed: then ``mu(b) = 1``, as in the
    toolbox.

    Args:
        a: Left foot (units of the universe).
        b: Peak.
        c: Right foot; ``a <= b <= c``.
    """

    kind: ClassVar[str] = "trimf"
    a: float
    b: float
    c: float

    def __post_init__(self) -> None:
        _coerce(self)
        if not self.a <= self.b <= self.c:
            raise ConfigurationError("trimf params", self.params, "must satisfy a <= b <= c")

    @property
    def params(self) -> tuple[float, ...]:
        """``(a, b, c)``."""
        return (self.a, self.b, self.c)

    def __call__(self, x: ArrayLike) -> FloatArray:
        """Membership degree of ``x`` (any shape), by the closed form of :meth:`at`."""
        return _trapezoid(x, self.a, self.b, self.b, self.c)

    def at(self, x: float) -> float:
        """Membership degree of one number, by the closed form."""
        if x < self.b:
            return (x - self.a) / (self.b - self.a) if x > self.a else 0.0
        if x > self.b:
            return (self.c - x) / (self.c - self.b) if x < self.c else 0.0
        return 1.0

    @property
    def vertices(self) -> tuple[tuple[float, float], ...]:
        """Feet (unless they coincide with the peak) and peak."""
        points = [(self.b, 1.0)]
        if self.a < self.b:
            points.insert(0, (self.a, 0.0))
        if self.c > self.b:
            points.append((self.c, 0.0))
        return tuple(points)


@dataclass(frozen=True)
class Trapezoidal(_PiecewiseLinear):
    """Trapezoid ``trapmf [a b c d]``: rises on ``[a, b]``, 1 on ``[b, c]``, falls on ``[c, d]``.

    ``mu(x) = max(min((x - a) / (b - a), 1, (d - x) / (d - c)), 0)``; shoulders
    ``a = b`` or ``c = d`` are allowed.

    Args:
        a: Left foot (units of the universe).
        b: Left shoulder.
        c: Right shoulder.
        d: Right foot; ``a <= b <= c <= d``.
    """

    kind: ClassVar[str] = "trapmf"
    a: float
    b: float
    c: float
    d: float

    def __post_init__(self) -> None:
        _coerce(self)
        if not self.a <= self.b <= self.c <= self.d:
            raise ConfigurationError("trapmf params", self.params, "must satisfy a <= b <= c <= d")

    @property
    def params(self) -> tuple[float, ...]:
        """``(a, b, c, d)``."""
        return (self.a, self.b, self.c, self.d)

    def __call__(self, x: ArrayLike) -> FloatArray:
        """Membership degree of ``x`` (any shape), by the closed form of :meth:`at`."""
        return _trapezoid(x, self.a, self.b, self.c, self.d)

    def at(self, x: float) -> float:
        """Membership degree of one number, by the closed form."""
        if x < self.b:
            return (x - self.a) / (self.b - self.a) if x > self.a else 0.0
        if x > self.c:
            return (self.d - x) / (self.d - self.c) if x < self.d else 0.0
        return 1.0

    @property
    def vertices(self) -> tuple[tuple[float, float], ...]:
        """Feet (unless they coincide with the shoulders) and shoulders."""
        points = [(self.b, 1.0)]
        if self.c > self.b:
            points.append((self.c, 1.0))
        if self.a < self.b:
            points.insert(0, (self.a, 0.0))
        if self.d > self.c:
            points.append((self.d, 0.0))
        return tuple(points)


@dataclass(frozen=True)
class Gaussian(MembershipFunction):
    """Gaussian ``gaussmf [sigma c]``: ``mu(x) = exp(-(x - c)^2 / (2 sigma^2))``.

    Args:
        sigma: Standard deviation (units of the universe), > 0.
        center: Mean ``c``.
    """

    kind: ClassVar[str] = "gaussmf"
    sigma: float
    center: float

    def __post_init__(self) -> None:
        _coerce(self)
        if not self.sigma > 0.0:
            raise ConfigurationError("gaussmf sigma", self.sigma, "must be > 0")

    @property
    def params(self) -> tuple[float, ...]:
        """``(sigma, c)``, the toolbox's order."""
        return (self.sigma, self.center)

    def __call__(self, x: ArrayLike) -> FloatArray:
        """Membership degree of ``x`` (any shape), same shape as ``x``."""
        u = (np.asarray(x, dtype=float) - self.center) / self.sigma
        return np.exp(-0.5 * u * u)

    def at(self, x: float) -> float:
        """Membership degree of one number."""
        u = (x - self.center) / self.sigma
        return math.exp(-0.5 * u * u)


@dataclass(frozen=True)
class GeneralizedBell(MembershipFunction):
    """Generalised bell ``gbellmf [a b c]``: ``mu(x) = 1 / (1 + |(x - c) / a|^(2 b))``.

    Args:
        width: Half-width ``a`` where ``mu = 1/2`` (units of the universe), != 0.
        slope: Exponent ``b`` setting the steepness of the flanks, > 0.
        center: Centre ``c``.
    """

    kind: ClassVar[str] = "gbellmf"
    width: float
    slope: float
    center: float

    def __post_init__(self) -> None:
        _coerce(self)
        if self.width == 0.0:
            raise ConfigurationError("gbellmf width", self.width, "must be != 0")
        if not self.slope > 0.0:
            raise ConfigurationError("gbellmf slope", self.slope, "must be > 0")

    @property
    def params(self) -> tuple[float, ...]:
        """``(a, b, c)``."""
        return (self.width, self.slope, self.center)

    def __call__(self, x: ArrayLike) -> FloatArray:
        """Membership degree of ``x`` (any shape), same shape as ``x``."""
        u = np.abs((np.asarray(x, dtype=float) - self.center) / self.width)
        return 1.0 / (1.0 + u ** (2.0 * self.slope))

    def at(self, x: float) -> float:
        """Membership degree of one number."""
        u = abs((x - self.center) / self.width)
        try:
            return 1.0 / (1.0 + u ** (2.0 * self.slope))
        except OverflowError:
            return 0.0


@dataclass(frozen=True)
class Sigmoid(MembershipFunction):
    """Sigmoid ``sigmf [a c]``: ``mu(x) = 1 / (1 + exp(-a (x - c)))``.

    Evaluated with :func:`scipy.special.expit`, so steep slopes never overflow.

    Args:
        slope: ``a`` (1 / units of the universe); > 0 opens to the right, < 0 to the left.
        center: Crossover point ``c`` where ``mu = 1/2``.
    """

    kind: ClassVar[str] = "sigmf"
    slope: float
    center: float

    def __post_init__(self) -> None:
        _coerce(self)

    @property
    def params(self) -> tuple[float, ...]:
        """``(a, c)``, the toolbox's order."""
        return (self.slope, self.center)

    def __call__(self, x: ArrayLike) -> FloatArray:
        """Membership degree of ``x`` (any shape), same shape as ``x``."""
        return expit(self.slope * (np.asarray(x, dtype=float) - self.center))

    def at(self, x: float) -> float:
        """Membership degree of one number, in the overflow-free form."""
        t = self.slope * (x - self.center)
        if t >= 0.0:
            return 1.0 / (1.0 + math.exp(-t))
        e = math.exp(t)
        return e / (1.0 + e)


class SugenoOutput(ABC):
    """A Takagi-Sugeno rule consequent ``z = p . x + c`` (seed 000 eq 15: ``S_i``)."""

    kind: ClassVar[str]
    """The toolbox's name of the type (``'constant'`` or ``'linear'``)."""

    @property
    @abstractmethod
    def params(self) -> tuple[float, ...]:
        """The toolbox's parameter vector: ``[c]`` or ``[p_1 ... p_n c]``."""

    @abstractmethod
    def coefficients(self, num_inputs: int) -> tuple[tuple[float, ...], float]:
        """``(p, c)`` with ``len(p) == num_inputs`` (raises ConfigurationError)."""

    @classmethod
    @abstractmethod
    def from_params(cls, params: Sequence[float]) -> SugenoOutput:
        """Build from the toolbox's parameter vector (raises ConfigurationError)."""


@dataclass(frozen=True)
class Constant(SugenoOutput):
    """Zero-order consequent ``z = c`` (``'constant'``, params ``[c]``).

    Args:
        value: ``c`` (units of the output).
    """

    kind: ClassVar[str] = "constant"
    value: float

    def __post_init__(self) -> None:
        _coerce(self)

    @property
    def params(self) -> tuple[float, ...]:
        """``(c,)``."""
        return (self.value,)

    def coefficients(self, num_inputs: int) -> tuple[tuple[float, ...], float]:
        """Zero input coefficients and ``c``."""
        return (0.0,) * num_inputs, self.value

    @classmethod
    def from_params(cls, params: Sequence[float]) -> Constant:
        """Build from ``[c]``."""
        if len(params) != 1:
            raise ConfigurationError("constant params", tuple(params), "needs exactly 1 number")
        return cls(float(params[0]))


@dataclass(frozen=True)
class Linear(SugenoOutput):
    """First-order consequent ``z = p_1 x_1 + ... + p_n x_n + c`` (``'linear'``).

    The toolbox's params are ``[p_1 ... p_n c]``, one coefficient per input in the
    system's input order, then the constant.

    Args:
        gains: ``(p_1, ..., p_n)`` (units of the output per unit of each input).
        constant: ``c`` (units of the output).
    """

    kind: ClassVar[str] = "linear"
    gains: tuple[float, ...]
    constant: float

    def __post_init__(self) -> None:
        _coerce(self)

    @property
    def params(self) -> tuple[float, ...]:
        """``(p_1, ..., p_n, c)``."""
        return (*self.gains, self.constant)

    def coefficients(self, num_inputs: int) -> tuple[tuple[float, ...], float]:
        """``(p, c)``; ``p`` must have one entry per input."""
        if len(self.gains) != num_inputs:
            raise ConfigurationError(
                "linear gains", self.gains, f"needs one gain per input ({num_inputs})"
            )
        return self.gains, self.constant

    @classmethod
    def from_params(cls, params: Sequence[float]) -> Linear:
        """Build from ``[p_1 ... p_n c]``."""
        if len(params) < 1:
            raise ConfigurationError("linear params", tuple(params), "needs at least 1 number")
        return cls(tuple(float(p) for p in params[:-1]), float(params[-1]))


MEMBERSHIP_TYPES: dict[str, type[MembershipFunction]] = {
    cls.kind: cls for cls in (Triangular, Trapezoidal, Gaussian, GeneralizedBell, Sigmoid)
}
"""Membership function classes by their toolbox name."""

SUGENO_OUTPUT_TYPES: dict[str, type[SugenoOutput]] = {cls.kind: cls for cls in (Constant, Linear)}
"""Takagi-Sugeno consequent classes by their toolbox name."""
