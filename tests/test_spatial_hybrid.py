"""The spatial hybrid scheme on the Panda: projectors, the QP inverse dynamics, closed loop.

References: closed forms (projector identities), numpy's pseudo-inverse with Pinocchio's
``rnea`` (the unbounded QP), finite differences (the task Jacobian and bias), the
plant's truth (tip position, contact force) and the plane's normal.
"""

import math

import numpy as np
import pinocchio as pin
import pytest

from interact import load_robot, run
from interact.control import (
    PD,
    SpatialContactSettings,
    SpatialHybridController,
    SpatialQPInverseDynamics,
    SuboptimalSlidingMode,
)
from interact.control._osqp_workspace import OSQPWorkspace
from interact.control.qp_inverse_dynamics import acceleration_bounds, mass_matrix, torque_bounds
from interact.control.spatial_inverse_dynamics import _OSQP_SETTINGS
from interact.control.spatial_task import SpatialTaskMap, motion_selection, tangent_projector
from interact.errors import ConfigurationError
from interact.estimation.spatial_tip_dynamics import SpatialTipDynamics
from interact.planning import Replanner, SpatialCubicPath, TrapezoidalSpeed
from interact.planning.path import CubicPath
from interact.signals import SignalRecord
from interact.sim import FAST_PHYSICS_DT, Simulator
from interact.sim.ball_contact import BallContact
from interact.sim.obstacles3d import Cylinder, Plane, SpatialEnvironment
from interact.sim.sensors import SpatialForceTorqueSensor
from interact.types import Observation

Q0 = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
TCP, FLANGE = "panda_hand_tcp", "panda_link8"


@pytest.fixture(scope="module")
def panda():
    return load_robot("panda")


def _state(rng):
    return Q0 + rng.uniform(-0.2, 0.2, 7), rng.uniform(-0.5, 0.5, 7)


# ------------------------------------------------------------------ projectors


def test_the_tangent_projector_is_idempotent_kills_the_normal_and_completes_n_nT(rng):
    for _ in range(20):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        sigma = tangent_projector(n)
        np.testing.assert_allclose(sigma @ sigma, sigma, atol=1e-14)
        np.testing.assert_allclose(sigma @ n, 0.0, atol=1e-14)
        np.testing.assert_allclose(sigma + np.outer(n, n), np.eye(3), atol=1e-14)
        selection = motion_selection(sigma)
        np.testing.assert_allclose(selection[3:, 3:], np.eye(3))  # orientation: motion
        np.testing.assert_allclose(selection[:3, 3:], 0.0)


def test_a_normal_that_is_not_a_unit_vector_is_refused():
    with pytest.raises(ConfigurationError, match="normal"):
        tangent_projector([0.0, 0.0, 2.0])


# -------------------------------------------------------------- task and QP ID


def test_the_task_jacobian_and_bias_equal_finite_differences(panda, rng):
    task_map = SpatialTaskMap(panda, TCP)
    q, dq = _state(rng)
    task = task_map.values(q, dq)
    h = 1e-7
    ahead = panda.frame_position(q + h * dq, TCP)
    np.testing.assert_allclose(task.jacobian[:3] @ dq, (ahead - task.position) / h, atol=1e-5)
    jacobian_ahead = task_map.values(q + h * dq, dq).jacobian
    np.testing.assert_allclose(
        task.bias, (jacobian_ahead - task.jacobian) @ dq / h, atol=1e-5
    )  # eq 3: Jdot qdot


def _reference_torque(panda, q, dq, y, task, force, mu):
    """Eq 23-24 with numpy's damped pseudo-inverse and Pinocchio's rnea (no QP)."""
    jacobian = panda.frame_jacobian(q, TCP)
    qdd = jacobian.T @ np.linalg.solve(jacobian @ jacobian.T + mu * np.eye(6), y - task.bias)
    data = panda.make_data()
    tau = pin.rnea(panda.model, data, q, dq, qdd) + panda.viscous_friction * dq
    return tau + jacobian[:3].T @ force, qdd


def test_the_qp_equals_the_pseudo_inverse_solution_with_no_bound_active(panda, rng):
    task_map = SpatialTaskMap(panda, TCP)
    layer = SpatialQPInverseDynamics(panda, posture_weight=0.0, q_posture=Q0)
    for _ in range(5):
        q, dq = _state(rng)
        task = task_map.values(q, dq)
        y, force = rng.uniform(-0.5, 0.5, 6), rng.uniform(-5.0, 5.0, 3)
        torque, qdd = layer.torque_values(q, dq, task, y, force)
        assert layer.last_status == "solved"
        expected_torque, expected_qdd = _reference_torque(panda, q, dq, y, task, force, 1e-6)
        np.testing.assert_allclose(qdd, expected_qdd, atol=1e-7)
        np.testing.assert_allclose(torque, expected_torque, atol=1e-6)
        # and the undamped pseudo-inverse, to mu's effect
        plain = np.linalg.pinv(task.jacobian) @ (y - task.bias)
        np.testing.assert_allclose(qdd, plain, atol=1e-4)
        np.testing.assert_allclose(task.jacobian @ qdd + task.bias, y, atol=1e-4)


def test_the_posture_task_moves_only_the_null_space(panda, rng):
    task_map = SpatialTaskMap(panda, TCP)
    q, dq = _state(rng)
    task = task_map.values(q, dq)
    y = rng.uniform(-0.5, 0.5, 6)
    posture = Q0 + 0.3
    accelerations = []
    for weight in (0.0, 1.0, 10.0):
        layer = SpatialQPInverseDynamics(panda, posture_weight=weight, q_posture=posture)
        accelerations.append(layer.torque_values(q, dq, task, y)[1])
        assert layer.last_status == "solved"
    jacobian = task.jacobian
    for qdd in accelerations[1:]:
        np.testing.assert_allclose(jacobian @ qdd, jacobian @ accelerations[0], atol=1e-7)
    null = np.eye(7) - np.linalg.pinv(jacobian) @ jacobian
    wanted = null @ (25.0 * (posture - q) - 10.0 * dq)  # the default gains
    moved = [null @ qdd for qdd in accelerations]
    assert np.linalg.norm(moved[0]) < 1e-7
    assert moved[2] @ wanted > moved[1] @ wanted > 0.0  # towards the posture, with w


def test_the_qp_keeps_the_torque_within_active_limits(panda, rng):
    task_map = SpatialTaskMap(panda, TCP)
    limits = np.full(7, 5.0)
    layer = SpatialQPInverseDynamics(panda, torque_limits=limits + 1e3, use_joint_limits=False)
    q, dq = _state(rng)
    task = task_map.values(q, dq)
    y = np.array([3.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    free, _ = layer.torque_values(q, dq, task, y)
    gravity = panda.gravity(q)
    tight = SpatialQPInverseDynamics(
        panda, torque_limits=np.abs(gravity) + 0.5, use_joint_limits=False
    )
    torque, _ = tight.torque_values(q, dq, task, y)
    assert np.any(np.abs(free) > np.abs(gravity) + 0.5)  # a bound is active
    assert np.all(np.abs(torque) <= np.abs(gravity) + 0.5 + 1e-5)


def test_bad_qp_settings_are_refused_with_the_input_named(panda):
    with pytest.raises(ConfigurationError, match="q_posture"):
        SpatialQPInverseDynamics(panda, q_posture=np.zeros(3))
    with pytest.raises(ConfigurationError, match="posture_weight"):
        SpatialQPInverseDynamics(panda, posture_weight=-1.0)
    with pytest.raises(ConfigurationError, match="r_low"):
        SpatialContactSettings(r_low=5.0, r_high=4.0)
    with pytest.raises(ConfigurationError, match="force_period"):
        SpatialContactSettings(force_period=0.0)
    with pytest.raises(ConfigurationError, match="normal_settle_time"):
        SpatialContactSettings(normal_settle_time=-0.1)


def test_a_planar_path_is_refused_by_the_spatial_controller(panda):
    planar = CubicPath.through([(s, 0.1 * s, 0.0, 0.0) for s in range(4)])
    with pytest.raises(ConfigurationError, match="replanner"):
        SpatialHybridController(
            panda,
            None,  # the tool: refused before it is read
            Replanner(planar, TrapezoidalSpeed(planar.length(), 0.05, 0.2)),
            PD.critically_damped(30.0, size=6),
            PD.critically_damped(40.0, size=1),
            SpatialQPInverseDynamics(panda),
        )


# ------------------------------------------------------------------ closed loop


def _controller(nominal, sim, sensor, path, settings=None, **replanner_options):
    replanner = Replanner(path, TrapezoidalSpeed(path.length(), 0.05, 0.5), **replanner_options)
    tip = SpatialTipDynamics.from_inertia(sim.tool_inertia, sensor.bias)  # the known tool
    force_law = SuboptimalSlidingMode(40.0, 400.0, 0.5, 2e-3, 80.0, output_limit=6.0, size=1)
    return SpatialHybridController(
        nominal,
        tip,
        replanner,
        PD.critically_damped(30.0, size=6),
        force_law,
        SpatialQPInverseDynamics(nominal, posture_weight=1.0, q_posture=Q0),
        settings or SpatialContactSettings(desired_force=10.0),
        frame=TCP,
        sensor_frame=FLANGE,
    )


def _closed_loop(panda, obstacles, offsets, duration, wrap=None, **replanner_options):
    start = panda.frame_position(Q0, TCP)
    sensor = SpatialForceTorqueSensor(rng=np.random.default_rng(3))
    sim = Simulator(
        panda,
        SpatialEnvironment(obstacles(start)),
        q0=Q0,
        physics_dt=FAST_PHYSICS_DT,
        # v_eps = 1 cm/s: at 1 ms physics the default 1 mm/s makes the stuck ball's
        # friction a damper mu R / v_eps too stiff for the explicit step (it rings)
        contact=BallContact(friction_coefficient=0.3, slip_velocity=0.01),
        contact_frame=TCP,
        sensor_frame=FLANGE,
        wrist_sensor=sensor,
        coulomb_friction=False,
    )
    path = SpatialCubicPath.through([[s, *(start + offset)] for s, offset in enumerate(offsets)])
    nominal = panda.perturbed(mass_scale=0.1, seed=1)
    controller = _controller(nominal, sim, sensor, path, **replanner_options)
    if wrap is not None:
        wrap(controller)
    return run(sim, controller, duration), controller


@pytest.fixture(scope="module")
def free_run(panda):
    offsets = [[0.0, 0.0, 0.0], [0.04, 0.04, -0.02], [0.08, 0.02, -0.04], [0.10, -0.03, -0.02]]
    return _closed_loop(panda, lambda start: [], np.array(offsets), 4.2)


@pytest.fixture(scope="module")
def press_run(panda):
    # the ball (r = 1 cm) 2 cm above a floor; the path runs 1.5 cm below the floor's
    # contact height, then slides 8 cm along it and stops (at t ~ 2.8 s)
    def floor(start):
        return [Plane(start - [0.0, 0.0, 0.03], [0.0, 0.0, 1.0])]

    offsets = [[0.0, 0.0, 0.0], [0.0, 0.0, -0.025], [0.03, 0.0, -0.04], [0.08, 0.02, -0.04]]
    return _closed_loop(panda, floor, np.array(offsets), 4.0)


class _NumpyQP:
    """The QP layer's torque written with NumPy's own calls (pinv, eye, vstack), on a twin
    OSQP workspace: the reference for the layer's lean arithmetic."""

    def __init__(self):
        self.previous = None
        self.pairs = []

    def torque(self, q, dq, task, y, contact_force):
        layer, model, nv = self.layer, self.layer.robot.model, len(dq)
        mass = mass_matrix(model, self.data, q)
        bias = pin.nonLinearEffects(model, self.data, q, dq) + layer.robot.viscous_friction * dq
        if contact_force is not None:
            bias = bias + task.jacobian[:3].T @ contact_force
        jacobian, w = task.jacobian, layer.posture_weight
        null = np.eye(nv) - np.linalg.pinv(jacobian, rcond=1e-10) @ jacobian
        kp, kd = layer.posture_gains
        posture = null @ (kp * (layer.q_posture - q) - kd * dq)
        cost = jacobian.T @ jacobian + (w + 1.0) * null + layer.regularisation * np.eye(nv)
        linear = -(jacobian.T @ (y - task.bias) + w * posture)
        low, high = torque_bounds(layer.torque_limits, None, self.previous, layer.period)
        lb, ub = acceleration_bounds(layer._limits, q, dq, layer.horizon, layer.period)
        rows = np.vstack([mass, np.eye(nv)])
        low, high = np.concatenate([low - bias, lb]), np.concatenate([high - bias, ub])
        self.previous = mass @ self.workspace.solve(cost, linear, rows, low, high) + bias
        return self.previous

    def wrap(self, controller):
        """Run the reference beside the controller's layer, and keep both torques."""
        self.layer, self.data = controller.inverse_dynamics, controller.robot.make_data()
        self.workspace = OSQPWorkspace(controller.robot.nv, 2 * controller.robot.nv, _OSQP_SETTINGS)
        lean = controller.inverse_dynamics.torque_values

        def both(q, dq, task, y, contact_force=None):
            torque, qdd = lean(q, dq, task, y, contact_force)
            self.pairs.append((torque.copy(), self.torque(q, dq, task, y, contact_force)))
            return torque, qdd

        controller.inverse_dynamics.torque_values = both


def test_the_lean_qp_step_gives_numpys_torques_bit_for_bit_in_closed_loop(panda):
    # the press scene's first 1.5 s: the descent, the touchdown and 0.5 s of pushing
    def floor(start):
        return [Plane(start - [0.0, 0.0, 0.03], [0.0, 0.0, 1.0])]

    offsets = [[0.0, 0.0, 0.0], [0.0, 0.0, -0.025], [0.03, 0.0, -0.04], [0.08, 0.02, -0.04]]
    reference = _NumpyQP()
    log, controller = _closed_loop(panda, floor, np.array(offsets), 1.5, wrap=reference.wrap)
    assert log["ctrl.hybrid"].any() and controller.inverse_dynamics.fallbacks == 0
    assert len(reference.pairs) == len(log.time)
    for lean, numpy_torque in reference.pairs:
        assert np.array_equal(lean, numpy_torque)


def test_free_space_tracking_of_a_3d_path_on_a_perturbed_model(free_run):
    log, controller = free_run
    error = np.linalg.norm(log["ctrl.reference"] - log["true.tip_position"], axis=1)
    assert np.sqrt(np.mean(error**2)) < 1.5e-3  # measured 0.78 mm (10 % mass error)
    assert np.degrees(np.max(np.linalg.norm(log["ctrl.orientation_error"], axis=1))) < 0.5
    assert not log["ctrl.hybrid"].any()
    assert np.all(np.isfinite(log["cmd.effort"])) and controller.faults == 0
    assert log["ctrl.s"][-1] == pytest.approx(3.0)  # the time law reached the path's end


def test_pressing_a_plane_holds_the_normal_force_and_finds_the_normal(press_run):
    log, controller = press_run
    assert np.all(np.isfinite(log["cmd.effort"])) and controller.faults == 0
    assert controller.inverse_dynamics.fallbacks == 0
    t, hybrid = log.time, log["ctrl.hybrid"]
    assert hybrid[t > 1.0].all()  # contact found on the way down, kept while sliding
    last = t > t[-1] - 1.0
    force = log["ctrl.normal_force"][last]
    windows = force[: len(force) // 100 * 100].reshape(-1, 100).mean(axis=1)  # 0.1 s means
    np.testing.assert_allclose(windows, 10.0, rtol=0.10)  # measured within 4.5 %
    true_normal_force = log["true.contact_force"][last][:, 2]
    assert np.mean(true_normal_force) == pytest.approx(10.0, rel=0.05)
    kinds = [event.kind for event in controller.replanner.events]
    assert kinds == ["contact_detected"]  # no direction jump on a plane (the settling gate)
    normal = log["ctrl.normal"][last]  # points into the floor: -z
    angle = np.degrees(np.arccos(np.clip(-normal[:, 2], -1.0, 1.0)))
    assert np.max(angle) < 6.0  # measured 3.9 deg max, 1.5 deg mean


@pytest.fixture(scope="module")
def lift_run(panda):
    # down onto the floor (contact height: 2 cm below the start), along it, then up and
    # away: the path crosses to the free side and the force loop must let go
    def floor(start):
        return [Plane(start - [0.0, 0.0, 0.03], [0.0, 0.0, 1.0])]

    offsets = [[0.0, 0.0, 0.0], [0.02, 0.0, -0.04], [0.05, 0.0, -0.035], [0.08, 0.0, 0.0]]
    return _closed_loop(panda, floor, np.array(offsets), 4.0)


def test_the_force_loop_lets_go_when_the_path_leaves_the_surface(lift_run):
    log, controller = lift_run
    t, hybrid = log.time, log["ctrl.hybrid"].astype(bool)
    assert np.all(np.isfinite(log["cmd.effort"])) and controller.faults == 0
    assert hybrid.sum() * 1e-3 > 0.5  # it pressed for a while
    last = len(t) - 1 - np.argmax(hybrid[::-1])  # the force loop's last period
    released = t[last]
    # released when the path is crossing_margin = 1 mm on the free side of the tip (event
    # 4): position control returns along a short segment from P(T), then the path
    kinds = [event.kind for event in controller.replanner.events]
    assert kinds == ["contact_detected", "path_crossed", "path_rejoined"]
    crossed = controller.replanner.events[1]
    assert crossed.time == pytest.approx(t[last + 1])
    gap = log["ctrl.reference"][:, 2] - log["true.tip_position"][:, 2]
    assert gap[last] == pytest.approx(1e-3, abs=3e-4)  # the a-priori path's last period
    assert np.all(gap[hybrid] < 1.3e-3)
    assert np.linalg.norm(log["ctrl.reference"][last + 1] - crossed.pose) < 1e-4
    assert not log["true.in_contact"][t > released + 0.3].any()
    end = t > t[-1] - 0.5
    error = np.linalg.norm(log["ctrl.reference"][end] - log["true.tip_position"][end], axis=1)
    assert error.max() < 2e-3  # back on the path


BAR_RADIUS = 0.03


@pytest.fixture(scope="module")
def bar_run(panda):
    # a bar (a cylinder along y, r = 3 cm) under the start; the path runs over it 1.5 cm
    # inside the ball centre's surface: the normal turns with the path's angle about the
    # axis, v / (R + r - 1.5 cm) ~ 2 rad/s
    centre = np.array([0.04, 0.0, -0.03 - BAR_RADIUS])
    reach = BAR_RADIUS + 0.01 - 0.015
    offsets = [np.zeros(3)] + [
        centre + reach * np.array([math.sin(a), 0.0, math.cos(a)])
        for a in np.radians([-35.0, 10.0, 50.0])
    ]

    def bar(start):
        return [Cylinder(start + centre, [0.0, 1.0, 0.0], BAR_RADIUS, 0.3)]

    return _closed_loop(panda, bar, np.array(offsets), 3.0, max_direction_rate=0.8)


def test_a_normal_turning_faster_than_v_max_is_a_direction_jump_in_closed_loop(bar_run):
    # seed 004 event 3 in space: |ndot| > V_max in contact -> position control (RETURN)
    # for at least the dwell, then contact regained once the normal has settled
    log, controller = bar_run
    assert np.all(np.isfinite(log["cmd.effort"])) and controller.faults == 0
    events = controller.replanner.events
    kinds = [event.kind for event in events]
    assert kinds[0] == "contact_detected" and "direction_jump" in kinds
    settle = SpatialContactSettings().normal_settle_time
    t, mode, rate = log.time, log["ctrl.mode"], log["ctrl.normal_rate"]
    for k, event in enumerate(events):
        if event.kind != "direction_jump":
            continue
        assert event.time > events[0].time + settle  # not from the touchdown's transient
        row = int(np.argmin(np.abs(t - event.time)))
        assert rate[row] > 0.8  # the rate the replanner was given, logged that period
        following = [e for e in events[k + 1 :] if e.kind != "direction_jump"]
        if following:  # the force loop comes back after the dwell (0.1 s) at the earliest
            assert following[0].kind == "contact_regained"
            assert following[0].time - event.time >= 0.1 - 1e-9
            assert np.all(mode[(t > event.time) & (t < following[0].time)] == 2.0)


def _reset_in_free_space(panda):
    """A controller reset on the Panda in free space, and its first observation."""
    sensor = SpatialForceTorqueSensor()
    sim = Simulator(
        panda,
        SpatialEnvironment([]),
        q0=Q0,
        physics_dt=FAST_PHYSICS_DT,
        contact_frame=TCP,
        sensor_frame=FLANGE,
        wrist_sensor=sensor,
    )
    start = panda.frame_position(Q0, TCP)
    path = SpatialCubicPath.through([[s, *(start + [0.01 * s, 0.0, 0.0])] for s in range(4)])
    controller = _controller(panda, sim, sensor, path)
    observation = sim.observe()
    controller.reset(observation)
    return controller, observation


def test_a_faulty_wrench_or_joint_reading_never_gives_a_nan_torque(panda):
    controller, observation = _reset_in_free_space(panda)
    bad = dict(observation.signals)
    bad["wrench6"] = np.full(6, np.nan)
    bad["q"] = np.full(7, np.nan)
    command = controller.step(0.0, Observation(0.0, bad, frozenset({"wrench6", "q"})))
    assert np.all(np.isfinite(command.effort)) and controller.faults == 2
    assert isinstance(command.diagnostics, SignalRecord)


@pytest.mark.filterwarnings("ignore:overflow:RuntimeWarning", "ignore:invalid:RuntimeWarning")
def test_a_running_away_joint_velocity_never_gives_a_nan_torque_or_an_exception(panda):
    # dq from +1e308 to -1e308 in one period: the filtered acceleration overflows, so the
    # wrench cannot be compensated (eq 6): the sample is discarded, a fault, no exception
    controller, observation = _reset_in_free_space(panda)
    fresh = frozenset({"wrench6", "q", "dq"})
    for k, velocity in enumerate((1e308, -1e308, -1e308)):
        signals = dict(observation.signals)
        signals["dq"] = np.full(7, velocity)
        command = controller.step(k * 1e-3, Observation(k * 1e-3, signals, fresh))
        assert np.all(np.isfinite(command.effort))
    assert controller.faults >= 2  # the discarded samples and the gravity fallbacks
