"""The closed loop's live-viewer protocol: start, due every period, update when due and last."""

from __future__ import annotations

import numpy as np
import pytest

from interact.control.joint_pd import JointPDGravity
from interact.loop import LiveViewer, current_viewer, run, viewing
from interact.robot import Robot
from interact.sim.arm import FAST_PHYSICS_DT, Simulator

Q0 = np.radians([120.0, -60.0, 120.0])
PERIOD = 1e-3
DURATION = 0.05  # s: 50 control periods


class _Recorder:
    """A viewer that asks for a frame every ``every`` periods and keeps what it is given."""

    def __init__(self, every: int = 10):
        self.every = every
        self.starts: list[float] = []
        self.asked: list[float] = []
        self.updates: list[tuple[float, dict, dict, dict, bool]] = []

    def start(self, t: float) -> None:
        self.starts.append(t)

    def due(self, t: float) -> bool:
        self.asked.append(t)
        return (len(self.asked) - 1) % self.every == 0

    def update(self, t, truth, observation, diagnostics, last=False) -> None:
        self.updates.append((t, dict(truth), dict(observation), dict(diagnostics), last))


def _plant_and_controller(smart: Robot) -> tuple[Simulator, JointPDGravity]:
    sim = Simulator(smart, q0=Q0, physics_dt=FAST_PHYSICS_DT)
    controller = JointPDGravity(
        smart, kp=[8000.0, 4000.0, 400.0], kd=[600.0, 200.0, 15.0], reference=Q0 + 0.1
    )
    return sim, controller


def test_the_recorder_is_a_live_viewer():
    assert isinstance(_Recorder(), LiveViewer)


def test_the_viewer_is_started_asked_every_period_and_updated_when_due_and_last(smart):
    viewer = _Recorder(every=10)
    log = run(*_plant_and_controller(smart), DURATION, PERIOD, viewer=viewer)
    assert viewer.starts == [0.0]
    np.testing.assert_allclose(viewer.asked, log.time)
    drawn = [update[0] for update in viewer.updates]
    np.testing.assert_allclose(drawn, [*log.time[::10], log.time[-1]])
    assert [update[4] for update in viewer.updates] == [False] * 5 + [True]


def test_the_viewer_gets_the_logged_truth_observation_and_diagnostics(smart):
    viewer = _Recorder(every=7)
    log = run(*_plant_and_controller(smart), DURATION, PERIOD, viewer=viewer)
    for t, truth, observation, diagnostics, _ in viewer.updates:
        row = int(np.flatnonzero(log.time == t)[0])
        np.testing.assert_array_equal(truth["q"], log["true.q"][row])
        np.testing.assert_array_equal(observation["wrench"], log["obs.wrench"][row])
        np.testing.assert_array_equal(diagnostics["joint_error"], log["ctrl.joint_error"][row])


def test_a_viewed_run_logs_the_same_numbers(smart):
    plain = run(*_plant_and_controller(smart), DURATION, PERIOD)
    viewed = run(*_plant_and_controller(smart), DURATION, PERIOD, viewer=_Recorder(every=1))
    assert plain.names == viewed.names
    for name in plain.names:
        np.testing.assert_array_equal(plain[name], viewed[name])


def test_without_recorded_truth_the_viewer_still_gets_the_truth(smart):
    viewer = _Recorder(every=25)
    log = run(*_plant_and_controller(smart), DURATION, PERIOD, record_truth=False, viewer=viewer)
    assert not [name for name in log.names if name.startswith("true.")]
    assert len(viewer.updates) == 3
    assert all("q" in update[1] for update in viewer.updates)


def test_viewing_sets_the_viewer_of_runs_without_one_and_ends_with_the_block(smart):
    outer, inner, given = _Recorder(), _Recorder(), _Recorder()
    with viewing(outer):
        run(*_plant_and_controller(smart), DURATION, PERIOD)
        with viewing(inner):
            run(*_plant_and_controller(smart), DURATION, PERIOD)
            run(*_plant_and_controller(smart), DURATION, PERIOD, viewer=given)
            with viewing(None):
                run(*_plant_and_controller(smart), DURATION, PERIOD)
        run(*_plant_and_controller(smart), DURATION, PERIOD)
    run(*_plant_and_controller(smart), DURATION, PERIOD)
    assert (len(outer.starts), len(inner.starts), len(given.starts)) == (2, 1, 1)


def test_viewing_ends_on_an_exception(smart):
    viewer = _Recorder()
    with pytest.raises(RuntimeError, match="stop"), viewing(viewer):
        raise RuntimeError("stop")
    sim, _ = _plant_and_controller(smart)
    assert current_viewer(sim) is None


def test_a_factory_builds_each_run_its_viewer_from_the_plant(smart):
    built: list[tuple[Simulator, _Recorder]] = []

    def factory(plant):
        if len(built) == 1:  # the second run: not viewed
            built.append((plant, None))
            return None
        viewer = _Recorder()
        built.append((plant, viewer))
        return viewer

    plants = []
    with viewing(factory):
        for _ in range(3):
            sim, controller = _plant_and_controller(smart)
            plants.append(sim)
            run(sim, controller, DURATION, PERIOD)
    assert [plant for plant, _ in built] == plants
    assert [viewer is None for _, viewer in built] == [False, True, False]
    assert all(len(viewer.updates) == 6 for _, viewer in built if viewer is not None)


def test_progress_bars_inside_a_label_name_the_run_and_its_count(smart):
    import io

    from interact.loop import progress_label

    stream = io.StringIO()
    with progress_label("demo seed 3", expected=2) as counter:
        for _ in range(2):
            sim, controller = _plant_and_controller(smart)
            run(sim, controller, 0.02, progress=stream)
    bars = [line for line in stream.getvalue().replace("\r", "\n").splitlines() if line]
    assert counter.started == 2
    assert bars[0].startswith("demo seed 3, run 1/2 [") and bars[-1].startswith(
        "demo seed 3, run 2/2 ["
    )
    assert bars[-1].endswith("0.0 s left") and "100.0 %" in bars[-1]
    sim, controller = _plant_and_controller(smart)
    run(sim, controller, 0.02, progress=stream)  # outside the block: no name
    assert stream.getvalue().replace("\r", "\n").splitlines()[-1].startswith("[")
