"""A safety layer around any controller: finite, limited, rate-limited commands.

:class:`SafetyLayer` wraps a :class:`~interact.types.Controller` and checks every
command it returns before the plant sees it, in this order:

1. **Watchdog.** Each watched signal (say ``"wrench"`` or ``"q"``) must have been
   named in an observation's ``fresh`` within its ``stale_after`` time (s). While one
   is stale, or the inner controller raised, the layer is in *safe mode*: the inner
   controller is not stepped and the command is the fallback's. On the first period in
   which every watched signal is fresh again the layer hands the inner controller that
   observation, ``controller.resume(observation)`` when it has one (keeping its task's
   progress), else ``controller.reset(observation)``.
2. **Finite.** A command with any NaN or infinity is replaced by the last safe command.
3. **Torque limit.** Each component is clipped to ``[-limit, limit]``.
4. **Rate limit.** Each component moves at most ``rate_limit * dt`` from the last
   command sent (``dt`` the time since the previous step).

The fallback is ``fallback.step`` on the same observation when a fallback controller
is given (e.g. :class:`~interact.control.joint_pd.JointPDGravity` holding the pose),
through steps 2-4; without one, the last safe command.

Diagnostics added to the command's every period: ``safety.mode`` (0 normal, 1 safe
mode), ``safety.replaced`` (1 if step 2 replaced the command), ``safety.clipped``,
``safety.rate_limited`` (components changed by steps 3 and 4) and
``safety.interventions`` (the running count of periods in which the layer changed
anything). :attr:`SafetyLayer.events` lists ``(t, what)`` for every change of mode and
every replaced command. More: docs/design/faults-and-safety.md.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from interact.errors import check_positive, check_positive_vector
from interact.signals import SignalLayout, SignalRecord
from interact.types import Command, Controller, Observation

__all__ = ["SafetyLayer"]

_SAFETY_NAMES = (
    "safety.mode",
    "safety.replaced",
    "safety.clipped",
    "safety.rate_limited",
    "safety.interventions",
)


class SafetyLayer:
    """Wrap ``controller`` so that no non-finite or out-of-limit command leaves it.

    Args:
        controller: The controller to guard.
        torque_limits: Per-component limits (the plant's units, N m for the arm), > 0.
        rate_limits: Per-component largest change per second (N m/s), > 0; None for
            none. libfranka's Panda limit is 1000 N m/s.
        stale_after: Signal name -> the largest time (s) since its last fresh sample
            before the layer goes to safe mode. Empty for no watchdog.
        fallback: The controller that commands in safe mode; None to hold the last
            safe command.
        catch_errors: Also go to safe mode when the controller raises (the error is in
            :attr:`events`). Off by default: a programming error should stop a
            simulation.

    Raises:
        ConfigurationError: Non-positive or non-finite limits, mismatched sizes, a
            non-positive stale time.
    """

    def __init__(
        self,
        controller: Controller,
        torque_limits: ArrayLike,
        rate_limits: ArrayLike | None = None,
        stale_after: Mapping[str, float] | None = None,
        fallback: Controller | None = None,
        catch_errors: bool = False,
    ):
        self.controller = controller
        self.torque_limits = check_positive_vector("torque_limits", torque_limits)
        self.rate_limits = (
            None
            if rate_limits is None
            else check_positive_vector("rate_limits", rate_limits, len(self.torque_limits))
        )
        self.stale_after = {
            name: check_positive(f"stale_after[{name!r}]", float(limit))
            for name, limit in (stale_after or {}).items()
        }
        self.fallback = fallback
        self.catch_errors = catch_errors
        self._layouts: dict[SignalLayout, SignalLayout | None] = {}
        self.events: list[tuple[float, str]] = []
        self._last = np.zeros(len(self.torque_limits))
        self._last_time: float | None = None
        self._fresh_at: dict[str, float] = {}
        self._safe_mode = False
        self.interventions = 0

    @property
    def in_safe_mode(self) -> bool:
        """Whether the last step ran the fallback."""
        return self._safe_mode

    def reset(self, observation: Observation) -> None:
        """Reset the controller, the fallback and the watchdog on ``observation``."""
        self.controller.reset(observation)
        if self.fallback is not None:
            self.fallback.reset(observation)
        self.events = []
        self._last = np.zeros(len(self.torque_limits))
        self._last_time = None
        self._fresh_at = {name: observation.time for name in self.stale_after}
        self._safe_mode = False
        self.interventions = 0

    def step(self, t: float, observation: Observation) -> Command:
        """Return the inner controller's command for ``t``, checked and limited."""
        for name in self.stale_after:
            if name in observation.fresh:
                self._fresh_at[name] = t
        stale = [n for n, limit in self.stale_after.items() if t - self._fresh_at[n] > limit]
        command: Command | None = None
        if not stale:
            if self._safe_mode:
                self._leave_safe_mode(t, observation)
            command = self._inner(t, observation)
        if command is None:
            if not self._safe_mode:
                self._safe_mode = True
                self.events.append((t, f"safe mode: {', '.join(stale) or 'controller error'}"))
            command = self._fallback_command(t, observation)
        effort, flags = self._limited(t, command.effort)
        changed = self._safe_mode or any(flags)
        self.interventions += int(changed)
        values = (float(self._safe_mode), *map(float, flags), float(self.interventions))
        return Command(effort, self._diagnostics(command.diagnostics, values))

    # ------------------------------------------------------------------ parts

    def _inner(self, t: float, observation: Observation) -> Command | None:
        """Return the controller's command, or None if it raised and errors are caught."""
        try:
            return self.controller.step(t, observation)
        except Exception as error:
            if not self.catch_errors:
                raise
            self.events.append((t, f"controller raised {type(error).__name__}: {error}"))
            return None

    def _leave_safe_mode(self, t: float, observation: Observation) -> None:
        self._safe_mode = False
        self.events.append((t, "normal mode"))
        resume = getattr(self.controller, "resume", None)
        (resume if callable(resume) else self.controller.reset)(observation)

    def _fallback_command(self, t: float, observation: Observation) -> Command:
        if self.fallback is None:
            return Command(self._last.copy())
        try:
            return self.fallback.step(t, observation)
        except Exception as error:
            self.events.append((t, f"fallback raised {type(error).__name__}: {error}"))
            return Command(self._last.copy())

    def _diagnostics(self, inner: Mapping[str, Any], values: tuple[float, ...]) -> Any:
        """Return the inner command's diagnostics with the layer's (:data:`_SAFETY_NAMES`).

        A :class:`~interact.signals.SignalRecord` stays one record (the inner layout
        extended by the layer's five scalars), which the log stores as one block.
        """
        if isinstance(inner, SignalRecord):
            layout = self._layouts.get(inner.layout)
            if layout is None and not inner.layout.name_set & set(_SAFETY_NAMES):
                layout = self._layouts[inner.layout] = SignalLayout(
                    [
                        *((name, inner.layout.entry(name).shape) for name in inner),
                        *((n, ()) for n in _SAFETY_NAMES),
                    ]
                )
            if layout is not None:
                return SignalRecord(layout, np.concatenate((inner.vector, values)))
        diagnostics: dict[str, Any] = dict(inner)
        diagnostics.update(zip(_SAFETY_NAMES, values, strict=True))
        return diagnostics

    def _limited(self, t: float, effort: Any) -> tuple[np.ndarray, tuple[int, int, int]]:
        """Apply steps 2-4 to ``effort``; return it and how many components each changed.

        The counts are ``(replaced, clipped, rate_limited)``, ``replaced`` 1 if step 2
        replaced the whole command. Plain float arithmetic: the commands are a few
        components, for which NumPy's per-call cost would dominate.
        """
        try:
            array = np.asarray(effort, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            array = np.full(1, np.nan)
        values = array.tolist()
        replaced = 0
        if len(values) != len(self._last) or not all(map(math.isfinite, values)):
            self.events.append((t, f"replaced a command {np.array2string(array)}"))
            values, replaced = self._last.tolist(), 1
        clipped = [
            min(max(v, -limit), limit)
            for v, limit in zip(values, self.torque_limits.tolist(), strict=True)
        ]
        changed = sum(c != v for c, v in zip(clipped, values, strict=True))
        rate_limited = 0
        if self.rate_limits is not None and self._last_time is not None:
            dt = max(t - self._last_time, 0.0)
            last = self._last.tolist()
            limited = [
                min(max(c, p - r * dt), p + r * dt)
                for c, p, r in zip(clipped, last, self.rate_limits.tolist(), strict=True)
            ]
            rate_limited = sum(a != b for a, b in zip(limited, clipped, strict=True))
            clipped = limited
        self._last = np.array(clipped)
        self._last_time = t
        return self._last.copy(), (replaced, changed, rate_limited)
