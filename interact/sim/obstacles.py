"""Obstacles in the arm's plane, known only to the simulator.

Every obstacle is a solid region of the paper's vertical plane ``(x, y)`` (world x and
world z). Its one job is exact geometry: for a query point, the signed distance to the
boundary (negative inside), the closest boundary point and the outward unit normal
there. The tip wheel is a circle, so contact needs nothing else.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from interact.errors import ConfigurationError, check_positive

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


class Obstacle(Protocol):
    """A solid region of the plane with exact signed distance."""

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
        distance = float(self.normal @ (point - self.point))
        return SurfacePoint(distance, point - distance * self.normal, self.normal)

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
        offset = point - self.center
        norm = float(np.hypot(offset[0], offset[1]))
        normal = offset / norm if norm > 1e-12 else np.array([0.0, 1.0])
        return SurfacePoint(norm - self.radius, self.center + self.radius * normal, normal)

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
    _low: np.ndarray = field(init=False, repr=False)
    _high: np.ndarray = field(init=False, repr=False)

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
        object.__setattr__(self, "_low", vertices.min(axis=0))
        object.__setattr__(self, "_high", vertices.max(axis=0))

    def farther_than(self, point: np.ndarray, distance: float) -> bool:
        """Return True if ``point`` is more than ``distance`` (m) outside the bounding box."""
        gap_x = max(self._low[0] - point[0], point[0] - self._high[0], 0.0)
        gap_y = max(self._low[1] - point[1], point[1] - self._high[1], 0.0)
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


@dataclass(frozen=True)
class Environment:
    """The obstacles of a scene. Only the simulator holds one.

    Args:
        obstacles: The solid obstacles.
    """

    obstacles: tuple[Obstacle, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "obstacles", tuple(self.obstacles))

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
