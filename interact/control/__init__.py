"""Control: seed 004's laws, inverse dynamics and hybrid scheme, a composite, a safety layer.

The hybrid scheme in the plane (3-DOF arm) and in space (a redundant arm, with a QP
inverse dynamics and a posture task).

The composite runs an arm controller and an end-effector module side by side.
"""

from interact.control.composite import CompositeController, Handover
from interact.control.hybrid import ContactSettings, HybridForceMotionController
from interact.control.inverse_dynamics import InverseDynamicsResult, TaskInverseDynamics
from interact.control.joint_pd import JointPDGravity
from interact.control.laws import PD, FirstOrderSlidingMode, Law, SuboptimalSlidingMode
from interact.control.qp_inverse_dynamics import QPInverseDynamics
from interact.control.safety import SafetyLayer
from interact.control.spatial_hybrid import SpatialContactSettings, SpatialHybridController
from interact.control.spatial_inverse_dynamics import SpatialQPInverseDynamics

__all__ = [
    "PD",
    "CompositeController",
    "ContactSettings",
    "FirstOrderSlidingMode",
    "Handover",
    "HybridForceMotionController",
    "InverseDynamicsResult",
    "JointPDGravity",
    "Law",
    "QPInverseDynamics",
    "SafetyLayer",
    "SpatialContactSettings",
    "SpatialHybridController",
    "SpatialQPInverseDynamics",
    "SuboptimalSlidingMode",
    "TaskInverseDynamics",
]
