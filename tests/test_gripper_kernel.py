"""The compiled gripper step (interact.sim.gripper_kernel) against the float path.

``gripper_physics_step`` on Python floats (``xp = FLOAT_MATH``) is the reference the
kernel compiles: the same operations in the same order, the same C library ``exp`` and
``expm1``, so the two agree to the last bit (compared with ``==``, no tolerance), on
random states and on whole runs of the plant.
"""

import math
from collections import deque

import numpy as np
import pinocchio as pin
import pytest

from interact.friction import FLOAT_MATH
from interact.sim.gripper_kernel import (
    STATE_FIELDS,
    gripper_batch_steps,
    gripper_steps,
    gripper_truth,
    pack_constants,
)
from interact.sim.gripper_plant import (
    GripperParameters,
    GripperPlant,
    GripperState,
    gripper_physics_step,
    otoole_gripper,
    table2_friction,
)
from interact.types import Command

H = 5e-5


def plant(**parameters) -> GripperPlant:
    return GripperPlant(otoole_gripper(), table2_friction(), GripperParameters(**parameters))


def random_state(rng: np.random.Generator, c) -> GripperState:
    finger = c.contact_angle + rng.uniform(-1e-3, 3e-2)
    return GripperState(
        drive_angle=finger + rng.uniform(-1.5, 1.5) * c.half_gap,
        drive_rate=rng.uniform(-2.0, 2.0),
        finger_angle=finger,
        finger_rate=rng.uniform(-2.0, 2.0),
        slip=rng.uniform(-2e-3, 2e-2),
        slip_rate=rng.choice([0.0, rng.uniform(-0.2, 0.2), rng.uniform(-1e-6, 1e-6)]),
        slip_acceleration=rng.uniform(-10.0, 10.0),
        bristle=rng.uniform(-2e-5, 2e-5),
        friction_force=rng.uniform(-3.0, 3.0),
        torque=rng.uniform(-1.0, 1.0),
        drive_force=rng.uniform(-3.0, 3.0),
    )


def packed(state: GripperState) -> np.ndarray:
    return np.array([getattr(state, name) for name in STATE_FIELDS])


@pytest.mark.parametrize("palm_gap_m", [None, 1e-3])
def test_kernel_steps_equal_the_float_steps_bit_for_bit_on_random_states(palm_gap_m):
    rng = np.random.default_rng(7)
    c = plant(palm_gap_m=palm_gap_m, release_time_s=0.01).constants
    constants = pack_constants(c, 1e-9, 1e-12, (5, 6, 7))
    for trial in range(2000):
        state = random_state(rng, c)
        first = int(rng.integers(150, 250))  # before and after the release at step 200
        steps = int(rng.integers(1, 4))
        command = rng.choice([math.nan, rng.uniform(-200.0, 200.0)])
        drives = rng.uniform(-3.0, 3.0, int(rng.choice([1, steps])))
        buffer = np.concatenate([packed(state), np.zeros(22)])
        inputs = np.full((2, steps), math.nan)
        inputs[0, 0] = command
        inputs[1] = drives
        gripper_steps(constants, buffer, inputs, first, H)
        x = buffer[: len(STATE_FIELDS)]
        pending = deque() if math.isnan(command) else deque([(first * H, float(command))])
        for i in range(steps):
            state.drive_force = float(drives[i if len(drives) > 1 else 0])
            gripper_physics_step(FLOAT_MATH, c, state, pending, (first + i) * H, H)
        reference = packed(state)
        assert np.array_equal(x, reference), (trial, x - reference)


def test_a_plant_run_through_the_kernel_equals_the_float_path_step_by_step():
    fast, slow = plant(release_time_s=2e-3), plant(release_time_s=2e-3)
    torques = np.concatenate([np.zeros(20), np.linspace(0.0, 0.8, 60), np.full(120, 0.3)])
    for torque in torques:
        for p in (fast, slow):
            p.apply(Command(np.array([torque])))
        fast.advance(1e-4)
        for _ in range(2):  # RigPlant's default: one _physics_step at a time
            slow._physics_step(slow.time, H)
            slow._step_index += 1
            slow._time = slow._step_index * H
        assert fast.time == slow.time
        assert np.array_equal(fast.truth().vector, slow.truth().vector)
        assert fast.state == slow.state
    assert fast.truth()["slip"] > 1e-4  # it slipped: the friction was exercised


def test_a_time_varying_base_motion_drives_the_kernel_step_by_step():
    fast, slow = plant(), plant()
    for p in (fast, slow):
        p.set_base_motion(lambda t: (0.0, 0.0, 20.0 * t))
    for _ in range(50):
        for p in (fast, slow):
            p.apply(Command(np.array([0.2])))
        fast.advance(1e-4)
        for _ in range(2):
            slow._physics_step(slow.time, H)
            slow._step_index += 1
            slow._time = slow._step_index * H
        assert np.array_equal(fast.truth().vector, slow.truth().vector)
    assert fast.truth()["slip_drive_force"] != plant().truth()["slip_drive_force"]


def test_the_kernels_contact_point_is_pinocchios_fingertip_to_the_last_bit():
    gripper = plant()
    model, data = gripper.model, gripper.model.createData()
    tip = model.getFrameId("fingertip")
    assert gripper._kernel_fingertip  # the shipped gripper: a revolute finger on the root
    rng = np.random.default_rng(3)
    for angle in [0.0, 0.2, *rng.uniform(-3.2, 3.2, 500)]:
        buffer = gripper._buffer.copy()
        buffer[STATE_FIELDS.index("finger_angle")] = angle
        gripper_truth(gripper._packed_constants, buffer)
        truth = buffer[len(STATE_FIELDS) :]
        pin.forwardKinematics(model, data, np.array([angle, 0.0]))
        x, _, z = pin.updateFramePlacement(model, data, tip).translation
        contact = gripper.truth().layout.entry("contact_point")
        assert truth[contact.start : contact.stop].tolist() == [x, z], angle


def test_without_the_kernels_fingertip_the_truth_asks_pinocchio_and_agrees():
    gripper = plant(release_time_s=0.0)
    for _ in range(30):
        gripper.apply(Command(np.array([0.4])))
        gripper.advance(1e-4)
    kernel = gripper.truth()
    gripper._kernel_fingertip = False  # another gripper structure: Pinocchio's path
    assert np.array_equal(gripper.truth().vector, kernel.vector)


def test_the_batch_kernel_steps_each_trial_as_the_float_path_on_its_own_coefficients():
    """gripper_batch_steps: trial k on its own mass, inertia and friction, bit for bit."""
    rng = np.random.default_rng(11)
    base = plant(release_time_s=0.01).constants
    trials = 40
    own = [
        base._replace(
            finger_inertia=base.finger_inertia * rng.uniform(0.8, 1.2),
            object_mass=base.object_mass * rng.uniform(0.8, 1.2),
            friction=(
                *base.friction[:3],
                *(f * rng.uniform(0.9, 1.1) for f in base.friction[3:5]),  # mu_c, mu_s
                base.friction[5],
            ),
        )
        for _ in range(trials)
    ]
    constants = np.array([pack_constants(c, 1e-9, 1e-12, (0, 0, 0)) for c in own])
    states = [random_state(rng, c) for c in own]
    first, steps = 195, 9  # across the release at step 200
    commands = np.full((steps, trials), math.nan)
    commands[[0, 4]] = rng.uniform(-200.0, 200.0, (2, trials))
    buffer = np.column_stack([packed(s) for s in states])
    gripper_batch_steps(constants, buffer, commands, first, H)
    for k, (c, state) in enumerate(zip(own, states, strict=True)):
        pending = deque(
            [(first * H, float(commands[0, k])), ((first + 4) * H, float(commands[4, k]))]
        )
        for i in range(steps):
            gripper_physics_step(FLOAT_MATH, c, state, pending, (first + i) * H, H)
        assert np.array_equal(buffer[:, k], packed(state)), k
