import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from skinlab import complex2d as C

real = st.floats(min_value=-100, max_value=100, allow_nan=False)


@given(real, real, real, real)
def test_product_formula_matches_python_complex(a, b, c, d):
    assert np.isclose(C.multiply(a + b * 1j, c + d * 1j), complex(a, b) * complex(c, d), rtol=1e-12, atol=1e-9)


@given(st.floats(0.01, 10), st.floats(-3, 3), st.floats(0.01, 10), st.floats(-3, 3))
def test_polar_moduli_multiply_and_arguments_add(r1, a, r2, b):
    product = C.multiply(C.from_polar(r1, a), C.from_polar(r2, b))
    np.testing.assert_allclose(product, C.from_polar(r1 * r2, a + b), atol=1e-9)


def test_rotation_by_multiplication_equals_matrix():
    rng = np.random.default_rng(4)
    v = rng.normal(size=(50, 2))
    phi = rng.uniform(-np.pi, np.pi, size=50)
    expected = np.einsum("nij,nj->ni", C.rotation_matrix(phi), v)
    np.testing.assert_allclose(C.rotate(v, phi), expected, atol=1e-12)


def test_quarter_turn_and_polar_round_trip():
    np.testing.assert_allclose(C.rotate([1.0, 0.0], np.pi / 2), [0.0, 1.0], atol=1e-15)
    r, phi = C.to_polar(C.from_polar(2.0, 0.75))
    assert np.isclose(r, 2.0) and np.isclose(phi, 0.75)
    assert np.isclose(abs(C.unit(1.234)), 1.0)


def test_bad_input():
    with pytest.raises(ValueError, match="r: modulus must be >= 0"):
        C.from_polar(-1.0, 0.0)
    with pytest.raises(ValueError, match=r"v: expected shape \(\.\.\., 2\)"):
        C.rotate([1.0, 2.0, 3.0], 0.1)
    with pytest.raises(ValueError, match="c: contains NaN"):
        C.to_polar(complex(np.nan, 0))
