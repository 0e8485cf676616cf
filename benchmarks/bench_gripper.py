"""Gripper trials of seed 000: the scalar parts, the scalar trial and batched trials.

Run: ``python benchmarks/bench_gripper.py [--quick] [--trials N]``. One trial is one
catch of the otoole2010 experiment: 0.5 s simulated, the object released at 10 ms, the
controller at 10 kHz (the rig variant at 1 kHz), physics at 50 us. Every time is a
median over repeats, printed with its ratio to baselines timed in the same run: one
``pin.rnea`` of the SMART3-S2 (the house unit: ~0.6 us on the reference 2-core VM) and
one scalar ``NormalLoadLuGre.step`` (the friction the plant steps twice a period). The
machine is shared and its speed drifts: each repeat is paired with an rnea timed just
before it, and a ratio is the median of the pairs' ratios.

1. The scalar parts, replayed on a recorded trial (fsmc_nominal): the plant's period
   (observe, apply, advance over 2 physics steps), its ``truth()``, the FSMC's and the
   PD's step, and the Takagi-Sugeno surface (``S11``, the fuzzy engine) inside the FSMC.
2. The scalar trial through :func:`interact.run` (the loop logs every signal).
3. The batch's period for ``N`` trials itemised on the pieces it runs (the physics step,
   the front end, the surface and the law on arrays).
4. ``N`` batched trials (:class:`interact.gripper.otoole_trials.GripperTrials`) with
   random object masses, friction coefficients and gains, FSMC and PD, from
   construction to metrics: trials/s and the ratio to the scalar trial of this run.

On the reference 2-core VM the scalar trial (2.) costs ~165k rnea under the FSMC
(fsmc_nominal, ~6.4 trials/s) and ~105k under the PD (pd_nominal, ~10 trials/s): half of
the code before the compiled gripper step (commit 31e7786: ~340k and ~205k, timed in the
same runs), which was 3.1x faster than the code before the fast core: ~6x in all.
"""

from __future__ import annotations

import argparse
import statistics
import time
import timeit
from collections import deque
from collections.abc import Callable

import numpy as np
import pinocchio as pin
from interact.experiments.otoole2010 import CASES, build

from interact.gripper.otoole import (
    Conditioner,
    FuzzySlidingModeController,
    RestPositionObserver,
    sliding_mode_torque,
)
from interact.gripper.otoole_trials import GripperTrials, _BatchPhysics
from interact.loop import run
from interact.robot import load_robot
from interact.sim.gripper_plant import GripperPlant, GripperState, table2_friction
from interact.types import Command, Controller, Observation

TRIAL_S = 0.5
PERIOD_S = 1e-4
REFERENCE_RNEA_S = 0.6e-6  # one rnea on the reference 2-core VM (the issue's)


class Baseline:
    """One ``pin.rnea`` of the SMART3-S2, timed right before each measurement.

    The machine is shared: its speed drifts within a run. Each repeat of a measurement
    is paired with a baseline timed just before it, and the ratio is the median of the
    pairs' ratios.
    """

    def __init__(self) -> None:
        arm = load_robot("smart3s2")
        model, data = arm.model, arm.model.createData()
        q, v = pin.neutral(model), np.zeros(model.nv)
        self._call = lambda: pin.rnea(model, data, q, v, v)
        self.samples: list[float] = []

    def now_us(self) -> float:
        """One rnea (us), the median of three runs of 10^4 calls (now)."""
        us = statistics.median(timeit.repeat(self._call, number=10000, repeat=3)) / 10000 * 1e6
        self.samples.append(us)
        return us

    def measure(self, fn: Callable[[], object], number: int, repeat: int) -> tuple[float, float]:
        """Median time of one call of ``fn`` (us) and its median ratio to rnea."""
        times, ratios = [], []
        for _ in range(repeat):
            unit = self.now_us()
            started = time.perf_counter()
            for _ in range(number):
                fn()
            us = (time.perf_counter() - started) / number * 1e6
            times.append(us)
            ratios.append(us / unit)
        return statistics.median(times), statistics.median(ratios)


class _Recorder:
    """A controller wrapper that keeps what the inner controller saw and said."""

    def __init__(self, inner: Controller):
        self.inner = inner
        self.seen: list[tuple[float, Observation]] = []
        self.said: list[Command] = []

    def reset(self, observation: Observation) -> None:
        self.first = observation
        self.inner.reset(observation)

    def step(self, t: float, observation: Observation) -> Command:
        command = self.inner.step(t, observation)
        self.seen.append((t, observation))
        self.said.append(command)
        return command


def scalar_parts(repeat: int, base: Baseline) -> None:
    plant, controller, _ = build(CASES["fsmc_nominal"])
    recorder = _Recorder(controller)
    run(plant, recorder, TRIAL_S, PERIOD_S)
    periods = len(recorder.said)

    def plant_trial() -> None:
        plant.reset()
        for command in recorder.said:
            plant.observe()
            plant.apply(command)
            plant.advance(PERIOD_S)

    def controller_trial(make: Callable[[], Controller]) -> Callable[[], None]:
        law = make()

        def replay() -> None:
            law.reset(recorder.first)
            for t, observation in recorder.seen:
                law.step(t, observation)

        return replay

    _, pd, _ = build(CASES["pd_nominal"])
    fsmc = build(CASES["fsmc_nominal"])[1]
    assert isinstance(fsmc, FuzzySlidingModeController)  # noqa: S101 (the case's controller)
    surface = fsmc.surface
    inputs = [(float(o["slip"]), float(o["slip_rate"])) for _, o in recorder.seen]

    def surface_trial() -> None:
        for slip, slip_rate in inputs:
            surface.slip_rate_gain(slip, slip_rate)

    rows = [
        ("plant period (observe, apply, 2 physics steps)", plant_trial),
        ("plant truth()", lambda: [plant.truth() for _ in range(periods)]),
        ("FSMC step (front end, eq 8, S11, eq 11-13)", controller_trial(lambda: fsmc)),
        ("  of which S11, the fuzzy engine (eq 15)", surface_trial),
        ("PD step", controller_trial(lambda: pd)),
    ]
    print(f"\nscalar parts, per 0.1 ms control period (median of {repeat}):")
    for label, fn in rows:
        us, ratio = base.measure(fn, 1, repeat)
        print(f"  {label:48s} {us / periods:7.2f} us  {ratio / periods:6.1f} rnea")


def scalar_trials(repeat: int, base: Baseline) -> tuple[float, float]:
    print(f"\nscalar trial through interact.run, {TRIAL_S} s simulated (median of {repeat}):")
    result = (0.0, 0.0)
    for case in ("fsmc_nominal", "pd_nominal", "fsmc_heavy", "rig_w10"):
        times, ratios = [], []
        for _ in range(repeat):
            plant, controller, period = build(CASES[case])
            unit = base.now_us()
            started = time.perf_counter()
            run(plant, controller, TRIAL_S, period)
            times.append(time.perf_counter() - started)
            ratios.append(times[-1] * 1e6 / unit)
        wall, ratio = statistics.median(times), statistics.median(ratios)
        print(
            f"  {case:>14}: {1.0 / wall:6.2f} trials/s ({wall * 1e3:6.0f} ms, "
            f"{TRIAL_S / wall:5.2f} x real time, {ratio:9.0f} rnea, "
            f"{ratio / round(TRIAL_S / period):6.1f} rnea a control period)"
        )
        if case == "fsmc_nominal":
            result = (wall, ratio)
    return result


def batch_parts(n: int, repeat: int, base: Baseline) -> None:
    """The batch's period itemised, on the pieces it is made of (N trials)."""
    rng = np.random.default_rng(1)
    plant, controller, _ = build(CASES["fsmc_nominal"])
    assert isinstance(controller, FuzzySlidingModeController)  # noqa: S101 (the case's)
    c = plant.constants._replace(object_mass=rng.uniform(0.2, 1.0, n))
    finger = np.full(n, plant.truth()["finger_angle"]) + rng.uniform(0.0, 1e-3, n)
    state = GripperState(
        drive_angle=finger + 6e-4,
        drive_rate=rng.uniform(-0.1, 0.1, n),
        finger_angle=finger,
        finger_rate=np.zeros(n),
        slip=rng.uniform(0.0, 5e-3, n),
        slip_rate=rng.uniform(-1e-3, 0.1, n),
        drive_force=c.object_mass * 9.81,
    )
    pending: deque[tuple[float, object]] = deque()
    physics = _BatchPhysics(c, n, 5e-5)
    readings = {
        "slip": state.slip,
        "finger_angle": state.finger_angle,
        "slip_rate": state.slip_rate,
        "finger_rate": state.finger_rate,
    }
    front = Conditioner(controller.conditioning, readings, 0.0, np)
    clock = [0.0]

    def front_end() -> None:
        clock[0] += PERIOD_S
        front.advance(clock[0], readings)

    observer = RestPositionObserver(controller.nominal)
    observer.reset(state.finger_angle)
    gains = controller.gains

    def law() -> None:
        rest = observer.update(state.slip_rate, state.slip_rate, state.finger_angle, PERIOD_S)
        sliding_mode_torque(
            np, gains, state.slip_rate, state.finger_angle, state.finger_rate, rest, -10.0
        )

    rows = [
        (
            "2 physics steps (eq 1-4, backlash, delay, LuGre)",
            lambda: physics.steps(state, pending, 20_000, 2),  # compiled, per trial
        ),
        ("front end (4 gates, Euler rate)", front_end),
        (
            "S11 on arrays (the fuzzy engine)",
            lambda: controller.surface.slip_rate_gain(state.slip, state.slip_rate),
        ),
        ("eq 8 observer and eq 11-13 law", law),
    ]
    print(f"\nbatch parts, per control period for {n} trials (median of {repeat}):")
    for label, fn in rows:
        us, ratio = base.measure(fn, 100, repeat)
        print(f"  {label:48s} {us:7.1f} us  {ratio:6.1f} rnea")


def batch(n: int, repeat: int, base: Baseline, scalar: tuple[float, float]) -> None:
    print(f"\n{n} batched trials, construction to metrics (median of {repeat}):")
    for case in ("fsmc_nominal", "pd_nominal"):
        times, ratios = [], []
        for seed in range(repeat):
            rng = np.random.default_rng(seed)
            plant, controller, period = build(CASES[case])
            mu_d = rng.uniform(0.3, 0.7, n)
            gain = "switching_gain" if case.startswith("fsmc") else "proportional_gain"
            nominal = 50.0 if case.startswith("fsmc") else 0.7
            unit = base.now_us()
            started = time.perf_counter()
            trials = GripperTrials(
                GripperPlant(plant.robot, table2_friction(), plant.parameters, plant.sensors),
                controller,
                object_mass_kg=rng.uniform(0.2, 1.0, n),
                mu_d=mu_d,
                mu_s=mu_d + rng.uniform(0.05, 0.3, n),
                gains={gain: nominal * rng.uniform(0.6, 1.4, n)},
            )
            results = trials.run(TRIAL_S, period)
            times.append(time.perf_counter() - started)
            ratios.append(times[-1] * 1e6 / n / unit)
        wall, ratio = statistics.median(times), statistics.median(ratios)
        rate = n / wall
        print(
            f"  {case:>14}: {rate:7.1f} trials/s ({wall:5.2f} s, {ratio:6.0f} rnea a trial: "
            f"{scalar[1] / ratio:5.1f} x the scalar fsmc trial, "
            f"{1.0 / (REFERENCE_RNEA_S * ratio):6.0f} trials/s at 0.6 us an rnea); "
            f"dropped {results.metrics['dropped'].mean():.0%}, "
            f"median slip {np.median(results.metrics['slip_mm']):.1f} mm"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    parser.add_argument("--trials", type=int, default=1000, help="N of the batch")
    args = parser.parse_args()
    repeat = 3 if args.quick else 9

    base = Baseline()
    friction = table2_friction()
    state = friction.initial_state()
    lugre, lugre_ratio = base.measure(
        lambda: friction.step(state, 0.01, 5e-5, normal_force=2.0), 2000, repeat
    )
    print(f"baseline pin.rnea (SMART3-S2): {statistics.median(base.samples):.2f} us")
    print(f"baseline NormalLoadLuGre.step (scalar): {lugre:.2f} us = {lugre_ratio:.1f} rnea")

    scalar_parts(repeat, base)
    scalar = scalar_trials(3 if args.quick else 5, base)
    batch_parts(args.trials, repeat, base)
    batch(args.trials, 1 if args.quick else 3, base, scalar)
    rnea = base.samples
    spread = f"{min(rnea):.2f}-{max(rnea):.2f}"
    print(f"\nrnea over the run: median {statistics.median(rnea):.2f} us, {spread} us")


if __name__ == "__main__":
    main()
