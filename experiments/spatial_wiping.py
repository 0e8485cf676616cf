"""The Panda wipes a table top, a ridge and a sphere at 10 N (seed 004 in space).

The spatial hybrid scheme (seed 004 Fig. 2 in 3-D, SpatialHybridController, with the
replanner's four events of sec V-A in 3-D) follows 3-D cubic paths (eq 10-12) over
solids the controller does not know, at R_d = 10 N: a disc-shaped table top (a plane
with an edge) that the path runs past, so the contact vanishes at the rim (event 1 or
4); a 90 deg ridge (a box turned 45 deg) whose crest turns the normal fast (event 3,
the direction jump); and a sphere, whose normal turns slowly all along. PD, first-order
and second-order SM laws (eq 32-39) on both loops in each scene; a saturation pair
(torque limits scaled down and a torque-rate bound that binds while sliding) compares
the QP inverse dynamics with the same controller clipping the analytic torques to the
same bounds; De Luca's momentum observer estimates the tip force without the sensor.
Why each choice, and the findings: docs/experiments/spatial_wiping.md.

Parameters and sources ("ours": our choice; seed 004 sec VIII-A where named):
    Plant: Franka Panda (load_robot("panda")), start q0 = (0, -0.3, 0, -2.2, 0, 2.0, 0.8)
        rad (ours); physics 1 ms (FAST_PHYSICS_DT), control 1 ms (seed 004), 6-axis
        sensor samples every 2 ms with the noise and bias of SpatialForceTorqueSensor;
        viscous joint friction only; ball tip r = 1 cm, BallContact k = 2e4 N/m,
        c = 60 N s/m, mu = 0.3, v_eps = 1 cm/s (at 1 ms physics the default rings).
    Table (ours): a Cylinder, vertical axis, radius 7 cm, 4 cm thick, its top 3 cm
        below the start tip and its axis 3 cm ahead (+x) of it.
    Path (ours): SpatialCubicPath through start + (0, 0, 0), (0.02, 0.03, -0.035),
        (0.07, 0.0, -0.035), (0.13, -0.03, -0.035) m at s = 0..3: 1.3-1.7 cm below the
        contact height, crossing the rim at x ~ +0.10 m; trapezoidal speed, 0.05 m/s
        cruise, 0.5 s ramps; 0.8 s at the goal (every scene).
    Ridge (ours): a Box 20 cm a side turned 45 deg about y, its crest along y through
        start + (0.05, 0, -0.02); the path through start + (0, 0, 0), (0.025, 0, -0.045),
        (0.05, 0, -0.025), (0.09, 0, -0.06): up the near face 1.0-1.35 cm inside the
        ball centre's surface, 1.5 cm under the crest, down the far face 0.3-1.0 cm
        inside it. A direction jump counts as the
        crest's from 0.05 s before to 0.35 s after the tip reaches it.
    Sphere (ours): r = 6 cm, centred 4 cm ahead of and 9 cm below the start tip; the
        path from the start through three points 1.5 cm inside the ball centre's
        surface, towards (-0.42, -0.2, 0.9), (0.17, 0, 0.98), (0.7, 0.3, 0.7) from the
        centre: over the top; the normal turns with the path's angle about the
        centre, v / (R + r - 1.5 cm) ~ 0.9 rad/s.
    Controller's knowledge: the nominal model's link masses and inertias off by up to
        +-10 % (the seed's draw); the tool's load known (SpatialTipDynamics.from_inertia);
        R_d = 10 N, R_th = 2 N, R_TH = 4 N, N = 10, K_s = 2e4 N/m, the normal from the
        contact point low-passed at 2 Hz, 0.3 s of settling after a touchdown
        (SpatialContactSettings defaults); the replanner's defaults (V_max = 2 rad/s,
        0.1 s dwell, 5 cm/s temporary segments); QP posture weight 1 towards q0.
    Laws, tuned as capisani2012 (same rate per loop, amplitudes from one bound): position
        loop (6 coordinates) w = 30 rad/s, force loop (1) w = 40 rad/s; position eta =
        5 m/s^2 and 25 rad/s^2, over the task-acceleration error's 99th percentile once
        measured in contact (4.2 m/s^2, 21 rad/s^2; docs page); force eta = 2 m/s^2
        (ours: the bound of test_spatial_hybrid's law);
        PD Kp = w^2, Kd = 2w; first-order SM U_M = 1.5 eta, boundary layer U_M / (2 w);
        second-order SM alpha* = 0.5, F = w eta, U_M = 5 F, output clamped at 3 eta,
        no extremum hysteresis.
    Saturation pair (ours unless named): PD position and second-order SM force laws (as
        above), the wiping path and speed; |tau| limits at 0.4 of the Panda's (34.8 N m,
        4.8 N m) in plant and controller (they bind at the touchdown and the drop only);
        |dtau/dt| <= 600 N m/s per joint in the controller (both layers), 0.6 of the
        Panda's 1000 N m/s (Franka's documented torque-derivative limit; at 1000 the two
        layers behave alike). Unbounded, the force law's switching asks for a median
        400 and a 99th percentile 2700 N m/s on joint 2 while sliding (seed 0), so the
        rate bound binds on joints 2 and 4 on > 90 % of the sliding samples. "qp":
        SpatialQPInverseDynamics(rate_limit=600); "clip": its analytic_values clipped
        per joint to the same |tau| and rate box. Why not a magnitude limit that binds
        in sliding: docs/experiments/spatial_wiping.md.
    Metrics: "sliding contact" = force loop on and > 0.3 s from any switch of it;
        position error = |Sigma_p (P_r - P)| (tangent plane); force error R_d - R (the
        sensor's R); the deviation claims use the plant's true normal force.
    Momentum observer: K_O = 50 1/s on the nominal model (and on the plant's), viscous
        friction subtracted, its residual mapped through J^T at the tip frame.
    Seeds (5 with --quick, 20 without) draw the nominal model's mass error and the sensor
        noise; --quick runs the same cases. Seed 004's ranking must hold on >= 80 % of
        the seeds, the library's own checks on every one.

What the simulation shows (full run, seeds 0-19; docs page for every number): 20 of 29
claims hold. Library: no NaN torque; the table's contact found on the way down and lost
0.22-1.14 s after the path leaves the rim; every table run within 0.92 mm of the goal.
The table's position ranking (3.4 / 1.65 / 0.34 mm, PD / first / second-order SM) and
first-order SM < PD on force hold on all 20 seeds (the release-latch failure of 4 seeds
is gone with the replanner's settling gate). Second-order SM on both loops fails on
force everywhere (3.5-7 N RMS, bounces; its normal estimate 10-22 deg off). Ridge: PD and
first-order SM hand over at the crest on every seed and take the far face back, but by
event 1 (contact lost), never event 3: the 2 Hz normal lags the crest. Sphere: PD and
first-order SM follow it (normal 2.4-3.3 deg off, force 0.65-1.55 N RMS), no spurious
direction jump. Saturation: the rate bound binds on 86-97 % of the sliding samples; the
QP is within 10 % on 40-63 % of them against clipping's 8-22 %, RMS ratio 0.23-0.47,
but not within the band throughout. The momentum observer on the plant's model misses
its 0.5 N bound (0.50-0.57 N).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from interact.experiments._plotting import legend_below, new_figure, plot_behind

from interact.control.laws import PD, FirstOrderSlidingMode, Law, SuboptimalSlidingMode
from interact.control.qp_inverse_dynamics import torque_bounds
from interact.control.spatial_hybrid import SpatialContactSettings, SpatialHybridController
from interact.control.spatial_inverse_dynamics import SpatialQPInverseDynamics
from interact.control.spatial_task import SpatialTaskValues
from interact.estimation.momentum_observer import MomentumObserver, wrench_from_residual
from interact.estimation.spatial_tip_dynamics import SpatialTipDynamics
from interact.experiment import (
    EVERY_SEED,
    Cases,
    Replay,
    SeedClaim,
    SeededExperiment,
    SeedRun,
    Showcase,
    experiment_main,
)
from interact.log import Log
from interact.loop import run as run_loop
from interact.planning.path3d import SpatialCubicPath
from interact.planning.replanner import ReplanEvent, Replanner
from interact.planning.time_law import TrapezoidalSpeed
from interact.robot import Robot, load_robot
from interact.sim.arm import FAST_PHYSICS_DT, Simulator
from interact.sim.ball_contact import BallContact
from interact.sim.obstacles3d import Box, Cylinder, SpatialEnvironment, SpatialObstacle, Sphere
from interact.sim.sensors import SpatialForceTorqueSensor

NAME = "spatial_wiping"
PERIOD = 1e-3
Q0 = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
TCP, FLANGE = "panda_hand_tcp", "panda_link8"
MASS_SCALE = 0.1
SETTINGS = SpatialContactSettings(desired_force=10.0)
CONTACT = BallContact(friction_coefficient=0.3, slip_velocity=0.01)
TABLE_RADIUS = 0.07
TABLE_THICKNESS = 0.04
TABLE_TOP_OFFSET = np.array([0.03, 0.0, -0.03])
"""The table top's centre relative to the start tip (m)."""
PATH_OFFSETS = (
    (0.0, 0.0, 0.0),
    (0.02, 0.03, -0.035),
    (0.07, 0.0, -0.035),
    (0.13, -0.03, -0.035),
)
RIDGE_CREST = np.array([0.05, 0.0, -0.02])
"""A point of the roof's crest (along y) relative to the start tip (m)."""
RIDGE_HALF = 0.1
"""Half the roof box's sides (m): its faces run 14 cm down from the crest at 45 deg."""
RIDGE_PATH_OFFSETS = (
    (0.0, 0.0, 0.0),
    (0.025, 0.0, -0.045),
    (0.05, 0.0, -0.025),
    (0.09, 0.0, -0.06),
)
SPHERE_RADIUS = 0.06
SPHERE_CENTRE = np.array([0.04, 0.0, -0.09])
"""The ball's centre relative to the start tip (m): its top 3 cm below the start tip."""
SPHERE_PATH_DIRECTIONS = ((-0.42, -0.2, 0.9), (0.17, 0.0, 0.98), (0.7, 0.3, 0.7))
"""Directions from the ball's centre of the path's last three points (normalised)."""
PATH_DEPTH = 0.015
"""How far inside the surface the paths run (m): the force loop, not the path, holds R_d."""
SCENES = ("table", "ridge", "sphere")
CRUISE, RAMP, SETTLE = 0.05, 0.5, 0.8
W_POSITION, W_FORCE = 30.0, 40.0
ETA_POSITION = np.array([5.0, 5.0, 5.0, 25.0, 25.0, 25.0])
ETA_FORCE = 2.0
LAWS = ("pd", "fosm", "sosm")
LAW_NAMES = {"pd": "PD", "fosm": "first-order SM", "sosm": "second-order SM"}
SATURATION = {"torque_scale": 0.4, "rate_limit": 600.0, "cruise": 0.05, "ramp": 0.5}
"""The saturation pair's limits: the Panda's |tau| scaled (plant and controller) and a
|dtau/dt| bound (N m/s per joint, the controller's; Franka's own is 1000)."""
LAYERS = ("qp", "clip")
OBSERVER_GAIN = 50.0
SLIDING_MARGIN = 0.3


class ClippedInverseDynamics(SpatialQPInverseDynamics):
    """The QP layer's unbounded optimum (``analytic_values``), clipped to the torque limits.

    The comparison of the saturation pair: the same eq 23-24 torque, with no QP, each
    joint clipped on its own to the QP's box (``|tau| <= limit`` and, with a
    ``rate_limit``, ``|tau - tau_prev| <= rate_limit period``).
    """

    def torque_values(
        self,
        q: np.ndarray,
        dq: np.ndarray,
        task: SpatialTaskValues,
        y: np.ndarray,
        contact_force: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Return the analytic torque clipped to the QP's torque and rate box, and ``qddot``."""
        torque, qdd = self.analytic_values(q, dq, task, y, contact_force)
        low, high = torque_bounds(self.torque_limits, self.rate_limit, self._previous, self.period)
        self.last_status = "analytic, clipped"
        return self._accept(np.clip(torque, low, high), qdd)


def laws(kind: str) -> tuple[Law, Law]:
    """(C1 on the 6 task coordinates, C2 along the normal) for ``kind`` (module docstring)."""
    if kind == "pd":
        return PD.critically_damped(W_POSITION, size=6), PD.critically_damped(W_FORCE, size=1)
    if kind == "pd_sosm":  # the saturation pair's: PD position, second-order SM force
        return PD.critically_damped(W_POSITION, size=6), laws("sosm")[1]
    if kind == "fosm":

        def first(w: float, eta: np.ndarray | float, size: int) -> FirstOrderSlidingMode:
            amplitude = 1.5 * np.asarray(eta)
            return FirstOrderSlidingMode(w, amplitude, amplitude / (2 * w), size=size)

        return first(W_POSITION, ETA_POSITION, 6), first(W_FORCE, ETA_FORCE, 1)
    if kind == "sosm":

        def second(
            w: float, eta: np.ndarray | float, period: float, size: int
        ) -> SuboptimalSlidingMode:
            drift = w * np.asarray(eta)
            return SuboptimalSlidingMode(
                w, 5.0 * drift, 0.5, period, drift, output_limit=3.0 * np.asarray(eta), size=size
            )

        return second(W_POSITION, ETA_POSITION, PERIOD, 6), second(W_FORCE, ETA_FORCE, 2e-3, 1)
    raise ValueError(f"unknown law {kind!r}; choose from {LAWS}")


def table(start: np.ndarray) -> Cylinder:
    """Return the round table: its top face centred at ``start + TABLE_TOP_OFFSET``."""
    top = start + TABLE_TOP_OFFSET
    return Cylinder(
        top - [0.0, 0.0, TABLE_THICKNESS / 2], [0.0, 0.0, 1.0], TABLE_RADIUS, TABLE_THICKNESS
    )


def roof(start: np.ndarray) -> Box:
    """Return the ridge: a box turned 45 deg about y, its top edge through ``RIDGE_CREST``."""
    c = math.sqrt(0.5)
    rotation = np.array([[c, 0.0, c], [0.0, 1.0, 0.0], [-c, 0.0, c]])
    half = np.full(3, RIDGE_HALF)
    crest = start + RIDGE_CREST
    return Box(crest - rotation @ np.array([-RIDGE_HALF, 0.0, RIDGE_HALF]), half, rotation)


def ball(start: np.ndarray) -> Sphere:
    """Return the sphere to wipe: radius ``SPHERE_RADIUS`` at ``start + SPHERE_CENTRE``."""
    return Sphere(start + SPHERE_CENTRE, SPHERE_RADIUS)


def obstacle(scene: str, start: np.ndarray) -> SpatialObstacle:
    """Return the scene's solid (``table``, ``ridge`` or ``sphere``)."""
    return {"table": table, "ridge": roof, "sphere": ball}[scene](start)


def _start(robot: Robot) -> np.ndarray:
    return robot.frame_position(Q0, TCP)


def _path(scene: str, start: np.ndarray) -> SpatialCubicPath:
    """Return the scene's path (eq 10-12 through four points, module docstring)."""
    if scene == "table":
        points = [start + offset for offset in PATH_OFFSETS]
    elif scene == "ridge":
        points = [start + offset for offset in RIDGE_PATH_OFFSETS]
    else:  # PATH_DEPTH inside the surface the ball's centre rests on
        centre, reach = start + SPHERE_CENTRE, SPHERE_RADIUS + CONTACT.radius - PATH_DEPTH
        points = [start] + [
            centre + reach * np.asarray(d) / np.linalg.norm(d) for d in SPHERE_PATH_DIRECTIONS
        ]
    return SpatialCubicPath.through([[float(s), *p] for s, p in enumerate(points)])


def scene_of(case: str) -> tuple[str, str]:
    """``(scene, law or saturation case)`` of a case: ``ridge_pd`` -> (ridge, pd)."""
    scene, _, rest = case.partition("_")
    return (scene, rest) if scene in ("ridge", "sphere") else ("table", case)


def run_case(case: str, seed: int, *, progress: bool = False) -> tuple[dict[str, float], Log]:
    """Run one case on ``seed``.

    A case is a law on the table, ``saturation_qp`` / ``saturation_clip``, or
    ``ridge_LAW`` / ``sphere_LAW`` (a law on the ridge or the sphere).
    """
    scene, kind = scene_of(case)
    saturated = kind.startswith("saturation_")
    law = "pd_sosm" if saturated else kind
    cruise, ramp = (SATURATION["cruise"], SATURATION["ramp"]) if saturated else (CRUISE, RAMP)
    plant = load_robot("panda")
    nominal = plant.perturbed(mass_scale=MASS_SCALE, seed=seed)
    start = _start(plant)
    solid = obstacle(scene, start)
    sensor = SpatialForceTorqueSensor(rng=np.random.default_rng(seed))
    sim = Simulator(
        plant,
        SpatialEnvironment([solid]),
        q0=Q0,
        physics_dt=FAST_PHYSICS_DT,
        contact=CONTACT,
        contact_frame=TCP,
        sensor_frame=FLANGE,
        wrist_sensor=sensor,
        coulomb_friction=False,
    )
    if saturated:
        nominal.model.effortLimit[:] *= SATURATION["torque_scale"]
        sim.torque_limits = sim.torque_limits * SATURATION["torque_scale"]
    path = _path(scene, start)
    profile = TrapezoidalSpeed(path.length(), cruise, ramp)
    layer = ClippedInverseDynamics if case == "saturation_clip" else SpatialQPInverseDynamics
    position_law, force_law = laws(law)
    controller = SpatialHybridController(
        nominal,
        SpatialTipDynamics.from_inertia(sim.tool_inertia, sensor.bias),
        Replanner(path, profile, PERIOD),
        position_law,
        force_law,
        layer(nominal, posture_weight=1.0, q_posture=Q0, **_layer_options(saturated)),
        SETTINGS,
        period=PERIOD,
        frame=TCP,
        sensor_frame=FLANGE,
    )
    duration = profile.duration + SETTLE
    log = run_loop(
        sim, controller, duration, progress=progress, metadata={"seed": seed, "case": case}
    )
    metrics = _metrics(log, nominal.torque_limits)
    metrics.update(_scene_metrics(scene, log, start, controller.replanner.events))
    metrics.update(_event_metrics(controller.replanner.events))
    metrics["faults"] = float(controller.faults)
    metrics["qp_fallbacks"] = float(controller.inverse_dynamics.fallbacks)
    if saturated:
        metrics.update(bound_fractions(log, nominal.torque_limits, SATURATION["rate_limit"]))
    return metrics, log


def _layer_options(saturated: bool) -> dict[str, Any]:
    """Return the saturation pair's layer options: the torque-rate bound (both layers)."""
    if not saturated:
        return {}
    return {"rate_limit": np.full(len(Q0), SATURATION["rate_limit"]), "period": PERIOD}


def bound_fractions(log: Log, torque_limits: np.ndarray, rate_limit: float) -> dict[str, float]:
    """Fractions of the sliding samples with some joint's command at a bound.

    At its magnitude bound (``|tau| >= 0.999 limit``), at its rate bound (``|tau_k -
    tau_k-1| >= 0.999 rate_limit PERIOD``), or at either; NaN without sliding contact.
    """
    sliding = sliding_mask(log)
    effort = log["cmd.effort"]
    magnitude = np.abs(effort) >= 0.999 * torque_limits
    rate = np.zeros_like(magnitude)
    rate[1:] = np.abs(np.diff(effort, axis=0)) >= 0.999 * rate_limit * PERIOD
    if not np.any(sliding):
        return dict.fromkeys(
            ("bound_sliding", "magnitude_bound_sliding", "rate_bound_sliding"), np.nan
        )
    return {
        "bound_sliding": float(np.mean(np.any(magnitude | rate, axis=1)[sliding])),
        "magnitude_bound_sliding": float(np.mean(np.any(magnitude, axis=1)[sliding])),
        "rate_bound_sliding": float(np.mean(np.any(rate, axis=1)[sliding])),
    }


def sliding_mask(log: Log, margin: float = SLIDING_MARGIN) -> np.ndarray:
    """Force-loop samples more than ``margin`` s from any switch of the force loop."""
    hybrid = log["ctrl.hybrid"] > 0.5
    t = log.time
    switches = t[np.flatnonzero(np.diff(hybrid.astype(int)) != 0) + 1]
    mask = hybrid.copy()
    for switch in switches:
        mask &= np.abs(t - switch) > margin
    return mask


def edge_time(log: Log, start: np.ndarray) -> float:
    """Return the first time the reference's axis distance exceeds the table's radius (s)."""
    axis = start[:2] + TABLE_TOP_OFFSET[:2]
    distance = np.linalg.norm(log["ctrl.reference"][:, :2] - axis, axis=1)
    outside = np.flatnonzero((distance > TABLE_RADIUS) & (log["ctrl.s"] > 1.0))
    return float(log.time[outside[0]]) if len(outside) else float("nan")


def force_deviation(force: np.ndarray, desired: float) -> tuple[float, float]:
    """(largest ``|F - R_d| / R_d``, fraction of samples within 10 %) of ``force``."""
    if len(force) == 0:
        return float("nan"), float("nan")
    deviation = np.abs(force - desired) / desired
    return float(np.max(deviation)), float(np.mean(deviation <= 0.1))


def _rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(values**2))) if len(values) else float("nan")


def true_normal_force(log: Log) -> np.ndarray:
    """Return the surface's true push on the tip along its outward normal (N), per sample."""
    return np.sum(log["true.contact_force"] * log["true.contact_normal"], axis=1)


def normal_error_deg(log: Log, mask: np.ndarray) -> float:
    """RMS angle (deg) between the estimated normal and the surface's true one on ``mask``.

    Only where the plant is in contact (it has no normal elsewhere). The controller's
    ``n`` points into the surface, the plant's out of it.
    """
    mask = mask & (log["true.in_contact"] > 0.5)
    cosine = -np.sum(log["ctrl.normal"][mask] * log["true.contact_normal"][mask], axis=1)
    return _rms(np.degrees(np.arccos(np.clip(cosine, -1.0, 1.0))))


def _metrics(log: Log, torque_limits: np.ndarray) -> dict[str, float]:
    t = log.time
    sliding = sliding_mask(log)
    contact = log["true.in_contact"] > 0.5
    touched = np.flatnonzero(contact)
    push = true_normal_force(log)
    deviation, within = force_deviation(push[sliding], SETTINGS.desired_force)
    effort = log["cmd.effort"]
    demand = log["ctrl.torque_demand"]
    tracking = np.linalg.norm(log["ctrl.reference"] - log["true.tip_position"], axis=1)
    return {
        "rms_position_mm": 1e3 * _rms(np.linalg.norm(log["ctrl.position_error"][sliding], axis=1)),
        "rms_force_n": _rms(log["ctrl.force_error"][sliding]),
        "rms_true_force_n": _rms(push[sliding] - SETTINGS.desired_force),
        "max_force_deviation": deviation,
        "force_within_10pct": within,
        "normal_error_deg": normal_error_deg(log, sliding),
        "sliding_s": float(np.sum(sliding)) * PERIOD,
        "contact_start_s": float(t[touched[0]]) if len(touched) else float("nan"),
        "contact_end_s": float(t[touched[-1]]) if len(touched) else float("nan"),
        "contact_episodes": float(np.sum(np.diff(contact.astype(int)) == 1) + contact[0]),
        "final_error_mm": 1e3 * float(np.max(tracking[t > t[-1] - 0.3])),
        "max_torque_demand_ratio": float(np.max(np.abs(demand) / torque_limits)),
        "saturated_fraction": float(
            np.mean(np.any(np.abs(effort) >= 0.999 * torque_limits, axis=1))
        ),
        "non_finite_torques": float(np.sum(~np.all(np.isfinite(effort), axis=1))),
    }


EVENTS = ("contact_lost", "direction_jump", "path_crossed", "alignment")


def _event_metrics(events: Sequence[ReplanEvent]) -> dict[str, float]:
    """How often each replanner event of seed 004 sec V-A fired (events 1-4)."""
    return {f"events_{kind}": float(sum(e.kind == kind for e in events)) for kind in EVENTS} | {
        "first_direction_jump_s": next(
            (e.time for e in events if e.kind == "direction_jump"), float("nan")
        )
    }


CREST_WINDOW = (-0.05, 0.35)
"""When (s, from the tip reaching the crest) a direction jump counts as the ridge's."""


def _scene_metrics(
    scene: str, log: Log, start: np.ndarray, events: Sequence[ReplanEvent]
) -> dict[str, float]:
    """Return the table's edge times, the ridge's crest crossing and its direction jumps."""
    t = log.time
    touched = np.flatnonzero(log["true.in_contact"] > 0.5)
    end = float(t[touched[-1]]) if len(touched) else float("nan")
    if scene == "table":
        edge = edge_time(log, start)
        return {"edge_s": edge, "contact_end_after_edge_ms": 1e3 * (end - edge)}
    jumps = [e.time for e in events if e.kind == "direction_jump"]
    if scene == "sphere":  # its normal turns at ~0.9 rad/s: any jump is spurious
        return {"spurious_jumps": float(len(jumps))}
    crest_x = start[0] + RIDGE_CREST[0]
    tip_x = log["true.tip_position"][:, 0]
    reached = np.flatnonzero(tip_x >= crest_x - CONTACT.radius * math.sqrt(0.5))
    crest = float(t[reached[0]]) if len(reached) else float("nan")
    far = sliding_mask(log) & (tip_x > crest_x + CONTACT.radius)
    push = true_normal_force(log)[far]

    def near_crest(time: float) -> bool:
        return CREST_WINDOW[0] <= time - crest <= CREST_WINDOW[1]

    at_crest = [j for j in jumps if near_crest(j)]
    handovers = [e for e in events if e.kind in ("direction_jump", "contact_lost")]
    return {
        "crest_s": crest,
        "handover_at_crest": float(any(near_crest(e.time) for e in handovers)),
        "jump_at_crest": float(bool(at_crest)),
        "jump_after_crest_ms": 1e3 * (at_crest[0] - crest) if at_crest else float("nan"),
        "spurious_jumps": float(len(jumps) - len(at_crest)),
        "far_face_sliding_s": float(np.sum(far)) * PERIOD,
        "far_face_rms_force_n": _rms(push - SETTINGS.desired_force),
    }


def observer_series(model: Robot, log: Log, gain: float = OBSERVER_GAIN) -> np.ndarray:
    """Return the momentum observer's tip force per sample (N, world; the push on the tip).

    The residual, viscous friction subtracted, mapped to the tip frame's wrench through
    ``J^T``; zero outside contact.
    """
    viscous = model.viscous_friction
    observer = MomentumObserver(model, gain, friction=lambda dq: viscous * dq)
    q, dq, torque = log["obs.q"], log["obs.dq"], log["cmd.effort"]
    observer.reset(q[0], dq[0])
    hybrid = log["ctrl.hybrid"] > 0.5
    force = np.zeros((len(log), 3))
    for k in range(1, len(log)):
        residual = observer.update(PERIOD, q[k], dq[k], torque[k - 1])
        if hybrid[k]:
            force[k] = wrench_from_residual(model, q[k], residual, TCP)[:3]
    return force


def observer_comparison(model: Robot, log: Log) -> dict[str, float]:
    """De Luca's momentum observer on ``model`` against the sensor's and the true tip force.

    In sliding contact: the observer's ``|f|`` against the sensor-based ``|f_c|`` (the
    controller's, eq 6-9), and the observer's force vector against the plant's truth.
    """
    sliding = sliding_mask(log)
    force = observer_series(model, log)[sliding]
    magnitude = np.linalg.norm(force, axis=1)
    sensor = log["ctrl.force_magnitude"][sliding]
    truth = log["true.contact_force"][sliding]
    return {
        "observer_vs_sensor_rms_n": _rms(magnitude - sensor),
        "observer_vs_true_rms_n": _rms(np.linalg.norm(force - truth, axis=1)),
        "sensor_vs_true_rms_n": _rms(sensor - np.linalg.norm(truth, axis=1)),
        "observer_mean_n": float(np.mean(magnitude)),
        "sensor_mean_n": float(np.mean(sensor)),
        "observer_gain_per_s": OBSERVER_GAIN,
    }


# ---------------------------------------------------------- the experiment

SATURATION_CASES = tuple(f"saturation_{layer}" for layer in LAYERS)
RIDGE_CASES = tuple(f"ridge_{law}" for law in LAWS)
SPHERE_CASES = tuple(f"sphere_{law}" for law in LAWS)
RUNS = (*LAWS, *SATURATION_CASES, *RIDGE_CASES, *SPHERE_CASES)
"""Every simulation run of a seed: the table's laws and saturation pair, ridge, sphere."""


def run_seed(seed: int, *, quick: bool, keep_logs: bool, progress: bool) -> SeedRun:
    """Run the laws on the table, ridge and sphere, the saturation pair, the observer.

    ``quick`` changes nothing in a seed's run (the quick run has fewer seeds).
    """
    cases: dict[str, dict[str, float]] = {}
    logs: dict[str, Log] = {}
    for case in RUNS:
        if progress:
            print(f"{NAME}: seed {seed}, running {case}", flush=True)
        cases[case], logs[case] = run_case(case, seed)
    plant = load_robot("panda")
    cases["momentum_observer"] = observer_comparison(
        plant.perturbed(mass_scale=MASS_SCALE, seed=seed), logs["pd"]
    )
    cases["momentum_observer_plant_model"] = observer_comparison(plant, logs["pd"])
    return SeedRun(cases, logs if keep_logs else {})


def _wipes(cases: Cases) -> list[dict[str, float]]:
    return [cases[law] for law in LAWS]


def _every_run(cases: Cases) -> list[dict[str, float]]:
    return [cases[case] for case in RUNS]


def _table_runs(cases: Cases) -> list[dict[str, float]]:
    return [cases[case] for case in (*LAWS, *SATURATION_CASES)]


def _scene_runs(scene: str, cases: Cases, laws: Sequence[str] = LAWS) -> list[dict[str, float]]:
    return [cases[f"{scene}_{law}"] for law in laws]


def ratio(metric: str, better: str, worse: str):
    """Return the per-seed ratio of ``metric`` of two cases (< 1: ``better`` wins)."""

    def value(cases: Cases) -> float:
        return cases[better][metric] / cases[worse][metric]

    return value


EDGE_LOSS_MS = 1500.0
"""How long (ms) after the path leaves the rim the contact may last: the replanner's
RETURN segment (5 cm/s, from ``P(T)`` to ``Pd(s(T))``) and the drop to the path."""


def edge_loss_ok(run: dict[str, float], latest_ms: float = EDGE_LOSS_MS) -> bool:
    """Contact came before the path left the rim and went 0-``latest_ms`` ms after it."""
    return bool(
        run["contact_start_s"] < run["edge_s"]
        and 0.0 <= run["contact_end_after_edge_ms"] <= latest_ms
    )


def _claims() -> list[SeedClaim]:
    claims = [
        SeedClaim.at_most(
            "no NaN or infinite torque in any run (count)",
            lambda c: sum(v["non_finite_torques"] for v in _every_run(c)),
            0.0,
            on=EVERY_SEED,
        ),
        SeedClaim.at_least(
            "every wiping run touches the table on the way down and loses it 0-1500 ms after"
            " the path leaves the rim (runs)",
            lambda c: sum(edge_loss_ok(v) for v in _wipes(c)),
            len(LAWS),
            on=EVERY_SEED,
        ),
        SeedClaim.at_most(
            "one contact, no bounce, per wiping run (most contact episodes in a run)",
            lambda c: max(v["contact_episodes"] for v in _wipes(c)),
            1.0,
            on=EVERY_SEED,
            reason="the second-order SM laws bounce off at the touchdown on some seeds",
        ),
        SeedClaim.at_most(
            "every table run ends within 1 mm of the path's goal, past the rim (worst, mm)",
            lambda c: max(v["final_error_mm"] for v in _table_runs(c)),
            1.0,
            on=EVERY_SEED,
        ),
    ]
    claims += ranking_claims(
        "",
        "",
        "position (tangent plane)",
        reason="the second-order SM laws on both loops chatter: the force falls short of"
        " R_d and the tip bounces (the same force law under PD position holds it)",
    )
    claims += [
        SeedClaim.at_most(
            "second-order SM: force within +-10 % of R_d in sliding contact"
            " (largest relative deviation of the true force)",
            lambda c: c["sosm"]["max_force_deviation"],
            0.10,
        ),
        SeedClaim.at_least(
            "saturation pair: the scaled torque limits bind"
            " (fraction of samples with a torque at its limit, clipped run)",
            lambda c: c["saturation_clip"]["saturated_fraction"],
            0.001,
            on=EVERY_SEED,
        ),
        SeedClaim.at_least(
            "saturation pair: a limit binds while sliding (fraction of the sliding samples"
            " with a torque at its magnitude or rate bound, the smaller of the two runs)",
            lambda c: min(c[case]["bound_sliding"] for case in SATURATION_CASES),
            0.5,
            on=EVERY_SEED,
        ),
        SeedClaim.at_most(
            "saturation, QP: force within +-10 % of R_d in sliding contact"
            " (largest relative deviation of the true force)",
            lambda c: c["saturation_qp"]["max_force_deviation"],
            0.10,
        ),
        SeedClaim.at_least(
            "saturation, clipped analytic torques: the force leaves +-10 % of R_d"
            " (largest relative deviation of the true force)",
            lambda c: c["saturation_clip"]["max_force_deviation"],
            0.10,
        ),
        SeedClaim.at_least(
            "saturation: the QP keeps the true force within +-10 % of R_d on more sliding"
            " samples than clipping (share within, QP / clipped)",
            ratio("force_within_10pct", "saturation_qp", "saturation_clip"),
            2.0,
        ),
        SeedClaim.at_most(
            "saturation: RMS true-force error in sliding contact, QP / clipped",
            ratio("rms_true_force_n", "saturation_qp", "saturation_clip"),
            0.5,
        ),
        SeedClaim.at_most(
            "momentum observer on the plant's model: tip force within 0.5 N RMS of the true"
            " one in sliding contact (N)",
            lambda c: c["momentum_observer_plant_model"]["observer_vs_true_rms_n"],
            0.5,
            on=EVERY_SEED,
        ),
        SeedClaim.at_most(
            "momentum observer on the nominal model: |f| within 20 % of R_d RMS of the"
            " sensor's |f_c| in sliding contact (N)",
            lambda c: c["momentum_observer"]["observer_vs_sensor_rms_n"],
            0.2 * SETTINGS.desired_force,
        ),
    ]
    return claims + _ridge_and_sphere_claims()


SPHERE_LAG_DEG = math.degrees(
    CRUISE
    / (SPHERE_RADIUS + CONTACT.radius - PATH_DEPTH)
    / (2.0 * math.pi * SETTINGS.normal_cutoff_hz)
)
"""The 2 Hz normal filter's lag on the sphere (deg): the normal turns with the path's
angle about the centre, ``v / (R + r - depth)``, times the filter's time constant (4.1
deg at 5 cm/s)."""
FIRST_LAWS = ("pd", "fosm")


def _ridge_and_sphere_claims() -> list[SeedClaim]:
    """Return the ridge's claims (event 3 at the crest, the far face) and the sphere's."""
    claims = [
        SeedClaim.at_least(
            "ridge: at the crest the replanner hands the force loop over to position"
            " control (a direction jump or a vanished contact, events 3 or 1, within"
            " 0.35 s of the tip reaching it; PD and first-order SM runs out of 2)",
            lambda c: sum(v["handover_at_crest"] for v in _scene_runs("ridge", c, FIRST_LAWS)),
            len(FIRST_LAWS),
            on=EVERY_SEED,
        ),
        SeedClaim.at_least(
            "ridge, second-order SM: the crossing is handed over at the crest (runs out of 1)",
            lambda c: c["ridge_sosm"]["handover_at_crest"],
            1.0,
            reason="its chatter on both loops turns the normal estimate faster than V_max"
            " on the near face: direction jumps before the crest",
        ),
        SeedClaim.at_least(
            "ridge: crossing the crest fires the direction-jump event (seed 004 event 3)"
            " within 0.35 s of the tip reaching it (PD and first-order SM runs out of 2)",
            lambda c: sum(v["jump_at_crest"] for v in _scene_runs("ridge", c, FIRST_LAWS)),
            len(FIRST_LAWS),
            reason="the normal estimate, low-passed at 2 Hz against its ~10 deg noise, lags"
            " the crest; the tip leaves it first and event 1 (contact lost) fires",
        ),
        SeedClaim.at_least(
            "ridge: the force loop takes the far face back and slides on it"
            " (shortest sliding time there, PD and first-order SM, s)",
            lambda c: min(v["far_face_sliding_s"] for v in _scene_runs("ridge", c, FIRST_LAWS)),
            0.5,
        ),
        SeedClaim.at_most(
            "ridge: on the far face the true normal force stays within 15 % of R_d RMS"
            " (worst of PD and first-order SM, N)",
            lambda c: max(v["far_face_rms_force_n"] for v in _scene_runs("ridge", c, FIRST_LAWS)),
            0.15 * SETTINGS.desired_force,
        ),
        SeedClaim.at_most(
            f"sphere: the estimated normal follows the sphere's within the 2 Hz filter's lag"
            f" ({SPHERE_LAG_DEG:.1f} deg) + 1.5 deg RMS in sliding contact (worst of PD and"
            " first-order SM, deg)",
            lambda c: max(v["normal_error_deg"] for v in _scene_runs("sphere", c, FIRST_LAWS)),
            SPHERE_LAG_DEG + 1.5,
        ),
        SeedClaim.at_most(
            "sphere: its normal, turning at ~0.9 rad/s, is never taken for a direction jump"
            " (spurious jumps over the three laws)",
            lambda c: sum(v["spurious_jumps"] for v in _scene_runs("sphere", c)),
            0.0,
            reason="the second-order SM laws on both loops chatter; the normal estimate"
            " turns faster than V_max and the tip bounces",
        ),
        SeedClaim.at_most(
            "sphere: the true normal force within 15 % of R_d RMS in sliding contact"
            " (worst of PD and first-order SM, N)",
            lambda c: max(v["rms_true_force_n"] for v in _scene_runs("sphere", c, FIRST_LAWS)),
            0.15 * SETTINGS.desired_force,
        ),
    ]
    return claims + ranking_claims(
        "sphere, ",
        "sphere_",
        "position",
        reason="the second-order SM laws on both loops chatter on the sphere: the force"
        " falls short, the tip bounces and the normal estimate turns past V_max",
    )


def ranking_claims(prefix: str, cases: str, position: str, reason: str = "") -> list[SeedClaim]:
    """Seed 004's ranking (SO < FO < PD) on RMS position and force error, per scene.

    ``prefix`` starts each claim's text, ``cases`` each case's name (``"sphere_"``:
    ``sphere_pd`` ...), ``position`` names the position error; ``reason`` is given to the
    second-order SM claims.
    """
    claims = []
    for metric, label in (("rms_position_mm", position), ("rms_force_n", "force")):
        for better, worse, names, why in (
            ("sosm", "fosm", "second-order SM / first-order SM", reason),
            ("fosm", "pd", "first-order SM / PD", ""),
        ):
            claims.append(
                SeedClaim.at_most(
                    f"{prefix}seed 004's ranking: RMS {label} error {names}",
                    ratio(metric, cases + better, cases + worse),
                    1.0,
                    reason=why,
                )
            )
    return claims


CLAIMS = _claims()


def _parameters(quick: bool) -> dict[str, Any]:
    """Return the run's parameters (module docstring: sources); ``quick`` changes none."""
    return {
        "period_s": PERIOD,
        "physics_dt_s": FAST_PHYSICS_DT,
        "desired_force_n": SETTINGS.desired_force,
        "mass_scale": MASS_SCALE,
        "table_radius_m": TABLE_RADIUS,
        "cruise_m_s": CRUISE,
        "w_position_rad_s": W_POSITION,
        "w_force_rad_s": W_FORCE,
        "eta_position": ETA_POSITION.tolist(),
        "eta_force_m_s2": ETA_FORCE,
        "saturation_torque_scale": SATURATION["torque_scale"],
        "saturation_rate_limit_n_m_s": SATURATION["rate_limit"],
        "observer_gain_per_s": OBSERVER_GAIN,
    }


def case_names(quick: bool) -> list[str]:
    """Return the cases each seed reports: three laws, the saturation pair, the observer."""
    return [*RUNS, "momentum_observer", "momentum_observer_plant_model"]


# ---------------------------------------------------------- figures

LAW_STYLES = {
    "pd": {"color": "tab:blue", "lw": 3.0, "alpha": 0.5},
    "fosm": {"color": "tab:orange", "lw": 1.5, "ls": "--"},
    "sosm": {"color": "black", "lw": 0.8},
}


def _showcase(shown: SeedRun, quick: bool) -> Showcase:
    logs = shown.logs
    start = _start(load_robot("panda"))
    figures = {
        "spatial_wiping_paths": _paths_figure(logs, start),
        "spatial_wiping_force": _force_figure(logs, LAWS, "the three laws"),
        "spatial_wiping_saturation": _force_figure(
            logs,
            SATURATION_CASES,
            f"torque limits at {SATURATION['torque_scale']} of the Panda's, rates at"
            f" {SATURATION['rate_limit']:.0f} N m/s: QP against clipping",
        ),
        "spatial_wiping_observer": _observer_figure(logs["pd"]),
        "spatial_wiping_ridge": _scene_figure(logs, "ridge", start),
        "spatial_wiping_sphere": _scene_figure(logs, "sphere", start),
    }
    replay = Replay(load_robot("panda"), logs["ridge_fosm"], SpatialEnvironment([roof(start)]))
    return Showcase(figures, replay)


SCENE_TITLES = {
    "ridge": "Crossing a 90 deg ridge at 10 N: the direction-jump event (seed 004 sec V-A.3)",
    "sphere": "Wiping a sphere (r = 60 mm) at 10 N: a surface whose normal turns",
}


def _outline(scene: str, start: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return the solid's outline (x, z) in the x-z plane through the start tip (m)."""
    if scene == "ridge":
        crest = start + RIDGE_CREST
        run = np.array([-0.08, 0.0, 0.08])
        return crest[0] + run, crest[2] - np.abs(run)
    angle = np.linspace(0.0, 2.0 * np.pi, 200)
    centre = start + SPHERE_CENTRE
    return centre[0] + SPHERE_RADIUS * np.sin(angle), centre[2] + SPHERE_RADIUS * np.cos(angle)


def _scene_figure(logs: dict[str, Log], scene: str, start: np.ndarray) -> Any:
    """Side view (x-z) of the solid and the tips; the true normal force against time."""
    figure = new_figure(11, 5)
    side, force = figure.subplots(1, 2)
    x, z = _outline(scene, start)
    side.plot(1e3 * x, 1e3 * z, color="saddlebrown", label="the solid's outline (y = 0)")
    first = logs[f"{scene}_{LAWS[0]}"]
    reference = first["ctrl.reference"]
    plot_behind(side, 1e3 * reference[:, 0], 1e3 * reference[:, 2], "reference path P_r")
    desired = SETTINGS.desired_force
    force.axhspan(0.9 * desired, 1.1 * desired, color="0.9", label="R_d +- 10 %")
    for law in LAWS:
        log = logs[f"{scene}_{law}"]
        tip = log["true.tip_position"]
        style = LAW_STYLES[law]
        side.plot(1e3 * tip[:, 0], 1e3 * tip[:, 2], label=f"tip, {LAW_NAMES[law]}", **style)
        force.plot(log.time, true_normal_force(log), **style)
        returns = np.flatnonzero(np.diff(log["ctrl.mode"]) != 0) + 1
        returns = returns[log["ctrl.mode"][returns] == 2.0]  # into RETURN: events 1, 3, 4
        force.plot(
            log.time[returns],
            np.full(len(returns), 1.6 * desired),
            "v",
            color=style["color"],
            label=f"replanner to RETURN, {LAW_NAMES[law]}",
        )
    side.set_aspect("equal", adjustable="datalim")
    side.set_xlabel("x [mm]")
    side.set_ylabel("z [mm]")
    side.set_title("side view: the ball tip's centre and the solid", fontsize=9)
    force.set_xlabel("time [s]")
    force.set_ylabel("true normal force [N]")
    force.set_ylim(0.0, 2.0 * desired)
    force.set_title("the surface's push along its own normal", fontsize=9)
    legend_below(figure, ncols=3)
    figure.suptitle(SCENE_TITLES[scene])
    return figure


def _paths_figure(logs: dict[str, Log], start: np.ndarray) -> Any:
    """Top view (x-y) and side view (x-z) of the reference and each law's tip."""
    figure = new_figure(11, 5)
    top, side = figure.subplots(1, 2)
    centre = start + TABLE_TOP_OFFSET
    angle = np.linspace(0.0, 2.0 * np.pi, 200)
    top.plot(
        1e3 * (centre[0] + TABLE_RADIUS * np.cos(angle)),
        1e3 * (centre[1] + TABLE_RADIUS * np.sin(angle)),
        color="saddlebrown",
        label="table's rim (r = 70 mm)",
    )
    first = logs[LAWS[0]]
    for axis, (i, j) in ((top, (0, 1)), (side, (0, 2))):
        plot_behind(
            axis,
            1e3 * first["ctrl.reference"][:, i],
            1e3 * first["ctrl.reference"][:, j],
            "reference path P_r",
        )
        for law in LAWS:
            tip = logs[law]["true.tip_position"]
            axis.plot(
                1e3 * tip[:, i], 1e3 * tip[:, j], label=f"tip, {LAW_NAMES[law]}", **LAW_STYLES[law]
            )
    top_z = 1e3 * (centre[2] + CONTACT.radius)
    side.axhline(top_z, color="saddlebrown", ls=":", label="ball centre resting on the top")
    side.axvline(
        1e3 * (centre[0] + TABLE_RADIUS), color="saddlebrown", ls="--", label="rim at y = 0"
    )
    top.set_aspect("equal", adjustable="datalim")
    top.set_xlabel("x [mm]")
    top.set_ylabel("y [mm]")
    side.set_xlabel("x [mm]")
    side.set_ylabel("z [mm]")
    top.set_title("top view: the wipe across the table and past its rim")
    side.set_title("side view: down onto the top, along it, down past the edge")
    legend_below(figure, ncols=3)
    figure.suptitle("Wiping a round table top at 10 N and leaving it over the edge: tip paths")
    return figure


def _force_figure(logs: dict[str, Log], cases: Sequence[str], what: str) -> Any:
    """Draw the true normal force and the sensor's R against time, one panel per case."""
    figure = new_figure(10, 2.4 * len(cases) + 1.2)
    axes = np.atleast_1d(figure.subplots(len(cases), 1, sharex=True, sharey=True))
    desired = SETTINGS.desired_force
    for axis, case in zip(axes, cases, strict=True):
        log = logs[case]
        axis.axhspan(0.9 * desired, 1.1 * desired, color="0.9", label="R_d +- 10 %")
        plot_behind(
            axis, log.time, log["true.contact_force"][:, 2], "table's push on the tip, true (z)"
        )
        axis.plot(
            log.time,
            log["ctrl.normal_force"],
            color="C3",
            lw=0.6,
            label="R from the sensor (eq 6-9)",
        )
        start = _start(load_robot("panda"))
        edge = edge_time(log, start)
        if np.isfinite(edge):
            axis.axvline(edge, color="k", ls=":", lw=1.0, label="the path leaves the rim")
        axis.set_ylabel("normal force [N]")
        axis.set_title(_case_title(case), fontsize=9)
    axes[-1].set_xlabel("time [s]")
    legend_below(figure, ncols=4)
    figure.suptitle(f"Normal force against time while wiping, {what}")
    return figure


def _case_title(case: str) -> str:
    if case in LAW_NAMES:
        return f"{LAW_NAMES[case]} on both loops"
    layer = "QP inverse dynamics" if case.endswith("qp") else "analytic torques, clipped"
    return f"PD position, second-order SM force; {layer}"


def _observer_figure(log: Log) -> Any:
    """Draw the momentum observer's |f| against the sensor's |f_c| and the truth."""
    seed = int(log.metadata.get("seed", 0)) if log.metadata else 0
    nominal = load_robot("panda").perturbed(mass_scale=MASS_SCALE, seed=seed)
    observed = np.linalg.norm(observer_series(nominal, log), axis=1)
    figure = new_figure(10, 4.5)
    axis = figure.subplots()
    plot_behind(axis, log.time, np.linalg.norm(log["true.contact_force"], axis=1), "|f|, true")
    axis.plot(
        log.time,
        log["ctrl.force_magnitude"],
        color="C3",
        lw=0.6,
        label="|f_c| from the sensor (eq 6-9)",
    )
    axis.plot(
        log.time,
        observed,
        color="C0",
        lw=0.8,
        label="|f| from the momentum observer, nominal model",
    )
    axis.set_xlabel("time [s]")
    axis.set_ylabel("contact force magnitude [N]")
    axis.set_title("PD run; the observer is shown while the force loop is on")
    legend_below(figure, ncols=3)
    figure.suptitle(
        "Tip force without the sensor: De Luca's momentum observer against the wrist sensor"
    )
    return figure


run = SeededExperiment(NAME, run_seed, CLAIMS, _parameters, _showcase, case_names).run


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: ``interact run spatial_wiping [--quick] [--out DIR]``."""
    return experiment_main(NAME, run, argv, description=__doc__.splitlines()[0])


if __name__ == "__main__":
    raise SystemExit(main())
