"""End-effector modules: the slip-prevention and grip-force controllers of seeds 000-003.

Each is a Controller (``reset``/``step``) that reads only sensed signals, so it runs on
its rig model and mounts unchanged on the arm's tip.
"""

from interact.gripper.birglen import FuzzyForceController, PIDForceController, SlipReflexController
from interact.gripper.dubey import ForceRelaxation, FuzzyGraspController
from interact.gripper.friction_compensation import (
    DahlCompensation,
    ForceLoop,
    MomentumObserverCompensation,
    StickSlipCompensation,
)
from interact.gripper.otoole import (
    FuzzySlidingModeController,
    RestPositionObserver,
    SlipPDController,
)
from interact.gripper.otoole_trials import GripperTrials, TrialResults

__all__ = [
    "DahlCompensation",
    "ForceLoop",
    "ForceRelaxation",
    "FuzzyForceController",
    "FuzzyGraspController",
    "FuzzySlidingModeController",
    "GripperTrials",
    "MomentumObserverCompensation",
    "PIDForceController",
    "RestPositionObserver",
    "SlipPDController",
    "SlipReflexController",
    "StickSlipCompensation",
    "TrialResults",
]
