"""The control laws C1 and C2 of seed 004 (eq 32-39): small objects the hybrid scheme composes.

Each law maps an error ``x1`` and its rate ``x2`` (vectors, one entry per task
coordinate) to an auxiliary acceleration input. They know nothing of robots or
contact; the gripper modules reuse them.

* :class:`PD` — eq 32: ``y = Kp x1 + Kd x2``.
* :class:`FirstOrderSlidingMode` — eq 33-34: ``s = x2 + beta x1``, ``y = U_M sign(s)``,
  with an optional boundary layer ``sat(s / w)``.
* :class:`SuboptimalSlidingMode` — eq 36 (Bartolini, Ferrara & Usai, IEEE TAC 1998):
  the sub-optimal second-order algorithm ``w = alpha U_M sign(s - s_M / 2)`` drives the
  derivative of the output, ``y = integral of w``, so the output (and the torque) is
  continuous. ``s_M`` is the last extremal value of ``s``, found from sign changes of
  its increment; ``alpha = alpha*`` when ``(s - s_M/2)(s_M - s) > 0``, else 1.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

import numpy as np

from interact.errors import ConfigurationError, check_positive

__all__ = ["FirstOrderSlidingMode", "Law", "PD", "SuboptimalSlidingMode"]

Values = Sequence[float] | np.ndarray


def _gains(name: str, value: np.ndarray | float, size: int, positive: bool) -> np.ndarray:
    array = np.broadcast_to(np.asarray(value, dtype=float), (size,)).copy()
    bad = array <= 0.0 if positive else array < 0.0
    if np.any(bad) or not np.all(np.isfinite(array)):
        raise ConfigurationError(
            name, array.tolist(), "must be finite and " + ("> 0" if positive else ">= 0")
        )
    array.flags.writeable = False  # the laws keep float copies for their hot path
    return array


def _floats(values: Values) -> list[float]:
    return values.tolist() if isinstance(values, np.ndarray) else [float(v) for v in values]


def _sign(value: float) -> float:
    return 1.0 if value > 0.0 else (-1.0 if value < 0.0 else 0.0)


class Law(Protocol):
    """An error-feedback law: ``y = law(x1, x2)``, called once per control period.

    A law may also offer ``step_values(error, error_rate) -> list[float]``, the same
    step on lists of floats (what the hybrid controller calls; the shipped laws do).
    """

    def reset(self, output: np.ndarray | None = None) -> None:
        """Forget internal state; start an integrated output at ``output``.

        The hybrid scheme uses it for a bumpless transfer when it switches loops.
        """
        ...

    def __call__(self, error: np.ndarray, error_rate: np.ndarray) -> np.ndarray:
        """Return the output for error ``x1`` and its rate ``x2``."""
        ...

    def project(self, selection: np.ndarray) -> None:
        """Keep only the part of any internal output state that ``selection`` passes."""
        ...


class PD:
    """Proportional-derivative law, eq 32: ``y = Kp x1 + Kd x2``.

    Args:
        kp: Proportional gains (1/s^2), > 0, one per coordinate or a scalar.
        kd: Derivative gains (1/s), >= 0.
        size: Number of coordinates.
    """

    def __init__(self, kp: np.ndarray | float, kd: np.ndarray | float, size: int = 3):
        self.kp = _gains("kp", kp, size, positive=True)
        self.kd = _gains("kd", kd, size, positive=False)
        self._gains = list(zip(self.kp.tolist(), self.kd.tolist(), strict=True))

    @classmethod
    def critically_damped(cls, bandwidth: float, size: int = 3) -> PD:
        """``Kp = w^2``, ``Kd = 2 w``: a double closed-loop pole at ``-w`` (rad/s)."""
        check_positive("bandwidth", bandwidth)
        return cls(bandwidth**2, 2.0 * bandwidth, size)

    def reset(self, output: np.ndarray | None = None) -> None:
        """Stateless: its output depends on the present error only."""

    def project(self, selection: np.ndarray) -> None:
        """Stateless: nothing to project."""

    def project_diagonal(self, keep: Sequence[bool]) -> None:
        """Stateless: nothing to project."""

    def __call__(self, error: Values, error_rate: Values) -> np.ndarray:
        """Eq 32."""
        return np.array(self.step_values(_floats(error), _floats(error_rate)))

    def step_values(self, error: list[float], error_rate: list[float]) -> list[float]:
        """Eq 32 on lists of floats."""
        return [
            kp * e + kd * r for (kp, kd), e, r in zip(self._gains, error, error_rate, strict=True)
        ]


class FirstOrderSlidingMode:
    """Conventional sliding mode, eq 33-34: ``s = x2 + beta x1``, ``y = U_M sign(s)``.

    Args:
        beta: Sliding-surface slope (1/s), > 0: on ``s = 0`` the error decays as
            ``exp(-beta t)``.
        amplitude: ``U_M`` (output units), > 0, must exceed the bound of the uncertain
            term ``eta`` of eq 25 (sec VI-D.2).
        boundary_layer: ``w`` (units of s) >= 0, per coordinate or scalar; 0 is the
            paper's pure sign, ``w > 0`` replaces ``sign(s)`` by ``sat(s / w)``.
        size: Number of coordinates.
    """

    def __init__(
        self,
        beta: np.ndarray | float,
        amplitude: np.ndarray | float,
        boundary_layer: np.ndarray | float = 0.0,
        size: int = 3,
    ):
        self.beta = _gains("beta", beta, size, positive=True)
        self.amplitude = _gains("amplitude", amplitude, size, positive=True)
        self.boundary_layer = _gains("boundary_layer", boundary_layer, size, positive=False)
        self._gains = list(
            zip(
                self.beta.tolist(),
                self.amplitude.tolist(),
                self.boundary_layer.tolist(),
                strict=True,
            )
        )

    def reset(self, output: np.ndarray | None = None) -> None:
        """Stateless: its output depends on the present error only."""

    def project(self, selection: np.ndarray) -> None:
        """Stateless: nothing to project."""

    def project_diagonal(self, keep: Sequence[bool]) -> None:
        """Stateless: nothing to project."""

    def surface(self, error: np.ndarray, error_rate: np.ndarray) -> np.ndarray:
        """Eq 33: ``s = x2 + beta x1``."""
        return error_rate + self.beta * error

    def __call__(self, error: Values, error_rate: Values) -> np.ndarray:
        """Eq 34."""
        return np.array(self.step_values(_floats(error), _floats(error_rate)))

    def step_values(self, error: list[float], error_rate: list[float]) -> list[float]:
        """Eq 33-34 on lists of floats."""
        out = []
        for (beta, amplitude, layer), e, r in zip(self._gains, error, error_rate, strict=True):
            s = r + beta * e  # eq 33
            if layer > 0.0:
                out.append(amplitude * min(max(s / layer, -1.0), 1.0))
            else:
                out.append(amplitude * _sign(s))  # eq 34
        return out


class SuboptimalSlidingMode:
    """Sub-optimal second-order sliding mode, eq 36-39, on the output's derivative.

    With ``s = x2 + beta x1`` of relative degree one in the output ``y``, the
    discontinuous ``w = alpha U_M sign(s - s_M/2)`` acts on ``dy/dt`` (relative degree
    two), and ``y`` is its integral over the control period, clamped to
    ``output_limit`` (anti-windup).

    Convergence conditions (Bartolini, Ferrara & Usai 1998) for
    ``sddot = f + g w`` with ``|f| <= F`` and ``0 < G_m <= g <= G_M``, checked here:
    ``alpha*`` in ``(0, 1] and (0, 3 G_m / G_M)``, and
    ``U_M > max(F / (alpha* G_m), 4 F / (3 G_m - alpha* G_M))``.

    Args:
        beta: Sliding-surface slope (1/s), > 0.
        amplitude: ``U_M`` (output units per second), > 0.
        alpha_star: ``alpha*``.
        period: The control period (s), the integration step of ``y``.
        disturbance_bound: ``F`` (output units per second), >= 0, per coordinate or scalar.
        gain_bounds: ``(G_m, G_M)``; (1, 1) when the output enters exactly.
        output_limit: Clamp of the integrated output (per coordinate or scalar), > 0.
        extremum_hysteresis: ``epsilon`` (units of s), >= 0. With 0, ``s_M`` is updated
            at every sign change of the increment of ``s`` (the algorithm as published);
            on a measured, noisy ``s`` that fires every sample. With ``epsilon > 0`` an
            extremum is registered only once ``s`` has turned back from it by more than
            ``epsilon`` (a peak detector with hysteresis; set it a few noise sigmas).
        size: Number of coordinates.

    Raises:
        ConfigurationError: If ``alpha*`` or ``U_M`` violate the conditions.
    """

    def __init__(
        self,
        beta: np.ndarray | float,
        amplitude: np.ndarray | float,
        alpha_star: float,
        period: float,
        disturbance_bound: np.ndarray | float,
        gain_bounds: tuple[float, float] = (1.0, 1.0),
        output_limit: np.ndarray | float = np.inf,
        extremum_hysteresis: np.ndarray | float = 0.0,
        size: int = 3,
    ):
        self.beta = _gains("beta", beta, size, positive=True)
        self.amplitude = _gains("amplitude", amplitude, size, positive=True)
        self.hysteresis = _gains("extremum_hysteresis", extremum_hysteresis, size, positive=False)
        self.period = check_positive("period", period)
        bound = _gains("disturbance_bound", disturbance_bound, size, positive=False)
        g_min, g_max = (float(g) for g in gain_bounds)
        if not 0.0 < g_min <= g_max:
            raise ConfigurationError("gain_bounds", gain_bounds, "need 0 < G_m <= G_M")
        if not (0.0 < alpha_star <= 1.0 and alpha_star < 3.0 * g_min / g_max):
            raise ConfigurationError(
                "alpha_star",
                alpha_star,
                f"must lie in (0, 1] and below 3 G_m / G_M = {3 * g_min / g_max:.3g}",
            )
        required = np.maximum(
            bound / (alpha_star * g_min), 4.0 * bound / (3.0 * g_min - alpha_star * g_max)
        )
        if np.any(self.amplitude <= required):
            raise ConfigurationError(
                "amplitude",
                self.amplitude.tolist(),
                "U_M must exceed max(F/(a* G_m), 4F/(3G_m - a* G_M)) = "
                f"{np.round(required, 4).tolist()}",
            )
        self.alpha_star = float(alpha_star)
        self.output_limit = np.broadcast_to(np.asarray(output_limit, dtype=float), (size,)).copy()
        if not np.all(self.output_limit > 0.0):
            raise ConfigurationError("output_limit", output_limit, "must be > 0")
        self.output_limit.flags.writeable = False
        self.size = size
        self._gains = list(
            zip(
                self.beta.tolist(),
                self.amplitude.tolist(),
                self.hysteresis.tolist(),
                self.output_limit.tolist(),
                strict=True,
            )
        )
        self.reset()

    @property
    def output(self) -> np.ndarray:
        """The integrated output ``y`` (output units)."""
        return np.array(self._output)

    @property
    def s_max(self) -> np.ndarray:
        """``s_M``: the last extremal value of ``s`` per coordinate."""
        return np.array(self._s_max)

    def reset(self, output: np.ndarray | None = None) -> None:
        """Clear the extremum memory; start the integrated output at ``output`` (or 0)."""
        self._output = [0.0] * self.size if output is None else _floats(output)
        self._previous_s: list[float] | None = None
        self._direction = [0.0] * self.size  # +1 rising, -1 falling, 0 not yet known
        self._running = [0.0] * self.size  # the extreme value since the last extremum
        self._s_max = [0.0] * self.size

    def project(self, selection: np.ndarray) -> None:
        """Eq 37/39: keep the integrated output in the directions now controlled.

        Without this the integrator keeps accumulating along directions the projector
        removes (``s`` is zero there but ``s_M`` is not), and the stored output hits the
        plant at the next switch of the projector.
        """
        output = self._output
        self._output = [
            sum(entry * value for entry, value in zip(row, output, strict=True))
            for row in selection.tolist()
        ]

    def project_diagonal(self, keep: Sequence[bool]) -> None:
        """:meth:`project` for a diagonal 0/1 selection: zero the channels not kept."""
        self._output = [
            value if kept else 0.0 for value, kept in zip(self._output, keep, strict=True)
        ]

    def surface(self, error: np.ndarray, error_rate: np.ndarray) -> np.ndarray:
        """Eq 36: ``s = x2 + beta x1``."""
        return error_rate + self.beta * error

    def _update_extremum(self, s: Values) -> None:
        """Register ``s`` in the peak detector that finds ``s_M`` (see ``extremum_hysteresis``)."""
        values = _floats(s)
        previous = self._previous_s
        if previous is None:
            self._s_max, self._running, self._previous_s = list(values), list(values), list(values)
            return
        for i, (value, (_, _, hysteresis, _)) in enumerate(zip(values, self._gains, strict=True)):
            direction, running = self._direction[i], self._running[i]
            # Follow the running extreme in the current direction of travel.
            if direction > 0.0:
                running = max(running, value)
            elif direction < 0.0:
                running = min(running, value)
            # s has turned back from it (by more than epsilon): that extreme is s_M.
            turned_down = direction > 0.0 and value < running - hysteresis and value < previous[i]
            turned_up = direction < 0.0 and value > running + hysteresis and value > previous[i]
            if turned_down or turned_up:
                self._s_max[i] = running
            if direction == 0.0 and abs(value - running) > hysteresis:
                direction = _sign(value - running)
            elif turned_down:
                direction = -1.0
            elif turned_up:
                direction = 1.0
            self._direction[i] = direction
            self._running[i] = value if (turned_down or turned_up) else running
        self._previous_s = list(values)

    def __call__(self, error: Values, error_rate: Values) -> np.ndarray:
        """One period: eq 36 on the derivative, then integrate (eq 37/39 project outside)."""
        return np.array(self.step_values(_floats(error), _floats(error_rate)))

    def step_values(self, error: list[float], error_rate: list[float]) -> list[float]:
        """:meth:`__call__` on lists of floats."""
        surface = [
            r + beta * e
            for (beta, _, _, _), e, r in zip(self._gains, error, error_rate, strict=True)
        ]  # eq 36
        self._update_extremum(surface)
        period, alpha_star = self.period, self.alpha_star
        output = []
        for s, s_max, y, (_, amplitude, _, limit) in zip(
            surface, self._s_max, self._output, self._gains, strict=True
        ):
            half = 0.5 * s_max
            alpha = alpha_star if (s - half) * (s_max - s) > 0.0 else 1.0
            y = y + period * (alpha * amplitude * _sign(s - half))
            output.append(min(max(y, -limit), limit))
        self._output = output
        return list(output)
