"""Cost of the haptic rig's physics step and of each controller's step, as ratios.

Run: ``python benchmarks/bench_haptic.py``. The baseline is one LuGre friction step
(``interact.friction``) in the same run: the rig does one per physics step (five per
control period at 0.2 ms), so the ratios say what the rest of the plant and each
compensator cost on top of the friction model they rely on.
"""

from __future__ import annotations

import timeit

import numpy as np

from interact import Command, Observation, load_robot
from interact.gripper.friction_compensation import (
    ConstantTension,
    DahlCompensation,
    ForceLoop,
    MomentumObserverCompensation,
    StickSlipCompensation,
)
from interact.sim.haptic import Cogging, HandTrajectory, HapticRig, SimulatedHand, rig_friction


def per_call_us(fn, number: int = 5000) -> float:
    return min(timeit.repeat(fn, number=number, repeat=5)) / number * 1e6


def main() -> None:
    robot = load_robot("linmot_haptic")
    friction = rig_friction()
    state = friction.initial_state()
    baseline = per_call_us(lambda: friction.step(state, 0.1, 2e-4))
    print(f"baseline LuGre step: {baseline:.2f} us")

    def report(label: str, us: float) -> None:
        print(f"{label:>36}: {us:7.2f} us  ({us / baseline:5.1f} x baseline)")

    strokes = HandTrajectory.back_and_forth(0.005, 0.055, 0.4, 1e3, np.random.default_rng(0))
    rig = HapticRig(robot, SimulatedHand(strokes), cogging=Cogging(), initial_tension=0.4)
    rig.apply(Command(np.array([1.36])))
    report("rig physics step (0.2 ms)", per_call_us(lambda: rig.advance(rig.physics_dt)))
    seen = Observation(0.0, {"position": np.array([0.03]), "load_cell": np.array([0.4])})
    for scheme in (
        ForceLoop,
        StickSlipCompensation,
        DahlCompensation,
        MomentumObserverCompensation,
    ):
        controller = scheme(robot, ConstantTension(0.4))
        controller.reset(seen)
        report(f"{scheme.__name__}.step", per_call_us(lambda c=controller: c.step(0.0, seen)))


if __name__ == "__main__":
    main()
