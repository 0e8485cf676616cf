"""The composite controller: namespaces, rates, wiring; the handover between two controllers."""

import numpy as np
import pytest

from interact import ConfigurationError, ControllerError
from interact.control import CompositeController, Handover
from interact.types import Command, Observation


class Recorder:
    """A controller that records what it sees and returns a set effort and diagnostics."""

    def __init__(self, effort, diagnostics=None):
        self.effort = np.asarray(effort, dtype=float)
        self.diagnostics = diagnostics or {}
        self.resets: list[Observation] = []
        self.steps: list[tuple[float, Observation]] = []

    def reset(self, observation):
        self.resets.append(observation)

    def step(self, t, observation):
        self.steps.append((t, observation))
        return Command(self.effort, dict(self.diagnostics, time=t))


def _observation(t, fresh=("arm.q", "gripper.slip")):
    signals = {
        "arm.q": np.array([1.0, 2.0, 3.0]),
        "arm.wrench": np.array([0.1, 0.2, 0.3]),
        "gripper.slip": np.array(0.004),
        "gripper.finger_angle": np.array(0.2),
    }
    return Observation(t, signals, frozenset(fresh))


def test_each_part_sees_only_its_namespace_without_the_prefix():
    arm, gripper = Recorder(np.zeros(3)), Recorder([0.5])
    composite = CompositeController(arm, gripper, 1e-3, 1e-3)
    composite.reset(_observation(0.0))
    command = composite.step(0.0, _observation(0.0))
    arm_view, gripper_view = arm.steps[0][1], gripper.steps[0][1]
    assert set(arm_view.signals) == {"q", "wrench"}
    assert set(gripper_view.signals) == {"slip", "finger_angle"}
    assert arm_view.fresh == {"q"} and gripper_view.fresh == {"slip"}
    np.testing.assert_array_equal(command.effort, [0.0, 0.0, 0.0, 0.5])
    assert command.diagnostics["arm.time"] == 0.0 and command.diagnostics["gripper.time"] == 0.0


def test_the_slower_part_steps_at_its_own_period_and_holds_its_command():
    arm, gripper = Recorder(np.ones(3)), Recorder([0.5])
    composite = CompositeController(arm, gripper, arm_period=1e-3, effector_period=1e-4)
    assert composite.period == 1e-4
    composite.reset(_observation(0.0))
    fresh_at = {3: ("arm.wrench",), 7: ("arm.q",)}
    for k in range(20):
        t = k * 1e-4
        command = composite.step(t, _observation(t, fresh_at.get(k, ())))
        np.testing.assert_array_equal(command.effort[:3], np.ones(3))
    assert [round(t, 6) for t, _ in arm.steps] == [0.0, 1e-3]
    assert len(gripper.steps) == 20
    # what was sampled between the arm's steps is fresh at its next one
    assert arm.steps[1][1].fresh == {"wrench", "q"}


def test_wired_signals_reach_the_end_effector_from_the_arm_and_its_controller():
    arm = Recorder(np.zeros(3), {"planned_acceleration": np.array([0.0, -2.0, 0.0])})
    gripper = Recorder([0.0])
    wiring = {"base_feedforward": "arm.command.planned_acceleration", "arm_q": "arm.q"}
    composite = CompositeController(arm, gripper, 1e-3, 1e-3, wiring=wiring)
    composite.reset(_observation(0.0))
    assert "base_feedforward" not in gripper.resets[0].signals  # the arm has not stepped
    np.testing.assert_array_equal(gripper.resets[0]["arm_q"], [1.0, 2.0, 3.0])
    composite.step(0.0, _observation(0.0))
    view = gripper.steps[0][1]
    np.testing.assert_array_equal(view["base_feedforward"], [0.0, -2.0, 0.0])
    assert "arm_q" in view.fresh and "wrench" not in view.signals


def test_bad_wiring_and_periods_are_refused():
    arm, gripper = Recorder(np.zeros(3)), Recorder([0.0])
    with pytest.raises(ConfigurationError, match="wiring"):
        CompositeController(arm, gripper, 1e-3, 1e-3, wiring={"x": "gripper.slip"})
    with pytest.raises(ConfigurationError, match="arm_period"):
        CompositeController(arm, gripper, 1.5e-4, 1e-4)
    hiding = CompositeController(arm, gripper, 1e-3, 1e-3, wiring={"slip": "arm.q"})
    with pytest.raises(ConfigurationError, match="hides"):
        hiding.reset(_observation(0.0))
    missing = CompositeController(arm, gripper, 1e-3, 1e-3, wiring={"x": "arm.command.nope"})
    missing.reset(_observation(0.0))
    with pytest.raises(ConfigurationError, match="no diagnostic 'nope'"):
        missing.step(0.0, _observation(0.0))


def test_a_part_that_returns_no_command_is_named():
    class Broken(Recorder):
        def step(self, t, observation):
            return np.zeros(1)

    composite = CompositeController(Recorder(np.zeros(3)), Broken([0.0]), 1e-3, 1e-3)
    composite.reset(_observation(0.0))
    with pytest.raises(ControllerError, match="gripper"):
        composite.step(0.0, _observation(0.0))


def test_the_handover_resets_the_second_controller_when_it_takes_over():
    first, second = Recorder([1.0]), Recorder([2.0])
    handover = Handover(first, second, switch_time=0.3)
    handover.reset(_observation(0.0))
    efforts = [
        float(handover.step(t, _observation(t)).effort[0]) for t in (0.0, 0.1, 0.2, 0.3, 0.4)
    ]
    assert efforts == [1.0, 1.0, 1.0, 2.0, 2.0]
    assert len(first.resets) == 1 and len(second.resets) == 1
    assert second.resets[0].time == pytest.approx(0.3)
    with pytest.raises(ConfigurationError, match="switch_time"):
        Handover(first, second, -1.0)
