"""Sensor faults between a plant and its controller, each against its closed form."""

import math

import numpy as np
import pytest

from interact import ControllerError, load_robot, run
from interact.control import JointPDGravity, SafetyLayer
from interact.errors import ConfigurationError
from interact.signals import SignalLayout, SignalRecord
from interact.sim import FAULT_KINDS, Fault, FaultyPlant, Simulator
from interact.types import Command, Observation

PERIOD = 1e-3


class Ramp:
    """A plant whose sensor reads ``x = [t, 2 t, 3]`` at its sample times (every 2 ms)."""

    def __init__(self, sample_every=2):
        self.k, self.every = 0, sample_every
        self._held = self._reading()

    @property
    def time(self):
        return self.k * PERIOD

    def _reading(self):
        return np.array([self.time, 2.0 * self.time, 3.0])

    def observe(self):
        fresh = self.k % self.every == 0
        if fresh:
            self._held = self._reading()
        return Observation(self.time, {"x": self._held.copy()}, frozenset({"x"} if fresh else ()))

    def apply(self, command):
        pass

    def advance(self, duration):
        self.k += round(duration / PERIOD)

    def truth(self):
        return {"x": self._reading()}


def observations(faults, steps=400, seed=0, every=2):
    plant = FaultyPlant(Ramp(every), faults, seed=seed)
    seen = []
    for _ in range(steps):
        seen.append(plant.observe())
        plant.advance(PERIOD)
    return plant, seen


def fresh_values(seen):
    return [(o.time, o["x"]) for o in seen if o.is_fresh("x")]


@pytest.mark.parametrize("kind, value", [("nan", np.nan), ("inf", np.inf)])
def test_nan_and_inf_hit_the_stated_fraction_of_samples_inside_the_window(kind, value):
    fault = Fault(kind, "x", rate=0.3, start=0.2, duration=1.0)
    plant, seen = observations([fault], steps=3000)
    inside = [(t, x) for t, x in fresh_values(seen) if 0.2 <= t < 1.2]
    outside = [(t, x) for t, x in fresh_values(seen) if not 0.2 <= t < 1.2]
    hit = [np.array_equal(x, np.full(3, value), equal_nan=True) for _, x in inside]
    n, p = len(inside), 0.3
    assert abs(sum(hit) - n * p) < 5.0 * math.sqrt(n * p * (1 - p))  # binomial, 5 sigma
    assert all(np.all(np.isfinite(x)) for _, x in outside)
    assert plant.hits == [sum(hit)]


def test_a_dropout_holds_the_last_delivered_reading_for_size_samples_and_is_not_fresh():
    _, seen = observations([Fault("dropout", "x", rate=1.0, size=3)], steps=40)
    delivered = [o.time for o in seen if o.is_fresh("x")]
    # Samples every 2 ms; with every sample hit, one in four gets through.
    assert delivered == pytest.approx([0.008 * k for k in range(5)])
    for o in seen:
        last = max(t for t in delivered if t <= o.time + 1e-12)
        assert o["x"][0] == pytest.approx(last)


def test_a_spike_offsets_one_component_by_size():
    _, seen = observations([Fault("spike", "x", rate=1.0, size=0.5)], steps=50)
    for t, x in fresh_values(seen):
        offset = x - np.array([t, 2 * t, 3.0])
        assert np.count_nonzero(np.abs(offset) > 1e-12) == 1
        assert np.max(np.abs(offset)) == pytest.approx(0.5)


def test_bias_drift_grows_linearly_from_its_start():
    _, seen = observations([Fault("bias_drift", "x", size=2.0, start=0.1)], steps=300)
    for o in seen:
        k = round(o.time / PERIOD)
        sample_time = (k - k % 2) * PERIOD
        expected = np.array([sample_time, 2 * sample_time, 3.0])
        if o.time >= 0.1:
            expected = expected + 2.0 * (o.time - 0.1)
        assert o["x"] == pytest.approx(expected)


def test_a_stuck_sensor_freezes_for_size_seconds_while_reported_fresh():
    _, seen = observations([Fault("stuck", "x", rate=1.0, size=0.010, start=0.1)], steps=140)
    window = [o for o in seen if 0.1 <= o.time < 0.11]
    assert all(np.array_equal(o["x"], window[0]["x"]) for o in window)
    assert window[0]["x"][0] == pytest.approx(0.1)
    assert sum(o.is_fresh("x") for o in window) == 5


def test_a_delay_returns_the_reading_of_size_seconds_before():
    _, seen = observations([Fault("delay", "x", size=0.005)], steps=100, every=1)
    for o in seen:
        assert o["x"][0] == pytest.approx(max(o.time - 0.005, 0.0))


def test_jitter_delivers_every_sample_late_by_at_most_size_and_in_order():
    _, seen = observations([Fault("jitter", "x", size=0.004)], steps=600, seed=3)
    delivered = [(o.time, float(o["x"][0])) for o in seen]
    lags = [t - x for t, x in delivered]
    assert min(lags) >= -1e-12 and max(lags) <= 0.004 + 0.002 + 1e-12  # + one sample period
    assert all(b[1] >= a[1] for a, b in zip(delivered, delivered[1:], strict=False))
    assert len({round(lag, 6) for lag in lags}) > 3  # the lag varies


def test_quantisation_rounds_every_reading_to_its_step():
    _, seen = observations([Fault("quantisation", "x", size=0.01)], steps=100)
    for o in seen:
        assert np.allclose(o["x"] / 0.01, np.round(o["x"] / 0.01))


def test_a_direction_jump_turns_the_force_and_keeps_its_magnitude():
    _, seen = observations([Fault("direction_jump", "x", rate=1.0, size=0.3)], steps=20)
    for t, x in fresh_values(seen)[1:]:
        true = np.array([t, 2 * t])
        assert np.linalg.norm(x[:2]) == pytest.approx(np.linalg.norm(true))
        angle = math.atan2(x[1], x[0]) - math.atan2(true[1], true[0])
        assert angle == pytest.approx(0.3)
        assert x[2] == 3.0


def test_the_same_seed_gives_the_same_faults_and_the_truth_is_untouched():
    faults = [Fault(kind, "x", rate=0.2, size=0.01) for kind in FAULT_KINDS]
    first, seen = observations(faults, steps=200, seed=5)
    _, again = observations(faults, steps=200, seed=5)
    assert all(
        np.array_equal(a["x"], b["x"], equal_nan=True) and a.fresh == b.fresh
        for a, b in zip(seen, again, strict=True)
    )
    assert np.array_equal(first.truth()["x"], first.plant.truth()["x"])


@pytest.mark.parametrize(
    "fault, words",
    [
        (lambda: Fault("smoke", "x"), "kind"),
        (lambda: Fault("nan", "x", rate=1.5), "rate"),
        (lambda: Fault("spike", "x", size=-1.0), "size"),
        (lambda: Fault("nan", "x", duration=-1.0), "duration"),
    ],
)
def test_bad_faults_are_refused_by_name(fault, words):
    with pytest.raises(ConfigurationError, match=words):
        fault()


def test_a_fault_of_a_signal_the_plant_lacks_is_refused():
    with pytest.raises(ConfigurationError, match="not observed"):
        FaultyPlant(Ramp(), [Fault("nan", "wrench")])


def test_nan_velocities_stop_a_bare_pd_and_not_the_same_pd_behind_the_safety_layer():
    robot = load_robot("smart3s2")
    q0 = np.radians([120.0, -60.0, 120.0])

    def pd():
        return JointPDGravity(robot, kp=[8000, 4000, 400], kd=[600, 200, 15], reference=q0)

    def faulty():
        return FaultyPlant(Simulator(robot, q0=q0), [Fault("nan", "dq", rate=0.05)], seed=1)

    with pytest.raises(ControllerError):
        run(faulty(), pd(), 0.3)  # the plant refuses the NaN torque
    plant = faulty()
    layer = SafetyLayer(pd(), torque_limits=robot.torque_limits)
    log = run(plant, layer, 0.3)
    assert np.all(np.isfinite(log["cmd.effort"]))
    assert log["ctrl.safety.interventions"][-1] == plant.hits[0] > 0
    assert np.max(np.abs(log["true.q"][-1] - q0)) < 1e-3


def test_faulty_plants_pass_commands_and_time_through():
    plant = FaultyPlant(Ramp(), [])
    plant.apply(Command(np.zeros(1)))
    plant.advance(0.005)
    assert plant.time == pytest.approx(0.005) and plant.every == 2  # attributes too


def test_wrapping_a_plant_keeps_its_first_observations_fresh_flags():
    """The wrapper reads an observation to check its faults; the run still sees it fresh."""
    from interact.sim.gripper_plant import (
        GripperParameters,
        GripperPlant,
        SlipSensors,
        otoole_gripper,
        table2_friction,
    )

    def rig():  # sampled at 1 kHz: the reset's sample is fresh until observed
        sensors = SlipSensors(period_s=1e-3)
        return GripperPlant(otoole_gripper(), table2_friction(), GripperParameters(), sensors)

    bare = rig().observe()
    wrapped = FaultyPlant(rig(), [Fault("spike", "slip", rate=0.0, size=1.0)])
    assert bare.fresh == {"finger_angle", "finger_rate", "slip", "slip_rate"}
    assert wrapped.observe().fresh == bare.fresh
    assert wrapped.observe().fresh == frozenset()  # given back once, not twice


class RecordRamp(Ramp):
    """The same sensor, observed as a :class:`SignalRecord` with a second, unfaulted signal."""

    LAYOUT = SignalLayout([("x", 3), ("scale", ())])

    def observe(self):
        plain = super().observe()
        record = self.LAYOUT.record([*plain["x"], 7.0])
        return Observation(plain.time, record, plain.fresh)


@pytest.mark.parametrize("kind", ["nan", "dropout", "spike", "stuck", "delay", "jitter"])
def test_a_record_observation_stays_a_record_with_the_same_faulty_values(kind):
    faults = [Fault(kind, "x", rate=0.2, size=3e-3, start=0.05, duration=0.2)]
    plain = FaultyPlant(Ramp(), faults, seed=3)
    packed = FaultyPlant(RecordRamp(), faults, seed=3)
    for _ in range(300):
        a, b = plain.observe(), packed.observe()
        assert isinstance(b.signals, SignalRecord) and b.signals.layout is RecordRamp.LAYOUT
        np.testing.assert_array_equal(b["x"], a["x"])
        assert b["scale"] == 7.0 and b.fresh == a.fresh
        plain.advance(PERIOD), packed.advance(PERIOD)
    assert packed.hits == plain.hits and sum(plain.hits) > 0
