"""Typing and IR building of expressions: names, operators, swizzles, indexing, builtin calls,
constructors and `sum`. Term calls are handed to the term inliner (terms.py)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from swaygen.diagnostics import Span, did_you_mean
from swaygen.front import ast
from swaygen.ir.builtins import BUILTINS
from swaygen.ir.field import SPECIAL_CALLS, FieldRef, misused
from swaygen.ir.nodes import (
    BOOL,
    COMPARE,
    FLOAT,
    INT,
    MAT4,
    TYPES,
    VEC2,
    VEC3,
    VEC4,
    Graph,
    Node,
    has_zero,
    vec,
)
from swaygen.ir.optimize import sum_of
from swaygen.ir.report import Abort, Report
from swaygen.ir.scope import ArrayInput, FragmentOnly, LoopVar, Scope, TextureParam

if TYPE_CHECKING:
    from swaygen.ir.terms import Terms

CONSTRUCTORS = {"vec2": VEC2, "vec3": VEC3, "vec4": VEC4}
# `normal` is the mesh's, in object space; `world_normal` is it in world space (unit length,
# by the model matrix's inverse transpose); `object_origin` is the object's pivot in world space
# (the model matrix's translation); `uv1` is the second UV set; `model` is the model matrix
# itself (object to world), which only transforms vectors.
VERTEX_TYPES = {
    "world": VEC3,
    "position": VEC3,
    "normal": VEC3,
    "color": VEC4,
    "uv": VEC2,
    "world_normal": VEC3,
    "object_origin": VEC3,
    "uv1": VEC2,
    "model": MAT4,
}
# Builtins that take the model matrix: `transform_point(m, p)` is (m * vec4(p, 1)).xyz,
# `transform_dir(m, d)` is (m * vec4(d, 0)).xyz (the homogeneous coordinate each needs).
TRANSFORMS = {"transform_point": 1.0, "transform_dir": 0.0}
MATRIX_HINT = "`model * v` for a vec4 v, or `transform_point(model, p)` / `transform_dir(model, d)`"
FLT_MAX = 3.4028234663852886e38


def vertex_value_taken(name: str, what: str, span: Span) -> tuple[str, Span, str]:
    """The error for a declaration named like a vertex value (`param world`): which value the
    name is, rather than "defined twice" with no first definition to point at."""
    space = "object-space " if name in ("position", "normal") else ""
    return (
        f"`{name}` is a vertex value ({space}{VERTEX_TYPES[name].name}); {what} needs another name",
        span,
        "the vertex values: " + ", ".join(f"`{v}`" for v in VERTEX_TYPES),
    )


def channel_taken(name: str, what: str, span: Span, scope: Scope) -> tuple[str, Span, str]:
    """The error for a declaration named like one of the effect's channels (`param loose` with
    `layout thesis`): what the name is bound to, rather than "defined twice" with no first
    definition in the effect to point at (a layout declares its channels)."""
    node = scope.channel(name)
    src = node.args[0] if node is not None and node.op == "swizzle" else None
    bound = ""
    if src is not None and src.op == "vertex":  # as a layout writes it: color.r, uv.y
        comps = (
            node.value.translate(str.maketrans("xyzw", "rgba"))
            if src.value == "color"
            else node.value
        )
        bound = f" ({src.value}.{comps})"
    return (
        f"`{name}` is a channel of this effect{bound}; {what} needs another name",
        span,
        "its channels: " + ", ".join(f"`{c}`" for c in scope.channel_names()),
    )


class Expressions:
    """Checks expressions in one context: an effect (its axes may be summed over) or a term
    body (`axes` is None there: terms see one player or shot)."""

    def __init__(
        self, graph: Graph, report: Report, terms: Terms, axes: dict[str, list[int]] | None
    ):
        self.graph = graph
        self.report = report
        self.terms = terms
        self.axes = axes

    def vertex_values(self) -> dict[str, object]:
        """The vertex values (VERTEX_TYPES): visible in every effect and term."""
        return {v: self.graph.make("vertex", t, (), v) for v, t in VERTEX_TYPES.items()}

    def let(self, let: ast.Let, scope: Scope) -> None:
        known = scope.lookup(let.name)  # a block's own let, or one in a term body, too
        if isinstance(known, Node) and known.op == "vertex":
            self.report.err(*vertex_value_taken(let.name, "a `let`", let.span))
            scope.names[let.name] = None  # poisoned: its uses are not reported again
            return
        if let.name in scope.names:
            if scope.is_channel(let.name):
                self.report.err(*channel_taken(let.name, "a `let`", let.span, scope))
            else:
                self.report.err(f"`{let.name}` is defined twice", let.span)
            return
        try:
            scope.names[let.name] = self.expr(let.value, scope)
        except Abort:
            scope.names[let.name] = None  # poisoned: later uses are not reported again

    def block(self, block: ast.Block, scope: Scope) -> Node:
        inner = Scope({}, scope)
        for let in block.lets:
            self.let(let, inner)
        return self.expr(block.result, inner)

    def expr(self, e: ast.Expr, scope: Scope) -> Node:
        node = self._node(e, scope)
        if node.is_const and not _representable(node.value):
            self.report.fail(
                f"constant {format_value(node.value)} is not a finite 32-bit float",
                e.span,
                "shaders compute in 32-bit floats: |x| must stay below 3.4e38",
            )
        if node.op == "binop" and node.value == "/" and node.args[1].is_const:
            if has_zero(node.args[1].value):
                self.report.fail("division by a constant zero", e.span)
        return node

    @staticmethod
    def _each(items, check) -> list:
        """check(item) for every item, each one's errors reported even after another's (both
        names of `world * stifness + flutterr` are wrong in one run, not in two)."""
        out, failed = [], False
        for item in items:
            try:
                out.append(check(item))
            except Abort:
                failed = True
        if failed:
            raise Abort
        return out

    def _node(self, e: ast.Expr, scope: Scope) -> Node:
        g = self.graph
        if isinstance(e, ast.Number):
            return g.const(e.value, FLOAT, e.span)
        if isinstance(e, ast.Name):
            return self._name(e, scope)
        if isinstance(e, ast.Unary):
            v = self._value(self.expr(e.operand, scope), e.operand.span)
            return g.make("neg", v.type, (v,), None, e.span)
        if isinstance(e, ast.Binary) and e.op in COMPARE:
            return self._compare(e, scope)
        if isinstance(e, ast.Binary):
            a, b = self._each(
                [e.left, e.right], lambda x: self._value(self.expr(x, scope), x.span, matrix=True)
            )
            if MAT4 in (a.type, b.type):
                return self._matrix_binary(e, a, b)
            if a.type == b.type or a.type == FLOAT or b.type == FLOAT:
                ty = a.type if a.type.size >= b.type.size else b.type
                return g.make("binop", ty, (a, b), e.op, e.span)
            verb = {"+": "add", "-": "subtract", "*": "multiply", "/": "divide"}[e.op]
            self.report.fail(
                f"cannot {verb} {a.type} and {b.type}",
                e.span,
                "use a swizzle such as `.xyz` to make the sizes match",
            )
        if isinstance(e, ast.Field):
            v = self._value(self.expr(e.value, scope), e.value.span)
            return self.swizzle(v, e.name, e.name_span, e.span)
        if isinstance(e, ast.Index):
            return self._index(e, scope)
        if isinstance(e, ast.Call):
            return self._call(e, scope)
        if isinstance(e, ast.Sum):
            return self._sum(e, scope)
        raise AssertionError(f"unhandled expression {type(e).__name__}")

    def _matrix_binary(self, e: ast.Binary, a: Node, b: Node) -> Node:
        """`m * v`: the one operation on a matrix (no matrix arithmetic: it only transforms)."""
        fail = self.report.fail
        if e.op == "*" and a.type == VEC4 and b.type == MAT4:
            fail(
                "a matrix multiplies a column vector from the left, not `vec4 * mat4`",
                e.span,
                "write `model * v` (column vectors, as in GLSL)",
            )
        if e.op != "*" or a.type != MAT4 or b.type == MAT4:
            verb = {"+": "add", "-": "subtract", "*": "multiply", "/": "divide"}[e.op]
            fail(
                f"cannot {verb} {a.type} and {b.type}",
                e.span,
                f"a mat4 only transforms a vector, with no matrix arithmetic: {MATRIX_HINT}",
            )
        if b.type != VEC4:
            hint = MATRIX_HINT
            if b.type == VEC3:
                hint = "`vec4(p, 1)` for a point, `vec4(d, 0)` for a direction, or " + (
                    "`transform_point(model, p)` / `transform_dir(model, d)`"
                )
            fail(f"a mat4 multiplies a vec4, not a {b.type}", e.span, hint)
        return self.graph.make("matvec", VEC4, (a, b), None, e.span)

    def _transform(self, e: ast.Call, scope: Scope) -> Node:
        """transform_point / transform_dir: the matrix times (v, w), the xyz of the result."""
        fail = self.report.fail
        if len(e.args) != 2:
            hint = f"`{e.func}(model, v)` for a vec3 v"
            fail(f"`{e.func}` takes 2 argument(s), got {len(e.args)}", e.span, hint)
        m = self._value(self.expr(e.args[0], scope), e.args[0].span, matrix=True)
        v = self._value(self.expr(e.args[1], scope), e.args[1].span)
        if m.type != MAT4:
            what = f"the first argument of `{e.func}` is the matrix, not a {m.type}"
            fail(what, e.args[0].span, f"`{e.func}(model, v)`")
        if v.type != VEC3:
            fail(f"`{e.func}` transforms a vec3, not a {v.type}", e.args[1].span)
        g = self.graph
        w = g.const(TRANSFORMS[e.func], FLOAT, e.span)
        moved = g.make("matvec", VEC4, (m, g.make("vec", VEC4, (v, w), None, e.span)), None, e.span)
        return g.make("swizzle", VEC3, (moved,), "xyz", e.span)

    def _compare(self, e: ast.Binary, scope: Scope) -> Node:
        a = self._value(self.expr(e.left, scope), e.left.span)
        b = self._value(self.expr(e.right, scope), e.right.span)
        for side, node in ((e.left, a), (e.right, b)):
            if node.type != FLOAT:
                self.report.fail(
                    f"`{e.op}` compares two floats, not a {node.type}",
                    side.span,
                    "compare one component, e.g. `v.y > 0`, or a length: `length(v) > 1`",
                )
        return self.graph.make("compare", BOOL, (a, b), e.op, e.span)

    def _select(self, e: ast.Call, scope: Scope) -> Node:
        fail = self.report.fail
        if len(e.args) != 3:
            hint = "select(condition, value if true, value if false)"
            fail(f"`select` takes 3 argument(s), got {len(e.args)}", e.span, hint)
        cond = self.expr(e.args[0], scope)
        if cond.type != BOOL:
            fail(
                f"the condition of `select` is a comparison, not a {cond.type}",
                e.args[0].span,
                "e.g. `select(x > 0, a, b)`",
            )
        yes, no = (self._value(self.expr(a, scope), a.span) for a in e.args[1:])
        if yes.type != no.type:
            if FLOAT not in (yes.type, no.type):
                fail(f"`select` cannot choose between a {yes.type} and a {no.type}", e.span)
            ty = yes.type if yes.type != FLOAT else no.type
            yes, no = (
                x if x.type == ty else self.graph.make("splat", ty, (x,), None, x.span)
                for x in (yes, no)
            )
        return self.graph.make("select", yes.type, (cond, yes, no), None, e.span)

    def _value(self, node: Node, span: Span, matrix: bool = False) -> Node:
        """`node` as an operand: a number or vector (or, where `matrix`, the mat4)."""
        if node.type == MAT4 and not matrix:
            self.report.fail(
                "a mat4 (the model matrix) can only transform a vector", span, MATRIX_HINT
            )
        if node.type == BOOL:
            self.report.fail(
                "a comparison is true or false, not a number",
                span,
                "choose with it: `select(a < b, x, y)` (or `step(b, a)` for 0 or 1)",
            )
        if node.type == INT:
            self.report.fail(
                "a loop index can only index arrays",
                span,
                "per-player variation belongs in the data, e.g. in player_position.w",
            )
        return node

    def _name(self, e: ast.Name, scope: Scope) -> Node:
        found = scope.lookup(e.name)
        if isinstance(found, FragmentOnly):
            self.report.fail(
                f"`{e.name}` is a fragment-stage parameter; the displacement cannot read it",
                e.span,
                "declare a parameter of your own for the vertex stage",
            )
        if found is None:
            if scope.defines(e.name):
                raise Abort  # poisoned by an earlier error: already reported
            hint = did_you_mean(e.name, scope.all_names())
            if e.name in self.terms or e.name in BUILTINS or e.name in TRANSFORMS:
                hint = f"`{e.name}` is a function; call it with `{e.name}(...)`"
            self.report.fail(f"unknown name `{e.name}`", e.span, hint)
        if isinstance(found, ArrayInput):
            self.report.fail(
                f"`{e.name}` is an array over `{found.axis}`; index it",
                e.span,
                f"e.g. `sum i in {found.axis} {{ {e.name}[i] }}`",
            )
        if isinstance(found, LoopVar):
            return found.node
        if isinstance(found, TextureParam | FieldRef):
            misused(found, e.name, e.span, self.report)
        return found  # type: ignore[return-value]

    def swizzle(self, v: Node, comps: str, span: Span, whole: Span | None = None) -> Node:
        fail = self.report.fail
        if v.type.size == 1:
            fail(f"cannot swizzle a {v.type}", span, "swizzles apply to vectors")
        sets = ("xyzw", "rgba")
        letters = next((s for s in sets if all(c in s for c in comps)), None)
        if letters is None:
            bad = next((c for c in comps if c not in "xyzwrgba"), None)
            hint = (
                f"`{bad}` is not a component; use x, y, z, w or r, g, b, a"
                if bad is not None
                else "do not mix xyzw and rgba letters"
            )
            fail(f"invalid swizzle `.{comps}`", span, hint)
        if len(comps) > 4:
            fail(f"invalid swizzle `.{comps}`: at most 4 components", span)
        for c in comps:
            if letters.index(c) >= v.type.size:
                fail(f"`.{comps}` reads component `{c}` of a {v.type}", span)
        canon = "".join("xyzw"[letters.index(c)] for c in comps)
        return self.graph.make("swizzle", vec(len(comps)), (v,), canon, whole or span)

    def _index(self, e: ast.Index, scope: Scope) -> Node:
        fail = self.report.fail
        arr = scope.lookup(e.value.name) if isinstance(e.value, ast.Name) else None
        if arr is None and isinstance(e.value, ast.Name) and scope.defines(e.value.name):
            raise Abort  # a declaration that failed, and was reported: no follow-on error
        if not isinstance(arr, ArrayInput):
            fail("only array inputs can be indexed", e.value.span)
        if isinstance(e.index, ast.Number) and e.index.is_int:
            k = int(e.index.value)
            smallest = min((self.axes or {})[arr.axis])
            if k >= smallest:
                fail(
                    f"index {k} is out of bounds for `{e.value.name}` in the `{arr.axis}={smallest}` variant",
                    e.index.span,
                )
            idx = self.graph.const(k, INT, e.index.span)
        else:
            found = scope.lookup(e.index.name) if isinstance(e.index, ast.Name) else None
            if not isinstance(found, LoopVar):
                fail(
                    "an array index must be the variable of a `sum` or an integer literal",
                    e.index.span,
                )
            if found.axis != arr.axis:
                fail(
                    f"`{e.index.name}` runs over `{found.axis}`, but `{e.value.name}` has `{arr.axis}` elements",
                    e.index.span,
                )
            idx = found.node
        return self.graph.make("index", arr.node.type, (arr.node, idx), None, e.span)

    def _call(self, e: ast.Call, scope: Scope) -> Node:
        fail = self.report.fail
        if e.func == "select" and "select" not in self.terms:
            return self._select(e, scope)
        if e.func in TRANSFORMS and e.func not in self.terms:
            return self._transform(e, scope)
        if e.func in SPECIAL_CALLS and e.func not in self.terms:
            return SPECIAL_CALLS[e.func](self, e, scope)
        args = self._each(e.args, lambda a: self._value(self.expr(a, scope), a.span))
        if e.func in CONSTRUCTORS:
            return self._construct(e, CONSTRUCTORS[e.func], args)
        if e.func in self.terms:
            return self.terms.inline(e, args, scope)
        spec = BUILTINS.get(e.func)
        if spec is None:
            known = set(BUILTINS) | set(self.terms.names()) | set(CONSTRUCTORS) | set(TRANSFORMS)
            known |= {"select", *SPECIAL_CALLS}
            hint = did_you_mean(e.func, known)
            if scope.lookup(e.func) is not None:
                hint = f"`{e.func}` is a value, not a function"
            elif hint is None and not self.terms.names():
                hint = "the standard terms need `import std`"
            fail(f"unknown function `{e.func}`", e.func_span, hint)
        if len(args) != spec.arity:
            fail(f"`{e.func}` takes {spec.arity} argument(s), got {len(args)}", e.span)
        vectors = {a.type for a in args if a.type.size > 1}
        if len(vectors) > 1:
            names = " and ".join(sorted(str(t) for t in vectors))
            fail(f"`{e.func}` cannot mix {names} arguments", e.span)
        generic = spec.fixed or (vectors.pop() if vectors else FLOAT)
        if spec.vector_only and generic.size == 1:
            fail(f"`{e.func}` needs vector arguments", e.span)
        if spec.fixed and any(a.type != spec.fixed for a in args):
            fail(f"`{e.func}` takes {spec.fixed} arguments", e.span)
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
            self.report.fail(
                f"`{e.func}` needs {ty.size} components, got {total}",
                e.span,
                f"e.g. `{e.func}(x)` or `{e.func}(" + ", ".join(["x"] * ty.size) + ")`",
            )
        if len(args) == 1:
            return args[0]
        return self.graph.make("vec", ty, tuple(args), None, e.span)

    def _sum(self, e: ast.Sum, scope: Scope) -> Node:
        if self.axes is None:
            self.report.fail(
                "`sum` is only allowed in effects",
                e.span,
                "terms see one player or shot; sum over the term in the effect",
            )
        if e.axis not in self.axes:
            self.report.fail(
                f"`{e.axis}` is not a variant axis of this effect",
                e.axis_span,
                did_you_mean(e.axis, set(self.axes))
                or f"declare it in `variants {{ {e.axis}: 1, 2, 4 }}`",
            )
        loop_id = self.graph.new_loop_id()
        var = self.graph.make("loopvar", INT, (), loop_id)
        body = self.block(e.body, Scope({e.var: LoopVar(var, e.axis)}, scope))
        if body.type in (INT, MAT4):
            self.report.fail("a sum adds floats or vectors", e.body.result.span)
        return sum_of(self.graph, body, var, (e.axis, loop_id, None), e.span)


def resolve_type(report: Report, ref: ast.TypeRef, axes: dict[str, list[int]], allow_array: bool):
    """The IR type a declaration names, or None (reported)."""
    ty = TYPES.get(ref.name)
    if ty is None and ref.name == MAT4.name:
        report.err(
            "`mat4` is the type of `model` only: declarations are float or vectors",
            ref.span,
            "read `model` where the matrix is needed (terms see it too)",
        )
        return None
    if ty is None and ref.name == "texture2d":
        report.err("only a `param` can be a texture2d", ref.span, "sample it there, pass the vec4")
        return None
    if ty is None:
        report.err(
            f"unknown type `{ref.name}`",
            ref.span,
            did_you_mean(ref.name, set(TYPES)) or "types: float, vec2, vec3, vec4",
        )
        return None
    if ref.array_axis is not None:
        if not allow_array:
            report.err("only inputs can be arrays", ref.span)
            return None
        if ref.array_axis not in axes:
            report.err(
                f"array size `{ref.array_axis}` is not a variant axis of this effect",
                ref.span,
                did_you_mean(ref.array_axis, set(axes))
                or f"declare it in `variants {{ {ref.array_axis}: 1, 2, 4 }}`",
            )
            return None
        if ty != VEC4:
            report.err(
                "array inputs must be vec4",
                ref.span,
                "vec4 arrays have the same 16-byte stride in every target; pack data into xyzw",
            )
            return None
    return ty


def _representable(v) -> bool:
    vals = v if isinstance(v, tuple) else (v,)
    return all(math.isfinite(x) and abs(x) <= FLT_MAX for x in vals)


def format_value(v) -> str:
    if isinstance(v, tuple):
        return "(" + ", ".join(f"{x:g}" for x in v) + ")"
    return f"{v:g}"
