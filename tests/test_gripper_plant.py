"""The gripper plant of seed 000: URDF through Pinocchio, eq 1-4, backlash, delay, sensors."""

import math

import numpy as np
import pytest
from helpers import plant_with

from interact import ConfigurationError, ControllerError, Plant, load_robot
from interact.sim.gripper_plant import (
    GripperParameters,
    GripperPlant,
    SlipSensors,
    otoole_gripper,
    table2_friction,
)
from interact.types import Command

G = 9.81


def held(plant: GripperPlant, torque: float, duration: float, period: float = 1e-4) -> None:
    """Apply a constant torque for ``duration`` seconds, one command per period."""
    for _ in range(int(round(duration / period))):
        plant.apply(Command(np.array([torque])))
        plant.advance(period)


def test_the_urdf_gives_table2_inertias_damping_and_contact_radius_through_pinocchio():
    robot = load_robot("otoole_gripper")
    mass = robot.mass_matrix(robot.neutral())
    np.testing.assert_allclose(mass, np.diag([0.05, 0.3]), atol=1e-12)
    plant = GripperPlant(robot, table2_friction())
    assert plant.finger_inertia == pytest.approx(0.05)
    assert plant.object_mass == pytest.approx(0.3)
    assert plant.finger_damping == pytest.approx(1.0)
    assert plant.contact_radius == pytest.approx(0.1)
    assert plant.torque_limit == pytest.approx(100.0)
    assert isinstance(plant, Plant)


def test_variants_change_the_pinocchio_inertias_not_the_shipped_model():
    robot = otoole_gripper(finger_inertia=0.1, object_mass=1.0)
    np.testing.assert_allclose(robot.mass_matrix(robot.neutral()), np.diag([0.1, 1.0]), atol=1e-12)
    nominal = otoole_gripper()
    np.testing.assert_allclose(nominal.mass_matrix(nominal.neutral()), np.diag([0.05, 0.3]))
    with pytest.raises(ConfigurationError, match="finger_inertia"):
        otoole_gripper(finger_inertia=-1.0)


def test_the_held_grasp_starts_at_half_a_newton_and_does_not_slip_before_release():
    plant = plant_with(release_time_s=0.05)
    held(plant, 0.0, 0.04)
    truth = plant.truth()
    assert truth["normal_force"] == pytest.approx(0.5, rel=1e-3)
    assert truth["slip"] == 0.0 and truth["slip_rate"] == 0.0


def test_a_weak_grip_lets_the_object_slide_at_g_minus_sliding_friction():
    plant = plant_with(release_time_s=0.0)
    held(plant, 0.0, 0.02)
    truth = plant.truth()
    # Eq 3 with N = 0.5 N and sliding friction mu_d N + sigma2 v (v ~ 0.17 m/s).
    expected = G - (0.6 * 0.5 + 1.0 * truth["slip_rate"]) / 0.3
    assert truth["slip_acceleration"] == pytest.approx(expected, rel=0.02)


def test_a_firm_grip_holds_the_object_in_presliding():
    # 8 N is above M g / mu_s = 3.7 N and M g / mu_d = 4.9 N: the bristles take the weight.
    plant = plant_with(release_time_s=0.0, initial_contact_force_n=8.0)
    held(plant, 0.0, 0.2)
    truth = plant.truth()
    assert abs(truth["slip"]) < 1e-4  # presliding: M g / sigma0 = 29 um plus the transient
    assert abs(truth["slip_rate"]) < 1e-3
    assert truth["friction_force"] == pytest.approx(0.3 * G, rel=1e-2)


def test_eq1_free_finger_matches_the_closed_form_response():
    # No contact (theta0 far beyond the finger), no backlash, no delay: J w' + D w = tau.
    plant = plant_with(
        contact_angle_rad=0.5,
        initial_contact_force_n=0.0,
        backlash_rad=0.0,
        output_delay_s=0.0,
        release_time_s=1.0,
        physics_step_s=1e-5,
    )
    start = plant.truth()["finger_angle"]
    held(plant, 2.0, 0.1)
    t, tau, inertia, damping = 0.1, 2.0, 0.05, 1.0
    rate = tau / damping * (1.0 - math.exp(-damping * t / inertia))
    angle = tau / damping * (t - inertia / damping * (1.0 - math.exp(-damping * t / inertia)))
    truth = plant.truth()
    assert truth["finger_rate"] == pytest.approx(rate, rel=1e-3)
    assert truth["finger_angle"] - start == pytest.approx(angle, rel=1e-3)


def test_the_torque_acts_after_the_output_delay():
    plant = plant_with(output_delay_s=1e-3, release_time_s=1.0)
    start = plant.truth()["drive_angle"]
    held(plant, 10.0, 0.9e-3)
    assert plant.truth()["applied_torque"] == 0.0
    assert plant.truth()["drive_angle"] == pytest.approx(start, abs=1e-9)
    held(plant, 10.0, 0.3e-3)
    assert plant.truth()["applied_torque"] == 10.0
    assert plant.truth()["drive_angle"] > start


def test_the_motor_saturates_at_the_effort_limit():
    plant = plant_with(output_delay_s=0.0, release_time_s=1.0)
    held(plant, 1e4, 1e-3)
    truth = plant.truth()
    assert truth["applied_torque"] == 100.0 and truth["saturated"] == 1.0
    rig = plant_with(output_delay_s=0.0, release_time_s=1.0, torque_limit_nm=60.0)
    held(rig, -1e4, 1e-3)
    assert rig.truth()["applied_torque"] == -60.0


def test_backlash_keeps_the_finger_still_until_the_drive_crosses_the_gap():
    plant = plant_with(backlash_rad=2e-3, output_delay_s=0.0, release_time_s=1.0)
    finger = plant.truth()["finger_angle"]
    # Open slowly: the drive leaves the closing flank and crosses the 2 mrad gap first.
    travelled = []
    for _ in range(800):
        held(plant, -0.2, 1e-4)
        truth = plant.truth()
        travelled.append((finger - truth["drive_angle"] + 1e-3, finger - truth["finger_angle"]))
    gap, moved = np.array(travelled).T
    assert gap.max() > 3e-3  # the drive crossed the whole gap and went on
    np.testing.assert_array_equal(moved[gap < 2e-3 - 1e-9], 0.0)
    np.testing.assert_allclose(moved, np.maximum(gap - 2e-3, 0.0), atol=1e-9)


def test_gravity_and_base_acceleration_drive_the_slip_through_pinocchio():
    robot, friction = otoole_gripper(), table2_friction()
    upright = GripperPlant(robot, friction)
    assert upright.truth()["slip_drive_force"] == pytest.approx(0.3 * G)  # before any step
    held(upright, 0.0, 1e-4)
    assert upright.truth()["slip_drive_force"] == pytest.approx(0.3 * G)
    lifting = GripperPlant(robot, friction, base_acceleration=(0.0, 0.0, 5.0))
    held(lifting, 0.0, 1e-4)
    assert lifting.truth()["slip_drive_force"] == pytest.approx(0.3 * (G + 5.0))
    # Tilted by 60 deg about x: alpha = cos(60 deg) of eq 4.
    c, s = math.cos(math.pi / 3), math.sin(math.pi / 3)
    tilted = GripperPlant(robot, friction, base_rotation=[[1, 0, 0], [0, c, -s], [0, s, c]])
    held(tilted, 0.0, 1e-4)
    assert tilted.truth()["slip_drive_force"] == pytest.approx(0.3 * G * 0.5)
    # A function of time, then a signal set between periods (the arm driving it).
    timed = GripperPlant(robot, friction, base_acceleration=lambda t: (0.0, 0.0, 100.0 * t))
    held(timed, 0.0, 0.01)
    assert timed.truth()["slip_drive_force"] == pytest.approx(0.3 * (G + 100.0 * 0.01), rel=1e-2)
    timed.set_base_motion((0.0, 0.0, -G))  # free fall: nothing drives the slip
    held(timed, 0.0, 1e-4)
    assert timed.truth()["slip_drive_force"] == pytest.approx(0.0, abs=1e-12)


def test_rig_sensors_sample_at_1_khz_quantise_and_omit_rates():
    sensors = SlipSensors(
        period_s=1e-3, angle_resolution_rad=3.14e-7, slip_resolution_m=4e-5, rates=False
    )
    plant = plant_with(release_time_s=0.0, sensors=sensors)
    first = plant.observe()
    assert set(first.signals) == {"finger_angle", "slip"}
    fresh = []
    for _ in range(30):
        plant.apply(Command(np.array([0.0])))
        plant.advance(1e-4)
        observation = plant.observe()
        fresh.append(observation.is_fresh("slip"))
    assert sum(fresh) == 3 and fresh[9] and fresh[19] and fresh[29]
    reading = float(observation["slip"])
    assert reading / 4e-5 == pytest.approx(round(reading / 4e-5), abs=1e-9)
    angle = float(observation["finger_angle"])
    assert angle / 3.14e-7 == pytest.approx(round(angle / 3.14e-7), abs=1e-6)
    assert abs(reading - plant.truth()["slip"]) <= 2e-5 + 1e-12  # sampled at this instant


def test_truth_carries_a_replayable_configuration_and_the_contact():
    plant = plant_with()
    truth = plant.truth()
    np.testing.assert_allclose(truth["q"], [truth["finger_angle"], truth["slip"]])
    assert truth["contact_point"].shape == (2,) and truth["contact_force"].shape == (2,)
    assert truth["contact_point"][0] == pytest.approx(0.1 * math.sin(truth["finger_angle"]))


@pytest.mark.parametrize(
    "field, value",
    [
        ("contact_stiffness_n_per_m", 0.0),
        ("backlash_rad", -1e-3),
        ("output_delay_s", float("nan")),
        ("physics_step_s", 0.0),
        ("torque_limit_nm", -5.0),
    ],
)
def test_bad_parameters_raise_configuration_errors_naming_them(field, value):
    with pytest.raises(ConfigurationError, match=field):
        GripperParameters(**{field: value})


def test_bad_commands_and_inputs_are_refused():
    plant = plant_with()
    with pytest.raises(ControllerError, match="not finite"):
        plant.apply(Command(np.array([np.nan])))
    with pytest.raises(ControllerError, match="shape"):
        plant.apply(Command(np.zeros(2)))
    with pytest.raises(ConfigurationError, match="base_acceleration"):
        plant.set_base_motion((0.0, 1.0))
    with pytest.raises(ConfigurationError, match="base_rotation"):
        plant.set_base_motion((0.0, 0.0, 0.0), rotation=np.ones((3, 3)))
    with pytest.raises(ConfigurationError, match="friction"):
        GripperPlant(otoole_gripper(), friction=None)
    with pytest.raises(ConfigurationError, match="finger_joint"):
        GripperPlant(load_robot("smart3s2"), table2_friction())
    with pytest.raises(ConfigurationError, match="period_s"):
        SlipSensors(period_s=0.0)


def test_the_palm_stops_an_object_pushed_into_the_hand():
    # the base accelerates downwards at 2 g: the object's effective gravity points into the hand
    plant = GripperPlant(
        otoole_gripper(),
        table2_friction(),
        GripperParameters(palm_gap_m=0.004),
        base_acceleration=(0.0, 0.0, -2.0 * 9.81),
    )
    for _ in range(400):
        plant.apply(Command(np.array([0.0])))
        plant.advance(1e-3)
    truth = plant.truth()
    assert truth["slip"] == pytest.approx(-0.004, abs=1e-12)
    assert truth["slip_rate"] == 0.0 and truth["slip_acceleration"] == 0.0
    assert plant.held_object().slip_acceleration == 0.0
