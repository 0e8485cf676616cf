"""Compile the library's numba kernels once, ahead of use, into numba's on-disk cache.

The compiled kernels (the rigid-body algorithms of :mod:`interact.chain_kernel`, the arm
plant's, the planar hybrid step's sensing, the time law's, the gripper rigs') compile on
their first call: about a minute of one core for all of them. numba caches the machine
code beside the sources, so each compiles once per installation; but processes that
start together before the cache is written (test workers, an experiment's seed pool)
each compile their own copy. ``python -m interact.precompile`` (``make`` runs it after
installing) drives each plant and controller for a short while, in two processes, so
that every later process loads the cache instead.

A kernel no exercise reaches still compiles on its first call, as before; the cache is
only ever a speed-up, never a different result.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor

__all__ = ["EXERCISES", "main"]


def _planar_arm() -> None:
    """Run the README's planar case (reference physics) and the faults arm warm-ups."""
    import numpy as np

    import interact
    from interact.control import PD, ContactSettings, HybridForceMotionController
    from interact.estimation import TipDynamics
    from interact.experiments import faults
    from interact.planning import CubicPath, Replanner, TrapezoidalSpeed
    from interact.sim import Disk, Environment, Simulator

    plant = interact.load_robot("smart3s2")
    path = CubicPath.through(
        [
            (0, 1.12, -0.52, 2.79),
            (1 / 3, 1.20, -0.68, 2.79),
            (2 / 3, 1.32, -0.68, 2.79),
            (1, 1.40, -0.52, 2.79),
        ]
    )
    speed = TrapezoidalSpeed(path.length(), cruise=0.06, ramp_time=0.5)
    q0 = plant.solve_task_pose(path.pose(0.0), np.radians([138, -84, 105]))
    sim = Simulator(plant, Environment((Disk(np.array([1.26, -0.98]), 0.34),)), q0=q0)
    tip = TipDynamics(np.array([0.9, -1.4, 0.03, 0.25, 6.52e-4, 9.25e-3]), np.zeros(3), 1.0)
    controller = HybridForceMotionController(
        plant.perturbed(mass_scale=0.1, seed=0),
        tip,
        Replanner(path, speed),
        position_law=PD.critically_damped(40.0),
        force_law=PD.critically_damped(40.0, size=1),
        settings=ContactSettings(desired_force=20.0),
    )
    interact.run(sim, controller, duration=0.2)
    for name in ("hybrid_pd", "hybrid_fosm", "hybrid_sosm"):  # fast physics, the block
        faults.warm_start(name, 0)


def _grippers() -> None:
    """Run the faults campaign's rig warm-ups and a batch of two O'Toole trials."""
    from interact.experiments import faults, otoole2010
    from interact.gripper.otoole_trials import GripperTrials
    from interact.sim.gripper_plant import GripperPlant, table2_friction

    for name in ("otoole_fsmc", "dubey_fuzzy", "birglen_reflex", "borghesan_dahl"):
        faults.warm_start(name, 0)
    plant, controller, period = otoole2010.build(otoole2010.CASES["fsmc_nominal"])
    design = GripperPlant(plant.robot, table2_friction(), plant.parameters, plant.sensors)
    GripperTrials(design, controller, object_mass_kg=[0.3, 0.4]).run(0.02, period)


def _spatial_arm() -> None:
    """Run one of spatial_wiping's wipes: the Panda, the spatial scheme, QP inverse dynamics."""
    from interact.experiments import spatial_wiping

    spatial_wiping.run_case("pd", 0)


EXERCISES: dict[str, Callable[[], None]] = {
    "planar arm": _planar_arm,
    "grippers": _grippers,
    "spatial arm": _spatial_arm,
}
"""What runs, by name: each drives a group of plants and controllers for a short while."""


def _timed(name: str) -> tuple[str, float]:
    started = time.perf_counter()
    EXERCISES[name]()
    return name, time.perf_counter() - started


def main() -> int:
    """Run every exercise, two at a time; print how long each took."""
    with ProcessPoolExecutor(max_workers=2) as pool:
        for name, seconds in pool.map(_timed, EXERCISES):
            print(f"interact.precompile: {name} in {seconds:.1f} s", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
