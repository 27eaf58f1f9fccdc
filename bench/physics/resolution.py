"""Is the 21 x 21 reference cloth resolved at its hit point? The same sheet on a finer grid.

    PYTHONPATH=src python -m bench.physics.resolution [M ...]    # default: 41

runs `cloth.py`'s own code (its source, with only the grid size M and the step DT changed:
DT halves with the spacing, the lattice's fastest wave) and kicks the same area as the
reference: the reference's five kicked nodes stand for five cells of 0.05 m (a plus), so on
the finer grid each node is kicked by 1 m/s times the share of its cell inside that plus (the
impulse, 0.0125 m^3/s, is the same). It prints, per spring stiffness, the hit point's peak, how
far the 21 x 21 hit point is from the finer one (the issue's metric: RMS over the 3 s window
over the peak) and cloth_mode's residual against each. About 90 s of CPU for M = 41 (8x that
per doubling), not cached.
"""

from __future__ import annotations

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


def main() -> None:
    sizes = [int(a) for a in sys.argv[1:]] or [41]
    p = C.cloth_probe()
    base = {k: T.cloth_target(k) for k in cloth.STIFFNESSES}
    for m in sizes:
        t0 = time.process_time()
        fine = hit_point(m)
        print(f"{m} x {m} nodes ({time.process_time() - t0:.0f} s of CPU):")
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


if __name__ == "__main__":
    main()
