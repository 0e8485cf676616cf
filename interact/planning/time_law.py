"""The time law ``s(t)`` that makes a path follow a desired speed (seed 004 eq 13-17).

With the speed measure ``v(P) = sqrt(xdot^2 + ydot^2)`` (eq 14), homogeneous of degree
one (eq 13), ``v(Pd(s(t))) = v(dPd/ds) sdot`` (eq 16), so the desired speed ``v_d(t)`` is
obtained with ``sdot = v_d(t) / v(dPd/ds)`` (eq 17). A path in space (``speed_axes =
3``, :class:`~interact.planning.path3d.SpatialCubicPath`) measures ``v`` on all three
coordinates, ``sqrt(xdot^2 + ydot^2 + zdot^2)``, also of degree one. The law integrates
eq 17 online with a classical Runge-Kutta step per control period (the right-hand side is smooth in
``s`` and ``t``), and stops exactly at the path's end. The a-priori case, a planar
:class:`~interact.planning.path.CubicPath` at a :class:`TrapezoidalSpeed`, samples and
steps in compiled code (:mod:`interact.planning.time_law_kernel`, the same arithmetic).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial

import numpy as np

from interact.errors import ConfigurationError, check_nonnegative, check_positive
from interact.planning import time_law_kernel
from interact.planning.path import CubicPath, Path, Triple, values_function

__all__ = ["PathSample", "TimeLaw", "TrapezoidalSpeed"]

_ZERO: Triple = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class TrapezoidalSpeed:
    """A desired speed ``v_d(t)``: ramp from ``initial`` to ``cruise``, cruise, ramp to 0.

    The ramps are linear and last ``ramp_time``; the cruise lasts whatever makes the
    area under ``v_d`` equal ``length``, so that the path ends when the speed does.

    Args:
        length: Distance to cover (m), > 0.
        cruise: Cruise speed (m/s), > 0.
        ramp_time: Duration of each ramp (s), > 0.
        initial: Speed at t = 0 (m/s), in [0, cruise].
    """

    length: float
    cruise: float
    ramp_time: float
    initial: float = 0.0

    def __post_init__(self) -> None:
        check_positive("length", self.length)
        check_positive("cruise", self.cruise)
        check_positive("ramp_time", self.ramp_time)
        check_nonnegative("initial", self.initial)
        if self.initial > self.cruise:
            raise ConfigurationError(
                "initial", self.initial, f"must not exceed cruise {self.cruise}"
            )
        ramps = self._ramp_distance()
        if ramps > self.length:
            raise ConfigurationError(
                "length",
                self.length,
                f"is shorter than the two ramps ({ramps:.4g} m): lower cruise or ramp_time",
            )
        self._set_cruise_time((self.length - ramps) / self.cruise)

    def _set_cruise_time(self, value: float) -> None:
        object.__setattr__(self, "_cruise_time", value)

    def _ramp_distance(self) -> float:
        return 0.5 * (self.initial + 2.0 * self.cruise) * self.ramp_time

    @property
    def cruise_time(self) -> float:
        """Duration of the constant-speed part (s)."""
        return float(self._cruise_time)  # type: ignore[attr-defined]

    @property
    def duration(self) -> float:
        """Time to cover ``length`` (s)."""
        return 2.0 * self.ramp_time + self.cruise_time

    def __call__(self, t: float) -> float:
        """``v_d(t)`` (m/s)."""
        ramp = self.ramp_time
        cruise_end = ramp + self._cruise_time  # type: ignore[attr-defined]
        if t <= 0.0:
            return self.initial
        if t < ramp:
            return self.initial + (self.cruise - self.initial) * t / ramp
        if t < cruise_end:
            return self.cruise
        if t < cruise_end + ramp:
            return self.cruise * (1.0 - (t - cruise_end) / ramp)
        return 0.0

    def derivative(self, t: float) -> float:
        """``dv_d/dt`` (m/s^2)."""
        ramp = self.ramp_time
        cruise_end = ramp + self._cruise_time  # type: ignore[attr-defined]
        if 0.0 < t < ramp:
            return (self.cruise - self.initial) / ramp
        if cruise_end < t < cruise_end + ramp:
            return -self.cruise / ramp
        return 0.0


@dataclass(frozen=True)
class PathSample:
    """The reference at one instant: pose, velocity, acceleration (task space)."""

    s: float
    pose: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray


class TimeLaw:
    """Eq 17 integrated online: ``s(t)`` such that the path speed is ``v_d(t)``.

    The law keeps its own clock, advanced only by :meth:`advance` (:meth:`step_values`
    samples, then advances), so the replanner can pause the a-priori path while a
    temporary trajectory is followed; :meth:`resume` then ramps the speed back in
    (``v_d(t) k(t)``, ``k`` rising linearly from 0 to 1) instead of stepping it. A planar
    :class:`~interact.planning.path.CubicPath` (not a subclass) at a
    :class:`TrapezoidalSpeed` runs compiled; any other path or speed law in Python.

    Args:
        path: The path.
        speed: The desired speed ``v_d`` as a function of the law's clock (s -> m/s).
        min_path_speed: Floor on ``v(dP/ds)`` (m per unit s) so eq 17 stays finite where
            a path has a cusp; paths here never reach it.
        creep_speed: Speed (m/s) at which a path still short of its end after the
            profile's duration finishes.
    """

    def __init__(
        self,
        path: Path,
        speed: TrapezoidalSpeed,
        min_path_speed: float = 1e-9,
        creep_speed: float = 2e-3,
    ):
        self.path = path
        self.speed = speed
        self.min_path_speed = check_positive("min_path_speed", min_path_speed)
        self.creep_speed = check_positive("creep_speed", creep_speed)
        self.clock = 0.0
        self.s = path.s_start
        self._s_end = path.s_end
        self._duration = speed.duration
        self._values = values_function(path)
        self._spatial = getattr(path, "speed_axes", 2) == 3
        planar_speed = getattr(path, "planar_speed", None)
        self._planar_speed = planar_speed if planar_speed is not None else self._tangent_norm
        # The last sample, its (s, clock) and eq 17's sdot there: see sample_values, advance
        self._sampled_at: tuple[float, float] | None = None
        self._sampled: tuple[SampleValues, float] = ((0.0, _ZERO, _ZERO, _ZERO), 0.0)
        self._kernel = self._compiled_parameters()
        self._sample: Callable[[float, float], _Moving] = self._moving_sample
        self._rk4: Callable[[float, float, float, float], float] = self._python_rk4
        if self._kernel is not None:
            self._sample = partial(time_law_kernel.sample, self._kernel)
            self._rk4 = partial(time_law_kernel.rk4_step, self._kernel)
        self._set_ramp(-math.inf, 1.0)  # none yet

    def _compiled_parameters(self) -> np.ndarray | None:
        """Return the compiled law's parameters for a planar cubic at a trapezoidal speed.

        None for any other path or speed law: the law stays in Python.
        """
        path, speed = self.path, self.speed
        if type(path) is not CubicPath or type(speed) is not TrapezoidalSpeed:
            return None
        profile = (speed.initial, speed.cruise, speed.ramp_time, speed.cruise_time)
        return time_law_kernel.parameters(
            path, profile, self._duration, self.creep_speed, self.min_path_speed
        )

    def _tangent_norm(self, s: float) -> float:
        """``v(dP/ds)`` of eq 14 from ``path.tangent`` (a path without ``planar_speed``)."""
        tangent = self.path.tangent(s)
        if self._spatial:
            return math.hypot(float(tangent[0]), float(tangent[1]), float(tangent[2]))
        return math.hypot(float(tangent[0]), float(tangent[1]))

    @property
    def finished(self) -> bool:
        """True once ``s`` has reached the end of the path."""
        return self.s >= self._s_end

    def resume(self, ramp_time: float) -> None:
        """Ramp the speed in from zero over ``ramp_time`` s from the current clock.

        The clock steps back by half the ramp, which gives back the distance a linear
        ramp loses at constant speed, so the path still ends when the profile does.
        """
        check_positive("ramp_time", ramp_time)
        self.clock -= 0.5 * ramp_time
        self._set_ramp(self.clock, ramp_time)
        self._sampled_at = None

    def _set_ramp(self, start: float, length: float) -> None:
        """Start the resume ramp at ``start`` (the law's clock, s), ``length`` s long."""
        self._ramp_start, self._ramp_length = start, length
        if self._kernel is not None:
            self._kernel[time_law_kernel.RAMP_START] = start
            self._kernel[time_law_kernel.RAMP_LENGTH] = length

    def _scale(self, clock: float) -> tuple[float, float]:
        """Return the resume factor ``k`` and its rate ``dk/dt``."""
        progress = (clock - self._ramp_start) / self._ramp_length
        if progress >= 1.0:
            return 1.0, 0.0
        return max(progress, 0.0), 1.0 / self._ramp_length

    def _speed(self, clock: float) -> float:
        """``v_d k`` at ``clock`` (m/s), or the creep speed past the profile if larger."""
        speed = self.speed(clock)
        progress = (clock - self._ramp_start) / self._ramp_length
        if progress < 1.0:
            speed *= progress if progress > 0.0 else 0.0
        if speed < self.creep_speed and clock >= self._duration:
            return self.creep_speed
        return speed

    def peek(self, duration: float) -> float:
        """``s`` after another ``duration`` seconds, without moving the law."""
        clock, s = self.clock, self.s
        steps = max(1, int(math.ceil(duration / 1e-3)))
        h = duration / steps
        for _ in range(steps):
            s = self._rk4(clock, s, h, self._rate(clock, s))
            clock += h
        return min(s, self._s_end)

    def _rate(self, clock: float, s: float) -> float:
        """Eq 17: ``sdot = v_d(t) / v(dPd/ds)`` (per s), with ``v`` of eq 14 floored."""
        end = self._s_end
        return self._speed(clock) / max(
            self._planar_speed(s if s < end else end), self.min_path_speed
        )

    def _python_rk4(self, clock: float, s: float, h: float, k1: float) -> float:
        # One classical Runge-Kutta step of eq 17, sdot = v_d(t) / v(dPd/ds) with v of
        # eq 14, from its first stage k1 = sdot(clock, s) (the desired speed at the
        # step's two later instants computed once each).
        speed, norm, floor, end = self._speed, self._planar_speed, self.min_path_speed, self._s_end
        middle, finish = speed(clock + 0.5 * h), speed(clock + h)
        s2 = s + 0.5 * h * k1
        k2 = middle / max(norm(s2 if s2 < end else end), floor)
        s3 = s + 0.5 * h * k2
        k3 = middle / max(norm(s3 if s3 < end else end), floor)
        s4 = s + h * k3
        k4 = finish / max(norm(s4 if s4 < end else end), floor)
        return s + h * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0

    def advance(self, dt: float) -> None:
        """Move the law's clock by ``dt`` (s) and ``s`` along eq 17.

        Eq 17's ``sdot`` at the current state, RK4's first stage, is the sample's when
        :meth:`sample_values` has been asked at this state (the replanner always has).
        """
        s, clock, end = self.s, self.clock, self._s_end
        self.clock = clock + dt
        if s >= end:
            return
        rate = self._sampled[1] if self._sampled_at == (s, clock) else self._rate(clock, s)
        self._move_to(self._rk4(clock, s, dt, rate))

    def step_values(self, dt: float) -> SampleValues:
        """:meth:`sample_values`, then :meth:`advance` by ``dt`` (s): one control period.

        A compiled law does both in one call when the sample is not cached yet.
        """
        s, clock = self.s, self.clock
        if self._kernel is not None and s < self._s_end and self._sampled_at != (s, clock):
            pose, velocity, acceleration, self.s = time_law_kernel.sample_and_step(
                self._kernel, s, clock, dt
            )
            self.clock = clock + dt
            return s, pose, velocity, acceleration
        values = self.sample_values()
        self.advance(dt)
        return values

    def _move_to(self, s: float) -> None:
        """Set ``s`` from a step's result: not past the end, and onto it within 1e-12."""
        end = self._s_end
        s = min(s, end)
        self.s = end if s >= end - 1e-12 else s

    def jump_to(self, s: float, clock: float) -> None:
        """Set ``s`` and the clock (used when a detour hands back further along)."""
        self.s = min(max(s, self.path.s_start), self._s_end)
        self.clock = clock
        self._sampled_at = None

    def sample(self) -> PathSample:
        """Pose, ``Pdot = P' sdot`` and ``Pddot = P'' sdot^2 + P' sddot`` at the current s."""
        s, pose, velocity, acceleration = self.sample_values()
        return PathSample(s, np.array(pose), np.array(velocity), np.array(acceleration))

    def sample_values(self) -> SampleValues:
        """:meth:`sample` as floats ``(s, pose, velocity, acceleration)``.

        Computed once per state of the law (the replanner asks several times a period).
        """
        s, clock = self.s, self.clock
        if self._sampled_at == (s, clock):
            return self._sampled[0]
        if s >= self._s_end:
            values: SampleValues = (s, self._values(s)[0], _ZERO, _ZERO)
            sdot = 0.0
        else:
            pose, velocity, acceleration, sdot = self._sample(s, clock)
            values = (s, pose, velocity, acceleration)
        self._sampled_at, self._sampled = (s, clock), (values, sdot)
        return values

    def _moving_sample(self, s: float, clock: float) -> _Moving:
        """Pose, velocity, acceleration and eq 17's ``sdot`` at ``s < s_end``."""
        pose, tangent, second = self._values(s)
        along = tangent[0] * second[0] + tangent[1] * second[1]  # P' . P'' (seed 004 eq 17)
        if self._spatial:
            norm = max(math.hypot(*tangent), self.min_path_speed)
            along += tangent[2] * second[2]
        else:
            norm = max(math.hypot(tangent[0], tangent[1]), self.min_path_speed)
        speed, speed_rate = self._speed_and_rate(clock)
        sdot = speed / norm  # eq 17
        # d/dt of eq 17: sddot = vdot_d / |P'| - v_d (P' . P'') sdot / |P'|^3.
        sddot = speed_rate / norm - speed * along * sdot / norm**3
        sdot2 = sdot * sdot
        velocity = (tangent[0] * sdot, tangent[1] * sdot, tangent[2] * sdot)
        acceleration = (
            second[0] * sdot2 + tangent[0] * sddot,
            second[1] * sdot2 + tangent[1] * sddot,
            second[2] * sdot2 + tangent[2] * sddot,
        )
        return pose, velocity, acceleration, sdot

    def _speed_and_rate(self, clock: float) -> tuple[float, float]:
        """``v_d k`` (m/s) and its time derivative (m/s^2), or the creep speed and 0."""
        scale, scale_rate = self._scale(clock)
        desired = self.speed(clock)
        speed = desired * scale
        if speed < self.creep_speed and clock >= self._duration:
            # Past the profile's end with s short of s_end (integration error, or
            # distance lost to a pause), finish at a creep speed instead of jumping.
            return self.creep_speed, 0.0
        return speed, self.speed.derivative(clock) * scale + desired * scale_rate


SampleValues = tuple[float, Triple, Triple, Triple]
"""``(s, pose, velocity, acceleration)`` of :meth:`TimeLaw.sample_values`, as floats."""
_Moving = tuple[Triple, Triple, Triple, float]
"""Pose, velocity, acceleration and eq 17's ``sdot``: a sample short of the path's end."""
