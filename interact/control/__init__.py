"""Control: seed 004's laws, inverse dynamics and hybrid scheme; a safety layer."""

from interact.control.hybrid import ContactSettings, HybridForceMotionController
from interact.control.inverse_dynamics import InverseDynamicsResult, TaskInverseDynamics
from interact.control.joint_pd import JointPDGravity
from interact.control.laws import PD, FirstOrderSlidingMode, Law, SuboptimalSlidingMode
from interact.control.qp_inverse_dynamics import QPInverseDynamics
from interact.control.safety import SafetyLayer

__all__ = [
    "PD",
    "ContactSettings",
    "FirstOrderSlidingMode",
    "HybridForceMotionController",
    "InverseDynamicsResult",
    "JointPDGravity",
    "Law",
    "QPInverseDynamics",
    "SafetyLayer",
    "SuboptimalSlidingMode",
    "TaskInverseDynamics",
]
