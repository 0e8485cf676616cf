"""The generalised momentum observer: closed forms, the SMART3-S2 in contact, friction."""

import numpy as np
import pytest

from interact import Command, ModelError, load_robot
from interact.errors import ConfigurationError
from interact.estimation.momentum_observer import (
    MomentumObserver,
    planar_wrench_from_residual,
    wrench_from_residual,
)
from interact.sim.arm import Simulator
from interact.sim.contact import PenaltyContact
from interact.sim.obstacles import Environment, HalfPlane

Q_DOWN = np.radians([120.0, -60.0, 120.0])  # tool pointing down, tip at (1.132, -0.436)
WHEEL = 0.015


@pytest.fixture(scope="module")
def slider():
    return load_robot("linmot_haptic")


def test_single_joint_residual_is_the_sampled_first_order_lag_exactly(slider):
    # Motion integrated with the observer's own rectangle rule: r_k = F (1 - (1 - L dt)^k).
    L, dt, unknown, mass = 100.0, 1e-3, -2.5, 0.18
    observer = MomentumObserver(slider, L, gravity=False)
    observer.reset([0.05], [0.0])
    momentum, known_previous = 0.0, 0.0
    for k in range(1, 201):
        momentum += dt * (known_previous + unknown)
        residual = observer.update(dt, [0.05], [momentum / mass], [known_previous])
        assert residual[0] == pytest.approx(unknown * (1.0 - (1.0 - L * dt) ** k), rel=1e-9)
        known_previous = np.sin(30.0 * k * dt)


def test_single_joint_observer_converges_to_a_constant_force_with_time_constant_one_over_L(slider):
    # Exact continuous motion of the 0.18 kg slider under a known sinusoidal force and a
    # constant unknown one (seed 003 eq 8: fhat_dot = -L fhat + L f_d), observer at 0.1 ms.
    L, dt, unknown = 100.0, 1e-4, -2.5
    mass = slider.mass_matrix(np.zeros(1))[0, 0]
    observer = MomentumObserver(slider, L, gravity=False)
    observer.reset([0.05], [0.0])
    times = dt * np.arange(1, 601)
    residuals = []
    for t in times:
        momentum = (1.0 - np.cos(20.0 * t)) / 20.0 + unknown * t
        known_previous = np.sin(20.0 * (t - dt))
        residuals.append(observer.update(dt, [0.05], [momentum / mass], [known_previous])[0])
    residuals = np.array(residuals)
    closed_form = unknown * (1.0 - np.exp(-L * times))
    assert np.max(np.abs(residuals - closed_form)) < 0.01 * abs(unknown)
    reached = times[np.argmax(residuals <= (1.0 - np.exp(-1.0)) * unknown)]
    assert reached == pytest.approx(1.0 / L, rel=0.02)
    assert residuals[-1] == pytest.approx(unknown, rel=0.005)


def test_with_gravity_modelled_a_joint_held_still_shows_no_residual(smart):
    observer = MomentumObserver(smart, 50.0)
    observer.reset(Q_DOWN, np.zeros(3))
    for _ in range(100):
        residual = observer.update(1e-3, Q_DOWN, np.zeros(3), smart.gravity(Q_DOWN))
    assert np.allclose(residual, 0.0, atol=1e-9)


def test_a_freely_swinging_arm_has_a_near_zero_residual(smart):
    # Exercises M, C^T qdot and g together: no external torque, a fast free swing.
    sim = Simulator(
        smart,
        q0=np.radians([30.0, -40.0, 20.0]),
        viscous_friction=False,
        coulomb_friction=False,
        joint_stops=False,
    )
    observer = MomentumObserver(smart, 50.0)
    observer.reset(sim.q, sim.v)
    worst, peak_gravity = 0.0, 0.0
    for _ in range(1000):
        sim.apply(Command(np.zeros(3)))
        sim.advance(1e-3)
        residual = observer.update(1e-3, sim.q, sim.v, np.zeros(3))
        worst = max(worst, float(np.max(np.abs(residual))))
        peak_gravity = max(peak_gravity, float(np.max(np.abs(smart.gravity(sim.q)))))
    assert np.max(np.abs(sim.v)) > 1.0
    assert worst < 0.01 * peak_gravity


def _press(smart, force, seconds, friction, gap=0.0, kp=0.0, kd=0.0, average_over=0.5):
    """Gravity + J^T F (+ a joint PD about Q_DOWN) pushes the tip down on a table.

    The observer runs on the sensors (quantised encoders, filtered velocities) and the
    commanded torques, at the 1 kHz control rate. Returns the simulator, and the means
    over the last ``average_over`` s of the measured q, the residual, the true contact
    force and the joint torques ``J_c^T F`` of that force at its point of application.
    """
    tip = smart.task_pose(Q_DOWN)
    table = HalfPlane([0.0, tip[1] - WHEEL - gap], [0.0, 1.0])
    sim = Simulator(
        smart,
        Environment((table,)),
        q0=Q_DOWN,
        viscous_friction=friction,
        coulomb_friction=friction,
        contact=PenaltyContact(wheel_radius=WHEEL),
    )
    observer = MomentumObserver(smart, 50.0)
    observation = sim.observe()
    observer.reset(observation["q"], observation["dq"])
    steps = int(seconds * 1000)
    samples: dict[str, list] = {"q": [], "residual": [], "force": [], "torque": []}
    for k in range(steps):
        jacobian = smart.task_jacobian(sim.q)
        torque = smart.gravity(sim.q) - jacobian.T @ np.array([0.0, force, 0.0])
        torque += kp * (Q_DOWN - observation["q"]) - kd * observation["dq"]
        sim.apply(Command(torque))
        sim.advance(1e-3)
        observation = sim.observe()
        residual = observer.update(1e-3, observation["q"], observation["dq"], torque)
        if k >= steps - int(average_over * 1000):
            truth = sim.truth()
            contact = truth["contact_force"]
            lever = truth["contact_point"] - truth["tip_pose"][:2]
            moment = lever[1] * contact[0] - lever[0] * contact[1]  # about +y (z-x cross)
            planar_jacobian = smart.task_jacobian(sim.q)
            samples["q"].append(observation["q"])
            samples["residual"].append(residual)
            samples["force"].append(contact)
            samples["torque"].append(planar_jacobian.T @ np.array([*contact, moment]))
    means = {name: np.mean(values, axis=0) for name, values in samples.items()}
    return sim, means


def test_the_observer_recovers_the_tip_contact_force_within_5_percent_without_a_wrist_sensor(smart):
    # Frictionless plant: every torque the model lacks is the contact's. The PD holds the
    # two directions the point contact leaves free; the contact mode keeps a small
    # vibration, so "steady state" is the mean over the last 0.5 s.
    kp, kd = np.array([8000.0, 4000.0, 400.0]), np.array([600.0, 200.0, 15.0])
    sim, mean = _press(smart, 40.0, 2.0, friction=False, kp=kp, kd=kd)
    contact, residual, q = mean["force"], mean["residual"], mean["q"]
    assert contact[1] > 25.0
    assert np.linalg.norm(residual - mean["torque"]) < 0.05 * np.linalg.norm(mean["torque"])
    planar = planar_wrench_from_residual(smart, q, residual)
    assert np.linalg.norm(planar[:2] - contact) < 0.05 * np.linalg.norm(contact)
    spatial = wrench_from_residual(smart, q, residual)
    assert np.linalg.norm(spatial[[0, 2]] - contact) < 0.05 * np.linalg.norm(contact)
    assert np.allclose(spatial[[1, 3, 5]], 0.0, atol=1e-6)  # out of the arm's plane


def test_joint_stiction_reads_as_contact_the_observer_cannot_tell_them_apart(smart):
    # The tip starts 2 mm above the table and the 20 N push (J^T F = 22.6, 11.4, 0 N m)
    # stays inside every joint's friction cone (Fs = 66, 14.7, 8.3 N m): the arm never
    # moves and never touches, yet the residual reports the push as an external force.
    # Its error is the sticking friction torque, bounded by Fs.
    sim, mean = _press(smart, 20.0, 0.5, friction=True, gap=0.002, average_over=0.1)
    assert sim.truth()["in_contact"] == 0.0
    assert np.all(np.abs(mean["residual"]) <= smart.coulomb_friction + 1e-6)
    ghost = planar_wrench_from_residual(smart, mean["q"], mean["residual"])
    assert ghost[1] == pytest.approx(20.0, rel=0.01)


def test_subtracting_the_nominal_friction_model_removes_sliding_friction(smart):
    q0 = np.radians([30.0, -60.0, 50.0])
    push = np.array([120.0, -30.0, 15.0])  # beyond Fs on every joint, away from the stops
    fv, fs = smart.viscous_friction, smart.coulomb_friction
    with_model = MomentumObserver(smart, 50.0, friction=lambda qd: fv * qd + fs * np.sign(qd))
    without_model = MomentumObserver(smart, 50.0)
    sim = Simulator(smart, q0=q0)
    for observer in (with_model, without_model):
        observer.reset(sim.q, sim.v)
    for k in range(300):
        torque = smart.gravity(sim.q) + push
        sim.apply(Command(torque))
        sim.advance(1e-3)
        r_with = with_model.update(1e-3, sim.q, sim.v, torque)
        r_without = without_model.update(1e-3, sim.q, sim.v, torque)
        if k > 150:
            friction = fv * sim.v + fs * np.sign(sim.v)
            assert np.all(np.abs(r_with) < 0.05 * fs)
            assert np.allclose(r_without, -friction, rtol=0.05, atol=0.05 * fs)
    assert np.all(sim.v * np.sign(push) > 0.05)


def test_residual_maps_back_to_a_known_tip_wrench(smart, rng):
    for _ in range(5):
        q = smart.random_configuration(rng)
        planar = rng.normal(size=3) * [20.0, 20.0, 2.0]
        torques = smart.task_jacobian(q).T @ planar
        assert planar_wrench_from_residual(smart, q, torques) == pytest.approx(planar, rel=1e-6)
        spatial = wrench_from_residual(smart, q, torques)
        assert spatial[[0, 2, 4]] == pytest.approx(planar, rel=1e-6)


def test_a_singular_arm_gives_a_bounded_wrench_not_nan(smart):
    straight = np.zeros(3)  # fully stretched upwards: the Jacobian loses rank
    wrench = wrench_from_residual(smart, straight, np.array([1.0, 1.0, 1.0]), damping=1e-3)
    assert np.all(np.isfinite(wrench))


def test_faulty_samples_hold_the_residual_instead_of_going_nan(slider):
    observer = MomentumObserver(slider, 100.0, gravity=False)
    observer.reset([0.05], [0.0])
    before = observer.update(1e-3, [0.05], [0.01], [0.3])
    held = observer.update(1e-3, [np.nan], [np.inf], [np.nan])
    assert np.array_equal(held, before)
    assert np.all(np.isfinite(observer.update(1e-3, [0.05], [0.02], [0.3])))


def test_bad_gains_and_periods_are_rejected_with_the_parameter_named(smart):
    with pytest.raises(ConfigurationError, match="gain"):
        MomentumObserver(smart, -1.0)
    with pytest.raises(ConfigurationError, match="gain"):
        MomentumObserver(smart, [10.0, 10.0])
    with pytest.raises(ConfigurationError, match="gain"):
        MomentumObserver(smart, np.nan)
    observer = MomentumObserver(smart, 1000.0)
    with pytest.raises(ConfigurationError, match="unstable"):
        observer.update(2e-3, Q_DOWN, np.zeros(3), np.zeros(3))
    with pytest.raises(ModelError, match="shape"):
        observer.reset(np.zeros(2), np.zeros(3))
    with pytest.raises(ConfigurationError, match="residual"):
        wrench_from_residual(smart, Q_DOWN, np.zeros(2))


@pytest.mark.parametrize(
    ("name", "q", "qd", "tau"),
    [
        ("tau", [0.05], [0.0], [0.3, 0.3]),
        ("tau", [0.05], [0.0], 0.3),
        ("q", [0.05, 0.0], [0.0], [0.3]),
        ("qd", [0.05], [[0.0]], [0.3]),
        ("qd", [0.05], "fast", [0.3]),
        ("tau", [0.05], [0.0], None),
    ],
)
def test_a_sample_of_the_wrong_shape_or_type_is_refused_naming_it(slider, name, q, qd, tau):
    observer = MomentumObserver(slider, 100.0, gravity=False)
    observer.reset([0.05], [0.0])
    before = observer.update(1e-3, [0.05], [0.01], [0.3])
    with pytest.raises(ModelError, match=rf"^{name}\b.*\(1,\)"):
        observer.update(1e-3, q, qd, tau)
    assert np.array_equal(observer.residual, before)  # nothing advanced


def test_reset_refuses_non_numeric_input_naming_it(slider):
    observer = MomentumObserver(slider, 100.0, gravity=False)
    with pytest.raises(ModelError, match=r"^q\b.*\(1,\)"):
        observer.reset("home", [0.0])
    with pytest.raises(ModelError, match=r"^qd\b.*\(1,\)"):
        observer.reset([0.05], ["still"])


def test_a_non_numeric_gain_is_refused_naming_it(slider):
    with pytest.raises(ConfigurationError, match="gain"):
        MomentumObserver(slider, "abc")
