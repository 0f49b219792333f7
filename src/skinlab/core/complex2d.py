"""Rotation in the Gaussian plane with complex numbers (thesis section 1.3.1).

A 2D vector ``(x, y)`` is the complex number ``x + y i``. Multiplying by a unit complex number
``cos φ + i sin φ`` rotates it by ``φ`` about the origin; in polar form the moduli multiply and
the arguments add: ``r1 e^{ia} * r2 e^{ib} = r1 r2 e^{i(a+b)}``.
"""

from __future__ import annotations

import numpy as np

from skinlab.core.validation import as_float_array

__all__ = [
    "from_vector",
    "to_vector",
    "from_polar",
    "to_polar",
    "multiply",
    "unit",
    "rotate",
    "rotation_matrix",
]


def from_vector(v) -> np.ndarray:
    """2D vectors as complex numbers.

    Parameters
    ----------
    v : array_like, shape (..., 2)
        ``(x, y)``.

    Returns
    -------
    numpy.ndarray of complex128, shape (...)
        ``x + y i``.
    """
    v = as_float_array(v, "v", last_dim=2)
    return v[..., 0] + 1j * v[..., 1]


def to_vector(c) -> np.ndarray:
    """Complex numbers as 2D vectors.

    Parameters
    ----------
    c : array_like of complex, shape (...)

    Returns
    -------
    numpy.ndarray, shape (..., 2)
        ``(Re c, Im c)``.
    """
    c = np.asarray(c, dtype=np.complex128)
    if not np.all(np.isfinite(c)):
        raise ValueError("c: contains NaN or infinite values")
    return np.stack([c.real, c.imag], axis=-1)


def from_polar(r, phi) -> np.ndarray:
    """``r (cos φ + i sin φ)``.

    Parameters
    ----------
    r : array_like, shape (...)
        Modulus, >= 0.
    phi : array_like, shape (...)
        Argument in radians.

    Returns
    -------
    numpy.ndarray of complex128, shape (...)
    """
    r = as_float_array(r, "r")
    phi = as_float_array(phi, "phi")
    if np.any(r < 0):
        raise ValueError("r: modulus must be >= 0")
    return r * (np.cos(phi) + 1j * np.sin(phi))


def to_polar(c):
    """Modulus and argument.

    Parameters
    ----------
    c : array_like of complex, shape (...)

    Returns
    -------
    r : numpy.ndarray, shape (...)
        ``|c|``.
    phi : numpy.ndarray, shape (...)
        ``arg c`` in ``(-π, π]``.
    """
    v = to_vector(c)
    return np.hypot(v[..., 0], v[..., 1]), np.arctan2(v[..., 1], v[..., 0])


def multiply(a, b) -> np.ndarray:
    """Complex product written out: ``(a+bi)(c+di) = (ac - bd) + (ad + bc) i``.

    Parameters
    ----------
    a, b : array_like of complex, shape (...)

    Returns
    -------
    numpy.ndarray of complex128, shape (...)
    """
    x1, y1 = np.moveaxis(to_vector(a), -1, 0)
    x2, y2 = np.moveaxis(to_vector(b), -1, 0)
    return (x1 * x2 - y1 * y2) + 1j * (x1 * y2 + y1 * x2)


def unit(phi) -> np.ndarray:
    """The unit complex number ``cos φ + i sin φ`` that rotates by ``φ``.

    Parameters
    ----------
    phi : array_like, shape (...)
        Angle in radians.

    Returns
    -------
    numpy.ndarray of complex128, shape (...)
    """
    return from_polar(1.0, phi)


def rotate(v, phi) -> np.ndarray:
    """Rotate 2D vectors by ``φ`` about the origin by complex multiplication.

    Parameters
    ----------
    v : array_like, shape (..., 2)
        Vectors ``(x, y)``.
    phi : array_like, shape (...)
        Angle in radians (counter-clockwise).

    Returns
    -------
    numpy.ndarray, shape (..., 2)
    """
    return to_vector(multiply(from_vector(v), unit(phi)))


def rotation_matrix(phi) -> np.ndarray:
    """The 2x2 matrix of the same rotation, for column vectors (the independent check).

    Parameters
    ----------
    phi : array_like, shape (...)

    Returns
    -------
    numpy.ndarray, shape (..., 2, 2)
        ``[[cos φ, -sin φ], [sin φ, cos φ]]``.
    """
    phi = as_float_array(phi, "phi")
    c, s = np.cos(phi), np.sin(phi)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)
