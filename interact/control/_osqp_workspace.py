"""One small dense QP kept in an OSQP workspace across control steps, warm-started.

The problem, of fixed shape (``n`` variables, ``m`` rows)::

    min  1/2 x^T P x + c^T x    s.t.  l <= A x <= u

with ``P`` (n x n, symmetric) and ``A`` (m x n) dense. qpsolvers' ``solve_qp`` sets up a
fresh OSQP workspace on every call: it allocates, scales and factorises the KKT matrix
and starts ADMM from zero. A control loop solves a problem of the same shape every
period whose data moves a little, so here the workspace is set up once; each solve
writes the new numbers into it (every entry of ``P``'s upper triangle and of ``A`` is a
structural non-zero, so the sparsity pattern never changes) and ADMM starts from the
previous solution and multipliers (OSQP's warm start).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import osqp
from scipy import sparse

__all__ = ["OSQPWorkspace"]


def _dense_pattern(rows: int, columns: int, upper: bool) -> tuple[np.ndarray, np.ndarray]:
    """Row and column indices of every entry (of the upper triangle), in CSC order."""
    pairs = [(i, j) for j in range(columns) for i in range(rows) if not upper or i <= j]
    row_index, column_index = zip(*pairs, strict=True)
    return np.array(row_index), np.array(column_index)


def _csc(values: np.ndarray, rows: np.ndarray, columns: np.ndarray, shape: tuple[int, int]) -> Any:
    """Return a CSC matrix of every listed entry, zeros kept (OSQP's fixed pattern)."""
    data = values[rows, columns]
    pointers = np.searchsorted(columns, np.arange(shape[1] + 1))
    return sparse.csc_matrix((data, rows, pointers), shape=shape)


class OSQPWorkspace:
    """A persistent OSQP problem of ``n`` variables and ``m`` constraint rows.

    Args:
        n: Number of variables.
        m: Number of rows of ``A``.
        settings: OSQP settings (``eps_abs``, ``max_iter``, ...); ``verbose`` is off.
    """

    def __init__(self, n: int, m: int, settings: Mapping[str, Any]):
        self.n, self.m = n, m
        self.settings = {**settings, "verbose": False, "warm_starting": True}
        self._p_rows, self._p_columns = _dense_pattern(n, n, upper=True)
        self._a_rows, self._a_columns = _dense_pattern(m, n, upper=False)
        # the same entries as flat (row-major) indices: ``take`` reads them at a third the cost
        self._p_flat = self._p_rows * n + self._p_columns
        self._a_flat = self._a_rows * n + self._a_columns
        self._solver: Any = None

    def reset(self) -> None:
        """Drop the workspace: the next solve sets it up afresh and starts from zero."""
        self._solver = None

    def solve(
        self,
        cost: np.ndarray,
        linear: np.ndarray,
        rows: np.ndarray,
        lower: np.ndarray,
        upper: np.ndarray,
    ) -> np.ndarray | None:
        """Return the minimiser, or None when OSQP does not report it solved.

        Contradictory or impossible bounds (some ``lower > upper``, a NaN, ``upper =
        -inf``: a plant running away) give None without calling OSQP; so does other data
        OSQP's setup refuses.

        Args:
            cost: ``P`` (n x n, symmetric; its upper triangle is read).
            linear: ``c`` (n).
            rows: ``A`` (m x n).
            lower: ``l`` (m); ``-inf`` for a free side.
            upper: ``u`` (m); ``+inf`` for a free side.
        """
        # contradictory bounds, NaN ones, or an upper bound of -inf (a lower of +inf):
        # OSQP's setup would raise, its update would solve as if they were not there
        if not ((lower <= upper) & (upper != -np.inf) & (lower != np.inf)).all():
            self._solver = None
            return None
        try:
            if self._solver is None:
                self._solver = osqp.OSQP()
                self._solver.setup(
                    _csc(cost, self._p_rows, self._p_columns, (self.n, self.n)),
                    linear,
                    _csc(rows, self._a_rows, self._a_columns, (self.m, self.n)),
                    lower,
                    upper,
                    **self.settings,
                )
            else:
                p_values, a_values = cost.take(self._p_flat), rows.take(self._a_flat)
                self._solver.update(q=linear, l=lower, u=upper, Px=p_values, Ax=a_values)
        except (ValueError, osqp.OSQPException):  # OSQP's validation refused the data
            self._solver = None
            return None
        result = self._solver.solve(raise_error=False)
        if result.info.status != "solved" or result.x is None:
            self._solver = None  # a failed solve leaves no iterate worth starting from
            return None
        return np.array(result.x, dtype=float)
