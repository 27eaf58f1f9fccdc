"""Benchmark: the calibrated terms' two quality tiers (issue 25), side by side.

    PYTHONPATH=src python bench/quality_tiers.py

For each calibrated term (as bench/physics/calibrated.py feeds it: through bend_blade where it
gives a tip offset), the full tier and the cheap one (the same effect with `variants { quality:
cheap }`, so every call of a term that has a cheap form is that form, bend_blade's included):
IR operations of the specialised displacement, SPIR-V instructions in function bodies of the
standalone HLSL's vertex stage after `spirv-opt -O` (swaygen.validate.cost, what the manifest's
`cost` and `swaygen explain` give), against the thesis term's (spec/thesis/), and the tip
residual on the bench/physics reference per stiffness (cloth: per spring stiffness k), with the
reference's own inputs (nothing fitted), and the blade's length change. It reads the cached
reference runs in bench/physics/.cache (minutes to recompute without them). Then the same
tiers on issue 24's game reference (the blade's weight, quadratic drag, friction), each
material's stiffness refitted (`python -m bench.physics --game`): the gust, the pass-by,
walking through, running and the shot, per stiffness.
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(ROOT))

from bench.physics import calibrated as C  # noqa: E402
from bench.physics import cloth  # noqa: E402
from bench.physics import scenarios as sc  # noqa: E402
from bench.physics import terms as T  # noqa: E402
from swaygen.compiler import compile_file  # noqa: E402
from swaygen.validate import cost  # noqa: E402

TIERS = ("full", "cheap")
WIND = (
    "bend_blade(wind_mode(wind, stiffness, time, gust, blade_length, gust_speed),"
    " bend_stiffness, blade_length)"
)
# term -> (layout, expression, thesis spec it is compared with)
CASES = {
    "wind_mode": ("crysis", WIND, "wind"),
    "touch_spring": ("crysis", C.TOUCH_SPRING, "touch"),
    "shot_mode": ("crysis", C.SHOT_MODE, "shot"),
    "shot_ray": ("crysis", C.SHOT_RAY, "shot"),
    "cloth_mode": ("thesis", C.CLOTH_MODE, "shot"),
}


def effect_text(layout: str, expr: str, tier: str) -> str:
    """bench/physics's probe effect around `expr`, compiled at one quality tier."""
    text = T.PROBE_TEMPLATE.format(layout=layout, expr=expr, params=C.PARAMS, lets="")
    return text.replace(
        "variants { alpha: discard }", f"variants {{ alpha: discard quality: {tier} }}"
    )


def probe(layout: str, expr: str, tier: str) -> T.Probe:
    return T.load(ROOT / "bench/physics/probe.sway", effect_text(layout, expr, tier))


def vertex_instructions(path: Path, text: str | None = None) -> int:
    (ce,) = compile_file(path, targets=["hlsl"], text=text)
    module = ce.variants[0].files["hlsl"]["module"][1]
    return cost.program_cost(module)["vertex"].instructions


def residuals(term: str, p: T.Probe) -> list[tuple[str, float, float]]:
    """(stiffness, tip residual, length change) per reference run, the reference's inputs."""
    if term == "wind_mode":
        params = {"wind_scale": C.WIND_STRENGTH}
        return [
            (f"s={s:g}", r.residual, r.length_change)
            for s in (1.0, 0.2, 0.1, 8.0)
            for r in [T.score(p, "wind", s, params=params, amplitude=False)]
        ]
    if term == "touch_spring":
        run = sc.reference("touch")
        return [
            (f"s={s:g}", r.residual, r.length_change)
            for s in run.s
            for r in [T.score(p, "touch", s, params=C.TOUCH_PARAMS, amplitude=False)]
        ]
    if term in ("shot_mode", "shot_ray"):
        run = sc.reference("shot")
        target = C.ray_target if term == "shot_ray" else (lambda s: T.blade_target("shot", s))
        return [
            (f"s={s:g}", r.residual, r.length_change)
            for s in run.s
            for r in [T.score(p, target(s), s, params=C.SHOT_PARAMS, amplitude=False)]
        ]
    run = cloth.reference()
    return [
        (f"k={k:g}", r.residual, float("nan"))
        for k in run.k
        for r in [T.score(p, T.cloth_target(k), 1.0, params=C.cloth_params(k), amplitude=False)]
    ]


def main() -> None:
    thesis = {
        name: vertex_instructions(ROOT / f"spec/thesis/{name}.sway")
        for name in ("wind", "touch", "shot")
    }
    print("thesis vertex stage, SPIR-V instructions (function bodies, spirv-opt -O): ")
    print("  " + ", ".join(f"{k} {v}" for k, v in thesis.items()))
    print()
    print(
        f"{'term':<13} {'tier':<6} {'IR ops':>6} {'SPIR-V':>6} {'x thesis':>8}  "
        "tip residual (length change) per stiffness"
    )
    for term, (layout, expr, base) in CASES.items():
        for tier in TIERS:
            p = probe(layout, expr, tier)
            text = effect_text(layout, expr, tier)
            n = vertex_instructions(ROOT / "bench/physics/probe.sway", text)
            rows = residuals(term, p)
            figures = "  ".join(
                f"{s} {100 * r:.1f} %" + ("" if lc != lc else f" ({100 * lc:+.1f} %)")
                for s, r, lc in rows
            )
            print(
                f"{term:<13} {tier:<6} {C.ir_ops(p):>6} {n:>6} {n / thesis[base]:>7.2f}x  {figures}"
            )
    print("\ngame reference (python -m bench.physics --game), tip residual per stiffness:")
    print("\n".join(game_rows()))


GAME = {
    "wind_mode": ("wind_gust",),
    "touch_spring": ("pass_by", "walk_through", "running"),
    "shot_mode": ("shot_gravity",),
}


def game_rows() -> list[str]:
    """The tiers' residuals on the game reference, the materials' stiffness refitted (for the
    full forms: game_report.material_stiffness)."""
    from bench.physics import game_report as G

    stiffness = G.material_stiffness()
    rows = []
    for term, names in GAME.items():
        layout, expr, _ = CASES[term]
        for tier in TIERS:
            p = probe(layout, expr, tier)
            cells = []
            for n in names:
                scores = G.blade_scores(n, stiffness, probe=p)
                cells.append(
                    f"{n} " + " / ".join(f"{100 * v['residual']:.1f}" for v in scores.values())
                )
            s = " / ".join(f"{s:g}" for s in scores)
            rows.append(f"{term:<13} {tier:<6} " + "; ".join(cells) + f" % at s = {s}")
    return rows


if __name__ == "__main__":
    main()
