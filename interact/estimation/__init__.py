"""Estimators: what the controllers know, computed only from sensor signals.

Tip-dynamics identification and compensation (seed 004 eq 2-6), contact magnitude and
direction (eq 7-9) with its rate (eq 19-21), both also for a 6-axis sensor (a physical
tool inertia; the contact point and normal on a ball tip or a wheel), the generalised
momentum observer (De Luca), signal differentiation, hold-last-good fault gates for
sensor samples, and the photoelastic slip-signal processing (seed 001).
"""

from interact.estimation.contact import (
    ContactDetector,
    ContactEstimate,
    DirectionRate,
    NormalRate,
    contact_from_wrench,
)
from interact.estimation.differentiation import FilteredDerivative, savgol_derivatives
from interact.estimation.momentum_observer import (
    MomentumObserver,
    planar_wrench_from_residual,
    wrench_from_residual,
)
from interact.estimation.sample_gate import SampleGate, ScalarGate
from interact.estimation.slip_signal import SlipSignalProcessor
from interact.estimation.spatial_contact import (
    BallTip,
    SpatialContactEstimate,
    Wheel,
    spatial_contact_from_wrench,
)
from interact.estimation.spatial_tip_dynamics import (
    SpatialTipDynamics,
    SpatialTipMotion,
    identify_spatial_tip_dynamics,
    spatial_tip_motion,
    spatial_tip_regressor,
)
from interact.estimation.tip_dynamics import (
    TipDynamics,
    TipMotion,
    identify_tip_dynamics,
    tip_motion,
    tip_regressor,
)

__all__ = [
    "BallTip",
    "ContactDetector",
    "ContactEstimate",
    "DirectionRate",
    "FilteredDerivative",
    "NormalRate",
    "MomentumObserver",
    "SampleGate",
    "ScalarGate",
    "SlipSignalProcessor",
    "SpatialContactEstimate",
    "SpatialTipDynamics",
    "SpatialTipMotion",
    "TipDynamics",
    "TipMotion",
    "Wheel",
    "contact_from_wrench",
    "identify_spatial_tip_dynamics",
    "identify_tip_dynamics",
    "planar_wrench_from_residual",
    "savgol_derivatives",
    "spatial_contact_from_wrench",
    "spatial_tip_motion",
    "spatial_tip_regressor",
    "tip_motion",
    "tip_regressor",
    "wrench_from_residual",
]
