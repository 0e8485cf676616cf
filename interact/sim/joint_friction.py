"""Joint friction of the plant: viscous plus Coulomb with true sticking.

The identified model of the SMART3-S2 has ``Fv qdot + Fs sign(qdot)`` (Calanca et al.,
IEEE TCST 2011). A plain ``sign()`` makes a simulated joint chatter about zero speed
and never hold still. Here the Coulomb part is set-valued, as in Moreau-Jean
time-stepping: over one step of length ``dt`` the end-of-step velocity ``v+`` and the
friction torques ``f`` satisfy

    v+ = v_free - W f,     W = dt B(q)^-1,
    f_i = Fs_i sign(v+_i) if v+_i != 0,   |f_i| <= Fs_i if v+_i = 0,

a box-constrained linear complementarity problem. It has a unique solution since ``W``
is symmetric positive definite; projected Gauss-Seidel finds it. A joint then sticks
exactly while the torque on it stays inside the friction cone, and friction never
adds energy (it is the maximal-dissipation impulse).
"""

from __future__ import annotations

import numpy as np

from interact.errors import ConfigurationError

__all__ = ["CoulombFrictionSolver"]


class CoulombFrictionSolver:
    """Projected Gauss-Seidel solution of the joint Coulomb friction impulse.

    Args:
        coulomb: ``Fs`` per joint (N m), >= 0.
        tolerance: Stop when no friction torque changes by more than this (N m).
        max_sweeps: Upper bound on Gauss-Seidel sweeps per step.
    """

    def __init__(self, coulomb: np.ndarray, tolerance: float = 1e-9, max_sweeps: int = 50):
        coulomb = np.asarray(coulomb, dtype=float)
        if coulomb.ndim != 1 or np.any(coulomb < 0.0) or not np.all(np.isfinite(coulomb)):
            raise ConfigurationError("coulomb", coulomb, "must be a vector of finite values >= 0")
        self.coulomb = coulomb
        self.tolerance = float(tolerance)
        self.max_sweeps = int(max_sweeps)
        self._limits: list[float] = coulomb.tolist()
        self._any = any(limit > 0.0 for limit in self._limits)
        self._warm = [0.0] * len(self._limits)

    def reset(self) -> None:
        """Forget the warm start."""
        self._warm = [0.0] * len(self._limits)

    def solve(self, free_velocity: np.ndarray, delassus: np.ndarray) -> np.ndarray:
        """Friction torques ``f`` (N m) for one step.

        Args:
            free_velocity: ``v_free``, the end-of-step velocity without Coulomb friction.
            delassus: ``W = dt B^-1`` (s / (kg m^2)).

        Returns:
            ``f``; the caller sets ``v+ = v_free - W f``.
        """
        rows = np.asarray(delassus, dtype=float).tolist()
        return np.array(self.solve_values(np.asarray(free_velocity, dtype=float).tolist(), rows))

    def solve_values(self, free_velocity: list[float], delassus: list[list[float]]) -> list[float]:
        """:meth:`solve` on lists of floats (the simulator's path), returning a list."""
        limits = self._limits
        if not self._any:
            return [0.0] * len(limits)
        force = list(self._warm)
        joints = range(len(limits))
        for _ in range(self.max_sweeps):
            largest_change = 0.0
            for i in joints:
                limit = limits[i]
                if limit == 0.0:
                    continue
                row = delassus[i]
                velocity_i = free_velocity[i] - sum(w * f for w, f in zip(row, force, strict=True))
                updated = min(limit, max(-limit, force[i] + velocity_i / row[i]))
                change = abs(updated - force[i])
                if change > largest_change:
                    largest_change = change
                force[i] = updated
            if largest_change <= self.tolerance:
                break
        self._warm = force
        return list(force)
