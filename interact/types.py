"""The values that flow around the one closed loop: observations and commands.

A plant produces an :class:`Observation` (only what its sensors gave), a controller
turns it into a :class:`Command`. Both are frozen: nothing downstream can change what
was observed or commanded. Signals are named, as in python-control's named-signal
systems, so one loop serves the arm, the grippers and the haptic rig alike.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

from interact.errors import SignalError

__all__ = ["Command", "Controller", "Observation", "Plant"]


@dataclass(frozen=True, init=False)
class Observation:
    """What the sensors reported at ``time``, sample-and-held at their own rates.

    Attributes:
        time: Plant time (s).
        signals: Sensor readings by name; each plant documents its names, units and
            frames (e.g. the arm: ``"q"`` rad, ``"dq"`` rad/s, ``"wrench"`` N, N, N m).
        fresh: Names of the signals sampled anew since the previous observation.
    """

    time: float
    signals: Mapping[str, np.ndarray]
    fresh: frozenset[str] = frozenset()

    def __init__(
        self, time: float, signals: Mapping[str, np.ndarray], fresh: frozenset[str] = frozenset()
    ):
        # The fields are set once, here, straight into the instance's dict: the frozen
        # dataclass's own __init__ calls object.__setattr__ per field, twice the cost
        # (a plant makes one observation per control period).
        fields = self.__dict__
        fields["time"], fields["signals"], fields["fresh"] = time, signals, fresh

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.signals[name]
        except KeyError:
            raise SignalError(name, self.signals) from None

    def __contains__(self, name: object) -> bool:
        return name in self.signals

    def is_fresh(self, name: str) -> bool:
        """Return True if ``name`` was sampled since the previous observation."""
        return name in self.fresh


@dataclass(frozen=True)
class Command:
    """A controller's output for one control period.

    Attributes:
        effort: Actuator inputs in the plant's units (the arm: joint torques, N m).
        diagnostics: The controller's internal signals worth logging (errors, sliding
            variables, flags); never read by the plant.
    """

    effort: np.ndarray
    diagnostics: Mapping[str, float | np.ndarray] = field(default_factory=dict)


@runtime_checkable
class Controller(Protocol):
    """Anything with ``reset(observation)`` and ``step(t, observation) -> Command``."""

    def reset(self, observation: Observation) -> None:
        """Prepare for a run that starts with ``observation``."""
        ...

    def step(self, t: float, observation: Observation) -> Command:
        """Return the command for the control period starting at ``t`` (s)."""
        ...


@runtime_checkable
class Plant(Protocol):
    """A simulated system: the one thing that knows the truth."""

    @property
    def time(self) -> float:
        """Plant time (s)."""
        ...

    def observe(self) -> Observation:
        """Return the sensors' current (held) readings."""
        ...

    def apply(self, command: Command) -> None:
        """Hold ``command`` until the next call."""
        ...

    def advance(self, duration: float) -> None:
        """Integrate the physics for ``duration`` seconds."""
        ...

    def truth(self) -> Mapping[str, Any]:
        """Return the true signals for the log and the metrics (never shown to controllers).

        A dict, or a :class:`~interact.signals.SignalRecord` (logged in one write).
        """
        ...
