"""The compiled rigid-body algorithms against Pinocchio: dynamics and frame kinematics."""

import numpy as np
import pinocchio as pin
import pytest

from interact import ModelError, load_robot
from interact.chain_kernel import ChainModel, FrameKinematics, chain_aba, chain_crba, chain_rnea
from interact.control.spatial_task import SpatialTaskMap
from interact.estimation.tip_dynamics import TipMotionMap

ROBOTS = ("smart3s2", "panda", "ur5")
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def _random_state(model, rng):
    q = rng.uniform(-3.0, 3.0, model.nq)
    v = 2.0 * rng.normal(size=model.nv)
    a = 5.0 * rng.normal(size=model.nv)
    wrenches = rng.normal(size=(model.nv, 6))
    fext = pin.StdVec_Force()
    fext.append(pin.Force.Zero())
    for wrench in wrenches:
        fext.append(pin.Force(wrench))
    return q, v, a, wrenches, fext


@pytest.mark.parametrize("name", ROBOTS)
def test_inverse_dynamics_mass_matrix_and_forward_dynamics_equal_pinocchio(name, rng):
    model = load_robot(name).model
    data = model.createData()
    chain = ChainModel.from_pinocchio(model)
    for _ in range(30):
        q, v, a, wrenches, fext = _random_state(model, rng)
        tau = pin.rnea(model, data, q, v, a, fext)
        assert chain_rnea(chain, q, v, a, wrenches) == pytest.approx(tau, rel=1e-10, abs=1e-10)
        mass = pin.crba(model, data, q)
        mass = np.triu(mass) + np.triu(mass, 1).T
        assert chain_crba(chain, q) == pytest.approx(mass, rel=1e-10, abs=1e-10)
        ddq = pin.aba(model, data, q, v, 0.3 * tau, fext)
        assert chain_aba(chain, q, v, 0.3 * tau, wrenches) == pytest.approx(
            ddq, rel=1e-10, abs=1e-10
        )


def test_joints_other_than_one_dof_revolute_or_prismatic_are_refused():
    model = pin.Model()
    model.addJoint(0, pin.JointModelSpherical(), pin.SE3.Identity(), "ball")
    with pytest.raises(ModelError, match="one-DoF"):
        ChainModel.from_pinocchio(model)
    with pytest.raises(ModelError, match="one-DoF"):
        FrameKinematics(model, 0)


def _pinocchio_frame(model, data, frame, q, v, a):
    pin.forwardKinematics(model, data, q, v, a)
    placement = pin.updateFramePlacement(model, data, frame)
    return np.concatenate(
        [
            placement.rotation.ravel(),
            placement.translation,
            pin.getFrameVelocity(model, data, frame, _LWA).vector,
            pin.getFrameClassicalAcceleration(model, data, frame, _LWA).vector,
            pin.computeFrameJacobian(model, data, q, frame, _LWA).ravel(),
        ]
    )


@pytest.mark.parametrize("name", ROBOTS)
def test_every_frames_placement_motion_and_jacobian_equal_pinocchios(name, rng):
    model = load_robot(name).model
    data = model.createData()
    for frame in range(len(model.frames)):  # the base's frames, links, joints, the tools
        kinematics = FrameKinematics(model, frame)
        for _ in range(4):
            q, v, a, _, _ = _random_state(model, rng)
            expected = _pinocchio_frame(model, data, frame, q, v, a)
            assert kinematics.compute(q, v, a, True) == pytest.approx(expected, abs=1e-10)
            # without the Jacobian, the rest is the same
            without = kinematics.compute(q, v, a, False)[: FrameKinematics.JACOBIAN]
            assert without == pytest.approx(expected[: FrameKinematics.JACOBIAN], abs=1e-10)


def test_the_controllers_task_maps_and_tip_motion_are_pinocchios(smart, rng):
    model, data = smart.model, smart.model.createData()
    planar, spatial = smart.planar_task_map("tip"), SpatialTaskMap(smart, "tip")
    tip, sensor = smart.frame_id("tip"), smart.frame_id("sensor")
    motion = TipMotionMap(smart, "sensor")
    for _ in range(20):
        q, v, a, _, _ = _random_state(model, rng)
        frame = _pinocchio_frame(model, data, tip, q, v, np.zeros(3))
        rotation, translation = frame[:9].reshape(3, 3), frame[9:12]
        velocity, bias, jacobian = frame[12:18], frame[18:24], frame[24:].reshape(6, 3)
        task = planar.values(q, v)
        assert task.pose[:2] == pytest.approx(translation[[0, 2]], abs=1e-12)
        assert task.velocity == pytest.approx(velocity[[0, 2, 4]], abs=1e-10)
        assert task.jdot_qdot == pytest.approx(bias[[0, 2, 4]], abs=1e-10)
        assert np.array(task.jacobian) == pytest.approx(jacobian[[0, 2, 4]], abs=1e-12)
        values = spatial.values(q, v)
        assert values.position == pytest.approx(translation, abs=1e-12)
        assert values.rotation == pytest.approx(rotation, abs=1e-12)
        assert values.velocity == pytest.approx(velocity, abs=1e-10)
        assert values.bias == pytest.approx(bias, abs=1e-10)
        assert values.jacobian == pytest.approx(jacobian, abs=1e-12)
        frame = _pinocchio_frame(model, data, sensor, q, v, a)
        rotation = frame[:9].reshape(3, 3)
        (a_x, a_y), phi, phid, phidd = motion.values(q, v, a)
        assert [a_x, a_y] == pytest.approx((rotation.T @ frame[18:21])[:2], abs=1e-10)
        assert (phi, phid, phidd) == pytest.approx((q.sum(), frame[16], frame[22]), abs=1e-10)
