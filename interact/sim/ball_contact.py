"""Penalty contact with friction between a ball tip and the obstacles of a spatial scene.

The tip is a sphere of radius ``r`` centred on the contact frame's origin ``c``. With
``d`` the signed distance of ``c`` to the nearest obstacle surface
(:mod:`interact.sim.obstacles3d`), ``n`` the outward normal there and the penetration
``delta = r - d``, the normal force is the Kelvin-Voigt law of the planar wheel
(:mod:`interact.sim.contact`), ``F_n = max(0, k delta + c_d deltadot)`` with
``deltadot = -n . v_c`` (the clamp keeps the contact from pulling). It acts at the
contact point ``p = c - r n``. Friction lies in the tangent plane: regularised Coulomb
with the planar law's slip velocity, ``F_t = -mu F_n tanh(|v_t| / v_eps) v_t / |v_t|``,
``v_t`` the tangential velocity of the ball's material point at ``p``
(``v_c + omega x (p - c)``), so ``|F_t| <= mu F_n`` and friction only takes energy out.
Units: N, m, s; every vector in the world frame. The compiled functions here are the
arm kernel's spatial contact path (:mod:`interact.sim.arm_kernel`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba

from interact.sim.contact import penalty_law
from interact.sim.obstacles3d import closest_point

__all__ = ["CONTACT3_SIZE", "BallContact", "ball_contact", "force_at_in"]

CONTACT3_SIZE = 13
"""Length of the kernel's spatial contact state: ``(f, p, n, depth, centre)``."""


@dataclass(frozen=True)
class BallContact:
    """Kelvin-Voigt penalty contact with regularised Coulomb friction at a ball tip.

    Args:
        stiffness: ``k`` (N/m).
        damping: ``c_d`` (N s/m) on the penetration rate.
        radius: The ball's radius ``r`` (m).
        friction_coefficient: ``mu`` >= 0.
        slip_velocity: ``v_eps`` (m/s) of the tanh regularisation.
    """

    stiffness: float = 2.0e4
    damping: float = 60.0
    radius: float = 0.01
    friction_coefficient: float = 0.3
    slip_velocity: float = 1e-3

    def __post_init__(self) -> None:
        self.law()

    def law(self) -> tuple[float, float, float, float, float]:
        """``(k, c_d, r, mu, v_eps)``: the kernel's law row (as the planar wheel's)."""
        return penalty_law(
            self.stiffness,
            self.damping,
            self.radius,
            self.friction_coefficient,
            self.slip_velocity,
            "radius",
        )


@numba.njit(cache=True, nogil=True)
def ball_contact(x, y, z, vx, vy, vz, wx, wy, wz, law, kinds, parameters, out):
    """Write the ball's contact ``(f, p, n, depth, centre)`` (13 floats, world) into ``out``.

    The ball's centre is at ``(x, y, z)`` (m), moving at ``(vx, vy, vz)`` (m/s) and
    turning at ``(wx, wy, wz)`` (rad/s); ``kinds``, ``parameters`` are
    :meth:`~interact.sim.obstacles3d.SpatialEnvironment.encode`'s. ``f`` is the force of
    the obstacle on the ball (N) acting at ``p`` (m); ``n`` the outward normal;
    ``depth`` the penetration (m), 0 when apart (then ``f = 0``).
    """
    stiffness, damping, radius, friction, slip_velocity = law[0], law[1], law[2], law[3], law[4]
    best = math.inf
    nx, ny, nz = 0.0, 0.0, 1.0
    for i in range(len(kinds)):
        d, _, _, _, ax, ay, az = closest_point(kinds[i], parameters[i], x, y, z)
        if d < best:
            best, nx, ny, nz = d, ax, ay, az
    for r in range(13):
        out[r] = 0.0
    out[10], out[11], out[12] = x, y, z
    if best >= radius:
        out[3], out[4], out[5], out[8] = x, y, z, 1.0
        return
    penetration = radius - best
    rate = -(nx * vx + ny * vy + nz * vz)
    normal_force = max(0.0, stiffness * penetration + damping * rate)
    fx, fy, fz = normal_force * nx, normal_force * ny, normal_force * nz
    if friction > 0.0 and normal_force > 0.0:
        # the material point at p = c - r n moves at v_c + omega x (-r n)
        ux = vx - radius * (wy * nz - wz * ny)
        uy = vy - radius * (wz * nx - wx * nz)
        uz = vz - radius * (wx * ny - wy * nx)
        along = ux * nx + uy * ny + uz * nz
        tx, ty, tz = ux - along * nx, uy - along * ny, uz - along * nz
        slip = math.sqrt(tx * tx + ty * ty + tz * tz)
        if slip > 0.0:
            scale = friction * normal_force * math.tanh(slip / slip_velocity) / slip
            fx, fy, fz = fx - scale * tx, fy - scale * ty, fz - scale * tz
    out[0], out[1], out[2] = fx, fy, fz
    out[3], out[4], out[5] = x - radius * nx, y - radius * ny, z - radius * nz
    out[6], out[7], out[8], out[9] = nx, ny, nz, penetration


@numba.njit(cache=True, nogil=True)
def force_at_in(rotation, translation, contact, out):
    """Write a world force at a world point as a wrench in a placement's frame.

    The force ``contact[0:3]`` (N) at ``contact[3:6]`` (m) becomes ``out = [f; n]`` about
    the placement's origin ``translation``, in its axes ``rotation`` (world to local).
    """
    fx, fy, fz = contact[0], contact[1], contact[2]
    rx = contact[3] - translation[0]
    ry = contact[4] - translation[1]
    rz = contact[5] - translation[2]
    mx, my, mz = ry * fz - rz * fy, rz * fx - rx * fz, rx * fy - ry * fx
    for r in range(3):
        c0, c1, c2 = rotation[0, r], rotation[1, r], rotation[2, r]
        out[r] = c0 * fx + c1 * fy + c2 * fz
        out[3 + r] = c0 * mx + c1 * my + c2 * mz
