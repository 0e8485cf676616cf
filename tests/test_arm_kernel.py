"""The compiled arm physics: the wheel centre, contact geometry and a step under wrenches."""

import numpy as np
import pinocchio as pin
import pytest

from interact import ConfigurationError
from interact.sim import Disk, Environment, HalfPlane, Polygon, Simulator
from interact.sim.contact import PenaltyContact
from interact.sim.sensors import ForceTorqueSensor
from interact.types import Command


def test_the_wheel_centre_is_pinocchios_frame_placement(smart, rng):
    sim = Simulator(smart, q0=np.radians([120.0, -60.0, 120.0]))
    for _ in range(20):
        q, v = smart.random_configuration(rng), rng.normal(size=3)
        sim.reset(q, v)
        assert sim.truth()["tip_pose"] == pytest.approx(smart.task_pose(q), abs=1e-12)


def test_the_contact_is_the_penalty_law_on_the_obstacles_exact_geometry(smart, rng):
    law = PenaltyContact(stiffness=2.0e4, damping=60.0, friction_coefficient=0.3)
    obstacles = (
        Disk([1.26, -0.98], 0.34),
        Polygon.box([1.22, -0.69], 0.34, 0.10),
        HalfPlane([1.26, -0.65], [0.2, 1.0]),
    )
    data = smart.make_data()
    frame = smart.frame_id("tip")
    for obstacle in obstacles:
        environment = Environment((obstacle,))
        sim = Simulator(smart, environment, q0=np.radians([120.0, -60.0, 120.0]), contact=law)
        touching = 0
        q_work = smart.solve_task_pose(
            np.array([1.26, -0.64, 2.79]), np.radians([138.0, -84.0, 105.0])
        )
        for _ in range(300):
            q = q_work + rng.normal(scale=[0.02, 0.02, 0.1])  # the wheel about the obstacles
            v = 0.2 * rng.normal(size=3)
            sim.reset(q, v)
            pin.forwardKinematics(smart.model, data, q, v)
            pin.updateFramePlacement(smart.model, data, frame)
            centre = data.oMf[frame].translation[[0, 2]]
            velocity = pin.getFrameVelocity(
                smart.model, data, frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
            ).linear[[0, 2]]
            expected = law.evaluate(environment, centre, velocity)
            truth = sim.truth()
            assert truth["contact_force"] == pytest.approx(expected.force, abs=1e-9)
            assert truth["contact_point"] == pytest.approx(expected.point, abs=1e-12)
            assert truth["penetration"] == pytest.approx(expected.penetration, abs=1e-12)
            touching += expected.active
        assert touching > 10  # the draws reach into every obstacle


def test_an_obstacle_the_kernel_does_not_know_is_refused(smart):
    class Blob:
        def closest(self, point):  # pragma: no cover - never called
            raise AssertionError

        def outline(self):  # pragma: no cover
            return np.zeros((1, 2))

    with pytest.raises(ConfigurationError, match="HalfPlane, Disk and Polygon"):
        Simulator(smart, Environment((Blob(),)), q0=np.radians([120.0, -60.0, 120.0]))


def test_a_step_under_external_wrenches_is_pinocchios_aba_with_f_ext(smart, rng):
    sim = Simulator(
        smart, q0=np.radians([120.0, -60.0, 120.0]), coulomb_friction=False, joint_stops=False
    )
    model, data = smart.model, smart.make_data()
    q, v = sim.q, sim.v
    wrenches = rng.normal(size=(smart.nv, 6))
    sim.external_wrenches[:] = wrenches
    tau = np.array([40.0, -20.0, 5.0])
    sim.apply(Command(tau))
    sim.advance(sim.physics_dt)
    fext = pin.StdVec_Force()
    fext.append(pin.Force.Zero())
    for wrench in wrenches:
        fext.append(pin.Force(wrench))
    ddq = pin.aba(model, data, q, v, tau - smart.viscous_friction * v, fext)
    np.testing.assert_allclose((sim.v - v) / sim.physics_dt, ddq, rtol=1e-9, atol=1e-9)


def test_the_sensor_reads_an_external_wrench_on_its_joint_as_part_of_the_tool(smart):
    q0 = np.radians([120.0, -60.0, 120.0])
    sensor = ForceTorqueSensor(bias=(0.0, 0.0, 0.0), noise_std=(0.0, 0.0, 0.0))
    sim = Simulator(smart, q0=q0, force_sensor=sensor)
    before = sim.truth()["tool_wrench"]
    joint = smart.model.frames[smart.frame_id("sensor")].parentJoint
    force = np.array([0.0, 0.0, -10.0])  # 10 N down along the joint's z, at its origin
    sim.external_wrenches[joint - 1, :3] = force
    sim.external_wrenches[joint - 1, 3:] = 0.0
    sim.reset(q0)
    after = sim.truth()["tool_wrench"]
    placement = smart.model.frames[smart.frame_id("sensor")].placement
    expected = placement.actInv(pin.Force(force, np.zeros(3)))
    planar = np.array([expected.linear[0], expected.linear[1], expected.angular[2]])
    np.testing.assert_allclose(after - before, planar, atol=1e-9)
