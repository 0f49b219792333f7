"""File formats: Wavefront OBJ meshes, BVH motion capture, glTF 2.0 skinned models, skinlab's own JSON.

One suffix table: every format module exports ``LOADERS`` and ``SAVERS``, dicts from a suffix
(``".bvh"``) to a function, and :data:`LOADERS` and :data:`SAVERS` here are their union.
:func:`load` and :func:`save` (also ``skinlab.load``/``skinlab.save``) dispatch through them:

* a loader is ``load(path, **options) -> Rig``; a file holds what its format holds (a BVH clip
  is a :class:`~skinlab.Rig` without a mesh, an OBJ file one without a skeleton);
* a saver is ``save(path, rig, **options) -> pathlib.Path``, the path first, writing the rig
  atomically; a rig with a part its format cannot hold is refused (``ValueError``), never
  written without it.

A new format is one module with those two dicts, added to the unions below. Imports the core
layer only; the sample files shipped with skinlab belong to the models layer above
(:func:`skinlab.models.sample`).
"""

from __future__ import annotations

import contextlib
import gc
import threading
from pathlib import Path

from skinlab.core.animation import SkeletonAnimation
from skinlab.core.binding import Binding
from skinlab.core.mesh import Mesh
from skinlab.core.rig import Rig
from skinlab.core.skeleton import Skeleton
from skinlab.formats import bvh, gltf, obj, skinlab_json

__all__ = ["LOADERS", "SAVERS", "load", "save", "as_rig", "suffix"]


LOADERS = {
    **obj.LOADERS,
    **bvh.LOADERS,
    **gltf.LOADERS,
    **skinlab_json.LOADERS,
}
"""Suffix (lower case, with its dot) -> ``load(path, **options) -> Rig``."""

SAVERS = {
    **obj.SAVERS,
    **bvh.SAVERS,
    **gltf.SAVERS,
    **skinlab_json.SAVERS,
}
"""Suffix (lower case, with its dot) -> ``save(path, rig, **options) -> pathlib.Path``."""


def suffix(path, table: dict = LOADERS) -> str:
    """The suffix of ``path`` that keys ``table``, lower case.

    Raises
    ------
    ValueError
        The suffix is not in the table; the message names it and lists the known ones.
    """
    found = Path(path).suffix.lower()
    if found not in table:
        raise ValueError(
            f"path: unknown file suffix {found or '(none)'!r} of {str(path)!r}; "
            f"skinlab knows {', '.join(sorted(table))}"
        )
    return found


class _CollectorPause:
    """The cyclic garbage collector off while any thread is inside :func:`load`, then as it was.

    A parse allocates many small objects and frees them by reference counting; the collector's
    passes over them were a quarter of the CPU time of a 100,000-joint BVH, glTF or skinlab JSON
    file (``benchmarks/bench_parse.py``). A count, not a flag, so that overlapping loads in two
    threads restore the state from before the first one.
    """

    def __init__(self):
        self._lock = threading.Lock()
        self._inside = 0
        self._was_enabled = False

    @contextlib.contextmanager
    def __call__(self):
        with self._lock:
            if self._inside == 0:
                self._was_enabled = gc.isenabled()
                gc.disable()
            self._inside += 1
        try:
            yield
        finally:
            with self._lock:
                self._inside -= 1
                if self._inside == 0 and self._was_enabled:
                    gc.enable()


_collector_paused = _CollectorPause()


def load(path, **options) -> Rig:
    """Read any file skinlab knows into a :class:`~skinlab.Rig`, by its suffix.

    Parameters
    ----------
    path : str or os.PathLike
        A file whose suffix is in :data:`LOADERS` (``.obj``, ``.bvh``, ``.gltf``, ``.glb``,
        ``.json``; any case).
    **options
        Passed to the format's loader, e.g. ``scale`` for BVH, ``skin`` for glTF.

    Returns
    -------
    Rig
        The parts the file holds; the others are ``None`` (no animations: an empty dict).

    Raises
    ------
    ValueError
        An unknown suffix (the message lists the known ones), or a malformed file (naming the
        file and the place).

    Notes
    -----
    The cyclic garbage collector is paused while the file is read (``gc.disable``, restored
    after, also on errors): its passes were a quarter of the time of large files.
    """
    loader = LOADERS[suffix(path)]
    with _collector_paused():
        return loader(path, **options)


def save(path, rig_or_parts, **options) -> Path:
    """Write a rig, or parts of one, to any file skinlab knows, by its suffix, atomically.

    Parameters
    ----------
    path : str or os.PathLike
        A file whose suffix is in :data:`SAVERS`.
    rig_or_parts : Rig, Mesh, Skeleton, SkeletonAnimation or a tuple of them
        What to write (see :func:`as_rig`): for OBJ a mesh; for BVH a skeleton and at most one
        animation; for glTF a mesh, skeleton and binding with any animations; for ``.json`` a
        skeleton or one animation. Parts the format cannot hold are refused, not dropped.
    **options
        Passed to the format's saver, e.g. ``order`` for BVH.

    Returns
    -------
    pathlib.Path
        The written file.
    """
    saver = SAVERS[suffix(path, SAVERS)]
    return saver(path, as_rig(rig_or_parts, Path(path).stem), **options)


_PARTS = {Mesh: "mesh", Skeleton: "skeleton", Binding: "binding"}


def as_rig(parts, name: str = "animation") -> Rig:
    """A :class:`~skinlab.Rig` of ``parts``.

    Parameters
    ----------
    parts : Rig, Mesh, Skeleton, Binding, SkeletonAnimation, dict or tuple of them
        A rig is returned as it is. Otherwise each part goes to its place by type: at most one
        mesh, skeleton and binding; an animation is named ``name``; a dict adds animations by
        name (the old ``(skeleton, animation)`` pair of ``load_bvh`` is such a tuple). With a
        binding and no mesh, the binding's mesh is the mesh.
    name : str
        The name of a lone animation.

    Raises
    ------
    TypeError
        A part of another type, or two of one kind.
    """
    if isinstance(parts, Rig):
        return parts
    found, animations = {}, {}
    for part in parts if isinstance(parts, (tuple, list)) else (parts,):
        kind = next((kind for cls, kind in _PARTS.items() if isinstance(part, cls)), None)
        if isinstance(part, SkeletonAnimation):
            kind, part = "animations", {name: part}
        elif isinstance(part, dict):
            kind = "animations"
        if kind is None:
            raise TypeError(
                f"rig_or_parts: expected a Rig, Mesh, Skeleton, Binding or SkeletonAnimation, got {type(part).__name__}"
            )
        if kind in found or (kind == "animations" and set(part) & set(animations)):
            raise TypeError(f"rig_or_parts: two {kind}; give one of each part")
        if kind == "animations":
            animations.update(part)
        else:
            found[kind] = part
    if "binding" in found and "mesh" not in found:
        found["mesh"] = found["binding"].mesh
    return Rig(animations=animations, **found)
