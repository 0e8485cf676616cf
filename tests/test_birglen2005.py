"""The birglen2005 experiment (seed 002), over the seeds of a quick run.

One ``run(quick=True)`` (5 seeds: FSR devices and sensor noise drawn per seed) serves
every test. Every claim held on every seed tried (seeds 0-9 quick and 0-19 full when
this was written), so each is asserted on every seed; the mechanisms are checked seed
by seed, and each claim's computation on synthetic numbers.
"""

import json

import numpy as np
import pytest
from interact.experiments import birglen2005

from interact.experiment import write_result


@pytest.fixture(scope="module")
def result():
    return birglen2005.run(quick=True)


def per_seed(result, case, metric):
    return result.across_seeds(case, metric)


def test_every_claim_holds_on_every_seed(result):
    assert len(result.seeds) >= 5 and len(result.claims) == 9
    assert [c.claim for c in result.claims if c.fraction_holding < 1.0] == []


def test_every_case_runs_on_every_seed_without_a_nan_torque(result):
    names = {
        "release",
        "step_test",
        "fuzzy",
        "pid",
        "small_step_fuzzy",
        "small_step_pid",
        "slip_reflex",
        "slip_no_reflex",
        "deformation",
        "pinch",
    }
    assert set(result.cases) == names
    for seed_cases in result.seed_cases.values():
        assert set(seed_cases) == names
    for log in result.logs.values():
        assert np.isfinite(log["cmd.effort"]).all()


def test_release_keeps_about_half_the_grasp(result):
    fraction = per_seed(result, "release", "residual_fraction")
    assert np.all((0.4 < fraction) & (fraction < 0.65))
    assert np.all(per_seed(result, "release", "grasp_force_n") > 8.0)


def test_pid_is_tuned_from_each_seeds_step_test_for_the_fuzzy_rise_time(result):
    for cases in result.seed_cases.values():
        model, pid, fuzzy = cases["step_test"], cases["pid"], cases["fuzzy"]
        assert 15.0 < model["gain_n_per_nm"] < 25.0  # N of taxel force per N m of torque
        assert 0.0 < model["dead_time_s"] < 0.03  # the elliptic filter's lag and the drive
        assert pid["closed_loop_time_constant_s"] == pytest.approx(fuzzy["rise_time_s"] / 2.2)
        kp, ki, kd = birglen2005.imc_pid(
            model["gain_n_per_nm"],
            model["time_constant_s"],
            model["dead_time_s"],
            pid["closed_loop_time_constant_s"],
        )
        assert (pid["kp_nm_per_n"], pid["ki_nm_per_n_s"], pid["kd_nm_s_per_n"]) == (kp, ki, kd)
        # Similar speed: the PID is neither a sluggish nor a violent straw man.
        assert 0.5 < pid["rise_time_s"] / fuzzy["rise_time_s"] < 3.0


def test_square_wave_fuzzy_tracks_and_the_pid_palpates_in_a_stick_slip_limit_cycle(result):
    assert np.all(per_seed(result, "fuzzy", "overshoot_pct") < 5.0)
    assert np.all(per_seed(result, "pid", "overshoot_pct") > 10.0)
    assert np.all(per_seed(result, "fuzzy", "steady_oscillation_n") < 0.05)
    assert np.all(per_seed(result, "pid", "steady_oscillation_n") > 1.0)
    assert np.all(per_seed(result, "fuzzy", "steady_error_n") < 0.5)  # the FSRs' 5 % spread


def test_small_corrections_hunt_for_both_controllers(result):
    """Not a claim of the paper: below the drive's stick-slip step, both hunt."""
    for name in ("small_step_fuzzy", "small_step_pid"):
        assert np.all(per_seed(result, name, "steady_oscillation_n") > 1.0)


def test_the_reflex_fires_and_limits_the_slip(result):
    assert np.all(per_seed(result, "slip_reflex", "slip_events") >= 1)
    delay = per_seed(result, "slip_reflex", "detection_delay_ms")
    assert np.all((0.0 < delay) & (delay < 100.0))
    plain = per_seed(result, "slip_no_reflex", "slip_mm")
    assert np.all(per_seed(result, "slip_reflex", "slip_mm") < 0.5 * plain)
    assert np.all(per_seed(result, "slip_no_reflex", "slip_events") == 0) and np.all(plain > 10.0)


def test_slow_deformation_stays_silent_because_its_drop_is_small(result):
    assert np.all(per_seed(result, "deformation", "slip_events") == 0)
    assert np.all(per_seed(result, "deformation", "slip_mm") < 1.0)
    # While the torque is constant the deformation is the detector's own case (force
    # falling, finger still): it stays silent because the drop is small, not by luck.
    assert np.all(per_seed(result, "deformation", "constant_torque_s") > 0.2)
    drop = per_seed(result, "deformation", "largest_drop_at_constant_torque_n")
    assert np.all((0.0 < drop) & (drop < 0.25 * per_seed(result, "deformation", "drop_bound_n")))


def test_the_pinch_is_held_by_the_distal_phalanx_alone_without_palpation(result):
    assert per_seed(result, "pinch", "distal_share") == pytest.approx(1.0)
    assert np.all(per_seed(result, "pinch", "palpations") == 0)
    assert np.all(per_seed(result, "pinch", "peak_force_n") < 1.5 * birglen2005.PINCH_N)


def synthetic_cases():
    """Round numbers for every metric a claim reads, so each claim's value is known."""
    return {
        "release": {"residual_fraction": 0.6},
        "fuzzy": {
            "overshoot_pct": 1.0,
            "steady_oscillation_n": 0.0,
            "palpations": 2.0,
            "slip_events": 0.0,
        },
        "pid": {"overshoot_pct": 15.0, "steady_oscillation_n": 2.0, "palpations": 4.0},
        "slip_reflex": {"slip_events": 1.0, "slip_mm": 5.0},
        "slip_no_reflex": {"slip_mm": 50.0},
        "deformation": {"slip_events": 1.0},
        "pinch": {"steady_error_n": 0.2},
    }


@pytest.mark.parametrize(
    "words, value, holds",
    [
        ("release", 0.1, True),
        ("square wave: the fuzzy controller's overshoot", -14.0, True),
        ("square wave: the fuzzy controller's steady oscillation", -2.0, True),
        ("square wave: the PID palpates", -1.0, False),  # 4 reversals, not more than 2 x 2 + 1
        ("square wave: the reflex never fires", 0.0, True),
        ("slip episode: the reflex fires", 1.0, True),
        ("slip episode: with the reflex", 0.1, True),
        ("slow local deformation", 1.0, False),
        ("pinch", 0.2, True),
    ],
)
def test_each_claim_computes_its_value_from_one_seeds_cases(words, value, holds):
    (spec,) = [c for c in birglen2005.CLAIMS if c.text.startswith(words)]
    judged = spec.judge([synthetic_cases()])
    assert judged.value == pytest.approx(value) and judged.holds is holds


def test_metrics_json_follows_the_contract(result, tmp_path):
    write_result(result, tmp_path, replay=False)
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["experiment"] == "birglen2005"
    assert {"fuzzy", "pid", "slip_reflex", "slip_no_reflex", "deformation"} <= set(metrics["cases"])
    for claim in metrics["claims"]:
        assert set(claim) >= {"claim", "holds", "value", "bound", "seed_values"}
    assert (tmp_path / "fig6_square_wave.png").is_file()
    assert (tmp_path / "fig7_slip.png").is_file()


def test_the_help_lists_exactly_the_cases_a_quick_seed_reports(result):
    assert list(result.cases) and set(birglen2005.case_names(True)) == set(result.cases)
