"""Texture parameters and their one use: `sample_level(texture, uv, level) -> vec4`.

`param wind_noise: texture2d = gray filter linear wrap repeat "rgb = wind"` declares a texture
with its default (what the engine binds when no texture is given: white, black, gray or a flat
normal map) and its sampler state (filter nearest | linear, wrap repeat | clamp | mirror; the
defaults are linear and repeat). The vertex stage samples it at an explicit level of detail;
the result's components are in [0, 1] (a unorm texture) unless the declaration gives a range
(`= black in [-1, 1]` for a float texture). A texture is no value: it is never computed with,
passed to a term, or stored in a `let`.

The IR node: op `sample`, value = the texture's name, args = (uv: vec2, level: float), vec4.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from swaygen.diagnostics import Span, did_you_mean
from swaygen.front import ast
from swaygen.ir.effect import FILTERS, TEXTURE_DEFAULTS, WRAPS, Sampler, Uniform
from swaygen.ir.nodes import FLOAT, TEXTURE, VEC2, VEC4, Node
from swaygen.ir.report import Abort, Report
from swaygen.ir.scope import Scope, TextureParam

if TYPE_CHECKING:
    from swaygen.ir.expressions import Expressions

SAMPLE = "sample_level"
SAMPLE_HINT = f"`{SAMPLE}(texture, uv, level)`: uv a vec2 in texture space, level a float (0: the full-size level)"
UNORM_RANGE = (0.0, 1.0)  # a unorm texture's components: the defaults' and an 8-bit image's


def declare_texture(decl: ast.Param | ast.Input, exprs: Expressions) -> Uniform | None:
    """The uniform of a texture parameter (None where it is reported as wrong)."""
    report = exprs.report
    if isinstance(decl, ast.Input):
        report.err(
            "a texture is a material parameter, not a per-frame input",
            decl.span,
            f"declare `param {decl.name}: texture2d = white` (defaults: {_defaults()})",
        )
        return None
    if decl.type.array_axis is not None:
        report.err("texture parameters cannot be arrays", decl.type.span)
        return None
    ok = True
    default = decl.default
    if not isinstance(default, ast.Name) or default.name not in TEXTURE_DEFAULTS:
        written = default.name if isinstance(default, ast.Name) else None
        hint = did_you_mean(written, set(TEXTURE_DEFAULTS)) if written else None
        report.err(
            f"a texture's default is one of {_defaults()}",
            default.span,
            hint or "the texture the engine binds when none is given, as Unity and Godot do",
        )
        ok = False
    options: dict[str, str] = {}
    for opt in decl.sampler:
        allowed = FILTERS if opt.key == "filter" else WRAPS
        if opt.key in options:
            report.err(f"`{opt.key}` is given twice", opt.span)
            ok = False
        elif opt.value not in allowed:
            report.err(
                f"unknown {opt.key} `{opt.value}`",
                opt.value_span,
                did_you_mean(opt.value, set(allowed)) or f"{opt.key}: " + " | ".join(allowed),
            )
            ok = False
        options[opt.key] = opt.value
    rng = _range(decl, exprs)
    if not ok or rng is False or decl.semantic is not None:
        if decl.semantic is not None:
            report.err("a texture parameter takes no semantic", decl.span)
        return None
    sampler = Sampler(default.name, options.get("filter", "linear"), options.get("wrap", "repeat"))
    return Uniform(
        decl.name, TEXTURE, "param", decl.name, None, None, rng, decl.span, decl.doc, sampler
    )


def _defaults() -> str:
    return ", ".join(TEXTURE_DEFAULTS)


def _range(decl: ast.Param, exprs: Expressions):
    """The declared range of the texture's components: None (unorm), (lo, hi) or False
    (reported)."""
    if decl.range is None:
        return None
    empty = Scope({})
    try:
        lo, hi = (exprs.expr(e, empty) for e in decl.range)
    except Abort:
        return False
    for node, e in ((lo, decl.range[0]), (hi, decl.range[1])):
        if not node.is_const or node.type != FLOAT:
            exprs.report.err("a range bound must be a constant number", e.span)
            return False
    if lo.value > hi.value:
        exprs.report.err(f"empty range [{lo.value:g}, {hi.value:g}]", decl.range[0].span)
        return False
    return (lo.value, hi.value)


def sampler_misplaced(decl: ast.Param, report: Report) -> bool:
    """A sampler state on a parameter that is not a texture: reported (True)."""
    if not decl.sampler:
        return False
    report.err(
        f"`{decl.sampler[0].key}` is a texture's sampler state; `{decl.name}` is a {decl.type.name}",
        decl.sampler[0].span,
        "only `param NAME: texture2d = DEFAULT filter F wrap W` takes one",
    )
    return True


def texture_misused(name: str, span: Span, report: Report):
    """A texture read as a value: it can only be sampled."""
    report.fail(
        f"`{name}` is a texture; it can only be the first argument of `{SAMPLE}`",
        span,
        f"e.g. `{SAMPLE}({name}, uv, 0.0)` (a vec4)",
    )


def sample_level(exprs: Expressions, e: ast.Call, scope: Scope) -> Node:
    """`sample_level(texture, uv, level)`: the texture's vec4 at uv, at that level of detail."""
    fail = exprs.report.fail
    if len(e.args) != 3:
        fail(f"`{SAMPLE}` takes 3 argument(s), got {len(e.args)}", e.span, SAMPLE_HINT)
    first = e.args[0]
    found = scope.lookup(first.name) if isinstance(first, ast.Name) else None
    if not isinstance(found, TextureParam):
        if found is None and isinstance(first, ast.Name) and scope.defines(first.name):
            raise Abort  # its declaration failed and was reported
        what = exprs._value(exprs.expr(first, scope), first.span).type
        fail(
            f"the first argument of `{SAMPLE}` is a texture parameter, not a {what}",
            first.span,
            "declare one: `param noise: texture2d = gray filter linear wrap repeat`",
        )
    uv, level = exprs._each(e.args[1:], lambda a: exprs._value(exprs.expr(a, scope), a.span))
    if uv.type != VEC2:
        fail(
            f"the uv of `{SAMPLE}` is a vec2 in texture space, not a {uv.type}",
            e.args[1].span,
            "e.g. `world.xz / 8` for a texture tiled every 8 m",
        )
    if level.type != FLOAT:
        fail(f"the level of `{SAMPLE}` is a float, not a {level.type}", e.args[2].span)
    return exprs.graph.make("sample", VEC4, (uv, level), found.name, e.span)


def texture_range(u: Uniform | None) -> tuple[float, float]:
    """The interval of each component a texture's samples lie in."""
    return u.range if u is not None and u.range is not None else UNORM_RANGE
