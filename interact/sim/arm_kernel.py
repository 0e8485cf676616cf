"""The arm plant's physics step, compiled: contact, friction and the integrator (numba).

:class:`~interact.sim.arm.Simulator` steps the true arm here: one call advances many
physics steps in compiled code, so a step costs a few ``pin.rnea`` calls instead of
fifty of Python glue around them. The rigid-body algorithms (RNEA, CRBA, the Cholesky
inverse) are :mod:`interact.chain_kernel`'s, held to Pinocchio there;
``tests/test_arm_kernel.py`` holds the contact geometry to the obstacles' exact one and
a step under external wrenches to ``pin.aba``.

One physics step (the integrator of :mod:`interact.sim.arm`, semi-implicit Euler):

1. the contact force on the tip wheel (exact 2-D geometry) or, in a spatial scene, on
   the ball tip (:mod:`interact.sim.ball_contact`), an external force on its joint;
2. ``a = M^-1 (tau - Fv v + tau_stops - b)``, ``v_free = v + dt a``;
3. the Coulomb joint friction impulse from the box LCP ``v+ = v_free - dt M^-1 f``,
   ``|f_i| <= Fs_i``, ``f_i = Fs_i sign(v+_i)`` where ``v+_i != 0`` (fast path when every
   joint keeps sliding, else projected Gauss-Seidel);
4. ``q+ = q + dt v+``, then the kinematics and the contact at ``(q+, v+)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
import pinocchio as pin

from interact.chain_kernel import (
    ChainModel,
    _accelerations,
    _add_motion_cross_force,
    _Buffer,
    _cholesky_inverse,
    _crba,
    _inertia_times,
    _kinematics,
    _motion_act_inverse,
    _rnea_backward,
    _Scratch,
    _segment1,
    _segment2,
    _segment3,
    frame_rows,
)
from interact.errors import ConfigurationError
from interact.sim.ball_contact import CONTACT3_SIZE, ball_contact, force_at_in
from interact.sim.obstacles import Disk, Environment, HalfPlane, Polygon
from interact.sim.obstacles3d import PARAMETERS, SpatialEnvironment

__all__ = ["ArmKernel", "ObstacleArrays"]

_HALF_PLANE, _DISK, _POLYGON = 0, 1, 2


@dataclass(frozen=True)
class ObstacleArrays:
    """The shipped obstacles (:mod:`interact.sim.obstacles`) as arrays for the kernel.

    Attributes:
        kind: ``(m,)`` 0 half-plane, 1 disk, 2 polygon.
        parameters: ``(m, 4)`` half-plane ``(px, py, nx, ny)``, disk ``(cx, cy, r, 0)``,
            polygon ``(first vertex, vertex count, winding sign, 0)``.
        boxes: ``(m, 4)`` polygon bounding boxes ``(low x, low y, high x, high y)``.
        vertices: ``(K, 2)`` every polygon's vertices, one after another.
        edges: ``(K, 2)`` the edge from each vertex to the next.
        lengths2: ``(K,)`` squared edge lengths.
    """

    kind: np.ndarray
    parameters: np.ndarray
    boxes: np.ndarray
    vertices: np.ndarray
    edges: np.ndarray
    lengths2: np.ndarray

    @classmethod
    def from_environment(cls, environment: Environment) -> ObstacleArrays:
        """Encode an :class:`~interact.sim.obstacles.Environment`.

        Raises:
            ConfigurationError: An obstacle of another type than HalfPlane, Disk, Polygon.
        """
        kinds, parameters, boxes = [], [], []
        vertices, edges, lengths2 = [], [], []
        count = 0
        for obstacle in environment.obstacles:
            box = (0.0, 0.0, 0.0, 0.0)
            if isinstance(obstacle, HalfPlane):
                kinds.append(_HALF_PLANE)
                parameters.append((*obstacle.point.tolist(), *obstacle.normal.tolist()))
            elif isinstance(obstacle, Disk):
                kinds.append(_DISK)
                parameters.append((*obstacle.center.tolist(), float(obstacle.radius), 0.0))
            elif isinstance(obstacle, Polygon):
                kinds.append(_POLYGON)
                k = len(obstacle.vertices)
                winding = 1.0 if obstacle._signed_area() >= 0.0 else -1.0
                parameters.append((float(count), float(k), winding, 0.0))
                low, high = obstacle.vertices.min(axis=0), obstacle.vertices.max(axis=0)
                box = (float(low[0]), float(low[1]), float(high[0]), float(high[1]))
                vertices.append(obstacle.vertices)
                edges.append(np.roll(obstacle.vertices, -1, axis=0) - obstacle.vertices)
                lengths2.append(np.einsum("ij,ij->i", edges[-1], edges[-1]))
                count += k
            else:
                raise ConfigurationError(
                    "environment",
                    type(obstacle).__name__,
                    "the arm simulator steps HalfPlane, Disk and Polygon obstacles",
                )
            boxes.append(box)
        return cls(
            kind=np.array(kinds, dtype=np.int64),
            parameters=np.array(parameters, dtype=float).reshape(len(kinds), 4),
            boxes=np.array(boxes, dtype=float).reshape(len(kinds), 4),
            vertices=np.concatenate(vertices) if vertices else np.zeros((0, 2)),
            edges=np.concatenate(edges) if edges else np.zeros((0, 2)),
            lengths2=np.concatenate(lengths2) if lengths2 else np.zeros(0),
        )

    def arrays(self) -> tuple:
        """Return the arrays in the order the compiled functions take them."""
        return (self.kind, self.parameters, self.boxes, self.vertices, self.edges, self.lengths2)


_jit = numba.njit(cache=True, fastmath=False, nogil=True)


# ------------------------------------------------------------------ contact geometry


@_jit
def _polygon_closest(x, y, first, count, winding, vertices, edges, lengths2):
    """Signed distance, closest point and outward normal of a polygon (obstacles.py)."""
    best = np.inf
    best_k = first
    best_px = 0.0
    best_py = 0.0
    crossings = 0
    for k in range(first, first + count):
        ax, ay = vertices[k, 0], vertices[k, 1]
        ex, ey = edges[k, 0], edges[k, 1]
        t = ((x - ax) * ex + (y - ay) * ey) / lengths2[k]
        t = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
        px, py = ax + t * ex, ay + t * ey
        dx, dy = x - px, y - py
        d2 = dx * dx + dy * dy
        if d2 < best:
            best, best_k, best_px, best_py = d2, k, px, py
        if (ay > y) != (ay + ey > y):
            if x < ax + (y - ay) * ex / ey:
                crossings += 1
    inside = crossings % 2 == 1
    distance = np.sqrt(best)
    if distance > 1e-12:
        nx, ny = (x - best_px) / distance, (y - best_py) / distance
        if inside:
            nx, ny = -nx, -ny
    else:
        root = np.sqrt(lengths2[best_k])
        nx, ny = edges[best_k, 1] / root, -edges[best_k, 0] / root
        if winding < 0.0:
            nx, ny = -nx, -ny
    return (-distance if inside else distance), best_px, best_py, nx, ny


@_jit
def _closest(x, y, within, kinds, parameters, boxes, vertices, edges, lengths2):
    """Return the nearest boundary point: (found, distance, px, py, nx, ny)."""
    found = False
    best = (np.inf, 0.0, 0.0, 0.0, 1.0)
    for i in range(len(kinds)):
        kind = kinds[i]
        a, b, c, d = parameters[i, 0], parameters[i, 1], parameters[i, 2], parameters[i, 3]
        if kind == _HALF_PLANE:
            distance = c * (x - a) + d * (y - b)
            candidate = (distance, x - distance * c, y - distance * d, c, d)
        elif kind == _DISK:
            ox, oy = x - a, y - b
            norm = np.hypot(ox, oy)
            if norm > 1e-12:
                nx, ny = ox / norm, oy / norm
            else:
                nx, ny = 0.0, 1.0
            candidate = (norm - c, a + c * nx, b + c * ny, nx, ny)
        else:
            gap_x = max(boxes[i, 0] - x, x - boxes[i, 2], 0.0)
            gap_y = max(boxes[i, 1] - y, y - boxes[i, 3], 0.0)
            if gap_x * gap_x + gap_y * gap_y > within * within:
                continue
            candidate = _polygon_closest(x, y, int(a), int(b), c, vertices, edges, lengths2)
        if not found or candidate[0] < best[0]:
            best = candidate
            found = True
    return found, best[0], best[1], best[2], best[3], best[4]


@_jit
def _contact(x, y, vx, vy, law, kinds, parameters, boxes, vertices, edges, lengths2, out):
    """Penalty contact of the wheel (contact.py) into ``out = (fx, fy, px, py, nx, ny, depth)``."""
    stiffness, damping, radius, friction, slip_velocity = law[0], law[1], law[2], law[3], law[4]
    found, distance, _, _, nx, ny = _closest(
        x, y, radius, kinds, parameters, boxes, vertices, edges, lengths2
    )
    if not found or distance >= radius:
        out[0], out[1], out[2], out[3], out[4], out[5], out[6] = 0.0, 0.0, x, y, 0.0, 1.0, 0.0
        return
    penetration = radius - distance
    rate = -(nx * vx + ny * vy)
    normal_force = max(0.0, stiffness * penetration + damping * rate)
    fx, fy = normal_force * nx, normal_force * ny
    if friction > 0.0 and normal_force > 0.0:
        tx, ty = -ny, nx
        tangential = friction * normal_force * np.tanh((tx * vx + ty * vy) / slip_velocity)
        fx, fy = fx - tangential * tx, fy - tangential * ty
    out[0], out[1], out[2], out[3] = fx, fy, x - radius * nx, y - radius * ny
    out[4], out[5], out[6] = nx, ny, penetration


# ------------------------------------------------------------------ the physics step


@_jit
def _update_contact(frames, o_rot, o_trans, vel, law, obstacles, contact):
    """Find the wheel centre at the current kinematics and its contact (world x-z)."""
    joint = int(frames[0, 0])
    tx, ty, tz = frames[4, 0], frames[4, 1], frames[4, 2]  # the frame on its joint
    wx, wy, wz = vel[joint, 3], vel[joint, 4], vel[joint, 5]
    # point velocity in the joint frame: v + w x t
    ux = vel[joint, 0] + (wy * tz - wz * ty)
    uy = vel[joint, 1] + (wz * tx - wx * tz)
    uz = vel[joint, 2] + (wx * ty - wy * tx)
    x = (
        o_trans[joint, 0]
        + o_rot[joint, 0, 0] * tx
        + o_rot[joint, 0, 1] * ty
        + o_rot[joint, 0, 2] * tz
    )
    z = (
        o_trans[joint, 2]
        + o_rot[joint, 2, 0] * tx
        + o_rot[joint, 2, 1] * ty
        + o_rot[joint, 2, 2] * tz
    )
    vx = o_rot[joint, 0, 0] * ux + o_rot[joint, 0, 1] * uy + o_rot[joint, 0, 2] * uz
    vz = o_rot[joint, 2, 0] * ux + o_rot[joint, 2, 1] * uy + o_rot[joint, 2, 2] * uz
    kinds, parameters, boxes, vertices, edges, lengths2 = obstacles
    _contact(x, z, vx, vz, law, kinds, parameters, boxes, vertices, edges, lengths2, contact)
    contact[7], contact[8] = x, z


@_jit
def _update_ball_contact(frames, o_rot, o_trans, vel, law, spatial, contact3):
    """Find the ball centre's world position and velocities; its contact (ball_contact.py)."""
    joint = int(frames[0, 0])
    tx, ty, tz = frames[4, 0], frames[4, 1], frames[4, 2]  # the frame on its joint
    wx, wy, wz = vel[joint, 3], vel[joint, 4], vel[joint, 5]
    # point velocity in the joint frame: v + w x t
    ux = vel[joint, 0] + (wy * tz - wz * ty)
    uy = vel[joint, 1] + (wz * tx - wx * tz)
    uz = vel[joint, 2] + (wx * ty - wy * tx)
    b, o = o_rot[joint], o_trans[joint]
    ball_contact(
        o[0] + b[0, 0] * tx + b[0, 1] * ty + b[0, 2] * tz,
        o[1] + b[1, 0] * tx + b[1, 1] * ty + b[1, 2] * tz,
        o[2] + b[2, 0] * tx + b[2, 1] * ty + b[2, 2] * tz,
        b[0, 0] * ux + b[0, 1] * uy + b[0, 2] * uz,
        b[1, 0] * ux + b[1, 1] * uy + b[1, 2] * uz,
        b[2, 0] * ux + b[2, 1] * uy + b[2, 2] * uz,
        b[0, 0] * wx + b[0, 1] * wy + b[0, 2] * wz,
        b[1, 0] * wx + b[1, 1] * wy + b[1, 2] * wz,
        b[2, 0] * wx + b[2, 1] * wy + b[2, 2] * wz,
        law,
        spatial[0],
        spatial[1],
        contact3,
    )


@_jit
def _world_wrench_in(rotation, translation, contact, out):
    """Write the contact force as a wrench about a placement's origin, in its axes."""
    fx, fz, px, pz = contact[0], contact[1], contact[2], contact[3]
    ty = pz * fx - px * fz  # (point x force) about the world origin: only its y part
    ox, oy, oz = translation[0], translation[1], translation[2]
    # moment about the placement's origin: n - o x f, with f = (fx, 0, fz)
    mx = -(oy * fz)
    my = ty - (oz * fx - ox * fz)
    mz = oy * fx
    for r in range(3):
        c0, c1, c2 = rotation[0, r], rotation[1, r], rotation[2, r]
        out[r] = c0 * fx + c2 * fz
        out[3 + r] = c0 * mx + c1 * my + c2 * mz


@_jit
def _sensor_wrenches(
    chain, frames, tool, work, scratch, v, a, contact, external, out, contact3, out6
):
    """Write the true ``(f_x, f_y, tau_z)`` of the tool's load and the contact (sensor).

    ``out6`` gets the full 6-axis ``[f; n]`` of both (tool, then contact); ``contact3``
    is the ball contact of a spatial scene (zero depth in a planar one). The tool:
    ``Y (g - a) - v x* Y v`` at the sensor frame (LOCAL), ``Y`` its inertia, plus the
    external wrench on the sensor's joint (it acts on the tool, beyond the
    sensor: a mounted end effector's load).
    """
    parent, kind, axis, gravity = chain[0], chain[1], chain[2], chain[8]
    li_rot, li_trans, o_rot, o_trans, vel, acc = work
    _accelerations(parent, kind, axis, li_rot, li_trans, v, a, vel, scratch.zero3, acc)
    joint = int(frames[5, 0])
    rotation = frames[6:9, 0:3]
    translation = frames[9, 0:3]
    sensor = scratch.sensor
    velocity, acceleration, momentum = sensor[0], sensor[1], sensor[2]
    _motion_act_inverse(rotation, translation, vel[joint], velocity)
    _motion_act_inverse(rotation, translation, acc[joint], acceleration)
    placement_rot, placement_trans = scratch.placement[0:3], scratch.placement[3]
    for r in range(3):
        b0, b1, b2 = o_rot[joint, r, 0], o_rot[joint, r, 1], o_rot[joint, r, 2]
        for k in range(3):
            placement_rot[r, k] = b0 * rotation[0, k] + b1 * rotation[1, k] + b2 * rotation[2, k]
        placement_trans[r] = o_trans[joint, r] + (
            b0 * translation[0] + b1 * translation[1] + b2 * translation[2]
        )
    relative = sensor[3]
    for r in range(3):
        relative[r] = (
            placement_rot[0, r] * gravity[0]
            + placement_rot[1, r] * gravity[1]
            + placement_rot[2, r] * gravity[2]
        ) - acceleration[r]
        relative[3 + r] = -acceleration[3 + r]
    mass, com, inertia = tool[0, 0], tool[1, 0:3], tool[2:5, 0:3]
    load = sensor[4]
    _inertia_times(mass, com, inertia, relative, load)
    _inertia_times(mass, com, inertia, velocity, momentum)
    _add_motion_cross_force(velocity, momentum, -1.0, load)
    # the external wrench on the sensor's joint, moved to the sensor frame:
    # f_s = R^T f, n_s = R^T (n - t x f), (R, t) the sensor's placement in the joint
    f = external[joint]
    fx, fy, fz = f[0], f[1], f[2]
    tx, ty, tz = translation[0], translation[1], translation[2]
    mx = f[3] - (ty * fz - tz * fy)
    my = f[4] - (tz * fx - tx * fz)
    mz = f[5] - (tx * fy - ty * fx)
    for r in range(3):
        load[r] += rotation[0, r] * fx + rotation[1, r] * fy + rotation[2, r] * fz
        load[3 + r] += rotation[0, r] * mx + rotation[1, r] * my + rotation[2, r] * mz
    out[0], out[1], out[2] = load[0], load[1], load[5]
    out[3], out[4], out[5] = 0.0, 0.0, 0.0
    local = sensor[5]
    for r in range(6):
        out6[r] = load[r]
        local[r] = 0.0
    if contact[6] > 0.0:
        _world_wrench_in(placement_rot, placement_trans, contact, local)
        out[3], out[4], out[5] = local[0], local[1], local[5]
    if contact3[9] > 0.0:
        force_at_in(placement_rot, placement_trans, contact3, local)
        out[3], out[4], out[5] = local[0], local[1], local[5]
    for r in range(6):
        out6[6 + r] = local[r]


@_jit
def _advance(
    steps,
    sample_last,
    chain,
    obstacles,
    frames,
    tool,
    law,
    joints,
    scalars,
    q,
    v,
    warm,
    applied,
    contact,
    wrenches,
    external,
    work,
    scratch,
    vectors,
    matrices,
    spatial,
    contact3,
    wrenches6,
):
    """Advance ``(q, v)`` in place by ``steps`` physics steps (the module docstring's four).

    ``external`` holds wrenches on the joints besides the contact (local frames, ``[f;
    n]``), held over the steps. ``work`` holds the kinematics at the current ``(q, v)``
    on entry and on exit;
    ``contact`` the contact there ``(fx, fy, px, py, nx, ny, depth, x, y)``. With
    ``sample_last`` the last step also writes the true sensor wrenches (tool, contact).
    In a spatial scene (``scalars[6]``) the ball contact of ``spatial`` (the obstacles'
    kinds and parameters) replaces the wheel's: ``contact3`` ``(f, p, n, depth,
    centre)``, world; ``wrenches6`` the 6-axis sensor wrenches.
    """
    parent, kind, axis, rot0, trans0, mass, com, inertia, gravity = chain
    li_rot, li_trans, o_rot, o_trans, vel, acc = work
    viscous, coulomb, lower, upper = joints[0], joints[1], joints[2], joints[3]
    dt, stop_k, stop_c, tolerance = scalars[0], scalars[1], scalars[2], scalars[3]
    max_sweeps, use_stops = int(scalars[4]), scalars[5] > 0.0
    is_spatial = scalars[6] > 0.0
    n = len(parent)
    contact_joint = int(frames[0, 0])
    tau, bias, free, after, guess, zero = (
        vectors[0],
        vectors[1],
        vectors[2],
        vectors[3],
        vectors[4],
        vectors[5],
    )
    fext, mass_matrix, inverse = matrices
    for step in range(steps):
        # 1. the external wrenches, and the contact at (q, v) on the wheel's joint (local)
        for i in range(n):
            for r in range(6):
                fext[i, r] = external[i, r]
        if contact[6] > 0.0:
            wheel = scratch.six
            _world_wrench_in(o_rot[contact_joint], o_trans[contact_joint], contact, wheel)
            for r in range(6):
                fext[contact_joint, r] += wheel[r]
        if contact3[9] > 0.0:
            ball = scratch.six
            force_at_in(o_rot[contact_joint], o_trans[contact_joint], contact3, ball)
            for r in range(6):
                fext[contact_joint, r] += ball[r]
        for i in range(n):
            tau[i] = applied[i] - viscous[i] * v[i]
            if use_stops:
                beyond = 0.0
                if q[i] < lower[i]:
                    beyond += q[i] - lower[i]
                if q[i] > upper[i]:
                    beyond += q[i] - upper[i]
                if beyond != 0.0:
                    tau[i] += -(stop_k * beyond + stop_c * v[i])
        # 2. forward dynamics: qddot = M^-1 (tau - b), b from RNEA at zero acceleration
        _accelerations(parent, kind, axis, li_rot, li_trans, v, zero, vel, gravity, acc)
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
            fext,
            scratch.forces,
            scratch.six,
            bias,
        )
        _crba(
            parent,
            kind,
            axis,
            li_rot,
            li_trans,
            mass,
            com,
            inertia,
            scratch.composite,
            scratch.transform,
            scratch.force,
            scratch.moved,
            mass_matrix,
        )
        _cholesky_inverse(mass_matrix, scratch.lower, scratch.inverse_lower, inverse)
        for i in range(n):
            total = 0.0
            for k in range(n):
                total += inverse[i, k] * (tau[k] - bias[k])
            free[i] = v[i] + dt * total
        # 3. Coulomb friction with sticking (fast path: every joint keeps sliding)
        any_friction = False
        for i in range(n):
            if coulomb[i] > 0.0:
                any_friction = True
            guess[i] = coulomb[i] if free[i] > 0.0 else (-coulomb[i] if free[i] < 0.0 else 0.0)
        if any_friction:
            sliding = True
            for i in range(n):
                total = 0.0
                for k in range(n):
                    total += inverse[i, k] * guess[k]
                after[i] = free[i] - dt * total
                if free[i] * after[i] <= 0.0:
                    sliding = False
            if not sliding:
                # projected Gauss-Seidel on W = dt M^-1, warm-started (joint_friction.py)
                for _ in range(max_sweeps):
                    largest = 0.0
                    for i in range(n):
                        limit = coulomb[i]
                        if limit == 0.0:
                            continue
                        total = 0.0
                        for k in range(n):
                            total += dt * inverse[i, k] * warm[k]
                        step_i = warm[i] + (free[i] - total) / (dt * inverse[i, i])
                        updated = min(limit, max(-limit, step_i))
                        change = abs(updated - warm[i])
                        if change > largest:
                            largest = change
                        warm[i] = updated
                    if largest <= tolerance:
                        break
                for i in range(n):
                    total = 0.0
                    for k in range(n):
                        total += inverse[i, k] * warm[k]
                    after[i] = free[i] - dt * total
        else:
            for i in range(n):
                after[i] = free[i]
        if sample_last and step == steps - 1:
            for i in range(n):
                guess[i] = (after[i] - v[i]) / dt
            _sensor_wrenches(
                chain,
                frames,
                tool,
                work,
                scratch,
                v,
                guess,
                contact,
                external,
                wrenches,
                contact3,
                wrenches6,
            )
        # 4. integrate, then the kinematics and the contact at the new state
        for i in range(n):
            v[i] = after[i]
            q[i] += dt * after[i]
        _kinematics(parent, kind, axis, rot0, trans0, q, v, li_rot, li_trans, o_rot, o_trans, vel)
        if is_spatial:
            _update_ball_contact(frames, o_rot, o_trans, vel, law, spatial, contact3)
        else:
            _update_contact(frames, o_rot, o_trans, vel, law, obstacles, contact)


@_jit
def _settle(chain, obstacles, frames, law, q, v, contact, work, is_spatial, spatial, contact3):
    """Compute the kinematics and the contact at ``(q, v)`` (after a reset)."""
    parent, kind, axis, rot0, trans0 = chain[0], chain[1], chain[2], chain[3], chain[4]
    li_rot, li_trans, o_rot, o_trans, vel, _ = work
    _kinematics(parent, kind, axis, rot0, trans0, q, v, li_rot, li_trans, o_rot, o_trans, vel)
    if is_spatial:
        _update_ball_contact(frames, o_rot, o_trans, vel, law, spatial, contact3)
    else:
        _update_contact(frames, o_rot, o_trans, vel, law, obstacles, contact)


@_jit
def _wrenches_now(
    chain, frames, tool, work, scratch, v, a, contact, external, wrenches, contact3, wrenches6
):
    """Compute the true sensor wrenches now, with joint acceleration ``a``."""
    _sensor_wrenches(
        chain, frames, tool, work, scratch, v, a, contact, external, wrenches, contact3, wrenches6
    )


# ------------------------------------------------------------------ packing
#
# A numba call type-checks every argument: with the ~40 arrays of a plant that costs
# ~10 us, more than the physics of a step. The plant's arrays therefore live in four
# flat buffers (constants as floats and ints, state, workspace); each named segment is
# a view, and one compiled call carves them back.

_FLOAT_SEGMENTS = (
    "axis",
    "rot0",
    "trans0",
    "mass",
    "com",
    "inertia",
    "gravity",
    "frames",
    "tool",
    "law",
    "joints",
    "scalars",
    "obstacle_parameters",
    "obstacle_boxes",
    "vertices",
    "edges",
    "lengths2",
    "spatial_parameters",
)
_INT_SEGMENTS = ("parent", "kind", "obstacle_kind", "spatial_kind")
_STATE_SEGMENTS = (
    "q",
    "v",
    "warm",
    "applied",
    "contact",
    "wrenches",
    "external",
    "contact3",
    "wrenches6",
)
_WORK_SEGMENTS = (
    "li_rot",
    "li_trans",
    "o_rot",
    "o_trans",
    "vel",
    "acc",
    "forces",
    "six",
    "composite",
    "transform",
    "force",
    "moved",
    "lower",
    "inverse_lower",
    "sensor",
    "placement",
    "zero3",
    "vectors",
    "fext",
    "mass_matrix",
    "inverse",
)


@_jit
def _unpack(ints, int_meta, floats, float_meta, state, state_meta, work, work_meta):
    """Carve the plant's segments out of its four buffers (views, nothing copied)."""
    chain = (
        _segment1(ints, int_meta, 0),
        _segment1(ints, int_meta, 1),
        _segment2(floats, float_meta, 0),
        _segment3(floats, float_meta, 1),
        _segment2(floats, float_meta, 2),
        _segment1(floats, float_meta, 3),
        _segment2(floats, float_meta, 4),
        _segment3(floats, float_meta, 5),
        _segment1(floats, float_meta, 6),
    )
    obstacles = (
        _segment1(ints, int_meta, 2),
        _segment2(floats, float_meta, 12),
        _segment2(floats, float_meta, 13),
        _segment2(floats, float_meta, 14),
        _segment2(floats, float_meta, 15),
        _segment1(floats, float_meta, 16),
    )
    constants = (
        _segment2(floats, float_meta, 7),
        _segment2(floats, float_meta, 8),
        _segment1(floats, float_meta, 9),
        _segment2(floats, float_meta, 10),
        _segment1(floats, float_meta, 11),
    )
    variables = (
        _segment1(state, state_meta, 0),
        _segment1(state, state_meta, 1),
        _segment1(state, state_meta, 2),
        _segment1(state, state_meta, 3),
        _segment1(state, state_meta, 4),
        _segment1(state, state_meta, 5),
        _segment2(state, state_meta, 6),
        _segment1(state, state_meta, 7),
        _segment1(state, state_meta, 8),
    )
    kinematics = (
        _segment3(work, work_meta, 0),
        _segment2(work, work_meta, 1),
        _segment3(work, work_meta, 2),
        _segment2(work, work_meta, 3),
        _segment2(work, work_meta, 4),
        _segment2(work, work_meta, 5),
    )
    scratch = _Scratch(
        _segment2(work, work_meta, 6),
        _segment1(work, work_meta, 7),
        _segment3(work, work_meta, 8),
        _segment2(work, work_meta, 9),
        _segment1(work, work_meta, 10),
        _segment1(work, work_meta, 11),
        _segment2(work, work_meta, 12),
        _segment2(work, work_meta, 13),
        _segment2(work, work_meta, 14),
        _segment2(work, work_meta, 15),
        _segment1(work, work_meta, 16),
    )
    vectors = _segment2(work, work_meta, 17)
    matrices = (
        _segment2(work, work_meta, 18),
        _segment2(work, work_meta, 19),
        _segment2(work, work_meta, 20),
    )
    spatial = (_segment1(ints, int_meta, 3), _segment2(floats, float_meta, 17))
    return chain, obstacles, spatial, constants, variables, kinematics, scratch, vectors, matrices


@_jit
def _advance_packed(
    steps, sample_last, ints, int_meta, floats, float_meta, state, state_meta, work, work_meta
):
    """:func:`_advance` on the packed buffers."""
    unpacked = _unpack(ints, int_meta, floats, float_meta, state, state_meta, work, work_meta)
    chain, obstacles, spatial, constants, variables, kinematics, scratch, vectors, matrices = (
        unpacked
    )
    frames, tool, law, joints, scalars = constants
    q, v, warm, applied, contact, wrenches, external, contact3, wrenches6 = variables
    _advance(
        steps,
        sample_last,
        chain,
        obstacles,
        frames,
        tool,
        law,
        joints,
        scalars,
        q,
        v,
        warm,
        applied,
        contact,
        wrenches,
        external,
        kinematics,
        scratch,
        vectors,
        matrices,
        spatial,
        contact3,
        wrenches6,
    )


@_jit
def _settle_packed(ints, int_meta, floats, float_meta, state, state_meta, work, work_meta):
    """:func:`_settle` on the packed buffers (the state's ``q``, ``v``)."""
    chain, obstacles, spatial, constants, variables, kinematics, _, _, _ = _unpack(
        ints, int_meta, floats, float_meta, state, state_meta, work, work_meta
    )
    _settle(
        chain,
        obstacles,
        constants[0],
        constants[2],
        variables[0],
        variables[1],
        variables[4],
        kinematics,
        constants[4][6] > 0.0,
        spatial,
        variables[7],
    )


@_jit
def _wrenches_packed(
    acceleration, ints, int_meta, floats, float_meta, state, state_meta, work, work_meta
):
    """:func:`_wrenches_now` on the packed buffers."""
    chain, _, _, constants, variables, kinematics, scratch, _, _ = _unpack(
        ints, int_meta, floats, float_meta, state, state_meta, work, work_meta
    )
    _wrenches_now(
        chain,
        constants[0],
        constants[1],
        kinematics,
        scratch,
        variables[1],
        acceleration,
        variables[4],
        variables[6],
        variables[5],
        variables[7],
        variables[8],
    )


class ArmKernel:
    """The compiled physics of one arm plant: its parameters, state and workspace.

    Args:
        model: The true Pinocchio model.
        contact_frame: The wheel-centre frame's index.
        sensor_frame: The force sensor frame's index.
        tool_inertia: The tool's inertia in the sensor frame (beyond the sensor).
        environment: The obstacles: planar (the wheel's contact) or spatial (the ball's).
        law: The penalty law ``(k, c, r, mu, v_eps)`` (wheel or ball radius ``r``).
        viscous: ``Fv`` per joint (N m s/rad).
        coulomb: ``Fs`` per joint (N m).
        limits: The joint stops' ``(lower, upper)`` (rad or m).
        dt: The physics step (s).
        stops: ``(stiffness, damping)`` of the end stops, or None for none.
        tolerance: Projected Gauss-Seidel tolerance (N m).
        max_sweeps: Projected Gauss-Seidel sweeps at most.

    Attributes:
        q: The joint positions (rad or m), advanced in place.
        v: The joint velocities (rad/s or m/s), advanced in place.
        applied: The torques applied over the next steps (N m); write into it.
        contact: ``(fx, fy, px, py, nx, ny, depth, x, y)`` at the current state: the force
            on the wheel, where it acts, the surface normal, the penetration, the wheel
            centre (world x-z plane; N and m).
        wrenches: The true sensor-frame ``(f_x, f_y, tau_z)`` of the tool's load and of
            the contact at the last force sample.
        contact3: ``(f, p, n, depth, centre)`` (13 floats, world, N and m) of the ball
            in a spatial scene: the force on the ball, where it acts, the surface normal,
            the penetration, the ball's centre (zero in a planar scene).
        wrenches6: The true sensor-frame ``[f; n]`` (6-axis) of the tool's load, then
            of the contact, at the last force sample.
        external: ``(nv, 6)`` wrenches on the joints besides the contact (each in its
            joint's local frame, ``[f; n]``, N and N m, as ``pin.aba``'s ``f_ext``),
            held over the steps; write into it. One on the sensor's joint acts beyond
            the sensor (the sensor reads it as part of the tool's load).
    """

    def __init__(
        self,
        model: pin.Model,
        contact_frame: int,
        sensor_frame: int,
        tool_inertia: pin.Inertia,
        environment: Environment | SpatialEnvironment,
        law: tuple[float, float, float, float, float],
        viscous: np.ndarray,
        coulomb: np.ndarray,
        limits: tuple[np.ndarray, np.ndarray],
        dt: float,
        stops: tuple[float, float] | None,
        tolerance: float = 1e-9,
        max_sweeps: int = 50,
    ):
        self.chain = ChainModel.from_pinocchio(model)
        is_spatial = isinstance(environment, SpatialEnvironment)
        if isinstance(environment, SpatialEnvironment):
            obstacles = ObstacleArrays.from_environment(Environment())
            spatial_kind, spatial_parameters = environment.encode()
        else:
            obstacles = ObstacleArrays.from_environment(environment)
            spatial_kind, spatial_parameters = np.zeros(0, np.int64), np.zeros((0, PARAMETERS))
        n = self.chain.nv
        frames = frame_rows(model, (contact_frame, sensor_frame)).reshape(10, 3)
        tool = np.zeros((5, 3))
        tool[0, 0] = tool_inertia.mass
        tool[1] = tool_inertia.lever
        tool[2:5] = tool_inertia.inertia
        stiffness, damping = stops if stops is not None else (0.0, 0.0)
        use_stops = 1.0 if stops is not None else 0.0
        chain = self.chain
        constants = {
            "axis": chain.axis,
            "rot0": chain.placement_rotation,
            "trans0": chain.placement_translation,
            "mass": chain.mass,
            "com": chain.com,
            "inertia": chain.inertia,
            "gravity": chain.gravity,
            "frames": frames,
            "tool": tool,
            "law": np.array(law, dtype=float),
            "joints": np.array([viscous, coulomb, limits[0], limits[1]], dtype=float),
            "scalars": np.array(
                [dt, stiffness, damping, tolerance, max_sweeps, use_stops, float(is_spatial)]
            ),
            "obstacle_parameters": obstacles.parameters,
            "obstacle_boxes": obstacles.boxes,
            "vertices": obstacles.vertices,
            "edges": obstacles.edges,
            "lengths2": obstacles.lengths2,
            "spatial_parameters": spatial_parameters,
        }
        integers = {
            "parent": chain.parent,
            "kind": chain.kind,
            "obstacle_kind": obstacles.kind,
            "spatial_kind": spatial_kind,
        }
        state = {
            "q": np.zeros(n),
            "v": np.zeros(n),
            "warm": np.zeros(n),
            "applied": np.zeros(n),
            "contact": np.zeros(9),
            "wrenches": np.zeros(6),
            "external": np.zeros((n, 6)),
            "contact3": np.zeros(CONTACT3_SIZE),
            "wrenches6": np.zeros(12),
        }
        shapes = {
            "li_rot": (n, 3, 3),
            "li_trans": (n, 3),
            "o_rot": (n, 3, 3),
            "o_trans": (n, 3),
            "vel": (n, 6),
            "acc": (n, 6),
            "forces": (n, 6),
            "six": (6,),
            "composite": (n, 6, 6),
            "transform": (6, 6),
            "force": (6,),
            "moved": (6,),
            "lower": (n, n),
            "inverse_lower": (n, n),
            "sensor": (6, 6),
            "placement": (4, 3),
            "zero3": (3,),
            "vectors": (6, n),
            "fext": (n, 6),
            "mass_matrix": (n, n),
            "inverse": (n, n),
        }
        self._floats = _Buffer(_FLOAT_SEGMENTS, constants, np.float64)
        self._ints = _Buffer(_INT_SEGMENTS, integers, np.int64)
        self._state = _Buffer(_STATE_SEGMENTS, state, np.float64)
        work = {name: np.zeros(shape) for name, shape in shapes.items()}
        self._work = _Buffer(_WORK_SEGMENTS, work, np.float64)
        views = self._state.views
        self.q, self.v, self.applied = views["q"], views["v"], views["applied"]
        self.contact, self.wrenches = views["contact"], views["wrenches"]
        self.external = views["external"]
        self.contact3, self.wrenches6 = views["contact3"], views["wrenches6"]
        self._warm = views["warm"]
        self._packed = (
            self._ints.array,
            self._ints.meta,
            self._floats.array,
            self._floats.meta,
            self._state.array,
            self._state.meta,
            self._work.array,
            self._work.meta,
        )

    def reset(self, q: np.ndarray, v: np.ndarray) -> None:
        """Set ``(q, v)``; compute the kinematics and contact there; no friction warm start."""
        self.q[:] = q
        self.v[:] = v
        self._warm[:] = 0.0
        _settle_packed(*self._packed)

    def sample_wrenches(self, acceleration: np.ndarray) -> None:
        """Write :attr:`wrenches` at the current state with joint ``acceleration``."""
        _wrenches_packed(np.asarray(acceleration, dtype=float), *self._packed)

    def advance(self, steps: int, sample_last: bool) -> None:
        """Advance :attr:`q`, :attr:`v` by ``steps`` physics steps under :attr:`applied`.

        With ``sample_last`` the last step writes :attr:`wrenches`.
        """
        _advance_packed(steps, sample_last, *self._packed)
