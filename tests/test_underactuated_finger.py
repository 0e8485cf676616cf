"""The MARS finger plant (seed 002): model, FSR board, contact, transmission, friction, slip."""

import math

import numpy as np
import pinocchio as pin
import pytest

from interact import ConfigurationError, ControllerError, load_robot
from interact.sim.fsr import (
    DISTAL_AMPLIFIER,
    DISTAL_CURVE,
    PROXIMAL_AMPLIFIER,
    PROXIMAL_CURVE,
    FsrAmplifier,
    FsrCurve,
    TactileSkin,
    pad_shares,
)
from interact.sim.underactuated_finger import (
    HORIZONTAL_FINGER,
    JOINTS,
    TAXEL_FRAMES,
    Cylinder,
    FingerSensors,
    GraspedObject,
    Transmission,
    UnderactuatedFinger,
    mars_skin,
)
from interact.types import Command, Plant

BOTTLE = Cylinder((0.05, 0.045), 0.035)


@pytest.fixture(scope="module")
def finger():
    return load_robot("mars_finger")


def held(robot, **options):
    grasped = GraspedObject(BOTTLE, release_time_s=1e3)
    return UnderactuatedFinger(robot, grasped, base_rotation=HORIZONTAL_FINGER, **options)


def close(plant, torque, duration):
    plant.apply(Command(np.array([torque])))
    plant.advance(duration)
    return plant.truth()


@pytest.fixture(scope="module")
def wrapped(finger):
    """A finger closed on the bottle at 0.8 N m and settled."""
    plant = held(finger)
    close(plant, 0.8, 1.0)
    return plant


# ---------------------------------------------------------------- the model


def test_urdf_is_a_planar_three_phalanx_chain_with_eight_taxels(finger):
    assert finger.joint_names == list(JOINTS)
    assert all(j.shortname() == "JointModelRY" for j in finger.model.joints[1:])
    tip = finger.frame_position(np.zeros(3), "fingertip")
    np.testing.assert_allclose(tip, [0.0, 0.0, 0.155], atol=1e-12)
    assert len(TAXEL_FRAMES) == 8
    skin = mars_skin(finger)
    assert [t.phalanx for t in skin.taxels] == [0, 0, 0, 1, 1, 2, 2, 2]
    assert all(t.curve is DISTAL_CURVE for t in skin.taxels[5:])
    assert all(t.curve is PROXIMAL_CURVE for t in skin.taxels[:5])


# ------------------------------------------------------------ FSR and board


def test_fsr_curve_eq3_round_trips_and_eq4_constants():
    assert (DISTAL_CURVE.p1_kohm_kg, DISTAL_CURVE.q1_kohm) == (0.89, -1.18)
    assert (PROXIMAL_CURVE.p1_kohm_kg, PROXIMAL_CURVE.q1_kohm) == (6.95, -4.51)
    forces = np.array([0.05, 0.5, 2.0, 9.0])
    for curve in (DISTAL_CURVE, PROXIMAL_CURVE):
        np.testing.assert_allclose(
            curve.force_kg(curve.resistance_kohm(forces)), forces, rtol=1e-12
        )
        assert curve.resistance_kohm(0.0) == math.inf
        assert curve.force_kg(math.inf) == 0.0


def test_amplifier_ranges_and_eq5_inverts_eq1_in_both_gains():
    # Sec III: "0 - 2 kg or 0 - 10 kg" for the proximal and intermediate boards.
    assert PROXIMAL_AMPLIFIER.full_scale_kg(PROXIMAL_CURVE, power_grasp=False) == pytest.approx(2.0)
    assert PROXIMAL_AMPLIFIER.full_scale_kg(PROXIMAL_CURVE, power_grasp=True) == pytest.approx(10.0)
    assert DISTAL_AMPLIFIER.full_scale_kg(DISTAL_CURVE, power_grasp=True) == pytest.approx(5.0)
    # Eq 6: the closed switch puts R2b + Ri in parallel with R2a.
    a = PROXIMAL_AMPLIFIER
    branch = a.r2b_kohm + a.switch_kohm
    assert a.feedback_kohm(True) == pytest.approx(a.r2a_kohm * branch / (a.r2a_kohm + branch))
    assert a.feedback_kohm(False) == a.r2a_kohm
    for amplifier, curve in (
        (PROXIMAL_AMPLIFIER, PROXIMAL_CURVE),
        (DISTAL_AMPLIFIER, DISTAL_CURVE),
    ):
        for power in (True, False):
            top = amplifier.full_scale_kg(curve, power)
            forces = np.linspace(0.0, 0.99 * top, 7)
            volts = amplifier.voltage(curve.resistance_kohm(forces), power)
            assert np.all(volts <= amplifier.supply_v)
            np.testing.assert_allclose(amplifier.force_kg(volts, curve, power), forces, atol=1e-12)
            # Past full scale the output rails at Vcc.
            assert amplifier.voltage(curve.resistance_kohm(2 * top), power) == amplifier.supply_v


def test_fsr_parameters_are_validated():
    with pytest.raises(ConfigurationError, match="q1_kohm"):
        FsrCurve(1.0, 0.5)
    with pytest.raises(ConfigurationError, match="p1_kohm_kg"):
        FsrCurve(-1.0, -1.0)
    with pytest.raises(ConfigurationError, match="power_kg"):
        FsrAmplifier.for_ranges(PROXIMAL_CURVE, precision_kg=2.0, power_kg=1.0)
    with pytest.raises(ConfigurationError, match="amplifier"):
        FsrAmplifier(r2a_kohm=1.0, r2b_kohm=0.0).full_scale_kg(PROXIMAL_CURVE, power_grasp=False)
    with pytest.raises(ConfigurationError, match="adc_bits"):
        TactileSkin(mars_skin(load_robot("mars_finger")).taxels, adc_bits=0)


def test_pad_shares_integrate_the_hertz_profile():
    # A narrow contact at a pad's centre lands entirely on it; between pads nowhere.
    assert pad_shares(0.035, 0.004, [0.017, 0.035, 0.053], [0.012] * 3) == pytest.approx([0, 1, 0])
    assert sum(pad_shares(0.026, 0.002, [0.017, 0.035], [0.012] * 2)) == pytest.approx(0.0)
    # Straddling two pads: symmetric halves of the part that falls on pads.
    left, right = pad_shares(0.026, 0.006, [0.017, 0.035], [0.012, 0.012])
    assert left == pytest.approx(right) and 0.0 < left < 0.5


def test_board_samples_are_quantised_clipped_and_zero_without_load(finger):
    skin = mars_skin(finger)
    board = skin.draw_board(np.random.default_rng(1))
    rng = np.random.default_rng(2)
    volts = board.sample(np.zeros(8), rng)
    lsb = 5.0 / 4095
    np.testing.assert_allclose(volts / lsb, np.round(volts / lsb), atol=1e-9)
    assert np.all(volts >= 0.0) and np.all(volts < 0.03)
    loaded = board.sample(np.full(8, 1e4), rng)
    np.testing.assert_allclose(loaded, 5.0)


# -------------------------------------------------------------- contact


def test_cylinder_contact_is_the_exact_segment_distance():
    cylinder = Cylinder((0.03, 0.02), 0.01)
    rng = np.random.default_rng(0)
    for _ in range(50):
        start, end = rng.uniform(-0.05, 0.08, 2), rng.uniform(-0.05, 0.08, 2)
        depth, px, pz, nx, nz = cylinder.contact(tuple(start), tuple(end), 0.004, 0.001)
        samples = start + np.linspace(0.0, 1.0, 20001)[:, None] * (end - start)
        nearest = np.min(np.linalg.norm(samples - np.array(cylinder.center_m), axis=1))
        assert depth == pytest.approx(0.01 - 0.001 + 0.004 - nearest, abs=1e-7)
        assert math.hypot(nx, nz) == pytest.approx(1.0)
        # The normal points from the axis to the phalanx point.
        offset = np.array([px, pz]) - np.array(cylinder.center_m)
        assert offset @ np.array([nx, nz]) == pytest.approx(np.linalg.norm(offset))


# ------------------------------------------------------ the plant's physics


def test_plant_follows_the_protocol_and_rejects_bad_commands(finger):
    plant = held(finger)
    assert isinstance(plant, Plant)
    observation = plant.observe()
    assert set(observation.signals) == {"fsr_voltage", "actuator_angle", "potentiometers"}
    assert observation["fsr_voltage"].shape == (8,)
    with pytest.raises(ControllerError):
        plant.apply(Command(np.array([math.nan])))
    with pytest.raises(ControllerError):
        plant.apply(Command(np.array([0.1, 0.2])))
    with pytest.raises(ConfigurationError, match="physics_step_s"):
        held(finger, physics_step_s=3e-4)
    with pytest.raises(ConfigurationError, match="base_rotation"):
        held(finger).set_base_motion((0.0, 0.0, 0.0), np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(ConfigurationError, match="base_acceleration"):
        held(finger).set_base_motion((0.0, math.nan, 0.0))


def test_transmission_parameters_are_validated():
    with pytest.raises(ConfigurationError, match="ratios"):
        Transmission(ratios=(0.5, 0.4, 0.2))
    with pytest.raises(ConfigurationError, match="static_nm"):
        Transmission(coulomb_nm=0.3, static_nm=0.2)
    with pytest.raises(ConfigurationError, match="spring_preload_nm"):
        Transmission(spring_preload_nm=(0.1, -0.1))
    with pytest.raises(ConfigurationError, match="mass_kg"):
        GraspedObject(BOTTLE, mass_kg=0.0)
    with pytest.raises(ConfigurationError, match="period_s"):
        FingerSensors(mars_skin(load_robot("mars_finger")), period_s=0.0)


def test_springs_keep_the_finger_straight_until_contact_then_it_wraps(finger):
    plant = held(finger)
    plant.apply(Command(np.array([0.8])))
    straight = []
    while plant.truth()["grasp_force"] == 0.0 and plant.time < 1.0:
        plant.advance(1e-3)
        straight.append(plant.truth()["q"])
    q_free = np.array(straight)
    assert q_free[-1, 0] > 0.05  # the proximal joint closed...
    assert np.max(np.abs(q_free[:, 1:])) < 0.01  # ...with joints 2, 3 on their stops
    truth = close(plant, 0.8, 1.0)
    forces = truth["contact_forces"]
    assert np.all(forces > 0.5)  # all three phalanges touch: the wrap
    assert truth["q"][1] > 0.5 and truth["q"][2] > 0.5
    assert forces[2] < forces[0]  # sec III: the distal force is the smallest


def test_static_grasp_balances_through_the_transmission_jacobian(finger, wrapped):
    """At rest: t (Ta - f) + springs + J^T F = g(q), with Pinocchio's Jacobians."""
    truth = wrapped.truth()
    q = truth["q"]
    assert np.max(np.abs(truth["dq"])) < 1e-6
    model, data = finger.model, finger.make_data()
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    contact = np.zeros(3)
    points = wrapped._contacts  # the plant's contact points and normals (true state)
    for joint, c in enumerate(points, start=1):
        jacobian = pin.getJointJacobian(model, data, joint, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        origin = data.oMi[joint].translation
        arm = np.array([c.px, 0.0, c.pz]) - origin
        linear = jacobian[:3] + np.cross(jacobian[3:].T, arm).T  # point velocity Jacobian
        contact += linear.T @ (c.force * np.array([c.nx, 0.0, c.nz]))
    tr = wrapped.transmission
    springs = -np.array(
        [
            0.0,
            tr.spring_preload_nm[0] + tr.spring_stiffness_nm_per_rad[0] * q[1],
            tr.spring_preload_nm[1] + tr.spring_stiffness_nm_per_rad[1] * q[2],
        ]
    )
    motor = tr.jacobian * (truth["applied_torque"] - truth["drive_friction"])
    gravity = pin.computeGeneralizedGravity(wrapped._model, wrapped._model.createData(), q)
    np.testing.assert_allclose(motor + springs + contact, gravity, atol=2e-3)


def test_zero_torque_after_closing_keeps_about_half_the_grasp(finger):
    """Sec IV-B: the drive is almost non-backdrivable."""
    plant = held(finger)
    grasp = close(plant, 0.8, 1.0)
    angle = plant.observe()["actuator_angle"][0]
    released = close(plant, 0.0, 1.0)
    ratio = released["grasp_force"] / grasp["grasp_force"]
    assert 0.4 < ratio < 0.7
    assert released["drive_angle"] < grasp["drive_angle"]  # it gave way a little...
    assert abs(plant.observe()["actuator_angle"][0] - angle) < 0.05  # ...then held
    # Without the drive's Coulomb friction the springs and the object backdrive it.
    free = held(finger, transmission=Transmission(coulomb_nm=0.0, static_nm=0.0))
    close(free, 0.8, 1.0)
    assert close(free, 0.0, 1.0)["grasp_force"] < 0.5 * released["grasp_force"]


def test_shape_adaptation_the_finger_moves_with_the_drive_locked(finger, wrapped):
    """The null space of the transmission: joints move while s = t . q stays put."""
    plant = held(finger, q0=wrapped.truth()["q"] * np.array([1.0, 0.5, 0.5]))
    before = plant.truth()
    plant.advance(0.2)  # zero torque: the drive sticks, the springs move the phalanges
    after = plant.truth()
    assert after["drive_angle"] == pytest.approx(before["drive_angle"], abs=1e-5)
    assert np.max(np.abs(after["q"] - before["q"])) > 0.01


def test_physics_step_converges(finger):
    forces = []
    for step in (1e-4, 5e-4):
        plant = held(finger, physics_step_s=step)
        forces.append(close(plant, 0.9, 0.8)["grasp_force"])
    assert forces[1] == pytest.approx(forces[0], rel=0.03)


def test_sensors_read_the_truth(finger, wrapped):
    observation, truth = wrapped.observe(), wrapped.truth()
    assert observation["actuator_angle"][0] == pytest.approx(truth["drive_angle"], abs=1e-4)
    np.testing.assert_allclose(observation["potentiometers"], truth["q"][1:], atol=3e-3)
    loaded = truth["taxel_forces"] > 0.5
    assert np.all(observation["fsr_voltage"][loaded] > 0.1)
    # The taxels sense most, not all, of the normal force (pads, oblique normals).
    assert 0.7 * truth["grasp_force"] < truth["sensed_force"] <= truth["grasp_force"]


def test_sensor_faults_are_injected_by_the_corrupt_hook(finger):
    def corrupt(t, readings):
        return {**readings, "fsr_voltage": np.full(8, np.nan)}

    sensors = FingerSensors(mars_skin(finger), corrupt=corrupt)
    plant = held(finger, sensors=sensors)
    plant.advance(2e-3)
    assert np.all(np.isnan(plant.observe()["fsr_voltage"]))
    assert np.all(np.isfinite(plant.observe()["potentiometers"]))


# ------------------------------------------------------- object and base


def test_an_unheld_object_falls_under_its_weight(finger):
    grasped = GraspedObject(BOTTLE, mass_kg=0.5)
    plant = UnderactuatedFinger(finger, grasped, base_rotation=HORIZONTAL_FINGER)
    plant.advance(0.1)
    truth = plant.truth()
    assert truth["axial_load"] == pytest.approx(0.5 * 9.81)
    # m x'' = m g - sigma2 x': LuGre without a normal load keeps its viscous term only.
    tau = 0.5 / grasped.friction.sigma2
    expected = 9.81 * tau * (0.1 - tau * (1.0 - math.exp(-0.1 / tau)))
    assert truth["slip"] == pytest.approx(expected, rel=0.02)


def test_base_acceleration_constant_function_or_set_each_step(finger):
    plant = held(finger)
    np.testing.assert_allclose(plant.effective_gravity, [0.0, 9.81, 0.0], atol=1e-12)
    plant.set_base_motion((0.0, 0.0, 4.0))  # the hand accelerates upwards
    np.testing.assert_allclose(plant.effective_gravity, [0.0, 13.81, 0.0], atol=1e-12)
    plant.set_base_motion(lambda t: (0.0, 0.0, 10.0 * t))
    plant.advance(0.1)
    assert plant.effective_gravity[1] == pytest.approx(9.81 + 10.0 * (0.1 - 5e-4))
    # An in-plane acceleration loads the phalanges through Pinocchio's gravity.
    upright = UnderactuatedFinger(finger, GraspedObject(BOTTLE, release_time_s=1e3))
    upright.set_base_motion((5.0, 0.0, 0.0))
    np.testing.assert_allclose(upright.effective_gravity, [-5.0, 0.0, -9.81], atol=1e-12)


def test_a_taper_makes_the_slip_unload_the_finger(finger):
    """Sec IV-C's signature: the object slips, the phalanx forces drop, the finger is still."""
    grasped = GraspedObject(BOTTLE, mass_kg=2.0, taper_rad=math.radians(2.0), release_time_s=1.0)
    plant = UnderactuatedFinger(finger, grasped, base_rotation=HORIZONTAL_FINGER)
    close(plant, 0.8, 0.99)
    before = close(plant, 0.6, 0.01)  # a torque inside the friction band: the drive sticks
    after = close(plant, 0.6, 0.05)
    assert after["slip"] - before["slip"] > 2e-3  # 2 kg is too heavy for this grasp
    assert after["sensed_force"] < before["sensed_force"] - 0.3
    assert after["drive_angle"] == pytest.approx(before["drive_angle"], abs=1e-5)


# ------------------------------------------------------------- for a carrier


def test_held_object_at_rest_is_the_cylinder_at_the_reference_point(finger):
    plant = held(finger)
    grip = plant.held_object()
    assert grip.mass == plant.grasped.mass_kg == 0.5
    # The object slides along its axis, the finger frame's y (its weight pulls it along
    # +y under HORIZONTAL_FINGER).
    np.testing.assert_array_equal(grip.axis, [0.0, 1.0, 0.0])
    assert np.linalg.norm(grip.axis) == 1.0
    np.testing.assert_array_equal(grip.centre, [BOTTLE.center_m[0], 0.0, BOTTLE.center_m[1]])
    np.testing.assert_array_equal(plant.reference_point, grip.centre)
    assert grip.held and grip.slip_acceleration == 0.0
    np.testing.assert_array_equal(plant.configuration(), plant.truth()["q"])
    assert plant.payload_model().nq == 0


def test_held_object_follows_the_slip_of_an_unheld_object(finger):
    grasped = GraspedObject(BOTTLE, mass_kg=0.5)
    plant = UnderactuatedFinger(finger, grasped, base_rotation=HORIZONTAL_FINGER)
    period = plant.sensors.period_s
    plant.advance(0.1 - period)
    before = plant.truth()["slip_rate"]
    plant.advance(period)
    truth, grip = plant.truth(), plant.held_object()
    assert truth["slip"] > 0.01
    np.testing.assert_allclose(
        grip.centre - plant.reference_point, truth["slip"] * grip.axis, rtol=0.0, atol=1e-12
    )
    assert grip.slip_acceleration == pytest.approx((truth["slip_rate"] - before) / period)
    assert grip.slip_acceleration == pytest.approx(
        (truth["axial_load"] - truth["axial_friction"]) / 0.5
    )
    assert 0.0 < grip.slip_acceleration < 9.81
    assert grip.held  # the model has no contact length along the axis


def test_a_uniformly_rotating_base_loads_the_object_at_its_centre(finger):
    w, m = 4.0, 0.5
    upright = UnderactuatedFinger(finger, GraspedObject(BOTTLE, release_time_s=1e3))
    r = upright.reference_point
    upright.set_base_motion((0.0, 0.0, 0.0), angular_velocity=(0.0, 0.0, w))
    expected = np.array([0.0, 0.0, -9.81]) + w**2 * np.array([r[0], r[1], 0.0])
    np.testing.assert_allclose(upright.effective_gravity, expected, rtol=0.0, atol=1e-12)
    assert close(upright, 0.0, 1e-3)["axial_load"] == 0.0  # r_y = 0: nothing along the axis
    # Finger plane horizontal, a turn about a tilted axis (a, b) in the y-z plane: the
    # centrifugal term |w|^2 r - w (w . r) has -a b r_z along the object's axis.
    a, b = 3.0, -4.0
    turning = held(finger)
    turning.set_base_motion((0.0, 0.0, 0.0), angular_velocity=(0.0, a, b))
    expected = np.array([(a * a + b * b) * r[0], 9.81 - a * b * r[2], a * a * r[2]])
    np.testing.assert_allclose(turning.effective_gravity, expected, rtol=0.0, atol=1e-12)
    axial = close(turning, 0.0, 1e-3)["axial_load"]
    assert axial == pytest.approx(m * (9.81 - a * b * r[2]), rel=1e-12)
    assert axial - m * 9.81 == pytest.approx(m * 12.0 * BOTTLE.center_m[1], rel=1e-9)
