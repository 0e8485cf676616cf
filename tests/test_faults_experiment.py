"""The faults experiment: every controller under every fault kind, through the safety layer.

One ``run(quick=True)`` (5 seeds, every pair) serves the tests of the result: every pair
ran on every seed, the claims hold on every seed, the mechanisms behind them (the arm's
hybrid scheme gates its own NaN wrench samples; NaN encoder readings make it fail and
the layer steps in, the plant never seeing a NaN), and the baselines' degradation is 0.
A few fast tests check the experiment's own parts without the fixture.
"""

import json
import math

import numpy as np
import pytest
from interact.experiments import faults as experiment

from interact.loop import run as run_loop
from interact.sim.faults import FAULT_KINDS, Fault
from interact.types import Command, Observation

BASELINES = [f"{spec.name}.{experiment.FAULT_FREE}" for spec in experiment.CONTROLLERS]
ARMS = [spec.name for spec in experiment.CONTROLLERS if spec.family == "arm"]


@pytest.fixture(scope="module")
def result():
    return experiment.run(quick=True)


def test_every_pair_ran_on_every_seed(result):
    expected = {experiment.case_name(*pair) for pair in experiment.pairs()} | set(BASELINES)
    assert len(experiment.pairs()) == 450
    assert len(result.seeds) >= 5
    assert set(result.cases) == expected
    for seed_cases in result.seed_cases.values():
        assert set(seed_cases) == expected
        assert all(m["completed"] == 1.0 for m in seed_cases.values())


@pytest.mark.parametrize("index", range(len(experiment.CLAIMS)))
def test_each_claim_holds_on_every_seed(result, index):
    claim = result.claims[index]
    assert claim.claim.startswith(experiment.CLAIMS[index].text)
    assert claim.holds and claim.fraction_holding == 1.0
    assert claim.seed_values == (0.0,) * len(result.seeds)


def test_the_hybrid_scheme_gates_nan_wrench_samples_itself(result):
    """A NaN force sample never makes the arm's controller return a NaN torque."""
    for seed_cases in result.seed_cases.values():
        for arm in ARMS:
            for severity in experiment.SEVERITIES:
                for kind in ("nan", "inf"):
                    m = seed_cases[experiment.case_name(arm, "wrench", kind, severity)]
                    assert m["controller_non_finite"] == 0.0 and m["controller_errors"] == 0.0
                    assert m["replaced"] == 0.0 and m["plant_non_finite"] == 0.0
            severe = seed_cases[experiment.case_name(arm, "wrench", "nan", "severe")]
            assert severe["fault_hits"] > 0.0


def test_nan_encoders_are_held_over_by_the_hybrid_scheme_itself(result):
    """NaN joint readings: the hybrid holds its last good reading; no error, no NaN."""
    for seed_cases in result.seed_cases.values():
        for arm in ARMS:
            for kind in ("nan", "inf"):
                m = seed_cases[experiment.case_name(arm, "encoders", kind, "severe")]
                assert m["fault_hits"] > 0.0
                assert m["controller_errors"] == 0.0 and m["controller_non_finite"] == 0.0
                assert m["plant_non_finite"] == 0.0 and m["limit_violations"] == 0.0


def test_watchdog_catches_long_dropouts_and_not_a_stuck_driver(result):
    """Severe dropouts outlast the stale time; a frozen driver still reports fresh samples."""
    for seed_cases in result.seed_cases.values():
        for spec in experiment.CONTROLLERS:
            watched = spec.channels[0].name
            dropout = seed_cases[experiment.case_name(spec.name, watched, "dropout", "severe")]
            stuck = seed_cases[experiment.case_name(spec.name, watched, "stuck", "severe")]
            assert dropout["safe_mode_periods"] > 0.0, spec.name
            assert stuck["safe_mode_periods"] == 0.0, spec.name


def test_the_baselines_degradation_is_zero_and_faulty_ones_are_finite(result):
    for seed_cases in result.seed_cases.values():
        for name in BASELINES:
            m = seed_cases[name]
            assert math.isfinite(m["metric"]) and m["metric"] >= 0.0
            assert m["degradation"] == 0.0 and m["degradation_rel"] == 0.0
            assert m["fault_hits"] == 0.0 and m["interventions"] == 0.0
            assert m["peak_rate_fraction"] < 1.0
        for name, m in seed_cases.items():
            assert math.isfinite(m["degradation"]) and math.isfinite(m["degradation_rel"]), name
            if name.split(".")[0] in ARMS:
                assert math.isfinite(m["tip_deviation_mm"]) and m["tip_deviation_mm"] >= 0.0


def test_result_has_the_figures_the_replay_and_serialises(result):
    assert set(result.figures) == {"heat_map", "worst_run"}
    worst = result.parameters["worst_shown_case"]
    assert worst.startswith(f"{experiment.SHOWN}.") and worst in result.logs
    assert result.replay is not None and result.replay.log is result.logs[worst]
    document = json.loads(json.dumps(result.metrics()))
    assert document["experiment"] == "faults" and len(document["claims"]) == 4


# ------------------------------------------------------------ the experiment's parts


def test_a_copied_warm_start_continues_exactly_as_the_original():
    """The arm's kernel keeps views into its packed state: a copy must keep them too."""
    warm = experiment.warm_start("hybrid_pd", 3)
    logs = []
    for plant, controller in (warm.copy(), (warm.plant, warm.controller)):
        logs.append(run_loop(plant, experiment._Bare(controller, True), 0.05, warm.period))
    copied, original = logs
    assert np.ptp(original["true.q"], axis=0).max() > 1e-4  # the arm moves
    for name in ("true.q", "true.contact_force", "cmd.effort", "obs.wrench"):
        assert np.array_equal(copied[name], original[name]), name


def test_a_pair_is_repeatable():
    warm = experiment.warm_start("borghesan_dahl", 1)
    faults = experiment.faults_of("spike", "severe", experiment.LOAD_CELL, warm.window, warm.start)
    first, _ = experiment.run_pair(warm, faults, 7)
    second, _ = experiment.run_pair(warm, faults, 7)
    assert first == second and first["fault_hits"] > 0.0


class _OneSignal:
    """A plant with one scalar reading that is fresh every period."""

    time = 0.0

    def observe(self):
        return Observation(self.time, {"x": np.array(2.0)}, frozenset({"x"}))

    def apply(self, command):
        pass

    def advance(self, duration):
        self.time += duration

    def truth(self):
        return {}


def test_a_direction_jump_on_a_scalar_reads_its_projection():
    fault = Fault("direction_jump", "x", rate=1.0, size=3.0)
    plant, faulty = experiment._faulty(_OneSignal(), [fault], 0, {"x": 1})
    reading = plant.observe()["x"]
    assert reading.shape == () and reading == pytest.approx(2.0 * math.cos(3.0))
    assert faulty.hits == [1]


def test_severities_grow_and_use_the_channel_units():
    channel = experiment.WRENCH
    for kind in FAULT_KINDS:
        sizes = [experiment.fault_size(kind, s, channel, 0.3) for s in experiment.SEVERITIES]
        rates = [r for r, _ in sizes]
        assert rates == sorted(rates) and [s for _, s in sizes] == sorted(s for _, s in sizes)
    assert experiment.fault_size("spike", "severe", channel, 0.3)[1] == 5.0 * channel.scale
    assert experiment.fault_size("delay", "light", channel, 0.3)[1] == channel.period
    assert experiment.fault_size("bias_drift", "moderate", channel, 0.3)[1] == pytest.approx(
        0.5 * channel.scale / 0.3
    )


def test_the_plant_guard_counts_what_would_pass():
    plant = _OneSignal()
    guard = experiment._PlantGuard(plant, np.array([1.0]), np.array([100.0]))
    for t, effort in ((0.0, 0.5), (0.001, 0.55), (0.002, 0.9), (0.003, 1.5), (0.004, np.nan)):
        plant.time = t
        guard.apply(Command(np.array([effort])))
    assert guard.non_finite == 1
    assert guard.torque_violations == 1  # 1.5 beyond 1.0
    assert guard.rate_violations == 2  # 0.35 and 0.6 in 1 ms against 0.1
    assert guard.peak_rate_fraction == pytest.approx(6.0)


def test_a_nan_value_counts_as_the_worst_seed():
    cases = {"a.fault_free": {"plant_non_finite": 0.0}, "a.x": {"plant_non_finite": math.nan}}
    assert experiment._worst("plant_non_finite")(cases) == math.inf
    assert experiment._worst("plant_non_finite", baseline_only=True)(cases) == 0.0


def test_the_help_lists_exactly_the_cases_a_quick_seed_reports(result):
    assert list(result.cases) and set(experiment.case_names(True)) == set(result.cases)
