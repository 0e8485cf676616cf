"""The arm plant in space: a ball tip on 3-D obstacles and the 6-axis wrist sensor.

References: Pinocchio's ``aba`` with the contact force as ``f_ext``, the tool's load
from the URDF's inertials (yourdfpy) placed by Pinocchio, closed-form geometry, and
energy and friction bounds.
"""

import numpy as np
import pinocchio as pin
import pytest
import yourdfpy

from interact import load_robot
from interact.errors import ConfigurationError
from interact.sim import Simulator
from interact.sim.ball_contact import BallContact, ball_contact
from interact.sim.contact import PenaltyContact
from interact.sim.obstacles import Environment
from interact.sim.obstacles3d import Cylinder, Plane, SpatialEnvironment, Sphere
from interact.sim.sensors import SpatialForceTorqueSensor
from interact.types import Command

Q_PANDA = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
TCP, FLANGE = "panda_hand_tcp", "panda_link8"
TOOL_LINKS = ("panda_hand", "panda_leftfinger", "panda_rightfinger")  # beyond the flange
QUIET = {"bias": np.zeros(6), "noise_std": np.zeros(6)}


@pytest.fixture(scope="module")
def panda():
    return load_robot("panda")


def _floor_below(robot, q, frame, gap):
    """A floor ``gap`` (m) below ``frame``'s origin at ``q``."""
    return Plane(robot.frame_position(q, frame) - [0.0, 0.0, gap], [0.0, 0.0, 1.0])


def _press(sim, robot, push_world, steps, period=2e-3, damping=2.0):
    """Gravity compensation + ``J^T push`` at the tip + joint damping, ``steps`` periods."""
    for _ in range(steps):
        q, v = sim.q, sim.v
        jacobian = robot.frame_jacobian(q, TCP)[:3]
        sim.apply(Command(robot.gravity(q) + jacobian.T @ push_world - damping * v))
        sim.advance(period)


def _tool_load_in_sensor(robot, q):
    """The tool's gravity wrench on the sensor from the URDF's inertials (sensor frame)."""
    urdf = yourdfpy.URDF.load(str(robot.urdf_path), build_scene_graph=False, load_meshes=False)
    sensor = robot.frame_placement(q, FLANGE)
    total = pin.Force.Zero()
    for name in TOOL_LINKS:
        inertial = urdf.link_map[name].inertial
        com = robot.frame_placement(q, name).act(inertial.origin[:3, 3])
        weight = inertial.mass * robot.model.gravity.linear
        total += pin.Force(weight, np.cross(com, weight))  # about the world origin
    return sensor.actInv(total).vector


def _contact_in_sensor(robot, q, force, point):
    """The contact force at ``point`` (world) as a wrench in the sensor frame."""
    return robot.frame_placement(q, FLANGE).actInv(pin.Force(force, np.cross(point, force))).vector


def test_a_pressed_ball_settles_with_the_contact_force_equal_to_the_push(panda):
    floor = _floor_below(panda, Q_PANDA, TCP, 0.0101)
    sim = Simulator(
        panda,
        SpatialEnvironment([floor]),
        q0=Q_PANDA,
        contact=BallContact(friction_coefficient=0.5),
        contact_frame=TCP,
        sensor_frame=FLANGE,
        wrist_sensor=SpatialForceTorqueSensor(**QUIET),
        coulomb_friction=False,
        viscous_friction=False,
    )
    _press(sim, panda, np.array([0.0, 0.0, -10.0]), steps=1000)
    truth = sim.truth()
    assert np.max(np.abs(sim.v)) < 1e-5  # at rest
    np.testing.assert_allclose(truth["contact_force"], [0.0, 0.0, 10.0], atol=1e-5)
    np.testing.assert_allclose(truth["contact_normal"], [0.0, 0.0, 1.0], atol=1e-12)
    assert truth["penetration"] == pytest.approx(10.0 / 2.0e4, rel=1e-3)  # k delta = F
    # the 6-axis reading: the contact plus the tool's weight, both in the sensor frame
    q = sim.q
    expected = _tool_load_in_sensor(panda, q) + _contact_in_sensor(
        panda, q, truth["contact_force"], truth["contact_point"]
    )
    np.testing.assert_allclose(sim.observe()["wrench6"], expected, atol=1e-5)


AXIS = np.array([0.0, 1.0, 0.0])  # a horizontal cylinder's, across the push


@pytest.mark.parametrize("shape", ["sphere", "cylinder"])
def test_a_ball_pressed_on_a_curved_solid_is_pushed_along_its_radius(panda, shape):
    direction = np.array([0.3, 0.0, 1.0]) / np.linalg.norm([0.3, 0.0, 1.0])
    ball = BallContact(friction_coefficient=0.0, radius=0.01)
    centre = panda.frame_position(Q_PANDA, TCP) - (0.2 + ball.radius - 5e-4) * direction
    solid = Sphere(centre, 0.2) if shape == "sphere" else Cylinder(centre, AXIS, 0.2, 0.5)
    sim = Simulator(
        panda,
        SpatialEnvironment([solid]),
        q0=Q_PANDA,
        contact=ball,
        contact_frame=TCP,
        sensor_frame=FLANGE,
        coulomb_friction=False,
    )
    touching = 0
    for _ in range(100):
        _press(sim, panda, -5.0 * direction, steps=1)
        truth = sim.truth()
        if truth["in_contact"]:
            touching += 1
            radial = truth["tip_position"] - centre
            if shape == "cylinder":
                radial -= (radial @ AXIS) * AXIS
            distance = np.linalg.norm(radial)
            radial /= distance
            np.testing.assert_allclose(truth["contact_normal"], radial, atol=1e-12)
            force = truth["contact_force"]
            np.testing.assert_allclose(force, (force @ radial) * radial, atol=1e-12)
            assert truth["penetration"] == pytest.approx(0.2 + ball.radius - distance, abs=1e-12)
            point = truth["tip_position"] - ball.radius * radial  # the ball's, at the contact
            np.testing.assert_allclose(truth["contact_point"], point, atol=1e-12)
    assert touching == 100
    assert truth["contact_force"] @ direction == pytest.approx(5.0, rel=0.05)


def test_ball_friction_stays_within_the_cone_and_opposes_the_slip():
    rng = np.random.default_rng(7)
    law = np.array(BallContact(friction_coefficient=0.4, slip_velocity=1e-3).law())
    kinds, parameters = SpatialEnvironment([Plane([0.0, 0.0, 0.0], [0.2, 0.1, 1.0])]).encode()
    normal = np.array([0.2, 0.1, 1.0]) / np.linalg.norm([0.2, 0.1, 1.0])
    out = np.zeros(13)
    ratios = []
    for _ in range(500):
        centre = rng.uniform(-0.01, 0.01, 3) + 0.005 * normal
        velocity, spin = rng.normal(0.0, 0.05, 3), rng.normal(0.0, 2.0, 3)
        ball_contact(*centre, *velocity, *spin, law, kinds, parameters, out)
        force, point, depth = out[0:3], out[3:6], out[9]
        normal_force = force @ normal
        tangential = force - normal_force * normal
        assert normal_force >= 0.0
        if depth == 0.0:
            assert not force.any()
            continue
        assert np.linalg.norm(tangential) <= 0.4 * normal_force * (1.0 + 1e-12)
        slip = velocity + np.cross(spin, point - centre)  # the ball's point at the contact
        slip -= (slip @ normal) * normal
        assert tangential @ slip <= 1e-15  # friction takes power out
        if np.linalg.norm(slip) > 0.01 and normal_force > 0.0:  # ten slip velocities
            ratios.append(np.linalg.norm(tangential) / (0.4 * normal_force))
    assert len(ratios) > 50 and min(ratios) > 0.9999  # full Coulomb while sliding


def test_a_ball_dragged_along_a_plane_slides_at_mu_times_the_normal_force(panda):
    floor = _floor_below(panda, Q_PANDA, TCP, 0.0101)
    sim = Simulator(
        panda,
        SpatialEnvironment([floor]),
        q0=Q_PANDA,
        contact=BallContact(friction_coefficient=0.3),
        contact_frame=TCP,
        sensor_frame=FLANGE,
        coulomb_friction=False,
    )
    ratios = []
    for _ in range(150):
        _press(sim, panda, np.array([6.0, 0.0, -10.0]), steps=1)
        force = sim.truth()["contact_force"]
        if force[2] > 0.0:
            ratios.append(np.hypot(force[0], force[1]) / (0.3 * force[2]))
    assert max(ratios) <= 1.0 + 1e-12
    assert np.mean(np.array(ratios) > 0.99) > 0.5  # sliding most of the time
    assert sim.truth()["tip_position"][0] > floor.point[0] + 0.01  # it moved along +x


def test_the_6_axis_reading_is_the_true_wrench_plus_its_bias_without_noise(panda):
    bias = np.array([0.5, -0.4, 1.2, 0.03, -0.02, 0.01])
    sensor = SpatialForceTorqueSensor(period=1e-3, bias=bias, noise_std=np.zeros(6))
    sim = Simulator(
        panda,
        SpatialEnvironment([_floor_below(panda, Q_PANDA, TCP, 0.0095)]),
        q0=Q_PANDA,
        contact_frame=TCP,
        sensor_frame=FLANGE,
        wrist_sensor=sensor,
    )
    for _ in range(20):
        _press(sim, panda, np.array([1.0, 2.0, -8.0]), steps=1, period=1e-3)
        observation, truth = sim.observe(), sim.truth()
        assert observation.is_fresh("wrench6") and truth["in_contact"]
        true = truth["tool_wrench"] + truth["contact_wrench"]
        np.testing.assert_allclose(observation["wrench6"], true + bias, rtol=0, atol=1e-12)
        # the planar signal is the same sensor's (f_x, f_y, tau_z) with its own bias
        assert observation["wrench"].shape == (3,)


def test_a_frictionless_undamped_ball_bouncing_on_a_plane_keeps_its_energy(panda):
    floor = _floor_below(panda, Q_PANDA, TCP, 0.015)
    sim = Simulator(
        panda,
        SpatialEnvironment([floor]),
        q0=Q_PANDA,
        contact=BallContact(damping=0.0, friction_coefficient=0.0),
        contact_frame=TCP,
        sensor_frame=FLANGE,
        coulomb_friction=False,
        viscous_friction=False,
        joint_stops=False,
    )
    start = sim.energy()
    drift, peak_kinetic, touched = 0.0, 0.0, 0
    sim.apply(Command(np.zeros(7)))  # it falls under gravity onto the floor
    for _ in range(300):  # 3000 physics steps of 0.1 ms
        sim.advance(1e-3)
        drift = max(drift, abs(sim.energy() - start))
        peak_kinetic = max(peak_kinetic, panda.kinetic_energy(sim.q, sim.v))
        touched += int(sim.truth()["in_contact"])
    assert touched > 20 and not sim.truth()["in_contact"]  # it hit the floor, then left it
    assert drift <= 1e-3 * peak_kinetic  # bounded (measured: 4e-4 of the peak)


@pytest.mark.parametrize(
    "name, contact_frame, sensor_frame", [("panda", TCP, FLANGE), ("ur5", "tool0", "tool0")]
)
def test_the_ball_contact_enters_the_dynamics_as_pinocchio_f_ext(name, contact_frame, sensor_frame):
    robot = load_robot(name)
    q = Q_PANDA if name == "panda" else np.array([0.3, -1.2, 1.5, -1.9, -1.57, 0.2])
    rng = np.random.default_rng(1)
    v = rng.normal(0.0, 0.3, robot.nv)
    floor = _floor_below(robot, q, contact_frame, 0.007)
    sim = Simulator(
        robot,
        SpatialEnvironment([floor]),
        q0=q,
        v0=v,
        contact=BallContact(friction_coefficient=0.6),
        contact_frame=contact_frame,
        sensor_frame=sensor_frame,
        coulomb_friction=False,
        joint_stops=False,
    )
    truth = sim.truth()
    assert truth["in_contact"]
    tau = rng.normal(0.0, 1.0, robot.nv)
    sim.apply(Command(tau))
    sim.advance(sim.physics_dt)
    # Pinocchio: the contact force at its point, on the tip frame's joint, local frame
    model, data = robot.model, robot.make_data()
    joint = model.frames[robot.frame_id(contact_frame)].parentJoint
    pin.forwardKinematics(model, data, q)
    force, point = truth["contact_force"], truth["contact_point"]
    f_ext = [pin.Force.Zero() for _ in range(model.njoints)]
    f_ext[joint] = data.oMi[joint].actInv(pin.Force(force, np.cross(point, force)))
    acceleration = pin.aba(model, data, q, v, tau - robot.viscous_friction * v, f_ext)
    np.testing.assert_allclose(sim.v, v + sim.physics_dt * acceleration, rtol=0, atol=1e-10)


def test_a_scene_and_a_contact_law_that_do_not_fit_are_refused(panda):
    frames = {"contact_frame": TCP, "sensor_frame": FLANGE}
    with pytest.raises(ConfigurationError, match="contact"):
        Simulator(panda, SpatialEnvironment(), contact=PenaltyContact(), **frames)
    with pytest.raises(ConfigurationError, match="contact"):
        Simulator(panda, Environment(), contact=BallContact(), **frames)
    with pytest.raises(ConfigurationError, match="wrist_sensor.period"):
        Simulator(
            panda,
            SpatialEnvironment(),
            wrist_sensor=SpatialForceTorqueSensor(period=2.5e-4 * 1.1),
            **frames,
        )
    with pytest.raises(ConfigurationError, match="bias"):
        SpatialForceTorqueSensor(bias=np.zeros(3))


def test_a_planar_scene_observes_no_6_axis_signal_unless_given_a_sensor():
    smart = load_robot("smart3s2")
    assert "wrench6" not in Simulator(smart).observe()
    with_wrist = Simulator(smart, wrist_sensor=SpatialForceTorqueSensor(**QUIET))
    observation, truth = with_wrist.observe(), with_wrist.truth()
    # the 6-axis reading holds the planar one: (f_x, f_y, tau_z) of the same load
    planar = truth["tool_wrench"] + truth["contact_wrench"]
    np.testing.assert_allclose(observation["wrench6"][[0, 1, 5]], planar, atol=1e-12)
