"""Faults: every built-in controller under every sensor fault, through the safety layer.

Each controller of the library runs on its own plant with one fault class of
:data:`~interact.sim.faults.FAULT_KINDS` (:class:`~interact.sim.faults.FaultyPlant`) on
the signal it lives on, at three severities, and always through a
:class:`~interact.control.safety.SafetyLayer` (non-finite commands replaced by the last
safe one, the plant's torque limits, a torque-rate limit, a watchdog on the primary
signal with a fallback controller, controller exceptions caught into safe mode). The
same controller's fault-free run (through the same layer) is the baseline.

Controllers (channels faulted): ``hybrid_pd``, ``hybrid_fosm``, ``hybrid_sosm``, seed
004's hybrid scheme with the three laws (capisani2012) sliding on the planar block
(trajectory 1) at R_d = 20 N (``wrench``; ``encoders``: ``q`` and ``dq`` together);
``otoole_fsmc``, ``otoole_pd`` on the rig of sec 3.2, catching the released object
(``slip``); ``dubey_fuzzy`` holding the brass bar through a 0.3 N pull (``pes``,
``fsr``); ``birglen_reflex`` holding the bottle through the arm's upward jerk
(``taxels``); ``borghesan_dahl``, ``borghesan_observer`` in free space (``load_cell``,
``position``). Each pair (controller, channel, fault kind, severity) is one case
``CONTROLLER.CHANNEL.KIND.SEVERITY``; ``CONTROLLER.fault_free`` is the baseline. Each
case reports the commands that reached the plant non-finite or beyond a limit, the
layer's interventions, the task ``metric`` and its ``degradation_rel`` (faulty minus
fault-free, over the task's tolerance; the heat map).

The per-case metrics in full, why each choice below, the fixes this experiment led to
and the findings in full: docs/experiments/faults.md.

Claims (each on every seed; the value is the worst count over all pairs of the seed):
no non-finite command reaches a plant; no torque or rate-limit violation at a plant;
every run completes; and the fault-free runs never hit the rate limit.

What the simulation shows (full run, seeds 0-19; the quick run's seeds 0-4 agree): the
four claims hold on every seed: over 450 pairs x 20 seeds no non-finite command and no
command beyond a limit reached a plant, and every run completed; no controller ever
returned a non-finite torque itself. Degradation (median over the seeds, in task
tolerances, quick run): 10 of the 150 light pairs exceed one tolerance, 32 moderate and
66 severe ones; a frozen driver (``stuck``) is invisible to the watchdog by design.

Parameters and sources:
    Task metrics and tolerances (``degradation_rel`` = degradation / tolerance):
        arm: RMS of |true contact force| - R_d over the window (N; 0 N while contact is
        lost counts as 20 N of error); tolerance 2 N (the +-10 % band of R_d).
        O'Toole, Dubey, Birglen: slip over the window (mm, true); tolerance 10 mm
        (O'Toole's specification, sec 3; transport uses it for the others too).
        haptic rig: RMS of the true wire tension about the 0.4 N pretension (N);
        tolerance 0.1 N (the seed's figure for the direction bias it set out to remove).
    Arm (capisani2012's setup unless said): control 1 ms at the fast physics step
        ``FAST_PHYSICS_DT`` = 1 ms; sensor bias and noise as capisani2012; nominal model
        with masses and inertias +-10 % and friction at 90 % (per seed). Our choices,
        to keep the runs short: the tip model is the plant's nominal tool
        (``capisani2012.TRUE_TIP``), and the laws' bounds are fixed at the medians of
        capisani2012's full run (seeds 0-19): eta_joint = (0.21, 0.56, 3.43) rad/s^2,
        eta_normal = 1.37 m/s^2; the breakaway accelerations come from the seed's
        nominal model as there.
        Warm-up: the scheme runs fault-free from the path's start (contact at 2.1 s)
        to 2.6 s; every run then continues from a copy of that state for the window
        (0.3 s), in sliding contact along the block's top.
    O'Toole: otoole2010's rig case (``rig_w10``; the PD with the same rig), the
        object drawn per seed as there (mass, mu_s, mu_d within +-10 %); the window is
        the first 0.3 s from the start (release at 10 ms, the catch over by 0.3 s).
    Dubey: dubey1999's brass bar and rig, released at 2.5 s; warm-up to 4.5 s, window
        4.5-5.0 s with a 0.3 N pull at 4.6-4.9 s (0.1 s edges; our choice, dubey1999's
        relaxation pull); 100 Hz control.
    Birglen: birglen2005's bottle, closed at 0.7 N m for 1 s (released at 0.85 s), then
        fuzzy force control with the reflex at the closing force, fault-free to 1.3 s;
        window 1.3-1.6 s with birglen2005's jerk (4 m/s^2, 30 ms cosine ramps) from
        1.35 s (0.05 s into the window; it runs past the window's end).
    Haptic rig: borghesan's free space (K = 8, load cell, cogging phase, nominal mass
        and strokes drawn per seed as there); warm-up 0.2 s, window 0.2-0.5 s.
    Safety layer: torque limits = the plant's (arm: the URDF's 600, 300, 60 N m;
        O'Toole rig 60 N m; Dubey 0.256 N m; MARS 2.5 N m; haptic 15 N). Rate limit =
        the torque limit per ``RATE_PERIODS`` = 2 control periods (our choice: 2 ms for
        the 1 kHz loops, 20 ms for Dubey's 100 Hz loop). Watchdog (stale after 5
        sample periods): arm ``wrench`` 10 ms and ``q`` 5 ms, O'Toole
        ``slip`` 5 ms, Dubey ``pes_samples`` 50 ms, MARS ``fsr_voltage`` 5 ms, haptic
        ``load_cell`` 5 ms. Fallback: the arm holds the pose where safe mode began
        (joint PD + gravity on the nominal model, hold_and_press's gains); the grippers
        and the haptic rig hold the last safe command (keep the grip).
        ``catch_errors`` on: a controller that raises goes to safe mode.
    Severities (our choices; ``S`` the channel's working size, ``T`` its sample
        period, ``W`` the window): light, what a healthy installation shows now and
        then; moderate, a failing cable or driver; severe, a broken sensor:
        nan, inf: rate 0.01 / 0.05 / 0.2 of the fresh samples;
        dropout: rate 0.01 / 0.03 / 0.1, losing 2 / 5 / 20 samples;
        spike: rate 0.01 / 0.05 / 0.2, size 0.5 S / 2 S / 5 S;
        bias_drift: 0.1 S / 0.5 S / 2 S by the window's end (size S b / W per second);
        stuck: rate 0.01 / 0.03 / 0.1, frozen 5 T / 20 T / 100 T (reported fresh);
        delay: 1 T / 4 T / 16 T; jitter: up to 1 T / 4 T / 16 T late;
        quantisation: step 0.05 S / 0.2 S / 1 S;
        direction_jump: rate 0.01 / 0.05 / 0.2, turning by 0.2 / 1.0 / 3.0 rad (on a
            one-component signal: the first component of the turned ``[x, 0]``,
            ``x cos(size)``).
        ``S``: wrench 20 N (R_d; the same number in N m on the torque channel), encoders
        0.01 rad and rad/s, slip 5 mm, PES 0.2 N (its slip signal's amplitude), FSR
        1.5 N (the holding force), taxels 0.5 V, load cell 0.4 N, position 1 mm. ``T``:
        wrench 2 ms, encoders, slip, taxels, load cell and position 1 ms, PES and FSR
        10 ms.
    Seeds (5 with --quick, 20 without): each draws every plant's and controller's own
        randomness as in its paper's experiment (the arm's nominal model and sensor
        noise; O'Toole's object; Dubey's PES and FSR noise; MARS's FSR devices and
        noise; the haptic rig's nominal mass, strokes, load-cell noise and cogging
        phase) and, for each pair, the fault generator's seed
        ``SeedSequence([seed, controller, channel, kind, severity])``. --quick runs
        every pair on fewer seeds; nothing else is shortened.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from interact.experiments import borghesan, capisani2012, otoole2010
from interact.experiments._plotting import legend_right, new_figure
from interact.experiments.birglen2005 import (
    BOTTLE,
    BOTTLE_MASS_KG,
    BOTTLE_RELEASE_S,
    BOTTLE_TAPER_RAD,
    HOLD_CLOSING,
    PULSE_LENGTH_S,
    PULSE_M_S2,
    PULSE_RAMP_S,
)
from interact.experiments.dubey1999 import CONTROL_PERIOD_S as DUBEY_PERIOD_S
from interact.experiments.dubey1999 import RELEASE_S as DUBEY_RELEASE_S

from interact.control.hybrid import HybridForceMotionController
from interact.control.joint_pd import JointPDGravity
from interact.control.safety import SafetyLayer
from interact.estimation.tip_dynamics import TipDynamics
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
from interact.fuzzy import FuzzySystem
from interact.gripper.birglen import (
    FuzzyForceController,
    GraspForceEstimator,
    SlipDetector,
    SlipReflexController,
    TactileCalibration,
)
from interact.gripper.dubey import FuzzyGraspController
from interact.gripper.friction_compensation import ConstantTension
from interact.log import Log, rms
from interact.loop import run as run_loop
from interact.planning.path import CubicPath
from interact.planning.replanner import Replanner
from interact.planning.time_law import TrapezoidalSpeed
from interact.robot import Robot, load_robot
from interact.sim.arm import FAST_PHYSICS_DT, Simulator
from interact.sim.dubey_rig import DubeyRig, Perturbation, RigParameters, brass_bar
from interact.sim.faults import FAULT_KINDS, Fault, FaultyPlant
from interact.sim.haptic import Cogging, HandTrajectory, HapticRig, LoadCell, SimulatedHand
from interact.sim.obstacles import Environment
from interact.sim.sensors import ForceTorqueSensor
from interact.sim.underactuated_finger import (
    HORIZONTAL_FINGER,
    FingerSensors,
    GraspedObject,
    UnderactuatedFinger,
    mars_skin,
)
from interact.types import Command, Controller, Observation

NAME = "faults"
SEVERITIES = ("light", "moderate", "severe")
FAULT_FREE = "fault_free"
RATE_PERIODS = 2.0  # the rate limit: the full torque range in two control periods
STALE_SAMPLES = 5  # the watchdog's stale time, in sample periods of the watched signal
SHOWN = "hybrid_sosm"  # the controller of the time-series figure and the replay

# The arm (capisani2012's setup): trajectory 1 over the planar block.
ARM_PERIOD_S = capisani2012.PERIOD
ARM_TRAJECTORY = "traj1"
ARM_OBSTACLE = "planar"
ARM_WARM_S = 2.6  # contact at 2.1 s; 0.5 s later the arm slides along the block's top
ARM_WINDOW_S = 0.3
ARM_FORCE_TOLERANCE_N = 0.1 * capisani2012.SETTINGS.desired_force
# capisani2012's measured bounds, medians over its full run (seeds 0-19), kept fixed.
ETA_JOINT = (0.21, 0.56, 3.43)
ETA_NORMAL = 1.37
HOLD_GAINS = ((8000.0, 4000.0, 400.0), (600.0, 200.0, 15.0))  # hold_and_press's kp, kd
ARM_LAWS = {"hybrid_pd": "pd", "hybrid_fosm": "fosm", "hybrid_sosm": "sosm"}

OTOOLE_WINDOW_S = 0.3
SLIP_TOLERANCE_MM = 1e3 * otoole2010.SPEC_SLIP_M
OTOOLE_CASES = {
    "otoole_fsmc": otoole2010.CASES["rig_w10"],
    "otoole_pd": otoole2010.Case("pd", backlash_rad=0.0, rig=True),
}

DUBEY_WARM_S = 4.5
DUBEY_WINDOW_S = 0.5
DUBEY_PULL = Perturbation(4.6, 0.3, 0.3)

BIRGLEN_FORCE_START_S = HOLD_CLOSING[1]
BIRGLEN_WARM_S = 0.3  # fault-free force control before the window (fills the histories)
BIRGLEN_WINDOW_S = 0.3
BIRGLEN_PULSE_DELAY_S = 0.05  # the jerk starts this long into the window

HAPTIC_WARM_S = 0.2
HAPTIC_WINDOW_S = 0.3
HAPTIC_TOLERANCE_N = 0.1
HAPTIC_SCHEMES = {"borghesan_dahl": "dahl", "borghesan_observer": "momentum_observer"}


# ----------------------------------------------------------------- channels


@dataclass(frozen=True)
class Channel:
    """A faulted channel: its signals in the observation, working size and sample period.

    Attributes:
        name: The channel's name in the case names (``"wrench"``, ``"encoders"``...).
        signals: The observation's signals one fault of the channel hits (each its own).
        scale: ``S``, the signal's working size (its units).
        period: ``T``, its sample period (s).
    """

    name: str
    signals: tuple[str, ...]
    scale: float
    period: float


@dataclass(frozen=True)
class ControllerSpec:
    """One controller of the experiment: its plant's family, channels and task metric.

    Attributes:
        name: The controller's name in the case names.
        family: ``"arm"``, ``"otoole"``, ``"dubey"``, ``"birglen"`` or ``"haptic"``.
        label: How figures name it.
        channels: The channels faulted, one row of the heat map each.
        metric: The task metric's name and unit, for the figures.
        tolerance: The metric's tolerance (its units): ``degradation_rel``'s unit.
    """

    name: str
    family: str
    label: str
    channels: tuple[Channel, ...]
    metric: str
    tolerance: float


WRENCH = Channel("wrench", ("wrench",), capisani2012.SETTINGS.desired_force, 2e-3)
ENCODERS = Channel("encoders", ("q", "dq"), 0.01, 1e-3)
SLIP = Channel("slip", ("slip",), 5e-3, otoole2010.RIG_PERIOD_S)
PES = Channel("pes", ("pes_samples",), 0.2, DUBEY_PERIOD_S)
FSR = Channel("fsr", ("fsr_force",), 1.5, DUBEY_PERIOD_S)
TAXELS = Channel("taxels", ("fsr_voltage",), 0.5, 1e-3)
LOAD_CELL = Channel("load_cell", ("load_cell",), borghesan.PRETENSION, 1e-3)
POSITION = Channel("position", ("position",), 1e-3, 1e-3)

ARM_METRIC = "RMS contact-force error [N]"
SLIP_METRIC = "slip [mm]"
CONTROLLERS: tuple[ControllerSpec, ...] = (
    *(
        ControllerSpec(
            name,
            "arm",
            f"hybrid, {capisani2012.LAW_NAMES[law]}",
            (WRENCH, ENCODERS),
            ARM_METRIC,
            ARM_FORCE_TOLERANCE_N,
        )
        for name, law in ARM_LAWS.items()
    ),
    ControllerSpec(
        "otoole_fsmc", "otoole", "O'Toole FSMC", (SLIP,), SLIP_METRIC, SLIP_TOLERANCE_MM
    ),
    ControllerSpec("otoole_pd", "otoole", "O'Toole PD", (SLIP,), SLIP_METRIC, SLIP_TOLERANCE_MM),
    ControllerSpec(
        "dubey_fuzzy", "dubey", "Dubey fuzzy", (PES, FSR), SLIP_METRIC, SLIP_TOLERANCE_MM
    ),
    ControllerSpec(
        "birglen_reflex",
        "birglen",
        "Birglen fuzzy + reflex",
        (TAXELS,),
        SLIP_METRIC,
        SLIP_TOLERANCE_MM,
    ),
    ControllerSpec(
        "borghesan_dahl",
        "haptic",
        "Borghesan Dahl",
        (LOAD_CELL, POSITION),
        "RMS tension error [N]",
        HAPTIC_TOLERANCE_N,
    ),
    ControllerSpec(
        "borghesan_observer",
        "haptic",
        "Borghesan mom. observer",
        (LOAD_CELL, POSITION),
        "RMS tension error [N]",
        HAPTIC_TOLERANCE_N,
    ),
)
SPECS = {spec.name: spec for spec in CONTROLLERS}


@dataclass(frozen=True)
class Severity:
    """One severity of one fault kind, in the channel's units (``S``, ``T``, ``W``).

    Attributes:
        rate: The probability that a fresh sample is hit (unused by some kinds).
        size: The size as a multiple of the unit ``per``.
        per: ``"S"`` (the channel's working size), ``"T"`` (its sample period),
            ``"samples"``, ``"rad"``, ``"S/W"`` (working size per window) or ``""``.
    """

    rate: float
    size: float
    per: str


# Module docstring: why these numbers.
SEVERITY_TABLE: dict[str, tuple[Severity, Severity, Severity]] = {
    "nan": (Severity(0.01, 0.0, ""), Severity(0.05, 0.0, ""), Severity(0.2, 0.0, "")),
    "inf": (Severity(0.01, 0.0, ""), Severity(0.05, 0.0, ""), Severity(0.2, 0.0, "")),
    "dropout": (
        Severity(0.01, 2.0, "samples"),
        Severity(0.03, 5.0, "samples"),
        Severity(0.1, 20.0, "samples"),
    ),
    "spike": (Severity(0.01, 0.5, "S"), Severity(0.05, 2.0, "S"), Severity(0.2, 5.0, "S")),
    "bias_drift": (Severity(1.0, 0.1, "S/W"), Severity(1.0, 0.5, "S/W"), Severity(1.0, 2.0, "S/W")),
    "stuck": (Severity(0.01, 5.0, "T"), Severity(0.03, 20.0, "T"), Severity(0.1, 100.0, "T")),
    "delay": (Severity(1.0, 1.0, "T"), Severity(1.0, 4.0, "T"), Severity(1.0, 16.0, "T")),
    "jitter": (Severity(1.0, 1.0, "T"), Severity(1.0, 4.0, "T"), Severity(1.0, 16.0, "T")),
    "quantisation": (
        Severity(1.0, 0.05, "S"),
        Severity(1.0, 0.2, "S"),
        Severity(1.0, 1.0, "S"),
    ),
    "direction_jump": (
        Severity(0.01, 0.2, "rad"),
        Severity(0.05, 1.0, "rad"),
        Severity(0.2, 3.0, "rad"),
    ),
}


def fault_size(kind: str, severity: str, channel: Channel, window: float) -> tuple[float, float]:
    """Return ``(rate, size)`` of ``kind`` at ``severity`` on ``channel`` (its units)."""
    entry = SEVERITY_TABLE[kind][SEVERITIES.index(severity)]
    unit = {
        "S": channel.scale,
        "T": channel.period,
        "S/W": channel.scale / window,
        "samples": 1.0,
        "rad": 1.0,
        "": 1.0,
    }[entry.per]
    return entry.rate, entry.size * unit


def faults_of(kind: str, severity: str, channel: Channel, window: float, start: float) -> list:
    """Return the faults of one pair: one per signal of ``channel``, from ``start`` on."""
    rate, size = fault_size(kind, severity, channel, window)
    return [Fault(kind, name, rate, size, start) for name in channel.signals]  # type: ignore[arg-type]


def case_name(controller: str, channel: str, kind: str, severity: str) -> str:
    """Return the case of one pair: ``CONTROLLER.CHANNEL.KIND.SEVERITY``."""
    return f"{controller}.{channel}.{kind}.{severity}"


def pairs() -> list[tuple[str, str, str, str]]:
    """Return every pair (controller, channel, kind, severity) the experiment runs."""
    return [
        (spec.name, channel.name, kind, severity)
        for spec in CONTROLLERS
        for channel in spec.channels
        for kind in FAULT_KINDS
        for severity in SEVERITIES
    ]


def _fault_seed(seed: int, controller: str, channel: str, kind: str, severity: str) -> int:
    spec = SPECS[controller]
    indices = [
        seed,
        CONTROLLERS.index(spec),
        [c.name for c in spec.channels].index(channel),
        FAULT_KINDS.index(kind),
        SEVERITIES.index(severity),
    ]
    return int(np.random.SeedSequence(indices).generate_state(1)[0])


# ----------------------------------------------------------------- wrappers


class Snapshot:
    """Deep copies of one object graph that keep its array views and share its constants.

    ``copy.deepcopy`` turns a NumPy view into an array of its own: a copied
    :class:`~interact.sim.arm.Simulator` would then integrate its compiled kernel's
    packed state while its ``q``, ``contact``... stay the copies of views taken at the
    start (a frozen arm). Here every view is rebuilt on the copy of its base, with the
    same offset and strides, before the deep copy runs. The fuzzy systems
    (:class:`~interact.fuzzy.FuzzySystem`, immutable, whose ``mappingproxy`` cannot be
    deep-copied) are shared by the copies.

    Args:
        value: The object graph (walked once, here).
    """

    def __init__(self, value: Any):
        self.value = value
        self.shared: dict[int, Any] = {}
        self.views: list[tuple[np.ndarray, np.ndarray]] = []
        seen: set[int] = set()
        stack = [value]
        while stack:
            item = stack.pop()
            if id(item) in seen or isinstance(item, (str, bytes, int, float, type)):
                continue
            seen.add(id(item))
            if isinstance(item, np.ndarray):
                root = item
                while isinstance(root.base, np.ndarray):
                    root = root.base
                if root is not item and root.flags.c_contiguous and item.dtype != object:
                    self.views.append((item, root))
            elif isinstance(item, FuzzySystem):
                self.shared[id(item)] = item
            elif isinstance(item, dict):
                stack.extend(item.values())
            elif isinstance(item, (list, tuple, set, frozenset)):
                stack.extend(item)
            else:
                stack.extend(getattr(item, "__dict__", {}).values())
                for slot in getattr(type(item), "__slots__", ()):
                    if hasattr(item, slot):
                        stack.append(getattr(item, slot))

    def copy(self) -> Any:
        """Return a deep copy of the value, views kept as views of the copied bases."""
        memo: dict[int, Any] = dict(self.shared)
        for view, root in self.views:
            base = memo.get(id(root))
            if base is None:
                base = memo[id(root)] = root.copy()
            offset = view.__array_interface__["data"][0] - root.__array_interface__["data"][0]
            memo[id(view)] = np.ndarray(
                view.shape, view.dtype, buffer=base, offset=offset, strides=view.strides
            )
        return copy.deepcopy(self.value, memo)


class _Passthrough:
    """A plant wrapper: everything not overridden is the wrapped plant's."""

    def __init__(self, plant: Any):
        self.plant = plant

    def __getattr__(self, name: str) -> Any:
        return getattr(self.plant, name)

    @property
    def time(self) -> float:
        return self.plant.time

    def observe(self) -> Observation:
        return self.plant.observe()

    def apply(self, command: Command) -> None:
        self.plant.apply(command)

    def advance(self, duration: float) -> None:
        self.plant.advance(duration)

    def truth(self) -> Any:
        return self.plant.truth()


class _PlantGuard(_Passthrough):
    """Counts what reaches the plant: non-finite commands, torque and rate violations.

    The first command is not held to the rate limit (the layer has no last command yet).
    """

    def __init__(self, plant: Any, limits: np.ndarray, rate_limits: np.ndarray):
        super().__init__(plant)
        self.limits = [float(v) * (1.0 + 1e-9) for v in limits]
        self.rate_limits = [float(v) for v in rate_limits]
        self.non_finite = 0
        self.torque_violations = 0
        self.rate_violations = 0
        self.peak_rate_fraction = 0.0
        self._last: list[float] | None = None
        self._last_time = 0.0

    def apply(self, command: Command) -> None:
        values = np.asarray(command.effort, dtype=float).reshape(-1).tolist()
        if not all(map(math.isfinite, values)):
            self.non_finite += 1
        else:
            self.torque_violations += sum(
                abs(v) > limit for v, limit in zip(values, self.limits, strict=False)
            )
            t = self.plant.time
            if self._last is not None and t > self._last_time:
                dt = t - self._last_time
                for v, last, rate in zip(values, self._last, self.rate_limits, strict=False):
                    fraction = abs(v - last) / (rate * dt)
                    self.rate_violations += fraction > 1.0 + 1e-6
                    self.peak_rate_fraction = max(self.peak_rate_fraction, fraction)
            self._last, self._last_time = values, t
        self.plant.apply(command)


class _Lifted(_Passthrough):
    """Reads the one-component signals ``names`` as ``[x, 0]`` (for a 1-D direction jump)."""

    def __init__(self, plant: Any, names: Sequence[str]):
        super().__init__(plant)
        self.names = tuple(names)
        self.shapes: dict[str, tuple[int, ...]] = {}

    def observe(self) -> Observation:
        observation = self.plant.observe()
        signals = dict(observation.signals)
        for name in self.names:
            value = np.asarray(signals[name], dtype=float)
            self.shapes[name] = value.shape
            signals[name] = np.array([float(value.reshape(-1)[0]), 0.0])
        return Observation(observation.time, signals, observation.fresh)


class _Lowered(_Passthrough):
    """Reads back the first component of the signals a :class:`_Lifted` lifted."""

    def __init__(self, plant: Any, lifted: _Lifted):
        super().__init__(plant)
        self.lifted = lifted

    def observe(self) -> Observation:
        observation = self.plant.observe()
        signals = dict(observation.signals)
        for name in self.lifted.names:
            first = float(np.asarray(signals[name]).reshape(-1)[0])
            signals[name] = np.full(self.lifted.shapes[name], first)
        return Observation(observation.time, signals, observation.fresh)


def _faulty(
    plant: Any, faults: list[Fault], seed: int, sizes: dict[str, int]
) -> tuple[Any, FaultyPlant]:
    """Return the plant the loop drives and its :class:`FaultyPlant`.

    ``sizes``: the number of components of each observed signal (a direction jump on a
    one-component signal goes through :class:`_Lifted` and :class:`_Lowered`).
    """
    scalar = [f.signal for f in faults if f.kind == "direction_jump" and sizes[f.signal] < 2]
    if not scalar:
        faulty = FaultyPlant(plant, faults, seed)
        return faulty, faulty
    lifted = _Lifted(plant, scalar)
    faulty = FaultyPlant(lifted, faults, seed)
    return _Lowered(faulty, lifted), faulty


class _Bare:
    """The controller inside the layer, counted: its non-finite torques and exceptions.

    ``resumed``: the controller has already run (the warm-up); the loop's first reset is
    skipped so that it continues from where it was. Later resets pass through; the
    watchdog's hand-back calls :meth:`resume`, which the controller's own ``resume``
    serves where it has one (the hybrid scheme keeps its place on the path), else its
    ``reset``.
    """

    def __init__(self, controller: Controller, resumed: bool):
        self.controller = controller
        self._skip = resumed
        self._first = True
        self.non_finite = 0
        self.errors = 0
        self.restarts = 0

    def reset(self, observation: Observation) -> None:
        if self._first:
            self._first = False
            if self._skip:
                return
        else:
            self.restarts += 1
        self.controller.reset(observation)

    def resume(self, observation: Observation) -> None:
        self.restarts += 1
        resume = getattr(self.controller, "resume", None)
        (resume if callable(resume) else self.controller.reset)(observation)

    def step(self, t: float, observation: Observation) -> Command:
        try:
            command = self.controller.step(t, observation)
        except Exception:
            self.errors += 1
            raise
        try:
            values = np.asarray(command.effort, dtype=float).reshape(-1).tolist()
            finite = all(map(math.isfinite, values))
        except (TypeError, ValueError):
            finite = False
        self.non_finite += int(not finite)
        return command


class _HoldPose:
    """The arm's fallback: joint PD + gravity holding the pose where safe mode began."""

    def __init__(self, robot: Robot, period: float):
        kp, kd = HOLD_GAINS
        self.period = period
        self._held: np.ndarray | None = None
        self._last = -math.inf
        self._pd = JointPDGravity(robot, kp=np.array(kp), kd=np.array(kd), reference=self._hold)

    def _hold(self, t: float) -> np.ndarray:
        return self._held if self._held is not None else np.full(3, np.nan)

    def reset(self, observation: Observation) -> None:
        self._pd.reset(observation)
        self._held, self._last = None, -math.inf

    def step(self, t: float, observation: Observation) -> Command:
        q = np.asarray(observation["q"], dtype=float)
        new = t - self._last > 1.5 * self.period  # the layer called again after a pause
        if (new or self._held is None) and np.all(np.isfinite(q)):
            self._held = q.copy()
        self._last = t
        return self._pd.step(t, observation)


# ----------------------------------------------------------------- the plants


@dataclass
class WarmStart:
    """A controller on its plant, ready for the window (warmed up when ``resumed``).

    Every run of the controller starts from a copy of this state.

    Attributes:
        plant: The plant at the window's start.
        controller: The bare controller (run during the warm-up when ``resumed``).
        period: The control period (s).
        window: The window's length (s).
        limits: The plant's torque limits (its units).
        watch: The watchdog: signal -> stale time (s).
        fallback: Builds the layer's fallback controller (None: hold the last command).
        resumed: Whether the controller has run already (skip the loop's reset).
        metrics: ``log -> task metrics``; ``"metric"`` is the one degraded.
        extras: What the metrics or the figures need besides the log.
        snapshot: Copies of ``(plant, controller)`` at the window's start.
        sizes: The number of components of each observed signal.
    """

    plant: Any
    controller: Controller
    period: float
    window: float
    limits: np.ndarray
    watch: dict[str, float]
    fallback: Callable[[], Controller | None]
    resumed: bool
    metrics: Callable[[Log], dict[str, float]]
    extras: dict[str, Any] = field(default_factory=dict)
    snapshot: Snapshot | None = None
    sizes: dict[str, int] = field(default_factory=dict)

    @property
    def start(self) -> float:
        """The window's start (plant time, s)."""
        return float(self.plant.time)

    def copy(self) -> tuple[Any, Controller]:
        """Return a copy of ``(plant, controller)`` at the window's start."""
        if self.snapshot is None:
            self.snapshot = Snapshot((self.plant, self.controller))
        return self.snapshot.copy()

    @property
    def rate_limits(self) -> np.ndarray:
        """The layer's rate limits: the torque limits per :data:`RATE_PERIODS` periods."""
        return self.limits / (RATE_PERIODS * self.period)


def _stale(signal: str, period: float) -> dict[str, float]:
    return {signal: STALE_SAMPLES * period}


def _arm(law: str, seed: int) -> WarmStart:
    plant_robot = load_robot("smart3s2")
    nominal = plant_robot.perturbed(
        mass_scale=capisani2012.MASS_SCALE, friction_scale=capisani2012.FRICTION_SCALE, seed=seed
    )
    path = CubicPath.through(capisani2012.TRAJECTORIES[ARM_TRAJECTORY])
    speed = TrapezoidalSpeed(path.length(), capisani2012.CRUISE, capisani2012.RAMP)
    q0 = plant_robot.solve_task_pose(path.pose(path.s_start), capisani2012.Q_GUESS)
    tip = TipDynamics(capisani2012.TRUE_TIP.copy(), np.zeros(3), 1.0)
    breakaway = nominal.coulomb_friction / np.diag(nominal.mass_matrix(q0))
    tuning = capisani2012.Tuning(np.array(ETA_JOINT), ETA_NORMAL, breakaway)
    environment = Environment((capisani2012.OBSTACLES[ARM_OBSTACLE],))
    sensor = ForceTorqueSensor(bias=capisani2012.TRUE_TIP[:3], rng=np.random.default_rng(seed))
    sim = Simulator(
        plant_robot, environment, q0=q0, force_sensor=sensor, physics_dt=FAST_PHYSICS_DT
    )
    position_law, force_law = tuning.laws(law)
    controller = HybridForceMotionController(
        nominal,
        tip,
        Replanner(path, speed, ARM_PERIOD_S),
        position_law,
        force_law,
        capisani2012.SETTINGS,
        period=ARM_PERIOD_S,
    )
    run_loop(sim, controller, ARM_WARM_S, ARM_PERIOD_S, record_truth=False)
    watch = {**_stale("wrench", WRENCH.period), **_stale("q", ENCODERS.period)}
    return WarmStart(
        sim,
        controller,
        ARM_PERIOD_S,
        ARM_WINDOW_S,
        np.asarray(sim.torque_limits, dtype=float),
        watch,
        lambda: _HoldPose(nominal, ARM_PERIOD_S),
        True,
        _arm_metrics,
    )


def _arm_metrics(log: Log) -> dict[str, float]:
    force = np.linalg.norm(log["true.contact_force"], axis=1)
    return {
        "metric": float(rms(force - capisani2012.SETTINGS.desired_force, None)),
        "contact_lost_fraction": float(np.mean(log["true.in_contact"] < 0.5)),
    }


def _otoole(name: str, seed: int) -> WarmStart:
    grasped = otoole2010.NOMINAL_OBJECT.drawn(np.random.default_rng(seed))
    plant, controller, period = otoole2010.build(replace(OTOOLE_CASES[name], grasped=grasped))
    return WarmStart(
        plant,
        controller,
        period,
        OTOOLE_WINDOW_S,
        np.array([plant.torque_limit]),
        _stale("slip", SLIP.period),
        lambda: None,
        False,
        _slip_metrics,
    )


def _slip_metrics(log: Log) -> dict[str, float]:
    slip = log["true.slip"]
    return {"metric": 1e3 * float(slip[-1] - slip[0])}


def _dubey(seed: int) -> WarmStart:
    rig = DubeyRig(
        grasped=brass_bar(),
        parameters=RigParameters(release_time_s=DUBEY_RELEASE_S),
        perturbations=(DUBEY_PULL,),
        rng=np.random.default_rng(seed),
    )
    controller = FuzzyGraspController()
    run_loop(rig, controller, DUBEY_WARM_S, DUBEY_PERIOD_S, record_truth=False)
    return WarmStart(
        rig,
        controller,
        DUBEY_PERIOD_S,
        DUBEY_WINDOW_S,
        np.array([rig.torque_limit]),
        _stale("pes_samples", PES.period),
        lambda: None,
        True,
        _slip_metrics,
    )


def _birglen_pulse(start: float) -> Callable[[float], tuple[float, float, float]]:
    """Return birglen2005's upward jerk of the hand from ``start`` (world +z, m/s^2)."""

    def smooth(t: float, begin: float) -> float:
        s = min(max((t - begin) / PULSE_RAMP_S, 0.0), 1.0)
        return 0.5 - 0.5 * math.cos(math.pi * s)

    def acceleration(t: float) -> tuple[float, float, float]:
        rise = smooth(t, start)
        fall = smooth(t, start + PULSE_LENGTH_S - PULSE_RAMP_S)
        return (0.0, 0.0, PULSE_M_S2 * (rise - fall))

    return acceleration


def _birglen(seed: int) -> WarmStart:
    robot = load_robot("mars_finger")
    bottle = GraspedObject(
        BOTTLE, mass_kg=BOTTLE_MASS_KG, taper_rad=BOTTLE_TAPER_RAD, release_time_s=BOTTLE_RELEASE_S
    )
    sensors = FingerSensors(mars_skin(robot, power_grasp=True), seed=seed)
    window_start = BIRGLEN_FORCE_START_S + BIRGLEN_WARM_S
    pulse_start = window_start + BIRGLEN_PULSE_DELAY_S
    plant = UnderactuatedFinger(
        robot,
        bottle,
        sensors=sensors,
        base_rotation=HORIZONTAL_FINGER,
        base_acceleration=_birglen_pulse(pulse_start),
    )
    torque, closing = HOLD_CLOSING  # close open-loop, as birglen2005 does
    plant.apply(Command(np.array([torque])))
    plant.advance(closing)
    estimator = GraspForceEstimator(TactileCalibration(sensors.skin), sensors.period_s)
    hold = estimator.reset(plant.observe()).measured
    force = FuzzyForceController(
        hold,
        GraspForceEstimator(TactileCalibration(sensors.skin), sensors.period_s),
        initial_torque_nm=torque,
    )
    controller = SlipReflexController(force, SlipDetector(sensors.period_s))
    run_loop(plant, controller, BIRGLEN_WARM_S, sensors.period_s, record_truth=False)
    return WarmStart(
        plant,
        controller,
        sensors.period_s,
        BIRGLEN_WINDOW_S,
        np.array([plant.torque_limit]),
        _stale("fsr_voltage", TAXELS.period),
        lambda: None,
        True,
        _slip_metrics,
        {"pulse_start_s": pulse_start},
    )


def _haptic(scheme: str, seed: int) -> WarmStart:
    plant_robot = load_robot("linmot_haptic")
    nominal = plant_robot.perturbed(mass_scale=borghesan.MASS_SCALE, seed=seed)
    strokes = HandTrajectory.back_and_forth(
        borghesan.FREE_LOW,
        borghesan.FREE_HIGH,
        borghesan.PEAK_SPEED,
        HAPTIC_WARM_S + HAPTIC_WINDOW_S,
        np.random.default_rng(seed),
    )
    rig = HapticRig(
        plant_robot,
        SimulatedHand(strokes),
        cogging=Cogging(phase=borghesan.cogging_phase(seed)),
        initial_tension=borghesan.PRETENSION,
        load_cell=LoadCell(rng=np.random.default_rng(seed)),
    )
    reference = ConstantTension(borghesan.PRETENSION)
    controller = borghesan.SCHEMES[scheme](nominal, reference, borghesan.GAIN)
    run_loop(rig, controller, HAPTIC_WARM_S, LOAD_CELL.period, record_truth=False)
    return WarmStart(
        rig,
        controller,
        LOAD_CELL.period,
        HAPTIC_WINDOW_S,
        np.array([rig.force_limit]),
        _stale("load_cell", LOAD_CELL.period),
        lambda: None,
        True,
        _haptic_metrics,
    )


def _haptic_metrics(log: Log) -> dict[str, float]:
    return {"metric": float(rms(log["true.tension"] - borghesan.PRETENSION, None))}


def warm_start(controller: str, seed: int) -> WarmStart:
    """Build ``controller`` on its plant for ``seed`` and warm it up (module docstring)."""
    family = SPECS[controller].family
    if family == "arm":
        warm = _arm(ARM_LAWS[controller], seed)
    elif family == "otoole":
        warm = _otoole(controller, seed)
    elif family == "dubey":
        warm = _dubey(seed)
    elif family == "birglen":
        warm = _birglen(seed)
    else:
        warm = _haptic(HAPTIC_SCHEMES[controller], seed)
    warm.snapshot = Snapshot((warm.plant, warm.controller))
    # The signals' sizes, read from a copy (an observation clears the plant's "fresh").
    signals = warm.copy()[0].observe().signals
    warm.sizes = {name: int(np.size(value)) for name, value in signals.items()}
    return warm


# ----------------------------------------------------------------- one run


def run_pair(warm: WarmStart, faults: list[Fault], fault_seed: int) -> tuple[dict[str, float], Log]:
    """Run the window from a copy of ``warm`` with ``faults``, through the safety layer.

    Returns the case metrics (the task metric without its degradation) and the log
    (an empty log when the run raised: ``completed`` is then 0).
    """
    plant, controller = warm.copy()
    guard = _PlantGuard(plant, warm.limits, warm.rate_limits)
    observed, faulty = _faulty(guard, faults, fault_seed, warm.sizes)
    bare = _Bare(controller, warm.resumed)
    safety = SafetyLayer(
        bare,
        warm.limits,
        warm.rate_limits,
        stale_after=warm.watch,
        fallback=warm.fallback(),
        catch_errors=True,
    )
    completed = 1.0
    try:
        log = run_loop(observed, safety, warm.window, warm.period)
    except Exception:  # a run that raises is what the "completes" claim counts
        completed, log = 0.0, Log()
    metrics: dict[str, float] = {
        "completed": completed,
        "controller_non_finite": float(bare.non_finite),
        "controller_errors": float(bare.errors),
        "plant_non_finite": float(guard.non_finite),
        "torque_violations": float(guard.torque_violations),
        "rate_violations": float(guard.rate_violations),
        "limit_violations": float(guard.torque_violations + guard.rate_violations),
        "peak_rate_fraction": guard.peak_rate_fraction,
        "restarts": float(bare.restarts),
        "fault_hits": float(sum(faulty.hits)),
        "interventions": float(safety.interventions),
    }
    if completed and len(log):
        metrics.update(
            {
                "replaced": float(np.nansum(log["ctrl.safety.replaced"])),
                "safe_mode_periods": float(np.nansum(log["ctrl.safety.mode"])),
                "rate_limited": float(np.nansum(log["ctrl.safety.rate_limited"])),
                "clipped": float(np.nansum(log["ctrl.safety.clipped"])),
                **warm.metrics(log),
            }
        )
    else:
        metrics.update(
            dict.fromkeys(
                ("replaced", "safe_mode_periods", "rate_limited", "clipped", "metric"), math.nan
            )
        )
    return metrics, log


def _tip_deviation_mm(log: Log, baseline: Log) -> float:
    """RMS distance (mm) of the true tip path from the fault-free run's, sample by sample."""
    if not len(log):
        return math.nan
    a, b = log["true.tip_pose"][:, :2], baseline["true.tip_pose"][:, :2]
    n = min(len(a), len(b))
    return 1e3 * float(rms(np.linalg.norm(a[:n] - b[:n], axis=1), None))


def _degraded(
    metrics: dict[str, float], baseline: dict[str, float], spec: ControllerSpec
) -> dict[str, float]:
    degradation = metrics["metric"] - baseline["metric"]
    return {**metrics, "degradation": degradation, "degradation_rel": degradation / spec.tolerance}


def run_controller(
    spec: ControllerSpec, seed: int, keep: bool = False, progress: bool = False
) -> tuple[Cases, dict[str, Log]]:
    """Run one controller's baseline and every pair of it on ``seed``.

    Returns its cases and, when ``keep``, the logs of every case.
    """
    warm = warm_start(spec.name, seed)
    cases: Cases = {}
    logs: dict[str, Log] = {}
    base, base_log = run_pair(
        warm, [], _fault_seed(seed, spec.name, spec.channels[0].name, "nan", "light")
    )
    base_case = f"{spec.name}.{FAULT_FREE}"
    if spec.family == "arm":
        base["tip_deviation_mm"] = _tip_deviation_mm(base_log, base_log)
    cases[base_case] = _degraded(base, base, spec)
    if keep:
        logs[base_case] = base_log
    for channel in spec.channels:
        if progress:
            print(f"{NAME}: seed {seed}, {spec.name} / {channel.name}", flush=True)
        for kind in FAULT_KINDS:
            for severity in SEVERITIES:
                faults = faults_of(kind, severity, channel, warm.window, warm.start)
                fault_seed = _fault_seed(seed, spec.name, channel.name, kind, severity)
                metrics, log = run_pair(warm, faults, fault_seed)
                if spec.family == "arm":
                    metrics["tip_deviation_mm"] = _tip_deviation_mm(log, base_log)
                name = case_name(spec.name, channel.name, kind, severity)
                cases[name] = _degraded(metrics, base, spec)
                if keep:
                    logs[name] = log
    return cases, logs


# ----------------------------------------------------------------- the experiment


def run_seed(seed: int, *, quick: bool, keep_logs: bool, progress: bool) -> SeedRun:
    """Run every controller's baseline and pairs on ``seed`` (``quick``: same runs).

    With ``keep_logs`` the logs of :data:`SHOWN`'s baseline and of its worst faulty run
    (the largest ``degradation_rel`` among the runs that completed) are kept.
    """
    cases: Cases = {}
    logs: dict[str, Log] = {}
    extras: dict[str, Any] = {}
    for spec in CONTROLLERS:
        keep = keep_logs and spec.name == SHOWN
        controller_cases, controller_logs = run_controller(spec, seed, keep, progress)
        cases.update(controller_cases)
        if keep:
            worst = worst_case(controller_cases, spec.name)
            base = f"{spec.name}.{FAULT_FREE}"
            logs = {base: controller_logs[base], worst: controller_logs[worst]}
            extras["worst"] = worst
    return SeedRun(cases, logs, extras)


def worst_case(cases: Cases, controller: str) -> str:
    """Return the faulty case of ``controller`` with the largest finite degradation."""
    candidates = [
        (metrics["degradation_rel"], name)
        for name, metrics in cases.items()
        if name.startswith(f"{controller}.")
        and not name.endswith(FAULT_FREE)
        and math.isfinite(metrics["degradation_rel"])
    ]
    return max(candidates)[1]


def _worst(metric: str, baseline_only: bool = False) -> Callable[[Cases], float]:
    """Return ``cases -> the largest value of metric over the pairs`` (NaN counts as worst)."""

    def value(cases: Cases) -> float:
        chosen = [
            m[metric]
            for name, m in cases.items()
            if not baseline_only or name.endswith(f".{FAULT_FREE}")
        ]
        return math.inf if any(math.isnan(v) for v in chosen) else max(chosen)

    return value


def _not_completed(cases: Cases) -> float:
    return max(1.0 - m["completed"] for m in cases.values())


CLAIMS = [
    SeedClaim.at_most(
        "the safety layer lets no NaN or infinite command reach a plant (worst count over "
        "all pairs)",
        _worst("plant_non_finite"),
        0.0,
        on=EVERY_SEED,
    ),
    SeedClaim.at_most(
        "no command beyond the plant's torque limits or the rate limit reaches a plant "
        "(worst count of violating components over all pairs)",
        _worst("limit_violations"),
        0.0,
        on=EVERY_SEED,
    ),
    SeedClaim.at_most(
        "every run completes, no exception (worst over all pairs: 1 if a run raised)",
        _not_completed,
        0.0,
        on=EVERY_SEED,
    ),
    SeedClaim.at_most(
        "the fault-free runs never hit the rate limit (worst count of rate-limited "
        "components over the baselines)",
        _worst("rate_limited", baseline_only=True),
        0.0,
        on=EVERY_SEED,
    ),
]
"""The experiment's claims, each a function of one seed's case metrics."""


def _parameters(quick: bool) -> dict[str, Any]:
    """Return the run's parameters (``quick`` runs the same pairs on fewer seeds)."""
    return {
        "quick": quick,
        "fault_kinds": list(FAULT_KINDS),
        "severities": {
            kind: {
                name: {"rate": s.rate, "size": s.size, "unit": s.per}
                for name, s in zip(SEVERITIES, table, strict=True)
            }
            for kind, table in SEVERITY_TABLE.items()
        },
        "controllers": {
            spec.name: {
                "label": spec.label,
                "metric": spec.metric,
                "tolerance": spec.tolerance,
                "channels": {
                    c.name: {"signals": list(c.signals), "scale": c.scale, "period_s": c.period}
                    for c in spec.channels
                },
            }
            for spec in CONTROLLERS
        },
        "rate_limit_periods": RATE_PERIODS,
        "stale_samples": STALE_SAMPLES,
        "windows_s": {
            "arm": ARM_WINDOW_S,
            "otoole": OTOOLE_WINDOW_S,
            "dubey": DUBEY_WINDOW_S,
            "birglen": BIRGLEN_WINDOW_S,
            "haptic": HAPTIC_WINDOW_S,
        },
        "arm_eta_joint": list(ETA_JOINT),
        "arm_eta_normal": ETA_NORMAL,
        "arm_warm_up_s": ARM_WARM_S,
        "pairs": len(pairs()),
    }


def _showcase(shown: SeedRun, quick: bool) -> Showcase:
    worst = shown.extras["worst"]
    base = f"{SHOWN}.{FAULT_FREE}"
    figures = {
        "heat_map": _heat_map(shown.cases),
        "worst_run": _time_figure(shown.logs[base], shown.logs[worst], worst),
    }
    environment = Environment((capisani2012.OBSTACLES[ARM_OBSTACLE],))
    replay = Replay(load_robot("smart3s2"), shown.logs[worst], environment)
    return Showcase(figures, replay, {"worst_shown_case": worst})


def _heat_map(cases: Cases) -> Any:
    from matplotlib.colors import SymLogNorm

    rows = [(spec, channel) for spec in CONTROLLERS for channel in spec.channels]
    figure = new_figure(19, 0.42 * len(rows) + 3.2)
    axes = figure.subplots(1, len(SEVERITIES), sharey=True)
    norm = SymLogNorm(linthresh=0.1, vmin=-1.0, vmax=10.0)
    image = None
    for axis, severity in zip(axes, SEVERITIES, strict=True):
        grid = np.array(
            [
                [
                    cases[case_name(spec.name, channel.name, kind, severity)]["degradation_rel"]
                    for kind in FAULT_KINDS
                ]
                for spec, channel in rows
            ]
        )
        image = axis.imshow(np.clip(grid, -1.0, 10.0), cmap="RdYlGn_r", norm=norm, aspect="auto")
        for (i, j), value in np.ndenumerate(grid):
            colour = _text_colour(float(norm(np.clip(value, -1.0, 10.0))))
            axis.text(j, i, _cell(value), ha="center", va="center", fontsize=7, color=colour)
        axis.set_xticks(range(len(FAULT_KINDS)))
        axis.set_xticklabels(FAULT_KINDS, rotation=60, ha="right", fontsize=8)
        axis.set_xlabel("fault class")
        axis.set_title(f"{severity} faults")
    axes[0].set_yticks(range(len(rows)))
    axes[0].set_yticklabels(
        [f"{spec.label} / {channel.name}" for spec, channel in rows], fontsize=8
    )
    axes[0].set_ylabel("controller / faulted signal")
    assert image is not None
    bar = figure.colorbar(image, ax=list(axes), shrink=0.8, label="degradation / task tolerance")
    bar.set_ticks([-1.0, -0.1, 0.0, 0.1, 1.0, 10.0])
    bar.set_ticklabels(["<= -1", "-0.1", "0", "0.1", "1", ">= 10"])
    figure.suptitle(
        "Faults (no paper figure): each controller's task-metric degradation under each fault, "
        "against its fault-free run, over the task's tolerance\n"
        "(showcase seed; arm: 2 N of RMS force error; grippers: 10 mm of slip; haptic: 0.1 N RMS)"
    )
    return figure


def _cell(value: float) -> str:
    """Return a heat map cell's label: two digits, ``0`` below 0.05, ``n/a`` for NaN."""
    if not math.isfinite(value):
        return "n/a"
    if abs(value) < 0.05:
        return "0"
    return f"{value:.0f}" if abs(value) >= 10.0 else f"{value:.2g}"


def _text_colour(shade: float) -> str:
    """Return the text colour that reads on a cell of ``shade`` (0-1): white on dark ends."""
    return "white" if shade > 0.85 or shade < 0.1 else "black"


RUN_STYLES = {"fault-free": {"ls": "-", "lw": 1.0}, "worst": {"ls": "--", "lw": 1.0}}
"""How the time figure tells its two runs apart: solid fault-free, dashed faulty."""


def _time_figure(base: Log, worst: Log, worst_name: str) -> Any:
    figure = new_figure(9, 9)
    force_axis, torque_axis, safety_axis = figure.subplots(3, 1, sharex=True)
    limits = load_robot("smart3s2").torque_limits
    runs = ((base, "fault-free", "k"), (worst, "worst", "C3"))
    for log, run, colour in runs:
        if not len(log):
            continue
        t, style = log.time, RUN_STYLES[run]
        force = np.linalg.norm(log["true.contact_force"], axis=1)
        force_axis.plot(t, force, color=colour, label=f"{run} run", **style)
        for joint in range(3):
            torque = log["cmd.effort"][:, joint] / limits[joint]
            torque_axis.plot(t, torque, color=f"C{joint}", label=f"joint {joint + 1}", **style)
        safety_axis.plot(t, log["ctrl.safety.interventions"], color=colour, **style)
    force_axis.axhline(
        capisani2012.SETTINGS.desired_force, color="0.5", lw=0.8, ls=":", label="R_d"
    )
    force_axis.set_ylabel("|f_c| [N]")
    force_axis.set_title("true contact force magnitude")
    legend_right(force_axis)
    torque_axis.set_ylabel("torque / limit [-]")
    torque_axis.set_title(
        "commanded joint torques over their limits (solid: fault-free, dashed: worst)"
    )
    legend_right(torque_axis)
    safety_axis.set_ylabel("interventions [count]")
    safety_axis.set_title("safety-layer interventions (cumulative)")
    safety_axis.set_xlabel("time [s]")
    figure.suptitle(
        f"Faults (no paper figure): {SPECS[SHOWN].label}, fault-free against its worst faulty run\n"
        f"({worst_name})"
    )
    return figure


def case_names(quick: bool) -> list[str]:
    """Return the cases each seed reports: per controller its fault-free run and its pairs."""
    return [
        name
        for spec in CONTROLLERS
        for name in (
            f"{spec.name}.{FAULT_FREE}",
            *(
                case_name(spec.name, channel.name, kind, severity)
                for channel in spec.channels
                for kind in FAULT_KINDS
                for severity in SEVERITIES
            ),
        )
    ]


run = SeededExperiment(NAME, run_seed, CLAIMS, _parameters, _showcase, case_names).run


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: ``interact run faults [--quick] [--out DIR]``."""
    return experiment_main(NAME, run, argv, description=(__doc__ or NAME).splitlines()[0])


if __name__ == "__main__":
    raise SystemExit(main())
