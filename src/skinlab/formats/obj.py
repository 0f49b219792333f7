"""Wavefront OBJ files: triangle meshes with positions, normals and faces.

:func:`save_obj` writes ``v``, ``vn`` and ``f a//a b//b c//c`` records atomically;
:func:`load_obj` reads what other programs write (see its docstring for the records read).
:data:`LOADERS` and :data:`SAVERS` are this module's entries of the suffix table of
:mod:`skinlab.formats`: an OBJ file is a :class:`~skinlab.Rig` with a mesh only.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from skinlab.core._io import atomic_write_text
from skinlab.core.mesh import Mesh, compute_normals
from skinlab.core.rig import Rig
from skinlab.core.validation import check_instance

__all__ = ["save_obj", "load_obj", "LOADERS", "SAVERS"]


def save_obj(path, mesh: Mesh) -> Path:
    """Write a mesh's positions, normals and triangles as Wavefront OBJ, atomically.

    Faces are written as ``f a//a b//b c//c`` (1-based, the normal index equals the vertex
    index).

    Parameters
    ----------
    path : str or os.PathLike
        Target file; its folder must exist.
    mesh : Mesh
        The mesh to write.

    Returns
    -------
    pathlib.Path
        The written file.

    Notes
    -----
    The old order ``save_obj(mesh, path)`` still works for one release, with a
    ``DeprecationWarning``.
    """
    if isinstance(path, Mesh):
        warnings.warn(
            "save_obj(mesh, path) is deprecated; every save takes the path first: save_obj(path, mesh)",
            DeprecationWarning,
            stacklevel=2,
        )
        path, mesh = mesh, path
    check_instance(mesh, "mesh", Mesh)
    lines = [f"# skinlab mesh: {mesh.n_vertices} vertices, {mesh.n_triangles} triangles"]
    lines += [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in mesh.positions]
    lines += [f"vn {x:.9g} {y:.9g} {z:.9g}" for x, y, z in mesh.normals]
    lines += [f"f {a}//{a} {b}//{b} {c}//{c}" for a, b, c in mesh.triangles + 1]
    return atomic_write_text(path, "\n".join(lines) + "\n")


def load_obj(path) -> Mesh:
    """Read a Wavefront OBJ file's mesh; deprecated: ``skinlab.load(path).mesh`` is the same mesh.

    ``load_obj`` returns a :class:`~skinlab.Mesh` for one more release, with a
    ``DeprecationWarning``; in the next it returns a :class:`~skinlab.Rig`, as every loader does
    (:func:`skinlab.load` returns that rig already).

    Reads ``v``, ``vn`` and ``f`` records (``v``, ``v/vt``, ``v//vn``, ``v/vt/vn``; negative
    indices count from the end); quads and n-gons are fan-triangulated; texture coordinates,
    groups, materials and smoothing groups are ignored. Vertex normals given through ``vn``
    are averaged per vertex; without any, normals are computed.

    Raises
    ------
    ValueError
        A malformed line, naming the file and the line number.
    """
    warnings.warn(
        "load_obj returning a Mesh is deprecated (the next release returns a Rig, as every loader does); "
        "use skinlab.load(path).mesh",
        DeprecationWarning,
        stacklevel=2,
    )
    return _read_mesh(path)


def _load_rig(path) -> Rig:
    """An OBJ file as a rig with a mesh only."""
    return Rig(mesh=_read_mesh(path))


def _save_rig(path, rig: Rig) -> Path:
    """Write a rig that is a mesh only as OBJ."""
    if rig.parts != ("mesh",):
        raise ValueError(f"rig: an OBJ file holds a mesh only, and the rig for {str(path)!r} has {list(rig.parts)}")
    return save_obj(path, rig.mesh)


def _read_mesh(path) -> Mesh:
    """The mesh of an OBJ file, read as :func:`load_obj` describes."""
    path = Path(path)
    positions, normals, triangles, corner_normals = [], [], [], []

    def fail(number, message):
        raise ValueError(f"{path}, line {number}: {message}")

    def resolve(token, count, number, kind):
        try:
            index = int(token)
        except ValueError:
            fail(number, f"bad {kind} index {token!r}")
        if index == 0 or abs(index) > count:
            fail(number, f"{kind} index {index} out of range (1..{count} defined so far)")
        return index - 1 if index > 0 else count + index

    with path.open(encoding="utf-8") as handle:
        for number, line in enumerate(handle, start=1):
            fields = line.split("#", 1)[0].split()
            if not fields:
                continue
            key, values = fields[0], fields[1:]
            if key in ("v", "vn"):
                if len(values) < 3 or (key == "vn" and len(values) != 3) or len(values) > 4:
                    fail(number, f"'{key}' needs 3 numbers, got {len(values)}")
                try:
                    xyz = [float(x) for x in values[:3]]
                except ValueError:
                    fail(number, f"'{key}' has a value that is not a number: {' '.join(values)}")
                if not all(np.isfinite(xyz)):
                    fail(number, f"'{key}' has a NaN or infinite value")
                (positions if key == "v" else normals).append(xyz)
            elif key == "f":
                if len(values) < 3:
                    fail(number, f"a face needs at least 3 vertices, got {len(values)}")
                corners, corner_n = [], []
                for token in values:
                    parts = token.split("/")
                    if len(parts) > 3 or not parts[0]:
                        fail(number, f"bad face vertex {token!r}")
                    corners.append(resolve(parts[0], len(positions), number, "vertex"))
                    if len(parts) == 3 and parts[2]:
                        corner_n.append(resolve(parts[2], len(normals), number, "normal"))
                for k in range(1, len(corners) - 1):
                    triangles.append([corners[0], corners[k], corners[k + 1]])
                if len(corner_n) == len(corners):
                    corner_normals.extend(zip(corners, corner_n))
            elif key in ("vt", "vp", "o", "g", "s", "usemtl", "mtllib", "l", "p"):
                continue
            else:
                fail(number, f"unknown record {key!r}")
    if not positions:
        raise ValueError(f"{path}: no vertices ('v' lines) found")
    if not triangles:
        raise ValueError(f"{path}: no faces ('f' lines) found")
    positions = np.array(positions)
    triangles = np.array(triangles, dtype=np.int64)
    vertex_normals = None
    if corner_normals:
        computed = compute_normals(positions, triangles)
        sums = np.zeros_like(positions)
        pairs = np.array(corner_normals)
        np.add.at(sums, pairs[:, 0], np.array(normals)[pairs[:, 1]])
        length = np.linalg.norm(sums, axis=1)
        vertex_normals = np.where(length[:, None] > 1e-12, sums, computed)
    return Mesh(positions, triangles, vertex_normals)


LOADERS = {".obj": _load_rig}
"""This module's entries of the suffix table (:data:`skinlab.formats.LOADERS`)."""

SAVERS = {".obj": _save_rig}
"""This module's entries of the suffix table (:data:`skinlab.formats.SAVERS`)."""
