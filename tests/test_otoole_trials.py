"""Batched O'Toole trials: trial k of a batch is the scalar trial with the same parameters.

The references are independent of the batch: the otoole2010 experiment's own build of
each case run through ``interact.run``, and its ``case_metrics`` and ``chatter``. The
cases compared series by series are those whose runs do not amplify the last bit (the
FSMC with an inertia mismatch or the heavy object chatters on the backlash and parts
from any 1e-14 perturbation within 0.3 s; there only the slip and the peak force,
which do not chatter, are compared).
"""

import numpy as np
import pytest
from interact.experiments import otoole2010 as experiment

from interact import ConfigurationError, run
from interact.gripper.otoole import FuzzySlidingModeController, SlipPDController
from interact.gripper.otoole_trials import METRICS, SERIES, GripperTrials, chatter_urad
from interact.sim.gripper_plant import GripperParameters, GripperPlant, SlipSensors

DURATION = 0.3  # the catch and its settling (every slip has stopped by 0.15 s)
TOL = 1e-9


def scalar(case_name: str):
    """The experiment's trial of ``case_name``: its log and its metrics."""
    case = experiment.CASES[case_name]
    log = experiment.simulate(case, DURATION)
    return log, experiment.case_metrics(case, log)


def batch_of(template: str, **per_trial):
    plant, controller, period = experiment.build(experiment.CASES[template])
    trials = GripperTrials(plant, controller, **per_trial)
    return trials, trials.run(DURATION, period, keep_series=True), period


def assert_trial_is(results, k, log, metrics, series=("slip", "normal_force")):
    for name in series:
        np.testing.assert_allclose(
            results.series[name][:, k], log[f"true.{name}"], rtol=0, atol=TOL
        )
    np.testing.assert_allclose(results.time, log.time, rtol=0, atol=1e-15)
    for name in METRICS:
        if name in metrics:
            assert results.metrics[name][k] == pytest.approx(metrics[name], rel=TOL, abs=TOL)


def test_fsmc_trials_equal_the_experiments_scalar_trials_of_the_same_object_and_gains():
    trials, results, period = batch_of(
        "fsmc_nominal",
        object_mass_kg=[0.3, 0.7],
        mu_s=[0.8, 0.7],
        mu_d=[0.6, 0.45],
        gains={"switching_gain": [50.0, 35.0], "linear_gains": [[8.0, -1000.0, -15.0]] * 2},
    )
    log, metrics = scalar("fsmc_nominal")
    assert_trial_is(results, 0, log, metrics, SERIES[:-1])
    np.testing.assert_allclose(results.series["effort"][:, 0], log["cmd.effort"][:, 0], atol=TOL)
    # Trial 1 has no case of its own: its scalar twin, built by the public constructors.
    plant, controller = trials.trial(1)
    assert plant.object_mass == pytest.approx(0.7) and controller.switching_gain == 35.0
    twin = run(plant, controller, DURATION, period)
    assert_trial_is(results, 1, twin, {}, SERIES[:-1])
    assert results.metrics["slip_mm"][1] == pytest.approx(1e3 * twin["true.slip"][-1], abs=TOL)


def test_pd_trials_equal_the_heavy_object_and_the_inertia_mismatch_cases():
    heavy = experiment.HEAVY_OBJECT
    _, results, _ = batch_of(
        "pd_nominal",
        object_mass_kg=[heavy.mass_kg, 0.3],
        mu_s=[heavy.mu_s, 0.8],
        mu_d=[heavy.mu_d, 0.6],
        finger_inertia=[0.05, 0.1],
    )
    assert_trial_is(results, 0, *scalar("pd_heavy"))
    assert_trial_is(results, 1, *scalar("pd_inertia"))


def test_the_rig_trials_with_quantised_filtered_1_khz_sensors_equal_the_rig_cases():
    _, results, period = batch_of("rig_w1", gains={"boundary_layer": [1.0, 10.0]})
    assert period == experiment.RIG_PERIOD_S
    assert_trial_is(results, 0, *scalar("rig_w1"))
    assert_trial_is(results, 1, *scalar("rig_w10"))


def test_backlash_and_delay_trials_and_chattering_ones_agree_on_slip_and_peak_force():
    _, results, _ = batch_of("fsmc_backlash_delay", gains={"boundary_layer": [10.0]})
    assert_trial_is(results, 0, *scalar("fsmc_backlash_delay_w10"))
    heavy = experiment.HEAVY_OBJECT
    _, results, _ = batch_of(
        "fsmc_nominal",
        object_mass_kg=[heavy.mass_kg, 0.3],
        mu_s=[heavy.mu_s, 0.8],
        mu_d=[heavy.mu_d, 0.6],
        finger_inertia=[0.05, 0.1],
    )
    for k, case in enumerate(("fsmc_heavy", "fsmc_inertia")):
        log, metrics = scalar(case)
        np.testing.assert_allclose(results.series["slip"][:, k], log["true.slip"], atol=TOL)
        for name in ("slip_mm", "peak_normal_force_n", "slip_settling_s"):
            assert results.metrics[name][k] == pytest.approx(metrics[name], rel=TOL)


def test_the_experiments_batched_seeds_report_the_metrics_of_its_scalar_runs():
    """otoole2010.run_batch's path: each case one batch over the seeds' drawn objects.

    Every metric where the run does not chatter; the slip and the peak force of the heavy
    object's FSMC, which chatters on the backlash (module docstring).
    """
    seeds, names = [0, 7], ("pd_nominal", "fsmc_nominal", "rig_w10", "fsmc_heavy")
    batched = experiment.batch_cases(seeds, DURATION, 0.2, names)
    for seed, cases in zip(seeds, batched, strict=True):
        assert list(cases) == list(names)
        drawn = experiment.seed_cases(seed, 0.2)
        for name in names:
            case = drawn[name]
            reference = experiment.case_metrics(case, experiment.simulate(case, DURATION))
            assert set(cases[name]) == set(reference)
            compared = ("slip_mm", "peak_normal_force_n") if name == "fsmc_heavy" else reference
            for metric in compared:
                assert cases[name][metric] == pytest.approx(reference[metric], rel=TOL, abs=TOL), (
                    metric
                )
    assert batched[0]["pd_nominal"]["object_mass_kg"] != batched[1]["pd_nominal"]["object_mass_kg"]


def test_chatter_is_the_experiments_measure_per_column():
    rng = np.random.default_rng(4)
    time = np.arange(3000) * 1e-4
    angles = 0.2 + 1e-5 * rng.standard_normal((3000, 3)) + 1e-3 * time[:, None]
    columns = chatter_urad(time, angles, 0.01)
    for k in range(3):
        one = experiment.chatter(time, angles[:, k], 0.01)
        assert columns[k] == pytest.approx(one, rel=1e-12)
        assert chatter_urad(time, angles[:, k], 0.01) == pytest.approx(one, rel=1e-12)


def test_chatter_of_a_series_too_short_for_the_filter_is_nan_not_an_error():
    time = np.arange(15) * 1e-4
    assert np.isnan(chatter_urad(time, np.zeros(15), 0.0))
    assert np.all(np.isnan(chatter_urad(time, np.zeros((15, 2)), 0.0)))
    assert np.isnan(chatter_urad(np.arange(100) * 1e-4, np.zeros(100), 1.0))  # no window


def test_dropped_means_the_final_grip_cannot_hold_the_object():
    # A PD with no gain never closes: the 0.5 N grasp cannot hold 0.3 kg (it needs 3.7 N).
    _, results, _ = batch_of(
        "pd_nominal", gains={"proportional_gain": [0.7, 0.0], "derivative_gain": [0.08, 0.0]}
    )
    np.testing.assert_array_equal(results.metrics["dropped"], [0.0, 1.0])
    slip = results.series["slip"]
    assert slip[-1, 1] > 0.1 and np.all(np.diff(slip[-100:, 1]) > 0.0)  # still sliding away
    assert results.metrics["slip_settling_s"][1] == np.inf
    assert results.metrics["slip_mm"][0] < 20.0


def test_without_per_trial_values_n_copies_of_the_design_are_the_same_trial():
    plant, controller, period = experiment.build(experiment.CASES["pd_nominal"])
    results = GripperTrials(plant, controller, n_trials=3).run(0.05, period)
    for name in METRICS:
        values = results.metrics[name]
        assert np.all(values == values[0]), name
    assert results.series == {}


def test_bad_batches_are_refused_with_the_input_named():
    plant, fsmc, _ = experiment.build(experiment.CASES["fsmc_nominal"])
    with pytest.raises(ConfigurationError, match="one length"):
        GripperTrials(plant, fsmc, object_mass_kg=[0.3, 0.4], mu_d=[0.5])
    with pytest.raises(ConfigurationError, match="object_mass"):
        GripperTrials(plant, fsmc, object_mass_kg=[0.3, -1.0])
    with pytest.raises(ConfigurationError, match=r"mu_d\[1\]"):
        GripperTrials(plant, fsmc, mu_d=[0.5, float("nan")])
    with pytest.raises(ConfigurationError, match="mu_s"):
        GripperTrials(plant, fsmc, mu_s=[0.8, 0.5], mu_d=[0.6, 0.6])
    with pytest.raises(ConfigurationError, match="boundary_layer"):
        GripperTrials(plant, fsmc, gains={"boundary_layer": [1.0, 0.0]})
    with pytest.raises(ConfigurationError, match="linear_gains"):
        GripperTrials(plant, fsmc, gains={"linear_gains": [8.0, -1000.0]})
    with pytest.raises(ConfigurationError, match="proportional_gain"):
        GripperTrials(plant, fsmc, gains={"proportional_gain": [0.7]})
    with pytest.raises(ConfigurationError, match="n_trials"):
        GripperTrials(plant, fsmc)
    with pytest.raises(ConfigurationError, match="controller"):
        GripperTrials(plant, object(), n_trials=2)
    with pytest.raises(ConfigurationError, match="k"):
        GripperTrials(plant, fsmc, n_trials=2).trial(2)
    moving = GripperPlant(plant.robot, plant.friction, base_acceleration=lambda t: (0, 0, t))
    with pytest.raises(ConfigurationError, match="constant base motion"):
        GripperTrials(moving, SlipPDController(), n_trials=2)
    faulty = GripperPlant(plant.robot, plant.friction, sensors=SlipSensors(corrupt=lambda t, r: r))
    with pytest.raises(ConfigurationError, match="corrupt"):
        GripperTrials(faulty, FuzzySlidingModeController(), n_trials=2)
    trials = GripperTrials(plant, fsmc, n_trials=2)
    with pytest.raises(ConfigurationError, match="control_period"):
        trials.run(0.01, 1.5 * GripperParameters().physics_step_s)
    with pytest.raises(ConfigurationError, match="duration"):
        trials.run(1e-4, 1e-4)
