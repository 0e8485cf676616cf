"""Meshcat views of a robot and its obstacles: a live viewer, log replays, HTML export.

:class:`Viewer` draws a :class:`~interact.robot.Robot` with Pinocchio's
``MeshcatVisualizer`` (the URDF's visual geometry), the simulator's obstacles as thin
prisms extruded across the arm's vertical plane (the paper's ``(x, y)`` is world
``(x, z)``), and the contact force as an arrow; robots it carries (a gripper rig on
its tip: :class:`Attachment`) are posed at their logged base placements and
configurations. It shows one configuration (:meth:`Viewer.display`), steps through a
:class:`~interact.log.Log` in real time (:meth:`Viewer.replay`), or hands the whole log
to the browser as a meshcat animation (:meth:`Viewer.animate`).
:func:`export_replay_html` records that animation with a
:class:`SceneRecorder` instead of a server and writes one self-contained HTML file:
meshcat's bundled three.js viewer inlined, plus the scene's msgpack commands in base64,
replayed in order when the page loads. It needs no server and no network to open.

Importing this module needs meshcat (and its dependencies); without it the import
raises :class:`MissingDependencyError` saying what to install.
"""

from __future__ import annotations

import html
import json
import time
import uuid
from base64 import b64encode
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from interact._io import atomic_write_text
from interact.errors import (
    ConfigurationError,
    InteractError,
    MissingDependencyError,
    ModelError,
    check_positive,
)

try:
    import meshcat
    import meshcat.geometry as mg
    import umsgpack
    from meshcat.animation import Animation, AnimationClip, AnimationTrack
    from pinocchio.visualize import MeshcatVisualizer
except ImportError as _error:
    raise MissingDependencyError(
        f"interact.viz needs meshcat and its dependencies, but importing them failed "
        f"({_error}); install them with: pip install 'meshcat>=0.3.2'"
    ) from _error

if TYPE_CHECKING:
    from interact.log import Log
    from interact.robot import Robot
    from interact.sim.obstacles import Environment

__all__ = [
    "DEFAULT_FORCE_SCALE",
    "Attachment",
    "ExtrudedOutline",
    "MissingDependencyError",
    "SceneRecorder",
    "Viewer",
    "export_replay_html",
]

DEFAULT_FORCE_SCALE = 0.01
"""Length of the force arrow per newton (m/N): a 50 N contact force draws 0.5 m."""

_DEFAULT_FORCE_SIGNALS = ("true.contact_point", "true.contact_force")
_VIEWER_JS = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"
_UUID_NAMESPACE = uuid.UUID("6f1d0c1e-3b7a-5d2e-9a41-0c6b1f6e7d10")
_HIDDEN_SCALE = 1e-6  # not 0: three.js inverts node matrices (normals, picking)
_OBSTACLE_COLOR = 0x9C8A6E
_FORCE_COLOR = 0xD62728
# Where the camera sits relative to its target, world axes: in front of the x-z plane
# (on -y), a little to the right and above, so a planar arm is seen almost face on.
_CAMERA_DIRECTION = np.array([0.35, -1.0, 0.35]) / np.linalg.norm([0.35, -1.0, 0.35])
# Shape coordinates (u, v, w) of an extruded outline -> world: u -> x, v -> z, and the
# extrusion w in [0, depth] -> y in [depth/2, -depth/2] (a proper rotation).
_PLANE_ROTATION = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


# ------------------------------------------------------------------ geometry


class ExtrudedOutline(mg.Geometry):
    """A prism: a closed planar outline extruded along the normal of its plane.

    Lowered to three.js's ``ExtrudeGeometry`` with the outline as a ``Shape`` of line
    segments, so the browser triangulates the caps (three.js's earcut), for convex and
    non-convex outlines alike. The prism spans ``w`` in ``[0, depth]`` in shape
    coordinates ``(u, v, w)``; place it with the node's transform.

    Args:
        outline: ``(K, 2)`` vertices ``[u, v]`` (m) of a simple polygon, either winding;
            a repeated closing vertex is dropped.
        depth: Extrusion length (m), > 0.
    """

    def __init__(self, outline: np.ndarray, depth: float):
        super().__init__()
        points = np.asarray(outline, dtype=float)
        if points.ndim != 2 or points.shape[1] != 2 or len(points) < 3:
            raise ConfigurationError("outline", points.shape, "must be (K, 2) with K >= 3")
        if np.allclose(points[0], points[-1]):
            points = points[:-1]
        if len(points) < 3 or not np.all(np.isfinite(points)):
            raise ConfigurationError("outline", points, "needs 3 or more finite vertices")
        self.points = points
        self.depth = check_positive("depth", depth)
        self.shape_uuid = str(uuid.uuid1())

    def lower(self, object_data: dict[str, Any]) -> dict[str, Any]:
        """Return the three.js JSON of the geometry; add its ``Shape`` to ``object_data``."""
        ends = np.roll(self.points, -1, axis=0)
        curves = [
            {"type": "LineCurve", "arcLengthDivisions": 200, "v1": a.tolist(), "v2": b.tolist()}
            for a, b in zip(self.points, ends, strict=True)
        ]
        shape = {
            "uuid": self.shape_uuid,
            "type": "Shape",
            "arcLengthDivisions": 200,
            "autoClose": False,
            "curves": curves,
            "currentPoint": self.points[0].tolist(),
            "holes": [],
        }
        object_data.setdefault("shapes", []).append(shape)
        return {
            "uuid": self.uuid,
            "type": "ExtrudeGeometry",
            "shapes": [self.shape_uuid],
            "options": {"depth": self.depth, "bevelEnabled": False, "steps": 1, "curveSegments": 1},
        }


def _obstacle_placement(depth: float) -> np.ndarray:
    """Homogeneous transform from an outline's shape coordinates to the world."""
    placement = np.eye(4)
    placement[:3, :3] = _PLANE_ROTATION
    placement[1, 3] = depth / 2.0
    return placement


def _arrow_pose(
    point_xz: np.ndarray, force_xz: np.ndarray, scale_m_per_n: float
) -> tuple[list[float], list[float], list[float]]:
    """Position, quaternion ``[x, y, z, w]`` and scale of the force arrow's node.

    The arrow is drawn along its local +y with unit length; the node turns +y onto the
    world force direction ``(Fx, 0, Fz)`` and stretches y by ``|F| * scale`` (m). A zero
    or non-finite force (no contact) shrinks it to nothing at ``point`` (or the origin).
    """
    point = np.array([point_xz[0], 0.0, point_xz[1]])
    if not np.all(np.isfinite(point)):
        point = np.zeros(3)
    force = np.array([force_xz[0], 0.0, force_xz[1]])
    magnitude = float(np.linalg.norm(force)) if np.all(np.isfinite(force)) else 0.0
    if magnitude == 0.0:
        return point.tolist(), [0.0, 0.0, 0.0, 1.0], [_HIDDEN_SCALE] * 3
    y_axis = force / magnitude
    z_axis = np.array([0.0, 1.0, 0.0])
    rotation = np.column_stack([np.cross(y_axis, z_axis), y_axis, z_axis])
    quaternion = pin.Quaternion(rotation).coeffs().tolist()
    return point.tolist(), quaternion, [1.0, magnitude * scale_m_per_n, 1.0]


def _transform(
    position: Sequence[float], quaternion: Sequence[float], scale: Sequence[float]
) -> np.ndarray:
    """Return the 4x4 matrix ``[R diag(scale) | position]`` (quaternion ``[x, y, z, w]``)."""
    matrix = np.eye(4)
    rotation = pin.Quaternion(np.asarray(quaternion, dtype=float)).toRotationMatrix()
    matrix[:3, :3] = rotation @ np.diag(scale)
    matrix[:3, 3] = position
    return matrix


# ------------------------------------------------------------------ attachments


@dataclass(frozen=True)
class Attachment:
    """A robot carried by the replayed one (a rig on the arm's tip), posed from a log.

    The carried robot's base is its Pinocchio model's world frame (``universe``, the
    URDF's root link). At each frame the base is placed in the world at the logged
    placement ``(position, rotation)`` and the robot's joints at the logged
    configuration: a geometry object of the robot is drawn at ``B * oMg(q)``, with
    ``B = SE3(rotation, position)`` and ``oMg(q)`` Pinocchio's placement of the object
    in the base frame.

    Attributes:
        robot: The carried :class:`~interact.robot.Robot` (its URDF's visual geometry is
            drawn, under its own meshcat node).
        q_signal: Its Pinocchio configuration series, ``(N, robot.nq)`` (rad for revolute
            joints, m for prismatic ones), in the robot's own model.
        position_signal: The base frame's origin in world coordinates, ``(N, 3)`` (m).
        rotation_signal: The base frame's axes in world coordinates (column ``j`` is base
            axis ``j``), ``(N, 3, 3)``, or ``(N, 9)`` row-major; each a rotation matrix.
    """

    robot: Robot
    q_signal: str
    position_signal: str
    rotation_signal: str

    def __post_init__(self) -> None:
        for name in ("q_signal", "position_signal", "rotation_signal"):
            value = getattr(self, name)
            if not isinstance(value, str) or not value:
                raise ConfigurationError(name, value, "must be a signal name (a non-empty str)")

    @classmethod
    def mounted(cls, robot: Robot, effector_name: str = "gripper") -> Attachment:
        """Return the rig of a :class:`~interact.sim.mounted.MountedPlant` run's log.

        Its configuration is ``"true.<effector_name>.q"`` and its base placement the
        plant's ``"true.mount.position"`` and ``"true.mount.rotation"``.

        Args:
            robot: The rig's robot (``plant.end_effector.robot``).
            effector_name: The plant's ``effector_name``.
        """
        return cls(robot, f"true.{effector_name}.q", "true.mount.position", "true.mount.rotation")


def _check_attachments(attachments: Sequence[Attachment]) -> tuple[Attachment, ...]:
    chosen = tuple(attachments)
    for attachment in chosen:
        if not isinstance(attachment, Attachment):
            raise ConfigurationError(
                "attachments", attachment, "must be a sequence of interact.viz.Attachment"
            )
    return chosen


def _attachment_node(attachment: Attachment, index: int) -> str:
    """Return the meshcat root node of the ``index``-th attachment."""
    return f"{attachment.robot.name}_{index}"


# Largest deviation of a logged base rotation R from R^T R = I (or of det R from 1).
_ROTATION_TOLERANCE = 1e-6


# ------------------------------------------------------------------ log sampling


@dataclass(frozen=True)
class _AttachmentFrames:
    """An attachment's samples at the frames of a :class:`_Frames`.

    Attributes:
        configurations: ``(K, nq)`` the attached robot's configuration.
        positions: ``(K, 3)`` its base's world origin (m).
        rotations: ``(K, 3, 3)`` its base's axes in the world.
    """

    configurations: np.ndarray
    positions: np.ndarray
    rotations: np.ndarray

    def base(self, k: int) -> pin.SE3:
        """Return the base's world placement at frame ``k``."""
        return pin.SE3(self.rotations[k], self.positions[k])


@dataclass(frozen=True)
class _Frames:
    """A log sampled at a frame rate: the configuration and contact of each frame.

    Attributes:
        times: Frame times (s): ``t0 + k / rate`` and a last frame at the log's end.
        configurations: ``(K, nq)`` the logged q nearest to each frame time.
        contact_points: ``(K, 2)`` world-plane ``[x, z]`` (m), or None.
        contact_forces: ``(K, 2)`` world-plane ``[Fx, Fz]`` (N), or None.
        attachments: Each attachment's samples, in the order of the attachments.
    """

    times: np.ndarray
    configurations: np.ndarray
    contact_points: np.ndarray | None
    contact_forces: np.ndarray | None
    attachments: tuple[_AttachmentFrames, ...] = ()


def _frame_times(start: float, stop: float, rate: float) -> np.ndarray:
    """``start + k / rate`` up to ``stop``, ending exactly at ``stop`` (s).

    A last ``start + k / rate`` within a millionth of a frame of ``stop`` becomes ``stop``;
    otherwise ``stop`` is one more frame, less than a frame after the one before.
    """
    count = int(np.floor((stop - start) * rate)) + 1
    times = start + np.arange(count) / rate
    if stop - times[-1] > 1e-6 / rate:
        return np.append(times, stop)
    times[-1] = stop
    return times


def _nearest_rows(time: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """Index of the sample of ``time`` (sorted) nearest to each target time."""
    if len(time) == 1:
        return np.zeros(len(targets), dtype=int)
    right = np.clip(np.searchsorted(time, targets), 1, len(time) - 1)
    left = right - 1
    return np.where(targets - time[left] <= time[right] - targets, left, right)


def _sample_log(
    log: Log,
    nq: int,
    robot_name: str,
    rate: float,
    q_signal: str,
    force_signals: tuple[str, str] | None,
    attachments: Sequence[Attachment] = (),
) -> _Frames:
    """Check the log's signals and pick the samples nearest to frames at ``rate`` (Hz).

    Raises:
        SignalError: A named signal is not in the log.
        ConfigurationError: An empty log, times going backwards, a signal of the wrong
            width, a non-finite configuration or base placement at a replayed sample,
            or a base rotation that is not a rotation matrix.
    """
    rate = check_positive("fps", rate)
    if len(log) == 0:
        raise ConfigurationError("log", "empty", "needs at least one sample to replay")
    time = log.time
    if np.any(np.diff(time) < 0.0):
        raise ConfigurationError("log.time", "decreasing", "time stamps must not decrease")
    q = log[q_signal]
    if q.shape != (len(time), nq):
        raise ConfigurationError(
            q_signal, q.shape, f"must have shape (N, {nq}) for robot {robot_name!r} (nq={nq})"
        )
    times = _frame_times(float(time[0]), float(time[-1]), rate)
    rows = _nearest_rows(time, times)
    configurations = q[rows]
    bad = np.flatnonzero(~np.all(np.isfinite(configurations), axis=1))
    if bad.size:
        when = float(time[rows[bad[0]]])
        raise ConfigurationError(
            q_signal, f"non-finite at t={when:g} s", "must be finite at every replayed sample"
        )
    carried = tuple(
        _sample_attachment(log, attachment, rows) for attachment in _check_attachments(attachments)
    )
    if force_signals is None:
        return _Frames(times, configurations, None, None, carried)
    if len(force_signals) != 2 or not all(isinstance(n, str) for n in force_signals):
        raise ConfigurationError(
            "force_signals", force_signals, "must be (point_signal, force_signal) or None"
        )
    planar = []
    for name in force_signals:
        values = log[name]
        if values.shape != (len(time), 2):
            raise ConfigurationError(
                name, values.shape, "must have shape (N, 2): world-plane [x, z] values"
            )
        planar.append(values[rows])
    return _Frames(times, configurations, planar[0], planar[1], carried)


def _sample_attachment(log: Log, attachment: Attachment, rows: np.ndarray) -> _AttachmentFrames:
    """Check an attachment's signals and take their samples at ``rows``."""
    count = len(log)
    robot = attachment.robot
    q = log[attachment.q_signal]
    position = log[attachment.position_signal]
    rotation = log[attachment.rotation_signal]
    if q.shape != (count, robot.nq):
        raise ConfigurationError(
            attachment.q_signal,
            q.shape,
            f"must have shape (N, {robot.nq}) for attached robot {robot.name!r} (nq={robot.nq})",
        )
    if position.shape != (count, 3):
        raise ConfigurationError(
            attachment.position_signal,
            position.shape,
            "must have shape (N, 3): the attached robot's base origin in the world (m)",
        )
    if rotation.shape not in ((count, 3, 3), (count, 9)):
        raise ConfigurationError(
            attachment.rotation_signal,
            rotation.shape,
            "must have shape (N, 3, 3) or (N, 9) (row-major): the attached robot's base "
            "axes in the world",
        )
    sampled = _AttachmentFrames(q[rows], position[rows], rotation.reshape(count, 3, 3)[rows].copy())
    for name, values in (
        (attachment.q_signal, sampled.configurations),
        (attachment.position_signal, sampled.positions),
        (attachment.rotation_signal, sampled.rotations.reshape(len(rows), 9)),
    ):
        bad = np.flatnonzero(~np.all(np.isfinite(values), axis=1))
        if bad.size:
            when = float(log.time[rows[bad[0]]])
            raise ConfigurationError(
                name, f"non-finite at t={when:g} s", "must be finite at every replayed sample"
            )
    gram = np.einsum("kji,kjl->kil", sampled.rotations, sampled.rotations) - np.eye(3)
    error = np.maximum(
        np.abs(gram).max(axis=(1, 2)), np.abs(np.linalg.det(sampled.rotations) - 1.0)
    )
    bad = np.flatnonzero(error > _ROTATION_TOLERANCE)
    if bad.size:
        when = float(log.time[rows[bad[0]]])
        raise ConfigurationError(
            attachment.rotation_signal,
            f"not a rotation at t={when:g} s",
            "must be a rotation matrix (R^T R = I, det R = 1) at every replayed sample",
        )
    return sampled


# ------------------------------------------------------------------ recording


def _stable_uuids(value: Any, seed: str) -> Any:
    """``value`` with every ``"uuid"`` (and each reference to it) replaced by a uuid5.

    meshcat names every scene element with a time-based ``uuid1``; renaming them from
    ``seed`` and their order makes a recorded scene byte-for-byte reproducible.
    """
    found: dict[str, str] = {}

    def collect(node: Any) -> None:
        if isinstance(node, dict):
            name = node.get("uuid")
            if isinstance(name, str) and name not in found:
                found[name] = str(uuid.uuid5(_UUID_NAMESPACE, f"{seed}#{len(found)}"))
            for child in node.values():
                collect(child)
        elif isinstance(node, list):
            for child in node:
                collect(child)

    def rename(node: Any) -> Any:
        if isinstance(node, dict):
            return {key: rename(child) for key, child in node.items()}
        if isinstance(node, list):
            return [rename(child) for child in node]
        if isinstance(node, str):
            return found.get(node, node)
        return node

    collect(value)
    return rename(value) if found else value


class SceneRecorder:
    """A meshcat window that records the scene's commands instead of sending them.

    ``meshcat.Visualizer(window=SceneRecorder())`` starts no server: each command
    (``SetObject``, ``SetTransform``, ``SetProperty``, ``SetAnimation``...) is lowered
    to the dict meshcat would msgpack for its server, with reproducible UUIDs, and kept
    in order. :meth:`html` turns the recording into a self-contained page.

    Attributes:
        commands: The lowered commands, in the order they were sent.
    """

    def __init__(self) -> None:
        self.commands: list[dict[str, Any]] = []

    def send(self, command: Any) -> None:
        """Record ``command`` (anything with meshcat's ``lower()``)."""
        lowered = command.lower()
        seed = f"{len(self.commands)}:{lowered.get('path', '')}"
        self.commands.append(_stable_uuids(lowered, seed))

    def packed(self) -> list[bytes]:
        """Each command msgpack-encoded, as meshcat's server receives it."""
        return [umsgpack.packb(command) for command in self.commands]

    def html(self, title: str = "MeshCat") -> str:
        """Return a page that needs no server or network: the viewer and the recorded scene.

        meshcat's bundled viewer (``meshcat/viewer/dist/main.min.js``) is inlined; the
        commands are base64 msgpack strings in a JSON block, decoded and handed to
        ``viewer.handle_command_bytearray`` synchronously, in recording order.

        Raises:
            MissingDependencyError: The installed meshcat lacks its bundled viewer.
        """
        try:
            viewer_js = _VIEWER_JS.read_text(encoding="utf-8")
        except OSError as error:
            raise MissingDependencyError(
                f"meshcat's bundled viewer {str(_VIEWER_JS)!r} cannot be read ({error}); "
                f"reinstall it: pip install --force-reinstall 'meshcat>=0.3.2'"
            ) from error
        if "</script" in viewer_js.lower():
            raise InteractError(f"{str(_VIEWER_JS)!r} contains '</script' and cannot be inlined")
        encoded = [b64encode(data).decode("ascii") for data in self.packed()]
        return _PAGE.format(
            title=html.escape(title),
            viewer_js=viewer_js,
            commands="[\n" + ",\n".join(json.dumps(text) for text in encoded) + "\n]",
        )


_PAGE = """<!DOCTYPE html>
<html>
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
body {{ margin: 0; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
<script>
{viewer_js}
</script>
<script type="application/json" id="meshcat-commands">
{commands}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
for (const command of JSON.parse(document.getElementById("meshcat-commands").textContent)) {{
  viewer.handle_command_bytearray(Uint8Array.from(atob(command), (c) => c.charCodeAt(0)));
}}
</script>
</body>
</html>
"""


# ------------------------------------------------------------------ viewer


def _visual_model(robot: Robot) -> pin.GeometryModel:
    """Build the URDF's visual geometry for ``robot.model``, meshes from its package dirs.

    ``package://NAME/...`` resolves in a folder that contains ``NAME``; a package dir
    may be the package's own folder (example-robot-data's), so its parent is searched too.
    """
    dirs = [str(p) for p in robot.package_dirs] + [str(p.parent) for p in robot.package_dirs]
    try:
        return pin.buildGeomFromUrdf(
            robot.model, str(robot.urdf_path), pin.GeometryType.VISUAL, package_dirs=dirs
        )
    except (RuntimeError, ValueError) as error:
        raise ModelError(
            f"cannot build the visual model of {robot.name!r} from {str(robot.urdf_path)!r}: "
            f"{error}",
            str(robot.urdf_path),
        ) from error


class Viewer:
    """A meshcat scene of a robot, the robots it carries, its obstacles and the contact force.

    Args:
        robot: The robot to draw (its URDF's visual geometry).
        environment: Obstacles to draw, each as its outline in the world x-z plane
            extruded ``obstacle_depth`` across it (centred on y = 0). None draws none.
        zmq_url: A running ``meshcat-server``'s ZMQ address; None starts a server.
        open: Open the viewer's page in a web browser.
        visualizer: Draw into this ``meshcat.Visualizer`` instead (for example one on a
            :class:`SceneRecorder`); ``zmq_url`` and ``open`` are then ignored.
        force_scale: Arrow length per newton of contact force (m/N), > 0.
        obstacle_depth: Thickness of the obstacle prisms along world y (m), > 0.
        attachments: Robots carried by ``robot`` (a gripper rig on its tip), each drawn
            from its URDF's visual geometry under the meshcat node
            ``"<attachment robot name>_<index>"``, first at its neutral configuration
            with its base at the world origin; replays pose them from their signals.

    Raises:
        ModelError: A robot's visual geometry cannot be loaded (e.g. a missing mesh).
        ConfigurationError: A non-positive scale or depth, or an attachment that is not
            an :class:`Attachment`.
    """

    def __init__(
        self,
        robot: Robot,
        environment: Environment | None = None,
        zmq_url: str | None = None,
        open: bool = False,
        visualizer: meshcat.Visualizer | None = None,
        force_scale: float = DEFAULT_FORCE_SCALE,
        obstacle_depth: float = 0.2,
        attachments: Sequence[Attachment] = (),
    ):
        self._robot = robot
        self._force_scale = check_positive("force_scale", force_scale)
        depth = check_positive("obstacle_depth", obstacle_depth)
        self._attachments = _check_attachments(attachments)
        rig_models = [_visual_model(attachment.robot) for attachment in self._attachments]
        if visualizer is None:
            visualizer = meshcat.Visualizer(zmq_url=zmq_url)
            if open:
                visualizer.open()
        self._vis = visualizer
        self._viz = MeshcatVisualizer(robot.model, None, _visual_model(robot))
        self._viz.initViewer(viewer=visualizer)
        self._viz.loadViewerModel(rootNodeName=robot.name)
        self._rigs: list[MeshcatVisualizer] = []
        for index, (attachment, visual) in enumerate(
            zip(self._attachments, rig_models, strict=True)
        ):
            rig = MeshcatVisualizer(attachment.robot.model, None, visual)
            rig.initViewer(viewer=visualizer)
            rig.loadViewerModel(rootNodeName=_attachment_node(attachment, index))
            self._rigs.append(rig)
        obstacles = environment.obstacles if environment is not None else ()
        for index, obstacle in enumerate(obstacles):
            node = visualizer[f"obstacles/{index}_{type(obstacle).__name__.lower()}"]
            node.set_object(
                ExtrudedOutline(obstacle.outline(), depth),
                mg.MeshPhongMaterial(color=_OBSTACLE_COLOR),
            )
            node.set_transform(_obstacle_placement(depth))
        self._arrow = visualizer["forces/contact"]
        material = mg.MeshPhongMaterial(color=_FORCE_COLOR)
        self._arrow["shaft"].set_object(mg.Cylinder(0.8, radius=0.008), material)
        self._arrow["shaft"].set_transform(_transform([0.0, 0.4, 0.0], [0, 0, 0, 1], [1, 1, 1]))
        self._arrow["head"].set_object(mg.Cylinder(0.2, radiusTop=0.0, radiusBottom=0.02), material)
        self._arrow["head"].set_transform(_transform([0.0, 0.9, 0.0], [0, 0, 0, 1], [1, 1, 1]))
        self.show_force(np.zeros(2), np.zeros(2))
        self.display(robot.neutral())
        for index, attachment in enumerate(self._attachments):
            self.display_attachment(index, attachment.robot.neutral(), np.zeros(3), np.eye(3))

    @property
    def visualizer(self) -> meshcat.Visualizer:
        """The ``meshcat.Visualizer`` drawn into (to add objects or open the page)."""
        return self._vis

    @property
    def attachments(self) -> tuple[Attachment, ...]:
        """The carried robots, in the order given."""
        return self._attachments

    def display(self, q: np.ndarray) -> None:
        """Place the robot at configuration ``q`` (size nq).

        Raises:
            ModelError: ``q`` has the wrong size or is not finite.
        """
        self._viz.display(self._robot.check_configuration(q))

    def display_attachment(
        self, index: int, q: np.ndarray, position: np.ndarray, rotation: np.ndarray
    ) -> None:
        """Place attachment ``index`` at configuration ``q``, its base at a world placement.

        Args:
            index: The attachment's position in :attr:`attachments`.
            q: Its configuration (size its robot's nq).
            position: Its base's origin in the world (m), 3 values.
            rotation: Its base's axes in the world, 3x3 (or 9 values, row-major).

        Raises:
            ModelError: ``q`` has the wrong size or is not finite.
            ConfigurationError: No attachment ``index``, or a placement of the wrong shape
                or not finite.
        """
        if not 0 <= index < len(self._rigs):
            raise ConfigurationError(
                "index", index, f"must name one of the {len(self._rigs)} attachments"
            )
        q = self._attachments[index].robot.check_configuration(q)
        self._place_rig(index, q, _base_placement(position, rotation))

    def show_force(self, point_xz: np.ndarray, force_xz: np.ndarray) -> None:
        """Draw the contact force ``[Fx, Fz]`` (N) as an arrow from ``[x, z]`` (m).

        Both are in the world x-z plane (the paper's ``(x, y)``). A zero or non-finite
        force hides the arrow.
        """
        pose = _arrow_pose(
            np.asarray(point_xz, float), np.asarray(force_xz, float), self._force_scale
        )
        self._arrow.set_transform(_transform(*pose))

    def look_at(self, target: np.ndarray, distance: float) -> None:
        """Aim the camera at world point ``target`` (m) from ``distance`` (m) away.

        The camera looks at the x-z plane from its front (-y side), slightly from the
        right and above; the mouse then orbits about ``target``.
        """
        offset = check_positive("distance", distance) * _CAMERA_DIRECTION
        origin = np.eye(4)
        origin[:3, 3] = np.asarray(target, dtype=float).reshape(3)
        self._vis["/Cameras/default"].set_transform(origin)
        # The camera's parent turns three.js's y-up axes to meshcat's z-up world.
        camera = self._vis["/Cameras/default/rotated/<object>"]
        camera.set_property("position", [offset[0], offset[2], -offset[1]])

    def animate(
        self,
        log: Log,
        fps: float = 30.0,
        q_signal: str = "true.q",
        force_signals: tuple[str, str] | None = _DEFAULT_FORCE_SIGNALS,
        attachments: Sequence[Attachment] | None = None,
    ) -> None:
        """Send the log to the browser as one meshcat animation (play, pause, scrub).

        The log is sampled at ``fps``: each frame shows the logged sample nearest to
        ``t0 + k / fps``, and the clip ends at the log's last time stamp, so its length
        is the log's duration. The scene is also set to the first frame.

        Args:
            log: The run; ``log[q_signal]`` is ``(N, nq)``.
            fps: Frames per second of log time (Hz), > 0.
            q_signal: The configuration series.
            force_signals: ``(contact point, contact force)`` series, each ``(N, 2)`` in
                the world x-z plane (m, N); None draws no force arrow.
            attachments: Where the carried robots' signals are: None for
                :attr:`attachments`; otherwise one :class:`Attachment` per carried robot,
                of the same robots (same names and nq) in the same order.

        Raises:
            SignalError: A named signal is not in the log.
            ConfigurationError: Wrong signal widths, NaN configurations or placements,
                an empty log, attachments other than the viewer's robots.
        """
        frames = _sample_log(
            log,
            self._robot.nq,
            self._robot.name,
            fps,
            q_signal,
            force_signals,
            self._matching(attachments),
        )
        self._send_animation(frames, fps)

    def replay(
        self,
        log: Log,
        speed: float = 1.0,
        q_signal: str = "true.q",
        force_signals: tuple[str, str] | None = _DEFAULT_FORCE_SIGNALS,
        fps: float = 30.0,
        attachments: Sequence[Attachment] | None = None,
    ) -> None:
        """Step the scene through the log in real time (blocks until the end).

        Frames are drawn at ``fps`` of wall-clock time; at ``speed`` times real time each
        frame advances ``speed / fps`` s of log time. Arguments and errors as in
        :meth:`animate`; ``speed`` must be > 0.
        """
        speed = check_positive("speed", speed)
        rate = check_positive("fps", fps) / speed
        frames = _sample_log(
            log,
            self._robot.nq,
            self._robot.name,
            rate,
            q_signal,
            force_signals,
            self._matching(attachments),
        )
        start = time.monotonic()
        for k, t in enumerate(frames.times):
            delay = start + (t - frames.times[0]) / speed - time.monotonic()
            if delay > 0.0:
                time.sleep(delay)
            self._show_frame(frames, k)

    def _matching(self, attachments: Sequence[Attachment] | None) -> tuple[Attachment, ...]:
        """``attachments`` (or the viewer's, for None), checked to be the loaded robots."""
        if attachments is None:
            return self._attachments
        chosen = _check_attachments(attachments)
        loaded = [(a.robot.name, a.robot.nq) for a in self._attachments]
        if [(a.robot.name, a.robot.nq) for a in chosen] != loaded:
            raise ConfigurationError(
                "attachments",
                [a.robot.name for a in chosen],
                f"must carry the robots this Viewer was built with, in order: "
                f"{[name for name, _ in loaded]}",
            )
        return chosen

    def _show_frame(self, frames: _Frames, k: int) -> None:
        self.display(frames.configurations[k])
        for index, carried in enumerate(frames.attachments):
            self._place_rig(index, carried.configurations[k], carried.base(k))
        if frames.contact_points is not None and frames.contact_forces is not None:
            self.show_force(frames.contact_points[k], frames.contact_forces[k])
        else:
            self.show_force(np.zeros(2), np.zeros(2))

    def _rig_placements(self, index: int, q: np.ndarray, base: pin.SE3) -> list[pin.SE3]:
        """World placement ``base * oMg(q)`` of each visual object of attachment ``index``."""
        rig = self._rigs[index]
        pin.forwardKinematics(rig.model, rig.data, q)
        pin.updateGeometryPlacements(rig.model, rig.data, rig.visual_model, rig.visual_data)
        return [base * placement for placement in rig.visual_data.oMg]

    def _place_rig(self, index: int, q: np.ndarray, base: pin.SE3) -> None:
        """Set the transform of each visual object of attachment ``index`` (mesh scale kept).

        The attachment's root node stays at the identity, so a node's transform is its
        world placement, as for the robot's own nodes (Pinocchio's ``display``).
        """
        rig = self._rigs[index]
        placements = self._rig_placements(index, q, base)
        for visual, placement in zip(rig.visual_model.geometryObjects, placements, strict=True):
            node = self._vis[rig.getViewerNodeName(visual, pin.GeometryType.VISUAL)]
            node.set_transform(placement.homogeneous @ np.diag([*visual.meshScale, 1.0]))

    def _send_animation(self, frames: _Frames, fps: float) -> None:
        """Keyframes of every visual geometry object (and the arrow) at each frame.

        Key times are in frames (three.js divides them by the clip's ``fps``). Poses come
        from Pinocchio's ``updateGeometryPlacements``; the mesh scale stays the one of the
        static transform, which the animation (position and quaternion only) keeps. An
        attachment's objects are keyframed at their world placements ``B * oMg(q)`` (its
        root node stays at the identity), like the robot's.
        """
        self._show_frame(frames, 0)
        model, data = self._viz.model, self._viz.data
        geometry, geometry_data = self._viz.visual_model, self._viz.visual_data
        key_times = ((frames.times - frames.times[0]) * fps).tolist()
        animation = Animation(default_framerate=fps)
        robot_poses: list[list[pin.SE3]] = []
        for q in frames.configurations:
            pin.forwardKinematics(model, data, q)
            pin.updateGeometryPlacements(model, data, geometry, geometry_data)
            robot_poses.append([placement.copy() for placement in geometry_data.oMg])
        self._add_geometry_clips(animation, self._viz, robot_poses, fps, key_times)
        for index, carried in enumerate(frames.attachments):
            rig_poses = [
                self._rig_placements(index, q, carried.base(k))
                for k, q in enumerate(carried.configurations)
            ]
            self._add_geometry_clips(animation, self._rigs[index], rig_poses, fps, key_times)
        if frames.contact_points is not None and frames.contact_forces is not None:
            poses = [
                _arrow_pose(p, f, self._force_scale)
                for p, f in zip(frames.contact_points, frames.contact_forces, strict=True)
            ]
            position, quaternion, scale = (list(column) for column in zip(*poses, strict=True))
            animation.clips[self._arrow.path] = _clip(
                fps, key_times, position=position, quaternion=quaternion, scale=scale
            )
        self._vis.set_animation(animation, play=True, repetitions=1)

    def _add_geometry_clips(
        self,
        animation: Animation,
        viz: MeshcatVisualizer,
        poses: list[list[pin.SE3]],
        fps: float,
        key_times: list[float],
    ) -> None:
        """One clip per visual object of ``viz``: ``poses[frame][object]`` (world)."""
        for i, visual in enumerate(viz.visual_model.geometryObjects):
            node = self._vis[viz.getViewerNodeName(visual, pin.GeometryType.VISUAL)]
            animation.clips[node.path] = _clip(
                fps,
                key_times,
                position=[frame[i].translation.tolist() for frame in poses],
                quaternion=[pin.Quaternion(frame[i].rotation).coeffs().tolist() for frame in poses],
            )

    def _frame_bounds(self, frames: _Frames) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper corners (m) of the world box holding every frame origin.

        The robot's frames and each attachment's (placed at its base) at every frame.
        """
        model, data = self._viz.model, self._viz.data
        points: list[np.ndarray] = []
        for q in np.atleast_2d(frames.configurations):
            pin.framesForwardKinematics(model, data, q)
            points.extend(frame.translation.copy() for frame in data.oMf)
        for index, carried in enumerate(frames.attachments):
            rig = self._rigs[index]
            for k, q in enumerate(carried.configurations):
                pin.framesForwardKinematics(rig.model, rig.data, q)
                base = carried.base(k)
                points.extend((base * frame).translation.copy() for frame in rig.data.oMf)
        stacked = np.array(points)
        return stacked.min(axis=0), stacked.max(axis=0)


def _base_placement(position: np.ndarray, rotation: np.ndarray) -> pin.SE3:
    """``SE3(rotation, position)`` of an attachment's base, checked."""
    translation = np.asarray(position, dtype=float)
    matrix = np.asarray(rotation, dtype=float)
    if translation.shape != (3,) or not np.all(np.isfinite(translation)):
        raise ConfigurationError("position", translation, "must be 3 finite values (m)")
    if matrix.shape == (9,):
        matrix = matrix.reshape(3, 3)
    if matrix.shape != (3, 3) or not np.all(np.isfinite(matrix)):
        raise ConfigurationError("rotation", matrix, "must be a finite 3x3 (or 9 values)")
    deviation = max(
        float(np.abs(matrix.T @ matrix - np.eye(3)).max()), abs(np.linalg.det(matrix) - 1.0)
    )
    if deviation > _ROTATION_TOLERANCE:
        raise ConfigurationError("rotation", matrix, "must be a rotation matrix")
    return pin.SE3(matrix, translation)


_JS_TYPES = {"position": "vector3", "quaternion": "quaternion", "scale": "vector3"}


def _clip(fps: float, key_times: list[float], **tracks: list[list[float]]) -> AnimationClip:
    """Build an animation clip with one track per property (``position``...)."""
    return AnimationClip(
        tracks={
            name: AnimationTrack(name, _JS_TYPES[name], frames=list(key_times), values=values)
            for name, values in tracks.items()
        },
        fps=fps,
    )


# ------------------------------------------------------------------ export


def export_replay_html(
    robot: Robot,
    log: Log,
    path: str | Path,
    environment: Environment | None = None,
    fps: float = 30.0,
    q_signal: str = "true.q",
    force_signals: tuple[str, str] | None = _DEFAULT_FORCE_SIGNALS,
    force_scale: float = DEFAULT_FORCE_SCALE,
    attachments: Sequence[Attachment] = (),
) -> Path:
    """Write an animated replay of ``log`` as one self-contained HTML file.

    The scene (robot, carried robots, obstacles, force arrow, camera framing the
    motion) and a meshcat animation sampled at ``fps`` are recorded with a
    :class:`SceneRecorder`, without a server, and written atomically with meshcat's
    viewer inlined: the file opens in a browser with no server and no network, and the
    same inputs give the same bytes.

    Args:
        robot: The robot of the run.
        log: The run; ``log[q_signal]`` is ``(N, nq)``.
        path: The HTML file to write (its folder is created).
        environment: The obstacles to draw, or None.
        fps: Animation frames per second of log time (Hz), > 0.
        q_signal: The configuration series (a mounted plant's arm: ``"true.arm.q"``).
        force_signals: ``(contact point, contact force)`` series, ``(N, 2)`` each in the
            world x-z plane (m, N); None draws no force arrow.
        force_scale: Arrow length per newton (m/N), > 0.
        attachments: Robots carried by ``robot``, each posed at every frame from its
            logged base placement and configuration (:class:`Attachment`).

    Returns:
        The path written.

    Raises:
        SignalError: A named signal (of the robot or an attachment) is not in the log.
        ConfigurationError: Wrong signal widths, NaN configurations or placements, an
            empty log, non-positive ``fps`` or ``force_scale``.
        ModelError: A robot's visual geometry cannot be loaded.
    """
    frames = _sample_log(log, robot.nq, robot.name, fps, q_signal, force_signals, attachments)
    recorder = SceneRecorder()
    viewer = Viewer(
        robot,
        environment,
        visualizer=meshcat.Visualizer(window=recorder),
        force_scale=force_scale,
        attachments=attachments,
    )
    low, high = viewer._frame_bounds(frames)
    viewer.look_at((low + high) / 2.0, max(1.0, 1.5 * float(np.linalg.norm(high - low))))
    viewer._send_animation(frames, fps)
    path = Path(path)
    atomic_write_text(path, recorder.html(title=f"interact replay: {robot.name}"))
    return path
