"""QP inverse dynamics against the analytic eq 23-24: cost per control step.

Both layers on the SMART3-S2's nominal model, on the same random states, in
microseconds and in ``pin.rnea`` calls measured in the same run (medians of repeats).
The QP runs under the model's torque limits and joint limits; its cost is OSQP's
setup and solve of a 3-variable problem with 6 inequality rows and bounds.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
import pinocchio as pin

from interact.control import QPInverseDynamics, TaskInverseDynamics
from interact.robot import load_robot


def _median_us(fn, number: int, repeat: int) -> float:
    samples = []
    for _ in range(repeat):
        started = time.perf_counter()
        for _ in range(number):
            fn()
        samples.append((time.perf_counter() - started) / number * 1e6)
    return statistics.median(samples)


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
        ("QP (OSQP), limits on", QPInverseDynamics(robot)),
    ):
        inverse, _ = layer.inverse_values(task.jacobian)
        results[name] = _median_us(
            lambda layer=layer, inverse=inverse: layer.torque_values(q, dq, task, y, inverse),
            200,
            repeat,
        )
    print(f"baseline pin.rnea: {rnea:.2f} us")
    for name, us in results.items():
        print(f"{name:>24}: {us:8.1f} us  {us / rnea:7.1f} rnea")
    analytic, qp = results.values()
    print(f"{'QP / analytic':>24}: {qp / analytic:8.1f} x")


if __name__ == "__main__":
    main()
