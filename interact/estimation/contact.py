"""Contact force magnitude and direction (seed 004 eq 7-9), its rate (eq 19-21), the flag.

Convention (eq 7): the compensated contact wrench in the sensor frame is
``[f_x, f_y, tau_z] = [-R sin(phi'), -R cos(phi'), R d sin(phi')]`` for a force of
magnitude ``R`` applied on the tip at distance ``d`` along its axis, ``phi'`` the
direction (from the tip axis, turning towards ``x_s``) in which the tip pushes. The
torque sign is that of the right-handed sensor frame, for which eq 8-9 are exact (the
extracted eq 7 prints ``-R d sin``, inconsistent with its own eq 8-9). The world
direction is ``phi = phi' + phi_tip``. :class:`NormalRate` is eq 19-21 in space, on the
unit contact normal ``n`` instead of ``[sin phi, cos phi]``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from interact.errors import ConfigurationError, check_positive

__all__ = [
    "ContactDetector",
    "ContactEstimate",
    "DirectionRate",
    "NormalRate",
    "contact_from_wrench",
    "contact_values",
]


@dataclass(frozen=True)
class ContactEstimate:
    """The estimated contact force.

    Attributes:
        magnitude: ``R`` (N), >= 0.
        direction: ``phi'`` (rad), in the sensor frame: the tip pushes along
            ``[sin phi', cos phi']`` of ``(x_s, y_s)``.
    """

    magnitude: float
    direction: float

    def world_direction(self, tip_angle: float) -> float:
        """``phi = phi' + phi_tip`` (rad): the direction in the paper's (x, y) plane."""
        return self.direction + tip_angle


def contact_from_wrench(
    force_xy: Sequence[float] | np.ndarray, torque: float, tip_length: float
) -> ContactEstimate:
    """Magnitude and direction of the contact force from a compensated wrench (eq 8-9).

    Args:
        force_xy: ``[f_cx, f_cy]`` (N) in the sensor frame, compensated (eq 6).
        torque: ``tau_cz`` (N m) about the sensor's z axis.
        tip_length: ``d = l_t`` (m), sensor origin to the contact (wheel centre).

    Returns:
        ``R`` from eq 9 and ``phi'`` from eq 8, the quadrant chosen so that the tip
        pushes along ``[sin phi', cos phi']`` (``atan2`` of eq 8's numerator and
        denominator, both negated because the force on the tip is ``-R [sin, cos]``).
    """
    return ContactEstimate(
        *contact_values(float(force_xy[0]), float(force_xy[1]), torque, tip_length)
    )


def contact_values(f_x: float, f_y: float, torque: float, tip_length: float) -> tuple[float, float]:
    """:func:`contact_from_wrench` on floats: ``(R, phi')`` (N, rad), no object made."""
    d = float(tip_length)
    # eq 8: phi = arctan[(f_cx - tau_cz d) / (f_cy (1 + d^2))]
    direction = math.atan2(-(f_x - torque * d), -f_y * (1.0 + d * d))
    sin, cos = math.sin(direction), math.cos(direction)
    # eq 9: R = |((tau_cz d - f_cx) sin phi - f_cy cos phi) / (1 + d^2 sin^2 phi)|
    magnitude = abs(((torque * d - f_x) * sin - f_y * cos) / (1.0 + d * d * sin * sin))
    return magnitude, direction


class DirectionRate:
    """The rate of the contact direction, eq 19-21, on a low-pass filtered direction.

    Eq 21 differences the unit vector ``v_k = [sin phi_k, cos phi_k]`` over one force
    sample: ``|phidot_k| = |v_k - v_(k-1)| / h``. On raw samples sensor noise makes that
    several rad/s (0.15 N noise on 20 N is 7 mrad per sample, over h = 2 ms); so the unit
    vector is first smoothed by a first-order filter of cut-off ``cutoff_hz``, eq 21 is
    applied to the filtered vector, and the rate is smoothed by the same filter (our
    additions, documented). The signed rate (used by the normal feed-forward of eq 28)
    has the sign of ``v_(k-1) x v_k``.

    Args:
        sample_period: ``h`` (s), the force sample period.
        cutoff_hz: Filter cut-off (Hz).
    """

    def __init__(self, sample_period: float, cutoff_hz: float = 8.0):
        self.sample_period = check_positive("sample_period", sample_period)
        check_positive("cutoff_hz", cutoff_hz)
        self._alpha = 1.0 - math.exp(-2.0 * math.pi * cutoff_hz * self.sample_period)
        self.reset()

    def reset(self, direction: float | None = None) -> None:
        """Forget the history (optionally start the filter at ``direction``, rad)."""
        self._vector = None if direction is None else (math.sin(direction), math.cos(direction))
        self.rate = 0.0
        self.direction = direction

    def update(self, direction: float) -> float:
        """Add one sample ``phi_k`` (rad); returns the signed rate (rad/s)."""
        new = (math.sin(direction), math.cos(direction))
        if self._vector is None:
            self._vector = new
            self.direction = direction
            self.rate = 0.0
            return 0.0
        old = self._vector
        a = self._alpha
        filtered = (old[0] + a * (new[0] - old[0]), old[1] + a * (new[1] - old[1]))
        norm = math.hypot(*filtered)
        filtered = (filtered[0] / norm, filtered[1] / norm)
        # eq 21: |v_k - v_(k-1)| / h; the sign from the cross product (phi turns from y to x).
        step = math.hypot(filtered[0] - old[0], filtered[1] - old[1])
        turning = old[1] * filtered[0] - old[0] * filtered[1]
        raw_rate = math.copysign(step / self.sample_period, turning)
        self.rate += a * (raw_rate - self.rate)
        self._vector = filtered
        self.direction = math.atan2(filtered[0], filtered[1])
        return self.rate


class NormalRate:
    """The estimated contact normal and its rate in space: eq 19-21 on a unit 3-vector.

    :class:`DirectionRate` with ``v_k = n_k`` (world, unit): each sample is low-passed by
    a first-order filter of cut-off ``cutoff_hz`` and renormalised (the normal the
    projectors use); eq 21 differences the filtered vector over one sample,
    ``ndot_k = (n_k - n_(k-1)) / h``, and that velocity is smoothed by the same filter
    (the curvature feed-forward of eq 28 and the ``Sigma_p_dot`` term of eq 29 in space
    use it). The rate is its norm, ``|ndot|``: the analogue of the signed planar rate,
    whose noise averages out in the filter; the norm of each raw step would not (on a
    flat surface it would read ~2 rad/s of pure sensor noise at 10 N); a steady turn at
    ``omega`` reads ``omega |G(e^{j omega h})|`` (0.97 omega at 3 rad/s, 2 Hz). The first
    sample after :meth:`reset` is taken as it is, with zero rate.

    Args:
        sample_period: ``h`` (s), the force sample period.
        cutoff_hz: Filter cut-off (Hz).

    Attributes:
        normal, rate, velocity: The filtered unit normal, ``|ndot|`` and ``ndot``.
        samples: Samples since :meth:`reset` (the first included).
    """

    def __init__(self, sample_period: float, cutoff_hz: float):
        self.sample_period = check_positive("sample_period", sample_period)
        check_positive("cutoff_hz", cutoff_hz)
        self._alpha = 1.0 - math.exp(-2.0 * math.pi * cutoff_hz * self.sample_period)
        self.reset()

    def reset(self, normal: Sequence[float] | np.ndarray | None = None) -> None:
        """Forget the history (optionally start the filter at the unit ``normal``)."""
        self.normal = None if normal is None else np.array(normal, dtype=float)
        self.rate = 0.0
        self.velocity = np.zeros(3)
        self.samples = 0 if normal is None else 1

    def update(self, measured: np.ndarray) -> np.ndarray:
        """Add one unit normal sample (world); return the filtered normal.

        ``rate`` (``|ndot|``, rad/s) and ``velocity`` (``ndot``, 1/s) are updated with it.
        """
        if self.normal is None:
            first = np.array(measured, dtype=float)
            self.reset(first)
            return first
        old, a = self.normal, self._alpha
        filtered = old + a * (measured - old)
        filtered /= np.linalg.norm(filtered)
        self.samples += 1
        step = (filtered - old) / self.sample_period  # seed 004 eq 21 in space
        self.velocity += a * (step - self.velocity)
        self.rate = float(np.linalg.norm(self.velocity))
        self.normal = filtered
        return filtered


class ContactDetector:
    """The contact flag with two thresholds and a count (seed 004 sec V-A.1).

    Contact starts when ``R > r_high`` (``R_TH``); it ends when ``R < r_low`` (``R_th``)
    for ``samples`` consecutive samples. Between the thresholds nothing changes, so
    noise cannot make the flag flicker (sec VII, eq 40).

    Args:
        r_low: ``R_th`` (N), > 0.
        r_high: ``R_TH`` (N), > r_low.
        samples: ``N`` consecutive samples below ``R_th`` to declare contact lost.
    """

    def __init__(self, r_low: float, r_high: float, samples: int):
        self.r_low = check_positive("r_low", r_low)
        self.r_high = float(r_high)
        if not self.r_high > self.r_low:
            raise ConfigurationError("r_high", r_high, f"must exceed r_low = {r_low} N")
        if int(samples) < 1:
            raise ConfigurationError("samples", samples, "must be >= 1")
        self.samples = int(samples)
        self.reset()

    def reset(self, in_contact: bool = False) -> None:
        """Start in the given state."""
        self.in_contact = in_contact
        self._below = 0

    def update(self, magnitude: float) -> bool:
        """Add one sample of ``R`` (N); returns the flag."""
        if not self.in_contact:
            if magnitude > self.r_high:
                self.in_contact = True
                self._below = 0
        elif magnitude < self.r_low:
            self._below += 1
            if self._below >= self.samples:
                self.in_contact = False
                self._below = 0
        else:
            self._below = 0
        return self.in_contact
