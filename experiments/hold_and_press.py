"""Hold a pose, then press on an unknown flat surface: the foundation's closed loop.

The SMART3-S2 holds q0 under joint-space PD + gravity compensation (on a nominal
model with masses +-10 %), then its reference moves the tip 15 mm below a table it has
not been told about, while a -25 N force feed-forward pushes down. The run checks the
plant's physics through the loop: the pose is held, the contact settles at a
penetration of F/k, and the wrist sensor reads contact + the tool's own load + bias.
Why it is set up so, and the findings: docs/experiments/hold_and_press.md.

Parameters and sources:
    q0 = (120, -60, 120) deg: our choice, an elbow-down pose inside the SMART joint
        limits with the tool pointing down (tip at x = 1.13 m, y = -0.436 m).
    table at y = -0.46 m (our choice, 9 mm below the wheel).
    kp = (8000, 4000, 400) N m/rad, kd = (600, 200, 15) N m s/rad: our choice.
    contact stiffness 2e4 N/m, damping 60 N s/m: simulator defaults (sim/contact.py).
    sensor: 2 ms sampling, bias and noise of sim/sensors.py; 1 ms control (seed 004
        sec VIII-A).
    Seeds (5 with --quick, 20 without) draw the nominal model's link masses and
        inertias (each within +-10 %, ``Robot.perturbed``) and the sensor's noise. The
        claims are the library's physics, so each must hold on every seed.

What the simulation shows (quick, seeds 0-4): 4 of 4 claims hold on every seed. The tip
drifts 0.000 mm while holding; pressed, it rests on the table at 58-72 N, 2.9-3.6 mm
deep, the penetration F/k to rounding, and the sensor's residual is 1.02-1.10 noise
sigmas RMS on its worst channel.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from interact.experiments._plotting import legend_below, new_figure, plot_behind

from interact.control.joint_pd import JointPDGravity
from interact.experiment import (
    EVERY_SEED,
    Replay,
    SeedClaim,
    SeededExperiment,
    SeedRun,
    Showcase,
    experiment_main,
)
from interact.log import Log, rms
from interact.loop import run as run_loop
from interact.robot import load_robot
from interact.sim.arm import Simulator
from interact.sim.contact import PenaltyContact
from interact.sim.obstacles import Environment, HalfPlane
from interact.sim.sensors import ForceTorqueSensor

NAME = "hold_and_press"
Q0_DEG = (120.0, -60.0, 120.0)
TABLE_HEIGHT = -0.46
PRESS_DEPTH = 0.015
PUSH_FORCE = 25.0
MASS_SCALE = 0.1


def _smooth_step(t: float, start: float, length: float) -> float:
    s = min(max((t - start) / length, 0.0), 1.0)
    return s * s * (3.0 - 2.0 * s)


def _environment() -> Environment:
    return Environment((HalfPlane([0.0, TABLE_HEIGHT], [0.0, 1.0]),))


def _durations(quick: bool) -> tuple[float, float]:
    """Hold and press durations (s): 1 s + 2 s, or 0.5 s + 1 s when ``quick``."""
    return (0.5, 1.0) if quick else (1.0, 2.0)


SWEEP_PARAMETERS = {
    "mass_scale": "the nominal model's link mass and inertia error, +- (fraction; 0.1)",
    "push_force_n": "the press's force feed-forward (N; 25)",
}
"""What ``interact sweep hold_and_press --param NAME=...`` may vary (run_seed's keywords)."""


def run_seed(
    seed: int,
    *,
    quick: bool,
    keep_logs: bool,
    progress: bool,
    mass_scale: float = MASS_SCALE,
    push_force_n: float = PUSH_FORCE,
) -> SeedRun:
    """Hold, then press, with the nominal model and the sensor noise of ``seed``.

    ``mass_scale`` and ``push_force_n`` (:data:`SWEEP_PARAMETERS`) default to the
    experiment's values.
    """
    hold, press = _durations(quick)
    plant_robot = load_robot("smart3s2")
    nominal = plant_robot.perturbed(mass_scale=mass_scale, seed=seed)
    q0 = np.radians(Q0_DEG)
    start_pose = plant_robot.task_pose(q0)
    pressed_pose = start_pose + np.array(
        [0.0, -PRESS_DEPTH - (start_pose[1] - TABLE_HEIGHT - 0.015), 0.0]
    )
    q_pressed = nominal.solve_task_pose(pressed_pose, q0)
    sensor = ForceTorqueSensor(rng=np.random.default_rng(seed))
    sim = Simulator(plant_robot, _environment(), q0=q0, force_sensor=sensor)

    def reference(t: float) -> np.ndarray:
        return q0 + _smooth_step(t, hold, 0.4) * (q_pressed - q0)

    def push(t: float) -> np.ndarray:
        return np.array([0.0, -push_force_n * _smooth_step(t, hold, 0.4)])

    controller = JointPDGravity(
        nominal,
        kp=[8000.0, 4000.0, 400.0],
        kd=[600.0, 200.0, 15.0],
        reference=reference,
        force_feedforward=push,
    )
    log = run_loop(sim, controller, hold + press, progress=progress, metadata={"seed": seed})

    t = log.time
    tip = log["true.tip_pose"]
    holding = t < hold
    settled = t > hold + press * 0.6
    drift = float(np.max(np.linalg.norm(tip[holding, :2] - start_pose[:2], axis=1)))
    normal_force = log["true.contact_force"][settled, 1]
    penetration = log["true.penetration"][settled]
    stiffness = sim.contact_law.stiffness
    # The damper term c * deltadot is zero on average once settled, so the static
    # law delta = F / k holds up to the velocity noise of the resting contact.
    spring_error = float(np.max(np.abs(penetration - normal_force / stiffness)))
    reading = log["obs.wrench"]
    expected = log["true.contact_wrench"] + log["true.tool_wrench"] + sensor.bias
    sensor_residual = rms(reading[settled] - expected[settled])
    cases = {
        "hold": {
            "tip_drift_mm": 1e3 * drift,
            "joint_error_rms_rad": rms(log["ctrl.joint_error"][holding], None),
        },
        "press": {
            "normal_force_n": float(np.mean(normal_force)),
            "penetration_mm": 1e3 * float(np.mean(penetration)),
            "spring_law_error_um": 1e6 * spring_error,
            "spring_law_error_pct": 100.0 * spring_error / float(np.mean(penetration)),
            "sensor_fy_n": float(np.mean(reading[settled, 1])),
            "sensor_residual_fx_n": float(sensor_residual[0]),
            "sensor_residual_fy_n": float(sensor_residual[1]),
            "sensor_residual_tz_nm": float(sensor_residual[2]),
            "sensor_residual_worst_sigmas": float(
                np.max(sensor_residual / np.asarray(sensor.noise_std))
            ),
        },
    }
    return SeedRun(cases, {"run": log} if keep_logs else {})


CLAIMS = [
    SeedClaim.at_most(
        "holding: tip drift below 1 mm (mm)",
        lambda c: c["hold"]["tip_drift_mm"],
        1.0,
        on=EVERY_SEED,
    ),
    SeedClaim.at_least(
        "pressing: the tip is in contact at the end (N of normal force)",
        lambda c: c["press"]["normal_force_n"],
        5.0,
        on=EVERY_SEED,
    ),
    SeedClaim.at_most(
        "static contact: penetration equals F/k within 2 % of the mean penetration "
        "(largest error, % of the mean penetration)",
        lambda c: c["press"]["spring_law_error_pct"],
        2.0,
        on=EVERY_SEED,
    ),
    SeedClaim.at_most(
        "sensor reads contact + tool load + bias within 1.5 noise sigma RMS"
        " (worst channel, sigmas)",
        lambda c: c["press"]["sensor_residual_worst_sigmas"],
        1.5,
        on=EVERY_SEED,
    ),
]


def _parameters(quick: bool) -> dict[str, Any]:
    """Return the run's parameters: hold 1 s, then press 2 s (0.5 s + 1 s when ``quick``)."""
    hold, press = _durations(quick)
    return {
        "q0_deg": Q0_DEG,
        "table_height_m": TABLE_HEIGHT,
        "push_force_n": PUSH_FORCE,
        "press_depth_m": PRESS_DEPTH,
        "mass_scale": MASS_SCALE,
        "hold_s": hold,
        "press_s": press,
    }


def _showcase(shown: SeedRun, quick: bool) -> Showcase:
    log = shown.logs["run"]
    return Showcase(
        {"hold_and_press": _figure(log, _durations(quick)[0])},
        Replay(load_robot("smart3s2"), log, _environment()),
    )


def _figure(log: Log, hold: float) -> Any:
    figure = new_figure(8, 6.5)
    height_axis, force_axis = figure.subplots(2, 1, sharex=True)
    _draw_height(height_axis, log)
    _draw_force(force_axis, log)
    for axis in (height_axis, force_axis):
        axis.axvline(hold, color="k", ls=":", lw=1.0, label="press starts (reference moves down)")
    force_axis.set_xlabel("time [s]")
    legend_below(figure, ncols=2)
    figure.suptitle(
        "Hold, then press on a table the controller does not know: tip height and force"
    )
    return figure


def _draw_height(axis: Any, log: Log) -> None:
    """Draw the wheel's lowest point against the table's surface (mm)."""
    table_mm = 1e3 * TABLE_HEIGHT
    lowest_mm = 1e3 * (log["true.tip_pose"][:, 1] - PenaltyContact().wheel_radius)
    axis.axhspan(table_mm - 6.0, table_mm, color="tan", alpha=0.5, label="table (y < -460 mm)")
    axis.axhline(table_mm, color="saddlebrown", lw=1.0)
    axis.plot(log.time, lowest_mm, color="C0", label="wheel's lowest point, true")
    axis.set_ylim(table_mm - 6.0, max(lowest_mm) + 3.0)
    axis.set_ylabel("height y [mm]")
    axis.set_title("tip height: the wheel sinks into the table by F/k (penalty contact)")


def _draw_force(axis: Any, log: Log) -> None:
    """Draw the table's true push on the tip (world y) and the raw sensor f_y (its axes)."""
    plot_behind(
        axis,
        log.time,
        log["true.contact_force"][:, 1],
        "table's push on the tip, true (world y, up)",
    )
    axis.plot(
        log.time,
        log["obs.wrench"][:, 1],
        color="C3",
        lw=0.6,
        label="sensor f_y, raw: the force the tool exerts on the sensor, in the sensor's axes",
    )
    axis.set_ylabel("vertical force [N]")
    axis.set_title(
        "the tool points down, so the sensor's y axis points down: the table's upward push\n"
        "reads negative (plus the tool's 2.5 N weight and the sensor's bias)",
        fontsize=9,
    )


def case_names(quick: bool) -> list[str]:
    """Return the cases each seed reports: the two phases of its one run."""
    return ["hold", "press"]


run = SeededExperiment(NAME, run_seed, CLAIMS, _parameters, _showcase, case_names).run


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: ``interact run hold_and_press [--quick] [--out DIR]``."""
    return experiment_main(NAME, run, argv, description=__doc__.splitlines()[0])


if __name__ == "__main__":
    raise SystemExit(main())
