"""The mounted plant against the arm alone: one simulated second, in pin.rnea calls.

Every cost is a ratio against ``pin.rnea`` on the SMART3-S2 timed in the same run, so the
figures carry across machines. Times are medians over repeats of the thread's CPU time.

Reported, for one simulated second at the fast arm step (1 ms), the arm held by joint PD
+ gravity at ``(120, -60, 120)`` deg:

- the plant alone (``advance`` only): the bare arm, and the arm carrying each rig
  (the O'Toole gripper: 20 physics steps of 50 us per arm step; the Dubey rig and the
  MARS finger: 2 of 0.5 ms), and the rig alone for comparison;
- the closed loop through :func:`interact.run` (observation, both controllers, logging):
  the arm alone under its hold controller, and the arm carrying the O'Toole gripper
  under a :class:`~interact.control.CompositeController` of the same hold and
  O'Toole's FSMC at 1 kHz (the transport experiment's rig setting).

Run ``python benchmarks/bench_mounted.py [--quick]``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import numpy as np
import pinocchio as pin

import interact
from interact.control import CompositeController, JointPDGravity
from interact.gripper.otoole import FuzzySlidingModeController, SignalConditioning
from interact.sim import FAST_PHYSICS_DT, MountedPlant, Simulator, placement_for
from interact.sim.dubey_rig import DubeyRig, brass_bar
from interact.sim.gripper_plant import (
    GripperParameters,
    GripperPlant,
    SlipSensors,
    otoole_gripper,
    table2_friction,
)
from interact.sim.rig import RigPlant
from interact.sim.underactuated_finger import (
    HORIZONTAL_FINGER,
    Cylinder,
    GraspedObject,
    UnderactuatedFinger,
)
from interact.types import Command

Q0 = np.radians([120.0, -60.0, 120.0])
_clock = time.thread_time


def rnea_time() -> float:
    """Median time of one ``pin.rnea`` on the SMART3-S2 (s)."""
    model = interact.load_robot("smart3s2").model
    data = model.createData()
    q, v, a = pin.neutral(model), np.full(3, 0.1), np.zeros(3)
    samples = []
    for _ in range(7):
        start = _clock()
        for _ in range(5000):
            pin.rnea(model, data, q, v, a)
        samples.append((_clock() - start) / 5000)
    return statistics.median(samples)


def _otoole() -> GripperPlant:
    sensors = SlipSensors(period_s=1e-3, rates=False)
    parameters = GripperParameters(release_time_s=0.01, palm_gap_m=0.0, backlash_rad=0.0)
    return GripperPlant(otoole_gripper(), table2_friction(), parameters, sensors)


def _dubey() -> DubeyRig:
    return DubeyRig(grasped=brass_bar(), rng=np.random.default_rng(0))


def _mars() -> UnderactuatedFinger:
    bottle = GraspedObject(Cylinder((0.05, 0.045), 0.035), release_time_s=1e3)
    return UnderactuatedFinger(
        interact.load_robot("mars_finger"), bottle, base_rotation=HORIZONTAL_FINGER
    )


RIGS: dict[str, Callable[[], RigPlant]] = {"otoole": _otoole, "dubey": _dubey, "mars": _mars}


def _mounted(rig: RigPlant) -> MountedPlant:
    arm = interact.load_robot("smart3s2")
    placement = placement_for(arm, "tip", Q0)
    return MountedPlant(arm, rig, "tip", placement, q0=Q0, physics_dt=FAST_PHYSICS_DT)


def _hold(robot: interact.Robot) -> JointPDGravity:
    return JointPDGravity(robot, kp=[8000, 4000, 400], kd=[600, 200, 15], reference=Q0)


def median_time(run: Callable[[], None], repeats: int) -> float:
    """Median CPU time of ``run()`` (s)."""
    samples = []
    for _ in range(repeats):
        start = _clock()
        run()
        samples.append(_clock() - start)
    return statistics.median(samples)


def plant_second(make: Callable[[], object], seconds: float) -> Callable[[], None]:
    """A run of ``seconds`` of ``advance(1 ms)`` on a fresh plant, a held torque applied."""

    def run() -> None:
        plant = make()
        arm_torque = interact.load_robot("smart3s2").gravity(Q0)
        if isinstance(plant, RigPlant):
            effort = np.zeros(1)
        elif isinstance(plant, MountedPlant):
            effort = np.concatenate([arm_torque, [0.0]])
        else:
            effort = arm_torque
        plant.apply(Command(effort))  # type: ignore[attr-defined]
        for _ in range(int(round(seconds / 1e-3))):
            plant.advance(1e-3)  # type: ignore[attr-defined]

    return run


def main() -> int:
    """Print the table; return 0."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats, shorter runs")
    quick = parser.parse_args().quick
    seconds, repeats = (0.2, 3) if quick else (1.0, 5)
    rnea = rnea_time()
    per_second = 1.0 / seconds

    def report(label: str, run: Callable[[], None]) -> float:
        cost = median_time(run, repeats) * per_second
        print(f"{label:<52} {cost / rnea / 1e3:9.1f} k rnea   {1.0 / cost:6.1f}x real time")
        return cost

    print(f"pin.rnea: {rnea * 1e6:.2f} us (the unit below); one simulated second each")
    arm = interact.load_robot("smart3s2")
    bare = report(
        "plant: the arm alone",
        plant_second(lambda: Simulator(arm, q0=Q0, physics_dt=1e-3), seconds),
    )
    for name, make in RIGS.items():
        rig_cost = report(f"plant: the {name} rig alone", plant_second(make, seconds))
        mounted = report(
            f"plant: the arm carrying the {name} rig",
            plant_second(lambda make=make: _mounted(make()), seconds),
        )
        print(f"{'':<52} mounted / (arm + rig) = {mounted / (bare + rig_cost):.2f}")

    def arm_loop() -> None:
        sim = Simulator(arm, q0=Q0, physics_dt=1e-3)
        interact.run(sim, _hold(arm), seconds)

    def mounted_loop() -> None:
        plant = _mounted(_otoole())
        module = FuzzySlidingModeController(
            boundary_layer=10.0,
            conditioning=SignalConditioning(cutoff_hz=200.0, sample_period_s=1e-3),
        )
        controller = CompositeController(_hold(plant.robot), module, 1e-3, 1e-3)
        interact.run(plant, controller, seconds, controller.period)

    alone = report("closed loop: the arm alone (hold)", arm_loop)
    carried = report("closed loop: the arm carrying O'Toole + FSMC, 1 kHz", mounted_loop)
    print(f"{'':<52} carrying / alone = {carried / alone:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
