"""The viewer in space: a Panda's ball tip pressed on a tilted floor among 3-D solids.

References: the obstacles' own parameters (a plane's point and normal, a sphere's centre
and radius, a cylinder's centre, axis, radius and length), Pinocchio's geometry
placements, and the logged contact force.
"""

import base64
import json
import math
import re
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest
from scipy.spatial.transform import Rotation

from interact.errors import ConfigurationError
from interact.log import Log
from interact.loop import run
from interact.robot import Robot, load_robot
from interact.sim.arm import FAST_PHYSICS_DT, Simulator
from interact.sim.obstacles import Environment
from interact.sim.obstacles3d import Box, Cylinder, Plane, SpatialEnvironment, Sphere
from interact.types import Command

viz = pytest.importorskip("interact.viz")
umsgpack = pytest.importorskip("umsgpack")

Q_PANDA = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
TCP, FLANGE = "panda_hand_tcp", "panda_link8"
PUSH = np.array([0.0, 0.0, -15.0])  # N, world: what the controller pushes the tip with
DURATION = 0.4  # s
FPS = 30.0
NAMES = ["0_plane", "1_sphere", "2_cylinder", "3_cylinder", "4_box"]


@pytest.fixture(scope="module")
def panda() -> Robot:
    return load_robot("panda")


_C, _S = math.cos(0.6), math.sin(0.6)
ROOF = np.array([[_C, 0.0, _S], [0.0, 1.0, 0.0], [-_S, 0.0, _C]])  # 0.6 rad about y


@pytest.fixture(scope="module")
def scene(panda: Robot) -> SpatialEnvironment:
    tip = panda.frame_position(Q_PANDA, TCP)
    return SpatialEnvironment(
        [
            Plane(tip - [0.0, 0.0, 0.0105], [0.05, -0.03, 1.0]),  # 0.5 mm below the ball
            Sphere([0.6, 0.5, 0.3], 0.1),
            Cylinder([0.4, -0.5, 0.25], [1.0, 1.0, 0.5], 0.05, 0.3),
            Cylinder([-0.6, 0.0, 0.3], [0.0, 0.0, 1.0], 0.04),  # infinite
            Box([0.3, 0.6, 0.1], [0.05, 0.02, 0.03], ROOF),
        ]
    )


class _Press:
    """Gravity compensation, ``J^T PUSH`` at the tip, joint damping; its estimate ``-PUSH``."""

    def __init__(self, robot: Robot):
        self.robot = robot

    def reset(self, observation) -> None:
        pass

    def step(self, t: float, observation) -> Command:
        q, dq = observation["q"], observation["dq"]
        jacobian = self.robot.frame_jacobian(q, TCP)[:3]
        torque = self.robot.gravity(q) + jacobian.T @ PUSH - 2.0 * dq
        return Command(torque, diagnostics={"contact_force_world": -PUSH})


def _simulator(robot: Robot, environment: SpatialEnvironment) -> Simulator:
    return Simulator(
        robot,
        environment,
        q0=Q_PANDA,
        physics_dt=FAST_PHYSICS_DT,
        contact_frame=TCP,
        sensor_frame=FLANGE,
    )


@pytest.fixture(scope="module")
def spatial_log(panda: Robot, scene: SpatialEnvironment) -> Log:
    return run(_simulator(panda, scene), _Press(panda), DURATION)


@pytest.fixture(scope="module")
def commands(panda: Robot, spatial_log: Log, scene, tmp_path_factory) -> list[dict]:
    path = tmp_path_factory.mktemp("viz_spatial") / "replay.html"
    viz.export_replay_html(panda, spatial_log, path, environment=scene, fps=FPS)
    text = path.read_text(encoding="utf-8")
    block = re.search(
        r'<script type="application/json" id="meshcat-commands">\n(.*?)\n</script>', text, re.S
    )
    assert block is not None
    return [umsgpack.unpackb(base64.b64decode(item)) for item in json.loads(block.group(1))]


def _last_transforms(commands: list[dict]) -> dict[str, np.ndarray]:
    matrices = {}
    for command in commands:
        if command["type"] == "set_transform":
            matrices[command["path"]] = np.array(command["matrix"]).reshape(4, 4).T
    return matrices


def _geometry(commands: list[dict], path: str) -> dict:
    (command,) = [c for c in commands if c["type"] == "set_object" and c["path"] == path]
    (geometry,) = command["object"]["geometries"]
    return geometry


def _clips(commands: list[dict]) -> dict[str, dict]:
    (command,) = [c for c in commands if c["type"] == "set_animation"]
    return {entry["path"]: entry["clip"] for entry in command["animations"]}


def _keys(clip: dict, name: str) -> list:
    (track,) = [t for t in clip["tracks"] if t["name"] == "." + name]
    return [key["value"] for key in track["keys"]]


def _placements(robot: Robot, q: np.ndarray) -> dict[str, pin.SE3]:
    dirs = [str(p) for p in robot.package_dirs] + [str(p.parent) for p in robot.package_dirs]
    geometry = pin.buildGeomFromUrdf(
        robot.model, str(robot.urdf_path), pin.GeometryType.VISUAL, package_dirs=dirs
    )
    data, geometry_data = robot.make_data(), geometry.createData()
    pin.forwardKinematics(robot.model, data, q)
    pin.updateGeometryPlacements(robot.model, data, geometry, geometry_data)
    return {
        f"/meshcat/{robot.name}/visuals/{g.name}": geometry_data.oMg[i]
        for i, g in enumerate(geometry.geometryObjects)
    }


def _assert_rotation(matrix: np.ndarray) -> None:
    rotation = matrix[:3, :3]
    np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=1e-12)
    assert np.linalg.det(rotation) == pytest.approx(1.0, abs=1e-12)


def _assert_obstacles_placed(transforms: dict, commands: list[dict], scene) -> None:
    """Every obstacle's node transform (and its geometry) against its parameters."""
    plane, sphere, finite, infinite, _ = scene.obstacles
    matrix = transforms["/meshcat/obstacles/0_plane"]
    box = _geometry(commands, "/meshcat/obstacles/0_plane")
    assert box["type"] == "BoxGeometry"
    assert box["width"] == box["height"] == viz.PLANE_SIZE
    _assert_rotation(matrix)
    np.testing.assert_allclose(matrix[:3, 2], plane.normal, atol=1e-12)  # box z = normal
    # The top face's corners lie on the plane, its centre at the plane's point.
    half = np.array([box["width"], box["height"], box["depth"]]) / 2.0
    for sx, sy in [(1, 1), (1, -1), (-1, 1), (-1, -1), (0, 0)]:
        corner = matrix @ np.array([sx * half[0], sy * half[1], half[2], 1.0])
        assert plane.normal @ (corner[:3] - plane.point) == pytest.approx(0.0, abs=1e-12)
    top = matrix @ np.array([0.0, 0.0, half[2], 1.0])
    np.testing.assert_allclose(top[:3], plane.point, atol=1e-12)
    matrix = transforms["/meshcat/obstacles/1_sphere"]
    ball = _geometry(commands, "/meshcat/obstacles/1_sphere")
    assert ball["type"] == "SphereGeometry" and ball["radius"] == sphere.radius
    np.testing.assert_allclose(matrix[:3, 3], sphere.center, atol=1e-12)
    for name, cylinder, length in [
        ("2_cylinder", finite, finite.length),
        ("3_cylinder", infinite, viz.INFINITE_CYLINDER_LENGTH),
    ]:
        matrix = transforms[f"/meshcat/obstacles/{name}"]
        shape = _geometry(commands, f"/meshcat/obstacles/{name}")
        assert shape["type"] == "CylinderGeometry"
        assert shape["radiusTop"] == shape["radiusBottom"] == cylinder.radius
        assert shape["height"] == length
        _assert_rotation(matrix)
        np.testing.assert_allclose(matrix[:3, 1], cylinder.axis, atol=1e-12)  # local y = axis
        np.testing.assert_allclose(matrix[:3, 3], cylinder.center, atol=1e-12)
    box_obstacle = scene.obstacles[4]
    matrix = transforms["/meshcat/obstacles/4_box"]
    shape = _geometry(commands, "/meshcat/obstacles/4_box")
    assert shape["type"] == "BoxGeometry"
    sides = [shape["width"], shape["height"], shape["depth"]]
    np.testing.assert_allclose(sides, 2.0 * box_obstacle.half_extents, atol=1e-12)
    np.testing.assert_allclose(matrix[:3, :3], box_obstacle.rotation, atol=1e-12)
    np.testing.assert_allclose(matrix[:3, 3], box_obstacle.center, atol=1e-12)


def _row(log: Log, t: float) -> int:
    return int(np.argmin(np.abs(log.time - t)))


# ------------------------------------------------------------------ the run itself


def test_the_pressed_ball_touches_the_floor_and_logs_3d_contact_signals(spatial_log: Log):
    assert spatial_log["true.contact_force"].shape == (len(spatial_log), 3)
    assert spatial_log["true.contact_point"].shape == (len(spatial_log), 3)
    assert spatial_log["true.in_contact"][-1] == 1.0
    assert np.linalg.norm(spatial_log["true.contact_force"][-1]) > 5.0


# ------------------------------------------------------------------ the HTML replay


def test_a_spatial_replay_sets_every_link_obstacle_and_arrow(commands, panda: Robot):
    paths = {c["path"] for c in commands if c["type"] == "set_object"}
    links = set(_placements(panda, Q_PANDA))
    obstacles = {f"/meshcat/obstacles/{name}" for name in NAMES}
    arrow = {"/meshcat/forces/contact/shaft", "/meshcat/forces/contact/head"}
    assert len(links) >= 8
    assert paths == links | obstacles | arrow


def test_the_solids_are_placed_as_their_parameters_say(commands, scene):
    _assert_obstacles_placed(_last_transforms(commands), commands, scene)


def test_the_robot_keyframes_are_pinocchio_placements_of_the_logged_configuration(
    commands, panda: Robot, spatial_log: Log
):
    clips = _clips(commands)
    for frame in (0, 6, 11):
        expected = _placements(panda, spatial_log["true.q"][_row(spatial_log, frame / FPS)])
        for path, placement in expected.items():
            np.testing.assert_allclose(
                _keys(clips[path], "position")[frame], placement.translation, atol=1e-12
            )
            rotation = Rotation.from_quat(_keys(clips[path], "quaternion")[frame]).as_matrix()
            np.testing.assert_allclose(rotation, placement.rotation, atol=1e-12)


def test_the_arrow_keyframes_follow_the_logged_3d_contact_force(commands, spatial_log: Log):
    arrow = _clips(commands)["/meshcat/forces/contact"]
    positions, quaternions = _keys(arrow, "position"), _keys(arrow, "quaternion")
    scales = _keys(arrow, "scale")
    touching = 0
    for frame, position in enumerate(positions):
        row = _row(spatial_log, frame / FPS)
        force = spatial_log["true.contact_force"][row]
        np.testing.assert_allclose(position, spatial_log["true.contact_point"][row], atol=1e-12)
        magnitude = np.linalg.norm(force)
        if magnitude == 0.0:
            assert max(scales[frame]) < 1e-5
            continue
        touching += 1
        axis = Rotation.from_quat(quaternions[frame]).apply([0.0, 1.0, 0.0])
        np.testing.assert_allclose(axis, force / magnitude, atol=1e-9)
        assert abs(force[1]) > 1e-3  # out of the x-z plane: the floor is tilted
        assert scales[frame][1] == pytest.approx(magnitude * viz.DEFAULT_FORCE_SCALE)
    assert touching >= 10


# ------------------------------------------------------------------ the live view


@pytest.fixture(scope="module")
def meshcat_server():
    """A meshcat server on localhost for the module (skip when it cannot start)."""
    from meshcat.servers.zmqserver import start_zmq_server_as_subprocess

    try:
        process, zmq_url, web_url = start_zmq_server_as_subprocess()
    except (OSError, RuntimeError) as error:
        pytest.skip(f"the meshcat server cannot start: {error}")
    yield zmq_url
    process.kill()
    process.wait()


def _static_commands(visualizer) -> list[dict]:
    page = visualizer.static_html()
    found = re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", page)
    return [umsgpack.unpackb(base64.b64decode(item)) for item in found]


def test_a_live_view_of_a_spatial_run_draws_the_solids_and_both_3d_arrows(
    panda: Robot, scene, meshcat_server: str
):
    sim = _simulator(panda, scene)
    with viz.LiveView.for_plant(sim, zmq_url=meshcat_server, max_cost=None) as view:
        log = run(sim, _Press(panda), 0.1, viewer=view)
        held = _static_commands(view.visualizer)
    transforms = _last_transforms(held)
    _assert_obstacles_placed(transforms, held, scene)
    for path, placement in _placements(panda, log["true.q"][-1]).items():
        np.testing.assert_allclose(transforms[path], placement.homogeneous, atol=1e-9)
    point, force = log["true.contact_point"][-1], log["true.contact_force"][-1]
    true, measured = transforms["/meshcat/forces/contact"], transforms["/meshcat/forces/measured"]
    assert np.linalg.norm(force) > 0.0
    for matrix, expected in [(true, force), (measured, -PUSH)]:
        np.testing.assert_allclose(matrix[:3, 3], point, atol=1e-12)
        np.testing.assert_allclose(matrix[:3, 1], expected * viz.DEFAULT_FORCE_SCALE, atol=1e-9)


def test_a_live_session_keeps_a_spatial_scene_and_clears_it_for_other_solids(panda: Robot, scene):
    recorder = viz.SceneRecorder()
    session = viz.LiveSession(visualizer=viz.meshcat.Visualizer(window=recorder))
    first = session(_simulator(panda, scene))
    assert session(_simulator(panda, scene)) is first
    moved = SpatialEnvironment([*scene.obstacles[:1], Sphere([0.6, 0.5, 0.35], 0.1)])
    assert session(_simulator(panda, moved)) is not first


# ------------------------------------------------------------------ bad input


class _Box:
    """An obstacle of a type the viewer does not know (no outline, not a 3-D solid)."""


def test_an_obstacle_of_an_unknown_type_is_refused_naming_it_and_the_known_ones(panda):
    recorder = viz.SceneRecorder()
    for environment in (Environment((_Box(),)), SimpleNamespace(obstacles=(_Box(),))):
        with pytest.raises(ConfigurationError, match=r"_Box.*Plane, Sphere, Cylinder and Box"):
            viz.Viewer(panda, environment, visualizer=viz.meshcat.Visualizer(window=recorder))
    assert recorder.commands == []  # refused before drawing anything


def test_contact_signals_of_two_widths_are_refused_naming_both(panda, tmp_path: Path):
    log = Log()
    for k in range(3):
        log.append(
            k * 0.01,
            {
                "true.q": Q_PANDA,
                "true.contact_point": np.zeros(3),
                "true.contact_force": [0.0, 1.0],
            },
        )
    with pytest.raises(ConfigurationError, match=r"true\.contact_point and true\.contact_force"):
        viz.export_replay_html(panda, log, tmp_path / "r.html")


def test_a_force_of_neither_2_nor_3_values_is_refused_by_show_force(panda):
    viewer = viz.Viewer(panda, visualizer=viz.meshcat.Visualizer(window=viz.SceneRecorder()))
    with pytest.raises(ConfigurationError, match="force"):
        viewer.show_force(np.zeros(3), np.zeros(4))
