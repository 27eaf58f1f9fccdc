"""The calibrated standard terms (issue 9) on the reference blade: `bend_blade` fed the existing
terms' tip offsets (the blade's length change before and after), and `wind_mode` (the first
bending mode) through `bend_blade`: residuals, length change, gain and lag at resonance, cost;
`touch_spring`, `shot_mode` and `shot_ray` through `bend_blade`, and `cloth_mode` on the
reference cloth: residuals with the reference's own inputs (nothing fitted), and the figures
each term is built to match (peak against stiffness, overshoot and settling, decay, frequency).

    PYTHONPATH=src python -m bench.physics          (prints these rows at the end)
    PYTHONPATH=src python -m bench.physics.calibrated   (these rows alone)

Scoring: the bent blade is not rescaled afterwards (amplitude=False: a factor on a bent blade's
whole displacement would change its length); a strength that goes in before the bend is fitted
instead where the term has no physical scale (`tip_gain`, the knob wind_scale).
"""

from __future__ import annotations

import numpy as np

from bench.physics import blade, cloth
from bench.physics import scenarios as sc
from bench.physics import terms as T
from swaygen.ir.nodes import walk

LEN = 0.5  # the reference blade's length (m)
PARAMS = (
    f"  param blade_length: float = {LEN}\n"
    "  param gust: float = 0.5\n"
    "  param gust_speed: float = 5\n"
    "  param tip_gain: float = 1 in [0, 1000]\n"
    "  param hang: float = 1\n"
    "  param width: float = 1\n"
    "  param hit_size: float = 0.045\n"
    "  param stretch: float = 5000\n"
)
WIND_STRENGTH = 0.05  # wind_mode's strength: the reference's static tip offset at s = 1 (m)

# the existing terms' tip offsets, and the fitted params of each (besides tip_gain)
EXISTING = {
    "wind": [
        ("thesis `wind`", "wind(wind, stiffness, time)", {}),
        ("`wind_natural`", "wind_natural(wind, stiffness, time, phase)", {}),
    ],
    "touch": [
        (
            "thesis `touch`",
            "touch(player_position, player_movement, touch_radius, stiffness, 1)",
            {"touch_radius": (0.05, 3.0)},
        ),
        (
            "`touch_smooth`",
            "touch_smooth(player_position, player_movement, touch_radius, stiffness, 1)",
            {"touch_radius": (0.05, 3.0)},
        ),
    ],
    "shot": [
        (
            "`shot_spring`",
            "shot_spring(shot_position, shot_vector, shot_radius, stiffness, time, shot_damping)",
            {"shot_damping": (0.1, 30.0)},
        ),
    ],
}


def bent(tip: str) -> T.Probe:
    return T.probe(f"bend_blade(tip_gain * {tip}, bend_stiffness, blade_length)", params=PARAMS)


def plain(tip: str) -> T.Probe:
    return T.probe(f"{tip} * bend_stiffness", params=PARAMS)


def ir_ops(p: T.Probe) -> int:
    """Operations of the specialised displacement (IR nodes, each shared node once)."""
    return sum(1 for _ in walk(p.node))


def bend_rows() -> list[tuple[str, str, str]]:
    """(case, length change as shipped (fitted amplitude), through bend_blade (fitted tip_gain))."""
    rows = []
    for scenario, cases in EXISTING.items():
        for s in (1.0, 0.2) if scenario == "wind" else (1.0,):
            for name, tip, fit in cases:
                extra = {"shot_radius": 1.0} if scenario == "shot" else {}
                before = T.score(plain(tip), scenario, s, fit or None, params=extra)
                after = T.score(
                    bent(tip),
                    scenario,
                    s,
                    {**fit, "tip_gain": (0.01, 100.0)},
                    params=extra,
                    amplitude=False,
                )
                rows.append(
                    (
                        f"{scenario}, s = {s:g}: {name}",
                        f"{100 * before.length_change:+.1f} % (residual {100 * before.residual:.1f} %)",
                        f"{100 * after.length_change:+.2f} % (residual {100 * after.residual:.1f} %)",
                    )
                )
    return rows


def wind_mode_probe(length: float | str = "blade_length") -> T.Probe:
    return T.probe(
        f"bend_blade(wind_mode(wind, stiffness, time, gust, {length}, gust_speed), bend_stiffness,"
        " blade_length)",
        params=PARAMS,
    )


def wind_rows(resonance_hz: float) -> dict[str, str]:
    p = wind_mode_probe()
    fixed = {
        s: T.score(p, "wind", s, params={"wind_scale": WIND_STRENGTH}, amplitude=False)
        for s in (1.0, 0.1, 8.0, 0.2)
    }
    fitted = {
        s: T.score(p, "wind", s, {"wind_scale": (0.005, 0.5)}, amplitude=False)
        for s in (1.0, 0.1, 8.0)
    }
    # the gain over the static offset needs the linear range: a long blade (1 km) for the
    # stiffening, the response before the bend
    lin = T.probe(
        "wind_mode(wind, stiffness, time, gust, 1000, gust_speed) * bend_stiffness", params=PARAMS
    )
    g, lag = T.wind_gain(lin, 1.0, resonance_hz)
    return {
        "wind": " / ".join(f"{100 * fixed[s].residual:.1f} %" for s in (1.0, 0.1, 8.0))
        + f" (strength {WIND_STRENGTH} m, not fitted); fitted per s: "
        + " / ".join(
            f"{100 * fitted[s].residual:.1f} % ({fitted[s].params['wind_scale']:.3f} m)"
            for s in (1.0, 0.1, 8.0)
        ),
        "s02": f"{100 * fixed[0.2].residual:.1f} %",
        "length": " / ".join(f"{100 * fixed[s].length_change:+.2f} %" for s in (1.0, 0.2, 0.1)),
        "gain": f"{g:.2f}x, lag {lag:.2f} rad",
        "ops": f"{ir_ops(p)} (wind_mode + bend_blade, all of the displacement)",
    }


def cost_rows() -> dict[str, int]:
    """IR operations of each term alone (its arguments are uniforms or a channel)."""
    tip = "vec3(tip_gain, 0, 0)"
    return {
        "bend_blade": ir_ops(
            T.probe(f"bend_blade({tip}, bend_stiffness, blade_length)", params=PARAMS)
        ),
        "wind_mode": ir_ops(
            T.probe(
                "wind_mode(wind, stiffness, time, gust, blade_length, gust_speed)", params=PARAMS
            )
        ),
        "wind_mode + bend_blade": ir_ops(wind_mode_probe()),
        "thesis wind * bend_stiffness": ir_ops(plain("wind(wind, stiffness, time)")),
        "wind_natural * bend_stiffness": ir_ops(
            plain("wind_natural(wind, stiffness, time, phase)")
        ),
    }


SPEC = """import std
effect calibrated {{
  layout crysis
  param stiffness: float = 1 in [0.1, 20]
  param blade_length: float = 0.5 in [0.01, 10]
  param gust: float = 0.5 in [0, 1]
  param gust_speed: float = 5 in [0.5, 50]
  input time: float @time
  input wind: vec4 @wind
  variants {{ alpha: discard }}
  displace = {expr}
}}
"""


def spirv_rows() -> dict[str, tuple[int, int, int]]:
    """SPIR-V instructions (all, in function bodies, OpFDiv among those) of the emitted HLSL
    vertex stage, compiled as bench/spirv_cost.py does (glslang -D -V, spirv-opt -O)."""
    import sys
    import tempfile
    from pathlib import Path

    sys.path.insert(0, str(T.ROOT / "bench"))
    from spirv_cost import spirv_counts

    from swaygen.compiler import compile_file

    cases = {
        "wind_mode + bend_blade": "bend_blade(wind_mode(wind, stiffness, time, gust, blade_length, gust_speed),"
        " bend_stiffness, blade_length)",
        "wind_natural * bend_stiffness": "wind_natural(wind, stiffness, time, phase) * bend_stiffness",
    }
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for name, expr in cases.items():
            (ce,) = compile_file(work / "c.sway", targets=["hlsl"], text=SPEC.format(expr=expr))
            hlsl = work / "c.hlsl"
            hlsl.write_text(ce.variants[0].files["hlsl"]["module"][1])
            out[name] = spirv_counts(hlsl, [], work)
        hits = {
            "touch_spring + bend_blade": ("crysis", TOUCH_SPRING),
            "shot_mode + bend_blade": ("crysis", SHOT_MODE),
            "shot_ray + bend_blade": ("crysis", SHOT_RAY),
            "cloth_mode": ("thesis", CLOTH_MODE),
        }
        for name, (layout, expr) in hits.items():
            # the harness's probe effect: every standard input, the calibrated params
            text = T.PROBE_TEMPLATE.format(layout=layout, expr=expr, params=PARAMS, lets="")
            (ce,) = compile_file(work / "c.sway", targets=["hlsl"], text=text)
            hlsl = work / "c.hlsl"
            hlsl.write_text(ce.variants[0].files["hlsl"]["module"][1])
            out[name] = spirv_counts(hlsl, [], work)
        for name in ("wind", "touch", "shot"):
            (ce,) = compile_file(T.ROOT / f"spec/thesis/{name}.sway", targets=["hlsl"])
            hlsl = work / "w.hlsl"
            hlsl.write_text(ce.variants[0].files["hlsl"]["module"][1])
            out[f"thesis {name} (spec/thesis/{name}.sway)"] = spirv_counts(hlsl, [], work)
    return out


# ---- touch_spring, shot_mode, shot_ray, cloth_mode: the reference's own inputs, not fitted ----

TOUCH_RADIUS = sc.PLAYER_R  # the player's reach: the reference's sphere
# shot_mode's strength: the impulse over the blade's first-mode mass, rho A L int phi^2
# (int phi^2 = 104 / 405 for phi = xi^2 (6 - 4 xi + xi^2) / 3)
SHOT_KICK = sc.SHOT_J / (blade.RHO_A * blade.L * 104 / 405)  # m/s
# cloth_mode's strength: the impulse over the areal density (5 nodes kicked by HIT_DV), and the
# size of the hit: the dent starts at the kick's velocity, J / (2 pi rho r0^2) = HIT_DV
CLOTH_KICK = 5 * cloth.HIT_DV * cloth.A**2  # m^3/s
HIT_SIZE = float(np.sqrt(CLOTH_KICK / (2 * np.pi * cloth.HIT_DV)))  # m

TOUCH_SPRING = (
    "bend_blade(touch_spring(player_position, player_movement, touch_radius, stiffness,"
    " blade_length), bend_stiffness, blade_length)"
)
SHOT_MODE = (
    "bend_blade(shot_mode(shot_position, shot_vector, shot_radius, stiffness, time,"
    " bend_stiffness, blade_length), bend_stiffness, blade_length)"
)
# shot_ray's v.xyz is the ray to the hit: scenarios' 'shot_ray' gives the unit direction, the
# hit (the blade's stem) SHOOTER m along it
SHOT_RAY = SHOT_MODE.replace(
    "shot_mode(shot_position, shot_vector,",
    f"shot_ray(shot_position, vec4(shot_vector.xyz * {sc.SHOOTER}, shot_vector.w),",
)
CLOTH_MODE = (
    "cloth_mode(shot_position, shot_vector, hit_size, time, loose, hang, width, stretch, 1)"
)
TOUCH_PARAMS = {"touch_radius": TOUCH_RADIUS}
SHOT_PARAMS = {"shot_radius": 1.0, "shot_scale": SHOT_KICK}  # radius: the whole blade
CLOTH_PARAMS = {"shot_scale": CLOTH_KICK, "hit_size": HIT_SIZE}


def cloth_params(k: float) -> dict[str, float]:
    """cloth_mode's params for the reference sheet of spring stiffness k (N/m): its stretch is
    k over the areal density (a square grid's structural k is the membrane's E h)."""
    return {**CLOTH_PARAMS, "stretch": k / cloth.DENSITY}


def touch_spring_probe() -> T.Probe:
    return T.probe(TOUCH_SPRING, params=PARAMS)


def shot_probe(ray: bool = False) -> T.Probe:
    return T.probe(SHOT_RAY if ray else SHOT_MODE, params=PARAMS)


def cloth_probe() -> T.Probe:
    return T.probe(CLOTH_MODE, layout="thesis", params=PARAMS)


def ray_target(s: float) -> T.Target:
    """The shot, seen as a ray from the shooter (scenarios.frame_inputs 'shot_ray')."""
    from dataclasses import replace

    return replace(T.blade_target("shot", s), scenario="shot_ray")


def tip_run(p: T.Probe, scenario: str, s: float, params: dict, t: np.ndarray) -> np.ndarray:
    """The term's tip offset (F, 3) at times t, the knobs in `params`."""
    knobs = {k: v for k, v in params.items() if k in ("shot_scale",)}
    inputs = sc.frame_inputs(scenario, t, knobs)
    vertex = T.vertex_values(p.channels)
    return T.displacement(p, inputs, {**params, "stiffness": s}, vertex)[:, -1]


def after_figures(tip: np.ndarray) -> dict[str, float]:
    """Peak |tip|, overshoot (the largest swing opposite the peak push after it, over the peak)
    and the time (s, from t = 0) after which the tip stays within 5 % of its peak."""
    mag = np.linalg.norm(tip, axis=-1)
    k = int(mag.argmax())
    back = -(tip[k:] @ (tip[k] / mag[k]))
    outside = np.nonzero(mag > 0.05 * mag[k])[0]
    return {
        "peak": float(mag[k]),
        "overshoot": float(back.max() / mag[k]),
        "settled_at": float((outside[-1] + 1) * sc.FRAME),
    }


def touch_figures(p: T.Probe | None = None) -> dict:
    """touch_spring against the reference: residual and length change per stiffness, peak
    exponent, and at each s the overshoot and the moment it settles (the reference: its last
    contact plus its settle time, both from scenarios.touch_figures), over 4 s."""
    p = touch_spring_probe() if p is None else p
    run = sc.reference("touch")
    ref = sc.touch_figures(run)
    scores = {s: T.score(p, "touch", s, params=TOUCH_PARAMS, amplitude=False) for s in run.s}
    t = np.arange(0, sc.TOUCH.t_end - 1e-9, sc.FRAME)
    after = {s: after_figures(tip_run(p, "touch", s, TOUCH_PARAMS, t)) for s in run.s}
    return {
        "s": run.s,
        "residual": np.array([scores[s].residual for s in run.s]),
        "length": np.array([scores[s].length_change for s in run.s]),
        "peak": np.array([after[s]["peak"] for s in run.s]),
        "overshoot": np.array([after[s]["overshoot"] for s in run.s]),
        "settled_at": np.array([after[s]["settled_at"] for s in run.s]),
        "ref_peak": ref["peak"],
        "ref_overshoot": ref["overshoot"],
        "ref_settled_at": ref["release"] + ref["settle"],
    }


def decay_rate(t: np.ndarray, tip: np.ndarray, start: float) -> float:
    """The envelope's decay rate (1/s): log of the largest |tip| over [start, start + 1) over
    that of [start + 1, start + 2)."""
    mag = np.linalg.norm(tip, axis=-1)
    a = mag[(t >= start) & (t < start + 1)].max()
    b = mag[(t >= start + 1) & (t < start + 2)].max()
    return float(np.log(a / b))


def shot_figures(ray: bool = False) -> dict:
    """shot_mode (or shot_ray) against the reference: residual and length change per stiffness
    with the reference's kick (SHOT_KICK, nothing fitted), the peak exponent, the decay rate
    over the first 2 s after the hit, and the ringing frequency at s = 1."""
    p = shot_probe(ray)
    run = sc.reference("shot")
    target = ray_target if ray else (lambda s: T.blade_target("shot", s))
    scores = {s: T.score(p, target(s), s, params=SHOT_PARAMS, amplitude=False) for s in run.s}
    t = np.arange(0, sc.SHOT_T + 2, sc.FRAME)
    ref_tip = run.tip()
    term_tip = {s: tip_run(p, "shot_ray" if ray else "shot", s, SHOT_PARAMS, t) for s in run.s}
    after = t > sc.SHOT_T + 0.01
    i1 = list(run.s).index(1.0)
    ref_peak = np.linalg.norm(ref_tip, axis=-1).max(0)
    return {
        "s": run.s,
        "residual": np.array([scores[s].residual for s in run.s]),
        "length": np.array([scores[s].length_change for s in run.s]),
        "peak": np.array([np.linalg.norm(term_tip[s], axis=-1).max() for s in run.s]),
        "ref_peak": ref_peak,
        "decay": np.array([decay_rate(t, term_tip[s], sc.SHOT_T) for s in run.s]),
        "ref_decay": np.array(
            [decay_rate(run.t, ref_tip[:, b], sc.SHOT_T) for b in range(len(run.s))]
        ),
        "hz": blade.zero_crossing_frequency(t[after], term_tip[1.0][after, 0]),
        "ref_hz": blade.zero_crossing_frequency(
            run.t[run.t > sc.SHOT_T + 0.01], ref_tip[run.t > sc.SHOT_T + 0.01, i1, 0]
        ),
    }


def ring_frequency(t: np.ndarray, z: np.ndarray, start: float = cloth.HIT_T) -> float:
    """The dent's ringing (Hz): local maxima of the hit point's z over the 0.2 s after the hit,
    (their count - 1) over the time from the first to the last; nan under two maxima (no
    ringing: besides its 0.59 Hz swing, cloth_mode's ring, the second mode, is at 1.5-1.7 Hz)."""
    i = np.nonzero((t > start) & (t <= start + 0.2))[0]
    i = i[(z[i] > z[i - 1]) & (z[i] >= z[i + 1])]
    if len(i) < 2:
        return float("nan")
    return float((len(i) - 1) / (t[i[-1]] - t[i[0]]))


def ring_profile(k: float, after: float = 0.5) -> dict[str, np.ndarray]:
    """The reference sheet's ringing at cloth_mode's second-mode frequency, down the centre
    column of cloth.py's 21 x 21 run (the finer runs keep only the hit point): each node's
    offset along z from `after` s to 3 s, least squares on the swing's damped sinusoid and
    the ring's (sin and cos of w2 dt, both decaying as the air's exp(-dt); w2 as cloth_mode
    has it, from std.sway's c_ring), and the ring's amplitude (m) and phase there, by the
    node's xi (0 at the pinned edge). `after` is on the run's clock (the hit is at cloth.HIT_T,
    0.2 s): 0.3 s after the hit the dent has left the column's far parts."""
    from bench.physics import cloth_fit

    c_ring = cloth_fit.term()[1]["c_ring"]
    v0 = CLOTH_KICK / (2 * np.pi * HIT_SIZE**2)  # the kick's speed, 1 m/s
    w2 = np.sqrt(74.73 + c_ring * v0 * np.sqrt(k / cloth.DENSITY))  # hang 1 m
    wd = np.sqrt(14.183 - 1)
    run = cloth.reference()
    b = int(np.argmin(np.abs(run.k - k)))
    keep = (run.t >= after) & (run.t < sc.WINDOW)
    dt = run.t[keep] - cloth.HIT_T
    env = np.exp(-dt)
    basis = np.stack([env * np.sin(wd * dt), env * np.sin(w2 * dt), env * np.cos(w2 * dt)], 1)
    c = cloth.M // 2
    z = run.x[keep, b, :, c, 2] - run.x[0, b, :, c, 2]  # (F, M): the centre column
    coef, *_ = np.linalg.lstsq(basis, z, rcond=None)
    return {
        "xi": 1 - cloth.rest_grid()[:, c, 1] / cloth.SIZE,
        "amplitude": np.hypot(coef[1], coef[2]),
        "phase": np.arctan2(coef[2], coef[1]),
        "hz": w2 / (2 * np.pi),
    }


def cloth_figures(m: int | None = None) -> dict:
    """cloth_mode against the reference cloth: the hit point's residual at each spring
    stiffness (the reference's kick and hit size, nothing fitted; and with the amplitude
    fitted) against the m x m grid (default: the converged one, terms.cloth_target) and, for
    reference, the 21 x 21 one; for the converged grid, the grids' own differences (the
    convergence check); and the whole sheet's swing frequency (the 21 x 21 run's
    mass-weighted mean offset's zero crossings after 1 s, as cloth.pendulum_frequency: the
    finer runs keep only the hit point, over 3 s). m = cloth.M needs only cloth.py's run (the
    tests use it: the finer grids take minutes to simulate uncached)."""
    from bench.physics import resolution as R

    m = R.CONVERGED_M if m is None else m
    p = cloth_probe()
    run = cloth.reference()
    targets = [T.cloth_target(k, m) for k in run.k]
    coarse = [T.cloth_target(k, cloth.M) for k in run.k]
    conv = R.convergence(tuple(float(k) for k in run.k)) if m == R.CONVERGED_M else None

    def fixed(tg: list[T.Target]) -> list[T.Score]:
        return [
            T.score(p, g, 1.0, params=cloth_params(k), amplitude=False)
            for k, g in zip(run.k, tg, strict=True)
        ]

    on_fine, on_coarse = fixed(targets), fixed(coarse)
    scaled = [
        T.score(p, g, 1.0, params=cloth_params(k)) for k, g in zip(run.k, targets, strict=True)
    ]
    t = run.t
    rest = cloth.rest_grid().reshape(-1, 3)
    vertex = T.mesh_values(p.channels, rest, 1 - rest[:, 1] / cloth.SIZE)
    inputs = sc.frame_inputs("cloth", t, {"shot_scale": CLOTH_KICK})
    d = T.displacement(p, inputs, {"hit_size": HIT_SIZE}, vertex)  # (F, V, 3)
    mean_z = d[..., 2] @ cloth.MASS.ravel() / cloth.MASS.sum()
    i = t >= 1.0
    # what no smooth curve gets below: the reference's own moving average over 0.11 s scored
    # against it (the rest is its fast ringing at the hit point)
    box = np.ones(11) / 11
    floor = []
    for g in targets:
        smooth = np.stack([np.convolve(g.ref_tip[:, i], box, mode="same") for i in range(3)], 1)
        floor.append(T.tip_residual(smooth, g.ref_tip))

    def peak(a: np.ndarray) -> float:
        return float(np.linalg.norm(a, axis=-1).max())

    return {
        "k": run.k,
        "m": m,
        "convergence": conv,
        "ref_peak": np.array([peak(g.ref_tip) for g in targets]),
        "ref_peak_coarse": np.array([peak(c.ref_tip) for c in coarse]),
        # cloth_mode against the finer check grids (the converged grid's own check)
        "residual_finer": {
            g: np.array(
                [
                    T.score(
                        p, T.cloth_target(k, g), 1.0, params=cloth_params(k), amplitude=False
                    ).residual
                    for k in run.k
                ]
            )
            for g in (R.CHECK_GRIDS if conv is not None else ())
            if g > m
        },
        "ring_hz": np.array(
            [ring_frequency(g.t, x.tip[:, 2]) for g, x in zip(targets, on_fine, strict=True)]
        ),
        "ref_ring_hz": np.array([ring_frequency(g.t, g.ref_tip[:, 2]) for g in targets]),
        "ref_ring_hz_coarse": np.array([ring_frequency(c.t, c.ref_tip[:, 2]) for c in coarse]),
        "floor": np.array(floor),
        "residual": np.array([x.residual for x in on_fine]),
        "residual_coarse": np.array([x.residual for x in on_coarse]),
        "scaled": np.array([x.residual for x in scaled]),
        "amplitude": np.array([x.params["amplitude"] for x in scaled]),
        "hz": blade.zero_crossing_frequency(t[i], mean_z[i]),
        "ref_hz": cloth.pendulum_frequency(run),
        "chain_hz": cloth.chain_frequency(),
    }


def new_cost_rows() -> dict[str, int]:
    """IR operations of the new terms alone (their arguments uniforms or a channel)."""
    return {
        "touch_spring": ir_ops(
            T.probe(
                "touch_spring(player_position, player_movement, touch_radius, stiffness,"
                " blade_length)",
                params=PARAMS,
            )
        ),
        "shot_mode": ir_ops(
            T.probe(
                "shot_mode(shot_position, shot_vector, shot_radius, stiffness, time,"
                " bend_stiffness, blade_length)",
                params=PARAMS,
            )
        ),
        "shot_ray": ir_ops(
            T.probe(
                "shot_ray(shot_position, shot_vector, shot_radius, stiffness, time,"
                " bend_stiffness, blade_length)",
                params=PARAMS,
            )
        ),
        "cloth_mode": ir_ops(cloth_probe()),
        "touch_spring + bend_blade": ir_ops(touch_spring_probe()),
        "shot_mode + bend_blade": ir_ops(shot_probe()),
        "thesis touch * loose (spec/thesis/touch.sway)": ir_ops(
            T.load(T.ROOT / "spec/thesis/touch.sway")
        ),
        "thesis shot * loose (spec/thesis/shot.sway)": ir_ops(
            T.load(T.ROOT / "spec/thesis/shot.sway")
        ),
    }


def new_rows() -> list[tuple[str, str, str]]:
    """(figure, reference, term) rows of docs/calibration.md's table."""
    tf = touch_figures()
    i1 = list(tf["s"]).index(1.0)
    sf = shot_figures()
    rf = shot_figures(ray=True)
    cf = cloth_figures()
    ends = f"s = {tf['s'][0]:g} / 1 / {tf['s'][-1]:g}"
    m, conv, ks = cf["m"], cf["convergence"], " / ".join(f"{k:g}" for k in cf["k"])
    pick = [0, i1, len(tf["s"]) - 1]

    def pcts(a: np.ndarray, idx: list[int] = pick) -> str:
        return " / ".join(f"{100 * a[i]:.1f} %" for i in idx)

    def span(a: np.ndarray) -> str:
        return f"{100 * a.min():.1f}-{100 * a.max():.1f} %"

    def vals(a: np.ndarray, f: str) -> str:
        return " / ".join(f"{a[i]:{f}}" for i in pick)

    def worst(a: np.ndarray) -> str:
        return f"{100 * a[np.abs(a).argmax()]:+.2f} %"

    rows = [
        (f"`touch_spring`: residual at {ends}", "-", pcts(tf["residual"])),
        (
            "touch: peak vs stiffness",
            f"s^{sc.power_law(tf['s'], tf['ref_peak']):.2f}",
            f"s^{sc.power_law(tf['s'], tf['peak']):.2f}",
        ),
        (
            f"touch: peak tip offset at {ends} (m)",
            vals(tf["ref_peak"], ".3f"),
            vals(tf["peak"], ".3f"),
        ),
        (
            f"touch: overshoot after the player leaves, {ends}",
            pcts(tf["ref_overshoot"]),
            pcts(tf["overshoot"]),
        ),
        (
            f"touch: settled (within 5 % of the peak) at t = ..., {ends} (s)",
            vals(tf["ref_settled_at"], ".2f"),
            vals(tf["settled_at"], ".2f"),
        ),
        ("touch: max blade length change", "-", worst(tf["length"])),
        (
            f"`shot_mode`: residual across s in [{sf['s'][0]:g}, {sf['s'][-1]:g}]",
            "-",
            span(sf["residual"]),
        ),
        (
            "shot: peak vs stiffness",
            f"s^{sc.power_law(sf['s'], sf['ref_peak']):.2f}",
            f"s^{sc.power_law(sf['s'], sf['peak']):.2f}",
        ),
        (
            f"shot: decay rate over the first 2 s at {ends} (1/s)",
            vals(sf["ref_decay"], ".2f"),
            vals(sf["decay"], ".2f"),
        ),
        ("shot: ringing frequency at s = 1", f"{sf['ref_hz']:.3f} Hz", f"{sf['hz']:.3f} Hz"),
        ("shot: max blade length change", "-", worst(sf["length"])),
        ("`shot_ray` (from the shooter, 5 m back): residual across s", "-", span(rf["residual"])),
        (
            f"cloth reference, the convergence check: the hit point's distance from the {m} x {m}"
            f" sheet's, k = {ks} N/m (RMS over the finer one's peak)",
            "; ".join(
                f"{g} x {g}: " + " / ".join(f"{100 * x:.1f}" for x in d) + " %"
                for g, d in conv["apart"].items()
            )
            + "; each grid from the next finer one: "
            + "; ".join(
                f"{a} -> {b}: " + " / ".join(f"{100 * x:.1f}" for x in d) + " %"
                for (a, b), d in conv["successive"].items()
            )
            + (
                "; order of convergence "
                + " / ".join(f"{x:.2f}" for x in conv["order"])
                + f" (nan: no power of the spacing), so the {m} x {m} sheet's own distance from"
                " the continuum is about "
                + " / ".join(f"{100 * x:.1f}" for x in conv["error"])
                + " %"
                if "order" in conv and not np.isnan(conv["order"]).all()
                else "; the coarser grids do not close in as a power of the spacing: no order,"
                f" no estimate of the {m} x {m} sheet's own error"
                if "order" in conv
                else ""
            ),
            "-",
        ),
        (
            f"cloth: hit-point peak, {m} x {m} (21 x 21), mm",
            " / ".join(
                f"{a * 1e3:.2f} ({b * 1e3:.2f})"
                for a, b in zip(cf["ref_peak"], cf["ref_peak_coarse"], strict=True)
            ),
            "-",
        ),
        (
            f"`cloth_mode`: hit residual against the {m} x {m} sheet, k = {ks} N/m"
            " (amplitude fitted)",
            "-",
            " / ".join(f"{100 * x:.1f}" for x in cf["residual"])
            + " % ("
            + " / ".join(f"{100 * x:.1f}" for x in cf["scaled"])
            + " %, at "
            + " / ".join(f"{x:.2f}" for x in cf["amplitude"])
            + "x)",
        ),
        (
            "`cloth_mode`: hit residual against the 21 x 21 grid (cloth.py's own run, for"
            " reference: not converged)",
            "-",
            " / ".join(f"{100 * x:.1f}" for x in cf["residual_coarse"]) + " %",
        ),
        *(
            (
                f"`cloth_mode`: hit residual against the {g} x {g} sheet (the check grid)",
                "-",
                " / ".join(f"{100 * x:.1f}" for x in r) + " %",
            )
            for g, r in cf["residual_finer"].items()
        ),
        (
            f"cloth: the {m} x {m} reference smoothed over 0.11 s, scored against itself",
            " / ".join(f"{100 * x:.1f}" for x in cf["floor"]) + " %",
            "-",
        ),
        (
            f"cloth: the dent's ringing, k = {ks} N/m, {m} x {m} (21 x 21)",
            " / ".join(
                f"{a:.1f} ({b:.1f})"
                for a, b in zip(cf["ref_ring_hz"], cf["ref_ring_hz_coarse"], strict=True)
            )
            + " Hz",
            " / ".join("none" if np.isnan(x) else f"{x:.1f}" for x in cf["ring_hz"]) + " Hz",
        ),
        (
            "cloth: whole-sheet swing (the 21 x 21 run, 6 s)",
            " / ".join(f"{x:.3f}" for x in cf["ref_hz"]) + " Hz",
            f"{cf['hz']:.3f} Hz (hanging chain, damped: {cf['chain_hz'][1]:.3f})",
        ),
    ]
    return rows


def report(resonance_hz: float, ref_gain: str) -> None:
    print("\n== calibrated terms (issue 9)")
    print(
        "| `bend_blade` fed the existing term's tip | length change as the term is | through `bend_blade` |"
    )
    print("|---|---|---|")
    for row in bend_rows():
        print("| " + " | ".join(row) + " |")
    w = wind_rows(resonance_hz)
    print("\n| `wind_mode` through `bend_blade` | |")
    print("|---|---|")
    print(f"| wind residual at s = 1 / 0.1 / 8 | {w['wind']} |")
    print(f"| wind residual at s = 0.2 | {w['s02']} |")
    print(f"| max blade length change at s = 1 / 0.2 / 0.1 | {w['length']} |")
    print(f"| gain at resonance (reference {ref_gain}) | {w['gain']} |")
    print("\n| IR operations | |")
    print("|---|---|")
    for name, n in cost_rows().items():
        print(f"| {name} | {n} |")
    print(
        "\n| touch_spring, shot_mode, shot_ray, cloth_mode (the reference's inputs, nothing fitted) | reference | term |"
    )
    print("|---|---|---|")
    for row in new_rows():
        print("| " + " | ".join(row) + " |")
    print("\n| IR operations | |")
    print("|---|---|")
    for name, n in new_cost_rows().items():
        print(f"| {name} | {n} |")
    print("\n| SPIR-V instructions, HLSL vertex stage (all / in function bodies) | |")
    print("|---|---|")
    for name, (total, body, _fdiv) in spirv_rows().items():
        print(f"| {name} | {total} / {body} |")


if __name__ == "__main__":
    hz, h = sc.linear_response()
    ip = int(np.abs(h).argmax())
    report(float(hz[ip]), f"{abs(h[ip]):.2f}x, lag {-np.angle(h[ip]):.2f} rad at {hz[ip]:.3f} Hz")
