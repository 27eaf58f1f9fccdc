"""Refit the calibrated blade terms and the materials' stiffness on the game reference (issue 24,
item 3), all at once: one set of term constants for every scenario and stiffness, one stiffness
per material for every scenario it is in.

    PYTHONPATH=src python -m bench.physics.game_fit        # prints the refit constants

What is fitted, and why so:
- **Each material's stiffness** (the `stiffness` param a preset sets), jointly over the gusting
  wind and the shot on a blade with its weight. The reference blade carries its own weight; an
  upright column under its weight is softer than its bending stiffness says (its first mode's
  w^2 falls as 1 - q L^3 / (EI 7.837), Greenhill's load), and no term knows the blade's mass. So
  a material simulated at s gets the stiffness that moves like it: the fit finds s - 0.34 at
  0.5 m for every s from 0.5 to 8 (`gravity_stiffness` is that law: s (1 - gamma / 7.837),
  gamma = q L^3 / EI).
- **wind_mode's four constants**, jointly with the stiffnesses above, over the gust at
  s = 0.5 ... 8: the air's damping of the blade's own motion (quadratic drag on the relative
  wind adds C_Q U / (rho A), 2.3 s^-1 at the mean wind, going as the wind's speed, i.e. the
  square root of its strength), the large-deflection stiffening, and the unloading of a leaning
  blade (pressure drag falls as cos^2 of the lean), of its mean offset and of its gust.
- **touch_spring's twelve constants**, the stiffnesses held, over the pass-by, walking through
  and running (weight 1) and standing beside and stopping (weight 1/4; not turning, which a
  stateless term cannot follow: it restarts the walk) at s = 0.5 ... 4, the player the
  reference's sphere (radius 0.25 m, friction 0.3): the release (its carry by a square walk,
  its base, its stiffness power), where the lean peaks, the ring's share, its fling by the
  body's speed and its stiffness power, the lean's gain and stiffness power, the lean's turn
  from the heading (start, span) and the ring's. Its structure was found by prototypes of the
  term with its constants as params (a slide back after the peak and a fixed release point,
  as issue 9's term had, came out at 0; a split of the lean and ring directions, a release
  slipping off a stiff blade on an oblique touch and a ring amplitude by stiffness each gained
  under 0.5 point and were left out).

std.sway's own source is read, its constants made params by pattern (as cloth_fit.py does), so
the fit runs the shipped term; copy the printed constants into std.sway by hand.
"""

from __future__ import annotations

import re

import numpy as np

from bench.physics import blade, game
from bench.physics import calibrated as C
from bench.physics import game_report as G
from bench.physics import scenarios as sc
from bench.physics import terms as T

NUM = r"(-?\d+(?:\.\d+)?)"
WIND_CONSTANTS = {
    "k_stiffen": rf"\(1 \+ {NUM} \* u \* u\);\n  let sigma",
    "k_air": rf"let sigma = 1 \+ {NUM} \*",
    "k_unload": rf"1 / \(1 \+ {NUM} \* u \* u\)",
    "k_unload_gust": rf"sin\(ph\)\) / \(1 \+ {NUM} \* u \* u\)",
}
TOUCH_CONSTANTS = {
    "k_carry": rf"let rel = \({NUM} \* sq",
    "k_release": rf"\* sq \* sq - {NUM}\)",
    "k_release_s": rf"pow\(sm, {NUM}\);\n  let span",
    "k_peak": rf"\(1 - {NUM} \* sq\)",
    "k_ring": rf"let ring = {NUM} \*",
    "k_fling": rf"\(1 \+ {NUM} \* speed\)",
    "k_ring_s": rf"\* pow\(sm, {NUM}\) \* exp",
    "k_gain": rf"let a = {NUM} \*",
    "k_exp": rf"max\(radius - b, 0\) \* pow\(sm, {NUM}\)",
    "k_turn0": rf"select\(touching, {NUM} \+",
    "k_turn": rf"\+ {NUM} \* saturate\(\(u \+ h\) / span\)",
    "k_turn_ring": rf"span\), {NUM}\);",
}
WIND_S = (0.5, 1.0, 2.0, 4.0, 8.0)  # materials that stand under their weight at 0.5 m
TOUCH_MAIN = ("pass_by", "walk_through", "running")
TOUCH_OTHER = ("stand_beside", "stopping")  # turning: a stateless term restarts the walk
STRENGTH = C.WIND_STRENGTH  # the reference's mean wind: 0.05 m at s = 1 without weight
GREENHILL = game.GREENHILL


def term(name: str, constants: dict[str, str]) -> tuple[str, dict[str, float]]:
    """The term's source as std.sway has it, and its fitted constants."""
    std = (T.ROOT / "src/swaygen/stdlib/std.sway").read_text()
    m = re.search(rf"^term {name}\(.*?^\}}$", std, flags=re.M | re.S)
    assert m, f"std.sway no longer defines {name}"
    values = {}
    for key, pattern in constants.items():
        found = re.findall(pattern, m.group(0))
        assert len(found) == 1, f"{name} has {pattern!r} {len(found)} times, not once"
        values[key] = float(found[0])
    return m.group(0), values


def fit_source(name: str, constants: dict[str, str]) -> str:
    """The term renamed NAME_fit, its constants read from params of their names."""
    src, _ = term(name, constants)
    src = src.replace(f"term {name}(", f"term {name}_fit(", 1)
    extra = ", ".join(f"{key}: float" for key in constants)
    src = src.replace(") -> vec3 {", f", {extra}) -> vec3 {{", 1)
    for key, pattern in constants.items():
        src = re.sub(pattern, lambda mt, k=key: mt.group(0).replace(mt.group(1), k, 1), src)
    return src


def fit_probe(name: str, constants: dict[str, str], call: str) -> T.Probe:
    """A probe of bend_blade(NAME_fit(...)) at the blade's tip vertex."""
    params = C.PARAMS + "".join(f"  param {k}: float = 1\n" for k in constants)
    args = ", ".join(constants)
    text = T.PROBE_TEMPLATE.format(
        layout="crysis",
        params=params,
        lets="",
        expr=f"bend_blade({name}_fit({call}, {args}), bend_stiffness, blade_length)",
    )
    text = text.replace("import std\n", "import std\n" + fit_source(name, constants) + "\n", 1)
    return T.load(T.ROOT / "bench/physics/probe.sway", text)


class Scenario:
    """A game scenario's inputs and the reference's tip offsets (per s), at the tip vertex."""

    def __init__(self, name: str, strength: float = STRENGTH):
        g = game.SCENARIOS[name]
        r, rest = game.run(name)
        if g.path is not None and g.path.kind == "step_in":
            rest = np.broadcast_to(blade.rest_nodes(), rest.shape)
        idx = sc.window_frames(r, g.window)
        self.g, self.t = g, r.t[idx]
        self.probe, self.params = G.probe_for(g)
        self.inputs = G.inputs(g, self.t, strength)
        self.ref = {float(s): r.x[idx, b, -1] - rest[b, -1] for b, s in enumerate(r.s)}

    def residual(self, s: float, params: dict, probe: T.Probe | None = None) -> float:
        p = self.probe if probe is None else probe
        tip = T.mesh_values(p.channels, blade.rest_vertices()[-1:], np.ones(1))
        d = T.displacement(p, self.inputs, {**self.params, **params}, tip)[:, 0]
        return T.tip_residual(d, self.ref[s])


def gravity_stiffness(s: float, length: float = blade.L, rho_a: float = blade.RHO_A) -> float:
    """The stiffness a term is given for a material simulated at s whose blades are `length` m
    and rho_a kg/m: s (1 - gamma / 7.837), gamma = rho_a g length^3 / (s EI0) (an upright blade
    softened by its weight; Greenhill's column buckles at gamma = 7.837)."""
    gamma = rho_a * game.G * length**3 / (s * blade.EI0)
    return s * (1 - gamma / GREENHILL)


def stiffness_fit(wind: Scenario, shot: Scenario, s: float, probe: T.Probe | None = None):
    """The material's stiffness at reference s: the RMS of its wind and shot residuals
    minimised over log stiffness in [s / 20, 2 s] (a grid, then Nelder-Mead)."""
    lo, hi = np.log([s / 20]), np.log([2 * s])

    def cost(z: np.ndarray) -> float:
        k = float(np.exp(np.clip(z, lo, hi))[0])
        r = [wind.residual(s, {"stiffness": k}, probe)]
        if s in shot.ref:
            r.append(shot.residual(s, {"stiffness": k}))
        return float(np.sqrt(np.mean(np.square(r))))

    z = T.nelder_mead(cost, T.grid_start(cost, lo, hi, n=9), lo, hi, iters=60)
    return float(np.exp(np.clip(z, lo, hi))[0])


def fit_wind() -> tuple[dict[str, float], dict[float, float]]:
    """wind_mode's constants and the materials' stiffnesses, jointly."""
    _, start = term("wind_mode", WIND_CONSTANTS)
    p = fit_probe(
        "wind_mode", WIND_CONSTANTS, "wind, stiffness, time, gust, blade_length, gust_speed"
    )
    wind, shot = Scenario("wind_gust"), Scenario("shot_gravity")
    names = list(WIND_CONSTANTS)
    x0 = np.log([*start.values(), *(gravity_stiffness(s) for s in WIND_S)])
    lo = x0 - np.log(8)
    hi = x0 + np.log(8)

    def unpack(z: np.ndarray) -> tuple[dict[str, float], np.ndarray]:
        v = np.exp(np.clip(z, lo, hi))
        return dict(zip(names, v[: len(names)], strict=True)), v[len(names) :]

    def cost(z: np.ndarray) -> float:
        k, st = unpack(z)
        r = []
        for s, x in zip(WIND_S, st, strict=True):
            r.append(wind.residual(s, {**k, "stiffness": x}, p))
            if s in shot.ref:
                r.append(shot.residual(s, {"stiffness": x}))
        return float(np.sqrt(np.mean(np.square(r))))

    z = T.nelder_mead(cost, x0, lo, hi, iters=400)
    z = T.nelder_mead(cost, z, lo, hi, iters=400)
    k, st = unpack(z)
    return k, dict(zip(WIND_S, map(float, st), strict=True))


def fit_touch(stiffness: dict[float, float]) -> dict[str, float]:
    """touch_spring's constants, the materials' stiffnesses held."""
    _, start = term("touch_spring", TOUCH_CONSTANTS)
    p = fit_probe(
        "touch_spring",
        TOUCH_CONSTANTS,
        "player_position, player_movement, touch_radius, stiffness, blade_length",
    )
    runs = {n: Scenario(n) for n in (*TOUCH_MAIN, *TOUCH_OTHER)}
    names = list(TOUCH_CONSTANTS)
    x0 = np.array(list(start.values()))
    # the box (in the order of TOUCH_CONSTANTS)
    lo = np.array([0.0, -2.0, -1.0, -1.0, 0.05, -0.2, -1.0, 0.5, -1.0, 0.0, -1.0, 0.0])
    hi = np.array([5.0, 0.5, 1.0, 0.9, 2.0, 3.0, 1.0, 10.0, 0.3, 1.5, 1.5, 1.5])

    def cost(z: np.ndarray) -> float:
        k = dict(zip(names, np.clip(z, lo, hi), strict=True))
        total, weight = 0.0, 0.0
        for n, run in runs.items():
            w = 1.0 if n in TOUCH_MAIN else 0.25
            for s in game.GAME_S:
                total += w * run.residual(s, {**k, "stiffness": stiffness[s]}, p) ** 2
                weight += w
        return float(np.sqrt(total / weight))

    z = T.nelder_mead(cost, x0, lo, hi, iters=500)
    z = T.nelder_mead(cost, z, lo, hi, iters=500)
    return dict(zip(names, map(float, np.clip(z, lo, hi)), strict=True))


def main() -> None:
    k, st = fit_wind()
    print("wind_mode: " + ", ".join(f"{n} {v:.4g}" for n, v in k.items()))
    print(
        "materials' stiffness (reference s -> fitted; gravity_stiffness): "
        + ", ".join(f"{s:g} -> {x:.3f} ({gravity_stiffness(s):.3f})" for s, x in st.items())
    )
    touch = fit_touch(st)
    print("touch_spring: " + ", ".join(f"{n} {v:.4g}" for n, v in touch.items()))


if __name__ == "__main__":
    main()
