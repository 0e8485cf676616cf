"""The motion of a plant's base as the effective gravity its bodies feel.

A gripper, finger or rig carried by an arm sits in a non-inertial frame: with the
base's world linear acceleration ``a`` (m/s^2) and orientation ``R`` (the base frame's
axes in the world), every body in it feels the effective gravity ``R^T (g - a)`` in the
base frame, ``g = (0, 0, -9.81) m/s^2`` in the world. The base's angular velocity is
neglected. :class:`BaseMotion` holds ``a`` (a constant, or a function of time that a
plant evaluates at every physics step) and ``R``, checks both, and writes the effective
gravity into a Pinocchio model. :class:`ModelGravity` keeps one model's gravity in step
with a base motion; the plants of :mod:`interact.sim.dubey_rig`,
:mod:`interact.sim.gripper_plant` and :mod:`interact.sim.underactuated_finger` own one
and replace its motion when their ``set_base_motion`` is called (a signal set each
control period).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, cast

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from interact.errors import ConfigurationError

__all__ = ["GRAVITY_WORLD", "BaseAcceleration", "BaseMotion", "ModelGravity"]

GRAVITY_WORLD = np.array([0.0, 0.0, -9.81])
"""Gravity in the world frame (m/s^2, z up)."""

BaseAcceleration = ArrayLike | Callable[[float], ArrayLike]
"""A base's world linear acceleration (m/s^2): 3 values, or a function of time (s)."""


@dataclass(frozen=True, eq=False)
class BaseMotion:
    """A base's linear acceleration and orientation, turned into effective gravity.

    Attributes:
        acceleration: The world linear acceleration of the base (m/s^2): 3 finite
            values, or a function of time returning them (checked at each call).
        rotation: The base frame's 3x3 rotation in the world; None for identity.

    Raises:
        ConfigurationError: A constant acceleration that is not 3 finite values
            (``base_acceleration``), or a rotation that is not a proper 3x3 rotation
            matrix (``base_rotation``).
    """

    acceleration: BaseAcceleration = (0.0, 0.0, 0.0)
    rotation: ArrayLike | None = None
    _constant: np.ndarray | None = field(init=False, repr=False, default=None)

    def __post_init__(self) -> None:
        object.__setattr__(self, "rotation", _check_rotation(self.rotation))
        if not callable(self.acceleration):
            object.__setattr__(self, "_constant", self._effective(self.acceleration))

    def updated(
        self, acceleration: BaseAcceleration, rotation: ArrayLike | None = None
    ) -> BaseMotion:
        """Return the motion with a new acceleration and, unless None, a new rotation."""
        return BaseMotion(acceleration, self.rotation if rotation is None else rotation)

    @property
    def is_constant(self) -> bool:
        """Whether the acceleration is a constant (not a function of time)."""
        return self._constant is not None

    def at(self, t: float) -> np.ndarray:
        """Return the effective gravity ``R^T (g - a(t))`` in the base frame (m/s^2).

        Raises:
            ConfigurationError: The function of time returned anything but 3 finite values.
        """
        if self._constant is not None:
            return self._constant.copy()
        return self._effective(self.acceleration(t))  # type: ignore[operator]

    def set_model_gravity(self, model: pin.Model, t: float) -> np.ndarray:
        """Write the effective gravity at ``t`` into ``model.gravity`` and return it."""
        gravity = self.at(t)
        model.gravity = pin.Motion(np.concatenate([gravity, np.zeros(3)]))
        return gravity

    def _effective(self, acceleration: Any) -> np.ndarray:
        rotation = cast(np.ndarray, self.rotation)
        return rotation.T @ (GRAVITY_WORLD - _check_acceleration(acceleration))


class ModelGravity:
    """The effective gravity of a plant's base motion, kept in one Pinocchio model.

    :meth:`set` replaces the motion and, when it is constant, writes its effective
    gravity into ``model.gravity`` at once; :meth:`refresh` rewrites it at a time only
    when the motion is a function of time (a plant calls it at every physics step, so
    a constant motion costs one flag test there). The motion starts still and upright;
    nothing is written until :meth:`set` or :meth:`refresh` writes it.

    Args:
        model: The Pinocchio model whose ``gravity`` is kept (modified in place).
    """

    __slots__ = ("_base", "_effective", "_model", "_varying")

    def __init__(self, model: pin.Model) -> None:
        self._model = model
        self._base = BaseMotion()
        self._varying = False
        self._effective = self._read_only(self._base.at(0.0))

    def set(self, acceleration: BaseAcceleration, rotation: ArrayLike | None = None) -> None:
        """Replace the acceleration (m/s^2) and, unless None, the rotation of the base.

        A constant motion is written into the model now (at ``t = 0``); a function of
        time waits for :meth:`refresh`.

        Raises:
            ConfigurationError: Wrong shapes, non-finite values, a non-rotation (the
                motion and the model are then left as they were).
        """
        self._base = self._base.updated(acceleration, rotation)
        self._varying = not self._base.is_constant
        if not self._varying:
            self._write(0.0)

    def refresh(self, t: float) -> None:
        """Rewrite the model's gravity at time ``t`` (s) if the motion varies in time.

        Raises:
            ConfigurationError: The function of time returned anything but 3 finite values.
        """
        if self._varying:
            self._write(t)

    @property
    def is_constant(self) -> bool:
        """Whether the base's acceleration is a constant (not a function of time)."""
        return not self._varying

    @property
    def motion(self) -> BaseMotion:
        """The base motion whose gravity is kept (an immutable value)."""
        return self._base

    @property
    def effective(self) -> np.ndarray:
        """The effective gravity ``R^T (g - a)`` (m/s^2, base frame) last written (read-only)."""
        return self._effective

    def _write(self, t: float) -> None:
        self._effective = self._read_only(self._base.set_model_gravity(self._model, t))

    @staticmethod
    def _read_only(gravity: np.ndarray) -> np.ndarray:
        gravity.flags.writeable = False
        return gravity


def _check_rotation(rotation: Any) -> np.ndarray:
    if rotation is None:
        return np.eye(3)
    matrix = np.array(rotation, dtype=float)
    if (
        matrix.shape != (3, 3)
        or not np.allclose(matrix @ matrix.T, np.eye(3), atol=1e-9)
        or not np.linalg.det(matrix) > 0.0
    ):
        raise ConfigurationError("base_rotation", rotation, "must be a 3x3 rotation matrix")
    return matrix


def _check_acceleration(acceleration: Any) -> np.ndarray:
    vector = np.asarray(acceleration, dtype=float)
    if vector.shape != (3,) or not np.all(np.isfinite(vector)):
        raise ConfigurationError(
            "base_acceleration", acceleration, "must be 3 finite values (m/s^2, world frame)"
        )
    return vector
