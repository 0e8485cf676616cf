"""The 3-D cubic path and the time law in space (seed 004 eq 10-17 with z for phi).

References: the four points (eq 12), the desired speed profile (eq 14-17 in 3-D) and
finite differences of the path.
"""

import numpy as np
import pytest

from interact.errors import ConfigurationError
from interact.planning import SpatialCubicPath, TimeLaw, TrapezoidalSpeed

POINTS = [
    [0.0, 0.3, 0.0, 0.5],
    [1.0, 0.34, 0.04, 0.48],
    [2.0, 0.38, 0.02, 0.46],
    [3.0, 0.4, -0.03, 0.48],
]


def test_the_cubic_passes_through_its_four_points_with_consistent_derivatives():
    path = SpatialCubicPath.through(POINTS)
    for s, *point in POINTS:
        np.testing.assert_allclose(path.pose(s), point, atol=1e-12)
    h, s = 1e-6, 1.3
    np.testing.assert_allclose(
        path.tangent(s), (path.pose(s + h) - path.pose(s - h)) / (2 * h), atol=1e-8
    )
    np.testing.assert_allclose(
        path.second_derivative(s), (path.tangent(s + h) - path.tangent(s - h)) / (2 * h), atol=1e-6
    )
    pose, tangent, second = path.values(s)
    np.testing.assert_allclose(pose, path.pose(s), atol=1e-15)
    assert path.planar_speed(s) == pytest.approx(np.linalg.norm(tangent))


def test_the_time_law_gives_the_desired_speed_in_space():
    path = SpatialCubicPath.through(POINTS)
    speed = TrapezoidalSpeed(path.length(), 0.05, 0.5)
    law = TimeLaw(path, speed)
    worst = 0.0
    for _ in range(int(speed.duration / 1e-3)):
        _, _, velocity, _ = law.sample_values()
        worst = max(worst, abs(np.linalg.norm(velocity) - speed(law.clock)))
        law.advance(1e-3)
    assert worst < 1e-6  # eq 17 with the 3-D norm of eq 14
    assert law.s == pytest.approx(path.s_end, abs=1e-3)


def test_bad_points_are_refused_with_the_input_named():
    with pytest.raises(ConfigurationError, match="points"):
        SpatialCubicPath.through(POINTS[:3])
    with pytest.raises(ConfigurationError, match="points"):
        SpatialCubicPath.through([POINTS[1], POINTS[0], POINTS[2], POINTS[3]])
