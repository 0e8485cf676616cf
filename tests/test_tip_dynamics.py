"""Seed 004 eq 2-6: the sensor tip's regressor, its identification and the compensation."""

import numpy as np
import pytest

from interact.errors import ConfigurationError
from interact.estimation.tip_dynamics import (
    TipDynamics,
    TipMotion,
    identify_tip_dynamics,
    tip_motion,
    tip_regressor,
)
from interact.sim.arm import Simulator

# The plant's true tool (urdf/smart3s2.urdf): m, I about the sensor axis, m l_g.
TRUE = np.array([0.0, 0.0, 0.0, 0.25, 3.1e-4 + 0.25 * 0.037**2, 0.25 * 0.037])


def test_regressor_times_true_theta_is_pinocchio_newton_euler(smart, rng):
    sim = Simulator(smart, q0=np.radians([120.0, -60.0, 120.0]))
    for _ in range(20):
        q = smart.random_configuration(rng)
        dq, ddq = rng.normal(size=3), 5.0 * rng.normal(size=3)
        sim.reset(q, dq)
        sim._kernel.sample_wrenches(ddq)  # no obstacle: the tool's load alone
        tool = sim._kernel.wrenches[:3]
        assert tip_regressor(tip_motion(smart, q, dq, ddq)) @ TRUE == pytest.approx(tool, abs=1e-12)


def test_motion_of_many_samples_equals_one_by_one(smart, rng):
    q = np.array([smart.random_configuration(rng) for _ in range(5)])
    dq, ddq = rng.normal(size=(5, 3)), rng.normal(size=(5, 3))
    batch = tip_motion(smart, q, dq, ddq)
    for k in range(5):
        single = tip_motion(smart, q[k], dq[k], ddq[k])
        assert np.allclose(batch.acceleration[k], single.acceleration)
        assert batch.phidd[k] == pytest.approx(single.phidd)


def _synthetic(smart, rng, theta, count=400, noise=0.0):
    q = np.array([smart.random_configuration(rng) for _ in range(count)])
    motion = tip_motion(smart, q, rng.normal(size=(count, 3)), 5 * rng.normal(size=(count, 3)))
    wrench = tip_regressor(motion) @ theta + noise * rng.standard_normal((count, 3))
    return wrench, motion


def test_least_squares_recovers_theta_exactly_from_noise_free_data(smart, rng):
    theta = TRUE + np.array([0.9, -1.4, 0.03, 0.0, 0.0, 0.0])
    wrench, motion = _synthetic(smart, rng, theta)
    fit = identify_tip_dynamics(wrench, motion)
    assert fit.theta == pytest.approx(theta, rel=1e-9, abs=1e-12)
    assert np.all(fit.residual_rms < 1e-10)
    assert fit.parameters["m"] == pytest.approx(0.25)


def test_compensation_leaves_only_the_contact(smart, rng):
    theta = TRUE + np.array([0.9, -1.4, 0.03, 0.0, 0.0, 0.0])
    wrench, motion = _synthetic(smart, rng, theta, count=50)
    contact = rng.normal(size=(50, 3))
    model = TipDynamics(theta, np.zeros(3), 1.0)
    assert model.compensate(wrench + contact, motion) == pytest.approx(contact, abs=1e-12)


def test_identification_rejects_an_excitation_that_cannot_separate_the_parameters(smart):
    q = np.tile(np.radians([120.0, -60.0, 120.0]), (50, 1))
    motion = tip_motion(smart, q, np.zeros((50, 3)), np.zeros((50, 3)))
    with pytest.raises(ConfigurationError, match="excit"):
        identify_tip_dynamics(np.zeros((50, 3)), motion)


def test_identification_rejects_bad_shapes():
    motion = TipMotion(np.zeros((3, 2)), np.zeros(3), np.zeros(3), np.zeros(3))
    with pytest.raises(ConfigurationError, match="wrenches"):
        identify_tip_dynamics(np.zeros((3, 2)), motion)


def test_compensation_on_floats_equals_the_regressor_form(smart, rng):
    tip = TipDynamics(np.array([0.9, -1.4, 0.03, 0.25, 6.5e-4, 9.3e-3]), np.zeros(3), 1.0)
    for _ in range(50):
        q, dq, ddq = smart.random_configuration(rng), rng.normal(size=3), rng.normal(size=3)
        motion = tip_motion(smart, q, dq, ddq)
        wrench = rng.normal(size=3)
        floats = tip.compensate_values(
            wrench.tolist(),
            tuple(motion.acceleration),
            float(motion.phi),
            float(motion.phid),
            float(motion.phidd),
        )
        assert floats == pytest.approx(tip.compensate(wrench, motion), abs=1e-12)


def test_tip_parameters_must_be_six_finite_numbers():
    with pytest.raises(ConfigurationError, match="theta"):
        TipDynamics(np.array([1.0, np.nan, 0.0, 0.2, 1e-3, 1e-2]), np.zeros(3), 1.0)
