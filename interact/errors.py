"""Exceptions of interact.

Every error derives from :class:`InteractError` and from the built-in exception a
caller would naturally catch (``ValueError``, ``KeyError``...). Each carries the bad
value and, where there is a finite set of valid choices, those choices, so that the
message says both what was wrong and how to fix it.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import numpy as np


class InteractError(Exception):
    """Base class of every error raised by interact."""


class ModelError(InteractError, ValueError):
    """A robot model could not be loaded or queried.

    Attributes:
        value: The offending input (a name, a path, a frame name, an array shape).
        choices: The valid choices, when there is a finite set of them.
    """

    def __init__(self, message: str, value: Any = None, choices: Iterable[str] | None = None):
        self.value = value
        self.choices = sorted(choices) if choices is not None else None
        if self.choices is not None:
            message = f"{message} (valid choices: {', '.join(self.choices)})"
        super().__init__(message)


class ConfigurationError(InteractError, ValueError):
    """A parameter of a controller, estimator, plant or experiment is invalid.

    Raised by constructors that validate gains, shapes, signs and ranges. The message
    names the parameter, the value received and the condition it must satisfy.

    Attributes:
        name: The parameter's name.
        value: The value received.
    """

    def __init__(self, name: str, value: Any, requirement: str):
        self.name = name
        self.value = value
        super().__init__(f"{name}={value!r} is invalid: {requirement}")


class SignalError(InteractError, KeyError):
    """An observation or a log was asked for a signal it does not hold.

    Attributes:
        value: The signal name asked for.
        choices: The signal names that exist.
    """

    def __init__(self, value: str, choices: Iterable[str]):
        self.value = value
        self.choices = sorted(choices)
        super().__init__(f"no signal named {value!r} (available: {', '.join(self.choices)})")

    def __str__(self) -> str:
        return str(self.args[0])


class FisFormatError(InteractError, ValueError):
    """A MATLAB Fuzzy Logic Toolbox ``.fis`` file is malformed.

    Attributes:
        path: The file (or ``"<string>"``).
        line: The 1-based line number where the problem was found.
    """

    def __init__(self, path: str, line: int, reason: str):
        self.path = path
        self.line = line
        super().__init__(f"{path}, line {line}: {reason}")


class LogFormatError(InteractError, ValueError):
    """A file given to :meth:`interact.Log.load` is not a log that ``Log.save`` wrote.

    Attributes:
        path: The file.
        reason: What is wrong with it.
    """

    def __init__(self, path: str, reason: str):
        self.path = path
        self.reason = reason
        super().__init__(f"{path}: {reason} (Log.load reads the .npz files of Log.save)")


def check_number(name: str, value: float) -> float:
    """Return ``value`` as a float, or raise ConfigurationError naming ``name``.

    Text and booleans are refused, though ``float`` would take ``"8"`` and ``True``.
    """
    if isinstance(value, (str, bytes, bool)):
        raise ConfigurationError(name, value, "must be a number")
    try:
        return float(value)
    except (TypeError, ValueError):
        raise ConfigurationError(name, value, "must be a number") from None


def check_at_least(name: str, value: float, other_name: str, other: float) -> float:
    """Return ``value`` as a float if it is finite and >= ``other``, else raise."""
    value = check_number(name, value)
    if not (other <= value < float("inf")):
        raise ConfigurationError(name, value, f"must be finite and >= {other_name} = {other}")
    return value


def check_positive(name: str, value: float) -> float:
    """Return ``value`` as a float if it is finite and > 0, else raise ConfigurationError."""
    value = check_number(name, value)
    if not (value > 0.0 and value < float("inf")):
        raise ConfigurationError(name, value, "must be a finite number > 0")
    return value


def check_positive_vector(name: str, values: Any, size: int | None = None) -> np.ndarray:
    """Return ``values`` as a flat float vector of finite entries > 0 (``size`` of them).

    Raises:
        ConfigurationError: Empty, the wrong size, or an entry that is not finite and > 0.
    """
    vector = np.asarray(values, dtype=float).reshape(-1)
    if vector.size == 0 or (size is not None and vector.size != size):
        wanted = f"{size} values" if size is not None else "at least one value"
        raise ConfigurationError(name, vector.shape, f"needs {wanted}")
    if not all(math.isfinite(v) and v > 0.0 for v in vector.tolist()):
        raise ConfigurationError(name, vector.tolist(), "every value must be finite and > 0")
    return vector


def check_nonnegative(name: str, value: float) -> float:
    """Return ``value`` as a float if it is finite and >= 0, else raise ConfigurationError."""
    value = check_number(name, value)
    if not (value >= 0.0 and value < float("inf")):
        raise ConfigurationError(name, value, "must be a finite number >= 0")
    return value


def check_whole_steps(name: str, duration: float, step: float, step_name: str) -> int:
    """Return how many ``step`` s fit in ``duration`` s, which must be n >= 1 of them.

    Equal to 1e-9 relative (sums of floats). Raises ConfigurationError naming ``name``
    and the step otherwise: a plant silently rounding the rest away would change the
    control period.
    """
    duration = check_positive(name, duration)
    steps = int(round(duration / step))
    if steps < 1 or abs(steps * step - duration) > 1e-9 * duration:
        raise ConfigurationError(
            name,
            duration,
            f"must be a whole multiple of {step_name}={step} s; use n * {step} s or change "
            f"{step_name}",
        )
    return steps


def check_count(name: str, value: int) -> int:
    """Return ``value`` if it is an integer >= 1, else raise ConfigurationError."""
    if not (isinstance(value, int) and value >= 1):
        raise ConfigurationError(name, value, "must be an integer >= 1")
    return value


class ControllerError(InteractError, RuntimeError):
    """A controller returned a command the plant cannot take (wrong shape, NaN).

    Attributes:
        value: The offending command.
    """

    def __init__(self, message: str, value: Any = None):
        self.value = value
        super().__init__(message)


class MissingDependencyError(InteractError, ImportError):
    """An optional package that a feature needs is not installed; the message names it."""
