"""Fitted presets: the calibrated terms' material values for grass, a bush and a branch against
the game reference (issue 24, game_rows), and, as issue 9 fitted them, for grass, a bush, a
branch and a hanging cloth against bench/physics' first reference (rows).

    PYTHONPATH=src python -m bench.physics presets            # the game reference's
    PYTHONPATH=src python -m bench.physics presets --before   # issue 9's

What is simulated. The beam equation rho A x'' = -EI x'''' + q is similar under scaling: a
blade lam times longer, with EI / (rho A) lam^4 times larger, moves as the reference blade at
the same stiffness s with every length (and the load per mass) lam times larger, the air
damping and the gust's clock unchanged. So
  grass  = the reference blade itself: 0.5 m, s = 1 (first mode 1.49 Hz);
  bush   = a 1 m stem (lam = 2) at s = 2 (2.11 Hz): the reference blade at s = 2, doubled;
  branch = a 2 m branch (lam = 4) at s = 8 (4.23 Hz): the reference blade at s = 8, x4;
and the terms are scale-covariant (tests/test_calibrated_terms.py checks it: the lengths and
the wind's strength x lam give the displacement x lam), so each preset is scored in the
reference's frame and its lengths scaled afterwards. The player of the pass-by does not scale
(a 0.25 m sphere): the bush's pass-by is the reference's at s = 2, i.e. a player of radius
0.5 m, centre 0.8 m up, 0.24 m beside the stem; a branch is not walked through.
The hanging cloth is the reference sheet at k = 1000 N/m (0.2 kg/m^2).

Fitted, per preset: the stiffness s and the wind's strength (the static tip offset, m),
jointly over the wind (at the preset's s) and the shot (and the pass-by for grass and the
bush), through bend_blade, nothing else free: the shot's strength is the reference kick over
the modal mass and the player's reach its radius. The cloth: its stretch and the hit's size,
fitted at k = 1000 N/m (the physical values are 5000 m^2/s^2 and 0.045 m).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bench.physics import blade, cloth
from bench.physics import calibrated as C
from bench.physics import scenarios as sc
from bench.physics import terms as T


@dataclass(frozen=True)
class Preset:
    name: str
    scale: float  # lam: lengths over the reference blade's
    s: float  # the reference stiffness it is simulated at
    touch: bool  # is it walked through


PRESETS = (
    Preset("grass", 1.0, 1.0, True),
    Preset("bush", 2.0, 2.0, True),
    Preset("branch", 4.0, 8.0, False),
)


def wind_reference(s: float) -> sc.Run:
    """The reference's wind runs where they have s, else a run of its own (cached)."""
    return sc.reference("wind") if s in sc.WIND.s else sc.wind_run(s=(s,))


def blade_scores(pr: Preset, s: float, strength: float) -> dict[str, T.Score]:
    """The preset's residuals at the term's stiffness s and wind strength (reference frame)."""
    out = {
        "wind": T.score(
            C.wind_mode_probe(),
            T.blade_target("wind", pr.s, wind_reference(pr.s)),
            s,
            params={"wind_scale": strength},
            amplitude=False,
        ),
        "shot": T.score(
            C.shot_probe(), T.blade_target("shot", pr.s), s, params=C.SHOT_PARAMS, amplitude=False
        ),
    }
    if pr.touch:
        out["touch"] = T.score(
            C.touch_spring_probe(),
            T.blade_target("touch", pr.s),
            s,
            params=C.TOUCH_PARAMS,
            amplitude=False,
        )
    return out


def fit_blade(pr: Preset) -> tuple[float, float, dict[str, T.Score]]:
    """(stiffness, wind strength in the reference frame, scores): the RMS of the preset's
    residuals minimised over log s in [s/4, 4 s] and log strength in [0.01, 0.2] m."""
    lo = np.log([pr.s / 4, 0.01])
    hi = np.log([pr.s * 4, 0.2])

    def cost(z: np.ndarray) -> float:
        s, w = np.exp(np.clip(z, lo, hi))
        r = [x.residual for x in blade_scores(pr, s, w).values()]
        return float(np.sqrt(np.mean(np.square(r))))

    z = np.exp(np.clip(T.nelder_mead(cost, np.log([pr.s, 0.05]), lo, hi, iters=60), lo, hi))
    return float(z[0]), float(z[1]), blade_scores(pr, float(z[0]), float(z[1]))


def fit_cloth(k: float = 1000.0, m: int | None = None) -> tuple[float, float, float, float]:
    """(stretch, hit size, residual fitted, residual at the physical values) at spring k,
    against the m x m sheet (default: the converged one; cloth.M needs only cloth.py's run)."""
    tg = T.cloth_target(k, m)
    p = C.cloth_probe()
    physical = T.score(p, tg, 1.0, params=C.cloth_params(k), amplitude=False)
    lo, hi = np.log([500.0, 0.015]), np.log([50000.0, 0.15])

    def cost(z: np.ndarray) -> float:
        st, hit = np.exp(np.clip(z, lo, hi))
        params = {"shot_scale": C.CLOTH_KICK, "stretch": st, "hit_size": hit}
        return T.score(p, tg, 1.0, params=params, amplitude=False).residual

    # from the physical values: the residual is rugged (the ringing's phase) far from them
    start = np.log([k / cloth.DENSITY, C.HIT_SIZE])
    st, hit = np.exp(np.clip(T.nelder_mead(cost, start, lo, hi, iters=60), lo, hi))
    return float(st), float(hit), cost(np.log([st, hit])), physical.residual


def rows() -> list[tuple[str, str, str]]:
    """(preset, fitted params, residuals) as the rows of docs/calibration.md's presets table."""
    out = []
    for pr in PRESETS:
        s, w, scores = fit_blade(pr)
        length = C.LEN * pr.scale
        hz = 1.494 * np.sqrt(s)
        params = (
            f"stiffness {s:.2f} ({hz:.2f} Hz), blade_length {length:g} m,"
            f" wind strength {w * pr.scale:.3f} m, gust_speed 5 m/s"
            + (f", touch_radius {C.TOUCH_RADIUS * pr.scale:g} m" if pr.touch else "")
            + f", shot_radius {pr.scale:g} m"
        )
        res = ", ".join(f"{k} {100 * v.residual:.1f} %" for k, v in scores.items())
        lc = max(abs(v.length_change) for v in scores.values())
        out.append(
            (
                f"{pr.name} ({length:g} m, simulated: reference at s = {pr.s:g}, x{pr.scale:g})",
                params,
                f"{res}; length within {100 * lc:.2f} %",
            )
        )
    st, hit, r, phys = fit_cloth()
    out.append(
        (
            f"hanging cloth (1 x 1 m, {cloth.DENSITY} kg/m^2, k = 1000 N/m)",
            f"hang 1 m, width 1 m, stretch {st:.0f} m^2/s^2, hit_size {hit:.3f} m",
            f"hit {100 * r:.1f} % (at the physical 5000 m^2/s^2, {C.HIT_SIZE:.3f} m:"
            f" {100 * phys:.1f} %)",
        )
    )
    return out


def game_rows() -> list[tuple[str, str, str]]:
    """(preset, parameters, residuals) against the game reference (issue 24): each blade
    preset's stiffness is the upright blade softened by its weight. Grass is the reference blade
    (0.5 m, s = 1), its stiffness fitted over the gust and the shot (game_report's materials)
    and scored on every game scenario at s = 1. The bush and the branch keep their beam
    similarity (a 1 m stem of 32 EI0, a 2 m branch of 2048 EI0, 2 g/m), which gravity breaks
    (q L^3 / EI goes as 1 / lam at the same s), so their stiffness is derived by the law the
    fit confirms (game_fit.gravity_stiffness: s (1 - gamma / 7.837), within 0.02 of every
    fitted material from s = 0.5 to 8), not simulated."""
    from bench.physics import game
    from bench.physics import game_report as G
    from bench.physics.game_fit import GREENHILL

    stiffness = G.material_stiffness()
    names = ("wind_gust", "wind_step", "shot_gravity", "pass_by", "walk_through", "running")
    scores = {n: G.blade_scores(n, stiffness)[1.0] for n in names}
    res = ", ".join(f"{n} {100 * v['residual']:.1f} %" for n, v in scores.items())
    lc = max(abs(v["length"]) for v in scores.values())
    out = [
        (
            "grass (0.5 m, 2 g/m, s = 1: the reference blade with its weight)",
            f"stiffness {stiffness[1.0]:.3f}, blade_length 0.5 m, wind strength"
            f" {G.STRENGTH:g} m (the reference's mean wind), touch_radius {C.TOUCH_RADIUS:g} m,"
            " shot_radius 1 m",
            f"{res}; length within {100 * lc:.2f} %",
        )
    ]
    for pr in PRESETS[1:]:
        gamma = blade.RHO_A * game.G * blade.L**3 / (pr.s * blade.EI0) / pr.scale
        k = pr.s * (1 - gamma / GREENHILL)
        length = C.LEN * pr.scale
        out.append(
            (
                f"{pr.name} ({length:g} m, the reference at s = {pr.s:g} x{pr.scale:g} by beam"
                f" similarity, q L^3 / EI = {gamma:.3f})",
                f"stiffness {k:.3f} (derived), blade_length {length:g} m, wind strength"
                f" {G.STRENGTH * pr.scale:g} m"
                + (f", touch_radius {C.TOUCH_RADIUS * pr.scale:g} m" if pr.touch else "")
                + f", shot_radius {pr.scale:g} m",
                "not simulated with its weight (see above)",
            )
        )
    return out


def main(before: bool = False) -> None:
    print("| preset | fitted parameters | residuals |")
    print("|---|---|---|")
    for row in rows() if before else game_rows():
        print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
