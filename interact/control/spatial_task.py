"""The spatial task of a tool frame and the hybrid projectors in space (seed 004 eq 1-3, 26).

Task: the frame's position ``P`` (m, world) and orientation ``R`` (world), with the
LOCAL_WORLD_ALIGNED frame Jacobian ``J`` (6 x nv, linear rows first) of Pinocchio (computed
by :class:`~interact.chain_kernel.FrameKinematics`, held to Pinocchio's), so that
``[Pdot; omega] = J qdot`` (eq 2, omega in world axes) and ``[Pddot; omegadot] = J qddot +
a_b`` with ``a_b`` the classical acceleration at ``qddot = 0`` (eq 3's ``Jdot qdot``).
The orientation error is ``e_o = log3(R_d R^T)`` (rad, world axes).

Projectors: seed 004 eq 26 puts motion control along the surface's tangent,
``Sigma_p = r r^T``; in space the tangent is a plane and ``Sigma_p = I - n n^T`` (3 x 3)
with ``n`` the unit contact normal, so ``Sigma_p`` is idempotent, ``Sigma_p n = 0`` and
``Sigma_p + n n^T = I``: force control along ``n``, motion control across it (eq 27-28).
The orientation is motion-controlled always (its block of the 6 x 6 selection is ``I``).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from interact.chain_kernel import FrameKinematics
from interact.errors import ConfigurationError
from interact.robot import Robot

__all__ = ["SpatialTaskMap", "SpatialTaskValues", "motion_selection", "tangent_projector"]


class SpatialTaskValues(NamedTuple):
    """The task at one instant (world axes).

    Attributes:
        position: ``P`` (m).
        rotation: ``R`` (3 x 3).
        velocity: ``[Pdot; omega]`` (m/s, rad/s).
        jacobian: ``J`` (6 x nv).
        bias: ``a_b``, the classical acceleration at ``qddot = 0`` (m/s^2, rad/s^2).
    """

    position: np.ndarray
    rotation: np.ndarray
    velocity: np.ndarray
    jacobian: np.ndarray
    bias: np.ndarray


class SpatialTaskMap:
    """Eq 1-3 in space for ``frame``, on a Pinocchio data of its own.

    Raises:
        ModelError: ``frame`` is not in the model.
    """

    def __init__(self, robot: Robot, frame: str):
        self.robot = robot
        self.frame_id = robot.frame_id(frame)
        self._kinematics = FrameKinematics(robot.model, self.frame_id)
        self._zero = np.zeros(robot.nv)

    def values(self, q: np.ndarray, dq: np.ndarray) -> SpatialTaskValues:
        """Return ``P``, ``R``, ``J qdot``, ``J`` and ``a_b`` at ``(q, qdot)``.

        One compiled pass (:class:`~interact.chain_kernel.FrameKinematics`, held to
        Pinocchio's frame kinematics in the tests); the arrays are the caller's.
        """
        # seed 004 eq 3: Jdot qdot as the classical acceleration with qddot = 0
        out = self._kinematics.compute(q, dq, self._zero, True).copy()
        k = FrameKinematics
        return SpatialTaskValues(
            out[k.TRANSLATION : k.TRANSLATION + 3],
            out[k.ROTATION : k.ROTATION + 9].reshape(3, 3),
            out[k.VELOCITY : k.VELOCITY + 6],
            out[k.JACOBIAN :].reshape(6, len(self._zero)),
            out[k.ACCELERATION : k.ACCELERATION + 6],
        )


def tangent_projector(normal: np.ndarray) -> np.ndarray:
    """``Sigma_p = I - n n^T`` (3-D analogue of seed 004 eq 26) for a unit normal ``n``.

    Raises:
        ConfigurationError: ``normal`` is not 3 finite numbers of unit length (1e-6).
    """
    n = np.asarray(normal, dtype=float)
    if n.shape != (3,) or not np.all(np.isfinite(n)) or abs(n @ n - 1.0) > 1e-6:
        raise ConfigurationError("normal", normal, "must be a finite unit 3-vector")
    return np.eye(3) - np.outer(n, n)


def motion_selection(projector: np.ndarray) -> np.ndarray:
    """Return the 6 x 6 ``diag(Sigma_p, I)``: the orientation always motion-controlled (eq 27)."""
    selection = np.eye(6)
    selection[:3, :3] = projector
    return selection
