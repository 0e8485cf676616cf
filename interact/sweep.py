"""Monte-Carlo sweeps as Dask tasks: an experiment over seeds and parameter values.

:func:`sweep` runs an experiment's per-seed function (``run_seed`` of a module of
:mod:`interact.experiments`) once per task, a task being one seed and one value of each
swept parameter (the product of the seeds and the values), on a Dask ``distributed``
cluster: an embedded :class:`distributed.LocalCluster` of one single-threaded worker
process per core by default, or the scheduler at ``scheduler`` (``tcp://HOST:PORT``)
unchanged. An experiment says what may be swept in ``SWEEP_PARAMETERS``
(``{name: description}``, the keywords its ``run_seed`` takes).

The store: every finished task is one line of ``records.jsonl`` in the output folder,
``{"task": key, "seed": s, "parameters": {...}, "cases": {...}, "seconds": t}``, written
by the client alone, flushed and fsynced as the task completes; a torn last line is
dropped on reading. Rerunning the same sweep resumes: tasks whose key is in the store
are not run again, and a record is never written twice. A worker that dies has its
tasks rerun on the others (a task is a pure function of its key); a client that dies
leaves the records written so far.

The summary (``summary.json`` and PNG band plots): per claim, the fraction of the
sweep's tasks on which it holds, overall and per parameter value; per metric of each
case, the median and the 5-95 % band per parameter value.

Batches: an experiment whose trials run as arrays (``otoole2010``) also defines
``run_batch(seeds, quick, **parameters)`` and ``SWEEP_BATCH``; the seeds of a parameter
point then go in batches of ``batch``, one Dask task each, one record per seed. Why JSON
lines, when batches pay, and what crosses the network: docs/design/sweeps.md.
"""

from __future__ import annotations

import importlib
import itertools
import json
import math
import os
import sys
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType
from typing import Any, TextIO

import numpy as np

from interact._io import atomic_open, atomic_write_text
from interact.errors import ConfigurationError
from interact.experiment import SeedClaim, SeededExperiment

__all__ = [
    "RECORDS_NAME",
    "SweepResult",
    "SweepStore",
    "SweepBatch",
    "SweepTask",
    "parse_parameter",
    "run_task",
    "summarize",
    "sweep",
]

RECORDS_NAME = "records.jsonl"
"""The store's file in a sweep's output folder."""


@dataclass(frozen=True)
class SweepTask:
    """One task: an experiment's seed and one value of each swept parameter."""

    experiment: str
    seed: int
    parameters: tuple[tuple[str, float], ...] = ()
    quick: bool = False

    @property
    def key(self) -> str:
        """The task's identity in the store and on the cluster."""
        parameters = ",".join(f"{name}={value!r}" for name, value in self.parameters)
        mode = "quick" if self.quick else "full"
        return f"{self.experiment}-{mode}-seed{self.seed}-{parameters}"


@dataclass(frozen=True)
class SweepBatch:
    """Tasks of one parameter point sent as one Dask task (the experiment's ``run_batch``)."""

    tasks: tuple[SweepTask, ...]

    @property
    def key(self) -> str:
        """The batch's identity on the cluster (the store keeps its tasks' keys)."""
        first, last = self.tasks[0], self.tasks[-1]
        return f"batch-{first.key}-to-seed{last.seed}-n{len(self.tasks)}"


def sweep_batches(tasks: Sequence[SweepTask], size: int) -> list[SweepBatch]:
    """Group ``tasks`` by parameter point, in order, into batches of at most ``size``."""
    points: dict[tuple[tuple[tuple[str, float], ...], bool], list[SweepTask]] = {}
    for task in tasks:
        points.setdefault((task.parameters, task.quick), []).append(task)
    return [
        SweepBatch(tuple(group[start : start + size]))
        for group in points.values()
        for start in range(0, len(group), size)
    ]


def sweep_tasks(
    experiment: str, seeds: Sequence[int], grid: Mapping[str, Sequence[float]], quick: bool
) -> list[SweepTask]:
    """Return the tasks of the product of ``seeds`` and the grid's values, in order."""
    names = sorted(grid)
    combinations = itertools.product(*(grid[name] for name in names)) if names else [()]
    return [
        SweepTask(
            experiment, seed, tuple(zip(names, (float(v) for v in values), strict=True)), quick
        )
        for values in combinations
        for seed in seeds
    ]


def run_task(task: SweepTask) -> dict[str, Any]:
    """Run one task (on a worker): the experiment's ``run_seed``; its record for the store."""
    module = experiment_module(task.experiment)
    started = time.perf_counter()
    run = module.run_seed(
        task.seed, quick=task.quick, keep_logs=False, progress=False, **dict(task.parameters)
    )
    return _record(task, run.cases, time.perf_counter() - started)


def _record(task: SweepTask, cases: Mapping[str, Any], seconds: float) -> dict[str, Any]:
    """One task's line of the store."""
    return {
        "task": task.key,
        "seed": task.seed,
        "parameters": dict(task.parameters),
        "cases": cases,
        "seconds": seconds,
    }


def run_batch_task(batch: SweepBatch) -> list[dict[str, Any]]:
    """Run one batch (on a worker): the experiment's ``run_batch``; a record per seed."""
    first = batch.tasks[0]
    module = experiment_module(first.experiment)
    started = time.perf_counter()
    per_seed = module.run_batch(
        [task.seed for task in batch.tasks], quick=first.quick, **dict(first.parameters)
    )
    seconds = (time.perf_counter() - started) / len(batch.tasks)
    return [
        _record(task, cases, seconds) | {"batch": len(batch.tasks)}
        for task, cases in zip(batch.tasks, per_seed, strict=True)
    ]


class SweepStore:
    """The JSON-lines store of a sweep's finished tasks (module docstring).

    Args:
        folder: The sweep's output folder (created if needed).
    """

    def __init__(self, folder: str | Path):
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.path = self.folder / RECORDS_NAME

    def records(self) -> dict[str, dict[str, Any]]:
        """Return the records by task key; a torn last line is dropped from the file."""
        if not self.path.exists():
            return {}
        found: dict[str, dict[str, Any]] = {}
        kept = 0
        with open(self.path, "rb") as handle:
            for line in handle:
                try:
                    record = json.loads(line)
                except ValueError:
                    break  # a torn last write: everything after it is dropped
                if not line.endswith(b"\n") or not isinstance(record, dict) or "task" not in record:
                    break
                found.setdefault(record["task"], record)
                kept += len(line)
        if kept != self.path.stat().st_size:
            with open(self.path, "r+b") as handle:
                handle.truncate(kept)
        return found

    def append(self, record: Mapping[str, Any]) -> None:
        """Write one record as one line, flushed and fsynced before returning."""
        line = json.dumps(record, default=_json_number) + "\n"
        with open(self.path, "a", encoding="utf-8") as handle:
            handle.write(line)
            handle.flush()
            os.fsync(handle.fileno())


@dataclass
class SweepResult:
    """What a sweep produced.

    Attributes:
        experiment: The experiment's name.
        folder: Its output folder.
        records: Every task's record, in task order.
        computed: How many tasks this call ran (the rest were in the store).
        summary: The summary document (``summary.json``).
        figures: The band plots by file stem.
    """

    experiment: str
    folder: Path
    records: list[dict[str, Any]]
    computed: int
    summary: dict[str, Any] = field(default_factory=dict)
    figures: dict[str, Any] = field(default_factory=dict)


def experiment_module(name: str) -> ModuleType:
    """Return ``interact.experiments.NAME`` (it must define ``run_seed`` and ``CLAIMS``).

    Raises:
        ConfigurationError: No such experiment, or one that cannot be swept.
    """
    try:
        module = importlib.import_module(f"interact.experiments.{name}")
    except ImportError as error:
        raise ConfigurationError("experiment", name, f"is not an experiment ({error})") from None
    run = getattr(module, "run", None)
    if not isinstance(getattr(run, "__self__", None), SeededExperiment):
        raise ConfigurationError("experiment", name, "is not judged over seeds: it cannot be swept")
    return module


def check_grid(module: ModuleType, grid: Mapping[str, Sequence[float]]) -> dict[str, list[float]]:
    """Check the swept parameters against the experiment's ``SWEEP_PARAMETERS``.

    An experiment may also define ``check_sweep_value(name, value)``, raising
    ConfigurationError for a value outside what its ``run_seed`` accepts; it is called on
    every value here, before any task runs.

    Raises:
        ConfigurationError: An unknown name (the message lists the known ones), no
            values, a value that is not a finite number or that the experiment refuses.
    """
    known: Mapping[str, str] = getattr(module, "SWEEP_PARAMETERS", {})
    checked: dict[str, list[float]] = {}
    for name, values in grid.items():
        if name not in known:
            listed = ", ".join(f"{k} ({v})" for k, v in known.items()) or "none"
            raise ConfigurationError(
                "--param", name, f"is not a parameter of this experiment: {listed}"
            )
        numbers = [float(v) for v in values]
        if not numbers or not all(math.isfinite(v) for v in numbers):
            raise ConfigurationError(f"--param {name}", values, "needs one or more finite numbers")
        check_value = getattr(module, "check_sweep_value", None)
        if callable(check_value):
            for value in numbers:
                check_value(name, value)
        checked[name] = numbers
    return checked


def sweep(
    experiment: str,
    seeds: Sequence[int],
    grid: Mapping[str, Sequence[float]] | None = None,
    *,
    quick: bool = False,
    out: str | Path | None = None,
    scheduler: str | None = None,
    workers: int | None = None,
    batch: int | None = None,
    progress: bool | TextIO = False,
) -> SweepResult:
    """Run ``experiment`` over ``seeds`` x the grid's values as Dask tasks; write the summary.

    Args:
        experiment: A module of :mod:`interact.experiments` judged over seeds.
        seeds: The seeds.
        grid: ``{parameter: values}`` among the experiment's ``SWEEP_PARAMETERS``.
        quick: The experiment's shortened run.
        out: The output folder (default ``results/sweep-NAME``); its store resumes.
        scheduler: A running scheduler's address; None starts a LocalCluster.
        workers: The LocalCluster's worker processes (default: the machine's cores).
        batch: Seeds per task (default the experiment's ``SWEEP_BATCH``, else 1); above
            1 the experiment must define ``run_batch`` (module docstring).
        progress: A progress line on stderr (True) or on this stream.

    Raises:
        ConfigurationError: A bad experiment, parameter, seed list, worker count or batch.
    """
    module = experiment_module(experiment)
    checked = check_grid(module, grid or {})
    size = check_batch(module, batch)
    if not seeds or any(not isinstance(s, int) or s < 0 for s in seeds):
        raise ConfigurationError("seeds", seeds, "must be one or more integers >= 0")
    if workers is not None and workers < 1:
        raise ConfigurationError("workers", workers, "must be >= 1")
    folder = Path(out if out is not None else f"results/sweep-{experiment}")
    store = SweepStore(folder)
    tasks = sweep_tasks(experiment, list(seeds), checked, quick)
    done = store.records()
    pending = [task for task in tasks if task.key not in done]
    units: Sequence[SweepTask | SweepBatch] = sweep_batches(pending, size) if size > 1 else pending
    computed = _compute(units, store, done, scheduler, workers, _stream(progress), experiment)
    records = [done[task.key] for task in tasks]
    result = SweepResult(experiment, folder, records, computed)
    result.summary = summarize(module.CLAIMS, records, checked)
    result.summary.update(
        experiment=experiment, quick=quick, seeds=list(seeds), grid=checked, tasks=len(tasks)
    )
    atomic_write_text(
        folder / "summary.json", json.dumps(result.summary, indent=2, default=_json_number) + "\n"
    )
    result.figures = band_figures(result.summary, checked)
    for stem, figure in result.figures.items():
        with atomic_open(folder / f"{stem}.png", "wb") as handle:
            figure.savefig(handle, format="png", dpi=110, bbox_inches="tight")
    return result


def check_batch(module: ModuleType, batch: int | None) -> int:
    """Return the seeds per task: ``batch``, else the experiment's ``SWEEP_BATCH``, else 1.

    Raises:
        ConfigurationError: A batch below 1, or above 1 for an experiment without
            ``run_batch``.
    """
    size = batch if batch is not None else getattr(module, "SWEEP_BATCH", 1)
    if not isinstance(size, int) or size < 1:
        raise ConfigurationError("batch", batch, "must be an integer >= 1")
    if size > 1 and not callable(getattr(module, "run_batch", None)):
        raise ConfigurationError(
            "batch", batch, "must be 1: this experiment runs its seeds one task each"
        )
    return size


def _compute(
    pending: Sequence[SweepTask | SweepBatch],
    store: SweepStore,
    done: dict[str, dict[str, Any]],
    scheduler: str | None,
    workers: int | None,
    stream: TextIO | None,
    name: str,
) -> int:
    """Run the pending tasks or batches on the cluster; write each record once as it arrives."""
    if not pending:
        return 0
    from distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler is None:
        cluster = LocalCluster(
            n_workers=workers or max(1, len(os.sched_getaffinity(0))),
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
        )
    client = Client(scheduler if scheduler is not None else cluster)
    total = sum(len(unit.tasks) if isinstance(unit, SweepBatch) else 1 for unit in pending)
    progress = _Progress(name, total, stream)
    try:
        futures = [
            client.submit(
                run_batch_task if isinstance(unit, SweepBatch) else run_task,
                unit,
                key=unit.key,
                pure=False,
            )
            for unit in pending
        ]
        for future in as_completed(futures):
            result = future.result()
            for record in result if isinstance(result, list) else [result]:
                if record["task"] not in done:
                    store.append(record)
                    done[record["task"]] = record
                progress.tick()
    finally:
        progress.close()
        client.close()
        if cluster is not None:
            cluster.close()
    return total


# ------------------------------------------------------------------ summary


def summarize(
    claims: Sequence[SeedClaim],
    records: Sequence[Mapping[str, Any]],
    grid: Mapping[str, Sequence[float]],
) -> dict[str, Any]:
    """Return the summary: per claim the fraction of tasks it holds on; per metric its band."""
    claim_rows = []
    for claim in claims:
        values = [_claim_value(claim, record["cases"]) for record in records]
        holding = [claim.holds_on(v) for v in values]
        per_value = {
            name: {
                repr(value): _fraction(
                    h
                    for h, r in zip(holding, records, strict=True)
                    if r["parameters"].get(name) == value
                )
                for value in values_of
            }
            for name, values_of in grid.items()
        }
        claim_rows.append(
            {
                "claim": claim.text,
                "fraction_holding": _fraction(holding),
                "per_parameter": per_value,
                "value_band": _band(values),
                "value_band_per_parameter": {
                    name: {
                        repr(value): _band(
                            v
                            for v, r in zip(values, records, strict=True)
                            if r["parameters"].get(name) == value
                        )
                        for value in values_of
                    }
                    for name, values_of in grid.items()
                },
                "bound": claim.bound,
                "comparison": claim.comparison,
            }
        )
    metrics: dict[str, dict[str, Any]] = {}
    cases = sorted({case for record in records for case in record["cases"]})
    for case in cases:
        names = sorted({m for record in records for m in record["cases"].get(case, {})})
        for name in names:
            values = [record["cases"].get(case, {}).get(name, math.nan) for record in records]
            entry: dict[str, Any] = {"all": _band(values)}
            for parameter, values_of in grid.items():
                entry[parameter] = {
                    repr(value): _band(
                        v
                        for v, r in zip(values, records, strict=True)
                        if r["parameters"].get(parameter) == value
                    )
                    for value in values_of
                }
            metrics[f"{case}.{name}"] = entry
    return {"claims": claim_rows, "metrics": metrics}


def band_figures(summary: Mapping[str, Any], grid: Mapping[str, Sequence[float]]) -> dict[str, Any]:
    """Return one figure per swept parameter: each claim's value, median and 5-95 % band."""
    from matplotlib.figure import Figure

    figures: dict[str, Any] = {}
    claims = summary["claims"]
    axes_names: list[str | None] = [*grid] or [None]
    for parameter in axes_names:
        rows = len(claims)
        figure = Figure(figsize=(7.5, max(2.2 * rows, 3.0)))
        axes = figure.subplots(rows, 1, squeeze=False)[:, 0]
        for ax, claim in zip(axes, claims, strict=True):
            if parameter is None:
                band = claim["value_band"]
                ax.errorbar(
                    [0],
                    [band["median"]],
                    yerr=[[band["median"] - band["p05"]], [band["p95"] - band["median"]]],
                    fmt="o",
                )
                ax.set_xticks([])
            else:
                xs = list(grid[parameter])
                bands = [claim["value_band_per_parameter"][parameter][repr(x)] for x in xs]
                medians = [b["median"] for b in bands]
                ax.fill_between(
                    xs,
                    [b["p05"] for b in bands],
                    [b["p95"] for b in bands],
                    alpha=0.3,
                    label="5-95 %",
                )
                ax.plot(xs, medians, "o-", label="median")
                ax.set_xlabel(parameter)
            ax.axhline(claim["bound"], color="grey", ls="--", lw=0.8, label="bound")
            ax.set_title(
                f"{claim['claim'][:90]} (holds on {100 * (claim['fraction_holding'] or 0):.0f} %)",
                fontsize="small",
            )
        axes[0].legend(fontsize="small", loc="best")
        figure.tight_layout()
        figures[f"sweep_{parameter or 'seeds'}"] = figure
    return figures


def _claim_value(claim: SeedClaim, cases: Mapping[str, Any]) -> float:
    try:
        return float(claim.value(_numbers(cases)))
    except (KeyError, TypeError, ValueError, ZeroDivisionError):
        return math.nan


def _numbers(cases: Mapping[str, Any]) -> dict[str, dict[str, float]]:
    """Return the cases with JSON's nulls back as infinities (``_json_number`` wrote them)."""
    return {
        case: {k: (math.inf if v is None else float(v)) for k, v in metrics.items()}
        for case, metrics in cases.items()
    }


def _fraction(flags: Iterable[bool]) -> float | None:
    listed = list(flags)
    return sum(listed) / len(listed) if listed else None


def _band(values: Iterable[float]) -> dict[str, float | None]:
    finite = np.array([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    if finite.size == 0:
        return {"median": None, "p05": None, "p95": None, "n": 0}
    low, median, high = np.percentile(finite, [5.0, 50.0, 95.0])
    return {"median": float(median), "p05": float(low), "p95": float(high), "n": int(finite.size)}


def _json_number(value: Any) -> Any:
    if isinstance(value, (np.floating, np.integer)):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    raise TypeError(f"not JSON: {type(value).__name__}")


def _stream(progress: bool | TextIO) -> TextIO | None:
    if progress is True:
        return sys.stderr
    return progress or None


class _Progress:
    """``[sweep NAME] k/n tasks, r task/s, ETA s`` on one line of a stream."""

    def __init__(self, name: str, total: int, stream: TextIO | None):
        self.name, self.total, self.stream = name, total, stream
        self.done = 0
        self.started = time.perf_counter()

    def tick(self) -> None:
        self.done += 1
        if self.stream is None:
            return
        elapsed = time.perf_counter() - self.started
        rate = self.done / elapsed if elapsed > 0 else 0.0
        eta = (self.total - self.done) / rate if rate > 0 else math.inf
        self.stream.write(
            f"\r[sweep {self.name}] {self.done}/{self.total} tasks, {rate:.2f} task/s, "
            f"ETA {eta:.0f} s"
        )
        self.stream.flush()

    def close(self) -> None:
        if self.stream is not None and self.done:
            self.stream.write("\n")
            self.stream.flush()


def parse_parameter(text: str) -> tuple[str, list[float]]:
    """Parse ``--param key=v1,v2``; raise ConfigurationError naming the form it accepts."""
    name, sep, values = text.partition("=")
    try:
        numbers = [float(v) for v in values.split(",") if v.strip()]
    except ValueError:
        numbers = []
    if not sep or not name.strip() or not numbers:
        raise ConfigurationError("--param", text, "must be NAME=V1,V2,... with numbers")
    return name.strip(), numbers
