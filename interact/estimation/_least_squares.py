"""Column-scaled linear least squares of stacked sensor channels, for the tip identifications.

Both tip-dynamics identifications (planar eq 5-6 and its 6-axis form) stack
``w_k = Phi_k theta`` over free-space samples and solve it with each regressor column
scaled to unit norm, so that the condition number measures the excitation, not the
units. Rows whose reading or regressor is not finite are skipped.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from interact.errors import ConfigurationError

CONDITION_LIMIT = 1e6
"""The largest condition number of the scaled regressor that still identifies every parameter."""


class LinearFit(NamedTuple):
    """A scaled least-squares fit.

    Attributes:
        theta: The parameters.
        regressor: The finite rows of the regressor, ``(M, P)``.
        target: The matching readings, ``(M,)``.
        channels: The sensor channel of each row, ``(M,)``.
        condition: The scaled regressor's condition number.
    """

    theta: np.ndarray
    regressor: np.ndarray
    target: np.ndarray
    channels: np.ndarray
    condition: float


def fit_scaled(
    regressor: np.ndarray, wrenches: np.ndarray, names: tuple[str, ...], excitation: str
) -> LinearFit:
    """Fit ``wrenches (N, C) = regressor (N, C, P) theta`` (module docstring).

    Args:
        regressor: ``(N, C, P)``: per sample and channel, the row of ``theta``'s factors.
        wrenches: ``(N, C)`` readings.
        names: The ``P`` parameters' names (for the error of one not excited).
        excitation: What to excite, for the error of a poor excitation.

    Raises:
        ConfigurationError: Fewer than ``P`` finite readings, a parameter not excited
            at all, or a condition number above :data:`CONDITION_LIMIT`.
    """
    channels_per_sample, parameters = regressor.shape[-2:]
    rows = regressor.reshape(-1, parameters)
    target = wrenches.reshape(-1)
    valid = np.isfinite(target) & np.all(np.isfinite(rows), axis=1)
    rows, target = rows[valid], target[valid]
    if len(target) < parameters:
        raise ConfigurationError("wrenches", len(target), f"need >= {parameters} finite readings")
    scale = np.linalg.norm(rows, axis=0)
    if np.any(scale == 0.0):
        missing = [names[k] for k in np.flatnonzero(scale == 0.0)]
        raise ConfigurationError("motion", f"no excitation of {missing}", "excite every parameter")
    solution, *_ = np.linalg.lstsq(rows / scale, target, rcond=None)
    condition = float(np.linalg.cond(rows / scale))
    if condition > CONDITION_LIMIT:
        raise ConfigurationError("motion", f"condition number {condition:.3g}", excitation)
    channels = np.flatnonzero(valid) % channels_per_sample
    return LinearFit(solution / scale, rows, target, channels, condition)


def channel_rms(fit: LinearFit, theta: np.ndarray, channels: int) -> np.ndarray:
    """Return the RMS residual of ``theta`` per sensor channel (NaN for a channel with no row)."""
    residual = fit.target - fit.regressor @ theta
    return np.array(
        [
            np.sqrt(np.mean(residual[fit.channels == k] ** 2))
            if np.any(fit.channels == k)
            else np.nan
            for k in range(channels)
        ]
    )
