"""The measuring harness: run any swaygen effect on the reference blade and score it.

An effect (a .sway file, or a small text) is checked and specialised by the compiler; its
displacement IR is evaluated by the IR evaluator (swaygen.ir.evaluate) on the blade's rest
vertices at every frame of a scenario, all frames at once (one row per frame and vertex), with
the scenario's per-frame inputs bound by semantic (time, wind, player_position, ...).

Vertex values of the blade (root at the origin, 21 vertices root to tip, xi = height / L):
the vertex colour is painted from the effect's channel bindings by meaning (CHANNEL_VALUES):
  thesis layout:  loose = xi (0 at the root), flutter_mask = 1 (the thesis touch is masked by
                  green too, so a blade is all "loose edge")
  crysis layout:  edge_flutter = 0, phase = 0 (one blade), bend_stiffness = xi
  uv = (0.5, xi), normal = +z. A meaning not in CHANNEL_VALUES is an error: add it there.
Note: the thesis flutter is sin(... fract(world.z)) ..., zero for a blade at z = 0.

Metric (issue 9): RMS over the window of |tip error|, over the reference's peak |tip offset|;
and the maximum relative change of the blade's polyline length (root to tip).
Free parameters (effect params and scenario knobs) are fitted by Nelder-Mead in log space; an
overall amplitude (the engine's strength, or the painted scale) is solved in closed form.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bench.physics import blade, cloth
from bench.physics import scenarios as sc
from swaygen.compiler import check_file
from swaygen.ir.evaluate import evaluate
from swaygen.ir.nodes import Node
from swaygen.ir.specialize import specialize

ROOT = Path(__file__).resolve().parents[2]
# what each channel meaning holds along the blade, as a function of xi = height / L
CHANNEL_VALUES = {
    "loose": lambda xi: xi,
    "flutter_mask": lambda xi: np.ones_like(xi),
    "edge_flutter": lambda xi: np.zeros_like(xi),
    "phase": lambda xi: np.zeros_like(xi),
    "bend_stiffness": lambda xi: xi,
}


@dataclass
class Probe:
    """A compiled effect's displacement and how its uniforms are bound."""

    node: Node
    uniforms: dict[str, str]  # uniform name -> semantic
    defaults: dict[str, float]  # param name -> default
    channels: dict[str, tuple[str, str]]  # meaning -> (attribute, components)


def load(path: str | Path, text: str | None = None, variant: int = 0) -> Probe:
    """Check an effect file (or text under that name) and specialise its first variant."""
    (effect,) = check_file(path, text)
    var = effect.variants()[variant]
    node = specialize(effect, var)
    uniforms = {u.name: u.semantic for u in effect.uniforms}
    defaults = {
        u.name: float(np.ravel(u.default)[0])
        for u in effect.uniforms
        if u.default is not None and np.size(u.default) == 1
    }
    channels = {c.name: (c.attribute, c.components) for c in effect.channels}
    return Probe(node, uniforms, defaults, channels)


PROBE_TEMPLATE = """import std
effect probe {{
  layout {layout}
  param stiffness: float = 1 in [0.01, 100]
  param touch_radius: float = 0.5 in [0, 10]
  param shot_radius: float = 0.5 in [0, 10]
  param shot_damping: float = 3 in [0, 100]
{params}  input time: float @time
  input wind: vec4 @wind
  input player_position: vec4 @player_position
  input player_movement: vec4 @player_movement
  input shot_position: vec4 @shot_position
  input shot_vector: vec4 @shot_vector
  variants {{ alpha: discard }}
{lets}  displace = {expr}
}}
"""


def probe(expr: str, layout: str = "crysis", params: str = "", lets: str = "") -> Probe:
    """An effect around one displacement expression, with every standard input bound."""
    text = PROBE_TEMPLATE.format(layout=layout, expr=expr, params=params, lets=lets)
    return load(ROOT / "bench/physics/probe.sway", text)


def mesh_values(
    channels: dict[str, tuple[str, str]],
    rest: np.ndarray,
    xi: np.ndarray,
    origin: tuple = (0.0, 0.0, 0.0),
) -> dict:
    """Vertex values of a mesh at rest (world = object space: identity model, the normal +z in
    both), the colour painted from the channel meanings as functions of xi (0 at the anchor, 1
    at the free end); `origin` = the object's pivot (object_origin, world)."""
    color = np.zeros((len(xi), 4))
    color[:, 3] = 1
    for meaning, (attribute, comps) in channels.items():
        if attribute != "color":
            continue  # uv and normal channels read the values below
        if meaning not in CHANNEL_VALUES:
            raise KeyError(f"no mesh value for channel `{meaning}`: add it to CHANNEL_VALUES")
        for c in comps:
            color[:, "xyzw".index(c)] = CHANNEL_VALUES[meaning](xi)
    return {
        "world": rest,
        "position": rest,
        "normal": np.tile([0.0, 0, 1], (len(xi), 1)),
        "world_normal": np.tile([0.0, 0, 1], (len(xi), 1)),
        "object_origin": np.tile(np.asarray(origin, float), (len(xi), 1)),
        "color": color,
        "uv": np.stack([np.full_like(xi, 0.5), xi], 1),
    }


def vertex_values(channels: dict[str, tuple[str, str]], root: tuple = (0.0, 0.0, 0.0)) -> dict:
    """The blade's rest vertices (root at `root`), painted from the channel meanings."""
    rest = blade.rest_vertices() + np.asarray(root)
    return mesh_values(channels, rest, np.linspace(0, 1, blade.N + 1), root)


def displacement(p: Probe, inputs: dict, params: dict[str, float], vertex: dict) -> np.ndarray:
    """The effect's displacement at every frame and vertex, (F, V, 3)."""
    f = len(inputs["time"])
    v = len(vertex["world"])
    rows = {k: np.repeat(a[None], f, 0).reshape(f * v, -1) for k, a in vertex.items()}
    uni = {}
    for name, sem in p.uniforms.items():
        if sem in inputs:
            a = np.asarray(inputs[sem], float).reshape(f, -1)
            uni[name] = np.repeat(a, v, 0)  # one row per frame and vertex
        elif name in params or name in p.defaults:
            uni[name] = np.float64(params.get(name, p.defaults.get(name)))
    out = evaluate(p.node, uni, rows, per_row=True)
    return out.reshape(f, v, 3)


# ---- scoring ----


@dataclass
class Score:
    residual: float  # RMS |tip error| / peak |reference tip offset|
    length_change: float  # max relative change of blade length (signed, the largest |.|)
    params: dict[str, float]  # the given and the fitted values (amplitude included)
    tip: np.ndarray  # the term's tip displacement over the window (F, 3)


def tip_residual(term_tip: np.ndarray, ref_tip: np.ndarray) -> float:
    err = np.linalg.norm(term_tip - ref_tip, axis=-1)
    return float(np.sqrt(np.mean(err**2)) / np.linalg.norm(ref_tip, axis=-1).max())


def length_change(vertices: np.ndarray) -> float:
    """The largest relative change of the polyline length (signed), vertices (F, V, 3)."""
    rel = blade.blade_length(vertices) / blade.L - 1
    return float(rel[np.abs(rel).argmax()])


@dataclass
class Target:
    """What a term is scored against: the reference's tip (or hit point) over the window, the
    mesh's rest vertices and the scenario whose per-frame inputs the term sees."""

    scenario: str  # the name scenarios.frame_inputs knows
    t: np.ndarray  # (F,) frame times
    ref_tip: np.ndarray  # (F, 3) the reference's tip (hit point) offset
    rest: np.ndarray  # (V, 3) rest vertices (world)
    xi: np.ndarray  # (V,) 0 at the anchor, 1 at the free end: what the channels paint
    tip: int  # which vertex is compared
    polyline: bool  # a blade: report its length change


def blade_target(
    scenario: str, s: float, run: blade.Run | None = None, root: tuple = (0.0, 0.0, 0.0)
) -> Target:
    run = sc.reference(scenario) if run is None else run
    b = int(np.argmin(np.abs(run.s - s)))
    assert abs(run.s[b] - s) < 1e-9, f"no reference run at s = {s}"
    idx = sc.window_frames(run, sc.SCENARIOS[scenario].window)
    rest = blade.rest_vertices() + np.asarray(root)
    xi = np.linspace(0, 1, blade.N + 1)
    return Target(scenario, run.t[idx], run.tip()[idx, b], rest, xi, blade.N, True)


def cloth_target(k: float = cloth.K_CLOTH, m: int | None = None) -> Target:
    """The cloth hit: the hit point (the sheet's centre) over the first 3 s (hit at 0.2 s),
    from the settled sheet (t = 0): the mesh an engine has is the sheet hanging at rest, so its
    static sag under gravity (1.2 / 0.3 / 0.08 mm at k = 250 / 1000 / 4000 N/m) is no term's.
    `m` nodes per side: by default the converged grid (resolution.CONVERGED_M, 61 x 61: the
    same sheet on 81 x 81 is 2.2-3.3 % from it, where the 21 x 21 grid is 7.3-11.9 % off);
    cloth.M (21) is cloth.py's own run. The term is evaluated on the 21 x 21 mesh either way:
    it sees only the hit point, which both grids have."""
    from bench.physics import resolution  # it imports this module

    m = resolution.CONVERGED_M if m is None else m
    run = cloth.reference()
    b = int(np.argmin(np.abs(run.k - k)))
    assert abs(run.k[b] - k) < 1e-9, f"no cloth run at k = {k}"
    idx = np.nonzero(run.t < sc.WINDOW - 1e-9)[0]
    rest = cloth.rest_grid().reshape(-1, 3)
    xi = 1 - rest[:, 1] / cloth.SIZE  # 0 along the pinned top edge, 1 at the bottom
    c = cloth.M // 2
    if m == cloth.M:
        hit = run.centre()[:, b]
        hit = (hit - hit[0])[idx]
    else:
        hit = resolution.cached_hit_point(m, tuple(float(x) for x in run.k))[:, b]
    return Target("cloth", run.t[idx], hit, rest, xi, c * cloth.M + c, False)


def score(
    p: Probe,
    scenario: str | Target,
    s: float,
    fit: dict[str, tuple[float, float]] | None = None,
    params: dict[str, float] | None = None,
    amplitude: bool = True,
) -> Score:
    """Score an effect in a scenario ('wind', 'touch', 'shot', or a Target such as
    cloth_target()) with its stiffness param at s. `fit` maps free parameters (effect params or
    the scenario's knobs, see scenarios.frame_inputs) to their search box (fitted in log
    space); `amplitude` scales the whole displacement by its least-squares best factor."""
    tg = blade_target(scenario, s) if isinstance(scenario, str) else scenario
    every = mesh_values(p.channels, tg.rest, tg.xi)
    # vertices are independent: the fit needs only the tip; the length needs them all
    only_tip = {k: v[tg.tip : tg.tip + 1] for k, v in every.items()}
    base = {"stiffness": s, **(params or {})}
    knob_names = {"wind_scale", "shot_scale", "shot_hold"}

    def evaluate(
        values: dict[str, float], vertex: dict = only_tip
    ) -> tuple[float, float, np.ndarray, np.ndarray]:
        knobs = {k: v for k, v in values.items() if k in knob_names}
        inputs = sc.frame_inputs(tg.scenario, tg.t, knobs)
        d = displacement(p, inputs, values, vertex)
        tip = d[:, tg.tip if vertex is every else 0]
        a = 1.0
        if amplitude:
            den = float(np.sum(tip * tip))
            a = float(np.sum(tip * tg.ref_tip)) / den if den > 0 else 0.0
        return tip_residual(a * tip, tg.ref_tip), a, a * tip, a * d

    names = list(fit or {})
    if names:
        lo = np.log([fit[k][0] for k in names])
        hi = np.log([fit[k][1] for k in names])

        def cost(z: np.ndarray) -> float:
            z = np.clip(z, lo, hi)
            return evaluate({**base, **dict(zip(names, np.exp(z), strict=True))})[0]

        z = nelder_mead(cost, grid_start(cost, lo, hi), lo, hi)
        base = {**base, **dict(zip(names, np.exp(np.clip(z, lo, hi)), strict=True))}
    res, a, tip, d = evaluate(base, every if tg.polyline else only_tip)
    fitted = {k: float(base[k]) for k in [*(params or {}), *names]}
    if amplitude:
        fitted["amplitude"] = a
    lc = length_change(tg.rest[None] - tg.rest[0] + d) if tg.polyline else float("nan")
    return Score(res, lc, fitted, tip)


def grid_start(cost, lo: np.ndarray, hi: np.ndarray, n: int = 5) -> np.ndarray:
    """The best point of a coarse grid (n per axis, at most 125 points) to start from."""
    axes = [np.linspace(a, b, n) for a, b in zip(lo, hi, strict=True)]
    pts = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, len(lo))
    return pts[int(np.argmin([cost(z) for z in pts]))]


def nelder_mead(
    cost, x0: np.ndarray, lo: np.ndarray, hi: np.ndarray, iters: int = 120
) -> np.ndarray:
    """A plain Nelder-Mead simplex (reflect, expand, contract, shrink) inside a box."""
    d = len(x0)
    step = (hi - lo) / 8
    simplex = [x0] + [x0 + step * np.eye(d)[i] for i in range(d)]
    f = [cost(x) for x in simplex]
    for _ in range(iters):
        order = np.argsort(f)
        simplex = [simplex[i] for i in order]
        f = [f[i] for i in order]
        if f[-1] - f[0] < 1e-6:
            break
        centre = np.mean(simplex[:-1], axis=0)
        xr = centre + (centre - simplex[-1])
        fr = cost(xr)
        if fr < f[0]:
            xe = centre + 2 * (centre - simplex[-1])
            fe = cost(xe)
            simplex[-1], f[-1] = (xe, fe) if fe < fr else (xr, fr)
        elif fr < f[-2]:
            simplex[-1], f[-1] = xr, fr
        else:
            xc = centre + 0.5 * (simplex[-1] - centre)
            fc = cost(xc)
            if fc < f[-1]:
                simplex[-1], f[-1] = xc, fc
            else:
                simplex = [simplex[0] + 0.5 * (x - simplex[0]) for x in simplex]
                f = [f[0]] + [cost(x) for x in simplex[1:]]
    return simplex[int(np.argmin(f))]


# ---- gain and lag of a wind term against the gust frequency ----


def wind_gain(p: Probe, s: float, hz: float, hz_low: float = 0.05) -> tuple[float, float]:
    """A term's amplitude at the gust frequency hz over its amplitude at hz_low, and its phase
    lag (rad) behind the gust, from the tip's x offset over 20 gust periods (the term sees
    wind.w = 2 pi hz, the gust's angular speed)."""
    vertex = vertex_values(p.channels)
    out = []
    for f in (hz_low, hz):
        t = np.arange(0, 20 / f, 1 / (f * 50))
        inputs = sc.frame_inputs("wind", t)
        inputs["wind"][:, 3] = 2 * np.pi * f
        tip = displacement(p, inputs, {"stiffness": s}, vertex)[:, -1, 0]
        out.append(sc.harmonic(t, tip, f))
    a_low, a = out
    # the gust is + sin(w t): Re(A e^{iwt}) with A = -i |A| is a sin in phase, so the lag is
    # -(arg A - arg(-i))
    lag = -(np.angle(a) - np.angle(-1j))
    return abs(a) / abs(a_low) if abs(a_low) > 0 else float("nan"), float(
        np.angle(np.exp(1j * lag))
    )
