"""The one place for argument checks: every error names the argument and the problem.

A value of the wrong type raises :class:`TypeError`; a value of the right type that is out of
range, of the wrong shape or not finite raises :class:`ValueError`. ``bool`` is never accepted
where a number is asked for. Every layer of skinlab validates its arguments with these.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable

import numpy as np

__all__ = [
    "as_float_array",
    "frozen_copy",
    "check_int",
    "check_real",
    "check_choice",
    "check_instance",
    "check_fps",
    "check_triangles_nondegenerate",
    "MAX_FPS",
]

MAX_FPS = 100.0
"""Highest frame rate any player, GIF or video writer accepts (frames per second)."""


def as_float_array(value, name: str, last_dim: int | None = None, ndim: int | None = None) -> np.ndarray:
    """Convert ``value`` to a finite float64 array, checking its trailing dimension.

    Parameters
    ----------
    value : array_like
        The user's input.
    name : str
        Argument name used in error messages.
    last_dim : int, optional
        Required size of the last axis.
    ndim : int, optional
        Required number of axes.

    Returns
    -------
    numpy.ndarray
        float64 array (a new array when ``value`` is not already float64).

    Raises
    ------
    TypeError
        ``value`` is not convertible to an array of numbers.
    ValueError
        Wrong number of axes, wrong last axis, or NaN/infinite entries.
    """
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name}: expected an array of numbers, got {type(value).__name__}") from exc
    if ndim is not None and array.ndim != ndim:
        raise ValueError(f"{name}: expected {ndim} axes, got shape {array.shape}")
    if last_dim is not None and (array.ndim == 0 or array.shape[-1] != last_dim):
        raise ValueError(f"{name}: expected shape (..., {last_dim}), got shape {array.shape}")
    if not np.isfinite(array).all():
        bad = np.argwhere(~np.isfinite(array))[0]
        raise ValueError(f"{name}: contains NaN or infinite values (first at index {tuple(int(i) for i in bad)})")
    return array


def frozen_copy(array, dtype=None) -> np.ndarray:
    """A read-only copy of ``array``: the caller's array stays writeable and the copy never changes.

    Parameters
    ----------
    array : array_like
    dtype : numpy.dtype, optional
        Convert to this type; default: keep ``array``'s.

    Returns
    -------
    numpy.ndarray
        A new array with ``flags.writeable = False``; writing into it raises ``ValueError``.
    """
    copy = np.array(array, dtype=dtype, copy=True)
    copy.flags.writeable = False
    return copy


def check_int(value, name: str, low: int | None = None, high: int | None = None) -> int:
    """An integer argument, optionally within ``[low, high]``.

    Parameters
    ----------
    value : int
        Any integral number (``int``, ``numpy.integer``); not ``bool``, not a float.
    name : str
        Argument name used in error messages.
    low, high : int, optional
        Inclusive bounds.

    Returns
    -------
    int

    Raises
    ------
    TypeError
        ``value`` is not an integer.
    ValueError
        ``value`` is outside ``[low, high]``.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name}: expected an integer, got {type(value).__name__} {value!r}")
    value = int(value)
    _check_range(value, name, low, high)
    return value


def check_real(value, name: str, low: float | None = None, high: float | None = None, positive: bool = False) -> float:
    """A finite real argument, optionally within ``[low, high]`` or strictly positive.

    Parameters
    ----------
    value : float
        Any real number (``int``, ``float``, numpy scalar); not ``bool``.
    name : str
        Argument name used in error messages.
    low, high : float, optional
        Inclusive bounds.
    positive : bool
        Require ``value > 0``.

    Returns
    -------
    float

    Raises
    ------
    TypeError
        ``value`` is not a real number.
    ValueError
        ``value`` is NaN, infinite or out of range.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name}: expected a number, got {type(value).__name__} {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name}: expected a finite number, got {value}")
    if positive and value <= 0.0:
        raise ValueError(f"{name}: expected a positive number, got {value:g}")
    _check_range(value, name, low, high)
    return value


def check_choice(value, name: str, choices: Iterable[str]) -> str:
    """One of a fixed set of strings.

    Parameters
    ----------
    value : str
    name : str
        Argument name used in error messages.
    choices : iterable of str
        The allowed values, listed in the error message in this order.

    Returns
    -------
    str

    Raises
    ------
    TypeError
        ``value`` is not a string.
    ValueError
        ``value`` is not one of ``choices``.
    """
    choices = tuple(choices)
    if not isinstance(value, str):
        raise TypeError(f"{name}: expected one of {', '.join(map(repr, choices))}, got {type(value).__name__}")
    if value not in choices:
        raise ValueError(f"{name}: expected one of {', '.join(map(repr, choices))}, got {value!r}")
    return value


def check_instance(value, name: str, kind: type | tuple[type, ...], hint: str = ""):
    """``value`` itself, after checking that it is an instance of ``kind``.

    Parameters
    ----------
    value : object
    name : str
        Argument name used in error messages.
    kind : type or tuple of type
    hint : str, optional
        Where such a value comes from, added to the message in parentheses (for example
        ``"from Skeleton.forward_kinematics()"``).

    Returns
    -------
    object
        ``value`` unchanged.

    Raises
    ------
    TypeError
        ``value`` is not an instance of ``kind``.
    """
    if not isinstance(value, kind):
        kinds = kind if isinstance(kind, tuple) else (kind,)
        expected = " or ".join(k.__name__ for k in kinds) + (f" ({hint})" if hint else "")
        raise TypeError(f"{name}: expected {expected}, got {type(value).__name__}")
    return value


def check_fps(fps, name: str = "fps") -> float:
    """A frame rate in frames per second, in ``(0, MAX_FPS]``.

    Parameters
    ----------
    fps : float
    name : str
        Argument name used in error messages.

    Returns
    -------
    float
    """
    return check_real(fps, name, high=MAX_FPS, positive=True)


def check_triangles_nondegenerate(positions, triangles, name: str = "mesh", relative_area: float = 1e-12) -> None:
    """Check that no triangle repeats a vertex or has (nearly) zero area.

    Parameters
    ----------
    positions : numpy.ndarray, shape (n, 3)
        Finite vertex positions.
    triangles : numpy.ndarray of int, shape (m, 3)
        Vertex indices in ``0 .. n-1``.
    name : str
        Argument name used in error messages.
    relative_area : float
        A triangle is degenerate when its area is at most this times the squared diagonal of
        the bounding box of ``positions``.

    Raises
    ------
    ValueError
        Naming the first degenerate triangle, its vertex indices and its area.
    """
    if len(triangles) == 0:
        return
    a, b, c = (positions[triangles[:, k]] for k in range(3))
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    diagonal2 = float(np.sum(np.ptp(positions, axis=0) ** 2))
    repeated = (
        (triangles[:, 0] == triangles[:, 1])
        | (triangles[:, 1] == triangles[:, 2])
        | (triangles[:, 2] == triangles[:, 0])
    )
    degenerate = repeated | (area <= relative_area * diagonal2)
    if degenerate.any():
        bad = int(np.argmax(degenerate))
        raise ValueError(
            f"{name}: triangle {bad} {triangles[bad].tolist()} is degenerate (area {area[bad]:.3g}); "
            f"{int(degenerate.sum())} of {len(triangles)} triangles are: remove them or merge their vertices"
        )


def _check_range(value, name: str, low, high) -> None:
    if low is not None and value < low:
        raise ValueError(f"{name}: expected at least {low}, got {value}")
    if high is not None and value > high:
        raise ValueError(f"{name}: expected at most {high}, got {value}")
