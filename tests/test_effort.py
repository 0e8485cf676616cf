"""The plants' check of a command's effort: shape, finiteness, saturation."""

import numpy as np
import pytest

from interact import Command, ControllerError
from interact.sim.effort import checked_effort


def test_a_good_effort_passes_and_saturates_per_actuator():
    command = Command(np.array([3.0, -3.0, 0.5]))
    effort = checked_effort(command, 3, "the arm", limit=[1.0, 2.0, 1.0])
    np.testing.assert_array_equal(effort, [1.0, -2.0, 0.5])


def test_flatten_accepts_any_array_of_the_right_size():
    assert checked_effort(Command(np.array([[0.2]])), 1, flatten=True).shape == (1,)
    assert checked_effort(Command(np.array(0.2)), 1, flatten=True).shape == (1,)
    with pytest.raises(ControllerError, match=r"shape \(1, 1\), the rig needs \(1,\)"):
        checked_effort(Command(np.array([[0.2]])), 1)


def test_bad_efforts_raise_with_the_plant_named():
    with pytest.raises(ControllerError, match=r"shape \(2,\), the finger needs \(1,\)"):
        checked_effort(Command(np.zeros(2)), 1, "the finger")
    with pytest.raises(ControllerError, match="not finite") as error:
        checked_effort(Command(np.array([0.0, np.inf])), 2)
    assert error.value.value.shape == (2,)


def test_a_command_that_is_not_numeric_is_the_controllers_fault():
    with pytest.raises(ControllerError, match="not numeric"):
        checked_effort(Command("three newton metres"), 1, "the finger", flatten=True)
