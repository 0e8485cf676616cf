"""Real-time modification of the a-priori trajectory (seed 004 sec V-A).

The replanner decides, at every control period, which reference the hybrid controller
tracks and whether the force loop is on. Its modes:

* ``FREE``: position control on the a-priori path ``Pd(s(t))`` (``Sigma_p = I``, ``p = 0``);
* ``CONTACT``: hybrid control on ``Pd(s(t))`` (``Sigma_p = r r^T``, ``p = 1``);
* ``RETURN``: position control on a straight temporary trajectory from ``P(T)`` to
  ``Pd(s(T))``;
* ``DETOUR``: hybrid control on a straight temporary trajectory from ``P(T)`` to
  ``Pd(s(T + delta))``.

Events (each logged with its time):

1. vanishing contact (sec V-A.1): in CONTACT or DETOUR, ``R < R_th`` for N samples ->
   RETURN, which ends on ``R > R_TH`` (-> CONTACT) or within ``arrival_tolerance`` of
   ``Pd(s(T))`` (-> FREE);
2. alignment (sec V-A.2): in CONTACT, ``Pdot_r`` points into the surface within
   ``alignment_angle`` of the force direction -> DETOUR towards ``Pd(s(T + delta))``;
3. fast direction change (sec V-A.3): in CONTACT or DETOUR, ``|phidot_hat| > V_max``
   (eq 19-21) -> RETURN, kept for at least ``jump_dwell`` and until ``|phidot_hat|`` is
   back within ``V_max``;
4. ``path_crossed`` (sec I's hand-back): in CONTACT, ``[sin phi, cos phi] . (Pd - P) <
   -crossing_margin`` (the path lies on the free side of the surface) -> RETURN.

While a temporary trajectory is followed the a-priori law is paused at ``s(T)``; a
detour hands back at ``s(T + delta)``. In space (a path with ``speed_axes = 3``) the same
events act on ``P = [x, y, z]`` with the push direction a unit 3-vector ``n`` and
``|ndot|`` for ``|phidot|`` (:meth:`Replanner.update_push`). Why: docs/design/replanner.md.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from enum import Enum
from typing import NamedTuple

import numpy as np

from interact.errors import check_nonnegative, check_positive
from interact.planning.path import Path, StraightSegment, Triple
from interact.planning.path3d import SpatialStraightSegment
from interact.planning.time_law import TimeLaw, TrapezoidalSpeed

__all__ = ["Mode", "ReplanEvent", "Reference", "ReferenceValues", "Replanner"]

_ZERO: Triple = (0.0, 0.0, 0.0)


class Mode(Enum):
    """What the controller is doing."""

    FREE = "free"
    CONTACT = "contact"
    RETURN = "return"
    DETOUR = "detour"

    @property
    def hybrid(self) -> bool:
        """True when the force loop is on (``p = 1``, ``Sigma_p = r r^T``)."""
        return self in (Mode.CONTACT, Mode.DETOUR)


# The modes as module constants: the replanner compares its mode several times a period,
# and reading an Enum member off its class costs about as much as a function call.
_FREE, _CONTACT, _RETURN, _DETOUR = Mode.FREE, Mode.CONTACT, Mode.RETURN, Mode.DETOUR


@dataclass(frozen=True)
class ReplanEvent:
    """One replanning event.

    Attributes:
        time: When it happened (s).
        kind: ``contact_detected``, ``contact_lost`` (event 1), ``contact_regained``,
            ``path_rejoined``, ``rejoin_timeout``, ``path_crossed``, ``alignment`` (event 2),
            ``direction_jump`` (event 3), ``detour_done``.
        mode: The mode entered.
        pose: The tip pose ``P(T)`` at the event.
    """

    time: float
    kind: str
    mode: Mode
    pose: tuple[float, float, float]


class ReferenceValues(NamedTuple):
    """:class:`Reference` as floats: what :meth:`Replanner.update_values` returns."""

    pose: Triple
    velocity: Triple
    acceleration: Triple
    mode: Mode
    s: float


# ReferenceValues built with tuple.__new__ directly, once a period: the NamedTuple's
# own __new__ is a Python function that does the same.
_new_tuple = tuple.__new__


@dataclass(frozen=True)
class Reference:
    """The reference for one control period.

    Attributes:
        pose, velocity, acceleration: ``P_r``, ``Pdot_r``, ``Pddot_r`` (task space).
        mode: The replanner's mode (``mode.hybrid`` switches the force loop on).
        s: The a-priori path parameter.
    """

    pose: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    mode: Mode
    s: float


class Replanner:
    """The event logic of seed 004 sec V-A around an a-priori path and its time law.

    Args:
        path: The a-priori path ``Pd(s)``.
        speed: Its desired speed profile ``v_d(t)``.
        period: The control period (s).
        temporary_speed: Cruise speed of temporary trajectories (m/s).
        temporary_ramp: Ramp time of their speed profile (s).
        arrival_tolerance: "small vicinity" of ``Pd(s(T))`` that ends a RETURN (m).
        alignment_angle: Half-angle of the alignment cone of event 2 (rad).
        lookahead: ``delta`` of event 2 (s).
        max_direction_rate: ``V_max`` of event 3 (rad/s).
        jump_dwell: Minimum time in RETURN after event 3 (s).
        crossing_margin: How far (m) the a-priori reference must be on the free side of
            the surface to count as crossing it.
        rejoin_timeout: A RETURN whose segment has ended hands back to the a-priori
            path after this long even if ``P`` is not within ``arrival_tolerance`` (joint
            stiction can hold the tip a few mm short; the paper leaves this case open).
    """

    def __init__(
        self,
        path: Path,
        speed: TrapezoidalSpeed,
        period: float = 1e-3,
        temporary_speed: float = 0.05,
        temporary_ramp: float = 0.1,
        arrival_tolerance: float = 2e-3,
        alignment_angle: float = math.radians(12.0),
        lookahead: float = 0.5,
        max_direction_rate: float = 2.0,
        jump_dwell: float = 0.1,
        crossing_margin: float = 1e-3,
        rejoin_timeout: float = 0.5,
    ):
        self.path = path
        self.speed = speed
        self.period = check_positive("period", period)
        self.temporary_speed = check_positive("temporary_speed", temporary_speed)
        self.temporary_ramp = check_positive("temporary_ramp", temporary_ramp)
        self.arrival_tolerance = check_positive("arrival_tolerance", arrival_tolerance)
        self.alignment_cosine = math.cos(check_positive("alignment_angle", alignment_angle))
        self.lookahead = check_positive("lookahead", lookahead)
        self.max_direction_rate = check_positive("max_direction_rate", max_direction_rate)
        self.jump_dwell = check_nonnegative("jump_dwell", jump_dwell)
        self.rejoin_timeout = check_positive("rejoin_timeout", rejoin_timeout)
        self.crossing_margin = check_nonnegative("crossing_margin", crossing_margin)
        # the position axes of a pose: x, y of the planar (x, y, phi); x, y, z in space
        self.axes = 3 if getattr(path, "speed_axes", 2) == 3 else 2
        self._segment_type = SpatialStraightSegment if self.axes == 3 else StraightSegment
        self.reset()

    def reset(self) -> None:
        """Back to the start of the a-priori path, in FREE mode, with no events."""
        self.law = TimeLaw(self.path, self.speed)
        self.mode = _FREE
        self.events: list[ReplanEvent] = []
        self._segment_law: TimeLaw | None = None
        self._target: Triple | None = None
        self._detour_hand_back: tuple[float, float] | None = None
        self._dwell_until = -math.inf
        self._segment_end_time = math.inf
        self._released = True

    @property
    def goal(self) -> np.ndarray:
        """The end of the a-priori path."""
        return self.path.pose(self.path.s_end)

    def _enter(self, t: float, kind: str, mode: Mode, pose: Triple) -> None:
        self.mode = mode
        self.events.append(ReplanEvent(t, kind, mode, pose))

    def _start_segment(self, pose: Triple, target: Triple, initial_speed: float) -> None:
        segment = self._segment_type(np.array(pose), np.array(target))
        length = segment.length()
        if length < 1e-6:
            self._segment_law = None
            self._target = target
            return
        cruise = self.temporary_speed
        ramp = min(self.temporary_ramp, length / cruise)
        initial = min(initial_speed, cruise)
        if 0.5 * (initial + 2.0 * cruise) * ramp > length:
            ramp = length / (0.5 * (initial + 2.0 * cruise)) * 0.999
        self._segment_law = TimeLaw(segment, TrapezoidalSpeed(length, cruise, ramp, initial))
        self._target = target
        self._segment_end_time = math.inf

    def update(
        self,
        t: float,
        pose: np.ndarray,
        in_contact: bool,
        direction: float,
        direction_rate: float,
    ) -> Reference:
        """Apply the events to the measured state and return this period's reference.

        Args:
            t: Time (s).
            pose: The measured tip pose ``P(t)`` (from the encoders and the model).
            in_contact: The contact flag (``ContactDetector``).
            direction: World contact direction ``phi`` (rad): the tip pushes along
                ``[sin phi, cos phi]``.
            direction_rate: ``phidot_hat`` (rad/s), eq 21.
        """
        values = self.update_values(t, pose, in_contact, direction, direction_rate)
        return Reference(
            np.array(values.pose),
            np.array(values.velocity),
            np.array(values.acceleration),
            values.mode,
            values.s,
        )

    def update_values(
        self,
        t: float,
        pose: Sequence[float] | np.ndarray,
        in_contact: bool,
        direction: float,
        direction_rate: float,
    ) -> ReferenceValues:
        """:meth:`update` with the pose as floats, returning the reference as floats."""
        return self.update_push(
            t, pose, in_contact, (math.sin(direction), math.cos(direction)), direction_rate
        )

    def update_push(
        self,
        t: float,
        pose: Sequence[float] | np.ndarray,
        in_contact: bool,
        push: Sequence[float] | np.ndarray,
        direction_rate: float,
        settled: bool = True,
    ) -> ReferenceValues:
        """:meth:`update_values` with the push direction as a unit vector of the axes.

        Args:
            t: Time (s).
            pose: ``P(t)``: ``(x, y, phi)`` on a planar path, ``(x, y, z)`` (m) in space.
            in_contact: The contact flag (``ContactDetector``).
            push: The direction the tip pushes into the surface: ``[sin phi, cos phi]``
                on a planar path, the estimated normal ``n`` (world, unit) in space.
            direction_rate: ``|phidot_hat|`` or ``|ndot_hat|`` (rad/s), eq 19-21.
            settled: False while the direction estimate is still converging after a
                touchdown: the events that read it (2, 3 and 4) wait.
        """
        if type(pose) is not tuple:
            pose = (float(pose[0]), float(pose[1]), float(pose[2]))
        mode = self.mode
        hybrid = mode is _CONTACT or mode is _DETOUR
        if not in_contact:
            self._released = True
        if mode is _FREE and in_contact and self._released:
            self._enter(t, "contact_detected", _CONTACT, pose)
        elif hybrid and not in_contact:
            self._return(t, "contact_lost", pose)
        elif hybrid and settled and abs(direction_rate) > self.max_direction_rate:
            self._return(t, "direction_jump", pose)
            self._dwell_until = t + self.jump_dwell
        elif mode is _RETURN:
            if (
                in_contact
                and self._released
                and t >= self._dwell_until
                and abs(direction_rate) <= self.max_direction_rate
            ):
                self._hand_back(t, "contact_regained", _CONTACT, pose)
            elif self._arrived(pose):
                self._hand_back(t, "path_rejoined", _FREE, pose)
            elif self._segment_done_since(t) > self.rejoin_timeout:
                self._hand_back(t, "rejoin_timeout", _FREE, pose)
        elif mode is _CONTACT and settled:
            _, target, velocity, _ = self.law.sample_values()
            if self._crossed(pose, push, target):
                # Hand back through a short straight segment from P(T) to Pd(s(T)), so
                # the reference starts where the tip is (no jump of the position error).
                # The flag is still up while the tip lifts off: wait for it to drop
                # before a new contact may switch the force loop back on.
                self._return(t, "path_crossed", pose)
                self._released = False
            elif self._aligned(push, velocity):
                self._detour(t, pose)
        elif mode is _DETOUR and (self._segment_law is None or self._segment_law.finished):
            s_ahead, clock_ahead = self._detour_hand_back or (self.law.s, self.law.clock)
            self.law.jump_to(s_ahead, clock_ahead)
            self._hand_back(t, "detour_done", _CONTACT, pose)
        return self._reference()

    def _hand_back(self, t: float, kind: str, mode: Mode, pose: Triple) -> None:
        # Back on the a-priori path: its law resumes with the speed ramped in over the
        # temporary ramp time, so the reference velocity does not step.
        self._segment_law = None
        self.law.resume(self.temporary_ramp)
        self._enter(t, kind, mode, pose)

    def _segment_done_since(self, t: float) -> float:
        law = self._segment_law
        if law is not None and not law.finished:
            self._segment_end_time = math.inf
            return 0.0
        if self._segment_end_time == math.inf:
            self._segment_end_time = t
        return t - self._segment_end_time

    def _arrived(self, pose: Triple) -> bool:
        target = self._target if self._target is not None else self.law.sample_values()[1]
        if self.axes == 3:
            offset = math.hypot(pose[0] - target[0], pose[1] - target[1], pose[2] - target[2])
        else:
            offset = math.hypot(pose[0] - target[0], pose[1] - target[1])
        near = offset < self.arrival_tolerance
        return near and (self._segment_law is None or self._segment_law.finished)

    def _return(self, t: float, kind: str, pose: Triple) -> None:
        # Events 1 and 3: a straight line from P(T) to Pd(s(T)); the a-priori law pauses.
        target = self.law.sample_values()[1]
        self._start_segment(pose, target, initial_speed=0.0)
        self._detour_hand_back = None
        self._enter(t, kind, _RETURN, pose)

    def _along(self, push: Sequence[float] | np.ndarray, vector: Sequence[float]) -> float:
        along = push[0] * vector[0] + push[1] * vector[1]
        return along + push[2] * vector[2] if self.axes == 3 else along

    def _crossed(self, pose: Triple, push: Sequence[float] | np.ndarray, target: Triple) -> bool:
        """Event 4: the a-priori reference ``target`` lies on the free side of the surface."""
        offset = (target[0] - pose[0], target[1] - pose[1], target[2] - pose[2])
        return self._along(push, offset) < -self.crossing_margin

    def _aligned(self, push: Sequence[float] | np.ndarray, velocity: Triple) -> bool:
        # Event 2: the reference velocity moves (nearly) along the force direction, into
        # the surface: Sigma_p = r r^T would leave it no tangential component.
        if self.axes == 3:
            speed = math.hypot(velocity[0], velocity[1], velocity[2])
        else:
            speed = math.hypot(velocity[0], velocity[1])
        if speed < 1e-6:
            return False
        return self._along(push, velocity) / speed > self.alignment_cosine

    def _detour(self, t: float, pose: Triple) -> None:
        # Event 2: re-aim at Pd(s(T + delta)) instead of Pd(s(T)).
        s_ahead = self.law.peek(self.lookahead)
        target = self.path.pose(s_ahead)
        self._start_segment(pose, (float(target[0]), float(target[1]), float(target[2])), 0.0)
        self._detour_hand_back = (s_ahead, self.law.clock + self.lookahead)
        self._enter(t, "alignment", _DETOUR, pose)

    def _reference(self) -> ReferenceValues:
        """Return the reference of the period (a-priori or temporary law) and step its law."""
        mode, law = self.mode, self.law
        if mode is _RETURN or mode is _DETOUR:
            segment_law = self._segment_law
            if segment_law is None:
                target = self._target if self._target is not None else law.sample_values()[1]
                return ReferenceValues(target, _ZERO, _ZERO, mode, law.s)
            law = segment_law
        _, pose, velocity, acceleration = law.step_values(self.period)
        return _new_tuple(ReferenceValues, (pose, velocity, acceleration, mode, self.law.s))
