"""Seeded random rotations and skeletons, and a quaternion comparison, for tests and exercises.

Shipped with the package (numpy only) so that the test suite and the course's exercise checks
draw their random cases the same way. Every function takes a :class:`numpy.random.Generator`,
so a seed gives the same cases on every run.
"""

from __future__ import annotations

import numpy as np

from skinlab.core.skeleton import Skeleton
from skinlab.core.validation import as_float_array, check_instance, check_int, check_real

__all__ = ["random_unit_quaternions", "random_skeleton", "assert_quaternions_equal"]


def random_unit_quaternions(rng: np.random.Generator, n: int) -> np.ndarray:
    """``n`` random unit quaternions, uniform over rotations.

    Normalized samples of a 4-D standard normal distribution, which are uniform on the unit
    sphere of quaternions (and so over rotations, each rotation appearing as ``q`` and ``-q``).

    Parameters
    ----------
    rng : numpy.random.Generator
    n : int
        How many, >= 0.

    Returns
    -------
    numpy.ndarray, shape (n, 4)
        w-first ``(w, x, y, z)``, each of norm 1.
    """
    check_instance(rng, "rng", np.random.Generator, hint="numpy.random.default_rng(seed)")
    n = check_int(n, "n", low=0)
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def random_skeleton(
    rng: np.random.Generator, n_bones: int = 12, lengths: tuple = (0.3, 1.0), prefix: str = "bone"
) -> Skeleton:
    """A random tree of bones with random relative rotations and lengths.

    The root's head is drawn from a standard normal distribution; bone ``i > 0`` gets a parent
    chosen uniformly among bones ``0 .. i-1``, so the bones are in topological order.

    Parameters
    ----------
    rng : numpy.random.Generator
    n_bones : int
        Number of bones, >= 1.
    lengths : (float, float)
        Bone lengths are uniform in ``[lengths[0], lengths[1])``; ``0 < lengths[0] <= lengths[1]``.
    prefix : str
        Bone ``i`` is called ``f"{prefix}{i}"``.

    Returns
    -------
    Skeleton
        Rotations from :func:`random_unit_quaternions`, w-first.
    """
    check_instance(rng, "rng", np.random.Generator, hint="numpy.random.default_rng(seed)")
    n_bones = check_int(n_bones, "n_bones", low=1)
    check_instance(lengths, "lengths", tuple)
    if len(lengths) != 2:
        raise ValueError(f"lengths: expected (shortest, longest), got {lengths!r}")
    shortest = check_real(lengths[0], "lengths[0]", positive=True)
    longest = check_real(lengths[1], "lengths[1]", low=shortest)
    check_instance(prefix, "prefix", str)
    skeleton = Skeleton(root_position=rng.normal(size=3))
    skeleton.add_bone(f"{prefix}0", length=rng.uniform(shortest, longest), rotation=random_unit_quaternions(rng, 1)[0])
    for i in range(1, n_bones):
        parent = f"{prefix}{rng.integers(0, i)}"
        skeleton.add_bone(
            f"{prefix}{i}",
            parent=parent,
            length=rng.uniform(shortest, longest),
            rotation=random_unit_quaternions(rng, 1)[0],
        )
    return skeleton


def assert_quaternions_equal(actual, expected, atol: float = 1e-10, up_to_sign: bool = True) -> None:
    """Assert that two arrays of quaternions are equal, by default as rotations (``q`` ~ ``-q``).

    Parameters
    ----------
    actual, expected : array_like, shape (..., 4)
        w-first quaternions; the leading axes must be equal.
    atol : float
        Largest allowed absolute difference of any component, >= 0.
    up_to_sign : bool
        Compare each quaternion with ``expected`` and with ``-expected`` and keep the closer:
        ``q`` and ``-q`` are the same rotation. ``False`` compares components as they are.

    Raises
    ------
    AssertionError
        Naming the first quaternion that differs, both values and the difference.
    ValueError
        The shapes differ or are not ``(..., 4)``.
    """
    actual = as_float_array(actual, "actual", last_dim=4)
    expected = as_float_array(expected, "expected", last_dim=4)
    if actual.shape != expected.shape:
        raise ValueError(f"expected: shape {expected.shape} differs from actual's {actual.shape}")
    atol = check_real(atol, "atol", low=0.0)
    error = np.max(np.abs(actual - expected), axis=-1)
    if up_to_sign:
        error = np.minimum(error, np.max(np.abs(actual + expected), axis=-1))
    bad = np.argwhere(error > atol)
    if bad.size:
        index = tuple(int(i) for i in bad[0])
        sign = " (up to sign)" if up_to_sign else ""
        raise AssertionError(
            f"{len(bad)} of {error.size} quaternions differ{sign} by more than {atol:g}; first at index {index}: "
            f"actual {actual[index].tolist()}, expected {expected[index].tolist()}, "
            f"difference {float(error[index]):.3g}"
        )
