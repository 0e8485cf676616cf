"""6-axis contact estimation on a tool of known shape (seed 004 eq 7-9 generalised).

Frames and units: everything is in the sensor frame unless a method says ``world``;
forces in N, torques in N m about the sensor origin, lengths in m.

Input: the compensated wrench ``[f; tau]`` (eq 6, e.g. from
:meth:`~interact.estimation.spatial_tip_dynamics.SpatialTipDynamics.compensate`), the
wrench the environment exerts on the tool. A single point contact at ``p`` with no
contact torque gives ``tau = p x f``, so ``p`` lies on the line of action

    { p0 + s u },   p0 = (f x tau) / |f|^2,   u = f / |f|

(the point of the line nearest the sensor origin; a torque component along ``f``, which
no point force makes, is left unexplained). Eq 8-9 of seed 004 are this line met by the
tip's axis in the plane; here it is met by the tool's surface: a :class:`BallTip` (a
sphere) or a :class:`Wheel` (the rim of a disk or cylinder).

Conventions: ``normal`` is the tool's outward unit surface normal at ``p`` (from the
tool into the environment, the direction the tool pushes). A pure normal push of
magnitude ``R`` is ``f = -R normal``: eq 7's ``f = -R [sin phi', cos phi']``, with
``normal = [sin phi', cos phi', 0]``. Friction tilts ``f`` inside its cone about
``-normal``; ``p`` is still exact, and ``normal`` is the surface normal at ``p``, not
``-u``. Of the line's two crossings of the surface the contact is the one where the line,
followed along ``+f``, enters the tool: there ``f . normal < 0``, a push. At the exit
``f . normal > 0``, a pull, which a unilateral contact cannot make; so a pulling force is
read as a push where its line enters the tool.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, Protocol

import numpy as np
import pinocchio as pin

from interact._small import cross3
from interact.errors import ConfigurationError, check_nonnegative, check_positive

__all__ = [
    "BallTip",
    "ContactStatus",
    "SpatialContactEstimate",
    "ToolSurface",
    "Wheel",
    "spatial_contact_from_wrench",
]

ContactStatus = Literal["contact", "missed", "none"]
_PARALLEL = 1e-18  # |u_perp|^2 below which a line is taken as parallel to a wheel's axis


def _vector3(name: str, value: object) -> np.ndarray:
    vector = np.array(value, dtype=float).reshape(-1)
    if vector.shape != (3,) or not np.all(np.isfinite(vector)):
        raise ConfigurationError(name, value, "must be 3 finite numbers (sensor frame)")
    vector.flags.writeable = False
    return vector


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Return ``a x b`` of 3-vectors (:func:`cross3`: as ``numpy.cross`` computes it)."""
    return np.array(cross3(a.tolist(), b.tolist()))


def _norm(vector: np.ndarray) -> float:
    """Return ``|v|`` as ``numpy.linalg.norm`` computes it, ``sqrt(v . v)``."""
    return math.sqrt(float(vector.dot(vector)))


def _unit_perpendicular(axis: np.ndarray) -> np.ndarray:
    """Return a unit vector perpendicular to the unit vector ``axis``."""
    helper = np.eye(3)[int(np.argmin(np.abs(axis)))]
    perpendicular = np.cross(axis, helper)
    return perpendicular / np.linalg.norm(perpendicular)


class ToolSurface(Protocol):
    """A tool surface that a line of action can be intersected with (sensor frame)."""

    @property
    def centre(self) -> np.ndarray:
        """The tool's reference point (m), the point reported when there is no contact."""
        ...

    def intersect_line(
        self, point: np.ndarray, direction: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, bool]:
        """``(p, n, hit)`` for the line ``point + s direction``, ``direction`` a unit vector.

        ``hit``: the line meets the surface and ``p`` is where it enters, followed along
        ``+direction``; else ``p`` is a nearby surface point (see each tool). ``n`` is the
        outward unit normal at ``p``.
        """
        ...


@dataclass(frozen=True)
class BallTip:
    """A spherical tip: radius ``radius`` (m) about ``centre`` (m, sensor frame).

    Raises:
        ConfigurationError: A centre that is not 3 finite numbers, a radius not > 0.
    """

    centre: np.ndarray
    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "centre", _vector3("centre", self.centre))
        object.__setattr__(self, "radius", check_positive("radius", self.radius))

    def intersect_line(
        self, point: np.ndarray, direction: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, bool]:
        """Entry point of the line into the sphere, the first root of ``|x - c|^2 = r^2``.

        A line that misses the sphere gives the surface point nearest to it (``hit`` False).
        """
        closest = point - self.centre
        closest = closest - (direction @ closest) * direction  # nearest approach to c
        distance = _norm(closest)
        if distance <= self.radius:
            relative = closest - math.sqrt(self.radius**2 - distance**2) * direction
            normal = relative / self.radius
            return self.centre + relative, normal, True
        normal = closest / distance
        return self.centre + self.radius * normal, normal, False


@dataclass(frozen=True)
class Wheel:
    """A wheel: a disk or cylinder of radius ``radius`` (m) about the axis through ``centre``.

    Contact is on its rim, the cylinder ``|x_perp| = radius`` for axial offsets
    ``|h| <= half_width`` from the centre plane (0 for a thin disk: then only a line in
    the centre plane, up to rounding, meets the rim). ``axis`` is normalised.

    Raises:
        ConfigurationError: A centre or axis that is not 3 finite numbers, a zero axis, a
            radius not > 0, a half width < 0.
    """

    centre: np.ndarray
    axis: np.ndarray
    radius: float
    half_width: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "centre", _vector3("centre", self.centre))
        axis = np.array(_vector3("axis", self.axis))
        norm = float(np.linalg.norm(axis))
        if norm == 0.0:
            raise ConfigurationError("axis", self.axis, "must be a non-zero vector")
        axis /= norm
        axis.flags.writeable = False
        object.__setattr__(self, "axis", axis)
        object.__setattr__(self, "radius", check_positive("radius", self.radius))
        object.__setattr__(self, "half_width", check_nonnegative("half_width", self.half_width))

    def intersect_line(
        self, point: np.ndarray, direction: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, bool]:
        """Entry point of the line into the rim's cylinder (a quadratic across the axis).

        ``hit`` is False when the line passes outside the cylinder, runs parallel to the
        axis, or enters it beyond ``half_width``; then the point is the rim point at the
        entry (or the line's nearest approach to the axis), its offset clamped to the rim.
        """
        axis, radius = self.axis, self.radius
        relative = point - self.centre
        across = direction - (direction @ axis) * axis
        speed_sq = float(across @ across)
        if speed_sq < _PARALLEL:
            relative = relative - (direction @ relative) * direction  # nearest to c
            hit = False
        else:
            relative = relative - ((relative @ across) / speed_sq) * direction
            radial = relative - (relative @ axis) * axis  # nearest approach to the axis
            distance_sq = float(radial @ radial)
            hit = distance_sq <= radius**2
            if hit:
                relative = relative - math.sqrt((radius**2 - distance_sq) / speed_sq) * direction
        offset = float(relative @ axis)
        radial = relative - offset * axis
        length = float(np.linalg.norm(radial))
        normal = radial / length if length > 0.0 else _unit_perpendicular(axis)
        if abs(offset) > self.half_width:
            hit = False
            offset = math.copysign(self.half_width, offset)
        return self.centre + radius * normal + offset * axis, normal, hit


@dataclass(frozen=True)
class SpatialContactEstimate:
    """A point contact estimated from a 6-axis wrench, in the sensor frame.

    Attributes:
        force: ``f_c`` (N), the force the environment exerts on the tool.
        point: ``p`` (m), the contact point on the tool's surface.
        normal: The outward unit surface normal at ``p``; zeros when ``status`` is
            ``"none"``.
        magnitude: ``|f_c|`` (N), eq 9's ``R``.
        status: ``"contact"``: the line of action meets the surface at ``point``;
            ``"missed"``: it does not (noise, a contact torque, a wrong tool model), and
            ``point`` is the nearby surface point each tool documents; ``"none"``:
            ``magnitude`` is below the threshold, no contact, ``point`` is the tool's
            centre.
        unexplained_torque: ``|tau - p x f_c|`` (N m): 0 for a noise-free point contact.
    """

    force: np.ndarray
    point: np.ndarray
    normal: np.ndarray
    magnitude: float
    status: ContactStatus
    unexplained_torque: float

    @property
    def in_contact(self) -> bool:
        """Whether a contact force was seen (``status`` is not ``"none"``)."""
        return self.status != "none"

    @property
    def normal_force(self) -> float:
        """``-f_c . normal`` (N): the push along the normal, > 0 for a compressive contact."""
        return -float(self.force @ self.normal)

    def world_point(self, sensor_pose: pin.SE3) -> np.ndarray:
        """``p`` in the world (m), given the sensor frame's placement ``oMs``."""
        return np.asarray(sensor_pose.act(self.point))

    def world_normal(self, sensor_pose: pin.SE3) -> np.ndarray:
        """Return the normal in world axes, given ``oMs``."""
        return sensor_pose.rotation @ self.normal

    def world_force(self, sensor_pose: pin.SE3) -> np.ndarray:
        """``f_c`` in world axes (N), given ``oMs``."""
        return sensor_pose.rotation @ self.force


def spatial_contact_from_wrench(
    wrench_in_sensor: np.ndarray, tool: ToolSurface, min_force: float = 1e-6
) -> SpatialContactEstimate:
    """Contact force, point and normal from a compensated 6-axis wrench (eq 8-9 in space).

    Args:
        wrench_in_sensor: ``[f_x, f_y, f_z, tau_x, tau_y, tau_z]`` (N, N m), compensated
            (eq 6), in the sensor frame about its origin.
        tool: The tool's surface in the sensor frame, a :class:`BallTip` or a :class:`Wheel`.
        min_force: ``|f|`` (N) below which there is no contact (the line of action is
            then lost in noise; set it above the sensor's noise), >= 0.

    Raises:
        ConfigurationError: A wrench that is not 6 finite numbers (hold the last good
            sample, e.g. with :class:`~interact.estimation.SampleGate`), a negative
            ``min_force``.
    """
    wrench = np.asarray(wrench_in_sensor, dtype=float)
    if wrench.shape != (6,) or not np.isfinite(wrench).all():
        raise ConfigurationError(
            "wrench_in_sensor",
            wrench_in_sensor,
            "must be 6 finite numbers [f (N); tau (N m)]; gate faulty samples first",
        )
    threshold = check_nonnegative("min_force", min_force)
    force, torque = wrench[:3], wrench[3:]
    magnitude = _norm(force)
    status: ContactStatus
    if magnitude <= threshold:
        point, normal, status = tool.centre, np.zeros(3), "none"
    else:
        direction = force / magnitude
        # seed 004 eq 8-9 generalised: the line of action {p : p x f = tau} = {p0 + s f}
        line_point = _cross(force, torque) / magnitude**2
        point, normal, hit = tool.intersect_line(line_point, direction)
        status = "contact" if hit else "missed"
    unexplained = _norm(torque - _cross(point, force))
    return SpatialContactEstimate(force.copy(), point, normal, magnitude, status, unexplained)
