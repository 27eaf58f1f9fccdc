"""Fields: state on a world-space grid around a focus, updated once a frame by a generated pass.

    field trample: vec4 size 128 extent 8 focus player_position[0] {
      init = vec4(0)
      let k = ...;
      update = prev + ...
    }

`size` x `size` texels (a power of two) cover `extent` x `extent` metres of the xz plane,
texel_size = extent / size. A world cell (integer) k = floor(world.xz / texel_size) is kept in
the texel k mod size (toroidal addressing): the window is the cells origin .. origin + size - 1,
where origin = floor(focus.xz / texel_size) - size / 2, which the engine computes each frame on
the CPU in double precision (the large-world convention: big numbers stay off the GPU) and
passes to the update pass and the vertex stage (`NAME_origin`, a vec2 of whole numbers). A
move of the focus re-simulates nothing: a texel whose cell is the same as last frame's keeps
its state, one whose cell entered the window is reset to `init`.

The update pass computes each texel's new state from `prev` (its state last frame), `cell`
(the xz world centre of its cell) and the effect's params and inputs, `sum`s included; it sees
no vertex. The vertex stage reads a field with `field_at(field, position)` (a vec3 world
position or a vec2 xz): one nearest fetch at the cell's texel, `init` outside the window.

IR: the pass is one DAG (`pass_node`) over the uniforms PREV (the texel's previous state),
TEXEL (its index, 0 .. size - 1 per axis, as floats), ORIGIN and PREV_ORIGIN (this frame's and
last frame's window origins), printed by the targets' update passes and evaluated by NumPy.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from swaygen.diagnostics import Span
from swaygen.front import ast
from swaygen.ir.effect import Sampler, Uniform
from swaygen.ir.nodes import BOOL, FLOAT, TEXTURE, TYPES, VEC2, VEC3, VEC4, Graph, Node, walk
from swaygen.ir.report import Abort
from swaygen.ir.scope import Scope
from swaygen.ir.textures import SAMPLE, sample_level, texture_misused

if TYPE_CHECKING:
    from swaygen.ir.expressions import Expressions

FIELD_AT = "field_at"
PREV = "sway_field_prev"
CELL = "sway_field_cell"  # internal to the checked update: replaced in pass_node
TEXEL = "sway_field_texel"
ORIGIN = "sway_field_origin"
PREV_ORIGIN = "sway_field_prev_origin"
PASS_UNIFORMS = (PREV, TEXEL, ORIGIN, PREV_ORIGIN)
MAX_SIZE = 4096
STATE_TYPES = ("float", "vec2", "vec3", "vec4")
FIELD_RANGE = (-1e6, 1e6)  # a field's components, for the range analysis (no `in [..]` yet)


@dataclass(frozen=True)
class FieldRef:
    """A field's name in scope: it can only be read with `field_at`."""

    field: Field


@dataclass(frozen=True)
class Field:
    name: str
    type: object  # FLOAT .. VEC4: the state of one texel
    size: int  # texels along x and along z (a power of two)
    extent: float  # metres the window spans along x and along z
    focus: Node  # vec2: the xz the window centres on (params and inputs only)
    focus_text: str  # as written, for the manifest
    init: Node  # a texel's state when its cell enters the window (params only)
    update: Node  # its new state, reading `prev` and `cell` (unsized sums)
    doc: str | None
    span: Span

    @property
    def texel_size(self) -> float:
        return self.extent / self.size

    @property
    def origin_uniform(self) -> str:
        return f"{self.name}_origin"


def declare_fields(eff: ast.EffectDef, scope: Scope, exprs: Expressions) -> list[Field]:
    """Check every `field` of the effect; bind each name (a FieldRef) and its origin uniform in
    scope. The texture and origin uniforms are `field_uniforms(fields)`."""
    out = []
    for decl in eff.fields:
        if scope.lookup(decl.name) is not None or any(f.name == decl.name for f in out):
            exprs.report.err(f"`{decl.name}` is already defined", decl.span)
            continue
        try:
            f = _field(decl, scope, exprs)
        except Abort:
            scope.names[decl.name] = None
            continue
        if f is None:
            scope.names[decl.name] = None
            continue
        scope.names[decl.name] = FieldRef(f)
        out.append(f)
    return out


def _field(decl: ast.FieldDef, scope: Scope, exprs: Expressions) -> Field | None:
    report, g = exprs.report, exprs.graph
    ty = TYPES.get(decl.type.name)
    if ty is None or ty.name not in STATE_TYPES or decl.type.array_axis is not None:
        report.fail(
            f"a field's state is a float or a vector, not `{decl.type.name}`",
            decl.type.span,
            "float, vec2, vec3 or vec4: one RGBA32F texel",
        )
    n = decl.size
    if not 2 <= n <= MAX_SIZE or n & (n - 1):
        report.fail(
            f"a field's size is a power of two from 2 to {MAX_SIZE}, not {n}",
            decl.size_span,
            "the toroidal wrap (cell mod size) then divides exactly in 32-bit floats",
        )
    extent = exprs._value(exprs.expr(decl.extent, scope), decl.extent.span)
    if not extent.is_const or extent.type != FLOAT or not extent.value > 0:
        report.fail("a field's extent is a positive constant (metres)", decl.extent.span)
    focus = exprs._value(exprs.expr(decl.focus, scope), decl.focus.span)
    if focus.type in (VEC3, VEC4):
        focus = exprs.swizzle(focus, "xz", decl.focus.span)
    if focus.type != VEC2:
        report.fail(
            f"a field's focus is a world position (vec3 or vec4: its xz; or a vec2 xz), "
            f"not a {focus.type}",
            decl.focus.span,
        )
    _only_uniforms(focus, "focus", decl.focus.span, exprs)
    inner = Scope(
        {"prev": g.make("uniform", ty, (), PREV), "cell": g.make("uniform", VEC2, (), CELL)},
        scope,
    )
    init = exprs._value(exprs.expr(decl.init, inner), decl.init.span)
    if init.type != ty:
        report.fail(f"the field's init is a {ty}, not a {init.type}", decl.init.span)
    _only_uniforms(init, "init", decl.init.span, exprs)
    for let in decl.lets:
        exprs.let(let, inner)
    update = exprs._value(exprs.expr(decl.update, inner), decl.update.span)
    if update.type != ty:
        report.fail(
            f"a field's update is its new state, a {ty}, not a {update.type}", decl.update.span
        )
    _no_vertex(update, decl.update.span, exprs)
    return Field(
        decl.name, ty, n, float(extent.value), focus, _text(decl.focus), init, update,
        decl.doc, decl.span,
    )  # fmt: skip


def _text(e: ast.Expr) -> str:
    if isinstance(e, ast.Name):
        return e.name
    if isinstance(e, ast.Index) and isinstance(e.value, ast.Name):
        idx = e.index
        if isinstance(idx, ast.Number):
            return f"{e.value.name}[{int(idx.value)}]"
    if isinstance(e, ast.Field):
        return f"{_text(e.value)}.{e.name}"
    return "<expression>"


def _only_uniforms(node: Node, what: str, span: Span, exprs: Expressions) -> None:
    """Focus and init: the engine's values only (no vertex, no state, no other field)."""
    for n in walk(node):
        bad = None
        if n.op == "vertex":
            bad = f"the vertex value `{n.value}`"
        elif n.op == "uniform" and n.value in (PREV, CELL):
            bad = "`prev`" if n.value == PREV else "`cell`"
        elif n.op in ("sample", "sum", "loopvar"):
            bad = "a texture, a field or a sum"
        if bad is not None:
            exprs.report.fail(
                f"a field's {what} reads {bad}",
                span,
                "it is one value a frame: params and inputs only",
            )


def _no_vertex(node: Node, span: Span, exprs: Expressions) -> None:
    for n in walk(node):
        if n.op == "vertex":
            exprs.report.fail(
                f"a field's update sees no vertex (it reads `{n.value}`)",
                n.span or span,
                "the update runs once per texel: `cell` is the texel's xz world position",
            )
        if n.op == "sample":
            exprs.report.fail(
                "a field's update samples no texture and reads no field but its own `prev`",
                n.span or span,
            )


def field_uniforms(fields: list[Field]) -> list[Uniform]:
    """Each field's state texture (sampled nearest, one level) and its window origin."""
    out = []
    for f in fields:
        doc = f"the field `{f.name}`'s state (see the manifest's `fields`)"
        out.append(
            Uniform(
                f.name,
                TEXTURE,
                "param",
                f.name,
                None,
                None,
                FIELD_RANGE,
                f.span,
                doc,
                Sampler("black", "nearest", "repeat"),
            )  # fmt: skip
        )
        out.append(
            Uniform(
                f.origin_uniform,
                VEC2,
                "input",
                "field_origin",
                None,
                None,
                None,
                f.span,
                f"the field `{f.name}`'s window origin: floor(focus.xz / {f.texel_size:g}) - "
                f"{f.size // 2}, whole numbers, computed in double precision",
            )  # fmt: skip
        )
    return out


def _floor_mod(g: Graph, a: Node, n: float) -> Node:
    """a mod n for whole numbers a (vec2) and n a power of two: exact in float32."""
    nn = g.const((n, n), VEC2)
    q = g.make("call", VEC2, (g.make("binop", VEC2, (a, nn), "/"),), "floor")
    return g.make("binop", VEC2, (a, g.make("binop", VEC2, (q, nn), "*")), "-")


def _inside(g: Graph, k: Node, origin: Node, n: int) -> Node:
    """Whether the whole-number cell k lies in the window origin .. origin + n - 1 (bool)."""
    d = g.make("binop", VEC2, (k, origin), "-")
    lo = g.make("call", VEC2, (g.const((0.0, 0.0), VEC2), d), "step")
    hi = g.make("call", VEC2, (d, g.const((n - 1.0, n - 1.0), VEC2)), "step")
    both = g.make("binop", VEC2, (lo, hi), "*")
    x = g.make("swizzle", FLOAT, (both,), "x")
    y = g.make("swizzle", FLOAT, (both,), "y")
    return g.make("compare", BOOL, (g.make("binop", FLOAT, (x, y), "*"), g.const(0.5, FLOAT)), ">")


def cell_of_texel(g: Graph, f: Field, texel: Node, origin: Node) -> Node:
    """The whole-number world cell a texel holds in the window at origin."""
    return g.make(
        "binop",
        VEC2,
        (origin, _floor_mod(g, g.make("binop", VEC2, (texel, origin), "-"), f.size)),
        "+",
    )


def pass_node(g: Graph, f: Field) -> Node:
    """The texel's new state: its update where its cell was in last frame's window too, init
    where the cell has just entered it (on the first frame the engine passes a previous origin
    at least `size` away, so every texel is reset)."""
    texel = g.make("uniform", VEC2, (), TEXEL)
    origin = g.make("uniform", VEC2, (), ORIGIN)
    prev_origin = g.make("uniform", VEC2, (), PREV_ORIGIN)
    k = cell_of_texel(g, f, texel, origin)
    ts = g.const((f.texel_size,) * 2, VEC2)
    centre = g.make(
        "binop", VEC2, (g.make("binop", VEC2, (k, g.const((0.5, 0.5), VEC2)), "+"), ts), "*"
    )
    update = g.substitute(
        f.update, lambda n: centre if n.op == "uniform" and n.value == CELL else None
    )
    return g.make("select", f.type, (_inside(g, k, prev_origin, f.size), update, f.init))


def misused(found: object, name: str, span: Span, report) -> None:
    """A texture or a field read as a value: it can only be sampled or read with `field_at`."""
    if not isinstance(found, FieldRef):
        texture_misused(name, span, report)
    report.fail(
        f"`{name}` is a field; it can only be read with `{FIELD_AT}`",
        span,
        f"e.g. `{FIELD_AT}({name}, world)` (its state at this vertex's cell)",
    )


def field_at(exprs: Expressions, e: ast.Call, scope: Scope) -> Node:
    """`field_at(field, position)`: the field's state at the cell of a world position."""
    fail = exprs.report.fail
    g = exprs.graph
    if len(e.args) != 2:
        fail(
            f"`{FIELD_AT}` takes 2 argument(s), got {len(e.args)}", e.span, "field_at(field, world)"
        )
    first = e.args[0]
    found = scope.lookup(first.name) if isinstance(first, ast.Name) else None
    if not isinstance(found, FieldRef):
        if found is None and isinstance(first, ast.Name) and scope.defines(first.name):
            raise Abort
        fail(
            f"the first argument of `{FIELD_AT}` is a field",
            first.span,
            "declare one: `field trample: vec4 size 128 extent 8 focus player_position[0] {...}`",
        )
    f = found.field
    p = exprs._value(exprs.expr(e.args[1], scope), e.args[1].span)
    if p.type in (VEC3, VEC4):
        p = exprs.swizzle(p, "xz", e.args[1].span)
    if p.type != VEC2:
        fail(
            f"`{FIELD_AT}` reads at a world position (vec3, or a vec2 xz), not a {p.type}",
            e.args[1].span,
        )
    scale = g.const((f.size / f.extent,) * 2, VEC2)
    k = g.make("call", VEC2, (g.make("binop", VEC2, (p, scale), "*"),), "floor")
    # the texel k mod size, at its centre: fract((k + 0.5) / size), the same float32 as
    # ((k mod size) + 0.5) / size (size a power of two: the division and fract are exact for
    # |k| < 2^22 cells) in 3 operations instead of 6
    inv = g.const((1.0 / f.size,) * 2, VEC2)
    centre = g.make("binop", VEC2, (k, g.const((0.5, 0.5), VEC2)), "+")
    uv = g.make("call", VEC2, (g.make("binop", VEC2, (centre, inv), "*"),), "fract")
    sample = g.make("sample", VEC4, (uv, g.const(0.0, FLOAT)), f.name, e.span)
    state = sample if f.type == VEC4 else exprs.swizzle(sample, "xyzw"[: f.type.size], e.span)
    origin = g.make("uniform", VEC2, (), f.origin_uniform)
    return g.make("select", f.type, (_inside(g, k, origin, f.size), state, f.init), None, e.span)


# the calls that take no plain values first (a texture, a field): the checker's own
SPECIAL_CALLS = {SAMPLE: sample_level, FIELD_AT: field_at}
