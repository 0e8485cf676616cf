"""The fast mode (1 ms physics) against the reference step (0.1 ms) on the hybrid closed loop.

Both runs are the README's library example (PD laws, the tip sliding on the cylinder)
and the same on the block, from the same start with the same sensor noise. Measured
here: the tip paths stay within 0.18 mm (cylinder) and 0.13 mm (block) of each other,
the contact force's RMS difference in contact is 0.06 N and 0.10 N (of 20 N), the
replanner fires the same events within 2 ms, and the runs' RMS position errors agree to
0.1 %, their RMS force errors to 0.04 N. The bounds below leave room for other
machines' rounding. A chattering law (the second-order sliding mode at the impact) is
not compared run by run: there any perturbation, a physics step as much as the last
bit of a rounding, parts two runs within milliseconds, which is why the experiments
judge claims over seeds.
"""

import numpy as np
import pytest

from interact import load_robot, run
from interact.control import PD, ContactSettings, HybridForceMotionController
from interact.estimation import TipDynamics
from interact.planning import CubicPath, Replanner, TrapezoidalSpeed
from interact.sim import (
    FAST_PHYSICS_DT,
    REFERENCE_PHYSICS_DT,
    Disk,
    Environment,
    ForceTorqueSensor,
    Polygon,
    Simulator,
)

POINTS = (
    (0, 1.12, -0.52, 2.79),
    (1 / 3, 1.20, -0.68, 2.79),
    (2 / 3, 1.32, -0.68, 2.79),
    (1, 1.40, -0.52, 2.79),
)
TIP = np.array([0.9, -1.4, 0.03, 0.25, 6.52e-4, 9.25e-3])
OBSTACLES = {"cylinder": Disk([1.26, -0.98], 0.34), "block": Polygon.box([1.22, -0.69], 0.34, 0.10)}


def closed_loop(obstacle: str, physics_dt: float):
    plant = load_robot("smart3s2")
    nominal = plant.perturbed(mass_scale=0.1, friction_scale=0.9, seed=0)
    path = CubicPath.through(POINTS)
    speed = TrapezoidalSpeed(path.length(), cruise=0.06, ramp_time=0.5)
    q0 = plant.solve_task_pose(path.pose(0.0), np.radians([138, -84, 105]))
    sensor = ForceTorqueSensor(bias=TIP[:3], rng=np.random.default_rng(0))
    environment = Environment((OBSTACLES[obstacle],))
    sim = Simulator(plant, environment, q0=q0, physics_dt=physics_dt, force_sensor=sensor)
    replanner = Replanner(path, speed)
    controller = HybridForceMotionController(
        nominal,
        TipDynamics(TIP, np.zeros(3), 1.0),
        replanner,
        position_law=PD.critically_damped(40.0),
        force_law=PD.critically_damped(40.0, size=1),
        settings=ContactSettings(desired_force=20.0, friction_error_rate=40.0),
    )
    log = run(sim, controller, speed.duration + 1.0)
    return log, [(event.time, event.kind) for event in replanner.events]


@pytest.fixture(scope="module", params=sorted(OBSTACLES))
def runs(request):
    return closed_loop(request.param, REFERENCE_PHYSICS_DT), closed_loop(
        request.param, FAST_PHYSICS_DT
    )


def test_the_fast_tip_path_stays_within_half_a_millimetre_of_the_reference(runs):
    (fine, _), (fast, _) = runs
    gap = np.linalg.norm(fine["true.tip_pose"][:, :2] - fast["true.tip_pose"][:, :2], axis=1)
    assert gap.max() < 0.5e-3


def test_the_fast_contact_force_follows_the_reference_within_a_few_tenths_of_a_newton(runs):
    (fine, _), (fast, _) = runs
    touching = (fine["true.in_contact"] > 0) & (fast["true.in_contact"] > 0)
    assert touching.sum() > 3000  # some 4 s of sliding
    force_fine = np.linalg.norm(fine["true.contact_force"][touching], axis=1)
    force_fast = np.linalg.norm(fast["true.contact_force"][touching], axis=1)
    assert np.sqrt(np.mean((force_fine - force_fast) ** 2)) < 0.3
    assert abs(force_fine.mean() - force_fast.mean()) < 0.1


def test_the_fast_mode_fires_the_same_replanner_events_within_five_milliseconds(runs):
    (_, fine_events), (_, fast_events) = runs
    assert [kind for _, kind in fine_events] == [kind for _, kind in fast_events]
    assert [kind for _, kind in fine_events][:2] == ["contact_detected", "path_crossed"]
    for (fine_time, _), (fast_time, _) in zip(fine_events, fast_events, strict=True):
        assert fast_time == pytest.approx(fine_time, abs=5e-3)


def _tracking_errors(log):
    """RMS projected position error (m) and RMS force error in hybrid control (N)."""
    position = np.sqrt(np.mean(np.sum(log["ctrl.position_error"][:, :2] ** 2, axis=1)))
    hybrid = log["ctrl.hybrid"] > 0.5
    magnitude = np.linalg.norm(log["true.contact_force"][hybrid], axis=1)
    return position, np.sqrt(np.mean((magnitude - 20.0) ** 2))


def test_the_fast_mode_reports_the_same_tracking_errors(runs):
    # Measured: position 0.785 against 0.785 mm (cylinder); force 1.212 against 1.220 N
    # (cylinder), 0.40 against 0.44 N (block, where the impact's transient weighs more).
    (fine, _), (fast, _) = runs
    (position_fine, force_fine), (position_fast, force_fast) = map(_tracking_errors, (fine, fast))
    assert position_fast == pytest.approx(position_fine, rel=0.05)
    assert force_fast == pytest.approx(force_fine, abs=0.1)
