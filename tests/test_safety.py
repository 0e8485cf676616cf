"""The safety layer: finite, clipped and rate-limited commands, a watchdog, a fallback."""

import math

import numpy as np
import pytest

from interact import load_robot, run
from interact.control import JointPDGravity, SafetyLayer
from interact.errors import ConfigurationError
from interact.signals import SignalLayout, SignalRecord
from interact.sim.arm import Simulator
from interact.types import Command, Observation


class Scripted:
    """A controller that returns the next of a list of efforts; counts its resets."""

    def __init__(self, efforts):
        self.efforts = [np.asarray(e) for e in efforts]
        self.resets = 0
        self.steps = 0

    def reset(self, observation):
        self.resets += 1

    def step(self, t, observation):
        effort = self.efforts[min(self.steps, len(self.efforts) - 1)]
        self.steps += 1
        return Command(effort, {"inner": float(self.steps)})


def observe(t, fresh=("q",)):
    return Observation(t, {"q": np.zeros(2)}, frozenset(fresh))


def drive(layer, times, fresh=("q",)):
    layer.reset(observe(0.0))
    return [layer.step(t, observe(t, fresh)) for t in times]


def test_a_non_finite_command_is_replaced_by_the_last_safe_one():
    inner = Scripted([[1.0, -2.0], [np.nan, 0.0], [np.inf, 1.0], [3.0, 4.0]])
    layer = SafetyLayer(inner, torque_limits=[10.0, 10.0])
    commands = drive(layer, [0.0, 0.001, 0.002, 0.003])
    efforts = [c.effort.tolist() for c in commands]
    assert efforts == [[1.0, -2.0], [1.0, -2.0], [1.0, -2.0], [3.0, 4.0]]
    assert [c.diagnostics["safety.replaced"] for c in commands] == [0.0, 1.0, 1.0, 0.0]
    assert commands[-1].diagnostics["safety.interventions"] == 2.0
    assert commands[-1].diagnostics["inner"] == 4.0  # the controller's own diagnostics stay
    assert sum("replaced" in what for _, what in layer.events) == 2


def test_a_command_of_the_wrong_size_or_type_is_replaced_too():
    inner = Scripted([[1.0, 1.0], [1.0, 1.0, 1.0], ["x", "y"]])
    layer = SafetyLayer(inner, torque_limits=[5.0, 5.0])
    commands = drive(layer, [0.0, 0.001, 0.002])
    assert all(c.effort.tolist() == [1.0, 1.0] for c in commands)


def test_limits_clip_each_component_and_the_rate_limit_bounds_each_step():
    inner = Scripted([[0.0, 0.0], [50.0, -50.0], [50.0, -50.0], [50.0, -50.0], [0.5, 0.0]])
    layer = SafetyLayer(inner, torque_limits=[8.0, 20.0], rate_limits=[1000.0, 5000.0])
    commands = drive(layer, [0.0, 0.001, 0.002, 0.010, 0.011])
    # 1 ms at 1000 and 5000 N m/s: steps of 1 and 5 N m, then the clip at 8 and 20 N m.
    assert np.allclose(
        [c.effort for c in commands], [[0, 0], [1, -5], [2, -10], [8, -20], [7, -15]]
    )
    assert [c.diagnostics["safety.clipped"] for c in commands] == [0, 2, 2, 2, 0]
    assert [c.diagnostics["safety.rate_limited"] for c in commands] == [0, 2, 2, 0, 2]


def test_the_watchdog_switches_to_the_fallback_and_back_restarting_the_controller():
    inner = Scripted([[1.0, 1.0]])
    fallback = Scripted([[0.0, 0.0]])
    layer = SafetyLayer(
        inner, torque_limits=[5.0, 5.0], stale_after={"wrench": 0.005}, fallback=fallback
    )
    layer.reset(Observation(0.0, {"q": np.zeros(2)}, frozenset({"q", "wrench"})))
    modes, efforts = [], []
    for k in range(20):
        t = 0.001 * k
        fresh = {"q"} | ({"wrench"} if k < 3 or k >= 12 else set())
        command = layer.step(t, Observation(t, {"q": np.zeros(2)}, frozenset(fresh)))
        modes.append(command.diagnostics["safety.mode"])
        efforts.append(command.effort[0])
    # The last fresh wrench is at 2 ms: stale beyond 7 ms, fresh again at 12 ms.
    assert modes == [0.0] * 8 + [1.0] * 4 + [0.0] * 8
    assert efforts == [1.0] * 8 + [0.0] * 4 + [1.0] * 8
    assert inner.resets == 2  # the run's reset, and the restart after the fault
    assert [what for _, what in layer.events] == ["safe mode: wrench", "normal mode"]


def test_without_a_fallback_safe_mode_holds_the_last_safe_command():
    inner = Scripted([[2.0, -1.0]])
    layer = SafetyLayer(inner, torque_limits=[5.0, 5.0], stale_after={"q": 0.002})
    commands = drive(layer, [0.001 * k for k in range(6)], fresh=())
    assert [c.diagnostics["safety.mode"] for c in commands] == [0, 0, 0, 1, 1, 1]
    assert all(c.effort.tolist() == [2.0, -1.0] for c in commands)


def test_a_raising_controller_is_caught_only_when_asked():
    class Raising(Scripted):
        def step(self, t, observation):
            raise RuntimeError("bad sample")

    strict = SafetyLayer(Raising([[0.0]]), torque_limits=[1.0])
    strict.reset(observe(0.0))
    with pytest.raises(RuntimeError, match="bad sample"):
        strict.step(0.0, observe(0.0))
    lenient = SafetyLayer(Raising([[0.0]]), torque_limits=[1.0], catch_errors=True)
    command = drive(lenient, [0.0])[0]
    assert command.effort.tolist() == [0.0] and command.diagnostics["safety.mode"] == 1.0
    assert "RuntimeError: bad sample" in lenient.events[0][1]


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"torque_limits": [1.0, 0.0]}, "torque_limits"),
        ({"torque_limits": [1.0, math.nan]}, "torque_limits"),
        ({"torque_limits": []}, "torque_limits"),
        ({"torque_limits": [1.0, 1.0], "rate_limits": [1.0]}, "rate_limits"),
        ({"torque_limits": [1.0], "stale_after": {"q": 0.0}}, "stale_after"),
    ],
)
def test_bad_limits_are_refused_by_name(kwargs, words):
    with pytest.raises(ConfigurationError, match=words):
        SafetyLayer(Scripted([[0.0]]), **kwargs)


def test_joint_pd_on_a_nan_velocity_gives_nan_alone_and_a_finite_torque_through_the_layer():
    robot = load_robot("smart3s2")
    q0 = np.radians([120.0, -60.0, 120.0])
    pd = JointPDGravity(robot, kp=[8000, 4000, 400], kd=[600, 200, 15], reference=q0)
    good = Observation(0.0, {"q": q0, "dq": np.zeros(3)}, frozenset({"q", "dq"}))
    bad = Observation(0.001, {"q": q0, "dq": np.array([np.nan, 0, 0])}, frozenset({"q", "dq"}))
    pd.reset(good)
    assert not np.all(np.isfinite(pd.step(0.001, bad).effort))
    layer = SafetyLayer(pd, torque_limits=robot.torque_limits)
    layer.reset(good)
    held = layer.step(0.0, good).effort
    guarded = layer.step(0.001, bad)
    assert np.all(np.isfinite(guarded.effort)) and np.array_equal(guarded.effort, held)


def test_a_fault_free_closed_loop_never_meets_the_layer():
    robot = load_robot("smart3s2")
    q0 = np.radians([120.0, -60.0, 120.0])
    pd = JointPDGravity(robot, kp=[8000, 4000, 400], kd=[600, 200, 15], reference=q0)
    # A rate limit scaled to the torque limits: the full range in 50 ms.
    layer = SafetyLayer(
        pd,
        torque_limits=robot.torque_limits,
        rate_limits=robot.torque_limits / 0.05,
        stale_after={"q": 0.005, "wrench": 0.01},
    )
    log = run(Simulator(robot, q0=q0), layer, 0.5)
    assert log["ctrl.safety.interventions"][-1] == 0.0
    assert np.allclose(log["cmd.effort"][-1], robot.gravity(log["true.q"][-1]), atol=5.0)


def test_a_controller_that_can_resume_is_resumed_not_reset_after_safe_mode():
    class Resumable(Scripted):
        resumed = 0

        def resume(self, observation):
            self.resumed += 1

    inner = Resumable([[1.0, 1.0]])
    layer = SafetyLayer(inner, torque_limits=[5.0, 5.0], stale_after={"wrench": 0.002})
    layer.reset(Observation(0.0, {"q": np.zeros(2)}, frozenset({"q", "wrench"})))
    for k in range(12):
        fresh = {"q"} | ({"wrench"} if k < 2 or k >= 8 else set())
        layer.step(0.001 * k, Observation(0.001 * k, {"q": np.zeros(2)}, frozenset(fresh)))
    assert (inner.resets, inner.resumed) == (1, 1)


def _hybrid_on_free_path():
    """The README's hybrid controller and a free-space plant at the path's start."""
    from interact.control import PD, ContactSettings, HybridForceMotionController
    from interact.estimation import TipDynamics
    from interact.planning import CubicPath, Replanner, TrapezoidalSpeed

    robot = load_robot("smart3s2")
    path = CubicPath.through(
        [
            (0, 1.12, -0.52, 2.79),
            (1 / 3, 1.20, -0.68, 2.79),
            (2 / 3, 1.32, -0.68, 2.79),
            (1, 1.40, -0.52, 2.79),
        ]
    )
    q0 = robot.solve_task_pose(path.pose(0.0), np.radians([138, -84, 105]))
    sim = Simulator(robot, q0=q0, physics_dt=1e-3)
    controller = HybridForceMotionController(
        robot,
        TipDynamics(np.array([0.0, 0.0, 0.0, 0.25, 6.52e-4, 9.25e-3]), np.zeros(3), 1.0),
        Replanner(path, TrapezoidalSpeed(path.length(), cruise=0.06, ramp_time=0.5)),
        PD.critically_damped(40.0),
        PD.critically_damped(40.0, size=1),
        ContactSettings(),
    )
    return sim, controller, path


def test_the_hybrid_scheme_resumes_on_its_path_where_a_reset_starts_it_again():
    sim, controller, path = _hybrid_on_free_path()
    run(sim, controller, 0.5)
    progress = controller.replanner.law.s
    assert progress > path.s_start
    controller.resume(sim.observe())
    assert controller.replanner.law.s == progress  # the path goes on from here
    controller.reset(sim.observe())
    assert controller.replanner.law.s == path.s_start


def test_the_hybrid_scheme_holds_the_last_good_joint_reading_over_a_non_finite_one():
    sim, controller, _ = _hybrid_on_free_path()
    run(sim, controller, 0.1)
    good = sim.observe()
    reference = controller.step(good.time, good)
    faults = controller.faults
    bad = {**good.signals, "dq": np.full(3, math.nan)}
    command = controller.step(good.time, Observation(good.time, bad, good.fresh))
    assert np.all(np.isfinite(command.effort)) and controller.faults == faults + 1
    assert np.all(np.abs(command.effort - reference.effort) < 50.0)  # the same state, a period on
    with pytest.raises(ConfigurationError, match="finite at the start"):
        controller.reset(Observation(0.0, bad, good.fresh))


class Recorded(Scripted):
    """The scripted controller, reporting its diagnostics as one :class:`SignalRecord`."""

    LAYOUT = SignalLayout([("inner", ()), ("pair", 2)])

    def step(self, t, observation):
        command = super().step(t, observation)
        values = [command.diagnostics["inner"], t, -t]
        return Command(command.effort, self.LAYOUT.record(values))


def test_record_diagnostics_come_back_one_record_with_the_same_values_as_a_mapping():
    efforts = [[1.0, -2.0], [np.nan, 0.0], [30.0, 4.0], [3.0, 4.0]]
    times = [0.0, 0.001, 0.002, 0.003]
    plain = drive(SafetyLayer(Scripted(efforts), [10.0, 10.0], [1e3, 1e3]), times)
    packed = drive(SafetyLayer(Recorded(efforts), [10.0, 10.0], [1e3, 1e3]), times)
    for a, b, t in zip(plain, packed, times, strict=True):
        assert isinstance(b.diagnostics, SignalRecord)
        assert np.array_equal(a.effort, b.effort)
        assert {k: v for k, v in b.diagnostics.items() if k != "pair"} == dict(a.diagnostics)
        assert b.diagnostics["pair"].tolist() == [t, -t]
    assert [c.diagnostics["safety.clipped"] for c in packed] == [0.0, 0.0, 1.0, 0.0]
    assert [c.diagnostics["safety.rate_limited"] for c in packed] == [0.0, 0.0, 2.0, 1.0]
