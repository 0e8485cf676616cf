"""QP inverse dynamics against the analytic eq 23-24: cost per control step.

Both layers on the SMART3-S2's nominal model, on the same random states, in
microseconds and in ``pin.rnea`` calls measured in the same run (medians of repeats).
The QP runs under the model's torque limits and joint limits, a 3-variable problem
with 6 constraint rows, two ways: OSQP's workspace kept over the steps and warm-started
(the default), and a fresh ``qpsolvers.solve_qp`` setup every step. The steps are a
drifting sequence (the state moves as in a 1 kHz loop), as a control loop sees them.

Then the same for the 7-DOF Panda's spatial layer (``SpatialQPInverseDynamics``, 7
variables, posture task on, the model's torque and joint limits): its QP step against its
analytic unbounded optimum (damped pseudo-inverse, eq 24 for a redundant arm), each in
``pin.rnea`` calls of the Panda.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
import pinocchio as pin

from interact.control import QPInverseDynamics, SpatialQPInverseDynamics, TaskInverseDynamics
from interact.control.spatial_task import SpatialTaskMap
from interact.robot import load_robot


def _median_us(fn, number: int, repeat: int) -> float:
    samples = []
    for _ in range(repeat):
        started = time.perf_counter()
        for _ in range(number):
            fn()
        samples.append((time.perf_counter() - started) / number * 1e6)
    return statistics.median(samples)


def _drifting_steps(layer, inverse, q, dq, task, y):
    """Return a step of ``layer`` whose task acceleration drifts a little call to call."""
    calls = iter(range(10**9))

    def step() -> None:
        wobble = 0.01 * np.sin(1e-3 * next(calls))
        layer.torque_values(q, dq, task, [v + wobble for v in y], inverse)

    return step


def main() -> None:
    """Print the cost of one step of each layer and their ratio."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    repeat = 5 if parser.parse_args().quick else 15
    robot = load_robot("smart3s2")
    rng = np.random.default_rng(0)
    q = np.radians([135.0, -85.0, 80.0]) + rng.uniform(-0.2, 0.2, 3)
    dq = rng.uniform(-0.3, 0.3, 3)
    task = robot.planar_task_map("tip").values(q, dq)
    y = [0.5, -0.3, 1.0]
    model, data = robot.model, robot.make_data()
    rnea = _median_us(lambda: pin.rnea(model, data, q, dq, dq), 2000, repeat)
    results = {}
    for name, layer in (
        ("analytic eq 23-24", TaskInverseDynamics(robot)),
        ("QP, OSQP warm-started", QPInverseDynamics(robot)),
        ("QP, fresh qpsolvers setup", QPInverseDynamics(robot, warm_start=False)),
    ):
        inverse, _ = layer.inverse_values(task.jacobian)
        results[name] = _median_us(_drifting_steps(layer, inverse, q, dq, task, y), 200, repeat)
    print(f"baseline pin.rnea: {rnea:.2f} us")
    for name, us in results.items():
        print(f"{name:>26}: {us:8.1f} us  {us / rnea:7.1f} rnea")
    analytic, warm, fresh = results.values()
    print(f"{'warm QP / analytic':>26}: {warm / analytic:8.1f} x")
    print(f"{'fresh QP / warm QP':>26}: {fresh / warm:8.1f} x")
    _spatial(repeat)


def _spatial(repeat: int) -> None:
    """The Panda's spatial layer: the QP step against its analytic optimum."""
    panda = load_robot("panda")
    q = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
    dq = np.full(7, 0.1)
    task = SpatialTaskMap(panda, "panda_hand_tcp").values(q, dq)
    y, force = np.array([0.2, -0.1, 0.3, 0.0, 0.1, 0.0]), np.array([0.0, 0.0, -10.0])
    layer = SpatialQPInverseDynamics(panda, posture_weight=1.0, q_posture=q)
    model, data = panda.model, panda.make_data()
    rnea = _median_us(lambda: pin.rnea(model, data, q, dq, dq), 2000, repeat)
    calls = iter(range(10**9))

    def qp_step() -> None:
        layer.torque_values(q, dq, task, y + 0.01 * np.sin(1e-3 * next(calls)), force)

    qp = _median_us(qp_step, 200, repeat)
    analytic = _median_us(lambda: layer.analytic_values(q, dq, task, y, force), 200, repeat)
    print(f"Panda pin.rnea: {rnea:.2f} us")
    for name, us in (("spatial analytic optimum", analytic), ("spatial QP, OSQP warm", qp)):
        print(f"{name:>26}: {us:8.1f} us  {us / rnea:7.1f} rnea")
    print(f"{'spatial QP / analytic':>26}: {qp / analytic:8.1f} x")


if __name__ == "__main__":
    main()
