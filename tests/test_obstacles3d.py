"""Obstacles in space: signed distance, closest point and normal against closed forms."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from interact.errors import ConfigurationError
from interact.sim.obstacles3d import Box, Cylinder, Plane, SpatialEnvironment, Sphere

RNG = np.random.default_rng(3)
POINTS = RNG.uniform(-1.0, 1.0, size=(200, 3))


def _check_consistent(obstacle, point):
    """The closest point lies at |distance| from the query, along the normal."""
    surface = obstacle.closest(point)
    assert np.linalg.norm(surface.normal) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(point, surface.point + surface.distance * surface.normal, atol=1e-12)
    return surface


def test_a_plane_gives_the_signed_distance_along_its_normal():
    normal = np.array([1.0, 2.0, 2.0]) / 3.0
    plane = Plane([0.1, 0.2, 0.3], [1.0, 2.0, 2.0])
    for point in POINTS:
        surface = _check_consistent(plane, point)
        assert surface.distance == pytest.approx(normal @ (point - [0.1, 0.2, 0.3]), abs=1e-12)
        np.testing.assert_allclose(surface.normal, normal, atol=1e-15)


def test_a_sphere_gives_the_radial_distance_and_normal():
    center = np.array([0.2, -0.1, 0.05])
    sphere = Sphere(center, 0.4)
    for point in POINTS:
        surface = _check_consistent(sphere, point)
        offset = point - center
        assert surface.distance == pytest.approx(np.linalg.norm(offset) - 0.4, abs=1e-12)
        np.testing.assert_allclose(surface.normal, offset / np.linalg.norm(offset), atol=1e-12)
        assert np.linalg.norm(surface.point - center) == pytest.approx(0.4, abs=1e-12)
    np.testing.assert_allclose(sphere.closest(center).normal, [0.0, 0.0, 1.0])


def _cylinder_reference(point, center, axis, radius, half):
    """The exact distance of a capped cylinder, written in its axis frame."""
    t = float(axis @ (point - center))
    rho = float(np.linalg.norm(point - center - t * axis))
    side, cap = rho - radius, abs(t) - half
    if side <= 0.0 and cap <= 0.0:
        return max(side, cap)
    return math.hypot(max(side, 0.0), max(cap, 0.0))


@pytest.mark.parametrize("length", [0.8, math.inf])
def test_a_cylinder_matches_its_closed_form_inside_beside_above_and_beyond_the_rim(length):
    center, axis = np.array([0.1, 0.0, -0.1]), np.array([0.0, 0.6, 0.8])
    cylinder = Cylinder(center, [0.0, 3.0, 4.0], 0.3, length)
    regions = set()
    for point in np.vstack([POINTS * 1.5, POINTS * 0.3]):
        surface = _check_consistent(cylinder, point)
        reference = _cylinder_reference(point, center, axis, 0.3, length / 2)
        assert surface.distance == pytest.approx(reference, abs=1e-12)
        t = axis @ (surface.point - center)
        rho = np.linalg.norm(surface.point - center - t * axis)
        on_side = abs(rho - 0.3) < 1e-12 and abs(t) <= length / 2 + 1e-12
        on_cap = abs(abs(t) - length / 2) < 1e-12 and rho <= 0.3 + 1e-12
        assert on_side or on_cap
        regions.add((surface.distance < 0, on_side, on_cap))
    assert len(regions) == (5 if math.isfinite(length) else 2)  # every case was visited


def _box_reference(local, half):
    """The exact signed distance of a box in its own axes (the usual closed form)."""
    q = np.abs(local) - half
    return float(np.linalg.norm(np.maximum(q, 0.0)) + min(np.max(q), 0.0))


def test_a_turned_box_matches_its_closed_form_on_faces_edges_and_corners():
    rotation = Rotation.from_rotvec([0.3, -0.5, 0.8]).as_matrix()
    center, half = np.array([0.1, -0.2, 0.05]), np.array([0.3, 0.2, 0.4])
    box = Box(center, half, rotation)
    features = set()
    for point in np.vstack([POINTS * 1.5, POINTS * 0.3]):
        surface = _check_consistent(box, point)
        local = rotation.T @ (point - center)
        assert surface.distance == pytest.approx(_box_reference(local, half), abs=1e-12)
        on_bound = np.isclose(np.abs(rotation.T @ (surface.point - center)), half, atol=1e-12)
        assert on_bound.any()  # the closest point is on the surface
        features.add((surface.distance < 0, int(on_bound.sum())))
    # inside; outside nearest a face, an edge and a corner
    assert {(True, 1), (False, 1), (False, 2), (False, 3)} <= features


def test_over_a_box_edge_the_normal_turns_with_the_query_point():
    # a ridge: the edge along y at the top of a box turned 45 deg about y
    c = math.sqrt(0.5)
    roof = Box([0.0, 0.0, 0.0], [0.1, 0.5, 0.1], [[c, 0.0, c], [0.0, 1.0, 0.0], [-c, 0.0, c]])
    ridge = np.array([0.0, 0.0, 0.1 * math.sqrt(2.0)])
    for angle in np.linspace(-math.pi / 4, math.pi / 4, 9):
        direction = np.array([math.sin(angle), 0.0, math.cos(angle)])
        surface = roof.closest(ridge + 0.01 * direction)
        np.testing.assert_allclose(surface.point, ridge, atol=1e-12)
        np.testing.assert_allclose(surface.normal, direction, atol=1e-12)


def test_a_point_on_the_axis_gets_a_normal_across_the_axis():
    cylinder = Cylinder([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.2)
    surface = cylinder.closest(np.array([0.0, 0.0, 0.5]))
    assert surface.distance == pytest.approx(-0.2)
    assert surface.normal @ [0.0, 0.0, 1.0] == pytest.approx(0.0)


def test_the_environment_returns_the_nearest_obstacle():
    floor = Plane([0.0, 0.0, 0.0], [0.0, 0.0, 1.0])
    ball = Sphere([0.0, 0.0, 0.5], 0.1)
    environment = SpatialEnvironment([floor, ball])
    near_ball = environment.closest(np.array([0.0, 0.0, 0.35]))
    assert near_ball is not None and near_ball.distance == pytest.approx(0.05)
    near_floor = environment.closest(np.array([0.3, 0.0, 0.1]))
    assert near_floor is not None and near_floor.distance == pytest.approx(0.1)
    assert SpatialEnvironment().closest(np.zeros(3)) is None


@pytest.mark.parametrize(
    "build, name",
    [
        (lambda: Plane([0.0, 0.0, 0.0], [0.0, 0.0, 0.0]), "normal"),
        (lambda: Plane([0.0, 0.0], [0.0, 0.0, 1.0]), "point"),
        (lambda: Sphere([0.0, 0.0, 0.0], -1.0), "radius"),
        (lambda: Cylinder([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.1, 0.0), "length"),
        (lambda: SpatialEnvironment(["a wall"]), "obstacles"),
        (lambda: Box([0.0, 0.0, 0.0], [0.1, 0.0, 0.1]), "half_extents"),
        (lambda: Box([0.0, 0.0, 0.0], [0.1, 0.1, 0.1], np.diag([1.0, 1.0, -1.0])), "rotation"),
    ],
)
def test_bad_obstacles_are_refused_by_name(build, name):
    with pytest.raises(ConfigurationError, match=name):
        build()
