"""The otoole2010 experiment (seed 000, Figs 4-8 and sec 3.2), over its seeds.

One ``run(quick=True)`` (5 seeds, each drawing the grasped objects) serves every test.
The tests assert the claims that held on every seed tried (seeds 0-9 quick and 0-19
full when this was written: all but the PD's slip specification), the mechanisms behind
the numbers seed by seed, and each claim's computation on synthetic numbers.
"""

import json
import math

import numpy as np
import pytest
from helpers import claim
from interact.experiments import otoole2010 as experiment

from interact.experiment import write_result

G = 9.81
NOMINAL_CASES = [n for n, c in experiment.CASES.items() if c.grasped == experiment.NOMINAL_OBJECT]
HEAVY_CASES = [n for n, c in experiment.CASES.items() if c.grasped == experiment.HEAVY_OBJECT]
# Every claim but the PD's slip specification held on every seed tried, the two thinnest
# with 1.2 % (Fig 5's slip) and 1.4 % (the heavy object's grip margin) to spare.
HOLDING_ON_EVERY_SEED = [
    spec.text for spec in experiment.CLAIMS if not spec.text.startswith("nominal: the PD keeps")
]


@pytest.fixture(scope="module")
def result():
    return experiment.run(quick=True)


def per_seed(result, case, metric):
    return result.across_seeds(case, metric)


def test_every_case_ran_on_every_seed_and_every_claim_is_a_number(result):
    assert len(result.seeds) >= 5
    assert set(result.cases) == set(experiment.CASES)
    for seed_cases in result.seed_cases.values():
        assert set(seed_cases) == set(experiment.CASES)
    assert len(result.claims) == 19
    for c in result.claims:
        assert np.all(np.isfinite(c.seed_values)) and math.isfinite(c.bound)


@pytest.mark.parametrize("words", HOLDING_ON_EVERY_SEED)
def test_the_claims_that_held_on_every_seed_tried_hold_on_every_seed(result, words):
    assert claim(result, words).fraction_holding == 1.0


@pytest.mark.parametrize(
    "cases, nominal",
    [(NOMINAL_CASES, experiment.NOMINAL_OBJECT), (HEAVY_CASES, experiment.HEAVY_OBJECT)],
)
def test_each_seed_draws_one_object_for_every_case_that_grasps_it(result, cases, nominal):
    spread = experiment.OBJECT_SPREAD
    for metric, centre in (
        ("object_mass_kg", nominal.mass_kg),
        ("object_mu_s", nominal.mu_s),
        ("object_mu_d", nominal.mu_d),
    ):
        draws = np.array([per_seed(result, case, metric) for case in cases])
        assert np.all(draws == draws[0])  # paired: the same object in every case of a seed
        assert np.all(np.abs(draws[0] / centre - 1.0) <= spread)
        assert len(set(draws[0])) == len(result.seeds)  # a new object on each seed


def test_the_pds_slip_is_the_drive_travel_it_needs_to_reach_m_g_over_mu_d(result):
    # k_p x = De (drive travel): the slip is the drive travel the PD needs, exactly. The
    # travel needed: a grip that stops the slide, above M g / mu_d (minus the viscous
    # help), from the 0.5 N start, through K L = 500 N/rad.
    slip = per_seed(result, "pd_nominal", "slip_mm")
    assert slip == pytest.approx(
        per_seed(result, "pd_nominal", "slip_from_drive_travel_mm"), rel=0.01
    )
    arresting = per_seed(result, "pd_nominal", "arresting_force_n")
    assert np.all(per_seed(result, "pd_nominal", "peak_normal_force_n") > arresting)
    least_travel_mm = 1e3 * 1.0 * (arresting - 0.5) / 500.0 / 0.7
    assert np.all(slip > 0.9 * least_travel_mm)


def test_the_fsmc_reaches_s_high_on_the_heavy_object_and_the_fixed_surface_stays_at_s_low(result):
    assert per_seed(result, "fsmc_heavy", "peak_slip_rate_gain") == pytest.approx(-40.0)
    assert per_seed(result, "smc_fixed_heavy", "peak_slip_rate_gain") == pytest.approx(-10.0)


def test_the_grip_ratios_are_against_each_seeds_own_object(result):
    for case in ("fsmc_nominal", "fsmc_heavy"):
        mass, mu_s, mu_d = (
            per_seed(result, case, m) for m in ("object_mass_kg", "object_mu_s", "object_mu_d")
        )
        assert per_seed(result, case, "holding_force_n") == pytest.approx(mass * G / mu_s)
        final = per_seed(result, case, "final_normal_force_n")
        assert per_seed(result, case, "grip_over_holding") == pytest.approx(
            final * mu_s / (mass * G)
        )
        assert per_seed(result, case, "grip_over_margin") == pytest.approx(
            final * mu_d / (1.5 * mass * G)
        )


def test_the_observer_settles_at_the_angle_that_holds_each_seeds_object(result):
    # Beyond M g / (mu_s K L): the rest position that holds the object.
    for case in ("fsmc_nominal", "fsmc_heavy"):
        holding = per_seed(result, case, "holding_force_n")
        assert np.all(per_seed(result, case, "rest_position_final_mrad") > 1e3 * holding / 500.0)


def test_the_rig_relay_rides_the_torque_limit_with_w_1_and_keeps_the_spec_with_w_10(result):
    assert np.all(per_seed(result, "rig_w1", "saturated_fraction") > 0.1)
    assert np.all(per_seed(result, "rig_w10", "slip_mm") < 10.0)


def synthetic_cases():
    """Round numbers for every metric a claim reads, so each claim's value is known."""
    base = {
        "slip_mm": 5.0,
        "peak_normal_force_n": 4.0,
        "chatter_urad": 2.0,
        "grip_over_holding": 1.2,
        "grip_over_margin": 0.5,
        "rest_position_settling_s": 0.1,
    }
    cases = {name: dict(base) for name in experiment.CASES}
    cases["pd_nominal"].update(slip_mm=12.0, peak_normal_force_n=5.0)
    cases["pd_inertia"].update(slip_mm=15.0, peak_normal_force_n=6.0)
    cases["fsmc_inertia"].update(slip_mm=5.1)
    cases["pd_heavy"].update(slip_mm=20.0)
    cases["smc_fixed_heavy"].update(slip_mm=10.0)
    cases["fsmc_heavy"].update(slip_mm=2.0, rest_position_settling_s=0.2, grip_over_margin=1.1)
    cases["fsmc_backlash_delay"].update(chatter_urad=100.0, slip_mm=5.5)
    cases["fsmc_backlash_delay_w10"].update(chatter_urad=3.0, slip_mm=6.6)
    cases["rig_w1"].update(chatter_urad=40.0)
    return cases


@pytest.mark.parametrize(
    "words, value, holds",
    [
        ("nominal: the PD keeps", 12.0, False),
        ("nominal: the FSMC keeps", 5.0, True),
        ("nominal: the PD's peak", 5.0 / 4.0, True),
        ("J = 0.1 (Fig 4): the FSMC's slip", 2.0, True),
        ("J = 0.1 (Fig 4): the FSMC's peak", 0.0, True),
        ("J = 0.1 (Fig 4): the PD's slip", 25.0, True),
        ("J = 0.1 (Fig 4): the PD's peak", 20.0, True),
        ("heavy smooth object (Fig 7)", 0.1, True),
        ("heavy smooth object: the fuzzy", 0.2, True),
        ("Fig 5: 2.4e-3", 50.0, True),
        ("Fig 5: ... and", 1.1, True),
        ("Fig 6: the boundary", 0.03, True),
        ("Fig 6: ... at the cost", 1.2, True),
        ("soft grasp, nominal object: the FSMC's", 1.2, True),
        ("soft grasp, nominal object: final", 0.5, True),
        ("soft grasp, heavy object: the FSMC's", 1.2, True),
        ("soft grasp, heavy object: final", 1.1, False),
        ("Fig 8", 2.0, True),
        ("sec 3.2 rig", 0.05, True),
    ],
)
def test_each_claim_computes_its_value_from_one_seeds_cases(words, value, holds):
    (spec,) = [c for c in experiment.CLAIMS if c.text.startswith(words)]
    judged = spec.judge([synthetic_cases()])
    assert judged.value == pytest.approx(value) and judged.holds is holds


def test_metrics_json_follows_the_contract(result, tmp_path):
    write_result(result, tmp_path, replay=False)
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["experiment"] == "otoole2010"
    assert set(metrics["cases"]) == set(experiment.CASES)
    assert metrics["seeds"] == result.seeds
    for entry in metrics["claims"]:
        assert set(entry) >= {"claim", "holds", "value", "bound", "fraction_holding"}
    for stem in (
        "fig4_inertia_mismatch",
        "fig5_backlash_delay",
        "fig6_boundary_layer",
        "fig7_objects",
        "fig8_observer",
        "fig10_rig",
    ):
        assert (tmp_path / f"{stem}.png").stat().st_size > 10_000


def test_the_help_lists_exactly_the_cases_a_quick_seed_reports(result):
    assert list(result.cases) and set(experiment.case_names(True)) == set(result.cases)
