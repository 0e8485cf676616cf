"""The one plant base of the three rigs (sim/rig.py): steps, time, torque, sample-and-hold."""

import math

import numpy as np
import pytest

from interact import ConfigurationError, ControllerError, Plant, load_robot
from interact.sim.dubey_rig import DubeyRig, RigParameters, steel_bar
from interact.sim.gripper_plant import (
    GripperParameters,
    GripperPlant,
    SlipSensors,
    otoole_gripper,
    table2_friction,
)
from interact.sim.rig import RigPlant
from interact.sim.underactuated_finger import (
    HORIZONTAL_FINGER,
    Cylinder,
    GraspedObject,
    UnderactuatedFinger,
)
from interact.types import Command


def gripper(**sensors):
    return GripperPlant(otoole_gripper(), table2_friction(), sensors=SlipSensors(**sensors))


def dubey():
    return DubeyRig(grasped=steel_bar(), parameters=RigParameters(release_time_s=1.0))


def finger():
    grasped = GraspedObject(Cylinder((0.05, 0.045), 0.035), release_time_s=1e3)
    return UnderactuatedFinger(load_robot("mars_finger"), grasped, base_rotation=HORIZONTAL_FINGER)


RIGS = {"gripper": gripper, "dubey": dubey, "finger": finger}


@pytest.fixture(params=sorted(RIGS))
def rig(request) -> RigPlant:
    return RIGS[request.param]()


def test_each_rig_is_a_plant_on_the_one_base(rig):
    assert isinstance(rig, RigPlant) and isinstance(rig, Plant)
    assert rig.time == 0.0


def test_advance_takes_whole_physics_steps_and_refuses_any_other_duration(rig):
    h = rig.physics_step_s
    with pytest.raises(ConfigurationError, match="duration.*whole multiple of physics_step_s"):
        rig.advance(1.5 * h)
    with pytest.raises(ConfigurationError, match="duration"):
        rig.advance(0.0)
    rig.advance(3 * h)
    assert rig.time == 3 * h


def test_time_is_the_step_count_times_the_step_without_drift(rig):
    h = rig.physics_step_s
    period = 2 * h
    for _ in range(500):
        rig.apply(Command(np.array([0.0])))
        rig.advance(period)
    assert rig.time == 1000 * h  # exactly, not a sum of 1000 rounded steps
    rig.reset()
    assert rig.time == 0.0


def test_commands_must_be_one_finite_torque(rig):
    for bad in (np.array([math.nan]), np.array([math.inf]), np.zeros(2), np.zeros((1, 2))):
        with pytest.raises(ControllerError):
            rig.apply(Command(bad))
    rig.apply(Command(np.array([[1e9]])))  # any array of one entry; saturated by the rig
    rig.apply(Command([0.01]))


def test_readings_are_held_read_only_and_fresh_names_only_new_samples():
    plant = gripper(period_s=1e-3)
    first = plant.observe()
    assert first.fresh == {"finger_angle", "slip", "finger_rate", "slip_rate"}
    assert plant.observe().fresh == frozenset()  # nothing sampled since
    with pytest.raises(ValueError, match="read-only"):
        first["slip"][...] = 1.0
    fresh = []
    for _ in range(40):
        plant.apply(Command(np.array([0.0])))
        plant.advance(1e-4)
        observation = plant.observe()
        fresh.append(bool(observation.fresh))
        held = observation["slip"]
    assert fresh == ([False] * 9 + [True]) * 4
    assert observation.time == pytest.approx(40 * 1e-4)
    assert held is plant.observe()["slip"]  # the same held sample until the next one
    every = gripper()  # no period: a sample at each observation, always fresh
    assert every.observe().fresh and every.observe().fresh


def test_a_sample_period_must_be_whole_physics_steps():
    with pytest.raises(ConfigurationError, match="period_s.*physics_step_s"):
        GripperPlant(
            otoole_gripper(),
            table2_friction(),
            GripperParameters(physics_step_s=4e-5),
            SlipSensors(period_s=1e-4 + 1e-5),
        )
