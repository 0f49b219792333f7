"""Triangle meshes: positions, triangles and normals, with Wavefront OBJ files.

A mesh holds ``positions (n, 3)`` float64, ``triangles (m, 3)`` int64 vertex indices with
counter-clockwise (outward) winding, and unit ``normals (n, 3)``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ._io import atomic_write_text
from ._validation import as_float_array

__all__ = ["Mesh", "compute_normals"]

_FALLBACK_NORMAL = np.array([0.0, 1.0, 0.0])


def compute_normals(positions, triangles) -> np.ndarray:
    """Area-weighted vertex normals.

    Each triangle adds its (unnormalised) cross product, whose length is twice its area, to its
    three vertices; the sums are normalised. A vertex that no triangle with non-zero area uses
    gets the fallback normal ``(0, 1, 0)``.

    Parameters
    ----------
    positions : array_like, shape (n, 3)
    triangles : array_like of int, shape (m, 3)
        Counter-clockwise seen from outside.

    Returns
    -------
    numpy.ndarray, shape (n, 3)
        Unit normals.
    """
    positions = np.asarray(positions, dtype=np.float64)
    triangles = np.asarray(triangles, dtype=np.int64)
    a, b, c = (positions[triangles[:, k]] for k in range(3))
    face = np.cross(b - a, c - a)
    normals = np.zeros_like(positions)
    for k in range(3):
        np.add.at(normals, triangles[:, k], face)
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    empty = length[:, 0] < 1e-300
    normals = np.divide(normals, length, out=np.zeros_like(normals), where=~empty[:, None])
    normals[empty] = _FALLBACK_NORMAL
    return normals


class Mesh:
    """An indexed triangle mesh.

    Parameters
    ----------
    positions : array_like, shape (n, 3)
        Vertex positions ``(x, y, z)``; finite.
    triangles : array_like of int, shape (m, 3)
        Vertex indices, each in ``0 .. n-1``, counter-clockwise seen from outside.
    normals : array_like, shape (n, 3), optional
        Vertex normals; normalised here. Computed with :func:`compute_normals` when omitted.

    Attributes
    ----------
    positions : numpy.ndarray, shape (n, 3), float64
    triangles : numpy.ndarray, shape (m, 3), int64
    normals : numpy.ndarray, shape (n, 3), float64, unit length
    """

    def __init__(self, positions, triangles, normals=None):
        positions = as_float_array(positions, "positions", last_dim=3, ndim=2)
        if positions.shape[0] == 0:
            raise ValueError("positions: a mesh needs at least one vertex")
        try:
            raw = np.asarray(triangles)
        except (TypeError, ValueError) as exc:
            raise TypeError("triangles: expected an integer array of shape (m, 3)") from exc
        if raw.ndim != 2 or raw.shape[1] != 3:
            raise ValueError(f"triangles: expected shape (m, 3), got shape {raw.shape}")
        if raw.size and not np.issubdtype(raw.dtype, np.integer):
            if not np.all(np.isfinite(raw.astype(np.float64))) or np.any(raw != np.round(raw)):
                raise ValueError("triangles: indices must be whole numbers")
        tris = raw.astype(np.int64, copy=True)
        if tris.size and (tris.min() < 0 or tris.max() >= positions.shape[0]):
            bad = int(np.argmax(np.any((tris < 0) | (tris >= positions.shape[0]), axis=1)))
            raise ValueError(
                f"triangles: index out of range in triangle {bad} {tris[bad].tolist()}; "
                f"valid vertex indices are 0..{positions.shape[0] - 1}"
            )
        self.positions = positions.copy()
        self.triangles = tris
        if normals is None:
            self.normals = compute_normals(positions, tris)
        else:
            normals = as_float_array(normals, "normals", last_dim=3, ndim=2)
            if normals.shape != positions.shape:
                raise ValueError(f"normals: expected shape {positions.shape} (one per vertex), got {normals.shape}")
            length = np.linalg.norm(normals, axis=1, keepdims=True)
            if np.any(length < 1e-12):
                raise ValueError(f"normals: zero-length normal at vertex {int(np.argmin(length))}")
            self.normals = normals / length

    @property
    def n_vertices(self) -> int:
        """Number of vertices n."""
        return self.positions.shape[0]

    @property
    def n_triangles(self) -> int:
        """Number of triangles m."""
        return self.triangles.shape[0]

    def bounds(self):
        """Axis-aligned bounding box.

        Returns
        -------
        lower, upper : numpy.ndarray, shape (3,)
        """
        return self.positions.min(axis=0), self.positions.max(axis=0)

    def copy(self) -> "Mesh":
        """An independent copy."""
        return Mesh(self.positions.copy(), self.triangles.copy(), self.normals.copy())

    def __repr__(self) -> str:
        return f"Mesh({self.n_vertices} vertices, {self.n_triangles} triangles)"

    # ------------------------------------------------------------------- OBJ files
    def save_obj(self, path) -> Path:
        """Write positions, normals and triangles as Wavefront OBJ, atomically.

        Faces are written as ``f a//a b//b c//c`` (1-based, the normal index equals the vertex
        index).

        Parameters
        ----------
        path : str or os.PathLike

        Returns
        -------
        pathlib.Path
        """
        lines = [f"# skinlab mesh: {self.n_vertices} vertices, {self.n_triangles} triangles"]
        lines += [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in self.positions]
        lines += [f"vn {x:.9g} {y:.9g} {z:.9g}" for x, y, z in self.normals]
        lines += [f"f {a}//{a} {b}//{b} {c}//{c}" for a, b, c in self.triangles + 1]
        return atomic_write_text(path, "\n".join(lines) + "\n")

    @classmethod
    def load_obj(cls, path) -> "Mesh":
        """Read a Wavefront OBJ file.

        Reads ``v``, ``vn`` and ``f`` records (``v``, ``v/vt``, ``v//vn``, ``v/vt/vn``; negative
        indices count from the end); quads and n-gons are fan-triangulated; texture coordinates,
        groups, materials and smoothing groups are ignored. Vertex normals given through ``vn``
        are averaged per vertex; without any, normals are computed.

        Raises
        ------
        ValueError
            A malformed line, naming the file and the line number.
        """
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
        return cls(positions, triangles, vertex_normals)
