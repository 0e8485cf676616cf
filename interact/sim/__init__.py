"""The plants: true models that only the simulation knows.

``Simulator`` is the SMART3-S2 (or any fixed-base arm) touching obstacles in its plane,
or with a ball tip on obstacles in space (:class:`SpatialEnvironment`, 6-axis sensor);
the gripper and finger rigs of seeds 000-003 have their own plants. Every plant follows
the :class:`~interact.types.Plant` protocol, so :func:`interact.run` drives them all; the
three one-motor rigs share :class:`RigPlant`. :class:`MountedPlant` carries one of them
on an arm frame (one plant, namespaced signals). :class:`FaultyPlant` puts sensor faults
between any plant and its controller.
"""

from interact.sim.arm import FAST_PHYSICS_DT, REFERENCE_PHYSICS_DT, Simulator
from interact.sim.ball_contact import BallContact
from interact.sim.base_motion import BaseMotion
from interact.sim.contact import ContactForce, PenaltyContact
from interact.sim.dubey_rig import DubeyRig
from interact.sim.faults import FAULT_KINDS, Fault, FaultyPlant
from interact.sim.gripper_plant import GripperPlant
from interact.sim.haptic import HapticRig
from interact.sim.joint_friction import CoulombFrictionSolver
from interact.sim.mounted import MountedPlant, placement_for
from interact.sim.obstacles import Disk, Environment, HalfPlane, Obstacle, Polygon, SurfacePoint
from interact.sim.obstacles3d import (
    Cylinder,
    Plane,
    SpatialEnvironment,
    SpatialObstacle,
    SpatialSurfacePoint,
    Sphere,
)
from interact.sim.rig import RigPlant
from interact.sim.sensors import Encoders, ForceTorqueSensor, SpatialForceTorqueSensor
from interact.sim.underactuated_finger import UnderactuatedFinger

__all__ = [
    "FAST_PHYSICS_DT",
    "FAULT_KINDS",
    "REFERENCE_PHYSICS_DT",
    "BallContact",
    "BaseMotion",
    "ContactForce",
    "CoulombFrictionSolver",
    "Cylinder",
    "Disk",
    "DubeyRig",
    "Encoders",
    "Environment",
    "Fault",
    "FaultyPlant",
    "ForceTorqueSensor",
    "GripperPlant",
    "HalfPlane",
    "HapticRig",
    "MountedPlant",
    "Obstacle",
    "PenaltyContact",
    "Plane",
    "Polygon",
    "RigPlant",
    "Simulator",
    "SpatialEnvironment",
    "SpatialForceTorqueSensor",
    "SpatialObstacle",
    "SpatialSurfacePoint",
    "Sphere",
    "SurfacePoint",
    "UnderactuatedFinger",
    "placement_for",
]
