"""The one closed loop that drives every experiment.

At each control instant ``t_k = k T``: the plant's held sensor readings become an
observation, the controller turns it into a command, the plant holds the command and
integrates its physics for ``T``. The log records, at ``t_k``, what was observed
(``obs.*``), commanded (``cmd.effort``), the controller's diagnostics (``ctrl.*``) and
the plant's truth (``true.*``).
"""

from __future__ import annotations

import sys
import time as wallclock
from collections.abc import Mapping
from typing import Any, TextIO

from interact.errors import ControllerError, check_positive
from interact.log import Log
from interact.types import Command, Controller, Plant

__all__ = ["run"]


def _progress_bar(stream: TextIO, fraction: float, started: float) -> None:
    width = 30
    filled = int(width * fraction)
    elapsed = wallclock.perf_counter() - started
    stream.write(
        f"\r[{'#' * filled}{'.' * (width - filled)}] {100 * fraction:5.1f} % {elapsed:6.1f} s"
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
) -> Log:
    """Run ``controller`` on ``sim`` for ``duration`` seconds and return the log.

    The plant is used from its current state (build or reset it first); the controller
    is reset with the first observation.

    Args:
        sim: The plant.
        controller: The controller (``reset`` and ``step``).
        duration: Length of the run (s).
        control_period: ``T`` (s); seed 004 runs at 1 ms.
        progress: True for a progress bar on stderr, or a text stream to draw it on.
        metadata: Facts stored with the log.
        record_truth: Log the plant's ``truth()`` each period (costs a little time).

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
    started = wallclock.perf_counter()
    observation = sim.observe()
    controller.reset(observation)
    report_every = max(1, steps // 100)
    append, apply, advance, step = log.append_groups, sim.apply, sim.advance, controller.step
    truth = sim.truth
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
        if record_truth:
            groups.append(("true.", truth()))
        append(t, groups)
        advance(control_period)
        observation = sim.observe()
        if stream is not None and (k % report_every == 0 or k == steps - 1):
            _progress_bar(stream, (k + 1) / steps, started)
    if stream is not None:
        stream.write("\n")
    log.metadata["wall_time_s"] = wallclock.perf_counter() - started
    return log
