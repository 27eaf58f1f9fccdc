"""Comparisons, `select`, and terms that read channels by name (issue 9's language needs)."""

from __future__ import annotations

import numpy as np
import pytest

from swaygen.compiler import compile_file
from swaygen.diagnostics import SwayError
from swaygen.execute.gpu import ir_displaced, random_case, run_glsl, run_wgsl
from swaygen.ir.nodes import walk

# `lean` reads `phase` and `edge_flutter` without taking them as parameters: each effect's
# layout decides where they come from.
CHOICES = """
import std

term lean(w: vec4, t: float) -> vec3 {
  let ahead = sin(t + phase * 6.28) > 0;
  w.xyz * select(ahead, 1, -0.5) * select(edge_flutter >= 0.5, vec3(2, 1, 1), 1)
}

effect choices {
  layout crysis
  input time: float @time
  input wind: vec4 @wind
  displace = lean(wind, time) * bend_stiffness + select(world.y <= 0.25, vec3(0, -0.1, 0), 0)
}
"""


def _variant(text: str, targets: list[str]):
    (ce,) = compile_file("choices.sway", targets=targets, text=text)
    cv = next(cv for cv in ce.variants if cv.variant.alpha == "discard")
    mv = next(v for v in ce.manifest()["variants"] if v["name"] == cv.name)
    return cv, mv


def test_select_and_comparisons_compute_the_same_on_mesa_and_wgsl_as_in_the_ir():
    cv, mv = _variant(CHOICES, ["glsl300es", "glsl100", "wgsl"])
    rng = np.random.default_rng(4)
    values, vertices = random_case(mv, rng, n=512)
    expected = ir_displaced(cv, mv, values, vertices)
    # both sides of every choice are taken by some vertices
    phase, edge = vertices["color"][:, 1], vertices["color"][:, 0]
    time = float(np.ravel(values["time"])[0])
    ahead = np.sin(time + phase * 6.28) > 0
    assert 50 < ahead.sum() < 462 and 50 < (edge >= 0.5).sum() < 462
    for target in ("glsl100", "glsl300es"):
        vert, frag = (cv.files[target][s][1] for s in ("vertex", "fragment"))
        got = run_glsl(vert, frag, mv, values, vertices)
        assert np.abs(got - expected).max() < 1e-4, target
    got = run_wgsl(cv.files["wgsl"]["module"][1], mv, values, vertices)
    assert np.abs(got - expected).max() < 1e-4
    wgsl = cv.files["wgsl"]["module"][1]
    # WGSL: select(false value, true value, condition)
    assert "select(vec3<f32>(1.0), vec3<f32>(2.0, 1.0, 1.0), sway_color.x >= 0.5)" in wgsl
    assert (
        "(sway_color.x >= 0.5 ? vec3(2.0, 1.0, 1.0) : vec3(1.0))"
        in cv.files["glsl100"]["vertex"][1]
    )


def test_a_term_reads_each_effects_own_binding_of_a_channel():
    thesis_like = CHOICES.replace("layout crysis", "layout crysis2").replace(
        "import std\n",
        "import std\nlayout crysis2 { phase = color.a  edge_flutter = uv.x  bend_stiffness = color.b }\n",
    )
    swizzles = {}
    for name, text in (("crysis", CHOICES), ("crysis2", thesis_like)):
        cv, _ = _variant(text, ["glsl300es"])
        swizzles[name] = sorted(
            {(n.args[0].value, n.value) for n in walk(cv.displacement) if n.op == "swizzle"}
            & {("color", "x"), ("color", "y"), ("color", "w"), ("uv", "x")}
        )
    assert swizzles == {
        "crysis": [("color", "x"), ("color", "y")],
        "crysis2": [("color", "w"), ("uv", "x")],
    }


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (
            ("layout crysis", "channel bend_stiffness = color.b"),
            "choices.sway:13:14: error: term `lean` reads channel `phase`, which is not bound here",
        ),
        # a parameter of the caller's that happens to share the channel's name is not it
        (
            (
                "layout crysis",
                "channel bend_stiffness = color.b\n  param phase: float = 0 in [0, 1]",
            ),
            "choices.sway:14:14: error: term `lean` reads channel `phase`, which is not bound here",
        ),
        (
            ("let ahead = sin(t + phase * 6.28) > 0;", "let ahead = (sin(t) > 0) * 2;"),
            "choices.sway:5:16: error: a comparison is true or false, not a number",
        ),
        (
            ("select(ahead, 1, -0.5)", "select(1, 1, -0.5)"),
            "choices.sway:6:18: error: the condition of `select` is a comparison, not a float",
        ),
        (
            ("sin(t + phase * 6.28) > 0", "w.xyz > 0"),
            "choices.sway:5:15: error: `>` compares two floats, not a vec3",
        ),
        (
            ("select(ahead, 1, -0.5)", "select(ahead, vec2(1), vec3(0))"),
            "choices.sway:6:11: error: `select` cannot choose between a vec2 and a vec3",
        ),
        (
            ("select(ahead, 1, -0.5)", "select(ahead, 1)"),
            "choices.sway:6:11: error: `select` takes 3 argument(s), got 2",
        ),
        # comparisons do not chain
        (
            ("sin(t + phase * 6.28) > 0", "0 < phase < 1"),
            "choices.sway:5:25: error: unexpected `<`, expected `)`, `+`, `,`, `-`, `;`, `@` or ...",
        ),
        # the channel error lists every attribute a channel can bind
        (
            ("layout crysis", "layout crysis\n  channel lift = tangent.x"),
            "choices.sway:11:11: error: channels bind vertex data "
            "(`color`, `uv`, `uv1`, `normal`, `position`), not `tangent`",
        ),
    ],
)
def test_misused_choices_are_clear_errors(edit, message):
    old, new = edit
    assert old in CHOICES
    with pytest.raises(SwayError) as caught:
        compile_file("choices.sway", text=CHOICES.replace(old, new, 1))
    assert str(caught.value).splitlines()[0] == message
