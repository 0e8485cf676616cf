"""An arm controller and an end-effector module side by side, each at its own rate.

:class:`CompositeController` drives a :class:`~interact.sim.mounted.MountedPlant` (or
any plant whose observation is namespaced ``"arm.<signal>"`` and
``"<effector>.<signal>"``, and whose effort is the arm's torques followed by the end
effector's). Each part sees only its own namespace, with the prefix removed, so the
modules of the papers run unchanged: the same ``HybridForceMotionController`` as in
``capisani2012``, the same ``FuzzySlidingModeController`` as in ``otoole2010``. A part
may be wired to see more: ``wiring`` maps a name in the end effector's observation to a
source, an arm signal (``"arm.q"``) or one of the arm controller's diagnostics
(``"arm.command.<name>"``, e.g. its planned acceleration), which a real system would
pass from the arm's controller to the gripper's; the diagnostics reach the end effector
from the arm's first step on (its ``reset`` sees the arm signals only).

Rates: the loop runs at :attr:`CompositeController.period`, the shorter of the two
periods; the other must be a whole multiple of it. A part steps when its period is due
and holds its command in between; the ``fresh`` names it sees gather everything sampled
since its own previous step. Diagnostics are namespaced: ``"arm.<name>"``,
``"<effector>.<name>"``. :class:`Handover` passes control from one controller to
another at a set time (a run in phases).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, cast

import numpy as np

from interact.errors import (
    ConfigurationError,
    ControllerError,
    check_nonnegative,
    check_positive,
    check_whole_steps,
)
from interact.signals import SignalLayout, SignalRecord
from interact.types import Command, Controller, Observation

__all__ = ["CompositeController", "Handover"]

_COMMAND = "arm.command."


class CompositeController:
    """Run an arm controller and an end-effector controller as one.

    Args:
        arm: The arm's controller (``reset``, ``step``), on ``"arm.*"`` signals.
        end_effector: The end effector's controller, on ``"<effector_name>.*"`` signals.
        arm_period: The arm controller's period (s).
        effector_period: The end effector controller's period (s).
        effector_name: The end effector's namespace (as the plant's ``effector_name``).
        wiring: Extra signals for the end effector: ``{name: source}``, the source an arm
            signal ``"arm.<signal>"`` or an arm diagnostic ``"arm.command.<name>"``.

    Raises:
        ConfigurationError: Periods that are not whole multiples of one another, a
            wiring source that is neither kind, or a wired name that hides one of the
            end effector's own signals (found at the first step).
    """

    def __init__(
        self,
        arm: Controller,
        end_effector: Controller,
        arm_period: float,
        effector_period: float,
        effector_name: str = "gripper",
        wiring: Mapping[str, str] | None = None,
    ):
        self.arm = arm
        self.end_effector = end_effector
        self.arm_period = check_positive("arm_period", arm_period)
        self.effector_period = check_positive("effector_period", effector_period)
        self.period = min(arm_period, effector_period)
        self._arm_every = check_whole_steps("arm_period", arm_period, self.period, "period")
        self._effector_every = check_whole_steps(
            "effector_period", effector_period, self.period, "period"
        )
        self.effector_name = effector_name
        self.wiring = dict(wiring or {})
        for name, source in self.wiring.items():
            if not source.startswith("arm.") or source == _COMMAND.rstrip("."):
                raise ConfigurationError(
                    f"wiring[{name!r}]", source, "must be 'arm.<signal>' or 'arm.command.<name>'"
                )
        self._parts: dict[tuple[int, str], tuple[SignalLayout, Any]] = {}
        self._arm_prefix = "arm."
        self._effector_prefix = effector_name + "."
        self._reset_state()

    def _reset_state(self) -> None:
        self._count = 0
        self._arm_fresh: set[str] = set()
        self._effector_fresh: set[str] = set()
        self._arm_command = Command(np.zeros(0))
        self._effector_command = Command(np.zeros(0))

    def reset(self, observation: Observation) -> None:
        """Reset both parts with their views of ``observation``."""
        self._reset_state()
        self.arm.reset(self._view(observation, self._arm_prefix, set(observation.fresh)))
        self._arm_command = Command(np.zeros(0))
        self.end_effector.reset(
            self._effector_view(observation, set(observation.fresh), at_reset=True)
        )

    def step(self, t: float, observation: Observation) -> Command:
        """Step each part whose period is due; return ``[arm torques..., effector torque]``."""
        self._arm_fresh |= observation.fresh
        self._effector_fresh |= observation.fresh
        if self._count % self._arm_every == 0:
            view = self._view(observation, self._arm_prefix, self._arm_fresh)
            self._arm_command = _checked(self.arm.step(t, view), "arm")
            self._arm_fresh = set()
        if self._count % self._effector_every == 0:
            view = self._effector_view(observation, self._effector_fresh)
            self._effector_command = _checked(self.end_effector.step(t, view), self.effector_name)
            self._effector_fresh = set()
        self._count += 1
        arm, effector = self._arm_command, self._effector_command
        effort = np.concatenate(
            [np.asarray(arm.effort, dtype=float).ravel(), np.asarray(effector.effort).ravel()]
        )
        diagnostics: dict[str, Any] = {f"arm.{k}": v for k, v in arm.diagnostics.items()}
        prefix = self._effector_prefix
        diagnostics.update((prefix + k, v) for k, v in effector.diagnostics.items())
        return Command(effort, diagnostics)

    # ------------------------------------------------------------------ views

    def _view(self, observation: Observation, prefix: str, fresh: set[str]) -> Observation:
        """Return the signals under ``prefix``, the prefix removed."""
        size = len(prefix)
        signals: Mapping[str, Any]
        record = observation.signals
        part = self._part(record.layout, prefix) if isinstance(record, SignalRecord) else None
        if part is not None:  # one slice of the plant's packed signals
            layout, start, stop = part
            signals = SignalRecord(layout, cast(SignalRecord, record).vector[start:stop])
        else:
            signals = {k[size:]: v for k, v in record.items() if k.startswith(prefix)}
        names = frozenset(name[size:] for name in fresh if name.startswith(prefix))
        return Observation(observation.time, signals, names)

    def _part(self, layout: SignalLayout, prefix: str) -> tuple[SignalLayout, int, int] | None:
        """Return the sub-layout under ``prefix`` and its slice, if the names are contiguous."""
        key = (id(layout), prefix)
        cached = self._parts.get(key)
        if cached is not None and cached[0] is layout:
            return cached[1]
        size = len(prefix)
        entries = [(name, layout.entry(name)) for name in layout.names if name.startswith(prefix)]
        part: tuple[SignalLayout, int, int] | None = None
        if entries:
            start, stop = entries[0][1].start, entries[-1][1].stop
            if sum(e.stop - e.start for _, e in entries) == stop - start:
                sub = SignalLayout([(name[size:], e.shape) for name, e in entries])
                part = (sub, start, stop)
        self._parts[key] = (layout, part)
        return part

    def _effector_view(
        self, observation: Observation, fresh: set[str], at_reset: bool = False
    ) -> Observation:
        """Return the end effector's signals and what it is wired to (no diagnostics at reset)."""
        view = self._view(observation, self._effector_prefix, fresh)
        if not self.wiring:
            return view
        signals = dict(view.signals)
        wired_fresh = set(view.fresh)
        for name, source in self.wiring.items():
            if name in signals:
                raise ConfigurationError(
                    f"wiring[{name!r}]", source, "hides a signal the end effector has"
                )
            if source.startswith(_COMMAND):
                if at_reset:
                    continue  # the arm has not stepped yet
                key = source[len(_COMMAND) :]
                diagnostics = self._arm_command.diagnostics
                if key not in diagnostics:
                    raise ConfigurationError(
                        f"wiring[{name!r}]",
                        source,
                        f"the arm controller gives no diagnostic {key!r}: {sorted(diagnostics)}",
                    )
                signals[name] = np.asarray(diagnostics[key], dtype=float)
            else:
                signals[name] = observation[source]
                if source in fresh:
                    wired_fresh.add(name)
        return Observation(observation.time, signals, frozenset(wired_fresh))


def _checked(command: Any, part: str) -> Command:
    if not isinstance(command, Command):
        raise ControllerError(
            f"the {part} controller returned {type(command).__name__}, not a Command"
        )
    return command


class Handover:
    """One controller until ``switch_time``, then another: a run in two phases.

    The second controller is reset with the observation at the first step at or after
    ``switch_time`` and steps from there on (e.g. hold the arm still while the gripper
    catches the object, then follow the path from its start).

    Args:
        first: The controller of ``t < switch_time``.
        second: The controller from ``switch_time`` on.
        switch_time: When control passes (s), >= 0.
    """

    def __init__(self, first: Controller, second: Controller, switch_time: float):
        self.first = first
        self.second = second
        self.switch_time = check_nonnegative("switch_time", switch_time)
        self._second_running = False

    def reset(self, observation: Observation) -> None:
        """Reset the first controller; the second is reset when it takes over."""
        self._second_running = False
        self.first.reset(observation)

    def step(self, t: float, observation: Observation) -> Command:
        """Step whichever controller is in charge at ``t``."""
        if not self._second_running and t >= self.switch_time - _TIME_EPS:
            self.second.reset(observation)
            self._second_running = True
        return (self.second if self._second_running else self.first).step(t, observation)


_TIME_EPS = 1e-9
