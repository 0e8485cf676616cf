"""Seed 000's controllers: eq 8 observer, eq 11-13 SMC, Table 1 fuzzy surface, Table 3 laws."""

import math

import numpy as np
import pytest
from helpers import plant_with

from interact import ConfigurationError, Controller, run
from interact.estimation.sample_gate import ScalarGate
from interact.friction import FLOAT_MATH
from interact.gripper.otoole import (
    TABLE1_RULES,
    Conditioner,
    FuzzySlidingModeController,
    FuzzySlidingSurface,
    NominalGrasp,
    RestPositionObserver,
    SignalConditioning,
    SlipPDController,
    linear_control_gains,
    sliding_mode_torque,
    slip_pd_torque,
)
from interact.sim.gripper_plant import SlipSensors
from interact.types import Observation

G = 9.81
THETA0 = 0.2


def observation(t, slip=0.0, slip_rate=0.0, angle=THETA0 + 1e-3, rate=0.0, sensed_rates=True):
    signals = {"slip": np.array(slip), "finger_angle": np.array(angle)}
    if sensed_rates:
        signals |= {"slip_rate": np.array(slip_rate), "finger_rate": np.array(rate)}
    return Observation(t, signals, frozenset(signals))


def test_eq11_with_s_low_and_w_minus_20_reproduces_table3_linear_law():
    gains = linear_control_gains(NominalGrasp(), (-10.0, 300.0, 1.0), -20.0)
    np.testing.assert_allclose(gains, [8.0, -1000.0, -15.0], rtol=0.05)
    assert gains[2] == pytest.approx(-15.0, rel=1e-12)  # -J (S12 - D/J - W)
    with pytest.raises(ConfigurationError, match="decay_rate"):
        linear_control_gains(NominalGrasp(), (-10.0, 300.0, 1.0), 5.0)
    with pytest.raises(ConfigurationError, match="surface"):
        linear_control_gains(NominalGrasp(), (-10.0, 300.0, 0.0), -20.0)


def test_observer_q_is_the_rest_position_of_eq7_for_the_nominal_object():
    nominal = NominalGrasp()
    observer = RestPositionObserver(nominal)
    # Eq 3 with the nominal parameters: the acceleration of the object at (theta, xdot).
    angle, slip_rate = THETA0 + 3e-3, 0.1
    k_l = nominal.contact_stiffness_n_per_m * nominal.contact_radius_m
    acceleration = G - (nominal.viscous_n_s_per_m * slip_rate + 0.8 * k_l * (angle - THETA0)) / 0.3
    rest = THETA0 + 0.3 * G / (0.8 * k_l)  # eq 7: Psi = mu_s K L (theta_d - theta0) / M
    assert THETA0 + observer.instantaneous(slip_rate, acceleration, angle) == pytest.approx(rest)


def test_observer_filter_is_the_exact_first_order_response_and_rests_where_the_finger_is():
    observer = RestPositionObserver(NominalGrasp(), pole=-40.0)
    observer.reset(THETA0)
    q = 5e-3
    acceleration = q / observer.instantaneous(0.0, 1.0, THETA0)  # a constant q of 5 mrad
    for _ in range(50):
        estimate = observer.update(0.0, acceleration, THETA0, 1e-3)
    assert estimate - THETA0 == pytest.approx(q * (1.0 - math.exp(-40.0 * 0.05)), rel=1e-12)
    for _ in range(2000):
        estimate = observer.update(0.0, 0.0, THETA0 + 7e-3, 1e-3)
    assert estimate == pytest.approx(THETA0 + 7e-3, abs=1e-12)
    with pytest.raises(ConfigurationError, match="pole"):
        RestPositionObserver(NominalGrasp(), pole=1.0)
    with pytest.raises(ConfigurationError, match="gain"):
        RestPositionObserver(NominalGrasp(), pole=-1.0, gain=-1.0)


def test_fuzzy_surface_has_table1_rules_and_steepens_with_slip():
    surface = FuzzySlidingSurface()
    assert len(surface.system.rules) == 9 == len(TABLE1_RULES)
    assert surface.system.methods["and_method"] == "prod"
    assert surface.system.methods["defuzzification"] == "wtaver"
    assert surface.slip_rate_gain(0.0, 0.0) == pytest.approx(-10.0)
    assert surface.slip_rate_gain(0.01, 0.2) == pytest.approx(-40.0)
    assert surface.slip_rate_gain(0.0, 0.2) == pytest.approx(-20.0)  # Table 1: low, high -> med
    assert surface.slip_rate_gain(-0.5, -3.0) == pytest.approx(-10.0)  # clipped: low
    slips, rates = np.meshgrid(np.linspace(0, 0.01, 21), np.linspace(0, 0.2, 21))
    gains = np.vectorize(surface.slip_rate_gain)(slips, rates)
    assert np.all(np.diff(gains, axis=0) <= 1e-12) and np.all(np.diff(gains, axis=1) <= 1e-12)
    with pytest.raises(ConfigurationError, match="gains"):
        FuzzySlidingSurface(gains=(1.0, 2.0))
    with pytest.raises(ConfigurationError, match="slip_span"):
        FuzzySlidingSurface(slip_span=0.0)


@pytest.mark.parametrize(
    "surface",
    [
        FuzzySlidingSurface(),
        FuzzySlidingSurface(gains=(-10.0,) * 3),
        FuzzySlidingSurface(0.02, 0.5, (-5.0, -7.0, -30.0)),
    ],
)
def test_the_surface_on_floats_is_the_fuzzy_engine_to_the_last_bit(surface):
    # The spelled-out eq 15 on two floats against FuzzySystem.evaluate: equal (==) on a
    # grid through the sets' feet and peaks, outside the universes and at the edges.
    x_span, v_span = surface._spans
    slips = [*np.linspace(-0.5, 1.5, 81) * x_span, 0.0, -0.0, 1e-300, x_span, 0.5 * x_span]
    rates = [*np.linspace(-0.5, 1.5, 81) * v_span, 0.0, -0.0, 1e-300, v_span, 0.5 * v_span]
    for slip in map(float, slips):
        for rate in map(float, rates):
            engine = surface.system.evaluate({"slip": slip, "slip_rate": rate})["S11"]
            assert surface.slip_rate_gain(slip, rate) == engine, (slip, rate)
    with pytest.raises(ConfigurationError, match="slip"):
        surface.slip_rate_gain(math.nan, 0.0)


def test_fsmc_is_eq11_plus_the_boundary_layer_of_eq13():
    controller = FuzzySlidingModeController(observer_pole=-1e-9)  # a frozen observer
    start = observation(0.0)
    controller.reset(start)
    rest = controller.observer.rest_position
    # Inside the layer: u = u_L - rho s / w.
    obs = observation(1e-4, slip_rate=0.0, angle=rest + 1e-3, rate=0.05)
    command = controller.step(1e-4, obs)
    s = 300.0 * 1e-3 + 0.05
    u = 8.0 * 0 - 1000.0 * 1e-3 - 15.0 * 0.05 - 50.0 * s / 1.0
    assert command.diagnostics["sliding_variable"] == pytest.approx(s, rel=1e-6)
    assert float(command.effort[0]) == pytest.approx(u, rel=1e-5)
    # Outside: the relay saturates at rho; a slip closes the finger (positive torque).
    obs = observation(0.01, slip=1e-3, slip_rate=0.3, angle=rest)  # plausible over 10 ms
    command = controller.step(0.01, obs)
    assert command.diagnostics["sliding_variable"] < -1.0
    assert command.diagnostics["u_switching"] == pytest.approx(50.0)
    assert float(command.effort[0]) > 50.0


def test_pd_closes_on_a_slip_with_table3_gains():
    controller = SlipPDController()
    controller.reset(observation(0.0))
    command = controller.step(1e-4, observation(1e-4, slip_rate=0.1))
    # u = 0.7 xdot + 0.08 xddot, xddot the Euler difference of the slip rate.
    assert float(command.effort[0]) == pytest.approx(0.7 * 0.1 + 0.08 * 0.1 / 1e-4)
    assert isinstance(controller, Controller)


@pytest.mark.parametrize("make", [FuzzySlidingModeController, SlipPDController])
def test_nan_and_spikes_never_give_a_nan_or_unbounded_command(make):
    controller = make()
    controller.reset(observation(0.0))
    faults = [
        {"slip": np.nan},
        {"slip_rate": np.inf},
        {"finger_angle": np.nan},
        {"slip": 1e9},
        {"slip_rate": -1e9},
        {"finger_rate": 1e12},
        {"slip": 0.3},
        {"slip_rate": 4.0},
    ]
    t = 0.0
    for fault in faults:
        t += 1e-4
        obs = observation(t)
        signals = dict(obs.signals) | {k: np.array(v) for k, v in fault.items()}
        command = controller.step(t, Observation(t, signals, frozenset(signals)))
        assert np.all(np.isfinite(command.effort))
        assert abs(float(command.effort[0])) <= 100.0
        assert command.diagnostics["sensor_faults"] >= 1.0
        assert all(np.isfinite(v) for v in command.diagnostics.values())
    t += 1e-4
    command = controller.step(t, observation(t))
    assert command.diagnostics["sensor_faults"] == 0.0
    if isinstance(controller, FuzzySlidingModeController):  # the spikes did not reach eq 8
        assert controller.observer.rest_position == pytest.approx(THETA0 + 1e-3, abs=1e-4)


def test_a_persistent_step_is_accepted_after_max_rejected_samples():
    front = SignalConditioning(max_rejected=3).start(observation(0.0))
    values = []
    for k in range(1, 7):
        values.append(front.update(observation(k * 1e-4, slip=0.2)).slip)
    assert values[:3] == [0.0, 0.0, 0.0] and values[3:] == [0.2, 0.2, 0.2]


def test_the_front_ends_gates_are_scalar_gates_on_floats_and_on_arrays():
    rng = np.random.default_rng(3)
    config = SignalConditioning(max_rejected=3)
    readings = np.cumsum(rng.uniform(-2e-4, 4e-4, (300, 4)), axis=0)
    readings[rng.random((300, 4)) < 0.08] = np.nan  # dropouts
    readings[rng.random((300, 4)) < 0.05] = 0.3  # spikes no slip rate can make
    readings[150:160, 1] = 0.45  # a real step: held off max_rejected times, then taken
    one = [Conditioner(config, {"slip": 0.0}, 0.0) for _ in range(4)]
    batch = Conditioner(config, {"slip": np.zeros(4)}, 0.0, np)
    gates = [ScalarGate((-0.5, 0.5), 5.0, 3, 0.0) for _ in range(4)]
    rejected, stepped = 0, []
    for k, row in enumerate(readings, start=1):
        t = k * 1e-4
        batch.advance(t, {"slip": row})
        for j in range(4):
            one[j].advance(t, {"slip": float(row[j])})
            rejected += not gates[j](float(row[j]), 1e-4)
            assert one[j].slip == gates[j].value == batch.slip[j]
        stepped.append(batch.slip[1] == 0.45)
    assert rejected > 50
    assert not any(stepped[149:152]) and all(stepped[153:160])  # taken after 3 rejections


def test_the_laws_on_arrays_are_the_laws_on_each_trials_floats():
    rng = np.random.default_rng(5)
    x = rng.uniform(-0.3, 0.3, (5, 50))
    gains = FuzzySlidingModeController(switching_gain=40.0, boundary_layer=0.5).gains
    arrays = sliding_mode_torque(np, gains, *x)
    kd = rng.uniform(0.0, 0.1, 50)
    pd = slip_pd_torque(np, 0.7, kd, 1.0, x[0], 30.0 * x[1])
    for k in range(50):
        floats = sliding_mode_torque(FLOAT_MATH, gains, *x[:, k])
        for one, many in zip(floats, arrays, strict=True):
            assert one == many[k]
        assert slip_pd_torque(FLOAT_MATH, 0.7, kd[k], 1.0, x[0, k], 30.0 * x[1, k]) == pd[k]
    assert np.all(np.abs(arrays[-1]) <= gains.torque_limit) and np.abs(pd).max() <= 1.0


def test_rig_front_end_filters_then_differentiates():
    config = SignalConditioning(cutoff_hz=200.0, sample_period_s=1e-3)
    front = config.start(observation(0.0, sensed_rates=False))
    for k in range(1, 200):  # a 0.1 m/s ramp, quantised at 0.04 mm
        t = k * 1e-3
        state = front.update(observation(t, slip=4e-5 * round(0.1 * t / 4e-5), sensed_rates=False))
    assert state.slip_rate == pytest.approx(0.1, rel=0.1)
    assert abs(state.slip_acceleration) < 50.0
    with pytest.raises(ConfigurationError, match="sample_period_s"):
        SignalConditioning(cutoff_hz=100.0)
    with pytest.raises(ConfigurationError, match="Nyquist"):
        SignalConditioning(cutoff_hz=600.0, sample_period_s=1e-3)


def test_two_controllers_side_by_side_keep_their_own_state():
    a, b = FuzzySlidingModeController(), FuzzySlidingModeController()
    a.reset(observation(0.0))
    b.reset(observation(0.0))
    a.step(1e-4, observation(1e-4, slip=1e-3, slip_rate=0.2))
    assert a.observer.rest_position != b.observer.rest_position
    assert float(b.step(1e-4, observation(1e-4)).effort[0]) == pytest.approx(0.0, abs=1e-9)


def test_through_the_loop_a_faulty_slip_sensor_does_not_stop_the_catch():
    def corrupt(t, readings):
        k = int(round(t / 1e-4))
        if k % 97 == 0:
            return readings | {"slip_rate": float("nan")}
        if k % 131 == 0:
            return readings | {"slip": 50.0, "slip_rate": 1e6}
        return readings

    plant = plant_with(release_time_s=0.01, sensors=SlipSensors(corrupt=corrupt))
    log = run(plant, FuzzySlidingModeController(), 0.2, 1e-4)
    assert np.all(np.isfinite(log["cmd.effort"]))
    assert log["ctrl.sensor_faults"].sum() > 20
    assert log["true.slip"][-1] < 0.01


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"boundary_layer": 0.0}, "boundary_layer"),
        ({"switching_gain": -1.0}, "switching_gain"),
        ({"rate_gain": 0.0}, "rate_gain"),
        ({"torque_limit": 0.0}, "torque_limit"),
        ({"linear_gains": (1.0, 2.0)}, "linear_gains"),
        ({"observer_pole": 0.0}, "pole"),
    ],
)
def test_fsmc_rejects_bad_parameters_by_name(kwargs, name):
    with pytest.raises(ConfigurationError, match=name):
        FuzzySlidingModeController(**kwargs)


def test_pd_and_nominal_reject_bad_parameters_by_name():
    with pytest.raises(ConfigurationError, match="proportional_gain"):
        SlipPDController(proportional_gain=-0.7)
    with pytest.raises(ConfigurationError, match="mu_s"):
        NominalGrasp(mu_s=0.0)
    with pytest.raises(ConfigurationError, match="max_rejected"):
        SignalConditioning(max_rejected=0)
