"""Meshcat views of a robot and its obstacles: live views of a run, log replays, HTML export.

:class:`Viewer` draws a :class:`~interact.robot.Robot` with Pinocchio's
``MeshcatVisualizer`` (the URDF's visual geometry), the simulator's obstacles (planar
ones as thin prisms extruded across the arm's vertical plane, the paper's ``(x, y)``
being world ``(x, z)``; those of a spatial scene as meshcat boxes, spheres and
cylinders), and the contact force as an arrow (from 2-value planar or 3-value spatial
signals); robots it carries (a gripper rig on its tip: :class:`Attachment`) are posed
at their logged base placements and configurations. It shows one configuration
(:meth:`Viewer.display`), steps through a :class:`~interact.log.Log` in real time
(:meth:`Viewer.replay`), or hands the whole log to the browser as a meshcat animation
(:meth:`Viewer.animate`).
:func:`export_replay_html` records that animation with a
:class:`SceneRecorder` instead of a server and writes one self-contained HTML file:
meshcat's bundled three.js viewer inlined, plus the scene's msgpack commands in base64,
replayed in order when the page loads. It needs no server and no network to open.

:class:`LiveView` draws a run while it happens, on a meshcat server on localhost (it
starts one, or connects to a running ``meshcat-server``): pass it to
``interact.run(..., viewer=view)``; it draws the robot, the carried robots, the true and
the controller's estimated contact force every ``1 / rate_hz`` s of simulated time,
skipping frames so that drawing takes at most ``max_cost`` of the run's wall time.
:class:`LiveSession` is one server that views run after run (``interact.loop.viewing``,
``interact run NAME --view``).

Importing this module needs meshcat (and its dependencies); without it the import
raises :class:`MissingDependencyError` saying what to install.
"""

from __future__ import annotations

import functools
import html
import json
import math
import sys
import time
import uuid
from base64 import b64encode
from collections.abc import Mapping, Sequence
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
    SignalError,
    check_positive,
)
from interact.sim.obstacles3d import Box, Cylinder, Plane, SpatialEnvironment, Sphere
from interact.urdf_checks import check_mesh_paths

try:
    import meshcat
    import meshcat.geometry as mg
    import umsgpack
    import zmq
    from meshcat.animation import Animation, AnimationClip, AnimationTrack
    from meshcat.commands import Delete, SetTransform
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
    "DEFAULT_MEASURED_FORCE",
    "DEFAULT_SPATIAL_MEASURED_FORCE",
    "ExtrudedOutline",
    "INFINITE_CYLINDER_LENGTH",
    "PLANE_SIZE",
    "LiveSession",
    "LiveView",
    "MissingDependencyError",
    "SceneRecorder",
    "Viewer",
    "export_replay_html",
]

DEFAULT_FORCE_SCALE = 0.01
"""Length of the force arrow per newton (m/N): a 50 N contact force draws 0.5 m."""

_DEFAULT_FORCE_SIGNALS = ("true.contact_point", "true.contact_force")
DEFAULT_MEASURED_FORCE = ("ctrl.force_magnitude", "ctrl.force_direction")
"""The hybrid controller's contact force estimate: ``R`` (N) and ``phi`` (rad)."""
DEFAULT_SPATIAL_MEASURED_FORCE = "ctrl.contact_force_world"
"""A spatial controller's contact force estimate: ``[Fx, Fy, Fz]`` on the tip (N, world)."""
PLANE_SIZE = 2.0
"""Side (m) of the square a spatial :class:`~interact.sim.obstacles3d.Plane` is drawn as."""
INFINITE_CYLINDER_LENGTH = 2.0
"""Length (m) an infinite :class:`~interact.sim.obstacles3d.Cylinder` is drawn with."""
_PLANE_THICKNESS = 0.01  # m: a Plane's square is a box this thick, its top face the surface
_VIEWER_JS = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"
_UUID_NAMESPACE = uuid.UUID("6f1d0c1e-3b7a-5d2e-9a41-0c6b1f6e7d10")
_HIDDEN_SCALE = 1e-6  # not 0: three.js inverts node matrices (normals, picking)
_OBSTACLE_COLOR = 0x9C8A6E
_FORCE_COLOR = 0xD62728
_MEASURED_COLOR = 0x1F77B4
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


def _rotation_with_axis(axis: np.ndarray, column: int) -> np.ndarray:
    """Return a rotation matrix whose column ``column`` (0, 1, 2) is the unit ``axis``.

    The next column (cyclically) is ``axis`` crossed with the world axis least aligned
    with it, normalised; the third completes a right-handed frame.
    """
    helper = np.eye(3)[int(np.argmin(np.abs(axis)))]
    across = np.cross(axis, helper)
    across /= np.linalg.norm(across)
    rotation = np.empty((3, 3))
    rotation[:, column] = axis
    rotation[:, (column + 1) % 3] = across
    rotation[:, (column + 2) % 3] = np.cross(axis, across)
    return rotation


def _placement(rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    """Return the 4x4 matrix ``[rotation | translation]``."""
    matrix = np.eye(4)
    matrix[:3, :3] = rotation
    matrix[:3, 3] = translation
    return matrix


def _spatial_obstacle_object(
    obstacle: Plane | Sphere | Cylinder | Box,
) -> tuple[mg.Geometry, np.ndarray]:
    """Meshcat geometry and world transform of a solid in space.

    A :class:`Plane`: a :data:`PLANE_SIZE` square box ``_PLANE_THICKNESS`` thick, its
    local z the plane's normal, its top face on the surface, centred below the plane's
    point. A :class:`Sphere` at its centre. A :class:`Cylinder` (meshcat's is along its
    local y) turned so that local y is the axis, centred at its centre, of its length or,
    infinite, :data:`INFINITE_CYLINDER_LENGTH`. A :class:`Box` as itself.
    """
    if isinstance(obstacle, Plane):
        below = obstacle.point - 0.5 * _PLANE_THICKNESS * obstacle.normal
        box = mg.Box([PLANE_SIZE, PLANE_SIZE, _PLANE_THICKNESS])
        return box, _placement(_rotation_with_axis(obstacle.normal, 2), below)
    if isinstance(obstacle, Sphere):
        return mg.Sphere(obstacle.radius), _placement(np.eye(3), obstacle.center)
    if isinstance(obstacle, Box):
        box = mg.Box((2.0 * obstacle.half_extents).tolist())
        return box, _placement(obstacle.rotation, obstacle.center)
    length = obstacle.length if math.isfinite(obstacle.length) else INFINITE_CYLINDER_LENGTH
    cylinder = mg.Cylinder(length, radius=obstacle.radius)
    return cylinder, _placement(_rotation_with_axis(obstacle.axis, 1), obstacle.center)


def _obstacle_object(obstacle: Any, depth: float) -> tuple[mg.Geometry, np.ndarray]:
    """Meshcat geometry and world transform of a planar or a spatial obstacle.

    A planar obstacle (one with an ``outline()`` in the paper's ``(x, y)``) is its outline
    extruded ``depth`` across the world x-z plane; a spatial one as
    :func:`_spatial_obstacle_object`.

    Raises:
        ConfigurationError: An obstacle of neither kind.
    """
    if isinstance(obstacle, Plane | Sphere | Cylinder | Box):
        return _spatial_obstacle_object(obstacle)
    outline = getattr(obstacle, "outline", None)
    if not callable(outline):
        raise ConfigurationError(
            "environment",
            f"an obstacle of type {type(obstacle).__name__}",
            "must hold obstacles the viewer can draw: planar ones with an outline() "
            "(HalfPlane, Disk, Polygon) or the spatial Plane, Sphere, Cylinder and Box",
        )
    return ExtrudedOutline(outline(), depth), _obstacle_placement(depth)


def _world_vector(values: np.ndarray) -> np.ndarray:
    """World ``[x, y, z]`` from 3 values, or from 2 of the world x-z plane: ``[x, 0, z]``.

    Works on the last axis: ``(..., 2)`` or ``(..., 3)``.
    """
    values = np.asarray(values, dtype=float)
    if values.shape[-1] == 3:
        return values
    return np.stack([values[..., 0], np.zeros(values.shape[:-1]), values[..., 1]], axis=-1)


def _checked_world(values: Any, name: str) -> np.ndarray:
    """:func:`_world_vector` of 2 or 3 values; raise ConfigurationError for other shapes."""
    array = np.asarray(values, dtype=float)
    if array.shape not in ((2,), (3,)):
        raise ConfigurationError(
            name, array.shape, "must be 2 values (world x-z plane [x, z]) or 3 (world [x, y, z])"
        )
    return _world_vector(array)


def _arrow_pose(
    point: np.ndarray, force: np.ndarray, scale_m_per_n: float
) -> tuple[list[float], list[float], list[float]]:
    """Position, quaternion ``[x, y, z, w]`` and scale of the force arrow's node.

    ``point`` (m) and ``force`` (N) are world ``[x, y, z]``. The arrow is drawn along its
    local +y with unit length; the node turns +y onto the force direction and stretches
    y by ``|F| * scale`` (m); its local z is world y made normal to the force (world y
    itself for a force in the x-z plane), or world x for a force along y. A zero or
    non-finite force (no contact) shrinks it to nothing at ``point`` (or the origin).
    """
    if not np.all(np.isfinite(point)):
        point = np.zeros(3)
    magnitude = float(np.linalg.norm(force)) if np.all(np.isfinite(force)) else 0.0
    if magnitude == 0.0:
        return np.asarray(point).tolist(), [0.0, 0.0, 0.0, 1.0], [_HIDDEN_SCALE] * 3
    y_axis = force / magnitude
    z_axis = np.array([0.0, 1.0, 0.0]) - y_axis[1] * y_axis
    if np.linalg.norm(z_axis) < 1e-9:
        z_axis = np.array([1.0, 0.0, 0.0])
    z_axis /= np.linalg.norm(z_axis)
    rotation = np.column_stack([np.cross(y_axis, z_axis), y_axis, z_axis])
    quaternion = pin.Quaternion(rotation).coeffs().tolist()
    return np.asarray(point).tolist(), quaternion, [1.0, magnitude * scale_m_per_n, 1.0]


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
        contact_points: ``(K, 3)`` world ``[x, y, z]`` (m), or None.
        contact_forces: ``(K, 3)`` world ``[Fx, Fy, Fz]`` (N), or None.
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
    point, force = (log[name] for name in force_signals)
    if point.shape != force.shape or point.shape not in ((len(time), 2), (len(time), 3)):
        raise ConfigurationError(
            " and ".join(force_signals),
            (point.shape, force.shape),
            "must both have shape (N, 2): world x-z plane [x, z] values, or both (N, 3): "
            "world [x, y, z] values (a spatial scene)",
        )
    return _Frames(
        times, configurations, _world_vector(point[rows]), _world_vector(force[rows]), carried
    )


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
    A mesh that resolves outside the URDF's folder and package roots is refused
    (:func:`~interact.urdf_checks.check_mesh_paths`).
    """
    check_mesh_paths(robot.urdf_path, robot.package_dirs)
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
        environment: Obstacles to draw, or None. A planar
            :class:`~interact.sim.obstacles.Environment`'s each as its outline in the world
            x-z plane extruded ``obstacle_depth`` across it (centred on y = 0); a
            :class:`~interact.sim.obstacles3d.SpatialEnvironment`'s as meshcat solids: a
            ``Plane`` as a :data:`PLANE_SIZE` square (a thin box, its top face on the
            surface, centred at the plane's point), a ``Sphere``, a ``Cylinder`` (an
            infinite one :data:`INFINITE_CYLINDER_LENGTH` long), a ``Box``, all centred
            where the obstacle says.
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
        ConfigurationError: A non-positive scale or depth, an attachment that is not
            an :class:`Attachment`, or an obstacle of a type the viewer cannot draw.
    """

    def __init__(
        self,
        robot: Robot,
        environment: Environment | SpatialEnvironment | None = None,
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
        obstacles = environment.obstacles if environment is not None else ()
        drawn = [_obstacle_object(obstacle, depth) for obstacle in obstacles]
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
        for index, (obstacle, (geometry, placement)) in enumerate(
            zip(obstacles, drawn, strict=True)
        ):
            node = visualizer[f"obstacles/{index}_{type(obstacle).__name__.lower()}"]
            node.set_object(geometry, mg.MeshPhongMaterial(color=_OBSTACLE_COLOR))
            node.set_transform(placement)
        self._arrow = _add_arrow(visualizer["forces/contact"], _FORCE_COLOR)
        self.show_force(np.zeros(3), np.zeros(3))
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

    def show_force(self, point: np.ndarray, force: np.ndarray) -> None:
        """Draw the contact force (N) as an arrow from its point (m).

        Both are 2 values ``[x, z]`` in the world x-z plane (the paper's ``(x, y)``), or
        3 values ``[x, y, z]`` in the world (a spatial scene). A zero or non-finite force
        hides the arrow.

        Raises:
            ConfigurationError: Neither 2 nor 3 values.
        """
        pose = _arrow_pose(
            _checked_world(point, "point"), _checked_world(force, "force"), self._force_scale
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
                the world x-z plane or ``(N, 3)`` in the world (a spatial scene) (m, N);
                None draws no force arrow.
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
            self.show_force(np.zeros(3), np.zeros(3))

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


def _add_arrow(node: meshcat.Visualizer, color: int) -> meshcat.Visualizer:
    """Draw a unit arrow along the local +y of ``node`` (a shaft and a cone); return it."""
    material = mg.MeshPhongMaterial(color=color)
    node["shaft"].set_object(mg.Cylinder(0.8, radius=0.008), material)
    node["shaft"].set_transform(_transform([0.0, 0.4, 0.0], [0, 0, 0, 1], [1, 1, 1]))
    node["head"].set_object(mg.Cylinder(0.2, radiusTop=0.0, radiusBottom=0.02), material)
    node["head"].set_transform(_transform([0.0, 0.9, 0.0], [0, 0, 0, 1], [1, 1, 1]))
    return node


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


# ------------------------------------------------------------------ live views


_SIGNAL_SOURCES = {"true.": 0, "obs.": 1, "ctrl.": 2}
# How long a live view waits for its meshcat server's reply before giving up on it (ms).
_SERVER_TIMEOUT_MS = 10_000
_PROBE_TIMEOUT_MS = 5_000


def _signal_source(name: str, argument: str) -> tuple[int, str]:
    """Split a log signal name: 0, 1, 2 (truth, observation, diagnostics) and its key."""
    if isinstance(name, str):
        for prefix, source in _SIGNAL_SOURCES.items():
            if name.startswith(prefix) and len(name) > len(prefix):
                return source, name[len(prefix) :]
    raise ConfigurationError(
        argument, name, "must be a log signal name: 'true.<name>', 'obs.<name>' or 'ctrl.<name>'"
    )


# msgpack of a set_transform's 16 floats: an array16 header, then each a float 64 (0xcb)
# big-endian, as umsgpack packs Python floats.
_MATRIX_HEADER = b"\xdc\x00\x10"
_FLOAT64 = np.dtype([("tag", "u1"), ("value", ">f8")])


def _packed_transform(path: str, matrix: np.ndarray) -> bytes:
    """Return ``umsgpack.packb(SetTransform(matrix, path).lower())``, 10 times faster.

    meshcat's lowering makes a list of 16 numpy floats that umsgpack packs one at a
    time in Python: the larger part of a live frame's cost. The bytes are the same
    (``{"type", "path", "matrix"}`` in that order, the matrix column-major).
    """
    values = np.empty(16, dtype=_FLOAT64)
    values["tag"] = 0xCB
    values["value"] = matrix.T.reshape(16)
    return _transform_head(path) + values.tobytes()


@functools.lru_cache(maxsize=4096)
def _transform_head(path: str) -> bytes:
    """Return the msgpack of a set_transform up to its matrix's values (one per node)."""
    head = umsgpack.packb({"type": "set_transform", "path": path, "matrix": []})
    return bytes(head[:-1]) + _MATRIX_HEADER


class _LiveWindow:
    """The meshcat window of a live view: no repeated transforms, no waiting per command.

    Each command to a meshcat server is one round trip to a Python process (0.3 to 1 ms
    on a loaded 2-core machine). A live frame sends one per visual object and arrow, and
    most (the base, a hidden arrow, a robot at rest) do not move between frames: a
    ``set_transform`` repeating a node's last matrix is dropped. The others go out on a
    ZMQ DEALER socket of their own, without waiting for each reply; :meth:`flush` (at
    the end of each frame) collects the replies, so a frame costs one round trip plus the
    server's work. A window without a server (a :class:`SceneRecorder`) gets every
    command directly. Other look-ups (``web_url``...) go to the wrapped window.
    """

    def __init__(self, window: Any):
        self.window = window
        self._last: dict[str, bytes] = {}
        self._pending = 0
        self._socket = None
        url = getattr(window, "zmq_url", None)
        if url is not None:
            self._socket = window.context.socket(zmq.DEALER)
            self._socket.setsockopt(zmq.RCVTIMEO, _SERVER_TIMEOUT_MS)
            self._socket.setsockopt(zmq.SNDTIMEO, _SERVER_TIMEOUT_MS)
            self._socket.setsockopt(zmq.LINGER, 0)
            self._socket.connect(url)

    def send(self, command: Any) -> None:
        """Send ``command``, unless it sets a node to the transform it already has."""
        transform = isinstance(command, SetTransform)
        if transform:
            path = command.path.lower()
            matrix = np.asarray(command.matrix, dtype=float)
            key = matrix.tobytes()
            if self._last.get(path) == key:
                return
            self._last[path] = key
        elif isinstance(command, Delete):
            self._last.clear()
        if self._socket is None:
            self.window.send(command)
            return
        if transform:
            kind, packed = b"set_transform", _packed_transform(path, matrix)
        else:
            data = command.lower()
            kind, path, packed = data["type"].encode(), data["path"], umsgpack.packb(data)
        self._socket.send_multipart([b"", kind, path.encode(), packed])
        self._pending += 1

    def flush(self) -> None:
        """Wait for the server's reply to every command sent (``zmq.Again`` on a timeout)."""
        while self._pending:
            reply = self._socket.recv_multipart() if self._socket is not None else [b"", b"ok"]
            self._pending -= 1
            if reply[-1] != b"ok":
                raise InteractError(f"the meshcat server refused a command: {reply[-1]!r}")

    def get_scene(self) -> str:
        """Return the server's static HTML of the scene, once every command has arrived."""
        self.flush()
        return str(self.window.get_scene())

    def close(self) -> None:
        """Close this window's own socket (the wrapped window stays usable)."""
        if self._socket is not None:
            self._socket.close()
            self._socket = None
            self._pending = 0

    def __getattr__(self, name: str) -> Any:
        return getattr(self.window, name)


def _meshcat_visualizer(zmq_url: str | None, open: bool) -> tuple[meshcat.Visualizer, Any]:
    """Return a visualizer on a new local meshcat server (and its process), or on ``zmq_url``.

    A given address is asked for its page first, with a timeout: meshcat itself would
    wait forever for a server that is not there.

    Raises:
        ConfigurationError: ``zmq_url`` is no ZMQ address, or no server answers there.
        RuntimeError: meshcat could not start its server.
    """
    if zmq_url is not None:
        probe: zmq.Socket[bytes] = zmq.Context.instance().socket(zmq.REQ)
        probe.setsockopt(zmq.LINGER, 0)
        probe.setsockopt(zmq.RCVTIMEO, _PROBE_TIMEOUT_MS)
        try:
            probe.connect(zmq_url)
            probe.send(b"url")
            probe.recv()
        except zmq.Again:
            raise ConfigurationError(
                "zmq_url",
                zmq_url,
                f"no meshcat server answered within {_PROBE_TIMEOUT_MS / 1e3:g} s "
                "(start one with meshcat-server, or give no address to start one here)",
            ) from None
        except zmq.ZMQError as error:
            raise ConfigurationError(
                "zmq_url", zmq_url, f"is not a ZMQ address such as tcp://127.0.0.1:6000 ({error})"
            ) from None
        finally:
            probe.close()
    visualizer = meshcat.Visualizer(zmq_url=zmq_url)
    if open:
        visualizer.open()
    return visualizer, visualizer.window.server_proc


def _measured_force_xz(magnitude: float, direction: float) -> np.ndarray:
    """Return the force on the tip ``-R [sin phi, cos phi]`` (N, world ``[Fx, Fz]``).

    ``R`` and ``phi`` as the hybrid controller estimates them (seed 004 eq 7-9,
    :mod:`interact.estimation.contact`): the tip pushes along ``[sin phi, cos phi]`` in
    the paper's ``(x, y)``, the world's ``(x, z)``; the surface pushes back.
    """
    return -float(magnitude) * np.array([math.sin(direction), math.cos(direction)])


class LiveView:
    """A meshcat scene drawn while a run happens: ``interact.run(..., viewer=view)``.

    The scene is a :class:`Viewer`'s (the robot, its obstacles, the carried robots, the
    true contact force as a red arrow) plus a blue arrow: the contact force the
    controller estimates. The loop calls :meth:`due` every control period and
    :meth:`update` when it says yes (the :class:`interact.loop.LiveViewer` protocol):
    a frame is drawn at the first control instant at or after each ``t0 + k / rate_hz``
    of simulated time, and at the run's last instant. Drawing is not free: the server,
    a Python process, handles each moving object's transform in some 0.15 ms, and a
    frame of the SMART3-S2 costs about 4 ms of wall time on a 2-core machine, while the
    arm simulates a second in 0.1-0.2 s. So a due frame is skipped (counted in
    :attr:`skipped`) when drawing it, at the last frame's cost, would take the time spent
    drawing past ``max_cost`` of the wall time since the run started: drawing takes at
    most that share of the run's wall time, which slows the run by about
    ``1 / (1 - max_cost)`` (11 % at the default 0.1, some 15 % measured with the server
    on the same two cores, ``benchmarks/bench_live_view.py``), and frames come as fast
    as the wall clock allows (some 30 per wall second here), never faster than
    ``rate_hz`` of simulated time. ``max_cost=None`` draws every due frame.

    Signals are named as in the :class:`~interact.log.Log`: ``"true.<name>"`` from the
    plant's truth, ``"obs.<name>"`` from the observation, ``"ctrl.<name>"`` from the
    controller's diagnostics. A named signal that is missing raises
    :class:`~interact.errors.SignalError` at the first frame; a non-finite value is not
    drawn (the object keeps its last pose, an arrow hides), so a diverging run still
    runs to its end.

    **The estimated force.** A wrist sensor reads a wrench in its own frame, with the
    tool's load and a bias in it; what is comparable with the true contact force is the
    controller's estimate of it. The blue arrow is ``-R [sin phi, cos phi]`` (the force
    on the tip, world ``[Fx, Fz]``) from ``measured_force = (R, phi)`` signals, by default
    the hybrid controller's ``ctrl.force_magnitude`` and ``ctrl.force_direction``
    (seed 004 eq 7-9: the tip pushes along ``[sin phi, cos phi]``), drawn from the same
    contact point as the true force. In a spatial scene (3-value contact signals) it is
    a single ``measured_force`` signal instead, the estimated force on the tip in world
    ``[Fx, Fy, Fz]``: by default :data:`DEFAULT_SPATIAL_MEASURED_FORCE` when
    :meth:`for_plant` sees a spatial plant. When the diagnostics hold no such signals (a
    joint PD, say) the arrow stays hidden.

    Args:
        robot: The robot of the run.
        environment: Its obstacles (planar or spatial, as :class:`Viewer`), or None.
        q_signal: The robot's configuration (a mounted plant's arm: ``"true.arm.q"``).
        force_signals: ``(contact point, contact force)``, each ``[x, z]`` in the world
            x-z plane (m, N) or ``[x, y, z]`` in the world (a spatial scene), or None for
            no true force (and no estimated one).
        measured_force: ``(R, phi)`` signals of the estimated force (N, rad), or one
            signal of it in world ``[Fx, Fy, Fz]`` (N), or None.
        attachments: Robots carried by ``robot``, posed from their signals (log names).
        rate_hz: Frames per second of simulated time, > 0.
        max_cost: The largest share of the run's wall time spent drawing, in (0, 1), or
            None for no limit.
        zmq_url: A running ``meshcat-server``'s ZMQ address (``tcp://127.0.0.1:6000``);
            None starts a server on localhost as a subprocess (meshcat prints its URL),
            stopped by :meth:`close` or at exit.
        open: Open the page in a web browser.
        visualizer: Draw into this ``meshcat.Visualizer`` instead (``zmq_url`` and
            ``open`` are then ignored).
        force_scale: Arrow length per newton (m/N), > 0.

    Attributes:
        frame_times: The simulated times (s) drawn in the current (or last) run.
        skipped: Due frames skipped for ``max_cost`` in that run.
        draw_time_s: Wall time (s) spent drawing in that run.

    Raises:
        ConfigurationError: A signal name without a ``true.``/``obs.``/``ctrl.`` prefix,
            a measured force without force signals, a bad rate or cost.
        ModelError: A robot's visual geometry cannot be loaded.
        RuntimeError: meshcat could not start its server.
    """

    def __init__(
        self,
        robot: Robot,
        environment: Environment | SpatialEnvironment | None = None,
        q_signal: str = "true.q",
        force_signals: tuple[str, str] | None = _DEFAULT_FORCE_SIGNALS,
        measured_force: tuple[str, str] | str | None = DEFAULT_MEASURED_FORCE,
        attachments: Sequence[Attachment] = (),
        rate_hz: float = 25.0,
        max_cost: float | None = 0.1,
        zmq_url: str | None = None,
        open: bool = False,
        visualizer: meshcat.Visualizer | None = None,
        force_scale: float = DEFAULT_FORCE_SCALE,
    ):
        self._rate = check_positive("rate_hz", rate_hz)
        if max_cost is not None and not (
            isinstance(max_cost, (int, float)) and 0.0 < max_cost < 1.0
        ):
            raise ConfigurationError("max_cost", max_cost, "must be in (0, 1), or None")
        self._max_cost = max_cost
        self._q = _signal_source(q_signal, "q_signal")
        self._forces: tuple[tuple[int, str], tuple[int, str]] | None = None
        if force_signals is not None:
            if len(force_signals) != 2:
                raise ConfigurationError(
                    "force_signals", force_signals, "must be (point_signal, force_signal) or None"
                )
            self._forces = (
                _signal_source(force_signals[0], "force_signals"),
                _signal_source(force_signals[1], "force_signals"),
            )
        # (R, phi) sources, or the one source of a world force vector.
        self._measured: tuple[tuple[int, str], ...] | None = None
        if measured_force is not None:
            if self._forces is None:
                raise ConfigurationError(
                    "measured_force", measured_force, "needs force_signals (its contact point)"
                )
            names = (measured_force,) if isinstance(measured_force, str) else measured_force
            if len(names) not in (1, 2):
                raise ConfigurationError(
                    "measured_force",
                    measured_force,
                    "must be (magnitude, direction), a world force signal, or None",
                )
            self._measured = tuple(_signal_source(name, "measured_force") for name in names)
        chosen = _check_attachments(attachments)
        self._rigs = [
            (
                _signal_source(a.q_signal, "attachments"),
                _signal_source(a.position_signal, "attachments"),
                _signal_source(a.rotation_signal, "attachments"),
            )
            for a in chosen
        ]
        self._server = None
        if visualizer is None:
            visualizer, self._server = _meshcat_visualizer(zmq_url, open)
        self._window = _LiveWindow(visualizer.window)
        drawn = meshcat.Visualizer.view_into(self._window, visualizer.path)
        self.viewer = Viewer(
            robot, environment, visualizer=drawn, force_scale=force_scale, attachments=chosen
        )
        self._force_scale = self.viewer._force_scale
        self._measured_arrow = _add_arrow(drawn["forces/measured"], _MEASURED_COLOR)
        self._show_measured(np.zeros(3), np.zeros(3))
        self._window.flush()
        self._aimed = False
        self._off = False
        self.frame_times: list[float] = []
        self.skipped = 0
        self.draw_time_s = 0.0
        self.start(0.0)

    @classmethod
    def for_plant(cls, plant: Any, **options: Any) -> LiveView:
        """Return a live view of ``plant``, its robot and signals read from the plant.

        A :class:`~interact.sim.mounted.MountedPlant` (an ``end_effector`` on an
        ``arm``): its :attr:`robot` from ``true.arm.q``, the rig as
        :meth:`Attachment.mounted`, the arm's obstacles, the forces
        ``true.arm.contact_point``/``true.arm.contact_force`` and the estimate
        ``ctrl.arm.force_magnitude``/``ctrl.arm.force_direction`` (a
        :class:`~interact.control.CompositeController`'s arm). Any other plant with a
        ``robot`` whose configuration its truth reports as ``q``: that robot, the plant's
        ``environment`` if it has one, the forces if the truth has ``contact_point`` and
        ``contact_force`` (2 values each), the estimate of :data:`DEFAULT_MEASURED_FORCE`;
        in a spatial scene (3 values each) the estimate
        :data:`DEFAULT_SPATIAL_MEASURED_FORCE` (``ctrl.arm.contact_force_world`` on a
        mounted plant).

        Args:
            plant: The plant (a wrapper such as ``FaultyPlant`` passes its attributes on).
            **options: Further :class:`LiveView` arguments; they override the above.

        Raises:
            ConfigurationError: The plant has no robot whose configuration it reports.
        """
        from interact.sim.obstacles import Environment

        robot = _plant_robot(plant)
        truth = plant.truth()
        end_effector = getattr(plant, "end_effector", None)
        mounted = end_effector is not None and hasattr(plant, "arm") and "arm.q" in truth
        prefix = "arm." if mounted else ""
        q = truth.get(prefix + "q")
        if q is None or np.shape(q) != (robot.nq,):
            raise ConfigurationError(
                "plant",
                type(plant).__name__,
                f"reports no configuration {prefix + 'q'!r} of its robot's nq={robot.nq}",
            )
        environment = getattr(plant.arm if mounted else plant, "environment", None)
        point, force = prefix + "contact_point", prefix + "contact_force"
        shape = np.shape(truth.get(point, ()))
        has_forces = shape in ((2,), (3,)) and np.shape(truth.get(force, ())) == shape
        measured: tuple[str, str] | str = (
            (
                _in_plant(DEFAULT_MEASURED_FORCE[0], prefix),
                _in_plant(DEFAULT_MEASURED_FORCE[1], prefix),
            )
            if shape == (2,)
            else _in_plant(DEFAULT_SPATIAL_MEASURED_FORCE, prefix)
        )
        scene = environment if isinstance(environment, Environment | SpatialEnvironment) else None
        defaults: dict[str, Any] = {
            "environment": scene,
            "q_signal": f"true.{prefix}q",
            "force_signals": (f"true.{point}", f"true.{force}") if has_forces else None,
            "measured_force": measured if has_forces else None,
        }
        if end_effector is not None and mounted:
            rig = end_effector.robot
            defaults["attachments"] = (Attachment.mounted(rig, plant.effector_name),)
        return cls(robot, **{**defaults, **options})

    @property
    def url(self) -> str | None:
        """The page of the meshcat server drawn on (None for a recorder)."""
        return getattr(self._window, "web_url", None)

    @property
    def visualizer(self) -> meshcat.Visualizer:
        """The ``meshcat.Visualizer`` drawn into (``static_html()`` asks the server)."""
        return self.viewer.visualizer

    @property
    def frames(self) -> int:
        """How many frames the current (or last) run drew."""
        return len(self.frame_times)

    # ------------------------------------------------------------ the protocol

    def start(self, t: float) -> None:
        """Start a run at simulated time ``t`` (s): the first frame is due at ``t``."""
        self._t0 = self._next = float(t)
        self._wall0 = time.perf_counter()
        self.frame_times = []
        self.skipped = 0
        self.draw_time_s = 0.0
        self._frame_cost = 0.0

    def due(self, t: float) -> bool:
        """Whether a frame is due at simulated time ``t`` and drawing is within its cost.

        A due frame moves the schedule to the next ``t0 + k / rate_hz`` after ``t``,
        whether it is then drawn or skipped for ``max_cost``.
        """
        if self._off or t < self._next - 1e-6 / self._rate:
            return False
        frame = math.floor((t - self._t0) * self._rate + 1e-6) + 1
        self._next = self._t0 + frame / self._rate
        if self._max_cost is not None and self.draw_time_s + self._frame_cost > self._max_cost * (
            time.perf_counter() - self._wall0
        ):
            self.skipped += 1
            return False
        return True

    def update(
        self,
        t: float,
        truth: Mapping[str, Any],
        observation: Mapping[str, Any],
        diagnostics: Mapping[str, Any],
        last: bool = False,
    ) -> None:
        """Draw the state at ``t`` (the loop's mappings, as :class:`interact.loop.LiveViewer`).

        If the server stops answering (``zmq`` times out after 10 s) the view says so on
        stderr and draws no more: the run goes on.

        Raises:
            SignalError: A named signal is not in its mapping.
            ConfigurationError: A signal of the wrong shape.
        """
        if self._off:
            return
        started = time.perf_counter()
        try:
            self._draw((truth, observation, diagnostics))
            self._window.flush()
        except zmq.ZMQError as error:
            self._off = True
            print(
                f"interact.viz.LiveView: the meshcat server at {self.url} stopped answering "
                f"({error}); the run goes on without the live view",
                file=sys.stderr,
            )
            return
        self._frame_cost = time.perf_counter() - started
        self.draw_time_s += self._frame_cost
        self.frame_times.append(float(t))

    def close(self) -> None:
        """Draw no more; stop the meshcat server this view started (if it started one)."""
        self._off = True
        self._window.close()
        server, self._server = self._server, None
        if server is not None and server.poll() is None:
            server.kill()
            server.wait()

    def __enter__(self) -> LiveView:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------ drawing

    def _draw(self, sources: tuple[Mapping[str, Any], ...]) -> None:
        viewer = self.viewer
        q = self._value(sources, self._q, (viewer._robot.nq,))
        finite_q = bool(np.all(np.isfinite(q)))
        if finite_q:
            viewer._viz.display(q)
        rigs = []
        for index, (q_source, position_source, rotation_source) in enumerate(self._rigs):
            rig_q = self._value(sources, q_source, (viewer._attachments[index].robot.nq,))
            position = self._value(sources, position_source, (3,))
            rotation = np.asarray(self._value(sources, rotation_source, None), dtype=float)
            if rotation.shape == (9,):
                rotation = rotation.reshape(3, 3)
            if rotation.shape != (3, 3):
                raise ConfigurationError(
                    self._name(rotation_source), rotation.shape, "must be 3x3 (or 9 values)"
                )
            if all(np.all(np.isfinite(v)) for v in (rig_q, position, rotation)):
                base = _base_placement(position, rotation)
                viewer._place_rig(index, rig_q, base)
                rigs.append(_AttachmentFrames(rig_q[None], position[None], rotation[None]))
        if self._forces is not None:
            point = self._world_value(sources, self._forces[0])
            viewer.show_force(point, self._world_value(sources, self._forces[1]))
            self._show_measured(point, self._measured_force(sources))
        if not self._aimed and finite_q and len(rigs) == len(self._rigs):
            self._aimed = True
            frames = _Frames(np.zeros(1), q[None], None, None, tuple(rigs))
            low, high = viewer._frame_bounds(frames)
            viewer.look_at((low + high) / 2.0, max(1.0, 1.5 * float(np.linalg.norm(high - low))))

    def _measured_force(self, sources: tuple[Mapping[str, Any], ...]) -> np.ndarray:
        """Return the estimated force, world ``[Fx, Fy, Fz]`` (N); zero if not reported."""
        if self._measured is None:
            return np.zeros(3)
        values: list[Any] = [sources[source].get(key) for source, key in self._measured]
        if any(value is None for value in values):
            return np.zeros(3)
        if len(values) == 1:
            return _checked_world(values[0], self._name(self._measured[0]))
        magnitude, direction = values
        return _world_vector(_measured_force_xz(float(magnitude), float(direction)))

    def _show_measured(self, point: np.ndarray, force: np.ndarray) -> None:
        """Draw the estimated force (world ``[x, y, z]``) from ``point`` (world, m)."""
        pose = _arrow_pose(point, force, self._force_scale)
        self._measured_arrow.set_transform(_transform(*pose))

    def _world_value(
        self, sources: tuple[Mapping[str, Any], ...], source: tuple[int, str]
    ) -> np.ndarray:
        """Return a signal of 2 (world x-z plane) or 3 (world) values as world ``[x, y, z]``."""
        return _checked_world(self._value(sources, source, None), self._name(source))

    @staticmethod
    def _name(source: tuple[int, str]) -> str:
        return ("true.", "obs.", "ctrl.")[source[0]] + source[1]

    def _value(
        self,
        sources: tuple[Mapping[str, Any], ...],
        source: tuple[int, str],
        shape: tuple[int, ...] | None,
    ) -> np.ndarray:
        """Return the value of a signal, checked to have ``shape`` (None: any)."""
        mapping = sources[source[0]]
        try:
            value = np.asarray(mapping[source[1]], dtype=float)
        except KeyError:
            prefix = ("true.", "obs.", "ctrl.")[source[0]]
            raise SignalError(self._name(source), [prefix + name for name in mapping]) from None
        if shape is not None and value.shape != shape:
            raise ConfigurationError(self._name(source), value.shape, f"must have shape {shape}")
        return value


class LiveSession:
    """One meshcat server that views run after run: a factory for ``interact.loop.viewing``.

    ``with interact.loop.viewing(LiveSession()): ...`` streams every run of the block:
    at each run's start the session builds :meth:`LiveView.for_plant` of its plant, on
    the one server, clearing the scene first (a running server's old scene too), or keeps
    the previous run's view when the plant draws the same robot, rig and obstacles (a new
    run restarts its frames). A plant
    it cannot draw (no robot reporting its configuration) runs unviewed, said once on
    stderr. ``interact run NAME --view`` uses one for the showcase seed.

    Args:
        zmq_url: A running ``meshcat-server``'s ZMQ address; None starts one on
            localhost (stopped by :meth:`close` or at exit).
        open: Open the page in a web browser.
        visualizer: Draw into this ``meshcat.Visualizer`` instead.
        **options: :class:`LiveView` arguments for every view (``rate_hz``,
            ``max_cost``, ``force_scale``...).

    Attributes:
        views: The views built, in order (one per change of scene).
        runs: How many runs were handed a view.

    Raises:
        RuntimeError: meshcat could not start its server.
    """

    def __init__(
        self,
        zmq_url: str | None = None,
        open: bool = False,
        visualizer: meshcat.Visualizer | None = None,
        **options: Any,
    ):
        self._server = None
        if visualizer is None:
            visualizer, self._server = _meshcat_visualizer(zmq_url, open)
        self.visualizer = visualizer
        self._options = options
        self._key: tuple[Any, ...] | None = None
        self._refused: set[str] = set()
        self.views: list[LiveView] = []
        self.runs = 0

    @property
    def url(self) -> str | None:
        """The page of the meshcat server."""
        return getattr(self.visualizer.window, "web_url", None)

    def __call__(self, plant: Any) -> LiveView | None:
        """Return the view of a run on ``plant`` (None if it cannot be drawn)."""
        try:
            probe = _scene_key(plant)
        except ConfigurationError as error:
            kind = type(plant).__name__
            if kind not in self._refused:
                self._refused.add(kind)
                print(f"live view: not drawing runs on {kind}: {error}", file=sys.stderr)
            return None
        if probe != self._key or not self.views:
            if self.views:
                self.views[-1].close()
            self.visualizer.delete()  # the previous run's scene, or a server's old one
            self.views.append(
                LiveView.for_plant(plant, visualizer=self.visualizer, **self._options)
            )
            self._key = probe
        self.runs += 1
        return self.views[-1]

    def close(self) -> None:
        """Close the views; stop the meshcat server this session started (if it did)."""
        for view in self.views:
            view.close()
        server, self._server = self._server, None
        if server is not None and server.poll() is None:
            server.kill()
            server.wait()

    def __enter__(self) -> LiveSession:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _scene_key(plant: Any) -> tuple[Any, ...]:
    """Return what a plant's live view draws (robot, rig, obstacles) as a comparable key.

    Raises:
        ConfigurationError: The plant has no robot to draw.
    """
    robot = _plant_robot(plant)
    end_effector = getattr(plant, "end_effector", None)
    rig = getattr(end_effector, "robot", None)
    holder = getattr(plant, "arm", plant) if end_effector is not None else plant
    environment = getattr(holder, "environment", None)
    obstacles = tuple(_obstacle_key(o) for o in getattr(environment, "obstacles", ()))
    return (
        type(plant).__name__,
        robot.name,
        str(robot.urdf_path),
        robot.nq,
        None if rig is None else (rig.name, str(rig.urdf_path)),
        obstacles,
    )


def _obstacle_key(obstacle: Any) -> tuple[str, bytes]:
    """Return an obstacle's type and geometry (a spatial one's parameters, or outline)."""
    outline = getattr(obstacle, "outline", None)
    if isinstance(obstacle, Plane | Sphere | Cylinder | Box):
        geometry = obstacle.encode()[1]
    elif callable(outline):
        geometry = np.asarray(outline(), dtype=float)
    else:  # the view refuses it (Viewer), with the types it can draw
        geometry = np.empty(0)
    return type(obstacle).__name__, geometry.tobytes()


def _in_plant(name: str, prefix: str) -> str:
    """Return the ``ctrl.`` signal ``name`` of a plant part's controller (``"arm."``)."""
    return f"ctrl.{prefix}{name[len('ctrl.') :]}"


def _plant_robot(plant: Any) -> Robot:
    """Return ``plant.robot``, or raise ConfigurationError if it is not an interact Robot."""
    from interact.robot import Robot

    robot = getattr(plant, "robot", None)
    if not isinstance(robot, Robot):
        raise ConfigurationError(
            "plant", type(plant).__name__, "has no robot (an interact.Robot) to draw"
        )
    return robot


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
        environment: The obstacles to draw (planar or spatial, as :class:`Viewer`), or None.
        fps: Animation frames per second of log time (Hz), > 0.
        q_signal: The configuration series (a mounted plant's arm: ``"true.arm.q"``).
        force_signals: ``(contact point, contact force)`` series, ``(N, 2)`` each in the
            world x-z plane or ``(N, 3)`` each in the world (a spatial run's
            ``true.contact_point`` and ``true.contact_force``) (m, N); None draws no force
            arrow.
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
