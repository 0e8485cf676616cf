"""The dubey1999 experiment (seed 001, Figs. 8-12), over the seeds of a quick run.

One ``run(quick=True)`` (5 seeds of sensor noise) serves every test. The tests assert
the claims that held on every seed tried (seeds 0-9 quick and 0-19 full when this was
written), the mechanisms seed by seed, and each claim's computation on synthetic
numbers. The claims left out (the steel relaxation's +10 %, both claims at the paper's
16 Hz) are the experiment's docstring's subject, not the tests'.
"""

import json
import math

import numpy as np
import pytest
from helpers import claim
from interact.experiments import dubey1999 as experiment

from interact.experiment import write_result
from interact.gripper.dubey import GraspUniverses
from interact.sim.dubey_rig import brass_bar

G = 9.81
MU = 0.52
HOLDING_ON_EVERY_SEED = (
    "fuzzy grasp, steel (Fig. 9)",
    "fuzzy grasp, brass (Fig. 10)",
    "fuzzy grasp: the object is held",
    "the heavier object gets the larger force",
    "each pull on the steel bar raises the motor torque",
    "the grasp recovers after each pull",
    "relaxation, brass (Fig. 12)",
    "relaxation, brass: the object is not dropped",
    "relaxation, steel: the object is not dropped",
    "the shipped dubey_grasp.fis",
)


@pytest.fixture(scope="module")
def result():
    return experiment.run(quick=True)


def per_seed(result, case, metric):
    return result.across_seeds(case, metric)


def test_every_case_ran_on_every_seed_and_every_claim_was_judged(result):
    assert len(result.seeds) >= 5
    assert set(experiment.CASES) | {"loop"} == set(result.cases)
    for seed_cases in result.seed_cases.values():
        assert set(seed_cases) == set(result.cases)
    assert len(result.claims) == 14
    for c in result.claims:
        assert math.isfinite(c.bound) and len(c.seed_values) == len(result.seeds)
    for log in result.logs.values():
        assert np.isfinite(log["cmd.effort"]).all()


@pytest.mark.parametrize("words", HOLDING_ON_EVERY_SEED)
def test_the_claims_that_held_on_every_seed_tried_hold_on_every_seed(result, words):
    assert claim(result, words).fraction_holding == 1.0


@pytest.mark.parametrize("case, mass", [("steel", 0.063), ("brass", 0.075)])
def test_the_fuzzy_grasp_holds_each_object_above_its_static_minimum(result, case, mass):
    assert per_seed(result, case, "mg_over_mu_n") == pytest.approx(mass * G / MU)
    force = per_seed(result, case, "holding_force_n")
    excess = per_seed(result, case, "holding_excess_pct")
    assert excess == pytest.approx(100.0 * (force / (mass * G / MU) - 1.0))
    # Held, not creeping: above the static minimum, the slip at rest, not dropped.
    assert np.all(force > per_seed(result, case, "static_minimum_n"))
    assert np.all(per_seed(result, case, "holding_slip_rate_mm_per_s") <= 0.1)
    assert np.all(per_seed(result, case, "dropped") == 0.0)


def test_the_holding_forces_sit_next_to_the_papers(result):
    # Paper: 1.25 N (steel, minimum 1.2 N) at 140 mN m and 1.45 N (brass) at 150 mN m.
    for case, force, torque in (("steel", 1.25, 140.0), ("brass", 1.45, 150.0)):
        assert per_seed(result, case, "holding_force_n") == pytest.approx(force, abs=0.1)
        assert per_seed(result, case, "holding_torque_mnm") == pytest.approx(torque, abs=10.0)
    # The no-object touch rests lower than the paper's 1 N: where Fig. 5's first row meets
    # the rig's closing curve, with a gentle touch that does not lock a higher state.
    touch = per_seed(result, "no_object", "steady_force_n")
    assert np.all((0.5 < touch) & (touch < 1.0))
    mass = per_seed(result, "loop", "brass_mass_back_calculated_kg")
    assert mass == pytest.approx(0.075, rel=0.1)


def test_each_pull_raises_the_torque_and_the_grasp_locks_at_a_higher_force(result):
    for k in (1, 2, 3):
        before = per_seed(result, "steel", f"pull{k}_torque_before_mnm")
        assert np.all(per_seed(result, "steel", f"pull{k}_torque_peak_mnm") >= before + 5.0)
        assert np.all(per_seed(result, "steel", f"pull{k}_slip_rate_after_mm_per_s") <= 0.1)
        # The grasp settles at a higher force after a pull: the locked states of sec 5.
        after = per_seed(result, "steel", f"pull{k}_force_after_n")
        assert np.all(after > per_seed(result, "steel", "holding_force_n"))


def test_at_the_papers_16_hz_the_loop_runs_at_16_hz_and_answers_the_02_n_pull(result):
    assert np.all(per_seed(result, "steel_16hz", "control_rate_hz") == 16.0)
    assert np.all(per_seed(result, "steel_16hz", "pull1_slip_rate_after_mm_per_s") <= 0.1)
    assert np.diff(result.logs["steel_16hz"].time) == pytest.approx(1.0 / 16.0)


@pytest.mark.parametrize("case, mass", [("brass_relaxation", 0.075), ("steel_relaxation", 0.063)])
def test_relaxation_brings_a_locked_grasp_down_once_above_the_static_minimum(result, case, mass):
    # A pull locked the grasp above the relaxation's +10 % band; relaxation took it down.
    assert np.all(per_seed(result, case, "excess_after_pull_pct") > 10.0)
    pull_end = experiment.RELAXATION_PULL.start_s + experiment.RELAXATION_PULL.duration_s
    assert np.all(per_seed(result, case, "relaxation_start_s") > pull_end)
    # One relaxation, finished (2 s dwells) before the last second the force is read on.
    assert np.all(per_seed(result, case, "relaxations") == 1.0)
    end = experiment.RELAXATION_DURATION_S - experiment.HOLD_WINDOW_S
    assert np.all(per_seed(result, case, "relaxation_end_s") < end)
    relaxed = per_seed(result, case, "relaxed_force_n")
    assert per_seed(result, case, "relaxed_excess_pct") == pytest.approx(
        100.0 * (relaxed / (mass * G / MU) - 1.0)
    )
    assert np.all(relaxed < per_seed(result, case, "force_after_pull_n"))
    assert np.all(relaxed > per_seed(result, case, "static_minimum_n"))
    assert np.all(per_seed(result, case, "holding_slip_rate_mm_per_s") <= 0.1)
    # Not dropped: the provoked slip is caught within millimetres, not centimetres.
    assert np.all(per_seed(result, case, "dropped") == 0.0)
    assert np.all(per_seed(result, case, "relaxation_slip_mm") < 2.0)


def test_without_the_step_across_the_gearhead_the_provoked_slip_runs_fast_and_long(result):
    # The mechanism of the fix: Fig. 11 taken literally (small steps from the relaxed
    # torque) leaves the finger stalled while the torque crosses the gearhead's friction
    # band, ~60 ms in which the brass bar falls; the slip input, saturating with the slip
    # rate, then shows the arrest late, and the torque overshoots.
    seed = result.showcase_seed
    literal, _ = experiment._relaxation(
        brass_bar(), experiment.RELAXATION_DURATION_S, seed, False, drive_friction_nm=0.0
    )
    fixed = result.seed_cases[seed]["brass_relaxation"]
    assert literal["dropped"] == 0.0
    assert (
        literal["relaxation_peak_slip_rate_mm_per_s"]
        > 3 * fixed["relaxation_peak_slip_rate_mm_per_s"]
    )
    assert literal["relaxation_slip_mm"] > 10 * fixed["relaxation_slip_mm"]
    assert literal["relaxed_excess_pct"] > fixed["relaxed_excess_pct"] + 3.0


def test_the_shipped_fis_runs_the_controller(result):
    assert np.all(per_seed(result, "loop", "fis_max_difference_nm") == 0.0)
    assert np.all(per_seed(result, "loop", "control_rate_hz") == 100.0)
    assert GraspUniverses().torque_peaks_nm[0] == pytest.approx(0.080)


def pulls(slip_rate_after, dropped=0.0):
    case = {"dropped": dropped, "holding_excess_pct": 20.0, "holding_slip_rate_mm_per_s": 0.0}
    for k, rate in enumerate(slip_rate_after, start=1):
        case.update(
            {
                f"pull{k}_slip_rate_after_mm_per_s": rate,
                f"pull{k}_torque_before_mnm": 100.0,
                f"pull{k}_torque_peak_mnm": 100.0 + 10.0 * k,
            }
        )
    return case


def synthetic_cases():
    """Round numbers for every metric a claim reads, so each claim's value is known."""
    relaxed = {"relaxed_excess_pct": 8.0, "relaxation_slip_mm": 0.5, "dropped": 0.0}
    return {
        "steel": {
            **pulls([0.01, 0.05, 0.02]),
            "holding_force_n": 1.25,
            "holding_slip_rate_mm_per_s": 0.02,
        },
        "brass": {
            "holding_excess_pct": 5.0,
            "holding_force_n": 1.45,
            "holding_slip_rate_mm_per_s": 0.03,
        },
        "steel_16hz": pulls([0.0, 20.0, 0.0], dropped=1.0),
        "brass_relaxation": {**relaxed, "relaxed_excess_pct": 12.0},
        "steel_relaxation": {**relaxed, "dropped": 1.0},
        "loop": {"fis_max_difference_nm": 0.0, "achievable_rate_hz": 1000.0},
    }


@pytest.mark.parametrize(
    "words, value, holds",
    [
        ("fuzzy grasp, steel", 20.0, True),
        ("fuzzy grasp, brass", 5.0, True),
        ("fuzzy grasp: the object is held", 0.03, True),
        ("the heavier object", 0.2, True),
        ("each pull", 10.0, True),
        ("the grasp recovers", 0.05, True),
        ("at the paper's 16 Hz loop, steel", 20.0, True),
        ("at the paper's 16 Hz loop, the grasp recovers", math.inf, False),  # dropped
        ("relaxation, brass (Fig. 12)", 12.0, False),
        ("relaxation, brass: the object", 0.5, True),
        ("relaxation, steel (Fig. 11)", 8.0, True),
        ("relaxation, steel: the object", math.inf, False),  # dropped
        ("the shipped dubey_grasp.fis", 0.0, True),
        ("the fuzzy controller keeps up", 1000.0, True),
    ],
)
def test_each_claim_computes_its_value_from_one_seeds_cases(words, value, holds):
    (spec,) = [c for c in experiment.CLAIMS if c.text.startswith(words)]
    judged = spec.judge([synthetic_cases()])
    assert judged.value == pytest.approx(value) and judged.holds is holds


def test_metrics_json_follows_the_design_contract(result, tmp_path):
    out = write_result(result, tmp_path / "dubey", replay=False)
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["experiment"] == "dubey1999"
    assert set(metrics["cases"]) == set(result.cases)
    assert [c["claim"] for c in metrics["claims"]] == [c.claim for c in result.claims]
    assert all(set(c) >= {"claim", "holds", "value", "bound"} for c in metrics["claims"])
    assert sorted(p.name for p in out.glob("*.png")) == sorted(
        f"dubey1999_{case}.png" for case in experiment.CASES
    )


def test_the_help_lists_exactly_the_cases_a_quick_seed_reports(result):
    assert list(result.cases) and set(experiment.case_names(True)) == set(result.cases)
