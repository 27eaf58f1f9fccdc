"""Property tests: no input makes the compiler crash or hang, rejected input writes nothing, and
whatever the checker accepts, the real validators accept too."""

from __future__ import annotations

import os
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from swaygen.compiler import compile_file
from swaygen.diagnostics import SwayError
from swaygen.project.build import build

ROOT = Path(__file__).resolve().parent.parent
SPECS = [p.read_text() for p in sorted((ROOT / "spec").rglob("*.sway"))]
TOKENS = [
    "effect", "term", "layout", "param", "input", "channel", "variants", "let", "displace",
    "sum", "in", "import", "std", "alpha", "players", "shots", "discard", "blend", "e", "x",
    "world", "color", "uv", "normal", "position", "vec3", "vec4", "float", "sin", "clamp",
    "mix", "wind", "touch", "{", "}", "(", ")", "[", "]", ",", ";", ":", "=", "+", "-", "*",
    "/", ".", "@", "->", ".xyz", ".w", ".q", ".rgbx", ".xg", "1", "0.5", "2e3", "1e400", "10000", '"lib.sway"',
    "//", "/*", "*/", "\n", " ", "\x00", "\u00e9",
]  # fmt: skip

FUZZ = settings(
    max_examples=int(os.environ.get("SWAYGEN_FUZZ_EXAMPLES", "1000")),
    # ms per example: a hang or pathological slowness fails the test. Typical examples take
    # ~50 ms; an example that first touches a cold path (2.7 s seen on a loaded machine) must
    # not count as one.
    deadline=10_000,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)


def _compile_or_reject(text: str) -> bool:
    """True if accepted. Any exception other than SwayError is a bug and fails the test."""
    try:
        compile_file("fuzz.sway", text=text, variant_filter="*discard*")
    except SwayError as exc:
        assert exc.diagnostics and exc.render()  # every rejection explains itself
        return False
    return True


@FUZZ
@given(st.lists(st.sampled_from(TOKENS), max_size=60).map(" ".join))
def test_random_token_soup_never_crashes(text):
    _compile_or_reject(text)


@st.composite
def mutated_spec(draw):
    text = draw(st.sampled_from(SPECS))
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(text)))
        j = min(len(text), i + draw(st.integers(0, 12)))
        insert = draw(st.sampled_from(["", *TOKENS]) | st.text(max_size=3))
        text = text[:i] + insert + text[j:]
    return text


@FUZZ
@given(mutated_spec())
def test_mutated_specs_never_crash(text):
    _compile_or_reject(text)


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(mutated_spec())
def test_a_rejected_source_writes_nothing(tmp_path_factory, text):
    tmp = tmp_path_factory.mktemp("fuzz")
    src = tmp / "fuzz.sway"
    src.write_text(text, encoding="utf-8")
    result = build([src], out_dir=tmp / "out", targets=["wgsl", "glsl100"])
    if result.failures:
        written = (
            [p for p in (tmp / "out").rglob("*") if p.is_file()] if (tmp / "out").exists() else []
        )
        assert all(p.name == ".swaygen-cache.json" for p in written), written


# ---- accepted programs must compile in every target ----
VEC = {1: "float", 2: "vec2", 3: "vec3", 4: "vec4"}
LEAVES = {
    1: ["world.x", "color.g", "k", "t", "0.5", "uv.y", "2", "uv1.x"],
    2: ["uv", "world.xz", "color.ba", "uv1"],
    3: [
        "world",
        "position",
        "normal",
        "color.rgb",
        "world_normal",
        "object_origin",
        "transform_point(model, position)",
        "transform_dir(model, normal)",
    ],
    4: ["color", "vec4(world, 1)", "(model * color)"],
}


@st.composite
def typed_expr(draw, n: int, depth: int = 0) -> str:
    """A random expression of type VEC[n] that the checker must accept."""
    if depth > 3:
        return draw(st.sampled_from(LEAVES[n]))
    sub = lambda m: typed_expr(m, depth + 1)  # noqa: E731
    kind = draw(
        st.sampled_from(["leaf", "bin", "scalar", "call", "call3", "swz", "ctor", "reduce"])
    )
    if kind == "leaf":
        return draw(st.sampled_from(LEAVES[n]))
    if kind == "bin":
        op = draw(st.sampled_from("+-*"))
        return f"({draw(sub(n))} {op} {draw(sub(n))})"
    if kind == "scalar":
        return f"({draw(sub(1))} * {draw(sub(n))} / (1.5 + abs({draw(sub(1))})))"
    if kind == "call":
        fn = draw(st.sampled_from(["sin", "cos", "fract", "saturate", "abs", "floor", "sign"]))
        return f"{fn}({draw(sub(n))})"
    if kind == "call3":
        fn = draw(st.sampled_from(["mix", "clamp", "smoothstep"]))
        if fn == "smoothstep":
            return f"smoothstep(0, 2, {draw(sub(n))})"
        if fn == "clamp":
            return f"clamp({draw(sub(n))}, -1, 1)"
        return f"mix({draw(sub(n))}, {draw(sub(n))}, {draw(sub(1))})"
    if kind == "swz":
        comps = "".join(draw(st.lists(st.sampled_from("xyzw"), min_size=n, max_size=n)))
        return f"({draw(sub(4))}).{comps}"
    if kind == "ctor" and n > 1:
        return f"vec{n}({draw(sub(1))}, {draw(sub(n - 1))})"
    if kind == "reduce" and n == 1:
        m = draw(st.integers(2, 4))
        fn = draw(st.sampled_from(["length", "dot", "distance"]))
        args = draw(sub(m)) if fn == "length" else f"{draw(sub(m))}, {draw(sub(m))}"
        return f"{fn}({args})"
    return draw(st.sampled_from(LEAVES[n]))


# a players' sum first in the chain: reading the slots, or invariant across them (a constant,
# or the same value each time: written out, its partial sums fold, which once crashed the
# printer there)
SUM_BODIES = ["p[i].xyz * w", "vec3(w)", "vec3(1.0)", "p[i].xyz * w + vec3(2.0)"]


@settings(
    max_examples=20, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(typed_expr(3), typed_expr(1), st.sampled_from(SUM_BODIES))
def test_whatever_the_checker_accepts_the_validators_accept(tmp_path_factory, body, weight, each):
    from swaygen import validate_jobs
    from swaygen.project.jobs import validation_jobs

    source = f"""
    effect g {{
      param k: float = 0.5 in [0, 1]
      input t: float @time
      input p: vec4[players] @player_position
      variants {{ alpha: discard  players: 1, 3, 4 }}
      let w = {weight};
      displace = sum i in players {{ {each} }} + {body} * 0.1 + sum i in players {{ p[i].xyz * w }}
    }}
    """
    tmp = tmp_path_factory.mktemp("typed")
    src = tmp / "g.sway"
    src.write_text(source)
    result = build([src], out_dir=tmp / "out")
    assert not result.failures, result.failures[0].error.render()
    failed = [r for r in validate_jobs(validation_jobs(result.manifests)) if not r.ok]
    assert not failed, [str(f) for r in failed for f in r.findings][:5]
