"""The hybrid scheme: inverse dynamics (eq 23-24), faults, and the closed loop on contact."""

import numpy as np
import pinocchio as pin
import pytest

from interact.control.hybrid import ContactSettings, HybridForceMotionController
from interact.control.inverse_dynamics import TaskInverseDynamics
from interact.control.laws import PD
from interact.errors import ConfigurationError
from interact.estimation.tip_dynamics import TipDynamics
from interact.loop import run
from interact.planning.path import CubicPath
from interact.planning.replanner import Replanner
from interact.planning.time_law import TrapezoidalSpeed
from interact.sim.arm import Simulator
from interact.sim.obstacles import Environment, Polygon
from interact.sim.sensors import ForceTorqueSensor
from interact.types import Observation

TRUE_TIP = np.array([0.9, -1.4, 0.03, 0.25, 3.1e-4 + 0.25 * 0.037**2, 0.25 * 0.037])
POINTS = (
    (0, 1.12, -0.52, 2.79),
    (1 / 3, 1.20, -0.68, 2.79),
    (2 / 3, 1.32, -0.68, 2.79),
    (1, 1.40, -0.52, 2.79),
)


def test_inverse_dynamics_produces_the_asked_task_acceleration(smart, rng):
    inverse = TaskInverseDynamics(smart)
    data = smart.make_data()
    q = np.radians([130.0, -70.0, 110.0])
    for _ in range(10):
        dq, y = rng.normal(size=3), rng.normal(size=3)
        task = smart.task_state(q, dq)
        result = inverse(q, dq, task, y)
        # Forward dynamics of the same model under that torque, minus the friction the
        # law compensates (here evaluated on the measured velocity).
        friction = (
            smart.coulomb_friction * np.tanh(dq / inverse.friction_velocity)
            + smart.viscous_friction * dq
        )
        ddq = pin.aba(smart.model, data, q, dq, result.torque - friction)
        assert task.jacobian @ ddq + task.jdot_qdot == pytest.approx(y, abs=1e-9)


def test_contact_force_feed_forward_is_the_jacobian_transpose(smart):
    inverse = TaskInverseDynamics(smart)
    q, dq = np.radians([130.0, -70.0, 110.0]), np.zeros(3)
    task = smart.task_state(q, dq)
    free = inverse(q, dq, task, np.zeros(3)).torque
    pushing = inverse(q, dq, task, np.zeros(3), contact_force=np.array([0.0, -20.0])).torque
    assert pushing - free == pytest.approx(task.jacobian[:2].T @ [0.0, -20.0])


def test_near_a_singularity_the_inverse_is_damped_and_finite(smart):
    inverse = TaskInverseDynamics(smart)
    q = np.array([0.3, -1e-4, 0.2])  # arm stretched: the elbow singularity
    task = smart.task_state(q, np.zeros(3))
    result = inverse(q, np.zeros(3), task, np.array([1.0, 1.0, 0.0]))
    assert result.damping > 0.0 and np.all(np.isfinite(result.torque))


def _controller(nominal, **settings):
    path = CubicPath.through(POINTS)
    speed = TrapezoidalSpeed(path.length(), 0.06, 0.5)
    return (
        HybridForceMotionController(
            nominal,
            TipDynamics(TRUE_TIP, np.zeros(3), 1.0),
            Replanner(path, speed),
            PD.critically_damped(40.0),
            PD.critically_damped(40.0, size=1),
            ContactSettings(**settings),
        ),
        path,
        speed,
    )


def _faulty(t, reading):
    if 3.0 < t < 3.05:
        return np.full(3, np.nan)  # a 50 ms dropout while sliding
    if 4.0 < t < 4.003:
        return reading + np.array([0.0, 120.0, 5.0])  # one spike
    if abs(t - 4.5) < 1e-3:
        return np.array([np.inf, 0.0, 0.0])
    return reading


def test_faulty_force_samples_never_reach_the_torque(smart):
    nominal = smart.perturbed(mass_scale=0.05, seed=2)
    controller, path, speed = _controller(nominal)
    q0 = smart.solve_task_pose(path.pose(0.0), np.radians([138.0, -84.0, 105.0]))
    sensor = ForceTorqueSensor(bias=TRUE_TIP[:3], rng=np.random.default_rng(3), corrupt=_faulty)
    sim = Simulator(
        smart, Environment((Polygon.box([1.22, -0.69], 0.34, 0.10),)), q0=q0, force_sensor=sensor
    )
    log = run(sim, controller, speed.duration + 2.0)
    assert np.all(np.isfinite(log["cmd.effort"]))
    assert controller.faults >= 25
    assert np.linalg.norm(log["true.tip_pose"][-1, :2] - path.pose(1.0)[:2]) < 2e-3


@pytest.mark.parametrize("size", [2, 6])
def test_a_wrench_of_the_wrong_shape_is_refused_by_name(smart, size):
    controller, path, _ = _controller(smart)
    q0 = smart.solve_task_pose(path.pose(0.0), np.radians([138.0, -84.0, 105.0]))
    observation = Simulator(smart, q0=q0).observe()
    controller.reset(observation)
    signals = {**observation.signals, "wrench": np.zeros(size)}
    bad = Observation(observation.time, signals, frozenset({"wrench"}))
    with pytest.raises(ConfigurationError, match=r"wrench.*\(3,\)"):
        controller.step(observation.time, bad)


def test_the_coulomb_feed_forward_follows_the_velocity_the_sliding_surface_asks_for(smart):
    # At t = 0 the reference rests at the path's start; the tip sits 2 mm beside it. With
    # k = 40 1/s the Coulomb term's sign follows J^-1 (k (P_r - P)) instead of zero.
    nominal = smart.perturbed(mass_scale=0.05, seed=2)
    plain, path, _ = _controller(nominal)
    leading, _, _ = _controller(nominal, friction_error_rate=40.0)
    start = path.pose(0.0)
    q0 = smart.solve_task_pose(start + np.array([0.002, -0.001, 0.0]), np.radians([138, -84, 105]))
    observation = Simulator(smart, q0=q0).observe()
    torques = []
    for controller in (plain, leading):
        controller.reset(observation)
        torques.append(controller.step(0.0, observation).effort)
    task = nominal.task_state(observation["q"], observation["dq"])
    asked = np.linalg.solve(task.jacobian, 40.0 * (start - task.pose))
    expected = nominal.coulomb_friction * np.tanh(
        asked / TaskInverseDynamics(nominal).friction_velocity
    )
    assert torques[1] - torques[0] == pytest.approx(expected, rel=1e-6, abs=1e-9)
    assert np.all(np.abs(expected) > 0.5 * nominal.coulomb_friction)  # stiction met


def test_settings_are_validated():
    with pytest.raises(ConfigurationError, match="R_th < R_TH < R_d"):
        ContactSettings(desired_force=5.0, r_low=4.0, r_high=8.0)
    with pytest.raises(ConfigurationError, match="friction_error_rate"):
        ContactSettings(friction_error_rate=-1.0)


def test_a_pd_law_per_joint_equals_the_same_pd_per_task_coordinate(smart):
    # J K (J^-1 e) = K e for a scalar gain: the two law spaces differ only for
    # nonlinear laws (the sliding modes), where the per-joint form is eq 33's.
    nominal = smart.perturbed(mass_scale=0.05, seed=2)
    joint, path, _ = _controller(nominal)
    task, _, _ = _controller(nominal)
    task.law_space = "task"
    q0 = smart.solve_task_pose(path.pose(0.0), np.radians([138.0, -84.0, 105.0]))
    sim = Simulator(smart, q0=q0)
    observation = sim.observe()
    joint.reset(observation)
    task.reset(observation)
    for _ in range(300):
        first, second = joint.step(sim.time, observation), task.step(sim.time, observation)
        assert first.effort == pytest.approx(second.effort, rel=1e-9, abs=1e-9)
        sim.apply(first)
        sim.advance(1e-3)
        observation = sim.observe()


def test_law_space_is_validated(smart):
    with pytest.raises(ConfigurationError, match="law_space"):
        HybridForceMotionController(
            smart,
            TipDynamics(TRUE_TIP, np.zeros(3), 1.0),
            Replanner(CubicPath.through(POINTS), TrapezoidalSpeed(0.5, 0.06, 0.5)),
            PD.critically_damped(40.0),
            PD.critically_damped(40.0, size=1),
            law_space="world",
        )


def test_the_diagnostics_name_what_they_hold(smart):
    nominal = smart.perturbed(mass_scale=0.05, seed=2)
    controller, path, _ = _controller(nominal)
    q0 = smart.solve_task_pose(
        path.pose(0.0) + np.array([0.002, -0.001, 0.0]), np.radians([138, -84, 105])
    )
    observation = Simulator(smart, q0=q0).observe()
    controller.reset(observation)
    command = controller.step(0.0, observation)
    diagnostics = command.diagnostics
    task = nominal.task_state(observation["q"], observation["dq"])
    assert diagnostics["pose"] == pytest.approx(task.pose, abs=1e-12)
    assert diagnostics["reference"] == pytest.approx(path.pose(0.0), abs=1e-6)
    offset = diagnostics["reference"] - diagnostics["pose"]
    assert diagnostics["reference_offset"] == pytest.approx(offset, abs=1e-15)
    assert diagnostics["position_error"] == pytest.approx(offset, abs=1e-15)  # Sigma_p = I
    assert diagnostics["hybrid"] == 0.0 and np.isnan(diagnostics["force_error"])
    assert diagnostics["slaved_joint"] == -1.0 and diagnostics["damping"] == 0.0
    np.testing.assert_array_equal(
        np.clip(diagnostics["torque_demand"], -smart.torque_limits, smart.torque_limits),
        command.effort,
    )
    assert set(diagnostics) == set(controller.diagnostics_layout.names)
