"""Rigid-body algorithms of a tree of one-DoF joints, compiled (numba), held to Pinocchio.

The arm plant's physics (:mod:`interact.sim.arm_kernel`) and the controllers' frame
kinematics (:class:`FrameKinematics`) run here: one compiled call instead of a chain of
Pinocchio calls, whose Python overhead is most of the cost on a 3-joint arm. Pinocchio
stays the model and the reference: :class:`ChainModel` reads every parameter from the
``pinocchio.Model`` (joint placements, axes, inertias, gravity, frames), and
``tests/test_chain_kernel.py`` holds inverse dynamics, mass matrix, forward dynamics and
frame kinematics to ``pin.rnea``, ``pin.crba``, ``pin.aba`` and Pinocchio's frame
placement, velocity, classical acceleration and Jacobian on random states, to 1e-10.

The algorithms are Featherstone's (Rigid Body Dynamics Algorithms, 2008) in Pinocchio's
conventions: spatial vectors ``[linear; angular]`` in each joint's local frame, a joint's
placement ``liMi = jointPlacement * M_joint(q)``; recursive Newton-Euler (RNEA) for
``tau = M(q) qddot + b(q, qdot) - J^T f_ext``; the composite-rigid-body algorithm (CRBA)
for ``M(q)``; forward dynamics ``qddot = M^-1 (tau - b)`` by Cholesky. Joints: revolute
and prismatic about any axis (one configuration and one velocity each), in a tree.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numba
import numpy as np
import pinocchio as pin

from interact.errors import ModelError

__all__ = ["ChainModel", "FrameKinematics", "chain_aba", "chain_crba", "chain_rnea"]

_REVOLUTE, _PRISMATIC = 0, 1


@dataclass(frozen=True)
class ChainModel:
    """A Pinocchio model's tree of one-DoF joints as arrays, for the compiled kernel.

    Attributes:
        parent: ``(n,)`` parent joint index (``-1``: the base); joint ``i`` is
            Pinocchio's joint ``i + 1``.
        kind: ``(n,)`` 0 revolute, 1 prismatic.
        axis: ``(n, 3)`` unit axis in the joint's frame.
        placement_rotation: ``(n, 3, 3)`` ``jointPlacement`` rotations.
        placement_translation: ``(n, 3)`` ``jointPlacement`` translations (m).
        mass: ``(n,)`` body masses (kg).
        com: ``(n, 3)`` centres of mass in the joint frames (m).
        inertia: ``(n, 3, 3)`` rotational inertias about the centres of mass (kg m^2).
        gravity: ``(3,)`` gravity in the world (m/s^2).
    """

    parent: np.ndarray
    kind: np.ndarray
    axis: np.ndarray
    placement_rotation: np.ndarray
    placement_translation: np.ndarray
    mass: np.ndarray
    com: np.ndarray
    inertia: np.ndarray
    gravity: np.ndarray

    @property
    def nv(self) -> int:
        """Number of joints (degrees of freedom)."""
        return len(self.parent)

    @classmethod
    def from_pinocchio(cls, model: pin.Model) -> ChainModel:
        """Read the chain from a Pinocchio model.

        Raises:
            ModelError: A joint that is not revolute or prismatic with one DoF.
        """
        n = model.njoints - 1
        kind = np.zeros(n, dtype=np.int64)
        axis = np.zeros((n, 3))
        data = model.createData()
        for i, joint in enumerate(model.joints[1:]):
            if joint.nq != 1 or joint.nv != 1:
                raise ModelError(
                    f"joint {model.names[i + 1]!r} ({joint.shortname()}) has nq={joint.nq}, "
                    f"nv={joint.nv}: the arm simulator handles one-DoF revolute and prismatic "
                    "joints",
                    joint.shortname(),
                )
            # The joint's motion subspace S at unit rate, from Pinocchio itself.
            v = np.zeros(model.nv)
            v[joint.idx_v] = 1.0
            pin.forwardKinematics(model, data, pin.neutral(model), v)
            subspace = data.v[i + 1].vector  # the joints upstream are at rest
            linear, angular = subspace[:3], subspace[3:]
            if np.linalg.norm(angular) > 0.5 and np.linalg.norm(linear) < 1e-12:
                kind[i], axis[i] = _REVOLUTE, angular / np.linalg.norm(angular)
            elif np.linalg.norm(linear) > 0.5 and np.linalg.norm(angular) < 1e-12:
                kind[i], axis[i] = _PRISMATIC, linear / np.linalg.norm(linear)
            else:
                raise ModelError(
                    f"joint {model.names[i + 1]!r} ({joint.shortname()}) is neither revolute "
                    "nor prismatic: the arm simulator cannot step it",
                    joint.shortname(),
                )
        inertias = [model.inertias[i] for i in range(1, model.njoints)]
        placements = [model.jointPlacements[i] for i in range(1, model.njoints)]
        return cls(
            parent=np.array(
                [model.parents[i] - 1 for i in range(1, model.njoints)], dtype=np.int64
            ),
            kind=kind,
            axis=axis,
            placement_rotation=np.array([p.rotation for p in placements]).reshape(n, 3, 3),
            placement_translation=np.array([p.translation for p in placements]).reshape(n, 3),
            mass=np.array([inertia.mass for inertia in inertias], dtype=float),
            com=np.array([inertia.lever for inertia in inertias]).reshape(n, 3),
            inertia=np.array([inertia.inertia for inertia in inertias]).reshape(n, 3, 3),
            gravity=np.asarray(model.gravity.linear, dtype=float).copy(),
        )

    def arrays(self) -> tuple:
        """Return the arrays in the order the compiled functions take them."""
        return (
            self.parent,
            self.kind,
            self.axis,
            self.placement_rotation,
            self.placement_translation,
            self.mass,
            self.com,
            self.inertia,
            self.gravity,
        )


# ------------------------------------------------------------------ spatial algebra
#
# Every helper works on scalars and on slices of preallocated arrays: nothing is
# allocated inside a physics step (an allocation costs more than the arithmetic here).

_jit = numba.njit(cache=True, fastmath=False, nogil=True)


@_jit
def _joint_placement(kind, axis, rotation0, translation0, q, rotation, translation):
    """Write ``liMi = jointPlacement * M_joint(q)`` into (rotation, translation)."""
    if kind == _REVOLUTE:
        # Rodrigues: R(q) = I + sin q [a]x + (1 - cos q) [a]x^2
        x, y, z = axis[0], axis[1], axis[2]
        s, c = np.sin(q), np.cos(q)
        t = 1.0 - c
        j00, j01, j02 = c + t * x * x, t * x * y - s * z, t * x * z + s * y
        j10, j11, j12 = t * x * y + s * z, c + t * y * y, t * y * z - s * x
        j20, j21, j22 = t * x * z - s * y, t * y * z + s * x, c + t * z * z
        for r in range(3):
            a0, a1, a2 = rotation0[r, 0], rotation0[r, 1], rotation0[r, 2]
            rotation[r, 0] = a0 * j00 + a1 * j10 + a2 * j20
            rotation[r, 1] = a0 * j01 + a1 * j11 + a2 * j21
            rotation[r, 2] = a0 * j02 + a1 * j12 + a2 * j22
            translation[r] = translation0[r]
    else:
        for r in range(3):
            for k in range(3):
                rotation[r, k] = rotation0[r, k]
            translation[r] = translation0[r] + q * (
                rotation0[r, 0] * axis[0] + rotation0[r, 1] * axis[1] + rotation0[r, 2] * axis[2]
            )


@_jit
def _motion_act_inverse(rotation, translation, motion, out):
    """Write ``out = M^-1 . motion`` (parent frame to child frame), spatial [lin; ang]."""
    wx, wy, wz = motion[3], motion[4], motion[5]
    px, py, pz = translation[0], translation[1], translation[2]
    lx = motion[0] - (py * wz - pz * wy)
    ly = motion[1] - (pz * wx - px * wz)
    lz = motion[2] - (px * wy - py * wx)
    for r in range(3):
        c0, c1, c2 = rotation[0, r], rotation[1, r], rotation[2, r]
        out[r] = c0 * lx + c1 * ly + c2 * lz
        out[3 + r] = c0 * wx + c1 * wy + c2 * wz


@_jit
def _force_act_add(rotation, translation, force, out):
    """Add ``M . force`` (child frame to parent frame) to ``out``, spatial [f; n]."""
    fx = rotation[0, 0] * force[0] + rotation[0, 1] * force[1] + rotation[0, 2] * force[2]
    fy = rotation[1, 0] * force[0] + rotation[1, 1] * force[1] + rotation[1, 2] * force[2]
    fz = rotation[2, 0] * force[0] + rotation[2, 1] * force[1] + rotation[2, 2] * force[2]
    px, py, pz = translation[0], translation[1], translation[2]
    out[0] += fx
    out[1] += fy
    out[2] += fz
    out[3] += (
        rotation[0, 0] * force[3] + rotation[0, 1] * force[4] + rotation[0, 2] * force[5]
    ) + (py * fz - pz * fy)
    out[4] += (
        rotation[1, 0] * force[3] + rotation[1, 1] * force[4] + rotation[1, 2] * force[5]
    ) + (pz * fx - px * fz)
    out[5] += (
        rotation[2, 0] * force[3] + rotation[2, 1] * force[4] + rotation[2, 2] * force[5]
    ) + (px * fy - py * fx)


@_jit
def _inertia_times(mass, com, inertia, motion, out):
    """Write ``out = Y . motion`` for ``Y = (m, c, I_c)``: ``(m (v - c x w), I_c w + c x h)``."""
    cx, cy, cz = com[0], com[1], com[2]
    wx, wy, wz = motion[3], motion[4], motion[5]
    hx = mass * (motion[0] - (cy * wz - cz * wy))
    hy = mass * (motion[1] - (cz * wx - cx * wz))
    hz = mass * (motion[2] - (cx * wy - cy * wx))
    out[0], out[1], out[2] = hx, hy, hz
    out[3] = (inertia[0, 0] * wx + inertia[0, 1] * wy + inertia[0, 2] * wz) + (cy * hz - cz * hy)
    out[4] = (inertia[1, 0] * wx + inertia[1, 1] * wy + inertia[1, 2] * wz) + (cz * hx - cx * hz)
    out[5] = (inertia[2, 0] * wx + inertia[2, 1] * wy + inertia[2, 2] * wz) + (cx * hy - cy * hx)


@_jit
def _add_motion_cross_force(v, f, scale, out):
    """Add ``scale (v x* f)`` to ``out``: ``v x* f = (w x f, w x n + v x f)``."""
    vx, vy, vz, wx, wy, wz = v[0], v[1], v[2], v[3], v[4], v[5]
    fx, fy, fz, nx, ny, nz = f[0], f[1], f[2], f[3], f[4], f[5]
    out[0] += scale * (wy * fz - wz * fy)
    out[1] += scale * (wz * fx - wx * fz)
    out[2] += scale * (wx * fy - wy * fx)
    out[3] += scale * ((wy * nz - wz * ny) + (vy * fz - vz * fy))
    out[4] += scale * ((wz * nx - wx * nz) + (vz * fx - vx * fz))
    out[5] += scale * ((wx * ny - wy * nx) + (vx * fy - vy * fx))


# ------------------------------------------------------------------ the algorithms


@_jit
def _kinematics(parent, kind, axis, rot0, trans0, q, v, li_rot, li_trans, o_rot, o_trans, vel):
    """Write the placements ``liMi``, ``oMi`` and local spatial velocities of every joint."""
    n = len(parent)
    for i in range(n):
        _joint_placement(kind[i], axis[i], rot0[i], trans0[i], q[i], li_rot[i], li_trans[i])
        p = parent[i]
        if p < 0:
            for r in range(3):
                for k in range(3):
                    o_rot[i, r, k] = li_rot[i, r, k]
                o_trans[i, r] = li_trans[i, r]
            for r in range(6):
                vel[i, r] = 0.0
        else:
            for r in range(3):
                b0, b1, b2 = o_rot[p, r, 0], o_rot[p, r, 1], o_rot[p, r, 2]
                for k in range(3):
                    o_rot[i, r, k] = (
                        b0 * li_rot[i, 0, k] + b1 * li_rot[i, 1, k] + b2 * li_rot[i, 2, k]
                    )
                o_trans[i, r] = o_trans[p, r] + (
                    b0 * li_trans[i, 0] + b1 * li_trans[i, 1] + b2 * li_trans[i, 2]
                )
            _motion_act_inverse(li_rot[i], li_trans[i], vel[p], vel[i])
        offset = 3 if kind[i] == _REVOLUTE else 0
        for r in range(3):
            vel[i, offset + r] += axis[i, r] * v[i]


@_jit
def _accelerations(parent, kind, axis, li_rot, li_trans, v, a, vel, gravity, acc):
    """Write the local spatial accelerations; the base accelerates at ``-gravity``."""
    n = len(parent)
    for i in range(n):
        p = parent[i]
        if p < 0:
            # M^-1 of the base's (-g, 0): the rotation's transpose of -g
            for r in range(3):
                acc[i, r] = -(
                    li_rot[i, 0, r] * gravity[0]
                    + li_rot[i, 1, r] * gravity[1]
                    + li_rot[i, 2, r] * gravity[2]
                )
                acc[i, 3 + r] = 0.0
        else:
            _motion_act_inverse(li_rot[i], li_trans[i], acc[p], acc[i])
        # + S qddot + v x (S qdot), v x m = (w x m_lin + v_lin x m_ang, w x m_ang)
        ax, ay, az = axis[i, 0] * v[i], axis[i, 1] * v[i], axis[i, 2] * v[i]
        vx, vy, vz, wx, wy, wz = vel[i, 0], vel[i, 1], vel[i, 2], vel[i, 3], vel[i, 4], vel[i, 5]
        if kind[i] == _REVOLUTE:
            acc[i, 0] += vy * az - vz * ay
            acc[i, 1] += vz * ax - vx * az
            acc[i, 2] += vx * ay - vy * ax
            acc[i, 3] += axis[i, 0] * a[i] + (wy * az - wz * ay)
            acc[i, 4] += axis[i, 1] * a[i] + (wz * ax - wx * az)
            acc[i, 5] += axis[i, 2] * a[i] + (wx * ay - wy * ax)
        else:
            acc[i, 0] += axis[i, 0] * a[i] + (wy * az - wz * ay)
            acc[i, 1] += axis[i, 1] * a[i] + (wz * ax - wx * az)
            acc[i, 2] += axis[i, 2] * a[i] + (wx * ay - wy * ax)


@_jit
def _rnea_backward(
    parent, kind, axis, li_rot, li_trans, mass, com, inertia, vel, acc, fext, forces, scratch, tau
):
    """Compute ``f_i = Y a + v x* Y v - f_ext`` and ``tau = S^T f`` up the tree."""
    n = len(parent)
    for i in range(n):
        _inertia_times(mass[i], com[i], inertia[i], acc[i], forces[i])
        _inertia_times(mass[i], com[i], inertia[i], vel[i], scratch)
        _add_motion_cross_force(vel[i], scratch, 1.0, forces[i])
        for r in range(6):
            forces[i, r] -= fext[i, r]
    for i in range(n - 1, -1, -1):
        offset = 3 if kind[i] == _REVOLUTE else 0
        tau[i] = (
            axis[i, 0] * forces[i, offset]
            + axis[i, 1] * forces[i, offset + 1]
            + axis[i, 2] * forces[i, offset + 2]
        )
        p = parent[i]
        if p >= 0:
            _force_act_add(li_rot[i], li_trans[i], forces[i], forces[p])


@_jit
def _spatial_inertia(mass, com, inertia, out):
    """Write the 6x6 matrix of ``Y = (m, c, I_c)`` acting on [lin; ang]."""
    cx, cy, cz = com[0], com[1], com[2]
    # [c]x
    s00, s01, s02 = 0.0, -cz, cy
    s10, s11, s12 = cz, 0.0, -cx
    s20, s21, s22 = -cy, cx, 0.0
    skew = ((s00, s01, s02), (s10, s11, s12), (s20, s21, s22))
    for r in range(3):
        for k in range(3):
            out[r, k] = mass if r == k else 0.0
            out[r, 3 + k] = -mass * skew[r][k]
            out[3 + r, k] = mass * skew[r][k]
            out[3 + r, 3 + k] = inertia[r, k] - mass * (
                skew[r][0] * skew[0][k] + skew[r][1] * skew[1][k] + skew[r][2] * skew[2][k]
            )


@_jit
def _inverse_motion_matrix(rotation, translation, out):
    """Write the 6x6 of ``M^-1 .`` on motions: ``[[R^T, -R^T [p]x], [0, R^T]]``."""
    px, py, pz = translation[0], translation[1], translation[2]
    skew = ((0.0, -pz, py), (pz, 0.0, -px), (-py, px, 0.0))
    for r in range(3):
        for k in range(3):
            out[r, k] = rotation[k, r]
            out[3 + r, 3 + k] = rotation[k, r]
            out[3 + r, k] = 0.0
            out[r, 3 + k] = -(
                rotation[0, r] * skew[0][k]
                + rotation[1, r] * skew[1][k]
                + rotation[2, r] * skew[2][k]
            )


@_jit
def _crba(
    parent, kind, axis, li_rot, li_trans, mass, com, inertia, composite, x, force, moved, out
):
    """Write the joint-space inertia matrix ``M(q)`` (composite rigid bodies), full."""
    n = len(parent)
    for i in range(n):
        _spatial_inertia(mass[i], com[i], inertia[i], composite[i])
    for i in range(n - 1, -1, -1):
        p = parent[i]
        if p >= 0:
            _inverse_motion_matrix(li_rot[i], li_trans[i], x)
            # Y_parent += X^T Y_i X (X: parent motions -> child motions)
            for r in range(6):
                for k in range(6):
                    total = 0.0
                    for s in range(6):
                        yx = 0.0
                        for t in range(6):
                            yx += composite[i, s, t] * x[t, k]
                        total += x[s, r] * yx
                    composite[p, r, k] += total
    for i in range(n):
        offset = 3 if kind[i] == _REVOLUTE else 0
        for r in range(6):
            force[r] = (
                composite[i, r, offset] * axis[i, 0]
                + composite[i, r, offset + 1] * axis[i, 1]
                + composite[i, r, offset + 2] * axis[i, 2]
            )
        j = i
        while True:
            offset_j = 3 if kind[j] == _REVOLUTE else 0
            value = (
                axis[j, 0] * force[offset_j]
                + axis[j, 1] * force[offset_j + 1]
                + axis[j, 2] * force[offset_j + 2]
            )
            out[i, j] = value
            out[j, i] = value
            p = parent[j]
            if p < 0:
                break
            for r in range(6):
                moved[r] = 0.0
            _force_act_add(li_rot[j], li_trans[j], force, moved)
            for r in range(6):
                force[r] = moved[r]
            j = p


@_jit
def _cholesky_inverse(matrix, lower, inverse_lower, out):
    """Write ``out = matrix^-1`` for a symmetric positive-definite ``matrix`` (Cholesky)."""
    n = matrix.shape[0]
    for i in range(n):
        for j in range(i + 1):
            total = matrix[i, j]
            for k in range(j):
                total -= lower[i, k] * lower[j, k]
            if i == j:
                lower[i, i] = np.sqrt(total)
            else:
                lower[i, j] = total / lower[j, j]
    for i in range(n):
        inverse_lower[i, i] = 1.0 / lower[i, i]
        for j in range(i):
            total = 0.0
            for k in range(j, i):
                total -= lower[i, k] * inverse_lower[k, j]
            inverse_lower[i, j] = total / lower[i, i]
    for i in range(n):
        for j in range(n):
            total = 0.0
            for k in range(max(i, j), n):
                total += inverse_lower[k, i] * inverse_lower[k, j]
            out[i, j] = total


class _Scratch(NamedTuple):
    """Preallocated arrays for the algorithms (one set per kernel)."""

    forces: np.ndarray
    six: np.ndarray
    composite: np.ndarray
    transform: np.ndarray
    force: np.ndarray
    moved: np.ndarray
    lower: np.ndarray
    inverse_lower: np.ndarray
    sensor: np.ndarray
    placement: np.ndarray
    zero3: np.ndarray


def _scratch(n: int) -> _Scratch:
    return _Scratch(
        forces=np.zeros((n, 6)),
        six=np.zeros(6),
        composite=np.zeros((n, 6, 6)),
        transform=np.zeros((6, 6)),
        force=np.zeros(6),
        moved=np.zeros(6),
        lower=np.zeros((n, n)),
        inverse_lower=np.zeros((n, n)),
        sensor=np.zeros((6, 6)),
        placement=np.zeros((4, 3)),
        zero3=np.zeros(3),
    )


# ------------------------------------------------------------------ testable entry points


def _work(n: int) -> tuple[np.ndarray, ...]:
    return (
        np.empty((n, 3, 3)),
        np.empty((n, 3)),
        np.empty((n, 3, 3)),
        np.empty((n, 3)),
        np.empty((n, 6)),
        np.empty((n, 6)),
    )


def chain_rnea(
    chain: ChainModel, q: np.ndarray, v: np.ndarray, a: np.ndarray, fext: np.ndarray | None = None
) -> np.ndarray:
    """``tau = M(q) a + b(q, v) - sum J_i^T f_ext,i`` (as ``pin.rnea``; f_ext local, [f; n])."""
    parent, kind, axis, rot0, trans0, mass, com, inertia, gravity = chain.arrays()
    n = chain.nv
    li_rot, li_trans, o_rot, o_trans, vel, acc = _work(n)
    _kinematics(parent, kind, axis, rot0, trans0, q, v, li_rot, li_trans, o_rot, o_trans, vel)
    _accelerations(parent, kind, axis, li_rot, li_trans, v, a, vel, gravity, acc)
    tau = np.empty(n)
    forces = np.zeros((n, 6)) if fext is None else np.asarray(fext, dtype=float)
    scratch = _scratch(n)
    _rnea_backward(
        parent,
        kind,
        axis,
        li_rot,
        li_trans,
        mass,
        com,
        inertia,
        vel,
        acc,
        forces,
        scratch.forces,
        scratch.six,
        tau,
    )
    return tau


def chain_crba(chain: ChainModel, q: np.ndarray) -> np.ndarray:
    """``M(q)``, full and symmetric (as ``pin.crba`` with its lower triangle filled)."""
    parent, kind, axis, rot0, trans0, mass, com, inertia, _ = chain.arrays()
    n = chain.nv
    li_rot, li_trans, o_rot, o_trans, vel, _ = _work(n)
    _kinematics(
        parent, kind, axis, rot0, trans0, q, np.zeros(n), li_rot, li_trans, o_rot, o_trans, vel
    )
    out = np.empty((n, n))
    s = _scratch(n)
    _crba(
        parent,
        kind,
        axis,
        li_rot,
        li_trans,
        mass,
        com,
        inertia,
        s.composite,
        s.transform,
        s.force,
        s.moved,
        out,
    )
    return out


def chain_aba(
    chain: ChainModel, q: np.ndarray, v: np.ndarray, tau: np.ndarray, fext: np.ndarray | None = None
) -> np.ndarray:
    """Forward dynamics ``qddot = M^-1 (tau - b(q, v) + J^T f_ext)`` (as ``pin.aba``)."""
    n = chain.nv
    bias = chain_rnea(chain, q, v, np.zeros(n), fext)
    inverse = np.empty((n, n))
    s = _scratch(n)
    _cholesky_inverse(chain_crba(chain, q), s.lower, s.inverse_lower, inverse)
    return inverse @ (np.asarray(tau, dtype=float) - bias)


class _Buffer:
    """Named segments of one flat array: ``meta`` rows ``(offset, d0, d1, d2)``."""

    def __init__(self, names: tuple[str, ...], arrays: dict[str, np.ndarray], dtype: type):
        self.names = names
        sizes = [int(np.size(arrays[name])) for name in names]
        self.array: np.ndarray = np.zeros(sum(sizes), dtype=dtype)
        self.meta = np.zeros((len(names), 4), dtype=np.int64)
        self.views: dict[str, np.ndarray] = {}
        offset = 0
        for row, (name, size) in enumerate(zip(names, sizes, strict=True)):
            value: np.ndarray = np.asarray(arrays[name], dtype=dtype)
            shape = value.shape + (1,) * (3 - value.ndim)
            self.meta[row] = (offset, *shape)
            view = self.array[offset : offset + size].reshape(value.shape)
            view[...] = value
            self.views[name] = view
            offset += size

    def __deepcopy__(self, memo: dict[int, Any]) -> _Buffer:
        """Copy the array and make the copy's views views of it (numpy copies each apart).

        The copied views are put in ``memo``, so that an owner's references to them (an
        :class:`ArmKernel`'s ``q``, a simulator's alias of it) land on the copy's views.
        """
        copied = object.__new__(_Buffer)
        copied.names = self.names
        copied.array = self.array.copy()
        copied.meta = self.meta.copy()
        copied.views = {}
        memo[id(self)] = copied
        memo[id(self.array)], memo[id(self.meta)] = copied.array, copied.meta
        for row, (name, view) in enumerate(self.views.items()):
            offset = int(self.meta[row, 0])
            twin = copied.array[offset : offset + view.size].reshape(view.shape)
            copied.views[name] = twin
            memo[id(view)] = twin
        return copied


@_jit
def _segment1(buffer, meta, k):
    return buffer[meta[k, 0] : meta[k, 0] + meta[k, 1]]


@_jit
def _segment2(buffer, meta, k):
    start = meta[k, 0]
    return buffer[start : start + meta[k, 1] * meta[k, 2]].reshape((meta[k, 1], meta[k, 2]))


@_jit
def _segment3(buffer, meta, k):
    start = meta[k, 0]
    size = meta[k, 1] * meta[k, 2] * meta[k, 3]
    return buffer[start : start + size].reshape((meta[k, 1], meta[k, 2], meta[k, 3]))


# ------------------------------------------------------------------ frame kinematics

_ROTATION, _TRANSLATION, _VELOCITY, _ACCELERATION, _JACOBIAN = 0, 9, 12, 18, 24


def frame_rows(model: pin.Model, frame_ids: Sequence[int]) -> np.ndarray:
    """Return the frames as the kernels read them: ``(F, 5, 3)``, a block of rows each.

    Row 0 holds its joint's index (``[0, 0]``, 0-based, -1 on the base), rows 1-3 its
    placement's rotation on that joint, row 4 the placement's translation (m).
    """
    rows = np.zeros((len(frame_ids), 5, 3))
    for block, index in zip(rows, frame_ids, strict=True):
        frame = model.frames[index]
        block[0, 0] = frame.parentJoint - 1
        block[1:4] = frame.placement.rotation
        block[4] = frame.placement.translation
    return rows


def kinematics_buffers(
    model: pin.Model, frame_ids: Sequence[int], extra: dict[str, np.ndarray]
) -> tuple[_Buffer, _Buffer]:
    """Pack the chain, the frames and the kinematics workspace, then ``extra``.

    Returns the int buffer (parent, kind) and the float one; a compiled caller carves the
    common segments with :func:`_carve` and ``extra``'s from index 11 on, in its order.
    """
    chain = ChainModel.from_pinocchio(model)
    li_rot, li_trans, o_rot, o_trans, vel, acc = _work(chain.nv)
    ints = {"parent": chain.parent, "kind": chain.kind}
    floats = {
        "axis": chain.axis,
        "rot0": chain.placement_rotation,
        "trans0": chain.placement_translation,
        "frames": frame_rows(model, frame_ids),
        "li_rot": li_rot,
        "li_trans": li_trans,
        "o_rot": o_rot,
        "o_trans": o_trans,
        "vel": vel,
        "acc": acc,
        "zero": np.zeros(3),
        **extra,
    }
    return _Buffer(tuple(ints), ints, np.int64), _Buffer(tuple(floats), floats, float)


@numba.njit(cache=True, inline="always")  # inlined: no tuple of views built at run time
def _carve(ints, int_meta, floats, float_meta):
    """Return the views of :func:`kinematics_buffers`'s common segments (no copies)."""
    return (
        _segment1(ints, int_meta, 0),
        _segment1(ints, int_meta, 1),
        _segment2(floats, float_meta, 0),
        _segment3(floats, float_meta, 1),
        _segment2(floats, float_meta, 2),
        _segment3(floats, float_meta, 3),
        _segment3(floats, float_meta, 4),
        _segment2(floats, float_meta, 5),
        _segment3(floats, float_meta, 6),
        _segment2(floats, float_meta, 7),
        _segment2(floats, float_meta, 8),
        _segment2(floats, float_meta, 9),
        _segment1(floats, float_meta, 10),
    )


@_jit
def _frame_values(ints, int_meta, floats, float_meta, q, v, a, jacobian, out):
    """Write one frame's placement, velocity, acceleration and Jacobian (world axes).

    ``out``: rotation (9, row-major), translation (3), velocity ``[v; w]`` (6) and
    classical acceleration ``[a + w x v; wdot]`` (6) of the frame's origin in world
    axes, then, when ``jacobian``, the ``6 x n`` Jacobian (row-major) of that velocity.
    """
    carved = _carve(ints, int_meta, floats, float_meta)
    parent, kind, axis, rot0, trans0, frames, li_rot, li_trans, o_rot, o_trans, vel, acc, zero = (
        carved
    )
    _kinematics(parent, kind, axis, rot0, trans0, q, v, li_rot, li_trans, o_rot, o_trans, vel)
    _accelerations(parent, kind, axis, li_rot, li_trans, v, a, vel, zero, acc)
    _write_frame(parent, kind, axis, o_rot, o_trans, vel, acc, frames[0], jacobian, out)


@_jit
def _write_frame(parent, kind, axis, o_rot, o_trans, vel, acc, frame, jacobian, out):
    """Write :func:`_frame_values`'s ``out`` from the joints' kinematics and accelerations.

    ``frame``: one block of :func:`frame_rows`.
    """
    joint = int(frame[0, 0])
    if joint < 0:  # a frame on the base: fixed
        _fixed_frame_values(frame, out)
        return
    tx, ty, tz = frame[4, 0], frame[4, 1], frame[4, 2]  # the frame's origin on its joint
    rotation = o_rot[joint]
    w0, w1, w2 = vel[joint, 3], vel[joint, 4], vel[joint, 5]
    d0, d1, d2 = acc[joint, 3], acc[joint, 4], acc[joint, 5]
    # the origin's velocity and spatial acceleration in the joint's axes: v + w x t
    u0 = vel[joint, 0] + (w1 * tz - w2 * ty)
    u1 = vel[joint, 1] + (w2 * tx - w0 * tz)
    u2 = vel[joint, 2] + (w0 * ty - w1 * tx)
    # classical: the spatial acceleration's a + wdot x t, plus w x (v + w x t)
    c0 = acc[joint, 0] + (d1 * tz - d2 * ty) + (w1 * u2 - w2 * u1)
    c1 = acc[joint, 1] + (d2 * tx - d0 * tz) + (w2 * u0 - w0 * u2)
    c2 = acc[joint, 2] + (d0 * ty - d1 * tx) + (w0 * u1 - w1 * u0)
    for r in range(3):
        b0, b1, b2 = rotation[r, 0], rotation[r, 1], rotation[r, 2]
        for k in range(3):
            out[_ROTATION + 3 * r + k] = b0 * frame[1, k] + b1 * frame[2, k] + b2 * frame[3, k]
        out[_TRANSLATION + r] = o_trans[joint, r] + (b0 * tx + b1 * ty + b2 * tz)
        out[_VELOCITY + r] = b0 * u0 + b1 * u1 + b2 * u2
        out[_VELOCITY + 3 + r] = b0 * w0 + b1 * w1 + b2 * w2
        out[_ACCELERATION + r] = b0 * c0 + b1 * c1 + b2 * c2
        out[_ACCELERATION + 3 + r] = b0 * d0 + b1 * d1 + b2 * d2
    if jacobian:
        _frame_jacobian(parent, kind, axis, o_rot, o_trans, joint, out)


@_jit
def _fixed_frame_values(frame, out):
    """Write a base frame's placement; its motion and Jacobian are zero."""
    out[:] = 0.0
    for r in range(3):
        for k in range(3):
            out[_ROTATION + 3 * r + k] = frame[1 + r, k]
        out[_TRANSLATION + r] = frame[4, r]


@_jit
def _frame_jacobian(parent, kind, axis, o_rot, o_trans, joint, out):
    """Write the world-axes Jacobian of the frame whose origin ``out`` holds, after it."""
    n = len(parent)
    px, py, pz = out[_TRANSLATION], out[_TRANSLATION + 1], out[_TRANSLATION + 2]
    for k in range(6 * n):
        out[_JACOBIAN + k] = 0.0
    j = joint
    while j >= 0:  # the joints that carry the frame: its joint and its ancestors
        rotation = o_rot[j]
        e0 = rotation[0, 0] * axis[j, 0] + rotation[0, 1] * axis[j, 1] + rotation[0, 2] * axis[j, 2]
        e1 = rotation[1, 0] * axis[j, 0] + rotation[1, 1] * axis[j, 1] + rotation[1, 2] * axis[j, 2]
        e2 = rotation[2, 0] * axis[j, 0] + rotation[2, 1] * axis[j, 1] + rotation[2, 2] * axis[j, 2]
        if kind[j] == _REVOLUTE:
            # a turn about the world axis e through the joint's origin: (e x (p - o_j), e)
            r0, r1, r2 = px - o_trans[j, 0], py - o_trans[j, 1], pz - o_trans[j, 2]
            column = (e1 * r2 - e2 * r1, e2 * r0 - e0 * r2, e0 * r1 - e1 * r0, e0, e1, e2)
        else:
            column = (e0, e1, e2, 0.0, 0.0, 0.0)
        for r in range(6):
            out[_JACOBIAN + r * n + j] = column[r]
        j = parent[j]


class FrameKinematics:
    """One frame's world placement, velocity, classical acceleration and Jacobian, compiled.

    The quantities of Pinocchio's ``forwardKinematics``, ``updateFramePlacement``,
    ``getFrameVelocity``, ``getFrameClassicalAcceleration`` and ``computeFrameJacobian``
    (``LOCAL_WORLD_ALIGNED``) for one frame, in one compiled call: what a controller
    needs of its own model each period. Nothing is validated here (a control loop calls
    it with the arrays it was given).

    Args:
        model: The Pinocchio model (one-DoF revolute and prismatic joints).
        frame_id: The frame's index in ``model.frames``.

    Attributes:
        out: The last call's results: rotation ``oRf`` (row-major, 9), translation
            ``o_p_f`` (m, 3), velocity ``[v; w]`` (m/s, rad/s, 6), classical
            acceleration ``[a; wdot]`` (m/s^2, rad/s^2, 6), then the ``6 x nv``
            Jacobian (row-major); all in world axes at the frame's origin.
        nv: Number of joints.

    Raises:
        ModelError: A joint other than one-DoF revolute or prismatic.
    """

    ROTATION, TRANSLATION, VELOCITY, ACCELERATION, JACOBIAN = (
        _ROTATION,
        _TRANSLATION,
        _VELOCITY,
        _ACCELERATION,
        _JACOBIAN,
    )

    def __init__(self, model: pin.Model, frame_id: int):
        self._ints, self._floats = kinematics_buffers(model, (frame_id,), {})
        self.nv = model.nv
        self.out = np.zeros(_JACOBIAN + 6 * self.nv)
        self._arguments = (self._ints.array, self._ints.meta, self._floats.array, self._floats.meta)

    def compute(self, q: np.ndarray, v: np.ndarray, a: np.ndarray, jacobian: bool) -> np.ndarray:
        """Fill :attr:`out` at joint positions ``q``, rates ``v`` and accelerations ``a``.

        Args:
            q: Joint positions (rad or m), float64 ``(nv,)``.
            v: Joint velocities, float64 ``(nv,)``.
            a: Joint accelerations, float64 ``(nv,)`` (zeros: the classical acceleration
                is then ``Jdot qdot``).
            jacobian: Also write the Jacobian.

        Returns:
            :attr:`out`.
        """
        _frame_values(*self._arguments, q, v, a, jacobian, self.out)
        return self.out
