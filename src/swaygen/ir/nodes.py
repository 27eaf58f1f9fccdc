"""The typed IR: an interned expression DAG.

Nodes are created only through `Graph.make`, which hash-conses them (two structurally equal
expressions are the same object, so common subexpressions are shared for free) and folds
constants. A node never changes after creation; rewrites build new nodes.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

from swaygen.diagnostics import Span
from swaygen.ir.types import BOOL, FLOAT, INT, MAT4, TEXTURE, TYPES, VEC2, VEC3, VEC4, Type, vec

# The types are re-exported: most users of the IR import everything from here.
__all__ = [
    "BOOL", "FLOAT", "INT", "MAT4", "TEXTURE", "TYPES", "VEC2", "VEC3", "VEC4",
    "Graph", "Node", "Type", "has_zero", "rebuild", "vec", "walk",
]  # fmt: skip


# Ops and what `value` holds for each:
#   const    float | tuple[float, ...] | int (int only for array indices)
#   uniform  name of the uniform (arrays: the whole array, typed by element)
#   vertex   'world' | 'position' | 'normal' | 'color' | 'uv' | 'world_normal' |
#            'object_origin' | 'uv1' | 'model' (the mat4)
#   loopvar  loop id (int)
#   param    (term name, parameter index): placeholder inside a checked term body
#   channel  channel name: placeholder inside a checked term body (the caller's binding)
#   binop    '+' | '-' | '*' | '/'
#   compare  '<' | '>' | '<=' | '>=' | '==' | '!='; args = (a, b), scalars; type bool
#   select   None; args = (condition, if true, if false)
#   neg      None
#   call     builtin name (GLSL spelling)
#   swizzle  components, canonical 'xyzw' letters
#   index    None; args = (array uniform, index)
#   vec      None; args = components (a vector constructor)
#   splat    None; args = (scalar,)
#   matvec   None; args = (mat4, vec4): the matrix times the column vector; type vec4
#   sum      (axis, loop id, count | None); args = (body,)
COMPARE: dict[str, Callable[[float, float], bool]] = {
    "<": lambda x, y: x < y,
    ">": lambda x, y: x > y,
    "<=": lambda x, y: x <= y,
    ">=": lambda x, y: x >= y,
    "==": lambda x, y: x == y,
    "!=": lambda x, y: x != y,
}


class Node:
    __slots__ = ("op", "type", "args", "value", "span")

    def __init__(self, op: str, type_: Type, args: tuple[Node, ...], value, span: Span | None):
        self.op = op
        self.type = type_
        self.args = args
        self.value = value
        self.span = span

    def __repr__(self) -> str:
        return f"Node({self.op}, {self.type}, {self.value!r}, {len(self.args)} args)"

    @property
    def is_const(self) -> bool:
        return self.op == "const"


def walk(root: Node, expand: Callable[[Node], bool] | None = None) -> Iterator[Node]:
    """Every node reachable from root once, children before parents (iterative: no recursion).
    Nodes for which `expand` is false are visited, but not their children."""
    seen: set[int] = set()
    stack: list[tuple[Node, bool]] = [(root, False)]
    while stack:
        node, expanded = stack.pop()
        if id(node) in seen:
            continue
        if expanded or (expand is not None and not expand(node)):
            seen.add(id(node))
            yield node
            continue
        stack.append((node, True))
        for a in reversed(node.args):
            if id(a) not in seen:
                stack.append((a, False))


# rule(node, its copy over the rebuilt args (the node itself where they are the same), the
# rebuilt nodes by the old ids) -> the node's replacement, or None to keep the copy
Rule = Callable[["Node", "Node", dict], "Node | None"]


def rebuild(
    graph: Graph, root: Node, rule: Rule, keep: frozenset[int] = frozenset()
) -> tuple[Node, frozenset[int]]:
    """`root` rebuilt bottom-up (iteratively) by `rule`, and the ids in `keep` (nodes with a
    role the rewrite must carry over: the written-out loops' accumulators, ir/optimize)
    mapped to their rebuilt nodes."""
    done: dict[int, Node] = {}
    kept: set[int] = set()
    for node in walk(root):
        args = tuple(done[id(a)] for a in node.args)
        copy = node
        if any(x is not y for x, y in zip(args, node.args, strict=True)):
            copy = graph.make(node.op, node.type, args, node.value, node.span)
        new = rule(node, copy, done) or copy
        done[id(node)] = new
        if id(node) in keep:
            kept.add(id(new))
    return done[id(root)], frozenset(kept)


def _as_tuple(v, n: int) -> tuple[float, ...]:
    return v if isinstance(v, tuple) else (float(v),) * n


def _lift(fn: Callable[..., float], ty: Type, vals: list) -> float | tuple[float, ...]:
    """Apply a scalar function componentwise over const args broadcast to ty."""
    if ty.size == 1 and not any(isinstance(v, tuple) for v in vals):
        return float(fn(*vals))
    cols = [_as_tuple(v, ty.size) for v in vals]
    return tuple(float(fn(*c)) for c in zip(*cols, strict=True))


class Graph:
    """Factory and intern table for nodes, with constant folding and algebraic simplification."""

    def __init__(self) -> None:
        self._table: dict[tuple, Node] = {}
        self._next_loop = 0
        # id of a node of an inlined term body -> (term name, call span): diagnostics about
        # code inside a library term can then say which call brought it in (terms.py)
        self.inlined_at: dict[int, tuple[str, Span]] = {}

    def new_loop_id(self) -> int:
        self._next_loop += 1
        return self._next_loop

    def make(
        self,
        op: str,
        type_: Type,
        args: tuple[Node, ...] = (),
        value=None,
        span: Span | None = None,
    ) -> Node:
        folded = self._fold(op, type_, args, value, span)
        if folded is not None:
            return folded
        key = (op, type_.name, tuple(id(a) for a in args), value)
        node = self._table.get(key)
        if node is None:
            node = Node(op, type_, args, value, span)
            self._table[key] = node
        return node

    def const(self, value, type_: Type, span: Span | None = None) -> Node:
        if isinstance(value, tuple) and len(set(value)) == 1 and type_.size > 1:
            value = tuple(float(v) for v in value)
        return self.make("const", type_, (), value, span)

    # ---- folding ----
    def _fold(self, op, ty, args, value, span) -> Node | None:
        if op == "const" or not args:
            return None
        consts = [a.value for a in args] if all(a.is_const for a in args) else None
        if op == "binop":
            return self._fold_binop(ty, args, value, span, consts)
        if op == "neg":
            if consts:
                return self.const(_lift(lambda x: -x, ty, consts), ty, span)
            if args[0].op == "neg":
                return args[0].args[0]
            return None
        if op == "call" and consts:
            # Imported here, not at the top: it brings NumPy, which only folding needs.
            from swaygen.ir.builtins import BUILTINS

            spec = BUILTINS[value]
            if spec.fold is not None:
                return self.const(spec.fold(ty, consts), ty, span)
            return None
        if op == "swizzle":
            return self._fold_swizzle(ty, args[0], value, span)
        if op == "select":
            cond, yes, no = args
            if yes is no:
                return yes
            if cond.op == "compare" and all(a.is_const for a in cond.args):
                x, y = (a.value for a in cond.args)
                return yes if COMPARE[cond.value](x, y) else no
        if op == "vec" and consts:
            flat: list[float] = []
            for v in consts:
                flat.extend(v if isinstance(v, tuple) else (v,))
            return self.const(tuple(flat), ty, span)
        if op == "splat" and consts:
            return self.const((float(consts[0]),) * ty.size, ty, span)
        if op == "sum":
            body = args[0]
            if body.is_const and _is_zero(body.value):
                return body
        if op == "tier" and args[0] is args[1]:  # both quality tiers compute the same
            return args[0]
        return None

    def _fold_binop(self, ty, args, op, span, consts) -> Node | None:
        a, b = args
        if consts:
            fn = {
                "+": lambda x, y: x + y,
                "-": lambda x, y: x - y,
                "*": lambda x, y: x * y,
                "/": lambda x, y: x / y,
            }[op]
            if op == "/" and has_zero(consts[1]):
                return None  # leave x/0 to the shader rather than print an infinity
            return self.const(_lift(fn, ty, consts), ty, span)
        # x + 0, x - 0, x * 1, x / 1 -> x (only when x already has the result type)
        if b.is_const and b.type.size <= a.type.size and a.type == ty:
            if op in "+-" and _is_zero(b.value):
                return a
            if op in "*/" and _is_one(b.value):
                return a
        if a.is_const and a.type.size <= b.type.size and b.type == ty:
            if op == "+" and _is_zero(a.value):
                return b
            if op == "*" and _is_one(a.value):
                return b
        # vecN(1) * x -> vecN(x) for a scalar x (the thesis's `(1,1,1) * ...`)
        if op == "*" and ty.size > 1:
            for one, other in ((a, b), (b, a)):
                if one.is_const and one.type == ty and _is_one(one.value) and other.type.size == 1:
                    return self.make("splat", ty, (other,), None, span)
        # x * 0 and 0 * x -> 0: dead terms disappear before any target sees them
        if op == "*" and ((a.is_const and _is_zero(a.value)) or (b.is_const and _is_zero(b.value))):
            return self.const(0.0 if ty.size == 1 else (0.0,) * ty.size, ty, span)
        return None

    def _fold_swizzle(self, ty, src: Node, comps: str, span) -> Node | None:
        idx = ["xyzw".index(c) for c in comps]
        if src.type.size == len(comps) and comps == "xyzw"[: len(comps)]:
            return src  # identity swizzle
        if src.op == "swizzle":
            inner = src.value
            return self.make("swizzle", ty, src.args, "".join(inner[i] for i in idx), span)
        if src.is_const:
            vals = _as_tuple(src.value, src.type.size)
            picked = tuple(vals[i] for i in idx)
            return self.const(picked[0] if len(picked) == 1 else picked, ty, span)
        if src.op == "splat":
            scalar = src.args[0]
            return scalar if len(comps) == 1 else self.make("splat", ty, (scalar,), None, span)
        return None

    # ---- rewriting ----
    def substitute(self, root: Node, mapping: Callable[[Node], Node | None]) -> Node:
        """Rebuild root bottom-up; `mapping` may replace a leaf or any node (returns None to keep)."""
        done: dict[int, Node] = {}
        for node in walk(root):
            repl = mapping(node)
            if repl is None:
                args = tuple(done[id(a)] for a in node.args)
                if all(x is y for x, y in zip(args, node.args, strict=True)):
                    repl = node
                else:
                    repl = self.make(node.op, node.type, args, node.value, node.span)
            done[id(node)] = repl
        return done[id(root)]


def _is_zero(v) -> bool:
    return all(x == 0 for x in v) if isinstance(v, tuple) else v == 0


def has_zero(v) -> bool:
    return any(x == 0 for x in v) if isinstance(v, tuple) else v == 0


def _is_one(v) -> bool:
    return all(x == 1 for x in v) if isinstance(v, tuple) else v == 1
