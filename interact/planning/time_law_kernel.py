"""The time law of eq 13-17 compiled for its common case: a planar cubic at a trapezoidal speed.

:class:`~interact.planning.time_law.TimeLaw` samples the a-priori path and takes one
Runge-Kutta step of eq 17 every control period; in Python that is some twenty calls
(the cubic, the speed profile, the resume ramp, eq 14's norm at each stage). Here the
same arithmetic runs in one compiled call (numba; two when the replanner has sampled
the law already that period), in the same order, on one array of parameters
(:func:`parameters`). The Python law stays the general one (other paths, other speed
laws) and the reference: ``tests/test_planning.py`` holds this kernel to it on random
paths, profiles, pauses, jumps and peeks, to 1e-12. They differ only in ``hypot``:
numba's is the C library's, Python's its own, and the two round differently in the last
bit at times (some 0.6 % of arguments; outputs of the README run within 7e-16).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from interact.planning.path import CubicPath, Triple

__all__ = ["RAMP_LENGTH", "RAMP_START", "parameters", "rk4_step", "sample", "sample_and_step"]

# The parameter array: the cubic's (3, 4) coefficients row by row (x, y, phi; powers
# s^0 .. s^3), then the speed profile, the law's resume ramp and its constants.
_INITIAL, _CRUISE, _RAMP, _CRUISE_TIME = 12, 13, 14, 15
RAMP_START, RAMP_LENGTH = 16, 17
_CREEP, _DURATION, _FLOOR, _END = 18, 19, 20, 21

_jit = numba.njit(cache=True, fastmath=False, nogil=True)


def parameters(
    path: CubicPath,
    profile: tuple[float, float, float, float],
    duration: float,
    creep_speed: float,
    min_path_speed: float,
) -> np.ndarray:
    """Pack the kernel's parameters: the path, its speed profile and the law's constants.

    Args:
        path: The a-priori path (eq 10).
        profile: ``(initial, cruise, ramp_time, cruise_time)`` of its
            :class:`~interact.planning.time_law.TrapezoidalSpeed` (m/s, m/s, s, s).
        duration: The profile's duration (s).
        creep_speed: The law's creep speed past the profile's end (m/s).
        min_path_speed: The law's floor on ``v(dP/ds)`` (m per unit s).

    The resume ramp's slots (``RAMP_START``, ``RAMP_LENGTH``) are the law's to write.
    """
    law = (math.nan, math.nan, creep_speed, duration, min_path_speed, path.s_end)
    return np.array([*np.asarray(path.coefficients, float).ravel(), *profile, *law])


@_jit
def _desired(p: np.ndarray, t: float) -> float:
    """``v_d(t)`` (m/s): :meth:`TrapezoidalSpeed.__call__`."""
    initial, cruise, ramp = p[_INITIAL], p[_CRUISE], p[_RAMP]
    cruise_end = ramp + p[_CRUISE_TIME]
    if t <= 0.0:
        return initial
    if t < ramp:
        return initial + (cruise - initial) * t / ramp
    if t < cruise_end:
        return cruise
    if t < cruise_end + ramp:
        return cruise * (1.0 - (t - cruise_end) / ramp)
    return 0.0


@_jit
def _desired_rate(p: np.ndarray, t: float) -> float:
    """``dv_d/dt`` (m/s^2): :meth:`TrapezoidalSpeed.derivative`."""
    ramp = p[_RAMP]
    cruise_end = ramp + p[_CRUISE_TIME]
    if 0.0 < t < ramp:
        return (p[_CRUISE] - p[_INITIAL]) / ramp
    if cruise_end < t < cruise_end + ramp:
        return -p[_CRUISE] / ramp
    return 0.0


@_jit
def _law_speed(p: np.ndarray, clock: float) -> float:
    """``v_d k`` at ``clock`` (m/s), or the creep speed past the profile: ``TimeLaw._speed``."""
    speed = _desired(p, clock)
    progress = (clock - p[RAMP_START]) / p[RAMP_LENGTH]
    if progress < 1.0:
        speed *= progress if progress > 0.0 else 0.0
    if speed < p[_CREEP] and clock >= p[_DURATION]:
        return p[_CREEP]
    return speed


@_jit
def _speed_and_rate(p: np.ndarray, clock: float) -> tuple[float, float]:
    """``v_d k`` (m/s) and its rate (m/s^2), or the creep and 0: ``TimeLaw._speed_and_rate``."""
    progress = (clock - p[RAMP_START]) / p[RAMP_LENGTH]
    if progress >= 1.0:
        scale, scale_rate = 1.0, 0.0
    else:
        scale, scale_rate = max(progress, 0.0), 1.0 / p[RAMP_LENGTH]
    desired = _desired(p, clock)
    speed = desired * scale
    if speed < p[_CREEP] and clock >= p[_DURATION]:
        return p[_CREEP], 0.0
    return speed, _desired_rate(p, clock) * scale + desired * scale_rate


@_jit
def _planar_speed(p: np.ndarray, s: float) -> float:
    """``v(dPd/ds)`` of eq 14, per unit ``s``: :meth:`CubicPath.planar_speed`."""
    return math.hypot(
        p[1] + s * (2.0 * p[2] + s * 3.0 * p[3]), p[5] + s * (2.0 * p[6] + s * 3.0 * p[7])
    )


@_jit
def sample(p: np.ndarray, s: float, clock: float) -> tuple[Triple, Triple, Triple, float]:
    """Pose, velocity, acceleration and eq 17's ``sdot`` at ``s < s_end``.

    :meth:`TimeLaw._moving_sample`.
    """
    a0, a1, a2, a3, b0, b1, b2, b3, c0, c1, c2, c3 = p[:12]
    pose = (
        a0 + s * (a1 + s * (a2 + s * a3)),
        b0 + s * (b1 + s * (b2 + s * b3)),
        c0 + s * (c1 + s * (c2 + s * c3)),
    )
    tx = a1 + s * (2.0 * a2 + s * 3.0 * a3)
    ty = b1 + s * (2.0 * b2 + s * 3.0 * b3)
    tphi = c1 + s * (2.0 * c2 + s * 3.0 * c3)
    sx, sy, sphi = 2.0 * a2 + 6.0 * a3 * s, 2.0 * b2 + 6.0 * b3 * s, 2.0 * c2 + 6.0 * c3 * s
    along = tx * sx + ty * sy  # P' . P'' (seed 004 eq 17)
    norm = max(math.hypot(tx, ty), p[_FLOOR])
    speed, speed_rate = _speed_and_rate(p, clock)
    sdot = speed / norm  # eq 17
    # d/dt of eq 17: sddot = vdot_d / |P'| - v_d (P' . P'') sdot / |P'|^3.
    sddot = speed_rate / norm - speed * along * sdot / norm**3.0
    sdot2 = sdot * sdot
    velocity = (tx * sdot, ty * sdot, tphi * sdot)
    acceleration = (sx * sdot2 + tx * sddot, sy * sdot2 + ty * sddot, sphi * sdot2 + tphi * sddot)
    return pose, velocity, acceleration, sdot


@_jit
def rk4_step(p: np.ndarray, clock: float, s: float, h: float, k1: float) -> float:
    """``s`` after one classical Runge-Kutta step of eq 17 from its first stage ``k1``.

    :meth:`TimeLaw._python_rk4`; ``h`` in s.
    """
    floor, end = p[_FLOOR], p[_END]
    middle, finish = _law_speed(p, clock + 0.5 * h), _law_speed(p, clock + h)
    s2 = s + 0.5 * h * k1
    k2 = middle / max(_planar_speed(p, s2 if s2 < end else end), floor)
    s3 = s + 0.5 * h * k2
    k3 = middle / max(_planar_speed(p, s3 if s3 < end else end), floor)
    s4 = s + h * k3
    k4 = finish / max(_planar_speed(p, s4 if s4 < end else end), floor)
    return s + h * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0


@_jit
def sample_and_step(
    p: np.ndarray, s: float, clock: float, h: float
) -> tuple[Triple, Triple, Triple, float]:
    """:func:`sample` at ``(s, clock)``, and ``s`` after :func:`rk4_step` from there.

    The new ``s`` as ``TimeLaw._move_to`` sets it: not past the end, onto it within 1e-12.
    """
    pose, velocity, acceleration, sdot = sample(p, s, clock)
    end = p[_END]
    s = min(rk4_step(p, clock, s, h, sdot), end)
    return pose, velocity, acceleration, end if s >= end - 1e-12 else s
