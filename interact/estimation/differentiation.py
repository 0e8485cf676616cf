"""Derivatives of sampled signals: causal (online) and zero-phase (offline, for identification)."""

from __future__ import annotations

import math

import numpy as np
from scipy.signal import savgol_filter

from interact.errors import ConfigurationError, check_positive

__all__ = ["FilteredDerivative", "InputObserver", "savgol_derivatives"]


class FilteredDerivative:
    """Causal derivative: backward difference smoothed by a first-order low-pass.

    ``d_k = d_(k-1) + alpha ((x_k - x_(k-1)) / T - d_(k-1))``, ``alpha = 1 - exp(-2 pi f_c T)``:
    the exact discretisation of ``s / (1 + s / (2 pi f_c))`` for a signal held over the
    period. Its group delay at low frequency is ``1 / (2 pi f_c)`` plus half a period.
    A non-finite input sample is skipped (the output holds).

    Args:
        period: Sample period ``T`` (s).
        cutoff_hz: ``f_c`` (Hz).
        size: Number of channels.
    """

    def __init__(self, period: float, cutoff_hz: float, size: int):
        self.period = check_positive("period", period)
        check_positive("cutoff_hz", cutoff_hz)
        self.alpha = 1.0 - math.exp(-2.0 * math.pi * cutoff_hz * self.period)
        self.size = int(size)
        self.reset()

    def reset(self, value: np.ndarray | None = None, derivative: np.ndarray | None = None) -> None:
        """Start from ``value`` with derivative ``derivative`` (zeros by default)."""
        self._previous = None if value is None else _floats(value)
        self._derivative = [0.0] * self.size if derivative is None else _floats(derivative)

    @property
    def derivative(self) -> np.ndarray:
        """The current derivative estimate."""
        return np.array(self._derivative)

    def update(self, value: np.ndarray) -> np.ndarray:
        """Add sample ``x_k``; returns the derivative estimate."""
        return np.array(self.update_values(_floats(value)))

    def update_values(self, value: list[float]) -> list[float]:
        """:meth:`update` on a list of floats, returning a list."""
        if not all(map(math.isfinite, value)):
            return list(self._derivative)
        previous = self._previous
        if previous is not None:
            period, alpha = self.period, self.alpha
            self._derivative = [
                d + alpha * ((x - x0) / period - d)
                for d, x, x0 in zip(self._derivative, value, previous, strict=True)
            ]
        self._previous = list(value)
        return list(self._derivative)


class InputObserver:
    """Velocity of a sampled position whose acceleration command is known.

    For ``xddot = a + b`` with the commanded acceleration ``a`` known and ``b`` an
    unknown, slowly varying bias (eq 25: ``Pddot = y + eta``), the observer

        ``xhat' = vhat + 3 w r``,  ``vhat' = a + bhat + 3 w^2 r``,  ``bhat' = w^3 r``,
        ``r = x - xhat``,

    has its three poles at ``-w``; it is integrated by forward Euler over the period
    (discrete poles at ``1 - w T``; stable for ``w T < 2``). The commanded acceleration
    carries the fast part of the velocity, so the position measurement only corrects it
    below ``w``: the position's quantisation reaches ``vhat`` filtered at ``w`` instead
    of differenced. A constant ``b`` leaves no steady velocity error. A non-finite
    sample is skipped (the estimate coasts on ``a + bhat``).

    Args:
        period: Sample period ``T`` (s).
        bandwidth: ``w`` (rad/s).
        size: Number of channels.
    """

    def __init__(self, period: float, bandwidth: float, size: int):
        self.period = check_positive("period", period)
        self.bandwidth = check_positive("bandwidth", bandwidth)
        if self.bandwidth * self.period >= 2.0:
            raise ConfigurationError(
                "bandwidth", bandwidth, f"w T must be < 2 (T = {period} s) for the Euler step"
            )
        self.size = int(size)
        self.reset(np.zeros(self.size))

    def reset(self, position: np.ndarray, velocity: np.ndarray | None = None) -> None:
        """Start at ``position`` with ``velocity`` (zeros by default) and no bias."""
        self._position = _floats(position)
        self._velocity = [0.0] * self.size if velocity is None else _floats(velocity)
        self._bias = [0.0] * self.size

    @property
    def position(self) -> np.ndarray:
        """``xhat``."""
        return np.array(self._position)

    @property
    def velocity(self) -> np.ndarray:
        """``vhat``."""
        return np.array(self._velocity)

    @property
    def bias(self) -> np.ndarray:
        """``bhat``."""
        return np.array(self._bias)

    def update(self, position: np.ndarray, acceleration: np.ndarray) -> np.ndarray:
        """One Euler step from the measured ``x_k`` with the acceleration ``a``.

        Returns ``vhat`` one period on (``vhat_(k+1|k)``). A controller that needs the
        velocity before it computes its next command passes the last one: the command is
        held, so it is the best guess of the next.
        """
        return np.array(self.update_values(_floats(position), _floats(acceleration)))

    def update_values(self, position: list[float], acceleration: list[float]) -> list[float]:
        """:meth:`update` on lists of floats, returning a list."""
        w, period = self.bandwidth, self.period
        w3 = w**3
        positions, velocities, biases = [], [], []
        for x, a, x_hat, v_hat, b_hat in zip(
            position, acceleration, self._position, self._velocity, self._bias, strict=True
        ):
            residual = x - x_hat
            if not math.isfinite(residual):
                residual = 0.0
            positions.append(x_hat + period * (v_hat + 3.0 * w * residual))
            velocities.append(v_hat + period * ((a + b_hat) + 3.0 * w * w * residual))
            biases.append(b_hat + period * w3 * residual)
        self._position, self._velocity, self._bias = positions, velocities, biases
        return list(velocities)


def _floats(values: np.ndarray | list[float]) -> list[float]:
    return np.asarray(values, dtype=float).tolist()


def savgol_derivatives(
    signal: np.ndarray, period: float, window_s: float = 0.05, order: int = 3
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Zero-phase smoothed value, first and second derivative (Savitzky-Golay), offline.

    For identification from logged data: fitting a local polynomial of ``order`` over a
    ``window_s`` window removes quantisation noise without the lag of a causal filter.

    Args:
        signal: ``(N, k)`` samples at a uniform period.
        period: The sample period (s).
        window_s: Window length (s); made odd in samples.
        order: Polynomial order (>= 2 for a second derivative).
    """
    if not isinstance(order, int) or isinstance(order, bool) or order < 2:
        raise ConfigurationError("order", order, "must be an integer >= 2 (a second derivative)")
    check_positive("period", period)
    check_positive("window_s", window_s)
    signal = np.asarray(signal, dtype=float)
    if signal.ndim not in (1, 2) or not np.all(np.isfinite(signal)):
        raise ConfigurationError("signal", signal.shape, "must be (N,) or (N, k) finite samples")
    samples = window_s / period
    if samples > len(signal):
        raise ConfigurationError(
            "window_s", window_s, f"spans {samples:.0f} samples; the signal has {len(signal)}"
        )
    window = int(round(samples)) | 1
    if window <= order or window > len(signal):
        raise ConfigurationError(
            "window_s", window_s, f"must span more than {order} samples and fit in the signal"
        )
    smooth = savgol_filter(signal, window, order, deriv=0, axis=0)
    first = savgol_filter(signal, window, order, deriv=1, delta=period, axis=0)
    second = savgol_filter(signal, window, order, deriv=2, delta=period, axis=0)
    return smooth, first, second
