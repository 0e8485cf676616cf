"""Seed 001's rig (Fig. 3): finger through Pinocchio, friction grasp, PES and FSR models."""

import math

import numpy as np
import pinocchio as pin
import pytest

from interact import Command, ConfigurationError, ControllerError, Plant, load_robot
from interact.friction import NormalLoadLuGre
from interact.sim.dubey_rig import (
    DubeyRig,
    GraspedObject,
    Perturbation,
    RigParameters,
    RigSensors,
    brass_bar,
    face_friction,
    steel_bar,
)
from interact.sim.rig import prismatic_axis

G = 9.81
LEVER = 0.0561


def hold(rig, torque, duration, period=0.01):
    rig.apply(Command(np.array([torque])))
    for _ in range(int(round(duration / period))):
        rig.advance(period)
    return rig.truth()


def test_the_rig_is_a_plant_whose_finger_comes_from_the_urdf_through_pinocchio():
    robot = load_robot("dubey_finger")
    rig = DubeyRig(robot, steel_bar())
    assert isinstance(rig, Plant)
    model = robot.model
    mass = pin.crba(model, model.createData(), pin.neutral(model))
    assert rig.finger_inertia == pytest.approx(mass[0, 0]) == pytest.approx(1e-3)
    assert rig.object_mass == pytest.approx(0.063)
    assert rig.torque_limit == pytest.approx(0.256)
    assert rig.drive_friction.fc == pytest.approx(0.005)
    assert rig.drive_damping == pytest.approx(0.03)
    # The brass bar replaces the URDF object's mass in the plant's own model copy.
    assert DubeyRig(robot, brass_bar()).object_mass == pytest.approx(0.075)
    assert robot.model.inertias[model.getJointId("slip_joint")].mass == pytest.approx(0.063)


def test_the_torque_limit_gives_the_papers_maximum_fingertip_force_of_3_33_n():
    rig = DubeyRig(grasped=brass_bar(), parameters=RigParameters(release_time_s=100.0))
    truth = hold(rig, 1.0, 2.0)  # saturated at the effort limit
    assert truth["applied_torque"] == pytest.approx(0.256)
    preload, coulomb, breakaway = 0.064, rig.drive_friction.fc, rig.drive_friction.fb
    # Pressing slowly against the gearhead's running friction: the paper's 3.33 N (sec 3).
    assert (rig.torque_limit - preload - coulomb) / LEVER == pytest.approx(3.33, abs=0.01)
    # Stalled after the touch, the force sits anywhere inside the gearhead's band.
    low, high = ((rig.torque_limit - preload + s * breakaway) / LEVER for s in (-1, 1))
    assert low <= truth["finger_force"] <= high


def test_a_stalled_finger_presses_with_torque_minus_spring_and_friction_over_the_lever():
    rig = DubeyRig(grasped=None)
    truth = hold(rig, 0.15, 3.0)
    angle = truth["finger_angle"]
    spring = 0.064 + 0.003 * angle
    lever = LEVER * math.cos(angle)
    # Closing onto the sensor, the gearhead friction holds back at most its break-away torque.
    assert (0.15 - spring - 0.0065) / lever <= truth["finger_force"] <= (0.15 - spring) / lever
    assert truth["support_force"] == truth["finger_force"]  # no object: the pad is on the PES


def test_the_gearhead_keeps_a_stalled_finger_where_it_is_inside_its_friction_band():
    rig = DubeyRig(grasped=None)
    pressed = hold(rig, 0.15, 2.0)["finger_force"]
    # Less torque, but by less than the band: the finger does not move back.
    assert hold(rig, 0.15 - 0.009, 1.0)["finger_force"] == pytest.approx(pressed, rel=1e-6)
    assert hold(rig, 0.15 - 0.03, 1.0)["finger_force"] < pressed - 0.2


@pytest.mark.parametrize("grasped", [steel_bar(), brass_bar()], ids=["steel", "brass"])
def test_the_object_holds_above_m_g_over_mu_s_and_slips_out_below_it(grasped):
    static_min = grasped.mass_kg * G / grasped.mu_static
    force_to_torque = LEVER  # the contact angle is ~0 for the bars
    results = {}
    for share in (1.08, 0.92):
        rig = DubeyRig(grasped=grasped, parameters=RigParameters(release_time_s=1.0))
        torque = 0.064 + 0.005 + share * static_min * force_to_torque
        truth = hold(rig, torque, 2.5)
        results[share] = truth
    held, lost = results[1.08], results[0.92]
    assert held["finger_force"] > static_min and held["slip"] < 5e-4
    # Held still: the two faces carry the weight between them (LuGre at rest).
    assert held["pad_friction"] + held["support_friction"] == pytest.approx(
        grasped.mass_kg * G, rel=1e-3
    )
    assert held["holding_capacity"] >= grasped.mass_kg * G
    assert lost["finger_force"] < static_min or lost["dropped"] == 1.0
    assert lost["dropped"] == 1.0 and lost["object_present"] == 0.0


def test_the_hand_holds_the_object_until_it_lets_go():
    rig = DubeyRig(
        grasped=steel_bar(), parameters=RigParameters(release_time_s=1.0, release_duration_s=0.5)
    )
    truth = hold(rig, 0.08, 0.9)
    assert truth["slip"] == 0.0 and truth["hand_support"] == pytest.approx(0.063 * G)
    truth = hold(rig, 0.08, 0.35)  # halfway through letting go, the hand still helps
    assert 0.0 < truth["hand_support"] < 0.063 * G


def test_base_acceleration_loads_the_object_through_pinocchio():
    upright = DubeyRig(grasped=steel_bar(), parameters=RigParameters(release_time_s=100.0))
    hold(upright, 0.15, 0.05)
    assert upright.truth()["gravity_load"] == pytest.approx(0.063 * G)
    # Accelerating upwards at g doubles the load; sideways towards the sensor presses it.
    lifted = DubeyRig(
        grasped=steel_bar(),
        base_acceleration=(0.0, 0.0, G),
        parameters=RigParameters(release_time_s=100.0),
    )
    hold(lifted, 0.15, 0.05)
    assert lifted.truth()["gravity_load"] == pytest.approx(2 * 0.063 * G)
    sideways = DubeyRig(
        grasped=steel_bar(),
        base_acceleration=lambda t: (-10.0, 0.0, 0.0),
        parameters=RigParameters(release_time_s=100.0),
    )
    truth = hold(sideways, 0.15, 2.0)
    assert truth["support_force"] - truth["finger_force"] == pytest.approx(0.063 * 10.0, rel=1e-6)
    # Set each control period, as an arm carrying the rig would.
    sideways.set_base_motion((0.0, 0.0, 0.0))
    truth = hold(sideways, 0.15, 0.02)
    assert truth["support_force"] == pytest.approx(truth["finger_force"])
    tilted = DubeyRig(
        grasped=steel_bar(),
        base_rotation=pin.utils.rotate("y", math.pi / 2),
        parameters=RigParameters(release_time_s=100.0),
    )
    hold(tilted, 0.15, 0.02)
    assert abs(tilted.truth()["gravity_load"]) < 1e-9  # lying on its side: no load along the slip


def test_the_slip_signal_grows_in_amplitude_and_frequency_with_the_slip_rate():
    sensors = RigSensors()
    amplitudes = [sensors.slip_amplitude(v, 1.2) for v in (0.0, 1e-4, 1e-3, 1e-2, 0.1)]
    assert amplitudes[0] == 0.0 and np.all(np.diff(amplitudes) > 0)
    assert amplitudes[1] == pytest.approx(0.2 * 1.2 * (1 - math.exp(-0.01)))  # 2.4 mN at 0.1 mm/s
    assert amplitudes[-1] < 0.2 * 1.2
    assert sensors.slip_amplitude(0.01, 0.0) == 0.0  # no contact, no signal
    frequencies = [sensors.slip_frequency(v) for v in (0.0, 1e-4, 1e-3, 1.0)]
    assert frequencies == pytest.approx([200.0, 220.0, 400.0, 800.0])


def test_the_pes_saturates_at_its_narrow_range_and_is_quantised():
    rig = DubeyRig(grasped=None, sensors=RigSensors(pes_noise_n=0.0))
    hold(rig, 0.25, 2.0)
    samples = rig.observe()["pes_samples"]
    support = rig.truth()["support_force"]
    assert support > 2.5
    assert samples[-1] == pytest.approx(1.7 * math.tanh(support / 1.7), abs=1.7 / 2**12)
    assert np.all(samples <= 1.7)
    steps = samples / (1.7 / 2**12)
    np.testing.assert_allclose(steps, np.round(steps), atol=1e-6)


def test_the_fsr_reads_most_of_a_step_at_once_and_creeps_to_the_rest():
    rig = DubeyRig(grasped=None, sensors=RigSensors(fsr_noise_n=0.0))
    hold(rig, 0.15, 2.0)
    force = rig.truth()["finger_force"]
    readings = []
    for _ in range(30):
        hold(rig, 0.15, 0.1)
        readings.append(float(rig.observe()["fsr_force"]))
    assert readings[-1] == pytest.approx(force, rel=0.002)  # steady after ~2.5 s (sec 5)
    rig = DubeyRig(grasped=None, sensors=RigSensors(fsr_noise_n=0.0))
    while rig.truth()["finger_force"] == 0.0:
        hold(rig, 0.15, 0.01)
    hold(rig, 0.15, 0.15)  # 0.15 s after the touch: the fast part is in, the creep is not
    early = float(rig.observe()["fsr_force"]) / rig.truth()["finger_force"]
    assert 0.88 < early < 0.95


def test_observations_carry_a_window_of_pes_samples_and_a_running_count():
    rig = DubeyRig(grasped=None, sensors=RigSensors(pes_window=50))
    first = rig.observe()
    assert first["pes_samples"].shape == (50,) and float(first["pes_sample_count"]) == 0.0
    rig.advance(0.01)
    observation = rig.observe()
    assert float(observation["pes_sample_count"]) == 20.0  # 2 kHz
    assert observation.fresh == {"fsr_force", "pes_samples", "pes_sample_count"}
    assert set(rig.truth()) >= {"finger_force", "support_force", "slip", "slip_rate", "q"}


def test_pulls_are_plateaus_with_raised_cosine_edges_and_slip_the_object():
    pull = Perturbation(1.0, 1.0, 0.5, normal_n=0.2, ramp_s=0.1)
    assert pull.profile(0.99) == 0.0 and pull.profile(1.5) == 1.0 and pull.profile(2.01) == 0.0
    assert pull.profile(1.05) == pytest.approx(0.5)
    torque = 0.069 + 1.4 * LEVER  # about 1.43 N: holds 0.838 N of weight and pull at rest
    for tangential, held in ((0.15, True), (0.3, False)):
        rig = DubeyRig(
            grasped=steel_bar(),
            perturbations=[Perturbation(2.0, 0.5, tangential, 0.2)],
            parameters=RigParameters(release_time_s=0.5),
        )
        hold(rig, torque, 2.25)
        truth = rig.truth()
        if held:
            assert truth["pull_tangential"] == pytest.approx(tangential)
            # The push loads the sensor, not the pad, and adds the support's friction.
            assert truth["support_force"] - truth["finger_force"] == pytest.approx(0.2)
            assert truth["slip"] < 2e-4
        else:
            assert truth["dropped"] == 1.0


def test_commands_are_checked_and_saturated():
    rig = DubeyRig()
    with pytest.raises(ControllerError, match="shape"):
        rig.apply(Command(np.array([0.1, 0.2])))
    with pytest.raises(ControllerError, match="finite"):
        rig.apply(Command(np.array([math.nan])))
    rig.apply(Command(np.array([-5.0])))
    assert rig.truth()["applied_torque"] == pytest.approx(-0.256)


def test_bad_settings_are_rejected_with_the_parameter_named():
    with pytest.raises(ConfigurationError, match="pad_stiffness_n_per_m"):
        RigParameters(pad_stiffness_n_per_m=-1.0)
    with pytest.raises(ConfigurationError, match="drive_static_ratio"):
        RigParameters(drive_static_ratio=0.5)
    with pytest.raises(ConfigurationError, match="pes_bits"):
        RigSensors(pes_bits=0)
    with pytest.raises(ConfigurationError, match="fsr_creep_fraction"):
        RigSensors(fsr_creep_fraction=1.5)
    with pytest.raises(ConfigurationError, match="mass_kg"):
        GraspedObject("x", 0.0, 0.01, face_friction(0.2, 0.2), face_friction(0.2, 0.2))
    with pytest.raises(ConfigurationError, match="pad_friction"):
        GraspedObject("x", 0.1, 0.01, "rubber", face_friction(0.2, 0.2))
    with pytest.raises(ConfigurationError, match="ramp_s"):
        Perturbation(1.0, 0.1, 0.2, ramp_s=0.1)
    with pytest.raises(ConfigurationError, match="static_to_kinetic"):
        steel_bar(static_to_kinetic=0.9)
    with pytest.raises(ConfigurationError, match="base_acceleration"):
        DubeyRig(base_acceleration=(0.0, 0.0))
    with pytest.raises(ConfigurationError, match="base_rotation"):
        DubeyRig(base_rotation=np.ones((3, 3)))
    with pytest.raises(ConfigurationError, match="robot"):
        DubeyRig(load_robot("otoole_gripper"))
    assert isinstance(face_friction(0.26, 0.27), NormalLoadLuGre)


# ------------------------------------------------------------- for a carrier


def test_held_object_at_rest_is_the_bar_on_the_slip_joint_at_the_reference_point():
    robot = load_robot("dubey_finger")
    rig = DubeyRig(robot, brass_bar())
    held = rig.held_object()
    assert held.mass == rig.object_mass == pytest.approx(0.075)
    # The URDF's slip joint moves the bar along -z: the slip is positive downwards.
    down = np.array([0.0, 0.0, -1.0])
    np.testing.assert_allclose(prismatic_axis(robot.model, "slip_joint"), down, atol=1e-15)
    np.testing.assert_allclose(held.axis, down, atol=1e-15)
    assert np.linalg.norm(held.axis) == pytest.approx(1.0, abs=1e-15)
    # At zero slip the bar's centre is the reference point of the rotation terms.
    np.testing.assert_allclose(held.centre, [0.0038, 0.0, -LEVER], atol=1e-12)
    np.testing.assert_array_equal(held.centre, rig.reference_point)
    assert held.held and held.slip_acceleration == 0.0
    np.testing.assert_array_equal(rig.configuration(), rig.truth()["q"])
    assert rig.payload_model().nq == 0
    assert not DubeyRig(robot, None).held_object().held  # no object: nothing to carry


def test_held_object_follows_the_slip_and_is_lost_past_the_grip_length():
    p = RigParameters(release_duration_s=0.1)
    rig = DubeyRig(grasped=steel_bar(), parameters=p)
    h = rig.physics_step_s
    reference = rig.reference_point
    # Motor off: the finger stays open, the hand lets go and the bar slides out.
    for _ in range(2000):
        before = rig.truth()["slip_rate"]
        rig.advance(h)
        truth, held = rig.truth(), rig.held_object()
        np.testing.assert_allclose(
            held.centre - reference, truth["slip"] * held.axis, rtol=0.0, atol=1e-12
        )
        if truth["dropped"]:
            break
        assert held.held
        assert held.slip_acceleration == pytest.approx((truth["slip_rate"] - before) / h)
    assert truth["slip"] > p.grip_length_m and not held.held
    assert held.centre[2] < reference[2] - p.grip_length_m  # it moved down
    assert 0.5 * G < abs(truth["slip_rate"] - before) / h <= G  # falling almost freely
    rig.advance(0.01)
    assert not rig.held_object().held and rig.held_object().slip_acceleration == 0.0


def test_a_uniformly_rotating_base_loads_the_bar_at_its_centre():
    w, m = 4.0, 0.063
    parameters = RigParameters(release_time_s=100.0)  # the hand holds it; the finger is open
    about_z = DubeyRig(grasped=steel_bar(), parameters=parameters)
    r = about_z.reference_point
    about_z.set_base_motion((0.0, 0.0, 0.0), angular_velocity=(0.0, 0.0, w))
    expected = np.array([0.0, 0.0, -G]) + w**2 * np.array([r[0], r[1], 0.0])
    np.testing.assert_allclose(about_z.effective_gravity, expected, rtol=0.0, atol=1e-12)
    truth = hold(about_z, 0.0, 0.01)
    # The centrifugal push along the normal presses the bar on the sensor: m w^2 r_x.
    assert truth["finger_force"] == 0.0
    assert truth["support_force"] == pytest.approx(m * w**2 * r[0], rel=1e-9)
    assert truth["gravity_load"] == pytest.approx(m * G, rel=1e-12)
    # About x the centrifugal term at r_z < 0 pulls along the slip: m (g + w^2 |r_z|).
    about_x = DubeyRig(grasped=steel_bar(), parameters=parameters)
    about_x.set_base_motion((0.0, 0.0, 0.0), angular_velocity=(w, 0.0, 0.0))
    np.testing.assert_allclose(
        about_x.effective_gravity, [0.0, 0.0, -G + w**2 * r[2]], rtol=0.0, atol=1e-12
    )
    truth = hold(about_x, 0.0, 0.01)
    assert truth["gravity_load"] == pytest.approx(m * (G - w**2 * r[2]), rel=1e-9)
    assert truth["hand_support"] == pytest.approx(truth["gravity_load"])
