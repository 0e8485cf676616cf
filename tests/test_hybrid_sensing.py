"""The hybrid scheme's compiled sensing against the estimators it fuses, bit for bit."""

import math

import numpy as np
import pytest

from interact._small import inverse_and_det3, singular_value_floor3
from interact.control import hybrid_sensing as hs
from interact.control.hybrid_sensing import HybridSensing
from interact.estimation import TipDynamics
from interact.estimation.contact import contact_values
from interact.estimation.differentiation import FilteredDerivative, InputObserver
from interact.estimation.tip_dynamics import TipMotionMap

PERIOD, CUTOFF_HZ, BANDWIDTH, TIP_LENGTH = 1e-3, 40.0, 2.0 * math.pi * 40.0, 0.1
THETA = np.array([0.9, -1.4, 0.03, 0.25, 6.52e-4, 9.25e-3])


class _Reference:
    """The readable estimators, called as the controller called them one by one."""

    def __init__(self, robot, observe):
        self.task_map = robot.planar_task_map("tip")
        self.motion = TipMotionMap(robot, "sensor")
        self.tip = TipDynamics(THETA, np.zeros(3), 1.0)
        self.acceleration = FilteredDerivative(PERIOD, CUTOFF_HZ, 3)
        self.observer = InputObserver(PERIOD, BANDWIDTH, 2) if observe else None

    def reset(self, q, dq):
        self.acceleration.reset(dq)
        if self.observer is not None:
            task = self.task_map.values(q, dq)
            self.observer.reset(np.array(task.pose[:2]), np.array(task.velocity[:2]))

    def update(self, q, dq, wrench, command):
        ddq = self.acceleration.update_values(dq.tolist())
        task = self.task_map.values(q, dq)
        if self.observer is None:
            velocity = [task.velocity[0], task.velocity[1]]
        else:
            velocity = self.observer.update_values([task.pose[0], task.pose[1]], command)
        contact = None
        if wrench is not None and np.all(np.isfinite(wrench)):
            motion = self.motion.values(q, dq, np.array(ddq))
            f_x, f_y, torque = self.tip.compensate_values(wrench.tolist(), *motion)
            contact = contact_values(f_x, f_y, torque, TIP_LENGTH)
        return ddq, task, velocity, contact


def _sensing(robot, observe):
    bandwidth = BANDWIDTH if observe else None
    tip = TipDynamics(THETA, np.zeros(3), 1.0)
    return HybridSensing(robot, "tip", "sensor", tip, PERIOD, CUTOFF_HZ, bandwidth, TIP_LENGTH)


@pytest.mark.parametrize("observe", [True, False])
def test_the_compiled_sensing_is_the_estimators_bit_for_bit(smart, rng, observe):
    sensing, reference = _sensing(smart, observe), _Reference(smart, observe)
    q, dq = smart.random_configuration(rng), rng.normal(size=3)
    sensing.reset(q, dq)
    reference.reset(q, dq)
    for k in range(200):
        q = q + PERIOD * dq
        dq = dq + 0.05 * rng.normal(size=3)
        wrench = rng.normal(size=3) * [20.0, 20.0, 1.0] if k % 2 else None
        command = rng.normal(size=2).tolist()
        values = sensing.update(q, dq, wrench, command)
        ddq, task, velocity, contact = reference.update(q, dq, wrench, command)
        assert values[hs.JOINTS_BAD] == 0.0
        assert values[hs.DDQ : hs.DDQ + 3] == ddq
        assert hs.task_values(values) == task
        assert values[hs.TIP_VELOCITY : hs.TIP_VELOCITY + 2] == velocity
        inverse, det = inverse_and_det3(task.jacobian)
        assert hs.closed_form_inverse(values) == (
            inverse,
            singular_value_floor3(task.jacobian, det),
        )
        if contact is not None:
            assert values[hs.WRENCH_BAD] == 0.0
            assert (values[hs.MAGNITUDE], values[hs.DIRECTION]) == contact


def test_non_finite_readings_are_flagged_and_leave_the_filters_as_they_were(smart, rng):
    sensing, reference = _sensing(smart, True), _Reference(smart, True)
    q, dq = smart.random_configuration(rng), rng.normal(size=3)
    sensing.reset(q, dq)
    reference.reset(q, dq)
    for k in range(40):
        q, dq = q + PERIOD * dq, dq + 0.05 * rng.normal(size=3)
        command = rng.normal(size=2).tolist()
        if k % 7 == 3:  # a NaN joint reading: flagged, nothing moves
            bad = q.copy()
            bad[k % 3] = math.nan
            assert sensing.update(bad, dq, None, command)[hs.JOINTS_BAD] == 1.0
            continue
        wrench = np.array([1.0, math.inf, 0.0]) if k % 5 == 0 else rng.normal(size=3)
        values = sensing.update(q, dq, wrench, command)
        ddq, task, velocity, contact = reference.update(q, dq, wrench, command)
        assert values[hs.DDQ : hs.DDQ + 3] == ddq
        assert hs.task_values(values) == task
        assert values[hs.TIP_VELOCITY : hs.TIP_VELOCITY + 2] == velocity
        assert values[hs.WRENCH_BAD] == (1.0 if contact is None else 0.0)


def test_at_the_stretched_elbow_the_floor_sends_the_inverse_to_the_damped_one(smart):
    sensing = _sensing(smart, True)
    q = np.array([1.0, 0.0, 0.5])  # det J = l1 l2 sin q2 = 0
    sensing.reset(q, np.zeros(3))
    _, floor = hs.closed_form_inverse(sensing.update(q, np.zeros(3), None, [0.0, 0.0]))
    assert floor < 1e-12
