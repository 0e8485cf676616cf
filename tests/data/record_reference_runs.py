"""Record closed-loop runs of the SMART3-S2 for the lean-core regression tests.

Written once with the code of commit d20f2c2 (before the fast core), it stores per run
the observation sequence the controller saw (``q``, ``dq``, ``wrench`` and which were
fresh), the torques it returned, and the plant's true ``q``, ``dq`` at each control
instant under those torques. ``tests/test_recorded_runs.py`` replays the observations
into today's controllers (torques must agree to 1e-9 N m) and the torques into today's
simulator (the true state must agree). Run ``python tests/data/record_reference_runs.py``
to regenerate (it then records the current code, not the historical one).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import interact
from interact.control import PD, ContactSettings, HybridForceMotionController
from interact.control.joint_pd import JointPDGravity
from interact.control.laws import FirstOrderSlidingMode, SuboptimalSlidingMode
from interact.estimation import TipDynamics
from interact.planning import CubicPath, Replanner, TrapezoidalSpeed
from interact.sim import Disk, Environment, Polygon, Simulator
from interact.sim.sensors import SMART3S2_ENCODER_RESOLUTION, ForceTorqueSensor

HERE = Path(__file__).resolve().parent
POINTS = (
    (0, 1.12, -0.52, 2.79),
    (1 / 3, 1.20, -0.68, 2.79),
    (2 / 3, 1.32, -0.68, 2.79),
    (1, 1.40, -0.52, 2.79),
)
TIP = np.array([0.9, -1.4, 0.03, 0.25, 6.52e-4, 9.25e-3])
OBSTACLES = {"disk": Disk([1.26, -0.98], 0.34), "block": Polygon.box([1.22, -0.69], 0.34, 0.10)}
ETA_JOINT = np.array([6.0, 9.0, 16.0])
ETA_NORMAL = 1.2
W = 40.0


def laws(kind: str):
    """The three laws with capisani2012-like gains (fixed numbers, not measured)."""
    if kind == "pd":
        return PD.critically_damped(W), PD.critically_damped(W, size=1)
    if kind == "fosm":
        a, n = 1.5 * ETA_JOINT, 1.5 * np.array([ETA_NORMAL])
        return (
            FirstOrderSlidingMode(W, a, a / (2 * W), size=3),
            FirstOrderSlidingMode(W, n, n / (2 * W), size=1),
        )
    drift, drift_n = W * ETA_JOINT, W * np.array([ETA_NORMAL])
    return (
        SuboptimalSlidingMode(
            W,
            5 * drift,
            0.5,
            1e-3,
            drift,
            output_limit=3 * ETA_JOINT,
            extremum_hysteresis=5e-3,
            size=3,
        ),
        SuboptimalSlidingMode(
            W, 5 * drift_n, 0.5, 2e-3, drift_n, output_limit=3 * ETA_NORMAL, size=1
        ),
    )


def build(obstacle: str, law: str, seed: int):
    plant = interact.load_robot("smart3s2")
    nominal = plant.perturbed(mass_scale=0.1, friction_scale=0.9, seed=seed)
    path = CubicPath.through(POINTS)
    speed = TrapezoidalSpeed(path.length(), cruise=0.06, ramp_time=0.5)
    q0 = plant.solve_task_pose(path.pose(0.0), np.radians([138, -84, 105]))
    sensor = ForceTorqueSensor(bias=TIP[:3], rng=np.random.default_rng(seed))
    sim = Simulator(plant, Environment((OBSTACLES[obstacle],)), q0=q0, force_sensor=sensor)
    position_law, force_law = laws(law)
    controller = HybridForceMotionController(
        nominal,
        TipDynamics(TIP, np.zeros(3), 1.0),
        Replanner(path, speed),
        position_law=position_law,
        force_law=force_law,
        settings=ContactSettings(desired_force=20.0, friction_error_rate=40.0),
    )
    return sim, controller, speed.duration + 1.0


def excitation(q0):
    def reference(t):
        phase = 2 * np.pi * np.array([0.4, 0.6, 0.9]) * t
        return q0 + min(t, 1.0) * np.array([0.08, 0.12, 0.35]) * np.sin(phase)

    return reference


def build_joint_pd(seed: int):
    plant = interact.load_robot("smart3s2")
    nominal = plant.perturbed(mass_scale=0.1, friction_scale=0.9, seed=seed)
    q0 = np.radians([135.0, -85.0, 80.0])
    sim = Simulator(
        plant, Environment(), q0=q0, force_sensor=ForceTorqueSensor(rng=np.random.default_rng(seed))
    )
    controller = JointPDGravity(
        nominal, [20000.0, 8000.0, 800.0], [1500.0, 400.0, 30.0], excitation(q0)
    )
    return sim, controller, 3.0


def record(sim, controller, duration: float) -> dict[str, np.ndarray]:
    steps = int(round(duration / 1e-3))
    rows = {k: [] for k in ("q", "dq", "wrench", "fresh", "torque", "true_q", "true_dq")}
    observation = sim.observe()
    controller.reset(observation)
    rows["initial_q"], rows["initial_dq"] = sim.q, sim.v
    for _ in range(steps):
        command = controller.step(sim.time, observation)
        for name in ("q", "dq", "wrench"):
            rows[name].append(observation[name])
        rows["fresh"].append([name in observation.fresh for name in ("q", "dq", "wrench")])
        rows["torque"].append(command.effort)
        sim.apply(command)
        sim.advance(1e-3)
        rows["true_q"].append(sim.q)
        rows["true_dq"].append(sim.v)
        observation = sim.observe()
    return {k: np.asarray(v) for k, v in rows.items()}


def compact(rows: dict[str, np.ndarray], steps: int, truth_steps: int) -> dict[str, np.ndarray]:
    """Keep ``steps`` control periods, the angles as encoder counts, the held wrench once."""
    fresh = rows["fresh"][:steps]
    sampled = fresh[:, 2].copy()
    sampled[0] = True  # the reading taken at reset, held until the first fresh sample
    counts = np.round(rows["q"][:steps] / SMART3S2_ENCODER_RESOLUTION).astype(np.int32)
    out = {
        "q_counts": counts,
        "dq": rows["dq"][:steps],
        "fresh": fresh,
        "wrench_samples": rows["wrench"][:steps][sampled],
        "torque": rows["torque"][:steps],
        "initial_q": rows["initial_q"],
        "initial_dq": rows["initial_dq"],
    }
    if truth_steps:
        out["true_q"] = rows["true_q"][:truth_steps]
        out["true_dq"] = rows["true_dq"][:truth_steps]
    return out


def main() -> None:
    arrays = {}
    runs = {
        "disk_pd": (build("disk", "pd", 0), 7000, 3000),
        "block_fosm": (build("block", "fosm", 1), 7000, 0),
        "block_sosm": (build("block", "sosm", 2), 7000, 0),
        "joint_pd": (build_joint_pd(4), 2000, 0),
    }
    for run, ((sim, controller, _), steps, truth_steps) in runs.items():
        rows = record(sim, controller, steps * 1e-3)
        for name, value in compact(rows, steps, truth_steps).items():
            arrays[f"{run}/{name}"] = value
        print(run, "done", file=sys.stderr)
    np.savez_compressed(HERE / "reference_runs.npz", **arrays)


if __name__ == "__main__":
    main()
