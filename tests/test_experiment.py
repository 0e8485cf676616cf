"""interact.experiment: claims judged over seeds, the seed pool, metrics.json, the command line.

Everything here runs on synthetic numbers (a per-seed "experiment" that draws a few
values from its seed), so each statistic can be checked against a hand count.
"""

import json
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from interact.errors import ConfigurationError
from interact.experiment import (
    EVERY_SEED,
    FULL_SEEDS,
    HALF_OF_SEEDS,
    MOST_SEEDS,
    QUICK_SEEDS,
    SOME_CLAIMS_FAIL,
    Claim,
    Result,
    SeedClaim,
    SeedRun,
    experiment_main,
    order_statistic,
    parse_seeds,
    resolve_seeds,
    run_over_seeds,
    run_seeds,
    write_result,
)
from interact.log import Log


def synthetic_seed(seed, *, quick, keep_logs, progress):
    """A stand-in experiment: two cases whose metrics are drawn from the seed."""
    rng = np.random.default_rng(seed)
    noise = rng.normal(size=3)
    cases = {
        "a": {"x": 1.0 + 0.1 * noise[0], "seed": float(seed), "quick": float(quick)},
        "b": {"x": 2.0 + noise[1]},
    }
    logs = {}
    if keep_logs:
        log = Log({"seed": seed})
        log.append(0.0, {"true.noise": noise[2]})
        logs["a"] = log
    return SeedRun(cases, logs)


def failing_seed(seed, *, quick, keep_logs, progress):
    if seed == 2:
        raise ValueError("the plant diverged")
    return synthetic_seed(seed, quick=quick, keep_logs=keep_logs, progress=progress)


def text_metric_seed(seed, *, quick, keep_logs, progress):
    return SeedRun({"a": {"x": "12 mm"}})


CLAIMS = [
    SeedClaim.at_most("a.x stays below 2 (units)", lambda c: c["a"]["x"], 2.0),
    SeedClaim.at_least("a.x exceeds b.x (difference)", lambda c: c["a"]["x"] - c["b"]["x"], 0.0),
    # Synthetic, not a paper's: the seed numbers 0-5 never reach 1e6, so this claim fails
    # by construction on every run and machine. It checks how a failing claim is reported.
    SeedClaim.at_least("an impossible claim (seed)", lambda c: c["a"]["seed"], 1e6, EVERY_SEED),
]


def cases_of(values):
    """One seed's cases carrying ``values[k]`` as ``v`` (for claims on synthetic numbers)."""
    return [{"c": {"v": v}} for v in values]


def judged(comparison, values, bound, fraction):
    claim = SeedClaim("v", lambda c: c["c"]["v"], bound, comparison, fraction)
    return claim.judge(cases_of(values))


# ----------------------------------------------------------------- the statistic


@pytest.mark.parametrize(
    "comparison, fraction, bound, value, holds, holding",
    [
        ("at_most", MOST_SEEDS, 4.0, 4.0, True, 0.8),  # the 4th smallest of 5
        ("at_most", MOST_SEEDS, 3.5, 4.0, False, 0.6),
        ("at_most", EVERY_SEED, 4.5, 5.0, False, 0.8),  # the worst: the largest
        ("at_most", HALF_OF_SEEDS, 3.0, 3.0, True, 0.6),  # the median
        ("at_least", MOST_SEEDS, 2.0, 2.0, True, 0.8),  # the 4th largest of 5
        ("at_least", EVERY_SEED, 1.0, 1.0, True, 1.0),  # the worst: the smallest
        ("at_least", HALF_OF_SEEDS, 3.5, 3.0, False, 0.4),
    ],
)
def test_the_statistic_is_the_order_statistic_the_fraction_asks_for(
    comparison, fraction, bound, value, holds, holding
):
    claim = judged(comparison, [3.0, 1.0, 5.0, 2.0, 4.0], bound, fraction)
    assert claim.value == value and claim.bound == bound
    assert claim.holds is holds
    assert claim.fraction_holding == pytest.approx(holding)
    assert claim.seed_values == (3.0, 1.0, 5.0, 2.0, 4.0)  # in seed order
    assert claim.comparison == comparison and claim.required_fraction == fraction


def test_a_nan_seed_counts_as_not_holding_and_ranks_worst():
    values = [math.nan, 1.0, 1.0, 1.0, 1.0]
    worst = judged("at_most", values, 2.0, EVERY_SEED)
    assert math.isnan(worst.value) and not worst.holds and worst.fraction_holding == 0.8
    most = judged("at_least", values, 0.5, MOST_SEEDS)
    assert most.value == 1.0 and most.holds


@given(
    values=st.lists(
        st.one_of(st.floats(-10, 10), st.just(math.nan), st.just(math.inf)), min_size=1, max_size=25
    ),
    bound=st.floats(-10, 10),
    fraction=st.sampled_from([EVERY_SEED, MOST_SEEDS, HALF_OF_SEEDS, 0.9, 0.25, 1 / 3]),
    comparison=st.sampled_from(["at_most", "at_least"]),
)
def test_holds_means_the_comparison_holds_on_the_required_fraction_of_seeds(
    values, bound, fraction, comparison
):
    claim = judged(comparison, values, bound, fraction)
    per_seed = [v <= bound if comparison == "at_most" else v >= bound for v in values]
    assert claim.fraction_holding == pytest.approx(sum(per_seed) / len(values))
    assert claim.holds == (sum(per_seed) >= math.ceil(fraction * len(values) - 1e-9))
    # ... and the statistic compared with the bound says the same.
    against = claim.value <= bound if comparison == "at_most" else claim.value >= bound
    assert claim.holds == against


def test_order_statistic_counts_from_the_good_side():
    assert order_statistic([5.0, 1.0, 3.0], 1, best_low=True) == 1.0
    assert order_statistic([5.0, 1.0, 3.0], 1, best_low=False) == 5.0
    assert order_statistic([5.0, 1.0, 3.0], 3, best_low=False) == 1.0


def test_the_claim_text_states_the_statistic_and_the_seed_count():
    assert judged("at_most", [1.0] * 5, 2.0, MOST_SEEDS).claim == "v [on >= 80 % of 5 seeds]"
    assert judged("at_most", [1.0] * 20, 2.0, EVERY_SEED).claim == "v [on every one of 20 seeds]"
    assert judged("at_least", [1.0] * 5, 0.0, HALF_OF_SEEDS).claim == "v [median of 5 seeds]"
    assert judged("at_most", [1.0] * 5, 2.0, MOST_SEEDS).statistic == "4th smallest of 5"
    assert judged("at_least", [1.0] * 20, 0.0, MOST_SEEDS).statistic == "16th largest of 20"


@pytest.mark.parametrize("fraction", [0.0, -0.5, 1.5, math.nan])
def test_a_fraction_outside_0_1_is_refused(fraction):
    with pytest.raises(ConfigurationError, match="fraction"):
        SeedClaim.at_most("v", lambda c: 0.0, 1.0, on=fraction)


def test_a_bound_must_be_a_finite_constant():
    with pytest.raises(ConfigurationError, match="bound"):
        SeedClaim.at_least("v", lambda c: 0.0, math.inf)


# ----------------------------------------------------------------- seeds


def test_default_seeds_are_5_quick_and_20_full_from_seed_0():
    assert QUICK_SEEDS >= 5 and FULL_SEEDS >= 20
    assert resolve_seeds(None, None, quick=True) == (list(range(QUICK_SEEDS)), 0)
    assert resolve_seeds(None, None, quick=False) == (list(range(FULL_SEEDS)), 0)


def test_seed_is_the_first_seed_of_a_count_and_the_showcase_of_a_list():
    assert resolve_seeds(3, 4, quick=True) == ([3, 4, 5, 6], 3)
    assert resolve_seeds(None, [7, 2, 9], quick=True) == ([7, 2, 9], 7)
    assert resolve_seeds(9, [7, 2, 9], quick=True) == ([7, 2, 9], 9)


@pytest.mark.parametrize(
    "seed, seeds, words",
    [
        (None, 0, "count must be >= 1"),
        (None, -3, "count must be >= 1"),
        (None, [1, -2], "seeds >= 0"),
        (None, [], "seeds >= 0"),
        (None, [1, 1], "once"),
        (4, [1, 2], "showcase seed"),
        (-1, 5, "seed=-1"),
        (None, True, "seeds"),
    ],
)
def test_bad_seeds_are_refused_with_the_fix(seed, seeds, words):
    with pytest.raises(ConfigurationError, match=words):
        resolve_seeds(seed, seeds, quick=True)


def test_parse_seeds_reads_a_count_a_range_and_a_list():
    assert parse_seeds("5") == 5
    assert parse_seeds("0:20") == list(range(20))
    assert parse_seeds("3,6,9") == [3, 6, 9]


@pytest.mark.parametrize("text", ["-3", "0", "abc", "5:2", "1:2:3", "2.5"])
def test_parse_seeds_refuses_other_text_naming_the_forms(text):
    with pytest.raises(ConfigurationError, match=r"--seeds.*(count|range)"):
        parse_seeds(text)


# ----------------------------------------------------------------- running


@pytest.fixture(scope="module")
def in_process():
    return run_over_seeds(
        "synthetic",
        synthetic_seed,
        CLAIMS,
        quick=True,
        seeds=[0, 1, 2, 3, 4, 5],
        workers=1,
        parameters={"gain": 8.0},
    )


def test_cases_are_the_median_over_seeds_and_each_seed_is_kept(in_process):
    drawn = [synthetic_seed(s, quick=True, keep_logs=False, progress=False) for s in range(6)]
    for case, metric in (("a", "x"), ("b", "x"), ("a", "seed")):
        per_seed = [run.cases[case][metric] for run in drawn]
        assert list(in_process.across_seeds(case, metric)) == per_seed
        assert in_process.cases[case][metric] == pytest.approx(np.median(per_seed))
    assert in_process.seeds == [0, 1, 2, 3, 4, 5]
    assert in_process.cases["a"]["quick"] == 1.0  # quick reached every seed


def test_only_the_showcase_seed_keeps_its_logs(in_process):
    assert in_process.showcase_seed == 0
    assert set(in_process.logs) == {"a"}
    assert in_process.logs["a"].metadata["seed"] == 0


def test_claims_are_judged_on_per_seed_values_and_a_failing_one_is_reported(in_process):
    below, exceeds, impossible = in_process.claims
    a_x = in_process.across_seeds("a", "x")
    difference = a_x - in_process.across_seeds("b", "x")
    assert below.seed_values == tuple(a_x) and exceeds.seed_values == tuple(difference)
    assert exceeds.fraction_holding == pytest.approx(np.mean(difference >= 0.0))
    # The judgement against its closed form: on every seed the value must reach 1e6.
    seeds = np.array(impossible.seed_values)
    assert seeds.tolist() == [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]  # the synthetic seed metric
    assert impossible.holds == bool(np.all(seeds >= 1e6))
    assert impossible.fraction_holding == pytest.approx(np.mean(seeds >= 1e6))
    assert impossible.value == seeds.min()  # the worst seed
    assert in_process.all_claims_hold == all(claim.holds for claim in in_process.claims)


def test_metrics_json_keeps_the_contract_and_adds_the_seed_keys(in_process, tmp_path):
    write_result(in_process, tmp_path)
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["experiment"] == "synthetic"
    assert metrics["cases"]["b"]["x"] == pytest.approx(in_process.cases["b"]["x"])
    assert metrics["parameters"] == {"gain": 8.0, "seed": 0, "seeds": [0, 1, 2, 3, 4, 5]}
    assert metrics["seeds"] == [0, 1, 2, 3, 4, 5] and metrics["showcase_seed"] == 0
    for entry, claim in zip(metrics["claims"], in_process.claims, strict=True):
        assert {"claim", "holds", "value", "bound"} <= set(entry)
        assert entry["holds"] is claim.holds and entry["claim"] == claim.claim
        assert entry["fraction_holding"] == claim.fraction_holding
        assert entry["seed_values"] == list(claim.seed_values)
        assert entry["statistic"] and entry["required_fraction"] == claim.required_fraction
    values = in_process.across_seeds("b", "x")
    spread = metrics["case_spread"]["b"]["x"]
    assert spread["min"] == values.min() and spread["max"] == values.max()
    assert spread["median"] == pytest.approx(np.median(values))
    assert spread["p05"] in values and spread["p95"] in values
    assert metrics["case_seeds"]["b"]["x"] == list(values)
    assert (tmp_path / "logs" / "a.npz").exists()


def test_a_single_run_claim_keeps_the_four_keys():
    entry = Claim.at_most("x below 1", 0.5, 1.0).as_dict()
    assert entry == {"claim": "x below 1", "holds": True, "value": 0.5, "bound": 1.0}
    assert "seeds" not in Result("legacy", {"c": {"v": 1.0}}).metrics()


def test_results_do_not_depend_on_the_worker_count(in_process):
    pooled = run_over_seeds(
        "synthetic",
        synthetic_seed,
        CLAIMS,
        quick=True,
        seeds=[0, 1, 2, 3, 4, 5],
        workers=2,
        parameters={"gain": 8.0},
    )
    assert pooled.metrics() == in_process.metrics()
    assert pooled.logs["a"]["true.noise"] == pytest.approx(in_process.logs["a"]["true.noise"])


def test_a_failing_seed_raises_its_error_and_names_the_seed(capsys):
    with pytest.raises(ValueError, match="diverged"):
        run_seeds(failing_seed, [0, 1, 2, 3], quick=True, showcase=0, workers=2, name="broken")
    assert "broken: seed 2 failed" in capsys.readouterr().err


def test_per_seed_lines_report_progress(capsys):
    run_seeds(synthetic_seed, [4, 5], quick=True, showcase=5, workers=1, progress=True, name="s")
    lines = [line for line in capsys.readouterr().err.splitlines() if line.startswith("s: ")]
    assert lines[0] == "s: 2 seeds in this process"
    assert lines[1].startswith("s: seed 5 done (1/2") and lines[2].startswith("s: seed 4 done (2/2")
    assert lines[2].endswith("about 0 s left)")


def test_a_metric_that_is_not_a_number_is_refused_naming_it():
    with pytest.raises(ConfigurationError, match=r"cases\['a'\]\['x'\] of seed 0"):
        run_seeds(text_metric_seed, [0], quick=True, showcase=0, workers=1)


@pytest.mark.parametrize("workers", [0, -1, 1.5, True])
def test_a_bad_worker_count_is_refused(workers):
    with pytest.raises(ConfigurationError, match="workers"):
        run_seeds(synthetic_seed, [0], quick=True, showcase=0, workers=workers)


# ----------------------------------------------------------------- the command line


def synthetic_run(quick=False, progress=False, seed=None, seeds=None, workers=None):
    return run_over_seeds(
        "synthetic",
        synthetic_seed,
        CLAIMS,
        quick=quick,
        seed=seed,
        seeds=seeds,
        workers=workers,
        progress=progress,
    )


def test_main_runs_the_seeds_and_exits_3_when_a_claim_fails(tmp_path, capsys):
    code = experiment_main(
        "synthetic",
        synthetic_run,
        ["--quick", "--seeds", "2:5", "--seed", "3", "--workers", "1", "--out", str(tmp_path)],
    )
    assert code == SOME_CLAIMS_FAIL
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["seeds"] == [2, 3, 4] and metrics["showcase_seed"] == 3
    out = capsys.readouterr().out
    assert "[FAIL] an impossible claim (seed) [on every one of 3 seeds]" in out


@pytest.mark.parametrize(
    "argv, words",
    [
        (["--seeds", "-3"], "--seeds"),
        (["--seeds", "x"], "--seeds"),
        (["--workers", "0"], "--workers"),
        (["--seed", "-1"], "--seed"),
        (["--seed", "7", "--seeds", "0:3"], "showcase seed"),
    ],
)
def test_main_refuses_bad_seed_arguments_before_running(argv, words, tmp_path, capsys):
    code = experiment_main("synthetic", synthetic_run, [*argv, "--out", str(tmp_path)])
    assert code == 2
    assert words in capsys.readouterr().err
    assert not (tmp_path / "metrics.json").exists()
