"""The reference cloth: a 1 x 1 m mass-spring sheet pinned along its top edge, hit in the centre.

The sheet hangs in the x-y plane (x in [-0.5, 0.5], y in [0, 1], top edge y = 1 pinned) on an
M x M grid of nodes (spacing a = 1 / (M - 1)), areal density 0.2 kg/m^2 lumped onto the nodes
(edges half, corners a quarter). Springs: structural (neighbours, rest a, stiffness k), shear
(diagonals, rest a sqrt 2, k / 2) and "bend" (every second node, rest 2 a, k / 4: in-plane
springs, with no linear out-of-plane stiffness); gravity 9.81 m/s^2 along -y; air damping as the
blade's, -2 sigma m v (sigma = 1 s^-1). Semi-implicit Euler.

Bending (`_bend`): real cloth resists bending, and without it the sheet is a membrane with no
horizontal pre-tension (only the weight below pulls, vertically), whose hit point does not
converge with the grid. The energy is E = D / (2 a^2) sum |x_{j-1} - 2 x_j + x_{j+1}|^2 over
every three consecutive nodes of a row and of a column: (x_{j-1} - 2 x_j + x_{j+1}) / a^2 is the
curvature w_xx (small slopes) and a^2 the cell's area, so E is the discretised D / 2 integral
(w_xx^2 + w_yy^2) dA and D (N m, the bending rigidity per unit width) is the same on every grid.
No twist term: a woven fabric's bending is measured along its warp and its weft (Kawabata's B),
and its twist costs little. The force is linear, -D / a^2 (second difference)^T (second
difference) x, and zero for any rigid motion (a shifted or turned uniform grid has no second
difference), so the whole-sheet swing keeps its frequency; the pinned top row is a hinged edge,
the others are free, and edge lines count half, as the masses (the trapezoid rule).
D = 1e-3 N m, a stiff heavy cloth: Peirce's bending length (D / rho g)^(1/3) (ASTM D1388's
cantilever figure) is 8 cm. Denim is 40-70x softer, 1.4-2.3e-5 N m (Kawabata B 0.14-0.23 gf
cm^2/cm, Hindawi J. Textiles 2016, 4614168, table 5; 1 gf cm^2/cm = 9.81e-5 N m): D is taken at
the stiff end of heavy fabrics (a canvas, a banner cloth; no measured figure for those here), so
that the bending length is resolved on the grids the bench can afford (at D = 1e-4 N m, 31 x 31 is 4.3 / 5.9 / 8.1 % from 41 x 41, at 1e-3 3.6 /
3.5 / 4.4 %; resolution.py). Under the weight below it (T = rho g y, ~1 N/m at
the hit, y = 0.5 m) its bending length sqrt(D / T) is 3.2 cm, 1.3 / 1.9 / 2.5 cells at 41 / 61 /
81 nodes a side. The step: the fastest mode of the linearised forces at rest (power iteration)
has w DT = 0.22 / 0.44 / 0.88 at k = 250 / 1000 / 4000 N/m on every grid (DT goes as the
spacing, the springs' w as 1 / spacing; semi-implicit Euler is stable below 2, so 1.5 DT would
be too); bending's fastest, the checkerboard, w^2 = 32 D / (rho a^4), is w DT = 0.016 at
21 x 21, 0.048 at 61 x 61, 0.064 at 81 x 81 (it goes as 1 / a), adding in quadrature: nothing.

The sheet is first settled under gravity (heavily damped), then hit: a velocity kick along +z on
the centre node and its four neighbours. Far from the hit, the whole sheet swings as a hanging
chain, whose first mode is w = (j_01 / 2) sqrt(g / l) (j_01 = 2.405, l = 1 m hanging length):
0.599 Hz undamped, sqrt(w^2 - sigma^2) / 2 pi = 0.578 Hz with the damping, whatever k is.

Batched over the spring stiffness k: positions are (B, M, M, 3), row index = height (0 = top).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

import numpy as np

SIZE = 1.0  # m
M = 21  # nodes per side
A = SIZE / (M - 1)
DENSITY = 0.2  # kg/m^2
G = 9.81
SIGMA = 1.0
K_CLOTH = 1000.0  # N/m, structural springs at stiffness 1
BEND = 1e-3  # N m, the sheet's bending stiffness D (a plate's; see _bend)
DT = 1e-4
HIT_DV = 1.0  # m/s, on the centre node and its neighbours
HIT_T = 0.2  # s
J01 = 2.404825557695773  # first zero of the Bessel function J0

_w = np.ones(M)
_w[[0, -1]] = 0.5
MASS = DENSITY * A * A * np.outer(_w, _w)  # (M, M)
PINNED = np.zeros((M, M), bool)
PINNED[0] = True  # the top row

# spring families: (row offset, col offset, rest length, stiffness factor)
SPRINGS = [
    (0, 1, A, 1.0),
    (1, 0, A, 1.0),
    (1, 1, A * np.sqrt(2), 0.5),
    (1, -1, A * np.sqrt(2), 0.5),
    (0, 2, 2 * A, 0.25),
    (2, 0, 2 * A, 0.25),
]


def rest_grid() -> np.ndarray:
    """Rest positions (M, M, 3): row 0 at the top (y = 1), columns along x."""
    x = np.linspace(-SIZE / 2, SIZE / 2, M)
    y = np.linspace(SIZE, 0, M)
    g = np.zeros((M, M, 3))
    g[..., 0] = x[None, :]
    g[..., 1] = y[:, None]
    return g


def _pair(x: np.ndarray, dr: int, dc: int) -> tuple[np.ndarray, np.ndarray, tuple, tuple]:
    """The two ends of every spring of one family, and their index slices."""
    r0, r1 = slice(0, M - dr), slice(dr, M)
    if dc >= 0:
        c0, c1 = slice(0, M - dc), slice(dc, M)
    else:
        c0, c1 = slice(-dc, M), slice(0, M + dc)
    return x[:, r0, c0], x[:, r1, c1], (r0, c0), (r1, c1)


# the bending energy's weight per grid line: the trapezoid rule, as MASS (an edge line stands
# for half a strip)
_LINE = BEND / A**2 * _w


def _bend(x: np.ndarray, f: np.ndarray) -> None:
    """Add the bending forces to f: -grad of E = D / (2 a^2) sum |x_{j-1} - 2 x_j + x_{j+1}|^2
    over every three consecutive nodes of a row and of a column (see the module's docstring)."""
    c = (x[:, :, :-2] - 2 * x[:, :, 1:-1] + x[:, :, 2:]) * _LINE[None, :, None, None]
    f[:, :, :-2] -= c
    f[:, :, 1:-1] += 2 * c
    f[:, :, 2:] -= c
    c = (x[:, :-2] - 2 * x[:, 1:-1] + x[:, 2:]) * _LINE[None, None, :, None]
    f[:, :-2] -= c
    f[:, 1:-1] += 2 * c
    f[:, 2:] -= c


def forces(x: np.ndarray, k: np.ndarray) -> np.ndarray:
    """Spring and bending forces plus gravity, (B, M, M, 3)."""
    f = np.zeros_like(x)
    f[..., 1] -= G * MASS
    _bend(x, f)
    for dr, dc, rest, factor in SPRINGS:
        p, q, (r0, c0), (r1, c1) = _pair(x, dr, dc)
        d = q - p
        ln = np.sqrt(np.einsum("...k,...k->...", d, d))
        t = ((k[:, None, None] * factor) * (ln - rest) / ln)[..., None] * d  # pulls p toward q
        f[:, r0, c0] += t
        f[:, r1, c1] -= t
    return f


@dataclass
class ClothRun:
    t: np.ndarray  # (F,)
    x: np.ndarray  # (F, B, M, M, 3)
    k: np.ndarray  # (B,) spring stiffness, N/m

    def mean_z(self) -> np.ndarray:
        """Mass-weighted mean out-of-plane offset, (F, B): the whole-sheet swing."""
        return np.einsum("fbijk,ij->fb", self.x[..., 2:3], MASS) / MASS.sum()

    def centre(self) -> np.ndarray:
        """The hit point's displacement from rest, (F, B, 3)."""
        c = M // 2
        return self.x[:, :, c, c] - rest_grid()[c, c]


def simulate(
    k: np.ndarray, t_end: float = 6.0, frame: float = 0.01, settle: float = 1.0
) -> ClothRun:
    """Settle under gravity (sigma = 10 s^-1 for `settle` s), then at rest until HIT_T, kick
    the centre, and run to t_end recording every `frame` s (t = 0 is the end of settling)."""
    k = np.atleast_1d(np.asarray(k, float))
    b = len(k)
    x = np.broadcast_to(rest_grid(), (b, M, M, 3)).copy()
    v = np.zeros_like(x)
    inv_m = (1 / MASS)[None, :, :, None]
    free = (~PINNED)[None, :, :, None]

    def advance(steps: int, sigma: float) -> None:
        nonlocal x, v
        for _ in range(steps):
            v += DT * (forces(x, k) * inv_m - 2 * sigma * v)
            v *= free
            x += DT * v

    advance(round(settle / DT), 10.0)
    v[:] = 0
    per = round(frame / DT)
    n = round(t_end / frame) + 1
    xs = np.empty((n, b, M, M, 3))
    xs[0] = x
    c = M // 2
    for fi in range(1, n):
        if abs((fi - 1) * frame - HIT_T) < frame / 2:
            for dr, dc in ((0, 0), (1, 0), (-1, 0), (0, 1), (0, -1)):
                v[:, c + dr, c + dc, 2] += HIT_DV
        advance(per, SIGMA)
        xs[fi] = x
    return ClothRun(np.arange(n) * frame, xs, k)


def pendulum_frequency(run: ClothRun, start: float = 1.0) -> np.ndarray:
    """The whole sheet's swing frequency (Hz) per stiffness, from the zero crossings of the
    mean out-of-plane offset after `start` s (the local dent has spread by then)."""
    from bench.physics.blade import zero_crossing_frequency

    z = run.mean_z()
    i = run.t >= start
    return np.array([zero_crossing_frequency(run.t[i], z[i, b]) for b in range(z.shape[1])])


def chain_frequency(length: float = SIZE, sigma: float = SIGMA) -> tuple[float, float]:
    """The hanging chain's first mode (Hz): undamped, and with the air damping."""
    w = J01 / 2 * np.sqrt(G / length)
    return w / (2 * np.pi), np.sqrt(w * w - sigma * sigma) / (2 * np.pi)


STIFFNESSES = (250.0, 1000.0, 4000.0)  # N/m: the reference runs, 16x apart


def reference(k: tuple[float, ...] = STIFFNESSES) -> ClothRun:
    """The hit at each spring stiffness, 6 s, cached under bench/physics/.cache/ (keyed by
    this file's source)."""
    from pathlib import Path

    here = Path(__file__).resolve().parent
    src = Path(__file__).read_text() + repr(tuple(k))
    path = here / ".cache" / f"cloth-{hashlib.sha256(src.encode()).hexdigest()[:16]}.npz"
    if path.exists():
        z = np.load(path)
        return ClothRun(z["t"], z["x"], z["k"])
    run = simulate(np.array(k, float))
    path.parent.mkdir(exist_ok=True)
    tmp = path.with_suffix(".tmp.npz")
    np.savez_compressed(tmp, t=run.t, x=run.x, k=run.k)
    tmp.replace(path)
    return run
