"""The motion of a plant's base as the effective gravity its bodies feel.

A gripper, finger or rig carried by an arm sits in a non-inertial frame. With the
base's world linear acceleration ``a`` (m/s^2, of the base frame's origin), orientation
``R`` (the base frame's axes in the world), angular velocity ``w`` and angular
acceleration ``wdot`` (rad/s, rad/s^2, in the base frame), a body at ``r`` (m, base
frame) that the rig holds feels, in the base frame, the effective gravity

    ``g_eff(r) = R^T (g - a) - wdot x r - w x (w x r)``

with ``g = (0, 0, -9.81) m/s^2`` in the world: the translational term, the Euler term and
the centrifugal term of the fictitious forces. The Coriolis term ``-2 w x rdot`` is left
out: it is normal to the body's velocity ``rdot`` relative to the rig, and the rigs'
slipping objects move along one axis, so it has no part along the slip (the jaws carry
it); the phalanges and fingers move slowly (mm/s). A Pinocchio model has one uniform
gravity, so each rig evaluates ``g_eff`` at one reference point: the grasped object's
centre, whose slip is what the experiments measure (the rigs are a few cm across, so
the other bodies feel the rotation terms within a few cm of it).

:class:`BaseMotion` holds ``a`` (a constant, or a function of time that a plant
evaluates at every physics step), ``R``, ``w`` and ``wdot``, checks them, and writes
the effective gravity into a Pinocchio model. :class:`ModelGravity` keeps one model's
gravity in step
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

from interact._small import cross3
from interact.errors import ConfigurationError

__all__ = ["GRAVITY_WORLD", "BaseAcceleration", "BaseMotion", "ModelGravity"]

GRAVITY_WORLD = np.array([0.0, 0.0, -9.81])
"""Gravity in the world frame (m/s^2, z up)."""
GRAVITY_LIST = GRAVITY_WORLD.tolist()

BaseAcceleration = ArrayLike | Callable[[float], ArrayLike]
"""A base's world linear acceleration (m/s^2): 3 values, or a function of time (s)."""


@dataclass(frozen=True, eq=False)
class BaseMotion:
    """A base's linear acceleration and orientation, turned into effective gravity.

    Attributes:
        acceleration: The world linear acceleration of the base's origin (m/s^2): 3
            finite values, or a function of time returning them (checked at each call).
        rotation: The base frame's 3x3 rotation in the world; None for identity.
        angular_velocity: ``w``, the base's angular velocity in the base frame (rad/s);
            None for none.
        angular_acceleration: ``wdot``, in the base frame (rad/s^2); None for none.

    Raises:
        ConfigurationError: A constant acceleration that is not 3 finite values
            (``base_acceleration``), a rotation that is not a proper 3x3 rotation
            matrix (``base_rotation``), angular rates that are not 3 finite values.
    """

    acceleration: BaseAcceleration = (0.0, 0.0, 0.0)
    rotation: ArrayLike | None = None
    angular_velocity: ArrayLike | None = None
    angular_acceleration: ArrayLike | None = None
    _constant: np.ndarray | None = field(init=False, repr=False, default=None)

    def __post_init__(self) -> None:
        object.__setattr__(self, "rotation", _check_rotation(self.rotation))
        for name in ("angular_velocity", "angular_acceleration"):
            object.__setattr__(self, name, _check_vector(name, getattr(self, name), "rad"))
        if not callable(self.acceleration):
            object.__setattr__(self, "_constant", self._translational(self.acceleration))

    def updated(
        self,
        acceleration: BaseAcceleration,
        rotation: ArrayLike | None = None,
        angular_velocity: ArrayLike | None = None,
        angular_acceleration: ArrayLike | None = None,
    ) -> BaseMotion:
        """Return the motion with a new acceleration and, unless None, the other parts new."""
        return BaseMotion(
            acceleration,
            self.rotation if rotation is None else rotation,
            self.angular_velocity if angular_velocity is None else angular_velocity,
            self.angular_acceleration if angular_acceleration is None else angular_acceleration,
        )

    @property
    def rotates(self) -> bool:
        """Whether the base turns (a non-zero angular velocity or acceleration)."""
        w = cast(np.ndarray, self.angular_velocity)
        wdot = cast(np.ndarray, self.angular_acceleration)
        return bool(w.any() or wdot.any())

    @property
    def is_constant(self) -> bool:
        """Whether the acceleration is a constant (not a function of time)."""
        return self._constant is not None

    def at(self, t: float, point: np.ndarray | None = None) -> np.ndarray:
        """Return the effective gravity ``g_eff(r)`` at ``point`` in the base frame (m/s^2).

        Args:
            t: Time (s), for an acceleration that is a function of time.
            point: ``r`` (m, base frame); None for the base's origin, where only
                ``R^T (g - a(t))`` is left.

        Raises:
            ConfigurationError: The function of time returned anything but 3 finite values.
        """
        acceleration = None if self._constant is not None else self.acceleration(t)  # type: ignore[operator]
        return self.with_acceleration(acceleration, point)

    def with_acceleration(self, acceleration: Any, point: np.ndarray | None = None) -> np.ndarray:
        """Return :meth:`at` for one value of the acceleration (m/s^2; None: the constant).

        Raises:
            ConfigurationError: ``acceleration`` is not 3 finite values.
        """
        if acceleration is None:
            gravity = cast(np.ndarray, self._constant).copy()
        else:
            gravity = self._translational(acceleration)
        if point is not None and self.rotates:
            w = cast(np.ndarray, self.angular_velocity).tolist()
            wdot = cast(np.ndarray, self.angular_acceleration).tolist()
            gravity -= np.array(rotation_terms(w, wdot, np.asarray(point, dtype=float).tolist()))
        return gravity

    def set_model_gravity(
        self, model: pin.Model, t: float, point: np.ndarray | None = None
    ) -> np.ndarray:
        """Write the effective gravity at ``t`` and ``point`` into ``model.gravity``; return it."""
        gravity = self.at(t, point)
        model.gravity = pin.Motion(np.concatenate([gravity, np.zeros(3)]))
        return gravity

    def _translational(self, acceleration: Any) -> np.ndarray:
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
        point: The reference point ``r`` (m, base frame) where the rotation terms are
            evaluated; None for the base's origin.
    """

    __slots__ = (
        "_base",
        "_carried",
        "_effective",
        "_model",
        "_point",
        "_point_list",
        "_varying",
        "_written",
    )

    def __init__(self, model: pin.Model, point: np.ndarray | None = None) -> None:
        self._model = model
        checked = None if point is None else _check_vector("point", point, "m")
        self._point = checked
        self._point_list = [0.0, 0.0, 0.0] if checked is None else checked.tolist()
        self._carried: tuple[np.ndarray, ...] | None = None
        self._base = BaseMotion()
        self._varying = False
        self._written: tuple[Any, ...] | None = None  # the acceleration refresh last wrote
        self._effective = self._read_only(self._base.at(0.0))

    def set(
        self,
        acceleration: BaseAcceleration,
        rotation: ArrayLike | None = None,
        angular_velocity: ArrayLike | None = None,
        angular_acceleration: ArrayLike | None = None,
    ) -> None:
        """Replace the acceleration (m/s^2) and, unless None, the rotation and rates.

        A constant motion is written into the model now (at ``t = 0``); a function of
        time waits for :meth:`refresh`.

        Raises:
            ConfigurationError: Wrong shapes, non-finite values, a non-rotation (the
                motion and the model are then left as they were).
        """
        self._base = self.motion.updated(
            acceleration, rotation, angular_velocity, angular_acceleration
        )
        self._carried = None
        self._written = None
        self._varying = not self._base.is_constant
        if not self._varying:
            self._write(0.0)

    def carry(
        self,
        acceleration: np.ndarray,
        rotation: np.ndarray,
        angular_velocity: np.ndarray,
        angular_acceleration: np.ndarray,
    ) -> None:
        """:meth:`set` for a carrier that computed the motion itself: no checks, floats.

        The values must be finite, ``rotation`` a rotation matrix (as Pinocchio's
        kinematics give them: :class:`~interact.sim.mounted.MountedPlant` calls it every
        step); :attr:`motion` builds the checked :class:`BaseMotion` when asked.
        """
        rows = rotation.tolist()
        a = acceleration.tolist()
        w, wdot = angular_velocity.tolist(), angular_acceleration.tolist()
        relative = [GRAVITY_LIST[k] - a[k] for k in range(3)]
        turning = rotation_terms(w, wdot, self._point_list)
        gravity = [
            rows[0][k] * relative[0]
            + rows[1][k] * relative[1]
            + rows[2][k] * relative[2]
            - turning[k]
            for k in range(3)
        ]
        self._model.gravity = pin.Motion(np.array(gravity + [0.0, 0.0, 0.0]))
        self._effective = self._read_only(np.array(gravity))
        self._carried = (acceleration, rotation, angular_velocity, angular_acceleration)
        self._written = None
        self._varying = False

    def refresh(self, t: float) -> None:
        """Rewrite the model's gravity at time ``t`` (s) if the motion varies in time.

        An acceleration returned as the same tuple of values as the one last written
        (a base at rest between two moves) leaves the model as it is.

        Raises:
            ConfigurationError: The function of time returned anything but 3 finite values.
        """
        if not self._varying:
            return
        acceleration = self._base.acceleration(t)  # type: ignore[operator]
        if type(acceleration) is tuple and acceleration == self._written:
            return
        gravity = self._base.with_acceleration(acceleration, self._point)
        self._model.gravity = pin.Motion(np.concatenate([gravity, np.zeros(3)]))
        self._effective = self._read_only(gravity)
        self._written = acceleration if type(acceleration) is tuple else None

    @property
    def is_constant(self) -> bool:
        """Whether the base's acceleration is a constant (not a function of time)."""
        return not self._varying

    @property
    def point(self) -> np.ndarray | None:
        """The reference point (m, base frame) of the rotation terms; None: the origin."""
        return self._point

    @property
    def motion(self) -> BaseMotion:
        """The base motion whose gravity is kept (an immutable value)."""
        if self._carried is not None:
            self._base = BaseMotion(*self._carried)
            self._carried = None
        return self._base

    @property
    def effective(self) -> np.ndarray:
        """The effective gravity ``g_eff`` (m/s^2, base frame) last written (read-only)."""
        return self._effective

    def _write(self, t: float) -> None:
        self._effective = self._read_only(self._base.set_model_gravity(self._model, t, self._point))

    @staticmethod
    def _read_only(gravity: np.ndarray) -> np.ndarray:
        gravity.flags.writeable = False
        return gravity


_IDENTITY = np.eye(3)


def rotation_terms(w: list[float], wdot: list[float], r: list[float]) -> list[float]:
    """Return ``wdot x r + w x (w x r)``: the Euler and centrifugal accelerations of ``r``.

    The part of a point's acceleration that the base's turning adds (base frame, m/s^2),
    which the effective gravity subtracts (module docstring).
    """
    euler, centrifugal = cross3(wdot, r), cross3(w, cross3(w, r))
    return [e + c for e, c in zip(euler, centrifugal, strict=True)]


def _check_rotation(rotation: Any) -> np.ndarray:
    if rotation is None:
        return np.eye(3)
    matrix = np.array(rotation, dtype=float)
    if matrix.shape != (3, 3) or not np.all(np.isfinite(matrix)):
        raise ConfigurationError("base_rotation", rotation, "must be a 3x3 rotation matrix")
    orthogonal = float(np.abs(matrix @ matrix.T - _IDENTITY).max()) <= 1e-9
    rows = matrix.tolist()
    if (
        not orthogonal
        or not sum(x * y for x, y in zip(rows[0], cross3(rows[1], rows[2]), strict=True)) > 0.0
    ):
        raise ConfigurationError("base_rotation", rotation, "must be a 3x3 rotation matrix")
    return matrix


def _check_vector(name: str, value: Any, unit: str) -> np.ndarray:
    if value is None:
        return np.zeros(3)
    vector = np.array(value, dtype=float)
    if vector.shape != (3,) or not np.all(np.isfinite(vector)):
        raise ConfigurationError(name, value, f"must be 3 finite values ({unit}, base frame)")
    vector.flags.writeable = False
    return vector


def _check_acceleration(acceleration: Any) -> np.ndarray:
    vector = np.asarray(acceleration, dtype=float)
    if vector.shape != (3,) or not np.all(np.isfinite(vector)):
        raise ConfigurationError(
            "base_acceleration", acceleration, "must be 3 finite values (m/s^2, world frame)"
        )
    return vector
