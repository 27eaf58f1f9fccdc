"""Issue 24's table: the calibrated terms against the game reference (game.py, sheet.py), each
material's stiffness refitted (game_fit.py).

    PYTHONPATH=src python -m bench.physics --game

The terms (calibrated.py's probes, through bend_blade) get: the material's stiffness fitted
over the gusting wind and the shot on the blade with its weight (game_fit.stiffness_fit: one
value per material for every scenario; at s = 0.25, which only the wind step has, over the
step), the reference's mean wind (0.05 m: its static tip offset at s = 1 without weight),
touch_radius 0.25 m (the reference's body), shot_radius 1 m, blade_length 0.5 m, the shot's
and the cloth hit's physical strengths (calibrated.py's SHOT_KICK, CLOTH_KICK, HIT_SIZE) and
stretch k / rho. The wind step goes through the drivers' wind filter (wind_filter) first.
Residual: RMS over the window of |tip error| over the reference's peak |tip offset|, the
reference's tip from its settled shape (the mesh), the term evaluated on the straight blade's
rest vertices. Where the reference does not move (nothing reaches the blade) the figure is the
term's own peak motion. `--game --before`: today's terms with the materials as issue 24 found
them (the term's stiffness = the reference's s, the grass preset's old wind strength 0.049 m);
the terms as it found them are in docs/calibration.md's "before" table.
"""

from __future__ import annotations

import functools

import numpy as np

from bench.physics import blade, cloth, game, sheet
from bench.physics import calibrated as C
from bench.physics import scenarios as sc
from bench.physics import terms as T

STRENGTH = C.WIND_STRENGTH  # the reference's mean wind (m)
OLD_STRENGTH = 0.049  # the grass preset's wind strength before the refit (m)
W0 = 88.117  # wind_mode's first mode at s = 1, rad^2/s^2
K_AIR = 6.908  # wind_mode's air damping: sigma = 1 + K_AIR sqrt(strength / length)
W_GUST = 2 * np.pi * sc.GUST_HZ
TOUCH = ("pass_by", "walk_through", "stand_beside", "running", "stopping", "turn90", "turn180")


def inputs(g: game.GameScenario, t: np.ndarray, strength: float = STRENGTH) -> dict:
    """The engine's per-frame inputs for a game scenario (scenarios.frame_inputs' semantics)."""
    name = "shot" if g.shot else "neutral"
    out = sc.frame_inputs(name, t, {"shot_scale": C.SHOT_KICK})
    if g.wind != "none":
        on = (t >= game.STEP_T - 1e-9) if g.wind == "step" else np.ones_like(t, bool)
        out["wind"][:, 0] = strength * on
        out["wind"][:, 3] = W_GUST
    if g.path is not None:
        c, u = g.path.at(t)
        out["player_position"][:, :3] = c
        out["player_position"][:, 3] = 0
        out["player_movement"][:, :3] = u
    return out


def probe_for(g: game.GameScenario) -> tuple[T.Probe, dict]:
    if g.shot:
        return C.shot_probe(), dict(C.SHOT_PARAMS)
    if g.path is not None:
        return C.touch_spring_probe(), dict(C.TOUCH_PARAMS)
    return C.wind_mode_probe(), {"gust": 0.0 if g.wind == "step" else 0.5}


def term_motion(p: T.Probe, inp: dict, params: dict, rest: np.ndarray, xi: np.ndarray):
    vertex = T.mesh_values(p.channels, rest, xi)
    return T.displacement(p, inp, params, vertex)


def wind_filter(u: np.ndarray, h: float, s: float, length: float = blade.L) -> np.ndarray:
    """The drivers' wind filter (docs/calibration.md): the material's first mode with
    wind_mode's damping, y'' + 2 sigma y' + w0^2 s (y - u) = 0, sigma = 1 + K_AIR sqrt(|u| /
    length), stepped exactly over each frame of h s (u held over the frame; complex wd covers
    an overdamped material), from rest at u[0]. u: (F, 3) the engine's wind.xyz per frame ->
    the filtered one."""
    wn2 = W0 * s
    y, v, out = u[0].astype(float), np.zeros(3), []
    for x in u:
        sigma = 1 + K_AIR * np.sqrt(np.linalg.norm(x) / length)
        wd = np.sqrt(complex(wn2 - sigma**2)) + 1e-9
        decay, cs, sn = np.exp(-sigma * h), np.cos(wd * h), np.sin(wd * h)
        e = y - x
        e, v = (
            (decay * (e * (cs + sigma / wd * sn) + v / wd * sn)).real,
            (decay * (v * (cs - sigma / wd * sn) - e * wn2 / wd * sn)).real,
        )
        y = x + e
        out.append(y)
    return np.array(out)


def blade_scores(
    name: str,
    stiffness: dict[float, float] | None = None,
    strength: float = STRENGTH,
    probe: T.Probe | None = None,
) -> dict[float, dict]:
    """Per stiffness: residual, length change, the reference's and the term's tip (F, 3). The
    term's stiffness is stiffness[s] (default: s itself); `probe` replaces the scenario's term
    (probe_for), with the same params."""
    g = game.SCENARIOS[name]
    r, rest = game.run(name)
    if g.path is not None and g.path.kind == "step_in":
        # settled against the body: the mesh is the free blade (its weight shortens it by
        # ~1e-5 m only, upright)
        rest = np.broadcast_to(blade.rest_nodes(), rest.shape)
    idx = sc.window_frames(r, g.window)
    p, params = probe_for(g)
    p = p if probe is None else probe
    t = r.t[idx]
    mesh = blade.rest_vertices()
    xi = np.linspace(0, 1, blade.N + 1)
    out = {}
    for b, s in enumerate(r.s):
        k = float(s) if stiffness is None else stiffness[float(s)]
        inp = inputs(g, t, strength)
        if g.wind == "step" and stiffness is not None:
            inp["wind"][:, :3] = wind_filter(inp["wind"][:, :3], sc.FRAME, k)
        ref = r.x[idx, b, -1] - rest[b, -1]
        d = term_motion(p, inp, {**params, "stiffness": k}, mesh, xi)
        lc = blade.blade_length(mesh[None] + d) / blade.L - 1
        out[float(s)] = {
            "residual": T.tip_residual(d[:, -1], ref),
            "length": float(lc[np.abs(lc).argmax()]),
            "ref": ref,
            "term": d[:, -1],
            "t": t,
            "stiffness": k,
        }
    return out


@functools.cache
def _bend_family() -> np.ndarray:
    """bend_blade's tip (sideways reach, height change) for sideways offsets 0 .. 40 blade
    lengths, (8001, 2)."""
    p = T.probe("bend_blade(vec3(tip_gain, 0, 0), 1, blade_length)", params=C.PARAMS)
    inp = sc.frame_inputs("neutral", np.zeros(1))
    tip = T.mesh_values(p.channels, blade.rest_vertices()[-1:], np.ones(1))
    offsets = np.linspace(0, 40 * blade.L, 8001)
    return np.array([T.displacement(p, inp, {"tip_gain": a}, tip)[0, 0, :2] for a in offsets])


def bend_floor(name: str) -> dict[float, float]:
    """What no tip offset fed to bend_blade can beat: per s, the residual of the bent tip
    nearest the reference's tip at every frame, over the bend's whole family (its sideways
    reach saturates at 0.80 of the length, lying down; issue 9's series bend at 0.62)."""
    g = game.SCENARIOS[name]
    r, rest = game.run(name)
    if g.path is not None and g.path.kind == "step_in":
        rest = np.broadcast_to(blade.rest_nodes(), rest.shape)
    idx = sc.window_frames(r, g.window)
    bent = _bend_family()
    out = {}
    for b, s in enumerate(r.s):
        ref = r.x[idx, b, -1] - rest[b, -1]
        side = np.hypot(ref[:, 0], ref[:, 2])
        err = (bent[None, :, 0] - side[:, None]) ** 2 + (bent[None, :, 1] - ref[:, 1:2]) ** 2
        e = np.sqrt(err.min(1))
        out[float(s)] = float(np.sqrt(np.mean(e**2)) / np.linalg.norm(ref, axis=-1).max())
    return out


def step_rows(scores: dict[float, dict]) -> list[str]:
    rows = []
    for s, v in scores.items():
        a = game.step_figures(v["t"], v["ref"][:, 0])
        b = game.step_figures(v["t"], v["term"][:, 0])
        rows.append(
            f"  s = {s:g}: reference rise {a['rise']:.3f} s, overshoot {100 * a['overshoot']:.0f} %,"
            f" rings at {a['ring_hz']:.2f} Hz (final {1000 * a['final']:.1f} mm);"
            f" wind_mode rise {b['rise']:.3f} s, overshoot {100 * b['overshoot']:.0f} %,"
            f" final {1000 * b['final']:.1f} mm"
        )
    return rows


def length_rows(stiffness: float = game.LENGTH_S) -> list[str]:
    """Blades 0.5x-2x the nominal 0.5 m in one material (s = LENGTH_S, the term given the
    material's `stiffness`), the gusting wind: the mesh is the blade's own, painted 0..1 root
    to tip, and the term reads each blade's length from its vertices (blade_length_at, as
    spec/foliage.sway does; the material's blade_length is 0.5 m)."""
    p = T.probe(
        "bend_blade(wind_mode(wind, stiffness, time, gust, len, gust_speed), bend_stiffness, len)",
        params=C.PARAMS,
        lets="  let len = blade_length_at(bend_stiffness, world.y - object_origin.y, blade_length);\n",
    )
    rows = []
    for lam in game.LENGTHS:
        r, rest = game.length_run(lam)
        idx = sc.window_frames(r, game.LENGTH_WIND.window)
        ln = blade.L * lam
        mesh = np.outer(np.linspace(0, ln, blade.N + 1), blade.UP)
        xi = np.linspace(0, 1, blade.N + 1)
        inp = inputs(game.LENGTH_WIND, r.t[idx])
        d = term_motion(p, inp, {"gust": 0.5, "stiffness": stiffness}, mesh, xi)
        ref = r.x[idx, 0, -1] - rest[0, -1]
        lc = blade.blade_length(mesh[None] + d) / ln - 1
        # the same blades in a soft material (term only: its length change needs no reference)
        d1 = term_motion(p, inp, {"gust": 0.5, "stiffness": 0.5}, mesh, xi)
        lc1 = blade.blade_length(mesh[None] + d1) / ln - 1
        rows.append(
            f"  {lam:g}x ({ln:g} m): residual {100 * T.tip_residual(d[:, -1], ref):.1f} %"
            f" (reference peak {1000 * np.linalg.norm(ref, axis=-1).max():.0f} mm), length"
            f" change {100 * lc[np.abs(lc).argmax()]:+.2f} % (stiffness 0.5:"
            f" {100 * lc1[np.abs(lc1).argmax()]:+.2f} %)"
        )
    return rows


def peak_on_blades(p: T.Probe, inp: dict, params: dict, roots: np.ndarray) -> np.ndarray:
    """The term's peak tip motion (m) of blades rooted at `roots` (K, 3), at s = 1."""
    tips = roots + np.array([0, blade.L, 0])
    d = term_motion(p, inp, {**params, "stiffness": 1.0}, tips, np.ones(len(roots)))
    return np.linalg.norm(d, axis=-1).max(0)


def shot_inputs(t: np.ndarray, pos: tuple, direction=(1.0, 0, 0)) -> dict:
    inp = sc.frame_inputs("neutral", t)
    inp["shot_position"][:] = [*pos, sc.SHOT_T]
    inp["shot_vector"][:, :3] = direction
    inp["shot_vector"][:, 3] = np.where(t >= sc.SHOT_T, C.SHOT_KICK, 0)
    return inp


def shot_rows() -> list[str]:
    t = np.arange(0, 3, sc.FRAME)
    mode, ray = C.shot_probe(), C.shot_probe(ray=True)
    par = dict(C.SHOT_PARAMS)
    rows = []
    # a shot at head height from a shooter 5 m back, at a head at x = 0
    inp = shot_inputs(t, (-sc.SHOOTER, game.HEAD, 0))
    xs = np.array([-2.5, 5.0, 50.0, 1000.0])
    pk = peak_on_blades(ray, inp, par, np.stack([xs, 0 * xs, 0 * xs], 1))
    z = np.arange(-3, 3.001, 0.02)
    strip = peak_on_blades(ray, inp, par, np.stack([np.full_like(z, -2.5), 0 * z, z], 1))
    rows.append(
        "  shot_ray at head height (1.7 m, shooter 5 m back, target at x = 0): blade tips under"
        f" the ray at x = -2.5 / 5 / 50 / 1000 m move {' / '.join(f'{1000 * v:.0f}' for v in pk)}"
        f" mm (reference: 0, the ray passes 1.2 m above the tips); the strip it swings at"
        f" x = -2.5 m: {np.ptp(z[strip > 1e-3]) if (strip > 1e-3).any() else 0:.2f} m wide"
    )
    for name, p, pos in (
        ("shot_mode", mode, (0.0, blade.L + game.ABOVE_TIPS, 0.0)),
        ("shot_ray", ray, (-sc.SHOOTER, blade.L + game.ABOVE_TIPS, 0.0)),
    ):
        v = peak_on_blades(p, shot_inputs(t, pos), par, np.zeros((1, 3)))[0]
        rows.append(
            f"  {name}, a shot 0.5 m above the tips: the blade below moves {1000 * v:.0f} mm"
            " (reference: 0)"
        )
    g = np.arange(-3, 3.001, 0.05)
    gx, gz = np.meshgrid(g, g, indexing="ij")
    roots = np.stack([gx.ravel(), 0 * gx.ravel(), gz.ravel()], 1)
    for name, p, pos in (
        ("shot_mode", mode, (0.0, game.WALL_HIT, 0.0)),
        ("shot_ray", ray, (-sc.SHOOTER, game.WALL_HIT, 0.0)),
    ):
        v = peak_on_blades(p, shot_inputs(t, pos), par, roots)
        if name == "shot_ray":  # the grass behind the wall (x > 0) is not in front of it
            v = np.where(roots[:, 0] <= 0, v, 0.0)
        rows.append(
            f"  {name}, a bullet hitting a wall 1.5 m up (at x = 0): {0.05**2 * (v > 1e-3).sum():.2f}"
            f" m^2 of grass in front of it moves over 1 mm, peak {1000 * v.max():.0f} mm"
            " (reference: 0)"
        )
    return rows


def above_rows() -> list[str]:
    p, par = C.touch_spring_probe(), dict(C.TOUCH_PARAMS)
    rows = []
    for what, centre_y in (
        ("0.5 m above the tips", blade.L + game.ABOVE_TIPS + game.contact.RADIUS),
        ("on a bridge 3 m up", game.BRIDGE + game.contact.HIP),
    ):
        path = game.contact.Path(height=centre_y)
        g = game.GameScenario("above", (1.0,), 3.0, (0.0, 3.0), path=path)
        t = np.arange(0, 3, sc.FRAME)
        d = term_motion(
            p,
            inputs(g, t),
            {**par, "stiffness": 1.0},
            blade.rest_vertices(),
            np.linspace(0, 1, blade.N + 1),
        )
        rows.append(
            f"  a player walking past {what} (centre {centre_y:.2f} m up): touch_spring moves the"
            f" tip {1000 * np.linalg.norm(d[:, -1], axis=-1).max():.0f} mm (reference: 0)"
        )
    return rows


def calm_rows() -> list[str]:
    r, rest = game.run("calm")
    ref = np.abs(r.x - rest).max()
    t = np.arange(0, 10, sc.FRAME)
    fl = T.probe("flutter_smooth(wind, stiffness * 2, time, 1.0) * bend_stiffness", params=C.PARAMS)
    sway = C.wind_mode_probe()
    mesh, xi = blade.rest_vertices(), np.linspace(0, 1, blade.N + 1)
    rows = [f"  calm air: the reference blade moves {ref:.1e} m from its settled shape"]
    for strength in (0.0, 0.009, STRENGTH, 0.5):
        g = game.GameScenario("w", (1.0,), 10.0, (0, 10), wind="gust")
        inp = inputs(g, t, strength)
        f = term_motion(fl, inp, {"stiffness": 1.0}, mesh, xi)
        w = term_motion(sway, inp, {"stiffness": 1.0, "gust": 0.5}, mesh, xi)
        lc = blade.blade_length(mesh[None] + w + f) / blade.L - 1
        rows.append(
            f"  wind strength {strength:g} m: flutter_smooth (mask 1, foliage's stiffness x 2) moves"
            f" the tip up to {1000 * np.linalg.norm(f[:, -1], axis=-1).max():.0f} mm, the sway"
            f" {1000 * np.linalg.norm(w[:, -1], axis=-1).max():.0f} mm; the blade's length with"
            f" both: {100 * lc[np.abs(lc).argmax()]:+.1f} %"
        )
    return rows


def cloth_rows() -> list[str]:
    xs = sheet.hits()
    t = np.arange(xs.shape[0]) * 0.01
    idx = t < sc.WINDOW - 1e-9
    p = C.cloth_probe()
    rest = cloth.rest_grid()
    xi = 1 - rest[..., 1].ravel() / cloth.SIZE
    c = cloth.M // 2
    rows = []
    ref_strain = sheet.structural_strain(xs[idx], xs[0])
    for b, ((k, sigma, d, kick), name) in enumerate(
        zip(sheet.HIT_ROWS, sheet.HIT_NAMES, strict=True)
    ):
        inp = sc.frame_inputs("cloth", t[idx], {"shot_scale": C.CLOTH_KICK * kick})
        inp["shot_vector"][:, :3] = d
        disp = term_motion(p, inp, C.cloth_params(k), rest.reshape(-1, 3), xi)
        ref = xs[idx, b, c, c] - xs[0, b, c, c]
        term_strain = sheet.structural_strain(
            (rest.reshape(-1, 3) + disp).reshape(-1, 1, *rest.shape), rest
        )
        rows.append(
            f"  {name} (k = {k:g} N/m, sigma {sigma:g} / s): hit point residual"
            f" {100 * T.tip_residual(disp[:, c * cloth.M + c], ref):.1f} % (reference peak"
            f" {1000 * np.linalg.norm(ref, axis=-1).max():.2f} mm); largest strain: reference"
            f" {100 * ref_strain[b]:.2f} %, cloth_mode {100 * term_strain[0]:.1f} %"
        )
        if d[2] == 1.0 and sigma == 1.0:
            rows.append("    " + dent_figures(p, ref, t[idx], k, kick))
    return rows


def dent_figures(p: T.Probe, ref: np.ndarray, t: np.ndarray, k: float, kick: float) -> str:
    """How long the dent lasts: the time the hit point stays above half its peak (the
    reference at its 100 frames/s, the term at 0.1 ms), and the largest dent a 60 fps frame
    shows over the first 0.1 s, over the frames' phase against the hit."""
    z = ref[:, 2]
    hit = t >= cloth.HIT_T - 1e-9
    held = 0.01 * np.count_nonzero(z[hit] > 0.5 * z[hit].max())
    fine = cloth.HIT_T + np.arange(0, 0.3, 1e-4)
    inp = sc.frame_inputs("cloth", fine, {"shot_scale": C.CLOTH_KICK * kick})
    c = cloth.M // 2
    rest = cloth.rest_grid()[c, c][None]
    zt = term_motion(p, inp, C.cloth_params(k), rest, np.array([0.5]))[:, 0, 2]
    term_held = 1e-4 * np.count_nonzero(zt > 0.5 * zt.max())
    shown = [
        np.interp(cloth.HIT_T + phase + np.arange(6) / 60, fine, zt).max()
        for phase in np.linspace(0, 1 / 60, 17, endpoint=False)
    ]
    return (
        f"the dent: reference peak {1000 * z[hit].max():.1f} mm, above half of it for"
        f" {1000 * held:.0f} ms; cloth_mode peak {1000 * zt.max():.1f} mm, for"
        f" {1000 * term_held:.1f} ms, a 60 fps frame shows {1000 * min(shown):.0f}-"
        f"{1000 * max(shown):.0f} mm (by its phase)"
    )


def flag_rows() -> list[str]:
    xs = sheet.flags()
    pole_x = sheet.flag_rest()[0, 0, 0]
    dist = sheet.pole_distance(xs, pole_x)
    back = (xs[..., 1:, 0] - pole_x).min(axis=(0, 2, 3))
    edge = xs[-1, :, :, -1].mean(axis=1)  # the free edge's mean position at the end
    rows = [
        f"  reference flag, wind {u:g} m/s: closest node to the pole's axis {100 * d_:.1f} cm"
        f" (pole radius {100 * sheet.POLE_R:g} cm; at rest {100 * cloth.A:g} cm), furthest"
        f" back past the pole's line {100 * max(-b_, 0):.1f} cm,"
        f" free edge at x = {e[0] - pole_x:.2f} m from the pole, y = {e[1]:.2f} m after 3 s"
        for u, d_, b_, e in zip(sheet.FLAG_WINDS, dist, back, edge, strict=True)
    ]
    p = T.load(T.ROOT / "spec/cloth.sway")
    rest = sheet.flag_rest().reshape(-1, 3)
    xi = (rest[:, 0] - pole_x) / cloth.SIZE
    vertex = T.mesh_values(p.channels, rest, xi)
    vertex["uv"] = np.stack([xi, rest[:, 1]], 1)
    t = np.arange(0, 10, sc.FRAME)
    off = xi > 0
    for strength in (0.0, 0.1, 0.25, 0.5, 0.75, 1.0):
        inp = sc.frame_inputs("neutral", t)
        inp["wind"][:, 0] = strength
        inp["wind"][:, 3] = W_GUST
        d = T.displacement(p, inp, {"hanging": 0.0}, vertex)
        x = rest[None] + d
        near = np.hypot(x[:, off, 0] - pole_x, x[:, off, 2]).min()
        through = (x[:, off, 0] - pole_x).min()
        rows.append(
            f"  spec/cloth.sway's flag (hanging = 0), wind strength {strength:g}: closest vertex"
            f" to the pole's axis {100 * near:.1f} cm, furthest back past the pole's line"
            f" {100 * max(-through, 0):.1f} cm"
        )
    return rows


def material_stiffness() -> dict[float, float]:
    """Each material's stiffness (reference s -> the term's), fitted once for all its
    scenarios: over the gust and the shot (game_fit.stiffness_fit); s = 0.25, in the wind
    step only, over the step (through the wind filter), on a grid of 41 from s / 20 to 2 s."""
    from bench.physics import game_fit as F

    wind, shot = F.Scenario("wind_gust"), F.Scenario("shot_gravity")
    out = {s: F.stiffness_fit(wind, shot, s) for s in game.WIND_S}
    r, rest = game.run("wind_step")
    g = game.SCENARIOS["wind_step"]
    idx = sc.window_frames(r, g.window)
    p, params = probe_for(g)
    tip = T.mesh_values(p.channels, blade.rest_vertices()[-1:], np.ones(1))
    for b, s in enumerate(map(float, r.s)):
        if s in out:
            continue
        ref = r.x[idx, b, -1] - rest[b, -1]

        def residual(k: float, ref: np.ndarray = ref) -> float:
            inp = inputs(g, r.t[idx])
            inp["wind"][:, :3] = wind_filter(inp["wind"][:, :3], sc.FRAME, k)
            d = T.displacement(p, inp, {**params, "stiffness": k}, tip)[:, 0]
            return T.tip_residual(d, ref)

        out[s] = float(min(np.geomspace(s / 20, 2 * s, 41), key=residual))
    return out


def main(before: bool = False) -> None:
    print("== the elastica (large deflection, exact by quadrature; blade.py's chain)")
    from bench.physics import elastica

    for name, (sim, ex) in elastica.elastica_checks().items():
        print(f"  {name:40s} sim {sim:.6f}  exact {ex:.6f}  error {100 * (sim / ex - 1):+.3f} %")
    names = [*TOUCH, "shot_gravity", "wind_gust", "wind_step"]
    every = sorted({s for n in names for s in game.SCENARIOS[n].s})
    if before:
        print("\n== residuals: scenario x stiffness (the term's stiffness = s, strength 0.049 m)")
        stiffness, strength = None, OLD_STRENGTH
    else:
        stiffness, strength = material_stiffness(), STRENGTH
        print("\n== residuals: scenario x stiffness (each material's stiffness refitted, below)")
        print(
            "  the materials' stiffness (reference s -> fitted; an upright blade softened by"
            " its weight, game_fit.gravity_stiffness, where it stands):"
        )
        from bench.physics.game_fit import gravity_stiffness

        print(
            "  "
            + ", ".join(
                f"{s:g} -> {k:.3f}"
                + (f" ({gravity_stiffness(s):.3f})" if gravity_stiffness(s) > 0 else " (buckled)")
                for s, k in sorted(stiffness.items())
            )
        )
    print("| scenario | term | " + " | ".join(f"s = {s:g}" for s in every) + " |")
    print("|---|---|" + "---|" * len(every))
    scores = {}
    for n in names:
        scores[n] = blade_scores(n, stiffness, strength)
        g = game.SCENARIOS[n]
        term = "shot_mode" if g.shot else "touch_spring" if g.path else "wind_mode"
        cells = [f"{100 * scores[n][s]['residual']:.1f} %" if s in scores[n] else "" for s in every]
        print(f"| {n} | {term} | " + " | ".join(cells) + " |")
    worst = max(abs(v["length"]) for sc_ in scores.values() for v in sc_.values())
    print(f"  largest blade length change over these: {100 * worst:.2f} %")
    print(f"  (self-weight buckling below s = {game.buckling_stiffness():.2f} at 0.5 m)")
    print("  bend_blade's floor (the best tip path through its shape; bend_floor):")
    for n in ("pass_by", "walk_through", "running", "wind_gust"):
        print(
            f"    {n}: "
            + " / ".join(f"{100 * v:.1f} %" for v in bend_floor(n).values())
            + " at s = "
            + " / ".join(f"{s:g}" for s in game.SCENARIOS[n].s)
        )
    print("\n== wind steps (calm to aero.U0 at 0.2 s)")
    print("\n".join(step_rows(scores["wind_step"])))
    print(
        "\n== blades of several lengths, one material (s = 4 at 0.5 m, the term's stiffness"
        " its fitted one), gusting wind"
    )
    print("\n".join(length_rows(game.LENGTH_S if stiffness is None else stiffness[game.LENGTH_S])))
    print("\n== calm air and flutter (s = 1)")
    print("\n".join(calm_rows()))
    print("\n== a player above the grass")
    print("\n".join(above_rows()))
    print("\n== shots past the target, above the tips, into a wall (s = 1)")
    print("\n".join(shot_rows()))
    print("\n== cloth: hit from several directions, damping as a material parameter (21 x 21)")
    print("\n".join(cloth_rows()))
    print("\n== a flag on a vertical pole")
    print("\n".join(flag_rows()))
