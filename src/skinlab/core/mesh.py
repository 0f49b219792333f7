"""Triangle meshes: positions, triangles and normals (OBJ files: :mod:`skinlab.formats.obj`).

A mesh holds ``positions (n, 3)`` float64, ``triangles (m, 3)`` int64 vertex indices with
counter-clockwise (outward) winding, and unit ``normals (n, 3)``. A mesh never changes: its
arrays are read-only copies (``flags.writeable = False``), so anything computed from a mesh
(a binding, a GPU buffer) stays valid for as long as the mesh lives.
"""

from __future__ import annotations

import numpy as np

from skinlab.core import _kernels as kernels
from skinlab.core.validation import as_float_array, frozen_copy

__all__ = ["Mesh", "compute_normals"]


def compute_normals(positions, triangles) -> np.ndarray:
    """Area-weighted vertex normals.

    Each triangle adds its (unnormalized) cross product, whose length is twice its area, to its
    three vertices; the sums are normalized. A vertex that no triangle with non-zero area uses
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
    corners = positions[triangles]
    face = kernels.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    # one weighted bincount sums each triangle's product into the 3 components of its 3 vertices
    slots = (triangles * 3)[:, :, None] + np.arange(3)
    spread = np.repeat(face, 3, axis=0).ravel()  # (an empty mesh counts in integers: hence the cast)
    normals = np.bincount(slots.ravel(), spread, minlength=3 * len(positions)).astype(np.float64, copy=False)
    return kernels.unit_rows(normals.reshape(-1, 3))


class Mesh:
    """An indexed triangle mesh, immutable.

    Parameters
    ----------
    positions : array_like, shape (n, 3)
        Vertex positions ``(x, y, z)``; finite.
    triangles : array_like of int, shape (m, 3)
        Vertex indices, each in ``0 .. n-1``, counter-clockwise seen from outside.
    normals : array_like, shape (n, 3), optional
        Vertex normals; normalized here. Computed with :func:`compute_normals` when omitted.
    validate : bool
        ``False`` skips the checks and the copies, for arrays a file reader has checked itself
        (as trimesh's ``process=False``). The caller then promises: ``positions`` a float64
        array (n, 3), finite, n >= 1; ``triangles`` an int64 array (m, 3) of indices in
        ``0 .. n-1``; ``normals`` omitted or a float64 array (n, 3) of unit rows. The mesh
        keeps those very arrays and makes them read-only, so the caller hands them over.

    Unless ``validate=False``, the arrays are copied in, so editing the caller's arrays later
    does not change the mesh; they are read-only either way: writing into them raises
    ``ValueError``. For a changed mesh, build a new one (``Mesh(mesh.positions * 2, mesh.triangles)``).
    """

    def __init__(self, positions, triangles, normals=None, *, validate: bool = True):
        if not validate:
            if normals is None:
                normals = compute_normals(positions, triangles)
            for array in (positions, triangles, normals):
                array.flags.writeable = False
            self._positions, self._triangles, self._normals = positions, triangles, normals
            return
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
        self._positions = frozen_copy(positions)
        self._triangles = frozen_copy(tris)
        if normals is None:
            self._normals = frozen_copy(compute_normals(positions, tris))
        else:
            normals = as_float_array(normals, "normals", last_dim=3, ndim=2)
            if normals.shape != positions.shape:
                raise ValueError(f"normals: expected shape {positions.shape} (one per vertex), got {normals.shape}")
            length = np.linalg.norm(normals, axis=1, keepdims=True)
            if np.any(length < 1e-12):
                raise ValueError(f"normals: zero-length normal at vertex {int(np.argmin(length))}")
            self._normals = frozen_copy(normals / length)

    @property
    def positions(self) -> np.ndarray:
        """Vertex positions ``(x, y, z)``, shape (n, 3), float64, read-only."""
        return self._positions

    @property
    def triangles(self) -> np.ndarray:
        """Vertex indices of each triangle, counter-clockwise from outside, shape (m, 3), int64, read-only."""
        return self._triangles

    @property
    def normals(self) -> np.ndarray:
        """Unit vertex normals, shape (n, 3), float64, read-only."""
        return self._normals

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

    @classmethod
    def from_trimesh(cls, mesh, normals: bool = False) -> Mesh:
        """A mesh of a ``trimesh.Trimesh``'s vertices and faces, in their order (trimesh is not imported).

        Parameters
        ----------
        mesh : trimesh.Trimesh
            Or any object with ``vertices (n, 3)`` and ``faces (m, 3)`` (and, for ``normals``,
            ``vertex_normals``), counter-clockwise from outside as trimesh keeps them.
        normals : bool
            ``True`` keeps trimesh's ``vertex_normals`` (a file's own, or trimesh's); ``False``
            (default) computes skinlab's area-weighted normals (:func:`compute_normals`).

        Returns
        -------
        Mesh
            Vertex ``i`` is trimesh's vertex ``i``, so weights or a binding computed on one
            apply to the other.

        Raises
        ------
        TypeError
            ``mesh`` has no ``vertices`` and ``faces`` (a ``trimesh.Scene``: take one geometry,
            or ``scene.to_geometry()``).
        ValueError
            As :class:`Mesh` for its arrays (NaN, an index out of range, no vertices).
        """
        if not (hasattr(mesh, "vertices") and hasattr(mesh, "faces")):
            raise TypeError(
                f"mesh: expected a trimesh.Trimesh (vertices and faces), got {type(mesh).__name__}; "
                "for a trimesh.Scene take one of scene.geometry.values() or scene.to_geometry()"
            )
        given = np.array(mesh.vertex_normals, dtype=np.float64) if normals else None
        return cls(np.array(mesh.vertices, dtype=np.float64), np.array(mesh.faces), given)

    def to_trimesh(self):
        """This mesh as a ``trimesh.Trimesh`` with the same vertices, in the same order.

        Needs trimesh (``pip install skinlab[trimesh]``), imported here on first use.

        Returns
        -------
        trimesh.Trimesh
            Writeable copies of :attr:`positions`, :attr:`triangles` and :attr:`normals`
            (``vertices``, ``faces``, ``vertex_normals``), built with ``process=False`` so that
            trimesh merges and reorders nothing.

        Raises
        ------
        ImportError
            trimesh is not installed (the message names the pip package).
        """
        from skinlab.core.weights._optional import optional_module

        trimesh = optional_module("trimesh", "Mesh.to_trimesh()")
        return trimesh.Trimesh(
            vertices=self._positions.copy(),
            faces=self._triangles.copy(),
            vertex_normals=self._normals.copy(),
            process=False,
        )

    def copy(self) -> Mesh:
        """An equal mesh with arrays of its own."""
        return Mesh(self._positions, self._triangles, self._normals)

    def __repr__(self) -> str:
        return f"Mesh({self.n_vertices} vertices, {self.n_triangles} triangles)"
