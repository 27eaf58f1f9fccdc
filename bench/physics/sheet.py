"""The reference cloth in game situations (issue 24): cloth.py's sheet (its springs, bending,
gravity and grid, 21 x 21, imported, not copied) with the air damping a material parameter,
hits from any direction, and a flag on a vertical pole in the wind.

- Damping: -2 sigma m v with sigma per row (cloth.py and cloth_mode have 1 s^-1): a light
  cloth (silk, 0.05 kg/m^2) feels the air about 4x more per mass than the reference's 0.2
  kg/m^2, a heavy canvas less; rows at sigma = 0.5, 1, 2 s^-1.
- The hit: cloth.py's kick (1 m/s on the centre node and its four neighbours at 0.2 s) along
  any unit direction: +z (the sheet's normal, cloth.py's), +y (from below, in the sheet's
  plane), +x (from the side, in its plane), (0, 1, 1) / sqrt 2 (from below at 45 degrees);
  and a 4x hit (4 m/s) along the normal.
  Strain: the structural springs' length over their settled length, less 1.
- The flag: the same sheet pinned along its left column instead of its top row, on a pole
  along y through that column (radius POLE_R, a penalty contact keeps every other node out of
  it: a flag cannot pass through its pole), under gravity, in a wind along +x (away from the
  pole) of 0, 2, 5 and 10 m/s, pushing by aero.sheet_drag (pressure on the normal part of the
  relative wind, skin friction on the rest). The sheet starts with a 1 mm out-of-plane ripple
  (a real flag is never flat) so that the flow along it can lift it into flutter; settled 1 s
  without wind, then the wind starts at t = 0.

Runs cached in bench/physics/.cache/, keyed by this file's, cloth.py's and aero.py's source.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

from bench.physics import aero, cloth

HERE = Path(__file__).resolve().parent
M = cloth.M
HIT_ROWS = (  # (k N/m, sigma 1/s, direction, the kick over cloth.py's)
    (1000.0, 1.0, (0.0, 0.0, 1.0), 1.0),
    (1000.0, 0.5, (0.0, 0.0, 1.0), 1.0),
    (1000.0, 2.0, (0.0, 0.0, 1.0), 1.0),
    (1000.0, 1.0, (0.0, 1.0, 0.0), 1.0),
    (1000.0, 1.0, (1.0, 0.0, 0.0), 1.0),
    (1000.0, 1.0, (0.0, 1 / np.sqrt(2), 1 / np.sqrt(2)), 1.0),
    (1000.0, 1.0, (0.0, 0.0, 1.0), 4.0),
)
HIT_NAMES = (
    "normal",
    "sigma 0.5",
    "sigma 2",
    "from below",
    "from the side",
    "below 45 deg",
    "normal, 4x",
)
FLAG_WINDS = (0.0, 2.0, 5.0, 10.0)  # m/s
POLE_R = 0.02  # m
K_POLE = 500.0  # N/m per node
WINDOW = 3.0
PLUS = ((0, 0), (1, 0), (-1, 0), (0, 1), (0, -1))


def _advance(x, v, k, sigma, steps, free, extra=None):
    inv_m = (1 / cloth.MASS)[None, :, :, None]
    sig = np.asarray(sigma, float).reshape(-1, 1, 1, 1)
    for _ in range(steps):
        f = cloth.forces(x, k)
        if extra is not None:
            f += extra(x, v)
        v += cloth.DT * (f * inv_m - 2 * sig * v)
        v *= free
        x += cloth.DT * v
    return x, v


def hit_run(
    rows=HIT_ROWS, t_end: float = WINDOW, frame: float = 0.01, settle: float = 1.0
) -> np.ndarray:
    """The hanging sheet (top row pinned) hit along each row's direction: positions
    (F, B, M, M, 3) from the settled sheet (t = 0) every `frame` s, kicked at cloth.HIT_T."""
    k = np.array([r[0] for r in rows])
    sigma = np.array([r[1] for r in rows])
    d = np.array([r[2] for r in rows]) * np.array([r[3] for r in rows])[:, None]
    b = len(rows)
    x = np.broadcast_to(cloth.rest_grid(), (b, M, M, 3)).copy()
    v = np.zeros_like(x)
    free = (~cloth.PINNED)[None, :, :, None]
    x, v = _advance(x, v, k, np.full(b, 10.0), round(settle / cloth.DT), free)
    v[:] = 0
    per = round(frame / cloth.DT)
    n = round(t_end / frame) + 1
    xs = np.empty((n, b, M, M, 3))
    xs[0] = x
    c = M // 2
    for fi in range(1, n):
        if abs((fi - 1) * frame - cloth.HIT_T) < frame / 2:
            for dr, dc in PLUS:
                v[:, c + dr, c + dc] += cloth.HIT_DV * d
        x, v = _advance(x, v, k, sigma, per, free)
        xs[fi] = x
    return xs


def flag_rest() -> np.ndarray:
    """The flag's rest grid: cloth.rest_grid() (x across, y up), pinned along column 0."""
    return cloth.rest_grid()


def normals(x: np.ndarray) -> np.ndarray:
    """Unit normals of the sheet at every node (..., M, M, 3)."""
    du = np.gradient(x, axis=-2)  # along a row (columns)
    dv = np.gradient(x, axis=-3)  # down the columns (rows)
    n = np.cross(du, dv)
    return n / np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-12)


def pole_force(x: np.ndarray, v: np.ndarray, pole_x: float) -> np.ndarray:
    """Keep the nodes out of the pole (a cylinder along y at (pole_x, z = 0), POLE_R): a
    penalty spring along the outward radius with a critical dashpot, never pulling."""
    dx = x[..., 0] - pole_x
    dz = x[..., 2]
    r = np.sqrt(dx * dx + dz * dz)
    nx, nz = dx / np.maximum(r, 1e-9), dz / np.maximum(r, 1e-9)
    vn = v[..., 0] * nx + v[..., 2] * nz
    c = 2 * np.sqrt(K_POLE * cloth.MASS)
    push = np.maximum(np.where(r < POLE_R, K_POLE * (POLE_R - r) - c * vn, 0.0), 0.0)
    f = np.zeros_like(x)
    f[..., 0] = push * nx
    f[..., 2] = push * nz
    return f


def flag_run(
    winds=FLAG_WINDS, t_end: float = WINDOW, frame: float = 0.01, settle: float = 1.0
) -> np.ndarray:
    """The flag in each wind (m/s along +x): positions (F, B, M, M, 3) from t = 0."""
    b = len(winds)
    k = np.full(b, cloth.K_CLOTH)
    rest = flag_rest()
    pinned = np.zeros((M, M), bool)
    pinned[:, 0] = True
    free = (~pinned)[None, :, :, None]
    x = np.broadcast_to(rest, (b, M, M, 3)).copy()
    u = (rest[..., 0] - rest[0, 0, 0]) / cloth.SIZE
    x[..., 2] += 1e-3 * np.sin(np.pi * u) * np.sin(3 * np.pi * rest[..., 1])  # the ripple
    v = np.zeros_like(x)
    pole_x = rest[0, 0, 0]
    area = cloth.MASS / cloth.DENSITY
    wind = np.zeros((b, 1, 1, 3))
    wind[:, 0, 0, 0] = winds

    def extra(y: np.ndarray, w: np.ndarray, wind: np.ndarray = wind) -> np.ndarray:
        return pole_force(y, w, pole_x) + aero.sheet_drag(normals(y), wind - w, area)

    x, v = _advance(x, v, k, np.full(b, 10.0), round(settle / cloth.DT), free, extra=None)
    v[:] = 0
    per = round(frame / cloth.DT)
    n = round(t_end / frame) + 1
    xs = np.empty((n, b, M, M, 3))
    xs[0] = x
    for fi in range(1, n):
        x, v = _advance(x, v, k, np.full(b, cloth.SIGMA), per, free, extra)
        xs[fi] = x
    return xs


def pole_distance(xs: np.ndarray, pole_x: float) -> np.ndarray:
    """The closest distance (m) of any unpinned node to the pole's axis, per row (B,)."""
    d = np.hypot(xs[..., 1:, 0] - pole_x, xs[..., 1:, 2])
    return d.min(axis=(0, 2, 3))


def structural_strain(xs: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """The largest |strain| of the structural springs per row over the frames, lengths over
    those of `ref` (..., M, M, 3), the settled (or rest) sheet."""

    def lengths(y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return (
            np.linalg.norm(np.diff(y, axis=-2), axis=-1),
            np.linalg.norm(np.diff(y, axis=-3), axis=-1),
        )

    out = 0.0
    for a, a0 in zip(lengths(xs), lengths(ref), strict=True):
        e = np.abs(a / a0 - 1)
        out = np.maximum(out, e.reshape(*e.shape[: e.ndim - 2], -1).max(-1))
    return out.max(axis=0) if out.ndim > 1 else out


def _cached(name: str, make, *parts: object) -> np.ndarray:
    src = "".join((HERE / f).read_text() for f in ("sheet.py", "cloth.py", "aero.py"))
    key = hashlib.sha256((src + repr(parts)).encode()).hexdigest()[:16]
    path = HERE / ".cache" / f"sheet-{name}-{key}.npz"
    if path.exists():
        return np.load(path)["x"]
    xs = make()
    path.parent.mkdir(exist_ok=True)
    tmp = path.with_suffix(".tmp.npz")
    np.savez_compressed(tmp, x=xs)
    tmp.replace(path)
    return xs


def hits() -> np.ndarray:
    return _cached("hits", hit_run, HIT_ROWS)


def flags() -> np.ndarray:
    return _cached("flag", flag_run, FLAG_WINDS)
