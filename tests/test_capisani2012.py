"""The capisani2012 reproduction over seeds: its claims as numbers, its mechanisms seed by seed.

One quick run (5 seeds on the machine's cores, about 2-3 min on 2 cores) feeds the tests.
They assert the paper's claims that held on every one of the seeds tried while this was
written (quick seeds 0-9: the ranking on the cylinder and on trajectory 1's plane, the
sliding modes beating PD everywhere, the force within +-10 %, the goal, the limits, the
replanning), the library behaviour the experiment rests on in every seed, and each
claim's computation on synthetic numbers. Claims that fail on some seeds (the tip's
torque channel and inertia, and trajectory 2 over the plane where the two sliding modes
tie) are reported by the experiment, never asserted here either way.
"""

import json
import math

import numpy as np
import pytest
from interact.experiments import capisani2012

from interact.experiment import write_result

CASES = [f"{t}_{o}" for t in capisani2012.TRAJECTORIES for o in capisani2012.OBSTACLES]
RUNS = [f"{case}_{law}" for case in CASES for law in capisani2012.LAWS]

# Claims that held on every one of the quick seeds 0-9 (the module docstring).
HELD_ON_EVERY_SEED_TRIED = (
    "fast free motion: compensated contact force",
    "every run ends within 2 mm of the goal",
    "no commanded torque beyond the limits",
    "no NaN or infinite torque",
    "second-order SM: force within +-10 % of R_d for most of the sliding contact",
    "traj1_planar: RMS position error second-order SM / first-order SM",
    "traj1_planar: RMS position error first-order SM / PD",
    "traj1_planar: RMS force error first-order SM / PD",
    "traj1_curved: RMS position error second-order SM / first-order SM",
    "traj1_curved: RMS position error first-order SM / PD",
    "traj1_curved: RMS force error second-order SM / first-order SM",
    "traj1_curved: RMS force error first-order SM / PD",
    "traj2_planar: RMS position error first-order SM / PD",
    "traj2_planar: RMS force error first-order SM / PD",
    "traj2_curved: RMS position error second-order SM / first-order SM",
    "traj2_curved: RMS position error first-order SM / PD",
    "traj2_curved: RMS force error second-order SM / first-order SM",
    "traj2_curved: RMS force error first-order SM / PD",
    "every run meets an obstacle and hands back to the path",
)


@pytest.fixture(scope="module")
def result():
    return capisani2012.run(quick=True)


def claim(result, text):
    matches = [c for c in result.claims if c.claim.startswith(text)]
    assert len(matches) == 1, [c.claim for c in result.claims]
    return matches[0]


def per_seed(result, case, metric):
    return result.across_seeds(case, metric)


def test_it_runs_five_seeds_and_judges_every_claim_over_them(result):
    assert result.seeds == [0, 1, 2, 3, 4]
    assert len(result.claims) == 25
    for c in result.claims:
        assert len(c.seed_values) == 5 and "seeds]" in c.claim
        assert c.fraction_holding == pytest.approx(np.mean([_holds(c, v) for v in c.seed_values]))


def _holds(c, value):
    return value <= c.bound if c.comparison == "at_most" else value >= c.bound


@pytest.mark.parametrize("text", HELD_ON_EVERY_SEED_TRIED)
def test_the_claims_that_held_on_every_seed_tried_hold(result, text):
    assert claim(result, text).holds


def test_the_tip_is_identified_in_force_and_mass_on_every_seed(result):
    # The force channels' parameters; the torque channel's (bias_tau, I) vary with the
    # seed's noise on a weakly excited inertia (module docstring), and are not asserted.
    for name in ("bias_x", "bias_y", "m", "m_lg"):
        assert np.all(per_seed(result, "identification", f"{name}_error_pct") < 5.0), name
    assert np.all(per_seed(result, "identification", "condition") < 1e6)


def test_compensation_removes_the_tips_own_load_in_fast_free_motion(result):
    compensated = per_seed(result, "compensation", "compensated_rms_n")
    raw = per_seed(result, "compensation", "uncompensated_rms_n")
    assert np.all(compensated < 0.05 * capisani2012.SETTINGS.desired_force)
    assert np.all(raw > 5 * compensated)
    assert np.all(per_seed(result, "compensation", "peak_tip_speed_m_s") > 1.0)  # fast motion


def test_every_run_of_every_seed_reaches_the_goal_within_the_limits_without_nan(result):
    for run in RUNS:
        assert np.all(per_seed(result, run, "goal_error_mm") < 2.0), run
        assert np.all(per_seed(result, run, "max_torque_demand_ratio") <= 1.0), run
        assert np.all(per_seed(result, run, "non_finite_torques") == 0.0), run
        assert np.all(per_seed(result, run, "contact_events") >= 1), run
        assert np.all(per_seed(result, run, "hand_backs") >= 1), run


def test_no_run_stalls_every_hand_back_rejoins_the_path_in_time_order(result):
    for metric in (
        "rejoin_timeouts",
        "runs_not_ending_on_the_path",
        "runs_not_starting_with_contact",
        "runs_with_unsorted_events",
    ):
        assert np.all(per_seed(result, "replanning", metric) == 0.0), metric


def test_the_showcase_seeds_events_are_logged_and_trajectory_2_meets_the_cylinder_head_on(
    result,
):
    events = result.parameters["events"]
    assert set(events) == set(RUNS)
    curved = [kind for _, kind in events["traj2_curved_pd"]]
    assert "alignment" in curved  # trajectory 2 meets the cylinder along its normal


def test_the_momentum_observer_is_compared_with_the_sensor(result):
    observer = result.seed_cases
    for cases in observer.values():
        nominal, exact = cases["momentum_observer"], cases["momentum_observer_plant_model"]
        assert math.isfinite(nominal["observer_rms_difference_n"])
        assert nominal["sensor_mean_n"] == pytest.approx(
            capisani2012.SETTINGS.desired_force, rel=0.25
        )
        assert math.isfinite(exact["observer_rms_difference_n"])


def test_results_follow_the_metrics_contract(result, tmp_path):
    write_result(result, tmp_path, replay=False)
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["experiment"] == "capisani2012"
    assert {"traj1_planar_pd", "identification", "compensation", "momentum_observer"} <= set(
        metrics["cases"]
    )
    for entry in metrics["claims"]:
        assert set(entry) >= {"claim", "holds", "value", "bound", "seed_values"}
    assert metrics["seeds"] == [0, 1, 2, 3, 4]
    assert len(metrics["case_seeds"]["traj1_planar_pd"]["rms_position_mm"]) == 5
    for stem in ("fig6_paths", "fig8_force", "table2"):
        assert (tmp_path / f"{stem}.png").stat().st_size > 20_000
    rows = capisani2012.table2(result.cases)
    assert len(rows) == 1 + 4 * 4 and rows[0][-1] == "SO/PD"


# ----------------------------------------------------------- claims on synthetic numbers


def _synthetic_cases(position, force):
    """One seed's cases: ``position[law]`` and ``force[law]`` on every trajectory x obstacle."""
    cases = {}
    for case in CASES:
        for law in capisani2012.LAWS:
            cases[f"{case}_{law}"] = {
                "rms_position_mm": position[law],
                "rms_force_n": force[law],
                "goal_error_mm": 0.5,
                "max_torque_demand_ratio": 0.7,
                "non_finite_torques": 0.0,
                "max_force_deviation": 0.05,
                "force_within_10pct": 1.0,
                "contact_events": 1.0,
                "hand_backs": 1.0,
            }
    cases["identification"] = {f"{name}_error_pct": 1.0 for name in capisani2012.THETA_NAMES} | {
        "I_error_pct": 12.0
    }
    cases["compensation"] = {"compensated_rms_n": 0.4}
    return cases


def test_the_claims_compute_their_ratios_worst_cases_and_counts_on_synthetic_numbers():
    cases = _synthetic_cases(
        position={"pd": 1.0, "fosm": 0.5, "sosm": 0.6}, force={"pd": 2.0, "fosm": 1.0, "sosm": 0.5}
    )
    cases["traj2_curved_pd"]["goal_error_mm"] = 3.0  # one run misses the goal
    values = {c.text: c.value(cases) for c in capisani2012.CLAIMS}
    assert values["traj1_planar: RMS position error second-order SM / first-order SM"] == 1.2
    assert values["traj2_curved: RMS force error first-order SM / PD"] == 0.5
    assert values["every run ends within 2 mm of the goal (worst run, mm)"] == 3.0
    assert values["tip identification: inertia I within 10 % (%)"] == 12.0
    assert values["every run meets an obstacle and hands back to the path (runs with both)"] == 12
    judged = {c.text: c.judge([cases] * 5) for c in capisani2012.CLAIMS}
    assert not judged["traj1_planar: RMS position error second-order SM / first-order SM"].holds
    assert judged["traj1_planar: RMS force error second-order SM / first-order SM"].holds
    assert not judged["every run ends within 2 mm of the goal (worst run, mm)"].holds


def test_the_help_lists_exactly_the_cases_a_quick_seed_reports(result):
    assert list(result.cases) and set(capisani2012.case_names(True)) == set(result.cases)
