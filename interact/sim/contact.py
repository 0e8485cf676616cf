"""Penalty contact between the tip wheel and the obstacles.

The wheel is a circle of radius ``r`` centred on the tip frame. With ``delta`` the
penetration ``r - d`` (``d`` the signed distance of the centre to the nearest surface)
and ``n`` the outward surface normal, the normal force is the Kelvin-Voigt law
``F_n = max(0, k delta + c deltadot)`` (the clamp keeps the contact from pulling), and
an optional tangential force ``F_t = -mu F_n tanh(v_t / v_eps)`` stands for the
wheel's rolling resistance (seed 004 fits a wheel precisely to make it small, sec VII,
Assumption 4). The force acts at the contact point ``centre - r n``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from interact.errors import check_nonnegative, check_positive
from interact.sim.obstacles import Environment

__all__ = ["ContactForce", "PenaltyContact", "penalty_law"]


def penalty_law(
    stiffness: float,
    damping: float,
    radius: float,
    friction_coefficient: float,
    slip_velocity: float,
    radius_name: str,
) -> tuple[float, float, float, float, float]:
    """Check a penalty contact's parameters; return the arm kernel's law row.

    ``(k, c, r, mu, v_eps)``: stiffness (N/m, > 0), damping (N s/m, >= 0), the radius
    (m, > 0; named ``radius_name`` in errors), friction coefficient (>= 0) and slip
    velocity (m/s, > 0), the wheel's and the ball tip's alike.

    Raises:
        ConfigurationError: A parameter out of its range, named.
    """
    return (
        check_positive("stiffness", stiffness),
        check_nonnegative("damping", damping),
        check_positive(radius_name, radius),
        check_nonnegative("friction_coefficient", friction_coefficient),
        check_positive("slip_velocity", slip_velocity),
    )


@dataclass(frozen=True)
class ContactForce:
    """The contact's state at one instant, world frame (paper's x, y = world x, z).

    Attributes:
        force: Force of the obstacle on the wheel ``[Fx, Fy]`` (N).
        point: Where it acts ``[x, y]`` (m).
        normal: Outward surface normal there.
        penetration: ``delta`` (m), 0 when apart.
    """

    force: np.ndarray
    point: np.ndarray
    normal: np.ndarray
    penetration: float

    @property
    def active(self) -> bool:
        """True while the wheel touches an obstacle."""
        return self.penetration > 0.0


_NO_CONTACT_FORCE = np.zeros(2)


@dataclass(frozen=True)
class PenaltyContact:
    """Kelvin-Voigt penalty contact of a wheel on rigid obstacles.

    Args:
        stiffness: ``k`` (N/m): the series stiffness of the tip rod's bending, the
            wheel and the surface.
        damping: ``c`` (N s/m).
        wheel_radius: ``r`` (m).
        friction_coefficient: ``mu`` of the tangential (rolling-resistance) force, >= 0.
        slip_velocity: ``v_eps`` (m/s) of the tanh regularisation.
    """

    stiffness: float = 2.0e4
    damping: float = 60.0
    wheel_radius: float = 0.015
    friction_coefficient: float = 0.0
    slip_velocity: float = 1e-3

    def __post_init__(self) -> None:
        self.law()

    def law(self) -> tuple[float, float, float, float, float]:
        """``(k, c, r, mu, v_eps)``: the arm kernel's law row."""
        return penalty_law(
            self.stiffness,
            self.damping,
            self.wheel_radius,
            self.friction_coefficient,
            self.slip_velocity,
            "wheel_radius",
        )

    def evaluate(
        self, environment: Environment, center: np.ndarray, center_velocity: np.ndarray
    ) -> ContactForce:
        """Contact force on a wheel centred at ``center`` moving at ``center_velocity``.

        Args:
            environment: The obstacles.
            center: Wheel centre ``[x, y]`` (m), world.
            center_velocity: Its velocity ``[vx, vy]`` (m/s), world.
        """
        nearest = environment.closest(center, within=self.wheel_radius)
        if nearest is None or nearest.distance >= self.wheel_radius:
            return ContactForce(_NO_CONTACT_FORCE, center, np.array([0.0, 1.0]), 0.0)
        normal = nearest.normal
        penetration = self.wheel_radius - nearest.distance
        penetration_rate = -float(normal @ center_velocity)
        normal_force = max(0.0, self.stiffness * penetration + self.damping * penetration_rate)
        force = normal_force * normal
        if self.friction_coefficient > 0.0 and normal_force > 0.0:
            tangent = np.array([-normal[1], normal[0]])
            slip = float(tangent @ center_velocity)
            force = (
                force
                - self.friction_coefficient
                * normal_force
                * np.tanh(slip / self.slip_velocity)
                * tangent
            )
        point = center - self.wheel_radius * normal
        return ContactForce(force, point, normal, penetration)
