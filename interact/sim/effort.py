"""The check every plant makes of a controller's command before it acts on it.

A plant takes ``Command.effort`` only as a vector of its actuators' size with finite
entries; anything else is the controller's fault and raises
:class:`~interact.errors.ControllerError` (the sizes or the values in the message), never
a NaN in the physics. :func:`checked_effort` makes that check, and the saturation at the
actuators' limits that most plants apply at once, for the arm and the one-actuator rigs.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from interact.errors import ControllerError
from interact.types import Command

__all__ = ["checked_effort"]


def checked_effort(
    command: Command,
    size: int,
    plant: str = "the rig",
    *,
    limit: ArrayLike | None = None,
    flatten: bool = False,
) -> np.ndarray:
    """Return ``command.effort`` as a float vector of ``size`` entries, checked.

    Args:
        command: The controller's command.
        size: The number of actuators.
        plant: How the error message names the plant (``"the arm"``, ``"the finger"``).
        limit: Saturation ``|u_i| <= limit_i`` (scalar or per actuator) applied to the
            returned vector, or None to return it as commanded.
        flatten: Accept any array of ``size`` entries (a scalar for one actuator) by
            flattening it first; False requires the shape ``(size,)`` itself.

    Returns:
        The effort, shape ``(size,)``; it may be the command's own array when no limit
        is given (copy it before keeping it).

    Raises:
        ControllerError: Wrong shape, or a non-finite entry.
    """
    effort = command.effort
    if type(effort) is not np.ndarray or effort.dtype != np.float64 or effort.shape != (size,):
        try:
            effort = np.asarray(effort, dtype=float)
        except (TypeError, ValueError) as error:
            raise ControllerError(
                f"command effort {effort!r} is not numeric: {plant} needs {size} numbers", effort
            ) from error
        if flatten:
            effort = effort.reshape(-1)
        if effort.shape != (size,):
            raise ControllerError(
                f"command effort has shape {effort.shape}, {plant} needs ({size},)", effort
            )
    if not all(map(math.isfinite, effort.tolist())):
        raise ControllerError(f"command effort is not finite: {effort}", effort)
    if limit is None:
        return effort
    bound = limit if type(limit) is np.ndarray else np.asarray(limit, dtype=float)
    return np.minimum(np.maximum(effort, -bound), bound)
