"""Checkers for the exercises of notebooks 04 (binding weights) and 05 (the shader).

They work like :mod:`skinlab.exercises` (and are added to its :data:`~skinlab.exercises.EXERCISES`):
``check_<exercise>(your_function)`` runs your function on seeded random cases, prints ✓ when
every case agrees with the reference, otherwise explains the first case that differs (with
a hint for common mistakes), and returns ``True`` or ``False``. A function that still returns
``None`` or raises :class:`NotImplementedError` is "not attempted yet".

Example
-------
>>> import numpy as np
>>> from skinlab import exercises_binding
>>> def nearest_bones(distances, k):
...     return np.argsort(distances)[:k]
>>> exercises_binding.check_nearest_bones(nearest_bones)
✓ nearest_bones: all 20 cases agree with the reference.
True
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from skinlab.core import quaternion as quat
from skinlab.core.skeleton import Pose, Skeleton
from skinlab.course._checking import call, check_callable, make_cases, printer, register

__all__ = [
    "check_nearest_bones",
    "check_pack_bone_uniforms",
    "nearest_bones_reference",
    "pack_bone_uniforms_reference",
]


def nearest_bones_reference(distances, k):
    """Indices of the ``k`` smallest distances, nearest first.

    Parameters
    ----------
    distances : numpy.ndarray, shape (b,)
        Distances from one vertex to each bone.
    k : int
        1 <= k <= b.

    Returns
    -------
    numpy.ndarray of int, shape (k,)
    """
    return np.argsort(np.asarray(distances), kind="stable")[: int(k)]


def pack_bone_uniforms_reference(pose: Pose, max_bones: int):
    """The arrays uploaded to the shader's ``boneRotation[]`` and ``bonePosition[]`` uniforms.

    Parameters
    ----------
    pose : Pose
        Forward kinematics of the skeleton (n bones).
    max_bones : int
        Length of the uniform arrays (>= n).

    Returns
    -------
    rotations : numpy.ndarray of float32, shape (max_bones, 4)
        World orientations, w-first ``(s, x, y, z)`` as the shader reads them (scalar in
        ``.x``); unused slots hold the identity ``(1, 0, 0, 0)``.
    positions : numpy.ndarray of float32, shape (max_bones, 3)
        Bone heads; unused slots zero.
    """
    rotations = np.zeros((max_bones, 4), dtype=np.float32)
    rotations[:, 0] = 1.0
    positions = np.zeros((max_bones, 3), dtype=np.float32)
    rotations[: pose.n_bones] = quat.normalize(pose.orientations)
    positions[: pose.n_bones] = pose.heads
    return rotations, positions


def _rows(array) -> str:
    values = np.round(np.asarray(array, dtype=np.float64), 4) + 0.0
    with np.printoptions(precision=4, suppress=True):
        return "\n      " + np.array2string(values, separator=", ").replace("\n", "\n      ")


def _random_skeleton(rng, n_bones: int) -> Skeleton:
    skeleton = Skeleton(rng.normal(size=3))
    for i in range(n_bones):
        parent = None if i == 0 else f"bone{int(rng.integers(0, i))}"
        q = rng.normal(size=4)
        skeleton.add_bone(f"bone{i}", parent, float(rng.uniform(0.3, 1.5)), q / np.linalg.norm(q))
    return skeleton


# ------------------------------------------------------------- 04: nearest bones
@register("nearest_bones", "04", "indices of the k nearest bones, nearest first", nearest_bones_reference)
def check_nearest_bones(nearest_bones: Callable, n_cases: int = 20, seed: int = 21, verbose: bool = True) -> bool:
    """Check ``nearest_bones(distances, k) -> (k,)``: indices of the k nearest bones, nearest first.

    Parameters
    ----------
    nearest_bones : callable
        Your function: ``distances`` shape (b,) (one vertex to each bone) and ``k`` in.
    n_cases : int
        Random cases.
    seed : int
        Seed of the cases (the same every run).
    verbose : bool
        Print the verdict.

    Returns
    -------
    bool
    """
    name = "nearest_bones"
    check_callable(name, nearest_bones)
    say = printer(verbose)

    def random_case(rng):
        b = int(rng.integers(1, 12))
        return rng.uniform(0.01, 3.0, b), int(rng.integers(1, min(b, 4) + 1))

    cases = make_cases(n_cases, seed, [(np.array([0.3, 0.1, 0.7, 0.2]), 2), (np.array([2.0, 1.0]), 2)], random_case)
    for number, (distances, k) in enumerate(cases, start=1):
        expected = nearest_bones_reference(distances, k)
        inputs = f"   distances = {np.round(distances, 4).tolist()}, k = {k}"
        ok, got = call(name, nearest_bones, (distances, k), number, say, [inputs])
        if not ok:
            return False
        got = np.asarray(got)
        if got.shape != (k,) or not np.issubdtype(got.dtype, np.number):
            say(f"✗ {name}: case {number}: expected {k} bone indices (shape ({k},)), got shape {got.shape}")
            say(inputs)
            return False
        if not np.array_equal(got, expected):
            say(f"✗ {name}: case {number} of {len(cases)} differs from the reference")
            say(inputs)
            say(f"   expected: {expected.tolist()}")
            say(f"   got:      {got.tolist()}")
            if np.array_equal(np.sort(got), np.sort(expected)):
                say("   hint: the right bones in the wrong order; sort them nearest first")
            elif np.allclose(got, np.sort(distances)[:k]):
                say("   hint: those are the distances; return the bone indices (np.argsort)")
            elif np.array_equal(got, np.argsort(distances)[::-1][:k]):
                say("   hint: those are the farthest bones; argsort sorts ascending")
            return False
    say(f"✓ {name}: all {len(cases)} cases agree with the reference.")
    return True


# ------------------------------------------------------- 05: uniform upload
@register(
    "pack_bone_uniforms",
    "05",
    "the float32 arrays uploaded to boneRotation[] and bonePosition[]",
    pack_bone_uniforms_reference,
)
def check_pack_bone_uniforms(
    pack_bone_uniforms: Callable, n_cases: int = 10, seed: int = 22, verbose: bool = True
) -> bool:
    """Check ``pack_bone_uniforms(pose, max_bones) -> (rotations, positions)``.

    The expected result is :func:`pack_bone_uniforms_reference`: float32 arrays of shape
    ``(max_bones, 4)`` (world orientations, w-first, identity padding) and ``(max_bones, 3)``
    (bone heads, zero padding).

    Parameters
    ----------
    pack_bone_uniforms : callable
        Your function.
    n_cases, seed, verbose
        As in :func:`check_nearest_bones`.

    Returns
    -------
    bool
    """
    name = "pack_bone_uniforms"
    check_callable(name, pack_bone_uniforms)
    say = printer(verbose)

    def random_case(rng):
        skeleton = _random_skeleton(rng, int(rng.integers(1, 7)))
        return skeleton, skeleton.n_bones + int(rng.integers(0, 5))

    cases = make_cases(n_cases, seed, (), random_case)
    for number, (skeleton, max_bones) in enumerate(cases, start=1):
        pose = skeleton.forward_kinematics()
        expected = pack_bone_uniforms_reference(pose, max_bones)
        where = f"   case {number}: a skeleton of {skeleton.n_bones} bones, max_bones = {max_bones}"
        ok, got = call(name, pack_bone_uniforms, (pose, max_bones), number, say, [where])
        if not ok:
            return False
        if not isinstance(got, (tuple, list)) or len(got) != 2:
            say(f"✗ {name}: return two arrays, (rotations, positions); got {type(got).__name__}")
            return False
        for label, array, reference in zip(("rotations", "positions"), got, expected):
            array = np.asarray(array)
            if array.shape != reference.shape:
                say(
                    f"✗ {name}: {label} should have shape {reference.shape} (one row per uniform slot), "
                    f"got {array.shape}"
                )
                say(where)
                return False
            if array.dtype != np.float32:
                say(f"✗ {name}: {label} should be float32 (the GPU's float), got {array.dtype}")
                return False
            if not np.allclose(array, reference, atol=1e-6):
                say(f"✗ {name}: {label} differ from the reference")
                say(where)
                say(f"   expected:{_rows(reference)}")
                say(f"   got:{_rows(array)}")
                n = pose.n_bones
                if label == "rotations":
                    if np.allclose(array[:n], quat.to_xyzw(pose.orientations), atol=1e-6):
                        say("   hint: the shader expects w first (s, x, y, z); to_xyzw is for three.js only")
                    elif np.allclose(array[:n], quat.normalize(skeleton.rotations), atol=1e-6):
                        say(
                            "   hint: upload the world orientations (pose.orientations), not the rotations "
                            "relative to the parents"
                        )
                    elif np.allclose(array[:n], reference[:n], atol=1e-6):
                        say("   hint: fill the unused slots with the identity (1, 0, 0, 0), not zeros")
                elif np.allclose(array[:n], pose.tails, atol=1e-6):
                    say("   hint: the shader adds the bone's head B (pose.heads), not its tail")
                return False
    say(f"✓ {name}: all {len(cases)} cases agree with the reference.")
    return True
