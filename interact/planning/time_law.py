"""The time law ``s(t)`` that makes a path follow a desired speed (seed 004 eq 13-17).

With the speed measure ``v(P) = sqrt(xdot^2 + ydot^2)`` (eq 14), homogeneous of degree
one (eq 13), ``v(Pd(s(t))) = v(dPd/ds) sdot`` (eq 16), so the desired speed ``v_d(t)`` is
obtained with ``sdot = v_d(t) / v(dPd/ds)`` (eq 17). A path in space (``speed_axes =
3``, :class:`~interact.planning.path3d.SpatialCubicPath`) measures ``v`` on all three
coordinates, ``sqrt(xdot^2 + ydot^2 + zdot^2)``, also of degree one. The law integrates
eq 17 online with a classical Runge-Kutta step per control period (the right-hand side is smooth in
``s`` and ``t``), and stops exactly at the path's end.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from interact.errors import ConfigurationError, check_nonnegative, check_positive
from interact.planning.path import Path, Triple, path_values

__all__ = ["PathSample", "TimeLaw", "TrapezoidalSpeed"]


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
        ramp, cruise_end = self.ramp_time, self.ramp_time + self.cruise_time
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

    The law keeps its own clock, advanced only by :meth:`advance`, so the replanner can
    pause the a-priori path while a temporary trajectory is followed; :meth:`resume`
    then ramps the speed back in (``v_d(t) k(t)``, ``k`` rising linearly from 0 to 1)
    instead of stepping it.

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
        self._ramp_start = -math.inf
        self._ramp_length = 1.0
        self._s_end = path.s_end
        self._duration = speed.duration
        planar_speed = getattr(path, "planar_speed", None)
        self._planar_speed = planar_speed if planar_speed is not None else self._tangent_norm
        self._sampled: tuple[float, float, SampleValues] | None = None
        self._spatial = getattr(path, "speed_axes", 2) == 3

    def _tangent_norm(self, s: float) -> float:
        tangent = self.path.tangent(s)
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
        self._ramp_length = check_positive("ramp_time", ramp_time)
        self.clock -= 0.5 * ramp_time
        self._ramp_start = self.clock
        self._sampled = None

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

    def _creep(self, clock: float) -> float:
        # Past the profile's end with s short of s_end (integration error, or distance
        # lost to a pause), finish at a creep speed instead of jumping to the end.
        return self.creep_speed if clock >= self.speed.duration else 0.0

    def peek(self, duration: float) -> float:
        """``s`` after another ``duration`` seconds, without moving the law."""
        clock, s = self.clock, self.s
        steps = max(1, int(math.ceil(duration / 1e-3)))
        h = duration / steps
        for _ in range(steps):
            s = self._rk4(clock, s, h)
            clock += h
        return min(s, self._s_end)

    def _rk4(self, clock: float, s: float, h: float) -> float:
        # One classical Runge-Kutta step of eq 17, sdot = v_d(t) / v(dPd/ds) with v of
        # eq 14 (the desired speed at the step's three instants computed once each).
        speed, norm, floor, end = self._speed, self._planar_speed, self.min_path_speed, self._s_end
        start, middle, finish = speed(clock), speed(clock + 0.5 * h), speed(clock + h)
        k1 = start / max(norm(s if s < end else end), floor)
        s2 = s + 0.5 * h * k1
        k2 = middle / max(norm(s2 if s2 < end else end), floor)
        s3 = s + 0.5 * h * k2
        k3 = middle / max(norm(s3 if s3 < end else end), floor)
        s4 = s + h * k3
        k4 = finish / max(norm(s4 if s4 < end else end), floor)
        return s + h * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0

    def advance(self, dt: float) -> None:
        """Move the law's clock by ``dt`` (s) and ``s`` along eq 17."""
        if self.finished:
            self.clock += dt
            return
        self.s = min(self._rk4(self.clock, self.s, dt), self._s_end)
        self.clock += dt
        if self.s >= self._s_end - 1e-12:
            self.s = self._s_end

    def jump_to(self, s: float, clock: float) -> None:
        """Set ``s`` and the clock (used when a detour hands back further along)."""
        self.s = min(max(s, self.path.s_start), self._s_end)
        self.clock = clock
        self._sampled = None

    def sample(self) -> PathSample:
        """Pose, ``Pdot = P' sdot`` and ``Pddot = P'' sdot^2 + P' sddot`` at the current s."""
        s, pose, velocity, acceleration = self.sample_values()
        return PathSample(s, np.array(pose), np.array(velocity), np.array(acceleration))

    def sample_values(self) -> SampleValues:
        """:meth:`sample` as floats ``(s, pose, velocity, acceleration)``.

        Computed once per state of the law (the replanner asks several times a period).
        """
        s, clock = self.s, self.clock
        cached = self._sampled
        if cached is not None and cached[0] == s and cached[1] == clock:
            return cached[2]
        pose, tangent, second = path_values(self.path, s)
        if self.finished:
            values: SampleValues = (s, pose, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        else:
            along = tangent[0] * second[0] + tangent[1] * second[1]  # P' . P'' (seed 004 eq 17)
            if self._spatial:
                norm = max(math.hypot(*tangent), self.min_path_speed)
                along += tangent[2] * second[2]
            else:
                norm = max(math.hypot(tangent[0], tangent[1]), self.min_path_speed)
            scale, scale_rate = self._scale(clock)
            speed = self.speed(clock) * scale
            speed_rate = self.speed.derivative(clock) * scale + self.speed(clock) * scale_rate
            creep = self._creep(clock)
            if creep > speed:
                speed, speed_rate = creep, 0.0
            sdot = speed / norm
            # d/dt of eq 17: sddot = vdot_d / |P'| - v_d (P' . P'') sdot / |P'|^3.
            sddot = speed_rate / norm - speed * along * sdot / norm**3
            sdot2 = sdot * sdot
            velocity = (tangent[0] * sdot, tangent[1] * sdot, tangent[2] * sdot)
            acceleration = (
                second[0] * sdot2 + tangent[0] * sddot,
                second[1] * sdot2 + tangent[1] * sddot,
                second[2] * sdot2 + tangent[2] * sddot,
            )
            values = (s, pose, velocity, acceleration)
        self._sampled = (s, clock, values)
        return values


SampleValues = tuple[float, Triple, Triple, Triple]
"""``(s, pose, velocity, acceleration)`` of :meth:`TimeLaw.sample_values`, as floats."""
