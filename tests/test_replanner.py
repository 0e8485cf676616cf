"""Seed 004 sec V-A: every replanning event, first on synthetic inputs, then in closed loop."""

import math

import numpy as np
import pytest

from interact.control.hybrid import ContactSettings, HybridForceMotionController
from interact.control.laws import PD
from interact.estimation.tip_dynamics import TipDynamics
from interact.loop import run
from interact.planning.path import CubicPath
from interact.planning.path3d import SpatialCubicPath, SpatialStraightSegment
from interact.planning.replanner import Mode, Replanner
from interact.planning.time_law import TrapezoidalSpeed
from interact.sim.arm import Simulator
from interact.sim.obstacles import Environment, Polygon
from interact.sim.sensors import ForceTorqueSensor

DOWN = math.pi  # the tip pushes along -y
TRUE_TIP = np.array([0.9, -1.4, 0.03, 0.25, 3.1e-4 + 0.25 * 0.037**2, 0.25 * 0.037])


def flat_path():
    return CubicPath.through(
        (
            (0, 1.10, -0.60, 2.8),
            (1 / 3, 1.16, -0.62, 2.8),
            (2 / 3, 1.22, -0.64, 2.8),
            (1, 1.28, -0.66, 2.8),
        )
    )


def replanner(path=None, **options):
    path = path or flat_path()
    return Replanner(path, TrapezoidalSpeed(path.length(), 0.05, 0.2), 1e-3, **options)


def step(planner, t, pose, contact=False, direction=DOWN, rate=0.0):
    return planner.update(t, np.asarray(pose, dtype=float), contact, direction, rate)


def kinds(planner):
    return [event.kind for event in planner.events]


def test_contact_switches_on_the_force_loop():
    planner = replanner()
    assert step(planner, 0.0, [1.10, -0.60, 2.8]).mode is Mode.FREE
    reference = step(planner, 0.001, [1.10, -0.60, 2.8], contact=True)
    assert reference.mode.hybrid and kinds(planner) == ["contact_detected"]


def test_vanishing_contact_returns_straight_to_the_paused_path_point():
    planner = replanner()
    for k in range(500):
        step(planner, k * 1e-3, [1.13, -0.60, 2.8], contact=True)
    paused_s = planner.law.s
    target = planner.path.pose(paused_s)
    reference = step(planner, 0.5, [1.15, -0.58, 2.8], contact=False)
    assert reference.mode is Mode.RETURN and kinds(planner)[-1] == "contact_lost"
    assert reference.pose == pytest.approx([1.15, -0.58, 2.8])  # starts at P(T)
    for k in range(1, 1200):
        reference = step(planner, 0.5 + k * 1e-3, [1.15, -0.58, 2.8], contact=False)
        assert planner.law.s == paused_s  # the a-priori path waits
    assert reference.pose == pytest.approx(target)  # ends at Pd(s(T))
    step(planner, 1.7, target, contact=False)
    assert kinds(planner)[-1] == "path_rejoined" and planner.mode is Mode.FREE


def test_a_return_the_tip_cannot_finish_hands_back_after_the_timeout():
    planner = replanner(rejoin_timeout=0.5)
    step(planner, 0.0, [1.13, -0.60, 2.8], contact=True)
    step(planner, 0.001, [1.15, -0.58, 2.8], contact=False)
    t = 0.001
    while planner.mode is Mode.RETURN and t < 5.0:
        t += 1e-3
        step(planner, t, [1.15, -0.58, 2.8], contact=False)  # stuck (stiction)
    assert kinds(planner)[-1] == "rejoin_timeout" and 1.0 < t < 2.0


def test_contact_returning_during_the_return_restores_the_force_loop():
    planner = replanner()
    step(planner, 0.0, [1.10, -0.60, 2.8], contact=True)
    step(planner, 0.1, [1.11, -0.60, 2.8], contact=False)
    assert planner.mode is Mode.RETURN
    step(planner, 0.2, [1.11, -0.61, 2.8], contact=True)
    assert kinds(planner)[-1] == "contact_regained" and planner.mode is Mode.CONTACT


def test_fast_direction_change_switches_to_position_control_for_the_dwell():
    planner = replanner(max_direction_rate=2.0, jump_dwell=0.1)
    step(planner, 0.0, [1.12, -0.58, 2.8], contact=True)
    reference = step(planner, 0.01, [1.12, -0.58, 2.8], contact=True, rate=2.5)
    assert kinds(planner)[-1] == "direction_jump" and not reference.mode.hybrid
    assert step(planner, 0.05, [1.12, -0.58, 2.8], contact=True).mode is Mode.RETURN
    assert step(planner, 0.12, [1.12, -0.58, 2.8], contact=True).mode is Mode.CONTACT


def test_after_a_direction_jump_the_force_loop_waits_for_the_direction_to_settle():
    # Re-entering hybrid control while the normal still turns would fire event 3 again
    # at once (a tip rolling round a corner cycled that way).
    planner = replanner(max_direction_rate=2.0, jump_dwell=0.1)
    step(planner, 0.0, [1.12, -0.58, 2.8], contact=True)
    step(planner, 0.01, [1.12, -0.58, 2.8], contact=True, rate=2.5)
    assert step(planner, 0.12, [1.12, -0.58, 2.8], contact=True, rate=2.5).mode is Mode.RETURN
    assert step(planner, 0.13, [1.12, -0.58, 2.8], contact=True, rate=1.0).mode is Mode.CONTACT
    assert kinds(planner)[-2:] == ["direction_jump", "contact_regained"]


def test_path_aligned_with_the_force_is_re_aimed_further_along():
    # The path runs straight down into the surface, then turns along it.
    path = CubicPath.through(
        (
            (0, 1.20, -0.55, 2.8),
            (1 / 3, 1.20, -0.62, 2.8),
            (2 / 3, 1.22, -0.67, 2.8),
            (1, 1.32, -0.68, 2.8),
        )
    )
    planner = replanner(path, lookahead=0.5)
    step(planner, 0.0, path.pose(0.0))
    s_before = planner.law.s
    step(planner, 0.001, path.pose(0.0), contact=True, direction=DOWN)
    reference = step(planner, 0.002, path.pose(0.0), contact=True, direction=DOWN)
    assert kinds(planner) == ["contact_detected", "alignment"] and reference.mode is Mode.DETOUR
    ahead = planner._target
    assert ahead[0] > path.pose(s_before)[0] + 1e-3  # Pd(s(T + delta)) lies further along
    while planner.mode is Mode.DETOUR:
        step(planner, 0.002, path.pose(0.0), contact=True, direction=DOWN)
    assert kinds(planner)[-1] == "detour_done" and planner.law.s > s_before


def test_path_coming_out_of_the_obstacle_hands_back_to_position_control():
    planner = replanner()
    step(planner, 0.0, [1.10, -0.60, 2.8], contact=True)
    # The tip sits 5 mm below the reference, on the free side along -push: crossing.
    reference = step(planner, 0.01, [1.10, -0.606, 2.8], contact=True)
    assert kinds(planner)[-1] == "path_crossed" and not reference.mode.hybrid
    # the flag is still up while lifting off: no immediate re-detection
    assert step(planner, 0.02, [1.10, -0.606, 2.8], contact=True).mode is Mode.RETURN


# ------------------------------------------------------------------ in space

DOWN_3D = (0.0, 0.0, -1.0)  # the tip pushes along -z


def spatial_replanner(**options):
    path = SpatialCubicPath.through([[s, 0.4 + 0.03 * s, 0.0, 0.30] for s in range(4)])
    return Replanner(path, TrapezoidalSpeed(path.length(), 0.05, 0.2), 1e-3, **options)


def test_in_space_vanishing_contact_returns_along_a_3d_segment_and_rejoins():
    planner = spatial_replanner(rejoin_timeout=5.0)
    assert planner.axes == 3
    for k in range(300):
        planner.update_push(k * 1e-3, (0.41, 0.0, 0.3), True, DOWN_3D, 0.0)
    target = planner.path.pose(planner.law.s)
    here = (float(target[0]), float(target[1]), float(target[2]) + 0.01)  # 1 cm above it
    reference = planner.update_push(0.3, here, False, DOWN_3D, 0.0)
    assert reference.mode is Mode.RETURN and reference.pose == pytest.approx(here)
    assert isinstance(planner._segment_law.path, SpatialStraightSegment)
    for k in range(1, 2000):
        reference = planner.update_push(0.3 + k * 1e-3, here, False, DOWN_3D, 0.0)
    assert planner.mode is Mode.RETURN  # 1 cm off in z only: in space it has not arrived
    assert reference.pose == pytest.approx(target)  # the segment ended at Pd(s(T))
    planner.update_push(2.5, tuple(target), False, DOWN_3D, 0.0)
    assert kinds(planner)[-1] == "path_rejoined"


def test_in_space_the_segment_speed_is_measured_on_x_y_and_z():
    segment = SpatialStraightSegment(np.zeros(3), np.array([0.0, 0.0, 0.02]))
    assert segment.length() == pytest.approx(0.02) and segment.planar_speed(0.5) == 0.02


def test_in_space_a_fast_turning_normal_is_a_direction_jump_once_settled():
    planner = spatial_replanner(max_direction_rate=2.0)
    planner.update_push(0.0, (0.4, 0.0, 0.3), True, DOWN_3D, 0.0)
    reference = planner.update_push(0.001, (0.4, 0.0, 0.3), True, DOWN_3D, 3.0, settled=False)
    assert reference.mode is Mode.CONTACT  # still converging after the touchdown: waits
    reference = planner.update_push(0.002, (0.4, 0.0, 0.3), True, DOWN_3D, 3.0)
    assert kinds(planner)[-1] == "direction_jump" and reference.mode is Mode.RETURN


@pytest.mark.parametrize(
    "pose, push",
    [((0.4, 0.0, 0.297), DOWN_3D), ((0.4, 0.0, 0.3), (0.99, 0.0, -0.141))],
    ids=["path_crossed", "alignment"],
)
def test_in_space_events_that_read_the_normal_wait_while_it_settles(pose, push):
    planner = spatial_replanner()
    planner.update_push(0.0, (0.4, 0.0, 0.3), True, DOWN_3D, 0.0)
    for k in range(1, 200):  # crossed, or aligned once the law is up to speed, unsettled
        planner.update_push(k * 1e-3, pose, True, push, 0.0, settled=False)
    assert planner.mode is Mode.CONTACT and kinds(planner) == ["contact_detected"]
    planner.update_push(0.2, pose, True, push, 0.0)
    assert planner.mode is not Mode.CONTACT  # the same inputs, settled: the event fires


def test_the_planar_update_is_the_push_update_with_sin_and_cos():
    one, two = replanner(), replanner()
    rng = np.random.default_rng(5)
    for k in range(400):
        pose = (1.10 + 0.0005 * k, -0.60 + 0.002 * rng.standard_normal(), 2.8)
        contact = bool(k % 97 > 10)
        direction, rate = DOWN + 0.3 * rng.standard_normal(), 3.0 * rng.random()
        a = one.update_values(k * 1e-3, pose, contact, direction, rate)
        b = two.update_push(
            k * 1e-3, pose, contact, (math.sin(direction), math.cos(direction)), rate
        )
        assert a == b  # bit for bit
    assert kinds(one) == kinds(two) and len(kinds(one)) > 3


def test_in_space_the_path_crossed_and_the_alignment_read_the_3d_normal():
    planner = spatial_replanner()
    planner.update_push(0.0, (0.4, 0.0, 0.3), True, DOWN_3D, 0.0)
    # the path point lies 3 mm above the tip along +z, the free side of a -z push
    planner.update_push(0.001, (0.4, 0.0, 0.297), True, DOWN_3D, 0.0)
    assert kinds(planner)[-1] == "path_crossed"
    # a path going along +x, the surface's normal tilted towards +x: aligned
    planner = spatial_replanner()
    planner.update_push(0.0, (0.4, 0.0, 0.3), True, DOWN_3D, 0.0)
    for k in range(1, 200):  # the time law gets up to speed
        planner.update_push(k * 1e-3, (0.4, 0.0, 0.31), True, DOWN_3D, 0.0)
    assert planner.mode is Mode.CONTACT
    planner.update_push(0.2, (0.4, 0.0, 0.31), True, (0.99, 0.0, -0.141), 0.0)
    assert kinds(planner)[-1] == "alignment" and planner.mode is Mode.DETOUR


# ------------------------------------------------------------------ closed loop


def closed_loop(smart, path_points, obstacle, duration, **replanner_options):
    path = CubicPath.through(path_points)
    speed = TrapezoidalSpeed(path.length(), 0.05, 0.3)
    q0 = smart.solve_task_pose(path.pose(0.0), np.radians([138.0, -84.0, 105.0]))
    sensor = ForceTorqueSensor(bias=TRUE_TIP[:3], rng=np.random.default_rng(0))
    sim = Simulator(smart, Environment((obstacle,)), q0=q0, force_sensor=sensor)
    planner = Replanner(path, speed, 1e-3, **replanner_options)
    controller = HybridForceMotionController(
        smart.perturbed(mass_scale=0.05, seed=1),
        TipDynamics(TRUE_TIP, np.zeros(3), 1.0),
        planner,
        PD.critically_damped(40.0),
        PD.critically_damped(40.0, size=1),
        ContactSettings(),
    )
    log = run(sim, controller, duration)
    return planner, log, path


PLATE = Polygon.box([1.17, -0.645], 0.14, 0.01)  # a thin plate under a level path
PLATE_PATH = (
    (0, 1.12, -0.55, 2.8),
    (1 / 3, 1.18, -0.655, 2.8),
    (2 / 3, 1.29, -0.655, 2.8),
    (1, 1.36, -0.655, 2.8),
)


def test_closed_loop_the_obstacle_ends_and_contact_vanishes(smart):
    # Past the plate's end the wheel rolls over its edge, the normal turning at
    # v / r = 3.3 rad/s: event 3's case (next test). With event 3 out of the way
    # (V_max = 50 rad/s) the same edge is event 1's: the force falls below R_th as
    # the tip leaves the plate, control returns to position and the path is rejoined.
    planner, log, path = closed_loop(smart, PLATE_PATH, PLATE, 9.0, max_direction_rate=50.0)
    names = kinds(planner)
    assert names[0] == "contact_detected" and names[1] == "contact_lost"
    lost = planner.events[1]
    assert lost.pose[0] > 1.24  # at the plate's end, x = 1.24 m
    after = log.time > lost.time
    assert log["ctrl.hybrid"][after][0] < 0.5  # position control from the next period
    assert "direction_jump" not in names
    assert np.linalg.norm(log["true.tip_pose"][-1, :2] - path.pose(1.0)[:2]) < 2e-3


def test_closed_loop_at_the_plates_edge_the_turning_normal_is_a_direction_jump(smart):
    planner, log, path = closed_loop(smart, PLATE_PATH, PLATE, 9.0)
    names = kinds(planner)
    assert names[:2] == ["contact_detected", "direction_jump"]
    assert planner.events[1].pose[0] > 1.24
    # Round the plate's end face and its lower corner the path wraps a 10 mm plate with
    # a 15 mm wheel: each new contact turns again, but hybrid control comes back only
    # once the direction has settled (before that rule: 12 jumps in 1.3 s).
    assert names.count("direction_jump") <= 8
    assert np.linalg.norm(log["true.tip_pose"][-1, :2] - path.pose(1.0)[:2]) < 2e-3


def test_closed_loop_a_corner_makes_the_direction_jump(smart):
    # Sliding right along a block's top, the wheel rolls over its corner: the normal
    # turns by 90 degrees within a wheel radius of travel.
    block = Polygon.box([1.17, -0.70], 0.14, 0.12)
    points = (
        (0, 1.12, -0.55, 2.8),
        (1 / 3, 1.18, -0.655, 2.8),
        (2 / 3, 1.29, -0.675, 2.8),
        (1, 1.36, -0.70, 2.8),
    )
    planner, log, _ = closed_loop(smart, points, block, 9.0)
    jumps = [e for e in planner.events if e.kind == "direction_jump"]
    assert jumps and jumps[0].pose[0] > 1.22  # at the corner, x = 1.24 m
    assert np.all(np.isfinite(log["cmd.effort"]))


def test_closed_loop_the_force_aligned_path_is_re_aimed_and_the_tip_moves_on(smart):
    wide = Polygon.box([1.25, -0.70], 0.40, 0.12)
    points = (
        (0, 1.20, -0.55, 2.8),
        (1 / 3, 1.20, -0.61, 2.8),
        (2 / 3, 1.22, -0.67, 2.8),
        (1, 1.32, -0.68, 2.8),
    )
    planner, log, _ = closed_loop(smart, points, wide, 7.0)
    names = kinds(planner)
    assert "alignment" in names and "detour_done" in names
    assert log["true.tip_pose"][-1, 0] > 1.28  # it slid on along the surface
