"""What `swaygen paint` reads from a mesh's geometry: its pieces, heights and free edges.

A mesh's vertices are split wherever a UV seam or a hard normal needs it, so positions are
welded first (equal to within 1e-6 of the mesh's size) and everything below works on the
welded points; each vertex then takes its point's value, and split copies of one point agree.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

WELD = 1e-6  # of the mesh's bounding-box diagonal


@dataclass(frozen=True)
class Mesh:
    """One primitive's welded geometry."""

    position: np.ndarray  # (n, 3) the vertices, object space
    point: np.ndarray  # (n,) each vertex's welded point
    points: np.ndarray  # (m, 3) the welded points
    triangles: np.ndarray  # (t, 3) of points
    piece: np.ndarray  # (m,) each point's connected piece, 0 .. pieces - 1
    pieces: int


def weld(position: np.ndarray, triangles: np.ndarray) -> Mesh:
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    size = float(np.linalg.norm(np.ptp(position, axis=0))) if len(position) else 0.0
    step = max(size * WELD, 1e-12)
    keys = np.round(position / step).astype(np.int64)
    _, first, point = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    point = point.reshape(-1)
    points = position[first]
    tri = point[triangles] if len(triangles) else np.zeros((0, 3), dtype=np.int64)
    m = len(points)
    if len(tri):
        rows = np.concatenate([tri[:, 0], tri[:, 1], tri[:, 2]])
        cols = np.concatenate([tri[:, 1], tri[:, 2], tri[:, 0]])
        graph = coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(m, m))
        pieces, piece = connected_components(graph, directed=False)
    else:
        pieces, piece = m, np.arange(m)
    return Mesh(position, point, points, tri, piece, int(pieces))


def boundary_distance(mesh: Mesh) -> np.ndarray:
    """Each point's distance along the surface's edges to the nearest free edge (an edge of
    one triangle only), inf in a piece without one (closed)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    tri = mesh.triangles
    m = len(mesh.points)
    if not len(tri):
        return np.full(m, np.inf)
    edges = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    edges = np.sort(edges, axis=1)
    edges = edges[edges[:, 0] != edges[:, 1]]  # degenerate triangles
    unique, counts = np.unique(edges, axis=0, return_counts=True)
    free = np.unique(unique[counts == 1])
    if not len(free):
        return np.full(m, np.inf)
    length = np.linalg.norm(mesh.points[unique[:, 0]] - mesh.points[unique[:, 1]], axis=1)
    graph = coo_matrix((np.maximum(length, 1e-12), (unique[:, 0], unique[:, 1])), shape=(m, m))
    dist = dijkstra(graph.tocsr(), directed=False, indices=free, min_only=True)
    return np.asarray(dist)


def piece_extent(mesh: Mesh, up: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per piece: (lowest height along `up`, highest, horizontal size: the largest extent
    across `up`)."""
    h = mesh.points @ up
    low = np.full(mesh.pieces, np.inf)
    high = np.full(mesh.pieces, -np.inf)
    np.minimum.at(low, mesh.piece, h)
    np.maximum.at(high, mesh.piece, h)
    across = mesh.points - np.outer(h, up)
    lo = np.full((mesh.pieces, 3), np.inf)
    hi = np.full((mesh.pieces, 3), -np.inf)
    np.minimum.at(lo, mesh.piece, across)
    np.maximum.at(hi, mesh.piece, across)
    return low, high, np.linalg.norm(hi - lo, axis=1)
