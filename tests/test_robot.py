"""Robot: the SMART3-S2 model against the identified lumped model, task maps, errors."""

import numpy as np
import pinocchio as pin
import pytest

from interact import ModelError, load_robot
from interact.robot import available_robots

# Calanca, Capisani, Ferrara & Magnani, IEEE TCST 19(5), 2011: the identified model.
G1, G2, G3, G4, G5, G6 = 0.2973, 10.066, 87.9151, 57.0347, 9.2148, 0.3163
L1, L2, L3, LT = 0.65, 0.6576, 0.34, 0.1


def lumped_inertia(q):
    c2, c3, c23 = np.cos(q[1]), np.cos(q[2]), np.cos(q[1] + q[2])
    b11 = G3 + 2 * G5 * L1 * c2 + 2 * G6 * L2 * c3 + 2 * G6 * L1 * c23
    b12 = G2 + G5 * L1 * c2 + 2 * G6 * L2 * c3 + G6 * L1 * c23
    b13 = G1 + G6 * L2 * c3 + G6 * L1 * c23
    b22 = G2 + 2 * G6 * L2 * c3
    b23 = G1 + G6 * L2 * c3
    return np.array([[b11, b12, b13], [b12, b22, b23], [b13, b23, G1]])


def lumped_gravity(q):
    s1, s12, s123 = np.sin(q[0]), np.sin(q[0] + q[1]), np.sin(q.sum())
    g3 = 9.81 * G6 * s123
    g2 = 9.81 * G5 * s12 + g3
    return np.array([G4 * s1 + g2, g2, g3])


def test_mass_matrix_matches_identified_model_within_one_percent(smart, rng):
    for _ in range(100):
        q = smart.random_configuration(rng)
        expected = lumped_inertia(q)
        assert np.max(np.abs(smart.mass_matrix(q) - expected) / np.abs(expected).max()) < 0.01
        assert np.allclose(smart.mass_matrix(q), expected, rtol=0.01, atol=1e-3)


def test_gravity_is_minus_the_identified_terms_within_one_percent(smart, rng):
    # q = 0 points up (eq 1 with the paper's y up): the holding torque is -g_identified.
    for _ in range(100):
        q = smart.random_configuration(rng)
        expected = -lumped_gravity(q)
        assert np.allclose(
            smart.gravity(q), expected, rtol=0.01, atol=0.01 * np.abs(expected).max()
        )


def test_friction_and_limits_come_from_the_urdf(smart):
    assert np.allclose(smart.viscous_friction, [190.4790, 20.9745, 4.6565])
    assert np.allclose(smart.coulomb_friction, [66.3430, 14.7050, 8.2911])
    low, high = smart.position_limits
    assert np.allclose(np.degrees(low), [-85, -170, -130])
    assert np.allclose(np.degrees(high), [155, 0, 130])


def test_task_pose_is_paper_equation_one(smart, rng):
    for _ in range(20):
        q = smart.random_configuration(rng)
        a1, a2, a3 = q[0], q[0] + q[1], q.sum()
        x = L1 * np.sin(a1) + L2 * np.sin(a2) + (L3 + LT) * np.sin(a3)
        y = L1 * np.cos(a1) + L2 * np.cos(a2) + (L3 + LT) * np.cos(a3)
        assert np.allclose(smart.task_pose(q), [x, y, q.sum()], atol=1e-12)
        sensor = smart.task_pose(q, "sensor")
        assert np.allclose(sensor[:2], [x - LT * np.sin(a3), y - LT * np.cos(a3)], atol=1e-12)


def test_task_angle_is_continuous_past_pi(smart):
    q = np.radians([120.0, -60.0, 125.0])
    assert smart.task_pose(q)[2] == pytest.approx(q.sum())


def test_task_jacobian_matches_finite_differences(smart, rng):
    for _ in range(10):
        q = smart.random_configuration(rng)
        eps = 1e-7
        numeric = np.column_stack(
            [
                (smart.task_pose(q + eps * e) - smart.task_pose(q - eps * e)) / (2 * eps)
                for e in np.eye(3)
            ]
        )
        assert np.allclose(smart.task_jacobian(q), numeric, atol=1e-7)


def test_jdot_qdot_matches_finite_differences_of_the_jacobian(smart, rng):
    for _ in range(10):
        q = smart.random_configuration(rng)
        v = rng.normal(size=3)
        eps = 1e-7
        jdot = (smart.task_jacobian(q + eps * v) - smart.task_jacobian(q - eps * v)) / (2 * eps)
        state = smart.task_state(q, v)
        assert np.allclose(state.jdot_qdot, jdot @ v, atol=1e-6)
        assert np.allclose(state.jacobian, smart.task_jacobian(q))
        assert np.allclose(state.velocity, smart.task_jacobian(q) @ v)


def test_coriolis_matrix_makes_bdot_minus_2c_skew(smart, rng):
    q, v = smart.random_configuration(rng), rng.normal(size=3)
    eps = 1e-7
    bdot = (smart.mass_matrix(q + eps * v) - smart.mass_matrix(q - eps * v)) / (2 * eps)
    skew = bdot - 2 * smart.coriolis_matrix(q, v)
    assert np.allclose(skew, -skew.T, atol=1e-6)
    assert np.allclose(
        smart.coriolis_matrix(q, v) @ v + smart.gravity(q), smart.nonlinear_effects(q, v)
    )


def test_six_d_jacobians_for_example_robot_data_arms(rng):
    for name, nq in (("panda", 7), ("ur5", 6)):
        robot = load_robot(name)
        assert robot.nq == nq
        q = pin.randomConfiguration(robot.model)
        frame = robot.frame_names[-1]
        jacobian = robot.frame_jacobian(q, frame)
        assert jacobian.shape == (6, nq)
        v = rng.normal(size=nq)
        assert np.allclose(jacobian @ v, robot.frame_velocity(q, v, frame))


def test_perturbed_model_is_independent_and_within_bounds(smart):
    nominal = smart.perturbed(mass_scale=0.1, com_shift=0.01, friction_scale=0.8, seed=3)
    assert nominal.model is not smart.model
    for true, other in zip(smart.model.inertias[1:], nominal.model.inertias[1:], strict=True):
        assert 0.9 <= other.mass / true.mass <= 1.1
        assert np.all(np.abs(other.lever - true.lever) <= 0.01 + 1e-12)
    assert np.allclose(nominal.coulomb_friction, 0.8 * smart.coulomb_friction)
    again = smart.perturbed(mass_scale=0.1, com_shift=0.01, friction_scale=0.8, seed=3)
    assert np.allclose(again.mass_matrix(np.zeros(3)), nominal.mass_matrix(np.zeros(3)))
    assert not np.allclose(nominal.mass_matrix(np.zeros(3)), smart.mass_matrix(np.zeros(3)))


def test_unknown_name_lists_the_valid_robots():
    with pytest.raises(ModelError, match="unknown robot 'smart4'") as error:
        load_robot("smart4")
    assert "smart3s2" in str(error.value) and "panda" in str(error.value)
    assert set(available_robots()) <= set(error.value.choices)


def test_missing_urdf_file_names_the_path(tmp_path):
    path = tmp_path / "nothing.urdf"
    with pytest.raises(ModelError, match="does not exist") as error:
        load_robot(path)
    assert str(path) in str(error.value)


def test_malformed_xml_is_reported_with_the_path(tmp_path):
    path = tmp_path / "broken.urdf"
    path.write_text("<robot name='x'><link name='a'></robot>")
    with pytest.raises(ModelError, match="not well-formed XML") as error:
        load_robot(path)
    assert str(path) in str(error.value)


def test_non_urdf_xml_is_rejected(tmp_path):
    path = tmp_path / "other.urdf"
    path.write_text("<sdf version='1.6'/>")
    with pytest.raises(ModelError, match="expected <robot>"):
        load_robot(path)


def test_unknown_frame_lists_the_frames(smart):
    with pytest.raises(ModelError, match="no frame 'tipp'") as error:
        smart.task_pose(np.zeros(3), "tipp")
    assert "tip" in error.value.choices and "sensor" in error.value.choices


@pytest.mark.parametrize(
    "bad", [np.zeros(2), np.zeros(4), np.zeros((3, 1)), np.array([0.0, np.nan, 0.0])]
)
def test_wrong_configuration_is_rejected_with_its_shape(smart, bad):
    with pytest.raises(ModelError, match="q "):
        smart.mass_matrix(bad)


def test_locking_an_unknown_joint_lists_the_joints():
    with pytest.raises(ModelError, match="cannot lock") as error:
        load_robot("panda", lock_joints=["elbow"])
    assert "panda_joint1" in error.value.choices


def test_planar_task_map_refuses_a_spatial_robot():
    with pytest.raises(ModelError, match="not a planar x-z arm"):
        load_robot("ur5").task_pose(np.zeros(6), "tool0")


def test_solve_task_pose_inverts_equation_one(smart):
    q0 = np.radians([120.0, -60.0, 120.0])
    target = smart.task_pose(q0) + np.array([0.05, -0.03, 0.1])
    q = smart.solve_task_pose(target, q0)
    assert np.allclose(smart.task_pose(q), target, atol=1e-9)
    with pytest.raises(ModelError, match="no configuration"):
        smart.solve_task_pose([5.0, 0.0, 0.0], q0)


@pytest.mark.parametrize("bad", [[1.0, 2.0], np.zeros((3, 1)), [0.0, np.inf, 0.0], "abc"])
def test_solve_task_pose_rejects_a_pose_that_is_not_three_finite_numbers(smart, bad):
    with pytest.raises(ModelError, match="pose"):
        smart.solve_task_pose(bad, np.radians([120.0, -60.0, 120.0]))


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"mass_scale": np.nan}, "mass_scale"),
        ({"com_shift": np.nan}, "com_shift"),
        ({"com_shift": np.inf}, "com_shift"),
        ({"friction_scale": np.nan}, "friction_scale"),
        ({"friction_scale": np.inf}, "friction_scale"),
    ],
)
def test_perturbed_rejects_non_finite_parameters_by_name(smart, kwargs, name):
    with pytest.raises(ModelError, match=f"{name}=.*finite"):
        smart.perturbed(seed=0, **kwargs)


@pytest.mark.parametrize("bad", ["abc", [0.0, "x", 0.0], {"q": 1.0}, [[0.0], [0.0, 1.0]]])
def test_a_non_numeric_configuration_names_q_and_the_size(smart, bad):
    with pytest.raises(ModelError, match="q=.* needs 3 numbers"):
        smart.mass_matrix(bad)


def test_a_directory_is_not_a_urdf_file(tmp_path):
    with pytest.raises(ModelError, match="is a directory") as error:
        load_robot(tmp_path)
    assert str(tmp_path) in str(error.value)


def test_a_missing_urdf_named_after_a_known_robot_suggests_the_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ModelError, match=r"call load_robot\('smart3s2'\)"):
        load_robot("smart3s2.urdf")


def test_a_locked_joints_frame_hangs_from_its_parent_link():
    """Pinocchio 4.1's reduced model made it its own parent; load_robot gives it back."""
    robot = load_robot("panda")
    model = robot.model
    for finger in ("panda_finger_joint1", "panda_finger_joint2"):
        frame = model.frames[robot.frame_id(finger)]
        assert model.frames[frame.parentFrame].name == "panda_hand"
