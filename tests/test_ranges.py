"""Range analysis of the displacement (swaygen.ir.ranges): what it warns about, exactly once and
where, what it proves safe, and that the former NaN points of the standard terms now give the
same finite displacement in the IR and on Mesa (GLSL ES) and naga/llvmpipe (WGSL)."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from swaygen.cli import main
from swaygen.compiler import check_file, compile_file
from swaygen.execute.gpu import ir_displaced, random_case, run_glsl, run_wgsl
from swaygen.ir.ranges import value_range
from swaygen.targets import REGISTRY

ROOT = Path(__file__).resolve().parent.parent
HEAD = re.compile(r"^\S+:\d+:\d+: warning: .*$", re.M)


def _build(tmp_path: Path, *sources: str) -> tuple[int, str]:
    result = CliRunner().invoke(
        main, ["build", *sources, "-o", str(tmp_path / "out"), "--no-validate", "--no-cache"]
    )
    return result.exit_code, result.stderr


def _warnings(src: str) -> list[str]:
    (effect,) = check_file("t.sway", src)
    return [
        d.render(effect.sources) for d in effect.warnings if not d.message.endswith("never used")
    ]


# ---- the shipped specs and the standard library ----
def test_building_the_shipped_specs_prints_no_warning(tmp_path, monkeypatch):
    """No range (or other) warning: the only ones are spec/meadow.sway's, one per target that
    builds no variant of an effect with a field (tests/test_meadow.py has their text)."""
    monkeypatch.chdir(ROOT)
    code, stderr = _build(tmp_path)  # spec/ by default: the thesis presets, foliage, cloth, meadow
    assert code == 0
    no_pass = [t.name for t in REGISTRY if t.field_pass_outputs is None]
    assert [re.sub(r": it has a field .*", "", w) for w in HEAD.findall(stderr)] == [
        f"spec/meadow.sway:18:1: warning: target {t} builds no variant of `meadow`" for t in no_pass
    ]


STD_USER = """
import std
effect e {
  layout thesis
  param stiffness: float = 1 in [0.05, 20]
  param radius: float = 1 in [0, 10]
  param damping: float = 3 in [0, 20]
  param spread: float = 1 in [0, 4]
  input time: float @time
  input wind: vec4 @wind
  input player_position: vec4[players] @player_position
  input player_movement: vec4[players] @player_movement
  input shot_position: vec4[shots] @shot_position
  input shot_vector: vec4[shots] @shot_vector
  variants { players: 1, 4  shots: 1, 2 }
  let sway = wind(wind, stiffness, time) + flutter(wind, stiffness, time, flutter_mask)
    + wind_natural(wind, stiffness, time, flutter_mask) * gust(time, spread);
  let players = sum i in players {
    touch(player_position[i], player_movement[i], radius, stiffness, flutter_mask)
      + touch_smooth(player_position[i], player_movement[i], radius, stiffness, 1)
  };
  let shots = sum j in shots {
    shot(shot_position[j], shot_vector[j], radius, stiffness)
      + shot_spring(shot_position[j], shot_vector[j], radius, stiffness, time, damping)
  };
  displace = (sway + players + shots) * loose
}
"""


def test_every_standard_term_is_safe_with_radii_and_damping_from_zero():
    assert _warnings(STD_USER) == []


# ---- one warning per hazard, with the span, the range and a hint ----
HAZARDS = """effect hz {
  param r: float = 1 in [0, 5]
  param k: float = 1 in [0.5, 2]
  param e: float = 1 in [0, 3]
  input time: float @time
  input wind: vec4 @wind
  let a = world / r;
  let b = normalize(wind.xyz);
  let c = smoothstep(0, e, length(world));
  let d = sqrt(sin(time));
  let f = pow(wind.x, 2);
  let g = exp(time);
  let h = pow(saturate(time), k - 1);
  displace = a + b + vec3(c + d + f + g + h)
}
"""


def test_each_hazard_prints_exactly_one_warning(tmp_path):
    src = tmp_path / "hz.sway"
    src.write_text(HAZARDS)
    code, stderr = _build(tmp_path, str(src))
    assert code == 0  # warnings never fail the build
    p = src.as_posix()
    assert HEAD.findall(stderr) == [
        f"{p}:7:11: warning: division by a value that can be 0: the divisor is in [0, 5]",
        f"{p}:8:11: warning: `normalize` of a vector that can be zero: its components are in "
        "([-50, 50], [-50, 50], [-50, 50])",
        f"{p}:9:11: warning: `smoothstep` edges can be equal: edge0 is in [0, 0], edge1 in [0, 3]",
        f"{p}:10:11: warning: `sqrt` of a value that can be negative: its argument is in [-1, 1]",
        f"{p}:11:11: warning: `pow` of a base that can be negative: the base is in [-50, 50]",
        f"{p}:12:11: warning: this value can overflow a 32-bit float: it is in [1, inf]",
        f"{p}:13:11: warning: `pow` of a base that can be 0 with an exponent that can be <= 0: "
        "the base is in [0, 1], the exponent in [-0.5, 1]",
    ]


def test_a_warning_shows_the_line_a_caret_and_a_hint():
    (text,) = _warnings("effect e {\n  param r: float = 1 in [0, 5]\n  displace = world / r\n}\n")
    assert text == (
        "t.sway:3:14: warning: division by a value that can be 0: the divisor is in [0, 5]\n"
        "   3 |   displace = world / r\n"
        "                    ^^^^^^^^^\n"
        "  = hint: guard the divisor, e.g. `x / max(d, 1e-4)` for a d >= 0, or declare a range "
        "that excludes 0"
    )


def test_a_hazard_inside_a_term_names_the_call_that_brought_it_in():
    src = (
        "term falloff(r: float) -> float { 1 / r }\n"
        "effect e {\n"
        "  param r: float = 1 in [0, 5]\n"
        "  param q: float = 1 in [1, 5]\n"
        "  displace = vec3(falloff(q)) + vec3(falloff(r))\n"
        "}\n"
    )
    (text,) = _warnings(src)  # falloff(q) is safe: only the call with r is reported
    assert text.splitlines()[0] == (
        "t.sway:1:35: warning: division by a value that can be 0: the divisor is in [0, 5]"
    )
    assert text.splitlines()[-1].startswith("  = hint: in term `falloff`, called at t.sway:5:38; ")


def test_a_hazard_is_reported_once_not_again_downstream():
    src = (
        "effect e {\n  param r: float = 1 in [0, 5]\n"
        "  displace = vec3(sqrt(1 / r - 1) * exp(1 / r))\n}\n"
    )
    heads = [w.splitlines()[0] for w in _warnings(src)]
    assert heads == [
        "t.sway:3:24: warning: division by a value that can be 0: the divisor is in [0, 5]"
    ]


@pytest.mark.parametrize(
    "expr",
    [
        "world / max(r, 0.0001)",  # a floored denominator
        "world / (length(world - vec3(r)) + 0.001)",  # length + eps
        "vec3(1 / (r * r + 0.01))",  # a square is >= 0
        "vec3(1 / (dot(world, world) + 1))",  # dot(v, v) is >= 0
        "vec3(sqrt(k - 0.5))",  # the declared range starts at 0.5
        "vec3(1 / clamp(r, 0.5, 2))",
        "vec3(1 / (2 + sin(r * 100)))",  # sin is in [-1, 1]
        "vec3(1 / (1 + saturate(world.x)))",
        "vec3(1 / (color.r + 1))",  # vertex colours are in [0, 1]
        "vec3(pow(saturate(r), k))",  # exponent >= 0.5
        "vec3(smoothstep(0, k, r))",  # edge1 >= 0.5 > edge0
        "normalize(world + vec3(0, 2e5, 0))",  # y can never be 0
        "vec3(exp(-k * r))",
    ],
)
def test_safe_forms_are_proven_safe(expr):
    src = (
        "effect e {\n  param r: float = 1 in [0, 5]\n  param k: float = 1 in [0.5, 2]\n"
        f"  displace = {expr}\n}}\n"
    )
    assert _warnings(src) == []


def _range(expr: str, decls: str = "") -> tuple:
    (effect,) = check_file(
        "t.sway",
        f"effect e {{\n  param r: float = 1 in [-2, 3]\n{decls}  let x = {expr};\n"
        "  displace = vec3(x)\n}\n",
    )
    node = effect.displacement.args[0] if effect.displacement.op == "splat" else None
    assert node is not None
    return value_range(node, effect.uniforms, effect.axes)


@pytest.mark.parametrize(
    ("expr", "expected"),
    [
        ("r * r", ((0.0, 9.0),)),
        ("r * (r + 0)", ((0.0, 9.0),)),  # folded to the same node: still a square
        ("r * 2 - 1", ((-5.0, 5.0),)),
        ("max(r, 0.001)", ((0.001, 3.0),)),
        ("clamp(r, 0, 1)", ((0.0, 1.0),)),
        ("saturate(r) * 4", ((0.0, 4.0),)),
        ("sin(r)", ((math.sin(-math.pi / 2), 1.0),)),
        ("sin(r * 0.1)", ((math.sin(-0.2), math.sin(0.3)),)),
        ("abs(r)", ((0.0, 3.0),)),
        ("fract(r)", ((0.0, 1.0),)),
        ("fract(r * 0.1 + 0.5)", ((0.3, 0.8),)),
        ("length(vec2(r, 1))", ((1.0, math.sqrt(10.0)),)),
        ("step(4, r)", ((0.0, 0.0),)),
        ("1 / (r + 4)", ((1 / 7, 0.5),)),
        # the vertex values of issue 9: a unit world normal, the pivot a world position, uv1 a UV
        ("world_normal.y * 2", ((-2.0, 2.0),)),
        ("object_origin.x", ((-1e5, 1e5),)),
        ("uv1.y + r", ((-2.0, 4.0),)),
        # the model matrix: each entry within a world coordinate, summed over the columns
        ("(model * vec4(0, 0, 0, 1)).x", ((-1e5, 1e5),)),
        ("transform_dir(model, vec3(0, r, 0)).y", ((-3e5, 3e5),)),
        ("transform_point(model, vec3(r, 0, 0)).z", ((-4e5, 4e5),)),
    ],
)
def test_intervals(expr, expected):
    got = _range(expr)
    assert len(got) == len(expected)
    for (lo, hi), (elo, ehi) in zip(got, expected, strict=True):
        assert lo == pytest.approx(elo, abs=1e-12) and hi == pytest.approx(ehi, abs=1e-12)


def test_a_sum_scales_by_the_loop_sizes_and_inputs_use_the_documented_ranges():
    (effect,) = check_file(
        "t.sway",
        "effect e {\n  variants { players: 2, 8 }\n"
        "  input player_movement: vec4[players] @player_movement\n  input time: float @time\n"
        "  displace = sum i in players { player_movement[i].xyz } + vec3(time)\n}\n",
    )
    got = value_range(effect.displacement, effect.uniforms, effect.axes)
    assert got == ((-800.0, 3600.0 + 800.0),) * 3  # 8 players at up to 100 m/s, time to 3600 s


# ---- the former NaN points, on every executing target ----
def _run_all(spec_or_text: str, variant: str, overrides: dict, vertices: dict, tmp_path=None):
    """Displaced world positions from the IR, GLSL ES 1.00 and 3.00 on Mesa and WGSL."""
    if spec_or_text.endswith(".sway"):
        (ce,) = compile_file(ROOT / spec_or_text, targets=["glsl100", "glsl300es", "wgsl"])
    else:
        (ce,) = compile_file("t.sway", targets=["glsl100", "glsl300es", "wgsl"], text=spec_or_text)
    assert [w for w in ce.warnings if w.severity == "warning"] == []
    cv = next(v for v in ce.variants if v.name == variant)
    mv = next(v for v in ce.manifest()["variants"] if v["name"] == variant)
    values, _ = random_case(mv, np.random.default_rng(5), n=len(vertices["position"]))
    model = next(u["name"] for u in mv["uniforms"] if u["semantic"] == "model")
    values[model] = np.eye(4)  # world = position
    for k, v in overrides.items():
        values[k] = np.asarray(v, dtype=np.float64)
    out = {"ir": ir_displaced(cv, mv, values, vertices)}
    for target in ("glsl100", "glsl300es"):
        files = cv.files[target]
        out[target] = run_glsl(files["vertex"][1], files["fragment"][1], mv, values, vertices)
    out["wgsl"] = run_wgsl(cv.files["wgsl"]["module"][1], mv, values, vertices)
    return out


def _vertices(points, color) -> dict:
    pts = np.asarray(points, dtype=np.float64)
    n = len(pts)
    return {
        "position": pts,
        "normal": np.tile([0.0, 1.0, 0.0], (n, 1)),
        "color": np.tile(np.asarray(color, dtype=np.float64), (n, 1)),
        "uv0": np.full((n, 2), 0.5),
    }


def _agree(out: dict) -> np.ndarray:
    ir = out["ir"]
    assert np.isfinite(ir).all()
    for target in ("glsl100", "glsl300es", "wgsl"):
        assert np.isfinite(out[target]).all(), target
        np.testing.assert_allclose(out[target], ir, atol=1e-4, err_msg=target)
    return ir


def test_touch_radius_zero_with_a_player_on_the_vertex_leaves_the_plant_alone():
    """foliage's touch_radius at its declared minimum 0: smoothstep(0, 0, 0) was NaN in the IR
    and a full trample on Mesa/WGSL; radius 0 now reaches nothing, on every target."""
    vertices = _vertices([[1.0, 0.5, 2.0], [1.3, 0.5, 2.0]], [0, 0, 1, 0])
    still = {
        "time": [0.0],
        "wind": [0, 0, 0, 0],
        "stiffness": [1.5],
        "gust_spread": [1.0],
        "gust_speed": [5.0],
    }
    still["blade_length"] = [0.5]
    players = {"player_position": [[1.0, 0.0, 2.0, 0.0]], "player_movement": [[1, 0, 0, 0]]}
    out = _run_all(
        "spec/foliage.sway", "foliage_discard_p1", {**still, **players, "touch_radius": [0.0]},
        vertices,
    )  # fmt: skip
    np.testing.assert_allclose(_agree(out), vertices["position"], atol=1e-6)  # not moved
    # and a radius above 0 reaches the blade under the player
    bent = _agree(
        _run_all(
            "spec/foliage.sway",
            "foliage_discard_p1",
            {**still, **players, "touch_radius": [0.8]},
            vertices,
        )  # fmt: skip
    )
    # the tip under the player is bent along the walk and down (its length kept: bend_blade)
    assert (bent - vertices["position"])[0, 0] > 0.2
    assert (bent - vertices["position"])[0, 1] < -0.1


def test_zero_wind_and_a_zero_radius_give_finite_agreeing_results():
    """The guarded forms the warnings suggest: a zero wind and r = 0 (both within the ranges)
    give 0 or a large finite value on every target, not NaN or Inf."""
    src = (
        "effect e {\n  param r: float = 0 in [0, 5]\n  input wind: vec4 @wind\n"
        "  let dir = wind.xyz / max(length(wind.xyz), 0.0001);\n"
        "  displace = dir * 0.5 + (world - vec3(1, 0, 0)) / max(r, 0.0001) * 0.001\n}\n"
    )
    vertices = _vertices([[1.0, 0.0, 0.0], [2.0, 1.0, -1.0]], [1, 1, 1, 1])
    out = _run_all(src, "e_discard", {"wind": [0, 0, 0, 0], "r": [0.0]}, vertices)
    np.testing.assert_allclose(
        _agree(out) - vertices["position"], [[0, 0, 0], [10, 10, -10]], atol=1e-4
    )


def test_shot_spring_with_radius_zero_and_a_hit_on_the_vertex_pushes_nothing():
    """`distance / radius` with radius 0 was 0/0 = NaN on a hit right on the vertex."""
    src = (
        "import std\neffect e {\n  param r: float = 0 in [0, 5]\n  input time: float @time\n"
        "  input hit: vec4 @shot_position\n  input push: vec4 @shot_vector\n"
        "  displace = shot_spring(hit, push, r, 1, time, 3)\n}\n"
    )
    vertices = _vertices([[0.0, 1.0, 0.0], [0.2, 1.0, 0.0]], [1, 0, 0, 0])
    hit = {"hit": [0.0, 1.0, 0.0, 1.0], "push": [0, 0, 1, 1], "time": [1.1]}
    out = _run_all(src, "e_discard", {**hit, "r": [0.0]}, vertices)
    np.testing.assert_allclose(_agree(out), vertices["position"], atol=1e-6)
    pushed = _agree(_run_all(src, "e_discard", {**hit, "r": [0.5]}, vertices))
    assert pushed[0, 2] > 0.1  # with a radius, the hit point moves


def test_cloth_settles_long_after_a_shot_even_at_the_least_damping():
    """shot_damping's declared minimum was 0: an undamped spring, still at z = 0.171 after
    10 minutes. The range now starts at 0.5/s; 10 minutes after the hit nothing is left."""
    (effect,) = check_file(ROOT / "spec/cloth.sway")
    assert effect.uniform("shot_damping").range == (0.5, 20.0)
    vertices = _vertices([[0.0, 1.0, 0.1]], [1, 0, 0, 0])  # loose, no flutter
    base = {"wind": [0, 0, 0, 0], "stiffness": [0.6], "shot_radius": [0.7], "shot_damping": [0.5]}
    base |= {"hanging": [0.0], "hang": [1.0], "width": [1.0], "hit_size": [0.05]}
    base |= {"stretch": [5000.0]}  # the flag's damped spring (hanging cloth: cloth_mode)
    shot = {"shot_position": [[0.0, 1.0, 0.0, 2.0]], "shot_vector": [[0, 0, 1, 1]]}
    soon = _agree(
        _run_all("spec/cloth.sway", "cloth_discard_s1", {**base, **shot, "time": [2.15]}, vertices)
    )
    assert soon[0, 2] - 0.1 > 0.05  # the hit moved it
    late = _agree(
        _run_all("spec/cloth.sway", "cloth_discard_s1", {**base, **shot, "time": [602.0]}, vertices)
    )
    np.testing.assert_allclose(late, vertices["position"], atol=1e-6)  # at rest


def test_the_safe_falloffs_equal_the_old_ones_wherever_those_were_defined():
    """touch_smooth's `smoothstep(0, 1, (r - d) / max(r, 1e-4))` is the old
    `1 - smoothstep(0, r, d)`, and shot_spring's `saturate((r - d) / max(r, 1e-4))` the old
    `saturate(1 - d / r)`, for every radius from 1e-4 up: the look is unchanged."""
    from swaygen.ir.evaluate import evaluate
    from swaygen.ir.specialize import specialize

    src = (
        "import std\neffect e {\n  param r: float = 1 in [0.0001, 10]\n"
        "  input c: vec4 @player_position\n  input m: vec4 @player_movement\n"
        "  input t: float @time\n"
        "  input p: vec4 @shot_position\n  input v: vec4 @shot_vector\n"
        "  let d = length(world.xz - c.xz);\n  let away = world.xz - c.xz;\n"
        "  let k = 1 - smoothstep(0, r, d);\n"
        "  let lean = vec3(away.x, 0, away.y) / (d + 0.001) * 0.6 + m.xyz * 0.5;\n"
        "  let old_touch = (lean - vec3(0, 0.8, 0) * k) * k * 0.7 / 1.3;\n"
        "  let dt = max(t - p.w, 0);\n"
        "  let reach = saturate(1 - distance(world, p.xyz) / r);\n"
        "  let old_shot = v.xyz * v.w * 2 / 1.3 * reach * reach * exp(-2 * dt) * step(p.w, t)\n"
        "    * sin(6.2832 * 1.3 * sqrt(1.3) * dt);\n"
        "  displace = touch_smooth(c, m, r, 1.3, 0.7) - old_touch\n"
        "    + shot_spring(p, v, r, 1.3, t, 2) - old_shot\n}\n"
    )
    (effect,) = check_file("t.sway", src)
    node = specialize(effect, effect.variants()[0])
    rng = np.random.default_rng(2)
    n = 4000
    world = rng.uniform(-2, 2, (n, 3))
    vertex = {"world": world, "position": world, "normal": np.zeros((n, 3))}
    vertex |= {"color": np.ones((n, 4)), "uv": np.zeros((n, 2))}
    for r in (1e-4, 0.01, 0.5, 1.0, 3.0):
        u = {"r": [r], "c": [0.3, 0, -0.2, 0], "m": [1, 0, 0.5, 0], "t": [2.3]}
        u |= {"p": [0.1, 0.2, 0.3, 2.0], "v": [0, 0, 1, 1.5]}
        np.testing.assert_allclose(evaluate(node, u, vertex), 0.0, atol=1e-9)


def test_a_hazard_in_a_nested_term_names_the_outermost_call():
    src = (
        "term inner(r: float) -> float { sqrt(r) }\n"
        "term outer(r: float) -> float { inner(r - 1) }\n"
        "effect e {\n  param r: float = 1 in [0, 5]\n  displace = vec3(outer(r))\n}\n"
    )
    (text,) = _warnings(src)
    lines = text.splitlines()
    assert lines[0] == (
        "t.sway:1:33: warning: `sqrt` of a value that can be negative: its argument is in [-1, 4]"
    )
    assert lines[-1].startswith("  = hint: in term `outer`, called at t.sway:5:19; ")
