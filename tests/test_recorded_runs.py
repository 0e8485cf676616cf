"""The lean core against runs recorded with the code before it (tests/data/reference_runs.npz).

The recording (``tests/data/record_reference_runs.py``, commit d20f2c2) holds, per run,
every observation a controller saw and the torque it returned, and for one run the
plant's true state under those torques. Replaying the observations into today's
controllers must give the same torques to 1e-9 N m; replaying the torques into today's
simulator (the 0.1 ms reference step) the same true motion.
"""

import sys
from pathlib import Path

import numpy as np
import pytest

from interact.sim.sensors import SMART3S2_ENCODER_RESOLUTION
from interact.types import Command, Observation

DATA = Path(__file__).resolve().parent / "data"
sys.path.insert(0, str(DATA))
import record_reference_runs as recorded  # noqa: E402

NAMES = ("q", "dq", "wrench")
BUILDERS = {
    "disk_pd": lambda: recorded.build("disk", "pd", 0),
    "block_fosm": lambda: recorded.build("block", "fosm", 1),
    "block_sosm": lambda: recorded.build("block", "sosm", 2),
    "joint_pd": lambda: recorded.build_joint_pd(4),
}


@pytest.fixture(scope="module")
def runs():
    with np.load(DATA / "reference_runs.npz") as archive:
        arrays = {name: archive[name] for name in archive.files}
    grouped: dict[str, dict[str, np.ndarray]] = {}
    for name, value in arrays.items():
        run, key = name.split("/")
        grouped.setdefault(run, {})[key] = value
    return grouped


def observations(run: dict[str, np.ndarray]):
    """The recorded observations, the held wrench rebuilt from its samples."""
    q = run["q_counts"] * SMART3S2_ENCODER_RESOLUTION
    sampled = run["fresh"][:, 2].copy()
    sampled[0] = True
    held = np.cumsum(sampled) - 1
    wrench = run["wrench_samples"][held]
    for k in range(len(q)):
        fresh = frozenset(n for n, f in zip(NAMES, run["fresh"][k], strict=True) if f)
        yield (
            (10 * k) * 1e-4,
            Observation(
                (10 * k) * 1e-4, {"q": q[k], "dq": run["dq"][k], "wrench": wrench[k]}, fresh
            ),
        )


@pytest.mark.parametrize("name", sorted(BUILDERS))
def test_the_controllers_return_the_recorded_torques(runs, name):
    run = runs[name]
    _, controller, _ = BUILDERS[name]()
    stream = observations(run)
    torques = []
    for k, (t, observation) in enumerate(stream):
        if k == 0:
            controller.reset(observation)
        torques.append(controller.step(t, observation).effort)
    difference = np.abs(np.asarray(torques) - run["torque"])
    assert difference.max() <= 1e-9


def test_the_reference_simulator_moves_as_recorded(runs):
    run = runs["disk_pd"]
    sim, _, _ = BUILDERS["disk_pd"]()
    sim.reset(run["initial_q"], run["initial_dq"])
    q, dq = [], []
    for torque in run["torque"][: len(run["true_q"])]:
        sim.apply(Command(torque))
        sim.advance(1e-3)
        q.append(sim.q)
        dq.append(sim.v)
    assert np.abs(np.asarray(q) - run["true_q"]).max() <= 1e-9
    assert np.abs(np.asarray(dq) - run["true_dq"]).max() <= 1e-7
