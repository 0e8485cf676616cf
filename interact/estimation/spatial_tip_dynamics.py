"""A rigid tool's load on a 6-axis sensor (seed 004 eq 4-6 in space), identified physically.

Frames and units: all vectors in the sensor frame (Pinocchio's LOCAL), about its origin;
wrenches ``[f; tau]`` (N, N m), motions ``[linear; angular]`` (m/s, rad/s; m/s^2,
rad/s^2). The sensor reads the contact wrench on the tool ``w_c`` plus the tool's own
load and a constant bias ``b`` (eq 4, ``f = f0 + fc``); from the tool's spatial
Newton-Euler equation,

    w = b - (I a_g + v x* I v) + w_c

with ``I`` the tool's spatial inertia about the sensor origin (``pin.Inertia``), ``v``
the sensor frame's spatial velocity and ``a_g = a - g`` its spatial acceleration less
gravity (``g`` resolved in the sensor frame, as ``pin.rnea`` treats gravity). The load is
linear in ``theta = [b (6); pi (10)]``, ``pi = I.toDynamicParameters() = [m, m c_x,
m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz]`` (kg, kg m, kg m^2; inertia about the
sensor origin): ``w - w_c = Phi theta``, ``Phi = [1_6, -Y(v, a_g)]``, ``Y`` from
``pin.bodyRegressor``. Eq 5 of :mod:`interact.estimation.tip_dynamics` is the ``f_x``,
``f_y``, ``tau_z`` rows of this for planar motion.

Identification is least squares (eq 5-6) kept physical: ``m > 0`` and the inertia about
the centre of mass positive semi-definite with the triangle inequalities, which together
say that the pseudo-inertia ``J(pi) = [[tr(I)/2 1_3 - I, m c], [m c^T, m]]`` is positive
semi-definite (Wensing, Kim & Slotine, IEEE RA-L 3(1), 2018). That is a linear matrix
inequality, which neither bounds nor a QP can state, and the fit is a small convex
problem (16 unknowns), so when plain least squares is not physical the same cost is
minimised over physical tools by a log-det barrier method (Boyd & Vandenberghe, Convex
Optimization, sec 11.6), which keeps ``J`` positive definite (so ``m > 0``) at every
iterate and stops with a cost within 1e-10 of the least-squares cost above the
optimum's. A physical least-squares solution is returned as it is.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from interact.errors import ConfigurationError
from interact.estimation._least_squares import channel_rms, fit_scaled
from interact.robot import Robot

__all__ = [
    "SpatialTipDynamics",
    "SpatialTipMotion",
    "identify_spatial_tip_dynamics",
    "is_physical",
    "pseudo_inertia",
    "spatial_tip_motion",
    "spatial_tip_regressor",
]

_BIAS_NAMES = ("b_fx", "b_fy", "b_fz", "b_tx", "b_ty", "b_tz")
_PI_NAMES = ("m", "m_cx", "m_cy", "m_cz", "I_xx", "I_xy", "I_yy", "I_xz", "I_yz", "I_zz")
THETA_NAMES = _BIAS_NAMES + _PI_NAMES
_LOCAL = pin.ReferenceFrame.LOCAL
_PSD_TOLERANCE = 1e-12  # of the largest eigenvalue of J: rounding
_IDENTITY6 = np.eye(6)


@dataclass(frozen=True)
class SpatialTipMotion:
    """The sensor frame's motion, for one sample or many, in the sensor frame (LOCAL).

    Attributes:
        velocity: Spatial velocity ``[v; omega]`` (m/s, rad/s), shape ``(..., 6)``.
        acceleration: Spatial (not classical) acceleration less gravity, ``a - [g; 0]``
            (m/s^2, rad/s^2), ``g`` in the sensor frame; shape ``(..., 6)``.
    """

    velocity: np.ndarray
    acceleration: np.ndarray


def spatial_tip_motion(
    robot: Robot,
    q: np.ndarray,
    dq: np.ndarray,
    ddq: np.ndarray,
    sensor_frame: str = "sensor",
    data: pin.Data | None = None,
) -> SpatialTipMotion:
    """Return the sensor frame's LOCAL velocity and acceleration less gravity, by Pinocchio.

    Gravity is the model's (``robot.model.gravity``). Accepts one sample (vectors) or
    many (arrays of shape ``(N, nq)`` and ``(N, nv)``).

    Args:
        robot: The model.
        q: Joint positions, ``(nq,)`` or ``(N, nq)``.
        dq: Joint velocities, ``(nv,)`` or ``(N, nv)``.
        ddq: Joint accelerations, same shape as ``dq``.
        sensor_frame: The measuring frame.
        data: A Pinocchio data to work in (a fresh one by default).
    """
    model, frame_id = robot.model, robot.frame_id(sensor_frame)
    data = data if data is not None else robot.make_data()
    if np.ndim(q) == 1:
        return SpatialTipMotion(*_frame_motion(model, data, frame_id, q, dq, ddq))
    q2, dq2, ddq2 = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, dq, ddq))
    velocity, acceleration = np.empty((len(q2), 6)), np.empty((len(q2), 6))
    for k in range(len(q2)):
        velocity[k], acceleration[k] = _frame_motion(model, data, frame_id, q2[k], dq2[k], ddq2[k])
    return SpatialTipMotion(velocity, acceleration)


def _frame_motion(
    model: pin.Model,
    data: pin.Data,
    frame_id: int,
    q: np.ndarray,
    dq: np.ndarray,
    ddq: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """One sample's LOCAL velocity and acceleration less gravity of frame ``frame_id``."""
    q, dq, ddq = (np.asarray(x, dtype=float) for x in (q, dq, ddq))
    pin.forwardKinematics(model, data, q, dq, ddq)
    rotation = pin.updateFramePlacement(model, data, frame_id).rotation
    velocity = np.array(pin.getFrameVelocity(model, data, frame_id, _LOCAL).vector)
    acceleration = np.array(pin.getFrameAcceleration(model, data, frame_id, _LOCAL).vector)
    acceleration[:3] -= rotation.T @ model.gravity.linear
    return velocity, acceleration


def spatial_tip_regressor(motion: SpatialTipMotion) -> np.ndarray:
    """Return ``Phi = [1_6, -Y(v, a_g)]`` ``(..., 6, 16)``: without contact, ``w = Phi theta``."""
    velocity = np.asarray(motion.velocity, dtype=float)
    acceleration = np.asarray(motion.acceleration, dtype=float)
    flat_v, flat_a = velocity.reshape(-1, 6), acceleration.reshape(-1, 6)
    regressor = np.zeros((len(flat_v), 6, 16))
    regressor[:, :, :6] = _IDENTITY6
    for k in range(len(flat_v)):
        # seed 004 eq 5 in space: I a_g + v x* I v = Y(v, a_g) pi (pin.bodyRegressor)
        regressor[k, :, 6:] = -pin.bodyRegressor(pin.Motion(flat_v[k]), pin.Motion(flat_a[k]))
    return regressor.reshape(velocity.shape[:-1] + (6, 16))


def pseudo_inertia(parameters: np.ndarray) -> np.ndarray:
    """Return the pseudo-inertia ``J = [[tr(I)/2 1_3 - I, m c], [m c^T, m]]`` (kg m^2, kg m, kg).

    Linear in ``parameters`` (``pin.Inertia.toDynamicParameters()`` order); ``J >= 0`` and
    ``m > 0`` is physical consistency (Wensing, Kim & Slotine 2018).
    """
    m, hx, hy, hz, ixx, ixy, iyy, ixz, iyz, izz = np.asarray(parameters, dtype=float)
    inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    pseudo = np.empty((4, 4))
    pseudo[:3, :3] = 0.5 * np.trace(inertia) * np.eye(3) - inertia
    pseudo[:3, 3] = pseudo[3, :3] = hx, hy, hz
    pseudo[3, 3] = m
    return pseudo


_BASIS = np.array([pseudo_inertia(row) for row in np.eye(10)])  # dJ/dpi_k, constant


def _parameters_of(pseudo: np.ndarray) -> np.ndarray:
    """Invert :func:`pseudo_inertia` (linear): ``I = tr(Sigma) 1_3 - Sigma``."""
    inertia = np.trace(pseudo[:3, :3]) * np.eye(3) - pseudo[:3, :3]
    return np.array(
        [pseudo[3, 3], *pseudo[:3, 3], inertia[0, 0], inertia[0, 1], inertia[1, 1]]
        + [inertia[0, 2], inertia[1, 2], inertia[2, 2]]
    )


def is_physical(parameters: np.ndarray) -> bool:
    """``m > 0`` and ``J(pi) >= 0`` (to rounding, 1e-12 of its largest eigenvalue)."""
    parameters = np.asarray(parameters, dtype=float)
    eigenvalues = np.linalg.eigvalsh(pseudo_inertia(parameters))
    return bool(parameters[0] > 0.0 and eigenvalues[0] >= -_PSD_TOLERANCE * eigenvalues[-1])


@dataclass(frozen=True)
class SpatialTipDynamics:
    """A physical tool model beyond a 6-axis sensor and the compensation of eq 6.

    Attributes:
        bias: ``b = [f (N); tau (N m)]``, the reading at rest without tool or contact.
        parameters: ``pi`` (``pin.Inertia.toDynamicParameters()`` order, about the sensor
            origin); physical (:func:`is_physical`).
        residual_rms: RMS of the fit residual per channel (N, N m), zeros if given.
        condition: Condition number of the column-scaled regressor (1 if given).
        constrained: Whether the physical constraint changed the least-squares result.

    Raises:
        ConfigurationError: ``bias`` or ``parameters`` of the wrong size, not finite, or
            not physical.
    """

    bias: np.ndarray
    parameters: np.ndarray
    residual_rms: np.ndarray = field(default_factory=lambda: np.zeros(6))
    condition: float = 1.0
    constrained: bool = False
    _theta: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        bias = np.asarray(self.bias, dtype=float)
        parameters = np.asarray(self.parameters, dtype=float)
        if bias.shape != (6,) or not np.all(np.isfinite(bias)):
            raise ConfigurationError("bias", self.bias, "must be 6 finite numbers [N; N m]")
        if parameters.shape != (10,) or not np.all(np.isfinite(parameters)):
            raise ConfigurationError(
                "parameters", self.parameters, "must be 10 finite numbers, toDynamicParameters()"
            )
        if not is_physical(parameters):
            raise ConfigurationError(
                "parameters", self.parameters, "must be physical: m > 0 and J(pi) >= 0"
            )
        object.__setattr__(self, "_theta", np.concatenate([bias, parameters]))

    @classmethod
    def from_inertia(
        cls, inertia: pin.Inertia, bias: np.ndarray | None = None
    ) -> SpatialTipDynamics:
        """Build a model from a ``pin.Inertia`` about the sensor origin and a bias (zeros)."""
        return cls(np.zeros(6) if bias is None else bias, inertia.toDynamicParameters())

    @property
    def inertia(self) -> pin.Inertia:
        """The tool's spatial inertia about the sensor origin."""
        return pin.Inertia.FromDynamicParameters(self.parameters)

    def predict(self, motion: SpatialTipMotion) -> np.ndarray:
        """``Phi theta``: the reading without contact (N, N m), shape ``(..., 6)``."""
        return spatial_tip_regressor(motion) @ self._theta

    def compensate(self, wrench: np.ndarray, motion: SpatialTipMotion) -> np.ndarray:
        """``w_c = w - Phi theta`` (eq 6): the contact part of readings ``(..., 6)``.

        Raises:
            ConfigurationError: A non-finite reading or motion (gate the samples first,
                e.g. with :class:`~interact.estimation.SampleGate`).
        """
        wrench = np.asarray(wrench, dtype=float)
        inputs = {"wrench": wrench, "motion.velocity": motion.velocity}
        inputs["motion.acceleration"] = motion.acceleration
        for name, value in inputs.items():
            if not np.isfinite(value).all():
                raise ConfigurationError(name, value, "must be finite; gate faulty samples first")
        return wrench - self.predict(motion)  # seed 004 eq 6


def identify_spatial_tip_dynamics(
    wrenches: np.ndarray, motion: SpatialTipMotion
) -> SpatialTipDynamics:
    """Physical least-squares ``theta`` from free-space readings (no contact), eq 5-6.

    Stacks ``w_k = Phi_k theta`` over the samples (a channel of a sample whose reading, or
    whose motion, is not finite is skipped) and solves it with each column scaled to unit
    norm. If the solution is not physical, the same cost is minimised over physical tools
    (see the module's docstring), started from the solution's ``J`` with its eigenvalues
    raised to a small positive floor, and ``constrained`` is True.

    Args:
        wrenches: Sensor readings ``(N, 6)`` (N, N m), taken in free space.
        motion: The matching motion samples, ``(N, 6)`` each.

    Raises:
        ConfigurationError: Shapes that do not match, fewer than 16 finite readings, or an
            excitation too poor to identify every parameter (condition number above 1e6).
    """
    wrenches = np.asarray(wrenches, dtype=float)
    if wrenches.ndim != 2 or wrenches.shape[1] != 6 or len(wrenches) < 3:
        raise ConfigurationError("wrenches", wrenches.shape, "must be (N, 6) with N >= 3")
    shapes = {np.shape(motion.velocity), np.shape(motion.acceleration)}
    if shapes != {wrenches.shape}:
        raise ConfigurationError("motion", sorted(shapes), f"needs {wrenches.shape} arrays")
    fit = fit_scaled(
        spatial_tip_regressor(motion),
        wrenches,
        THETA_NAMES,
        "excite every axis: rotate the tool against gravity, accelerate and spin it",
    )
    theta, condition = fit.theta, fit.condition
    constrained = not is_physical(theta[6:])
    if constrained:
        theta = _physical_least_squares(fit.regressor, fit.target, theta)
    rms = channel_rms(fit, theta, 6)
    return SpatialTipDynamics(theta[:6], theta[6:], rms, condition, constrained)


def _physical_least_squares(
    regressor: np.ndarray, target: np.ndarray, theta: np.ndarray
) -> np.ndarray:
    """Minimise ``|Phi theta - w|^2 / 2`` subject to ``J(pi) > 0``: a log-det barrier method.

    Boyd & Vandenberghe, Convex Optimization (2004), sec 11.3 and 11.6: the minimiser of
    ``t |Phi theta - w|^2 / 2 - log det J(pi)`` is within ``4 / t`` of the constrained
    optimum; ``t`` grows tenfold per round until that gap is below 1e-10 of the
    least-squares cost. ``theta`` is the least-squares solution; the start is ``theta``
    with the eigenvalues of its ``J`` raised to a small floor. Columns scaled to unit norm.
    """
    scale = np.linalg.norm(regressor, axis=0)
    design = regressor / scale
    basis = _BASIS / scale[6:, None, None]  # dJ/dz_k for the scaled parameters z
    least = design @ (theta * scale) - target
    gap_target = 1e-10 * max(float(least @ least) / 2.0, 1e-30)
    eigenvalues, vectors = np.linalg.eigh(pseudo_inertia(theta[6:]))
    floor = 1e-6 * max(float(np.abs(eigenvalues).max()), 1e-12)
    start = (vectors * np.maximum(eigenvalues, floor)) @ vectors.T
    z = np.concatenate([theta[:6], _parameters_of(start)]) * scale
    excess = float(np.sum((design @ z - target) ** 2) - least @ least) / 2.0
    t = 4.0 / max(excess, gap_target)
    while True:
        z = _centre(design, target, basis, z, t)
        if 4.0 / t <= gap_target:
            return z / scale
        t *= 10.0


def _log_barrier(pseudo: np.ndarray) -> float:
    """``-log det J``, infinite where ``J`` is not positive definite."""
    try:
        factor = np.linalg.cholesky(pseudo)
    except np.linalg.LinAlgError:
        return math.inf
    return -2.0 * float(np.log(np.diag(factor)).sum())


def _centre(
    design: np.ndarray, target: np.ndarray, basis: np.ndarray, z: np.ndarray, t: float
) -> np.ndarray:
    """Damped Newton on ``t |design z - target|^2 / 2 - log det J(z)`` from ``J(z) > 0``."""
    gram = design.T @ design
    for _ in range(100):
        residual = design @ z - target
        products = np.linalg.inv(np.tensordot(z[6:], basis, 1)) @ basis  # J^-1 dJ/dz_k
        gradient = t * (design.T @ residual)
        gradient[6:] -= np.einsum("kii->k", products)
        hessian = t * gram
        hessian[6:, 6:] += np.einsum("kij,lji->kl", products, products)
        step = -np.linalg.solve(hessian, gradient)
        decrement = -float(gradient @ step)
        if decrement / 2.0 <= 1e-10:
            break
        # Armijo on the change, the cost's part written out (a difference of costs rounds)
        slope, curvature = float(residual @ design @ step), float(np.sum((design @ step) ** 2))
        barrier, length = _log_barrier(np.tensordot(z[6:], basis, 1)), 1.0
        while length >= 1e-12:
            trial = z + length * step
            change = t * length * (slope + length * curvature / 2.0)
            change += _log_barrier(np.tensordot(trial[6:], basis, 1)) - barrier
            if change <= -0.25 * length * decrement:
                break
            length /= 2.0
        else:
            break
        z = trial
    return z
