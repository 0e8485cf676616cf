"""Seed 004 eq 8-9 in space: contact force, point and normal on a ball tip and a wheel."""

import math

import numpy as np
import pinocchio as pin
import pytest

from interact.errors import ConfigurationError
from interact.estimation import (
    BallTip,
    Wheel,
    contact_from_wrench,
    spatial_contact_from_wrench,
)
from interact.estimation.spatial_contact import _cross, _norm


def unit(rng, size=3):
    vector = rng.normal(size=size)
    return vector / np.linalg.norm(vector)


def random_pose(rng):
    return pin.SE3(pin.exp3(rng.normal(size=3)), rng.normal(size=3))


def push_in_cone(rng, normal, magnitude, half_angle):
    """A force on the tool within the friction cone of half angle ``half_angle`` about -n."""
    tangent = np.cross(normal, unit(rng))
    tangent /= np.linalg.norm(tangent)
    angle = rng.uniform(0.0, half_angle)
    return -magnitude * (math.cos(angle) * normal + math.sin(angle) * tangent)


def sensor_wrench(sensor_pose, point_world, force_world):
    """The wrench at the sensor, in its frame, of a point force: Pinocchio's SE3 action."""
    at_contact = pin.SE3(np.eye(3), point_world).act(pin.Force(force_world, np.zeros(3)))
    return sensor_pose.actInv(at_contact).vector


def random_ball(rng):
    return BallTip(rng.uniform(-0.3, 0.3, 3), rng.uniform(0.005, 0.1))


def random_wheel(rng):
    return Wheel(rng.uniform(-0.3, 0.3, 3), rng.normal(size=3), rng.uniform(0.01, 0.2), 0.02)


def surface_point(rng, tool):
    """A random point on the tool's contact surface and the outward normal there."""
    if isinstance(tool, BallTip):
        normal = unit(rng)
        return tool.centre + tool.radius * normal, normal
    normal = np.cross(tool.axis, unit(rng))
    normal /= np.linalg.norm(normal)
    offset = rng.uniform(-tool.half_width, tool.half_width)
    return tool.centre + tool.radius * normal + offset * tool.axis, normal


@pytest.mark.parametrize("make_tool", [random_ball, random_wheel], ids=["ball", "wheel"])
def test_point_force_and_normal_are_recovered_exactly_for_any_pose(rng, make_tool):
    for _ in range(500):
        tool, pose = make_tool(rng), random_pose(rng)
        point, normal = surface_point(rng, tool)
        magnitude = rng.uniform(0.1, 100.0)
        force = push_in_cone(rng, normal, magnitude, math.radians(80.0))
        force_world, point_world = pose.rotation @ force, pose.act(point)
        estimate = spatial_contact_from_wrench(sensor_wrench(pose, point_world, force_world), tool)
        assert estimate.status == "contact" and estimate.in_contact
        assert np.allclose(estimate.point, point, rtol=0, atol=1e-9)
        assert np.allclose(estimate.normal, normal, rtol=0, atol=1e-9)  # not -f / |f|
        assert np.allclose(estimate.force, force, rtol=1e-12, atol=1e-12)
        assert estimate.magnitude == pytest.approx(magnitude, rel=1e-12)
        assert estimate.normal_force == pytest.approx(-force @ normal, rel=1e-9)
        assert estimate.unexplained_torque < 1e-9 * magnitude
        assert np.allclose(estimate.world_point(pose), point_world, rtol=0, atol=1e-9)
        assert np.allclose(estimate.world_normal(pose), pose.rotation @ normal, atol=1e-9)
        assert np.allclose(estimate.world_force(pose), force_world, rtol=1e-12, atol=1e-12)


def test_a_pure_normal_push_is_minus_r_times_the_normal(rng):
    tool = random_ball(rng)
    point, normal = surface_point(rng, tool)
    estimate = spatial_contact_from_wrench(
        np.concatenate([-7.0 * normal, np.cross(point, -7.0 * normal)]), tool
    )
    assert np.allclose(estimate.force, -estimate.magnitude * estimate.normal)
    assert estimate.normal_force == pytest.approx(7.0)


def test_a_pull_is_read_as_a_push_where_its_line_enters_the_ball():
    tool = BallTip([0.0, 0.1, 0.0], 0.02)
    pull = np.array([0.0, 5.0, 0.0])  # outwards at the top of the ball, [0, 0.12, 0]
    wrench = np.concatenate([pull, np.cross([0.0, 0.12, 0.0], pull)])
    estimate = spatial_contact_from_wrench(wrench, tool)
    assert np.allclose(estimate.point, [0.0, 0.08, 0.0])  # the bottom, where +f enters
    assert estimate.normal_force == pytest.approx(5.0)


def test_a_planar_frictionless_wheel_reduces_to_equations_8_and_9(rng):
    # The SMART3-S2's sensor frame: y_s along the tool, the wheel at d on it, axis z_s.
    for _ in range(500):
        d, radius = rng.uniform(0.02, 0.5), rng.uniform(0.005, 0.05)
        wheel = Wheel([0.0, d, 0.0], [0.0, 0.0, 1.0], radius)
        direction = rng.uniform(-math.pi, math.pi)  # eq 7's phi'
        normal = np.array([math.sin(direction), math.cos(direction), 0.0])
        force = -rng.uniform(0.1, 100.0) * normal
        torque = np.cross(wheel.centre + radius * normal, force)
        spatial = spatial_contact_from_wrench(np.concatenate([force, torque]), wheel)
        planar = contact_from_wrench(force[:2], torque[2], d)
        assert spatial.status == "contact"
        assert spatial.magnitude == pytest.approx(planar.magnitude, rel=1e-9)
        spatial_direction = math.atan2(spatial.normal[0], spatial.normal[1])
        assert math.remainder(spatial_direction - planar.direction, 2 * math.pi) == pytest.approx(
            0.0, abs=1e-9
        )


def test_a_line_missing_the_ball_is_flagged_with_the_nearest_surface_point():
    tool = BallTip([0.0, 0.0, 0.0], 0.02)
    force = np.array([0.0, 0.0, -3.0])  # its line runs along z at x = 0.05
    wrench = np.concatenate([force, np.cross([0.05, 0.0, 0.0], force)])
    estimate = spatial_contact_from_wrench(wrench, tool)
    assert estimate.status == "missed" and estimate.in_contact
    assert np.allclose(estimate.point, [0.02, 0.0, 0.0])
    assert np.allclose(estimate.normal, [1.0, 0.0, 0.0])
    assert estimate.unexplained_torque == pytest.approx(0.03 * 3.0)


def test_a_line_missing_the_wheel_rim_is_flagged_with_a_rim_point():
    wheel = Wheel([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.05, half_width=0.01)
    force = np.array([-2.0, 0.0, 0.0])  # enters the cylinder at z = 0.03, beyond the rim
    estimate = spatial_contact_from_wrench(
        np.concatenate([force, np.cross([0.05, 0.0, 0.03], force)]), wheel
    )
    assert estimate.status == "missed"
    assert np.allclose(estimate.point, [0.05, 0.0, 0.01])
    assert np.allclose(estimate.normal, [1.0, 0.0, 0.0])
    axial = np.array([0.0, 0.0, 2.0])  # along the axis: no point of the rim is defined
    for offset in ([0.03, 0.0, 0.0], [0.0, 0.0, 0.0]):
        estimate = spatial_contact_from_wrench(
            np.concatenate([axial, np.cross(offset, axial)]), wheel
        )
        assert estimate.status == "missed"
        assert np.linalg.norm(estimate.point[:2]) == pytest.approx(0.05)
        assert np.all(np.isfinite(estimate.point)) and np.all(np.isfinite(estimate.normal))


def test_a_force_below_the_threshold_is_no_contact():
    tool = BallTip([0.0, 0.1, 0.0], 0.02)
    for wrench in (np.zeros(6), np.array([1e-4, 0.0, 0.0, 0.0, 0.0, 1e-5])):
        estimate = spatial_contact_from_wrench(wrench, tool, min_force=1e-3)
        assert estimate.status == "none" and not estimate.in_contact
        assert np.array_equal(estimate.normal, np.zeros(3))
        assert np.array_equal(estimate.point, tool.centre)
        assert estimate.normal_force == 0.0


@pytest.mark.parametrize(
    "wrench", [np.zeros(5), np.zeros((2, 6)), [0, 0, np.nan, 0, 0, 0], [np.inf, 0, 0, 0, 0, 0]]
)
def test_a_bad_wrench_is_refused_by_name(wrench):
    with pytest.raises(ConfigurationError, match="wrench_in_sensor"):
        spatial_contact_from_wrench(wrench, BallTip([0.0, 0.1, 0.0], 0.02))


def test_bad_tools_and_thresholds_are_refused_by_name():
    with pytest.raises(ConfigurationError, match="radius"):
        BallTip([0.0, 0.0, 0.0], -0.01)
    with pytest.raises(ConfigurationError, match="centre"):
        BallTip([0.0, np.nan, 0.0], 0.01)
    with pytest.raises(ConfigurationError, match="centre"):
        Wheel([0.0, 0.0], [0.0, 0.0, 1.0], 0.05)
    with pytest.raises(ConfigurationError, match="axis"):
        Wheel([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], 0.05)
    with pytest.raises(ConfigurationError, match="half_width"):
        Wheel([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.05, half_width=-0.01)
    with pytest.raises(ConfigurationError, match="min_force"):
        spatial_contact_from_wrench(np.ones(6), BallTip([0.0, 0.0, 0.0], 0.01), min_force=-1.0)


def test_the_written_out_cross_product_and_norm_are_numpys_bit_for_bit(rng):
    for _ in range(500):
        a, b = rng.normal(size=3) * 10.0 ** rng.uniform(-3, 3), rng.normal(size=3)
        assert np.array_equal(_cross(a, b), np.cross(a, b))
        assert _norm(a) == np.linalg.norm(a)
