"""Seed 004 eq 7-9 and 19-21: contact magnitude, direction, its rate, and the flag."""

import math

import numpy as np
import pytest

from interact.errors import ConfigurationError
from interact.estimation.contact import (
    ContactDetector,
    DirectionRate,
    NormalRate,
    contact_from_wrench,
)


def synthetic_wrench(magnitude, direction, tip_length):
    """eq 7 in the sensor frame, torque about z_s = x_s x y_s: R d sin(phi')."""
    force = -magnitude * np.array([math.sin(direction), math.cos(direction)])
    return force, magnitude * tip_length * math.sin(direction)


def test_equations_8_and_9_recover_magnitude_and_direction_exactly(rng):
    for _ in range(1000):
        magnitude = rng.uniform(0.1, 100.0)
        direction = rng.uniform(-math.pi, math.pi)
        tip_length = rng.uniform(0.02, 0.5)
        force, torque = synthetic_wrench(magnitude, direction, tip_length)
        estimate = contact_from_wrench(force, torque, tip_length)
        assert estimate.magnitude == pytest.approx(magnitude, rel=1e-9)
        assert math.remainder(estimate.direction - direction, 2 * math.pi) == pytest.approx(
            0.0, abs=1e-9
        )


def test_world_direction_adds_the_tip_angle(smart, rng):
    # A force on the tip along world -[sin phi_c, cos phi_c], expressed in the sensor
    # frame of a random configuration, comes back as phi_c in the world.
    for _ in range(50):
        q = smart.random_configuration(rng)
        phi_tip = q.sum()
        phi_c = rng.uniform(-math.pi, math.pi)
        rotation = smart.frame_placement(q, "sensor").rotation
        force_world = -20.0 * np.array([math.sin(phi_c), 0.0, math.cos(phi_c)])
        lever = 0.1 * rotation[:, 1]
        force_sensor = rotation.T @ force_world
        torque_sensor = rotation.T @ np.cross(lever, force_world)
        estimate = contact_from_wrench(force_sensor[:2], torque_sensor[2], 0.1)
        assert estimate.magnitude == pytest.approx(20.0, rel=1e-9)
        world = estimate.world_direction(phi_tip)
        assert math.remainder(world - phi_c, 2 * math.pi) == pytest.approx(0.0, abs=1e-9)


def test_direction_rate_measures_a_steady_rotation():
    rate = DirectionRate(sample_period=2e-3, cutoff_hz=8.0)
    for k in range(2000):
        rate.update(0.3 + 1.5 * k * 2e-3)
    assert rate.rate == pytest.approx(1.5, rel=1e-3)
    rate.reset()
    for k in range(2000):
        rate.update(0.3 - 0.7 * k * 2e-3)
    assert rate.rate == pytest.approx(-0.7, rel=1e-3)


def test_direction_rate_stays_low_on_noise_from_a_20_newton_contact(rng):
    rate = DirectionRate(2e-3, 8.0)
    peak = 0.0
    for _ in range(5000):
        force = np.array([0.0, -20.0]) + 0.15 * rng.standard_normal(2)
        estimate = contact_from_wrench(force, 0.0, 0.1)
        peak = max(peak, abs(rate.update(estimate.direction)))
    assert peak < 1.0  # V_max of the experiment is 2 rad/s


def _turning_normal(rate, axis, k, h=2e-3):
    """A unit normal turning at ``rate`` (rad/s) about the unit ``axis`` (closed form)."""
    start = np.array([0.0, 0.0, -1.0])
    start -= axis * (axis @ start)
    start /= np.linalg.norm(start)
    angle = rate * k * h
    return np.cos(angle) * start + np.sin(angle) * np.cross(axis, start)


def test_normal_rate_measures_a_steady_rotation_in_space():
    axis = np.array([1.0, 2.0, 0.5]) / np.linalg.norm([1.0, 2.0, 0.5])
    estimator = NormalRate(2e-3, 2.0)
    for k in range(3000):
        normal = estimator.update(_turning_normal(3.0, axis, k))
    # the smoothed velocity is a vector turning at omega: the first-order filter scales it
    # by |G(e^{j omega h})| = a / |1 - (1 - a) e^{-j omega h}| (0.97 here)
    a = 1.0 - math.exp(-2.0 * math.pi * 2.0 * 2e-3)
    gain = a / abs(1.0 - (1.0 - a) * np.exp(-1j * 3.0 * 2e-3))
    assert estimator.rate == pytest.approx(3.0 * gain, rel=1e-3)
    assert np.linalg.norm(normal) == pytest.approx(1.0, abs=1e-12)
    # ndot = omega axis x n, scaled by |G| and lagging by arg G about the axis, and by
    # half a sample more (each step is the chord from n_(k-1) to n_k)
    lag = -np.angle(a / (1.0 - (1.0 - a) * np.exp(-1j * 3.0 * 2e-3))) + 3.0 * 2e-3 / 2
    lagged = np.cos(lag) * normal - np.sin(lag) * np.cross(axis, normal)
    np.testing.assert_allclose(estimator.velocity, 3.0 * gain * np.cross(axis, lagged), atol=1e-3)
    assert estimator.samples == 3000


def test_normal_rate_starts_at_the_first_sample_and_stays_low_on_10_newton_noise(rng):
    estimator = NormalRate(2e-3, 2.0)
    first = np.array([0.0, 0.6, -0.8])
    assert np.array_equal(estimator.update(first), first) and estimator.rate == 0.0
    estimator.reset()
    peak = 0.0
    for k in range(5000):  # ~14 deg per sample, more than a 10 N push reads on the ball tip
        noisy = np.array([0.0, 0.0, -1.0]) + 0.17 * rng.standard_normal(3)
        estimator.update(noisy / np.linalg.norm(noisy))
        if k >= 150:  # after the controller's settling time (0.3 s): the first sample's
            peak = max(peak, estimator.rate)  # own error converging is not noise
    assert peak < 1.5  # below V_max = 2 rad/s; the raw steps' norm reads ~2.6 on average


def test_contact_flag_needs_r_high_to_start_and_n_samples_below_r_low_to_end():
    detector = ContactDetector(r_low=4.0, r_high=8.0, samples=3)
    assert not detector.update(6.0)  # between the thresholds: still no contact
    assert detector.update(8.5)
    assert detector.update(5.0)  # between: stays in contact
    assert detector.update(3.0) and detector.update(3.0)
    assert detector.update(9.0)  # the count restarts
    assert detector.update(3.0) and detector.update(3.0)
    assert not detector.update(3.0)  # the third sample in a row below R_th


def test_bad_detector_settings_are_rejected():
    with pytest.raises(ConfigurationError, match="r_high"):
        ContactDetector(r_low=5.0, r_high=4.0, samples=3)
    with pytest.raises(ConfigurationError, match="samples"):
        ContactDetector(r_low=1.0, r_high=2.0, samples=0)
