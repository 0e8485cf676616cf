"""Checks of a URDF before Pinocchio builds it, on yourdfpy's parse of the file.

Pinocchio and urdfdom accept bodies no physical object has and joints that name
nothing: a negative mass, an inertia that is not positive semi-definite or whose
principal moments break the triangle inequality ``I1 + I2 >= I3`` (no mass distribution
has them), a zero joint axis (Pinocchio normalises it to NaN), a joint whose parent or
child link does not exist. :func:`check_urdf` refuses each with a
:class:`~interact.errors.ModelError` that names the link or joint, the value and the
rule. A link without ``<inertial>`` (a massless frame link, as example-robot-data's
robots have) is valid.

:func:`check_mesh_paths` confines a URDF's visual meshes to its own folder and its
``package://`` roots, so that a replay built from a shared URDF never embeds an
arbitrary file of the disk.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yourdfpy

from interact.errors import ModelError

__all__ = ["check_mesh_paths", "check_urdf", "parse_urdf"]

_MOVING_JOINTS = {"revolute", "continuous", "prismatic"}
_RELATIVE_TOLERANCE = 1e-9  # of the largest principal moment, for PSD and triangle checks


def parse_urdf(path: str | Path) -> Any:
    """Return yourdfpy's model of ``path`` (no meshes loaded, no scene graph).

    Raises:
        ModelError: yourdfpy cannot parse the file.
    """
    try:
        return yourdfpy.URDF.load(
            str(path),
            build_scene_graph=False,
            build_collision_scene_graph=False,
            load_meshes=False,
            load_collision_meshes=False,
        )
    except Exception as error:  # yourdfpy raises whatever its XML reading meets
        raise ModelError(f"yourdfpy cannot parse URDF {str(path)!r}: {error}", str(path)) from None


def check_urdf(path: str | Path) -> None:
    """Refuse a URDF whose bodies are not physical or whose joints name no link.

    Raises:
        ModelError: The first offending link or joint, its value and the rule.
    """
    robot = parse_urdf(path).robot
    for link in robot.links:
        if link.inertial is not None:
            _check_inertial(path, link.name, link.inertial)
    links = {link.name for link in robot.links}
    for joint in robot.joints:
        _check_joint(path, joint, links)


def _check_inertial(path: str | Path, link: str, inertial: Any) -> None:
    where = f"URDF {str(path)!r}, link {link!r}"
    mass = inertial.mass
    if mass is None or not np.isfinite(mass) or mass < 0.0:
        raise ModelError(f"{where}: mass {mass} kg; a mass must be finite and >= 0", mass)
    if inertial.origin is not None and not np.all(np.isfinite(inertial.origin)):
        raise ModelError(f"{where}: the inertial origin is not finite", inertial.origin.tolist())
    inertia = np.zeros((3, 3)) if inertial.inertia is None else np.asarray(inertial.inertia)
    if not np.all(np.isfinite(inertia)):
        raise ModelError(f"{where}: the inertia is not finite", inertia.tolist())
    moments = np.linalg.eigvalsh(inertia)
    tolerance = _RELATIVE_TOLERANCE * max(float(np.max(np.abs(moments))), 1e-12)
    if moments[0] < -tolerance:
        raise ModelError(
            f"{where}: inertia with principal moments {moments.tolist()} kg m^2; an "
            "inertia must be positive semi-definite",
            inertia.tolist(),
        )
    for a, b, c in itertools.permutations(moments):
        if a + b < c - tolerance:
            raise ModelError(
                f"{where}: principal moments {moments.tolist()} kg m^2 break the triangle "
                f"inequality ({a:g} + {b:g} < {c:g}); no mass distribution has them",
                inertia.tolist(),
            )


def _check_joint(path: str | Path, joint: Any, links: set[str]) -> None:
    where = f"URDF {str(path)!r}, joint {joint.name!r}"
    for role, name in (("parent", joint.parent), ("child", joint.child)):
        if name not in links:
            raise ModelError(
                f"{where}: its {role} link {name!r} does not exist; a joint must join two "
                "links of the file",
                name,
                links,
            )
    if joint.origin is not None and not np.all(np.isfinite(joint.origin)):
        raise ModelError(f"{where}: the joint origin is not finite", joint.origin.tolist())
    if joint.type in _MOVING_JOINTS:
        axis = np.zeros(3) if joint.axis is None else np.asarray(joint.axis, dtype=float)
        if not np.all(np.isfinite(axis)) or np.linalg.norm(axis) < 1e-12:
            raise ModelError(
                f"{where}: axis {axis.tolist()}; a {joint.type} joint needs a non-zero axis",
                axis.tolist(),
            )


# ------------------------------------------------------------------ meshes


def check_mesh_paths(path: str | Path, package_dirs: Sequence[str | Path]) -> None:
    """Refuse a visual mesh that resolves outside the URDF's folder and package roots.

    ``package://NAME/rest`` is looked up as ``D/NAME/rest`` for each ``D`` of
    ``package_dirs`` and their parents (as the visual model's builder looks it up) and
    must stay inside ``D/NAME``; a plain or ``file://`` path, relative to the URDF's
    folder, must stay inside that folder or one of ``package_dirs``.
    Symbolic links and ``..`` are resolved first. A mesh found nowhere is left to the
    model builder, which reports it missing.

    Raises:
        ModelError: The link, the mesh's file name and where it resolves.
    """
    urdf_folder = Path(path).resolve().parent
    roots = [Path(d).resolve() for d in package_dirs]
    for link, filename in _visual_meshes(path):
        resolved, allowed = _resolve_mesh(filename, urdf_folder, roots)
        if resolved is not None and not any(resolved.is_relative_to(a) for a in allowed):
            raise ModelError(
                f"URDF {str(path)!r}, link {link!r}: mesh {filename!r} resolves to "
                f"{str(resolved)!r}, outside the URDF's folder and its package roots; "
                "keep meshes inside them",
                filename,
            )


def _visual_meshes(path: str | Path) -> Iterator[tuple[str, str]]:
    for link in parse_urdf(path).robot.links:
        for visual in link.visuals:
            mesh = visual.geometry.mesh if visual.geometry is not None else None
            if mesh is not None and mesh.filename:
                yield link.name, mesh.filename


def _resolve_mesh(
    filename: str, urdf_folder: Path, roots: Sequence[Path]
) -> tuple[Path | None, list[Path]]:
    """Return the file a mesh name resolves to (None if nowhere) and where it may lie."""
    if filename.startswith("package://"):
        package, _, rest = filename.removeprefix("package://").partition("/")
        searched = [*roots, *(root.parent for root in roots)]
        for package_root, candidate in ((d / package, d / package / rest) for d in searched):
            if candidate.exists():
                return candidate.resolve(), [package_root.resolve()]
        return None, []
    local = Path(filename.removeprefix("file://"))
    candidate = local if local.is_absolute() else urdf_folder / local
    allowed = [urdf_folder, *roots]
    return (candidate.resolve() if candidate.exists() else None), allowed
