"""QP inverse dynamics: eq 23-24 when no bound acts, the best task error when one does."""

import numpy as np
import pinocchio as pin
import pytest

from interact.control import (
    PD,
    ContactSettings,
    HybridForceMotionController,
    QPInverseDynamics,
    TaskInverseDynamics,
)
from interact.control.qp_inverse_dynamics import within_bounds
from interact.errors import ConfigurationError
from interact.estimation.tip_dynamics import TipDynamics
from interact.loop import run
from interact.planning import CubicPath, Replanner, TrapezoidalSpeed
from interact.sim import Disk, Environment, Simulator

TIP = TipDynamics(np.array([0.9, -1.4, 0.03, 0.25, 6.52e-4, 9.25e-3]), np.zeros(3), 1.0)


def _state(smart, rng):
    q = np.radians([135.0, -85.0, 80.0]) + rng.uniform(-0.3, 0.3, 3)
    dq = rng.uniform(-0.5, 0.5, 3)
    task = smart.planar_task_map("tip").values(q, dq)
    y = rng.uniform(-2.0, 2.0, 3).tolist()
    return q, dq, task, y


def _solve(layer, q, dq, task, y, force=None):
    inverse, _ = layer.inverse_values(task.jacobian)
    torque, qdd = layer.torque_values(q, dq, task, y, inverse, force)
    return np.array(torque), np.array(qdd)


def test_with_no_bound_active_the_qp_gives_the_analytic_torque(smart, rng):
    analytic = TaskInverseDynamics(smart)
    qp = QPInverseDynamics(smart, analytic, torque_limits=np.full(3, 1e5), use_joint_limits=False)
    for _ in range(20):
        q, dq, task, y = _state(smart, rng)
        expected, qdd_expected = _solve(analytic, q, dq, task, y, (3.0, -4.0))
        torque, qdd = _solve(qp, q, dq, task, y, (3.0, -4.0))
        assert qp.last_status == "solved"
        assert np.max(np.abs(torque - expected)) < 1e-6  # N m, the solver's tolerance
        assert np.max(np.abs(qdd - qdd_expected)) < 1e-6


def test_under_a_torque_limit_the_qp_tracks_the_task_better_than_clipping(smart, rng):
    analytic = TaskInverseDynamics(smart)
    limits = np.array([40.0, 30.0, 4.0])
    qp = QPInverseDynamics(smart, analytic, torque_limits=limits, use_joint_limits=False)
    model, data = smart.model, smart.make_data()
    checked = 0
    for _ in range(40):
        q, dq, task, y = _state(smart, rng)
        y = [20.0 * v for v in y]  # far beyond what the limits allow
        expected, qdd_expected = _solve(analytic, q, dq, task, y)
        if np.all(np.abs(expected) <= limits):
            continue
        torque, qdd = _solve(qp, q, dq, task, y)
        assert np.all(np.abs(torque) <= limits * (1 + 1e-6))
        # The clipped analytic torque is feasible too; its acceleration is B^-1 (tau - b).
        mass = pin.crba(model, data, q)
        mass = np.triu(mass) + np.triu(mass, 1).T
        bias = expected - mass @ qdd_expected
        clipped_qdd = np.linalg.solve(mass, np.clip(expected, -limits, limits) - bias)
        jacobian = np.array(task.jacobian)
        qp_error = np.linalg.norm(jacobian @ (qdd - qdd_expected))
        clipped_error = np.linalg.norm(jacobian @ (clipped_qdd - qdd_expected))
        assert qp_error <= clipped_error + 1e-6
        checked += 1
    assert checked >= 10


def test_the_warm_started_workspace_solves_as_a_fresh_qpsolvers_setup_each_step(smart, rng):
    """A drifting sequence of problems with the torque and rate limits active."""
    limits = np.array([40.0, 30.0, 4.0])
    layers = [
        QPInverseDynamics(smart, torque_limits=limits, rate_limit=np.full(3, 2e3), warm_start=w)
        for w in (True, False)
    ]
    q, dq, task, y = _state(smart, rng)
    active = 0
    for step in range(60):
        q = q + 1e-3 * dq
        task = smart.planar_task_map("tip").values(q, dq)
        y = [v + 0.5 * np.sin(0.2 * step) for v in y]
        (warm, warm_qdd), (fresh, fresh_qdd) = (_solve(layer, q, dq, task, y) for layer in layers)
        assert [layer.last_status for layer in layers] == ["solved", "solved"]
        assert np.max(np.abs(warm - fresh)) < 1e-6  # N m, the solver's tolerance
        assert np.max(np.abs(warm_qdd - fresh_qdd)) < 1e-6
        active += bool(np.any(np.abs(fresh) >= limits * (1 - 1e-6)))
    assert active >= 10  # the limits shaped the answer, not only the cost


def test_the_rate_limit_bounds_the_torque_step(smart, rng):
    qp = QPInverseDynamics(smart, rate_limit=np.full(3, 1000.0), use_joint_limits=False)
    q, dq, task, y = _state(smart, rng)
    first, _ = _solve(qp, q, dq, task, y)
    second, _ = _solve(qp, q, dq, task, [v + 50.0 for v in y])
    assert np.all(np.abs(second - first) <= 1000.0 * 1e-3 * (1 + 1e-6))


def test_the_position_limit_holds_over_the_horizon(smart, rng):
    qp = QPInverseDynamics(smart, horizon=0.05)
    lower, upper = smart.position_limits
    q, dq, task, y = _state(smart, rng)
    q = q.copy()
    q[2] = upper[2] - 0.01
    dq = np.array([0.0, 0.0, 0.4])  # heading for the wrist's upper stop
    task = smart.planar_task_map("tip").values(q, dq)
    _, qdd = _solve(qp, q, dq, task, [0.0, 0.0, 50.0])
    assert q[2] + dq[2] * 0.05 + 0.5 * qdd[2] * 0.05**2 <= upper[2] + 1e-6


def test_contradictory_bounds_fall_back_to_the_clipped_analytic_torque(smart, rng):
    limits = np.array([1.0, 1.0, 0.1])  # cannot even hold the arm up
    qp = QPInverseDynamics(smart, torque_limits=limits, horizon=0.01)
    q, dq, task, y = _state(smart, rng)
    q = q.copy()
    q[2] = smart.position_limits[1][2] - 1e-4
    dq = np.array([0.0, 0.0, 2.0])  # must brake harder than the wrist's 0.1 N m allows
    task = smart.planar_task_map("tip").values(q, dq)
    torque, _ = _solve(qp, q, dq, task, y)
    assert qp.fallbacks == 1 and "infeasible" in qp.last_status
    assert np.all(np.isfinite(torque)) and np.all(np.abs(torque) <= limits)


def test_an_unknown_solver_is_refused_with_the_installed_ones(smart):
    with pytest.raises(ConfigurationError, match="osqp"):
        QPInverseDynamics(smart, solver="no-such-solver")


def test_the_hybrid_controller_runs_on_the_qp_layer_like_on_the_analytic_one(smart):
    path = CubicPath.through(
        [
            (0, 1.12, -0.52, 2.79),
            (1 / 3, 1.20, -0.68, 2.79),
            (2 / 3, 1.32, -0.68, 2.79),
            (1, 1.40, -0.52, 2.79),
        ]
    )
    speed = TrapezoidalSpeed(path.length(), cruise=0.06, ramp_time=0.5)
    q0 = smart.solve_task_pose(path.pose(0.0), np.radians([138, -84, 105]))
    finals = []
    for layer in (None, QPInverseDynamics(smart)):
        controller = HybridForceMotionController(
            smart,
            TIP,
            Replanner(path, speed),
            PD.critically_damped(40.0),
            PD.critically_damped(40.0, size=1),
            ContactSettings(desired_force=20.0),
            inverse_dynamics=layer,
        )
        sim = Simulator(smart, Environment((Disk([1.26, -0.98], 0.34),)), q0=q0)
        log = run(sim, controller, 1.0)
        assert np.all(np.isfinite(log["cmd.effort"]))
        finals.append(log["true.tip_pose"][-1])
        if layer is not None:
            assert layer.fallbacks == 0
    assert np.linalg.norm(finals[0][:2] - finals[1][:2]) < 1e-4  # m


def test_contradictory_bounds_give_no_solution_instead_of_an_osqp_error():
    from interact.control._osqp_workspace import OSQPWorkspace

    workspace = OSQPWorkspace(2, 2, {"eps_abs": 1e-9})
    cost, linear, rows = np.eye(2), np.zeros(2), np.eye(2)
    solved = workspace.solve(cost, linear, rows, np.array([-1.0, -1.0]), np.array([1.0, 1.0]))
    np.testing.assert_allclose(solved, 0.0, atol=1e-6)
    # a joint past its velocity limit can ask for lower > upper (spatial_wiping met it)
    assert workspace.solve(cost, linear, rows, np.array([-1.0, 2.0]), np.array([1.0, 1.5])) is None
    again = workspace.solve(cost, linear, rows, np.array([-1.0, -1.0]), np.array([1.0, 1.0]))
    np.testing.assert_allclose(again, 0.0, atol=1e-6)  # set up afresh after the refusal


def test_data_osqp_refuses_gives_no_solution_instead_of_an_osqp_error():
    # a plant running away: an upper bound of -inf (OSQP clamps -inf lower bounds to -1e30
    # and then refuses them as above it), or a NaN cost; both on setup and on update
    from interact.control._osqp_workspace import OSQPWorkspace

    workspace = OSQPWorkspace(2, 2, {"eps_abs": 1e-9})
    cost, linear, rows = np.eye(2), np.zeros(2), np.eye(2)
    free, minus_inf = np.array([-np.inf, -1.0]), np.array([-np.inf, 1.0])
    assert workspace.solve(cost, linear, rows, free, minus_inf) is None  # setup
    ok = workspace.solve(cost, linear, rows, np.array([-1.0, -1.0]), np.array([1.0, 1.0]))
    np.testing.assert_allclose(ok, 0.0, atol=1e-6)
    assert workspace.solve(cost, linear, rows, free, minus_inf) is None  # update
    nan_cost = np.array([[np.nan, 0.0], [0.0, 1.0]])
    assert workspace.solve(nan_cost, linear, rows, -np.ones(2), np.ones(2)) is None


def test_within_bounds_is_the_array_test_per_joint(rng):
    # the reference: the bounds widened by the solver's tolerance, as arrays
    def array_form(qdd, tau, limits, low, high, lb, ub):
        slack = 1e-6 * (1.0 + np.abs(limits))
        return bool(
            np.all(
                (tau >= low - slack)
                & (tau <= high + slack)
                & (qdd >= lb - 1e-6 * (1.0 + np.abs(lb)))
                & (qdd <= ub + 1e-6 * (1.0 + np.abs(ub)))
            )
        )

    outcomes = set()
    for k in range(3000):
        limits = rng.uniform(1.0, 80.0, 7)
        low, high = -limits + rng.uniform(0.0, 1e-5, 7) * (k % 2), limits.copy()
        lb = rng.uniform(-50.0, 0.0, 7)
        ub = lb + rng.uniform(0.0, 100.0, 7)
        tau = rng.uniform(-1.0, 1.0, 7) * limits * (1.0 + 2e-6 * (k % 3))
        qdd = rng.uniform(lb - 1e-4, ub + 1e-4)
        if k % 7 == 0:
            tau[k % 5] = np.nan
        if k % 11 == 0:
            ub[k % 3] = np.inf
        if k % 13 == 0:
            qdd[0] = ub[0] + 1e-6 * (1.0 + abs(ub[0]))  # on the widened bound
        expected = array_form(qdd, tau, limits, low, high, lb, ub)
        assert within_bounds(qdd, tau, limits, (low, high), (lb, ub)) == expected
        outcomes.add(expected)
    assert outcomes == {True, False}
