"""The arm's compiled sensor samples and command hold, against their float formulas bit for bit."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from interact import Command, ControllerError
from interact.errors import ConfigurationError
from interact.sim.arm import Simulator
from interact.sim.sensors import Encoders, ForceTorqueSensor, SpatialForceTorqueSensor

Q_DOWN = np.radians([120.0, -60.0, 120.0])


def _bits(values):
    return np.asarray(values, dtype=float).tobytes()


def _encoder_reference(q, counts, previous, velocity, period, alpha):
    """The encoders' sample on Python floats: round half to even, then the filter."""
    position = [round(angle / count) * count for angle, count in zip(q, counts, strict=True)]
    filtered = [
        v + alpha * ((new - old) / period - v)
        for v, new, old in zip(velocity, position, previous, strict=True)
    ]
    return position, filtered


@settings(deadline=None)  # the first example loads the compiled sample
@given(
    st.lists(st.floats(-4.0, 4.0), min_size=3, max_size=3),
    st.sampled_from([1e-5, 2.0 * np.pi / (4096 * 160), 0.25]),
)
def test_the_compiled_encoder_sample_is_the_float_formula_bit_for_bit(angles, count):
    encoders = Encoders(np.full(3, count), period=1e-3)
    previous, velocity = encoders.reset(np.zeros(3), np.array([0.1, -0.2, 0.3]))
    # ties (half a count, either sign) and values that round to -0
    for q in (angles, [0.5 * count, -0.5 * count, 2.5 * count], [-0.2 * count, 1e-300, 0.0]):
        expected = _encoder_reference(
            q, [count] * 3, previous.tolist(), velocity.tolist(), 1e-3, encoders._alpha
        )
        out = np.full(6, np.nan)
        encoders.sample_into(np.array(q), out)
        assert _bits(out) == _bits(expected[0] + expected[1])
        previous, velocity = out[:3], out[3:]


def test_a_wrench_reading_draws_the_noise_first_then_clips_then_corrupts():
    seen = []

    def corrupt(t, reading):
        seen.append((t, reading.copy()))
        return reading * 2.0

    sensor = ForceTorqueSensor(rng=np.random.default_rng(4), corrupt=corrupt)
    parts = np.array([1.0, -200.0, 0.5, 0.25, 3.0, -0.125])  # tool's load, then contact
    out = np.empty(3)
    sensor.sample_into(0.5, parts, out)
    noise = np.random.default_rng(4).standard_normal(3).tolist()
    ranges, bias, std = [130.0, 130.0, 10.0], [0.9, -1.4, 0.03], [0.15, 0.15, 0.004]
    total = [parts[i] + parts[3 + i] for i in range(3)]
    expected = [
        min(max(w + b + s * n, -r), r)
        for w, b, s, n, r in zip(total, bias, std, noise, ranges, strict=True)
    ]
    assert seen[0][0] == 0.5 and _bits(seen[0][1]) == _bits(expected)
    assert expected[1] == -130.0  # clipped at the range
    assert _bits(out) == _bits(np.array(expected) * 2.0)


def test_the_six_axis_sample_sums_its_parts_and_the_array_api_agrees():
    one, two = SpatialForceTorqueSensor(), SpatialForceTorqueSensor()
    parts = np.arange(12.0) - 5.5
    out = np.empty(6)
    one.sample_into(0.0, parts, out)
    assert _bits(out) == _bits(two.sample(0.0, parts[:6] + parts[6:]))


def test_torque_limits_are_checked_where_they_are_set_and_saturate_apply(smart):
    sim = Simulator(smart, q0=Q_DOWN)
    for bad in (np.ones(2), [1.0, -1.0, 1.0], [np.nan, 1.0, 1.0]):
        with pytest.raises(ConfigurationError, match="torque_limits"):
            sim.torque_limits = bad
    sim.torque_limits = sim.torque_limits * 0.5
    sim.apply(Command(np.array([1e4, -1e4, 1.0])))
    assert sim.truth()["torque"].tolist() == [300.0, -150.0, 1.0]
    sim.torque_limits = [np.inf, 1.0, 1.0]
    sim.apply(Command([1e4, -1e4, 0.5]))  # a list: checked, converted, then held
    assert sim.truth()["torque"].tolist() == [1e4, -1.0, 0.5]


def test_apply_takes_read_only_and_strided_efforts_and_refuses_a_non_finite_one(smart):
    sim = Simulator(smart, q0=Q_DOWN, saturate=False)
    held = np.array([1.0, 2.0, 3.0])
    held.setflags(write=False)
    sim.apply(Command(held))
    assert sim.truth()["torque"].tolist() == [1.0, 2.0, 3.0]
    sim.apply(Command(np.arange(6.0)[::2]))
    assert sim.truth()["torque"].tolist() == [0.0, 2.0, 4.0]
    for bad in (math.inf, -math.inf, math.nan):
        with pytest.raises(ControllerError, match="not finite"):
            sim.apply(Command(np.array([1.0, bad, 3.0])))
        assert sim.truth()["torque"].tolist() == [0.0, 2.0, 4.0]  # nothing held
