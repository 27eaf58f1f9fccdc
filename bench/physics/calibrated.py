"""The calibrated standard terms (issue 9) on the reference blade: `bend_blade` fed the existing
terms' tip offsets (the blade's length change before and after), and `wind_mode` (the first
bending mode) through `bend_blade`: residuals, length change, gain and lag at resonance, cost.

    PYTHONPATH=src python -m bench.physics          (prints these rows at the end)
    PYTHONPATH=src python -m bench.physics.calibrated   (these rows alone)

Scoring: the bent blade is not rescaled afterwards (amplitude=False: a factor on a bent blade's
whole displacement would change its length); a strength that goes in before the bend is fitted
instead where the term has no physical scale (`tip_gain`, the knob wind_scale).
"""

from __future__ import annotations

import numpy as np

from bench.physics import scenarios as sc
from bench.physics import terms as T
from swaygen.ir.nodes import walk

LEN = 0.5  # the reference blade's length (m)
PARAMS = (
    f"  param blade_length: float = {LEN}\n"
    "  param gust: float = 0.5\n"
    "  param tip_gain: float = 1 in [0, 1000]\n"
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
        f"bend_blade(wind_mode(wind, stiffness, time, gust, {length}), bend_stiffness,"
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
    lin = T.probe("wind_mode(wind, stiffness, time, gust, 1000) * bend_stiffness", params=PARAMS)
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
            T.probe("wind_mode(wind, stiffness, time, gust, blade_length)", params=PARAMS)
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
  input time: float @time
  input wind: vec4 @wind
  variants {{ alpha: discard }}
  displace = {expr}
}}
"""


def spirv_rows() -> dict[str, tuple[int, int]]:
    """SPIR-V instructions (all, in function bodies) of the emitted HLSL vertex stage, compiled
    as bench/spirv_cost.py does (glslang -D -V, spirv-opt -O)."""
    import sys
    import tempfile
    from pathlib import Path

    sys.path.insert(0, str(T.ROOT / "bench"))
    from spirv_cost import spirv_counts

    from swaygen.compiler import compile_file

    cases = {
        "wind_mode + bend_blade": "bend_blade(wind_mode(wind, stiffness, time, gust, blade_length),"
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
        (ce,) = compile_file(T.ROOT / "spec/thesis/wind.sway", targets=["hlsl"])
        hlsl = work / "w.hlsl"
        hlsl.write_text(ce.variants[0].files["hlsl"]["module"][1])
        out["thesis wind (spec/thesis/wind.sway)"] = spirv_counts(hlsl, [], work)
    return out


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
    print("\n| SPIR-V instructions, HLSL vertex stage (all / in function bodies) | |")
    print("|---|---|")
    for name, (total, body) in spirv_rows().items():
        print(f"| {name} | {total} / {body} |")


if __name__ == "__main__":
    hz, h = sc.linear_response()
    ip = int(np.abs(h).argmax())
    report(float(hz[ip]), f"{abs(h[ip]):.2f}x, lag {-np.angle(h[ip]):.2f} rad at {hz[ip]:.3f} Hz")
