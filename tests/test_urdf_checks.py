"""URDFs checked with yourdfpy before Pinocchio builds them; meshes kept in their folders.

References: the rules of a physical body (a PSD inertia whose principal moments obey
the triangle inequality, mass >= 0) and of a joint (two existing links, a non-zero
axis); yourdfpy's own forward kinematics of every shipped and example-robot-data URDF
against Pinocchio's.
"""

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yourdfpy

from interact.errors import ModelError
from interact.robot import available_robots, load_robot
from interact.urdf_checks import check_mesh_paths, check_urdf

SHIPPED = sorted(p.stem for p in (Path(__file__).resolve().parents[1] / "urdf").glob("*.urdf"))


def _urdf(
    inertia: str = 'ixx="1" iyy="1" izz="1"',
    axis: str = "0 1 0",
    child: str = "arm",
    mass: str = "1.0",
    visual: str = "",
) -> str:
    return f"""<?xml version="1.0"?>
<robot name="probe">
  <link name="base"/>
  <link name="arm">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="{mass}"/>
      <inertia {inertia} ixy="0" ixz="0" iyz="0"/>
    </inertial>
    {visual}
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="{child}"/>
    <axis xyz="{axis}"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
</robot>
"""


def _write(folder: Path, text: str, name: str = "probe.urdf") -> Path:
    path = folder / name
    path.write_text(text)
    return path


def test_a_physical_arm_with_a_massless_frame_link_passes(tmp_path):
    check_urdf(_write(tmp_path, _urdf()))
    robot = load_robot(_write(tmp_path, _urdf(), "ok.urdf"))
    assert robot.nv == 1


@pytest.mark.parametrize(
    ("text", "words"),
    [
        (_urdf(mass="-2"), r"link 'arm'.*mass -2.0 kg.*finite and >= 0"),
        (_urdf(inertia='ixx="1" iyy="1" izz="-0.5"'), r"link 'arm'.*positive semi-definite"),
        (
            _urdf(inertia='ixx="1" iyy="1" izz="3"'),
            r"link 'arm'.*triangle inequality \(1 \+ 1 < 3\)",
        ),
        (_urdf(axis="0 0 0"), r"joint 'shoulder'.*axis \[0.0, 0.0, 0.0\].*non-zero axis"),
        (_urdf(child="forearm"), r"joint 'shoulder'.*child link 'forearm' does not exist"),
    ],
    ids=["negative mass", "indefinite inertia", "triangle inequality", "zero axis", "no link"],
)
def test_what_pinocchio_accepts_silently_is_refused_by_name_value_and_rule(tmp_path, text, words):
    path = _write(tmp_path, text)
    with pytest.raises(ModelError, match=words):
        check_urdf(path)
    with pytest.raises(ModelError, match=words):
        load_robot(path)


def test_pinocchio_alone_would_have_built_the_refused_models(tmp_path):
    """The checks are not redundant: urdfdom and Pinocchio take these bodies as they are."""
    for text in (_urdf(inertia='ixx="1" iyy="1" izz="3"'), _urdf(mass="-2")):
        model = pin.buildModelFromUrdf(str(_write(tmp_path, text)))
        assert model.nv == 1


@pytest.mark.parametrize("name", sorted(available_robots()))
def test_every_supported_robot_passes_the_checks(name):
    robot = load_robot(name)
    check_urdf(robot.urdf_path)
    check_mesh_paths(robot.urdf_path, robot.package_dirs)


def _mesh(filename: str) -> str:
    return f'<visual><geometry><mesh filename="{filename}"/></geometry></visual>'


def test_a_mesh_outside_the_urdfs_folder_and_package_roots_is_refused(tmp_path):
    folder = tmp_path / "robot"
    (folder / "meshes").mkdir(parents=True)
    (folder / "meshes" / "arm.stl").write_text("solid arm\nendsolid arm\n")
    secret = tmp_path / "secret.stl"
    secret.write_text("not for a replay")
    allowed = _write(folder, _urdf(visual=_mesh("meshes/arm.stl")), "inside.urdf")
    check_mesh_paths(allowed, [folder])
    for filename in (
        "../secret.stl",
        str(secret),
        f"file://{secret}",
        "package://robot/../secret.stl",
    ):
        path = _write(folder, _urdf(visual=_mesh(filename)), "outside.urdf")
        with pytest.raises(ModelError, match=r"link 'arm'.*outside the URDF's folder"):
            check_mesh_paths(path, [folder])  # package://robot is found in its parent
    # A link to a file elsewhere is resolved first: it is outside too.
    (folder / "meshes" / "link.stl").symlink_to(secret)
    path = _write(folder, _urdf(visual=_mesh("meshes/link.stl")), "linked.urdf")
    with pytest.raises(ModelError, match="secret.stl"):
        check_mesh_paths(path, [folder])


def test_the_viewer_refuses_a_robot_whose_mesh_leaves_its_folder(tmp_path):
    from interact import viz

    folder = tmp_path / "robot"
    folder.mkdir()
    (tmp_path / "secret.stl").write_text("solid s\nendsolid s\n")
    robot = load_robot(_write(folder, _urdf(visual=_mesh("../secret.stl"))))
    with pytest.raises(ModelError, match="outside the URDF's folder"):
        viz.Viewer(robot, visualizer=viz.meshcat.Visualizer(window=viz.SceneRecorder()))


@pytest.mark.parametrize("name", [*SHIPPED, "panda", "ur5"])
def test_pinocchio_and_yourdfpy_agree_on_every_links_placement(name, rng):
    robot = load_robot(name, lock_joints=[])
    model, data = robot.model, robot.make_data()
    reference = yourdfpy.URDF.load(
        str(robot.urdf_path),
        load_meshes=False,
        build_collision_scene_graph=False,
        load_collision_meshes=False,
    )
    base = reference.base_link
    links = [link.name for link in reference.robot.links]
    mimics = [j for j in reference.robot.joints if j.mimic is not None]
    for _ in range(5):
        q = pin.randomConfiguration(model, *_finite_limits(model))
        for joint in mimics:  # Pinocchio leaves a mimic joint free: give it its value
            leader = q[model.idx_qs[model.getJointId(joint.mimic.joint)]]
            q[model.idx_qs[model.getJointId(joint.name)]] = (
                joint.mimic.multiplier * leader + joint.mimic.offset
            )
        reference.update_cfg(
            {
                model.names[j]: q[model.idx_qs[j]]
                for j in range(1, model.njoints)
                if model.names[j] in reference.actuated_joint_names
            }
        )
        pin.framesForwardKinematics(model, data, q)
        for link in links:
            expected = reference.get_transform(frame_to=link, frame_from=base)
            placement = data.oMf[model.getFrameId(link, pin.BODY)]
            np.testing.assert_allclose(placement.homogeneous, expected, atol=1e-9, err_msg=link)


def _finite_limits(model):
    lower, upper = model.lowerPositionLimit.copy(), model.upperPositionLimit.copy()
    free = ~np.isfinite(lower) | ~np.isfinite(upper) | (upper <= lower)
    lower[free], upper[free] = -np.pi, np.pi
    return lower, upper
