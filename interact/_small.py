"""Closed-form 3x3 linear algebra on floats, for the control and simulation loops.

A 3x3 inverse or singular value through NumPy costs 4-15 us of call overhead, more than
a hundred times its arithmetic. These are the closed forms, on matrices given as three
rows of three floats; ``tests/test_small.py`` holds them to NumPy on random matrices.
:func:`pseudo_inverse` is ``numpy.linalg.pinv``'s own steps without its argument
handling, the same numbers bit for bit (held with ``==`` in the tests).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

Row = Sequence[float]
Matrix3 = Sequence[Row]

__all__ = [
    "cross3",
    "inverse3",
    "inverse_and_det3",
    "matmul3",
    "matvec3",
    "pseudo_inverse",
    "singular_value_floor3",
    "smallest_singular_value3",
]


def cross3(a: Row, b: Row) -> list[float]:
    """Return ``a x b``."""
    return [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]


def matvec3(m: Matrix3, v: Row) -> list[float]:
    """Return ``m v``."""
    return [
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    ]


def matmul3(a: Matrix3, b: Matrix3) -> list[list[float]]:
    """Return ``a b``."""
    return [
        [a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j] for j in range(3)]
        for i in range(3)
    ]


def inverse3(m: Matrix3) -> list[list[float]]:
    """Return ``m^-1`` by the adjugate (Cramer's rule); ``m`` must be invertible.

    Raises:
        ZeroDivisionError: ``det m = 0``.
    """
    return inverse_and_det3(m)[0]


def inverse_and_det3(m: Matrix3) -> tuple[list[list[float]], float]:
    """Return ``m^-1`` (adjugate over determinant) and ``det m``.

    Raises:
        ZeroDivisionError: ``det m = 0``.
    """
    (a, b, c), (d, e, f), (g, h, i) = m
    co_a, co_b, co_c = e * i - f * h, f * g - d * i, d * h - e * g
    det = a * co_a + b * co_b + c * co_c
    scale = 1.0 / det
    inverse = [
        [co_a * scale, (c * h - b * i) * scale, (b * f - c * e) * scale],
        [co_b * scale, (a * i - c * g) * scale, (c * d - a * f) * scale],
        [co_c * scale, (b * g - a * h) * scale, (a * e - b * d) * scale],
    ]
    return inverse, det


def singular_value_floor3(m: Matrix3, det: float) -> float:
    """Return a lower bound of the smallest singular value: ``2 |det m| / ||m||_F^2``.

    From ``sigma_1 sigma_2 <= (sigma_1^2 + sigma_2^2) / 2 <= ||m||_F^2 / 2``: a test
    that needs no eigenvalues when the matrix is far from singular.
    """
    (a, b, c), (d, e, f), (g, h, i) = m
    frobenius = a * a + b * b + c * c + d * d + e * e + f * f + g * g + h * h + i * i
    return 2.0 * abs(det) / frobenius if frobenius > 0.0 else 0.0


def smallest_singular_value3(m: Matrix3) -> float:
    """Return the smallest singular value of ``m``: the root of the least eigenvalue of m m^T.

    Eigenvalues of the symmetric ``m m^T`` in closed form (Smith, Comm. ACM 4(4), 1961).
    Absolute accuracy about 1e-16 times the largest eigenvalue: ample to compare with a
    damping threshold, not meant for singular values near rounding.
    """
    (a, b, c), (d, e, f), (g, h, i) = m
    s00, s11, s22 = a * a + b * b + c * c, d * d + e * e + f * f, g * g + h * h + i * i
    s01, s02, s12 = a * d + b * e + c * f, a * g + b * h + c * i, d * g + e * h + f * i
    off = s01 * s01 + s02 * s02 + s12 * s12
    if off == 0.0:
        return math.sqrt(max(min(s00, s11, s22), 0.0))
    mean = (s00 + s11 + s22) / 3.0
    d0, d1, d2 = s00 - mean, s11 - mean, s22 - mean
    p = math.sqrt((d0 * d0 + d1 * d1 + d2 * d2 + 2.0 * off) / 6.0)
    # det((S - mean I) / p) / 2, the cosine of three times the angle of the roots
    half_det = (
        d0 * (d1 * d2 - s12 * s12) - s01 * (s01 * d2 - s12 * s02) + s02 * (s01 * s12 - d1 * s02)
    ) / (2.0 * p * p * p)
    angle = math.acos(min(max(half_det, -1.0), 1.0)) / 3.0
    least = mean + 2.0 * p * math.cos(angle + 2.0 * math.pi / 3.0)
    return math.sqrt(max(least, 0.0))


def pseudo_inverse(matrix: np.ndarray, rcond: float) -> np.ndarray:
    """Return ``matrix^+`` of a real 2-D array, ``numpy.linalg.pinv(matrix, rcond)``'s steps.

    One thin SVD ``U S V^T``; singular values at or below ``rcond`` times the largest are
    dropped, the others inverted: ``V S^+ U^T``.
    """
    u, singular, vt = np.linalg.svd(matrix, full_matrices=False)
    values = singular.tolist()
    cutoff = rcond * max(values)
    inverse = np.array([1.0 / value if value > cutoff else 0.0 for value in values])
    return vt.T @ (inverse[:, np.newaxis] * u.T)
