"""The channel values `swaygen paint` computes from geometry (the rules: swaygen.ir.channels).

A mesh's welded pieces (swaygen.paint.geometry) are sorted into
- ground: flat pieces at the bottom (height under a quarter of their width), never moving;
- plants: a piece rooted at the ground level (or the mesh's bottom) and every piece stacked on
  it (its lowest point at another's top, over it): trunk, canopy and leaves move as one plant;
- for a flag: the pole (the tallest thin piece) and whatever sits on its axis, pinned; the other
  pieces are the cloth, loose with the distance from the pole's axis.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

import numpy as np

from swaygen.paint.geometry import Mesh, boundary_distance, piece_extent

PRESETS = ("grass", "bush", "tree", "cloth", "flag")
EXPONENT = {"grass": 1.0, "bush": 1.5, "tree": 2.0, "cloth": 1.0, "flag": 1.0}
FLUTTER_FALLOFF = 0.1  # of the piece's size: how far in from a free edge flutter reaches
FLAT = 0.25  # a piece lower than this fraction of its width, at the bottom, is ground


@dataclass(frozen=True)
class Painted:
    """Per welded point: looseness and flutter in [0, 1], the plant it belongs to (-1: none)
    and each plant's root point (its lowest point)."""

    looseness: np.ndarray
    flutter: np.ndarray
    plant: np.ndarray
    roots: np.ndarray  # (plants, 3)


def paint_mesh(mesh: Mesh, up: np.ndarray, preset: str) -> Painted:
    h = mesh.points @ up
    low, high, across = piece_extent(mesh, up)
    centre = _centres(mesh, up)
    tol = 0.02 * max(float(np.ptp(h)) if len(h) else 0.0, 1e-9)
    bottom = float(h.min()) if len(h) else 0.0
    ground = (low <= bottom + tol) & ((high - low) < FLAT * across)
    if preset == "flag":
        loose, plant = _flag(mesh, h, centre, low, high, across, ground, up)
    else:
        plant = _plants(centre, low, high, across, ground, tol)
        point_plant = plant[mesh.piece]
        moving = point_plant >= 0
        if preset == "cloth":  # hanging: pinned along the highest row of each piece
            span = np.maximum(high - low, 1e-9)[mesh.piece]
            loose = (high[mesh.piece] - h) / span
        else:
            base, top = _group_range(h, point_plant, len(np.unique(plant[plant >= 0])))
            b, t = base[point_plant.clip(0)], top[point_plant.clip(0)]
            loose = ((h - b) / np.maximum(t - b, 1e-9)) ** EXPONENT[preset]
        loose = np.where(moving, loose, 0.0)
    flutter = _flutter(mesh, h, centre, up, loose, plant)
    roots = _roots(mesh, h, plant)
    return Painted(np.clip(loose, 0, 1), np.clip(flutter, 0, 1), plant[mesh.piece], roots)


def _group_range(values: np.ndarray, group: np.ndarray, groups: int):
    """Per group 0 .. groups - 1 (a negative group: left out): (min, max) of values."""
    keep = group >= 0
    lo = np.full(groups, np.inf)
    hi = np.full(groups, -np.inf)
    np.minimum.at(lo, group[keep], values[keep])
    np.maximum.at(hi, group[keep], values[keep])
    return lo, hi


def _plants(centre, low, high, across, ground, tol) -> np.ndarray:
    """Per piece: its plant (-1 for ground)."""
    n = len(low)
    ground_top = high[ground].max() if ground.any() else (low.min() if n else 0.0)
    parent = np.arange(n)

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    rooted = ~ground & (low <= ground_top + tol)
    carriers = np.flatnonzero(~ground)
    for i in np.argsort(low):  # stack each piece on the nearest piece below that carries it
        if ground[i] or rooted[i]:
            continue
        j = carriers[carriers != i]
        dist = np.linalg.norm(centre[j] - centre[i], axis=1)
        # i's middle over j's footprint, j's top at i's bottom: a canopy on its trunk, not on
        # a neighbour
        ok = (low[j] < low[i]) & (high[j] >= low[i] - tol) & (dist <= 0.5 * across[j] + tol)
        if ok.any():
            k = np.lexsort((-high[j][ok], dist[ok]))[0]
            parent[find(i)] = find(int(j[ok][k]))
    roots = np.array([find(i) for i in range(n)], dtype=np.int64)
    plant = np.full(n, -1)
    _, ids = np.unique(roots[~ground], return_inverse=True)
    plant[~ground] = ids.reshape(-1)
    return plant


def _flag(mesh, h, centre, low, high, across, ground, up):
    thin = (high - low) > 2 * across
    pole = int(np.argmax(np.where(thin, high - low, -np.inf))) if thin.any() else None
    plant = np.full(mesh.pieces, -1)
    if pole is None:  # no pole: pinned along the side nearest the mesh's origin axis
        axis, radius = np.zeros(3), 0.0
    else:
        axis, radius = centre[pole], 0.5 * across[pole]
    across_pts = mesh.points - np.outer(h, up)
    dist = np.linalg.norm(across_pts - axis, axis=1)
    cloth = ~ground
    if pole is not None:  # the pole and whatever sits on its axis (rings, a finial) stay still
        cloth &= np.linalg.norm(centre - axis, axis=1) > radius + 1e-9
        cloth[pole] = False
    sel = cloth[mesh.piece]
    loose = np.zeros(len(mesh.points))
    if sel.any():
        near, far = dist[sel].min(), dist[sel].max()
        loose[sel] = (dist[sel] - near) / max(far - near, 1e-9)
        plant[cloth] = 0
    return loose, plant


def _centres(mesh, up) -> np.ndarray:
    """Each piece's centre across `up` (the middle of its extent)."""
    h = mesh.points @ up
    across = mesh.points - np.outer(h, up)
    lo = np.full((mesh.pieces, 3), np.inf)
    hi = np.full((mesh.pieces, 3), -np.inf)
    np.minimum.at(lo, mesh.piece, across)
    np.maximum.at(hi, mesh.piece, across)
    return 0.5 * (lo + hi)


def _flutter(mesh, h, centre, up, loose, plant) -> np.ndarray:
    """Per point: the tips (distance from the piece's axis over its largest) or the free edges
    (1 on them, 0 at FLUTTER_FALLOFF of the piece's size along the surface), whichever is
    more, at least the looseness itself (a tip flutters), times the looseness."""
    d = boundary_distance(mesh)
    piece = mesh.piece
    lo = np.full((mesh.pieces, 3), np.inf)
    hi = np.full((mesh.pieces, 3), -np.inf)
    np.minimum.at(lo, piece, mesh.points)
    np.maximum.at(hi, piece, mesh.points)
    size = np.maximum(np.linalg.norm(hi - lo, axis=1), 1e-9)[piece]
    r = np.linalg.norm(mesh.points - np.outer(h, up) - centre[piece], axis=1)
    rmax = np.zeros(mesh.pieces)
    np.maximum.at(rmax, piece, r)
    tip = r / np.maximum(rmax[piece], 1e-9)
    edge = np.where(np.isfinite(d), 1 - np.clip(d / (FLUTTER_FALLOFF * size), 0, 1), 0.0)
    return np.maximum(np.maximum(tip, edge), loose) * loose * (plant[piece] >= 0)


def _roots(mesh, h, plant) -> np.ndarray:
    """Each plant's root: its lowest point (the first such point in point order)."""
    point_plant = plant[mesh.piece]
    count = int(plant.max()) + 1 if len(plant) and plant.max() >= 0 else 0
    keep = np.flatnonzero(point_plant >= 0)
    order = keep[np.lexsort((keep, h[keep], point_plant[keep]))]
    first = np.unique(point_plant[order], return_index=True)[1]
    roots = np.zeros((count, 3))
    roots[point_plant[order][first]] = mesh.points[order][first]
    return roots


def per_plant(roots: np.ndarray, seed: int, salt: str) -> np.ndarray:
    """A value in [0, 1) per plant from the seed and its root position (1 mm steps)."""
    out = np.zeros(len(roots))
    for i, r in enumerate(roots):
        key = f"{seed}:{salt}:" + ",".join(str(int(round(v * 1000))) for v in r)
        digest = hashlib.blake2b(key.encode(), digest_size=8).digest()
        out[i] = int.from_bytes(digest, "little") / 2.0**64
    return out
