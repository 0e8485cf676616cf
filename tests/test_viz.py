import base64
import importlib
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pinocchio as pin
import pytest
from scipy.spatial.transform import Rotation

from interact.errors import ConfigurationError, InteractError, ModelError, SignalError
from interact.experiment import Replay, Result, write_result
from interact.log import Log
from interact.loop import run
from interact.robot import Robot, load_robot
from interact.sim.gripper_plant import GripperPlant, otoole_gripper, table2_friction
from interact.sim.mounted import MountedPlant
from interact.sim.obstacles import Disk, Environment, HalfPlane, Polygon
from interact.types import Command

viz = pytest.importorskip("interact.viz")
umsgpack = pytest.importorskip("umsgpack")

DT = 1.0 / 300.0  # log sample period (s): 10 samples per frame at 30 fps
ROWS = 600  # 0 ... 1.99667 s
FPS = 30.0
CONTACT_START = 1.0  # s


def _q(t: float) -> np.ndarray:
    return np.array([0.6 + 0.3 * np.sin(t), -1.2 + 0.2 * np.cos(2.0 * t), 0.5 * np.sin(0.5 * t)])


def _force(t: float) -> np.ndarray:
    return np.array([5.0 * np.sin(t), 20.0 + 3.0 * t]) if t >= CONTACT_START else np.zeros(2)


@pytest.fixture(scope="module")
def contact_log(smart: Robot) -> Log:
    log = Log({"experiment": "synthetic"})
    for k in range(ROWS):
        t = k * DT
        q = _q(t)
        tip = smart.task_pose(q)[:2]
        log.append(
            t,
            {
                "true.q": q,
                "true.contact_point": tip - np.array([0.0, 0.015]),
                "true.contact_force": _force(t),
                "true.in_contact": float(t >= CONTACT_START),
            },
        )
    return log


@pytest.fixture(scope="module")
def environment() -> Environment:
    return Environment(
        obstacles=(
            HalfPlane(point=[0.0, 0.3], normal=[0.0, 1.0]),
            Disk(center=[1.2, 0.9], radius=0.15),
            Polygon.from_profile(lambda x: 0.5 + 0.05 * np.sin(8.0 * x), (0.3, 1.0), samples=50),
        )
    )


@pytest.fixture(scope="module")
def replay_file(smart: Robot, contact_log: Log, environment: Environment, tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("viz") / "replay.html"
    return viz.export_replay_html(smart, contact_log, path, environment=environment, fps=FPS)


def _decoded_commands(path: Path) -> list[dict]:
    text = path.read_text(encoding="utf-8")
    block = re.search(
        r'<script type="application/json" id="meshcat-commands">\n(.*?)\n</script>', text, re.S
    )
    assert block is not None
    return [umsgpack.unpackb(base64.b64decode(item)) for item in json.loads(block.group(1))]


def _visual_model(robot: Robot) -> pin.GeometryModel:
    return pin.buildGeomFromUrdf(
        robot.model,
        str(robot.urdf_path),
        pin.GeometryType.VISUAL,
        package_dirs=[str(p) for p in robot.package_dirs],
    )


def _placements(robot: Robot, q: np.ndarray) -> dict[str, pin.SE3]:
    """Independent geometry placements: Pinocchio's updateGeometryPlacements at q."""
    geometry = _visual_model(robot)
    data, geometry_data = robot.make_data(), geometry.createData()
    pin.forwardKinematics(robot.model, data, q)
    pin.updateGeometryPlacements(robot.model, data, geometry, geometry_data)
    return {
        f"/meshcat/{robot.name}/visuals/{g.name}": geometry_data.oMg[i]
        for i, g in enumerate(geometry.geometryObjects)
    }


def _animation(commands: list[dict]) -> dict[str, dict]:
    (command,) = [c for c in commands if c["type"] == "set_animation"]
    return {entry["path"]: entry["clip"] for entry in command["animations"]}


def _track(clip: dict, name: str) -> dict:
    (track,) = [t for t in clip["tracks"] if t["name"] == "." + name]
    return track


def _last_transforms(commands: list[dict]) -> dict[str, np.ndarray]:
    matrices = {}
    for command in commands:
        if command["type"] == "set_transform":
            matrices[command["path"]] = np.array(command["matrix"]).reshape(4, 4).T
    return matrices


# ------------------------------------------------------------------ the HTML file


def test_export_inlines_the_viewer_javascript_and_links_nothing(replay_file: Path):
    text = replay_file.read_text(encoding="utf-8")
    viewer_js = (Path(viz.meshcat.__file__).parent / "viewer/dist/main.min.js").read_text()
    assert viewer_js in text
    assert not re.search(r"<script[^>]*\bsrc\s*=", text)
    assert not re.search(r"<link[^>]*\bhref\s*=", text)
    assert "viewer.connect(" not in text
    assert "viewer.handle_command_bytearray(" in text


def test_export_sets_an_object_for_every_link_geometry_obstacle_and_the_arrow(
    replay_file: Path, smart: Robot, environment: Environment
):
    commands = _decoded_commands(replay_file)
    paths = {c["path"] for c in commands if c["type"] == "set_object"}
    links = {f"/meshcat/smart3s2/visuals/{g.name}" for g in _visual_model(smart).geometryObjects}
    obstacles = {"/meshcat/obstacles/0_halfplane", "/meshcat/obstacles/1_disk"}
    obstacles.add("/meshcat/obstacles/2_polygon")
    arrow = {"/meshcat/forces/contact/shaft", "/meshcat/forces/contact/head"}
    assert len(links) == 10
    assert paths == links | obstacles | arrow


def test_obstacle_prisms_are_the_outlines_in_the_world_xz_plane(
    replay_file: Path, environment: Environment
):
    commands = _decoded_commands(replay_file)
    transforms = _last_transforms(commands)
    for index, name in enumerate(["0_halfplane", "1_disk", "2_polygon"]):
        path = f"/meshcat/obstacles/{name}"
        (command,) = [c for c in commands if c["type"] == "set_object" and c["path"] == path]
        (geometry,) = command["object"]["geometries"]
        (shape,) = command["object"]["shapes"]
        assert geometry["type"] == "ExtrudeGeometry"
        assert geometry["shapes"] == [shape["uuid"]]
        assert geometry["options"]["bevelEnabled"] is False
        depth = geometry["options"]["depth"]
        starts = np.array([curve["v1"] for curve in shape["curves"]])
        outline = environment.obstacles[index].outline()
        np.testing.assert_allclose(starts, outline[:-1], atol=1e-12)
        # Shape coordinates (u, v, w) land at world (x, z) = (u, v), centred across y.
        matrix = transforms[path]
        for w in (0.0, depth):
            corners = np.column_stack([starts, np.full(len(starts), w), np.ones(len(starts))])
            world = corners @ matrix.T
            np.testing.assert_allclose(world[:, [0, 2]], starts, atol=1e-12)
            np.testing.assert_allclose(world[:, 1], depth / 2.0 - w, atol=1e-12)


def test_animation_clip_spans_the_log_duration_at_the_frame_rate(
    replay_file: Path, contact_log: Log
):
    clips = _animation(_decoded_commands(replay_file))
    duration = contact_log.time[-1] - contact_log.time[0]
    # Frames every 1/30 s from 0 to 59/30 s, plus one at the log's last sample.
    expected_frames = 61
    assert len(clips) == 10 + 1  # each link geometry and the force arrow
    for clip in clips.values():
        assert clip["fps"] == FPS
        for track in clip["tracks"]:
            times = np.array([key["time"] for key in track["keys"]])
            assert len(times) == expected_frames
            assert times[0] == 0.0
            assert np.all(np.diff(times) > 0.0) and np.all(np.diff(times) <= 1.0 + 1e-9)
            assert times[-1] / clip["fps"] == pytest.approx(duration, abs=1e-12)


def test_link_keyframes_equal_pinocchio_geometry_placements(
    replay_file: Path, smart: Robot, contact_log: Log
):
    clips = _animation(_decoded_commands(replay_file))
    for frame, row in [(0, 0), (7, 70), (33, 330), (59, 590), (60, ROWS - 1)]:
        expected = _placements(smart, contact_log["true.q"][row])
        for path, placement in expected.items():
            position = _track(clips[path], "position")["keys"][frame]["value"]
            quaternion = _track(clips[path], "quaternion")["keys"][frame]["value"]
            np.testing.assert_allclose(position, placement.translation, atol=1e-12)
            rotation = Rotation.from_quat(quaternion).as_matrix()  # [x, y, z, w]
            np.testing.assert_allclose(rotation, placement.rotation, atol=1e-12)


def test_static_scene_starts_at_the_first_logged_configuration(
    replay_file: Path, smart: Robot, contact_log: Log
):
    transforms = _last_transforms(_decoded_commands(replay_file))
    for path, placement in _placements(smart, contact_log["true.q"][0]).items():
        np.testing.assert_allclose(transforms[path], placement.homogeneous, atol=1e-12)


def test_force_arrow_keyframes_follow_the_contact_force(replay_file: Path, contact_log: Log):
    arrow = _animation(_decoded_commands(replay_file))["/meshcat/forces/contact"]
    positions = _track(arrow, "position")["keys"]
    quaternions = _track(arrow, "quaternion")["keys"]
    scales = _track(arrow, "scale")["keys"]
    for frame, row in [(10, 100), (45, 450), (59, 590)]:
        force = contact_log["true.contact_force"][row]
        point = contact_log["true.contact_point"][row]
        np.testing.assert_allclose(positions[frame]["value"], [point[0], 0.0, point[1]])
        if np.linalg.norm(force) == 0.0:
            assert max(scales[frame]["value"]) < 1e-5
            continue
        length = scales[frame]["value"][1]
        assert length == pytest.approx(np.linalg.norm(force) * viz.DEFAULT_FORCE_SCALE)
        axis = Rotation.from_quat(quaternions[frame]["value"]).apply([0.0, 1.0, 0.0])
        np.testing.assert_allclose(
            axis, [force[0], 0.0, force[1]] / np.linalg.norm(force), atol=1e-12
        )


def test_exporting_twice_gives_identical_bytes(
    smart: Robot, contact_log: Log, environment: Environment, tmp_path: Path
):
    first = viz.export_replay_html(smart, contact_log, tmp_path / "a.html", environment)
    second = viz.export_replay_html(smart, contact_log, tmp_path / "b.html", environment)
    assert first.read_bytes() == second.read_bytes()


def test_export_without_force_signals_draws_no_arrow_animation(
    smart: Robot, contact_log: Log, tmp_path: Path
):
    path = viz.export_replay_html(smart, contact_log, tmp_path / "r.html", force_signals=None)
    assert "/meshcat/forces/contact" not in _animation(_decoded_commands(path))


# ------------------------------------------------------------------ bad input


def _log(q_rows: np.ndarray) -> Log:
    log = Log()
    for k, q in enumerate(q_rows):
        log.append(k * 0.01, {"true.q": q})
    return log


def test_export_of_a_log_without_the_q_signal_names_it(smart: Robot, tmp_path: Path):
    log = Log()
    log.append(0.0, {"obs.q": np.zeros(3)})
    with pytest.raises(SignalError, match="'true.q'"):
        viz.export_replay_html(smart, log, tmp_path / "r.html", force_signals=None)
    with pytest.raises(SignalError, match="'plant.q'"):
        viz.export_replay_html(smart, log, tmp_path / "r.html", q_signal="plant.q")
    assert not (tmp_path / "r.html").exists()


def test_export_of_a_q_of_the_wrong_width_names_the_signal(smart: Robot, tmp_path: Path):
    with pytest.raises(ConfigurationError, match=r"true\.q.*\(N, 3\)"):
        viz.export_replay_html(smart, _log(np.zeros((5, 2))), tmp_path / "r.html")


def test_export_of_a_log_without_the_force_signals_names_them(smart: Robot, tmp_path: Path):
    with pytest.raises(SignalError, match="'true.contact_point'"):
        viz.export_replay_html(smart, _log(np.zeros((5, 3))), tmp_path / "r.html")


def test_export_of_a_nan_configuration_says_when(smart: Robot, tmp_path: Path):
    rows = np.zeros((5, 3))
    rows[3, 1] = np.nan
    with pytest.raises(ConfigurationError, match=r"true\.q.*t=0\.03"):
        viz.export_replay_html(smart, _log(rows), tmp_path / "r.html", force_signals=None)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"fps": 0.0}, "fps"),
        ({"force_scale": -1.0}, "force_scale"),
        ({"force_signals": ("a",)}, "force_signals"),
    ],
)
def test_export_rejects_bad_parameters_by_name(smart: Robot, tmp_path: Path, kwargs, name):
    log = _log(np.zeros((5, 3)))
    with pytest.raises(ConfigurationError, match=name):
        viz.export_replay_html(smart, log, tmp_path / "r.html", **{"force_signals": None, **kwargs})


def test_export_of_an_empty_log_is_refused(smart: Robot, tmp_path: Path):
    with pytest.raises(ConfigurationError, match="log"):
        viz.export_replay_html(smart, Log(), tmp_path / "r.html")


def test_a_missing_meshcat_raises_an_error_naming_what_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "meshcat", None)
    monkeypatch.delitem(sys.modules, "interact.viz")
    with pytest.raises(InteractError, match=r"pip install 'meshcat") as caught:
        importlib.import_module("interact.viz")
    assert isinstance(caught.value, ImportError)


# ------------------------------------------------------------------ the viewer, recorded


@pytest.fixture()
def recorded(smart: Robot, environment: Environment):
    recorder = viz.SceneRecorder()
    viewer = viz.Viewer(smart, environment, visualizer=viz.meshcat.Visualizer(window=recorder))
    return viewer, recorder


def test_viewer_display_places_every_geometry_where_pinocchio_does(recorded, smart: Robot):
    viewer, recorder = recorded
    q = _q(0.4)
    viewer.display(q)
    transforms = _last_transforms(recorder.commands)
    for path, placement in _placements(smart, q).items():
        np.testing.assert_allclose(transforms[path], placement.homogeneous, atol=1e-12)


def test_viewer_display_rejects_a_configuration_of_the_wrong_size(recorded):
    viewer, _ = recorded
    with pytest.raises(ModelError, match="shape"):
        viewer.display(np.zeros(4))


def test_show_force_scales_the_arrow_and_hides_it_without_force(recorded):
    viewer, recorder = recorded
    viewer.show_force([0.5, 0.2], [0.0, -10.0])
    matrix = _last_transforms(recorder.commands)["/meshcat/forces/contact"]
    np.testing.assert_allclose(matrix[:3, 3], [0.5, 0.0, 0.2], atol=1e-12)
    # The arrow's local +y, stretched by |F| * scale, points along the force.
    np.testing.assert_allclose(
        matrix[:3, 1], [0.0, 0.0, -10.0 * viz.DEFAULT_FORCE_SCALE], atol=1e-12
    )
    viewer.show_force([0.5, 0.2], [np.nan, np.nan])
    matrix = _last_transforms(recorder.commands)["/meshcat/forces/contact"]
    assert np.abs(matrix[:3, :3]).max() < 1e-5


def test_replay_ends_on_the_last_logged_configuration(recorded, smart: Robot, contact_log: Log):
    viewer, recorder = recorded
    viewer.replay(contact_log, speed=1e6)
    transforms = _last_transforms(recorder.commands)
    for path, placement in _placements(smart, contact_log["true.q"][-1]).items():
        np.testing.assert_allclose(transforms[path], placement.homogeneous, atol=1e-12)
    with pytest.raises(ConfigurationError, match="speed"):
        viewer.replay(contact_log, speed=0.0)


def test_panda_meshes_resolve_from_the_robot_package_dirs():
    try:
        panda = load_robot("panda")
    except ModelError:
        pytest.skip("example-robot-data is not installed")
    recorder = viz.SceneRecorder()
    viz.Viewer(panda, visualizer=viz.meshcat.Visualizer(window=recorder))
    meshes = [
        c["path"]
        for c in recorder.commands
        if c["type"] == "set_object" and c["object"]["object"]["type"] == "_meshfile_object"
    ]
    assert "/meshcat/panda/visuals/panda_link7_0" in meshes
    assert len(meshes) >= 8


# ------------------------------------------------------------------ in a browser


CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
# Headless, offline: every host name resolves to nothing.
HEADLESS = [
    str(CHROMIUM),
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--enable-unsafe-swiftshader",
    "--host-resolver-rules=MAP * ~NOTFOUND",
]


def run_chromium(*arguments: str) -> subprocess.CompletedProcess:
    """Run headless chromium on ``arguments``; once more if it hangs.

    Headless chromium now and then never returns from a page on a loaded machine (seen
    once in a full parallel suite: a screenshot that takes 3 s alone was still pending
    after 180 s). A second try in a fresh process is what a person would do.
    """
    command = [*HEADLESS, *arguments]
    try:
        return subprocess.run(command, capture_output=True, text=True, timeout=120, check=True)
    except subprocess.TimeoutExpired:
        return subprocess.run(command, capture_output=True, text=True, timeout=180, check=True)


@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed")
def test_the_replay_runs_in_headless_chromium_without_network(replay_file: Path):
    dom = run_chromium("--virtual-time-budget=2000", "--dump-dom", replay_file.as_uri()).stdout
    # meshcat's control panel lists the scene tree once the commands have run.
    titles = set(re.findall(r'<li class="title">([^<]*)</li>', dom))
    assert {"smart3s2", "link3_0", "obstacles", "2_polygon", "forces", "Animations"} <= titles
    assert 'property-name">play<' in dom


@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed")
def test_the_replay_draws_the_scene_in_headless_chromium(replay_file: Path, tmp_path: Path):
    """A screenshot of the page shows a drawn scene, and the page references no network."""
    text = replay_file.read_text(encoding="utf-8")
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", text), "a remote resource"
    shot = tmp_path / "replay.png"
    run_chromium(
        "--virtual-time-budget=3000",
        "--window-size=800,600",
        f"--screenshot={shot}",
        replay_file.as_uri(),
    )
    pixels = plt.imread(shot)[..., :3]
    assert pixels.shape[:2] == (600, 800)
    # meshcat's background is a smooth vertical gradient: the scene is what differs
    # from the row's own median colour.
    drawn = np.abs(pixels - np.median(pixels, axis=1, keepdims=True)).max(axis=2) > 0.1
    scene = drawn[:, :560]  # left of the control panel
    assert scene.mean() > 0.01, "nothing drawn"


def test_an_outline_with_too_few_vertices_is_refused():
    with pytest.raises(ConfigurationError, match="outline"):
        viz.ExtrudedOutline(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]]), depth=0.1)


# ------------------------------------------------------------------ a rig on the arm


MOUNTED_DURATION = 0.3  # s: 300 samples at the 1 ms control period, 10 frames at 30 fps
ARM_FORCE_SIGNALS = ("true.arm.contact_point", "true.arm.contact_force")
RIG_NODE = "/meshcat/otoole_gripper_0/visuals"


class _Limp:
    """No torque on the arm or the gripper motor: the arm sags under gravity."""

    def reset(self, observation) -> None:
        pass

    def step(self, t: float, observation) -> Command:
        return Command(np.zeros(4))


@pytest.fixture(scope="module")
def mounted() -> tuple[MountedPlant, Log]:
    plant = MountedPlant(
        load_robot("smart3s2"),
        GripperPlant(otoole_gripper(), table2_friction()),
        q0=np.radians([120.0, -60.0, 120.0]),
    )
    return plant, run(plant, _Limp(), MOUNTED_DURATION)


@pytest.fixture(scope="module")
def mounted_commands(mounted, tmp_path_factory) -> list[dict]:
    plant, log = mounted
    path = viz.export_replay_html(
        plant.robot,
        log,
        tmp_path_factory.mktemp("mounted") / "replay.html",
        fps=FPS,
        q_signal="true.arm.q",
        force_signals=ARM_FORCE_SIGNALS,
        attachments=[viz.Attachment.mounted(plant.end_effector.robot)],
    )
    return _decoded_commands(path)


def _rig_placements(rig: Robot, log: Log, row: int) -> dict[str, pin.SE3]:
    """Independent world placements of the rig's visuals: logged base * Pinocchio's oMg."""
    geometry = _visual_model(rig)
    data, geometry_data = rig.make_data(), geometry.createData()
    pin.forwardKinematics(rig.model, data, log["true.gripper.q"][row])
    pin.updateGeometryPlacements(rig.model, data, geometry, geometry_data)
    base = pin.SE3(log["true.mount.rotation"][row], log["true.mount.position"][row])
    return {
        f"{RIG_NODE}/{g.name}": base * geometry_data.oMg[i]
        for i, g in enumerate(geometry.geometryObjects)
    }


def test_the_mounted_log_stores_the_base_rotation_as_3x3_rows(mounted):
    _, log = mounted
    assert log["true.mount.rotation"].shape == (len(log), 3, 3)


def test_a_mounted_replay_sets_and_animates_every_rig_geometry(mounted, mounted_commands):
    plant, _ = mounted
    rig_paths = {
        f"{RIG_NODE}/{g.name}" for g in _visual_model(plant.end_effector.robot).geometryObjects
    }
    arm_paths = set(_placements(plant.robot, plant.robot.neutral()))
    assert rig_paths == {f"{RIG_NODE}/{name}" for name in ("palm_0", "finger_0", "object_0")}
    objects = {c["path"] for c in mounted_commands if c["type"] == "set_object"}
    clips = _animation(mounted_commands)
    assert rig_paths | arm_paths <= objects
    assert set(clips) == rig_paths | arm_paths | {"/meshcat/forces/contact"}
    frames = {len(_track(clip, "position")["keys"]) for clip in clips.values()}
    assert frames == {10}


def test_rig_keyframes_are_the_logged_base_placement_times_the_rig_placements(
    mounted, mounted_commands
):
    plant, log = mounted
    clips = _animation(mounted_commands)
    later_frame = False
    for frame in (0, 4, 9):
        key_time = _track(clips[f"{RIG_NODE}/palm_0"], "position")["keys"][frame]["time"]
        row = int(np.argmin(np.abs(log.time - (log.time[0] + key_time / FPS))))
        for path, placement in _rig_placements(plant.end_effector.robot, log, row).items():
            position = _track(clips[path], "position")["keys"][frame]["value"]
            quaternion = _track(clips[path], "quaternion")["keys"][frame]["value"]
            np.testing.assert_allclose(position, placement.translation, atol=1e-9)
            rotation = Rotation.from_quat(quaternion).as_matrix()  # [x, y, z, w]
            np.testing.assert_allclose(rotation, placement.rotation, atol=1e-9)
        # The arm's links follow true.arm.q in the same frames.
        for path, placement in _placements(plant.robot, log["true.arm.q"][row]).items():
            position = _track(clips[path], "position")["keys"][frame]["value"]
            np.testing.assert_allclose(position, placement.translation, atol=1e-9)
        later_frame |= row > 0
    assert later_frame
    # The arm sags: the rig's base moves, so the keyframes are not one placement repeated.
    palm = [key["value"] for key in _track(clips[f"{RIG_NODE}/palm_0"], "position")["keys"]]
    assert np.ptp(np.array(palm), axis=0).max() > 1e-3


def test_the_rig_starts_at_its_first_logged_placement(mounted, mounted_commands):
    plant, log = mounted
    transforms = _last_transforms(mounted_commands)
    for path, placement in _rig_placements(plant.end_effector.robot, log, 0).items():
        np.testing.assert_allclose(transforms[path], placement.homogeneous, atol=1e-9)


def _mounted_subset(log: Log, flat_rotation: bool = False, drop: str = "", **replace) -> Log:
    """The replayed signals of ``log``, the rotation as (N, 9) rows if asked."""
    names = ["true.arm.q", "true.gripper.q", "true.mount.position", "true.mount.rotation"]
    columns = {name: log[name] for name in names if name != drop}
    if flat_rotation:
        columns["true.mount.rotation"] = columns["true.mount.rotation"].reshape(len(log), 9)
    columns.update(replace)
    subset = Log()
    for k, t in enumerate(log.time):
        subset.append(float(t), {name: values[k] for name, values in columns.items()})
    return subset


def test_a_row_major_9_column_rotation_replays_like_the_3x3_one(mounted, tmp_path: Path):
    plant, log = mounted
    attachments = [viz.Attachment.mounted(plant.end_effector.robot)]
    clips = []
    for flat in (False, True):
        path = viz.export_replay_html(
            plant.robot,
            _mounted_subset(log, flat_rotation=flat),
            tmp_path / f"{flat}.html",
            q_signal="true.arm.q",
            force_signals=None,
            attachments=attachments,
        )
        clips.append(_animation(_decoded_commands(path)))
    assert clips[0] == clips[1]


def test_viewer_replay_ends_with_the_rig_at_its_last_logged_placement(mounted):
    plant, log = mounted
    recorder = viz.SceneRecorder()
    viewer = viz.Viewer(
        plant.robot,
        visualizer=viz.meshcat.Visualizer(window=recorder),
        attachments=[viz.Attachment.mounted(plant.end_effector.robot)],
    )
    viewer.replay(log, speed=1e6, q_signal="true.arm.q", force_signals=ARM_FORCE_SIGNALS)
    transforms = _last_transforms(recorder.commands)
    for path, placement in _rig_placements(plant.end_effector.robot, log, len(log) - 1).items():
        np.testing.assert_allclose(transforms[path], placement.homogeneous, atol=1e-9)
    renamed = viz.Attachment(load_robot("dubey_finger"), "true.gripper.q", "a", "b")
    with pytest.raises(ConfigurationError, match="attachments"):
        viewer.replay(log, speed=1e6, q_signal="true.arm.q", attachments=[renamed])


def test_write_result_passes_the_replay_signals_and_attachments(mounted, tmp_path: Path):
    plant, log = mounted
    replay = Replay(
        plant.robot,
        _mounted_subset(log),
        q_signal="true.arm.q",
        force_signals=None,
        attachments=(viz.Attachment.mounted(plant.end_effector.robot),),
    )
    out = write_result(Result("mounted", replay=replay), tmp_path)
    clips = _animation(_decoded_commands(out / "replay.html"))
    assert f"{RIG_NODE}/finger_0" in clips
    assert "/meshcat/forces/contact" not in clips


# A short synthetic log of a mounted run, for the bad-input tests.
def _synthetic_mounted_log(**replace: np.ndarray) -> Log:
    rows = 5
    columns = {
        "true.arm.q": np.zeros((rows, 3)),
        "true.gripper.q": np.zeros((rows, 2)),
        "true.mount.position": np.zeros((rows, 3)),
        "true.mount.rotation": np.tile(np.eye(3), (rows, 1, 1)),
        **replace,
    }
    log = Log()
    for k in range(rows):
        log.append(0.01 * k, {name: values[k] for name, values in columns.items()})
    return log


@pytest.mark.parametrize(
    "missing", ["true.gripper.q", "true.mount.position", "true.mount.rotation"]
)
def test_a_missing_attachment_signal_raises_a_signal_error_naming_it(
    smart: Robot, tmp_path: Path, missing: str
):
    log = _mounted_subset(_synthetic_mounted_log(), drop=missing)
    with pytest.raises(SignalError, match=f"'{re.escape(missing)}'"):
        viz.export_replay_html(
            smart,
            log,
            tmp_path / "r.html",
            q_signal="true.arm.q",
            force_signals=None,
            attachments=[viz.Attachment.mounted(otoole_gripper())],
        )
    assert not (tmp_path / "r.html").exists()


@pytest.mark.parametrize(
    ("name", "values", "expected"),
    [
        ("true.gripper.q", np.zeros((5, 3)), r"true\.gripper\.q.*\(N, 2\)"),
        ("true.mount.position", np.zeros((5, 2)), r"true\.mount\.position.*\(N, 3\)"),
        ("true.mount.rotation", np.zeros((5, 3, 2)), r"true\.mount\.rotation.*\(N, 3, 3\)"),
        ("true.mount.rotation", np.zeros((5, 6)), r"true\.mount\.rotation.*\(N, 9\)"),
    ],
)
def test_an_attachment_signal_of_the_wrong_width_names_it_and_its_shape(
    smart: Robot, tmp_path: Path, name: str, values: np.ndarray, expected: str
):
    log = _synthetic_mounted_log(**{name: values})
    with pytest.raises(ConfigurationError, match=expected):
        viz.export_replay_html(
            smart,
            log,
            tmp_path / "r.html",
            q_signal="true.arm.q",
            force_signals=None,
            attachments=[viz.Attachment.mounted(otoole_gripper())],
        )


@pytest.mark.parametrize(
    ("name", "row", "expected"),
    [
        ("true.mount.position", np.array([np.nan, 0.0, 0.0]), r"true\.mount\.position.*t=0\.03"),
        ("true.mount.rotation", 2.0 * np.eye(3), r"true\.mount\.rotation.*rotation"),
    ],
)
def test_a_bad_base_placement_is_refused_with_its_signal(
    smart: Robot, tmp_path: Path, name: str, row: np.ndarray, expected: str
):
    values = _synthetic_mounted_log()[name].copy()
    values[3] = row  # a replayed sample (frames at 0, 1/30 and 0.04 s)
    with pytest.raises(ConfigurationError, match=expected):
        viz.export_replay_html(
            smart,
            _synthetic_mounted_log(**{name: values}),
            tmp_path / "r.html",
            q_signal="true.arm.q",
            force_signals=None,
            attachments=[viz.Attachment.mounted(otoole_gripper())],
        )


def test_an_attachment_needs_signal_names():
    with pytest.raises(ConfigurationError, match="rotation_signal"):
        viz.Attachment(otoole_gripper(), "true.gripper.q", "true.mount.position", "")


# ------------------------------------------------------------------ live views


LIVE_DURATION = 0.3  # s at 1 ms: 300 control instants, 8 frames at 25 Hz and the last
LIVE_RATE = 25.0
TABLE = Environment((HalfPlane([0.0, -0.46], [0.0, 1.0]),))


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
    """The scene the server holds: meshcat's static HTML, each command decoded."""
    page = visualizer.static_html()
    found = re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", page)
    return [umsgpack.unpackb(base64.b64decode(item)) for item in found]


def _pd_run(smart: Robot, viewer=None, duration: float = LIVE_DURATION) -> Log:
    """The README's hold pose under joint PD, its reference swinging joint 1 by 0.2 rad/s."""
    from interact.control.joint_pd import JointPDGravity
    from interact.sim.arm import Simulator

    q0 = np.radians([120.0, -60.0, 120.0])
    controller = JointPDGravity(
        smart,
        kp=[8000.0, 4000.0, 400.0],
        kd=[600.0, 200.0, 15.0],
        reference=lambda t: q0 + np.array([0.2 * t, 0.0, 0.0]),
    )
    return run(Simulator(smart, TABLE, q0=q0), controller, duration, viewer=viewer)


@pytest.fixture(scope="module")
def live_run(smart: Robot, meshcat_server: str):
    view = viz.LiveView(smart, TABLE, rate_hz=LIVE_RATE, max_cost=None, zmq_url=meshcat_server)
    log = _pd_run(smart, view)
    yield view, log
    view.close()


def test_a_live_view_leaves_the_final_configuration_on_the_server(live_run, smart: Robot):
    view, log = live_run
    transforms = _last_transforms(_static_commands(view.visualizer))
    final = _placements(smart, log["true.q"][-1])
    assert set(final) <= set(transforms)
    for path, placement in final.items():
        np.testing.assert_allclose(transforms[path], placement.homogeneous, atol=1e-9)
    # The arm moved: the first logged configuration is not what the server holds.
    first = _placements(smart, log["true.q"][0])["/meshcat/smart3s2/visuals/link1_0"]
    assert not np.allclose(transforms["/meshcat/smart3s2/visuals/link1_0"], first.homogeneous)
    assert "/meshcat/obstacles/0_halfplane" in transforms


def test_a_live_view_draws_at_its_rate_of_simulated_time_and_the_last_instant(live_run):
    view, log = live_run
    every = np.arange(8) / LIVE_RATE  # 0, 0.04, ... 0.28 s
    np.testing.assert_allclose(view.frame_times, [*every, log.time[-1]], atol=1e-9)
    assert view.frames == 9 and view.skipped == 0
    assert view.url is not None and view.url.startswith("http://127.0.0.1:")


def test_a_live_view_skips_frames_beyond_its_share_of_wall_time(smart: Robot, meshcat_server):
    # A share so small that after the first frame every due frame waits for wall time
    # the run never reaches: only the first and the last instant are drawn.
    with viz.LiveView(smart, max_cost=1e-9, zmq_url=meshcat_server) as view:
        log = _pd_run(smart, view)
    assert view.frame_times == [0.0, float(log.time[-1])]
    assert view.skipped == 7  # the frames due at 0.04 ... 0.28 s


def test_a_live_view_starts_its_own_server_and_stops_it(smart: Robot):
    try:
        view = viz.LiveView(smart)
    except RuntimeError as error:
        pytest.skip(f"the meshcat server cannot start: {error}")
    server = view._server
    assert server is not None and server.poll() is None
    assert view.url.startswith("http://127.0.0.1:")
    view.close()
    assert server.poll() is not None


def test_a_live_view_refuses_an_address_without_a_server(smart: Robot):
    with pytest.raises(ConfigurationError, match="zmq_url"):
        viz.LiveView(smart, zmq_url="not an address")


def _recorded_live(robot: Robot, **kwargs):
    recorder = viz.SceneRecorder()
    view = viz.LiveView(robot, visualizer=viz.meshcat.Visualizer(window=recorder), **kwargs)
    return view, recorder


def _arrow_axis(matrix: np.ndarray) -> np.ndarray:
    return matrix[:3, 1]  # the arrow's local +y, stretched by |F| * scale


def test_the_estimated_force_arrow_is_minus_r_along_the_pushing_direction(smart: Robot):
    view, recorder = _recorded_live(smart)
    truth = {
        "q": _q(0.3),
        "contact_point": np.array([1.1, -0.46]),
        "contact_force": np.array([-3.0, 20.0]),
    }
    phi = np.pi + 0.2  # the tip pushes down and a little to -x: [sin phi, cos phi]
    diagnostics = {"force_magnitude": 18.0, "force_direction": phi}
    view.start(0.0)
    view.update(0.0, truth, {}, diagnostics)
    transforms = _last_transforms(recorder.commands)
    measured = transforms["/meshcat/forces/measured"]
    true = transforms["/meshcat/forces/contact"]
    np.testing.assert_allclose(measured[:3, 3], [1.1, 0.0, -0.46], atol=1e-12)
    expected = -18.0 * np.array([np.sin(phi), 0.0, np.cos(phi)]) * viz.DEFAULT_FORCE_SCALE
    np.testing.assert_allclose(_arrow_axis(measured), expected, atol=1e-12)
    np.testing.assert_allclose(
        _arrow_axis(true), np.array([-3.0, 0.0, 20.0]) * viz.DEFAULT_FORCE_SCALE, atol=1e-12
    )
    # A controller without an estimate (a joint PD): the estimated arrow hides.
    view.update(0.04, truth, {}, {"joint_error": np.zeros(3)})
    hidden = _last_transforms(recorder.commands)["/meshcat/forces/measured"]
    assert np.abs(hidden[:3, :3]).max() < 1e-5


def test_a_live_view_names_a_missing_signal_and_skips_a_non_finite_configuration(smart: Robot):
    view, recorder = _recorded_live(smart, force_signals=None, measured_force=None)
    view.start(0.0)
    with pytest.raises(SignalError, match="'true.q'"):
        view.update(0.0, {"arm.q": np.zeros(3)}, {}, {})
    view.update(0.0, {"q": _q(0.5)}, {}, {})
    sent = len(recorder.commands)
    view.update(0.04, {"q": np.array([np.nan, 0.0, 0.0])}, {}, {})  # the robot stays put
    assert len(recorder.commands) == sent
    assert view.frame_times == [0.0, 0.04]


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"q_signal": "q"}, "q_signal"),
        ({"force_signals": ("contact_point", "true.contact_force")}, "force_signals"),
        ({"force_signals": None}, "measured_force"),
        ({"rate_hz": 0.0}, "rate_hz"),
        ({"max_cost": 1.5}, "max_cost"),
    ],
)
def test_a_live_view_refuses_bad_arguments_by_name(smart: Robot, kwargs, name):
    with pytest.raises(ConfigurationError, match=name):
        _recorded_live(smart, **kwargs)


def test_a_live_view_of_a_mounted_plant_poses_the_rig_at_its_last_placement():
    plant = MountedPlant(
        load_robot("smart3s2"),
        GripperPlant(otoole_gripper(), table2_friction()),
        q0=np.radians([120.0, -60.0, 120.0]),
    )
    recorder = viz.SceneRecorder()
    window = viz.meshcat.Visualizer(window=recorder)
    view = viz.LiveView.for_plant(plant, visualizer=window, max_cost=None)  # every frame
    log = run(plant, _Limp(), 0.1, viewer=view)
    assert view.frames == 4  # 0, 0.04, 0.08 s and the last instant
    transforms = _last_transforms(recorder.commands)
    for path, placement in _rig_placements(plant.end_effector.robot, log, len(log) - 1).items():
        np.testing.assert_allclose(transforms[path], placement.homogeneous, atol=1e-9)
    for path, placement in _placements(plant.robot, log["true.arm.q"][-1]).items():
        np.testing.assert_allclose(transforms[path], placement.homogeneous, atol=1e-9)


def test_a_live_session_keeps_a_scene_for_the_same_plant_and_clears_it_for_another(
    smart: Robot,
):
    from interact.sim.arm import Simulator

    recorder = viz.SceneRecorder()
    session = viz.LiveSession(visualizer=viz.meshcat.Visualizer(window=recorder), rate_hz=10.0)
    first = session(Simulator(smart, TABLE))
    assert session(Simulator(smart, TABLE)) is first
    deletions = sum(c["type"] == "delete" for c in recorder.commands)
    other = session(Simulator(smart, Environment((Disk([1.2, -0.9], 0.3),))))
    assert other is not first and session.views == [first, other]
    assert sum(c["type"] == "delete" for c in recorder.commands) == deletions + 1
    assert session(object()) is None  # no robot: that run is not viewed
    assert session.runs == 3


def test_interact_run_view_streams_the_showcase_seed(meshcat_server, smart: Robot, tmp_path):
    from interact.cli import main

    out = tmp_path / "hold_and_press"
    arguments = ["run", "hold_and_press", "--quick", "--seeds", "1", "--quiet"]
    code = main([*arguments, "--no-replay", "--view", meshcat_server, "--out", str(out)])
    assert code == 0
    log = Log.load(out / "logs" / "run.npz")
    scene = viz.meshcat.Visualizer(zmq_url=meshcat_server)
    transforms = _last_transforms(_static_commands(scene))
    for path, placement in _placements(smart, log["true.q"][-1]).items():
        np.testing.assert_allclose(transforms[path], placement.homogeneous, atol=1e-9)
    assert "/meshcat/obstacles/0_halfplane" in transforms
