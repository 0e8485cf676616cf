"""Seed 004 eq 10-17: the cubic path, the time law and the straight temporary segments."""

import math

import numpy as np
import pytest

from interact.errors import ConfigurationError
from interact.planning.path import CubicPath, StraightSegment
from interact.planning.time_law import TimeLaw, TrapezoidalSpeed

POINTS = (
    (0.0, 1.12, -0.52, 2.79),
    (1 / 3, 1.20, -0.68, 2.79),
    (2 / 3, 1.32, -0.68, 2.85),
    (1.0, 1.40, -0.52, 2.90),
)


def test_cubic_passes_through_its_four_points():
    path = CubicPath.through(POINTS)
    for s, x, y, phi in POINTS:
        assert path.pose(s) == pytest.approx([x, y, phi], abs=1e-12)


def test_cubic_derivatives_match_finite_differences():
    path = CubicPath.through(POINTS)
    for s in np.linspace(0.0, 1.0, 11):
        eps = 1e-6
        assert path.tangent(s) == pytest.approx(
            (path.pose(s + eps) - path.pose(s - eps)) / (2 * eps), abs=1e-6
        )
        assert path.second_derivative(s) == pytest.approx(
            (path.tangent(s + eps) - path.tangent(s - eps)) / (2 * eps), abs=1e-5
        )


def test_cubic_rejects_repeated_parameters():
    with pytest.raises(ConfigurationError, match="increase"):
        CubicPath.through(((0, 0, 0, 0), (0.5, 1, 1, 0), (0.5, 2, 2, 0), (1, 3, 3, 0)))


def test_time_law_makes_the_path_speed_follow_the_profile():
    path = CubicPath.through(POINTS)
    speed = TrapezoidalSpeed(path.length(), cruise=0.06, ramp_time=0.5)
    law = TimeLaw(path, speed)
    poses, desired = [], []
    while not law.finished:
        poses.append(law.sample().pose)
        desired.append(speed(law.clock))
        law.advance(1e-3)
    poses = np.array(poses)
    # The speed of the pose sequence itself (central differences), not eq 17's output.
    measured = np.linalg.norm(poses[2:, :2] - poses[:-2, :2], axis=1) / 2e-3
    target = np.array(desired[1:-1])
    cruising = target > 0.05
    assert np.max(np.abs(measured[cruising] - target[cruising]) / target[cruising]) < 1e-3
    assert law.clock == pytest.approx(speed.duration, abs=2e-3)
    assert law.sample().pose == pytest.approx(path.pose(1.0))


def test_time_law_velocity_and_acceleration_are_the_derivatives_of_the_pose():
    path = CubicPath.through(POINTS)
    law = TimeLaw(path, TrapezoidalSpeed(path.length(), 0.06, 0.5))
    samples = []
    for _ in range(3000):
        samples.append(law.sample())
        law.advance(1e-3)
    for k in range(300, 2900, 400):
        velocity = (samples[k + 1].pose - samples[k - 1].pose) / 2e-3
        acceleration = (samples[k + 1].velocity - samples[k - 1].velocity) / 2e-3
        assert samples[k].velocity == pytest.approx(velocity, abs=1e-6)
        assert samples[k].acceleration == pytest.approx(acceleration, abs=1e-3)


def test_a_paused_law_resumes_with_its_speed_ramped_in_and_still_ends_on_time():
    path = CubicPath.through(POINTS)
    speed = TrapezoidalSpeed(path.length(), 0.06, 0.5)
    law = TimeLaw(path, speed)
    for _ in range(3000):
        law.advance(1e-3)
    law.resume(0.1)
    assert np.linalg.norm(law.sample().velocity[:2]) == pytest.approx(0.0, abs=1e-9)
    for _ in range(100):
        law.advance(1e-3)
    assert np.linalg.norm(law.sample().velocity[:2]) == pytest.approx(0.06, rel=0.02)
    steps = 0
    while not law.finished:
        law.advance(1e-3)
        steps += 1
    assert law.clock == pytest.approx(speed.duration, abs=0.05)


def test_straight_segment_goes_from_start_to_end_at_its_own_speed():
    segment = StraightSegment([1.0, -0.5, 2.8], [1.1, -0.6, 2.9])
    law = TimeLaw(segment, TrapezoidalSpeed(segment.length(), 0.05, 0.1))
    assert law.sample().pose == pytest.approx(segment.start)
    while not law.finished:
        law.advance(1e-3)
    assert law.sample().pose == pytest.approx(segment.end)
    assert segment.length() == pytest.approx(math.hypot(0.1, 0.1))


def test_speed_profile_rejects_a_path_shorter_than_its_ramps():
    with pytest.raises(ConfigurationError, match="length"):
        TrapezoidalSpeed(length=0.01, cruise=0.1, ramp_time=0.5)


class _PlainCubic:
    """A :class:`CubicPath` behind the Path protocol only: its time law stays in Python."""

    def __init__(self, cubic: CubicPath):
        self.s_start, self.s_end = cubic.s_start, cubic.s_end
        self.pose, self.tangent, self.values = cubic.pose, cubic.tangent, cubic.values
        self.second_derivative, self.planar_speed = cubic.second_derivative, cubic.planar_speed


def _random_law_pair(rng: np.random.Generator) -> tuple[TimeLaw, TimeLaw]:
    s = np.sort(rng.uniform(0.0, 2.0, 4)) + np.arange(4) * 0.1
    start = np.array([1.2, -0.6, 2.8])
    points = [(si, *(start + rng.normal(0.0, 0.1, 3))) for si in s]
    path = CubicPath.through(points)
    cruise, initial = rng.uniform(0.02, 0.08), 0.0
    if rng.random() < 0.5:
        initial = rng.uniform(0.0, cruise)
    ramp = min(rng.uniform(0.05, 0.6), 0.8 * path.length() / (0.5 * (initial + 2.0 * cruise)))
    speed = TrapezoidalSpeed(path.length(), cruise, ramp, initial)
    return TimeLaw(path, speed), TimeLaw(_PlainCubic(path), speed)


@pytest.mark.parametrize("seed", range(4))
def test_the_compiled_time_law_is_the_python_law(seed):
    # The planar cubic at a trapezoidal speed runs compiled (time_law_kernel); the same
    # path behind the bare protocol runs the Python law. The replanner's calls, at random:
    # step, sample then step, advance alone, pause and resume, jump ahead, peek.
    rng = np.random.default_rng(seed)
    compiled, python = _random_law_pair(rng)
    assert compiled._kernel is not None and python._kernel is None
    steps = int(compiled.speed.duration / 1e-3) + 500
    got, expected = [], []  # every value each law returned, compared at the end
    for _ in range(steps):
        u = rng.random()
        if u < 0.005:
            ramp = rng.uniform(0.02, 0.3)
            compiled.resume(ramp), python.resume(ramp)
        elif u < 0.007:
            ahead = rng.uniform(0.0, 0.05)
            compiled.jump_to(compiled.s + ahead, compiled.clock + 0.1)
            python.jump_to(python.s + ahead, python.clock + 0.1)
        elif u < 0.01:
            got.append(np.array([compiled.peek(0.5)]))
            expected.append(np.array([python.peek(0.5)]))
        dt = 1e-3 if rng.random() < 0.9 else rng.uniform(1e-4, 2e-3)
        if u < 0.4:
            got.append(np.hstack(compiled.sample_values()))
            expected.append(np.hstack(python.sample_values()))
        if u < 0.9:
            got.append(np.hstack(compiled.step_values(dt)))
            expected.append(np.hstack(python.step_values(dt)))
        else:
            compiled.advance(dt), python.advance(dt)
        got.append(np.array([compiled.s])), expected.append(np.array([python.s]))
        assert compiled.clock == python.clock
    np.testing.assert_allclose(np.hstack(got), np.hstack(expected), rtol=1e-12, atol=1e-15)
    assert compiled.finished and python.finished
