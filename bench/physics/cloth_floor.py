"""How close can a term come to the reference cloth's hit point? The evidence behind issue 9's
one open figure (cloth hit <= 8 %).

    PYTHONPATH=src python -m bench.physics.cloth_floor     # seconds, from the cached runs

For each spring stiffness k, against the scored 61 x 61 sheet (terms.cloth_target), the
issue's metric throughout (RMS over the 3 s window of the 3D error, over the reference's peak):
1. the reference's own content above 3 / 4 / 6 Hz (the window's discrete Fourier series). A
   response with nothing above f Hz is at least that far off: the two parts are orthogonal.
2. cloth_mode's error per frequency band: which part of the motion it misses.
3. cloth_mode plus n damped sinusoids A exp(-s dt) sin(2 pi f dt + phase) (dt from the hit),
   fitted to each run on its own: 4 free numbers per sinusoid and per k, where the term gets
   none per run. This is what a term that modelled n more ringing components exactly would
   reach: a bound for any cheaper model of them. f and s are searched on a grid (0.3-6 Hz in
   0.05 Hz, 0-4 / s in 0.1) and refined by Nelder-Mead, the amplitude and phase solved by
   least squares at each (f, s); with n = 2 the two are fitted in turn until neither moves.
"""

from __future__ import annotations

import numpy as np

from bench.physics import calibrated as C
from bench.physics import cloth
from bench.physics import terms as T

BANDS = (0.0, 1.0, 2.0, 3.0, 4.0, 6.0, np.inf)  # Hz
CUTS = (3.0, 4.0, 6.0)  # Hz
GRID_F = np.arange(0.3, 6.0001, 0.05)  # Hz
GRID_S = np.arange(0.0, 4.0001, 0.1)  # 1 / s


def band(x: np.ndarray, dt: float, lo: float, hi: float) -> np.ndarray:
    """x (F, ...) with only its Fourier components in [lo, hi) Hz kept (the window's own
    discrete Fourier series: the bands split x into orthogonal parts)."""
    f = np.fft.rfftfreq(len(x), dt)
    spec = np.fft.rfft(x, axis=0)
    spec[(f < lo) | (f >= hi)] = 0
    return np.fft.irfft(spec, len(x), axis=0)


def share(x: np.ndarray, peak: float) -> float:
    """RMS over the frames of |x| (F, 3), over peak: the issue's metric for an error x."""
    return float(np.sqrt(np.mean(np.sum(x * x, axis=-1))) / peak)


def ringing(t: np.ndarray, start: float, f: float, s: float) -> np.ndarray:
    """(F, 2): exp(-s dt) sin and cos of 2 pi f dt after `start`, zero before."""
    dt = np.clip(t - start, 0, None)
    env = np.exp(-s * dt) * (t > start)
    return np.stack([env * np.sin(2 * np.pi * f * dt), env * np.cos(2 * np.pi * f * dt)], 1)


def fit_ringing(t: np.ndarray, start: float, y: np.ndarray) -> tuple[np.ndarray, tuple]:
    """The damped sinusoid after `start` closest to y (F,) in least squares: its values and
    (f Hz, s 1/s, amplitude, phase)."""

    scale = float(np.sum(y * y)) or 1.0  # relative: nelder_mead's tolerance is absolute

    def solve(f: float, s: float) -> tuple[float, np.ndarray, np.ndarray]:
        basis = ringing(t, start, f, s)
        coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
        fit = basis @ coef
        return float(np.sum((y - fit) ** 2)) / scale, fit, coef

    costs = np.array([[solve(f, s)[0] for s in GRID_S] for f in GRID_F])
    i, j = np.unravel_index(int(np.argmin(costs)), costs.shape)
    lo, hi = np.array([GRID_F[0], GRID_S[0]]), np.array([GRID_F[-1], GRID_S[-1]])
    x = T.nelder_mead(
        lambda z: solve(*np.clip(z, lo, hi))[0], np.array([GRID_F[i], GRID_S[j]]), lo, hi, 200
    )
    f, s = np.clip(x, lo, hi)
    _, fit, (a_sin, a_cos) = solve(f, s)
    return fit, (float(f), float(s), float(np.hypot(a_sin, a_cos)), float(np.arctan2(a_cos, a_sin)))


def with_ringings(
    t: np.ndarray, start: float, term: np.ndarray, ref: np.ndarray, n: int, rounds: int = 8
) -> tuple[float, list[tuple]]:
    """cloth_mode's hit point `term` (F, 3) plus n damped sinusoids along z fitted to this run
    `ref` (F, 3): the residual, and each sinusoid's (f, s, amplitude, phase)."""
    peak = float(np.linalg.norm(ref, axis=-1).max())
    gap = ref[:, 2] - term[:, 2]
    fits = [np.zeros_like(gap) for _ in range(n)]
    found: list[tuple] = [()] * n
    for _ in range(rounds if n > 1 else 1):
        before = [f.copy() for f in fits]
        for i in range(n):
            others = sum((fits[j] for j in range(n) if j != i), np.zeros_like(gap))
            fits[i], found[i] = fit_ringing(t, start, gap - others)
        if all(np.allclose(a, b, atol=1e-9) for a, b in zip(before, fits, strict=True)):
            break
    z = term.copy()
    z[:, 2] += sum(fits, np.zeros_like(gap))
    return share(z - ref, peak), found


def figures() -> dict:
    """The three figures above per stiffness, as arrays over cloth.STIFFNESSES."""
    p = C.cloth_probe()
    out: dict = {"k": np.array(cloth.STIFFNESSES), "cuts": CUTS, "bands": BANDS}
    rows: dict[str, list] = {"above": [], "band_err": [], "band_ref": [], "residual": []}
    rows.update({"ring1": [], "ring2": [], "found1": [], "found2": []})
    for k in cloth.STIFFNESSES:
        tg = T.cloth_target(k)
        sc = T.score(p, tg, 1.0, params=C.cloth_params(k), amplitude=False)
        ref, term = tg.ref_tip, sc.tip
        dt = float(tg.t[1] - tg.t[0])
        peak = float(np.linalg.norm(ref, axis=-1).max())
        err = term - ref
        rows["residual"].append(sc.residual)
        rows["above"].append([share(band(ref, dt, c, np.inf), peak) for c in CUTS])
        pairs = list(zip(BANDS, BANDS[1:], strict=False))
        rows["band_err"].append([share(band(err, dt, a, b), peak) for a, b in pairs])
        rows["band_ref"].append([share(band(ref, dt, a, b), peak) for a, b in pairs])
        for n in (1, 2):
            r, found = with_ringings(tg.t, cloth.HIT_T, term, ref, n)
            rows[f"ring{n}"].append(r)
            rows[f"found{n}"].append(found)
    out.update({name: np.array(v) if "found" not in name else v for name, v in rows.items()})
    return out


def main() -> None:
    fg = figures()
    ks = " / ".join(f"{k:g}" for k in fg["k"])

    def row(values: np.ndarray) -> str:
        return " / ".join(f"{100 * x:.1f}" for x in values) + " %"

    print(f"the cloth hit against the 61 x 61 sheet, k = {ks} N/m (issue 9 asks <= 8 %):")
    print(f"  cloth_mode: {row(fg['residual'])}")
    for i, c in enumerate(fg["cuts"]):
        print(f"  the reference's own content above {c:g} Hz: {row(fg['above'][:, i])}")
    print("  cloth_mode's error per band (the reference's content in the band):")
    for i, (a, b) in enumerate(zip(fg["bands"], fg["bands"][1:], strict=False)):
        name = f"{a:g}-{b:g} Hz" if np.isfinite(b) else f"above {a:g} Hz"
        print(f"    {name}: {row(fg['band_err'][:, i])} ({row(fg['band_ref'][:, i])})")
    for n in (1, 2):
        print(f"  cloth_mode plus {n} damped sinusoid(s) fitted to each run: {row(fg[f'ring{n}'])}")
        for k, found in zip(fg["k"], fg[f"found{n}"], strict=True):
            each = "; ".join(
                f"{f:.2f} Hz, decay {s:.2f} / s, {1e3 * a:.2f} mm" for f, s, a, _ in found
            )
            print(f"    k = {k:g}: {each}")


if __name__ == "__main__":
    main()
