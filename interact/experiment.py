"""What an experiment returns, how its claims are judged over seeds, and how results are written.

Every module in ``experiments/`` exposes ``run(quick=False, progress=False, seed=None,
seeds=None, workers=None) -> Result`` and ``main(argv=None)``, and one module-level
``run_seed(seed, *, quick, keep_logs, progress) -> SeedRun`` that builds everything from
scratch for one seed and returns plain data: each case's metrics, and the logs only when
``keep_logs``. :func:`run_over_seeds` calls it for every seed in fresh worker processes
(``workers=1``: in-process), so the numbers do not depend on the worker count. A seed
fixes every random draw of one repetition of the whole experiment; each experiment's
docstring says what its seeds draw. ``--quick`` runs :data:`QUICK_SEEDS` seeds, the
full run :data:`FULL_SEEDS`; the *showcase* seed (the first, or ``--seed``) also keeps
its logs for the figures and the replay.

A :class:`SeedClaim` is a per-seed value (a function of that seed's case metrics), a
comparison with a fixed bound, and the fraction ``p`` of seeds on which it must hold
(:data:`EVERY_SEED` 1, :data:`MOST_SEEDS` 0.8, :data:`HALF_OF_SEEDS` 0.5). Judged over
``n`` seeds it becomes a :class:`Claim` whose ``value`` is the ``ceil(p n)``-th best
per-seed value, so ``holds`` is exactly "holds on at least ``p`` of the seeds"; a NaN
seed counts as not holding.

``metrics.json`` (DESIGN.md's contract): ``experiment``; ``cases`` (``{CASE: {METRIC:
median over seeds}}``, NaN seeds left out); ``claims`` (each ``claim``, ``holds``,
``value``, ``bound``, ``comparison``, ``required_fraction``, ``statistic``,
``fraction_holding``, ``seed_values``); ``parameters`` (with ``seed`` and ``seeds``);
``seeds``; ``showcase_seed``; ``case_spread`` (``{CASE: {METRIC: {median, p05, p95, min,
max}}}``, per-seed values, never interpolated); ``case_seeds`` (``{CASE: {METRIC: [one
per seed]}}``). Non-finite numbers are written as ``null``. The document in full and
why claims compare per-seed values: docs/design/experiments-and-claims.md.
"""

from __future__ import annotations

import argparse
import inspect
import json
import math
import multiprocessing
import os
import sys
import textwrap
import time
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, Protocol

import numpy as np

from interact._io import atomic_open, atomic_write_text
from interact.errors import ConfigurationError, InteractError
from interact.log import Log
from interact.loop import progress_label

__all__ = [
    "ALL_CLAIMS_HOLD",
    "EVERY_SEED",
    "FULL_SEEDS",
    "HALF_OF_SEEDS",
    "MOST_SEEDS",
    "QUICK_SEEDS",
    "SOME_CLAIMS_FAIL",
    "Cases",
    "Claim",
    "Replay",
    "Result",
    "SeedClaim",
    "SeedRun",
    "SeededExperiment",
    "Showcase",
    "default_workers",
    "experiment_main",
    "parse_seeds",
    "resolve_seeds",
    "run_over_seeds",
    "run_seeds",
    "write_result",
]

ALL_CLAIMS_HOLD = 0
SOME_CLAIMS_FAIL = 3
BAD_USAGE = 2

QUICK_SEEDS = 5
"""Seeds of a ``--quick`` run."""
FULL_SEEDS = 20
"""Seeds of a full run."""
EVERY_SEED = 1.0
"""The claim must hold on every seed (its value: the worst seed)."""
MOST_SEEDS = 0.8
"""The claim must hold on at least 80 % of the seeds (4 of 5, 16 of 20)."""
HALF_OF_SEEDS = 0.5
"""The claim must hold on at least half of the seeds (its value: the median)."""

Cases = dict[str, dict[str, float]]
"""Metrics per case: ``{case: {metric: number}}``."""

Comparison = Literal["at_most", "at_least"]


# ----------------------------------------------------------------- claims


@dataclass(frozen=True)
class Claim:
    """One claim of a paper, checked on the numbers of a run (over seeds, when judged so).

    Attributes:
        claim: The claim in words, with the quantity, the comparison and, when judged
            over seeds, the statistic and the seed count.
        holds: Whether the numbers bear it out.
        value: The measured quantity (over seeds: the statistic of :class:`SeedClaim`).
        bound: What it was compared with.
        comparison: ``"at_most"`` (``value <= bound``) or ``"at_least"``.
        required_fraction: Over seeds: the fraction of seeds on which it must hold.
        statistic: Over seeds: which per-seed value ``value`` is ("4th smallest of 5").
        fraction_holding: Over seeds: the fraction of seeds on which it holds.
        seed_values: Over seeds: the per-seed values, in the run's seed order.
        reason: The experiment's one-line account of why the claim may not hold
            (empty when it gives none).
    """

    claim: str
    holds: bool
    value: float
    bound: float
    comparison: Comparison | None = None
    required_fraction: float | None = None
    statistic: str | None = None
    fraction_holding: float | None = None
    seed_values: tuple[float, ...] = ()
    reason: str = ""

    @classmethod
    def at_most(cls, claim: str, value: float, bound: float) -> Claim:
        """Return a single-run claim that ``value <= bound``."""
        return cls(claim, bool(value <= bound), float(value), float(bound), "at_most")

    @classmethod
    def at_least(cls, claim: str, value: float, bound: float) -> Claim:
        """Return a single-run claim that ``value >= bound``."""
        return cls(claim, bool(value >= bound), float(value), float(bound), "at_least")

    def as_dict(self) -> dict[str, Any]:
        """Return the JSON form: DESIGN.md's four keys, plus the seed keys when judged so."""
        entry: dict[str, Any] = {
            "claim": self.claim,
            "holds": self.holds,
            "value": _finite_or_none(self.value),
            "bound": _finite_or_none(self.bound),
        }
        if self.seed_values:
            entry.update(
                comparison=self.comparison,
                required_fraction=self.required_fraction,
                statistic=self.statistic,
                fraction_holding=self.fraction_holding,
                seed_values=[_finite_or_none(v) for v in self.seed_values],
            )
        if self.reason:
            entry["reason"] = self.reason
        return entry


@dataclass(frozen=True)
class SeedClaim:
    """A paper's claim judged over seeds: a per-seed value, a fixed bound, a fraction.

    Attributes:
        text: The claim in words, with the quantity and its unit; the statistic and
            the seed count are appended when it is judged.
        value: The per-seed value, from one seed's case metrics.
        bound: The bound, the same for every seed (write a claim about two quantities
            of a seed as their ratio or difference against a constant).
        comparison: ``"at_most"`` or ``"at_least"``.
        fraction: The fraction of seeds on which it must hold, in (0, 1].
        reason: Where the simulation is known to disagree, why, in one line (the
            report shows it beside a claim that does not hold).
    """

    text: str
    value: Callable[[Cases], float]
    bound: float
    comparison: Comparison
    fraction: float = MOST_SEEDS
    reason: str = ""

    def __post_init__(self) -> None:
        if self.comparison not in ("at_most", "at_least"):
            raise ConfigurationError("comparison", self.comparison, "use 'at_most' or 'at_least'")
        if not (isinstance(self.fraction, (int, float)) and 0.0 < self.fraction <= 1.0):
            raise ConfigurationError(
                "fraction", self.fraction, "must be in (0, 1]: EVERY_SEED, MOST_SEEDS, ..."
            )
        if not math.isfinite(self.bound):
            raise ConfigurationError("bound", self.bound, "must be a finite number")

    @classmethod
    def at_most(
        cls,
        text: str,
        value: Callable[[Cases], float],
        bound: float,
        on: float = MOST_SEEDS,
        reason: str = "",
    ) -> SeedClaim:
        """Return a claim that the per-seed value is ``<= bound`` on a fraction ``on``."""
        return cls(text, value, float(bound), "at_most", on, reason)

    @classmethod
    def at_least(
        cls,
        text: str,
        value: Callable[[Cases], float],
        bound: float,
        on: float = MOST_SEEDS,
        reason: str = "",
    ) -> SeedClaim:
        """Return a claim that the per-seed value is ``>= bound`` on a fraction ``on``."""
        return cls(text, value, float(bound), "at_least", on, reason)

    def holds_on(self, value: float) -> bool:
        """Whether one seed's value satisfies the comparison (NaN never does)."""
        if self.comparison == "at_most":
            return bool(value <= self.bound)
        return bool(value >= self.bound)

    def judge(self, seed_cases: Sequence[Cases]) -> Claim:
        """Judge the claim on the case metrics of each seed (in the run's seed order)."""
        if not seed_cases:
            raise ConfigurationError("seed_cases", seed_cases, "needs the metrics of >= 1 seed")
        values = tuple(float(self.value(cases)) for cases in seed_cases)
        n = len(values)
        k = required_seeds(self.fraction, n)
        holding = sum(self.holds_on(v) for v in values)
        statistic = order_statistic(values, k, best_low=self.comparison == "at_most")
        return Claim(
            f"{self.text} [{self.describe(n)}]",
            holding >= k,
            statistic,
            self.bound,
            self.comparison,
            self.fraction,
            _statistic_name(k, n, self.comparison),
            holding / n,
            values,
            self.reason,
        )

    def describe(self, n: int) -> str:
        """Return the statistic in words for ``n`` seeds: ``"on >= 80 % of 5 seeds"``."""
        if self.fraction == EVERY_SEED:
            return f"on every one of {n} seeds" if n > 1 else "on 1 seed"
        if self.fraction == HALF_OF_SEEDS:
            return f"median of {n} seeds"
        return f"on >= {100.0 * self.fraction:g} % of {n} seeds"


def required_seeds(fraction: float, n: int) -> int:
    """Return ``ceil(fraction n)``: on how many of ``n`` seeds a claim must hold (>= 1)."""
    return max(1, math.ceil(fraction * n - 1e-9))


def order_statistic(values: Sequence[float], k: int, best_low: bool) -> float:
    """Return the k-th best of ``values`` (1-based): k-th smallest if ``best_low``.

    NaN ranks worst, so the statistic is NaN only when fewer than ``k`` values are numbers.
    """
    array = np.asarray(values, dtype=float)
    ordered = np.sort(array if best_low else -array)  # NaN sorts last
    chosen = float(ordered[k - 1])
    return chosen if best_low else -chosen


def _statistic_name(k: int, n: int, comparison: Comparison) -> str:
    side = "smallest" if comparison == "at_most" else "largest"
    if n == 1:
        return "the one seed's value"
    if k == n:
        return f"{'largest' if comparison == 'at_most' else 'smallest'} of {n} (the worst seed)"
    return f"{_ordinal(k)} {side} of {n}"


def _ordinal(k: int) -> str:
    suffix = "th" if 10 <= k % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(k % 10, "th")
    return f"{k}{suffix}"


# ----------------------------------------------------------------- results


@dataclass(frozen=True)
class Replay:
    """What a 3-D replay needs: the robot, the log of one case and its obstacles.

    Attributes:
        robot: The robot drawn (an :class:`~interact.robot.Robot`).
        log: The case's log.
        environment: Its obstacles, or None.
        q_signal: The robot's configuration series (a mounted plant's arm:
            ``"true.arm.q"``).
        force_signals: ``(contact point, contact force)`` series in the world x-z plane
            (``(N, 2)``) or, from a spatial scene, in the world (``(N, 3)``, the same
            names), or None for no force arrow (a mounted plant's arm:
            ``("true.arm.contact_point", "true.arm.contact_force")``).
        attachments: Robots carried by ``robot``, posed from their signals
            (:class:`interact.viz.Attachment`, e.g. ``Attachment.mounted(rig_robot)``).
    """

    robot: Any
    log: Log
    environment: Any = None
    q_signal: str = "true.q"
    force_signals: tuple[str, str] | None = ("true.contact_point", "true.contact_force")
    attachments: tuple[Any, ...] = ()


@dataclass
class Result:
    """The outcome of one experiment run, over one or several seeds.

    Attributes:
        experiment: The experiment's name (the module name).
        cases: Metrics per case: ``{case: {metric: number}}``; over seeds, the median.
        claims: The paper's claims checked on these numbers.
        logs: The log of each case (of the showcase seed).
        figures: Matplotlib figures by file stem.
        replay: An optional replay for the HTML export.
        parameters: The parameters used, with where each came from.
        seed_cases: The case metrics of each seed (empty for a single-run result).
        showcase_seed: The seed whose logs, figures and replay are kept.
    """

    experiment: str
    cases: Cases = field(default_factory=dict)
    claims: list[Claim] = field(default_factory=list)
    logs: dict[str, Log] = field(default_factory=dict)
    figures: dict[str, Any] = field(default_factory=dict)
    replay: Replay | None = None
    parameters: dict[str, Any] = field(default_factory=dict)
    seed_cases: dict[int, Cases] = field(default_factory=dict)
    showcase_seed: int | None = None

    @property
    def all_claims_hold(self) -> bool:
        """True if every claim holds."""
        return all(claim.holds for claim in self.claims)

    @property
    def seeds(self) -> list[int]:
        """The seeds run, in order."""
        return list(self.seed_cases)

    def across_seeds(self, case: str, metric: str) -> np.ndarray:
        """Return one metric of one case on every seed (NaN where a seed lacks it)."""
        if case not in self.cases:
            raise ConfigurationError("case", case, f"choose from {sorted(self.cases)}")
        return np.array(
            [cases.get(case, {}).get(metric, math.nan) for cases in self.seed_cases.values()]
        )

    def metrics(self) -> dict[str, Any]:
        """Return the ``metrics.json`` document (module docstring)."""
        document: dict[str, Any] = {
            "experiment": self.experiment,
            "cases": {
                case: {name: _finite_or_none(value) for name, value in metrics.items()}
                for case, metrics in self.cases.items()
            },
            "claims": [claim.as_dict() for claim in self.claims],
            "parameters": self.parameters,
        }
        if self.seed_cases:
            document["seeds"] = self.seeds
            document["showcase_seed"] = self.showcase_seed
            document["case_spread"] = {
                case: {
                    name: {k: _finite_or_none(v) for k, v in spread(self.across_seeds(case, name))}
                    for name in metrics
                }
                for case, metrics in self.cases.items()
            }
            document["case_seeds"] = {
                case: {
                    name: [_finite_or_none(v) for v in self.across_seeds(case, name)]
                    for name in metrics
                }
                for case, metrics in self.cases.items()
            }
        return document


def spread(values: Iterable[float]) -> list[tuple[str, float]]:
    """Median, 5 % and 95 % points, min and max of ``values`` (NaN left out; all NaN: NaN).

    The 5 % and 95 % points are values of the sample (inverted empirical CDF).
    """
    array = np.asarray(list(values), dtype=float)
    array = array[~np.isnan(array)]
    if array.size == 0:
        return [(name, math.nan) for name in ("median", "p05", "p95", "min", "max")]
    p05, p95 = np.percentile(array, [5.0, 95.0], method="inverted_cdf")
    return [
        ("median", float(np.median(array))),
        ("p05", float(p05)),
        ("p95", float(p95)),
        ("min", float(np.min(array))),
        ("max", float(np.max(array))),
    ]


def _finite_or_none(value: float) -> float | None:
    value = float(value)
    return value if math.isfinite(value) else None


def median_cases(seed_cases: Sequence[Cases]) -> Cases:
    """Return the median over seeds of every metric of every case (NaN seeds left out)."""
    names: dict[str, dict[str, None]] = {}
    for cases in seed_cases:
        for case, metrics in cases.items():
            names.setdefault(case, {}).update(dict.fromkeys(metrics))
    result: Cases = {}
    for case, keys in names.items():
        result[case] = {}
        for name in keys:
            values = np.array([c.get(case, {}).get(name, math.nan) for c in seed_cases])
            values = values[~np.isnan(values)]
            result[case][name] = float(np.median(values)) if values.size else math.nan
    return result


# ----------------------------------------------------------------- running seeds


@dataclass(frozen=True)
class SeedRun:
    """What one seed's run returns to the parent process: plain, picklable data.

    Attributes:
        cases: Metrics per case, numbers only.
        logs: The logs of each case, only when asked to keep them (the showcase seed).
        extras: Anything else picklable the figures need (e.g. a replanner's events).
    """

    cases: Cases
    logs: dict[str, Log] = field(default_factory=dict)
    extras: dict[str, Any] = field(default_factory=dict)


class PerSeed(Protocol):
    """An experiment's per-seed run (a module-level function, so that it pickles)."""

    def __call__(self, seed: int, *, quick: bool, keep_logs: bool, progress: bool) -> SeedRun:
        """Run every case of the experiment on ``seed`` from scratch."""
        ...


@dataclass(frozen=True)
class Showcase:
    """What is drawn from the showcase seed: figures (by file stem), a replay, parameters.

    ``parameters`` (e.g. that seed's replanner events) join the result's parameters.
    """

    figures: dict[str, Any] = field(default_factory=dict)
    replay: Replay | None = None
    parameters: dict[str, Any] = field(default_factory=dict)


def default_workers() -> int:
    """Return the number of CPU cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def resolve_seeds(
    seed: int | None, seeds: int | Sequence[int] | None, quick: bool
) -> tuple[list[int], int]:
    """Return the seeds to run and the showcase seed.

    Args:
        seed: With a count (or no ``seeds``), the first seed (default 0); with an
            explicit sequence, the showcase seed, one of them (default: the first).
        seeds: A count (seeds ``seed .. seed + count - 1``), an explicit sequence of
            distinct seeds >= 0, or None for :data:`QUICK_SEEDS` / :data:`FULL_SEEDS`.
        quick: Which default count applies.

    Raises:
        ConfigurationError: A count < 1, a negative or repeated seed, or a showcase seed
            that is not among the seeds.
    """
    if seed is not None and not _is_seed(seed):
        raise ConfigurationError("seed", seed, "must be an integer >= 0")
    if seeds is None:
        seeds = QUICK_SEEDS if quick else FULL_SEEDS
    if isinstance(seeds, int) and not isinstance(seeds, bool):
        if seeds < 1:
            raise ConfigurationError("seeds", seeds, "a count must be >= 1 (e.g. 5, or 0:20)")
        first = 0 if seed is None else seed
        return list(range(first, first + seeds)), first
    listed = list(seeds) if not isinstance(seeds, bool) else []
    if not listed or not all(_is_seed(s) for s in listed):
        raise ConfigurationError("seeds", seeds, "must be a count >= 1 or seeds >= 0 (e.g. 0:20)")
    if len(set(listed)) != len(listed):
        raise ConfigurationError("seeds", seeds, "each seed must appear once")
    showcase = listed[0] if seed is None else seed
    if showcase not in listed:
        raise ConfigurationError(
            "seed", seed, f"the showcase seed must be one of the seeds {listed}; drop --seed"
        )
    return listed, showcase


def _is_seed(value: object) -> bool:
    return bool(isinstance(value, (int, np.integer)) and not isinstance(value, bool) and value >= 0)


def parse_seeds(text: str) -> int | list[int]:
    """Parse ``--seeds``: a count ``"5"``, a range ``"0:20"`` (0..19) or a list ``"1,4,9"``.

    Raises:
        ConfigurationError: Text that is none of those, naming the forms it accepts.
    """
    forms = "give a count like 5, a range like 0:20 or a list like 1,4,9"
    try:
        numbers = [int(part) for part in text.replace(":", ",").split(",")]
    except ValueError:
        raise ConfigurationError("--seeds", text, forms) from None
    if ":" in text:
        if len(numbers) != 2 or not 0 <= numbers[0] < numbers[1]:
            raise ConfigurationError("--seeds", text, f"a range A:B needs 0 <= A < B; {forms}")
        return list(range(numbers[0], numbers[1]))
    if "," in text:
        return numbers
    if numbers[0] < 1:
        raise ConfigurationError("--seeds", text, f"a count must be >= 1; {forms}")
    return numbers[0]


def run_seeds(
    per_seed: PerSeed,
    seeds: Sequence[int],
    *,
    quick: bool,
    showcase: int,
    workers: int | None = None,
    progress: bool = False,
    name: str = "",
) -> dict[int, SeedRun]:
    """Run ``per_seed`` on every seed, in parallel, and return the runs in seed order.

    Args:
        per_seed: The experiment's per-seed run (module-level, so that it pickles).
        seeds: The seeds.
        quick: Passed to ``per_seed``.
        showcase: The seed that keeps its logs.
        workers: Processes; None for every core (at most one per seed); 1 runs in this
            process, with the loop's progress bars when ``progress``.
        progress: One line on stderr per finished seed (and bars when in-process).
        name: The experiment's name, for the progress lines.

    Raises:
        ConfigurationError: ``workers`` < 1.
        Exception: The first seed's failure, with a note naming the seed.
    """
    if workers is not None and not (
        isinstance(workers, int) and not isinstance(workers, bool) and workers >= 1
    ):
        raise ConfigurationError("workers", workers, "must be an integer >= 1 (1: in-process)")
    count = min(workers or default_workers(), len(seeds))
    order = [showcase] + [s for s in seeds if s != showcase]  # the showcase first
    report = _Progress(name, len(order), progress)
    report.start(count)
    runs: dict[int, SeedRun] = {}
    if count == 1:
        expected = None  # the runs of a seed: known from the first one on
        for seed in order:
            with (
                report.failure_named(seed),
                progress_label(f"{report.name} seed {seed}", expected) as runs_of_seed,
            ):
                runs[seed] = _run_one(per_seed, seed, quick, seed == showcase, progress)
            expected = runs_of_seed.started or None
            report.done(seed)
    else:
        context = _pool_context(per_seed)
        with ProcessPoolExecutor(max_workers=count, mp_context=context) as pool:
            pending: dict[Future[SeedRun], int] = {
                pool.submit(_run_one, per_seed, seed, quick, seed == showcase, False): seed
                for seed in order
            }
            try:
                while pending:
                    finished, _ = wait(pending, return_when=FIRST_COMPLETED)
                    for future in finished:
                        seed = pending.pop(future)
                        with report.failure_named(seed):
                            runs[seed] = future.result()
                        report.done(seed)
            except BaseException:
                pool.shutdown(wait=True, cancel_futures=True)
                raise
    return {seed: runs[seed] for seed in seeds}


def _pool_context(per_seed: PerSeed) -> multiprocessing.context.BaseContext:
    """Return how seed pools start processes: a fork server where there is one, else spawn.

    Both start every worker from a fresh interpreter, never from this process's state
    (a seed's numbers do not depend on what ran before it). The fork server imports the
    library (and the first experiment) once per session and forks each worker from
    there, so a pool starts in milliseconds instead of paying the imports in every
    worker.
    """
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("spawn")
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload([*_LIBRARY_MODULES, per_seed.__module__])
    return context


_LIBRARY_MODULES = [
    "interact",
    "interact.experiment",
    "interact.sim",
    "interact.sim.arm_kernel",
    "interact.control",
    "interact.estimation",
    "interact.planning",
    "interact.gripper",
    "interact.fuzzy",
]


def _run_one(per_seed: PerSeed, seed: int, quick: bool, keep_logs: bool, progress: bool) -> SeedRun:
    run = per_seed(seed, quick=quick, keep_logs=keep_logs, progress=progress)
    if not isinstance(run, SeedRun):
        raise ConfigurationError("per_seed", per_seed, f"must return a SeedRun, not {type(run)}")
    return SeedRun(_plain_cases(run.cases, seed), run.logs if keep_logs else {}, run.extras)


def _plain_cases(cases: Mapping[str, Mapping[str, Any]], seed: int) -> Cases:
    plain: Cases = {}
    for case, metrics in cases.items():
        plain[case] = {}
        for name, value in metrics.items():
            if isinstance(value, (str, bytes, bool)) or not isinstance(
                value, (int, float, np.integer, np.floating)
            ):
                raise ConfigurationError(
                    f"cases[{case!r}][{name!r}] of seed {seed}", value, "must be a number"
                )
            plain[case][name] = float(value)
    return plain


class _Progress:
    """One line on stderr per finished seed: which experiment, which seed, how many done."""

    def __init__(self, name: str, total: int, enabled: bool):
        self.name, self.total, self.enabled = name or "experiment", total, enabled
        self.finished = 0
        self.started = time.perf_counter()

    @contextmanager
    def failure_named(self, seed: int) -> Iterator[None]:
        """Say on stderr which seed failed, then let its exception through."""
        try:
            yield
        except Exception:
            print(f"{self.name}: seed {seed} failed", file=sys.stderr, flush=True)
            raise

    def start(self, workers: int) -> None:
        """Say how many seeds run on how many processes."""
        if self.enabled:
            where = "in this process" if workers == 1 else f"on {workers} processes"
            print(f"{self.name}: {self.total} seeds {where}", file=sys.stderr, flush=True)

    def done(self, seed: int) -> None:
        """Say which seed finished, how many are done, and when the rest should be."""
        self.finished += 1
        if self.enabled:
            elapsed = time.perf_counter() - self.started
            left = elapsed / self.finished * (self.total - self.finished)
            print(
                f"{self.name}: seed {seed} done ({self.finished}/{self.total}, {elapsed:.0f} s"
                f", about {left:.0f} s left)",
                file=sys.stderr,
                flush=True,
            )


def run_over_seeds(
    name: str,
    per_seed: PerSeed,
    claims: Sequence[SeedClaim],
    *,
    quick: bool = False,
    seed: int | None = None,
    seeds: int | Sequence[int] | None = None,
    workers: int | None = None,
    progress: bool = False,
    parameters: Mapping[str, Any] | None = None,
    showcase: Callable[[SeedRun], Showcase] | None = None,
    view: Any = None,
) -> Result:
    """Run an experiment on every seed and judge its claims over the seeds.

    Args:
        name: The experiment's name.
        per_seed: Its per-seed run.
        claims: Its claims.
        quick: The shortened run (and :data:`QUICK_SEEDS` seeds by default).
        seed: The first or the showcase seed (:func:`resolve_seeds`).
        seeds: A count or the seeds (:func:`resolve_seeds`).
        workers: Processes (:func:`run_seeds`).
        progress: Progress lines on stderr.
        parameters: The experiment's parameters; ``seed`` and ``seeds`` are added.
        showcase: Builds the figures and the replay from the showcase seed's run.
        view: A live view of the showcase seed's runs: an
            :class:`interact.loop.LiveViewer`, or a factory ``plant -> viewer`` such as
            :class:`interact.viz.LiveSession`, set with :func:`interact.loop.viewing`
            around that seed. The showcase seed then runs first, alone, in this process
            (every ``interact.loop.run`` of its cases streams to the view), and the other
            seeds after it on ``workers`` processes, unviewed. The numbers are those of
            a run without a view. None: no view.

    Returns:
        The Result: median cases, per-seed cases, claims judged over the seeds, and the
        showcase seed's logs, figures and replay.
    """
    chosen, showcase_seed = resolve_seeds(seed, seeds, quick)
    if view is None:
        runs = run_seeds(
            per_seed,
            chosen,
            quick=quick,
            showcase=showcase_seed,
            workers=workers,
            progress=progress,
            name=name,
        )
    else:
        runs = _run_viewed(per_seed, chosen, showcase_seed, view, quick, workers, progress, name)
    seed_cases = {s: run.cases for s, run in runs.items()}
    ordered = list(seed_cases.values())
    shown = showcase(runs[showcase_seed]) if showcase is not None else Showcase()
    return Result(
        name,
        median_cases(ordered),
        [claim.judge(ordered) for claim in claims],
        runs[showcase_seed].logs,
        shown.figures,
        shown.replay,
        {**(parameters or {}), "seed": showcase_seed, "seeds": chosen, **shown.parameters},
        seed_cases,
        showcase_seed,
    )


class _WithoutLogs:
    """``per_seed`` that never keeps logs (the showcase seed ran apart, viewed).

    Picklable like ``per_seed``; ``__module__`` is its module, which the seed pool's
    fork server imports ahead.
    """

    def __init__(self, per_seed: PerSeed):
        self.per_seed = per_seed
        self.__module__ = per_seed.__module__

    def __call__(self, seed: int, *, quick: bool, keep_logs: bool, progress: bool) -> SeedRun:
        return self.per_seed(seed, quick=quick, keep_logs=False, progress=progress)


def _run_viewed(
    per_seed: PerSeed,
    seeds: Sequence[int],
    showcase: int,
    view: Any,
    quick: bool,
    workers: int | None,
    progress: bool,
    name: str,
) -> dict[int, SeedRun]:
    """Run the showcase seed in this process under ``viewing(view)``, then the others."""
    from interact.loop import viewing

    if progress:
        print(
            f"{name or 'experiment'}: seed {showcase} in this process, streamed to the live view",
            file=sys.stderr,
            flush=True,
        )
    with _Progress(name, 1, False).failure_named(showcase), viewing(view):
        runs = {showcase: _run_one(per_seed, showcase, quick, True, progress)}
    rest = [s for s in seeds if s != showcase]
    if rest:
        runs.update(
            run_seeds(
                _WithoutLogs(per_seed),
                rest,
                quick=quick,
                showcase=rest[0],
                workers=workers,
                progress=progress,
                name=name,
            )
        )
    return {seed: runs[seed] for seed in seeds}


@dataclass(frozen=True)
class SeededExperiment:
    """An experiment judged over seeds: what a module of ``experiments/`` declares.

    The module sets ``run = SeededExperiment(...).run``: the same signature and
    behaviour for every experiment.

    Attributes:
        name: The experiment's name (its module's).
        per_seed: Its per-seed run (module-level, so that it pickles).
        claims: Its claims.
        parameters: ``quick -> {name: value}``: the parameters a run states.
        showcase: ``(showcase seed's run, quick) -> Showcase``, or None.
        case_names: ``quick -> the cases each seed reports`` (for ``--help``), or None.
    """

    name: str
    per_seed: PerSeed
    claims: Sequence[SeedClaim]
    parameters: Callable[[bool], Mapping[str, Any]]
    showcase: Callable[[SeedRun, bool], Showcase] | None = None
    case_names: Callable[[bool], Sequence[str]] | None = None

    def run(
        self,
        quick: bool = False,
        progress: bool = False,
        seed: int | None = None,
        seeds: int | Sequence[int] | None = None,
        workers: int | None = None,
        view: Any = None,
    ) -> Result:
        """Run every case on every seed and judge the claims over the seeds.

        Args:
            quick: The shortened run (every claim still checked; the module docstring
                says what it shortens), over :data:`QUICK_SEEDS` seeds by default
                (:data:`FULL_SEEDS` otherwise).
            progress: Progress lines (and bars when in-process) on stderr.
            seed: The first seed (with a count) or the showcase seed.
            seeds: A count or the seeds (:func:`resolve_seeds`).
            workers: Processes for the seeds (default: the machine's cores).
            view: A live view of the showcase seed's runs (:func:`run_over_seeds`):
                an :class:`interact.loop.LiveViewer` or a factory such as
                :class:`interact.viz.LiveSession`; that seed then runs first, in this
                process.
        """
        showcase = self.showcase

        def shown(run: SeedRun) -> Showcase:
            return showcase(run, quick) if showcase is not None else Showcase()

        return run_over_seeds(
            self.name,
            self.per_seed,
            self.claims,
            quick=quick,
            seed=seed,
            seeds=seeds,
            workers=workers,
            progress=progress,
            parameters=self.parameters(quick),
            showcase=shown,
            view=view,
        )


# ----------------------------------------------------------------- output


def write_result(result: Result, out_dir: str | Path, replay: bool = True) -> Path:
    """Write metrics.json, figures (PNG), logs (npz), the HTML replay and the report.

    The report (:func:`interact.report.write_report`) is ``index.html``: one
    self-contained page with the claims, the metrics, the figures and the replay.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    text = json.dumps(result.metrics(), indent=2, sort_keys=False, default=str)
    atomic_write_text(out / "metrics.json", text + "\n")
    for stem, figure in result.figures.items():
        with atomic_open(out / f"{stem}.png", "wb") as handle:
            figure.savefig(handle, format="png", dpi=110, bbox_inches="tight")
    for case, log in result.logs.items():
        log.save(out / "logs" / f"{case}.npz")
    if replay and result.replay is not None:
        from interact.viz import export_replay_html

        export_replay_html(
            result.replay.robot,
            result.replay.log,
            out / "replay.html",
            environment=result.replay.environment,
            q_signal=result.replay.q_signal,
            force_signals=result.replay.force_signals,
            attachments=result.replay.attachments,
        )
    from interact.report import write_report

    write_report(out)
    return out


def summary(result: Result) -> str:
    """Return a short text table of the claims, for the terminal."""
    holding = sum(c.holds for c in result.claims)
    lines = [f"{result.experiment}: {holding}/{len(result.claims)} claims hold"]
    for claim in result.claims:
        mark = "ok  " if claim.holds else "FAIL"
        seeds = ""
        if claim.fraction_holding is not None:
            seeds = f" (holds on {100.0 * claim.fraction_holding:.0f} % of seeds)"
        sign = _COMPARISON_SIGNS.get(claim.comparison or "", "vs")
        lines.append(f"  [{mark}] {claim.claim}: {claim.value:.4g} {sign} {claim.bound:.4g}{seeds}")
    return "\n".join(lines)


# How a claim line reads its comparison: the sign it must meet (a failing claim's value
# is on the wrong side of it).
_COMPARISON_SIGNS = {"at_most": "<=", "at_least": ">="}


def experiment_main(
    name: str,
    run: Callable[..., Result],
    argv: Sequence[str] | None = None,
    description: str = "",
    extra_arguments: Mapping[str, Mapping[str, Any]] | None = None,
) -> int:
    """Run one experiment's command line.

    Flags: ``--out``, ``--quick``, ``--seed``, ``--seeds``, ``--workers``, ``--no-replay``,
    ``--progress``, ``--view``; ``run`` takes ``quick``, ``progress``, ``seed``, ``seeds``
    and ``workers``, and ``view`` with ``--view`` (an :class:`interact.viz.LiveSession`;
    a ``run`` without a ``view`` parameter is called inside
    ``interact.loop.viewing(session)`` with ``workers=1`` instead, so every seed is viewed).

    Returns:
        :data:`ALL_CLAIMS_HOLD` (0), :data:`SOME_CLAIMS_FAIL` (3): it ran and wrote its
        results, but some claims do not hold; 2: bad usage, refused before running. A
        crash exits with Python's usual 1.
    """
    parser = argparse.ArgumentParser(
        prog=f"interact run {name}",
        description=description,
        epilog=_help_epilog(run),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "--out", type=_out_argument, default=f"results/{name}", help="output folder"
    )
    parser.add_argument("--quick", action="store_true", help="shortened run, every claim checked")
    parser.add_argument(
        "--seed",
        type=_seed_argument,
        default=None,
        help="first seed with a count (default 0), or the showcase seed among --seeds",
    )
    parser.add_argument(
        "--seeds",
        type=_seeds_argument,
        default=None,
        help=f"a count N, a range A:B or a list 1,4,9 (default {QUICK_SEEDS} with --quick, "
        f"{FULL_SEEDS} without)",
    )
    parser.add_argument(
        "--workers",
        type=_workers_argument,
        default=None,
        help="processes for the seeds (default: the machine's cores; 1: in this process)",
    )
    parser.add_argument("--no-replay", action="store_true", help="skip the HTML replay")
    parser.add_argument(
        "--view",
        nargs="?",
        const="",
        default=None,
        metavar="ZMQ_URL",
        help="stream the showcase seed's runs to a live meshcat view: a meshcat server is "
        "started on localhost (its URL printed; it stops when the command ends), or give "
        "a running meshcat-server's ZMQ_URL (tcp://127.0.0.1:6000). The showcase seed "
        "runs first, in this process, case after case; the other seeds then run unviewed "
        "on --workers processes; the numbers are those of a run without --view",
    )
    shown = parser.add_mutually_exclusive_group()
    shown.add_argument(
        "--progress",
        action="store_true",
        help="progress lines on stderr (the default when stderr is a terminal)",
    )
    shown.add_argument("--quiet", action="store_true", help="no progress lines")
    for flag, options in (extra_arguments or {}).items():
        parser.add_argument(flag, **options)
    try:
        arguments = vars(parser.parse_args(argv))
        out = arguments.pop("out")
        replay = not arguments.pop("no_replay")
        quiet = arguments.pop("quiet")
        arguments["progress"] = arguments["progress"] or (not quiet and sys.stderr.isatty())
        _resolve_seed_arguments(parser, run, arguments)
    except SystemExit as stop:  # argparse's usage errors (2) and --help (0)
        return int(stop.code or 0)
    view_url = arguments.pop("view")
    if view_url is None:
        result = run(**arguments)
    else:
        try:
            from interact.viz import LiveSession

            session = LiveSession(zmq_url=view_url or None)
        except (ImportError, RuntimeError, InteractError) as error:
            print(f"interact run {name}: --view: {error}", file=sys.stderr)
            return BAD_USAGE
        print(
            f"live view: {session.url} (seed {arguments['seed']}'s runs stream there as they "
            "happen)",
            flush=True,
        )
        try:
            if "view" in inspect.signature(run).parameters:
                result = run(**arguments, view=session)
            else:
                from interact.loop import viewing

                with viewing(session):
                    result = run(**{**arguments, "workers": 1})
        finally:
            session.close()
    write_result(result, out, replay=replay)
    print(summary(result))
    written = "metrics.json, figures, logs" + (", replay.html" if replay else "")
    print(f"results written to {out} ({written}); the report: {Path(out) / 'index.html'}")
    if result.all_claims_hold:
        return ALL_CLAIMS_HOLD
    print(
        f"exit code {SOME_CLAIMS_FAIL}: the run finished and wrote its results, but some "
        "claims do not hold (the FAIL lines; the report's documentation section says why)"
    )
    return SOME_CLAIMS_FAIL


def _help_epilog(run: Callable[..., Result]) -> str | None:
    """Return the closing text of ``--help``: a full run's parameters, the claims."""
    experiment = getattr(run, "__self__", None)
    if not isinstance(experiment, SeededExperiment):
        return None
    lines = ["parameters (full run; --quick shortens some, metrics.json has each run's):"]
    for key, value in experiment.parameters(False).items():
        text = json.dumps(value, default=str)
        lines.append(f"  {key} = {text if len(text) <= 60 else text[:57] + '...'}")
    if experiment.case_names is not None:
        lines += _case_lines(experiment.case_names(False), experiment.case_names(True))
    lines.append(f"claims ({len(experiment.claims)}, each judged over the seeds):")
    lines += [f"  - {claim.text}" for claim in experiment.claims]
    return "\n".join(lines)


def _case_lines(full: Sequence[str], quick: Sequence[str], shown: int = 40) -> list[str]:
    """Return ``--help``'s case list: wrapped names, at most ``shown`` of them."""
    only_full = [name for name in full if name not in quick]
    note = f"; --quick skips {len(only_full)}" if only_full else ""
    listed = ", ".join(full[:shown]) + (
        f", ... ({len(full) - shown} more)" if len(full) > shown else ""
    )
    wrapped = textwrap.wrap(listed, width=86, initial_indent="  ", subsequent_indent="  ")
    return [f"cases ({len(full)} per seed{note}; metrics.json has each one's metrics):", *wrapped]


def _out_argument(text: str) -> str:
    """Check ``--out`` before anything runs: a folder that exists or can be created."""
    if not text.strip():
        raise argparse.ArgumentTypeError("is empty: give a folder, e.g. results/NAME")
    path = Path(text)
    if path.exists() and not path.is_dir():
        raise argparse.ArgumentTypeError(f"{text!r} is a file, not a folder: give a folder")
    existing = path.absolute()
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir():
        raise argparse.ArgumentTypeError(f"{text!r} lies under the file {str(existing)!r}")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise argparse.ArgumentTypeError(
            f"{text!r}: the folder {str(existing)!r} is not writable; give another --out"
        )
    return text


def _resolve_seed_arguments(
    parser: argparse.ArgumentParser, run: Callable[..., Result], arguments: dict[str, Any]
) -> None:
    """Turn ``--seed/--seeds`` into the seeds to run, or refuse them (exit 2)."""
    try:
        seeds, showcase = resolve_seeds(arguments["seed"], arguments["seeds"], arguments["quick"])
    except ConfigurationError as error:
        parser.error(str(error))
    arguments["seeds"], arguments["seed"] = seeds, showcase


def _seeds_argument(text: str) -> int | list[int]:
    try:
        return parse_seeds(text)
    except ConfigurationError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def _seed_argument(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:
        raise argparse.ArgumentTypeError(f"{text!r} is not a seed: give an integer >= 0")
    return value


def _workers_argument(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(
            f"{text!r} is not a worker count: give an integer >= 1 (1 runs in this process)"
        )
    return value
