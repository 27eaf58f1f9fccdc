"""Is the reference cloth resolved at its hit point? The same sheet on finer grids.

    PYTHONPATH=src python -m bench.physics.resolution [M ...]    # default: 31 41 81 61

runs `cloth.py`'s own code (its source, with only the grid size M and the step DT changed:
DT halves with the spacing, the lattice's fastest wave) and kicks the same area as the
reference: the reference's five kicked nodes stand for five cells of 0.05 m (a plus), so on
the finer grid each node is kicked by 1 m/s times the share of its cell inside that plus (the
impulse, 0.0125 m^3/s, is the same). Why the springs keep k: a spring of stiffness k across a
spacing a stretched by a strain e pulls with k e a, and 1 / a of them cross each metre of
width, so the sheet's tension is k e on every grid (E h = k, for the shear and bend families
too); the nodes' masses are the density times their cells; the in-plane wave speed
sqrt(k / rho) is then the same, so the stable step goes as a / c, i.e. as a (the fastest node
frequency sqrt(k / (rho a^2)) goes as 1 / a). The bending stiffness D (N m) is the same on
every grid too (cloth._bend's energy is the discretised plate's; its fastest mode goes as
1 / a^2 but stays far below the springs' at these grids, cloth.py's docstring). Without it
(the bend springs are in-plane springs 2 a long, no linear out-of-plane stiffness) the limit
was a membrane with no horizontal tension, whose hit point did not converge: 61 x 61 was 5.4 /
6.2 / 9.2 % from 41 x 41. It prints, per spring stiffness, the hit point's peak, how far the
21 x 21 hit point is from the finer one (the issue's metric: RMS over the 3 s window over the
peak) and cloth_mode's residual against each, then the convergence check (convergence():
CHECK_GRIDS against CONVERGED_M, the grid terms.cloth_target scores against, and each grid
against the next finer one). Each run is cached under bench/physics/.cache/
(cached_hit_point); uncached, 31 x 31 takes about 31 s of CPU, 41 x 41 73 s, 61 x 61 283 s,
81 x 81 734 s (8x per doubling of M).
"""

from __future__ import annotations

import hashlib
import inspect
import itertools
import re
import sys
import time
import types
from pathlib import Path

import numpy as np

from bench.physics import calibrated as C
from bench.physics import cloth
from bench.physics import scenarios as sc
from bench.physics import terms as T

PLUS = ((0, 0), (1, 0), (-1, 0), (0, 1), (0, -1))  # the reference's kicked nodes
CONVERGED_M = 61  # the bench's cloth reference (terms.cloth_target)
# the grids it is checked against (convergence()): 21 x 21 is cloth.py's own; 81 x 81 is the
# finer check (734 s of CPU uncached, on the loaded machine)
CHECK_GRIDS = (21, 31, 41, 81)


def grid_module(m: int) -> types.ModuleType:
    """cloth.py at m x m nodes: its own source, M and DT replaced."""
    src = Path(cloth.__file__).read_text()
    dt = cloth.DT * (cloth.M - 1) / (m - 1)
    for name, value in (("M", m), ("DT", dt)):
        src, n = re.subn(rf"^{name} = .*$", f"{name} = {value!r}", src, count=1, flags=re.M)
        assert n == 1, f"cloth.py no longer sets {name} on a line of its own"
    mod = types.ModuleType(f"cloth{m}")
    exec(compile(src, cloth.__file__, "exec"), mod.__dict__)
    return mod


def kick_weights(mod: types.ModuleType) -> np.ndarray:
    """(M, M): the share of each node's cell inside the reference's plus of kicked cells."""
    g = mod.rest_grid()
    x, y = g[..., 0], g[..., 1] - cloth.SIZE / 2
    a, a21 = mod.A, cloth.A

    def inside(u: np.ndarray, lo: float, hi: float) -> np.ndarray:
        return np.clip(np.minimum(u + a / 2, hi) - np.maximum(u - a / 2, lo), 0, None) / a

    w = np.zeros((mod.M, mod.M))
    for dr, dc in PLUS:
        w += inside(x - dc * a21, -a21 / 2, a21 / 2) * inside(y + dr * a21, -a21 / 2, a21 / 2)
    return w


def hit_point(m: int, k: tuple[float, ...] = cloth.STIFFNESSES) -> np.ndarray:
    """The hit point's offset from the settled sheet (F, B, 3) over the 3 s window, m x m."""
    mod = grid_module(m)
    kk = np.array(k, float)
    x = np.broadcast_to(mod.rest_grid(), (len(kk), m, m, 3)).copy()
    v = np.zeros_like(x)
    inv_m = (1 / mod.MASS)[None, :, :, None]
    free = (~mod.PINNED)[None, :, :, None]

    def advance(steps: int, sigma: float) -> None:
        nonlocal x, v
        for _ in range(steps):
            v += mod.DT * (mod.forces(x, kk) * inv_m - 2 * sigma * v)
            v *= free
            x += mod.DT * v

    # as cloth.simulate: settle 1 s heavily damped, kick at HIT_T, frames of 10 ms
    advance(round(1.0 / mod.DT), 10.0)
    v[:] = 0
    frame = sc.FRAME
    n = round(sc.WINDOW / frame)
    c = m // 2
    out = np.empty((n, len(kk), 3))
    out[0] = x[:, c, c]
    w = kick_weights(mod)[None]
    for fi in range(1, n):
        if abs((fi - 1) * frame - cloth.HIT_T) < frame / 2:
            v[..., 2] += cloth.HIT_DV * w
        advance(round(frame / mod.DT), cloth.SIGMA)
        out[fi] = x[:, c, c]
    return out - out[0]


CACHE = Path(__file__).resolve().parent / ".cache"


def cached_hit_point(m: int, k: tuple[float, ...] = cloth.STIFFNESSES) -> np.ndarray:
    """hit_point(m, k), cached under bench/physics/.cache/ like the other reference runs, keyed
    by cloth.py's source, the functions that build and run the finer grid, and the frames."""
    parts = repr((m, tuple(k), sc.FRAME, sc.WINDOW))
    key = hashlib.sha256((_RUN_SOURCE + parts).encode()).hexdigest()[:16]
    path = CACHE / f"cloth{m}-{key}.npz"
    if path.exists():
        return np.load(path)["hit"]
    hit = hit_point(m, k)
    CACHE.mkdir(exist_ok=True)
    tmp = path.with_suffix(".tmp.npz")
    np.savez_compressed(tmp, hit=hit)
    tmp.replace(path)
    return hit


def hit(m: int, k: tuple[float, ...] = cloth.STIFFNESSES) -> np.ndarray:
    """The hit point (F, B, 3) over the window at m x m: cloth.py's own run at 21 x 21."""
    if m == cloth.M:
        return np.stack([T.cloth_target(x, cloth.M).ref_tip for x in k], 1)
    return cached_hit_point(m, k)


def convergence(k: tuple[float, ...] = cloth.STIFFNESSES) -> dict:
    """How far each of CHECK_GRIDS' hit points is from the CONVERGED_M grid's (the issue's
    metric: RMS over the finer one's peak), per stiffness, each grid's from the next finer
    one's ("successive", keyed by the two grids), and the order p of convergence
    (distance ~ h^p - h_fine^p, h the spacing) that the two coarser grids imply, and from it
    the estimated distance of the converged grid itself from the continuum. Assumes the
    difference shrinks as one power of the spacing (a ringing's phase error need not)."""
    fine = hit(CONVERGED_M, k)

    def apart_from(m: int) -> np.ndarray:
        other = hit(m, k)
        pairs = [(other[:, b], fine[:, b]) for b in range(len(k))]
        if m > CONVERGED_M:  # over the finer one's peak
            pairs = [(f, o) for o, f in pairs]
        return np.array([T.tip_residual(a, b) for a, b in pairs])

    apart = {m: apart_from(m) for m in CHECK_GRIDS}
    grids = sorted({*CHECK_GRIDS, CONVERGED_M})
    successive = {
        (a, b): np.array([T.tip_residual(hit(a, k)[:, i], hit(b, k)[:, i]) for i in range(len(k))])
        for a, b in itertools.pairwise(grids)
    }
    out: dict = {"apart": apart, "successive": successive}
    coarser = [m for m in CHECK_GRIDS if m < CONVERGED_M][-2:]  # the two finest of them
    if len(coarser) == 2:
        (m1, d1), (m2, d2) = ((m, apart[m]) for m in coarser)
        pe = [power_order(x1, x2, (m1, m2, CONVERGED_M)) for x1, x2 in zip(d1, d2, strict=True)]
        out["order"], out["error"] = np.array(pe).T
    return out


def power_order(d1: float, d2: float, grids: tuple[int, int, int]) -> tuple[float, float]:
    """The order p with d1 / d2 = (h1^p - h^p) / (h2^p - h^p) (d1, d2: the distances of the
    grids m1 < m2 from the finest, m; h = 1 / (m - 1) the spacing) and the finest grid's own
    distance from the continuum that it implies, d2 h^p / (h2^p - h^p); nan for both where d1
    / d2 is below the ratio at p = 1/2 (not converging as a power of h: an order under 1/2
    extrapolates to a continuum further off than the grids are apart, as 0.1 gave 147 %)."""
    h1, h2, h = (1 / (m - 1) for m in grids)

    def ratio(p: float) -> float:
        return (h1**p - h**p) / (h2**p - h**p)

    lo, hi = 0.5, 8.0
    if not ratio(lo) < d1 / d2 < ratio(hi):
        return float("nan"), float("nan")
    for _ in range(60):  # the ratio grows with p
        p = (lo + hi) / 2
        lo, hi = (p, hi) if ratio(p) < d1 / d2 else (lo, p)
    return p, d2 * h**p / (h2**p - h**p)


# read once, at import: inspect reads the file again when asked, so a key taken later from an
# edited file would be the new file's lines at the old line numbers
_RUN_SOURCE = Path(cloth.__file__).read_text() + "".join(
    inspect.getsource(f) for f in (grid_module, kick_weights, hit_point)
)


def main() -> None:
    sizes = [int(a) for a in sys.argv[1:]] or [*CHECK_GRIDS[1:], CONVERGED_M]
    p = C.cloth_probe()
    base = {k: T.cloth_target(k, cloth.M) for k in cloth.STIFFNESSES}
    for m in sizes:
        t0 = time.process_time()
        fine = cached_hit_point(m)
        print(f"{m} x {m} nodes ({time.process_time() - t0:.0f} s of CPU; cached after the first):")
        for b, k in enumerate(cloth.STIFFNESSES):
            tg = base[k]
            other = T.Target(tg.scenario, tg.t, fine[:, b], tg.rest, tg.xi, tg.tip, False)
            here = T.score(p, tg, 1.0, params=C.cloth_params(k), amplitude=False).residual
            there = T.score(p, other, 1.0, params=C.cloth_params(k), amplitude=False).residual
            peak = np.linalg.norm(fine[:, b], axis=-1).max()
            apart = T.tip_residual(tg.ref_tip, fine[:, b])
            print(
                f"  k = {k:g} N/m: hit-point peak {np.linalg.norm(tg.ref_tip, axis=-1).max() * 1e3:.2f}"
                f" mm (21 x 21) / {peak * 1e3:.2f} mm; the 21 x 21 hit point is {apart:.1%} of"
                f" the finer one's peak from it; cloth_mode: {here:.1%} from the 21 x 21,"
                f" {there:.1%} from the {m} x {m}"
            )
    conv = convergence()
    print(f"convergence, the hit point's distance from the {CONVERGED_M} x {CONVERGED_M} one's:")
    for m, d in conv["apart"].items():
        print(f"  {m} x {m}: " + " / ".join(f"{x:.1%}" for x in d))
    print("each grid's distance from the next finer one's:")
    for (a, b), d in conv["successive"].items():
        print(f"  {a} -> {b}: " + " / ".join(f"{x:.1%}" for x in d))
    if "order" in conv and np.isnan(conv["order"]).all():
        print("  no order of convergence: the distances do not fall as one power of the spacing")
    elif "order" in conv:
        print(
            "  order of convergence (nan: not a power of the spacing) "
            + " / ".join(f"{x:.2f}" for x in conv["order"])
            + f"; the {CONVERGED_M} x {CONVERGED_M} sheet's own distance from the continuum "
            + " / ".join(f"{x:.1%}" for x in conv["error"])
        )


if __name__ == "__main__":
    main()
