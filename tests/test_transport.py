"""The transport experiment: the SMART3-S2 carries a grasped object, the slip modules on board.

One ``run(quick=True)`` (5 seeds) serves every test. The tests assert the claims that
held on every seed tried when this was written (seeds 0-4 quick: all but O'Toole's PD
specification with the object hanging, which fails on every seed as in otoole2010, and
the press's +-10 % force band, which the arm's stiction leaves 12 % wide on one seed of
five), the mechanisms behind the numbers, and what the run writes.
"""

import base64
import json
import math
import re

import numpy as np
import pytest
from helpers import claim
from interact.experiments import transport as experiment

from interact.experiment import write_result

NOT_ON_EVERY_SEED = (
    "O'Toole's PD keeps the slip below 10 mm, object hanging",
    "pressing the held object on the table",
)
HOLDING_ON_EVERY_SEED = [
    spec.text for spec in experiment.CLAIMS if not spec.text.startswith(NOT_ON_EVERY_SEED)
]
CASES = {f"{c}_{o}" for c in experiment.CONTROLLERS for o in experiment.ORIENTATIONS}
umsgpack = pytest.importorskip("umsgpack")


def _decoded_commands(path):
    text = path.read_text(encoding="utf-8")
    block = re.search(
        r'<script type="application/json" id="meshcat-commands">\n(.*?)\n</script>', text, re.S
    )
    assert block is not None
    return [umsgpack.unpackb(base64.b64decode(item)) for item in json.loads(block.group(1))]


@pytest.fixture(scope="module")
def result():
    return experiment.run(quick=True)


def test_every_case_ran_on_every_seed(result):
    assert len(result.seeds) >= 5
    assert set(result.cases) == CASES | {"press_hanging"}
    assert len(result.claims) == len(experiment.CLAIMS) == 17
    for c in result.claims:
        assert all(not math.isnan(v) for v in c.seed_values)


@pytest.mark.parametrize("words", HOLDING_ON_EVERY_SEED)
def test_the_claims_that_held_on_every_seed_tried_hold_on_every_seed(result, words):
    assert claim(result, words).fraction_holding == 1.0


def test_every_case_follows_the_same_path_with_the_same_accelerations(result):
    for seed_cases in result.seed_cases.values():
        peaks = [seed_cases[name]["peak_acceleration_m_per_s2"] for name in CASES]
        assert min(peaks) >= 2.5 and max(peaks) <= 1.25 * min(peaks)
        for name in CASES:
            assert seed_cases[name]["tracking_error_mm"] < 2.0, name


def test_the_fixed_grip_holds_at_rest_and_sideways_and_slips_only_under_the_lift(result):
    for seed_cases in result.seed_cases.values():
        hanging, sideways = seed_cases["fixed_hanging"], seed_cases["fixed_sideways"]
        assert hanging["slip_mm"] - hanging["transport_slip_mm"] < 0.5  # still before the path
        assert hanging["transport_slip_mm"] > 5.0
        # sideways only the arm's ~3 m/s^2 drives the slip: 1.2 m g / mu_d holds it
        assert sideways["dropped"] == 0.0 and sideways["slip_mm"] < 0.1


def test_the_press_runs_under_the_force_loop_with_the_object_against_the_palm(result):
    for seed_cases in result.seed_cases.values():
        press = seed_cases["press_hanging"]
        assert press["hybrid_fraction"] == 1.0
        assert abs(press["press_force_mean_n"] - 20.0) < 4.0
        # pressed from below, the object is pushed back into the hand, onto the palm
        assert press["press_slip_mm"] == pytest.approx(press["slip_mm"], abs=0.5)


def test_the_run_writes_its_figures_and_a_replay_with_the_gripper(result, tmp_path):
    out = write_result(result, tmp_path)
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["experiment"] == "transport"
    for orientation in experiment.ORIENTATIONS:
        assert (out / f"transport_{orientation}.png").stat().st_size > 10_000
    paths = {command.get("path", "") for command in _decoded_commands(out / "replay.html")}
    assert any(path.startswith("/meshcat/otoole_gripper_0/") for path in paths)


def test_the_orientations_turn_the_slip_axis_down_or_along_the_path():
    down, along = np.array([0.0, 0.0, -1.0]), np.array([1.0, 0.0, 0.0])
    for family, axis in (("otoole", down), ("dubey", down), ("birglen", np.array([0, 1, 0]))):
        hanging = experiment._orientation("hanging", family) @ axis
        sideways = experiment._orientation("sideways", family) @ axis
        np.testing.assert_allclose(hanging, down, atol=1e-12)
        np.testing.assert_allclose(sideways, along, atol=1e-12)


def test_the_help_lists_exactly_the_cases_a_quick_seed_reports(result):
    assert list(result.cases) and set(experiment.case_names(True)) == set(result.cases)
