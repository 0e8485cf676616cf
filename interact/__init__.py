"""interact: robot interaction control on Pinocchio.

The public entry points: :func:`load_robot` and :class:`Robot` (models), the plant
:class:`~interact.sim.arm.Simulator`, the one closed loop :func:`run` and its
:class:`Log`, and the errors. Subpackages: ``sim`` (plants), ``estimation``,
``planning``, ``control``, ``gripper``, ``friction``, ``fuzzy``, ``viz``.
"""

from interact.errors import (
    ConfigurationError,
    ControllerError,
    FisFormatError,
    InteractError,
    LogFormatError,
    MissingDependencyError,
    ModelError,
    SignalError,
)
from interact.log import Log
from interact.loop import run
from interact.robot import Robot, TaskState, available_robots, load_robot
from interact.types import Command, Controller, Observation, Plant

__version__ = "0.1.0"

__all__ = [
    "Command",
    "ConfigurationError",
    "Controller",
    "ControllerError",
    "FisFormatError",
    "InteractError",
    "Log",
    "LogFormatError",
    "MissingDependencyError",
    "ModelError",
    "Observation",
    "Plant",
    "Robot",
    "SignalError",
    "TaskState",
    "available_robots",
    "load_robot",
    "run",
]
