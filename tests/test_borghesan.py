"""Seed 003's claims (Borghesan & Melchiorri) on the quick run, over its seeds.

One ``run(quick=True)`` (5 seeds, the pool on the machine's cores) serves every test.
The tests assert the claims that held on every seed tried (seeds 0-9 quick and 0-19
full when this was written: all but the penetration), the physics each claim rests
on, seed by seed, and each claim's computation on synthetic numbers.
"""

import json

import numpy as np
import pytest
from helpers import claim
from interact.experiments import borghesan

from interact.cli import discover_experiments
from interact.experiment import write_result
from interact.sim.haptic import rig_friction

OTHERS = ("none", "stick_slip", "dahl")
HOLDING_ON_EVERY_SEED = (
    "free space: the momentum observer has the smallest RMS tension error",
    "free space: the momentum observer has no direction-dependent bias",
    "free space: near zero velocity",
    "virtual wall, K = 8: the stick-slip scheme keeps oscillating",
    "virtual wall: the Dahl scheme settles",
    "virtual wall: the momentum-observer scheme settles",
    "virtual wall: the momentum observer has the narrower cone",
)


@pytest.fixture(scope="module")
def result():
    return borghesan.run(quick=True)


def per_seed(result, case, metric):
    return result.across_seeds(case, metric)


def test_every_case_runs_on_every_seed_and_every_claim_is_finite(result):
    assert len(result.seeds) >= 5 and len(result.claims) == 8
    for c in result.claims:
        assert np.all(np.isfinite(c.seed_values)) and np.isfinite(c.bound)
        assert len(c.seed_values) == len(result.seeds)
    expected = {f"{kind}_{s}" for kind in ("free", "wall") for s in borghesan.SCHEMES}
    for speed in borghesan.APPROACH_SPEEDS:
        tag = f"wall_approach_{1e3 * speed:.0f}mm_per_s"
        expected |= {tag} | {f"{tag}_{s}" for s in borghesan.APPROACHED}
    assert expected | {"draws"} == set(result.cases)
    for seed_cases in result.seed_cases.values():
        assert set(seed_cases) == set(result.cases)


def test_each_seed_draws_its_own_cogging_phase_and_nominal_mass(result):
    phases = per_seed(result, "draws", "cogging_phase_deg")
    assert np.all((phases >= 0.0) & (phases < 360.0)) and len(set(phases)) == len(phases)
    assert phases[0] == pytest.approx(np.degrees(borghesan.cogging_phase(result.seeds[0])))
    ratio = per_seed(result, "draws", "nominal_mass_kg") / per_seed(
        result, "draws", "plant_mass_kg"
    )
    assert np.all(np.abs(ratio - 1.0) <= borghesan.MASS_SCALE)


@pytest.mark.parametrize("words", HOLDING_ON_EVERY_SEED)
def test_the_claims_that_held_on_every_seed_tried_hold_on_every_seed(result, words):
    assert claim(result, words).fraction_holding == 1.0


def test_free_space_the_momentum_observer_has_the_smallest_rms_error_on_each_seed(result):
    mo = per_seed(result, "free_momentum_observer", "rms_force_error_n")
    for scheme in OTHERS:
        assert np.all(mo < per_seed(result, f"free_{scheme}", "rms_force_error_n"))


def test_free_space_only_the_model_based_schemes_show_a_direction_dependent_bias(result):
    mo = np.abs(per_seed(result, "free_momentum_observer", "direction_bias_n"))
    assert np.all(mo < borghesan.BIAS_BOUND)
    for scheme in ("stick_slip", "dahl"):  # the plant's viscous term, which they do not model
        assert np.all(per_seed(result, f"free_{scheme}", "direction_bias_n") > 2.0 * mo)


def test_without_compensation_the_bias_is_the_friction_divided_by_one_plus_k(result):
    # Constant-speed balance: T - f_ref = F_friction(v) / (1 + K), of opposite signs in the
    # two directions; 0.28 m/s is about the mean speed of the |v| > 0.15 m/s samples.
    friction = rig_friction()
    expected = 2.0 * (friction.fc + friction.sigma2 * 0.28) / (1.0 + borghesan.GAIN)
    bias = per_seed(result, "free_none", "direction_bias_n")
    assert bias == pytest.approx(np.full_like(bias, expected), rel=0.1)


def test_virtual_wall_stick_slip_keeps_oscillating_while_dahl_and_the_observer_settle(result):
    band = borghesan.SETTLE_BAND_UM
    assert np.all(per_seed(result, "wall_stick_slip", "final_oscillation_position_um") > 2 * band)
    assert np.all(per_seed(result, "wall_stick_slip", "final_oscillation_n") > 0.1)
    for scheme in ("dahl", "momentum_observer"):
        assert np.all(per_seed(result, f"wall_{scheme}", "final_oscillation_position_um") < band)


def test_virtual_wall_penetration_is_set_by_statics(result):
    # With the hand a position source held still, the slider stops where the hand's
    # spring k_h meets the rendered wall: k_h (x_h - q) = 0.4 + K_wall (q - x_wall) + e,
    # e the tension's static error about the wall line. The observer cancels the cogging
    # and the stuck friction, so e = 0 whatever the seed's cogging phase; Dahl leaves
    # e != 0, of either sign depending on the cogging at the wall, and its depth shifts
    # by -e / (k_h + K_wall).
    wall, k_hand = borghesan.WALL, 500.0

    def static_error(scheme):
        depth = per_seed(result, f"wall_{scheme}", "final_penetration_mm") / 1e3
        line = wall.pretension + wall.stiffness * depth
        return per_seed(result, f"wall_{scheme}", "final_tension_n") - line

    observer, dahl = static_error("momentum_observer"), static_error("dahl")
    assert np.all(np.abs(observer) < 0.01)
    predicted = -1e3 * (dahl - observer) / (k_hand + wall.stiffness)
    shift = per_seed(result, "wall_dahl", "final_penetration_mm") - per_seed(
        result, "wall_momentum_observer", "final_penetration_mm"
    )
    assert shift == pytest.approx(predicted, abs=5e-4)


def approach(result, speed, scheme, metric):
    return per_seed(result, f"wall_approach_{1e3 * speed:.0f}mm_per_s_{scheme}", metric)


def test_a_faster_approach_saturates_the_drive_and_near_0_3_m_s_the_observer_overshoots_less(
    result,
):
    # The seed gives no approach speed for the wall. Quasi-static (0.2 m/s peak hand
    # speed) nothing saturates; near 0.3 m/s the impact starts to saturate the 15 N drive,
    # and the observer overshoots its settled depth less than Dahl; at 0.4 m/s both
    # saturate for several samples.
    for scheme in borghesan.APPROACHED:
        assert np.all(approach(result, 0.2, scheme, "saturated_samples") == 0)
        assert np.all(approach(result, 0.4, scheme, "saturated_samples") > 2)
    observer = approach(result, 0.3, "momentum_observer", "overshoot_mm")
    assert np.all(observer < approach(result, 0.3, "dahl", "overshoot_mm"))
    ratio = per_seed(result, "wall_approach_300mm_per_s", "depth_ratio_observer_to_dahl")
    depths = approach(result, 0.3, "momentum_observer", "max_penetration_mm")
    assert ratio == pytest.approx(depths / approach(result, 0.3, "dahl", "max_penetration_mm"))


def synthetic_cases():
    """Round numbers for every metric a claim reads, so each claim's value is known."""
    cases = {
        f"free_{s}": {
            "rms_force_error_n": e,
            "direction_bias_n": b,
            "near_zero_velocity_rms_error_n": z,
        }
        for s, e, b, z in (
            ("none", 0.4, 0.4, 0.5),
            ("stick_slip", 0.2, 0.05, 0.2),
            ("dahl", 0.16, 0.05, 0.15),
            ("momentum_observer", 0.08, -0.01, 0.1),
        )
    }
    for s, oscillation, cone, depth in (
        ("stick_slip", 70.0, 0.3, 0.9),
        ("dahl", 5.0, 0.2, 0.8),
        ("momentum_observer", 8.0, 0.1, 0.9),
    ):
        cases[f"wall_{s}"] = {
            "final_oscillation_position_um": oscillation,
            "cone_rms_n": cone,
            "max_penetration_mm": depth,
        }
    return cases


@pytest.mark.parametrize(
    "words, value, holds",
    [
        ("free space: the momentum observer has the smallest", 0.08 / 0.16, True),
        ("free space: the momentum observer has no direction", 0.01, True),
        ("free space: near zero velocity", 0.15 / 0.2, True),
        ("virtual wall, K = 8", 70.0, True),
        ("virtual wall: the Dahl scheme settles", 5.0, True),
        ("virtual wall: the momentum-observer scheme settles", 8.0, True),
        ("virtual wall: the momentum observer has the narrower cone", 0.5, True),
        ("virtual wall: the momentum observer has the smaller penetration", 0.9 / 0.8, False),
    ],
)
def test_each_claim_computes_its_value_from_one_seeds_cases(words, value, holds):
    (spec,) = [c for c in borghesan.CLAIMS if c.text.startswith(words)]
    judged = spec.judge([synthetic_cases()])
    assert judged.value == pytest.approx(value) and judged.holds is holds


def test_the_results_are_written_in_the_metrics_contract(result, tmp_path):
    write_result(result, tmp_path, replay=False)
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["experiment"] == "borghesan"
    assert len(metrics["claims"]) == 8
    for entry in metrics["claims"]:
        assert set(entry) >= {"claim", "holds", "value", "bound", "seed_values"}
    for stem in result.figures:
        assert (tmp_path / f"{stem}.png").stat().st_size > 10_000
    assert (tmp_path / "logs" / "wall_momentum_observer.npz").exists()
    assert "borghesan" in discover_experiments()


def test_the_help_lists_exactly_the_cases_a_quick_seed_reports(result):
    assert list(result.cases) and set(borghesan.case_names(True)) == set(result.cases)
