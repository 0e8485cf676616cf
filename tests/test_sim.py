"""The arm plant: energy, sticking friction, penalty contact and the sensors' readings."""

import numpy as np
import pytest

from interact import Command, ControllerError, ModelError
from interact.errors import ConfigurationError
from interact.sim.arm import Simulator
from interact.sim.contact import PenaltyContact
from interact.sim.obstacles import Disk, Environment, HalfPlane, Polygon
from interact.sim.sensors import SMART3S2_ENCODER_RESOLUTION, ForceTorqueSensor

Q_DOWN = np.radians([120.0, -60.0, 120.0])  # tool pointing down, tip at (1.132, -0.436)
TOOL_MASS, TOOL_COM = 0.25, 0.037  # the URDF's tool body (urdf/README.md)
G = 9.81


def quiet_sensor(**kw):
    return ForceTorqueSensor(rng=np.random.default_rng(1), **kw)


def expected_reading(phi, contact_force, lever):
    """Planar wrench on the sensor, computed by hand in its frame (x_s, y_s, z_s = -y)."""
    x_s = np.array([np.cos(phi), 0.0, -np.sin(phi)])
    y_s = np.array([np.sin(phi), 0.0, np.cos(phi)])
    z_s = np.array([0.0, -1.0, 0.0])
    force = np.array([contact_force[0], 0.0, contact_force[1]])
    return np.array([force @ x_s, force @ y_s, np.cross(lever * y_s, force) @ z_s])


def tool_gravity_reading(phi):
    return expected_reading(phi, [0.0, -TOOL_MASS * G], TOOL_COM)


def test_frictionless_arm_conserves_energy_over_five_seconds(smart):
    sim = Simulator(
        smart,
        q0=np.radians([30.0, -40.0, 20.0]),
        viscous_friction=False,
        coulomb_friction=False,
        joint_stops=False,
    )
    e0 = sim.energy()
    energies, kinetic = [], []
    for _ in range(500):
        sim.advance(0.01)
        energies.append(sim.energy())
        kinetic.append(smart.kinetic_energy(sim.q, sim.v))
    drift = np.max(np.abs(np.array(energies) - e0))
    assert max(kinetic) > 50.0  # the arm really swings
    assert drift < 0.005 * max(kinetic)
    assert drift < 0.005 * abs(e0)


def test_friction_never_adds_energy(smart):
    sim = Simulator(smart, q0=np.radians([60.0, -90.0, 60.0]), v0=[1.5, -2.0, 3.0])
    energies = [sim.energy()]
    for _ in range(2000):
        sim.advance(1e-3)
        energies.append(sim.energy())
    energies = np.array(energies)
    # Symplectic Euler's own bounded energy oscillation is ~1e-4 J here; friction
    # dissipates hundreds of joules, so any increase beyond 1 mJ would be an error.
    assert np.max(np.diff(energies)) < 1e-3
    assert energies[-1] < energies[0] - 10.0


def test_a_joint_sticks_while_its_load_is_inside_the_friction_cone(smart):
    q0 = np.radians([30.0, -60.0, 50.0])
    sim = Simulator(smart, q0=q0)
    for _ in range(300):
        torque = smart.gravity(sim.q)
        torque[2] = 0.0  # joint 3 left to friction: |g3| = 9.81 G6 |sin phi| < Fs3 = 8.29 N m
        sim.apply(Command(torque))
        sim.advance(1e-3)
    assert abs(sim.q[2] - q0[2]) < 1e-9
    assert np.max(np.abs(sim.v)) < 1e-9


def test_a_joint_slides_once_its_load_exceeds_the_friction_cone(smart):
    q0 = np.radians([30.0, -60.0, 50.0])
    sim = Simulator(smart, q0=q0)
    for _ in range(200):
        torque = smart.gravity(sim.q)
        torque[2] += 12.0  # 12 N m > Fs3 = 8.29 N m
        sim.apply(Command(torque))
        sim.advance(1e-3)
    assert sim.q[2] - q0[2] > 0.01


@pytest.fixture(scope="module")
def pressed(smart):
    return _press(smart, force=40.0)


def _press(smart, force, seconds=5.0, **sensor):
    wheel = 0.015
    tip = smart.task_pose(Q_DOWN)
    surface = HalfPlane([0.0, tip[1] - wheel], [0.0, 1.0])
    sim = Simulator(
        smart,
        Environment((surface,)),
        q0=Q_DOWN,
        coulomb_friction=False,
        contact=PenaltyContact(wheel_radius=wheel),
        force_sensor=quiet_sensor(**sensor),
    )
    readings = []
    for k in range(int(seconds * 1000)):
        # A test-only torque law on the TRUE model: hold gravity and push down with
        # `force`, so the statics are known exactly: contact force = (0, force).
        jacobian = smart.task_jacobian(sim.q)
        sim.apply(Command(smart.gravity(sim.q) - jacobian.T @ np.array([0.0, force, 0.0])))
        sim.advance(1e-3)
        observation = sim.observe()
        if k >= seconds * 1000 - 500 and observation.is_fresh("wrench"):
            readings.append(observation["wrench"])
    return sim, np.array(readings)


def test_static_press_gives_penetration_force_over_stiffness(pressed):
    sim, _ = pressed
    truth = sim.truth()
    assert truth["in_contact"] == 1.0
    assert truth["penetration"] == pytest.approx(40.0 / sim.contact_law.stiffness, rel=0.005)
    assert truth["contact_force"] == pytest.approx([0.0, 40.0], abs=0.05)


def test_static_press_sensor_reads_contact_plus_tool_gravity_plus_bias(pressed):
    sim, readings = pressed
    phi = sim.truth()["tip_pose"][2]
    expected = (
        expected_reading(phi, [0.0, 40.0], 0.1) + tool_gravity_reading(phi) + sim.force_sensor.bias
    )
    standard_error = sim.force_sensor.noise_std / np.sqrt(len(readings))
    assert len(readings) == 250  # one fresh sample every 2 ms over 0.5 s
    assert np.all(np.abs(readings.mean(axis=0) - expected) < 4 * standard_error)


def test_at_rest_in_free_space_the_sensor_reads_tool_gravity_plus_bias(smart):
    q0 = np.radians([40.0, -70.0, 95.0])
    sim = Simulator(smart, q0=q0, force_sensor=quiet_sensor(noise_std=(0.0, 0.0, 0.0)))
    for _ in range(200):
        sim.apply(Command(smart.gravity(sim.q)))
        sim.advance(1e-3)
    expected = tool_gravity_reading(q0.sum()) + sim.force_sensor.bias
    assert np.allclose(sim.observe()["wrench"], expected, atol=1e-9)


def test_sensors_sample_at_their_own_rates_and_quantise(smart):
    sim = Simulator(smart, q0=Q_DOWN)
    sim.observe()
    fresh = []
    for _ in range(10):
        sim.apply(Command(smart.gravity(sim.q)))
        sim.advance(1e-3)
        observation = sim.observe()
        fresh.append(observation.is_fresh("wrench"))
        assert observation.is_fresh("q")
        counts = observation["q"] / SMART3S2_ENCODER_RESOLUTION
        assert np.allclose(counts, np.round(counts), atol=1e-6)
    assert fresh == [False, True] * 5


def test_contact_with_curved_and_cornered_obstacles_pushes_along_the_normal():
    law = PenaltyContact(stiffness=1e4, damping=0.0, wheel_radius=0.02)
    disk = Environment((Disk([0.0, 0.0], 0.5),))
    contact = law.evaluate(disk, np.array([0.0, 0.51]), np.zeros(2))
    assert contact.force == pytest.approx([0.0, 100.0])
    box = Environment((Polygon.box([0.0, 0.0], 1.0, 1.0),))
    corner = law.evaluate(box, np.array([0.51, 0.51]), np.zeros(2))
    assert corner.normal == pytest.approx(np.array([1.0, 1.0]) / np.sqrt(2))
    assert np.linalg.norm(corner.force) == pytest.approx(1e4 * (0.02 - 0.01 * np.sqrt(2)))
    assert not law.evaluate(box, np.array([0.0, 0.6]), np.zeros(2)).active


def test_polygon_distance_is_signed_and_exact():
    box = Polygon.box([1.0, 2.0], 2.0, 1.0)
    inside = box.closest(np.array([1.2, 2.3]))
    assert inside.distance == pytest.approx(-0.2)
    assert inside.normal == pytest.approx([0.0, 1.0])
    profile = Polygon.from_profile(lambda x: 0.1 * np.sin(x), (-1.0, 1.0), samples=2001)
    above = profile.closest(np.array([0.3, 0.1 * np.sin(0.3) + 0.05]))
    assert above.distance == pytest.approx(0.05 / np.sqrt(1 + (0.1 * np.cos(0.3)) ** 2), rel=1e-3)


def test_commands_are_saturated_at_the_effort_limits(smart):
    sim = Simulator(smart, q0=Q_DOWN)
    sim.apply(Command(np.array([1e4, -1e4, 0.0])))
    assert sim.truth()["torque"] == pytest.approx([600.0, -300.0, 0.0])


def test_bad_commands_and_settings_are_rejected(smart):
    sim = Simulator(smart, q0=Q_DOWN)
    with pytest.raises(ControllerError, match="shape"):
        sim.apply(Command(np.zeros(2)))
    with pytest.raises(ControllerError, match="not finite"):
        sim.apply(Command(np.array([0.0, np.nan, 0.0])))
    with pytest.raises(ModelError, match="q0"):
        Simulator(smart, q0=np.zeros(4))
    with pytest.raises(ConfigurationError, match=r"^force_sensor.period=.*physics_dt"):
        Simulator(smart, q0=Q_DOWN, force_sensor=ForceTorqueSensor(period=2.05e-3))
    with pytest.raises(ConfigurationError, match="stiffness"):
        PenaltyContact(stiffness=-1.0)


@pytest.mark.parametrize("duration", [1.5e-4, 4e-5, 0.0, -1e-3])
def test_advance_rejects_a_duration_that_is_not_whole_physics_steps(smart, duration):
    sim = Simulator(smart, q0=Q_DOWN)
    with pytest.raises(ConfigurationError, match="duration") as error:
        sim.advance(duration)
    assert sim.time == 0.0
    if duration > 0.0:
        assert "whole multiple of physics_dt=0.0001" in str(error.value)


def test_advance_takes_every_whole_number_of_physics_steps(smart):
    sim = Simulator(smart, q0=Q_DOWN, physics_dt=5e-5)
    sim.advance(1.5e-4)
    sim.advance(1e-3)
    assert sim.time == pytest.approx(1.15e-3, rel=1e-12)


ARM_TOOL_FRAMES = {
    "panda": "panda_hand_tcp",
    "ur3": "tool0",
    "ur5": "tool0",
    "ur10": "tool0",
    "z1": "gripperMover",
    "double_pendulum": "link2",
}


@pytest.mark.parametrize("name", ["smart3s2", *ARM_TOOL_FRAMES])
def test_the_simulator_builds_and_steps_on_every_supported_arm(name):
    """Every arm of the library and of example-robot-data: built, 0.2 s of free fall."""
    from interact import load_robot

    robot = load_robot(name)
    frames = {} if name == "smart3s2" else dict.fromkeys(("contact_frame", "sensor_frame"))
    frames = {key: ARM_TOOL_FRAMES.get(name) for key in frames}
    sim = Simulator(robot, Environment(), q0=robot.neutral(), **frames)
    energy = sim.energy()
    sim.apply(Command(np.zeros(robot.nv)))
    sim.advance(0.2)
    truth = sim.truth()
    assert np.all(np.isfinite(truth["q"])) and np.all(np.isfinite(truth["dq"]))
    assert sim.energy() <= energy + 1e-6  # friction and stops only take energy out


def test_a_urdf_without_limits_gets_no_end_stops_and_no_saturation():
    from interact import load_robot

    robot = load_robot("double_pendulum")  # its URDF: effort 0, a zero-width range
    assert np.all(robot.torque_limits == 0.0)
    sim = Simulator(
        robot, Environment(), q0=robot.neutral(), contact_frame="link2", sensor_frame="link2"
    )
    sim.apply(Command(np.array([0.01, -0.01])))
    assert sim.truth()["torque"].tolist() == [0.01, -0.01]
    sim.advance(0.5)
    assert np.max(np.abs(sim.truth()["q"])) > 0.1  # it swings through 0 freely


def test_a_deep_copied_simulator_runs_on_as_the_original_does(smart):
    """The copy's state is its own kernel's (the compiled step writes into flat buffers)."""
    import copy

    sim = Simulator(
        smart, q0=np.radians([135.0, -85.0, 80.0]), physics_dt=1e-3, coulomb_friction=False
    )
    torque = smart.gravity(sim.truth()["q"]) * 0.9  # it sags: the state moves
    for _ in range(50):
        sim.apply(Command(torque))
        sim.advance(1e-3)
    twin = copy.deepcopy(sim)
    paths = []
    for plant in (sim, twin):
        path = []
        for _ in range(100):
            plant.apply(Command(torque))
            plant.advance(1e-3)
            path.append(plant.truth()["q"].copy())
        paths.append(np.array(path))
    assert np.ptp(paths[1], axis=0).max() > 1e-3  # the copy moves: it is not frozen
    np.testing.assert_array_equal(paths[0], paths[1])
    assert twin._kernel.q is twin._q and twin._kernel.q is not sim._kernel.q
