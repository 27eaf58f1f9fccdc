"""The language and the checker: what it accepts, what it computes, what it rejects and how."""

from __future__ import annotations

import re

import numpy as np
import pytest

from swaygen.compiler import check_file, compile_file
from swaygen.diagnostics import SwayError
from swaygen.ir.evaluate import evaluate
from swaygen.ir.specialize import specialize
from swaygen.targets import TARGET_NAMES


def _one(src: str):
    (effect,) = check_file("t.sway", src)
    return effect


def _errors(src: str) -> str:
    with pytest.raises(SwayError) as info:
        check_file("t.sway", src)
    return info.value.render()


def _eval(effect, variant_name: str | None = None, **uniforms):
    variant = next(v for v in effect.variants() if variant_name in (None, v.name))
    node = specialize(effect, variant)
    n = 2
    vertex = {
        "world": np.array([[1.0, 2.0, 3.0], [0.5, -1.0, 0.25]]),
        "position": np.zeros((n, 3)),
        "normal": np.zeros((n, 3)),
        "color": np.array([[1.0, 0.5, 0.25, 0.0], [0.0, 1.0, 1.0, 1.0]]),
        "uv": np.zeros((n, 2)),
    }
    return evaluate(node, uniforms, vertex)


def test_channels_lets_and_terms_compute_what_they_say():
    eff = _one(
        """
        layout mine { bend = color.r  phase = color.g }
        term lift(h: float, k: float) -> vec3 { let up = vec3(0, 1, 0); up * h * k }
        effect e {
          layout mine
          channel extra = color.b
          param k: float = 2 in [0, 4]
          let a = lift(bend, k);
          displace = a + vec3(phase, extra, 0) // comment
        }
        """
    )
    got = _eval(eff, k=np.array([2.0]))
    np.testing.assert_allclose(got, [[0.5, 2.0 + 0.25, 0.0], [1.0, 1.0, 0.0]])
    assert [c.name for c in eff.channels] == ["bend", "phase", "extra"]
    assert eff.uniform("k").default == 2.0 and eff.uniform("k").range == (0.0, 4.0)


def test_sum_over_players_adds_every_element_and_writes_constant_sizes_out():
    src = """
    effect e {
      variants { players: 1, 3 }
      input pos: vec4[players] @player_position
      displace = sum i in players { pos[i].xyz }
    }
    """
    eff = _one(src)
    pos = np.array([[1.0, 0, 0, 0], [0, 2.0, 0, 0], [0, 0, 3.0, 0]])
    np.testing.assert_allclose(_eval(eff, "e_discard_p3", pos=pos)[0], [1, 2, 3])
    np.testing.assert_allclose(_eval(eff, "e_discard_p1", pos=pos[:1])[0], [1, 0, 0])
    (ce,) = compile_file("t.sway", targets=["glsl100"], text=src)
    by_name = {cv.name: cv.files["glsl100"]["vertex"][1] for cv in ce.variants}
    assert "for (int" not in by_name["e_discard_p1"]
    # constant sizes are written out (ir.optimize): an accumulator, one statement per element
    p3 = by_name["e_discard_p3"]
    assert "for (int" not in p3 and p3.count(" += pos[") == 3 and "pos[2].xyz" in p3


def test_a_sum_whose_body_is_a_constant_prints_on_every_target():
    """Written out, its partial sums fold to constants: the printer took a folded partial sum
    for a link of the chain and crashed (an internal error, exit 3) on every target."""
    from swaygen.targets import REGISTRY

    src = """
    effect e {
      variants { players: 1, 4, 9 }
      input pos: vec4[players] @player_position
      displace = sum i in players { vec3(1.0) } + sum i in players { pos[i].xyz * 0.5 + 1.0 }
    }
    """
    (ce,) = compile_file("t.sway", targets=[t.name for t in REGISTRY], text=src)
    eff = _one(src)
    pos = np.zeros((9, 4))
    for cv in ce.variants:
        n = int(cv.name.rsplit("_p", 1)[1])
        np.testing.assert_allclose(_eval(eff, cv.name, pos=pos[:n])[0], [2.0 * n] * 3)
    p4 = next(cv for cv in ce.variants if cv.name == "e_discard_p4")
    assert "vec3(4.0)" in p4.files["glsl300es"]["vertex"][1]


def test_variants_are_the_product_of_axes_and_default_to_both_alpha_modes():
    eff = _one("effect e { variants { players: 1, 2  shots: 1, 4 } displace = vec3(0) }")
    names = [v.name for v in eff.variants()]
    assert len(names) == 8
    assert "e_discard_p1_s1" in names and "e_blend_p2_s4" in names


def test_constant_folding_and_shared_subexpressions():
    src = "effect e { param s: float = 1\n displace = vec3(1) * sin(s) * (2 * 3) + vec3(length(world)) * length(world) }"
    (ce,) = compile_file("t.sway", targets=["glsl300es"], text=src)
    code = ce.variants[0].files["glsl300es"]["vertex"][1]
    assert "6.0" in code and "2.0 * 3.0" not in code  # folded
    assert code.count("length(sway_world)") == 1  # computed once, in a temporary


def test_scalar_arguments_are_broadcast_explicitly_for_strict_targets():
    src = "effect e { displace = clamp(world, 0, 1) + mix(world, vec3(1), 0.5) }"
    (ce,) = compile_file("t.sway", targets=["wgsl", "hlsl"], text=src)
    wgsl = ce.variants[0].files["wgsl"]["module"][1]
    assert "clamp(sway_world, vec3<f32>(0.0), vec3<f32>(1.0))" in wgsl
    hlsl = ce.variants[0].files["hlsl"]["module"][1]
    assert "lerp(" in hlsl and "((float3)(0.5))" in hlsl


def test_imports_and_cycles(tmp_path):
    (tmp_path / "lib.sway").write_text("term up(k: float) -> vec3 { vec3(0, k, 0) }\n")
    main = tmp_path / "main.sway"
    main.write_text('import "lib.sway"\neffect e { displace = up(2) }\n')
    (eff,) = check_file(main)
    np.testing.assert_allclose(_eval(eff)[0], [0, 2, 0])
    (tmp_path / "a.sway").write_text('import "b.sway"\n')
    (tmp_path / "b.sway").write_text('import "a.sway"\n')
    with pytest.raises(SwayError, match="import cycle"):
        check_file(tmp_path / "a.sway")
    main.write_text('import "missing.sway"\neffect e { displace = vec3(0) }\n')
    with pytest.raises(SwayError, match="cannot find imported file `missing.sway`"):
        check_file(main)


# Exact diagnostics: the text users see is part of the interface.
DIAGNOSTICS = [
    (
        "effect e { displace = vec3(1) + vec4(1) }",
        """t.sway:1:23: error: cannot add vec3 and vec4
   1 | effect e { displace = vec3(1) + vec4(1) }
                             ^^^^^^^^^^^^^^^^^
  = hint: use a swizzle such as `.xyz` to make the sizes match""",
    ),
    (
        "effect e { displace = world.xq }",
        """t.sway:1:29: error: invalid swizzle `.xq`
   1 | effect e { displace = world.xq }
                                   ^^
  = hint: `q` is not a component; use x, y, z, w or r, g, b, a""",
    ),
    (
        "effect e { param stiffness: float = 1\n displace = vec3(stifness) }",
        """t.sway:2:18: error: unknown name `stifness`
   2 |  displace = vec3(stifness) }
                        ^^^^^^^^
  = hint: did you mean `stiffness`?""",
    ),
    (
        "term a(x: float) -> float { b(x) }\nterm b(x: float) -> float { a(x) }\neffect e { displace = vec3(a(1)) }",
        """t.sway:2:29: error: term `a` is recursive (a -> b -> a)
   2 | term b(x: float) -> float { a(x) }
                                   ^
  = hint: terms cannot call themselves""",
    ),
    (
        "effect e { param s: float = 30 in [0, 10]\n displace = vec3(s) }",
        """t.sway:1:29: error: default 30 is outside the range [0, 10]
   1 | effect e { param s: float = 30 in [0, 10]
                                   ^^""",
    ),
    (
        "effect e { displace = (world +\n}",
        # where the statement stops, not at the effect's `}` on the next line
        """t.sway:1:31: error: unexpected end of this `displace`, expected `(`, `+`, `-`, a name, a number or an integer
   1 | effect e { displace = (world +
                                     ^""",
    ),
]


@pytest.mark.parametrize(("src", "expected"), DIAGNOSTICS)
def test_diagnostic_text(src, expected):
    assert _errors(src) == expected


def test_several_errors_in_one_file_are_all_reported():
    text = _errors("effect e { param a: flot = 1\n let b = c;\n displace = world.xyzz }")
    assert "unknown type `flot`" in text
    assert "unknown name `c`" in text
    assert "must be a vec3" in text


@pytest.mark.parametrize(
    ("src", "message"),
    [
        (
            "effect e { param sway_x: float = 1\n displace = vec3(sway_x) }",
            "reserved for generated code",
        ),
        ("effect e { variants { players: 10000 } displace = vec3(0) }", "out of range"),
        (
            "effect e { variants { alpha: discard, blnd } displace = vec3(0) }",
            "did you mean `blend`",
        ),
        ("effect e { displace = sin(1, 2) * world }", "takes 1 argument(s), got 2"),
        ("effect e { displace = color.xyzwx }", "at most 4 components"),
        (
            "effect e { param a: float = 1\n param a: float = 2\n displace = vec3(a) }",
            "defined twice",
        ),
        ("effect e { displace = wind(vec4(1), 1, 1) }", "need `import std`"),
        (
            "effect e { variants { players: 2 } input p: vec4[players]\n displace = p.xyz }",
            "index it",
        ),
        (
            "effect e { variants { players: 2, 4 } input p: vec4[players]\n displace = p[3].xyz }",
            "out of bounds",
        ),
        ("effect e { /* never closed ", "unterminated block comment"),
        ("effect e { }", "has no `displace"),
    ],
)
def test_rejected_sources(src, message):
    assert message in _errors(src)


def test_non_utf8_and_binary_files_are_rejected(tmp_path):
    bad = tmp_path / "bad.sway"
    bad.write_bytes(b"effect e { displace = vec3(0) }\n\xff\xfe")
    with pytest.raises(SwayError, match="invalid UTF-8"):
        check_file(bad)
    bad.write_bytes(b"\x00\x01\x02")
    with pytest.raises(SwayError, match="NUL bytes"):
        check_file(bad)


def _let_chain(n: int, step: str) -> str:
    lets = "".join(f"  let a{i} = {step.format(p=f'a{i - 1}')};\n" for i in range(1, n + 1))
    return f"effect e {{\n  input time: float @time\n  let a0 = world * 0.001;\n{lets}  displace = a{n}\n}}\n"


def test_a_long_chain_of_lets_needs_no_python_stack():
    """Every stage after the parser walks the IR without recursion: 3000 lets, printed by every
    target, under a recursion limit of 400 frames (a recursive printer needs ~3 per let)."""
    import sys

    single = _let_chain(3000, "{p} * 0.999 + vec3(time, 0, 0)")  # each let used once
    shared = _let_chain(3000, "{p} * {p} * 0.5 + vec3(0.25)")  # each let used twice
    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(400)
    try:
        (one,) = compile_file("t.sway", text=single)
        (two,) = compile_file("t.sway", text=shared)
        value = _eval(one.effect, time=np.array([2.0]))
    finally:
        sys.setrecursionlimit(limit)
    assert list(one.variants[0].files) == list(TARGET_NAMES)  # every target printed it
    # used once: inlined into one expression 3000 operations deep
    code = one.variants[0].files["glsl300es"]["vertex"][1]
    ret = next(line for line in code.splitlines() if line.lstrip().startswith("return ("))
    inner = "sway_world * 0.000999 + sway_t1"  # the scalars multiplied first (ir/optimize.py)
    assert (
        ret
        == f"    return {'(' * 2999}{inner}{') * 0.999 + sway_t1' * 2999};  // from t.sway:3003:15"
    )
    # used twice: one temporary per let, in order
    code = two.variants[0].files["glsl300es"]["vertex"][1]
    assert code.count("vec3 sway_t") == 3000
    assert "vec3 sway_t3000 = sway_t2999 * sway_t2999 * 0.5 + vec3(0.25);" in code
    # a_n = 0.999^n a_0 + t (1 - 0.999^n) / (1 - 0.999) in x
    decay = 0.999**3000
    world = np.array([[1.0, 2.0, 3.0], [0.5, -1.0, 0.25]])
    expected = world * 0.001 * decay
    expected[:, 0] += 2.0 * (1 - decay) / 0.001
    np.testing.assert_allclose(value, expected, rtol=1e-9)


def test_terms_calling_terms_too_deep_to_check_say_so():
    n = 1500  # enough that the terms left after the deepest stack pass MAX_CHECKED
    terms = "".join(
        f"term t{i}(x: vec3) -> vec3 {{ t{i - 1}(x) * 0.5 + x }}\n" for i in range(1, n + 1)
    )
    src = f"term t0(x: vec3) -> vec3 {{ x }}\n{terms}effect e {{ displace = t{n}(world) }}\n"
    text = _errors(src)
    # the terms the effect's call did not reach are checked one by one after it, and copying
    # their bodies (each holds all below it) passes terms.MAX_CHECKED: that is said first
    lines = text.splitlines()
    assert re.fullmatch(
        r"t\.sway:\d+:30: error: term calls copy over 200000 operations into the program's "
        r"terms \(`t\d+`'s body of \d+, copied here\): too large to check",
        lines[0],
    ), lines[0]
    head, line, caret, hint = lines[4:]
    # how deep it gets depends on the interpreter's frames (~725 in CPython 3.11)
    assert re.fullmatch(
        rf"t\.sway:{n + 2}:1: error: terms call each other (\d+) deep "
        rf"\(`t{n}` -> `t{n - 1}` -> `t{n - 2}` -> \.\.\. -> `t(\d+)` -> `t(\d+)`\): "
        r"too deep to check",
        head,
    ), head
    depth, last = (int(x) for x in re.search(r" (\d+) deep.*`t(\d+)`\)", head).groups())
    assert 300 < depth < n and last == n - depth + 1
    assert hint == (
        "  = hint: each call is checked inside the one that makes it; call some of them one "
        "after another from the effect (`let a = inner(x); let b = outer(a);`) or merge them"
    )
    assert text.count("error:") == 2


def test_an_effects_own_alpha_cutoff_keeps_the_built_in_range_unless_it_gives_one(tmp_path):
    src = tmp_path / "a.sway"
    ranges = {}
    for decl in ("= 0.3", "= 0.3 in [0, 4]"):
        src.write_text(f"effect a {{\n  param alpha_cutoff: float {decl}\n  displace = world }}\n")
        (effect,) = check_file(src)
        (u,) = [u for u in effect.uniforms if u.name == "alpha_cutoff"]
        ranges[decl] = (u.default, u.range)
    assert ranges == {"= 0.3": (0.3, (0.0, 1.0)), "= 0.3 in [0, 4]": (0.3, (0.0, 4.0))}
