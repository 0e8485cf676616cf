"""Obstacles in space, known only to the simulator: exact geometry of solids in the world.

Each obstacle is a solid region of the world (m, world frame): a :class:`Plane` (the
half-space behind a point and an outward normal), a :class:`Sphere`, a :class:`Cylinder`
(finite with flat caps, or infinite) and a :class:`Box` (any orientation: its edges are
ridges). For a query point it gives the
signed distance to the boundary (negative inside), the closest boundary point and the
outward unit normal there. A :class:`SpatialEnvironment` holds them; handed to
:class:`~interact.sim.arm.Simulator`, it switches the plant to the ball-tip contact of
:mod:`interact.sim.ball_contact`. The geometry is written once, compiled
(:func:`closest_point`): the Python objects and the arm kernel call the same code.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numba
import numpy as np

from interact.errors import ConfigurationError, check_positive

__all__ = [
    "Box",
    "Cylinder",
    "Plane",
    "SpatialEnvironment",
    "SpatialObstacle",
    "SpatialSurfacePoint",
    "Sphere",
    "closest_point",
]

PLANE, SPHERE, CYLINDER, BOX = 0, 1, 2, 3
PARAMETERS = 12
"""Width of an obstacle's row of parameters (see :meth:`SpatialObstacle.encode`)."""


@dataclass(frozen=True)
class SpatialSurfacePoint:
    """The nearest boundary point of an obstacle to a query point (world frame).

    Attributes:
        distance: Signed distance from the query point to the boundary (m), < 0 inside.
        point: The closest boundary point ``[x, y, z]`` (m).
        normal: The outward unit normal there.
    """

    distance: float
    point: np.ndarray
    normal: np.ndarray


class SpatialObstacle(Protocol):
    """A solid region of space with exact signed distance."""

    def encode(self) -> tuple[int, np.ndarray]:
        """Return ``(kind, parameters)``: the row :func:`closest_point` reads."""
        ...

    def closest(self, point: np.ndarray) -> SpatialSurfacePoint:
        """Return the boundary point nearest to ``point`` ``[x, y, z]`` (m)."""
        ...


def _vector(value: Sequence[float] | np.ndarray, name: str) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    if array.shape != (3,) or not np.all(np.isfinite(array)):
        raise ConfigurationError(name, value, "must be a finite 3-vector [x, y, z] (m)")
    return array


def _unit(value: Sequence[float] | np.ndarray, name: str) -> np.ndarray:
    array = _vector(value, name)
    norm = float(np.linalg.norm(array))
    if not norm > 0.0:
        raise ConfigurationError(name, value, "must be a non-zero 3-vector")
    return array / norm


def _closest_of(obstacle: SpatialObstacle, point: np.ndarray) -> SpatialSurfacePoint:
    kind, parameters = obstacle.encode()
    x, y, z = _vector(point, "point").tolist()
    d, px, py, pz, nx, ny, nz = closest_point(kind, parameters, x, y, z)
    return SpatialSurfacePoint(d, np.array([px, py, pz]), np.array([nx, ny, nz]))


@dataclass(frozen=True)
class Plane:
    """The solid half-space ``{p : n . (p - point) <= 0}``: an infinite flat surface.

    Args:
        point: A point of the surface ``[x, y, z]`` (m, world).
        normal: The outward normal (normalised on construction).
    """

    point: np.ndarray
    normal: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "point", _vector(self.point, "point"))
        object.__setattr__(self, "normal", _unit(self.normal, "normal"))

    def encode(self) -> tuple[int, np.ndarray]:
        """``(PLANE, [point, normal, 0...])``."""
        row = np.zeros(PARAMETERS)
        row[0:3], row[3:6] = self.point, self.normal
        return PLANE, row

    def closest(self, point: np.ndarray) -> SpatialSurfacePoint:
        """Signed distance ``n . (p - point)``; the normal is constant."""
        return _closest_of(self, point)


@dataclass(frozen=True)
class Sphere:
    """A solid ball.

    Args:
        center: ``[x, y, z]`` (m, world).
        radius: (m), > 0.
    """

    center: np.ndarray
    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _vector(self.center, "center"))
        check_positive("radius", self.radius)

    def encode(self) -> tuple[int, np.ndarray]:
        """``(SPHERE, [center, radius, 0...])``."""
        row = np.zeros(PARAMETERS)
        row[0:3], row[3] = self.center, self.radius
        return SPHERE, row

    def closest(self, point: np.ndarray) -> SpatialSurfacePoint:
        """Distance ``|p - c| - r`` along the radial direction (+z at the centre)."""
        return _closest_of(self, point)


@dataclass(frozen=True)
class Cylinder:
    """A solid circular cylinder with flat caps, or an infinite one.

    Args:
        center: The point of the axis midway between the caps ``[x, y, z]`` (m, world).
        axis: The axis direction (normalised on construction).
        radius: (m), > 0.
        length: Distance between the caps (m), > 0; ``math.inf`` for no caps.
    """

    center: np.ndarray
    axis: np.ndarray
    radius: float
    length: float = math.inf

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _vector(self.center, "center"))
        object.__setattr__(self, "axis", _unit(self.axis, "axis"))
        check_positive("radius", self.radius)
        if not self.length == math.inf:
            check_positive("length", self.length)

    def encode(self) -> tuple[int, np.ndarray]:
        """``(CYLINDER, [center, axis, radius, length / 2, a unit vector across the axis])``."""
        row = np.zeros(PARAMETERS)
        row[0:3], row[3:6] = self.center, self.axis
        row[6], row[7] = self.radius, self.length / 2.0
        helper = np.eye(3)[int(np.argmin(np.abs(self.axis)))]
        across = np.cross(self.axis, helper)
        row[8:11] = across / np.linalg.norm(across)
        return CYLINDER, row

    def closest(self, point: np.ndarray) -> SpatialSurfacePoint:
        """Return the nearest of the side, a cap and a rim (on the axis: ``encode()[8:11]``)."""
        return _closest_of(self, point)


@dataclass(frozen=True)
class Box:
    """A solid rectangular box, in any orientation.

    Args:
        center: ``[x, y, z]`` (m, world).
        half_extents: Half the side lengths along the box's own axes (m), each > 0.
        rotation: ``3 x 3``, its columns the box's axes in the world (a rotation matrix;
            default the world axes).
    """

    center: np.ndarray
    half_extents: np.ndarray
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _vector(self.center, "center"))
        half = _vector(self.half_extents, "half_extents")
        if not np.all(half > 0.0):
            raise ConfigurationError("half_extents", self.half_extents, "each must be > 0 (m)")
        object.__setattr__(self, "half_extents", half)
        rotation = np.array(self.rotation, dtype=float)  # a copy: the box stays frozen
        if (
            rotation.shape != (3, 3)
            or not np.allclose(rotation.T @ rotation, np.eye(3), atol=1e-9)
            or not np.linalg.det(rotation) > 0.0
        ):
            raise ConfigurationError("rotation", self.rotation, "must be a 3 x 3 rotation matrix")
        object.__setattr__(self, "rotation", rotation)

    def encode(self) -> tuple[int, np.ndarray]:
        """``(BOX, [center, x axis, y axis, half extents])`` (the z axis is x cross y)."""
        row = np.zeros(PARAMETERS)
        row[0:3], row[3:6], row[6:9] = self.center, self.rotation[:, 0], self.rotation[:, 1]
        row[9:12] = self.half_extents
        return BOX, row

    def closest(self, point: np.ndarray) -> SpatialSurfacePoint:
        """Outside: the nearest point of a face, an edge or a corner; inside: of a face."""
        return _closest_of(self, point)


@numba.njit(cache=True, nogil=True)
def _box_closest(a, x, y, z):
    """:func:`closest_point` of a :class:`Box` row (centre, x and y axes, half extents)."""
    ux, uy, uz, vx, vy, vz = a[3], a[4], a[5], a[6], a[7], a[8]
    wx, wy, wz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx  # z = x cross y
    ox, oy, oz = x - a[0], y - a[1], z - a[2]
    local = (ox * ux + oy * uy + oz * uz, ox * vx + oy * vy + oz * vz, ox * wx + oy * wy + oz * wz)
    half = (a[9], a[10], a[11])
    clamped = [min(max(local[i], -half[i]), half[i]) for i in range(3)]
    gap = [local[i] - clamped[i] for i in range(3)]
    outside = math.sqrt(gap[0] * gap[0] + gap[1] * gap[1] + gap[2] * gap[2])
    if outside > 0.0:  # a face, an edge or a corner: the normal points at the query
        distance = outside
        n = [gap[i] / outside for i in range(3)]
        p = clamped
    else:  # inside: the face with the least depth
        depth = [local[i] - half[i] if local[i] >= 0.0 else -local[i] - half[i] for i in range(3)]
        i = 0
        if depth[1] > depth[i]:
            i = 1
        if depth[2] > depth[i]:
            i = 2
        distance = depth[i]
        sign = 1.0 if local[i] >= 0.0 else -1.0
        n = [0.0, 0.0, 0.0]
        n[i] = sign
        p = [local[0], local[1], local[2]]
        p[i] = sign * half[i]
    px = a[0] + p[0] * ux + p[1] * vx + p[2] * wx
    py = a[1] + p[0] * uy + p[1] * vy + p[2] * wy
    pz = a[2] + p[0] * uz + p[1] * vz + p[2] * wz
    nx = n[0] * ux + n[1] * vx + n[2] * wx
    ny = n[0] * uy + n[1] * vy + n[2] * wy
    nz = n[0] * uz + n[1] * vz + n[2] * wz
    return distance, px, py, pz, nx, ny, nz


@numba.njit(cache=True, nogil=True)
def closest_point(kind, parameters, x, y, z):
    """Return ``(distance, px, py, pz, nx, ny, nz)`` of one obstacle's row (world, m)."""
    a = parameters
    if kind == PLANE:
        nx, ny, nz = a[3], a[4], a[5]
        d = nx * (x - a[0]) + ny * (y - a[1]) + nz * (z - a[2])
        return d, x - d * nx, y - d * ny, z - d * nz, nx, ny, nz
    if kind == SPHERE:
        ox, oy, oz = x - a[0], y - a[1], z - a[2]
        norm = math.sqrt(ox * ox + oy * oy + oz * oz)
        if norm > 1e-12:
            nx, ny, nz = ox / norm, oy / norm, oz / norm
        else:
            nx, ny, nz = 0.0, 0.0, 1.0
        r = a[3]
        return norm - r, a[0] + r * nx, a[1] + r * ny, a[2] + r * nz, nx, ny, nz
    if kind == BOX:
        return _box_closest(a, x, y, z)
    # cylinder: axial coordinate t, radial offset (ux, uy, uz) of length rho
    ax, ay, az, radius, half = a[3], a[4], a[5], a[6], a[7]
    ox, oy, oz = x - a[0], y - a[1], z - a[2]
    t = ox * ax + oy * ay + oz * az
    ux, uy, uz = ox - t * ax, oy - t * ay, oz - t * az
    rho = math.sqrt(ux * ux + uy * uy + uz * uz)
    if rho > 1e-12:
        ex, ey, ez = ux / rho, uy / rho, uz / rho
    else:
        ex, ey, ez = a[8], a[9], a[10]
    side = rho - radius  # > 0 outside the side surface
    cap = abs(t) - half  # > 0 beyond a cap
    sign = 1.0 if t >= 0.0 else -1.0
    # the side's nearest point: same axial coordinate, at the radius
    sx, sy, sz = (
        a[0] + t * ax + radius * ex,
        a[1] + t * ay + radius * ey,
        a[2] + t * az + radius * ez,
    )
    if side <= 0.0 and cap <= 0.0:  # inside: the nearer of the side and the caps
        if side >= cap:
            return side, sx, sy, sz, ex, ey, ez
        cx, cy, cz = a[0] + sign * half * ax, a[1] + sign * half * ay, a[2] + sign * half * az
        return cap, cx + ux, cy + uy, cz + uz, sign * ax, sign * ay, sign * az
    if cap <= 0.0:  # beside the side surface
        return side, sx, sy, sz, ex, ey, ez
    cx, cy, cz = a[0] + sign * half * ax, a[1] + sign * half * ay, a[2] + sign * half * az
    if side <= 0.0:  # above a cap
        return cap, cx + ux, cy + uy, cz + uz, sign * ax, sign * ay, sign * az
    # beyond the rim: the nearest point is on the cap's circle
    px, py, pz = cx + radius * ex, cy + radius * ey, cz + radius * ez
    dx, dy, dz = x - px, y - py, z - pz
    distance = math.sqrt(dx * dx + dy * dy + dz * dz)
    return distance, px, py, pz, dx / distance, dy / distance, dz / distance


@dataclass(frozen=True)
class SpatialEnvironment:
    """The obstacles of a scene in space. Only the simulator holds one.

    Args:
        obstacles: The solid obstacles (:class:`Plane`, :class:`Sphere`, :class:`Cylinder`,
            :class:`Box`).

    Raises:
        ConfigurationError: An obstacle of another type.
    """

    obstacles: tuple[SpatialObstacle, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "obstacles", tuple(self.obstacles))
        for obstacle in self.obstacles:
            if not isinstance(obstacle, Plane | Sphere | Cylinder | Box):
                raise ConfigurationError(
                    "obstacles", type(obstacle).__name__, "must be Plane, Sphere, Cylinder or Box"
                )

    def encode(self) -> tuple[np.ndarray, np.ndarray]:
        """Return ``(kinds (m,), parameters (m, PARAMETERS))`` for the compiled kernel."""
        rows = [obstacle.encode() for obstacle in self.obstacles]
        kinds = np.array([kind for kind, _ in rows], dtype=np.int64)
        parameters = np.array([row for _, row in rows], dtype=float).reshape(len(rows), PARAMETERS)
        return kinds, parameters

    def closest(self, point: np.ndarray) -> SpatialSurfacePoint | None:
        """Return the nearest boundary point over all obstacles, or None if there are none."""
        candidates = [obstacle.closest(point) for obstacle in self.obstacles]
        return min(candidates, key=lambda c: c.distance, default=None)
