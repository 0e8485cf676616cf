"""The mounted plant: an end effector on an arm frame, coupled both ways through Pinocchio."""

import math

import numpy as np
import pinocchio as pin
import pytest

from interact import ConfigurationError, ControllerError, load_robot
from interact.sim.base_motion import GRAVITY_WORLD
from interact.sim.contact import PenaltyContact
from interact.sim.dubey_rig import DubeyRig, brass_bar
from interact.sim.gripper_plant import (
    GripperParameters,
    GripperPlant,
    otoole_gripper,
    table2_friction,
)
from interact.sim.mounted import (
    HELD_OBJECT_FRAME,
    MOUNT_BASE_FRAME,
    MountedPlant,
    carrying_robot,
    frame_motion,
    placement_for,
)
from interact.sim.obstacles import Environment, HalfPlane
from interact.types import Command

Q0 = np.radians([120.0, -60.0, 120.0])


def _gripper(release: float = 0.0) -> GripperPlant:
    return GripperPlant(
        otoole_gripper(), table2_friction(), GripperParameters(release_time_s=release)
    )


def _still_plant(release: float = 1.0, **options) -> MountedPlant:
    # no joint friction and no stops: the held arm's torque balance is gravity alone
    arm = load_robot("smart3s2")
    options.setdefault("placement", placement_for(arm, "tip", Q0))  # the gripper upright
    return MountedPlant(
        arm,
        _gripper(release),
        q0=Q0,
        coulomb_friction=False,
        viscous_friction=False,
        joint_stops=False,
        **options,
    )


def _reference_gravity_torque(plant: MountedPlant) -> np.ndarray:
    """Gravity torque of the arm with the whole rig URDF appended, joints at their values."""
    arm = load_robot("smart3s2")
    rig = plant.end_effector
    full = pin.appendModel(arm.model, rig.robot.model, arm.frame_id("tip"), plant.placement)
    q = np.concatenate([Q0, rig.configuration()])
    return pin.computeGeneralizedGravity(full, full.createData(), q)[:3]


@pytest.mark.parametrize("turned", [False, True])
def test_a_held_gripper_at_rest_needs_the_gravity_torque_of_gripper_and_object(turned):
    placement = pin.SE3(pin.utils.rotate("x", 0.7) @ pin.utils.rotate("z", 0.3), np.ones(3) * 0.02)
    plant = _still_plant(**({"placement": placement} if turned else {}))
    arm = load_robot("smart3s2")
    bare = pin.computeGeneralizedGravity(arm.model, arm.model.createData(), Q0)
    needed = _reference_gravity_torque(plant)
    extra = needed - bare
    assert np.linalg.norm(extra) > 1.0  # the gripper and the object weigh on the arm
    plant.apply(Command(np.concatenate([needed, [0.0]])))
    plant.advance(plant.step_s)
    # one semi-implicit Euler step from rest: M (v+ / dt) is the unbalanced torque
    mass = plant.robot.mass_matrix(Q0)
    unbalanced = mass @ plant.arm.v / plant.arm.physics_dt
    assert np.linalg.norm(unbalanced) <= 1e-3 * np.linalg.norm(extra)


def test_without_the_objects_share_the_arm_would_not_balance():
    plant = _still_plant()
    needed = _reference_gravity_torque(plant)
    arm = load_robot("smart3s2")
    rig_only = pin.appendModel(
        arm.model, plant.end_effector.payload_model(), arm.frame_id("tip"), plant.placement
    )
    payload = pin.computeGeneralizedGravity(rig_only, rig_only.createData(), Q0)
    plant.apply(Command(np.concatenate([payload, [0.0]])))
    plant.advance(plant.step_s)
    mass = plant.robot.mass_matrix(Q0)
    unbalanced = mass @ plant.arm.v / plant.arm.physics_dt
    # what is missing is the object's weight torque
    np.testing.assert_allclose(unbalanced, payload - needed, rtol=1e-6, atol=1e-9)


def test_a_uniformly_rotating_base_feels_the_centrifugal_term_in_closed_form():
    plant = _still_plant()
    model, data = plant.robot.model, plant.robot.make_data()
    omega = 2.5
    q = np.radians([90.0, 0.0, 0.0])  # the arm straight out along world x
    v = np.array([omega, 0.0, 0.0])  # joint 1 turning uniformly (about world y)
    motion = frame_motion(model, data, plant.base_frame, q, v, np.zeros(3))
    # closed form: a point at distance rho from the joint-1 axis accelerates at
    # omega^2 rho towards it; the base's angular velocity is omega about the axis
    axis_point = np.asarray(data.oMi[1].translation)
    axis = np.array([0.0, 1.0, 0.0])
    rho = motion.position - axis_point
    rho -= (rho @ axis) * axis
    np.testing.assert_allclose(motion.acceleration, -(omega**2) * rho, atol=1e-9)
    np.testing.assert_allclose(motion.rotation @ motion.angular_velocity, omega * axis, atol=1e-12)
    np.testing.assert_allclose(motion.angular_acceleration, np.zeros(3), atol=1e-12)
    # the rig's effective gravity at its object: R^T (g - a_point), a_point centripetal
    rig = plant.end_effector
    rig.set_base_motion(motion.acceleration, motion.rotation, motion.angular_velocity)
    point_world = motion.position + motion.rotation @ rig.reference_point
    rho_point = point_world - axis_point
    rho_point -= (rho_point @ axis) * axis
    expected = motion.rotation.T @ (GRAVITY_WORLD + omega**2 * rho_point)
    np.testing.assert_allclose(rig.effective_gravity, expected, atol=1e-9)


def test_the_rig_is_driven_by_the_mounts_pinocchio_motion_each_step():
    plant = _still_plant(release=0.0)
    rng = np.random.default_rng(3)
    plant.reset(Q0, rng.normal(0.0, 0.5, 3))
    plant.apply(Command(np.concatenate([rng.normal(0.0, 30.0, 3), [0.0]])))
    q, v = plant.arm.q, plant.arm.v
    plant.advance(plant.step_s)
    a = (plant.arm.v - v) / plant.step_s
    expected = frame_motion(plant.robot.model, plant.robot.make_data(), plant.base_frame, q, v, a)
    base = plant.end_effector.base_motion
    np.testing.assert_allclose(base.rotation, expected.rotation, atol=1e-12)
    np.testing.assert_allclose(
        base.at(0.0), expected.rotation.T @ (GRAVITY_WORLD - expected.acceleration), atol=1e-9
    )
    np.testing.assert_allclose(base.angular_velocity, expected.angular_velocity, atol=1e-12)
    truth = plant.truth()
    np.testing.assert_allclose(truth["mount.acceleration"], expected.acceleration, atol=1e-12)


def test_the_carrying_model_appends_the_payload_beyond_the_sensor():
    arm = load_robot("smart3s2")
    rig = _gripper()
    robot = carrying_robot(arm, rig, "tip", pin.SE3.Identity())
    assert robot.nv == arm.nv
    assert robot.model.existFrame(MOUNT_BASE_FRAME)
    added = pin.computeTotalMass(robot.model) - pin.computeTotalMass(arm.model)
    # the finger rides on the arm; the object is carried by the grip's forces
    assert added == pytest.approx(0.05, abs=1e-12)


def test_observation_and_truth_are_namespaced():
    plant = _still_plant()
    observation = plant.observe()
    assert {"arm.q", "arm.dq", "arm.wrench", "gripper.slip", "gripper.finger_angle"} <= set(
        observation.signals
    )
    assert "q" not in observation.signals
    assert all(name.startswith(("arm.", "gripper.")) for name in observation.fresh)
    truth = plant.truth()
    assert truth["object.held"] == 1.0
    np.testing.assert_allclose(truth["object.load"], 0.3 * GRAVITY_WORLD, atol=1e-12)


def test_a_dropped_object_loads_the_arm_no_more():
    plant = _still_plant(release=0.0)
    hold = _reference_gravity_torque(plant)
    np.testing.assert_allclose(plant.end_effector.effective_gravity, GRAVITY_WORLD, atol=1e-12)
    for _ in range(400):  # the arm held, the motor off: the object slides out of the grip
        plant.apply(Command(np.concatenate([hold, [0.0]])))
        plant.advance(1e-3)
        if plant.truth()["object.held"] == 0.0:
            break
    truth = plant.truth()
    assert truth["gripper.slip"] >= 0.03 and truth["object.held"] == 0.0
    np.testing.assert_array_equal(truth["object.load"], np.zeros(3))
    assert not np.any(plant.arm.external_wrenches)


def test_bad_commands_steps_and_names_are_refused():
    plant = _still_plant()
    with pytest.raises(ControllerError, match="1 end-effector torque"):
        plant.apply(Command(np.zeros(3)))
    with pytest.raises(ControllerError):
        plant.apply(Command(np.array([0.0, 0.0, math.nan, 0.0])))
    with pytest.raises(ConfigurationError, match="duration"):
        plant.advance(1.5 * plant.step_s)
    with pytest.raises(ConfigurationError, match="effector_name"):
        MountedPlant(load_robot("smart3s2"), _gripper(), effector_name="arm")
    with pytest.raises(ConfigurationError, match="physics_dt"):
        MountedPlant(load_robot("smart3s2"), _gripper(), physics_dt=0.7e-4)


def test_a_held_object_pressed_on_a_surface_feels_the_contact_along_its_slip_axis():
    arm = load_robot("smart3s2")
    rig = _gripper(release=0.0)
    placement = placement_for(arm, "tip", Q0)
    probe = MountedPlant(arm, _gripper(), placement=placement, q0=Q0)
    bottom = probe.robot.model.frames[probe.robot.frame_id(HELD_OBJECT_FRAME)]
    data = probe.robot.make_data()
    pin.framesForwardKinematics(probe.robot.model, data, Q0)
    centre = data.oMf[probe.robot.frame_id(HELD_OBJECT_FRAME)].translation
    assert bottom.name == HELD_OBJECT_FRAME
    surface = centre[2] - 0.03 + 0.002  # 2 mm into a table under the object's lower end
    plant = MountedPlant(
        arm,
        rig,
        placement=placement,
        q0=Q0,
        environment=Environment((HalfPlane([0.0, surface], [0.0, 1.0]),)),
        contact_frame=HELD_OBJECT_FRAME,
        contact=PenaltyContact(wheel_radius=0.03),
    )
    fx, fz = plant.arm.contact_state[:2]
    assert fz > 10.0  # the table pushes the object up
    plant.apply(Command(np.zeros(4)))
    plant.advance(plant.step_s)
    fx, fz = plant.arm.contact_state[:2]
    axis = rig.held_object().axis
    push = (plant.truth()["mount.rotation"].T @ np.array([fx, 0.0, fz])) @ axis
    assert push == pytest.approx(-fz, rel=1e-6)  # the gripper upright, its slip axis down
    gravity = rig.object_mass * float(rig.effective_gravity @ axis)
    assert rig.truth()["slip_drive_force"] == pytest.approx(gravity + push, rel=1e-9)


def test_a_rig_that_models_no_force_on_its_object_cannot_press_it():
    with pytest.raises(ConfigurationError, match="contact_frame"):
        MountedPlant(
            load_robot("smart3s2"),
            DubeyRig(grasped=brass_bar()),
            q0=Q0,
            contact_frame=HELD_OBJECT_FRAME,
        )


@pytest.mark.parametrize("name, frame", [("panda", "panda_hand_tcp"), ("ur5", "tool0")])
def test_any_arm_frame_carries_a_gripper_with_its_gravity_torque(name, frame):
    arm = load_robot(name)
    q = arm.neutral() + 0.3
    placement = placement_for(arm, frame, q)
    plant = MountedPlant(
        arm,
        _gripper(release=1.0),
        frame,
        placement,
        q0=q,
        contact_frame=frame,
        sensor_frame=frame,
        coulomb_friction=False,
        viscous_friction=False,
        joint_stops=False,
    )
    full = pin.appendModel(
        arm.model, plant.end_effector.robot.model, arm.frame_id(frame), placement
    )
    q_full = np.concatenate([q, plant.end_effector.configuration()])
    needed = pin.computeGeneralizedGravity(full, full.createData(), q_full)[: arm.nv]
    extra = needed - pin.computeGeneralizedGravity(arm.model, arm.make_data(), q)
    plant.apply(Command(np.concatenate([needed, [0.0]])))
    plant.advance(plant.step_s)
    mass = plant.robot.mass_matrix(q)
    unbalanced = mass @ plant.arm.v / plant.arm.physics_dt
    assert np.linalg.norm(unbalanced) <= 1e-3 * np.linalg.norm(extra)
