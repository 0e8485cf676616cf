"""Seed 004 eq 4-6 in space: a 6-axis tool load, its physical identification, compensation."""

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from interact.errors import ConfigurationError
from interact.estimation import (
    SpatialTipDynamics,
    SpatialTipMotion,
    TipDynamics,
    identify_spatial_tip_dynamics,
    spatial_tip_motion,
    spatial_tip_regressor,
    tip_motion,
)
from interact.estimation.spatial_tip_dynamics import is_physical
from interact.robot import Robot


def physical_inertia(rng, mass=None, size=0.05):
    """A tool made of matter: COM second moments >= 0 in random principal axes."""
    mass = rng.uniform(0.1, 2.0) if mass is None else mass
    moments = mass * (size * rng.uniform(0.0, 1.0, 3)) ** 2  # sum m x^2 along each axis
    rotation = pin.exp3(rng.normal(size=3))
    about_com = rotation @ (moments.sum() * np.eye(3) - np.diag(moments)) @ rotation.T
    return pin.Inertia(mass, rng.uniform(-0.1, 0.1, 3), about_com)


def random_motion(rng, count, scale=1.0):
    velocity = scale * rng.normal(size=(count, 6))
    acceleration = scale * 5.0 * rng.normal(size=(count, 6))
    gravity = 9.81 * rng.normal(size=(count, 3))
    gravity *= 9.81 / np.linalg.norm(gravity, axis=1, keepdims=True)
    acceleration[:, :3] -= gravity  # a - g, g in the sensor frame
    return SpatialTipMotion(velocity, acceleration)


def readings(rng, inertia, bias, motion, noise=(0.0, 0.0)):
    """``b - (I a_g + v x* I v)`` by Pinocchio's Inertia and Motion algebra, plus noise."""
    wrench = np.array(
        [
            bias - (inertia * pin.Motion(a) + pin.Motion(v).cross(inertia * pin.Motion(v))).vector
            for v, a in zip(motion.velocity, motion.acceleration, strict=True)
        ]
    )
    wrench[:, :3] += noise[0] * rng.standard_normal((len(wrench), 3))
    wrench[:, 3:] += noise[1] * rng.standard_normal((len(wrench), 3))
    return wrench


def cost(wrench, motion, theta):
    return float(
        np.sum((spatial_tip_regressor(motion).reshape(-1, 16) @ theta - wrench.ravel()) ** 2)
    )


def plain_least_squares(wrench, motion):
    solution, *_ = np.linalg.lstsq(
        spatial_tip_regressor(motion).reshape(-1, 16), wrench.ravel(), rcond=None
    )
    return solution


def physical_by_pinocchio(parameters, tolerance):
    """m > 0; the COM inertia (pin.Inertia) PSD with the triangle inequalities."""
    inertia = pin.Inertia.FromDynamicParameters(parameters)
    moments = np.linalg.eigvalsh(inertia.inertia)
    slack = tolerance * max(moments.max(), 1e-30)
    triangle = moments[0] + moments[1] >= moments[2] - slack
    return inertia.mass > 0.0 and moments[0] >= -slack and triangle


def test_prediction_is_pinocchio_newton_euler(rng):
    for _ in range(100):
        inertia, bias = physical_inertia(rng), rng.normal(size=6)
        motion = random_motion(rng, 1)
        model = SpatialTipDynamics.from_inertia(inertia, bias)
        expected = readings(rng, inertia, bias, motion)
        assert model.predict(motion) == pytest.approx(expected, rel=1e-12, abs=1e-12)
        single = SpatialTipMotion(motion.velocity[0], motion.acceleration[0])
        assert model.predict(single) == pytest.approx(expected[0], rel=1e-12, abs=1e-12)
        assert model.inertia.isApprox(inertia, 1e-12)


def free_flying_tool(rng, inertia_at_sensor, sensor_in_body):
    """A model whose one body is the tool on a free flyer, the sensor frame on it."""
    model = pin.Model()
    joint = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "tool_joint")
    model.appendBodyToJoint(joint, sensor_in_body.act(inertia_at_sensor), pin.SE3.Identity())
    model.addFrame(pin.Frame("sensor", joint, 0, sensor_in_body, pin.FrameType.OP_FRAME))
    return Robot(model, Path("free_flyer"), "free_flyer")


def test_motion_from_pinocchio_and_prediction_match_rnea_on_a_free_flying_tool(rng):
    # rnea gives the wrench the free flyer's joint applies to the body: minus the reading.
    inertia = physical_inertia(rng)
    sensor_in_body = pin.SE3(pin.exp3(rng.normal(size=3)), rng.uniform(-0.1, 0.1, 3))
    robot = free_flying_tool(rng, inertia, sensor_in_body)
    data = robot.make_data()
    model = SpatialTipDynamics.from_inertia(inertia)
    for _ in range(50):
        q = pin.randomConfiguration(robot.model, -np.ones(7), np.ones(7))
        dq, ddq = rng.normal(size=6), 5.0 * rng.normal(size=6)
        joint_wrench = pin.Force(pin.rnea(robot.model, data, q, dq, ddq))
        reading = -sensor_in_body.actInv(joint_wrench).vector
        motion = spatial_tip_motion(robot, q, dq, ddq)
        assert model.predict(motion) == pytest.approx(reading, rel=1e-10, abs=1e-10)


def test_planar_rows_agree_with_the_planar_tip_model(smart, rng):
    # Where the models overlap: f_x, f_y, tau_z for the SMART3-S2's planar motion.
    mass, com, inertia_z, bias = 0.25, 0.037, 6.52e-4, np.array([0.9, -1.4, 0.03])
    planar = TipDynamics(np.r_[bias, mass, inertia_z, mass * com], np.zeros(3), 1.0)
    about_com = np.diag([4e-4, 2e-4, inertia_z - mass * com**2])
    spatial = SpatialTipDynamics.from_inertia(
        pin.Inertia(mass, np.array([0.0, com, 0.0]), about_com), np.r_[bias[:2], 0, 0, 0, bias[2]]
    )
    q = np.array([smart.random_configuration(rng) for _ in range(50)])
    dq, ddq = rng.normal(size=(50, 3)), 5.0 * rng.normal(size=(50, 3))
    predicted = spatial.predict(spatial_tip_motion(smart, q, dq, ddq))
    assert predicted[:, [0, 1, 5]] == pytest.approx(
        planar.predict(tip_motion(smart, q, dq, ddq)), abs=1e-12
    )


def test_noise_free_identification_recovers_the_tool_exactly(rng):
    for _ in range(20):
        inertia, bias = physical_inertia(rng), rng.normal(size=6)
        motion = random_motion(rng, 100)
        fit = identify_spatial_tip_dynamics(readings(rng, inertia, bias, motion), motion)
        assert not fit.constrained
        assert fit.bias == pytest.approx(bias, rel=1e-8, abs=1e-10)
        assert fit.parameters == pytest.approx(inertia.toDynamicParameters(), rel=1e-8, abs=1e-10)
        assert np.all(fit.residual_rms < 1e-10)


def test_a_physical_least_squares_result_is_returned_unchanged(rng):
    inertia, bias = physical_inertia(rng, mass=1.5), rng.normal(size=6)
    motion = random_motion(rng, 200)
    wrench = readings(rng, inertia, bias, motion, noise=(0.05, 0.005))
    fit = identify_spatial_tip_dynamics(wrench, motion)
    plain = plain_least_squares(wrench, motion)
    assert not fit.constrained
    assert np.r_[fit.bias, fit.parameters] == pytest.approx(plain, rel=1e-9, abs=1e-12)


def test_a_nearly_massless_tool_comes_out_physical_where_least_squares_does_not(rng):
    # 1 mg, slow motion, 0.05 N / 0.005 N m noise; of the noise and its negative, the one
    # that gives plain least squares a negative mass (its error is odd in the noise).
    inertia = physical_inertia(rng, mass=1e-6, size=0.01)
    motion = random_motion(rng, 60, scale=0.2)
    load = readings(rng, inertia, np.zeros(6), motion)
    noise = readings(rng, pin.Inertia.Zero(), np.zeros(6), motion, noise=(0.05, 0.005))
    plain = plain_least_squares(load + noise, motion)
    if plain[6] >= 0.0:
        noise = -noise
        plain = plain_least_squares(load + noise, motion)
    wrench = load + noise
    assert plain[6] < 0.0 and not physical_by_pinocchio(plain[6:], 1e-9)
    fit = identify_spatial_tip_dynamics(wrench, motion)
    assert fit.constrained and fit.parameters[0] > 0.0
    assert physical_by_pinocchio(fit.parameters, 1e-9) and is_physical(fit.parameters)
    # The constrained optimum: no physical tool fits better, first order included.
    theta = np.r_[fit.bias, fit.parameters]
    regressor = spatial_tip_regressor(motion).reshape(-1, 16)
    gradient = 2.0 * regressor.T @ (regressor @ theta - wrench.ravel())
    best = cost(wrench, motion, theta)
    assert cost(wrench, motion, plain) <= best
    for _ in range(200):
        other = np.r_[rng.normal(fit.bias, 0.01), physical_inertia(rng).toDynamicParameters()]
        other[6:] *= 10.0 ** rng.uniform(-5, 0)
        assert cost(wrench, motion, other) >= best
        assert gradient @ (other - theta) >= -1e-9 * best
    truth = np.r_[np.zeros(6), inertia.toDynamicParameters()]
    assert best <= cost(wrench, motion, truth)


def test_compensation_leaves_only_the_contact_wrench(rng):
    inertia, bias = physical_inertia(rng), rng.normal(size=6)
    motion = random_motion(rng, 50)
    contact = rng.normal(size=(50, 6))
    model = SpatialTipDynamics.from_inertia(inertia, bias)
    compensated = model.compensate(readings(rng, inertia, bias, motion) + contact, motion)
    assert compensated == pytest.approx(contact, abs=1e-12)
    at_rest = SpatialTipMotion(np.zeros(6), np.r_[0.0, 0.0, 9.81, 0.0, 0.0, 0.0])
    hanging = bias + np.r_[0.0, 0.0, -9.81 * inertia.mass, np.zeros(3)]
    hanging[3:] += np.cross(inertia.lever, [0.0, 0.0, -9.81 * inertia.mass])
    assert model.compensate(hanging, at_rest) == pytest.approx(np.zeros(6), abs=1e-12)


def test_non_finite_samples_are_skipped_in_the_fit_and_refused_in_compensation(rng):
    inertia, bias = physical_inertia(rng), rng.normal(size=6)
    motion = random_motion(rng, 100)
    wrench = readings(rng, inertia, bias, motion)
    wrench[3, 2] = np.nan
    motion.acceleration[7, 4] = np.inf
    fit = identify_spatial_tip_dynamics(wrench, motion)
    assert fit.parameters == pytest.approx(inertia.toDynamicParameters(), rel=1e-8, abs=1e-10)
    assert np.all(np.isfinite(fit.residual_rms))
    with pytest.raises(ConfigurationError, match="wrench"):
        fit.compensate(wrench[3], SpatialTipMotion(motion.velocity[3], motion.acceleration[3]))
    with pytest.raises(ConfigurationError, match="motion.acceleration"):
        fit.compensate(wrench[7], SpatialTipMotion(motion.velocity[7], motion.acceleration[7]))


def test_bad_inputs_are_refused_by_name(rng):
    motion = random_motion(rng, 10)
    wrench = rng.normal(size=(10, 6))
    with pytest.raises(ConfigurationError, match="wrenches"):
        identify_spatial_tip_dynamics(wrench[:, :3], motion)
    with pytest.raises(ConfigurationError, match="wrenches"):
        identify_spatial_tip_dynamics(
            wrench[:2], SpatialTipMotion(motion.velocity[:2], motion.acceleration[:2])
        )
    with pytest.raises(ConfigurationError, match="motion"):
        identify_spatial_tip_dynamics(
            wrench, SpatialTipMotion(motion.velocity[:9], motion.acceleration)
        )
    still = SpatialTipMotion(np.zeros((10, 6)), np.tile([0.0, 0.0, 9.81, 0, 0, 0], (10, 1)))
    with pytest.raises(ConfigurationError, match="I_xx"):
        identify_spatial_tip_dynamics(wrench, still)
    with pytest.raises(ConfigurationError, match="parameters"):
        SpatialTipDynamics(np.zeros(6), np.r_[-1.0, np.zeros(9)])
    with pytest.raises(ConfigurationError, match="bias"):
        SpatialTipDynamics(np.zeros(5), physical_inertia(rng).toDynamicParameters())
