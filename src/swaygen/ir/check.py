"""The checker: resolved, typed AST -> EffectIR.

Terms are checked once, with placeholder parameters, and inlined at each call by substitution
into the interned graph, so a term used twice costs nothing extra and shared subexpressions
(`length(M)`, `1/s`, ...) are computed once in the emitted code.

Errors are collected (several per file) and raised together as one SwayError.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

from swaygen.diagnostics import Diagnostic, Span, SwayError, did_you_mean
from swaygen.front import ast
from swaygen.front.loader import Program
from swaygen.ir.builtins import BUILTINS
from swaygen.ir.effect import (
    ALPHA_MODES,
    FRAGMENT_UNIFORMS,
    VERTEX_VALUES,
    Channel,
    EffectIR,
    Uniform,
)
from swaygen.ir.names import reserved_reason
from swaygen.ir.nodes import (
    FLOAT,
    INT,
    MAT4,
    TEXTURE,
    TYPES,
    VEC2,
    VEC3,
    VEC4,
    Graph,
    Node,
    vec,
    walk,
)
from swaygen.ir.optimize import sum_of

VERTEX_TYPES = {"world": VEC3, "position": VEC3, "normal": VEC3, "color": VEC4, "uv": VEC2}
CHANNEL_ATTRIBUTES = ("color", "uv", "normal", "position")
CONSTRUCTORS = {"vec2": VEC2, "vec3": VEC3, "vec4": VEC4}
MAX_AXIS_SIZE = 64
GLES100_VERTEX_VECTORS = 128
SEMANTICS = {
    "model", "view_projection", "time", "wind", "stiffness", "touch_radius", "shot_radius",
    "player_position", "player_movement", "shot_position", "shot_vector", "albedo", "tint",
    "alpha_cutoff",
}  # fmt: skip
MAX_VARIANTS = 256  # per effect: each is a set of files and validator runs  # loop bounds beyond this are a mistake, not an effect


class _Abort(Exception):
    """Stop checking the current statement; a diagnostic has been recorded."""


@dataclass
class _Loop:
    node: Node
    axis: str


class _FragmentOnly:
    """A fragment-stage uniform (tint, alpha_cutoff): declared, but not visible to the vertex
    displacement."""


@dataclass
class _Array:
    node: Node
    axis: str


class _Scope:
    def __init__(self, names: dict[str, object], parent: _Scope | None = None):
        self.names = names
        self.parent = parent

    def _chain(self) -> Iterator[_Scope]:
        s: _Scope | None = self
        while s is not None:
            yield s
            s = s.parent

    def lookup(self, name: str):
        return next((s.names[name] for s in self._chain() if name in s.names), None)

    def defines(self, name: str) -> bool:
        """True if some scope binds `name`, even to None (a declaration that failed)."""
        return any(name in s.names for s in self._chain())

    def all_names(self) -> set[str]:
        return set().union(*(s.names for s in self._chain()))


class Checker:
    def __init__(self, program: Program):
        self.program = program
        self.graph = Graph()
        self.diags: list[Diagnostic] = []
        self.terms: dict[str, ast.TermDef] = {}
        self.layouts: dict[str, ast.LayoutDef] = {}
        self._term_ir: dict[str, tuple[list[Node], Node] | None] = {}
        self._term_stack: list[str] = []
        self.axes: dict[str, list[int]] = {}

    # ---- entry ----
    def check(self) -> list[EffectIR]:
        self._collect_definitions()
        effects = []
        seen: dict[str, Span] = {}
        for eff in self.program.root.effects:
            if eff.name in seen:
                self._err(
                    f"effect `{eff.name}` is defined twice", eff.span, f"first at {seen[eff.name]}"
                )
                continue
            seen[eff.name] = eff.span
            try:
                ir = self._effect(eff)
            except RecursionError:
                self._err("expression nested too deeply", eff.span)
                continue
            if ir is not None:
                effects.append(ir)
        # Terms nobody calls are still checked, so a library's mistakes are reported.
        for name in self.terms:
            if name not in self._term_ir:
                try:
                    self._checked_term(name, self.terms[name].span)
                except (_Abort, RecursionError):
                    pass
        if self.diags:
            raise SwayError(_dedupe(self.diags), self.program.sources)
        return effects

    def _vertex_values(self) -> dict[str, object]:
        """`world`, `position`, `normal`, `color`, `uv`: visible in every effect and term."""
        return {v: self.graph.make("vertex", VERTEX_TYPES[v], (), v) for v in VERTEX_VALUES}

    def _err(self, message: str, span: Span | None, hint: str | None = None) -> None:
        self.diags.append(Diagnostic(message, span, hint))

    def _fail(self, message: str, span: Span | None, hint: str | None = None):
        self._err(message, span, hint)
        raise _Abort

    def _collect_definitions(self) -> None:
        for mod in self.program.modules.values():
            for t in mod.terms:
                if t.name in BUILTINS or t.name in CONSTRUCTORS:
                    self._err(f"term `{t.name}` would hide the builtin of that name", t.span)
                elif t.name in self.terms:
                    first = self.terms[t.name].span
                    self._err(
                        f"term `{t.name}` is defined twice", t.span, f"first defined at {first}"
                    )
                else:
                    self.terms[t.name] = t
            for lay in mod.layouts:
                if lay.name in self.layouts:
                    first = self.layouts[lay.name].span
                    self._err(
                        f"layout `{lay.name}` is defined twice", lay.span, f"first at {first}"
                    )
                else:
                    self.layouts[lay.name] = lay

    # ---- effects ----
    def _effect(self, eff: ast.EffectDef) -> EffectIR | None:
        n_before = len(self.diags)
        alpha_modes, self.axes = self._axes(eff)
        scope = _Scope(self._vertex_values())
        channels = self._channels(eff, scope)
        uniforms = self._uniforms(eff, scope)
        for let in eff.lets:
            self._let(let, scope)
        displacement = None
        if not eff.displace:
            self._err(
                f"effect `{eff.name}` has no `displace = ...`",
                eff.span,
                "add e.g. `displace = wind(wind, stiffness, time) * loose`",
            )
        for d in eff.displace[1:]:
            self._err("`displace` is defined twice", d.span, "add the terms in one expression")
        if eff.displace:
            try:
                displacement = self._expr(eff.displace[0].value, scope)
                if displacement.type != VEC3:
                    self._err(
                        f"`displace` must be a vec3 world-space offset, not {displacement.type}",
                        eff.displace[0].value.span,
                    )
            except _Abort:
                pass
        self._uniform_budget(eff, uniforms)
        if len(self.diags) > n_before or displacement is None:
            return None
        return EffectIR(
            name=eff.name,
            path=eff.path,
            uniforms=uniforms,
            channels=channels,
            alpha_modes=alpha_modes,
            axes=self.axes,
            displacement=displacement,
            graph=self.graph,
            sources=self.program.sources,
            span=eff.span,
            warnings=_unused(uniforms, displacement),
        )

    def _axes(self, eff: ast.EffectDef) -> tuple[list[str], dict[str, list[int]]]:
        alpha: list[str] | None = None
        axes: dict[str, list[int]] = {}
        for ax in eff.axes:
            if ax.name == "alpha" and alpha is None and "alpha" not in axes:
                alpha = []
                for v in ax.values:
                    if v not in ALPHA_MODES:
                        self._err(
                            f"unknown alpha mode `{v}`",
                            ax.span,
                            did_you_mean(str(v), set(ALPHA_MODES)) or "alpha modes: discard, blend",
                        )
                    elif v in alpha:
                        self._err(f"alpha mode `{v}` listed twice", ax.span)
                    else:
                        alpha.append(v)
                continue
            if ax.name in axes or ax.name == "alpha":
                self._err(f"variant axis `{ax.name}` is defined twice", ax.span)
                continue
            sizes: list[int] = []
            for v in ax.values:
                if not isinstance(v, int):
                    self._err(f"axis `{ax.name}` takes loop sizes (integers), not `{v}`", ax.span)
                elif not 1 <= v <= MAX_AXIS_SIZE:
                    self._err(
                        f"axis `{ax.name}` size {v} is out of range",
                        ax.span,
                        f"sizes must be between 1 and {MAX_AXIS_SIZE}",
                    )
                elif v in sizes:
                    self._err(f"size {v} listed twice on axis `{ax.name}`", ax.span)
                else:
                    sizes.append(v)
            axes[ax.name] = sizes or [1]
        count = len(alpha or ALPHA_MODES) * math.prod(len(v) for v in axes.values())
        if count > MAX_VARIANTS:
            span = next((ax.span for ax in eff.axes), eff.span)
            self._err(
                f"{count} variants is too many (at most {MAX_VARIANTS} per effect)",
                span,
                "each variant is a set of shader files; trim the axis values",
            )
        return alpha or list(ALPHA_MODES), axes

    def _channels(self, eff: ast.EffectDef, scope: _Scope) -> list[Channel]:
        binds: list[tuple[ast.ChannelBind, str | None]] = []
        for use in eff.layouts:
            lay = self.layouts.get(use.name)
            if lay is None:
                self._err(
                    f"unknown layout `{use.name}`",
                    use.span,
                    did_you_mean(use.name, set(self.layouts)) or _import_hint(self.layouts),
                )
                continue
            binds.extend((b, lay.name) for b in lay.channels)
        binds.extend((b, None) for b in eff.channels)
        channels: list[Channel] = []
        for b, layout in binds:
            if b.name in scope.names:
                self._err(f"channel `{b.name}` is defined twice", b.span)
                continue
            if b.attribute not in CHANNEL_ATTRIBUTES:
                self._err(
                    f"channels bind vertex data (`color`, `uv`, `normal`), not `{b.attribute}`",
                    b.span,
                    did_you_mean(b.attribute, set(CHANNEL_ATTRIBUTES)),
                )
                continue
            src = scope.names[b.attribute]
            try:
                node = self._swizzle(src, b.component, b.span)
            except _Abort:
                continue
            scope.names[b.name] = node
            comps = node.value if node.op == "swizzle" else "xyzw"[: node.type.size]
            channels.append(
                Channel(b.name, b.attribute, comps, f"{b.attribute}.{b.component}", layout)
            )
        return channels

    def _uniforms(self, eff: ast.EffectDef, scope: _Scope) -> list[Uniform]:
        out = [
            Uniform("model", MAT4, "builtin", "model"),
            Uniform("view_projection", MAT4, "builtin", "view_projection"),
        ]
        declared: dict[str, Span] = {}
        empty = _Scope({})
        for decl in [*eff.params, *eff.inputs]:
            is_param = isinstance(decl, ast.Param)
            if decl.name in declared or decl.name in scope.names:
                self._err(f"`{decl.name}` is defined twice", decl.span)
                continue
            declared[decl.name] = decl.span
            scope.names[decl.name] = None  # poisoned until it checks: no follow-on errors
            why = reserved_reason(decl.name)
            if why and not (is_param and decl.name in ("tint", "alpha_cutoff")):
                self._err(
                    f"`{decl.name}` cannot be used as a parameter or input name", decl.span, why
                )
                continue
            ty = self._type(decl.type, allow_array=not is_param)
            if ty is None:
                continue
            default = rng = None
            if is_param:
                try:
                    default, rng = self._param_values(decl, ty, empty)
                except _Abort:
                    continue
            axis = decl.type.array_axis
            if not self._semantic_ok(decl, ty, axis):
                continue
            node = self.graph.make("uniform", ty, (), decl.name)
            scope.names[decl.name] = _Array(node, axis) if axis else node
            if decl.name in FRAGMENT_UNIFORMS:
                scope.names[decl.name] = _FragmentOnly()
            out.append(
                Uniform(
                    decl.name,
                    ty,
                    "param" if is_param else "input",
                    decl.semantic or decl.name,
                    axis,
                    default,
                    rng,
                    decl.span,
                )
            )
        names = {u.name for u in out}
        if "tint" not in names:
            out.append(Uniform("tint", VEC4, "param", "tint", None, (1.0, 1.0, 1.0, 1.0)))
        if "alpha_cutoff" not in names:
            out.append(
                Uniform("alpha_cutoff", FLOAT, "param", "alpha_cutoff", None, 0.5, (0.0, 1.0))
            )
        out.append(Uniform("albedo", TEXTURE, "param", "albedo"))
        for fixed, ty in (("tint", VEC4), ("alpha_cutoff", FLOAT)):
            u = next(u for u in out if u.name == fixed)
            if u.type != ty:
                self._err(f"`{fixed}` must be a {ty}", u.span)
        return out

    def _semantic_ok(self, decl: ast.Param | ast.Input, ty, axis: str | None) -> bool:
        """Semantics tell the engine (and the Unity target) what to bind; some have one shape."""
        sem = decl.semantic or decl.name
        if sem in ("model", "view_projection"):
            self._err(
                f"`@{sem}` is the generated shader's own matrix",
                decl.span,
                "the model and view-projection matrices are always declared",
            )
            return False
        if sem == "time" and (ty != FLOAT or axis or isinstance(decl, ast.Param)):
            self._err(
                "`@time` is a float input (seconds)", decl.span, "declare `input time: float @time`"
            )
            return False
        if decl.semantic and decl.semantic not in SEMANTICS:
            close = did_you_mean(decl.semantic, SEMANTICS)
            if close:
                self._err(
                    f"unknown semantic `@{decl.semantic}`",
                    decl.span,
                    close + " (custom semantics are fine, but not this close to a standard one)",
                )
                return False
        return True

    def _uniform_budget(self, eff: ast.EffectDef, uniforms: list[Uniform]) -> None:
        """GLSL ES 1.00 guarantees only 128 vec4 vertex uniforms (gl_MaxVertexUniformVectors).
        Counted conservatively: one vector per non-array uniform, four per matrix."""
        largest = {axis: max(sizes) for axis, sizes in self.axes.items()}
        used = 0
        for u in uniforms:
            if u.name in FRAGMENT_UNIFORMS:
                continue
            used += largest[u.array_axis] if u.array_axis else (4 if u.type == MAT4 else 1)
        if used > GLES100_VERTEX_VECTORS:
            sizes = ", ".join(f"{a}={n}" for a, n in largest.items())
            span = next((ax.span for ax in eff.axes if ax.name != "alpha"), eff.span)
            self._err(
                f"the largest variant ({sizes}) needs {used} vec4 vertex uniforms; "
                f"GLSL ES 1.00 guarantees only {GLES100_VERTEX_VECTORS}",
                span,
                "use smaller loop sizes or fewer per-player/per-shot inputs",
            )

    def _param_values(self, decl: ast.Param, ty, empty: _Scope):
        default = self._expr(decl.default, empty)
        if not default.is_const:
            self._fail("a parameter default must be a constant", decl.default.span)
        if default.type != ty:
            if default.type == FLOAT and ty.size > 1:
                default = self.graph.make("splat", ty, (default,))
            else:
                self._fail(
                    f"default is a {default.type}, but `{decl.name}` is a {ty}", decl.default.span
                )
        rng = None
        if decl.range is not None:
            lo, hi = (self._expr(e, empty) for e in decl.range)
            for node, e in ((lo, decl.range[0]), (hi, decl.range[1])):
                if not node.is_const or node.type != FLOAT:
                    self._fail("a range bound must be a constant number", e.span)
            if lo.value > hi.value:
                self._fail(f"empty range [{lo.value:g}, {hi.value:g}]", decl.range[0].span)
            rng = (lo.value, hi.value)
            vals = default.value if isinstance(default.value, tuple) else (default.value,)
            if any(not rng[0] <= v <= rng[1] for v in vals):
                self._fail(
                    f"default {_fmt(default.value)} is outside the range [{lo.value:g}, {hi.value:g}]",
                    decl.default.span,
                )
        return default.value, rng

    def _type(self, ref: ast.TypeRef, allow_array: bool):
        ty = TYPES.get(ref.name)
        if ty is None:
            self._err(
                f"unknown type `{ref.name}`",
                ref.span,
                did_you_mean(ref.name, set(TYPES)) or "types: float, vec2, vec3, vec4",
            )
            return None
        if ref.array_axis is not None:
            if not allow_array:
                self._err("only inputs can be arrays", ref.span)
                return None
            if ref.array_axis not in self.axes:
                self._err(
                    f"array size `{ref.array_axis}` is not a variant axis of this effect",
                    ref.span,
                    f"declare it in `variants {{ {ref.array_axis}: 1, 2, 4 }}`",
                )
                return None
            if ty != VEC4:
                self._err(
                    "array inputs must be vec4",
                    ref.span,
                    "vec4 arrays have the same 16-byte stride in every target; pack data into xyzw",
                )
                return None
        return ty

    def _let(self, let: ast.Let, scope: _Scope) -> None:
        if let.name in scope.names:
            self._err(f"`{let.name}` is defined twice", let.span)
            return
        try:
            scope.names[let.name] = self._expr(let.value, scope)
        except _Abort:
            scope.names[let.name] = None  # poisoned: later uses are not reported again

    # ---- terms ----
    def _checked_term(self, name: str, call_span: Span) -> tuple[list[Node], Node]:
        if name in self._term_stack:
            cycle = " -> ".join([*self._term_stack[self._term_stack.index(name) :], name])
            self._fail(
                f"term `{name}` is recursive ({cycle})", call_span, "terms cannot call themselves"
            )
        if name in self._term_ir:
            done = self._term_ir[name]
            if done is None:
                raise _Abort
            return done
        term = self.terms[name]
        self._term_stack.append(name)
        saved_axes, self.axes = self.axes, {}
        try:
            params: list[Node] = []
            names = self._vertex_values()
            bad = False
            for i, p in enumerate(term.params):
                ty = self._type(p.type, allow_array=False)
                if p.name in [q.name for q in term.params[:i]]:
                    self._err(f"parameter `{p.name}` is defined twice", p.span)
                    bad = True
                if ty is None:
                    bad = True
                    ty = FLOAT
                node = self.graph.make("param", ty, (), (name, i))
                params.append(node)
                names[p.name] = node
            result_ty = TYPES.get(term.result.name)
            if result_ty is None:
                self._err(f"unknown type `{term.result.name}`", term.result.span)
                bad = True
            body = self._block(term.body, _Scope(names))
            if result_ty is not None and body.type != result_ty:
                self._err(
                    f"term `{name}` returns {body.type}, but is declared `-> {result_ty}`",
                    term.body.result.span,
                )
                bad = True
            if bad:
                raise _Abort
            self._term_ir[name] = (params, body)
            return params, body
        except _Abort:
            self._term_ir[name] = None
            raise
        finally:
            self.axes = saved_axes
            self._term_stack.pop()

    def _inline(self, call: ast.Call, args: list[Node]) -> Node:
        term = self.terms[call.func]
        if len(args) != len(term.params):
            self._fail(
                f"term `{call.func}` takes {len(term.params)} argument(s), got {len(args)}",
                call.span,
                "(" + ", ".join(f"{p.name}: {p.type.name}" for p in term.params) + ")",
            )
        params, body = self._checked_term(call.func, call.func_span)
        for a, p, e, tp in zip(args, params, call.args, term.params, strict=True):
            if a.type != p.type:
                self._fail(
                    f"argument `{tp.name}` of `{call.func}` is a {p.type}, got {a.type}", e.span
                )
        by_param = {id(p): a for p, a in zip(params, args, strict=True)}
        return self.graph.substitute(body, lambda n: by_param.get(id(n)))

    # ---- expressions ----
    def _block(self, block: ast.Block, scope: _Scope) -> Node:
        inner = _Scope({}, scope)
        for let in block.lets:
            self._let(let, inner)
        return self._expr(block.result, inner)

    def _expr(self, e: ast.Expr, scope: _Scope) -> Node:
        node = self._expr_node(e, scope)
        if node.is_const and not _representable(node.value):
            self._fail(
                f"constant {_fmt(node.value)} is not a finite 32-bit float",
                e.span,
                "shaders compute in 32-bit floats: |x| must stay below 3.4e38",
            )
        if node.op == "binop" and node.value == "/" and node.args[1].is_const:
            if _has_zero(node.args[1].value):
                self._fail("division by a constant zero", e.span)
        return node

    def _expr_node(self, e: ast.Expr, scope: _Scope) -> Node:
        g = self.graph
        if isinstance(e, ast.Number):
            return g.const(e.value, FLOAT, e.span)
        if isinstance(e, ast.Name):
            return self._name(e, scope)
        if isinstance(e, ast.Unary):
            v = self._value(self._expr(e.operand, scope), e.operand.span)
            return g.make("neg", v.type, (v,), None, e.span)
        if isinstance(e, ast.Binary):
            a = self._value(self._expr(e.left, scope), e.left.span)
            b = self._value(self._expr(e.right, scope), e.right.span)
            if a.type == b.type or a.type == FLOAT or b.type == FLOAT:
                ty = a.type if a.type.size >= b.type.size else b.type
                return g.make("binop", ty, (a, b), e.op, e.span)
            verb = {"+": "add", "-": "subtract", "*": "multiply", "/": "divide"}[e.op]
            self._fail(
                f"cannot {verb} {a.type} and {b.type}",
                e.span,
                "use a swizzle such as `.xyz` to make the sizes match",
            )
        if isinstance(e, ast.Field):
            v = self._value(self._expr(e.value, scope), e.value.span)
            return self._swizzle(v, e.name, e.name_span, e.span)
        if isinstance(e, ast.Index):
            return self._index(e, scope)
        if isinstance(e, ast.Call):
            return self._call(e, scope)
        if isinstance(e, ast.Sum):
            return self._sum(e, scope)
        raise AssertionError(f"unhandled expression {type(e).__name__}")

    def _value(self, node: Node, span: Span) -> Node:
        if node.type == INT:
            self._fail(
                "a loop index can only index arrays",
                span,
                "per-player variation belongs in the data, e.g. in player_position.w",
            )
        return node

    def _name(self, e: ast.Name, scope: _Scope) -> Node:
        found = scope.lookup(e.name)
        if isinstance(found, _FragmentOnly):
            self._fail(
                f"`{e.name}` is a fragment-stage parameter; the displacement cannot read it",
                e.span,
                "declare a parameter of your own for the vertex stage",
            )
        if found is None:
            if scope.defines(e.name):
                raise _Abort  # poisoned by an earlier error: already reported
            hint = did_you_mean(e.name, scope.all_names())
            if e.name in self.terms or e.name in BUILTINS:
                hint = f"`{e.name}` is a function; call it with `{e.name}(...)`"
            self._fail(f"unknown name `{e.name}`", e.span, hint)
        if isinstance(found, _Array):
            self._fail(
                f"`{e.name}` is an array over `{found.axis}`; index it",
                e.span,
                f"e.g. `sum i in {found.axis} {{ {e.name}[i] }}`",
            )
        if isinstance(found, _Loop):
            return found.node
        return found  # type: ignore[return-value]

    def _swizzle(self, v: Node, comps: str, span: Span, whole: Span | None = None) -> Node:
        if v.type.size == 1:
            self._fail(f"cannot swizzle a {v.type}", span, "swizzles apply to vectors")
        sets = ("xyzw", "rgba")
        letters = next((s for s in sets if all(c in s for c in comps)), None)
        if letters is None:
            bad = next((c for c in comps if c not in "xyzwrgba"), None)
            hint = (
                f"`{bad}` is not a component; use x, y, z, w or r, g, b, a"
                if bad is not None
                else "do not mix xyzw and rgba letters"
            )
            self._fail(f"invalid swizzle `.{comps}`", span, hint)
        if len(comps) > 4:
            self._fail(f"invalid swizzle `.{comps}`: at most 4 components", span)
        for c in comps:
            if letters.index(c) >= v.type.size:
                self._fail(f"`.{comps}` reads component `{c}` of a {v.type}", span)
        canon = "".join("xyzw"[letters.index(c)] for c in comps)
        return self.graph.make("swizzle", vec(len(comps)), (v,), canon, whole or span)

    def _index(self, e: ast.Index, scope: _Scope) -> Node:
        arr = scope.lookup(e.value.name) if isinstance(e.value, ast.Name) else None
        if not isinstance(arr, _Array):
            self._fail("only array inputs can be indexed", e.value.span)
        if isinstance(e.index, ast.Number) and e.index.is_int:
            k = int(e.index.value)
            smallest = min(self.axes[arr.axis])
            if k >= smallest:
                self._fail(
                    f"index {k} is out of bounds for `{e.value.name}` in the `{arr.axis}={smallest}` variant",
                    e.index.span,
                )
            idx = self.graph.const(k, INT, e.index.span)
        else:
            found = scope.lookup(e.index.name) if isinstance(e.index, ast.Name) else None
            if not isinstance(found, _Loop):
                self._fail(
                    "an array index must be the variable of a `sum` or an integer literal",
                    e.index.span,
                )
            if found.axis != arr.axis:
                self._fail(
                    f"`{e.index.name}` runs over `{found.axis}`, but `{e.value.name}` has `{arr.axis}` elements",
                    e.index.span,
                )
            idx = found.node
        return self.graph.make("index", arr.node.type, (arr.node, idx), None, e.span)

    def _call(self, e: ast.Call, scope: _Scope) -> Node:
        args = [self._value(self._expr(a, scope), a.span) for a in e.args]
        if e.func in CONSTRUCTORS:
            return self._construct(e, CONSTRUCTORS[e.func], args)
        if e.func in self.terms:
            return self._inline(e, args)
        spec = BUILTINS.get(e.func)
        if spec is None:
            known = set(BUILTINS) | set(self.terms) | set(CONSTRUCTORS)
            hint = did_you_mean(e.func, known)
            if scope.lookup(e.func) is not None:
                hint = f"`{e.func}` is a value, not a function"
            elif hint is None and not self.terms:
                hint = "the standard terms need `import std`"
            self._fail(f"unknown function `{e.func}`", e.func_span, hint)
        if len(args) != spec.arity:
            self._fail(
                f"`{e.func}` takes {spec.arity} argument(s), got {len(args)}",
                e.span,
            )
        vectors = {a.type for a in args if a.type.size > 1}
        if len(vectors) > 1:
            names = " and ".join(sorted(str(t) for t in vectors))
            self._fail(f"`{e.func}` cannot mix {names} arguments", e.span)
        generic = spec.fixed or (vectors.pop() if vectors else FLOAT)
        if spec.vector_only and generic.size == 1:
            self._fail(f"`{e.func}` needs vector arguments", e.span)
        if spec.fixed and any(a.type != spec.fixed for a in args):
            self._fail(f"`{e.func}` takes {spec.fixed} arguments", e.span)
        args = [
            a if a.type == generic else self.graph.make("splat", generic, (a,), None, a.span)
            for a in args
        ]
        result = FLOAT if spec.returns == "float" else generic
        return self.graph.make("call", result, tuple(args), e.func, e.span)

    def _construct(self, e: ast.Call, ty, args: list[Node]) -> Node:
        if len(args) == 1 and args[0].type == FLOAT:
            return self.graph.make("splat", ty, (args[0],), None, e.span)
        total = sum(a.type.size for a in args)
        if total != ty.size:
            self._fail(
                f"`{e.func}` needs {ty.size} components, got {total}",
                e.span,
                f"e.g. `{e.func}(x)` or `{e.func}(" + ", ".join(["x"] * ty.size) + ")`",
            )
        if len(args) == 1:
            return args[0]
        return self.graph.make("vec", ty, tuple(args), None, e.span)

    def _sum(self, e: ast.Sum, scope: _Scope) -> Node:
        if self._term_stack:
            self._fail(
                "`sum` is only allowed in effects",
                e.span,
                "terms see one player or shot; sum over the term in the effect",
            )
        if e.axis not in self.axes:
            self._fail(
                f"`{e.axis}` is not a variant axis of this effect",
                e.axis_span,
                did_you_mean(e.axis, set(self.axes))
                or f"declare it in `variants {{ {e.axis}: 1, 2, 4 }}`",
            )
        loop_id = self.graph.new_loop_id()
        var = self.graph.make("loopvar", INT, (), loop_id)
        body = self._block(e.body, _Scope({e.var: _Loop(var, e.axis)}, scope))
        if body.type == INT:
            self._fail("a sum adds floats or vectors", e.body.result.span)
        return sum_of(self.graph, body, var, (e.axis, loop_id, None), e.span)


def _unused(uniforms: list[Uniform], displacement: Node) -> list[Diagnostic]:
    """Declared parameters and inputs the displacement never reads: the shader compilers drop
    them, so an engine that sets them sets nothing."""
    read = {n.value for n in walk(displacement) if n.op == "uniform"}
    return [
        Diagnostic(
            f"{u.kind} `{u.name}` is never used",
            u.span,
            "the compilers drop it, so setting it has no effect",
            severity="warning",
        )
        for u in uniforms
        if u.span is not None and u.name not in read and u.name not in FRAGMENT_UNIFORMS
    ]


def _import_hint(layouts: dict) -> str:
    return "the thesis and crysis layouts need `import std`" if not layouts else "unknown layout"


FLT_MAX = 3.4028234663852886e38


def _representable(v) -> bool:
    vals = v if isinstance(v, tuple) else (v,)
    return all(math.isfinite(x) and abs(x) <= FLT_MAX for x in vals)


def _has_zero(v) -> bool:
    return any(x == 0 for x in v) if isinstance(v, tuple) else v == 0


def _fmt(v) -> str:
    if isinstance(v, tuple):
        return "(" + ", ".join(f"{x:g}" for x in v) + ")"
    return f"{v:g}"


def _dedupe(diags: list[Diagnostic]) -> list[Diagnostic]:
    seen = set()
    out = []
    for d in diags:
        key = (d.message, d.span)
        if key not in seen:
            seen.add(key)
            out.append(d)
    return out


def check_program(program: Program) -> list[EffectIR]:
    """Check every effect of the program's root module (and every term it can see)."""
    return Checker(program).check()
