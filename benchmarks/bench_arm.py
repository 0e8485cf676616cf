"""The SMART3-S2 closed loop, its physics step and its hybrid control step, in pin.rnea calls.

Every cost is a ratio against ``pin.rnea`` (and ``pin.aba`` for the physics step) timed
in the same run on the same model, so the figures carry across machines (they differ
about 3x in speed). Times are medians over repeats of the thread's CPU time
(``time.thread_time``): on an idle machine it equals the wall time, and on a loaded one
it does not count the time the process waited for a core.

Reported, on the README's library example (hybrid controller with PD laws, the tip
sliding on the cylinder, sensors, logging, 1 ms control period), over its whole run:

- one simulated millisecond of the closed loop, in the reference mode (0.1 ms physics)
  and in the fast mode (1 ms physics; targets: <= 333 and <= 83 rnea), and the
  real-time factor of each;
- one hybrid control step, averaged over the run (target <= 60 rnea), itemised into its
  parts (sensing: the compiled call of encoders, task kinematics, tip velocity and the
  contact wrench of eq 5-9; contact estimation: the flag and the direction's rate on
  fresh force samples; replanning, position and force feedback, inverse dynamics, the
  rest: projectors and diagnostics);
- the loop's other parts per control period: physics, observation, truth, log row;
- one physics step as a multiple of ``pin.aba``.

A part is timed by wrapping its callable; the timer's own cost (``timer_cost_us`` per
call, two thread-clock reads, measured on a no-op) is taken out of every timed figure.
The step's parts and rest still sum to some 10 rnea more than the untimed step: the
timers also slow the code around them (caches), which a no-op cannot measure.

Run ``python benchmarks/bench_arm.py [--quick]``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import pinocchio as pin

import interact
from interact.control import PD, ContactSettings, HybridForceMotionController
from interact.estimation import TipDynamics
from interact.planning import CubicPath, Replanner, TrapezoidalSpeed
from interact.sim import FAST_PHYSICS_DT, REFERENCE_PHYSICS_DT, Disk, Environment, Simulator

POINTS = (
    (0, 1.12, -0.52, 2.79),
    (1 / 3, 1.20, -0.68, 2.79),
    (2 / 3, 1.32, -0.68, 2.79),
    (1, 1.40, -0.52, 2.79),
)
TIP = np.array([0.9, -1.4, 0.03, 0.25, 6.52e-4, 9.25e-3])
_clock = time.thread_time
PARTS = {
    "sensing": ("_sense",),
    "contact_estimation": ("_update_contact",),
    "replanning": ("_replan",),
    "position_feedback": ("_position_feedback",),
    "force_feedback": ("_force_feedback",),
    "inverse_dynamics": ("inverse_dynamics.inverse_values", "inverse_dynamics.torque_values"),
}


def readme_loop(physics_dt: float) -> tuple[Simulator, HybridForceMotionController, float]:
    """The README's library example: plant, controller and the run's duration (s)."""
    plant = interact.load_robot("smart3s2")
    nominal = plant.perturbed(mass_scale=0.1, friction_scale=0.9, seed=0)
    path = CubicPath.through(POINTS)
    speed = TrapezoidalSpeed(path.length(), cruise=0.06, ramp_time=0.5)
    q0 = plant.solve_task_pose(path.pose(0.0), np.radians([138, -84, 105]))
    environment = Environment((Disk([1.26, -0.98], 0.34),))
    sim = Simulator(plant, environment, q0=q0, physics_dt=physics_dt)
    controller = HybridForceMotionController(
        nominal,
        TipDynamics(TIP, np.zeros(3), 1.0),
        Replanner(path, speed),
        position_law=PD.critically_damped(40.0),
        force_law=PD.critically_damped(40.0, size=1),
        settings=ContactSettings(desired_force=20.0, friction_error_rate=40.0),
    )
    return sim, controller, speed.duration + 2.0


def rnea_time(model: pin.Model) -> float:
    """Median time of one ``pin.rnea`` (s)."""
    data = model.createData()
    q, v, a = pin.neutral(model), np.full(model.nv, 0.1), np.zeros(model.nv)
    return median_time(lambda: pin.rnea(model, data, q, v, a), 7, 2000)


def median_time(function: Callable[[], object], repeats: int, inner: int) -> float:
    """Median over ``repeats`` of the mean time of ``inner`` calls (s)."""
    samples = []
    for _ in range(repeats):
        start = _clock()
        for _ in range(inner):
            function()
        samples.append((_clock() - start) / inner)
    return statistics.median(samples)


class _Timed:
    """Accumulates the time spent in the callables it wraps, and their calls, by part.

    A wrapped call costs two clock reads (~1 us each for the thread clock on a VM):
    :meth:`corrected` takes the timer's own cost out again (see :func:`timer_cost`).
    """

    def __init__(self) -> None:
        self.seconds: dict[str, float] = {}
        self.calls: dict[str, int] = {}

    def wrap(self, owner: Any, attribute: str, part: str) -> None:
        *path, name = attribute.split(".")
        for step in path:
            owner = getattr(owner, step)
        inner = getattr(owner, name)
        self.seconds.setdefault(part, 0.0)
        self.calls.setdefault(part, 0)

        def timed(*args: Any, **kwargs: Any) -> Any:
            start = _clock()
            try:
                return inner(*args, **kwargs)
            finally:
                self.seconds[part] += _clock() - start
                self.calls[part] += 1

        setattr(owner, name, timed)

    def corrected(self, part: str, cost: tuple[float, float], inner: tuple[str, ...] = ()) -> float:
        """Seconds in ``part`` less the timer's cost: its own, and that of ``inner`` parts."""
        inside, whole = cost
        return (
            self.seconds[part]
            - self.calls[part] * inside
            - sum(self.calls[name] for name in inner) * whole
        )


class _Probe:
    def call(self) -> None:
        return None


def timer_cost() -> tuple[float, float]:
    """Per timed call: what the timer adds to the part it times, and to its caller (s)."""
    plain, probed, timer = _Probe(), _Probe(), _Timed()
    timer.wrap(probed, "call", "probe")
    inner = 20000
    bare = median_time(plain.call, 7, inner)
    wrapped = median_time(probed.call, 7, inner)
    inside = timer.seconds["probe"] / timer.calls["probe"] - bare
    return inside, wrapped - bare


def closed_loop(physics_dt: float, repeats: int, cost: tuple[float, float]) -> dict[str, float]:
    """Seconds per simulated ms of the whole README run, and its parts per period.

    The whole run is timed without the parts' timers; the parts, in a second run, less
    the timer's cost (``cost``, from :func:`timer_cost`).
    """
    per_ms, parts = [], []
    for _ in range(repeats):
        sim, controller, duration = readme_loop(physics_dt)
        start = _clock()
        log = interact.run(sim, controller, duration)
        periods = len(log)
        per_ms.append((_clock() - start) / periods)
        timer = _Timed()
        sim, controller, duration = readme_loop(physics_dt)
        timer.wrap(controller, "step", "control_step")
        timer.wrap(sim, "advance", "physics")
        timer.wrap(sim, "observe", "observation")
        timer.wrap(sim, "truth", "truth")
        interact.run(sim, controller, duration)
        parts.append({name: timer.corrected(name, cost) / periods for name in timer.seconds})
    figures = {"per_ms": statistics.median(per_ms)}
    for name in parts[0]:
        figures[name] = statistics.median(p[name] for p in parts)
    figures["log_row"] = figures["per_ms"] - sum(
        figures[k] for k in ("control_step", "physics", "observation", "truth")
    )
    return figures


def control_step_parts(repeats: int, cost: tuple[float, float]) -> dict[str, float]:
    """The hybrid step's parts per control period over the fast-mode README run (s).

    Each part less its timer's cost, the whole step less its own and its parts' timers
    (``cost``, from :func:`timer_cost`); the rest is the whole less the parts.
    """
    results = []
    for _ in range(repeats):
        sim, controller, duration = readme_loop(FAST_PHYSICS_DT)
        timer = _Timed()
        for part, attributes in PARTS.items():
            for attribute in attributes:
                timer.wrap(controller, attribute, part)
        timer.wrap(controller, "step", "whole_step_instrumented")
        log = interact.run(sim, controller, duration)
        corrected = {name: timer.corrected(name, cost) for name in PARTS}
        corrected["whole_step_instrumented"] = timer.corrected(
            "whole_step_instrumented", cost, tuple(PARTS)
        )
        results.append({name: seconds / len(log) for name, seconds in corrected.items()})
    parts = {name: statistics.median(r[name] for r in results) for name in results[0]}
    itemised = sum(parts[name] for name in PARTS)
    parts["rest"] = parts.pop("whole_step_instrumented") - itemised
    return parts


def physics_step(physics_dt: float) -> float:
    """Median time of one physics step in sliding contact (s)."""
    sim, controller, _ = readme_loop(physics_dt)
    interact.run(sim, controller, 3.0)  # the tip slides on the cylinder from ~2.4 s
    return median_time(sim._physics_step, 7, 500)


def main(argv: list[str] | None = None) -> dict[str, float]:
    """Print the table; return the figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    repeats = 3 if parser.parse_args(argv).quick else 5
    model = interact.load_robot("smart3s2").model
    data = model.createData()
    q, v, tau = pin.neutral(model), np.full(model.nv, 0.1), np.zeros(model.nv)
    aba = median_time(lambda: pin.aba(model, data, q, v, tau), 7, 2000)
    rnea = rnea_time(model)
    cost = timer_cost()
    fast = closed_loop(FAST_PHYSICS_DT, repeats, cost)
    reference = closed_loop(REFERENCE_PHYSICS_DT, repeats, cost)
    rnea = statistics.median([rnea, rnea_time(model)])  # before and after the loops
    parts = control_step_parts(repeats, cost)
    figures: dict[str, float] = {
        "pin_rnea_us": 1e6 * rnea,
        "timer_cost_us": 1e6 * cost[1],
        "pin_aba_us": 1e6 * aba,
        "loop_ms_fast_rnea (target <= 83)": fast["per_ms"] / rnea,
        "loop_ms_reference_rnea (target <= 333)": reference["per_ms"] / rnea,
        "real_time_factor_fast": 1e-3 / fast["per_ms"],
        "real_time_factor_reference": 1e-3 / reference["per_ms"],
        "control_step_rnea (target <= 60)": fast["control_step"] / rnea,
    }
    for name, seconds in parts.items():
        figures[f"  control_step.{name}_rnea"] = seconds / rnea
    for mode, loop in (("fast", fast), ("reference", reference)):
        for name in ("physics", "observation", "truth", "log_row"):
            figures[f"period_{mode}.{name}_rnea"] = loop[name] / rnea
    figures["physics_step_reference_over_aba"] = physics_step(REFERENCE_PHYSICS_DT) / aba
    figures["physics_step_fast_over_aba"] = physics_step(FAST_PHYSICS_DT) / aba
    width = max(len(name) for name in figures)
    for name, value in figures.items():
        print(f"{name:<{width}}  {value:10.2f}")
    return figures


if __name__ == "__main__":
    main()
