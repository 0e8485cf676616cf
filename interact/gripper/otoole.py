"""Slip-prevention controllers of O'Toole et al. 2010 (seed 000): observer, FSMC and PD.

The parts, each a small object, composed into two controllers that follow the
:class:`~interact.types.Controller` protocol and read only sensed signals:

* :class:`SignalConditioning`: range and jump gates against faulty samples (a rejected
  sample is replaced by the last good one), optional second-order recursive low-pass
  filters and Euler differentiation (sec 3.2's rig), giving slip ``x``, slip rate
  ``xdot``, slip acceleration ``xddot``, finger angle ``theta`` and rate ``thetadot``.
* :class:`RestPositionObserver`: the disturbance observer of eq 8, an estimate of the
  optimum rest position ``theta_d`` (``F < 0``, ``E > 0``).
* :class:`FuzzySlidingSurface`: the Takagi-Sugeno system of Table 1 and eq 15 that
  schedules the slip-rate gain ``S11`` of the sliding surface from slip and slip rate.
* :func:`linear_control_gains`: the linear part ``u_L`` of eq 11 from the model of eq 9.
* :class:`FuzzySlidingModeController` (eq 11-13 with Table 3's gains) and
  :class:`SlipPDController` (Table 3's PD), whose laws are :func:`sliding_mode_torque`
  and :func:`slip_pd_torque`.

The front end (:class:`Conditioner`), the observer, the surface and the laws work on
floats and on arrays with one entry per trial (:mod:`interact.gripper.otoole_trials`).
Conventions, those of :mod:`interact.sim.gripper_plant`: ``theta`` (rad) grows as the
finger closes, the slip ``x`` (m) is positive along gravity, a positive torque (N m)
closes. In them the FSMC law holds as printed, with ``S11 < 0``; Table 3's PD has its
signs flipped, ``u = 0.7 xdot + 0.08 xddot``. Why: docs/design/otoole-gripper.md.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from scipy.signal import butter

from interact.errors import ConfigurationError, check_count, check_nonnegative, check_positive
from interact.friction import FLOAT_MATH
from interact.fuzzy import Constant, FuzzySystem, Triangular, Variable
from interact.signals import SignalLayout, SignalRecord
from interact.types import Command, Observation

Values = Any
"""A float (one controller) or an array over the trials of a batch."""

__all__ = [
    "FSMC_DIAGNOSTICS",
    "PD_DIAGNOSTICS",
    "TABLE1_RULES",
    "Conditioner",
    "FuzzySlidingModeController",
    "FuzzySlidingSurface",
    "NominalGrasp",
    "RestPositionObserver",
    "SensedState",
    "SignalConditioning",
    "SlidingModeGains",
    "SlipPDController",
    "linear_control_gains",
    "sliding_mode_torque",
    "slip_pd_torque",
]

# Table 1, the fuzzy associative memory: (slip, slip rate) -> sliding vector.
TABLE1_RULES: dict[tuple[str, str], str] = {
    ("low", "low"): "low",
    ("low", "medium"): "low",
    ("low", "high"): "medium",
    ("medium", "low"): "low",
    ("medium", "medium"): "medium",
    ("medium", "high"): "high",
    ("high", "low"): "medium",
    ("high", "medium"): "high",
    ("high", "high"): "high",
}


@dataclass(frozen=True)
class NominalGrasp:
    """The controller's nominal model of the grasp (Table 2), used by eq 8 and eq 11.

    Attributes:
        object_mass_kg: ``Mobj`` (Table 2: 0.3 kg).
        mu_s: Static friction coefficient ``mu_s`` (0.8).
        contact_stiffness_n_per_m: ``K`` (5000 N/m).
        contact_radius_m: ``L`` (0.1 m).
        viscous_n_s_per_m: ``Ds`` (1 N s/m).
        contact_angle_rad: ``theta0``, measured at first contact (0.2 rad, the plant's).
        finger_inertia: ``Je`` (kg m^2, 0.05).
        finger_damping: ``De`` (N m s/rad, 1).
        transmission_m: ``n`` (m, 2e-6).
    """

    object_mass_kg: float = 0.3
    mu_s: float = 0.8
    contact_stiffness_n_per_m: float = 5000.0
    contact_radius_m: float = 0.1
    viscous_n_s_per_m: float = 1.0
    contact_angle_rad: float = 0.2
    finger_inertia: float = 0.05
    finger_damping: float = 1.0
    transmission_m: float = 2e-6

    def __post_init__(self) -> None:
        for name in (
            "object_mass_kg",
            "mu_s",
            "contact_stiffness_n_per_m",
            "contact_radius_m",
            "finger_inertia",
        ):
            check_positive(name, getattr(self, name))
        for name in ("viscous_n_s_per_m", "contact_angle_rad", "finger_damping", "transmission_m"):
            check_nonnegative(name, getattr(self, name))

    @property
    def system_matrices(self) -> tuple[np.ndarray, np.ndarray]:
        """``A`` and ``B`` of eq 9 for the state ``[xdot, theta - theta0, thetadot]``."""
        m, k, radius = self.object_mass_kg, self.contact_stiffness_n_per_m, self.contact_radius_m
        j = self.finger_inertia
        a = np.array(
            [
                [-self.viscous_n_s_per_m / m, -self.mu_s * k * radius / m, 0.0],
                [0.0, 0.0, 1.0],
                [0.0, -self.transmission_m * k * radius / j, -self.finger_damping / j],
            ]
        )
        return a, np.array([0.0, 0.0, 1.0 / j])


def linear_control_gains(
    nominal: NominalGrasp, surface: tuple[float, float, float], decay_rate: float
) -> np.ndarray:
    """Gains of ``u_L = -(S B)^-1 (S A - W S) e`` of eq 11.

    The error state is ``e = [xdot, theta - theta_d, thetadot]`` (eq 10).

    Args:
        nominal: The model of eq 9.
        surface: ``S = [S11, S12, S2]``; ``S2 B2`` must be non-zero.
        decay_rate: ``W`` (1/s), < 0.

    Returns:
        The three gains (N m s/m, N m/rad, N m s/rad).

    Raises:
        ConfigurationError: ``W >= 0`` or ``S B = 0``.
    """
    if not decay_rate < 0.0:
        raise ConfigurationError("decay_rate", decay_rate, "W must be < 0 (eq 12)")
    s = np.asarray(surface, dtype=float)
    a, b = nominal.system_matrices
    sb = float(s @ b)
    if sb == 0.0:
        raise ConfigurationError("surface", surface, "S B must be non-zero (S2 != 0)")
    return -(s @ a - decay_rate * s) / sb


@dataclass(frozen=True)
class SensedState:
    """The state the controllers feed back, from the sensors.

    Attributes:
        slip: ``x`` (m).
        slip_rate: ``xdot`` (m/s).
        slip_acceleration: ``xddot`` (m/s^2).
        finger_angle: ``theta`` (rad).
        finger_rate: ``thetadot`` (rad/s).
        faults: Samples rejected at this step (non-finite, out of range or a jump).
    """

    slip: float
    slip_rate: float
    slip_acceleration: float
    finger_angle: float
    finger_rate: float
    faults: int


@dataclass(frozen=True)
class SignalConditioning:
    """How raw sensor samples become :class:`SensedState` (the front end of both laws).

    Gates: a sample that is not finite, exceeds its range, or jumps by more than its
    rate bound times the time since the last sample is rejected and the last good value
    held; after ``max_rejected`` rejections in a row the sample is accepted (a real step
    re-synchronises). Derived signals are clipped to their ranges.

    Differentiation (sec 3.2): when ``cutoff_hz`` is given, each signal is filtered by a
    second-order Butterworth low-pass (a recursive filter designed by
    :func:`scipy.signal.butter` for ``sample_period_s``) before an Euler difference
    ``(y_k - y_{k-1}) / T`` gives its rate; sensed rates, when present and
    ``use_sensed_rates``, are filtered and used instead. Without a cut-off (the ideal
    simulation) the slip acceleration is the Euler difference of the raw slip rate.

    Attributes:
        cutoff_hz: Low-pass cut-off (Hz), or None for no filtering.
        sample_period_s: Sample period the filters are designed for (s); required with
            ``cutoff_hz``.
        use_sensed_rates: Use ``"slip_rate"``/``"finger_rate"`` when the plant senses them.
        slip_range_m: Largest plausible ``|x|``.
        slip_rate_range_m_per_s: Largest plausible ``|xdot|``, also the jump bound of ``x``.
        slip_acceleration_range_m_per_s2: Largest plausible ``|xddot|``, the jump bound
            of a sensed ``xdot``.
        finger_angle_range_rad: Largest plausible ``|theta|``.
        finger_rate_range_rad_per_s: Largest plausible ``|thetadot|``, the jump bound of
            ``theta``.
        finger_acceleration_range_rad_per_s2: Jump bound of a sensed ``thetadot``.
        max_rejected: Consecutive rejections after which a sample is accepted.
    """

    cutoff_hz: float | None = None
    sample_period_s: float | None = None
    use_sensed_rates: bool = True
    slip_range_m: float = 0.5
    slip_rate_range_m_per_s: float = 5.0
    slip_acceleration_range_m_per_s2: float = 2000.0
    finger_angle_range_rad: float = math.pi
    finger_rate_range_rad_per_s: float = 200.0
    finger_acceleration_range_rad_per_s2: float = 1e5
    max_rejected: int = 5

    def __post_init__(self) -> None:
        if self.cutoff_hz is not None:
            check_positive("cutoff_hz", self.cutoff_hz)
            if self.sample_period_s is None:
                raise ConfigurationError(
                    "sample_period_s", None, "is required with cutoff_hz (the filter's design rate)"
                )
            nyquist = 0.5 / check_positive("sample_period_s", self.sample_period_s)
            if not self.cutoff_hz < nyquist:
                raise ConfigurationError(
                    "cutoff_hz", self.cutoff_hz, f"must be below the Nyquist rate {nyquist:g} Hz"
                )
        for name in (
            "slip_range_m",
            "slip_rate_range_m_per_s",
            "slip_acceleration_range_m_per_s2",
            "finger_angle_range_rad",
            "finger_rate_range_rad_per_s",
            "finger_acceleration_range_rad_per_s2",
        ):
            check_positive(name, getattr(self, name))
        check_count("max_rejected", self.max_rejected)

    def start(self, observation: Observation) -> Conditioner:
        """Return a fresh conditioner, started on ``observation``."""
        return Conditioner(self, _scalars(observation), observation.time)


class _Biquad:
    """Second-order Butterworth low-pass, direct form II transposed, unit DC gain.

    On floats or on arrays (one filter per trial of a batch).
    """

    def __init__(self, cutoff_hz: float, period_s: float, initial: Values):
        b, a = butter(2, cutoff_hz, fs=1.0 / period_s)
        self._b = [float(v) for v in b / a[0]]
        self._a = [float(v) for v in a / a[0]]
        self.reset(initial)

    def reset(self, value: Values) -> None:
        b, a = self._b, self._a
        # Steady state for a constant input ``value`` (unit DC gain: output = value).
        self._z1 = value * (b[1] + b[2] - a[1] - a[2])
        self._z2 = value * (b[2] - a[2])

    def __call__(self, x: Values) -> Values:
        b, a = self._b, self._a
        y = b[0] * x + self._z1
        self._z1 = b[1] * x - a[1] * y + self._z2
        self._z2 = b[2] * x - a[2] * y
        return y


class _Gate:
    """The hold-last-good gate of :class:`~interact.estimation.sample_gate.ScalarGate`.

    ``|x| <= value_range`` and ``|x - held| <= max_rate dt``, else the held value stays;
    after ``max_rejected`` rejections in a row an in-range sample is accepted. The same
    rule as ScalarGate (a test holds it to it), on floats or on arrays over trials.
    ``initial`` is held until the first good sample, or 0 if it is not finite or out of
    range.
    """

    __slots__ = (
        "_abs",
        "_no_rejections",
        "bound",
        "max_rate",
        "max_rejected",
        "rejected",
        "value",
        "xp",
    )

    def __init__(
        self, xp: Any, value_range: float, max_rate: float, max_rejected: int, initial: Values
    ):
        self.xp = xp
        self._abs = xp.abs
        self.bound = value_range
        self.max_rate = max_rate
        self.max_rejected = max_rejected
        self.value = xp.where(xp.abs(initial) <= value_range, initial, 0.0)  # False for NaN
        self._no_rejections = 0.0 * self.value
        self.rejected: Values = self._no_rejections  # rejections in a row (a whole number)

    def __call__(self, reading: Values, dt: float) -> Values:
        """Offer ``reading``, taken ``dt`` > 0 s after the last; return the rejections (0, 1).

        The range test ``|x| <= value_range`` is False for NaN and infinities.
        """
        plausible = self._abs(reading) <= self.bound
        steady = self._abs(reading - self.value) <= self.max_rate * dt
        good = plausible & steady
        if good is True or (good is not False and good.all()):  # every sample good, cheaply
            self.value = reading
            self.rejected = self._no_rejections
            return 0
        xp = self.xp
        accept = plausible & (steady | (self.rejected >= self.max_rejected))
        self.value = xp.where(accept, reading, self.value)
        self.rejected = xp.where(accept, 0.0, self.rejected + 1.0)
        return 1 - accept


class _Derivative:
    """Filter (optional) then Euler difference of one signal; clipped to ``limit``."""

    __slots__ = ("_filter", "_previous", "limit", "xp")

    def __init__(self, xp: Any, config: SignalConditioning, initial: Values, limit: float):
        cutoff, period = config.cutoff_hz, config.sample_period_s
        self.xp = xp
        self._filter = _Biquad(cutoff, period, initial) if cutoff is not None and period else None
        self._previous = initial
        self.limit = limit

    def __call__(self, x: Values, dt: float) -> tuple[Values, Values]:
        """Return (filtered value, its clipped Euler rate) for a sample ``dt`` > 0 s later."""
        y = self._filter(x) if self._filter is not None else x
        rate = (y - self._previous) / dt
        self._previous = y
        return y, self.xp.minimum(self.xp.maximum(rate, -self.limit), self.limit)

    def smooth(self, x: Values) -> Values:
        """Return the filtered value alone (for a signal whose rate is not used)."""
        return self._filter(x) if self._filter is not None else x


class Conditioner:
    """The running state of :class:`SignalConditioning` for one controller, or for a batch.

    On floats (``xp = FLOAT_MATH``: one controller, :meth:`SignalConditioning.start`) or
    on arrays with one entry per trial (``xp = numpy``: a batch of trials). The
    conditioned signals are the attributes ``slip`` (m), ``slip_rate`` (m/s),
    ``slip_acceleration`` (m/s^2), ``finger_angle`` (rad), ``finger_rate`` (rad/s) and
    ``faults`` (samples rejected at the last update); :attr:`state` bundles them.

    Args:
        config: The front end's settings.
        readings: The first samples by signal name (``"slip"``, ``"finger_angle"`` and,
            when sensed, ``"slip_rate"`` and ``"finger_rate"``); a missing one counts
            as a fault.
        time: When they were taken (s).
        xp: :data:`~interact.friction.FLOAT_MATH` for floats, :mod:`numpy` for arrays.
    """

    def __init__(
        self,
        config: SignalConditioning,
        readings: Mapping[str, Values],
        time: float,
        xp: Any = FLOAT_MATH,
    ):
        c = config
        nan = math.nan
        self.sensed_rates = (
            c.use_sensed_rates and "slip_rate" in readings and "finger_rate" in readings
        )
        self.gates = {
            "slip": _Gate(
                xp,
                c.slip_range_m,
                c.slip_rate_range_m_per_s,
                c.max_rejected,
                readings.get("slip", nan),
            ),
            "finger_angle": _Gate(
                xp,
                c.finger_angle_range_rad,
                c.finger_rate_range_rad_per_s,
                c.max_rejected,
                readings.get("finger_angle", nan),
            ),
        }
        if self.sensed_rates:
            self.gates["slip_rate"] = _Gate(
                xp,
                c.slip_rate_range_m_per_s,
                c.slip_acceleration_range_m_per_s2,
                c.max_rejected,
                readings["slip_rate"],
            )
            self.gates["finger_rate"] = _Gate(
                xp,
                c.finger_rate_range_rad_per_s,
                c.finger_acceleration_range_rad_per_s2,
                c.max_rejected,
                readings["finger_rate"],
            )
        self._gate_list = tuple(self.gates.items())
        self._filtered = c.cutoff_hz is not None and c.sample_period_s is not None
        self.slip: Values = self.gates["slip"].value
        self.finger_angle: Values = self.gates["finger_angle"].value
        zero = 0.0 * self.slip
        self.slip_rate: Values = self.gates["slip_rate"].value if self.sensed_rates else zero
        self.finger_rate: Values = self.gates["finger_rate"].value if self.sensed_rates else zero
        self.slip_acceleration: Values = zero
        self.faults: Values = 0
        self._slip = _Derivative(xp, c, self.slip, c.slip_rate_range_m_per_s)
        self._angle = _Derivative(xp, c, self.finger_angle, c.finger_rate_range_rad_per_s)
        self._slip_rate = _Derivative(xp, c, self.slip_rate, c.slip_acceleration_range_m_per_s2)
        self._finger_rate = _Derivative(
            xp, c, self.finger_rate, c.finger_acceleration_range_rad_per_s2
        )
        self.time = time

    @property
    def state(self) -> SensedState:
        """The conditioned signals (floats for one controller)."""
        return SensedState(
            self.slip,
            self.slip_rate,
            self.slip_acceleration,
            self.finger_angle,
            self.finger_rate,
            self.faults,
        )

    def update(self, observation: Observation) -> SensedState:
        """Return the state after ``observation``; unchanged unless a sample is fresh."""
        self.take(observation)
        return self.state

    def take(self, observation: Observation) -> None:
        """Take the fresh samples of ``observation``, if it has any and is new."""
        if observation.fresh and observation.time > self.time:
            self.advance(observation.time, _scalars(observation))

    def advance(self, time: float, readings: Mapping[str, Values]) -> None:
        """Take fresh samples ``readings`` (by signal name) taken at ``time`` (s).

        Nothing changes unless ``time`` is after the last samples.
        """
        dt = time - self.time
        if dt <= 0.0:
            return
        self.time = time
        nan = math.nan
        faults = 0
        for name, gate in self._gate_list:
            faults = faults + gate(readings.get(name, nan), dt)
        gates = self.gates
        if self.sensed_rates:
            slip, angle = gates["slip"].value, gates["finger_angle"].value
            slip_rate, finger_rate = gates["slip_rate"].value, gates["finger_rate"].value
            if self._filtered:
                slip, angle = self._slip.smooth(slip), self._angle.smooth(angle)
        else:
            slip, slip_rate = self._slip(gates["slip"].value, dt)
            angle, finger_rate = self._angle(gates["finger_angle"].value, dt)
        self.slip_rate, self.slip_acceleration = self._slip_rate(slip_rate, dt)
        if self._filtered:
            finger_rate = self._finger_rate.smooth(finger_rate)
        self.finger_rate = finger_rate
        self.slip, self.finger_angle, self.faults = slip, angle, faults


def _scalars(observation: Observation) -> dict[str, float]:
    """Return the first entry of every signal of ``observation`` as a float."""
    signals = observation.signals
    if isinstance(signals, SignalRecord) and signals.layout.scalars_only:
        return dict(zip(signals.layout.names, signals.vector.tolist(), strict=True))
    values = {}
    for name, value in signals.items():
        if type(value) is np.ndarray and value.size == 1:
            values[name] = float(value.item())
        else:
            values[name] = float(np.asarray(value).reshape(-1)[0])
    return values


class RestPositionObserver:
    """Disturbance observer of eq 8: the optimum rest position ``theta_d`` of the finger.

    With the nominal model of eq 3, the finger angle that would hold the object still
    against the present disturbance ``Psi`` (eq 6-7) is, in instantaneous form,

        q = Mobj / (mu_s K L) (xddot + Ds / Mobj xdot) + (theta - theta0),

    and a recursive low-pass filter removes its noise: ``zdot = F z + E q``,
    ``theta_d = theta0 + z`` (eq 8). ``F < 0`` and ``E > 0`` for convergence; with
    ``E = -F`` the filter has unit DC gain. The filter is discretised exactly for ``q``
    held over a step: ``z+ = e^(F T) z + (e^(F T) - 1) / F E q``. At rest ``q`` is the
    present angle, so the estimate settles wherever the object is held; during a slip
    it leads the finger towards the angle whose grip cancels the slip.

    Args:
        nominal: The controller's model (``Mobj``, ``mu_s``, ``K``, ``L``, ``Ds``,
            ``theta0``).
        pole: ``F`` (1/s), < 0.
        gain: ``E`` (1/s), > 0; None for ``-F`` (unit DC gain).
    """

    def __init__(self, nominal: NominalGrasp, pole: float = -50.0, gain: float | None = None):
        if not (math.isfinite(pole) and pole < 0.0):
            raise ConfigurationError("pole", pole, "F must be finite and < 0 (eq 8)")
        self.nominal = nominal
        self.pole = float(pole)
        self.gain = check_positive("gain", -pole if gain is None else gain)
        n = nominal
        self._slip_scale = n.object_mass_kg / (
            n.mu_s * n.contact_stiffness_n_per_m * n.contact_radius_m
        )
        self._viscous_rate = n.viscous_n_s_per_m / n.object_mass_kg
        self._z: Values = 0.0
        self._dt = math.nan
        self._decay = self._factor = math.nan

    @property
    def rest_position(self) -> Values:
        """The estimate ``theta_d`` (rad)."""
        return self.nominal.contact_angle_rad + self._z

    def reset(self, finger_angle: Values) -> None:
        """Start at rest at ``finger_angle`` (rad): ``z = theta - theta0``.

        An array of angles starts one observer per trial of a batch.
        """
        self._z = finger_angle - self.nominal.contact_angle_rad

    def instantaneous(
        self, slip_rate: Values, slip_acceleration: Values, finger_angle: Values
    ) -> Values:
        """``q`` of eq 8 (rad), from ``xdot`` (m/s), ``xddot`` (m/s^2) and ``theta`` (rad)."""
        return self._slip_scale * (slip_acceleration + self._viscous_rate * slip_rate) + (
            finger_angle - self.nominal.contact_angle_rad
        )

    def update(
        self, slip_rate: Values, slip_acceleration: Values, finger_angle: Values, dt: float
    ) -> Values:
        """Advance eq 8 by ``dt`` (s) and return ``theta_d`` (rad)."""
        q = self.instantaneous(slip_rate, slip_acceleration, finger_angle)
        if dt != self._dt:
            self._dt = dt
            self._decay = math.exp(self.pole * dt)
            self._factor = (self._decay - 1.0) / self.pole * self.gain
        # Seed 000 eq 8, exact for q held over dt: z+ = e^(F dt) z + (e^(F dt) - 1) / F E q.
        self._z = self._decay * self._z + self._factor * q
        return self.rest_position


class FuzzySlidingSurface:
    """The Takagi-Sugeno sliding surface of sec 2.3: ``S11`` from slip and slip rate.

    Rules of Table 1 (``IF x IS A_j AND xdot IS B_k THEN S IS S_l``), product AND and
    the weighted average of eq 15, on :class:`interact.fuzzy.FuzzySystem`. Only the
    slip-rate gain ``S11`` is scheduled ("the position gain ... changed little", sec 3).
    The paper gives neither the sets nor the consequents (they are in its Fig 3); our
    choices: triangular low/medium/high sets evenly spread over ``[0, slip_span]`` and
    ``[0, slip_rate_span]``, and consequents ``S_low = -10`` (the gain for which eq 11
    gives Table 3's linear law, :func:`linear_control_gains`), ``S_med = -20``,
    ``S_high = -40``: more slip, a steeper surface. Inputs are clipped to the spans, so
    a negative slip or slip rate counts as low.

    Args:
        slip_span: Upper end of the slip universe (m); default the spec's 0.01 m.
        slip_rate_span: Upper end of the slip-rate universe (m/s).
        gains: ``(S_low, S_med, S_high)`` (rad/m: the sliding variable ``s`` is in rad/s).
    """

    def __init__(
        self,
        slip_span: float = 0.01,
        slip_rate_span: float = 0.2,
        gains: tuple[float, float, float] = (-10.0, -20.0, -40.0),
    ):
        x = check_positive("slip_span", slip_span)
        v = check_positive("slip_rate_span", slip_rate_span)
        if len(gains) != 3 or not all(math.isfinite(g) for g in gains):
            raise ConfigurationError("gains", gains, "must be three finite numbers: low, med, high")
        self.gains = tuple(float(g) for g in gains)

        def sets(span: float) -> dict[str, Triangular]:
            return {
                "low": Triangular(0.0, 0.0, 0.5 * span),
                "medium": Triangular(0.0, 0.5 * span, span),
                "high": Triangular(0.5 * span, span, span),
            }

        outputs = Variable(
            "S11",
            (min(self.gains) - 1.0, max(self.gains) + 1.0),
            dict(zip(("low", "medium", "high"), map(Constant, self.gains), strict=True)),
        )
        rules = [
            f"IF slip IS {a} AND slip_rate IS {b} THEN S11 IS {c}"
            for (a, b), c in TABLE1_RULES.items()
        ]
        self.system = FuzzySystem(
            [Variable("slip", (0.0, x), sets(x)), Variable("slip_rate", (0.0, v), sets(v))],
            [outputs],
            rules,
            kind="sugeno",
            name="otoole_table1",
            and_method="prod",
            defuzzification="wtaver",
        )
        # The same system on two floats, spelled out (the engine's general scalar path
        # costs ~10 us a call): the spans, the sets in Table 1's order, and per rule the
        # sets it ANDs and its consequent.
        self._spans = (x, v)
        terms = ("low", "medium", "high")
        self._slip_sets = tuple(sets(x)[term].at for term in terms)
        self._slip_rate_sets = tuple(sets(v)[term].at for term in terms)
        gain = dict(zip(terms, self.gains, strict=True))
        self._table = tuple(
            (terms.index(a), terms.index(b), gain[c]) for (a, b), c in TABLE1_RULES.items()
        )
        low, high = outputs.range
        self._fallback = 0.5 * (low + high)

    def slip_rate_gain(self, slip: Values, slip_rate: Values) -> Values:
        """Return ``S11`` (rad/m) of eq 15 for slip ``x`` (m) and slip rate ``xdot`` (m/s).

        Floats give a float; arrays of equal shape (a batch of trials) an array.
        """
        if type(slip) is float and type(slip_rate) is float:
            if math.isfinite(slip) and math.isfinite(slip_rate):
                return self._gain_of_floats(slip, slip_rate)
        return self.system.evaluate({"slip": slip, "slip_rate": slip_rate})["S11"]

    def _gain_of_floats(self, slip: float, slip_rate: float) -> float:
        """Seed 000 eq 15 on finite floats, as :attr:`system` evaluates it (to the last bit).

        The inputs clipped to their universes, the triangles' memberships, each rule's
        strength their product (AND = prod), and ``S11`` the strengths' weighted average
        of the consequents (the middle of the output range if no rule fires).
        """
        x_span, v_span = self._spans
        x = 0.0 if slip < 0.0 else x_span if slip > x_span else slip
        v = 0.0 if slip_rate < 0.0 else v_span if slip_rate > v_span else slip_rate
        mu_x = [at(x) for at in self._slip_sets]
        mu_v = [at(v) for at in self._slip_rate_sets]
        strengths = [mu_x[a] * mu_v[b] for a, b, _ in self._table]
        total = sum([w * rule[2] for w, rule in zip(strengths, self._table, strict=True)])
        weight = sum(strengths)
        return total / weight if weight > 0.0 else self._fallback


class SlidingModeGains(NamedTuple):
    """The gains of the FSMC law (:func:`sliding_mode_torque`): floats, or arrays per trial.

    Attributes:
        position_gain: ``S12`` (1/s).
        rate_gain: ``S2`` (dimensionless).
        linear_gains: ``(k_x, k_theta, k_dtheta)`` of eq 11 (N m s/m, N m/rad, N m s/rad).
        switching_gain: ``rho`` (N m).
        boundary_layer: ``w`` (rad/s).
        torque_limit: ``u_max`` (N m).
    """

    position_gain: Values
    rate_gain: Values
    linear_gains: tuple[Values, Values, Values]
    switching_gain: Values
    boundary_layer: Values
    torque_limit: Values


def sliding_mode_torque(
    xp: Any,
    gains: SlidingModeGains,
    slip_rate: Values,
    finger_angle: Values,
    finger_rate: Values,
    rest_position: Values,
    slip_rate_gain: Values,
) -> tuple[Values, Values, Values, Values, Values]:
    """Seed 000 eq 10-13: the FSMC's torque from the conditioned signals.

    On floats (``xp = FLOAT_MATH``) or arrays over a batch of trials (``xp = numpy``).

    Returns:
        ``(theta - theta_d, s, u_L, u_N, u)``: the position error (rad), the sliding
        variable (rad/s), the linear and switching parts and the clipped torque (N m).
    """
    g = gains
    # Seed 000 eq 10: e = [xdot, theta - theta_d, thetadot]; s = S e, S11 from eq 15.
    error = finger_angle - rest_position
    s = slip_rate_gain * slip_rate + g.position_gain * error + g.rate_gain * finger_rate
    # Seed 000 eq 11: u_L = -(S B)^-1 (S A - W S) e, with Table 3's gains.
    k_x, k_theta, k_dtheta = g.linear_gains
    u_linear = k_x * slip_rate + k_theta * error + k_dtheta * finger_rate
    # Seed 000 eq 12-13: u_N = -rho sat(s / w), sat the unit saturation.
    u_switching = -g.switching_gain * xp.minimum(xp.maximum(s / g.boundary_layer, -1.0), 1.0)
    u = xp.minimum(xp.maximum(u_linear + u_switching, -g.torque_limit), g.torque_limit)
    return error, s, u_linear, u_switching, u


def slip_pd_torque(
    xp: Any,
    proportional_gain: Values,
    derivative_gain: Values,
    torque_limit: Values,
    slip_rate: Values,
    slip_acceleration: Values,
) -> Values:
    """Table 3's PD, ``u = k_p xdot + k_d xddot`` (signs for our conventions), clipped (N m).

    On floats (``xp = FLOAT_MATH``) or arrays over a batch of trials (``xp = numpy``).
    """
    # Seed 000 Table 3: the PD on the slip rate and acceleration, signs for our conventions.
    u = proportional_gain * slip_rate + derivative_gain * slip_acceleration
    return xp.minimum(xp.maximum(u, -torque_limit), torque_limit)


def _check_finite(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise ConfigurationError(name, value, "must be finite")
    return value


#: The diagnostics of :class:`FuzzySlidingModeController` (``ctrl.*`` in a log): the
#: observer's rest position (rad), the finger's error from it (rad), eq 11's ``s``, S11,
#: the linear and switching torques (N m), the conditioned slip rate (m/s) and
#: acceleration (m/s^2), and the front end's count of rejected samples.
FSMC_DIAGNOSTICS = SignalLayout(
    [
        ("rest_position", ()),
        ("position_error", ()),
        ("sliding_variable", ()),
        ("slip_rate_gain", ()),
        ("u_linear", ()),
        ("u_switching", ()),
        ("slip_rate", ()),
        ("slip_acceleration", ()),
        ("sensor_faults", ()),
    ]
)

#: The diagnostics of :class:`SlipPDController`: slip rate, slip acceleration, faults.
PD_DIAGNOSTICS = SignalLayout([("slip_rate", ()), ("slip_acceleration", ()), ("sensor_faults", ())])


class FuzzySlidingModeController:
    """The FSMC of seed 000: eq 11-13 with Table 3's gains, the fuzzy surface and eq 8.

        e      = [xdot, theta - theta_d, thetadot]            theta_d from eq 8
        s      = S11(x, xdot) xdot + S12 (theta - theta_d) + S2 thetadot
        u_L    = k_x xdot + k_theta (theta - theta_d) + k_dtheta thetadot     (eq 11)
        u_N    = -rho sat(s / w)                                             (eq 13)
        u      = clip(u_L + u_N, -u_max, u_max)

    Table 3: ``k = (8, -1000, -15)``, ``S12 = 300``, ``S2 = 1``, ``rho = 50``, ``w = 1``.
    The linear part is not re-scheduled with ``S11`` (sec 3: matched uncertainty). The
    gains are read when a run starts (:meth:`reset`).

    Args:
        nominal: The controller's model (for eq 8).
        surface: The fuzzy surface; None for :class:`FuzzySlidingSurface`'s defaults.
        boundary_layer: ``w`` of eq 13 (rad/s, the units of ``s``), > 0.
        switching_gain: ``rho`` (N m), >= 0.
        linear_gains: ``(k_x, k_theta, k_dtheta)`` (N m s/m, N m/rad, N m s/rad).
        position_gain: ``S12`` (1/s).
        rate_gain: ``S2`` (dimensionless), non-zero.
        observer_pole: ``F`` of eq 8 (1/s), < 0 (``E = -F``).
        conditioning: The sensor front end.
        torque_limit: ``u_max`` (N m), > 0: the command never exceeds it.
    """

    def __init__(
        self,
        nominal: NominalGrasp | None = None,
        surface: FuzzySlidingSurface | None = None,
        boundary_layer: float = 1.0,
        switching_gain: float = 50.0,
        linear_gains: tuple[float, float, float] = (8.0, -1000.0, -15.0),
        position_gain: float = 300.0,
        rate_gain: float = 1.0,
        observer_pole: float = -50.0,
        conditioning: SignalConditioning | None = None,
        torque_limit: float = 100.0,
    ):
        self.nominal = nominal if nominal is not None else NominalGrasp()
        self.surface = surface if surface is not None else FuzzySlidingSurface()
        self.boundary_layer = check_positive("boundary_layer", boundary_layer)
        self.switching_gain = check_nonnegative("switching_gain", switching_gain)
        if len(linear_gains) != 3:
            raise ConfigurationError("linear_gains", linear_gains, "must be three gains")
        self.linear_gains = tuple(_check_finite("linear_gains", g) for g in linear_gains)
        self.position_gain = _check_finite("position_gain", position_gain)
        self.rate_gain = _check_finite("rate_gain", rate_gain)
        if self.rate_gain == 0.0:
            raise ConfigurationError("rate_gain", rate_gain, "S2 must be non-zero (S B != 0)")
        self.observer = RestPositionObserver(self.nominal, observer_pole)
        self.conditioning = conditioning if conditioning is not None else SignalConditioning()
        self.torque_limit = check_positive("torque_limit", torque_limit)
        self._front: Conditioner | None = None
        self._gains = self.gains
        self._time = 0.0

    @property
    def gains(self) -> SlidingModeGains:
        """The gains of the law, as :func:`sliding_mode_torque` takes them."""
        k_x, k_theta, k_dtheta = self.linear_gains
        return SlidingModeGains(
            self.position_gain,
            self.rate_gain,
            (k_x, k_theta, k_dtheta),
            self.switching_gain,
            self.boundary_layer,
            self.torque_limit,
        )

    def reset(self, observation: Observation) -> None:
        """Start the front end and the observer at rest on ``observation``."""
        self._start(observation)

    def _start(self, observation: Observation) -> Conditioner:
        front = self._front = self.conditioning.start(observation)
        self.observer.reset(front.finger_angle)
        self._gains = self.gains
        self._time = observation.time
        return front

    def step(self, t: float, observation: Observation) -> Command:
        """Return the motor torque (N m) for the period from ``t`` (resets if never reset)."""
        front = self._front if self._front is not None else self._start(observation)
        front.take(observation)
        dt = max(t - self._time, 0.0)
        self._time = t
        rest = (
            self.observer.update(front.slip_rate, front.slip_acceleration, front.finger_angle, dt)
            if dt > 0.0
            else self.observer.rest_position
        )
        gain = self.surface.slip_rate_gain(front.slip, front.slip_rate)
        error, s, u_linear, u_switching, u = sliding_mode_torque(
            FLOAT_MATH,
            self._gains,
            front.slip_rate,
            front.finger_angle,
            front.finger_rate,
            rest,
            gain,
        )
        diagnostics = [
            rest,
            error,
            s,
            gain,
            u_linear,
            u_switching,
            front.slip_rate,
            front.slip_acceleration,
            float(front.faults),
        ]
        return Command(np.array([u]), SignalRecord(FSMC_DIAGNOSTICS, np.array(diagnostics)))


class SlipPDController:
    """Table 3's PD on the slip signals: ``u = k_p xdot + k_d xddot``, clipped to ``u_max``.

    Table 3 prints ``u = -0.7 xdot - 0.08 xddot``; in our conventions (a positive torque
    closes, the slip is positive along gravity) the signs are flipped so that a slip
    closes the finger. With no position term the finger holds wherever it stopped (the
    drive's damping ``De`` and the tiny back-drive ``n K dl``).

    Args:
        proportional_gain: ``k_p`` (N m s/m), >= 0 (0.7).
        derivative_gain: ``k_d`` (N m s^2/m), >= 0 (0.08).
        conditioning: The sensor front end.
        torque_limit: ``u_max`` (N m), > 0.
    """

    def __init__(
        self,
        proportional_gain: float = 0.7,
        derivative_gain: float = 0.08,
        conditioning: SignalConditioning | None = None,
        torque_limit: float = 100.0,
    ):
        self.proportional_gain = check_nonnegative("proportional_gain", proportional_gain)
        self.derivative_gain = check_nonnegative("derivative_gain", derivative_gain)
        self.conditioning = conditioning if conditioning is not None else SignalConditioning()
        self.torque_limit = check_positive("torque_limit", torque_limit)
        self._front: Conditioner | None = None

    def reset(self, observation: Observation) -> None:
        """Start the front end on ``observation``."""
        self._front = self.conditioning.start(observation)

    def step(self, t: float, observation: Observation) -> Command:
        """Return the motor torque (N m) for the period from ``t`` (resets if never reset)."""
        if self._front is None:
            self._front = self.conditioning.start(observation)
        front = self._front
        front.take(observation)
        u = slip_pd_torque(
            FLOAT_MATH,
            self.proportional_gain,
            self.derivative_gain,
            self.torque_limit,
            front.slip_rate,
            front.slip_acceleration,
        )
        diagnostics = [front.slip_rate, front.slip_acceleration, float(front.faults)]
        return Command(np.array([u]), SignalRecord(PD_DIAGNOSTICS, np.array(diagnostics)))
