"""Fuzzy inference time per evaluation: against today's scalar path and scikit-fuzzy.

First, the number that the grasp controllers pay once per control period: one scalar
Mamdani evaluation (max-min, exact centroid) of seed 001's FAM, of the shipped
``dubey_grasp.fis`` and of Birglen's force controller, against :class:`TodaysScalar`,
a copy of the scalar path of interact d20f2c2 (plain-Python rules, then the exact
aggregate's NumPy defuzzification of one row), timed in the same run. Every repeat
times both on the same fresh inputs, back to back; the speed-up is the median of the
per-repeat ratios (the machine is shared, so the load drifts between repeats). The
10^4-sample batch time of the same systems follows.

Then the rule base is seed 001's 4x3 slip/force -> torque FAM (Fig. 5, 12 rules, 6 output
sets), Mamdani max-min with centroid defuzzification, against scikit-fuzzy. We time:

- one sample at a time (the 1 kHz controller's case) and a batch of 10^4 samples;
- our exact centroid (the default) and our 1001-sample grid;
- scikit-fuzzy's ``ControlSystemSimulation`` on a 1001-point output universe (its
  per-sample loop also runs for array inputs);
- our Takagi-Sugeno sliding surface (seed 000 Table 1), which scikit-fuzzy lacks.

Every sample is a fresh random input (scikit-fuzzy caches repeated inputs). Times are
medians over repeats; the ratio is scikit-fuzzy's time over ours. Run::

    python benchmarks/bench_fuzzy.py [--quick]

or, with pytest-benchmark, ``pytest benchmarks/bench_fuzzy.py``.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
import warnings
from collections.abc import Callable, Mapping
from functools import partial
from operator import itemgetter

import numpy as np

from interact.fuzzy import Constant, FuzzySystem, Triangular, Variable
from interact.fuzzy.defuzz import ExactAggregate
from interact.gripper.birglen import force_fuzzy_system
from interact.gripper.dubey import (
    FIG5_FAM,
    FORCE_TERMS,
    SLIP_TERMS,
    TORQUE_TERMS,
    load_dubey_fis,
)
from interact.gripper.otoole import TABLE1_RULES

FAM = {s: tuple(FIG5_FAM[s, f] for f in FORCE_TERMS) for s in SLIP_TERMS}
FORCES = FORCE_TERMS
TORQUES = TORQUE_TERMS
SLIP_SETS = {"AN": (0, 0, 0.25), "S": (0, 0.25, 0.5), "M": (0.25, 0.5, 0.75), "L": (0.5, 1, 1)}
FORCE_SETS = {"S": (0, 0, 0.5), "M": (0, 0.5, 1), "L": (0.5, 1, 1)}
TORQUE_SETS = {
    n: (max(0.0, c - 0.2), c, min(1.0, c + 0.2))
    for n, c in zip(TORQUES, np.linspace(0, 1, 6), strict=True)
}
POINTS = 1001


def grasp(resolution: int | None = None) -> FuzzySystem:
    """Seed 001's FAM with our engine."""
    variables = [
        Variable(name, (0.0, 1.0), {n: Triangular(*abc) for n, abc in sets.items()})
        for name, sets in (("slip", SLIP_SETS), ("force", FORCE_SETS), ("torque", TORQUE_SETS))
    ]
    rules = [
        f"IF slip IS {s} AND force IS {f} THEN torque IS {FAM[s][j]}"
        for s in FAM
        for j, f in enumerate(FORCES)
    ]
    return FuzzySystem(variables[:2], variables[2:], rules, resolution=resolution)


def grasp_skfuzzy():
    """The same FAM with scikit-fuzzy's control API."""
    import skfuzzy as fuzz
    from skfuzzy import control as ctrl

    slip = ctrl.Antecedent(np.linspace(0, 1, 101), "slip")
    force = ctrl.Antecedent(np.linspace(0, 1, 101), "force")
    torque = ctrl.Consequent(np.linspace(0, 1, POINTS), "torque")
    for variable, sets in ((slip, SLIP_SETS), (force, FORCE_SETS), (torque, TORQUE_SETS)):
        for name, abc in sets.items():
            variable[name] = fuzz.trimf(variable.universe, list(abc))
    rules = [
        ctrl.Rule(slip[s] & force[f], torque[FAM[s][j]]) for s in FAM for j, f in enumerate(FORCES)
    ]
    return ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules))


def sliding_surface() -> FuzzySystem:
    """Seed 000's Takagi-Sugeno sliding-surface gain (Table 1, eq 15)."""
    sets = {
        "low": Triangular(0, 0, 0.5),
        "medium": Triangular(0, 0.5, 1),
        "high": Triangular(0.5, 1, 1),
    }
    gains = {"low": Constant(5.0), "medium": Constant(10.0), "high": Constant(20.0)}
    rules = [
        f"IF slip IS {s} AND slip_rate IS {r} THEN S11 IS {gain}"
        for (s, r), gain in TABLE1_RULES.items()
    ]
    inputs = [Variable("slip", (0, 1), sets), Variable("slip_rate", (0, 1), sets)]
    return FuzzySystem(inputs, [Variable("S11", (5, 20), gains)], rules, kind="sugeno")


def _todays_at(xs: tuple[float, ...], ys: tuple[float, ...], x: float) -> float:
    """Today's ``_PiecewiseLinear.at``: the vertices' interpolant, as ``np.interp``."""
    if x < xs[0] or x > xs[-1]:
        return 0.0
    for i in range(1, len(xs)):
        if x < xs[i]:
            return (ys[i] - ys[i - 1]) / (xs[i] - xs[i - 1]) * (x - xs[i - 1]) + ys[i - 1]
    return ys[-1]


class TodaysScalar:
    """The scalar path of interact d20f2c2 for a Mamdani system, the baseline of the speed-up.

    Its ``FuzzySystem.evaluate`` for scalars, step by step: check the names and types,
    clip, fuzzify through each set's vertices, the complements, rule strengths by
    ``itemgetter`` over one column per input plus a neutral one, the largest strength
    per concluded set, then :meth:`ExactAggregate.defuzzify` of a one-row array. Only
    what the grasp systems use: one output, min/max, exact centroid, sets with vertices.
    """

    def __init__(self, system: FuzzySystem):
        exact = ("min", "max", "min", "max", "centroid")
        if system.kind != "mamdani" or tuple(system.methods.values()) != exact:
            raise ValueError(f"the baseline covers max-min centroid only, not {system.methods}")
        inputs, (output,) = system.inputs, system.outputs
        self.names = system.input_names
        self.name_set = frozenset(self.names)
        self.output = output.name
        self.lo_hi = [v.range for v in inputs]
        sets = [(i, mf) for i, v in enumerate(inputs) for mf in v.terms.values()]
        self.sets = [
            (i, partial(_todays_at, *(tuple(p[j] for p in mf.vertices) for j in (0, 1))))
            for i, mf in sets
        ]
        n_sets = len(sets)
        offsets = np.cumsum([0] + [len(v.terms) for v in inputs]).tolist()
        self.rules = []
        members: dict[int, list[int]] = {}
        for r, rule in enumerate(system.rules):
            row = [2 * n_sets + (rule.connective == "or")] * (len(inputs) + 1)
            for clause in rule.antecedent:
                i = self.names.index(clause.variable)
                row[i] = offsets[i] + inputs[i].index(clause.term) + n_sets * clause.negated
            combine = min if rule.connective == "and" else max
            self.rules.append((itemgetter(*row), combine, rule.weight))
            members.setdefault(output.index(rule.consequent[0].term), []).append(r)
        concluded = sorted(members)
        self.getters = [itemgetter(*members[k], members[k][0]) for k in concluded]
        functions = list(output.terms.values())
        lo, hi = output.range
        self.aggregate = ExactAggregate([functions[k].vertices for k in concluded], lo, hi)
        self.fallback = 0.5 * (lo + hi)

    def evaluate(self, inputs: Mapping[str, float]) -> dict[str, float]:
        """Today's ``FuzzySystem.evaluate`` for one sample."""
        if inputs.keys() != self.name_set:
            raise ValueError(f"inputs must be {self.names}")
        values = [inputs[name] for name in self.names]
        if not all(isinstance(v, (float, int, np.floating, np.integer)) for v in values):
            raise ValueError("the baseline takes scalars only")
        x = []
        for value, (lo, hi) in zip([float(v) for v in values], self.lo_hi, strict=True):
            if not math.isfinite(value):
                raise ValueError(f"{value} is not finite")
            x.append(lo if value < lo else hi if value > hi else value)
        table = [at(x[i]) for i, at in self.sets]
        table += [1.0 - m for m in table] + [1.0, 0.0]
        strength = [combine(get(table)) * weight for get, combine, weight in self.rules]
        levels = [max(get(strength)) for get in self.getters]
        centroid = self.aggregate.defuzzify(np.array([levels]), "centroid", self.fallback)
        return {self.output: float(centroid[0])}


def against_today(
    system: FuzzySystem, repeats: int, samples: int, rng: np.random.Generator
) -> tuple[float, float, float, float]:
    """``(ours_s, today_s, speed_up, worst_difference)`` of one scalar evaluation.

    Each repeat evaluates ``samples`` fresh inputs (uniform over 110 % of each range,
    so some are clipped) with ours and with :class:`TodaysScalar`, in alternating
    order; times are the medians over repeats, the speed-up the median of the
    per-repeat ratios.
    """
    today = TodaysScalar(system)
    names = system.input_names
    ranges = [v.range for v in system.inputs]
    ours_times, today_times, worst = [], [], 0.0
    (output,) = system.output_names
    for _ in range(repeats):
        rows = [
            {n: float(rng.uniform(lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo)))
             for n, (lo, hi) in zip(names, ranges, strict=True)}
            for _ in range(samples)
        ]  # fmt: skip
        engines: list[tuple[str, FuzzySystem | TodaysScalar]] = [("ours", system), ("today", today)]
        results, times = {}, {}
        for name, engine in engines[:: 1 if len(ours_times) % 2 else -1]:  # alternate
            start = time.perf_counter()
            results[name] = [engine.evaluate(row)[output] for row in rows]
            times[name] = (time.perf_counter() - start) / samples
        ours_times.append(times["ours"])
        today_times.append(times["today"])
        worst = max(worst, *np.abs(np.subtract(results["ours"], results["today"])))
    ratios = [t / o for o, t in zip(ours_times, today_times, strict=True)]
    return (
        statistics.median(ours_times),
        statistics.median(today_times),
        statistics.median(ratios),
        worst,
    )


def batch_time(system: FuzzySystem, batch: int, repeats: int, rng: np.random.Generator) -> float:
    """Median time of one evaluation of ``batch`` samples at once (s)."""
    inputs = [{v.name: rng.uniform(*v.range, batch) for v in system.inputs} for _ in range(repeats)]
    return median_time(lambda k: system.evaluate(inputs[k]), repeats)


def print_against_today(quick: bool) -> None:
    """Print the scalar Mamdani table against today's path, and the batch times."""
    rng = np.random.default_rng(1)
    repeats, samples, batch = (9, 200, 1000) if quick else (31, 500, 10_000)
    systems = {
        "seed 001 FAM (normalised)": grasp(),
        "dubey_grasp.fis": load_dubey_fis(),
        "birglen2005 force": force_fuzzy_system(),
    }
    print(
        f"Scalar Mamdani (max-min, exact centroid), ours against today's path (d20f2c2), "
        f"median of {repeats} x {samples} fresh samples:"
    )
    header = f"{'system':<28} {'ours us':>9} {'today us':>9} {'speed-up':>9} {'max |diff|':>11}"
    print(f"{header} {f'batch {batch} ms':>14} {'us/sample':>10}")
    for label, system in systems.items():
        ours, today, ratio, worst = against_today(system, repeats, samples, rng)
        whole = batch_time(system, batch, max(3, repeats // 3), rng)
        print(
            f"{label:<28} {ours * 1e6:9.2f} {today * 1e6:9.2f} {ratio:8.2f}x {worst:11.1e} "
            f"{whole * 1e3:14.2f} {whole / batch * 1e6:10.3f}"
        )
    print()


def median_time(run: Callable[[int], object], repeats: int) -> float:
    """Median wall time of ``run(k)`` over ``k = 0 .. repeats - 1`` (s)."""
    samples = []
    for k in range(repeats):
        start = time.perf_counter()
        run(k)
        samples.append(time.perf_counter() - start)
    return statistics.median(samples)


def per_sample(evaluate: Callable[[float, float], object], x: np.ndarray, repeats: int) -> float:
    """Median time of one ``evaluate(a, b)`` call, repeat ``k`` running over ``x[k]`` (s)."""
    rows = [[(float(a), float(b)) for a, b in block] for block in x]

    def run(k: int) -> None:
        for a, b in rows[k]:
            evaluate(a, b)

    return median_time(run, repeats) / x.shape[1]


def grasp_scalar(system: FuzzySystem) -> Callable[[float, float], object]:
    """One evaluation of our FAM, as a function."""
    return lambda slip, force: system.evaluate({"slip": slip, "force": force})


def batch_run(system: FuzzySystem, inputs: list[dict[str, np.ndarray]]) -> Callable[[int], object]:
    """Evaluate batch ``k``, as a function of ``k``."""
    return lambda k: system.evaluate(inputs[k])


def skfuzzy_scalar(simulation) -> Callable[[float, float], object]:
    """One scikit-fuzzy evaluation, as a function."""

    def evaluate(slip: float, force: float) -> object:
        simulation.input["slip"] = slip
        simulation.input["force"] = force
        simulation.compute()
        return simulation.output["torque"]

    return evaluate


def measure(quick: bool) -> list[tuple[str, float, float | None]]:
    """Rows ``(case, ours_s_per_eval, skfuzzy_s_per_eval or None)``."""
    rng = np.random.default_rng(0)
    batch = 1000 if quick else 10_000
    repeats, n_scalar, n_sk = (7, 200, 20) if quick else (21, 1000, 100)
    exact, grid, surface = grasp(), grasp(POINTS), sliding_surface()
    try:
        simulation = grasp_skfuzzy()
    except ImportError:  # the test extra is not installed: time ours only
        simulation = None
    sk_scalar = sk_vector = None
    if simulation is not None:  # fresh inputs in every repeat: no cache hits
        sk_scalar = per_sample(skfuzzy_scalar(simulation), rng.uniform(0, 1, (5, n_sk, 2)), 5)
        sk_inputs = rng.uniform(0, 1, (3, 2, batch // 10))

        def sk_run(k: int) -> None:
            simulation.input["slip"] = sk_inputs[k, 0]
            simulation.input["force"] = sk_inputs[k, 1]
            simulation.compute()

        sk_vector = median_time(sk_run, 3) / (batch // 10)
    rows: list[tuple[str, float, float | None]] = []
    x = rng.uniform(0, 1, (repeats, n_scalar, 2))
    for label, system in (("exact", exact), (f"grid {POINTS}", grid)):
        ours = per_sample(grasp_scalar(system), x, repeats)
        rows.append((f"Mamdani FAM, scalar, ours {label}", ours, sk_scalar))
    inputs = [{"slip": rng.uniform(0, 1, batch), "force": rng.uniform(0, 1, batch)}
              for _ in range(repeats)]  # fmt: skip
    for label, system in (("exact", exact), (f"grid {POINTS}", grid)):
        ours = median_time(batch_run(system, inputs), repeats) / batch
        rows.append((f"Mamdani FAM, {batch} at once, ours {label}", ours, sk_vector))
    ts = per_sample(lambda a, b: surface.evaluate({"slip": a, "slip_rate": b}), x, repeats)
    rows.append(("Takagi-Sugeno surface, scalar", ts, None))
    ts_inputs = [{"slip": i["slip"], "slip_rate": i["force"]} for i in inputs]
    ts = median_time(lambda k: surface.evaluate(ts_inputs[k]), repeats) / batch
    rows.append((f"Takagi-Sugeno surface, {batch} at once", ts, None))
    return rows


def main(argv: list[str] | None = None) -> None:
    """Print the table of per-evaluation times and ratios."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller batches and fewer runs")
    args = parser.parse_args(argv)
    print_against_today(args.quick)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # scikit-fuzzy's NumPy deprecation warnings
        rows = measure(args.quick)
    print(f"{'case':<44} {'ours us/eval':>13} {'skfuzzy us/eval':>16} {'ratio':>8}")
    for case, ours, theirs in rows:
        sk = f"{theirs * 1e6:16.1f}" if theirs is not None else f"{'n/a':>16}"
        ratio = f"{theirs / ours:7.0f}x" if theirs is not None else f"{'':>8}"
        print(f"{case:<44} {ours * 1e6:13.2f} {sk} {ratio}")
    print(
        f"skfuzzy: {POINTS}-point output universe; its batch runs on a tenth of the batch "
        "(it loops per sample); ratio = skfuzzy time / ours."
    )


def test_scalar_evaluation_of_the_fam(benchmark) -> None:
    system = grasp()
    benchmark(system.evaluate, {"slip": 0.37, "force": 0.61})


def test_vectorised_evaluation_of_the_fam(benchmark) -> None:
    system = grasp()
    rng = np.random.default_rng(0)
    inputs = {"slip": rng.uniform(0, 1, 10_000), "force": rng.uniform(0, 1, 10_000)}
    benchmark(system.evaluate, inputs)


if __name__ == "__main__":
    main()
