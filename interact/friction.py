"""Friction models for the simulated plant and for the controllers' compensators.

Five models share one small interface (:class:`FrictionModel`): the number of internal
states, an initial state, the state derivative, the instantaneous force, and a
stiff-stable discrete ``step`` that a plant integrator or a sampled compensator calls
once per period. The models are Coulomb + viscous (:class:`CoulombViscous`), the
Karnopp stick-slip model in the form of eq 1 of Borghesan & Melchiorri (seed 003,
:class:`Karnopp`), the Dahl model of eq 2-4 of the same paper (:class:`Dahl`), and the
LuGre model of Canudas de Wit, Olsson, Astrom & Lischinsky, "A new model for control
of systems with friction", IEEE TAC 40(3), 1995 (:class:`LuGre`), with its
normal-load form for grasps (:class:`NormalLoadLuGre`, as seed 000 uses it).
:func:`simulate_block` integrates the 1995 paper's test systems (a mass with LuGre
friction, pushed by a force or pulled through a spring) with a stiff ODE solver.

Sign convention, shared by every model: the returned force ``F`` (N) is the friction
the surface exerts *against* the body, counted positive along positive velocity, so
the body obeys ``m a = F_applied - F`` and friction absorbs the power ``F v`` (W).
States have shape ``(n_states, *batch)``; velocities and forces broadcast over
``batch``. All quantities are SI: m, m/s, s, N.

The exact bristle step of the LuGre models is also a function,
:func:`normal_load_lugre_step`, that a plant's hot loop calls without the methods'
checks, on floats (one plant: ``xp = FLOAT_MATH``) or on arrays over a batch of trials
(``xp = numpy``, the coefficients per trial): the same operations in the same order
either way (:class:`FloatMath`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import solve_ivp

from interact.errors import ConfigurationError, check_at_least, check_nonnegative, check_positive

__all__ = [
    "FLOAT_MATH",
    "BlockResponse",
    "CoulombViscous",
    "Dahl",
    "FloatMath",
    "FrictionModel",
    "Karnopp",
    "LuGre",
    "NormalLoadLuGre",
    "normal_load_lugre_step",
    "simulate_block",
]

FloatArray = NDArray[np.float64]

# Below this argument psi(x) of the exact step uses its Taylor series.
_SERIES_BELOW = 1e-3
# Smallest normal load (N) NormalLoadLuGre works with: keeps g(v) > 0 so that the
# bristle dynamics stay finite when contact is lost (N <= 0).
_MIN_NORMAL_FORCE = 1e-9
# solve_ivp methods fit for the stiff block system.
_STIFF_METHODS = ("Radau", "BDF", "LSODA")


class FrictionModel(Protocol):
    """The interface a plant or a compensator uses to drive any friction model.

    ``applied_force`` is the non-friction force on the body (N). Only :class:`Karnopp`
    reads it (its stick branch balances it); the other models accept and ignore it, so
    that a plant drives every model through the same calls. The shipped models also
    offer ``step_values(state, velocity, dt, applied_force)``: :meth:`step` for one body
    on floats (the state a tuple of ``n_states`` floats), unchecked, for a plant's hot
    loop.
    """

    @property
    def n_states(self) -> int:
        """Number of internal states (0 for static models)."""
        ...

    def initial_state(self, shape: tuple[int, ...] = ()) -> FloatArray:
        """Return the rest state, of shape ``(n_states, *shape)``."""
        ...

    def derivative(
        self, state: ArrayLike, velocity: ArrayLike, *, applied_force: ArrayLike = 0.0
    ) -> FloatArray:
        """Time derivative of the state, same shape as the state."""
        ...

    def force(
        self, state: ArrayLike, velocity: ArrayLike, *, applied_force: ArrayLike = 0.0
    ) -> FloatArray:
        """Instantaneous friction force (N)."""
        ...

    def step(
        self,
        state: ArrayLike,
        velocity: ArrayLike,
        dt: ArrayLike,
        *,
        applied_force: ArrayLike = 0.0,
    ) -> tuple[FloatArray, FloatArray]:
        """Advance by ``dt`` (s) with the velocity held; return (new state, mean force)."""
        ...


def _sign(value: float) -> float:
    """``sgn`` on a float, as ``numpy.sign`` (0 at 0, NaN at NaN)."""
    return 1.0 if value > 0.0 else (-1.0 if value < 0.0 else value * 0.0)


def _psi_series(x: Any) -> Any:
    """Taylor series of ``psi(x) = (x - 1 + exp(-x)) / x**2`` at 0 (error < 2e-15 below 1e-3)."""
    return 0.5 + x * (-1.0 / 6.0 + x * (1.0 / 24.0 - x / 120.0))


class FloatMath:
    """NumPy's elementwise functions for Python floats, at the speed of :mod:`math`.

    The exact steps here, and the plants built on them, take a namespace ``xp`` of
    elementwise functions: :mod:`numpy` itself for arrays (a batch of trials), or
    :data:`FLOAT_MATH` for floats (one plant, where NumPy's per-call cost on a 0-d array
    is ten times the arithmetic). Both run the same operations in the same order, so a
    batch reproduces the scalar plant to the last bit wherever NumPy's ``exp`` and
    ``expm1`` round as the C library's do (NumPy's own SIMD kernels, on CPUs with
    AVX-512, may differ in the last bit). ``where`` evaluates both branches, as NumPy's
    does, and ``maximum``/``minimum`` are Python's ``max``/``min`` (no NaN propagation).
    """

    abs = staticmethod(abs)
    exp = staticmethod(math.exp)
    expm1 = staticmethod(math.expm1)
    maximum = staticmethod(max)
    minimum = staticmethod(min)

    @staticmethod
    def where(condition: bool, if_true: float, if_false: float) -> float:
        """``if_true`` if ``condition`` else ``if_false`` (both already evaluated)."""
        return if_true if condition else if_false


FLOAT_MATH = FloatMath()
"""The :class:`FloatMath` namespace (pass ``numpy`` for arrays)."""


def _relaxation_weights(xp: Any, x: Any, minus_x: Any) -> tuple[Any, Any]:
    """Weights of the exact solution of ``zdot = v - a z`` over a step, ``x = a dt >= 0``.

    Returns ``phi(x) = (1 - exp(-x)) / x`` and ``psi(x) = (x - 1 + exp(-x)) / x**2``
    (``phi(0) = 1``, ``psi(0) = 1/2``, both 0 at ``x = inf``) without cancellation:
    ``expm1`` for ``phi``, the Taylor series for ``psi`` below ``_SERIES_BELOW``; on
    floats (``xp = FLOAT_MATH``) or arrays (``xp = numpy``); ``minus_x`` is ``-x``.
    """
    phi = xp.where(x > 0.0, -xp.expm1(minus_x) / xp.maximum(x, 1e-300), 1.0)
    psi = xp.where(
        x < _SERIES_BELOW,
        _psi_series(xp.minimum(x, _SERIES_BELOW)),
        (1.0 - phi) / xp.maximum(x, _SERIES_BELOW),
    )
    return phi, psi


def _bristle_kernel(
    xp: Any, z: Any, v: Any, dt: Any, g: Any, sigma0: Any, sigma1: Any, sigma2: Any
) -> tuple[Any, Any]:
    """Advance the bristles exactly with ``v`` and the Stribeck level ``g`` held (no checks).

    Canudas de Wit et al. 1995: ``zdot = v - a z`` with ``a = sigma0 |v| / g``, solved
    exactly over ``dt``; returns ``z(t + dt)`` and the mean force ``sigma0 mean(z) +
    sigma1 mean(zdot) + sigma2 v`` over the step.
    """
    rate = sigma0 * xp.abs(v) / g
    x = rate * dt
    minus_x = -x
    phi, psi = _relaxation_weights(xp, x, minus_x)
    held = v * dt
    # z(t + dt) = z e^-x + v dt phi(x): no cancellation when x is large (z -> v / rate).
    new_z = z * xp.exp(minus_x) + held * phi
    mean_z = z * phi + held * psi
    mean_force = sigma0 * mean_z + sigma1 * phi * (v - rate * z) + sigma2 * v
    return new_z, mean_force


def normal_load_lugre_step(
    xp: Any,
    z: Any,
    v: Any,
    dt: float,
    normal_force: Any,
    sigma0: Any,
    sigma1: Any,
    sigma2: Any,
    mu_c: Any,
    mu_s: Any,
    vs: Any,
) -> tuple[Any, Any]:
    """Take the exact step of :class:`NormalLoadLuGre` on floats or arrays, unchecked.

    ``g(v, N) = max(N, 1 nN) (mu_c + (mu_s - mu_c) exp(-(v / vs)^2))`` and the bristle
    step of :meth:`LuGre.step` with ``v`` and ``N`` held for ``dt``. For a plant's hot
    loop, where the constructor has checked the coefficients; the methods check their
    inputs and call it.

    Args:
        xp: :data:`FLOAT_MATH` for floats, :mod:`numpy` for arrays.
        z: Bristle deflection (m).
        v: Sliding velocity (m/s).
        dt: Step (s), >= 0.
        normal_force: ``N`` (N).
        sigma0: Bristle stiffness (N/m), > 0; floats or arrays, like the other
            coefficients (one per trial in a batch).
        sigma1: Bristle damping (N s/m).
        sigma2: Viscous coefficient (N s/m).
        mu_c: Coulomb coefficient.
        mu_s: Static coefficient.
        vs: Stribeck velocity (m/s).

    Returns:
        ``z(t + dt)`` (m) and the mean friction force over the step (N).
    """
    load = xp.maximum(normal_force, _MIN_NORMAL_FORCE)
    u = v / vs
    g = load * (mu_c + (mu_s - mu_c) * xp.exp(-(u * u)))
    return _bristle_kernel(xp, z, v, dt, g, sigma0, sigma1, sigma2)


def _scalar_or_array(values: tuple[Any, ...]) -> tuple[Any, tuple[Any, ...]]:
    """``(FLOAT_MATH, floats)`` if every value is 0-d, else ``(numpy, arrays)``."""
    if all(np.ndim(v) == 0 for v in values):
        return FLOAT_MATH, tuple(float(v) for v in values)
    return np, tuple(np.asarray(v, dtype=float) for v in values)


def _check_dt(dt: ArrayLike) -> FloatArray:
    """Return ``dt`` as an array, or raise ConfigurationError if any entry is < 0 or NaN."""
    dt_arr = np.asarray(dt, dtype=float)
    if not (dt_arr >= 0.0).all():
        raise ConfigurationError("dt", dt, "must be >= 0 s (a step goes forward in time)")
    return dt_arr


def _batch_shape(state: FloatArray, *inputs: ArrayLike) -> tuple[int, ...]:
    """Broadcast shape of a state's batch dimensions and the inputs."""
    return np.broadcast_shapes(state.shape[1:], *(np.shape(i) for i in inputs))


def _stateless_step(
    model: CoulombViscous | Karnopp,
    state: ArrayLike,
    velocity: ArrayLike,
    dt: ArrayLike,
    applied_force: ArrayLike,
) -> tuple[FloatArray, FloatArray]:
    """``step`` of a static model: no state to advance, the force at the held velocity."""
    dt_arr = _check_dt(dt)
    force = model.force(state, velocity, applied_force=applied_force) + np.zeros_like(dt_arr)
    return np.zeros((0, *force.shape)), force


@dataclass(frozen=True)
class CoulombViscous:
    """Static Coulomb + viscous friction, ``F = fc sgn(v) + fv v``.

    ``sgn(0) = 0``: at rest the model gives no force, so as a plant it chatters around
    ``v = 0`` and cannot hold a body still; use :class:`Karnopp` or :class:`LuGre` for
    sticking. As a compensator it is the classical feed-forward.

    Attributes:
        fc: Coulomb friction level (N), >= 0.
        fv: Viscous coefficient (N s/m), >= 0.
    """

    fc: float
    fv: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "fc", check_nonnegative("fc", self.fc))
        object.__setattr__(self, "fv", check_nonnegative("fv", self.fv))

    @property
    def n_states(self) -> int:
        """Number of internal states: 0 (static model)."""
        return 0

    def initial_state(self, shape: tuple[int, ...] = ()) -> FloatArray:
        """Return the empty state, of shape ``(0, *shape)``."""
        return np.zeros((0, *shape))

    def steady_state_force(self, velocity: ArrayLike) -> FloatArray:
        """``fc sgn(v) + fv v`` (N) at velocity ``v`` (m/s)."""
        v = np.asarray(velocity, dtype=float)
        return self.fc * np.sign(v) + self.fv * v

    def derivative(
        self, state: ArrayLike, velocity: ArrayLike, *, applied_force: ArrayLike = 0.0
    ) -> FloatArray:
        """Return the empty derivative, of shape ``(0, *batch)``."""
        return np.zeros((0, *_batch_shape(np.asarray(state, dtype=float), velocity)))

    def force(
        self, state: ArrayLike, velocity: ArrayLike, *, applied_force: ArrayLike = 0.0
    ) -> FloatArray:
        """``fc sgn(v) + fv v`` (N) over the state's batch; ``applied_force`` is unused."""
        return self.steady_state_force(velocity) + np.zeros(np.shape(state)[1:])

    def step(
        self,
        state: ArrayLike,
        velocity: ArrayLike,
        dt: ArrayLike,
        *,
        applied_force: ArrayLike = 0.0,
    ) -> tuple[FloatArray, FloatArray]:
        """Return the empty state and the force at the held velocity."""
        return _stateless_step(self, state, velocity, dt, applied_force)

    def step_values(
        self, state: tuple[float, ...], velocity: float, dt: float, applied_force: float
    ) -> tuple[tuple[float, ...], float]:
        """:meth:`step` on floats: ``((), fc sgn(v) + fv v)``, unchecked."""
        return (), self.fc * _sign(velocity) + self.fv * velocity


@dataclass(frozen=True)
class Karnopp:
    """Karnopp stick-slip friction, eq 1 of Borghesan & Melchiorri (seed 003).

    ``F = sgn(F_u) min(|F_u|, fb)`` when ``|v| < v_min`` (stick: friction balances the
    applied non-friction force ``F_u`` up to the break-away force), and
    ``F = fc sgn(v)`` when ``|v| >= v_min`` (slip). The dead zone's input is the
    applied force, which the caller must pass (gravity already compensated, as the
    seed notes). In the stick band the body's acceleration is zero, so a plant keeps
    whatever small velocity it entered the band with; the band's power ``F v`` is
    bounded by ``fb v_min`` but not signed, so choose ``v_min`` small.

    Attributes:
        fc: Coulomb friction level (N), >= 0 (seed 003 identifies 1.7 N).
        fb: Break-away (stiction) force (N), >= ``fc`` (seed 003: 2 N).
        v_min: Half-width of the stick band (m/s), > 0.
    """

    fc: float
    fb: float
    v_min: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "fc", check_nonnegative("fc", self.fc))
        object.__setattr__(self, "fb", check_at_least("fb", self.fb, "fc", self.fc))
        object.__setattr__(self, "v_min", check_positive("v_min", self.v_min))

    @property
    def n_states(self) -> int:
        """Number of internal states: 0 (static model)."""
        return 0

    def initial_state(self, shape: tuple[int, ...] = ()) -> FloatArray:
        """Return the empty state, of shape ``(0, *shape)``."""
        return np.zeros((0, *shape))

    def steady_state_force(
        self, velocity: ArrayLike, *, applied_force: ArrayLike = 0.0
    ) -> FloatArray:
        """Return the static map of eq 1 (N): a static model is its own steady state."""
        v = np.asarray(velocity, dtype=float)
        stick = np.minimum(np.maximum(applied_force, -self.fb), self.fb)
        return np.where(np.abs(v) < self.v_min, stick, self.fc * np.sign(v))

    def derivative(
        self, state: ArrayLike, velocity: ArrayLike, *, applied_force: ArrayLike = 0.0
    ) -> FloatArray:
        """Return the empty derivative, of shape ``(0, *batch)``."""
        state_arr = np.asarray(state, dtype=float)
        return np.zeros((0, *_batch_shape(state_arr, velocity, applied_force)))

    def force(
        self, state: ArrayLike, velocity: ArrayLike, *, applied_force: ArrayLike = 0.0
    ) -> FloatArray:
        """Eq 1 of seed 003 (N) at velocity ``v`` (m/s) and applied force ``F_u`` (N)."""
        force = self.steady_state_force(velocity, applied_force=applied_force)
        return force + np.zeros(np.shape(state)[1:])

    def step(
        self,
        state: ArrayLike,
        velocity: ArrayLike,
        dt: ArrayLike,
        *,
        applied_force: ArrayLike = 0.0,
    ) -> tuple[FloatArray, FloatArray]:
        """Return the empty state and eq 1 at the held velocity and applied force."""
        return _stateless_step(self, state, velocity, dt, applied_force)

    def step_values(
        self, state: tuple[float, ...], velocity: float, dt: float, applied_force: float
    ) -> tuple[tuple[float, ...], float]:
        """:meth:`step` on floats: ``((), F)`` of eq 1, unchecked."""
        if abs(velocity) < self.v_min:
            return (), min(max(applied_force, -self.fb), self.fb)  # eq 1, stick
        return (), self.fc * _sign(velocity)  # eq 1, slip


@dataclass(frozen=True)
class Dahl:
    """Dahl friction with ``alpha = 1``, eq 2-4 of Borghesan & Melchiorri (seed 003).

    Continuous form (eq 2): ``dF/dx = sigma (1 - F / (fc sgn v))``, i.e. in time
    ``dF/dt = sigma (v - |v| F / fc)``; the state is the friction force itself. The
    seed's extraction prints ``df`` inside the bracket of eq 2; it is ``f``. Discrete
    form (eq 3-4): ``F_{i+1} = fc s + (F_i - fc s) exp(-sigma |x_{i+1} - x_i| / fc)``
    with ``s = sgn(x_{i+1} - x_i)`` (the extraction lost the minus and the bars of the
    exponent; this is the standard form). Eq 3 is the exact solution of eq 2 over a
    monotone increment, so it depends on the displacement only (rate independent) and
    is stable for any increment. The force saturates at ``+-fc``.

    Attributes:
        sigma: Rest stiffness ``dF/dx`` at ``F = 0`` (N/m), > 0.
        fc: Coulomb friction level (N), > 0.
    """

    sigma: float
    fc: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "sigma", check_positive("sigma", self.sigma))
        object.__setattr__(self, "fc", check_positive("fc", self.fc))

    @property
    def n_states(self) -> int:
        """Number of internal states: 1, the friction force (N)."""
        return 1

    def initial_state(self, shape: tuple[int, ...] = ()) -> FloatArray:
        """Zero friction force, of shape ``(1, *shape)``."""
        return np.zeros((1, *shape))

    def steady_state_force(self, velocity: ArrayLike) -> FloatArray:
        """``fc sgn(v)`` (N): the force after a long monotone motion."""
        return self.fc * np.sign(np.asarray(velocity, dtype=float))

    def derivative(
        self, state: ArrayLike, velocity: ArrayLike, *, applied_force: ArrayLike = 0.0
    ) -> FloatArray:
        """``dF/dt = sigma (v - |v| F / fc)`` (N/s), eq 2 times ``v``."""
        f = np.asarray(state, dtype=float)[0]
        v = np.asarray(velocity, dtype=float)
        return (self.sigma * (v - np.abs(v) * f / self.fc))[np.newaxis]

    def force(
        self, state: ArrayLike, velocity: ArrayLike, *, applied_force: ArrayLike = 0.0
    ) -> FloatArray:
        """Return the friction force (N): the state itself, broadcast to the velocity."""
        f = np.asarray(state, dtype=float)[0]
        return f + np.zeros(np.shape(velocity))

    def step(
        self,
        state: ArrayLike,
        velocity: ArrayLike,
        dt: ArrayLike,
        *,
        applied_force: ArrayLike = 0.0,
    ) -> tuple[FloatArray, FloatArray]:
        """Eq 3-4 over the increment ``x_{i+1} - x_i = v dt`` (m).

        Returns:
            The new state ``F_{i+1}`` (eq 3) and the mean force over the increment,
            ``fc s + (F_i - fc s) phi``, ``phi = (1 - exp(-k)) / k``,
            ``k = sigma |v dt| / fc`` (the impulse a plant applies over the step).
        """
        f = np.asarray(state, dtype=float)[0]
        displacement = np.asarray(velocity, dtype=float) * _check_dt(dt)
        limit = self.fc * np.sign(displacement)
        k = self.sigma * np.abs(displacement) / self.fc
        phi, _ = _relaxation_weights(np, k, -k)
        new_f = limit + (f - limit) * np.exp(-k)
        return new_f[np.newaxis], limit + (f - limit) * phi

    def step_values(
        self, state: tuple[float, ...], velocity: float, dt: float, applied_force: float
    ) -> tuple[tuple[float, ...], float]:
        """:meth:`step` on floats (eq 3-4): ``((F_{i+1},), mean force)``, unchecked."""
        (f,) = state
        displacement = velocity * dt
        limit = self.fc * _sign(displacement)
        k = self.sigma * abs(displacement) / self.fc
        phi, _ = _relaxation_weights(FLOAT_MATH, k, -k)
        return (limit + (f - limit) * math.exp(-k),), limit + (f - limit) * phi


@dataclass(frozen=True)
class _Bristles:
    """The bristle dynamics that :class:`LuGre` and :class:`NormalLoadLuGre` share.

    For a Stribeck level ``g > 0`` (N) supplied by the subclass: ``zdot = v - |v| sigma0
    z / g`` and ``F = sigma0 z + sigma1 zdot + sigma2 v`` (Canudas de Wit et al. 1995),
    and the exact step of :meth:`LuGre.step`. The state is ``z`` (m), shape ``(1, *batch)``.

    Attributes:
        sigma0: Bristle stiffness (N/m), > 0.
        sigma1: Bristle damping (N s/m), >= 0.
        sigma2: Viscous coefficient (N s/m), >= 0.
    """

    sigma0: float
    sigma1: float
    sigma2: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "sigma0", check_positive("sigma0", self.sigma0))
        object.__setattr__(self, "sigma1", check_nonnegative("sigma1", self.sigma1))
        object.__setattr__(self, "sigma2", check_nonnegative("sigma2", self.sigma2))

    @property
    def n_states(self) -> int:
        """Number of internal states: 1, the bristle deflection ``z`` (m)."""
        return 1

    def initial_state(self, shape: tuple[int, ...] = ()) -> FloatArray:
        """Relaxed bristles ``z = 0``, of shape ``(1, *shape)``."""
        return np.zeros((1, *shape))

    def _rate(self, z: FloatArray, v: FloatArray, g: FloatArray) -> FloatArray:
        """Bristle rate ``zdot = v - |v| sigma0 z / g(v)`` (m/s)."""
        return v - np.abs(v) * self.sigma0 * z / g

    def _bristle_force(self, state: ArrayLike, v: FloatArray, g: FloatArray) -> FloatArray:
        """``F = sigma0 z + sigma1 zdot + sigma2 v`` (N) at the Stribeck level ``g``."""
        z = np.asarray(state, dtype=float)[0]
        zdot = self._rate(z, v, g)
        return self.sigma0 * z + self.sigma1 * zdot + self.sigma2 * v

    def _bristle_step(
        self, state: ArrayLike, v: FloatArray, dt: ArrayLike, g: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """Exact step with ``v`` and ``g`` held: return (new state, mean force over the step)."""
        z = np.asarray(state, dtype=float)[0]
        xp, (z, v, step, g) = _scalar_or_array((z, v, _check_dt(dt), g))
        new_z, mean_force = _bristle_kernel(
            xp, z, v, step, g, self.sigma0, self.sigma1, self.sigma2
        )
        return np.asarray(new_z)[np.newaxis], np.asarray(mean_force)


@dataclass(frozen=True)
class LuGre(_Bristles):
    """LuGre dynamic friction (Canudas de Wit, Olsson, Astrom, Lischinsky, TAC 1995).

    Bristle deflection ``z`` (m), as in the paper::

        zdot = v - |v| sigma0 z / g(v)
        g(v) = fc + (fs - fc) exp(-(v / vs)**2)        (the Stribeck curve, N)
        F    = sigma0 z + sigma1 zdot + sigma2 v

    Steady sliding gives ``F = g(v) sgn(v) + sigma2 v``. The paper's parameters are
    ``sigma0 = 1e5 N/m``, ``sigma1 = sqrt(1e5) N s/m``, ``sigma2 = 0.4 N s/m``,
    ``fc = 1 N``, ``fs = 1.5 N``, ``vs = 1e-3 m/s`` with a 1 kg mass.

    Discrete step: with the velocity held over ``[t, t + dt]`` the z equation is
    linear, ``zdot = v - a z`` with ``a = sigma0 |v| / g(v) >= 0``, and has the exact
    solution ``z(t + dt) = z e^(-a dt) + v dt phi(a dt)``, ``phi(x) = (1 - e^-x) / x``.
    This exponential integrator is exact for any ``dt`` and never overshoots the
    steady deflection, whereas explicit Euler needs ``dt < 2 / a`` (2e-5 s at 1 m/s
    with the paper's ``sigma0``). Its only error is the zero-order hold of ``v``, so
    choose ``dt`` for the mechanics, not for the bristles. ``step`` returns the force
    averaged over the step (the impulse divided by ``dt``), which is what a plant's
    momentum update needs; that update stays explicit in the friction, so a mass ``m``
    needs ``dt`` below about ``2 sqrt(m / sigma0)`` (the stuck block oscillates at
    ``sqrt(sigma0 / m)``, 316 rad/s for the paper's unit mass) and ``2 m / (sigma1 +
    sigma2)``: 6 ms for the paper's values. With ``dt = 1 ms`` a semi-implicit Euler
    plant reproduces the stick-slip of :func:`simulate_block` to 4 ms in slip times.

    Attributes:
        sigma0: Bristle stiffness (N/m), > 0.
        sigma1: Bristle damping (N s/m), >= 0.
        sigma2: Viscous coefficient (N s/m), >= 0.
        fc: Coulomb friction level (N), > 0.
        fs: Static (stiction) friction level (N), >= ``fc``.
        vs: Stribeck velocity (m/s), > 0.
    """

    fc: float
    fs: float
    vs: float

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "fc", check_positive("fc", self.fc))
        object.__setattr__(self, "fs", check_at_least("fs", self.fs, "fc", self.fc))
        object.__setattr__(self, "vs", check_positive("vs", self.vs))

    def stribeck(self, velocity: ArrayLike) -> FloatArray:
        """``g(v) = fc + (fs - fc) exp(-(v / vs)**2)`` (N), always >= ``fc`` > 0."""
        v = np.asarray(velocity, dtype=float)
        return self.fc + (self.fs - self.fc) * np.exp(-((v / self.vs) ** 2))

    def steady_state_force(self, velocity: ArrayLike) -> FloatArray:
        """Force of steady sliding, ``g(v) sgn(v) + sigma2 v`` (N); 0 at rest."""
        v = np.asarray(velocity, dtype=float)
        return self.stribeck(v) * np.sign(v) + self.sigma2 * v

    def derivative(
        self, state: ArrayLike, velocity: ArrayLike, *, applied_force: ArrayLike = 0.0
    ) -> FloatArray:
        """``zdot = v - |v| sigma0 z / g(v)`` (m/s), shape ``(1, *batch)``."""
        v = np.asarray(velocity, dtype=float)
        z = np.asarray(state, dtype=float)[0]
        return self._rate(z, v, self.stribeck(v))[np.newaxis]

    def force(
        self, state: ArrayLike, velocity: ArrayLike, *, applied_force: ArrayLike = 0.0
    ) -> FloatArray:
        """``F = sigma0 z + sigma1 zdot + sigma2 v`` (N)."""
        v = np.asarray(velocity, dtype=float)
        return self._bristle_force(state, v, self.stribeck(v))

    def step(
        self,
        state: ArrayLike,
        velocity: ArrayLike,
        dt: ArrayLike,
        *,
        applied_force: ArrayLike = 0.0,
    ) -> tuple[FloatArray, FloatArray]:
        """Exact step of the bristle state with the velocity held for ``dt`` (s).

        Returns:
            ``z(t + dt)`` (shape ``(1, *batch)``) and the mean friction force over the
            step (N): ``sigma0 mean(z) + sigma1 (z(t + dt) - z(t)) / dt + sigma2 v``,
            with ``mean(z) = z phi(a dt) + v dt psi(a dt)``, ``psi(x) = (x - 1 + e^-x) / x**2``.
            For the instantaneous force at the end, call :meth:`force` on the new state.
        """
        v = np.asarray(velocity, dtype=float)
        return self._bristle_step(state, v, dt, self.stribeck(v))

    def step_values(
        self, state: tuple[float, ...], velocity: float, dt: float, applied_force: float
    ) -> tuple[tuple[float, ...], float]:
        """:meth:`step` on floats: ``((z(t + dt),), mean force)``, unchecked."""
        u = velocity / self.vs
        g = self.fc + (self.fs - self.fc) * math.exp(-(u * u))
        new_z, mean_force = _bristle_kernel(
            FLOAT_MATH, state[0], velocity, dt, g, self.sigma0, self.sigma1, self.sigma2
        )
        return (new_z,), mean_force


@dataclass(frozen=True)
class NormalLoadLuGre(_Bristles):
    """LuGre friction whose force levels scale with a time-varying normal load ``N``.

    Amontons' law applied to the Stribeck curve of :class:`LuGre`:
    ``fc = mu_c N`` and ``fs = mu_s N``, so ``g(v, N) = N (mu_c + (mu_s - mu_c)
    exp(-(v / vs)**2))``; ``sigma0``, ``sigma1`` and ``sigma2`` keep their units
    (N/m, N s/m) and do not scale, so the presliding stiffness is load-independent
    and the steady bristle deflection ``g / sigma0`` grows with the load. This is how
    seed 000 (O'Toole et al. 2010, eq 3 and Table 2) uses LuGre for a gripped object:
    the friction coefficient (``mu_s = 0.8``, ``mu_d = 0.6``) multiplies the normal
    load ``K dl`` and the viscous term ``Ds xdot`` stands apart. A load below 1 nN
    (including ``N <= 0``, lost contact) is treated as 1 nN: the bristles then relax
    almost at once and friction reduces to ``sigma2 v``. Methods are those of
    :class:`LuGre` with the keyword ``normal_force`` (N) added; like LuGre's, they
    accept and ignore ``applied_force``, so that with the load bound a plant drives it
    as any :class:`FrictionModel`.

    Attributes:
        sigma0: Bristle stiffness (N/m), > 0.
        sigma1: Bristle damping (N s/m), >= 0.
        sigma2: Viscous coefficient (N s/m), >= 0.
        mu_c: Coulomb (kinetic) friction coefficient, > 0.
        mu_s: Static friction coefficient, >= ``mu_c``.
        vs: Stribeck velocity (m/s), > 0.
    """

    mu_c: float
    mu_s: float
    vs: float

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "mu_c", check_positive("mu_c", self.mu_c))
        object.__setattr__(self, "mu_s", check_at_least("mu_s", self.mu_s, "mu_c", self.mu_c))
        object.__setattr__(self, "vs", check_positive("vs", self.vs))

    @property
    def coefficients(self) -> tuple[float, float, float, float, float, float]:
        """``(sigma0, sigma1, sigma2, mu_c, mu_s, vs)``, for :func:`normal_load_lugre_step`."""
        return (self.sigma0, self.sigma1, self.sigma2, self.mu_c, self.mu_s, self.vs)

    def stribeck(self, velocity: ArrayLike, *, normal_force: ArrayLike) -> FloatArray:
        """``g(v, N) = N (mu_c + (mu_s - mu_c) exp(-(v / vs)**2))`` (N), N >= 1 nN."""
        v = np.asarray(velocity, dtype=float)
        load = np.maximum(np.asarray(normal_force, dtype=float), _MIN_NORMAL_FORCE)
        return load * (self.mu_c + (self.mu_s - self.mu_c) * np.exp(-((v / self.vs) ** 2)))

    def steady_state_force(self, velocity: ArrayLike, *, normal_force: ArrayLike) -> FloatArray:
        """Force of steady sliding, ``g(v, N) sgn(v) + sigma2 v`` (N)."""
        v = np.asarray(velocity, dtype=float)
        return self.stribeck(v, normal_force=normal_force) * np.sign(v) + self.sigma2 * v

    def derivative(
        self,
        state: ArrayLike,
        velocity: ArrayLike,
        *,
        normal_force: ArrayLike,
        applied_force: ArrayLike = 0.0,
    ) -> FloatArray:
        """``zdot = v - |v| sigma0 z / g(v, N)`` (m/s), shape ``(1, *batch)``."""
        v = np.asarray(velocity, dtype=float)
        z = np.asarray(state, dtype=float)[0]
        return self._rate(z, v, self.stribeck(v, normal_force=normal_force))[np.newaxis]

    def force(
        self,
        state: ArrayLike,
        velocity: ArrayLike,
        *,
        normal_force: ArrayLike,
        applied_force: ArrayLike = 0.0,
    ) -> FloatArray:
        """``F = sigma0 z + sigma1 zdot + sigma2 v`` (N)."""
        v = np.asarray(velocity, dtype=float)
        return self._bristle_force(state, v, self.stribeck(v, normal_force=normal_force))

    def step(
        self,
        state: ArrayLike,
        velocity: ArrayLike,
        dt: ArrayLike,
        *,
        normal_force: ArrayLike,
        applied_force: ArrayLike = 0.0,
    ) -> tuple[FloatArray, FloatArray]:
        """Exact step with velocity and load held for ``dt`` (s), as :meth:`LuGre.step`.

        :func:`normal_load_lugre_step` without the checks and with per-trial
        coefficients.
        """
        z = np.asarray(state, dtype=float)[0]
        xp, (z, v, step, load) = _scalar_or_array((z, velocity, _check_dt(dt), normal_force))
        new_z, mean_force = normal_load_lugre_step(xp, z, v, step, load, *self.coefficients)
        return np.asarray(new_z)[np.newaxis], np.asarray(mean_force)


@dataclass(frozen=True)
class BlockResponse:
    """Time series of a block with LuGre friction, from :func:`simulate_block`.

    Attributes:
        t: Sample times (s).
        position: Block position ``x`` (m).
        velocity: Block velocity ``v`` (m/s).
        deflection: Bristle deflection ``z`` (m).
        friction_force: Friction ``F`` on the block, against the motion (N).
        applied_force: Non-friction force on the block, ``u(t) + k (y(t) - x)`` (N).
    """

    t: FloatArray
    position: FloatArray
    velocity: FloatArray
    deflection: FloatArray
    friction_force: FloatArray
    applied_force: FloatArray


def simulate_block(
    friction: LuGre,
    t_eval: ArrayLike,
    *,
    mass: float = 1.0,
    force: Callable[[float], float] | None = None,
    spring_stiffness: float = 0.0,
    spring_end: Callable[[float], float] | None = None,
    rtol: float = 1e-6,
    method: str = "Radau",
) -> BlockResponse:
    """Integrate the 1995 paper's test system: a block on a LuGre surface.

    ``m xddot = u(t) + k (y(t) - x) - F(z, xdot)`` with the bristle equation of
    :class:`LuGre`, from rest (``x = v = z = 0``) at ``t_eval[0]``. Pushing by a force
    (``force = u``: presliding, varying break-away force) and pulling through
    a spring whose end moves as ``y(t)`` (stick-slip, ``k = 2 N/m``, ``y = 0.1 t``)
    are the two cases. The system is stiff (bristle time constant ``g / (sigma0 |v|)``,
    down to 1e-5 s while sliding, against seconds of stick), so an implicit solver is
    used (``"Radau"`` by default; ``"BDF"`` and ``"LSODA"`` also work). Tolerances:
    ``rtol`` as given, and absolute tolerances set per state from the model's scales,
    ``1e-6 fc / sigma0`` for ``z`` (the deflection never exceeds ``fs / sigma0``, 15 um
    for the paper's values, so the solver's default 1e-6 m would leave it unresolved),
    1e-10 m for ``x`` and ``1e-6 vs`` for ``v`` (well below the Stribeck velocity that
    decides stick or slip).

    Args:
        friction: The LuGre model of the contact.
        t_eval: Increasing sample times (s), at least two; the first is the start.
        mass: Block mass ``m`` (kg), > 0.
        force: External force ``u(t)`` (N); none if omitted.
        spring_stiffness: ``k`` (N/m), >= 0.
        spring_end: Position ``y(t)`` of the spring's far end (m); needed when ``k > 0``.
        rtol: Relative tolerance of the solver, in (0, 1).
        method: A stiff ``scipy.integrate.solve_ivp`` method.

    Returns:
        The response sampled at ``t_eval``.

    Raises:
        ConfigurationError: A parameter is out of range, or the solver failed.
    """
    t = np.asarray(t_eval, dtype=float)
    if t.ndim != 1 or t.size < 2 or not np.all(np.diff(t) > 0.0):
        raise ConfigurationError("t_eval", t_eval, "must be >= 2 strictly increasing times")
    m = check_positive("mass", mass)
    k = check_nonnegative("spring_stiffness", spring_stiffness)
    if k > 0.0 and spring_end is None:
        raise ConfigurationError("spring_end", None, "is required when spring_stiffness > 0")
    if not 0.0 < rtol < 1.0:
        raise ConfigurationError("rtol", rtol, "must be in (0, 1)")
    if method not in _STIFF_METHODS:
        raise ConfigurationError("method", method, f"must be one of {_STIFF_METHODS}")

    def applied(time: float, x: float) -> float:
        u = 0.0 if force is None else float(force(time))
        if spring_end is not None and k > 0.0:
            u += k * (float(spring_end(time)) - x)
        return u

    def rhs(time: float, y: FloatArray) -> FloatArray:
        x, v, z = y
        state = np.array([z])
        zdot = friction.derivative(state, v)[0]
        f = friction.force(state, v)
        return np.array([v, (applied(time, x) - f) / m, zdot])

    atol = np.array([1e-10, 1e-6 * friction.vs, 1e-6 * friction.fc / friction.sigma0])
    sol = solve_ivp(rhs, (t[0], t[-1]), np.zeros(3), method=method, t_eval=t, rtol=rtol, atol=atol)
    if not sol.success:
        raise ConfigurationError("rtol", rtol, f"the solver failed ({sol.message}); loosen it")
    x, v, z = sol.y
    return BlockResponse(
        t=sol.t,
        position=x,
        velocity=v,
        deflection=z,
        friction_force=friction.force(z[np.newaxis], v),
        applied_force=np.array([applied(ti, xi) for ti, xi in zip(sol.t, x, strict=True)]),
    )
