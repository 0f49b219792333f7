"""Shared argument checks that raise errors naming the argument and the problem."""

from __future__ import annotations

import numpy as np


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
        float64 array.
    """
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name}: expected an array of numbers, got {type(value).__name__}") from exc
    if ndim is not None and array.ndim != ndim:
        raise ValueError(f"{name}: expected {ndim} axes, got shape {array.shape}")
    if last_dim is not None and (array.ndim == 0 or array.shape[-1] != last_dim):
        raise ValueError(f"{name}: expected shape (..., {last_dim}), got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        bad = np.argwhere(~np.isfinite(array))[0]
        raise ValueError(f"{name}: contains NaN or infinite values (first at index {tuple(int(i) for i in bad)})")
    return array
