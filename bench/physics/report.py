"""Issue 9's figures: the reference's beam-theory checks, its own figures, and today's terms.

    PYTHONPATH=src python -m bench.physics          (from the repository root)

Reference runs are cached under bench/physics/.cache/ (delete it to rerun them; ~1-2 min of
CPU for all of them). Every residual is computed by bench/physics/terms.py: the effect's IR
evaluated on the blade's 21 rest vertices at 100 frames a second over the 3 s window, the tip's
RMS error over the reference's peak tip offset, free parameters fitted as listed.
"""

from __future__ import annotations

import time

import numpy as np

from bench.physics import blade, calibrated, cloth, resolution
from bench.physics import scenarios as sc
from bench.physics import terms as T


class Clock:
    def __init__(self) -> None:
        self.t0 = time.perf_counter()
        self.c0 = time.process_time()
        self.laps: list[tuple[str, float, float]] = []

    def lap(self, name: str) -> None:
        t, c = time.perf_counter(), time.process_time()
        self.laps.append((name, t - self.t0, c - self.c0))
        self.t0, self.c0 = t, c


def pct(x: float) -> str:
    return f"{100 * x:.1f} %"


def spct(x: float) -> str:
    return f"{100 * x:+.1f} %"


def spct2(x: float) -> str:
    return f"{100 * x:+.2f} %"


def resonance_check(hz: float) -> tuple[float, float]:
    """Gain and lag at hz by time integration: a small gusting load (linear range), the tip's
    harmonic over the last 3 s, over the static tip deflection of the gust's amplitude."""
    q0 = sc.WIND_Q / 100
    run = sc.wind_run(s=(1.0,), hz=hz, q0=q0)
    i = sc.window_frames(run, sc.WIND.window)
    a = sc.harmonic(run.t[i], run.tip()[i, 0, 0], hz)
    uniform = np.zeros((1, blade.N, 3))
    uniform[0, :, 0] = sc.GUST * q0 * blade.SHARE
    static = blade.static(np.array([1.0]), lambda z: uniform)[0, -1, 0]
    return abs(a) / static, float(-(np.angle(a) - np.angle(-1j)))


def main() -> None:
    clock = Clock()
    print("== beam theory and the elastica (s = 1, N = 20, midpoint-rule joints)")
    for name, (sim, theory) in blade.beam_checks().items():
        print(
            f"  {name:30s} sim {sim:.6g}  theory {theory:.6g}  error {100 * (sim / theory - 1):+.2f} %"
        )
    from bench.physics import elastica

    for name, (sim, exact) in elastica.elastica_checks().items():
        print(
            f"  {name:42s} sim {sim:.6f}  exact {exact:.6f}  error {100 * (sim / exact - 1):+.3f} %"
        )
    clock.lap("beam checks")

    runs = {name: sc.reference(name) for name in sc.SCENARIOS}
    crun = cloth.reference()
    clock.lap("reference runs (cached after the first)")

    print("\n== the reference's own figures")
    hz, h = sc.linear_response()
    ip = int(np.abs(h).argmax())
    print(
        f"  wind, linearised: resonance at {hz[ip]:.3f} Hz, gain {abs(h[ip]):.2f}x, "
        f"lag {-np.angle(h[ip]):.2f} rad (gain over the static tip deflection)"
    )
    sweep = [
        (f, np.interp(f, hz, np.abs(h)), np.interp(f, hz, -np.angle(h)))
        for f in (0.5, 1.0, 2.0, 3.0)
    ]
    print("  sweep: " + ", ".join(f"{f:g} Hz {g:.2f}x / {lg:.2f} rad" for f, g, lg in sweep))
    gain, lag = resonance_check(float(hz[ip]))
    print(f"  wind, time-domain at {hz[ip]:.3f} Hz: gain {gain:.2f}x, lag {lag:.2f} rad")
    w = runs["wind"]
    iw = sc.window_frames(w, sc.WIND.window)
    for b, s in enumerate(w.s):
        tip = w.tip()[iw, b]
        a = sc.harmonic(w.t[iw], tip[:, 0], sc.GUST_HZ)
        lc = T.length_change(w.vertices()[iw, b])
        print(
            f"  wind s = {s:<4g}: peak tip {np.linalg.norm(tip, axis=-1).max():.3f} m, mean x "
            f"{tip[:, 0].mean():.3f} m, gust lag {-(np.angle(a) - np.angle(-1j)):.2f} rad, "
            f"length change {spct2(lc)}"
        )
    fig = sc.touch_figures(runs["touch"])
    tr = runs["touch"]
    for b, s in enumerate(tr.s):
        print(
            f"  touch s = {s:<4g}: peak tip {fig['peak'][b]:.3f} m, overshoot after leaving "
            f"{pct(fig['overshoot'][b])}, settles {fig['settle'][b]:.2f} s after the last contact "
            f"(t = {fig['release'][b]:.2f} s), length change {spct2(T.length_change(tr.vertices()[:, b]))}"
        )
    print(f"  touch: peak ~ s^{sc.power_law(tr.s, fig['peak']):.2f}")
    sr = runs["shot"]
    peaks = np.linalg.norm(sr.tip(), axis=-1).max(0)
    for b, s in enumerate(sr.s):
        print(
            f"  shot s = {s:<4g}: peak tip {peaks[b]:.4f} m, "
            f"length change {spct2(T.length_change(sr.vertices()[:, b]))}"
        )
    print(f"  shot: peak ~ s^{sc.power_law(sr.s, peaks):.2f} (one mode, no damping: s^-0.5)")
    fq = cloth.pendulum_frequency(crun)
    und, damped = cloth.chain_frequency()
    print(
        "  cloth: whole-sheet swing "
        + ", ".join(f"{f:.3f} Hz at k = {k:g} N/m" for f, k in zip(fq, crun.k, strict=True))
        + f"; hanging chain {und:.3f} Hz undamped, {damped:.3f} Hz damped"
    )
    clock.lap("reference figures")

    print("\n== today's terms (residual: tip RMS error / reference peak tip offset, 3 s window)")
    thesis = {
        "wind": T.load(T.ROOT / "spec/thesis/wind.sway"),
        "touch": T.load(T.ROOT / "spec/thesis/touch.sway"),
        "shot": T.load(T.ROOT / "spec/thesis/shot.sway"),
    }
    ours = {
        "wind": T.probe("wind_natural(wind, stiffness, time, phase) * bend_stiffness"),
        "touch": T.probe(
            "touch_smooth(player_position, player_movement, touch_radius, stiffness, 1)"
            " * bend_stiffness"
        ),
        "shot": T.probe(
            "shot_spring(shot_position, shot_vector, shot_radius, stiffness, time, shot_damping)"
            " * bend_stiffness"
        ),
    }
    fits = {
        "wind": ({}, {}),
        "touch": ({"touch_radius": (0.05, 3.0)}, {"touch_radius": (0.05, 3.0)}),
        # shot_spring's radius stays at 1 m (the whole blade, as for grass): fitted, it shrinks to
        # the hit point and bends the blade at a kink (+70 % length) for a slightly better tip
        "shot": ({"shot_hold": (0.02, 3.0)}, {"shot_damping": (0.1, 30.0)}),
    }
    rows: list[tuple[str, str, str]] = []
    cells = {}
    for which, probes in (("thesis", thesis), ("ours", ours)):
        fw = fits["wind"][which == "ours"]
        sw = {s: T.score(probes["wind"], "wind", s, fw) for s in (1.0, 0.1, 8.0, 0.2)}
        g, lg = T.wind_gain(probes["wind"], 1.0, float(hz[ip]))
        ft = fits["touch"][which == "ours"]
        st = T.score(probes["touch"], "touch", 1.0, ft)
        tt = term_touch_figures(probes["touch"], st)
        fs = fits["shot"][which == "ours"]
        ss = {
            s: T.score(probes["shot"], "shot", s, fs, params={"shot_radius": 1.0})
            for s in sc.SHOT.s
        }
        shot_exp = term_peak_exponent(probes["shot"], "shot", ss[1.0])
        cells[which] = {
            "wind": " / ".join(pct(sw[s].residual) for s in (1.0, 0.1, 8.0)),
            "length": " / ".join(spct(sw[s].length_change) for s in (1.0, 0.2)),
            "gain": f"{g:.2f}x, lag {lg:.2f} rad",
            "touch": f"{pct(st.residual)} ({fmt_params(st.params)})",
            "after": f"overshoot {pct(tt['overshoot'])}, settles in {tt['settle']:.2f} s",
            "tpeak": f"s^{term_peak_exponent(probes['touch'], 'touch', st):.2f}",
            "shot": f"{pct(min(x.residual for x in ss.values()))}-{pct(max(x.residual for x in ss.values()))}",
            "speak": f"s^{shot_exp:.2f}",
            "lengths": f"wind s=1 {spct(sw[1.0].length_change)} / touch {spct(st.length_change)} / shot s=1 {spct(ss[1.0].length_change)}",
        }
        cells[which]["shot_detail"] = ", ".join(
            f"s={s:g}: {pct(x.residual)}" for s, x in ss.items()
        )
    ref_gain = f"{abs(h[ip]):.2f}x, lag {-np.angle(h[ip]):.2f} rad"
    i1 = list(tr.s).index(1.0)
    labels = [
        ("wind residual at s = 1 / 0.1 / 8", "wind"),
        ("wind: max blade length change at s = 1 / 0.2", "length"),
        (f"wind: gain at resonance (reference {ref_gain})", "gain"),
        ("touch residual, s = 1 (fitted params)", "touch"),
        (
            f"touch: after the player leaves (reference: {pct(fig['overshoot'][i1])} overshoot, "
            f"{fig['settle'][i1]:.2f} s to settle)",
            "after",
        ),
        (f"touch: peak vs stiffness (reference s^{sc.power_law(tr.s, fig['peak']):.2f})", "tpeak"),
        ("shot residual across s in [0.25, 8] (fitted per s)", "shot"),
        (f"shot: peak vs stiffness (reference s^{sc.power_law(sr.s, peaks):.2f})", "speak"),
        ("max blade length change", "lengths"),
    ]
    print("| scenario | thesis term | our current term |")
    print("|---|---|---|")
    for label, key in labels:
        rows.append((label, cells["thesis"][key], cells["ours"][key]))
        print(f"| {label} | {cells['thesis'][key]} | {cells['ours'][key]} |")
    fz = term_frequency(ours["shot"])
    print(
        f"| cloth: whole sheet swings as a gravity pendulum ({fq[1]:.2f} Hz, independent of "
        f"spring stiffness) | - | `shot_spring` frequency {fz:.2f} sqrt(s) Hz |"
    )
    # the cloth hit, scored at the hit point; the term's stiffness is free too (the sheet's
    # springs do not map onto it), fitted at k = 1000 N/m and kept for the other sheets
    cloth_thesis = T.load(T.ROOT / "spec/thesis/shot.sway")
    cloth_ours = T.probe(
        "shot_spring(shot_position, shot_vector, shot_radius, stiffness, time, shot_damping)"
        " * loose",
        layout="thesis",
    )
    cfit = {
        "thesis": {"shot_hold": (0.02, 3.0), "shot_radius": (0.1, 3.0)},
        "ours": {"stiffness": (0.02, 10.0), "shot_damping": (0.1, 30.0), "shot_radius": (0.1, 3.0)},
    }
    ccell = {}
    for which, p in (("thesis", cloth_thesis), ("ours", cloth_ours)):
        fitted = T.score(p, T.cloth_target(1000.0), 1.0, cfit[which])
        keep = {k: v for k, v in fitted.params.items() if k not in ("amplitude", "stiffness")}
        s_term = fitted.params.get("stiffness", 1.0)
        others = [T.score(p, T.cloth_target(k), s_term, params=keep) for k in (250.0, 4000.0)]
        # the same params against cloth.py's own 21 x 21 run (not converged), for reference
        coarse = [
            T.score(p, T.cloth_target(k, cloth.M), s_term, params=keep).residual
            for k in (250.0, 1000.0, 4000.0)
        ]
        ccell[which] = (
            f"{pct(fitted.residual)} ({fmt_params(fitted.params)}); same params at k = 250 / "
            f"4000 N/m: {pct(others[0].residual)} / {pct(others[1].residual)}; against the"
            f" 21 x 21 grid at 250 / 1000 / 4000: {' / '.join(pct(x) for x in coarse)}"
        )
    m = resolution.CONVERGED_M
    print(
        f"| cloth hit residual, k = 1000 N/m (fitted; the {m} x {m} sheet) | {ccell['thesis']}"
        f" | {ccell['ours']} |"
    )
    print(f"  shot per s, thesis: {cells['thesis']['shot_detail']}")
    print(f"  shot per s, ours:   {cells['ours']['shot_detail']}")
    clock.lap("terms")

    calibrated.report(float(hz[ip]), f"{ref_gain} at {hz[ip]:.3f} Hz")
    clock.lap("calibrated terms")

    print("\n== timings (wall / CPU)")
    for name, wall, cpu in clock.laps:
        print(f"  {name:40s} {wall:6.1f} s / {cpu:6.1f} s")


def fmt_params(p: dict[str, float]) -> str:
    return ", ".join(f"{k} {v:.3g}" for k, v in p.items())


def term_touch_figures(p: T.Probe, st: T.Score) -> dict[str, float]:
    """A term's overshoot (largest swing opposite its peak push, over the peak) and settle time
    (from its last moment at 50 % of its peak until it stays within 5 % of it)."""
    tip = st.tip
    mag = np.linalg.norm(tip, axis=-1)
    k = int(mag.argmax())
    push = tip[k] / mag[k]
    after = np.nonzero(mag >= 0.5 * mag[k])[0][-1]
    back = -(tip[after:] @ push)
    outside = np.nonzero(mag[after:] > 0.05 * mag[k])[0]
    return {
        "overshoot": max(float(back.max() / mag[k]), 0.0) + 0.0,  # + 0.0: no "-0.0 %"
        "settle": float((outside[-1] + 1) * sc.FRAME if len(outside) else 0.0),
    }


def term_peak_exponent(p: T.Probe, scenario: str, fitted: T.Score) -> float:
    """How a term's peak tip offset scales with stiffness, its fitted (s = 1) params fixed."""
    params = {k: v for k, v in fitted.params.items() if k != "amplitude"}
    knobs = {k: params[k] for k in ("shot_hold",) if k in params}
    t = np.arange(0, sc.WINDOW, sc.FRAME)
    inputs = sc.frame_inputs(scenario, t, knobs)
    vertex = T.vertex_values(p.channels)
    peaks = [
        np.linalg.norm(
            T.displacement(p, inputs, {**params, "stiffness": s}, vertex)[:, -1], axis=-1
        ).max()
        for s in sc.STIFFNESSES
    ]
    return sc.power_law(np.array(sc.STIFFNESSES), np.array(peaks))


def term_frequency(p: T.Probe) -> float:
    """A shot term's ringing frequency at s = 1 and s = 4, as f(s = 1) when it goes as sqrt(s)."""
    t = np.arange(0, 6, 0.002)
    inputs = sc.frame_inputs("shot", t)
    vertex = T.vertex_values(p.channels)
    f = []
    for s in (1.0, 4.0):
        tip = T.displacement(p, inputs, {"stiffness": s, "shot_damping": 0.01}, vertex)[:, -1, 0]
        f.append(blade.zero_crossing_frequency(t[t > sc.SHOT_T + 0.01], tip[t > sc.SHOT_T + 0.01]))
    assert abs(f[1] / f[0] - 2) < 0.01  # sqrt(4)
    return f[0]


if __name__ == "__main__":
    main()
