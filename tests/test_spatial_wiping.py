"""The spatial_wiping experiment: the Panda wipes a table top, a ridge and a sphere.

One quick run on seeds 0 and 1 (two workers, about 2 min on 2 cores) feeds the tests. They
assert the library behaviour in every run (finite torques, every run completes, the
contact appears on the way down and vanishes after the path leaves the rim, the end on the
path, a hand-over at the ridge), the claims that held on every one of the seeds 0-19
while this was written, and each claim's computation on synthetic numbers. Claims that
fail (docs/experiments/spatial_wiping.md says which and why) are reported by the
experiment, never asserted here.
"""

import math

import numpy as np
import pytest
from interact.experiments import spatial_wiping

from interact.log import Log

SEEDS = [0, 1]
RUNS = (*spatial_wiping.LAWS, *spatial_wiping.SATURATION_CASES)

# Claims that held on every seed tried: the quick seeds 0-4 and the full run's 0-19
# (docs/experiments/spatial_wiping.md). Since the replanner runs in space (its settling
# gate), the table's rankings hold on all 20; the claims that held on fewer (the
# far face's sliding time and force band, the sphere's force band) are not asserted here.
HELD_ON_EVERY_SEED_TRIED = (
    "no NaN or infinite torque in any run",
    "every wiping run touches the table on the way down",
    "every table run ends within 1 mm of the path's goal",
    "seed 004's ranking: RMS position (tangent plane) error second-order SM / first-order SM",
    "seed 004's ranking: RMS position (tangent plane) error first-order SM / PD",
    "seed 004's ranking: RMS force error first-order SM / PD",
    "saturation pair: the scaled torque limits bind",
    "saturation pair: a limit binds while sliding",
    "saturation, clipped analytic torques: the force leaves +-10 % of R_d",
    "saturation: RMS true-force error in sliding contact, QP / clipped",
    "momentum observer on the nominal model",
    "ridge: at the crest the replanner hands the force loop over",
    "sphere: the estimated normal follows the sphere's",
    "sphere, seed 004's ranking: RMS position error first-order SM / PD",
)


@pytest.fixture(scope="module")
def result():
    return spatial_wiping.run(quick=True, seeds=SEEDS, workers=2)


def claim(result, text):
    matches = [c for c in result.claims if c.claim.startswith(text)]
    assert len(matches) == 1, [c.claim for c in result.claims]
    return matches[0]


def test_every_run_completes_with_finite_torques_and_no_fault(result):
    assert sorted(result.seed_cases) == SEEDS
    for cases in result.seed_cases.values():
        for run in RUNS:
            assert cases[run]["non_finite_torques"] == 0.0, run
            assert cases[run]["faults"] == 0.0, run
            assert cases[run]["final_error_mm"] < 1.0, run  # it reached the goal
        for run in (*spatial_wiping.RIDGE_CASES, *spatial_wiping.SPHERE_CASES):
            assert cases[run]["non_finite_torques"] == 0.0, run
            assert cases[run]["faults"] == 0.0, run
            assert cases[run]["contact_start_s"] < 1.5, run


def test_at_the_ridge_the_replanner_hands_the_force_loop_over_to_position_control(result):
    # event 3 (direction jump) or event 1 (contact lost) at the crest, then the far face
    for cases in result.seed_cases.values():
        for run in spatial_wiping.RIDGE_CASES:
            metrics = cases[run]
            assert metrics["events_direction_jump"] + metrics["events_contact_lost"] >= 1, run
            assert np.isfinite(metrics["crest_s"]), run


def test_the_contact_appears_on_the_way_down_and_vanishes_after_the_path_leaves_the_rim(result):
    for cases in result.seed_cases.values():
        for run in RUNS:
            metrics = cases[run]
            assert 0.5 < metrics["contact_start_s"] < 1.2, run  # touchdown, path descending
            assert metrics["contact_start_s"] < metrics["edge_s"] < metrics["contact_end_s"], run
            assert metrics["contact_end_after_edge_ms"] < spatial_wiping.EDGE_LOSS_MS, run


def test_the_torque_limits_bind_in_the_saturation_pair_not_under_pd_or_first_order_sm(result):
    for cases in result.seed_cases.values():
        assert cases["saturation_clip"]["saturated_fraction"] > 0.0
        assert cases["saturation_qp"]["saturated_fraction"] > 0.0
        for case in spatial_wiping.SATURATION_CASES:  # while sliding: the rate bound
            assert cases[case]["bound_sliding"] > 0.5, case
            assert cases[case]["rate_bound_sliding"] > 0.5, case
        for law in ("pd", "fosm"):  # second-order SM's chatter reaches a limit at times
            assert cases[law]["max_torque_demand_ratio"] < 1.0


@pytest.mark.parametrize("text", HELD_ON_EVERY_SEED_TRIED)
def test_the_claims_that_held_on_every_seed_tried_hold(result, text):
    assert claim(result, text).holds


def test_the_help_lists_exactly_the_cases_a_quick_seed_reports(result):
    assert list(result.cases) and set(spatial_wiping.case_names(True)) == set(result.cases)


# ------------------------------------------------------- the claims' computation


def _synthetic_log(hybrid, reference_xy):
    log = Log()
    for k, (on, xy) in enumerate(zip(hybrid, reference_xy, strict=True)):
        log.append(k * 0.1, {"ctrl.hybrid": float(on), "ctrl.reference": [*xy, 0.0], "ctrl.s": 2.0})
    return log


def test_the_sliding_mask_drops_the_samples_near_a_switch_of_the_force_loop():
    log = _synthetic_log([0, 1, 1, 1, 1, 1, 1, 1, 0, 0], [(0.0, 0.0)] * 10)
    mask = spatial_wiping.sliding_mask(log, margin=0.25)
    # on from t = 0.1 to 0.7, off at 0.8: kept where more than 0.25 s from 0.1 and 0.8
    np.testing.assert_array_equal(mask, [0, 0, 0, 0, 1, 1, 0, 0, 0, 0])


def test_the_edge_time_is_when_the_reference_leaves_the_table_radius():
    start = np.zeros(3)
    centre = spatial_wiping.TABLE_TOP_OFFSET[:2]
    radius = spatial_wiping.TABLE_RADIUS
    xy = [tuple(centre + [r, 0.0]) for r in np.linspace(0.0, 2.0 * radius, 10)]
    log = _synthetic_log([1] * 10, xy)
    # r = 0, 2/9, ... 2 radii: the first beyond one radius is the sixth (t = 0.5)
    assert spatial_wiping.edge_time(log, start) == pytest.approx(0.5)


def test_the_force_deviation_is_the_worst_relative_error_and_the_share_within_10_percent():
    deviation, within = spatial_wiping.force_deviation(np.array([10.0, 10.5, 12.0, 9.5]), 10.0)
    assert deviation == pytest.approx(0.2) and within == pytest.approx(0.75)
    assert all(math.isnan(v) for v in spatial_wiping.force_deviation(np.array([]), 10.0))


def test_the_bound_fractions_count_sliding_samples_at_the_magnitude_or_the_rate_bound():
    log = Log()
    efforts = ([0.0, 0.0], [1.0, 0.0], [1.5, 0.0], [1.5, 5.0])  # limits 10, 5; 1 N m a step
    for k, effort in enumerate(efforts):
        log.append(k * 0.1, {"ctrl.hybrid": 1.0, "cmd.effort": effort})
    fractions = spatial_wiping.bound_fractions(log, np.array([10.0, 5.0]), 1e3)
    # the rate bound on samples 1 and 3, the magnitude bound on sample 3
    assert fractions == {
        "bound_sliding": 0.5,
        "magnitude_bound_sliding": 0.25,
        "rate_bound_sliding": 0.5,
    }


def test_each_claim_reads_its_number_from_the_cases():
    run = {
        "rms_position_mm": 1.0,
        "rms_force_n": 1.0,
        "non_finite_torques": 0.0,
        "contact_start_s": 0.9,
        "edge_s": 3.2,
        "contact_end_after_edge_ms": 200.0,
        "contact_episodes": 1.0,
        "final_error_mm": 0.3,
        "max_force_deviation": 0.05,
        "saturated_fraction": 0.01,
        "bound_sliding": 0.9,
        "force_within_10pct": 0.5,
        "rms_true_force_n": 2.0,
        "jump_at_crest": 1.0,
        "handover_at_crest": 1.0,
        "far_face_sliding_s": 1.0,
        "far_face_rms_force_n": 1.0,
        "normal_error_deg": 1.0,
        "spurious_jumps": 0.0,
    }
    cases = {case: dict(run) for case in spatial_wiping.RUNS}
    cases["pd"].update(rms_position_mm=4.0, rms_force_n=2.0)
    cases["fosm"].update(rms_position_mm=2.0, rms_force_n=3.0)
    cases["sosm"].update(contact_episodes=2.0, contact_end_after_edge_ms=-10.0)
    cases["saturation_clip"].update(
        max_force_deviation=0.3, force_within_10pct=0.2, rms_true_force_n=5.0, bound_sliding=0.6
    )
    cases["momentum_observer"] = {"observer_vs_sensor_rms_n": 0.6}
    cases["momentum_observer_plant_model"] = {"observer_vs_true_rms_n": 0.7}
    values = {c.text: c.value(cases) for c in spatial_wiping.CLAIMS}
    text = "seed 004's ranking: RMS {} error {}"
    assert values[text.format("position (tangent plane)", "first-order SM / PD")] == 0.5
    assert values[text.format("force", "first-order SM / PD")] == 1.5
    assert (
        values[text.format("position (tangent plane)", "second-order SM / first-order SM")] == 0.5
    )
    assert (
        values[
            "every wiping run touches the table on the way down and loses it 0-1500 ms after"
            " the path leaves the rim (runs)"
        ]
        == 2
    )  # the sosm run lost it before the rim
    assert values["one contact, no bounce, per wiping run (most contact episodes in a run)"] == 2.0
    saturation = {t: v for t, v in values.items() if t.startswith("saturation")}
    assert saturation[next(t for t in saturation if "binds while sliding" in t)] == 0.6
    assert saturation[next(t for t in saturation if "share within" in t)] == pytest.approx(2.5)
    assert saturation[next(t for t in saturation if "RMS true-force" in t)] == pytest.approx(0.4)
    cases["ridge_fosm"].update(jump_at_crest=0.0, handover_at_crest=0.0)
    cases["ridge_sosm"].update(jump_at_crest=0.0, handover_at_crest=0.0)  # not in the first
    cases["ridge_pd"].update(far_face_sliding_s=0.2)
    cases["ridge_fosm"].update(far_face_rms_force_n=1.8)
    cases["ridge_sosm"].update(far_face_sliding_s=0.0, far_face_rms_force_n=9.0)  # not read
    cases["sphere_fosm"].update(normal_error_deg=2.5, rms_true_force_n=1.2)
    cases["sphere_sosm"].update(normal_error_deg=20.0, spurious_jumps=3.0)
    cases["sphere_pd"].update(rms_position_mm=3.0, rms_true_force_n=1.4)
    values = {c.text: c.value(cases) for c in spatial_wiping.CLAIMS}
    scenes = {t: v for t, v in values.items() if t.startswith(("ridge", "sphere"))}
    assert scenes[next(t for t in scenes if "fires the direction-jump event" in t)] == 1
    assert scenes[next(t for t in scenes if "hands the force loop over" in t)] == 1
    assert scenes[next(t for t in scenes if "second-order SM: the crossing" in t)] == 0.0
    assert scenes[next(t for t in scenes if "takes the far face back" in t)] == 0.2
    assert scenes[next(t for t in scenes if "on the far face" in t)] == 1.8
    assert scenes[next(t for t in scenes if "follows the sphere's" in t)] == 2.5  # not sosm's
    assert scenes[next(t for t in scenes if "never taken for a direction jump" in t)] == 3.0
    assert scenes[next(t for t in scenes if "the true normal force within" in t)] == 1.4
    sphere_ranking = "sphere, seed 004's ranking: RMS position error first-order SM / PD"
    assert scenes[sphere_ranking] == pytest.approx(1.0 / 3.0)
    judged = {c.text: c.judge([cases] * 2) for c in spatial_wiping.CLAIMS}
    assert not judged[text.format("force", "first-order SM / PD")].holds
    assert judged[text.format("position (tangent plane)", "first-order SM / PD")].holds
    clipped = [t for t in judged if t.startswith("saturation, clipped")]
    assert len(clipped) == 1 and judged[clipped[0]].holds
    plant_model = [t for t in judged if t.startswith("momentum observer on the plant's")]
    assert len(plant_model) == 1 and not judged[plant_model[0]].holds
