"""The compiled Dubey rig step (interact.sim.dubey_kernel) against the float path and Pinocchio.

``DubeyRig._physics_step`` on Python floats, through Pinocchio, is the reference the
kernel compiles: the same operations in the same order, the same C library ``exp``,
``expm1``, ``sin``, ``cos`` and ``tanh``, so the two agree to the last bit (compared with
``==``, no tolerance), on random states and on whole runs of the rig; the kernel's
rigid-body quantities agree with Pinocchio's to the last bit too.
"""

import copy
import dataclasses
import math

import numpy as np
import pinocchio as pin
import pytest

from interact.robot import Robot, load_robot
from interact.sim.dubey_kernel import rigid_body
from interact.sim.dubey_rig import (
    DubeyRig,
    Perturbation,
    RigParameters,
    RigSensors,
    brass_bar,
    steel_bar,
)
from interact.sim.rig import RigPlant
from interact.types import Command

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
PULLS = (Perturbation(0.05, 0.1, 0.3, 0.2, ramp_s=0.02), Perturbation(0.12, 0.2, -0.1, 0.4))


def rigs(**options) -> tuple[DubeyRig, DubeyRig]:
    """Two equal rigs, the second stepping through the float path (RigPlant's default)."""
    fast = DubeyRig(rng=np.random.default_rng(5), **options)
    slow = DubeyRig(rng=np.random.default_rng(5), **options)
    slow._physics_steps = lambda steps: RigPlant._physics_steps(slow, steps)  # type: ignore[method-assign]
    assert fast._packed_constants is not None  # the shipped model: compiled
    return fast, slow


def state_of(rig: DubeyRig) -> dict:
    state = dataclasses.asdict(rig._state)
    del state["kernel_buffer"]  # the float path leaves its state part unused
    state["pes_buffer"] = rig._state.pes_buffer.tolist()
    return state


def test_an_array_of_standard_normals_is_the_same_draws_as_one_at_a_time():
    one, many = np.random.default_rng(11), np.random.default_rng(11)
    scalars = [float(one.standard_normal()) for _ in range(1000)]
    out = np.empty(1000)
    many.standard_normal(out=out)
    assert out.tolist() == scalars
    assert one.standard_normal() == many.standard_normal()


@pytest.mark.parametrize("grasped", [brass_bar(), None])
def test_the_kernels_rigid_body_quantities_are_pinocchios_to_the_last_bit(grasped):
    rig = DubeyRig(grasped=grasped)
    model, data = rig.model, rig.model.createData()
    rng = np.random.default_rng(3)
    for trial in range(2000):
        q = np.array([rng.uniform(-3.5, 3.5), rng.uniform(-0.1, 1.0)])
        gravity = np.array([0.0, 0.0, -9.81]) if trial % 3 == 0 else rng.normal(0.0, 10.0, 3)
        model.gravity = pin.Motion(np.concatenate([gravity, np.zeros(3)]))
        jacobian = pin.computeFrameJacobian(model, data, q, rig._tip_id, LWA)[:, rig._iv_f]
        tip_x = data.oMf[rig._tip_id].translation[0]
        g = pin.computeGeneralizedGravity(model, data, q)
        reference = [tip_x, jacobian[0], jacobian[2], g[rig._iv_f], g[rig._iv_s]]
        kernel = rigid_body(rig._packed_constants, q[0], gravity)
        assert list(kernel) == [float(x) for x in reference], trial


def random_state(rig: DubeyRig, rng: np.random.Generator) -> None:
    s = rig._state
    s.finger_angle = rng.uniform(-0.65, 0.45)  # past both limits too
    s.finger_rate = rng.choice([0.0, rng.uniform(-1e-3, 1e-3), rng.uniform(-3.0, 3.0)])
    s.slip = rng.choice([0.0, rng.uniform(-1e-3, 0.025)])  # a drop past 20 mm
    s.slip_rate = rng.choice([0.0, rng.uniform(-1e-6, 1e-6), rng.uniform(-0.2, 0.2)])
    s.pad_bristle, s.support_bristle = rng.uniform(-2e-5, 2e-5, 2)
    s.phase = rng.uniform(0.0, 2.0 * math.pi)
    s.fsr_fast, s.fsr_creep = rng.uniform(0.0, 3.0, 2)
    s.dropped = bool(rng.random() < 0.1)
    s.pes_count = int(rng.integers(0, 1000))
    s.pes_buffer[:] = rng.uniform(0.0, 1.7, s.pes_buffer.size)
    rig._torque = rng.uniform(-rig.torque_limit, rig.torque_limit)


@pytest.mark.parametrize(
    "options",
    [
        {"grasped": brass_bar(), "perturbations": PULLS},
        {"grasped": steel_bar(), "parameters": RigParameters(release_duration_s=0.0)},
        {"grasped": None},
        {"grasped": brass_bar(), "base_acceleration": (4.0, 1.0, 3.0)},
    ],
)
def test_kernel_steps_equal_the_float_steps_bit_for_bit_on_random_states(options):
    parameters = options.pop("parameters", RigParameters(release_time_s=0.1))
    fast, slow = rigs(parameters=parameters, **options)
    rng = np.random.default_rng(7)
    for trial in range(1500):
        random_state(fast, rng)
        slow._state = dataclasses.replace(
            fast._state, kernel_buffer=fast._state.kernel_buffer.copy()
        )
        slow._torque = fast._torque
        first = int(rng.integers(150, 250))  # before and after the release at step 200
        for rig in (fast, slow):
            rig._step_index, rig._time = first, first * rig.physics_step_s
        steps = int(rng.integers(1, 5))
        fast._physics_steps(steps)
        slow._physics_steps(steps)
        assert fast.time == slow.time
        assert state_of(fast) == state_of(slow), trial
    assert fast._rng.standard_normal() == slow._rng.standard_normal()


def run_both(fast: DubeyRig, slow: DubeyRig, torques: np.ndarray, period: float) -> None:
    for torque in torques:
        for rig in (fast, slow):
            rig.apply(Command(np.array([torque])))
            rig.advance(period)
        assert fast.time == slow.time
        a, b = fast.observe(), slow.observe()
        assert a.signals.keys() == b.signals.keys()
        for name in a.signals:
            np.testing.assert_array_equal(a.signals[name], b.signals[name], strict=True)
        truth, reference = fast.truth(), slow.truth()
        assert truth.keys() == reference.keys()
        for name in truth:
            np.testing.assert_array_equal(truth[name], reference[name], strict=True)
        assert state_of(fast) == state_of(slow)


def test_a_run_with_a_release_pulls_slips_and_a_drop_equals_the_float_path():
    fast, slow = rigs(
        grasped=brass_bar(),
        parameters=RigParameters(release_time_s=0.2, release_duration_s=0.1),
        perturbations=PULLS,
    )
    # Close, hold through the release and the pulls, then let go: the bar falls out.
    torques = np.concatenate([np.full(40, 0.16), np.linspace(0.16, 0.07, 40), np.zeros(40)])
    run_both(fast, slow, torques, 0.01)
    truth = fast.truth()
    assert truth["dropped"] == 1.0 and truth["slip"] > 0.02


def test_runs_without_an_object_and_on_a_moving_base_equal_the_float_path():
    torques = np.concatenate([np.linspace(0.0, 0.2, 30), np.full(30, 0.12)])
    run_both(*rigs(grasped=None), torques, 0.0625)
    fast, slow = rigs(
        grasped=steel_bar(),
        sensors=RigSensors(pes_window=50),
        base_acceleration=lambda t: (2.0 * math.sin(5.0 * t), 0.0, 3.0 * t),
    )
    run_both(fast, slow, np.full(60, 0.15), 0.01)
    assert fast.effective_gravity.tolist() == slow.effective_gravity.tolist() != [0, 0, -9.81]
    for rig in (fast, slow):  # then a carrier's constant motion, set between periods
        rig.carry(np.array([1.0, 0.0, 2.0]), np.eye(3), np.array([0.0, 0.5, 0.0]), np.zeros(3))
    run_both(fast, slow, np.full(20, 0.15), 0.005)


def test_a_model_of_another_structure_steps_through_pinocchio_and_agrees():
    robot = load_robot("dubey_finger")
    model = robot.model.copy()  # one more joint on the root, away from the finger and bar
    extra = model.addJoint(0, pin.JointModelRX(), pin.SE3.Identity(), "extra_joint")
    model.appendBodyToJoint(extra, pin.Inertia.FromSphere(0.01, 0.01), pin.SE3.Identity())
    options = {"grasped": brass_bar(), "parameters": RigParameters(release_time_s=0.1)}
    other = DubeyRig(Robot(model, robot.urdf_path, "extended"), **options)
    shipped = DubeyRig(**options)
    assert other._packed_constants is None and shipped._packed_constants is not None
    for torque in np.linspace(0.2, 0.1, 50):
        for rig in (other, shipped):
            rig.apply(Command(np.array([torque])))
            rig.advance(0.01)
        truth, reference = other.truth(), shipped.truth()
        assert truth["q"].size == reference["q"].size + 1
        for name in reference.keys() - {"q"}:
            np.testing.assert_array_equal(truth[name], reference[name], strict=True)
    assert shipped.truth()["finger_force"] > 0.5  # the finger closed on the bar


def test_a_deep_copied_rig_steps_on_as_the_original():
    rig = DubeyRig(grasped=brass_bar(), parameters=RigParameters(release_time_s=0.05))
    rig.apply(Command(np.array([0.15])))
    rig.advance(0.2)
    twin = copy.deepcopy(rig)  # its PES samples stay in its own kernel buffer
    for torque in np.linspace(0.15, 0.08, 30):
        for plant in (rig, twin):
            plant.apply(Command(np.array([torque])))
            plant.advance(0.01)
        a, b = rig.observe(), twin.observe()
        for name in a.signals:
            np.testing.assert_array_equal(a.signals[name], b.signals[name], strict=True)
        assert state_of(rig) == state_of(twin)
    assert rig.truth()["slip_rate"] != 0.0
