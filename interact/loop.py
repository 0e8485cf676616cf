"""The one closed loop that drives every experiment.

At each control instant ``t_k = k T``: the plant's held sensor readings become an
observation, the controller turns it into a command, the plant holds the command and
integrates its physics for ``T``. The log records, at ``t_k``, what was observed
(``obs.*``), commanded (``cmd.effort``), the controller's diagnostics (``ctrl.*``) and
the plant's truth (``true.*``).

**Live views.** ``run(..., viewer=view)`` streams the run to a :class:`LiveViewer` as it
happens (:class:`interact.viz.LiveView` draws it in meshcat): ``viewer.start(t0)`` before
the first period, then at each control instant ``t`` ``viewer.due(t)`` (cheap), and when it
says yes, and at the run's last instant, ``viewer.update(t, truth, observation,
diagnostics, last)`` with the mappings the log records at ``t``. The viewer decides its
frame rate and which frames to skip. Code that calls :func:`run` in many places (an
experiment's cases) gets a viewer without new arguments inside :func:`viewing`: a run
whose ``viewer`` is None draws into the block's viewer, or into the viewer the block's
factory builds for its plant.
"""

from __future__ import annotations

import sys
import time as wallclock
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from contextvars import ContextVar
from typing import Any, Protocol, TextIO, runtime_checkable

from interact.errors import ControllerError, check_positive
from interact.log import Log
from interact.types import Command, Controller, Plant

__all__ = [
    "LiveViewer",
    "RunCounter",
    "ViewerFactory",
    "current_viewer",
    "progress_label",
    "run",
    "viewing",
]


@runtime_checkable
class LiveViewer(Protocol):
    """What :func:`run` streams a run to, as it happens (:class:`interact.viz.LiveView`).

    The loop calls :meth:`start` once, :meth:`due` at every control instant, and
    :meth:`update` when :meth:`due` says yes and at the run's last instant. A viewer
    only reads what it is given; it never changes the run's numbers.
    """

    def start(self, t: float) -> None:
        """Start a run at simulated time ``t`` (s): schedule the frames from it."""
        ...

    def due(self, t: float) -> bool:
        """Whether to draw the state at simulated time ``t`` (s); called every period."""
        ...

    def update(
        self,
        t: float,
        truth: Mapping[str, Any],
        observation: Mapping[str, Any],
        diagnostics: Mapping[str, Any],
        last: bool = False,
    ) -> None:
        """Draw the state at ``t``: the plant's truth, the observed signals, the diagnostics.

        The same mappings the log stores under ``true.``, ``obs.`` and ``ctrl.`` at ``t``;
        ``last`` is True at the run's last control instant (draw it whatever the rate).
        """
        ...


ViewerFactory = Callable[[Plant], LiveViewer | None]
"""Builds the viewer of one run from its plant (None: that run is not viewed)."""

_CURRENT: ContextVar[LiveViewer | ViewerFactory | None] = ContextVar(
    "interact_live_viewer", default=None
)


@contextmanager
def viewing(viewer: LiveViewer | ViewerFactory | None) -> Iterator[None]:
    """Within the block, every :func:`run` whose ``viewer`` is None streams to ``viewer``.

    ``viewer`` is a :class:`LiveViewer` (every run of the block draws into it, one after
    the other) or a factory ``plant -> LiveViewer | None`` called at the start of each
    run (:class:`interact.viz.LiveSession`: one meshcat server, a scene per plant). None
    turns viewing off inside the block. The setting is a context variable: it ends with
    the block (also on an exception), nests, and does not reach other threads, nor the
    worker processes an experiment runs its seeds in.
    """
    token = _CURRENT.set(viewer)
    try:
        yield
    finally:
        _CURRENT.reset(token)


def current_viewer(plant: Plant) -> LiveViewer | None:
    """Return the viewer of the enclosing :func:`viewing` block for a run on ``plant``."""
    chosen = _CURRENT.get()
    if chosen is None or isinstance(chosen, LiveViewer):
        return chosen
    return chosen(plant)


class RunCounter:
    """The name of a group of runs and how many of them have started (:func:`progress_label`).

    Attributes:
        label: What the runs belong to (e.g. ``"otoole2010 seed 3"``).
        expected: How many runs the group makes, if known.
        started: How many have started so far.
    """

    def __init__(self, label: str, expected: int | None):
        self.label, self.expected, self.started = label, expected, 0

    def next_run(self) -> str:
        """Count one more run; return its name, ``"label, run k/n"`` (``k`` alone if n unknown)."""
        self.started += 1
        of = f"/{self.expected}" if self.expected else ""
        return f"{self.label}, run {self.started}{of}"


_LABEL: ContextVar[RunCounter | None] = ContextVar("interact_progress_label", default=None)


@contextmanager
def progress_label(label: str, expected: int | None = None) -> Iterator[RunCounter]:
    """Name the progress bars of the :func:`run` calls inside the block.

    Each bar then starts with ``label, run k/n``: the k-th run inside the block, of the
    ``expected`` many (an experiment's seed names its runs so). Yields the counter, whose
    ``started`` says afterwards how many runs the block made.
    """
    counter = RunCounter(label, expected)
    token = _LABEL.set(counter)
    try:
        yield counter
    finally:
        _LABEL.reset(token)


def _progress_bar(stream: TextIO, name: str, fraction: float, started: float) -> None:
    width = 30
    filled = int(width * fraction)
    elapsed = wallclock.perf_counter() - started
    left = elapsed * (1.0 - fraction) / fraction if fraction > 0.0 else float("inf")
    stream.write(
        f"\r{name}[{'#' * filled}{'.' * (width - filled)}] {100 * fraction:5.1f} % "
        f"{elapsed:6.1f} s, {left:5.1f} s left"
    )
    stream.flush()


def run(
    sim: Plant,
    controller: Controller,
    duration: float,
    control_period: float = 1e-3,
    progress: bool | TextIO = False,
    metadata: Mapping[str, Any] | None = None,
    record_truth: bool = True,
    viewer: LiveViewer | None = None,
) -> Log:
    """Run ``controller`` on ``sim`` for ``duration`` seconds and return the log.

    The plant is used from its current state (build or reset it first); the controller
    is reset with the first observation.

    Args:
        sim: The plant.
        controller: The controller (``reset`` and ``step``).
        duration: Length of the run (s).
        control_period: ``T`` (s); seed 004 runs at 1 ms.
        progress: True for a progress bar on stderr, or a text stream to draw it on; it
            is named by an enclosing :func:`progress_label` block, if any.
        metadata: Facts stored with the log.
        record_truth: Log the plant's ``truth()`` each period (costs a little time).
        viewer: Stream the run to this :class:`LiveViewer` (e.g. an
            :class:`interact.viz.LiveView`) as it happens; None for the viewer of an
            enclosing :func:`viewing` block, if any. Without ``record_truth`` the truth
            is still taken at the instants the viewer draws.

    Raises:
        ControllerError: If the controller returns something that is not a Command.
    """
    check_positive("duration", duration)
    check_positive("control_period", control_period)
    steps = int(round(duration / control_period))
    log = Log({"control_period": control_period, "duration": duration, **(metadata or {})})
    stream: TextIO | None = None
    if progress is True:
        stream = sys.stderr
    elif progress:
        stream = progress
    live = viewer if viewer is not None else current_viewer(sim)
    counter = _LABEL.get()
    name = f"{counter.next_run()} " if counter is not None else ""
    started = wallclock.perf_counter()
    observation = sim.observe()
    controller.reset(observation)
    if live is not None:
        live.start(sim.time)
    last = steps - 1
    report_every = max(1, steps // 100)
    append, apply, advance, step = log.append_groups, sim.apply, sim.advance, controller.step
    true_signals = sim.truth
    for k in range(steps):
        t = sim.time
        command = step(t, observation)
        if not isinstance(command, Command):
            raise ControllerError(
                f"{type(controller).__name__}.step returned {type(command).__name__}, "
                "not a Command",
                command,
            )
        apply(command)
        groups: list[tuple[str, Mapping[str, Any]]] = [
            ("obs.", observation.signals),
            ("cmd.", {"effort": command.effort}),
            ("ctrl.", command.diagnostics),
        ]
        truth = None
        if record_truth:
            truth = true_signals()
            groups.append(("true.", truth))
        append(t, groups)
        if live is not None and (live.due(t) or k == last):
            truth = true_signals() if truth is None else truth
            live.update(t, truth, observation.signals, command.diagnostics, k == last)
        advance(control_period)
        observation = sim.observe()
        if stream is not None and (k % report_every == 0 or k == steps - 1):
            _progress_bar(stream, name, (k + 1) / steps, started)
    if stream is not None:
        stream.write("\n")
    log.metadata["wall_time_s"] = wallclock.perf_counter() - started
    return log
