"""The compiled haptic-rig steps (interact.sim.haptic_kernel) against the float path.

``HapticRig._physics_step`` on Python floats (a ``pin.aba`` each step) is the reference
the kernel compiles: the same operations in the same order, the same C library ``exp``,
``expm1`` and ``sin``, so the two agree to the last bit (compared with ``==``, no
tolerance), on random states and on whole runs of the rig; the kernel's ABA agrees with
Pinocchio's to the last bit.
"""

import math

import numpy as np
import pinocchio as pin
import pytest

from interact import Command, load_robot, run
from interact.friction import CoulombViscous, Dahl, Karnopp, LuGre
from interact.gripper.friction_compensation import (
    ConstantTension,
    DahlCompensation,
    MomentumObserverCompensation,
    VirtualWall,
)
from interact.sim.haptic import (
    Cogging,
    HandTrajectory,
    HapticRig,
    LoadCell,
    SimulatedHand,
    rig_friction,
)
from interact.sim.haptic_kernel import _hand_sample, aba_terms

FRICTIONS = {
    "lugre": rig_friction(),
    "dahl": Dahl(sigma=5e4, fc=1.7),
    "karnopp": Karnopp(fc=1.7, fb=2.0, v_min=1e-3),
    "coulomb_viscous": CoulombViscous(fc=1.7, fv=0.5),
}
# What a step changes: the rig's state and what its truth reads.
STATE = (
    "_q",
    "_v",
    "_friction_state",
    "_friction_force",
    "_applied_cogging",
    "_disturbance",
    "_tension",
    "_wire_force",
    "_cogging_force",
    "_anchor_world",
    "_wire_direction",
    "_step_index",
    "_time",
)


@pytest.fixture(scope="module")
def rig_robot():
    return load_robot("linmot_haptic")


def strokes(seconds: float = 1.0, seed: int = 3) -> HandTrajectory:
    return HandTrajectory.back_and_forth(0.005, 0.055, 0.4, seconds, np.random.default_rng(seed))


def make_rig(robot, friction, cogging=True, hand=None, **kwargs) -> HapticRig:
    return HapticRig(
        robot,
        SimulatedHand(strokes()) if hand is None else hand,
        friction=friction,
        cogging=Cogging(phase=1.3) if cogging else None,
        initial_tension=0.4,
        **kwargs,
    )


def snapshot(rig: HapticRig) -> tuple:
    return tuple(getattr(rig, name) for name in STATE)


def set_random_state(rig: HapticRig, rng: np.random.Generator) -> None:
    """A state anywhere: beyond the stops too, at rest, creeping, sliding, mid-stroke."""
    rig._q = float(rng.choice([rng.uniform(-0.01, 0.11), rng.uniform(0.0, 0.1)]))
    speed = rng.choice([0.0, 1e-4, 1e-3, 1.0])
    rig._v = float(speed * rng.uniform(-1.0, 1.0))
    rig._applied = float(rng.uniform(-15.0, 15.0))
    scale = 4e-5 if isinstance(rig.friction, LuGre) else 2.0  # bristles (m), Dahl's force (N)
    rig._friction_state = tuple(rng.uniform(-scale, scale, rig.friction.n_states).tolist())
    rig._step_index = int(rng.integers(0, 6000))  # before, during and after the strokes
    rig._time = rig._step_index * rig.physics_dt
    rig._update_state()


@pytest.mark.parametrize("cogging", [True, False])
@pytest.mark.parametrize("name", list(FRICTIONS))
def test_kernel_steps_equal_the_float_steps_bit_for_bit_on_random_states(rig_robot, name, cogging):
    rig = make_rig(rig_robot, FRICTIONS[name], cogging)
    constants = rig._constants
    assert constants is not None
    rng = np.random.default_rng(11)
    for trial in range(1500):
        set_random_state(rig, rng)
        start = snapshot(rig)
        steps = int(rng.integers(1, 6))
        rig._physics_steps(steps)
        kernel = snapshot(rig)
        for attribute, value in zip(STATE, start, strict=True):
            setattr(rig, attribute, value)
        for _ in range(steps):
            rig._physics_step()
        assert kernel == snapshot(rig), (trial, start)


def test_the_kernels_hand_is_the_trajectorys_sample_to_the_last_bit(rig_robot):
    trajectory = strokes(seconds=2.0)
    constants = make_rig(rig_robot, rig_friction(), hand=SimulatedHand(trajectory))._constants
    rng = np.random.default_rng(5)
    times = [*trajectory.times, *(trajectory.times + 1e-12), *rng.uniform(-0.1, 2.5, 5000)]
    for t in times:
        assert _hand_sample(constants, t) == trajectory.sample(t), t


def test_the_kernels_dynamics_are_pinocchios_aba_to_the_last_bit(rig_robot):
    rng = np.random.default_rng(2)
    for robot in (rig_robot, rig_robot.perturbed(mass_scale=0.3, com_shift=0.05, seed=4)):
        model, data = robot.model, robot.make_data()
        dinv, bias = aba_terms(model, data)
        for _ in range(3000):
            q, v = rng.uniform(-0.05, 0.15), rng.uniform(-3.0, 3.0) * rng.choice([0.0, 1.0])
            tau = rng.uniform(-30.0, 30.0) * rng.choice([0.0, 1e-9, 1.0])
            a = pin.aba(model, data, np.array([q]), np.array([v]), np.array([tau]))
            assert dinv * tau - bias == float(a[0]), (q, v, tau)


def test_a_hand_cogging_or_friction_of_another_type_takes_the_float_path(rig_robot):
    class Stiffer(SimulatedHand):
        def tension(self, t, position, velocity):
            return 2.0 * super().tension(t, position, velocity)

    class Wrapped:  # a friction model with no float step
        n_states = 1

        def __init__(self):
            self.model = rig_friction()

        def initial_state(self, shape=()):
            return self.model.initial_state(shape)

        def step(self, state, velocity, dt, *, applied_force=0.0):
            return self.model.step(state, velocity, dt, applied_force=applied_force)

    class Shifted(Cogging):
        def force(self, position):
            return super().force(position + 0.001)

    assert make_rig(rig_robot, rig_friction())._constants is not None
    for rig in (
        make_rig(rig_robot, rig_friction(), hand=Stiffer(strokes())),
        make_rig(rig_robot, Wrapped()),
        HapticRig(rig_robot, SimulatedHand(strokes()), cogging=Shifted(), initial_tension=0.4),
    ):
        assert rig._constants is None
        for _ in range(50):
            rig.apply(Command(np.array([0.18 * 9.81 - 0.4])))
            rig.advance(1e-3)
        assert math.isfinite(rig.position) and rig.truth()["tension"] > 0.0


def logs_of_both_paths(robot, friction, controller, hand, seconds, cogging=True, command=None):
    logs = []
    for compiled in (True, False):
        rig = make_rig(
            robot, friction, cogging, hand=hand, load_cell=LoadCell(rng=np.random.default_rng(1))
        )
        if not compiled:
            rig._constants = None  # the float path, one Python step at a time
        logs.append(run(rig, controller(), seconds))
    return logs


def assert_identical(fast, slow):
    assert fast.names == slow.names
    assert np.array_equal(fast.time, slow.time)
    for name in fast.names:
        assert np.array_equal(fast[name], slow[name]), name


@pytest.mark.parametrize("cogging", [True, False])
@pytest.mark.parametrize("name", list(FRICTIONS))
def test_a_run_through_the_kernel_logs_what_the_float_path_logs(rig_robot, name, cogging):
    def controller():
        return MomentumObserverCompensation(rig_robot, ConstantTension(0.4), bandwidth=300.0)

    hand = SimulatedHand(strokes())
    fast, slow = logs_of_both_paths(rig_robot, FRICTIONS[name], controller, hand, 0.8, cogging)
    assert_identical(fast, slow)
    assert np.ptp(fast["true.position"]) > 0.02  # the hand moved the slider


def test_a_run_into_the_virtual_wall_and_the_end_stops_logs_what_the_float_path_logs(rig_robot):
    # The hand pulls the slider past the wall at 60 mm and on into the upper stop at 0.1 m.
    hand = SimulatedHand(HandTrajectory([0.0, 0.1, 0.4, 0.6, 0.9], [0.05, 0.05, 0.2, 0.2, -0.02]))

    def controller():
        return DahlCompensation(rig_robot, VirtualWall(position=0.06, stiffness=3000.0))

    fast, slow = logs_of_both_paths(rig_robot, rig_friction(), controller, hand, 1.2)
    assert_identical(fast, slow)
    assert np.max(fast["true.position"]) > 0.1  # into the upper stop
    assert np.min(fast["true.position"]) < 0.0  # and the lower one


def test_the_kernels_wire_anchor_is_pinocchios_frame_to_the_last_bit(rig_robot):
    rig = make_rig(rig_robot, rig_friction())
    model, data = rig_robot.model, rig_robot.make_data()
    anchor = model.getFrameId("wire_anchor")
    rng = np.random.default_rng(8)
    for q in [0.0, 0.1, *rng.uniform(-0.01, 0.11, 500)]:
        rig._q = float(q)
        rig._physics_steps(1)  # the kernel's anchor, after one step from q
        pin.framesForwardKinematics(model, data, np.array([rig.position]))
        assert (
            rig.truth()["contact_point"].tolist() == data.oMf[anchor].translation[[0, 2]].tolist()
        )
