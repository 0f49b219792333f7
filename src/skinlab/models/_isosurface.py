"""Marching tetrahedra and small mesh helpers for the procedural models (private).

The isosurface of a sampled scalar field is extracted on the Kuhn (Freudenthal)
tetrahedralisation of a rectilinear grid: every grid cell is split into six tetrahedra
that share the cell's main diagonal, and neighbouring cells agree on their shared faces.
Inside one tetrahedron the surface is one triangle (one or three corners inside) or one
quad (two corners inside). Surface vertices sit on tetrahedron edges and are shared
through the edge's two grid-node indices, so, as long as no sample is exactly zero and
the surface stays clear of the grid boundary, the result is a closed, consistently
oriented 2-manifold. Orientation is worked out once per (tetrahedron type, sign pattern)
from the corner coordinates, so no hand-written case table is needed.
"""

from __future__ import annotations

import heapq
import itertools

import numpy as np

__all__ = ["marching_tetrahedra", "decimate", "vertex_adjacency", "neighbour_mean"]

_UNIT_CORNERS = np.array(list(itertools.product((0, 1), repeat=3)), dtype=np.int64)


def _kuhn_tetrahedra() -> np.ndarray:
    """Corner offsets of the six Kuhn tetrahedra of a unit cell, shape (6, 4, 3)."""
    tets = []
    for order in itertools.permutations(range(3)):
        corner = np.zeros(3, dtype=np.int64)
        tet = [corner.copy()]
        for axis in order:
            corner[axis] = 1
            tet.append(corner.copy())
        tets.append(tet)
    return np.array(tets, dtype=np.int64)


def _case_table(tets: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Surface polygon of every (tetrahedron, sign pattern) pair.

    Returns
    -------
    edge_from, edge_to : ndarray, shape (6, 16, 4), int64
        Local corner indices (0..3) of the tetrahedron edges carrying the polygon's
        vertices, in counter-clockwise order seen from outside (the side where the
        field is positive).
    n_corners : ndarray, shape (6, 16), int64
        3 for a triangle, 4 for a quad, 0 when the tetrahedron is not cut.
    """
    edge_from = np.zeros((6, 16, 4), dtype=np.int64)
    edge_to = np.zeros((6, 16, 4), dtype=np.int64)
    n_corners = np.zeros((6, 16), dtype=np.int64)
    for t, corners in enumerate(tets.astype(np.float64)):
        for code in range(1, 15):
            inside = [k for k in range(4) if code >> k & 1]
            outside = [k for k in range(4) if not code >> k & 1]
            if len(inside) == 2:
                (i1, i2), (o1, o2) = inside, outside
                edges = [(i1, o1), (i1, o2), (i2, o2), (i2, o1)]
            elif len(inside) == 1:
                edges = [(inside[0], o) for o in outside]
            else:
                edges = [(i, outside[0]) for i in inside]
            mids = np.array([(corners[a] + corners[b]) / 2 for a, b in edges])
            normal = np.cross(mids[1] - mids[0], mids[2] - mids[0])
            outward = corners[outside].mean(axis=0) - corners[inside].mean(axis=0)
            if normal @ outward < 0:
                edges = edges[::-1]
            n_corners[t, code] = len(edges)
            for slot, (a, b) in enumerate(edges):
                edge_from[t, code, slot] = a
                edge_to[t, code, slot] = b
    return edge_from, edge_to, n_corners


_TETS = _kuhn_tetrahedra()
_EDGE_FROM, _EDGE_TO, _N_CORNERS = _case_table(_TETS)


def marching_tetrahedra(
    values: np.ndarray, xs: np.ndarray, ys: np.ndarray, zs: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Extract the zero isosurface of a field sampled on a rectilinear grid.

    Parameters
    ----------
    values : ndarray, shape (nx, ny, nz), float64
        Field samples, negative inside. Exact zeros are treated as slightly positive.
        All boundary samples must be positive (the surface must not touch the boundary).
    xs, ys, zs : ndarray, shapes (nx,), (ny,), (nz,), float64
        Strictly increasing grid coordinates along x, y and z.

    Returns
    -------
    positions : ndarray, shape (n, 3), float64
        Surface vertices (x, y, z), linearly interpolated on grid edges.
    triangles : ndarray, shape (m, 3), int64
        Vertex indices, counter-clockwise seen from outside (outward normals).
    """
    values = np.asarray(values, dtype=np.float64)
    nx, ny, nz = values.shape
    inside = values < 0
    strides = np.array([ny * nz, nz, 1], dtype=np.int64)

    cells = np.zeros((nx - 1, ny - 1, nz - 1), dtype=np.int8)
    for dx, dy, dz in _UNIT_CORNERS:
        cells += inside[dx : nx - 1 + dx, dy : ny - 1 + dy, dz : nz - 1 + dz]
    cx, cy, cz = np.nonzero((cells > 0) & (cells < 8))
    base = cx * strides[0] + cy * strides[1] + cz * strides[2]

    flat_inside = inside.ravel()
    polygons_from, polygons_to, counts = [], [], []
    for t, tet in enumerate(_TETS):
        corner_ids = base[:, None] + (tet @ strides)[None, :]
        code = (flat_inside[corner_ids] * np.array([1, 2, 4, 8])).sum(axis=1)
        cut = _N_CORNERS[t, code] > 0
        corner_ids, code = corner_ids[cut], code[cut]
        polygons_from.append(np.take_along_axis(corner_ids, _EDGE_FROM[t, code], axis=1))
        polygons_to.append(np.take_along_axis(corner_ids, _EDGE_TO[t, code], axis=1))
        counts.append(_N_CORNERS[t, code])
    start = np.concatenate(polygons_from)
    end = np.concatenate(polygons_to)
    count = np.concatenate(counts)

    n_nodes = nx * ny * nz
    keys = np.minimum(start, end) * n_nodes + np.maximum(start, end)
    quad = count == 4
    keys[~quad, 3] = keys[~quad, 0]
    unique_keys, slot_vertex = np.unique(keys.ravel(), return_inverse=True)
    slot_vertex = slot_vertex.reshape(keys.shape)

    node_a, node_b = np.divmod(unique_keys, n_nodes)
    flat_values = values.ravel()
    value_a, value_b = flat_values[node_a], flat_values[node_b]
    value_a = np.where(value_a == 0.0, np.finfo(np.float64).tiny, value_a)
    value_b = np.where(value_b == 0.0, np.finfo(np.float64).tiny, value_b)
    t = value_a / (value_a - value_b)
    coords = (xs, ys, zs)
    positions = np.empty((len(unique_keys), 3))
    for axis in range(3):
        ia = node_a // strides[axis] % values.shape[axis]
        ib = node_b // strides[axis] % values.shape[axis]
        positions[:, axis] = coords[axis][ia] + t * (coords[axis][ib] - coords[axis][ia])

    triangles = slot_vertex[~quad, :3]
    quads = slot_vertex[quad]
    q = positions[quads]
    split_02 = np.einsum("ij,ij->i", q[:, 0] - q[:, 2], q[:, 0] - q[:, 2]) <= np.einsum(
        "ij,ij->i", q[:, 1] - q[:, 3], q[:, 1] - q[:, 3]
    )
    first = np.where(split_02[:, None], quads[:, [0, 1, 2]], quads[:, [0, 1, 3]])
    second = np.where(split_02[:, None], quads[:, [0, 2, 3]], quads[:, [1, 2, 3]])
    return positions, np.concatenate([triangles, first, second]).astype(np.int64)


def _unique_edges(triangles: np.ndarray, n_vertices: int) -> np.ndarray:
    """Undirected edges of a triangle mesh, shape (e, 2), each as (low, high), sorted."""
    pairs = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    keys = np.unique(np.minimum(pairs[:, 0], pairs[:, 1]) * n_vertices + np.maximum(pairs[:, 0], pairs[:, 1]))
    return np.column_stack(np.divmod(keys, n_vertices))


def vertex_adjacency(triangles: np.ndarray, n_vertices: int) -> tuple[np.ndarray, np.ndarray]:
    """Undirected vertex adjacency of a triangle mesh in compressed (CSR) form.

    Parameters
    ----------
    triangles : ndarray, shape (m, 3), int
        Vertex indices.
    n_vertices : int
        Number of vertices n.

    Returns
    -------
    offsets : ndarray, shape (n + 1,), int64
        The neighbours of vertex i are ``neighbours[offsets[i]:offsets[i + 1]]``.
    neighbours : ndarray, shape (offsets[-1],), int64
        Neighbour indices, each undirected edge listed once from each end.
    """
    edges = _unique_edges(np.asarray(triangles, dtype=np.int64), n_vertices)
    edges = np.concatenate([edges, edges[:, ::-1]])
    edges = edges[np.lexsort((edges[:, 1], edges[:, 0]))]
    offsets = np.zeros(n_vertices + 1, dtype=np.int64)
    np.cumsum(np.bincount(edges[:, 0], minlength=n_vertices), out=offsets[1:])
    return offsets, edges[:, 1]


def neighbour_mean(positions: np.ndarray, offsets: np.ndarray, neighbours: np.ndarray) -> np.ndarray:
    """Mean position of every vertex's neighbours (the umbrella operator's target).

    Parameters
    ----------
    positions : ndarray, shape (n, 3), float64
    offsets, neighbours : ndarray
        CSR adjacency from :func:`vertex_adjacency`.

    Returns
    -------
    ndarray, shape (n, 3), float64
    """
    sums = np.add.reduceat(positions[neighbours], offsets[:-1], axis=0)
    return sums / np.diff(offsets)[:, None]


def decimate(
    positions: np.ndarray, triangles: np.ndarray, target: int, weights: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Collapse edges by quadric error (Garland and Heckbert) until ``target`` vertices remain.

    Every vertex carries the area-weighted sum of the squared-distance quadrics of its
    triangles' planes. The edge whose collapse adds the least error goes first; it merges
    its two vertices at whichever of the two ends or the midpoint costs least. A collapse
    is skipped when it would change the topology (the link condition: the two vertices may
    share only the two vertices opposite the edge) or turn a surrounding triangle over, so a
    closed, consistently oriented manifold stays one, with the same genus. When only a few
    vertices have to go, only the cheapest edges and their surroundings are examined.

    Parameters
    ----------
    positions : ndarray, shape (n, 3), float64
    triangles : ndarray, shape (m, 3), int
        A closed, consistently oriented manifold.
    target : int
        Number of vertices wanted, at least 4.
    weights : ndarray, shape (n,), optional
        Importance of each vertex: a triangle's quadric is scaled by the mean weight of its
        corners, so heavy regions keep more vertices. Default: all 1.

    Returns
    -------
    positions : ndarray, shape (k, 3), float64
        ``k == target`` unless no further collapse was allowed (then ``k > target``).
    triangles : ndarray, shape (2 k - 4 + 4 g, 3), int64
        Same orientation as the input; g is the genus.
    """
    positions = np.asarray(positions, dtype=np.float64)
    tri = np.asarray(triangles, dtype=np.int64)
    corner = positions[tri]
    cross = np.cross(corner[:, 1] - corner[:, 0], corner[:, 2] - corner[:, 0])
    double_area = np.linalg.norm(cross, axis=1)
    unit = cross / np.maximum(double_area, 1e-300)[:, None]
    plane = np.column_stack([unit, -np.einsum("ij,ij->i", unit, corner[:, 0])])
    if weights is not None:
        double_area = double_area * np.asarray(weights, dtype=np.float64)[tri].mean(axis=1)
    upper = np.triu_indices(4)
    face_quadric = 0.5 * double_area[:, None] * (plane[:, :, None] * plane[:, None, :])[:, upper[0], upper[1]]
    quadric = np.zeros((len(positions), 10))
    for k in range(3):
        np.add.at(quadric, tri[:, k], face_quadric)

    edges = _unique_edges(tri, len(positions))
    candidates = np.stack([positions[edges].mean(axis=1), positions[edges[:, 0]], positions[edges[:, 1]]], axis=1)
    costs = _quadric_error((quadric[edges[:, 0]] + quadric[edges[:, 1]])[:, None, :], candidates)
    choice = np.argmin(costs, axis=1)
    rows = np.arange(len(edges))
    cost, point = costs[rows, choice], candidates[rows, choice]
    excess = len(positions) - target
    if 0 < 8 * excess < len(edges):
        cheapest = np.argsort(cost, kind="stable")[: 8 * excess]
        result = _collapse(positions, tri, quadric, edges[cheapest], cost[cheapest], point[cheapest], target)
        if result is not None:
            return result
    return _collapse(positions, tri, quadric, edges, cost, point, target, exact=False)


def _quadric_error(q, p):
    """``p^T A p + 2 b.p + c`` for quadrics ``q`` (..., 10) (upper triangle of the 4x4)."""
    x, y, z = p[..., 0], p[..., 1], p[..., 2]
    return (
        q[..., 0] * x * x
        + 2 * q[..., 1] * x * y
        + 2 * q[..., 2] * x * z
        + 2 * q[..., 3] * x
        + q[..., 4] * y * y
        + 2 * q[..., 5] * y * z
        + 2 * q[..., 6] * y
        + q[..., 7] * z * z
        + 2 * q[..., 8] * z
        + q[..., 9]
    )


def _point_error(q, p):
    """:func:`_quadric_error` of one quadric (list of 10) at one point (list of 3)."""
    x, y, z = p
    return (
        q[0] * x * x
        + 2 * q[1] * x * y
        + 2 * q[2] * x * z
        + 2 * q[3] * x
        + q[4] * y * y
        + 2 * q[5] * y * z
        + 2 * q[6] * y
        + q[7] * z * z
        + 2 * q[8] * z
        + q[9]
    )


def _collapse(positions, tri, quadric, edges, cost, point, target, exact=True):
    """Greedy quadric collapses over the given candidate edges (see :func:`decimate`).

    Only vertices of candidate edges may move or vanish; all triangles around them take
    part. Returns ``None`` when ``exact`` and fewer than the needed collapses were allowed.
    """
    collapses = _Collapses(positions, tri, quadric, edges)
    heap = list(zip(cost.tolist(), edges[:, 0].tolist(), edges[:, 1].tolist(), [0] * len(edges), point.tolist()))
    heapq.heapify(heap)
    remaining = len(positions)
    while remaining > target and heap:
        _, a, b, key, goal = heapq.heappop(heap)
        if a in collapses.removed or b in collapses.removed or collapses.stamp(a, b) != key:
            continue
        shared = collapses.shared_faces(a, b)
        if shared is None or collapses.flips(a, b, goal, shared):
            continue
        collapses.merge(a, b, goal, shared)
        remaining -= 1
        for entry in collapses.candidates(a):
            heapq.heappush(heap, entry)
    if exact and remaining > target:
        return None
    return collapses.result()


class _Collapses:
    """The neighbourhood of the candidate edges as dicts, edited collapse by collapse."""

    def __init__(self, positions, tri, quadric, edges):
        movable = np.zeros(len(positions), dtype=bool)
        movable[edges.ravel()] = True
        self.positions, self.tri = positions, tri
        self.touched = np.flatnonzero(movable[tri].any(axis=1))
        involved = np.unique(tri[self.touched])
        self.xyz = dict(zip(involved.tolist(), positions[involved].tolist()))
        self.quad = dict(zip(involved.tolist(), quadric[involved].tolist()))
        self.faces = dict(zip(self.touched.tolist(), tri[self.touched].tolist()))
        self.around = {v: set() for v in self.xyz}
        for f, corners in self.faces.items():
            for v in corners:
                self.around[v].add(f)
        self.can_move = set(np.flatnonzero(movable).tolist())
        self.stamps = dict.fromkeys(self.xyz, 0)
        self.removed = set()

    def stamp(self, a, b):
        """How often ``a`` and ``b`` have moved: a heap entry with another stamp is stale."""
        return self.stamps[a] + self.stamps[b]

    def neighbours(self, v):
        """The vertices sharing a triangle with ``v``."""
        result = set()
        for f in self.around[v]:
            result.update(self.faces[f])
        result.discard(v)
        return result

    def shared_faces(self, a, b):
        """The two triangles of edge ``a b``, or ``None`` where collapsing it breaks the manifold."""
        shared = [f for f in self.around[a] if b in self.faces[f]]
        if len(shared) != 2 or len(self.neighbours(a) & self.neighbours(b)) != 2:
            return None
        return shared

    def _normal(self, corners, moved, to):
        p = [to if v in moved else self.xyz[v] for v in corners]
        ux, uy, uz = p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]
        wx, wy, wz = p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]
        return (uy * wz - uz * wy, uz * wx - ux * wz, ux * wy - uy * wx)

    def flips(self, a, b, goal, shared):
        """Whether moving ``a`` and ``b`` to ``goal`` turns a triangle around them over (or by 78 degrees)."""
        moved = {a, b}
        for f in (self.around[a] | self.around[b]).difference(shared):
            before = self._normal(self.faces[f], (), None)
            after = self._normal(self.faces[f], moved, goal)
            dot = before[0] * after[0] + before[1] * after[1] + before[2] * after[2]
            norm2 = (after[0] ** 2 + after[1] ** 2 + after[2] ** 2) * (before[0] ** 2 + before[1] ** 2 + before[2] ** 2)
            if dot <= 0.0 or dot * dot < 0.04 * norm2:
                return True
        return False

    def merge(self, a, b, goal, shared):
        """Collapse edge ``a b`` into ``a`` at ``goal``: ``b`` and the two shared triangles go."""
        for f in shared:
            for v in self.faces.pop(f):
                self.around[v].discard(f)
        for f in self.around.pop(b):
            self.faces[f] = [a if v == b else v for v in self.faces[f]]
            self.around[a].add(f)
        self.removed.add(b)
        self.xyz[a] = list(goal)
        self.quad[a] = [u + v for u, v in zip(self.quad[a], self.quad[b])]
        self.stamps[a] += 1

    def candidates(self, a):
        """Heap entries for the edges from ``a`` to its movable neighbours, at their cheapest point."""
        for n in self.neighbours(a):
            if n in self.can_move:
                q = [u + v for u, v in zip(self.quad[a], self.quad[n])]
                pa, pb = self.xyz[a], self.xyz[n]
                mid = [(pa[0] + pb[0]) / 2, (pa[1] + pb[1]) / 2, (pa[2] + pb[2]) / 2]
                best = min((_point_error(q, p), k, p) for k, p in enumerate((mid, pa, pb)))
                yield (best[0], min(a, n), max(a, n), self.stamp(a, n), best[2])

    def result(self):
        """The decimated ``(positions, triangles)``, vertices renumbered."""
        new_positions = self.positions.copy()
        for v, p in self.xyz.items():
            new_positions[v] = p
        keep = np.ones(len(self.positions), dtype=bool)
        keep[list(self.removed)] = False
        untouched = np.ones(len(self.tri), dtype=bool)
        untouched[self.touched] = False
        faces = np.array(list(self.faces.values()), dtype=np.int64).reshape(-1, 3)
        out = np.concatenate([self.tri[untouched], faces])
        new_index = np.cumsum(keep) - 1
        return new_positions[keep], new_index[out]
