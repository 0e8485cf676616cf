"""Tests of interact.friction against closed forms, physical laws and the 1995 LuGre paper.

Unless said otherwise the parameters are those of Canudas de Wit, Olsson, Astrom and
Lischinsky (IEEE TAC 1995): sigma0 = 1e5 N/m, sigma1 = sqrt(1e5) N s/m,
sigma2 = 0.4 N s/m, Fc = 1 N, Fs = 1.5 N, vs = 1e-3 m/s, on a unit mass.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from interact.errors import ConfigurationError
from interact.friction import (
    FLOAT_MATH,
    CoulombViscous,
    Dahl,
    FrictionModel,
    Karnopp,
    LuGre,
    NormalLoadLuGre,
    normal_load_lugre_step,
    simulate_block,
)

SIGMA0 = 1e5
SIGMA1 = np.sqrt(1e5)
SIGMA2 = 0.4
FC = 1.0
FS = 1.5
VS = 1e-3
PAPER = LuGre(sigma0=SIGMA0, sigma1=SIGMA1, sigma2=SIGMA2, fc=FC, fs=FS, vs=VS)


def stribeck_closed_form(v: np.ndarray) -> np.ndarray:
    """g(v) of the 1995 paper, written out independently of the module."""
    return FC + (FS - FC) * np.exp(-((v / VS) ** 2))


def discrete_block(
    step: Callable,
    state: np.ndarray,
    dt: float,
    duration: float,
    *,
    force: Callable[[float], float] = lambda t: 0.0,
    spring_stiffness: float = 0.0,
    spring_end: Callable[[float], float] = lambda t: 0.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A unit mass stepped with a model's discrete update, as a plant would do it.

    Semi-implicit Euler: the friction step holds v over [t, t + dt] and returns the
    mean force, then v and x advance. Returns t, x, v and the friction power samples.
    """
    n = int(round(duration / dt))
    x = v = 0.0
    xs, vs, power = np.zeros(n + 1), np.zeros(n + 1), np.zeros(n)
    for i in range(n):
        t = i * dt
        applied = force(t) + spring_stiffness * (spring_end(t) - x)
        state, friction = step(state, v, dt, applied_force=applied)
        power[i] = float(friction) * v
        v += dt * (applied - float(friction))
        x += dt * v
        xs[i + 1], vs[i + 1] = x, v
    return np.arange(n + 1) * dt, xs, vs, power


def upward_crossings(t: np.ndarray, signal: np.ndarray, level: float) -> np.ndarray:
    """Times (linearly interpolated) where ``signal`` rises through ``level``."""
    i = np.flatnonzero((signal[:-1] < level) & (signal[1:] >= level))
    frac = (level - signal[i]) / (signal[i + 1] - signal[i])
    return t[i] + frac * (t[i + 1] - t[i])


def loop_area(v: np.ndarray, f: np.ndarray) -> float:
    """Area enclosed by the closed curve (v, f), by the shoelace formula (N m/s)."""
    return 0.5 * abs(float(np.sum(v * np.roll(f, -1) - np.roll(v, -1) * f)))


# --- LuGre: steady state and the exact step ------------------------------------------


def test_lugre_steady_state_force_equals_stribeck_curve_plus_viscous_term():
    v = np.concatenate([np.logspace(-5, 0, 11), -np.logspace(-5, 0, 11)])
    expected = stribeck_closed_form(v) * np.sign(v) + SIGMA2 * v
    np.testing.assert_allclose(PAPER.steady_state_force(v), expected, rtol=1e-12)
    # Reach the steady state dynamically: 400 steps of a tenth of the bristle time
    # constant g / (sigma0 |v|), all velocities at once.
    tau = stribeck_closed_form(v) / (SIGMA0 * np.abs(v))
    state = PAPER.initial_state(v.shape)
    for _ in range(400):
        state, mean_force = PAPER.step(state, v, tau / 10.0)
    np.testing.assert_allclose(PAPER.force(state, v), expected, rtol=1e-9)
    np.testing.assert_allclose(mean_force, expected, rtol=1e-9)
    np.testing.assert_allclose(PAPER.derivative(state, v), 0.0, atol=1e-12)


def test_lugre_step_is_the_exact_exponential_solution_at_constant_velocity():
    v, z0 = 0.02, -1e-5
    a = SIGMA0 * abs(v) / stribeck_closed_form(np.array(v))
    z_ss = v / a
    for dt in (1e-7, 1e-4, 1e-2, 10.0):
        state, mean_force = PAPER.step(np.array([z0]), v, dt)
        z_exact = z_ss + (z0 - z_ss) * np.exp(-a * dt)
        np.testing.assert_allclose(state[0], z_exact, rtol=1e-12, atol=1e-20)
        # Mean force = impulse / dt of F(t) = sigma0 z(t) + sigma1 zdot(t) + sigma2 v.
        mean_z = z_ss + (z0 - z_ss) * (1 - np.exp(-a * dt)) / (a * dt)
        impulse_rate = SIGMA0 * mean_z + SIGMA1 * (z_exact - z0) / dt + SIGMA2 * v
        np.testing.assert_allclose(mean_force, impulse_rate, rtol=1e-9)
    two_half_steps = PAPER.step(PAPER.step(np.array([z0]), v, 5e-4)[0], v, 5e-4)[0]
    np.testing.assert_allclose(two_half_steps, PAPER.step(np.array([z0]), v, 1e-3)[0], rtol=1e-12)


def test_lugre_step_of_zero_length_returns_the_state_and_the_instantaneous_force():
    state = np.array([7e-6])
    new_state, mean_force = PAPER.step(state, 3e-3, 0.0)
    np.testing.assert_array_equal(new_state, state)
    np.testing.assert_allclose(mean_force, PAPER.force(state, 3e-3), rtol=1e-12)


def test_friction_models_never_return_nan_for_finite_input():
    grasp = NormalLoadLuGre(SIGMA0, SIGMA1, SIGMA2, mu_c=0.6, mu_s=0.8, vs=VS)
    z = np.array([[0.0, 1e-5, -1e3, 1e3]])
    v = np.array([0.0, 0.0, 1e6, -1e-300])
    for dt in (0.0, 1e-12, 1e-4, 1e6):
        for out in (*PAPER.step(z, v, dt), PAPER.force(z, v), PAPER.derivative(z, v)):
            assert np.all(np.isfinite(out))
        for load in (0.0, -1.0, 1e-300, 5.0):
            outputs = (
                *grasp.step(z, v, dt, normal_force=load),
                grasp.force(z, v, normal_force=load),
                grasp.derivative(z, v, normal_force=load),
            )
            assert all(np.all(np.isfinite(out)) for out in outputs)
        assert np.all(np.isfinite(Dahl(sigma=SIGMA0, fc=FC).step(z, v, dt)[1]))


def test_step_rejects_a_negative_time_step():
    with pytest.raises(ConfigurationError) as info:
        PAPER.step(PAPER.initial_state(), 0.1, -1e-3)
    assert info.value.name == "dt"


# --- LuGre: the 1995 paper's behaviour ------------------------------------------------


def test_force_ramped_to_95_percent_of_static_friction_and_held_moves_block_micrometres():
    hold = 0.95 * FS
    t = np.linspace(0.0, 20.0, 2001)
    r = simulate_block(PAPER, t, force=lambda s: hold * min(s / 10.0, 1.0))
    # Quasi-static presliding (v << vs, so g = Fs): dz/dx = 1 - sigma0 z / Fs, rest at
    # sigma0 z = u, hence x = -(Fs / sigma0) ln(1 - u / Fs) = 44.9 um.
    closed_form = -(FS / SIGMA0) * np.log(1.0 - hold / FS)
    assert r.position[-1] == pytest.approx(closed_form, rel=0.03)
    assert 0.0 < r.position.max() < 50e-6
    # Held: no creep to sliding; the bristles carry the whole applied force.
    assert abs(r.velocity[-1]) < 1e-9
    assert abs(r.position[-1] - r.position[-501]) < 1e-9
    assert SIGMA0 * r.deflection[-1] == pytest.approx(hold, rel=1e-6)


def test_spring_pulled_block_shows_stick_slip_of_constant_period():
    t = np.linspace(0.0, 40.0, 40001)
    r = simulate_block(PAPER, t, spring_stiffness=2.0, spring_end=lambda s: 0.1 * s)
    slips = upward_crossings(t, r.velocity, 0.05)
    periods = np.diff(slips)
    assert len(periods) >= 4
    # Measured: first slip at 7.54 s, then a period of 6.363 s.
    np.testing.assert_allclose(periods, periods.mean(), rtol=0.01)
    # Each slip starts when the spring force reaches the static friction level.
    peaks = [r.applied_force[(t > s - 1.0) & (t < s)].max() for s in slips]
    np.testing.assert_allclose(peaks, FS, rtol=0.02)


def test_discrete_step_plant_reproduces_the_stiff_solver_stick_slip():
    t = np.linspace(0.0, 16.0, 16001)
    stiff = simulate_block(PAPER, t, spring_stiffness=2.0, spring_end=lambda s: 0.1 * s)
    td, x, v, _ = discrete_block(
        PAPER.step,
        PAPER.initial_state(),
        1e-3,
        16.0,
        spring_stiffness=2.0,
        spring_end=lambda s: 0.1 * s,
    )
    np.testing.assert_allclose(
        upward_crossings(td, v, 0.05), upward_crossings(t, stiff.velocity, 0.05), atol=0.01
    )
    assert np.max(np.abs(x - stiff.position)) < 2e-3


def test_break_away_force_falls_as_the_force_rate_rises():
    # Break-away: the applied force u = rate t when the velocity first exceeds the
    # Stribeck velocity vs, i.e. when the block leaves presliding.
    rates = [1.0, 2.0, 5.0, 10.0, 20.0, 50.0]
    break_away = []
    for rate in rates:
        t = np.linspace(0.0, 3.0 / rate, 6001)
        r = simulate_block(PAPER, t, force=lambda s, rate=rate: rate * s)
        break_away.append(rate * upward_crossings(t, r.velocity, VS)[0])
    # Measured: 1.461, 1.437, 1.380, 1.308, 1.190, 0.853 N.
    assert np.all(np.diff(break_away) < 0.0)
    assert break_away[0] > 0.95 * FS
    assert break_away[-1] < 0.7 * break_away[0]


def test_frictional_lag_loop_area_grows_with_frequency():
    omega = np.array([1.0, 10.0, 25.0])
    v0, amplitude, n, cycles = 1e-3, 0.9e-3, 2000, 3
    dt = 2.0 * np.pi / omega / n
    state = PAPER.initial_state(omega.shape)
    v_cycle, f_cycle = np.zeros((n, 3)), np.zeros((n, 3))
    for i in range(cycles * n):
        v_held = v0 + amplitude * np.sin(omega * (i + 0.5) * dt)
        state, _ = PAPER.step(state, v_held, dt)
        v_end = v0 + amplitude * np.sin(omega * (i + 1) * dt)
        v_cycle[i % n], f_cycle[i % n] = v_end, PAPER.force(state, v_end)
    areas = [loop_area(v_cycle[:, j], f_cycle[:, j]) for j in range(3)]
    # Measured: 1.16e-5, 8.82e-5, 1.40e-4 N m/s.
    assert areas[0] < areas[1] < areas[2]
    assert areas[0] > 0.0

    # Cross-check the middle loop with a stiff solver on the bristle equation alone.
    w = omega[1]
    t = np.linspace(2, 3, 4001) * 2 * np.pi / w
    sol = solve_ivp(
        lambda s, z: PAPER.derivative(z, v0 + amplitude * np.sin(w * s)),
        (0.0, t[-1]),
        [0.0],
        method="Radau",
        t_eval=t,
        rtol=1e-8,
        atol=1e-12,
    )
    v = v0 + amplitude * np.sin(w * t)
    assert loop_area(v[:-1], PAPER.force(sol.y, v)[:-1]) == pytest.approx(areas[1], rel=0.01)


# --- Dahl, Karnopp, Coulomb ----------------------------------------------------------


DAHL = Dahl(sigma=1e4, fc=1.7)


def test_dahl_discrete_update_is_rate_independent():
    rng = np.random.default_rng(3)
    positions = np.cumsum(rng.normal(0.0, 1e-4, 300))
    increments = np.diff(positions)
    forces = []
    for dt in (1e-4, 1.0, 1e3):
        state, history = DAHL.initial_state(), []
        for dx in increments:
            state, _ = DAHL.step(state, dx / dt, dt)
            history.append(state[0])
        forces.append(history)
    np.testing.assert_allclose(forces[1], forces[0], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(forces[2], forces[0], rtol=1e-12, atol=1e-15)


def test_dahl_force_converges_to_plus_and_minus_coulomb_level():
    state = DAHL.initial_state()
    for _ in range(100):  # 100 increments of 0.2 fc / sigma: 20 characteristic lengths
        state, _ = DAHL.step(state, 0.2 * DAHL.fc / DAHL.sigma, 1.0)
    assert state[0] == pytest.approx(DAHL.fc, rel=1e-8)
    for _ in range(100):
        state, _ = DAHL.step(state, -0.2 * DAHL.fc / DAHL.sigma, 1.0)
    assert state[0] == pytest.approx(-DAHL.fc, rel=1e-8)
    np.testing.assert_array_equal(DAHL.steady_state_force([-2.0, 0.0, 3.0]), [-1.7, 0.0, 1.7])


def test_dahl_continuous_and_discrete_forms_agree_for_small_increments():
    amplitude = 20 * DAHL.fc / DAHL.sigma  # x(t) = A sin t, several reversals
    t = np.linspace(0.0, 4 * np.pi, 20001)
    sol = solve_ivp(
        lambda s, f: DAHL.derivative(f, amplitude * np.cos(s)),
        (0.0, t[-1]),
        [0.0],
        method="LSODA",
        t_eval=t,
        rtol=1e-10,
        atol=1e-12,
    )
    state, discrete = DAHL.initial_state(), [0.0]
    x = amplitude * np.sin(t)
    for dx in np.diff(x):
        state, _ = DAHL.step(state, dx, 1.0)  # eq 3 with x_{i+1} - x_i = dx
        discrete.append(state[0])
    np.testing.assert_allclose(discrete, sol.y[0], atol=1e-3 * DAHL.fc)


def test_dahl_is_lugre_without_damping_viscosity_and_stribeck_effect():
    # With sigma1 = sigma2 = 0 and fs = fc, LuGre's F = sigma0 z obeys Dahl's eq 2.
    lugre = LuGre(sigma0=DAHL.sigma, sigma1=0.0, sigma2=0.0, fc=DAHL.fc, fs=DAHL.fc, vs=1.0)
    v = np.linspace(-0.02, 0.03, 7)
    z = np.linspace(-1e-4, 1e-4, 7)[None]
    lugre_state, lugre_force = lugre.step(z, v, 1e-3)
    dahl_state, dahl_force = DAHL.step(DAHL.sigma * z, v, 1e-3)
    np.testing.assert_allclose(dahl_state, DAHL.sigma * lugre_state, rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(dahl_force, lugre_force, rtol=1e-10, atol=1e-14)


KARNOPP = Karnopp(fc=1.7, fb=2.0, v_min=1e-3)


def test_karnopp_sticks_when_applied_force_below_break_away_inside_dead_zone():
    applied = np.array([-1.9, -0.5, 0.0, 1.2, 1.99])
    for v in (0.0, 5e-4, -9e-4):
        np.testing.assert_array_equal(
            KARNOPP.force(KARNOPP.initial_state(), v, applied_force=applied), applied
        )
    # A block at rest under a sub-break-away force does not move at all.
    _, x, v, _ = discrete_block(
        KARNOPP.step, KARNOPP.initial_state(), 1e-3, 1.0, force=lambda t: 1.9
    )
    assert np.all(x == 0.0) and np.all(v == 0.0)


def test_karnopp_holds_break_away_force_when_applied_force_exceeds_it_inside_dead_zone():
    force = KARNOPP.force(KARNOPP.initial_state(), 2e-4, applied_force=np.array([-5.0, 2.5]))
    np.testing.assert_array_equal(force, [-2.0, 2.0])


def test_karnopp_gives_coulomb_force_outside_dead_zone():
    v = np.array([-1.0, -1e-3, 1e-3, 0.3])
    for applied in (0.0, 1.0, -10.0):
        np.testing.assert_array_equal(
            KARNOPP.force(KARNOPP.initial_state(), v, applied_force=applied), 1.7 * np.sign(v)
        )


def test_coulomb_viscous_force_matches_closed_form():
    model = CoulombViscous(fc=0.8, fv=2.5)
    v = np.array([-2.0, -1e-9, 0.0, 1e-9, 0.5])
    expected = np.array([-0.8 - 5.0, -0.8 - 2.5e-9, 0.0, 0.8 + 2.5e-9, 0.8 + 1.25])
    np.testing.assert_allclose(model.force(model.initial_state(), v), expected, rtol=1e-15)
    new_state, mean_force = model.step(model.initial_state(), v, 1e-3)
    assert new_state.shape == (0, 5)
    np.testing.assert_allclose(mean_force, expected, rtol=1e-15)


# --- normal load (seed 000) ------------------------------------------------------------


GRASP = NormalLoadLuGre(SIGMA0, SIGMA1, SIGMA2, mu_c=0.6, mu_s=0.8, vs=VS)


def test_normal_load_lugre_is_lugre_with_coulomb_and_static_levels_scaled_by_load():
    load = 2.5
    fixed = LuGre(SIGMA0, SIGMA1, SIGMA2, fc=0.6 * load, fs=0.8 * load, vs=VS)
    v = np.linspace(-3e-3, 3e-3, 9)
    z = np.linspace(-2e-5, 2e-5, 9)[None]
    grasp_state, grasp_force = GRASP.step(z, v, 1e-4, normal_force=load)
    fixed_state, fixed_force = fixed.step(z, v, 1e-4)
    np.testing.assert_allclose(grasp_state, fixed_state, rtol=1e-14)
    np.testing.assert_allclose(grasp_force, fixed_force, rtol=1e-14)
    np.testing.assert_allclose(GRASP.force(z, v, normal_force=load), fixed.force(z, v))
    np.testing.assert_allclose(GRASP.derivative(z, v, normal_force=load), fixed.derivative(z, v))


def test_the_unchecked_step_on_floats_and_on_arrays_is_the_models_step():
    rng = np.random.default_rng(7)
    z = rng.uniform(-3e-5, 3e-5, 400)
    v = np.concatenate([rng.uniform(-0.2, 0.2, 300), rng.uniform(-1e-6, 1e-6, 99), [0.0]])
    load = np.concatenate([rng.uniform(0.0, 20.0, 390), np.full(10, -1.0)])  # lost contact
    mu_c = rng.uniform(0.2, 0.6, 400)
    mu_s = mu_c + rng.uniform(0.0, 0.3, 400)
    coefficients = (1e5, 1e2, 1.0, mu_c, mu_s, 1e-3)
    arrays = normal_load_lugre_step(np, z, v, 5e-5, load, *coefficients)
    for k in range(0, 400, 7):
        model = NormalLoadLuGre(1e5, 1e2, 1.0, mu_c=mu_c[k], mu_s=mu_s[k], vs=1e-3)
        floats = normal_load_lugre_step(FLOAT_MATH, z[k], v[k], 5e-5, load[k], *model.coefficients)
        checked = model.step(np.array([z[k]]), v[k], 5e-5, normal_force=load[k])
        assert isinstance(floats[0], float) and isinstance(floats[1], float)
        for one, other in zip(floats, (arrays[0][k], arrays[1][k]), strict=True):
            assert one == pytest.approx(other, rel=1e-14, abs=1e-300)
        assert checked[0][0] == pytest.approx(floats[0], rel=1e-14, abs=1e-300)
        assert checked[1] == pytest.approx(floats[1], rel=1e-14, abs=1e-300)


def test_normal_load_lugre_accepts_and_ignores_the_applied_force_as_lugre_does():
    z, v, load = np.array([1e-5]), 2e-3, 2.5
    pushed = GRASP.step(z, v, 1e-4, normal_force=load, applied_force=7.0)
    for got, free in zip(pushed, GRASP.step(z, v, 1e-4, normal_force=load), strict=True):
        np.testing.assert_array_equal(got, free)
    kwargs = {"normal_force": load, "applied_force": 7.0}
    np.testing.assert_array_equal(GRASP.force(z, v, **kwargs), GRASP.force(z, v, normal_force=load))
    np.testing.assert_array_equal(
        GRASP.derivative(z, v, **kwargs), GRASP.derivative(z, v, normal_force=load)
    )


def test_normal_load_lugre_dry_friction_is_proportional_to_normal_load():
    v = np.array([-0.1, -1e-4, 2e-3, 0.5])
    dry = GRASP.steady_state_force(v, normal_force=1.0) - SIGMA2 * v
    for load in (0.5, 3.0, 40.0):
        np.testing.assert_allclose(
            GRASP.steady_state_force(v, normal_force=load) - SIGMA2 * v, load * dry, rtol=1e-12
        )


def test_normal_load_lugre_without_contact_leaves_only_viscous_force():
    z = np.array([[1e-5, -1e-5]])
    v = np.array([0.01, -0.2])
    for load in (0.0, -3.0):
        new_state, mean_force = GRASP.step(z, v, 1e-4, normal_force=load)
        np.testing.assert_allclose(new_state, 0.0, atol=1e-12)
        end_force = GRASP.force(new_state, v, normal_force=load)
        np.testing.assert_allclose(end_force, SIGMA2 * v, atol=1e-6)
        assert np.all(np.isfinite(mean_force))


# --- dissipation -----------------------------------------------------------------------


@pytest.mark.parametrize(
    ("step", "n_states"),
    [
        (CoulombViscous(fc=1.0, fv=0.4).step, 0),
        (DAHL.step, 1),
        (PAPER.step, 1),
        (lambda s, v, dt: GRASP.step(s, v, dt, normal_force=2.0), 1),
    ],
    ids=["coulomb_viscous", "dahl", "lugre", "normal_load_lugre"],
)
@pytest.mark.parametrize("amplitude", [1e-5, 1e-3, 0.1])
def test_friction_does_negative_work_on_the_body_over_a_closed_velocity_cycle(
    step, n_states, amplitude
):
    # v = A sin(w t) returns the body to its start; the work friction does on the body
    # over the third cycle, -sum(F v dt) with the force averaged over each step, is < 0.
    omega, n = 2 * np.pi, 4000
    dt = 1.0 / n
    state = np.zeros((n_states,))
    work = 0.0
    for i in range(3 * n):
        v = amplitude * np.sin(omega * (i + 0.5) * dt)
        state, force = step(state, v, dt)
        if i >= 2 * n:
            work -= float(force) * v * dt
    assert work < 0.0


def test_karnopp_friction_does_negative_work_on_a_driven_block_over_a_cycle():
    _, _, _, power = discrete_block(
        KARNOPP.step,
        KARNOPP.initial_state(),
        1e-3,
        3.0,
        force=lambda t: 3.0 * np.sin(2 * np.pi * t),
    )
    assert -np.sum(power[2000:]) * 1e-3 < 0.0


# --- vectorisation, validation -----------------------------------------------------------


@dataclass(frozen=True)
class UnderLoad:
    """A NormalLoadLuGre at a fixed normal load (N): the plant interface it offers a plant."""

    model: NormalLoadLuGre
    normal_force: float

    @property
    def n_states(self) -> int:
        return self.model.n_states

    def initial_state(self, shape: tuple[int, ...] = ()) -> np.ndarray:
        return self.model.initial_state(shape)

    def derivative(self, state, velocity, *, applied_force=0.0) -> np.ndarray:
        load = self.normal_force
        return self.model.derivative(
            state, velocity, normal_force=load, applied_force=applied_force
        )

    def force(self, state, velocity, *, applied_force=0.0) -> np.ndarray:
        load = self.normal_force
        return self.model.force(state, velocity, normal_force=load, applied_force=applied_force)

    def step(self, state, velocity, dt, *, applied_force=0.0) -> tuple[np.ndarray, np.ndarray]:
        load = self.normal_force
        return self.model.step(state, velocity, dt, normal_force=load, applied_force=applied_force)


PLANT_MODELS: list[FrictionModel] = [
    CoulombViscous(1.0, 0.4),
    KARNOPP,
    DAHL,
    PAPER,
    UnderLoad(GRASP, normal_force=2.5),
]


@pytest.mark.parametrize("model", PLANT_MODELS, ids=lambda m: type(m).__name__)
def test_every_model_offers_the_plant_interface_with_states_first(model):
    state = model.initial_state((4, 3))
    assert state.shape == (model.n_states, 4, 3)
    assert model.derivative(state, np.zeros((4, 3))).shape == state.shape
    assert model.force(state, 0.1).shape == (4, 3)
    scalar_state, scalar_force = model.step(model.initial_state(), 0.1, 1e-3)
    assert scalar_state.shape == (model.n_states,) and np.shape(scalar_force) == ()


@pytest.mark.parametrize("model", PLANT_MODELS, ids=lambda m: type(m).__name__)
def test_a_batch_steps_like_the_same_contacts_one_by_one(model):
    v = np.array([-0.2, -5e-4, 0.0, 3e-4, 0.05])
    applied = np.array([0.5, -2.5, 1.0, 0.3, -0.2])
    state = model.initial_state(v.shape) + 1e-6
    batch_state, batch_force = model.step(state, v, 1e-3, applied_force=applied)
    assert batch_state.shape == (model.n_states, 5) and batch_force.shape == (5,)
    for j in range(5):
        one_state, one_force = model.step(state[:, j], v[j], 1e-3, applied_force=applied[j])
        np.testing.assert_allclose(batch_state[:, j], one_state, rtol=1e-13)
        np.testing.assert_allclose(batch_force[j], one_force, rtol=1e-13)


def lugre_kwargs(**change: float) -> dict[str, float]:
    kwargs = {"sigma0": SIGMA0, "sigma1": SIGMA1, "sigma2": SIGMA2, "fc": FC, "fs": FS, "vs": VS}
    return kwargs | change


def grasp_kwargs(**change: float) -> dict[str, float]:
    kwargs = {"sigma0": SIGMA0, "sigma1": SIGMA1, "sigma2": SIGMA2, "mu_c": 0.6, "mu_s": 0.8}
    return kwargs | {"vs": VS} | change


@pytest.mark.parametrize(
    ("cls", "kwargs", "name"),
    [
        (LuGre, lugre_kwargs(sigma0=-1e5), "sigma0"),
        (LuGre, lugre_kwargs(sigma0=0.0), "sigma0"),
        (LuGre, lugre_kwargs(sigma1=-1.0), "sigma1"),
        (LuGre, lugre_kwargs(sigma2=float("nan")), "sigma2"),
        (LuGre, lugre_kwargs(fc=0.0), "fc"),
        (LuGre, lugre_kwargs(fs=0.9), "fs"),
        (LuGre, lugre_kwargs(vs=0.0), "vs"),
        (LuGre, lugre_kwargs(vs=-1e-3), "vs"),
        (NormalLoadLuGre, grasp_kwargs(sigma0=-1.0), "sigma0"),
        (NormalLoadLuGre, grasp_kwargs(mu_c=0.0), "mu_c"),
        (NormalLoadLuGre, grasp_kwargs(mu_s=0.5), "mu_s"),
        (NormalLoadLuGre, grasp_kwargs(vs=0.0), "vs"),
        (Dahl, {"sigma": -1.0, "fc": 1.0}, "sigma"),
        (Dahl, {"sigma": 1.0, "fc": 0.0}, "fc"),
        (Karnopp, {"fc": 1.7, "fb": 1.0, "v_min": 1e-3}, "fb"),
        (Karnopp, {"fc": -1.0, "fb": 1.0, "v_min": 1e-3}, "fc"),
        (Karnopp, {"fc": 1.7, "fb": 2.0, "v_min": 0.0}, "v_min"),
        (CoulombViscous, {"fc": -0.1}, "fc"),
        (CoulombViscous, {"fc": 1.0, "fv": -0.1}, "fv"),
    ],
)
def test_bad_parameters_raise_configuration_error_naming_the_parameter(cls, kwargs, name):
    with pytest.raises(ConfigurationError) as info:
        cls(**kwargs)
    assert info.value.name == name
    assert name in str(info.value)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"mass": 0.0}, "mass"),
        ({"spring_stiffness": 2.0}, "spring_end"),
        ({"spring_stiffness": -2.0, "spring_end": lambda t: t}, "spring_stiffness"),
        ({"method": "RK45"}, "method"),
        ({"rtol": 0.0}, "rtol"),
    ],
)
def test_simulate_block_rejects_bad_arguments(kwargs, name):
    with pytest.raises(ConfigurationError) as info:
        simulate_block(PAPER, [0.0, 1.0], **kwargs)
    assert info.value.name == name
    with pytest.raises(ConfigurationError):
        simulate_block(PAPER, [1.0, 0.0])


@pytest.mark.parametrize(
    "model",
    [
        CoulombViscous(fc=1.7, fv=0.3),
        Karnopp(fc=1.7, fb=2.0, v_min=1e-3),
        Dahl(sigma=2.0e4, fc=1.7),
        LuGre(sigma0=1e5, sigma1=316.0, sigma2=0.4, fc=1.0, fs=1.5, vs=1e-3),
    ],
)
def test_the_float_step_equals_the_array_step(model):
    rng = np.random.default_rng(3)
    state = model.initial_state()
    for _ in range(300):
        velocity = float(rng.choice([0.0, 5e-4, -5e-4, 1e-2, -0.3, 1.2]) * rng.uniform(0.5, 2))
        applied, dt = float(rng.normal(scale=2.0)), float(rng.uniform(1e-5, 1e-3))
        new, force = model.step(state, velocity, dt, applied_force=applied)
        new_values, force_value = model.step_values(tuple(state.tolist()), velocity, dt, applied)
        assert force_value == pytest.approx(float(force), rel=1e-12, abs=1e-15)
        assert new_values == pytest.approx(tuple(new.tolist()), rel=1e-12, abs=1e-18)
        state = new
