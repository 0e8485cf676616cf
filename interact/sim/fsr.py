"""Force Sensing Resistor taxels and their board: seed 002 (Birglen & Gosselin 2005) eq 1-6.

An Interlink FSR's resistance falls as the normal force on its pad grows. Sec IV-A
fits the calibration curve of eq 3, ``F = p1 / (R_FSR + q1)`` (F in kg-force, R in
kOhm), with the constants of eq 4 (distal: ``p1 = 0.89``, ``q1 = -1.18``; proximal and
intermediate: ``p1 = 6.95``, ``q1 = -4.51``). The board of sec III (Fig. 2) is an
inverting amplifier whose feedback is ``R2a``, or ``R2a`` in parallel with
``R2b + Ri`` when a CMOS 4066 switch (internal resistance ``Ri``, 1050 Ohm typical for
the MC14066B) closes: ``V_out = R2 Vcc / R_FSR`` with ``R2`` of eq 6. Inverting that
chain gives eq 5, ``F = G p1 V_out / (q1 V_out + R2 Vcc)``, which the paper recommends
over (3) and (1) for its numerical accuracy; ``G`` is a per-sensor fine-tuning gain
(ideal 1).

Here, :class:`FsrCurve` is eq 3-4, :class:`FsrAmplifier` eq 1, 2, 5 and 6 (with a
design helper that picks the resistors from the two force ranges of sec III, "0 - 2 kg
or 0 - 10 kg"), :func:`pad_shares` spreads a contact's normal force over the pads it
touches, and :class:`TactileSkin` (the layout and settings) with its drawn
:class:`FsrBoard` turns the forces on the eight pads into the board's sampled
voltages (per-device sensitivity spread, electrical noise, the rails, a 12-bit
converter). Forces are in newtons at this module's interface; eq 3-5 work in kg-force
(``1 kg = 9.80665 N``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from interact.errors import ConfigurationError, check_nonnegative, check_positive

__all__ = [
    "DISTAL_AMPLIFIER",
    "DISTAL_CURVE",
    "KG_FORCE_N",
    "PROXIMAL_AMPLIFIER",
    "PROXIMAL_CURVE",
    "FsrAmplifier",
    "FsrBoard",
    "FsrCurve",
    "TactileSkin",
    "Taxel",
    "pad_shares",
]

FloatArray = NDArray[np.float64]

KG_FORCE_N = 9.80665
"""Newtons per kilogram-force: the paper's loads (eq 3-5) are in kg."""


@dataclass(frozen=True)
class FsrCurve:
    """The calibration curve of eq 3, ``F = p1 / (R_FSR + q1)``.

    Attributes:
        p1_kohm_kg: ``p1`` (kOhm kg), > 0.
        q1_kohm: ``q1`` (kOhm), <= 0; the resistance tends to ``-q1`` under a large load.
    """

    p1_kohm_kg: float
    q1_kohm: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "p1_kohm_kg", check_positive("p1_kohm_kg", self.p1_kohm_kg))
        q1 = float(self.q1_kohm)
        if not (math.isfinite(q1) and q1 <= 0.0):
            raise ConfigurationError(
                "q1_kohm", self.q1_kohm, "must be finite and <= 0 (-q1 is R_FSR at infinite load)"
            )
        object.__setattr__(self, "q1_kohm", q1)

    def scaled(self, factor: float) -> FsrCurve:
        """Return the curve of a device ``factor`` times as sensitive (``p1`` scaled), > 0."""
        return FsrCurve(self.p1_kohm_kg * check_positive("factor", factor), self.q1_kohm)

    def force_kg(self, resistance_kohm: ArrayLike) -> FloatArray:
        """Eq 3: the load (kg) that gives ``R_FSR`` (kOhm); 0 for an open circuit."""
        r = np.asarray(resistance_kohm, dtype=float)
        with np.errstate(divide="ignore"):
            return np.where(np.isinf(r), 0.0, self.p1_kohm_kg / (r + self.q1_kohm))

    def resistance_kohm(self, force_kg: ArrayLike) -> FloatArray:
        """Eq 3 inverted, ``R_FSR = p1 / F - q1`` (kOhm); infinite at ``F <= 0`` (no load)."""
        f = np.asarray(force_kg, dtype=float)
        with np.errstate(divide="ignore"):
            return np.where(f > 0.0, self.p1_kohm_kg / np.maximum(f, 1e-300) - self.q1_kohm, np.inf)


DISTAL_CURVE = FsrCurve(0.89, -1.18)
"""Eq 4, the distal phalanx's FSR (R-square 0.91)."""

PROXIMAL_CURVE = FsrCurve(6.95, -4.51)
"""Eq 4, the proximal and intermediate phalanges' FSR (R-square 0.99)."""


@dataclass(frozen=True)
class FsrAmplifier:
    """The double-gain inverting amplifier of Fig. 2 (eq 1, 2, 5, 6).

    As printed, eq 1 puts ``mu`` beside ``R2b`` in the denominator; that gives eq 6's
    ``R2`` when the switch is closed (``mu = 1``) but not ``R2a`` when it is open. We
    use the circuit's own feedback resistance, eq 6, in both cases:
    ``V_out = R2 Vcc / R_FSR`` (``V_ref = -Vcc`` from the negative supply), clipped to
    the rails ``[0, Vcc]``.

    Attributes:
        r2a_kohm: ``R2a`` (kOhm), > 0.
        r2b_kohm: ``R2b`` (kOhm), >= 0.
        switch_kohm: ``Ri``, the analog switch's on-resistance (kOhm; MC14066B: 1.05).
        supply_v: ``Vcc`` (V), > 0 (our choice: 5 V).
    """

    r2a_kohm: float
    r2b_kohm: float
    switch_kohm: float = 1.05
    supply_v: float = 5.0

    def __post_init__(self) -> None:
        check_positive("r2a_kohm", self.r2a_kohm)
        check_nonnegative("r2b_kohm", self.r2b_kohm)
        check_nonnegative("switch_kohm", self.switch_kohm)
        check_positive("supply_v", self.supply_v)

    @classmethod
    def for_ranges(
        cls,
        curve: FsrCurve,
        precision_kg: float,
        power_kg: float,
        switch_kohm: float = 1.05,
        supply_v: float = 5.0,
    ) -> FsrAmplifier:
        """Design the resistors that map ``0 - Vcc`` to ``0 - precision_kg`` and ``0 - power_kg``.

        Full scale is where ``R_FSR = R2`` (``V_out = Vcc``): eq 3 gives
        ``R2 = p1 / F_max - q1`` for each range; ``R2a`` is the precision one (eq 6,
        ``mu = 0``) and ``R2b`` follows from the parallel combination (``mu = 1``).

        Raises:
            ConfigurationError: Ranges not positive, or ``power_kg <= precision_kg``.
        """
        check_positive("precision_kg", precision_kg)
        if not power_kg > precision_kg:
            raise ConfigurationError(
                "power_kg", power_kg, f"must exceed precision_kg={precision_kg} (the wide range)"
            )
        r2a = curve.p1_kohm_kg / precision_kg - curve.q1_kohm
        r2_power = curve.p1_kohm_kg / power_kg - curve.q1_kohm
        branch = r2a * r2_power / (r2a - r2_power)
        if branch < switch_kohm:
            raise ConfigurationError(
                "power_kg", power_kg, f"needs R2b + Ri = {branch:.3g} kOhm >= Ri = {switch_kohm}"
            )
        return cls(r2a, branch - switch_kohm, switch_kohm, supply_v)

    def feedback_kohm(self, power_grasp: bool) -> float:
        """Eq 6: ``R2 = R2a (R2b + Ri) / (R2a + R2b + Ri)`` (power, ``mu = 1``) or ``R2a``."""
        if not power_grasp:
            return self.r2a_kohm
        branch = self.r2b_kohm + self.switch_kohm
        return self.r2a_kohm * branch / (self.r2a_kohm + branch)

    def voltage(self, resistance_kohm: ArrayLike, power_grasp: bool) -> FloatArray:
        """Eq 1 (with eq 6's ``R2``): ``V_out = R2 Vcc / R_FSR`` (V), within the rails."""
        r = np.asarray(resistance_kohm, dtype=float)
        with np.errstate(divide="ignore"):
            v = self.feedback_kohm(power_grasp) * self.supply_v / r
        return np.clip(v, 0.0, self.supply_v)

    def force_kg(
        self, voltage: ArrayLike, curve: FsrCurve, power_grasp: bool, gain: ArrayLike = 1.0
    ) -> FloatArray:
        """Eq 5: ``F = G p1 V_out / (q1 V_out + R2 Vcc)`` (kg), voltages clipped to the rails.

        Finite for every voltage in ``[0, Vcc]`` when ``R2 + q1 > 0`` (checked by
        :meth:`full_scale_kg`; true for every amplifier built by :meth:`for_ranges`).
        """
        v = np.clip(np.asarray(voltage, dtype=float), 0.0, self.supply_v)
        r2 = self.feedback_kohm(power_grasp)
        return (
            np.asarray(gain, dtype=float)
            * curve.p1_kohm_kg
            * v
            / (curve.q1_kohm * v + r2 * self.supply_v)
        )

    def full_scale_kg(self, curve: FsrCurve, power_grasp: bool) -> float:
        """Return the load (kg) that drives the output to ``Vcc``: eq 3 at ``R_FSR = R2``.

        Raises:
            ConfigurationError: ``R2 + q1 <= 0``: the output would not saturate before
                eq 5 diverges (choose a larger feedback resistor).
        """
        r2 = self.feedback_kohm(power_grasp)
        if not r2 + curve.q1_kohm > 0.0:
            raise ConfigurationError(
                "amplifier", self, f"needs R2 + q1 > 0 (R2 = {r2:.4g}, q1 = {curve.q1_kohm})"
            )
        return curve.p1_kohm_kg / (r2 + curve.q1_kohm)


PROXIMAL_AMPLIFIER = FsrAmplifier.for_ranges(PROXIMAL_CURVE, precision_kg=2.0, power_kg=10.0)
"""Proximal and intermediate boards: 0 - 2 kg (precision) and 0 - 10 kg (power), sec III."""

DISTAL_AMPLIFIER = FsrAmplifier.for_ranges(DISTAL_CURVE, precision_kg=1.0, power_kg=5.0)
"""Distal board, more sensitive (sec III): 0 - 1 kg and 0 - 5 kg (our choice of ranges)."""


def pad_shares(
    contact_m: float,
    half_width_m: float,
    pad_centres_m: Sequence[float],
    pad_lengths_m: Sequence[float],
) -> list[float]:
    """Fraction of a contact's normal force that lands on each pad of one phalanx.

    The pressure along the phalanx is the elliptical (Hertz line-contact) profile
    ``p(s) ~ sqrt(1 - ((s - s_c) / a)**2)`` of half-width ``a``; a pad covering
    ``[c - l/2, c + l/2]`` carries its integral, in closed form: the profile's share on
    ``[-1, u]`` (in units of ``a``, ``u`` clipped to ``[-1, 1]``) is
    ``1/2 + (u sqrt(1 - u^2) + asin(u)) / pi``. Pressure that falls between pads is
    not sensed, as on the real finger.

    Args:
        contact_m: ``s_c``, the contact's position along the phalanx axis (m).
        half_width_m: ``a`` (m), > 0.
        pad_centres_m: Pad centres along the same axis (m).
        pad_lengths_m: Pad lengths (m).

    Returns:
        One share in ``[0, 1]`` per pad; they sum to at most 1.
    """
    shares = []
    sqrt, asin, pi = math.sqrt, math.asin, math.pi
    for centre, length in zip(pad_centres_m, pad_lengths_m, strict=True):
        upper = (centre + 0.5 * length - contact_m) / half_width_m
        lower = (centre - 0.5 * length - contact_m) / half_width_m
        if upper <= -1.0 or lower >= 1.0:  # the pad is beyond the profile
            shares.append(0.0)
            continue
        # The share at u = 1 is 1 and at u = -1 is 0, exactly in floating point too.
        high = 1.0 if upper >= 1.0 else 0.5 + (upper * sqrt(1.0 - upper * upper) + asin(upper)) / pi
        low = 0.0 if lower <= -1.0 else 0.5 + (lower * sqrt(1.0 - lower * lower) + asin(lower)) / pi
        shares.append(high - low)
    return shares


@dataclass(frozen=True)
class Taxel:
    """One FSR pad on a phalanx.

    Attributes:
        name: Its name (the URDF frame at the pad's centre).
        phalanx: 0 proximal, 1 intermediate, 2 distal.
        position_m: Pad centre along the phalanx axis from its joint (m).
        pad_length_m: Length of the active area along the axis (m), > 0.
        curve: The nominal calibration curve (eq 4).
        amplifier: Its board channel (eq 1, 6).
    """

    name: str
    phalanx: int
    position_m: float
    pad_length_m: float
    curve: FsrCurve
    amplifier: FsrAmplifier

    def __post_init__(self) -> None:
        if self.phalanx not in (0, 1, 2):
            raise ConfigurationError("phalanx", self.phalanx, "must be 0, 1 or 2")
        check_nonnegative("position_m", self.position_m)
        check_positive("pad_length_m", self.pad_length_m)


@dataclass(frozen=True)
class TactileSkin:
    """The taxels of sec II and the board's sampling: forces (N) in, volts out.

    Each device's true curve is its nominal one with ``p1`` scaled by a factor drawn
    once, uniformly in ``1 +- sensitivity_spread`` (the spread the paper's gain ``G``
    of eq 5 is there to tune out). A sample is ``V_out`` of eq 1 plus Gaussian noise,
    clipped to the rails and quantised by an ``adc_bits`` converter over ``[0, Vcc]``.

    Attributes:
        taxels: The pads, in the order of the ``"fsr_voltage"`` signal.
        power_grasp: The switch of eq 2 (``mu = 1``: the wide, power-grasp range).
        contact_half_width_m: Half-width of the pressure profile (m; our choice 4 mm,
            a rubber skin over the pads).
        noise_std_v: Electrical noise on ``V_out`` (V, our choice 5 mV).
        adc_bits: Converter resolution (our choice: 12 bits).
        sensitivity_spread: Relative spread of the devices' ``p1``, in [0, 1).
    """

    taxels: tuple[Taxel, ...]
    power_grasp: bool = True
    contact_half_width_m: float = 0.004
    noise_std_v: float = 0.005
    adc_bits: int = 12
    sensitivity_spread: float = 0.05

    def __post_init__(self) -> None:
        object.__setattr__(self, "taxels", tuple(self.taxels))
        if not self.taxels or not all(isinstance(t, Taxel) for t in self.taxels):
            raise ConfigurationError("taxels", self.taxels, "must be a non-empty tuple of Taxel")
        check_positive("contact_half_width_m", self.contact_half_width_m)
        check_nonnegative("noise_std_v", self.noise_std_v)
        if not (isinstance(self.adc_bits, int) and 1 <= self.adc_bits <= 24):
            raise ConfigurationError("adc_bits", self.adc_bits, "must be an integer in [1, 24]")
        if not 0.0 <= self.sensitivity_spread < 1.0:
            raise ConfigurationError(
                "sensitivity_spread", self.sensitivity_spread, "must be in [0, 1)"
            )

    def draw_board(self, rng: np.random.Generator) -> FsrBoard:
        """Draw the physical board: each device's true curve, with ``rng``."""
        spread = self.sensitivity_spread
        factors = rng.uniform(1.0 - spread, 1.0 + spread, size=len(self.taxels))
        curves = tuple(t.curve.scaled(f) for t, f in zip(self.taxels, factors, strict=True))
        return FsrBoard(self, curves)


class FsrBoard:
    """The taxels of a :class:`TactileSkin` with their drawn devices, vectorised.

    Args:
        skin: The layout and the board's settings.
        curves: The true curve of each device (eq 3), in the order of ``skin.taxels``.
    """

    def __init__(self, skin: TactileSkin, curves: Sequence[FsrCurve]):
        if len(curves) != len(skin.taxels):
            raise ConfigurationError(
                "curves", len(curves), f"needs one per taxel ({len(skin.taxels)})"
            )
        self.skin = skin
        self.curves = tuple(curves)
        taxels = skin.taxels
        self._p1 = [c.p1_kohm_kg for c in self.curves]
        self._q1 = [c.q1_kohm for c in self.curves]
        self._supply = [t.amplifier.supply_v for t in taxels]
        # R2 Vcc of eq 1 per channel, and one converter step (V).
        self._gain = [
            t.amplifier.feedback_kohm(skin.power_grasp) * t.amplifier.supply_v for t in taxels
        ]
        self._lsb = [supply / (2**skin.adc_bits - 1) for supply in self._supply]
        self._pads = [
            (
                [i for i, t in enumerate(taxels) if t.phalanx == k],
                [t.position_m for t in taxels if t.phalanx == k],
                [t.pad_length_m for t in taxels if t.phalanx == k],
            )
            for k in range(3)
        ]

    def pad_forces(
        self, phalanx_forces_n: Sequence[float], contacts_m: Sequence[float]
    ) -> list[float]:
        """Return the normal force on each pad (N), one contact per phalanx (:func:`pad_shares`).

        Args:
            phalanx_forces_n: The force pressing each phalanx's inner face (N, >= 0).
            contacts_m: Where each acts along its phalanx axis (m).
        """
        forces = [0.0] * len(self.curves)
        half_width = self.skin.contact_half_width_m
        for (index, centres, lengths), force, position in zip(
            self._pads, phalanx_forces_n, contacts_m, strict=True
        ):
            if force > 0.0:
                for i, share in zip(
                    index, pad_shares(position, half_width, centres, lengths), strict=True
                ):
                    forces[i] = force * share
        return forces

    def sample(self, pad_forces_n: ArrayLike, rng: np.random.Generator) -> FloatArray:
        """One reading of the board (V per taxel): eq 3 inverted, eq 1, noise, rails, ADC."""
        forces = np.asarray(pad_forces_n, dtype=float).reshape(len(self.curves)).tolist()
        return np.array(self.read(forces, rng))

    def read(self, pad_forces_n: Sequence[float], rng: np.random.Generator) -> list[float]:
        """:meth:`sample` on floats: the volts (V per taxel) as a list, the same numbers."""
        n = len(self.curves)
        noise = self.skin.noise_std_v
        draws = rng.normal(0.0, noise, size=n).tolist() if noise > 0.0 else [0.0] * n
        volts = []
        for force, gain, p1, q1, supply, lsb, draw in zip(
            pad_forces_n,
            self._gain,
            self._p1,
            self._q1,
            self._supply,
            self._lsb,
            draws,
            strict=True,
        ):
            load = (0.0 if force < 0.0 else force) / KG_FORCE_N  # kg
            # V = R2 Vcc / R_FSR with R_FSR = p1 / F - q1 (eq 3): V = R2 Vcc F / (p1 - q1 F).
            v = gain * load / (p1 - q1 * load)
            if noise > 0.0:
                v = v + draw
            v = 0.0 if v < 0.0 else supply if v > supply else v
            volts.append(round(v / lsb) * lsb)
        return volts
