"""Transport: the SMART3-S2 carries a grasped object fast, its gripper's slip controller on board.

The arm (seed 004) holds still while its gripper takes the object, then follows an
a-priori cubic path under the hybrid controller in free space, and holds at the end.
The gripper rides on the arm's ``tip`` (:class:`~interact.sim.mounted.MountedPlant`,
coupled both ways); a :class:`~interact.control.composite.CompositeController` runs the
arm's controller (1 kHz) and the end-effector module of ``otoole2010``, ``dubey1999`` or
``birglen2005`` (at its paper's rate) side by side.

Cases, each in two orientations (``hanging``: the slip axis along gravity, the object
below the hand; ``sideways``: the slip axis horizontal, along the path's main
direction, so that only the arm's acceleration drives the slip):
``fixed`` (O'Toole's gripper without slip control: a constant grip
``N = 1.2 m g / mu_d`` of the very object); ``fsmc``, ``pd`` (O'Toole's FSMC with the
disturbance observer, and the PD, seed 000 Table 3, on the rig of sec 3.2 with Fig 10's
``w = 10``, catching the object after its release as in ``otoole2010``); ``dubey``
(Dubey's fuzzy grasp with force relaxation, seed 001 Fig 11, the brass bar of
``dubey1999``); ``birglen`` (the MARS finger with the fuzzy force controller and the
slip reflex, seed 002, holding ``birglen2005``'s 0.5 kg bottle); ``press_hanging`` (the
FSMC case with the path's end 8 mm below a table under the held object: the hybrid
force loop presses it on the table, ``R_d`` = 20 N, while the slip controller runs).

Reported per case: slip (mm, from the release, and during the transport), peak and mean
grip force (N), the grip's least margin over the instantaneous need during the
transport, whether the object was dropped, the peak acceleration of the gripper's base
(10 ms means, m/s^2) and the tracking error; the press also its contact force and slip
over its last 0.5 s.

How each margin is defined, why each choice below, and the findings in full:
docs/experiments/transport.md.

Parameters and sources:
    Path: a cubic through (s; x, y, phi) = (0; 1.00, -0.55, pi), (1/3; 1.08, -0.42, pi),
        (2/3; 1.22, -0.42, pi), (1; 1.30, -0.55, pi) (m, rad; seed 004 eq 10-12): an arch
        up and down with the tool pointing down (our choice).
    Time law: trapezoidal speed, cruise 0.5 m/s, ramps 0.2 s (seed 004 eq 17; our
        choice): peak accelerations of the gripper's base about 3 m/s^2.
    Arm controller: seed 004's hybrid scheme, PD position law and first-order sliding
        mode force law (U_M = 4 m/s^2, boundary layer U_M / 2 beta, our choice), beta =
        40 rad/s, the contact settings of capisani2012 (without its Coulomb error
        feedback), on a nominal arm (link masses and inertias +-10 %, per seed) that
        carries the gripper's known payload; before the path joint PD + gravity on the
        same model holds the start pose. Force sensor: tip model from the nominal
        payload and the nominal object, its bias tared at rest at t = 0 (our choice).
    Mount: the rig's base on the arm's ``tip``, placed so that the object's centre lies
        on the tool axis 0.1 m beyond the tip (our choice).
    O'Toole gripper and object: Table 2-3 as otoole2010, Mobj 0.3 kg, mu_s 0.8, mu_d
        0.6, each drawn per seed within +-10 % (the controllers keep the nominal grasp);
        release at 10 ms; the rig's 60 N m motor, no backlash; a palm the object is
        seated against (our choice, Table 2 has none).
    Dubey rig: dubey1999's brass bar, rig and 100 Hz loop. MARS finger: birglen2005's
        bottle, its closing (0.7 N m for 1 s), its 1 kHz sensors.
    Physics: the arm at the 1 ms fast step, the rigs at their own (50 us, 0.5 ms, 0.5 ms)
        under the base motion of each 1 ms step.
    Bounds: O'Toole's 10 mm specification (sec 3) for its controllers; Dubey's
        "not dropped" (the rig's 20 mm grip length); Birglen & Gosselin give none, so
        O'Toole's 10 mm (our choice). Grip force: within 2x the fixed grip (Dubey:
        1.2 m g / mu with the paper's mu; MARS: the grip its closing reached).
    Timing: the path starts at 0.4 s (O'Toole: the catch is over), 5 s (Dubey: released
        at 2.5 s, its FSR settles in ~2.5 s) or 0.5 s (MARS), lasts 1.13 s, and the run
        ends 0.3 s after it (the press: 1 s after it).
    Seeds: 5 with --quick, 20 without: each draws O'Toole's object (mass, mu_s, mu_d
        within +-10 %), the nominal arm model, and the sensors' noise.

What the simulation shows (seeds 0-4, quick): 16 of 17 claims hold. O'Toole's PD
slips 15.7-19.1 mm with the object hanging, against the 10 mm specification, as in
otoole2010 (most of it the catch, before the arm moves); the FSMC 7.7-8.4 mm. The fixed
grip slips 17-18 mm during the lift; every slip controller holds through the transport.
The press holds the force within 10 % of R_d on 4 of 5 seeds (0.9-12.2 %).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pinocchio as pin
from interact.experiments._plotting import legend_below, new_figure
from interact.experiments.birglen2005 import BOTTLE_RELEASE_S, HOLD_CLOSING
from interact.experiments.birglen2005 import _bottle as birglen_bottle
from interact.experiments.birglen2005 import _close as birglen_close
from interact.experiments.birglen2005 import _fuzzy as birglen_fuzzy
from interact.experiments.birglen2005 import _measured as birglen_measured
from interact.experiments.capisani2012 import SETTINGS as CAPISANI_SETTINGS
from interact.experiments.dubey1999 import PAPER_MU
from interact.experiments.dubey1999 import RELEASE_S as DUBEY_RELEASE_S
from interact.experiments.dubey1999 import _gearhead_friction_nm as gearhead_friction_nm
from interact.experiments.otoole2010 import (
    NOMINAL_OBJECT,
    PD_PROPORTIONAL_GAIN,
    RELEASE_S,
    RIG_FILTER_HZ,
    RIG_PERIOD_S,
    RIG_TORQUE_LIMIT_NM,
    SPEC_SLIP_M,
    GraspedObject,
)

from interact.control.composite import CompositeController, Handover
from interact.control.hybrid import ContactSettings, HybridForceMotionController
from interact.control.joint_pd import JointPDGravity
from interact.control.laws import PD, FirstOrderSlidingMode
from interact.estimation.tip_dynamics import TipDynamics, tip_motion
from interact.experiment import (
    Cases,
    Replay,
    SeedClaim,
    SeededExperiment,
    SeedRun,
    Showcase,
    experiment_main,
)
from interact.gripper.dubey import ForceRelaxation
from interact.gripper.otoole import (
    FuzzySlidingModeController,
    FuzzySlidingSurface,
    SignalConditioning,
    SlipPDController,
)
from interact.log import Log
from interact.loop import run as run_loop
from interact.planning.path import CubicPath
from interact.planning.replanner import Replanner
from interact.planning.time_law import TrapezoidalSpeed
from interact.robot import Robot, load_robot
from interact.sim.arm import FAST_PHYSICS_DT
from interact.sim.contact import PenaltyContact
from interact.sim.dubey_rig import DubeyRig, RigParameters, brass_bar
from interact.sim.gripper_plant import (
    GripperParameters,
    GripperPlant,
    SlipSensors,
    otoole_gripper,
    table2_friction,
)
from interact.sim.mounted import HELD_OBJECT_FRAME, MountedPlant, carrying_robot, placement_for
from interact.sim.obstacles import Environment, Polygon
from interact.sim.rig import RigPlant
from interact.sim.sensors import ForceTorqueSensor
from interact.sim.underactuated_finger import (
    HORIZONTAL_FINGER,
    FingerSensors,
    UnderactuatedFinger,
    mars_skin,
)
from interact.types import Command, Controller, Observation

NAME = "transport"
GRAVITY = 9.81
ARM_PERIOD_S = 1e-3
PATH_POINTS = (
    (0.0, 1.00, -0.55, math.pi),
    (1 / 3, 1.08, -0.42, math.pi),
    (2 / 3, 1.22, -0.42, math.pi),
    (1.0, 1.30, -0.55, math.pi),
)
CRUISE_M_PER_S = 0.5
RAMP_S = 0.2
OTOOLE_PATH_START_S = 0.4  # the catch after the 10 ms release is over by then
DUBEY_PATH_START_S = 5.0  # release at 2.5 s (dubey1999); the FSR settles in ~2.5 s
DUBEY_PERIOD_S = 0.01  # dubey1999's 100 Hz loop
BIRGLEN_PATH_START_S = 0.5  # the finger closed before the run (birglen2005's closing)
SETTLE_S = 0.3
ACCELERATION_WINDOW_S = 0.01
RIG_BOUNDARY_LAYER = 10.0  # Fig 10's w = 10 on the rig (w = 1 chatters there)
PALM_GAP_M = 0.0  # the object is grasped seated against the palm (our choice)
OBJECT_HALF_HEIGHT_M = 0.03  # half the O'Toole object's 60 mm (urdf/otoole_gripper.urdf)
TABLE_PUSH_M = 0.008  # the path's end lies this far below the table (the press)
PRESS_HOLD_S = 1.0  # the press lasts this long after the path's end
PRESS_WINDOW_S = 0.5  # the force and slip are judged over the press's last 0.5 s
SENSOR_TO_TIP_M = 0.1  # l_t of seed 004 (urdf/smart3s2.urdf)
Q_GUESS = np.radians([120.0, -60.0, 120.0])
MASS_SCALE = 0.1
BANDWIDTH = 40.0
FORCE_LAW_AMPLITUDE = 4.0  # U_M of the first-order sliding mode force law (m/s^2, our choice)
OBJECT_BEYOND_TIP_M = 0.1
FIXED_GRIP_MARGIN = 1.2
HOLD_GAINS = ((8000.0, 4000.0, 400.0), (600.0, 200.0, 15.0))  # kp, kd: as hold_and_press
ORIENTATIONS = ("hanging", "sideways")
OTOOLE_CONTROLLERS = ("fixed", "fsmc", "pd")
CONTROLLERS = (*OTOOLE_CONTROLLERS, "dubey", "birglen")
CONTROLLER_NAMES = {
    "fixed": "fixed grip (O'Toole gripper)",
    "fsmc": "O'Toole FSMC",
    "pd": "O'Toole PD",
    "dubey": "Dubey fuzzy + relaxation",
    "birglen": "Birglen fuzzy + reflex",
}
DUBEY_GRIP_LENGTH_M = RigParameters().grip_length_m
BIRGLEN_BOUND_MM = 10.0  # Birglen & Gosselin give no slip bound: O'Toole's, our choice
# Seed 004's R_d = 20 N and thresholds, as capisani2012 (its friction_error_rate left at 0:
# with it, the press's impact bounced the contact off and the return drove the object in).
SETTINGS = replace(CAPISANI_SETTINGS, friction_error_rate=0.0)


def _path() -> CubicPath:
    return CubicPath.through(PATH_POINTS)


def _speed(path: CubicPath) -> TrapezoidalSpeed:
    samples = np.linspace(path.s_start, path.s_end, 401)
    poses = np.array([path.pose(s)[:2] for s in samples])
    length = float(np.sum(np.linalg.norm(np.diff(poses, axis=0), axis=1)))
    return TrapezoidalSpeed(length, CRUISE_M_PER_S, RAMP_S)


def _start(arm: Robot) -> np.ndarray:
    path = _path()
    q0 = arm.solve_task_pose(path.pose(path.s_start), Q_GUESS)
    low, high = arm.position_limits
    for s in np.linspace(path.s_start, path.s_end, 41):
        q = arm.solve_task_pose(path.pose(s), q0)
        if np.any(q < low) or np.any(q > high):
            raise ValueError(f"the path leaves the joint limits at s = {s:.3f}")
    return q0


def _orientation(name: str, family: str) -> np.ndarray:
    """Return the rig base's world rotation: its slip axis down, or along world +x.

    The O'Toole gripper and the Dubey rig slip along their base's -z (upright: down);
    the MARS finger's object slides along the finger's y (down in ``HORIZONTAL_FINGER``).
    """
    if name not in ORIENTATIONS:
        raise ValueError(f"unknown orientation {name!r}; choose from {ORIENTATIONS}")
    if family == "birglen":
        # y down; sideways: y along world +x, the finger's plane vertical
        return HORIZONTAL_FINGER if name == "hanging" else pin.utils.rotate("z", -math.pi / 2)
    # upright; sideways: the base's -z along world +x
    return np.eye(3) if name == "hanging" else pin.utils.rotate("y", -math.pi / 2)


def _placement(arm: Robot, q0: np.ndarray, rig: RigPlant, rotation: np.ndarray) -> pin.SE3:
    """Return the rig's placement: the object's centre on the tool axis, 0.1 m beyond the tip."""
    upright = placement_for(arm, "tip", q0, rotation)
    centre = np.asarray(rig.reference_point)
    # the tool axis is the tip frame's y: the object's centre at (0, d, 0) in the tip frame
    offset = np.array([0.0, OBJECT_BEYOND_TIP_M, 0.0]) - upright.rotation @ centre
    return pin.SE3(upright.rotation, offset)


# ----------------------------------------------------------------- the arm


def _tip_model(
    carrying: Robot, sim_rig: RigPlant, placement: pin.SE3, object_mass: float
) -> tuple[float, float, float]:
    """``(m, I, m l_g)`` of eq 5 for the tool, the gripper's payload and the nominal object.

    From the nominal model: everything beyond the sensor (pin.Inertia, sensor frame),
    plus the object as a point mass at its centre; ``I`` about the sensor's z axis
    through its origin, ``l_g`` along the tool axis (the sensor's y).
    """
    model = carrying.model
    sensor = model.frames[model.getFrameId("sensor")]
    tip = model.frames[model.getFrameId("tip")]
    total = pin.Inertia.Zero()
    for frame in model.frames:
        if frame.parentJoint == sensor.parentJoint and frame.inertia.mass > 0.0:
            placement_in_sensor = sensor.placement.inverse() * frame.placement
            beyond = placement_in_sensor.translation[1] > -1e-9
            if beyond and frame.name not in ("link3", "sensor_mount"):
                total += placement_in_sensor.act(frame.inertia)
    centre = (sensor.placement.inverse() * tip.placement * placement).act(
        np.asarray(sim_rig.reference_point)
    )
    total += pin.Inertia(object_mass, centre, np.zeros((3, 3)))
    lever = np.asarray(total.lever)
    inertia = float(total.inertia[2, 2]) + total.mass * float(lever[0] ** 2 + lever[1] ** 2)
    return float(total.mass), inertia, float(total.mass * lever[1])


def _tared_tip(
    nominal: Robot, q0: np.ndarray, wrench: np.ndarray, parameters: tuple[float, float, float]
) -> TipDynamics:
    """Return the tip model with the sensor's bias tared from one reading at rest."""
    unbiased = TipDynamics(np.array([0.0, 0.0, 0.0, *parameters]), np.zeros(3), 1.0)
    zero = np.zeros(nominal.nv)
    rest = unbiased.predict(tip_motion(nominal, q0, zero, zero))
    bias = np.asarray(wrench, dtype=float) - rest
    return TipDynamics(np.concatenate([bias, parameters]), np.zeros(3), 1.0)


def _table() -> Environment:
    """Return the table under the path's end: it stops the object ``TABLE_PUSH_M`` short.

    A 0.2 m wide box whose top lies where the held object's lower end would be
    ``TABLE_PUSH_M`` below it at the path's end; the path's start and arch pass clear.
    """
    _, x_end, y_end, _ = PATH_POINTS[-1]
    top = y_end - OBJECT_BEYOND_TIP_M - OBJECT_HALF_HEIGHT_M + TABLE_PUSH_M
    return Environment((Polygon.box([x_end + 0.05, top - 0.05], 0.2, 0.1),))


def _arm_controller(
    nominal: Robot, tip: TipDynamics, q0: np.ndarray, path_start: float, settings: ContactSettings
) -> Controller:
    path = _path()
    hybrid = HybridForceMotionController(
        nominal,
        tip,
        Replanner(path, _speed(path), ARM_PERIOD_S),
        PD.critically_damped(BANDWIDTH),
        FirstOrderSlidingMode(
            BANDWIDTH, FORCE_LAW_AMPLITUDE, FORCE_LAW_AMPLITUDE / (2 * BANDWIDTH), size=1
        ),
        settings,
        period=ARM_PERIOD_S,
    )
    kp, kd = HOLD_GAINS
    hold = JointPDGravity(nominal, kp=np.array(kp), kd=np.array(kd), reference=q0)
    return Handover(hold, hybrid, path_start)


# ------------------------------------------------------------- the gripper


class FixedGrip:
    """A constant motor torque: the grip a gripper without slip control keeps (N m)."""

    def __init__(self, torque_nm: float):
        self.torque_nm = float(torque_nm)

    def reset(self, observation: Observation) -> None:
        """Nothing to reset."""

    def step(self, t: float, observation: Observation) -> Command:
        """Return the constant torque."""
        return Command(np.array([self.torque_nm]))


def fixed_grip_force(grasped: GraspedObject) -> float:
    """Return the fixed grip's normal force (N): ``margin m g / mu_d`` of the object.

    The fixed grip knows the object it holds exactly (the drawn one, not the nominal):
    the best a grip without slip control can do; it holds the object at rest.
    """
    return FIXED_GRIP_MARGIN * grasped.mass_kg * GRAVITY / grasped.mu_d


@dataclass(frozen=True)
class Draws:
    """What a seed draws: O'Toole's object; the seed of the nominal arm and the noises."""

    grasped: GraspedObject
    seed: int


@dataclass
class EndEffector:
    """One end effector of the experiment: the rig, its module and how to read it.

    Attributes:
        rig: The rig (built, possibly already closed on the object).
        module: The paper's controller, unchanged.
        period: The module's control period (s).
        arm_physics_dt: The arm's physics step (s) under this rig.
        path_start: When the arm starts the path (s): the grasp has settled.
        grip: The truth signal of the finger's normal force (N).
        margin: ``log -> grip margin over the need`` per sample.
        fixed_grip: The fixed grip the module's mean force is held to (N): the static
            minimum times :data:`FIXED_GRIP_MARGIN`; 0 for the grip reached before the path.
        spec_mm: The slip bound (mm): the paper's specification, or ours (Birglen's).
        family: ``"otoole"``, ``"dubey"`` or ``"birglen"``.
    """

    rig: RigPlant
    module: Controller
    period: float
    arm_physics_dt: float
    path_start: float
    grip: str
    margin: Callable[[Log], np.ndarray]
    fixed_grip: float
    spec_mm: float
    family: str


def _otoole(controller: str, draws: Draws) -> EndEffector:
    """O'Toole's gripper as on the rig of sec 3.2 (1 kHz, quantised sensors, filters)."""
    grasped = draws.grasped
    robot = otoole_gripper(object_mass=grasped.mass_kg)
    friction = table2_friction(grasped.mu_s, grasped.mu_d)
    rig = {
        "palm_gap_m": PALM_GAP_M,
        "release_time_s": RELEASE_S,
        "backlash_rad": 0.0,
        "torque_limit_nm": RIG_TORQUE_LIMIT_NM,
    }
    sensors = SlipSensors(
        period_s=RIG_PERIOD_S, angle_resolution_rad=3.14e-7, slip_resolution_m=4e-5, rates=False
    )
    conditioning = SignalConditioning(cutoff_hz=RIG_FILTER_HZ, sample_period_s=RIG_PERIOD_S)
    module: Controller
    if controller == "fixed":
        force = fixed_grip_force(grasped)
        parameters = GripperParameters(initial_contact_force_n=force, **rig)
        module = FixedGrip(parameters.transmission_m * force)  # eq 1 at rest: tau = n K dl
    else:
        parameters = GripperParameters(**rig)
        if controller == "pd":
            module = SlipPDController(PD_PROPORTIONAL_GAIN, conditioning=conditioning)
        else:
            module = FuzzySlidingModeController(
                surface=FuzzySlidingSurface(),
                boundary_layer=RIG_BOUNDARY_LAYER,
                conditioning=conditioning,
            )

    def margin(log: Log) -> np.ndarray:
        # Only a drive out of the hand needs friction (the palm takes the other way), and
        # under Table 2's LuGre a load above mu_d N creeps: the need is drive+ / mu_d.
        need = np.maximum(log["true.gripper.slip_drive_force"], 0.0) / grasped.mu_d
        return log["true.gripper.normal_force"] / np.maximum(need, 1e-9)

    return EndEffector(
        GripperPlant(robot, friction, parameters, sensors),
        module,
        RIG_PERIOD_S,
        FAST_PHYSICS_DT,
        OTOOLE_PATH_START_S,
        "true.gripper.normal_force",
        margin,
        fixed_grip_force(grasped),
        1e3 * SPEC_SLIP_M,
        "otoole",
    )


def _dubey(draws: Draws) -> EndEffector:
    grasped = brass_bar()
    rig = DubeyRig(
        grasped=grasped,
        parameters=RigParameters(release_time_s=DUBEY_RELEASE_S),
        rng=np.random.default_rng([draws.seed, 1999]),
    )
    module = ForceRelaxation(drive_friction_nm=gearhead_friction_nm())

    def margin(log: Log) -> np.ndarray:
        need = np.abs(log["true.gripper.gravity_load"])
        return log["true.gripper.holding_capacity"] / np.maximum(need, 1e-9)

    return EndEffector(
        rig,
        module,
        DUBEY_PERIOD_S,
        FAST_PHYSICS_DT,
        DUBEY_PATH_START_S,
        "true.gripper.finger_force",
        margin,
        FIXED_GRIP_MARGIN * rig.object_mass * GRAVITY / PAPER_MU,
        1e3 * RigParameters().grip_length_m,
        "dubey",
    )


def _birglen(draws: Draws, rotation: np.ndarray) -> EndEffector:
    robot = load_robot("mars_finger")
    bottle = birglen_bottle(BOTTLE_RELEASE_S)
    sensors = FingerSensors(mars_skin(robot), seed=draws.seed)
    rig = UnderactuatedFinger(robot, bottle, sensors=sensors, base_rotation=rotation)
    # Close on the bottle before the run, as birglen2005 does (a constant torque, open
    # loop), the arm still; then hold the force the closing reached.
    birglen_close(rig, HOLD_CLOSING)
    module = birglen_fuzzy(rig, birglen_measured(rig), HOLD_CLOSING[0])
    mu_s = bottle.friction.mu_s

    def margin(log: Log) -> np.ndarray:
        load = log["true.gripper.grasp_force"] + log["true.gripper.holder_force"]
        need = np.abs(log["true.gripper.axial_load"]) / mu_s
        return load / np.maximum(need, 1e-9)

    return EndEffector(
        rig,
        module,
        sensors.period_s,
        FAST_PHYSICS_DT,
        BIRGLEN_PATH_START_S,
        "true.gripper.grasp_force",
        margin,
        0.0,
        BIRGLEN_BOUND_MM,
        "birglen",
    )


def end_effector(controller: str, orientation: str, draws: Draws) -> EndEffector:
    """Build the rig and the module of ``controller`` (see :data:`CONTROLLERS`)."""
    if controller in OTOOLE_CONTROLLERS:
        return _otoole(controller, draws)
    if controller == "press":
        return _otoole("fsmc", draws)
    if controller == "dubey":
        return _dubey(draws)
    if controller == "birglen":
        return _birglen(draws, _orientation(orientation, "birglen"))
    raise ValueError(f"unknown controller {controller!r}; choose from {CONTROLLERS}")


# ------------------------------------------------------------------ a case


def simulate(
    controller: str, orientation: str, draws: Draws, progress: bool = False
) -> tuple[Log, EndEffector]:
    """Run one case through :func:`interact.run`; the mounted plant's log and its end effector."""
    effector = end_effector(controller, orientation, draws)
    rig = effector.rig
    arm = load_robot("smart3s2")
    q0 = _start(arm)
    placement = _placement(arm, q0, rig, _orientation(orientation, effector.family))
    sensor = ForceTorqueSensor(rng=np.random.default_rng(draws.seed))
    press = controller == "press"
    contact: dict[str, Any] = {}
    settings = SETTINGS
    if press:  # the held object's lower end touches, a disk about its centre
        contact = {
            "environment": _table(),
            "contact_frame": HELD_OBJECT_FRAME,
            "contact": PenaltyContact(wheel_radius=OBJECT_HALF_HEIGHT_M),
        }
        reach = SENSOR_TO_TIP_M + OBJECT_BEYOND_TIP_M + OBJECT_HALF_HEIGHT_M
        settings = replace(SETTINGS, tip_length=reach)
    plant = MountedPlant(
        arm,
        rig,
        "tip",
        placement,
        q0=q0,
        physics_dt=effector.arm_physics_dt,
        force_sensor=sensor,
        **contact,
    )
    nominal = carrying_robot(
        arm.perturbed(mass_scale=MASS_SCALE, seed=draws.seed), rig, "tip", placement
    )
    parameters = _tip_model(nominal, rig, placement, rig.held_object().mass)
    tip = _tared_tip(nominal, q0, plant.observe()["arm.wrench"], parameters)
    composite = CompositeController(
        _arm_controller(nominal, tip, q0, effector.path_start, settings),
        effector.module,
        ARM_PERIOD_S,
        effector.period,
    )
    metadata = {
        "controller": controller,
        "orientation": orientation,
        "seed": draws.seed,
        "path_start_s": effector.path_start,
        "grip_signal": effector.grip,
    }
    length = effector.path_start + _speed(_path()).duration + (PRESS_HOLD_S if press else SETTLE_S)
    log = run_loop(plant, composite, length, composite.period, progress=progress, metadata=metadata)
    return log, effector


def _smoothed_acceleration(log: Log) -> np.ndarray:
    """Return ``|a|`` of the gripper's base (m/s^2), averaged over 10 ms (the arm's path).

    The physics step's acceleration also carries the encoder-quantised feedback's torque
    steps; a 10 ms mean keeps what the path does to the grasp.
    """
    acceleration = log["true.mount.acceleration"]
    window = max(1, int(round(ACCELERATION_WINDOW_S / float(np.median(np.diff(log.time))))))
    kernel = np.ones(window) / window
    mean = np.column_stack([np.convolve(acceleration[:, k], kernel, mode="same") for k in range(3)])
    return np.linalg.norm(mean, axis=1)


def case_metrics(log: Log, effector: EndEffector) -> dict[str, float]:
    """Return the numbers each case reports (module docstring)."""
    t = log.time
    moving = t >= effector.path_start
    slip = log["true.gripper.slip"]
    grip = log[effector.grip]
    margin = effector.margin(log)
    acceleration = _smoothed_acceleration(log)
    pose = log["ctrl.arm.pose"]  # the controller's own (encoder) pose of its tip frame
    reference = log["ctrl.arm.reference"]
    on_path = moving & (t < t[-1] - SETTLE_S)
    tracking = np.linalg.norm((pose - reference)[on_path, :2], axis=1)
    start = slip[moving][0]
    dropped = bool(np.any(log["true.object.held"] < 0.5))
    if "true.gripper.dropped" in log:
        dropped = dropped or bool(np.any(log["true.gripper.dropped"] > 0.5))
    return {
        "slip_mm": 1e3 * float(np.max(np.abs(slip[t >= RELEASE_S]))),
        "transport_slip_mm": 1e3 * float(np.max(np.abs(slip[moving] - start))),
        "peak_grip_n": float(np.max(grip)),
        "mean_grip_n": float(np.mean(grip[moving])),
        "grip_before_path_n": float(grip[moving][0]),
        "least_margin": float(np.min(margin[moving])),
        "dropped": float(dropped),
        "peak_acceleration_m_per_s2": float(np.max(acceleration)),
        "tracking_error_mm": 1e3 * float(np.max(tracking)),
        "fixed_grip_n": effector.fixed_grip
        if effector.fixed_grip > 0.0
        else float(grip[moving][0]),
    }


def press_metrics(log: Log) -> dict[str, float]:
    """Return the press's numbers: contact force against ``R_d`` and slip, its last 0.5 s."""
    t = log.time
    window = t >= t[-1] - PRESS_WINDOW_S
    normal = np.linalg.norm(log["true.arm.contact_force"][window], axis=1)
    desired = SETTINGS.desired_force
    slip = log["true.gripper.slip"]
    touched = np.flatnonzero(log["true.arm.in_contact"] > 0.5)
    before = slip[touched[0]] if touched.size else slip[-1]
    return {
        "press_force_mean_n": float(np.mean(normal)),
        "press_force_error_pct": 100.0 * float(np.max(np.abs(normal - desired))) / desired,
        "press_slip_mm": 1e3 * float(np.max(np.abs(slip[window] - before))),
        "hybrid_fraction": float(np.mean(log["ctrl.arm.hybrid"][window] > 0.5)),
        "touched_s": float(t[touched[0]]) if touched.size else math.nan,
    }


def _draws(seed: int) -> Draws:
    rng = np.random.default_rng([seed, 2010])
    return Draws(NOMINAL_OBJECT.drawn(rng), seed)


def run_seed(seed: int, *, quick: bool, keep_logs: bool, progress: bool) -> SeedRun:
    """Run every case on the objects and the arm model drawn for ``seed``."""
    draws = _draws(seed)
    cases: dict[str, dict[str, float]] = {}
    logs: dict[str, Log] = {}
    for orientation in ORIENTATIONS:
        for controller in CONTROLLERS:
            name = f"{controller}_{orientation}"
            log, effector = simulate(controller, orientation, draws, progress)
            cases[name] = case_metrics(log, effector)
            if keep_logs:
                logs[name] = log
    log, effector = simulate("press", "hanging", draws, progress)
    cases["press_hanging"] = case_metrics(log, effector) | press_metrics(log)
    if keep_logs:
        logs["press_hanging"] = log
    return SeedRun(cases, logs)


# ------------------------------------------------------------------ claims


def _slip_or_drop(case: dict[str, float], metric: str = "transport_slip_mm") -> float:
    return math.inf if case["dropped"] else case[metric]


def _slip_claims(
    controller: str, label: str, bound: float, metric: str, reason: str = ""
) -> list[SeedClaim]:
    def slip(orientation: str) -> Callable[[Cases], float]:
        return lambda c: _slip_or_drop(c[f"{controller}_{orientation}"], metric)

    return [
        SeedClaim.at_most(
            f"{label} keeps the slip below {bound:g} mm, object {orientation} (mm)",
            slip(orientation),
            bound,
            reason=reason,
        )
        for orientation in ORIENTATIONS
    ]


def _grip_claim(controller: str, label: str, reference: str) -> SeedClaim:
    return SeedClaim.at_most(
        f"{label}'s mean grip force during the transport stays within 2x {reference} "
        "(worst orientation, ratio)",
        lambda c: max(
            c[f"{controller}_{o}"]["mean_grip_n"] / c[f"{controller}_{o}"]["fixed_grip_n"]
            for o in ORIENTATIONS
        ),
        2.0,
    )


CLAIMS = [
    SeedClaim.at_least(
        "the arm's path accelerates the gripper by a few m/s^2 (least peak over the cases, m/s^2)",
        lambda c: min(case["peak_acceleration_m_per_s2"] for case in c.values()),
        2.5,
    ),
    SeedClaim.at_least(
        "a fixed grip at the static minimum (1.2 m g / mu_d) slips or drops under the arm's "
        "acceleration (hanging object: slip during the transport, mm)",
        lambda c: _slip_or_drop(c["fixed_hanging"]),
        1.0,
    ),
    *_slip_claims("fsmc", "O'Toole's FSMC", 1e3 * SPEC_SLIP_M, "slip_mm"),
    *_slip_claims(
        "pd",
        "O'Toole's PD",
        1e3 * SPEC_SLIP_M,
        "slip_mm",
        reason="as in otoole2010: the catch after the release needs that much finger travel",
    ),
    _grip_claim("fsmc", "the FSMC", "the fixed grip"),
    _grip_claim("pd", "the PD", "the fixed grip"),
    SeedClaim.at_most(
        "the FSMC slips less than the PD (hanging object: FSMC / PD slip)",
        lambda c: c["fsmc_hanging"]["slip_mm"] / c["pd_hanging"]["slip_mm"],
        1.0,
    ),
    *_slip_claims(
        "dubey", "Dubey's fuzzy grasp with relaxation", 1e3 * DUBEY_GRIP_LENGTH_M, "slip_mm"
    ),
    _grip_claim("dubey", "Dubey's grasp", "the fixed grip (1.2 m g / mu, the paper's mu)"),
    *_slip_claims(
        "birglen", "Birglen's finger with its reflex", BIRGLEN_BOUND_MM, "transport_slip_mm"
    ),
    _grip_claim("birglen", "the Birglen finger", "its closing grasp (a fixed-torque grip)"),
    SeedClaim.at_most(
        "pressing the held object on the table under hybrid control, the contact force stays "
        "within +-10 % of R_d = 20 N (its last 0.5 s, largest deviation, %)",
        lambda c: c["press_hanging"]["press_force_error_pct"],
        10.0,
        reason="once the press stands still the arm's joints stick: the force stays where "
        "the impact left it",
    ),
    SeedClaim.at_most(
        "while the force loop presses, the FSMC keeps the object within O'Toole's 10 mm "
        "(slip since the touch, mm)",
        lambda c: c["press_hanging"]["press_slip_mm"],
        1e3 * SPEC_SLIP_M,
    ),
]


# ------------------------------------------------------------ figures, replay


def _parameters(quick: bool) -> dict[str, Any]:
    """Return the run's parameters (the module docstring gives their sources)."""
    return {
        "path_points": PATH_POINTS,
        "cruise_m_per_s": CRUISE_M_PER_S,
        "ramp_s": RAMP_S,
        "path_start_s": {
            "otoole": OTOOLE_PATH_START_S,
            "dubey": DUBEY_PATH_START_S,
            "birglen": BIRGLEN_PATH_START_S,
        },
        "settle_s": SETTLE_S,
        "otoole_release_s": RELEASE_S,
        "arm_period_s": ARM_PERIOD_S,
        "module_period_s": {"otoole": RIG_PERIOD_S, "dubey": DUBEY_PERIOD_S, "birglen": 1e-3},
        "arm_physics_dt_s": {
            "otoole": FAST_PHYSICS_DT,
            "dubey": FAST_PHYSICS_DT,
            "birglen": FAST_PHYSICS_DT,
        },
        "mass_scale": MASS_SCALE,
        "bandwidth_rad_per_s": BANDWIDTH,
        "object_beyond_tip_m": OBJECT_BEYOND_TIP_M,
        "fixed_grip_margin": FIXED_GRIP_MARGIN,
        "fixed_grip_force_n": fixed_grip_force(NOMINAL_OBJECT),
        "birglen_slip_bound_mm": BIRGLEN_BOUND_MM,
        "orientations": ORIENTATIONS,
        "controllers": CONTROLLERS,
    }


def _showcase(shown: SeedRun, quick: bool) -> Showcase:
    return Showcase(_figures(shown.logs), _replay(shown.logs["fsmc_hanging"]))


def _replay(log: Log) -> Replay:
    from interact.viz import Attachment

    return Replay(
        load_robot("smart3s2"),
        log,
        q_signal="true.arm.q",
        force_signals=("true.arm.contact_point", "true.arm.contact_force"),
        attachments=(Attachment.mounted(otoole_gripper()),),
    )


def _figures(logs: dict[str, Log]) -> dict[str, Any]:
    return {
        f"transport_{orientation}": _transport_figure(logs, orientation)
        for orientation in ORIENTATIONS
    }


LINE_STYLES = {"fixed": "-", "fsmc": "-", "pd": "--", "dubey": "-", "birglen": "-."}
"""Dashes as well as colours, so that runs that lie on one another both show."""


def _transport_figure(logs: dict[str, Log], orientation: str) -> Any:
    """Return the arm's acceleration, each grip force and each slip against path time."""
    figure = new_figure(8.5, 10)
    acceleration_axis, grip_axis, slip_axis = figure.subplots(3, 1, sharex=True)
    slips = []
    for controller in CONTROLLERS:
        log = logs[f"{controller}_{orientation}"]
        t = log.time - float(log.metadata["path_start_s"])
        shown = t >= -0.3
        style = {"label": CONTROLLER_NAMES[controller], "lw": 0.9, "ls": LINE_STYLES[controller]}
        acceleration_axis.plot(t[shown], _smoothed_acceleration(log)[shown], **style)
        grip_axis.plot(t[shown], log[log.metadata["grip_signal"]][shown], **style)
        slip = 1e3 * (log["true.gripper.slip"] - log["true.gripper.slip"][t >= 0.0][0])
        (line,) = slip_axis.plot(t[shown], slip[shown], **style)
        slips.append((t[shown], slip[shown], {**style, "color": line.get_color()}))
    _zoom_on_small_slips(slip_axis, slips)
    for axis in (acceleration_axis, grip_axis, slip_axis):
        axis.axvline(0.0, color="0.4", ls=":", lw=1.0, label="the path starts")
    acceleration_axis.set_ylabel("|a| [m/s^2]")
    acceleration_axis.set_title(
        "gripper base acceleration, 10 ms mean: the same arm path in every run (curves coincide)"
    )
    grip_axis.set_ylabel("grip force [N]")
    grip_axis.set_title(
        "grip force: normal force (O'Toole), pad force (Dubey), grasp force (Birglen)"
    )
    slip_axis.set_ylabel("slip [mm]")
    slip_axis.set_title("object slip from the path's start (true)")
    slip_axis.set_xlabel("time from the path's start [s]")
    legend_below(figure, ncols=3, axes=[grip_axis])
    figure.suptitle(f"Transport, object {orientation}: five grippers carried along one fast path")
    return figure


def _zoom_on_small_slips(axis: Any, slips: list[tuple[np.ndarray, np.ndarray, dict]]) -> None:
    """Zoom, in an inset, on the runs whose slip stays under 5 % of the largest one's."""
    largest = max(float(np.max(np.abs(slip))) for _, slip, _ in slips)
    small = [run for run in slips if float(np.max(np.abs(run[1]))) < 0.05 * largest]
    if not small:
        return
    inset = axis.inset_axes((0.13, 0.38, 0.42, 0.5), zorder=5)
    for t, slip, style in small:
        inset.plot(t, slip, **style)
    inset.set_title("zoom on the runs that hardly slip", fontsize=8)
    inset.set_xlabel("time [s]", fontsize=7)
    inset.set_ylabel("slip [mm]", fontsize=7)
    inset.tick_params(labelsize=7)


def case_names(quick: bool) -> list[str]:
    """Return the cases each seed reports: every module on both paths, then the press."""
    return [f"{c}_{o}" for o in ORIENTATIONS for c in CONTROLLERS] + ["press_hanging"]


run = SeededExperiment(NAME, run_seed, CLAIMS, _parameters, _showcase, case_names).run


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: ``interact run transport [--quick] [--out DIR]``."""
    return experiment_main(NAME, run, argv, description=__doc__.splitlines()[0])


if __name__ == "__main__":
    raise SystemExit(main())
