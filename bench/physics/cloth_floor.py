"""How close can a term come to the reference cloth's hit point? The evidence behind issue 9's
one open figure (cloth hit <= 8 %).

    PYTHONPATH=src python -m bench.physics.cloth_floor     # under a minute, from the cached runs

For each spring stiffness k, against the scored 61 x 61 sheet (terms.cloth_target), the
issue's metric throughout (RMS over the 3 s window of the 3D error, over the reference's peak):
1. cloth_mode's error per frequency band (the window's discrete Fourier series, so the bands'
   squares add up to the residual's), beside the reference's own content in each band: which
   part of the motion the term misses. Only a diagnostic: the hit's sharp rise, the frames
   before it and the window's ends leak into every band (the error's bands are not zero
   before the hit), so no band is a bound on what a term can reach.
2. cloth_mode plus n damped sinusoids A exp(-s dt) sin(2 pi f dt + phase) (dt from the hit)
   fitted to each run on its own: 4 free numbers per sinusoid and per k, where the term gets
   none per run. What a term that modelled n more ringing components exactly would reach.
3. The same with the term's ring dropped and its dent freed per run too (its wave-speed
   constant and its amplitude): the swing, the dent and n free sinusoids, 2 + 4 n numbers per
   run.
Each is fitted by variable projection: the frequencies, decays (and the wave-speed constant)
by Nelder-Mead from the best of a grid of starts, every amplitude and phase by one linear least
squares at each step, so a fit is as good as its starts (a better optimiser would only lower
these figures, not raise them).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np

from bench.physics import calibrated as C
from bench.physics import cloth
from bench.physics import terms as T

BANDS = (0.0, 1.0, 2.0, 3.0, 4.0, 6.0, np.inf)  # Hz
# the starts of each sinusoid's (f Hz, decay 1/s), and the box the fit stays in
START_F = np.arange(0.5, 5.01, 0.25)
START_S = (0.0, 0.5, 1.0, 2.0, 3.0)
BOX_F, BOX_S = (0.2, 8.0), (0.0, 6.0)
START_WAVE = np.geomspace(0.01, 3.0, 8)  # cloth_mode's c_wave (0.163 fitted)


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


@dataclass
class Fit:
    residual: float  # the metric
    x: np.ndarray  # the nonlinear parameters: [c_wave,] then (f, s) per sinusoid
    coef: np.ndarray  # the linear ones: [the dent's amplitude,] then (sin, cos) per sinusoid

    def ringings(self, n: int) -> list[tuple[float, float, float, float]]:
        """(f Hz, decay 1/s, amplitude m, phase rad) of each sinusoid."""
        fs, ab = self.x[len(self.x) - 2 * n :], self.coef[len(self.coef) - 2 * n :]
        return [
            (
                float(fs[2 * i]),
                float(fs[2 * i + 1]),
                float(np.hypot(*ab[2 * i : 2 * i + 2])),
                float(np.arctan2(ab[2 * i + 1], ab[2 * i])),
            )
            for i in range(n)
        ]


def project(
    t: np.ndarray,
    ref: np.ndarray,
    base: np.ndarray,
    columns,
    starts: list[np.ndarray],
    lo: np.ndarray,
    hi: np.ndarray,
) -> Fit:
    """Variable projection: base (F,) along z plus the columns(x) (F, m) times their least
    squares amplitudes, closest to ref (F, 3) for x (Nelder-Mead inside [lo, hi] from the best
    of `starts`); ref's x and y stay in the error."""
    peak = float(np.linalg.norm(ref, axis=-1).max())
    gap = ref[:, 2] - base
    rest = float(np.sum(ref[:, :2] ** 2))

    def solve(x: np.ndarray) -> tuple[float, np.ndarray]:
        a = columns(np.clip(x, lo, hi))
        coef, *_ = np.linalg.lstsq(a, gap, rcond=None)
        return float(np.sum((gap - a @ coef) ** 2) + rest) / (peak * peak * len(t)), coef

    best = min(starts, key=lambda x: solve(x)[0])
    # relative to the best start's cost: nelder_mead's tolerance (1e-6) is absolute
    scale = solve(best)[0] or 1.0
    for _ in range(3):  # restarts: a collapsed simplex gets out
        best = np.clip(T.nelder_mead(lambda x: solve(x)[0] / scale, best, lo, hi, 400), lo, hi)
    cost, coef = solve(best)
    return Fit(float(np.sqrt(cost)), best, coef)


def sinusoid_columns(t: np.ndarray, start: float, fs: np.ndarray) -> np.ndarray:
    return np.concatenate([ringing(t, start, *fs[i : i + 2]) for i in range(0, len(fs), 2)], 1)


def sinusoid_starts(n: int, first: np.ndarray | None = None) -> list[np.ndarray]:
    """The grid of (f, s) starts for the last of n sinusoids, the others at `first`."""
    head = np.zeros(0) if first is None else first
    return [np.concatenate([head, [f, s]]) for f in START_F for s in START_S]


def with_ringings(t: np.ndarray, start: float, term: np.ndarray, ref: np.ndarray, n: int) -> Fit:
    """cloth_mode's hit point `term` (F, 3) plus n damped sinusoids along z fitted to this run
    `ref` (F, 3) (figure 2); each sinusoid is started on the grid, the others where the fit
    with one fewer put them."""
    lo = np.tile([BOX_F[0], BOX_S[0]], n)
    hi = np.tile([BOX_F[1], BOX_S[1]], n)
    fit = None
    for m in range(1, n + 1):
        starts = sinusoid_starts(m, None if fit is None else fit.x)
        fit = project(
            t,
            ref,
            term[:, 2],
            lambda x: sinusoid_columns(t, start, x),
            starts,
            lo[: 2 * m],
            hi[: 2 * m],
        )
    return fit


def with_free_dent(
    t: np.ndarray, start: float, swing: np.ndarray, dent, ref: np.ndarray, n: int
) -> Fit:
    """The swing (F,) plus the dent's first part dent(c_wave) (F,) times a free amplitude plus
    n damped sinusoids, fitted to this run (figure 3); x[0] is log c_wave."""
    lo = np.concatenate([[np.log(START_WAVE[0] / 10)], np.tile([BOX_F[0], BOX_S[0]], n)])
    hi = np.concatenate([[np.log(START_WAVE[-1] * 10)], np.tile([BOX_F[1], BOX_S[1]], n)])

    def columns(x: np.ndarray) -> np.ndarray:
        return np.concatenate(
            [dent(float(np.exp(x[0])))[:, None], sinusoid_columns(t, start, x[1:])], 1
        )

    fit = None
    for m in range(1, n + 1):
        if fit is None:
            starts = [
                np.concatenate([[np.log(w)], s]) for w in START_WAVE for s in sinusoid_starts(1)
            ]
        else:
            starts = sinusoid_starts(m, fit.x)
        fit = project(t, ref, swing, columns, starts, lo[: 1 + 2 * m], hi[: 1 + 2 * m])
    fit.x = np.concatenate([[np.exp(fit.x[0])], fit.x[1:]])
    return fit


def term_parts(k: float, tg: T.Target):
    """cloth_mode's hit point along z split for figure 3: the swing (F,), and its dent's first
    part as a function of the wave-speed constant c_wave (F,), both from the term itself
    (cloth_fit's copy with its constants as params: the ring off, c_amp = 0; the dent
    off, c_wave so large that the dent's wave has left the hit point by the first frame)."""
    from bench.physics import cloth_fit

    p = cloth_fit.fit_probe()
    today = cloth_fit.term()[1]

    def hit(c_wave: float) -> np.ndarray:
        params = {**C.cloth_params(k), **today, "c_wave": c_wave, "c_amp": 0.0}
        return T.score(p, tg, 1.0, params=params, amplitude=False).tip[:, 2]

    swing = hit(1e12)

    @cache
    def dent(c_wave: float) -> np.ndarray:
        return hit(c_wave) - swing

    return swing, dent


def figures() -> dict:
    """The figures above per stiffness, as arrays (and lists of Fits) over cloth.STIFFNESSES."""
    p = C.cloth_probe()
    out: dict = {"k": np.array(cloth.STIFFNESSES), "bands": BANDS}
    rows: dict[str, list] = {"band_err": [], "band_ref": [], "residual": []}
    rows.update({f"{kind}{n}": [] for kind in ("ring", "free") for n in (1, 2)})
    for k in cloth.STIFFNESSES:
        tg = T.cloth_target(k)
        sc = T.score(p, tg, 1.0, params=C.cloth_params(k), amplitude=False)
        ref, term = tg.ref_tip, sc.tip
        dt = float(tg.t[1] - tg.t[0])
        peak = float(np.linalg.norm(ref, axis=-1).max())
        err = term - ref
        rows["residual"].append(sc.residual)
        pairs = list(zip(BANDS, BANDS[1:], strict=False))
        rows["band_err"].append([share(band(err, dt, a, b), peak) for a, b in pairs])
        rows["band_ref"].append([share(band(ref, dt, a, b), peak) for a, b in pairs])
        swing, dent = term_parts(k, tg)
        for n in (1, 2):
            rows[f"ring{n}"].append(with_ringings(tg.t, cloth.HIT_T, term, ref, n))
            rows[f"free{n}"].append(with_free_dent(tg.t, cloth.HIT_T, swing, dent, ref, n))
    out.update(
        {
            name: np.array(v) if "band" in name or name == "residual" else v
            for name, v in rows.items()
        }
    )
    return out


def main() -> None:
    fg = figures()
    ks = " / ".join(f"{k:g}" for k in fg["k"])

    def row(values) -> str:
        return " / ".join(f"{100 * x:.1f}" for x in values) + " %"

    print(f"the cloth hit against the 61 x 61 sheet, k = {ks} N/m (issue 9 asks <= 8 %):")
    print(f"  cloth_mode: {row(fg['residual'])}")
    print("  cloth_mode's error per band (the reference's content in the band):")
    for i, (a, b) in enumerate(zip(fg["bands"], fg["bands"][1:], strict=False)):
        name = f"{a:g}-{b:g} Hz" if np.isfinite(b) else f"above {a:g} Hz"
        print(f"    {name}: {row(fg['band_err'][:, i])} ({row(fg['band_ref'][:, i])})")
    labels = {
        "ring": "cloth_mode plus {n} damped sinusoid(s), fitted to each run",
        "free": "the swing, the dent's first part (c_wave and amplitude) and {n} damped"
        " sinusoid(s), fitted to each run",
    }
    for kind, label in labels.items():
        for n in (1, 2):
            fits = fg[f"{kind}{n}"]
            print(f"  {label.format(n=n)}: {row(f.residual for f in fits)}")
            for k, f in zip(fg["k"], fits, strict=True):
                each = "; ".join(
                    f"{fr:.2f} Hz, decay {s:.2f} / s, {1e3 * a:.2f} mm, phase {ph:+.2f}"
                    for fr, s, a, ph in f.ringings(n)
                )
                dent = f", c_wave {f.x[0]:.3g}, dent x {f.coef[0]:.2f}" if kind == "free" else ""
                print(f"    k = {k:g}: {each}{dent}")


if __name__ == "__main__":
    main()
