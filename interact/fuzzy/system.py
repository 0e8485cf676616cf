"""Fuzzy inference systems: Mamdani and Takagi-Sugeno, vectorised over many inputs at once.

A :class:`FuzzySystem` is the toolbox's FIS: input and output :class:`Variable` s, each
with a range and named sets, a list of :class:`~interact.fuzzy.rules.Rule` s and the
methods that combine them. Inference for each input sample:

1. Clip every input to its range, then fuzzify: ``mu_ij = mu_j(x_i)``.
2. Firing strength of each rule: AND (``min`` or ``prod``) or OR (``max`` or
   ``probor``) of its clauses (``IS NOT`` uses ``1 - mu``), times the rule weight.
3. Mamdani (seed 001 sec 4, "max-min operator and the centroid method"): imply each
   rule's output set at its strength (``min`` clips, ``prod`` scales), aggregate
   (``max``, ``sum`` or ``probor``), defuzzify (see :mod:`interact.fuzzy.defuzz`).
   Takagi-Sugeno (seed 000 eq 15): ``S = sum_i w_i z_i / sum_i w_i`` (``wtaver``) or
   ``sum_i w_i z_i`` (``wtsum``) with ``z_i`` the rule's constant or linear consequent.

If no rule fires for an output, its value is the middle of its range (the toolbox's
convention), never NaN. The system is immutable; everything that does not depend on
the inputs (gather indices, sampled output curves, crossing points, the exact
centroid's tables) is precomputed at construction. Arrays are evaluated with NumPy; a
scalar sample (a controller's once-per-period call) on Python floats, without NumPy's
per-call cost, up to the defuzzification of an exact centroid (a sampled output or
another method defuzzifies its one row with NumPy), with the same results to rounding.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from operator import itemgetter
from os import PathLike
from types import MappingProxyType
from typing import Any, Literal, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from interact._io import atomic_write_text
from interact.errors import ConfigurationError
from interact.fuzzy.defuzz import DEFUZZ_METHODS, DefuzzMethod, ExactAggregate, GridAggregate
from interact.fuzzy.membership import (
    MembershipFunction,
    SugenoOutput,
    Trapezoidal,
    Triangular,
    _trapezoid,
)
from interact.fuzzy.rules import Rule

__all__ = [
    "AGGREGATION_METHODS",
    "AND_METHODS",
    "DEFAULT_RESOLUTION",
    "FuzzySystem",
    "IMPLICATION_METHODS",
    "OR_METHODS",
    "SUGENO_DEFUZZ_METHODS",
    "Variable",
]

FloatArray = NDArray[np.float64]
Kind = Literal["mamdani", "sugeno"]

AND_METHODS = ("min", "prod")
OR_METHODS = ("max", "probor")
IMPLICATION_METHODS = ("min", "prod")
AGGREGATION_METHODS = ("max", "sum", "probor")
SUGENO_DEFUZZ_METHODS = ("wtaver", "wtsum")
_DEFAULTS: dict[str, tuple[str, str, str, str, str]] = {  # the toolbox's newfis defaults
    "mamdani": ("min", "max", "min", "max", "centroid"),
    "sugeno": ("prod", "probor", "prod", "sum", "wtaver"),
}
DEFAULT_RESOLUTION = 1001
"""Samples of an output range when a Mamdani output cannot be defuzzified exactly."""

_CHUNK_ELEMENTS = 1 << 20  # bound on the temporaries of one batch chunk (8 MiB each)


def check_name(label: str, name: object) -> str:
    """``name`` if it is a usable variable or set name, else raise ConfigurationError."""
    if not isinstance(name, str) or not name or name != name.strip() or "'" in name:
        raise ConfigurationError(
            label, name, "must be a non-empty string without quotes or surrounding spaces"
        )
    return name


@dataclass(frozen=True)
class Variable:
    """An input or output of a fuzzy system: a name, a range and named sets.

    Args:
        name: The variable's name, the key of :meth:`FuzzySystem.evaluate`'s dicts.
        range: ``(lo, hi)``, the universe of discourse (units of the variable); inputs
            are clipped to it, Mamdani outputs are defuzzified on it.
        terms: Sets by name, in the order the toolbox numbers them (``MF1``, ``MF2``...):
            membership functions, or Sugeno consequents for a Sugeno output.
    """

    name: str
    range: tuple[float, float]
    terms: Mapping[str, MembershipFunction | SugenoOutput]

    def __post_init__(self) -> None:
        check_name("variable name", self.name)
        try:
            lo, hi = (float(v) for v in self.range)
        except (TypeError, ValueError):
            lo = hi = math.nan
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise ConfigurationError(
                f"{self.name} range", self.range, "must be two finite numbers lo < hi"
            )
        object.__setattr__(self, "range", (lo, hi))
        terms = dict(self.terms)
        if not terms:
            raise ConfigurationError(f"{self.name} terms", terms, "needs at least one set")
        for term, function in terms.items():
            check_name(f"{self.name} set name", term)
            if not isinstance(function, (MembershipFunction, SugenoOutput)):
                raise ConfigurationError(
                    f"{self.name} set {term!r}",
                    function,
                    "must be a MembershipFunction or SugenoOutput",
                )
        object.__setattr__(self, "terms", MappingProxyType(terms))

    def __reduce__(self) -> tuple[type[Variable], tuple[Any, ...]]:
        """Pickle through the constructor (its read-only ``terms`` view does not pickle)."""
        return (type(self), (self.name, self.range, dict(self.terms)))

    @property
    def term_names(self) -> tuple[str, ...]:
        """Set names in order."""
        return tuple(self.terms)

    def index(self, term: str) -> int:
        """0-based position of set ``term`` (the toolbox's MF number minus one).

        Raises:
            ConfigurationError: No such set; the message lists the sets there are.
        """
        names = self.term_names
        if term not in names:
            raise ConfigurationError(
                f"set of {self.name!r}", term, f"must be one of: {', '.join(names)}"
            )
        return names.index(term)


class FuzzySystem:
    """A fuzzy inference system (the toolbox's FIS), immutable and ready to evaluate.

    Args:
        inputs: Input variables, in order (the toolbox's ``Input1``, ``Input2``...).
        outputs: Output variables, in order.
        rules: Rules, or their sentence form ``"IF slip IS large THEN torque IS big"``.
        kind: ``"mamdani"`` or ``"sugeno"`` (Takagi-Sugeno).
        name: The system's name.
        and_method: ``"min"`` or ``"prod"``.
        or_method: ``"max"`` or ``"probor"``.
        implication: Mamdani: ``"min"`` (clip) or ``"prod"`` (scale). Recorded, unused,
            for Sugeno systems, as in the toolbox.
        aggregation: Mamdani: ``"max"``, ``"sum"`` or ``"probor"``. Recorded, unused,
            for Sugeno systems.
        defuzzification: Mamdani: ``"centroid"``, ``"bisector"``, ``"mom"``, ``"som"``,
            ``"lom"``; Sugeno: ``"wtaver"`` (seed 000 eq 15) or ``"wtsum"``.
        resolution: Mamdani only. ``None``: defuzzify exactly where the method pair is
            min/max and the concluded output sets are piecewise linear (``trimf``,
            ``trapmf``), else on :data:`DEFAULT_RESOLUTION` samples. An integer ``n >= 2``:
            always on ``n`` evenly spaced samples of the output range.

    Methods left as ``None`` take the toolbox's defaults for ``kind``: min, max, min,
    max, centroid (Mamdani) and prod, probor, prod, sum, wtaver (Sugeno).

    Raises:
        ConfigurationError: A method, a name, a set or a rule is invalid; the message
            names the valid choices.
    """

    def __init__(
        self,
        inputs: Sequence[Variable],
        outputs: Sequence[Variable],
        rules: Sequence[Rule | str],
        *,
        kind: Kind = "mamdani",
        name: str = "fis",
        and_method: str | None = None,
        or_method: str | None = None,
        implication: str | None = None,
        aggregation: str | None = None,
        defuzzification: str | None = None,
        resolution: int | None = None,
    ):
        if kind not in _DEFAULTS:
            raise ConfigurationError("kind", kind, "must be 'mamdani' or 'sugeno'")
        defaults = _DEFAULTS[kind]
        self._name = check_name("name", name)
        self._kind: Kind = kind
        self._and = _choose("and_method", and_method, defaults[0], AND_METHODS)
        self._or = _choose("or_method", or_method, defaults[1], OR_METHODS)
        self._implication = _choose("implication", implication, defaults[2], IMPLICATION_METHODS)
        self._aggregation = _choose("aggregation", aggregation, defaults[3], AGGREGATION_METHODS)
        methods = DEFUZZ_METHODS if kind == "mamdani" else SUGENO_DEFUZZ_METHODS
        self._defuzz = _choose("defuzzification", defuzzification, defaults[4], methods)
        if resolution is not None and (
            kind == "sugeno" or not isinstance(resolution, int) or resolution < 2
        ):
            raise ConfigurationError(
                "resolution", resolution, "must be None, or an integer >= 2 for a Mamdani system"
            )
        self._resolution = resolution
        self._inputs = tuple(inputs)
        self._outputs = tuple(outputs)
        for role, variables in (("inputs", self._inputs), ("outputs", self._outputs)):
            if not all(isinstance(v, Variable) for v in variables):
                raise ConfigurationError(role, variables, "must be Variable objects")
            names = [v.name for v in variables]
            if not names or len(set(names)) != len(names):
                raise ConfigurationError(role, names, "needs at least one, with distinct names")
        self._check_sets()
        self._rules = tuple(
            self._canonical(Rule.parse(r) if isinstance(r, str) else r) for r in rules
        )
        self._compile()

    # -- the definition ------------------------------------------------------------

    @property
    def name(self) -> str:
        """The system's name."""
        return self._name

    @property
    def kind(self) -> Kind:
        """``"mamdani"`` or ``"sugeno"``."""
        return self._kind

    @property
    def inputs(self) -> tuple[Variable, ...]:
        """Input variables in order."""
        return self._inputs

    @property
    def outputs(self) -> tuple[Variable, ...]:
        """Output variables in order."""
        return self._outputs

    @property
    def rules(self) -> tuple[Rule, ...]:
        """The rules in order."""
        return self._rules

    @property
    def input_names(self) -> tuple[str, ...]:
        """Names of the inputs, the keys :meth:`evaluate` expects."""
        return self._input_names

    @property
    def output_names(self) -> tuple[str, ...]:
        """Names of the outputs, the keys :meth:`evaluate` returns."""
        return tuple(v.name for v in self._outputs)

    @property
    def methods(self) -> dict[str, str]:
        """``and_method``, ``or_method``, ``implication``, ``aggregation``, ``defuzzification``."""
        return {
            "and_method": self._and,
            "or_method": self._or,
            "implication": self._implication,
            "aggregation": self._aggregation,
            "defuzzification": self._defuzz,
        }

    @property
    def resolution(self) -> int | None:
        """The ``resolution`` argument (``None``: exact where possible)."""
        return self._resolution

    @property
    def exact_outputs(self) -> tuple[str, ...]:
        """Mamdani outputs defuzzified exactly; the others use a sampled range."""
        return tuple(
            v.name
            for v, plan in zip(self._outputs, self._plans, strict=True)
            if isinstance(plan, _MamdaniPlan) and isinstance(plan.aggregate, ExactAggregate)
        )

    def _key(self) -> tuple[Any, ...]:
        return (
            self._name,
            self._kind,
            self._inputs,
            self._outputs,
            self._rules,
            tuple(self.methods.items()),
            self._resolution,
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, FuzzySystem):
            return NotImplemented
        return self._key() == other._key()

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return (
            f"FuzzySystem(name={self._name!r}, kind={self._kind!r}, "
            f"inputs={list(self._input_names)}, outputs={list(self.output_names)}, "
            f"rules={len(self._rules)}, methods={self.methods})"
        )

    def save_fis(self, path: str | PathLike[str]) -> None:
        """Write the system as a MATLAB Fuzzy Logic Toolbox ``.fis`` file, atomically.

        ``resolution`` is not part of the format: pass it to
        :func:`interact.fuzzy.load_fis` again.
        """
        from interact.fuzzy.fis import dumps_fis

        atomic_write_text(path, dumps_fis(self))

    # -- construction --------------------------------------------------------------

    def _check_sets(self) -> None:
        for variable in self._inputs:
            for term, function in variable.terms.items():
                if not isinstance(function, MembershipFunction):
                    raise ConfigurationError(
                        f"input {variable.name!r} set {term!r}",
                        function,
                        "must be a MembershipFunction",
                    )
        wanted = MembershipFunction if self._kind == "mamdani" else SugenoOutput
        for variable in self._outputs:
            for term, function in variable.terms.items():
                if not isinstance(function, wanted):
                    raise ConfigurationError(
                        f"output {variable.name!r} set {term!r}",
                        function,
                        f"must be a {wanted.__name__} in a {self._kind} system",
                    )
                if isinstance(function, SugenoOutput):
                    function.coefficients(len(self._inputs))

    def _canonical(self, rule: Rule) -> Rule:
        """``rule`` with its clauses in the order of the variables (as a ``.fis`` lists them)."""
        if not isinstance(rule, Rule):
            raise ConfigurationError("rule", rule, "must be a Rule or its sentence form (a str)")
        inputs = [v.name for v in self._inputs]
        outputs = [v.name for v in self._outputs]
        return replace(
            rule,
            antecedent=tuple(sorted(rule.antecedent, key=lambda c: _rank(inputs, c.variable))),
            consequent=tuple(sorted(rule.consequent, key=lambda c: _rank(outputs, c.variable))),
        )

    def _compile(self) -> None:
        """Precompute everything that does not depend on the inputs."""
        self._input_names = tuple(v.name for v in self._inputs)
        self._input_set = frozenset(self._input_names)
        self._lo = np.array([v.range[0] for v in self._inputs])[:, None]
        self._hi = np.array([v.range[1] for v in self._inputs])[:, None]
        # Membership table rows: every input set, then 1 and 0 (the neutral don't-care
        # of AND and of OR rules), then the sets' complements (filled if a rule uses one).
        self._sets = [
            (i, cast(MembershipFunction, mf))  # checked by _check_sets
            for i, v in enumerate(self._inputs)
            for mf in v.terms.values()
        ]
        # The triangles and trapezoids in one pass of _trapezoid's arithmetic over a
        # (sets, batch) block, each row with its corners: same numbers, a few NumPy calls
        # instead of a few per set.
        corners = {row: _corners_of(mf) for row, (_, mf) in enumerate(self._sets)}
        piecewise = [row for row, c in corners.items() if c is not None]
        self._corner_rows = np.array(piecewise, dtype=np.intp)
        self._corner_inputs = np.array([self._sets[row][0] for row in piecewise], dtype=np.intp)
        corner_table = np.array([corners[row] for row in piecewise], dtype=float).reshape(-1, 4)
        self._corners = tuple(corner_table[:, k : k + 1] for k in range(4))
        self._other_sets = [
            (row, i, mf) for row, (i, mf) in enumerate(self._sets) if corners[row] is None
        ]
        offsets = np.cumsum([0] + [len(v.terms) for v in self._inputs])
        n_sets = len(self._sets)
        inputs = {v.name: i for i, v in enumerate(self._inputs)}
        outputs = {v.name: o for o, v in enumerate(self._outputs)}
        # One column per input plus a neutral one, so that every rule gathers >= 2 values.
        gather = np.empty((len(self._rules), len(self._inputs) + 1), dtype=np.intp)
        consequents: list[list[tuple[int, int]]] = [[] for _ in self._outputs]
        clauses: list[list[int]] = []  # the rows of each rule's clauses, >= 2 with neutral ones
        for r, rule in enumerate(self._rules):
            gather[r] = n_sets + (rule.connective == "or")
            for clause in rule.antecedent:
                i = _lookup("input", clause.variable, inputs)
                row = offsets[i] + self._inputs[i].index(clause.term)
                gather[r, i] = row + (n_sets + 2) * clause.negated
            neutral = int(gather[r, -1])
            rows = [int(g) for g in gather[r, :-1] if g != neutral]
            clauses.append(rows if len(rows) > 1 else [*rows, neutral])
            for clause in rule.consequent:
                o = _lookup("output", clause.variable, outputs)
                consequents[o].append((r, self._outputs[o].index(clause.term)))
        is_or = np.array([rule.connective == "or" for rule in self._rules], dtype=bool)
        self._and_rules, self._or_rules = np.flatnonzero(~is_or), np.flatnonzero(is_or)
        self._and_gather, self._or_gather = gather[~is_or], gather[is_or]
        self._weights = np.array([rule.weight for rule in self._rules])[:, None]
        self._negated = any(c.negated for rule in self._rules for c in rule.antecedent)
        # The same, as plain Python for one sample at a time (NumPy costs ~1 us a call).
        self._lo_hi = [v.range for v in self._inputs]
        self._scalar_sets = [(i, mf.at) for i, mf in self._sets]
        combine = {
            "and": min if self._and == "min" else math.prod,
            "or": max if self._or == "max" else _probor,
        }
        self._scalar_rules = [
            (itemgetter(*rows), combine[rule.connective], rule.weight)
            for rows, rule in zip(clauses, self._rules, strict=True)
        ]
        self._plans = [self._plan(self._outputs[o], c) for o, c in enumerate(consequents)]
        columns = [p.aggregate.columns for p in self._plans if isinstance(p, _MamdaniPlan)]
        self._chunk = max(1, _CHUNK_ELEMENTS // max(columns + [len(self._rules), 1]))

    def _plan(self, output: Variable, consequents: list[tuple[int, int]]) -> _Plan:
        """How to compute one output from the rules' firing strengths."""
        rules = np.array([r for r, _ in consequents], dtype=np.intp)
        concluded = sorted({k for _, k in consequents})
        position = np.array([concluded.index(k) for _, k in consequents], dtype=np.intp)
        functions = [list(output.terms.values())[k] for k in concluded]
        lo, hi = output.range
        if self._kind == "sugeno":
            n = len(self._inputs)
            pairs = [f.coefficients(n) for f in functions if isinstance(f, SugenoOutput)]
            return _SugenoPlan(
                rules=rules,
                fallback=0.5 * (lo + hi),
                position=position,
                gains=np.array([p for p, _ in pairs], dtype=float).reshape(-1, n),
                constants=np.array([c for _, c in pairs], dtype=float)[:, None],
                consequents=tuple(pairs),
                rule_sets=tuple((int(r), int(k)) for r, k in zip(rules, position, strict=True)),
            )
        mfs = [f for f in functions if isinstance(f, MembershipFunction)]
        vertices = [v for v in (mf.vertices for mf in mfs) if v is not None]
        aggregate: ExactAggregate | GridAggregate
        if (
            self._resolution is None
            and (self._implication, self._aggregation) == ("min", "max")
            and len(vertices) == len(mfs)
        ):
            aggregate = ExactAggregate(vertices, lo, hi)
        else:
            aggregate = GridAggregate(mfs, lo, hi, self._resolution or DEFAULT_RESOLUTION)
        grouped = self._aggregation == "max"  # a monotone implication commutes with max
        members = [
            [int(r) for r, q in zip(rules, position, strict=True) if q == k]
            for k in range(len(concluded))
        ]
        return _MamdaniPlan(
            rules=rules,
            fallback=0.5 * (lo + hi),
            groups=position[None, :] == np.arange(len(concluded))[:, None] if grouped else None,
            sets=tuple(range(len(concluded))) if grouped else tuple(int(k) for k in position),
            aggregate=aggregate,
            getters=tuple(itemgetter(*m, m[0]) for m in members) if grouped else (),
        )

    # -- evaluation ----------------------------------------------------------------

    def evaluate(self, inputs: Mapping[str, ArrayLike]) -> dict[str, Any]:
        """Crisp outputs for crisp inputs.

        Inputs outside their range are clipped to it (the toolbox and scikit-fuzzy do
        the same). Values may be scalars or arrays of equal (or broadcastable) shape.

        Args:
            inputs: One value or array per input, by name (units of each input).

        Returns:
            One value per output, by name: a Python ``float`` if every input is a
            scalar, else an array of the inputs' (broadcast) shape.

        Raises:
            ConfigurationError: Missing or unexpected names (the message lists the
                inputs there are), non-finite values, or shapes that do not broadcast.
        """
        if inputs.keys() != self._input_set:
            self._reject_names(inputs)
        values = [inputs[name] for name in self._input_names]
        if all(isinstance(v, (float, int, np.floating, np.integer)) for v in values):
            return self._evaluate_scalar([float(v) for v in values])  # type: ignore[arg-type]
        given = [np.asarray(v, dtype=float) for v in values]
        try:
            arrays = np.broadcast_arrays(*given)
        except ValueError:
            shapes = {n: a.shape for n, a in zip(self._input_names, given, strict=True)}
            raise ConfigurationError(
                "input shapes", shapes, "must be equal or broadcastable"
            ) from None
        shape = arrays[0].shape
        x = np.stack([a.reshape(-1) for a in arrays])
        self._check_finite(x)
        step = self._chunk
        if x.shape[1] <= step:
            results = self._infer(x)
        else:
            parts = [self._infer(x[:, s : s + step]) for s in range(0, x.shape[1], step)]
            results = [np.concatenate(p) for p in zip(*parts, strict=True)]
        return {v.name: r.reshape(shape) for v, r in zip(self._outputs, results, strict=True)}

    def _reject_names(self, inputs: Mapping[str, ArrayLike]) -> None:
        given = set(inputs)
        missing = sorted(self._input_set - given)
        unexpected = sorted(given - self._input_set)
        problems = [
            f"missing {missing}" if missing else "",
            f"unexpected {unexpected}" if unexpected else "",
        ]
        raise ConfigurationError(
            "inputs",
            sorted(given, key=str),
            f"must name exactly the inputs {list(self._input_names)} "
            f"({'; '.join(p for p in problems if p)})",
        )

    def _check_finite(self, x: FloatArray) -> None:
        if not np.isfinite(x).all():
            i = int(np.flatnonzero(~np.isfinite(x).all(axis=1))[0])
            bad = x[i][~np.isfinite(x[i])]
            raise ConfigurationError(
                f"input {self._input_names[i]!r}",
                bad[0],
                f"must be finite ({bad.size} value(s) are not)",
            )

    def _evaluate_scalar(self, values: list[float]) -> dict[str, float]:
        """:meth:`evaluate` for one sample on floats (NumPy defuzzifies all but exact centroids)."""
        x = []
        for i, (value, (lo, hi)) in enumerate(zip(values, self._lo_hi, strict=True)):
            if not math.isfinite(value):
                raise ConfigurationError(f"input {self._input_names[i]!r}", value, "must be finite")
            x.append(lo if value < lo else hi if value > hi else value)
        table = [at(x[i]) for i, at in self._scalar_sets]
        table += (1.0, 0.0)
        if self._negated:
            table += [1.0 - m for m in table[:-2]]
        strength = [combine(get(table)) * weight for get, combine, weight in self._scalar_rules]
        result = {}
        for variable, plan in zip(self._outputs, self._plans, strict=True):
            if isinstance(plan, _SugenoPlan):
                result[variable.name] = self._sugeno_scalar(plan, strength, x)
            elif plan.rules.size == 0:
                result[variable.name] = plan.fallback
            else:
                if plan.getters:
                    levels = [max(get(strength)) for get in plan.getters]
                else:
                    levels = [strength[r] for r in plan.rules]
                if isinstance(plan.aggregate, ExactAggregate) and self._defuzz == "centroid":
                    result[variable.name] = plan.aggregate.centroid(levels, plan.fallback)
                else:
                    result[variable.name] = float(self._defuzzify(plan, np.array([levels]))[0])
        return result

    def _sugeno_scalar(self, plan: _SugenoPlan, strength: list[float], x: list[float]) -> float:
        """Seed 000 eq 15 for one sample."""
        z = [c + sum(p * v for p, v in zip(gains, x, strict=True)) for gains, c in plan.consequents]
        total = sum(strength[r] * z[k] for r, k in plan.rule_sets)
        if self._defuzz == "wtsum":
            return total
        weight = sum(strength[r] for r, _ in plan.rule_sets)
        return total / weight if weight > 0.0 else plan.fallback

    def _infer(self, x: FloatArray) -> list[FloatArray]:
        """Compute the outputs, ``(B,)`` each, for finite inputs ``x`` ``(n, B)``."""
        x = np.minimum(np.maximum(x, self._lo), self._hi)
        strength = self._firing(x)
        return [self._output(plan, strength, x) for plan in self._plans]

    def _firing(self, x: FloatArray) -> FloatArray:
        """Weighted firing strength ``(R, B)`` of every rule."""
        n_sets, batch = len(self._sets), x.shape[1]
        table = np.empty((2 * n_sets + 2, batch))
        if self._corner_rows.size:
            table[self._corner_rows] = _trapezoid(x[self._corner_inputs], *self._corners)
        for row, i, mf in self._other_sets:
            table[row] = mf(x[i])
        table[n_sets], table[n_sets + 1] = 1.0, 0.0
        if self._negated:
            np.subtract(1.0, table[:n_sets], out=table[n_sets + 2 :])
        strength = np.empty((len(self._rules), batch))
        if self._and_rules.size:
            clauses = table[self._and_gather]
            strength[self._and_rules] = (
                clauses.min(axis=1) if self._and == "min" else clauses.prod(axis=1)
            )
        if self._or_rules.size:
            clauses = table[self._or_gather]
            strength[self._or_rules] = (
                clauses.max(axis=1) if self._or == "max" else 1.0 - (1.0 - clauses).prod(axis=1)
            )
        strength *= self._weights
        return strength

    def _output(self, plan: _Plan, strength: FloatArray, x: FloatArray) -> FloatArray:
        """One output ``(B,)`` from the firing strengths and the clipped inputs."""
        if plan.rules.size == 0:
            return np.full(x.shape[1], plan.fallback)
        fired = strength[plan.rules]
        if isinstance(plan, _SugenoPlan):
            z = (plan.gains @ x + plan.constants)[plan.position]
            total = (fired * z).sum(axis=0)
            if self._defuzz == "wtsum":
                return total
            weight = fired.sum(axis=0)
            return np.where(
                weight > 0.0, total / np.where(weight > 0.0, weight, 1.0), plan.fallback
            )
        if plan.groups is not None:
            fired = np.where(plan.groups[:, :, None], fired[None], 0.0).max(axis=1)
        return self._defuzzify(plan, fired.T)

    def _defuzzify(self, plan: _MamdaniPlan, levels: FloatArray) -> FloatArray:
        """Crisp Mamdani output ``(B,)`` from the ``(B, Q)`` levels of ``plan.sets``."""
        method: DefuzzMethod = self._defuzz  # type: ignore[assignment]
        if isinstance(plan.aggregate, ExactAggregate):
            return plan.aggregate.defuzzify(levels, method, plan.fallback)
        return plan.aggregate.defuzzify(
            levels, plan.sets, self._implication, self._aggregation, method, plan.fallback
        )


@dataclass(frozen=True)
class _SugenoPlan:
    """Recipe of a Takagi-Sugeno output: ``z = gains @ x + constants`` per concluded set.

    ``rules`` are the rules that conclude this output and ``position[i]`` the row of
    ``gains`` of rule ``rules[i]``'s consequent; ``fallback`` is the middle of the range.
    ``consequents`` (``(gains, constant)`` per row) and ``rule_sets`` (``(rule, row)``)
    are the same for the scalar path.
    """

    rules: NDArray[np.intp]
    fallback: float
    position: NDArray[np.intp]
    gains: FloatArray
    constants: FloatArray
    consequents: tuple[tuple[tuple[float, ...], float], ...]
    rule_sets: tuple[tuple[int, int], ...]


@dataclass(frozen=True)
class _MamdaniPlan:
    """Recipe of a Mamdani output.

    ``rules`` conclude this output. With max aggregation ``groups[k, i]`` says rule
    ``rules[i]`` concludes set ``k`` (levels are then per set), else each rule keeps its
    own level; ``sets`` gives the set of each level column. ``getters[k]`` picks the
    strengths of set ``k``'s rules from a list (the scalar path; empty if not grouped).
    """

    rules: NDArray[np.intp]
    fallback: float
    groups: NDArray[np.bool_] | None
    sets: tuple[int, ...]
    aggregate: ExactAggregate | GridAggregate
    getters: tuple[itemgetter[Any], ...]


_Plan = _SugenoPlan | _MamdaniPlan


def _probor(values: Sequence[float]) -> float:
    """Probabilistic OR ``1 - prod(1 - v)``."""
    return 1.0 - math.prod(1.0 - v for v in values)


def _choose(label: str, value: str | None, default: str, choices: Sequence[str]) -> str:
    value = default if value is None else value
    if value not in choices:
        raise ConfigurationError(label, value, f"must be one of: {', '.join(choices)}")
    return value


def _rank(names: list[str], name: str) -> int:
    return names.index(name) if name in names else len(names)


def _lookup(role: str, name: str, index: Mapping[str, int]) -> int:
    if name not in index:
        raise ConfigurationError(f"rule {role}", name, f"must be one of: {', '.join(index)}")
    return index[name]


def _corners_of(mf: MembershipFunction) -> tuple[float, float, float, float] | None:
    """Return ``(a, b, c, d)`` of a triangle (``b = c``) or trapezoid, None for other sets."""
    if type(mf) is Trapezoidal:
        return (mf.a, mf.b, mf.c, mf.d)
    if type(mf) is Triangular:
        return (mf.a, mf.b, mf.b, mf.c)
    return None
