"""swaygen.ir.optimize's per-variant rewrites: the same function (float64), fewer divisions and
vector multiplies, and constant loops written out."""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from swaygen.compiler import compile_file
from swaygen.execute.gpu import BoundTexture, ir_offset, random_case, texture_pattern
from swaygen.ir import optimize
from swaygen.ir.nodes import FLOAT, INT, Graph, walk
from swaygen.ir.optimize import Options, optimize_variant
from swaygen.ir.specialize import specialize

ROOT = Path(__file__).resolve().parent.parent
ALL_SPECS = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "spec").rglob("*.sway"))
OFF = Options.off()


def _variants(spec: str):
    (ce,) = compile_file(ROOT / spec, targets=["wgsl"])
    manifest = ce.manifest()
    manifests = {v["name"]: v for v in manifest["variants"]}
    TEXTURES[ce.name] = manifest.get("textures", [])
    for cv in ce.variants:
        yield ce.effect, cv, manifests[cv.name]


TEXTURES: dict[str, list[dict]] = {}  # effect -> its manifest's textures (the meadow's)


def _bind_textures(effect: str, values: dict, seed: int) -> None:
    """The effect's textures (spec/meadow.sway's noise and field) as smooth RGBA8 patterns."""
    for t in TEXTURES.get(effect, []):
        values[t["name"]] = BoundTexture(texture_pattern(8, 8, seed), t["filter"], t["wrap"])


def _ops(root) -> dict[str, int]:
    counts: dict[str, int] = {}
    for n in walk(root):
        key = f"{n.op}{n.value}" if n.op == "binop" else n.op
        if n.op == "binop" and n.value == "*" and n.type.size > 1:
            key = "vector*"
        counts[key] = counts.get(key, 0) + 1
    return counts


@pytest.mark.parametrize("spec", ALL_SPECS)
def test_the_rewrites_keep_every_variant_s_function(spec):
    """In float64 a reassociated product or x * (1 / s) differs from the original by ~1e-16
    relative: any larger gap would be a wrong rewrite, not rounding."""
    rng = np.random.default_rng(5)
    for effect, cv, mv in _variants(spec):
        plain, lets = optimize_variant(effect.graph, specialize(effect, cv.variant), OFF)
        assert lets == frozenset()
        values, vertices = random_case(mv, rng, n=64)
        _bind_textures(effect.name, values, 5)
        got = ir_offset(cv, mv, values, vertices)
        want = ir_offset(replace(cv, displacement=plain), mv, values, vertices)
        scale = max(1.0, float(np.abs(want).max()))
        assert np.abs(got - want).max() <= 1e-12 * scale, cv.name


def test_touch_divides_once_and_writes_the_players_out():
    """touch p4: the four `/ stiffness` (wind, its phase, flutter, touch) become one `1 / stiffness`
    (`time / 3600`, a constant divisor, stays), the loop is gone, and the vector multiplies
    drop from 9 to 5 (loop body counted once; scalar factors multiplied together first)."""
    ((effect, cv, _mv),) = [
        x for x in _variants("spec/thesis/touch.sway") if x[1].name == "touch_discard_p4"
    ]
    plain, _ = optimize_variant(effect.graph, specialize(effect, cv.variant), OFF)
    before, after = _ops(plain), _ops(cv.displacement)
    assert (before["binop/"], after["binop/"]) == (5, 2)
    divisors = sorted(
        n.args[0].op + ":" + n.args[1].op
        for n in walk(cv.displacement)
        if n.op == "binop" and n.value == "/"
    )
    assert divisors == ["const:uniform", "uniform:const"]  # 1 / stiffness, time / 3600
    assert (before.get("sum", 0), after.get("sum", 0)) == (1, 0)
    rolled, _ = optimize_variant(
        effect.graph, specialize(effect, cv.variant), Options(unroll=False, vectors=False)
    )
    assert (before["vector*"], _ops(rolled)["vector*"]) == (9, 5)
    # with ir/vectorize.py, space_angle's three scalar products world.x * c, .y, .z become
    # one vector multiply: 6
    vector = optimize_variant(effect.graph, specialize(effect, cv.variant), Options(unroll=False))
    assert _ops(vector[0])["vector*"] == 6


def test_written_out_loops_print_one_statement_per_element():
    (ce,) = compile_file(
        ROOT / "spec/thesis/shot.sway", targets=["glsl300es"], variant_filter="shot_discard_s4"
    )
    text = ce.variants[0].files["glsl300es"]["vertex"][1]
    body = text[text.index("sway_displacement(") : text.index("void main")]
    assert "for (" not in body
    assert [f"shot_vector[{k}]" in body for k in range(4)] == [True] * 4
    # one accumulator from zero, a statement per shot
    assert body.count("    vec3 sway_sum3 = vec3(0.0);") == 1
    # each shot's element loaded once (it is read for its .xyz and its .w), then its statement
    loads = re.findall(r"vec4 (sway_t\d+) = shot_vector\[(\d)\];", body)
    assert [k for _name, k in loads] == ["0", "1", "2", "3"], body
    assert [body.count(f"    sway_sum3 += {name}.xyz * ") for name, _k in loads] == [1] * 4
    assert body.count("/ stiffness") == 1


def test_terms_are_added_in_source_order_with_their_statements_just_before():
    """shot s4's `wind + flutter + shots`: the shots' statements come after wind and flutter
    and just before the shots are added, as a hand-written shader orders them (printed as one
    expression after all statements, llvmpipe ran it 2.6 % slower, bench/draw_time.py)."""
    (ce,) = compile_file(
        ROOT / "spec/thesis/shot.sway", targets=["glsl300es"], variant_filter="shot_discard_s4"
    )
    text = ce.variants[0].files["glsl300es"]["vertex"][1]
    body = text[text.index("sway_displacement(") : text.index("void main")]
    lines = [line.strip() for line in body.splitlines()[1:-2]]
    expected = [
        "vec3 sway_sum1 = vec3(0.0);",
        "float sway_t2 = 1.0 / stiffness;",
        "sway_sum1 += wind.xyz * ",  # space_angle's sway_t2 * 0.31830988 inside, used once
        # flutter's 1 / s first, the uniform factor of its product (ir/regroup.py)
        "sway_sum1 += vec3(sway_t2 * sway_color.y * (sin(2.372 * ",
        "vec3 sway_sum3 = vec3(0.0);",
        *[
            x
            for k in range(4)
            for x in (f"vec4 sway_t{k + 4} = shot_vector[{k}];", "sway_sum3 += ")
        ],
        "sway_sum1 += sway_sum3 * sway_t2;",
        "return sway_sum1 * sway_color.x;",
    ]
    assert len(lines) == len(expected), body
    assert [line.startswith(e) for line, e in zip(lines, expected, strict=True)] == [True] * len(
        expected
    ), body
    # with no loop there is nothing to order: wind stays one expression
    (wind,) = compile_file(
        ROOT / "spec/thesis/wind.sway", targets=["glsl300es"], variant_filter="wind_discard"
    )
    assert "sway_sum" not in wind.variants[0].files["glsl300es"]["vertex"][1]


def test_a_chains_loop_invariant_start_is_computed_once_outside_the_loop(monkeypatch):
    """A chain inside a loop body (a loop kept, as with Options(unroll=False)): its start that
    does not depend on the loop, `world.x * 2 + world.y`, is one temporary before the loop,
    not two more additions at every iteration."""
    monkeypatch.setattr(optimize, "DEFAULTS", Options(unroll=False))
    src = """
    effect e {
      input a: vec4[n] @player_position
      input b: vec4[m] @shot_vector
      variants { n: 3  m: 2 }
      let inner = sum i in n { world.x * 2.0 + world.y + a[i].x + sum j in m { b[j].y * a[i].w } };
      displace = vec3(inner, 0.0, 0.0)
    }
    """
    (ce,) = compile_file("t.sway", targets=["glsl300es"], text=src)
    text = ce.variants[0].files["glsl300es"]["vertex"][1]
    body = text[text.index("sway_displacement(") : text.index("void main")]
    loop = body[body.index("for (int sway_i2") :]
    assert "sway_world" not in loop, body  # nothing of the invariant start inside the loop
    # the per-player terms grouped after it (ir/regroup.py), the element loaded once
    assert [line.strip().split("  //")[0] for line in loop.splitlines()[1:7]] == [
        "float sway_sum3 = 0.0;",
        "sway_sum3 += sway_t5;",
        "float sway_sum6 = 0.0;",
        "vec4 sway_t7 = a[sway_i2];",
        "sway_sum6 += sway_t7.x;",
        "sway_sum6 += sway_sum8 * sway_t7.w;",
    ], body


def test_constant_factors_of_a_scalar_product_fold_into_one():
    """`vec3(2 / s) * 0.15915494` (std's space_angle from wind) was printed
    `2.0 * sway_t1 * 0.15915494`: one multiply too many. Folded, it is `sway_t1 * 0.31830988`;
    a chain folds one constant at a time, and a lone constant stays where it is."""
    g = Graph()
    s, t = (g.make("uniform", FLOAT, (), name) for name in ("s", "t"))

    def mul(a, b):
        return g.make("binop", FLOAT, (a, b), "*")

    root = mul(mul(mul(g.const(2.0, FLOAT), s), g.const(3.0, FLOAT)), g.const(5.0, FLOAT))
    folded, _ = optimize_variant(g, root)
    assert (folded.op, folded.value, folded.args[0] is s) == ("binop", "*", True)
    assert (folded.args[1].op, folded.args[1].value) == ("const", 30.0)
    assert optimize_variant(g, root, OFF)[0] is root
    lone = mul(mul(g.const(2.0, FLOAT), s), t)  # 2 * s * t: nothing to fold
    assert optimize_variant(g, lone)[0] is lone

    (ce,) = compile_file(
        ROOT / "spec/thesis/touch.sway", targets=["glsl300es"], variant_filter="touch_discard_p4"
    )
    text = ce.variants[0].files["glsl300es"]["vertex"][1]
    # one multiply, inside space_angle's dot() (ir/vectorize.py; its only use, so no `let`)
    assert "dot(fract(sway_world * (sway_t2 * 0.31830988)), vec3(1.0))" in text
    assert "0.15915494" not in text


def test_a_shared_link_of_a_chain_is_computed_once(tmp_path):
    """`s1 = world * 0.1 + h` is used three times, once as the left link of `s1 + h2`: that
    chain's accumulator took s1's terms in unnamed, so s1 was computed again, a second
    accumulator, at its other uses. It is now a term of its own, named once."""
    src = tmp_path / "shared.sway"
    src.write_text(
        "effect shared {\n"
        "  input a: vec4[n] @player_position\n"
        "  input b: vec4[n] @shot_vector\n"
        "  input time: float @time\n"
        "  variants {\n    n: 3\n  }\n"
        "  let h = sum j in n { a[j].xyz * sin(time + world.x) };\n"
        "  let h2 = sum k in n { b[k].xyz * cos(time * world.y) };\n"
        "  let s1 = world * 0.1 + h;\n"
        "  let s2 = s1 + h2;\n"
        "  displace = s2 * 0.5 + s1 + (h2 + s1)\n"
        "}\n"
    )
    (ce,) = compile_file(src, targets=["wgsl"])
    text = ce.variants[0].files["wgsl"]["module"][1]
    body = text[text.index("fn sway_displacement(") :]
    body = body[: body.index("\n}\n")]
    assert body.count("sway_world * 0.1") == 1, body
    assert body.count("sin(frame.time + sway_world.x)") == 1, body
    assert body.count("frame.a[0].xyz") == 1, body


def test_a_products_factors_shared_by_every_player_are_multiplied_once():
    """touch_spring's `3.136 * max(radius - b, 0) * pow(s, -0.0049) * below * ...`, written
    out for 4 players: multiplied left to right, its material factor 3.136 * pow(s, -0.0049)
    was never a value of its own, one more multiply per player. Regrouped (ir/regroup.py) it is
    one temporary that every player's statement reads; without the rewrite it is not."""
    (ce,) = compile_file(
        ROOT / "spec/foliage.sway", targets=["glsl300es"], variant_filter="foliage_discard_p4"
    )
    text = ce.variants[0].files["glsl300es"]["vertex"][1]
    (line,) = [ln for ln in text.splitlines() if "3.136" in ln]
    assert re.fullmatch(
        r"3\.136 \* pow\(sway_t\d+, \(-0\.0049\)\)", line.split(" = ")[1].split(";")[0]
    )
    shared = line.split()[1]
    assert text.count(f"{shared} *") + text.count(f"* {shared}") == 4, text

    g = Graph()
    s, p = g.make("uniform", FLOAT, (), "s"), g.make("vertex", FLOAT, (), "world")
    e = g.make("index", FLOAT, (g.make("uniform", FLOAT, (), "a"), g.const(0, INT)), None)

    def mul(a, b):
        return g.make("binop", FLOAT, (a, b), "*")

    # ((p * e) * s) * p2: the uniform, then the element's, then the vertex's
    p2 = g.make("call", FLOAT, (p,), "sin")
    root = mul(mul(mul(p, e), s), p2)
    out, _ = optimize_variant(g, root, replace(OFF, regroup=True))
    assert out is mul(mul(s, e), mul(p, p2))
    assert optimize_variant(g, root, OFF)[0] is root
