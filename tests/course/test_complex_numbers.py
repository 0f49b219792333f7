"""skinlab.course.complex_numbers (notebook 01): its figures and the references of its exercises."""

from __future__ import annotations

import numpy as np

from skinlab.course import complex_numbers, registry


def test_complex_references_match_python_and_a_rotation_matrix():
    rng = np.random.default_rng(101)
    for a, b, c, d in rng.normal(size=(10, 4)):
        product = complex(a, b) * complex(c, d)
        assert np.allclose(registry._reference("complex_product")(a, b, c, d), (product.real, product.imag))
    points, phi = rng.normal(size=(7, 2)), 0.83
    rotation = np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])
    assert np.allclose(registry._reference("rotate_polygon")(points, phi), points @ rotation.T)


def test_complex_plane_shows_the_product_angle():
    fig = complex_numbers.complex_plane(1.0 + 0j, 1j)
    assert "α + β = 90°" in fig.axes[2].get_title()
