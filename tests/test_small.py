"""Closed-form 3x3 maths of the control loop, against NumPy on random matrices."""

import numpy as np
import pytest

from interact._small import (
    cross3,
    inverse3,
    inverse_and_det3,
    matmul3,
    matvec3,
    pseudo_inverse,
    singular_value_floor3,
    smallest_singular_value3,
)


@pytest.fixture()
def matrices(rng):
    return [rng.normal(size=(3, 3)) * rng.uniform(0.05, 3.0, size=3) for _ in range(2000)]


def test_products_and_inverse_equal_numpy(matrices, rng):
    for m in matrices[:200]:
        v, other = rng.normal(size=3), rng.normal(size=(3, 3))
        assert matvec3(m.tolist(), v.tolist()) == pytest.approx(m @ v, abs=1e-12)
        assert np.array(matmul3(m.tolist(), other.tolist())) == pytest.approx(m @ other, abs=1e-12)
        inverse, det = inverse_and_det3(m.tolist())
        assert det == pytest.approx(np.linalg.det(m), rel=1e-10)
        scale = np.abs(np.linalg.inv(m)).max()
        assert np.array(inverse) == pytest.approx(np.linalg.inv(m), abs=1e-10 * scale)
        assert np.array(inverse3(m.tolist())) == pytest.approx(np.array(inverse))


def test_the_smallest_singular_value_and_its_floor(matrices):
    for m in matrices:
        singular = np.linalg.svd(m, compute_uv=False)
        smallest = smallest_singular_value3(m.tolist())
        assert smallest == pytest.approx(singular[-1], abs=1e-8 * singular[0])
        floor = singular_value_floor3(m.tolist(), float(np.linalg.det(m)))
        assert floor <= singular[-1] * (1.0 + 1e-12)


def test_a_diagonal_matrix_and_a_singular_one():
    assert smallest_singular_value3([[3.0, 0.0, 0.0], [0.0, -0.5, 0.0], [0.0, 0.0, 2.0]]) == 0.5
    singular = [[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 1.0, 1.0]]
    assert smallest_singular_value3(singular) == pytest.approx(0.0, abs=1e-7)
    with pytest.raises(ZeroDivisionError):
        inverse3([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [1.0, 2.0, 3.0]])


def test_cross3_is_numpys_cross(rng):
    for _ in range(50):
        a, b = rng.normal(size=3), rng.normal(size=3)
        np.testing.assert_allclose(cross3(a.tolist(), b.tolist()), np.cross(a, b), atol=1e-14)


def test_pseudo_inverse_is_numpys_pinv_bit_for_bit(rng):
    for k in range(300):
        jacobian = rng.normal(size=(6, 7)) * rng.uniform(0.01, 3.0, size=(6, 1))
        if k % 3 == 0:  # rank deficient: a row repeated, a singular value below the cutoff
            jacobian[5] = 2.0 * jacobian[4]
        expected = np.linalg.pinv(jacobian, rcond=1e-10)
        assert np.array_equal(pseudo_inverse(jacobian, 1e-10), expected)
