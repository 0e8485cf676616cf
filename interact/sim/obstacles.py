"""Obstacles in the arm's plane, known only to the simulator.

Every obstacle is a solid region of the paper's vertical plane ``(x, y)`` (world x and
world z). Its one job is exact geometry: for a query point, the signed distance to the
boundary (negative inside), the closest boundary point and the outward unit normal
there. The tip wheel is a circle, so contact needs nothing else.

Each shipped obstacle answers twice: :meth:`closest` with a :class:`SurfacePoint` of
arrays (the API), and ``closest_xy(x, y)`` with a tuple of floats
``(distance, px, py, nx, ny)``, what the simulator's physics step calls every 0.1 ms
(no array is made). Both compute the same numbers.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from interact.errors import ConfigurationError, check_positive

# Polygons with up to this many edges are searched in plain floats (closest_xy).
_SCALAR_EDGES = 16

__all__ = [
    "Disk",
    "Environment",
    "HalfPlane",
    "Obstacle",
    "Polygon",
    "SurfacePoint",
]


@dataclass(frozen=True)
class SurfacePoint:
    """The nearest boundary point of an obstacle to a query point.

    Attributes:
        distance: Signed distance from the query point to the boundary (m), < 0 inside.
        point: The closest boundary point ``[x, y]`` (m).
        normal: The outward unit normal there ``[nx, ny]``.
    """

    distance: float
    point: np.ndarray
    normal: np.ndarray


# (distance, closest x, closest y, normal x, normal y): closest_xy's answer.
SurfaceTuple = tuple[float, float, float, float, float]


class Obstacle(Protocol):
    """A solid region of the plane with exact signed distance.

    An obstacle may also offer ``closest_xy(x, y) -> SurfaceTuple``, the same answer
    as floats; :class:`Environment` falls back to :meth:`closest` when it does not.
    """

    def closest(self, point: np.ndarray) -> SurfacePoint:
        """Return the boundary point nearest to ``point`` ``[x, y]`` (m)."""
        ...

    def outline(self) -> np.ndarray:
        """Return a closed polyline ``(K, 2)`` of the boundary, for plots and viewers (m)."""
        ...


def _unit(vector: Sequence[float] | np.ndarray, name: str) -> np.ndarray:
    array = np.asarray(vector, dtype=float)
    norm = float(np.linalg.norm(array))
    if array.shape != (2,) or not norm > 0.0:
        raise ConfigurationError(name, vector, "must be a non-zero 2-vector")
    return array / norm


@dataclass(frozen=True)
class HalfPlane:
    """The solid half-plane ``{p : n . (p - point) <= 0}``: an infinite flat surface.

    Args:
        point: A point of the surface ``[x, y]`` (m).
        normal: The outward normal (normalised on construction).
    """

    point: np.ndarray
    normal: np.ndarray
    extent: float = 3.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "point", np.asarray(self.point, dtype=float).reshape(2))
        object.__setattr__(self, "normal", _unit(self.normal, "normal"))

    def closest(self, point: np.ndarray) -> SurfacePoint:
        """Signed distance is ``n . (p - point)``; the normal is constant."""
        distance, px, py, nx, ny = self.closest_xy(float(point[0]), float(point[1]))
        return SurfacePoint(distance, np.array([px, py]), np.array([nx, ny]))

    def closest_xy(self, x: float, y: float) -> SurfaceTuple:
        """:meth:`closest` as floats ``(distance, px, py, nx, ny)``."""
        nx, ny = float(self.normal[0]), float(self.normal[1])
        distance = nx * (x - float(self.point[0])) + ny * (y - float(self.point[1]))
        return distance, x - distance * nx, y - distance * ny, nx, ny

    def outline(self) -> np.ndarray:
        """Return a long rectangle standing for the half-plane (``extent`` m each way)."""
        tangent = np.array([-self.normal[1], self.normal[0]])
        a = self.point + self.extent * tangent
        b = self.point - self.extent * tangent
        depth = 0.2 * self.normal
        return np.array([a, b, b - depth, a - depth, a])


@dataclass(frozen=True)
class Disk:
    """A solid disk (a cylinder seen in the plane): a non-planar, curved obstacle.

    Args:
        center: ``[x, y]`` (m).
        radius: (m), > 0.
    """

    center: np.ndarray
    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", np.asarray(self.center, dtype=float).reshape(2))
        check_positive("radius", self.radius)

    def closest(self, point: np.ndarray) -> SurfacePoint:
        """Distance ``|p - c| - r`` along the radial direction."""
        distance, px, py, nx, ny = self.closest_xy(float(point[0]), float(point[1]))
        return SurfacePoint(distance, np.array([px, py]), np.array([nx, ny]))

    def closest_xy(self, x: float, y: float) -> SurfaceTuple:
        """:meth:`closest` as floats ``(distance, px, py, nx, ny)``."""
        cx, cy = float(self.center[0]), float(self.center[1])
        ox, oy = x - cx, y - cy
        norm = math.hypot(ox, oy)
        nx, ny = (ox / norm, oy / norm) if norm > 1e-12 else (0.0, 1.0)
        return norm - self.radius, cx + self.radius * nx, cy + self.radius * ny, nx, ny

    def outline(self) -> np.ndarray:
        """Return the circle sampled at 181 points."""
        angles = np.linspace(0.0, 2.0 * np.pi, 181)
        return self.center + self.radius * np.column_stack([np.cos(angles), np.sin(angles)])


@dataclass(frozen=True)
class Polygon:
    """A solid simple polygon: flat faces, corners, and sampled curved profiles.

    Distances are exact for the polygon (closest point over all edges, sign from the
    even-odd rule). A curved surface becomes a polygon with many short edges
    (:meth:`from_profile`); the normal then turns in small steps, as on a machined part.

    Args:
        vertices: ``(K, 2)`` vertices in order (either winding), K >= 3 (m).
    """

    vertices: np.ndarray
    _starts: np.ndarray = field(init=False, repr=False)
    _edges: np.ndarray = field(init=False, repr=False)
    _lengths2: np.ndarray = field(init=False, repr=False)
    _edge_floats: tuple = field(init=False, repr=False)
    _box: tuple = field(init=False, repr=False)

    def __post_init__(self) -> None:
        vertices = np.asarray(self.vertices, dtype=float)
        if vertices.ndim != 2 or vertices.shape[1] != 2 or len(vertices) < 3:
            raise ConfigurationError("vertices", vertices.shape, "must be (K, 2) with K >= 3")
        if np.allclose(vertices[0], vertices[-1]):
            vertices = vertices[:-1]
        object.__setattr__(self, "vertices", vertices)
        edges = np.roll(vertices, -1, axis=0) - vertices
        lengths2 = np.einsum("ij,ij->i", edges, edges)
        if np.any(lengths2 <= 0.0):
            raise ConfigurationError("vertices", "repeated vertex", "consecutive vertices differ")
        object.__setattr__(self, "_starts", vertices)
        object.__setattr__(self, "_edges", edges)
        object.__setattr__(self, "_lengths2", lengths2)
        floats = tuple(
            ((float(a[0]), float(a[1])), (float(e[0]), float(e[1])), float(d))
            for a, e, d in zip(vertices, edges, lengths2, strict=True)
        )
        object.__setattr__(self, "_edge_floats", floats)
        low, high = vertices.min(axis=0), vertices.max(axis=0)
        box = ((float(low[0]), float(low[1])), (float(high[0]), float(high[1])))
        object.__setattr__(self, "_box", box)

    def farther_than(self, point: np.ndarray, distance: float) -> bool:
        """Return True if ``point`` is more than ``distance`` (m) outside the bounding box."""
        return self.farther_than_xy(float(point[0]), float(point[1]), distance)

    def farther_than_xy(self, x: float, y: float, distance: float) -> bool:
        """:meth:`farther_than` for a point given as floats."""
        (low_x, low_y), (high_x, high_y) = self._box
        gap_x = max(low_x - x, x - high_x, 0.0)
        gap_y = max(low_y - y, y - high_y, 0.0)
        return gap_x * gap_x + gap_y * gap_y > distance * distance

    @classmethod
    def box(cls, center: Sequence[float], width: float, height: float, angle: float = 0.0):
        """Return a rectangle of ``width`` x ``height`` (m) turned by ``angle`` (rad, about +z)."""
        check_positive("width", width)
        check_positive("height", height)
        half = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * [width / 2, height / 2]
        c, s = np.cos(angle), np.sin(angle)
        return cls(half @ np.array([[c, s], [-s, c]]) + np.asarray(center, dtype=float))

    @classmethod
    def from_profile(
        cls,
        profile: Callable[[np.ndarray], np.ndarray],
        x_range: tuple[float, float],
        depth: float = 0.3,
        samples: int = 400,
    ) -> Polygon:
        """Return the solid under the curve ``y = profile(x)`` for ``x`` in ``x_range``.

        Args:
            profile: Vectorised height function (m -> m).
            x_range: ``(x_min, x_max)`` of the surface (m).
            depth: How far below the lowest surface point the solid extends (m).
            samples: Number of surface vertices.
        """
        x_min, x_max = x_range
        if not x_max > x_min:
            raise ConfigurationError("x_range", x_range, "needs x_max > x_min")
        xs = np.linspace(x_min, x_max, int(samples))
        ys = np.asarray(profile(xs), dtype=float)
        bottom = float(np.min(ys)) - check_positive("depth", depth)
        surface = np.column_stack([xs, ys])
        return cls(np.vstack([[[x_min, bottom]], surface, [[x_max, bottom]]]))

    def closest_xy(self, x: float, y: float) -> SurfaceTuple:
        """:meth:`closest` as floats ``(distance, px, py, nx, ny)``.

        A loop over the edges in plain floats for a few edges (a box: faster than the
        arrays), the vectorised :meth:`closest` for a sampled profile.
        """
        if len(self._starts) > _SCALAR_EDGES:
            surface = self.closest(np.array([x, y]))
            return (
                surface.distance,
                float(surface.point[0]),
                float(surface.point[1]),
                float(surface.normal[0]),
                float(surface.normal[1]),
            )
        best = math.inf
        best_k, best_px, best_py = 0, 0.0, 0.0
        crossings = 0
        for k, ((ax, ay), (ex, ey), length2) in enumerate(self._edge_floats):
            t = ((x - ax) * ex + (y - ay) * ey) / length2
            t = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
            px, py = ax + t * ex, ay + t * ey
            dx, dy = x - px, y - py
            d2 = dx * dx + dy * dy
            if d2 < best:
                best, best_k, best_px, best_py = d2, k, px, py
            if (ay > y) != (ay + ey > y) and x < ax + (y - ay) * ex / ey:
                crossings += 1
        inside = crossings % 2 == 1
        distance = math.sqrt(best)
        if distance > 1e-12:
            nx, ny = (x - best_px) / distance, (y - best_py) / distance
            if inside:
                nx, ny = -nx, -ny
        else:
            (_, _), (ex, ey), length2 = self._edge_floats[best_k]
            root = math.sqrt(length2)
            nx, ny = ey / root, -ex / root
            if self._signed_area() < 0.0:
                nx, ny = -nx, -ny
        return (-distance if inside else distance), best_px, best_py, nx, ny

    def closest(self, point: np.ndarray) -> SurfacePoint:
        """Closest point over all edges; inside by the even-odd crossing rule."""
        rel = point - self._starts
        t = np.clip(np.einsum("ij,ij->i", rel, self._edges) / self._lengths2, 0.0, 1.0)
        nearest = self._starts + t[:, None] * self._edges
        diff = point - nearest
        d2 = np.einsum("ij,ij->i", diff, diff)
        k = int(np.argmin(d2))
        distance = float(np.sqrt(d2[k]))
        inside = self._contains(point)
        if distance > 1e-12:
            normal = diff[k] / distance
            if inside:
                normal = -normal
        else:
            edge = self._edges[k]
            normal = np.array([edge[1], -edge[0]]) / np.sqrt(self._lengths2[k])
            if self._signed_area() < 0.0:
                normal = -normal
        return SurfacePoint(-distance if inside else distance, nearest[k].copy(), normal)

    def _contains(self, point: np.ndarray) -> bool:
        a = self._starts
        b = a + self._edges
        crosses = (a[:, 1] > point[1]) != (b[:, 1] > point[1])
        with np.errstate(divide="ignore", invalid="ignore"):
            x_cross = a[:, 0] + (point[1] - a[:, 1]) * self._edges[:, 0] / self._edges[:, 1]
        return bool(np.count_nonzero(crosses & (point[0] < x_cross)) % 2)

    def _signed_area(self) -> float:
        x, y = self._starts[:, 0], self._starts[:, 1]
        return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))

    def outline(self) -> np.ndarray:
        """Return the closed vertex loop."""
        return np.vstack([self.vertices, self.vertices[:1]])


_Prefilter = Callable[[float, float, float], bool]
_FloatQuery = tuple[_Prefilter | None, Callable[[float, float], SurfaceTuple]]


def _float_query(obstacle: Obstacle) -> _FloatQuery:
    """Return the (prefilter, closest_xy) pair of an obstacle, adapting one without them."""
    prefilter = getattr(obstacle, "farther_than_xy", None)
    closest_xy = getattr(obstacle, "closest_xy", None)
    if closest_xy is None:

        def closest_xy(x: float, y: float) -> SurfaceTuple:
            surface = obstacle.closest(np.array([x, y]))
            return (
                float(surface.distance),
                float(surface.point[0]),
                float(surface.point[1]),
                float(surface.normal[0]),
                float(surface.normal[1]),
            )

        farther_than = getattr(obstacle, "farther_than", None)
        if farther_than is not None:

            def prefilter(x: float, y: float, within: float) -> bool:
                return bool(farther_than(np.array([x, y]), within))

    return prefilter, closest_xy


@dataclass(frozen=True)
class Environment:
    """The obstacles of a scene. Only the simulator holds one.

    Args:
        obstacles: The solid obstacles.
    """

    obstacles: tuple[Obstacle, ...] = ()
    _queries: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "obstacles", tuple(self.obstacles))
        object.__setattr__(self, "_queries", tuple(_float_query(o) for o in self.obstacles))

    def closest(self, point: np.ndarray, within: float = np.inf) -> SurfacePoint | None:
        """Return the nearest boundary point over all obstacles, or None if there are none.

        Args:
            point: ``[x, y]`` (m).
            within: Obstacles whose bounding box is farther than this (m) are skipped
                (a cheap test before the exact distance).
        """
        best: SurfacePoint | None = None
        for obstacle in self.obstacles:
            farther_than = getattr(obstacle, "farther_than", None)
            if farther_than is not None and farther_than(point, within):
                continue
            candidate = obstacle.closest(point)
            if best is None or candidate.distance < best.distance:
                best = candidate
        return best

    def closest_xy(self, x: float, y: float, within: float = math.inf) -> SurfaceTuple | None:
        """:meth:`closest` as floats ``(distance, px, py, nx, ny)``, or None."""
        best: SurfaceTuple | None = None
        for prefilter, closest in self._queries:
            if prefilter is not None and prefilter(x, y, within):
                continue
            candidate = closest(x, y)
            if best is None or candidate[0] < best[0]:
                best = candidate
        return best
