"""Sensors of the arm plant: joint encoders and the wrist force/torque sensors.

The planar sensor reads ``[f_x, f_y, tau_z]``, the 6-axis one ``[f_x, f_y, f_z, tau_x,
tau_y, tau_z]`` (N, N m), both in the sensor frame. Each sensor samples at its own
period and holds its last reading (zero-order hold); the simulator calls ``sample_into``
when a sample is due (compiled, writing into its observation vector). Noise draws come
from a ``numpy.random.Generator`` the caller injects, so runs are reproducible.
:func:`quantise` is the scalar rounding the other plants' sensor models share.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import ClassVar

import numba
import numpy as np

from interact.errors import ConfigurationError, check_nonnegative, check_positive

__all__ = [
    "SMART3S2_ENCODER_RESOLUTION",
    "Encoders",
    "ForceTorqueSensor",
    "SpatialForceTorqueSensor",
    "quantise",
]

# 12-bit resolvers on the motor shafts (seed 004 sec VIII-A) behind reducers. The
# paper gives no gear ratios; we assume 1:160 on axes 2 and 3 and 1:80 on axis 5, so
# one resolver count is 2 pi / (4096 N) at the joint. Our choice, documented here.
SMART3S2_ENCODER_RESOLUTION = 2.0 * np.pi / (4096.0 * np.array([160.0, 160.0, 80.0]))

_jit = numba.njit(cache=True, fastmath=False, nogil=True)


def quantise(value: float, step: float) -> float:
    """Round ``value`` to the nearest multiple of ``step`` (both in the signal's units).

    A ``step`` of 0 (no quantisation) leaves ``value`` as it is. Ties round half to
    even, as Python's :func:`round`.
    """
    return step * round(value / step) if step > 0.0 else value


@dataclass
class Encoders:
    """Joint position sensors with quantisation and a drive-side velocity estimate.

    The position is rounded to whole counts of ``resolution``. The velocity is what a
    servo drive reports: the backward difference of the quantised positions over one
    sample period, smoothed by a first-order low-pass filter of cut-off
    ``velocity_cutoff_hz`` (discretised exactly for a held input).

    Args:
        resolution: One count per joint (rad), > 0.
        period: Sample period (s).
        velocity_cutoff_hz: Low-pass cut-off of the velocity estimate (Hz).
    """

    resolution: np.ndarray
    period: float = 1e-3
    velocity_cutoff_hz: float = 100.0
    _state: np.ndarray = field(init=False, repr=False)
    _alpha: float = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.resolution = np.asarray(self.resolution, dtype=float)
        if np.any(self.resolution <= 0.0):
            raise ConfigurationError("resolution", self.resolution, "every count must be > 0")
        check_positive("period", self.period)
        check_positive("velocity_cutoff_hz", self.velocity_cutoff_hz)
        self._alpha = 1.0 - float(np.exp(-2.0 * np.pi * self.velocity_cutoff_hz * self.period))

    def quantise(self, q: np.ndarray) -> np.ndarray:
        """``q`` rounded to whole counts (rad)."""
        return np.round(q / self.resolution) * self.resolution

    def reset(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Start from a known state; returns the first (position, velocity) reading."""
        # The compiled sample's state: the counts, the last position and velocity.
        self._state = np.array([self.resolution, self.quantise(q), np.asarray(v, dtype=float)])
        return self._state[1].copy(), self._state[2].copy()

    def sample(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """One sample: quantised position (rad) and filtered velocity (rad/s)."""
        n = self._state.shape[1]
        reading = np.empty(2 * n)
        self.sample_into(np.asarray(q, dtype=float), reading)
        return reading[:n], reading[n:]

    def sample_values(self, q: list[float]) -> tuple[list[float], list[float]]:
        """:meth:`sample` on a list of floats, returning lists."""
        position, velocity = self.sample(np.array(q, dtype=float))
        return position.tolist(), velocity.tolist()

    def sample_into(self, q: np.ndarray, out: np.ndarray) -> None:
        """One sample of ``q`` (rad, a float64 vector of ``n``), written into ``out``.

        ``out[:n]`` receives the quantised positions (rad), ``out[n:2n]`` the filtered
        velocities (rad/s): the simulator's path (its observation vector), compiled.
        """
        _sample_encoders(q, self.period, self._alpha, self._state, out)


@_jit
def _sample_encoders(q, period, alpha, state, out):
    """:meth:`Encoders.sample_into`; ``state`` rows: the counts, the last position, velocity.

    The position is ``round(q / count) * count`` with ties to even, as Python's
    :func:`round` (``+ 0.0`` turns a rounded -0 into its 0); the velocity the low-pass
    filtered backward difference ``v + alpha ((new - old) / period - v)``.
    """
    n = len(q)
    for i in range(n):
        count, old, v = state[0, i], state[1, i], state[2, i]
        position = (np.rint(q[i] / count) + 0.0) * count
        velocity = v + alpha * ((position - old) / period - v)
        state[1, i], state[2, i] = position, velocity
        out[i], out[n + i] = position, velocity


@dataclass
class ForceTorqueSensor:
    """A planar force/torque sensor: (f_x, f_y, tau_z) in its own frame.

    It reads the true wrench that the tool exerts on it (contact plus the tool's own
    gravity and inertial load, computed by the plant) plus a constant bias and
    Gaussian noise, clipped to its range, every ``period`` seconds (seed 004 sec VIII-A:
    force samples every 2 ms).

    Defaults: the ATI Gamma SI-130-10 ranges (130 N, 130 N, 10 N m). The noise
    (0.15 N, 0.15 N, 0.004 N m, 1 sigma) and bias (0.9 N, -1.4 N, 0.03 N m) are our
    choices: a few times the Gamma's resolution (1/40 N, 1/800 N m), as on an analog
    chain through a micro-controller board.

    Args:
        period: Sample period (s).
        bias: Constant offset (N, N, N m); any 3-sequence.
        noise_std: Standard deviation per channel (N, N, N m), >= 0.
        measuring_range: Saturation per channel (N, N, N m), > 0.
        rng: Noise generator.
        corrupt: Optional fault injector ``(t, reading) -> reading`` (NaN, dropouts,
            spikes) applied after noise, for robustness tests.
    """

    period: float = 2e-3
    bias: np.ndarray = field(default_factory=lambda: np.array([0.9, -1.4, 0.03]))
    noise_std: np.ndarray = field(default_factory=lambda: np.array([0.15, 0.15, 0.004]))
    measuring_range: np.ndarray = field(default_factory=lambda: np.array([130.0, 130.0, 10.0]))
    rng: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))
    corrupt: Callable[[float, np.ndarray], np.ndarray] | None = None
    channels: ClassVar[int] = 3

    def __post_init__(self) -> None:
        check_positive("period", self.period)
        self.bias = self._channels("bias", self.bias)
        self.noise_std = self._channels("noise_std", self.noise_std)
        self.measuring_range = self._channels("measuring_range", self.measuring_range)
        for value in self.noise_std:
            check_nonnegative("noise_std", value)
        for value in self.measuring_range:
            check_positive("measuring_range", value)
        # The values checked here are the ones sampled with (rows: bias, std, range),
        # and a row for each sample's noise draws.
        zeros = np.zeros(self.channels)
        self._model = np.array([self.bias, self.noise_std, self.measuring_range, zeros])

    def _channels(self, name: str, value: np.ndarray) -> np.ndarray:
        array = np.asarray(value, dtype=float)
        if array.size != self.channels:
            raise ConfigurationError(name, value, f"needs one value per channel ({self.channels})")
        return array.reshape(self.channels)

    def sample(self, t: float, true_wrench: np.ndarray) -> np.ndarray:
        """Return the reading for the true planar wrench ``[f_x, f_y, tau_z]`` at time ``t``."""
        reading = np.empty(self.channels)
        self.sample_into(t, np.array(true_wrench, dtype=float).reshape(self.channels), reading)
        return reading

    def sample_values(self, t: float, true_wrench: list[float]) -> list[float]:
        """:meth:`sample` on a list of floats, returning a list."""
        return self.sample(t, np.array(true_wrench, dtype=float)).tolist()

    def sample_into(self, t: float, true_parts: np.ndarray, out: np.ndarray) -> None:
        """Sample at time ``t`` (s), writing the reading into ``out`` (``channels`` floats).

        ``true_parts`` is the true wrench as ``k * channels`` floats, ``k`` parts summed
        in order (the simulator's: the tool's load, then the contact; sensor frame, N
        and N m). The noise is drawn first, then ``corrupt`` (if any) sees the reading.
        """
        self.rng.standard_normal(out=self._model[3])
        _read_wrench(true_parts, self._model, out)
        if self.corrupt is not None:
            out[:] = np.asarray(self.corrupt(t, out.copy()), dtype=float)


@_jit
def _read_wrench(true_parts, model, out):
    """``clip(w + bias + std * noise, -range, range)`` per channel, ``w`` the parts' sum.

    ``model`` rows: bias, std, range, noise.
    """
    channels = len(out)
    for i in range(channels):
        w = true_parts[i]
        for k in range(channels + i, len(true_parts), channels):
            w += true_parts[k]
        value = w + model[0, i] + model[1, i] * model[3, i]
        limit = model[2, i]
        if value < -limit:  # NaN passes, as through Python's min(max(...))
            value = -limit
        if value > limit:
            value = limit
        out[i] = value


@dataclass
class SpatialForceTorqueSensor(ForceTorqueSensor):
    """A 6-axis wrist force/torque sensor: ``[f_x, f_y, f_z, tau_x, tau_y, tau_z]``.

    As :class:`ForceTorqueSensor` (the tool's load plus the contact, bias, Gaussian
    noise, range, own period), on all six axes of the sensor frame (N, N m).

    Defaults: the ATI Gamma SI-130-10 ranges (130 N, 130 N, 400 N, 10 N m x 3); the
    noise (0.15 N, 0.15 N, 0.25 N, 0.004 N m x 3, 1 sigma) and bias (0.9 N, -1.4 N,
    2.1 N, 0.03 N m, -0.02 N m, 0.03 N m) are our choices, as for the planar sensor.

    Args:
        period: Sample period (s).
        bias: Constant offset per axis; any 6-sequence.
        noise_std: Standard deviation per axis, >= 0.
        measuring_range: Saturation per axis, > 0.
        rng: Noise generator.
        corrupt: Optional fault injector ``(t, reading) -> reading``.
    """

    bias: np.ndarray = field(default_factory=lambda: np.array([0.9, -1.4, 2.1, 0.03, -0.02, 0.03]))
    noise_std: np.ndarray = field(
        default_factory=lambda: np.array([0.15, 0.15, 0.25, 0.004, 0.004, 0.004])
    )
    measuring_range: np.ndarray = field(
        default_factory=lambda: np.array([130.0, 130.0, 400.0, 10.0, 10.0, 10.0])
    )
    channels: ClassVar[int] = 6
