"""Wavefront OBJ files: triangle meshes with positions, normals and faces.

:func:`save_obj` writes ``v``, ``vn`` and ``f a//a b//b c//c`` records atomically;
:func:`load_obj` reads what other programs write (see its docstring for the records read).
:data:`LOADERS` and :data:`SAVERS` are this module's entries of the suffix table of
:mod:`skinlab.formats`: an OBJ file is a :class:`~skinlab.Rig` with a mesh only.
"""

from __future__ import annotations

import io
import warnings
from pathlib import Path

import numpy as np

from skinlab.core._io import atomic_write_text, read_regular_file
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
    groups, materials, smoothing groups and vertex colours (``v x y z r g b``) are ignored.
    Vertex normals given through ``vn`` are averaged per vertex; without any, normals are
    computed. The file is UTF-8 (a byte order mark is skipped).

    Raises
    ------
    ValueError
        A malformed line or bytes that are not UTF-8, naming the file and the line number; a
        path that is not a regular file.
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


_IGNORED = ("vt", "vp", "o", "g", "s", "usemtl", "mtllib", "l", "p")
"""Records read past: texture coordinates, groups, materials, smoothing, lines and points."""


class _Reader:
    """The records of one OBJ file as they are read, with errors naming its lines."""

    def __init__(self, path: Path):
        self.path = path
        self.positions, self.normals, self.triangles, self.corner_normals = [], [], [], []

    def fail(self, number: int, message: str):
        raise ValueError(f"{self.path}, line {number}: {message}")

    def resolve(self, token: str, count: int, number: int, kind: str) -> int:
        """The 0-based index of a 1-based (or, negative, counted from the end) ``token``."""
        try:
            index = int(token)
        except ValueError:
            self.fail(number, f"bad {kind} index {token!r}")
        if index == 0 or abs(index) > count:
            self.fail(number, f"{kind} index {index} out of range (1..{count} defined so far)")
        return index - 1 if index > 0 else count + index

    def vector(self, key: str, values: list, number: int) -> None:
        """A ``v`` (3 numbers, 4 with a weight, 6 with a colour, which is not read) or ``vn`` (3) record."""
        if len(values) not in ((3,) if key == "vn" else (3, 4, 6)):
            self.fail(number, f"'{key}' needs 3 numbers, got {len(values)}")
        try:
            xyz = [float(x) for x in values[:3]]
        except ValueError:
            self.fail(number, f"'{key}' has a value that is not a number: {' '.join(values)}")
        if not all(np.isfinite(xyz)):
            self.fail(number, f"'{key}' has a NaN or infinite value")
        (self.positions if key == "v" else self.normals).append(xyz)

    def face(self, values: list, number: int) -> None:
        """An ``f`` record, fan-triangulated, with its corners' normals when every corner has one."""
        if len(values) < 3:
            self.fail(number, f"a face needs at least 3 vertices, got {len(values)}")
        corners, corner_n = [], []
        for token in values:
            parts = token.split("/")
            if len(parts) > 3 or not parts[0]:
                self.fail(number, f"bad face vertex {token!r}")
            corners.append(self.resolve(parts[0], len(self.positions), number, "vertex"))
            if len(parts) == 3 and parts[2]:
                corner_n.append(self.resolve(parts[2], len(self.normals), number, "normal"))
        self.triangles += [[corners[0], corners[k], corners[k + 1]] for k in range(1, len(corners) - 1)]
        if len(corner_n) == len(corners):
            self.corner_normals.extend(zip(corners, corner_n))

    def mesh(self) -> Mesh:
        """The mesh read: ``vn`` normals averaged per vertex, computed where a vertex has none."""
        if not self.positions:
            raise ValueError(f"{self.path}: no vertices ('v' lines) found")
        if not self.triangles:
            raise ValueError(f"{self.path}: no faces ('f' lines) found")
        positions = np.array(self.positions)
        triangles = np.array(self.triangles, dtype=np.int64)
        if not self.corner_normals:
            return Mesh(positions, triangles)
        computed = compute_normals(positions, triangles)
        sums = np.zeros_like(positions)
        pairs = np.array(self.corner_normals)
        np.add.at(sums, pairs[:, 0], np.array(self.normals)[pairs[:, 1]])
        length = np.linalg.norm(sums, axis=1)
        return Mesh(positions, triangles, np.where(length[:, None] > 1e-12, sums, computed))


def _read_mesh(path) -> Mesh:
    """The mesh of an OBJ file, read as :func:`load_obj` describes."""
    reader = _Reader(Path(path))
    raw = read_regular_file(reader.path)
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        reader.fail(raw.count(b"\n", 0, exc.start) + 1, "the file is not UTF-8 text")
    for number, line in enumerate(io.StringIO(text, newline=None), start=1):  # newlines as a text file's
        fields = line.split("#", 1)[0].split()
        if not fields or fields[0] in _IGNORED:
            continue
        if fields[0] in ("v", "vn"):
            reader.vector(fields[0], fields[1:], number)
        elif fields[0] == "f":
            reader.face(fields[1:], number)
        else:
            reader.fail(number, f"unknown record {fields[0]!r}")
    return reader.mesh()


LOADERS = {".obj": _load_rig}
"""This module's entries of the suffix table (:data:`skinlab.formats.LOADERS`)."""

SAVERS = {".obj": _save_rig}
"""This module's entries of the suffix table (:data:`skinlab.formats.SAVERS`)."""
