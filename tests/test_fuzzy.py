"""Tests of interact.fuzzy against closed forms, hand computations, scikit-fuzzy and MATLAB.

scikit-fuzzy is a test-only reference. Its control API (``skfuzzy.control``) samples
every universe: it fuzzifies inputs by interpolating the sampled input sets (exact here,
every breakpoint lies on its grid) and defuzzifies the piecewise-linear interpolant of
the aggregated set through the universe points plus each set's clipping crossings. It
is therefore exact except inside a cell where two clipped sets cross, where it draws a
chord across the kink; that error is at most ``|slope difference| * dx^2 / 8`` in area
per crossing, ``O(dx^2)``. Our default centroid is exact, so we compare with a
universe fine enough for that bound to be far below 1e-6 (and check the ``dx^2``
convergence); our sampled mode is compared at the same resolution with scikit-fuzzy's
own defuzzifier, which it must match to rounding.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from interact.errors import ConfigurationError, FisFormatError
from interact.fuzzy import (
    Clause,
    Constant,
    FuzzySystem,
    Gaussian,
    GeneralizedBell,
    Linear,
    MembershipFunction,
    Rule,
    Sigmoid,
    Trapezoidal,
    Triangular,
    Variable,
    dumps_fis,
    load_fis,
    loads_fis,
)
from interact.fuzzy.defuzz import ExactAggregate
from interact.gripper.birglen import force_fuzzy_system
from interact.gripper.dubey import (
    FIG5_FAM,
    FORCE_TERMS,
    SLIP_TERMS,
    TORQUE_TERMS,
    dubey_fuzzy_system,
    load_dubey_fis,
)
from interact.gripper.otoole import TABLE1_RULES

T = Triangular

# -- systems under test ---------------------------------------------------------------

# Seed 001 Fig. 5: slip (rows) x fingertip force (columns) -> motor torque.
FAM = {s: tuple(FIG5_FAM[s, f] for f in FORCE_TERMS) for s in SLIP_TERMS}
FORCES = FORCE_TERMS
TORQUES = TORQUE_TERMS


def grasp_system(extra_rules: tuple[str, ...] = (), weights: bool = False, **options):
    """The 4x3 slip/force -> torque FAM of seed 001 on normalised ranges."""
    slip = Variable(
        "slip",
        (0.0, 1.0),
        {"AN": T(0, 0, 0.25), "S": T(0, 0.25, 0.5), "M": T(0.25, 0.5, 0.75), "L": T(0.5, 1, 1)},
    )
    force = Variable("force", (0.0, 1.0), {"S": T(0, 0, 0.5), "M": T(0, 0.5, 1), "L": T(0.5, 1, 1)})
    torque = Variable(
        "torque",
        (0.0, 1.0),
        {
            n: T(max(0.0, c - 0.2), c, min(1.0, c + 0.2))
            for n, c in zip(TORQUES, np.linspace(0, 1, 6), strict=True)
        },
    )
    rules = [
        f"IF slip IS {s} AND force IS {f} THEN torque IS {FAM[s][j]}"
        + (f" WITH {0.5 + 0.05 * (i + j)}" if weights else "")
        for i, s in enumerate(FAM)
        for j, f in enumerate(FORCES)
    ]
    return FuzzySystem([slip, force], [torque], [*rules, *extra_rules], name="grasp", **options)


TIPPING_RULES = (
    "IF quality IS poor OR service IS poor THEN tip IS low",
    "IF service IS average THEN tip IS medium",
    "IF service IS good OR quality IS good THEN tip IS high",
)


def tipping_system(**options):
    """scikit-fuzzy's tipping problem (its control-API tutorial)."""
    auto = {"poor": T(0, 0, 5), "average": T(0, 5, 10), "good": T(5, 10, 10)}
    tip = Variable(
        "tip", (0, 25), {"low": T(0, 0, 13), "medium": T(0, 13, 25), "high": T(13, 25, 25)}
    )
    return FuzzySystem(
        [Variable("quality", (0, 10), auto), Variable("service", (0, 10), auto)],
        [tip],
        TIPPING_RULES,
        **options,
    )


def sugeno_system(**options):
    """Seed 000's fuzzy sliding surface: Table 1 with constant gains, eq 15."""
    sets = {"low": T(0, 0, 0.5), "medium": T(0, 0.5, 1), "high": T(0.5, 1, 1)}
    gains = {"low": Constant(5.0), "medium": Constant(10.0), "high": Constant(20.0)}
    rules = [
        f"IF slip IS {s} AND slip_rate IS {r} THEN S11 IS {gain}"
        for (s, r), gain in TABLE1_RULES.items()
    ]
    return FuzzySystem(
        [Variable("slip", (0, 1), sets), Variable("slip_rate", (0, 1), sets)],
        [Variable("S11", (5, 20), gains)],
        rules,
        kind="sugeno",
        **options,
    )


SEED_000_FIS = """\
[System]
Name='sliding_surface'
Type='sugeno'
Version=2.0
NumInputs=2
NumOutputs=1
NumRules=9
AndMethod='prod'
OrMethod='probor'
ImpMethod='prod'
AggMethod='sum'
DefuzzMethod='wtaver'

[Input1]
Name='slip'
Range=[0 1]
NumMFs=3
MF1='low':'trimf',[0 0 0.5]
MF2='medium':'trimf',[0 0.5 1]
MF3='high':'trimf',[0.5 1 1]

[Input2]
Name='slip_rate'
Range=[0 1]
NumMFs=3
MF1='low':'trimf',[0 0 0.5]
MF2='medium':'trimf',[0 0.5 1]
MF3='high':'trimf',[0.5 1 1]

[Output1]
Name='S11'
Range=[5 20]
NumMFs=3
MF1='low':'constant',[5]
MF2='medium':'constant',[10]
MF3='high':'constant',[20]

[Rules]
1 1, 1 (1) : 1
1 2, 1 (1) : 1
1 3, 2 (1) : 1
2 1, 1 (1) : 1
2 2, 2 (1) : 1
2 3, 3 (1) : 1
3 1, 2 (1) : 1
3 2, 3 (1) : 1
3 3, 3 (1) : 1
"""

# MATLAB's own example, toolbox/fuzzy/fuzzy/tipper.fis, in the toolbox's layout.
TIPPER_FIS = """\
[System]
Name='tipper'
Type='mamdani'
Version=2.0
NumInputs=2
NumOutputs=1
NumRules=3
AndMethod='min'
OrMethod='max'
ImpMethod='min'
AggMethod='max'
DefuzzMethod='centroid'

[Input1]
Name='service'
Range=[0 10]
NumMFs=3
MF1='poor':'gaussmf',[1.5 0]
MF2='good':'gaussmf',[1.5 5]
MF3='excellent':'gaussmf',[1.5 10]

[Input2]
Name='food'
Range=[0 10]
NumMFs=2
MF1='rancid':'trapmf',[0 0 1 3]
MF2='delicious':'trapmf',[7 9 10 10]

[Output1]
Name='tip'
Range=[0 30]
NumMFs=3
MF1='cheap':'trimf',[0 5 10]
MF2='average':'trimf',[10 15 20]
MF3='generous':'trimf',[20 25 30]

[Rules]
1 1, 1 (1) : 2
2 0, 2 (1) : 1
3 2, 3 (1) : 2
"""


# -- scikit-fuzzy references ----------------------------------------------------------


def skfuzzy_tipping(points: int):
    fuzz = pytest.importorskip("skfuzzy")
    ctrl = pytest.importorskip("skfuzzy.control")
    quality = ctrl.Antecedent(np.linspace(0, 10, 101), "quality")
    service = ctrl.Antecedent(np.linspace(0, 10, 101), "service")
    tip = ctrl.Consequent(np.linspace(0, 25, points), "tip")
    quality.automf(3)
    service.automf(3)
    tip["low"] = fuzz.trimf(tip.universe, [0, 0, 13])
    tip["medium"] = fuzz.trimf(tip.universe, [0, 13, 25])
    tip["high"] = fuzz.trimf(tip.universe, [13, 25, 25])
    rules = [
        ctrl.Rule(quality["poor"] | service["poor"], tip["low"]),
        ctrl.Rule(service["average"], tip["medium"]),
        ctrl.Rule(service["good"] | quality["good"], tip["high"]),
    ]
    return ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules))


def skfuzzy_grasp(points: int, weighted: bool):
    fuzz = pytest.importorskip("skfuzzy")
    ctrl = pytest.importorskip("skfuzzy.control")
    slip = ctrl.Antecedent(np.linspace(0, 1, 101), "slip")
    force = ctrl.Antecedent(np.linspace(0, 1, 101), "force")
    torque = ctrl.Consequent(np.linspace(0, 1, points), "torque")
    for name, abc in {"AN": [0, 0, 0.25], "S": [0, 0.25, 0.5], "M": [0.25, 0.5, 0.75],
                      "L": [0.5, 1, 1]}.items():  # fmt: skip
        slip[name] = fuzz.trimf(slip.universe, abc)
    for name, abc in {"S": [0, 0, 0.5], "M": [0, 0.5, 1], "L": [0.5, 1, 1]}.items():
        force[name] = fuzz.trimf(force.universe, abc)
    for name, c in zip(TORQUES, np.linspace(0, 1, 6), strict=True):
        torque[name] = fuzz.trimf(torque.universe, [max(0, c - 0.2), c, min(1, c + 0.2)])
    rules = []
    for i, s in enumerate(FAM):
        for j, f in enumerate(FORCES):
            then = torque[FAM[s][j]] % (0.5 + 0.05 * (i + j)) if weighted else torque[FAM[s][j]]
            rules.append(ctrl.Rule(slip[s] & force[f], then))
    if weighted:  # the NOT rule of grasp_system(GRASP_NOT_RULE, weights=True)
        rules.append(ctrl.Rule(~slip["AN"] & force["L"], torque["VVL"] % 0.3))
    return ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules))


GRASP_NOT_RULE = "IF slip IS NOT AN AND force IS L THEN torque IS VVL WITH 0.3"


def run_skfuzzy(simulation, inputs: dict[str, np.ndarray], output: str) -> np.ndarray:
    values = []
    for k in range(len(next(iter(inputs.values())))):
        for name, column in inputs.items():
            simulation.input[name] = float(column[k])
        simulation.compute()
        values.append(simulation.output[output])
    return np.array(values)


# -- membership functions -------------------------------------------------------------

X = np.linspace(-2.0, 12.0, 1401)

CLOSED_FORMS = [
    (T(1, 4, 6), lambda x: np.maximum(np.minimum((x - 1) / 3, (6 - x) / 2), 0)),
    (Trapezoidal(1, 3, 5, 9), lambda x: np.clip(np.minimum((x - 1) / 2, (9 - x) / 4), 0, 1)),
    (Gaussian(1.5, 5), lambda x: np.exp(-((x - 5) ** 2) / (2 * 1.5**2))),
    (GeneralizedBell(2, 4, 6), lambda x: 1 / (1 + np.abs((x - 6) / 2) ** 8)),
    (Sigmoid(2, 4), lambda x: 1 / (1 + np.exp(-2 * (x - 4)))),
    (Sigmoid(-3, 7), lambda x: 1 / (1 + np.exp(3 * (x - 7)))),
]


@pytest.mark.parametrize(("mf", "closed_form"), CLOSED_FORMS, ids=lambda v: getattr(v, "kind", ""))
def test_membership_functions_match_their_closed_forms(mf, closed_form):
    np.testing.assert_allclose(mf(X), closed_form(X), rtol=0, atol=1e-15)
    assert mf(X.reshape(3, 467)).shape == (3, 467)


def test_membership_functions_match_skfuzzy_generators():
    fuzz = pytest.importorskip("skfuzzy")
    pairs = [
        (T(1, 4, 6), fuzz.trimf(X, [1, 4, 6])),
        (T(2, 2, 6), fuzz.trimf(X, [2, 2, 6])),
        (Trapezoidal(1, 3, 5, 9), fuzz.trapmf(X, [1, 3, 5, 9])),
        (Trapezoidal(0, 0, 1, 3), fuzz.trapmf(X, [0, 0, 1, 3])),
        (Gaussian(1.5, 5), fuzz.gaussmf(X, 5, 1.5)),
        (GeneralizedBell(2, 4, 6), fuzz.gbellmf(X, 2, 4, 6)),
        (Sigmoid(2, 4), fuzz.sigmf(X, 4, 2)),  # skfuzzy's order is (center, slope)
    ]
    for mf, reference in pairs:
        np.testing.assert_allclose(mf(X), reference, rtol=0, atol=1e-15, err_msg=mf.kind)


@pytest.mark.parametrize("mf", [c[0] for c in CLOSED_FORMS] + [T(2, 2, 6), T(2, 6, 6), T(3, 3, 3)])
def test_scalar_membership_equals_the_vectorised_one(mf):
    scalar = np.array([mf.at(float(x)) for x in X])
    np.testing.assert_allclose(scalar, mf(X), rtol=0, atol=1e-15)


def test_shoulders_reach_one_at_their_peak_and_vanish_outside():
    assert T(2, 2, 6)(2.0) == 1.0 and T(2, 2, 6)(1.999) == 0.0
    assert T(2, 6, 6)(6.0) == 1.0 and T(2, 6, 6)(6.001) == 0.0
    assert T(3, 3, 3)(3.0) == 1.0 and T(3, 3, 3)(3.1) == 0.0
    assert Trapezoidal(0, 0, 1, 3)(0.0) == 1.0 and Trapezoidal(0, 0, 1, 3).at(2.0) == 0.5


@pytest.mark.parametrize(
    "build",
    [
        lambda: T(3, 2, 4),
        lambda: Trapezoidal(0, 2, 1, 3),
        lambda: Gaussian(0.0, 1.0),
        lambda: GeneralizedBell(0.0, 2.0, 1.0),
        lambda: GeneralizedBell(1.0, -2.0, 1.0),
        lambda: T(0, float("nan"), 1),
        lambda: Sigmoid("steep", 0.0),  # type: ignore[arg-type]
        lambda: T.from_params([0, 1]),
        lambda: Linear.from_params([]),
    ],
)
def test_invalid_membership_parameters_raise_configuration_error(build):
    with pytest.raises(ConfigurationError):
        build()


# -- rules ----------------------------------------------------------------------------


def test_rule_sentences_parse_into_clauses_and_print_back():
    text = "IF slip IS large AND force IS NOT small THEN torque IS very_large WITH 0.5"
    rule = Rule.parse(text)
    assert rule == Rule(
        (Clause("slip", "large"), Clause("force", "small", negated=True)),
        (Clause("torque", "very_large"),),
        "and",
        0.5,
    )
    assert str(rule) == text and Rule.parse(str(rule)) == rule
    assert Rule.parse("if a is x or b is y then z is w").connective == "or"


@pytest.mark.parametrize(
    "text",
    [
        "slip IS large THEN torque IS big",
        "IF slip IS large",
        "IF slip large THEN torque IS big",
        "IF slip IS large AND force IS small OR x IS y THEN torque IS big",
        "IF slip IS large THEN torque IS big WITH 1.5",
        "IF slip IS large THEN torque IS NOT big",
        "IF slip IS large AND slip IS small THEN torque IS big",
        "IF slip IS large THEN torque IS big WITH heavy",
    ],
)
def test_malformed_rule_sentences_raise_configuration_error(text):
    with pytest.raises(ConfigurationError):
        Rule.parse(text)


def test_rules_naming_unknown_variables_or_sets_list_the_choices():
    with pytest.raises(ConfigurationError, match="AN, S, M, L"):
        grasp_system(extra_rules=("IF slip IS huge THEN torque IS VS",))
    with pytest.raises(ConfigurationError, match="slip, force"):
        grasp_system(extra_rules=("IF grip IS S THEN torque IS VS",))
    with pytest.raises(ConfigurationError, match="must be one of: centroid"):
        grasp_system(defuzzification="wtaver")


# -- Mamdani inference ----------------------------------------------------------------


def test_mamdani_matches_skfuzzy_control_on_the_tipping_problem():
    rng = np.random.default_rng(0)
    inputs = {"quality": rng.uniform(0, 10, 30), "service": rng.uniform(0, 10, 30)}
    # dx = 1e-3: slopes 1/12 and 1/13 give <= 2e-8 area per crossing, far below 1e-6.
    reference = run_skfuzzy(skfuzzy_tipping(25001), inputs, "tip")
    ours = tipping_system().evaluate(inputs)["tip"]
    assert np.abs(ours - reference).max() < 1e-6


@pytest.mark.parametrize("scalar", [False, True], ids=["array", "scalar"])
@pytest.mark.parametrize("weighted", [False, True], ids=["fam", "weights_and_not"])
def test_mamdani_matches_skfuzzy_control_on_the_slip_force_fam(weighted, scalar):
    rng = np.random.default_rng(1)
    inputs = {"slip": rng.uniform(0, 1, 30), "force": rng.uniform(0, 1, 30)}
    # dx = 1e-4 and slopes of 5: <= 1.25e-8 area per crossing.
    reference = run_skfuzzy(skfuzzy_grasp(10001, weighted), inputs, "torque")
    system = grasp_system((GRASP_NOT_RULE,), weights=True) if weighted else grasp_system()
    assert system.exact_outputs == ("torque",)
    if scalar:
        ours = [
            system.evaluate({"slip": s, "force": f})["torque"]
            for s, f in zip(*inputs.values(), strict=True)
        ]
    else:
        ours = system.evaluate(inputs)["torque"]
    assert np.abs(ours - reference).max() < 1e-6


def test_exact_centroid_is_the_limit_of_skfuzzy_as_its_universe_is_refined():
    rng = np.random.default_rng(2)
    inputs = {"quality": rng.uniform(0, 10, 12), "service": rng.uniform(0, 10, 12)}
    ours = tipping_system().evaluate(inputs)["tip"]
    coarse = np.abs(run_skfuzzy(skfuzzy_tipping(251), inputs, "tip") - ours).max()
    fine = np.abs(run_skfuzzy(skfuzzy_tipping(2501), inputs, "tip") - ours).max()
    assert fine < coarse / 50  # O(dx^2): 10x finer is 100x closer


@pytest.mark.parametrize("method", ["centroid", "bisector", "mom", "som", "lom"])
@pytest.mark.parametrize("points", [26, 101])
def test_sampled_mamdani_matches_skfuzzy_defuzz_at_the_same_resolution(method, points):
    fuzz = pytest.importorskip("skfuzzy")
    system = tipping_system(resolution=points, defuzzification=method)
    universe = np.linspace(0, 25, points)
    sets = {"low": [0, 0, 13], "medium": [0, 13, 25], "high": [13, 25, 25]}
    curves = {n: fuzz.trimf(universe, abc) for n, abc in sets.items()}
    x_in = np.linspace(0, 10, 101)
    auto = {n: fuzz.trimf(x_in, abc) for n, abc in
            {"poor": [0, 0, 5], "average": [0, 5, 10], "good": [5, 10, 10]}.items()}  # fmt: skip
    rng = np.random.default_rng(3)
    for quality, service in rng.uniform(0, 10, (25, 2)):
        q = {n: fuzz.interp_membership(x_in, mf, quality) for n, mf in auto.items()}
        s = {n: fuzz.interp_membership(x_in, mf, service) for n, mf in auto.items()}
        levels = {"low": max(q["poor"], s["poor"]), "medium": s["average"],
                  "high": max(s["good"], q["good"])}  # fmt: skip
        aggregated = np.max([np.fmin(levels[n], curves[n]) for n in sets], axis=0)
        reference = fuzz.defuzz(universe, aggregated, method)
        ours = system.evaluate({"quality": quality, "service": service})["tip"]
        assert ours == pytest.approx(reference, abs=1e-12)


def test_toolbox_tipper_reproduces_matlab_documented_evalfis_outputs():
    # MathWorks' evalfis page: tipper at [2 1; 4 5; 7 8] gives 7.0169, 14.4585, 20.3414
    # with its default 101 samples of the output range.
    system = loads_fis(TIPPER_FIS, resolution=101)
    out = system.evaluate({"service": np.array([2, 4, 7]), "food": np.array([1, 5, 8])})
    np.testing.assert_allclose(out["tip"], [7.0169, 14.4585, 20.3414], atol=5e-5)
    exact = loads_fis(TIPPER_FIS).evaluate({"service": 2, "food": 1})["tip"]
    assert abs(exact - 7.0169) < 5e-3  # the toolbox's 101-point grid error


def aggregated(system: FuzzySystem, inputs: dict[str, float]):
    """Max-min aggregated output set of a one-output system, written independently."""

    def membership(variable: Variable, term: str, x: float) -> float:
        mf = variable.terms[term]
        assert isinstance(mf, MembershipFunction)
        return float(mf(x))

    levels: dict[str, float] = {}
    for rule in system.rules:
        degrees = []
        for clause in rule.antecedent:
            variable = next(v for v in system.inputs if v.name == clause.variable)
            mu = membership(variable, clause.term, inputs[clause.variable])
            degrees.append(1 - mu if clause.negated else mu)
        strength = (min(degrees) if rule.connective == "and" else max(degrees)) * rule.weight
        term = rule.consequent[0].term
        levels[term] = max(levels.get(term, 0.0), strength)
    output = system.outputs[0]
    return lambda y: max(min(w, membership(output, t, y)) for t, w in levels.items())


def test_exact_centroid_matches_quadrature_with_shoulders_and_trapezoids_inside_the_range():
    level = Variable("level", (0, 1), {"low": T(0, 0, 1), "high": T(0, 1, 1)})
    shapes = {"a": Trapezoidal(0.1, 0.2, 0.35, 0.6), "b": T(0.3, 0.3, 0.7),  # a jump at 0.3
              "c": T(0.5, 0.9, 0.9), "d": Trapezoidal(-0.5, 0.5, 0.6, 1.5)}  # fmt: skip
    rules = [
        "IF level IS low THEN out IS a",
        "IF level IS high THEN out IS b WITH 0.8",
        "IF level IS NOT low THEN out IS c WITH 0.6",
        "IF level IS high THEN out IS d WITH 0.3",
    ]
    system = FuzzySystem([level], [Variable("out", (0, 1), shapes)], rules)
    assert system.exact_outputs == ("out",)
    cells = np.linspace(0, 1, 41)  # holds every vertex; quad adapts to the other kinks

    def integral(f):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return sum(
                quad(f, a, b, epsabs=1e-15, epsrel=1e-13)[0]
                for a, b in zip(cells[:-1], cells[1:], strict=True)
            )

    for x in np.linspace(0, 1, 11):
        mu = aggregated(system, {"level": x})
        centroid = integral(lambda y, mu=mu: y * mu(y)) / integral(mu)
        assert system.evaluate({"level": x})["out"] == pytest.approx(centroid, abs=1e-12)


@pytest.mark.parametrize("method", ["bisector", "mom", "som", "lom"])
def test_exact_defuzzifiers_agree_with_a_fine_grid(method):
    rng = np.random.default_rng(4)
    inputs = {"slip": rng.uniform(0, 1, 200), "force": rng.uniform(0, 1, 200)}
    exact = grasp_system(defuzzification=method).evaluate(inputs)["torque"]
    grid = grasp_system(defuzzification=method, resolution=20001).evaluate(inputs)["torque"]
    assert np.abs(exact - grid).max() < 1e-4  # two grid spacings


def test_other_toolbox_methods_match_a_direct_computation():
    fuzz = pytest.importorskip("skfuzzy")
    options = {"and_method": "prod", "or_method": "probor", "implication": "prod",
               "aggregation": "sum", "resolution": 501}  # fmt: skip
    system = tipping_system(**options)
    assert system.exact_outputs == ()
    universe = np.linspace(0, 25, 501)
    curves = [fuzz.trimf(universe, abc) for abc in ([0, 0, 13], [0, 13, 25], [13, 25, 25])]
    for quality, service in np.random.default_rng(5).uniform(0, 10, (20, 2)):
        q = [T(0, 0, 5)(quality), T(0, 5, 10)(quality), T(5, 10, 10)(quality)]
        s = [T(0, 0, 5)(service), T(0, 5, 10)(service), T(5, 10, 10)(service)]
        strengths = [q[0] + s[0] - q[0] * s[0], s[1], s[2] + q[2] - s[2] * q[2]]
        total = sum(w * curve for w, curve in zip(strengths, curves, strict=True))
        reference = fuzz.defuzz(universe, total, "centroid")
        ours = system.evaluate({"quality": quality, "service": service})["tip"]
        assert ours == pytest.approx(reference, abs=1e-12)


def test_no_rule_firing_gives_the_middle_of_the_output_range():
    level = Variable("level", (0, 1), {"low": T(0, 0, 0.2), "high": T(0.8, 1, 1)})
    out = Variable("out", (2, 6), {"a": T(2, 3, 4), "b": T(4, 5, 6)})
    rules = ["IF level IS low THEN out IS a", "IF level IS high THEN out IS b"]
    for resolution in (None, 101):
        system = FuzzySystem([level], [out], rules, resolution=resolution)
        assert system.evaluate({"level": 0.5})["out"] == 4.0
        assert system.evaluate({"level": np.array([0.5, 0.0])})["out"][0] == 4.0


# -- Takagi-Sugeno inference ----------------------------------------------------------


def test_takagi_sugeno_weighted_average_matches_a_hand_computation_of_seed_000_eq_15():
    # slip 0.3: low 0.4, medium 0.6; slip rate 0.8: medium 0.4, high 0.6. Table 1 fires
    # (low, medium) -> S_low 0.16, (low, high) -> S_med 0.24, (medium, medium) -> S_med
    # 0.24, (medium, high) -> S_high 0.36; eq 15: (0.16 * 5 + 0.48 * 10 + 0.36 * 20) / 1.
    system = sugeno_system()
    assert system.evaluate({"slip": 0.3, "slip_rate": 0.8})["S11"] == pytest.approx(12.8, abs=1e-12)
    # With min AND the same rules weigh 0.4, 0.4, 0.4 and 0.6: 22 / 1.8.
    with_min = sugeno_system(and_method="min")
    assert with_min.evaluate({"slip": 0.3, "slip_rate": 0.8})["S11"] == pytest.approx(22 / 1.8)


def test_first_order_sugeno_matches_a_hand_computation():
    sets = {"small": T(0, 0, 2), "large": T(0, 2, 2)}
    outputs = {"flat": Constant(1.0), "ramp": Linear((2.0, -1.0), 0.5)}
    rules = [
        "IF x IS small AND y IS small THEN z IS flat",
        "IF x IS large OR y IS large THEN z IS ramp WITH 0.5",
    ]
    inputs = [Variable("x", (0, 2), sets), Variable("y", (0, 2), sets)]
    system = FuzzySystem(inputs, [Variable("z", (-5, 5), outputs)], rules, kind="sugeno")
    # x = 0.5: small 0.75, large 0.25; y = 1.5: small 0.25, large 0.75.
    # prod AND: 0.1875; probor OR: 0.8125, weighted 0.40625; ramp = 2*0.5 - 1.5 + 0.5 = 0.
    w1, w2, z2 = 0.75 * 0.25, 0.5 * (0.25 + 0.75 - 0.25 * 0.75), 0.0
    expected = (w1 * 1.0 + w2 * z2) / (w1 + w2)
    assert system.evaluate({"x": 0.5, "y": 1.5})["z"] == pytest.approx(expected, abs=1e-14)
    summed = FuzzySystem(inputs, [Variable("z", (-5, 5), outputs)], rules, kind="sugeno",
                         defuzzification="wtsum")  # fmt: skip
    assert summed.evaluate({"x": 0.5, "y": 1.5})["z"] == pytest.approx(w1 * 1.0 + w2 * z2)


def test_sugeno_linear_consequents_need_one_gain_per_input():
    sets = {"any": T(0, 0.5, 1)}
    with pytest.raises(ConfigurationError, match="one gain per input"):
        z = Variable("z", (0, 1), {"l": Linear((1, 2), 0)})
        FuzzySystem([Variable("x", (0, 1), sets)], [z], ["IF x IS any THEN z IS l"], kind="sugeno")


# -- .fis files -----------------------------------------------------------------------


@pytest.mark.parametrize(
    "build",
    [
        lambda: grasp_system((GRASP_NOT_RULE, "IF slip IS L OR force IS S THEN torque IS M"), True),
        sugeno_system,
        lambda: loads_fis(TIPPER_FIS),
    ],
    ids=["mamdani", "sugeno", "tipper"],
)
def test_saving_and_loading_a_fis_gives_an_identical_system(build, tmp_path):
    system = build()
    path = tmp_path / "system.fis"
    system.save_fis(path)
    loaded = load_fis(path)
    assert loaded == system
    assert dumps_fis(loaded) == path.read_text()
    rng = np.random.default_rng(6)
    lows, highs = zip(*(v.range for v in system.inputs), strict=True)
    inputs = {
        v.name: rng.uniform(lo, hi, 50)
        for v, lo, hi in zip(system.inputs, lows, highs, strict=True)
    }
    for name, values in system.evaluate(inputs).items():
        np.testing.assert_array_equal(loaded.evaluate(inputs)[name], values)


def test_round_trip_keeps_every_float_exactly():
    tricky = Variable("x", (-0.1, 1 / 3), {"a": T(-0.1, 1e-5, 1 / 3), "b": Gaussian(2**-30, 0.1)})
    out = Variable("y", (0, 1), {"c": Trapezoidal(0, 0.1 + 0.2, 0.7, 1)})
    system = FuzzySystem([tricky], [out], ["IF x IS a THEN y IS c WITH 0.3333333333333333"])
    assert loads_fis(dumps_fis(system)) == system


def test_saving_writes_the_toolbox_layout_byte_for_byte():
    assert dumps_fis(loads_fis(TIPPER_FIS)) == TIPPER_FIS
    assert dumps_fis(loads_fis(SEED_000_FIS)) == SEED_000_FIS


def test_a_hand_written_matlab_fis_is_read_as_the_system_it_describes():
    system = loads_fis(SEED_000_FIS)
    assert system == sugeno_system(name="sliding_surface")
    assert system.inputs[0].terms["low"] == T(0, 0, 0.5)
    assert system.rules[2] == Rule.parse("IF slip IS low AND slip_rate IS high THEN S11 IS medium")
    assert system.evaluate({"slip": 0.3, "slip_rate": 0.8})["S11"] == pytest.approx(12.8)
    tipper = loads_fis(TIPPER_FIS)
    assert tipper.rules[0] == Rule.parse("IF service IS poor OR food IS rancid THEN tip IS cheap")
    assert tipper.rules[1].antecedent == (Clause("service", "good"),)  # 0 = don't care


def test_negative_indices_in_a_fis_rule_mean_not():
    text = TIPPER_FIS.replace("3 2, 3 (1) : 2", "-1 2, 3 (0.5) : 1")
    rule = loads_fis(text).rules[2]
    assert rule == Rule.parse(
        "IF service IS NOT poor AND food IS delicious THEN tip IS generous WITH 0.5"
    )


def line_of(text: str, content: str) -> int:
    return text.splitlines().index(content) + 1


def without_section(text: str, header: str) -> str:
    lines = text.splitlines()
    start = lines.index(header)
    end = next((i for i in range(start + 1, len(lines)) if lines[i].startswith("[")), len(lines))
    return "\n".join(lines[:start] + lines[end:]) + "\n"


MALFORMED = {
    "missing_input_section": (
        without_section(SEED_000_FIS, "[Input2]"),
        line_of(SEED_000_FIS, "NumInputs=2"),
        "[Input2]",
    ),
    "missing_rules_section": (
        without_section(SEED_000_FIS, "[Rules]"),
        line_of(SEED_000_FIS, "NumRules=9"),
        "[Rules]",
    ),
    "missing_system_section": (without_section(SEED_000_FIS, "[System]"), 1, "[System]"),
    "bad_mf_type": (
        SEED_000_FIS.replace("'medium':'trimf',[0 0.5 1]", "'medium':'trinf',[0 0.5 1]", 1),
        line_of(SEED_000_FIS, "MF2='medium':'trimf',[0 0.5 1]"),
        "trinf",
    ),
    "bad_mf_params": (
        SEED_000_FIS.replace("[0 0.5 1]", "[0 1.5 1]", 1),
        line_of(SEED_000_FIS, "MF2='medium':'trimf',[0 0.5 1]"),
        "a <= b <= c",
    ),
    "rule_references_a_missing_mf": (
        SEED_000_FIS.replace("2 3, 3 (1) : 1", "2 4, 3 (1) : 1"),
        line_of(SEED_000_FIS, "2 3, 3 (1) : 1"),
        "set 4 of input 'slip_rate'",
    ),
    "rule_references_a_missing_output_set": (
        SEED_000_FIS.replace("3 3, 3 (1) : 1", "3 3, 7 (1) : 1"),
        line_of(SEED_000_FIS, "3 3, 3 (1) : 1"),
        "set 7 of output",
    ),
    "negated_consequent": (
        SEED_000_FIS.replace("2 2, 2 (1) : 1", "2 2, -2 (1) : 1"),
        line_of(SEED_000_FIS, "2 2, 2 (1) : 1"),
        "negated output",
    ),
    "rule_without_antecedent": (
        SEED_000_FIS.replace("2 2, 2 (1) : 1", "0 0, 2 (1) : 1"),
        line_of(SEED_000_FIS, "2 2, 2 (1) : 1"),
        "at least one input",
    ),
    "rule_weight_above_one": (
        SEED_000_FIS.replace("2 2, 2 (1) : 1", "2 2, 2 (1.5) : 1"),
        line_of(SEED_000_FIS, "2 2, 2 (1) : 1"),
        "[0, 1]",
    ),
    "wrong_mf_count": (
        SEED_000_FIS.replace("NumMFs=3", "NumMFs=4", 1),
        line_of(SEED_000_FIS, "NumMFs=3"),
        "no MF4",
    ),
    "more_mfs_than_declared": (
        SEED_000_FIS.replace("NumMFs=3", "NumMFs=2", 1),
        line_of(SEED_000_FIS, "MF3='high':'trimf',[0.5 1 1]"),
        "MF3",
    ),
    "fewer_rules_than_declared": (
        SEED_000_FIS.replace("NumRules=9", "NumRules=10"),
        line_of(SEED_000_FIS, "NumRules=9"),
        "NumRules=10",
    ),
    "more_rules_than_declared": (
        SEED_000_FIS.replace("NumRules=9", "NumRules=8"),
        line_of(SEED_000_FIS, "3 3, 3 (1) : 1"),
        "rule 9",
    ),
    "extra_input_section": (
        SEED_000_FIS.replace("NumInputs=2", "NumInputs=1"),
        line_of(SEED_000_FIS, "[Input2]"),
        "NumInputs=1",
    ),
    "rule_with_too_few_indices": (
        SEED_000_FIS.replace("1 2, 1 (1) : 1", "1, 1 (1) : 1"),
        line_of(SEED_000_FIS, "1 2, 1 (1) : 1"),
        "one whole number per input",
    ),
    "rule_without_weight": (
        SEED_000_FIS.replace("1 2, 1 (1) : 1", "1 2, 1 : 1"),
        line_of(SEED_000_FIS, "1 2, 1 (1) : 1"),
        "must read like",
    ),
    "bad_connective": (
        SEED_000_FIS.replace("1 2, 1 (1) : 1", "1 2, 1 (1) : 3"),
        line_of(SEED_000_FIS, "1 2, 1 (1) : 1"),
        "connective",
    ),
    "bad_range": (
        SEED_000_FIS.replace("Range=[5 20]", "Range=[20 5]"),
        line_of(SEED_000_FIS, "Range=[5 20]"),
        "finite numbers lo < hi",
    ),
    "unquoted_name": (
        SEED_000_FIS.replace("Name='slip_rate'", "Name=slip_rate"),
        line_of(SEED_000_FIS, "Name='slip_rate'"),
        "quoted",
    ),
    "unsupported_method": (
        SEED_000_FIS.replace("AndMethod='prod'", "AndMethod='mymin'"),
        line_of(SEED_000_FIS, "AndMethod='prod'"),
        "mymin",
    ),
    "mamdani_defuzz_on_sugeno": (
        SEED_000_FIS.replace("'wtaver'", "'centroid'"),
        line_of(SEED_000_FIS, "DefuzzMethod='wtaver'"),
        "wtaver, wtsum",
    ),
    "missing_key": (
        SEED_000_FIS.replace("NumOutputs=1\n", ""),
        line_of(SEED_000_FIS, "[System]"),
        "NumOutputs",
    ),
    "garbage_line": (
        SEED_000_FIS.replace("NumMFs=3\n", "NumMFs=3\nthree sets follow\n", 1),
        line_of(SEED_000_FIS, "NumMFs=3") + 1,
        "Key=value",
    ),
    "duplicate_section": (
        SEED_000_FIS + "\n[Input1]\nName='again'\n",
        len(SEED_000_FIS.splitlines()) + 2,
        "twice",
    ),
    "set_wholly_outside_the_range": (
        SEED_000_FIS.replace("MF3='high':'trimf',[0.5 1 1]", "MF3='high':'trimf',[1.5 2 2]", 1),
        line_of(SEED_000_FIS, "MF3='high':'trimf',[0.5 1 1]"),
        "zero over the whole Range [0 1]",
    ),
    "gaussian_set_far_outside_the_range": (
        SEED_000_FIS.replace("MF3='high':'trimf',[0.5 1 1]", "MF3='high':'gaussmf',[0.01 50]", 1),
        line_of(SEED_000_FIS, "MF3='high':'trimf',[0.5 1 1]"),
        "can never fire",
    ),
    "a_400_kb_rule_line_is_not_echoed_whole": (
        SEED_000_FIS.replace("1 2, 1 (1) : 1", "1 2, 1 (1) : 1" + " 7" * 200_000),
        line_of(SEED_000_FIS, "1 2, 1 (1) : 1"),
        "(400014 characters)",
    ),
}


@pytest.mark.parametrize(("text", "line", "reason"), MALFORMED.values(), ids=MALFORMED.keys())
def test_malformed_fis_raises_fis_format_error_at_the_right_line(text, line, reason, tmp_path):
    path = tmp_path / "broken.fis"
    path.write_text(text)
    with pytest.raises(FisFormatError) as error:
        load_fis(path)
    assert error.value.line == line
    assert error.value.path == str(path)
    assert reason in str(error.value)
    assert str(error.value).startswith(f"{path}, line {line}:")
    assert len(str(error.value)) < 400


def test_a_fis_file_that_is_not_utf8_names_its_path_and_line(tmp_path):
    path = tmp_path / "latin1.fis"
    path.write_bytes(SEED_000_FIS.replace("'slip_rate'", "'glissement_\xe0'").encode("latin-1"))
    with pytest.raises(FisFormatError, match="not UTF-8") as error:
        load_fis(path)
    assert error.value.line == line_of(SEED_000_FIS, "Name='slip_rate'")
    assert error.value.path == str(path)


@settings(max_examples=200, deadline=2000)
@given(
    cut=st.integers(min_value=0, max_value=len(SEED_000_FIS)),
    junk=st.text(max_size=40),
    lines=st.lists(st.integers(min_value=0, max_value=40), max_size=3),
)
def test_any_mangled_fis_text_loads_or_raises_fis_format_error(cut, junk, lines):
    """Splice junk into a valid file and drop lines: a system or the named error, no other."""
    kept = [line for i, line in enumerate(SEED_000_FIS.splitlines()) if i not in lines]
    text = "\n".join(kept)
    text = text[:cut] + junk + text[cut:]
    try:
        system = loads_fis(text)
    except FisFormatError as error:
        assert len(str(error)) < 400
        return
    assert system.inputs and system.outputs


# -- evaluation contract ---------------------------------------------------------------

SYSTEMS = {
    "mamdani_exact": lambda: grasp_system((GRASP_NOT_RULE,), weights=True),
    "mamdani_grid": lambda: grasp_system(resolution=301),
    "mamdani_bisector": lambda: grasp_system(defuzzification="bisector"),
    "mamdani_mom_grid": lambda: grasp_system(defuzzification="mom", resolution=301),
    "mamdani_or": tipping_system,
    "mamdani_prod_sum": lambda: tipping_system(implication="prod", aggregation="sum"),
    "tipper_gaussian": lambda: loads_fis(TIPPER_FIS),
    "sugeno": sugeno_system,
}


@pytest.mark.parametrize("build", SYSTEMS.values(), ids=SYSTEMS.keys())
def test_vectorised_evaluation_equals_looped_scalar_evaluation(build):
    system = build()
    rng = np.random.default_rng(7)
    inputs = {
        v.name: rng.uniform(v.range[0] - 0.1, v.range[1] + 0.1, (6, 7)) for v in system.inputs
    }
    batch = system.evaluate(inputs)
    for name in system.output_names:
        assert batch[name].shape == (6, 7)
        looped = np.array(
            [
                system.evaluate({n: float(a.flat[k]) for n, a in inputs.items()})[name]
                for k in range(42)
            ]
        ).reshape(6, 7)
        np.testing.assert_allclose(batch[name], looped, rtol=0, atol=1e-12)


# -- the scalar exact centroid (one sample per control period) ---------------------------

GRASP_SYSTEMS = {
    "dubey_grasp_fis": load_dubey_fis,
    "dubey_fuzzy_system": dubey_fuzzy_system,
    "birglen2005": force_fuzzy_system,
    "fam_weights_and_not": lambda: grasp_system((GRASP_NOT_RULE,), weights=True),
    "tipping_or": tipping_system,
}


def scalar_and_array(system: FuzzySystem, columns: dict[str, np.ndarray]):
    """The outputs of ``system`` for each sample one at a time, and for all of them at once."""
    (name,) = system.output_names
    samples = zip(*columns.values(), strict=True)
    scalar = [system.evaluate(dict(zip(columns, v, strict=True)))[name] for v in samples]
    return np.array(scalar), system.evaluate(columns)[name]


def samples_with_ties(system: FuzzySystem, rng: np.random.Generator, n: int):
    """``n`` samples over 110 % of each input range, then every vertex and range end."""
    columns = {}
    for v in system.inputs:
        lo, hi = v.range
        special = [lo, hi, *(x for mf in v.terms.values() for x, _ in mf.vertices or ())]
        random = rng.uniform(lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo), n)
        columns[v.name] = np.concatenate([random, rng.permutation(np.resize(special, n))])
    return columns


@pytest.mark.parametrize("build", GRASP_SYSTEMS.values(), ids=GRASP_SYSTEMS.keys())
def test_scalar_exact_centroid_equals_the_array_path_on_the_grasp_systems(build):
    system = build()
    assert system.exact_outputs == system.output_names
    scalar, batch = scalar_and_array(
        system, samples_with_ties(system, np.random.default_rng(9), 400)
    )
    np.testing.assert_allclose(scalar, batch, rtol=0, atol=1e-12)


# Vertices (and weights) on a 1e-6 grid of [0, 1], vertices also past it, often shared:
# sets far narrower than the range, or subnormal levels, are beyond what the array path
# resolves (it interpolates every set on one shifted axis, and levels near 5e-324 lose
# every digit in either path).
POINTS = st.floats(-0.3, 1.3).map(lambda p: round(p, 6)) | st.sampled_from([0.0, 0.25, 0.5, 1.0])
WEIGHTS = st.floats(0, 1).map(lambda w: round(w, 6))


@st.composite
def piecewise_linear_sets(draw, count):
    """Triangles and trapezoids on [0, 1] and past it, with shoulders and shared vertices."""
    sets = {}
    for k in range(count):
        params = sorted(draw(POINTS) for _ in range(draw(st.sampled_from([3, 4]))))
        sets[f"s{k}"] = Triangular(*params) if len(params) == 3 else Trapezoidal(*params)
    return sets


def on_range(name: str, lo: float, width: float, sets: dict) -> Variable:
    """A variable on ``[lo, lo + width]`` with ``sets`` drawn on [0, 1] moved onto it."""
    moved = {n: type(mf)(*(lo + width * p for p in mf.params)) for n, mf in sets.items()}
    return Variable(name, (lo, lo + width), moved)


@st.composite
def mamdani_systems(draw):
    """Max-min Mamdani systems with an exact output: any rules, AND/OR methods, NOT, weights."""
    ranges = st.tuples(st.floats(-5, 5), st.floats(0.1, 10))
    inputs = [
        on_range(f"x{i}", *draw(ranges), draw(piecewise_linear_sets(draw(st.integers(1, 4)))))
        for i in range(draw(st.integers(1, 3)))
    ]
    output = on_range("out", *draw(ranges), draw(piecewise_linear_sets(draw(st.integers(1, 6)))))
    rules = []
    for _ in range(draw(st.integers(1, 8))):
        tested = draw(st.lists(st.sampled_from(inputs), min_size=1, unique_by=lambda v: v.name))
        antecedent = tuple(
            Clause(v.name, draw(st.sampled_from(v.term_names)), draw(st.booleans())) for v in tested
        )
        consequent = (Clause("out", draw(st.sampled_from(output.term_names))),)
        weight = draw(st.sampled_from([1.0]) | WEIGHTS)
        rules.append(Rule(antecedent, consequent, draw(st.sampled_from(["and", "or"])), weight))
    methods = {"and_method": draw(st.sampled_from(["min", "prod"])),
               "or_method": draw(st.sampled_from(["max", "probor"]))}  # fmt: skip
    return FuzzySystem(inputs, [output], rules, **methods)


@settings(max_examples=150, deadline=None)
@given(system=mamdani_systems(), seed=st.integers(0, 2**32 - 1))
def test_scalar_exact_centroid_equals_the_array_path_on_random_systems(system, seed):
    assert system.exact_outputs == ("out",)
    scalar, batch = scalar_and_array(
        system, samples_with_ties(system, np.random.default_rng(seed), 20)
    )
    np.testing.assert_allclose(scalar, batch, rtol=0, atol=1e-12)


@settings(max_examples=150, deadline=None)
@given(
    sets=st.integers(1, 6).flatmap(piecewise_linear_sets),
    levels=st.lists(st.sampled_from([0.0, 0.5, 1.0]) | WEIGHTS, min_size=6, max_size=6),
    scale=st.sampled_from([1.0, 1e-3, 1e-9, 1e-12, 1e-100]),
)
def test_scalar_centroid_equals_defuzzify_down_to_tiny_clipping_levels(sets, levels, scale):
    # Tiny levels clip every set near its feet: the centroid stays a ratio of small areas.
    aggregate = ExactAggregate([mf.vertices for mf in sets.values()], 0.0, 1.0)
    row = [scale * w for w in levels[: len(sets)]]
    expected = aggregate.defuzzify(np.array([row]), "centroid", 0.5)[0]
    assert aggregate.centroid(row, 0.5) == pytest.approx(expected, abs=1e-12)


def test_scalar_centroid_of_many_overlapping_sets_falls_back_to_numpy_with_the_same_result():
    sets = [T(0, 0.3 + 0.04 * k, 1) for k in range(10)]  # 1023 overlapping groups
    aggregate = ExactAggregate([mf.vertices for mf in sets], 0.0, 1.0)
    assert aggregate._groups is None
    for row in np.random.default_rng(10).uniform(0, 1, (20, 10)):
        expected = aggregate.defuzzify(row[None], "centroid", 0.5)[0]
        assert aggregate.centroid(row.tolist(), 0.5) == pytest.approx(expected, abs=1e-15)


def test_scalar_centroid_of_nothing_fired_is_the_fallback():
    aggregate = ExactAggregate([T(0, 0.5, 1).vertices, T(0.5, 1, 1).vertices], 0.0, 1.0)
    assert aggregate.centroid([0.0, 0.0], 0.25) == 0.25


def test_large_batches_are_evaluated_in_chunks_with_the_same_results():
    system = grasp_system()
    rng = np.random.default_rng(8)
    n = 3 * system._chunk + 17
    inputs = {"slip": rng.uniform(0, 1, n), "force": rng.uniform(0, 1, n)}
    whole = system.evaluate(inputs)["torque"]
    parts = [system.evaluate({k: v[i : i + 500] for k, v in inputs.items()})["torque"]
             for i in range(0, n, 500)]  # fmt: skip
    np.testing.assert_array_equal(whole, np.concatenate(parts))


def test_scalars_give_python_floats_and_arrays_keep_their_shape():
    system = grasp_system()
    scalar = system.evaluate({"slip": 0.3, "force": np.float32(0.6)})["torque"]
    assert type(scalar) is float
    assert system.evaluate({"slip": np.array(0.3), "force": 0.6})["torque"].shape == ()
    assert system.evaluate({"slip": [0.1, 0.2], "force": 0.6})["torque"].shape == (2,)
    empty = system.evaluate({"slip": np.zeros((0, 3)), "force": np.zeros((0, 3))})["torque"]
    assert empty.shape == (0, 3)
    with pytest.raises(ConfigurationError, match="broadcastable"):
        system.evaluate({"slip": np.zeros(3), "force": np.zeros(4)})


def test_inputs_outside_the_range_are_clipped_to_it():
    system = grasp_system()
    assert system.evaluate({"slip": -3.0, "force": 7.0}) == system.evaluate(
        {"slip": 0.0, "force": 1.0}
    )
    out = system.evaluate({"slip": np.array([-3.0, 1.5]), "force": np.array([7.0, -1.0])})["torque"]
    np.testing.assert_array_equal(
        out, system.evaluate({"slip": [0.0, 1.0], "force": [1.0, 0.0]})["torque"]
    )


def test_missing_or_unexpected_input_names_raise_and_list_the_valid_names():
    system = grasp_system()
    with pytest.raises(ConfigurationError, match=r"\['slip', 'force'\].*missing \['force'\]"):
        system.evaluate({"slip": 0.2})
    with pytest.raises(ConfigurationError, match=r"unexpected \['grip'\]"):
        system.evaluate({"slip": 0.2, "force": 0.1, "grip": 1.0})


@pytest.mark.parametrize("bad", [math.nan, math.inf, np.array([0.1, np.nan])])
def test_non_finite_inputs_raise_instead_of_returning_nan(bad):
    with pytest.raises(ConfigurationError, match="'force'.*finite"):
        grasp_system().evaluate({"slip": 0.2, "force": bad})


def test_systems_are_immutable_values_that_compare_by_definition():
    assert grasp_system() == grasp_system()
    assert grasp_system() != grasp_system(resolution=101)
    shuffled = grasp_system(("IF force IS L AND slip IS L THEN torque IS VVL",))
    assert shuffled.rules[-1].antecedent[0].variable == "slip"  # .fis order
    with pytest.raises(TypeError):
        hash(grasp_system())
    with pytest.raises(AttributeError):
        grasp_system().rules = ()


def test_fuzzy_systems_pickle_and_infer_the_same_after():
    """Process pools and Dask workers receive systems by pickle (a read-only view did not)."""
    import pickle

    for system in (load_dubey_fis(), force_fuzzy_system()):
        copied = pickle.loads(pickle.dumps(system))
        rng = np.random.default_rng(3)
        for _ in range(20):
            inputs = {v.name: rng.uniform(*v.range) for v in system.inputs}
            assert copied.evaluate(inputs) == system.evaluate(inputs)
        assert [v.term_names for v in copied.inputs] == [v.term_names for v in system.inputs]
