"""The compiled kernels of a frame loop, where numba is installed: the switch in front of :mod:`skinlab.core._jit`.

Three hot paths of an animated frame have a compiled twin, each one pass over its rows in
:mod:`skinlab.core._jit`: normalizing the rotations of :meth:`Skeleton.set_rotations`, forward
kinematics of rigid joints (:func:`skinlab.core._kinematics.walk`) and linear blend skinning
(:func:`skinlab.core.skinning.skin_lbs` and ``skin_palette``: each vertex's blended map
``[A | t] = Σ_i w_i [R_i | t_i]`` summed in twelve local numbers and applied to the rest position
and normal at once, where numpy needs a sparse product and two more passes over memory). Compiled,
forward kinematics and ``skin()`` of the 12,000-vertex humanoid take a third of numpy's time, at
least twice as fast as Blender's armature modifier (``benchmarks/bench_blender.py``) with forward
kinematics at most a tenth of ``skin()`` (``benchmarks/bench_fk.py``).

numba is imported on the first call here, not with skinlab. Without numba, or with the environment
variable ``SKINLAB_COMPILED=0``, every function here returns ``None`` and the callers take numpy's
path, which computes the same numbers (to rounding; ``set_rotations`` exactly);
``tests/core/test_compiled.py`` checks each pair.

The module is private (``_compiled``), its names are public: :mod:`skinlab.core.skinning`,
:mod:`skinlab.core.skeleton` and :mod:`skinlab.core._kinematics` import it.
"""

from __future__ import annotations

import functools
import os

import numpy as np

__all__ = ["ENVIRONMENT", "blend_kernel", "walk_kernel", "unit_quaternions"]

ENVIRONMENT = "SKINLAB_COMPILED"
"""Set to ``0`` for numpy's paths instead of the compiled kernels (to compare, or where numba misbehaves)."""


@functools.cache
def _jit():
    try:
        from skinlab.core import _jit
    except ImportError:  # no numba
        return None
    return _jit


def _kernels():
    """:mod:`skinlab.core._jit`, or ``None`` without numba or with ``SKINLAB_COMPILED=0``."""
    if os.environ.get(ENVIRONMENT, "1") == "0":
        return None
    return _jit()


def blend_kernel():
    """:func:`skinlab.core._jit.blend`, or ``None`` (then numpy's path).

    Its arguments: ``(affine, indices, weights, rest, rest_normals, normals_mode, positions,
    normals)``, as it documents; compiled on the first call with new argument types.
    """
    kernels = _kernels()
    return None if kernels is None else kernels.blend


def walk_kernel():
    """:func:`skinlab.core._jit.rigid_walk`, or ``None`` (then numpy's path)."""
    kernels = _kernels()
    return None if kernels is None else kernels.rigid_walk


def unit_quaternions(value, count: int):
    """``value`` normalized, when it is a float64 ``(count, 4)`` array of finite rows of ordinary size
    (:func:`skinlab.core._jit.unit_rows`); else ``None``, as without the compiled kernels: then the
    caller's checked path normalizes it or raises the error that names the problem."""
    kernels = _kernels()
    if kernels is None or not isinstance(value, np.ndarray) or value.dtype != np.float64 or value.shape != (count, 4):
        return None
    unit = np.empty((count, 4))
    return unit if kernels.unit_rows(value, unit) else None
