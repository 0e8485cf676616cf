"""Sensor faults injected between any plant and its controller.

:class:`FaultyPlant` wraps a plant. It passes ``apply``, ``advance``, ``truth`` and
``time`` through untouched and corrupts what ``observe`` returns, as a failing sensor,
cable or driver would; the truth the log records stays the plant's. Each
:class:`Fault` acts on one signal from ``start`` for ``duration`` seconds; ``rate`` is
the probability that a fresh sample is hit (unused by the kinds that act on every
reading), ``size`` is in the signal's own units unless said otherwise. The kinds:

* ``nan``, ``inf``: the hit sample reads NaN (or +inf) in every component.
* ``dropout``: from a hit sample on, ``size`` samples are lost: the last delivered
  reading is kept and the signal is not in ``fresh``.
* ``spike``: one random component of the hit sample is offset by ``+-size``.
* ``bias_drift``: every reading is offset by ``size * (t - start)`` (units per second).
* ``stuck``: from the first hit sample on, the reading freezes for ``size`` seconds
  while still reported fresh (a frozen driver).
* ``delay``: every reading is the one the sensor gave ``size`` seconds before (the
  first one until then).
* ``jitter``: each fresh sample arrives late by a random whole number of plant
  observations, up to ``size`` seconds; until then the last delivered reading is held.
* ``quantisation``: every reading is rounded to a step of ``size``.
* ``direction_jump``: the hit sample's force, its first two components, turns by
  ``size`` rad with its magnitude kept (for ``[f_x, f_y, tau]``: a jump of the measured
  contact direction).

Everything random comes from one ``numpy`` generator seeded by ``seed``, so a faulty
run is repeatable. How the faults experiment sizes them: docs/experiments/faults.md.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal, get_args

import numpy as np

from interact.errors import ConfigurationError, check_nonnegative
from interact.signals import SignalRecord
from interact.types import Command, Observation, Plant

__all__ = ["FAULT_KINDS", "Fault", "FaultyPlant"]

FaultKind = Literal[
    "nan",
    "inf",
    "dropout",
    "spike",
    "bias_drift",
    "stuck",
    "delay",
    "jitter",
    "quantisation",
    "direction_jump",
]
FAULT_KINDS: tuple[str, ...] = get_args(FaultKind)
"""Every fault kind, in the module docstring's order."""

_SAMPLE_KINDS = {"nan", "inf", "dropout", "spike", "stuck", "direction_jump"}


@dataclass(frozen=True)
class Fault:
    """One fault of one signal (see the module docstring for each kind).

    Attributes:
        kind: One of :data:`FAULT_KINDS`.
        signal: The observation's signal name (``"wrench"``, ``"q"``...).
        rate: Probability that a fresh sample is hit, in [0, 1].
        size: The fault's size, >= 0 (units per kind; see the module docstring).
        start: When the fault begins (s of plant time).
        duration: How long it lasts (s); ``inf`` for the rest of the run.

    Raises:
        ConfigurationError: An unknown kind, a rate outside [0, 1], a negative size,
            start or duration.
    """

    kind: FaultKind
    signal: str
    rate: float = 1.0
    size: float = 0.0
    start: float = 0.0
    duration: float = math.inf

    def __post_init__(self) -> None:
        if self.kind not in FAULT_KINDS:
            raise ConfigurationError("kind", self.kind, f"must be one of {', '.join(FAULT_KINDS)}")
        if not 0.0 <= self.rate <= 1.0:
            raise ConfigurationError("rate", self.rate, "is a probability per sample, in [0, 1]")
        check_nonnegative("size", self.size)
        check_nonnegative("start", self.start)
        if not self.duration >= 0.0:
            raise ConfigurationError("duration", self.duration, "must be >= 0 (inf: no end)")
        if not self.signal:
            raise ConfigurationError("signal", self.signal, "must name an observed signal")

    def active(self, t: float) -> bool:
        """Whether the fault acts at plant time ``t``."""
        return self.start <= t < self.start + self.duration


class _FaultState:
    """What one fault remembers between observations."""

    def __init__(self) -> None:
        self.history: deque[tuple[float, np.ndarray]] = deque()
        self.held: np.ndarray | None = None
        self.lost = 0
        self.recovering = False
        self.stuck_until = -math.inf
        self.stuck_value: np.ndarray | None = None
        self.pending: deque[tuple[int, np.ndarray]] = deque()
        self.count = 0


class FaultyPlant:
    """``plant`` with ``faults`` acting on what it observes.

    Args:
        plant: Any plant.
        faults: The faults, applied in order (two faults may act on one signal).
        seed: Seed of the faults' random draws.

    Attributes:
        hits: Per fault (in order), how many samples it changed so far.

    Raises:
        ConfigurationError: A fault of a signal the plant does not observe.
    """

    def __init__(self, plant: Plant, faults: list[Fault] | tuple[Fault, ...], seed: int = 0):
        self.plant = plant
        self.faults = tuple(faults)
        # Checking the signals reads an observation, which takes its fresh flags from the
        # plant; the first observe() gives them back (unless time has passed since).
        self._first: Observation | None = plant.observe()
        signals = self._first.signals
        for fault in self.faults:
            if fault.signal not in signals:
                raise ConfigurationError(
                    "signal", fault.signal, f"is not observed (the plant has {sorted(signals)})"
                )
            if fault.kind == "direction_jump" and np.size(signals[fault.signal]) < 2:
                raise ConfigurationError(
                    "signal", fault.signal, "a direction jump needs a force of 2 or more values"
                )
        self.seed = seed
        self._rng = np.random.default_rng(seed)
        self._states = [_FaultState() for _ in self.faults]
        self._last_time: float | None = None
        self._period = 0.0
        self.hits = [0] * len(self.faults)

    def __getattr__(self, name: str) -> Any:
        """Return the plant's attribute: everything else (``environment``, ...) is its."""
        return getattr(self.plant, name)

    @property
    def time(self) -> float:
        """Plant time (s)."""
        return self.plant.time

    def apply(self, command: Command) -> None:
        """Hand ``command`` to the plant."""
        self.plant.apply(command)

    def advance(self, duration: float) -> None:
        """Advance the plant by ``duration`` s."""
        self.plant.advance(duration)

    def truth(self) -> Any:
        """Return the plant's true signals, uncorrupted."""
        return self.plant.truth()

    def observe(self) -> Observation:
        """Return the plant's observation with every active fault applied."""
        observation = self.plant.observe()
        first, self._first = self._first, None
        if first is not None and first.time == observation.time:
            observation = Observation(
                observation.time, observation.signals, observation.fresh | first.fresh
            )
        t = observation.time
        if self._last_time is not None and t > self._last_time:
            self._period = t - self._last_time  # the caller's observation period
        self._last_time = t
        signals = observation.signals
        corrupted: dict[str, np.ndarray] = {}
        fresh = set(observation.fresh)
        for index, (fault, state) in enumerate(zip(self.faults, self._states, strict=True)):
            name = fault.signal
            value = np.array(corrupted.get(name, signals[name]), dtype=float)
            changed, value, keep_fresh = self._corrupt(fault, state, t, value, name in fresh)
            self.hits[index] += int(changed)
            corrupted[name] = value
            if not keep_fresh:
                fresh.discard(name)
        return Observation(t, _with_values(signals, corrupted), frozenset(fresh))

    # ------------------------------------------------------------------ faults

    def _hit(self, fault: Fault) -> bool:
        return fault.rate > 0.0 and bool(self._rng.random() < fault.rate)

    def _corrupt(
        self, fault: Fault, state: _FaultState, t: float, value: np.ndarray, fresh: bool
    ) -> tuple[bool, np.ndarray, bool]:
        """Return (whether it changed the reading, the reading, whether it stays fresh)."""
        kind = fault.kind
        if kind == "delay":
            return self._delayed(fault, state, t, value, fresh)
        if kind == "jitter":
            return self._jittered(fault, state, value, fresh)
        if not fault.active(t):
            if fresh:
                state.held = value
            return False, value, fresh
        if kind == "bias_drift":
            return True, value + fault.size * (t - fault.start), fresh
        if kind == "quantisation":
            step = fault.size
            rounded = np.round(value / step) * step if step > 0.0 else value
            return bool(np.any(rounded != value)), rounded, fresh
        if kind == "stuck":
            return self._stuck(fault, state, t, value, fresh)
        if kind == "dropout":
            return self._dropped(fault, state, value, fresh)
        if not fresh or kind not in _SAMPLE_KINDS or not self._hit(fault):
            return False, value, fresh
        hit = value.copy()
        if kind == "nan":
            hit[...] = np.nan
        elif kind == "inf":
            hit[...] = np.inf
        elif kind == "spike":
            component = int(self._rng.integers(hit.size))
            hit.reshape(-1)[component] += fault.size * (1.0 if self._rng.random() < 0.5 else -1.0)
        elif kind == "direction_jump":
            c, s = math.cos(fault.size), math.sin(fault.size)
            flat = hit.reshape(-1)
            fx, fy = float(flat[0]), float(flat[1])
            flat[0], flat[1] = c * fx - s * fy, s * fx + c * fy
        return True, hit, fresh

    def _dropped(
        self, fault: Fault, state: _FaultState, value: np.ndarray, fresh: bool
    ) -> tuple[bool, np.ndarray, bool]:
        """Lose ``size`` samples from a hit on (the hit sample is the first lost).

        The last delivered reading is held meanwhile, and the sample after a dropout
        always gets through (the link recovers before it can fail again).
        """
        if state.held is None:  # nothing delivered yet: this reading gets through
            if fresh:
                state.held = value
            return False, value, fresh
        if not fresh:
            return bool(np.any(state.held != value)), state.held, False
        if state.lost == 0 and not state.recovering and self._hit(fault):
            state.lost = max(int(round(fault.size)), 1)
        if state.lost > 0:
            state.lost -= 1
            state.recovering = state.lost == 0
            return True, state.held, False
        state.recovering = False
        state.held = value
        return False, value, True

    def _stuck(
        self, fault: Fault, state: _FaultState, t: float, value: np.ndarray, fresh: bool
    ) -> tuple[bool, np.ndarray, bool]:
        if t < state.stuck_until and state.stuck_value is not None:
            return bool(np.any(state.stuck_value != value)), state.stuck_value, fresh
        if fresh and self._hit(fault):
            state.stuck_until = t + fault.size
            state.stuck_value = value
        return False, value, fresh

    def _delayed(
        self, fault: Fault, state: _FaultState, t: float, value: np.ndarray, fresh: bool
    ) -> tuple[bool, np.ndarray, bool]:
        state.history.append((t, value))
        while len(state.history) > 1 and state.history[1][0] <= t - fault.size + 1e-9:
            state.history.popleft()
        if not fault.active(t):
            return False, value, fresh
        delayed = state.history[0][1]
        return bool(np.any(delayed != value)), delayed, fresh

    def _jittered(
        self, fault: Fault, state: _FaultState, value: np.ndarray, fresh: bool
    ) -> tuple[bool, np.ndarray, bool]:
        """Deliver each fresh sample after a random count of observations."""
        state.count += 1
        if fresh:
            period = self._period
            most = int(fault.size / period + 1e-9) if period > 0.0 else 0
            lag = int(self._rng.integers(most + 1)) if most > 0 else 0
            state.pending.append((state.count + lag, value))
        arrived = None
        while state.pending and state.pending[0][0] <= state.count:
            arrived = state.pending.popleft()[1]
        if arrived is not None:
            state.held = arrived
            return bool(np.any(arrived != value)), arrived, True
        held = state.held if state.held is not None else value
        return bool(np.any(held != value)), held, False


def _with_values(signals: Mapping[str, Any], values: dict[str, np.ndarray]) -> Mapping[str, Any]:
    """Return ``signals`` with ``values`` in place of theirs, in the same kind of mapping.

    A :class:`~interact.signals.SignalRecord` gives a record of the same layout (a new
    vector), so that controllers and the log keep their one-vector paths.
    """
    if isinstance(signals, SignalRecord):
        entries = {name: signals.layout.entry(name) for name in values}
        if all(np.size(v) == entries[n].stop - entries[n].start for n, v in values.items()):
            vector = signals.vector.copy()
            for name, value in values.items():
                vector[entries[name].start : entries[name].stop] = np.reshape(value, -1)
            return type(signals)(signals.layout, vector)
    return {**signals, **values}
