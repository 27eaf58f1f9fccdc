"""Print a specialised displacement DAG as statements of a C-like shading language.

A `Dialect` is mostly tables (type and function names, literal spelling) plus a few methods
a target overrides; `emit_function` schedules the DAG into statements:

- a node used more than once becomes a named temporary (common subexpressions, computed once);
- a node that does not depend on a loop's index is hoisted out of that loop (loop-invariant
  code motion falls out of the scheduling: each node lives in the innermost loop it needs);
- a `sum` becomes an accumulator and a constant-bound `for` loop (GLSL ES 1.00 Appendix A form).
"""

from __future__ import annotations

import functools
from collections.abc import Generator, Mapping
from dataclasses import dataclass, field
from pathlib import Path

from swaygen.ir.nodes import Node, Type, walk
from swaygen.validate.sourcemap import ORIGIN_MARK

PREC_COMPARE, PREC_ADD, PREC_MUL, PREC_UNARY, PREC_ATOM = 60, 70, 80, 90, 100
_BINOP_PREC = {"+": PREC_ADD, "-": PREC_ADD, "*": PREC_MUL, "/": PREC_MUL}
_ATOMS = ("const", "uniform", "vertex", "loopvar")  # no arguments
_LEAVES = (*_ATOMS, "index")


class Dialect:
    """Spelling of one target language. Subclasses override tables and a few methods."""

    name = "base"
    types: dict[str, str] = {}
    functions: dict[str, str] = {}
    vertex_prefix = "sway_"

    def type_name(self, ty: Type) -> str:
        return self.types[ty.name]

    def float_lit(self, x: float) -> str:
        text = repr(float(x))
        if "e" not in text and "." not in text and "inf" not in text and "nan" not in text:
            text += ".0"
        return text

    def const(self, value, ty: Type) -> str:
        if ty.name == "int":
            return str(int(value))
        if not isinstance(value, tuple):
            lit = self.float_lit(value)
            return f"({lit})" if value < 0 else lit
        if len(set(value)) == 1:
            return self.splat(ty, self.float_lit(value[0]))
        return self.construct(ty, [self.float_lit(v) for v in value])

    def construct(self, ty: Type, parts: list[str]) -> str:
        return f"{self.type_name(ty)}({', '.join(parts)})"

    def splat(self, ty: Type, scalar: str) -> str:
        return f"{self.type_name(ty)}({scalar})"

    def call(self, name: str, args: list[str]) -> str:
        return f"{self.functions.get(name, name)}({', '.join(args)})"

    def sample(self, texture: str, uv: str, level: str) -> str:
        """`sample_level(texture, uv, level)`: `texture` is its declared name (GLSL ES 3.00)."""
        return f"textureLod({texture}, {uv}, {level})"

    @staticmethod
    def sampler_name(texture: str) -> str:
        """The sampler variable of a texture where the language keeps them apart (WGSL,
        HLSL's SamplerState): the language's own prefix, so it never collides."""
        return f"sway_sampler_{texture}"

    def vertex(self, name: str) -> str:
        return self.vertex_prefix + name

    def index(self, array: str, idx: str) -> str:
        return f"{array}[{idx}]"

    def matvec(self, matrix: str, vector: str) -> tuple[str, int]:
        """A mat4 times a column vector (operands printed at PREC_MUL, the vector's
        parenthesised at equal precedence), and the result's precedence."""
        return f"{matrix} * {vector}", PREC_MUL

    def select(self, cond: str, yes: str, no: str) -> str:
        """`yes` where `cond` holds, else `no` (cond is a scalar bool; yes/no of one type)."""
        return f"({cond} ? {yes} : {no})"

    # the shared maths' spelling (back/maths.py)
    matrix_vectors = "columns"  # what a mat4's `[i]` is: its columns (GLSL, WGSL) or rows

    def translation(self, matrix: str) -> str:
        """The translation (xyz) of a mat4 that transforms column vectors."""
        return f"{matrix}[3].xyz"

    def construct_name(self, type_key: str, parts: list[str]) -> str:
        """A constructor of a type the IR does not have (`mat3`), by its `types` key."""
        return f"{self.types[type_key]}({', '.join(parts)})"

    def ternary(self, cond: str, yes: str, no: str) -> str:
        """`select` as a whole initialiser (no parentheses where the language needs none)."""
        return f"{cond} ? {yes} : {no}"

    def declare_local(self, ty: Type, name: str, expr: str) -> str:
        """A local of the shared maths (WGSL leaves its type to inference there)."""
        return self.declare(ty, name, expr)

    # statements
    def declare(self, ty: Type, name: str, expr: str) -> str:
        return f"{self.type_name(ty)} {name} = {expr};"

    def declare_mutable(self, ty: Type, name: str, expr: str) -> str:
        return self.declare(ty, name, expr)

    def accumulate(self, name: str, expr: str) -> str:
        return f"{name} += {expr};"

    def loop_open(self, var: str, count: int) -> str:
        return f"for (int {var} = 0; {var} < {count}; {var}++) {{"

    def loop_close(self) -> str:
        return "}"


@dataclass
class EmittedFunction:
    lines: list[str]  # body statements, indented relative to the function body
    result: str  # expression of the returned displacement
    result_origin: str  # `// from <source>:<line>:<col>` comment for the return statement


@dataclass
class _Scope:
    loop_id: int | None
    depth: int
    lines: list[str] = field(default_factory=list)


@dataclass(frozen=True)
class Schedule:
    """What the printer needs to know about a DAG, the same for every target: how often each
    node is used, and which loops' indices it depends on."""

    root: Node
    uses: dict[int, int]
    deps: dict[int, frozenset[int]]
    # `+` chains printed as one mutable accumulator, `acc = 0; acc += t0; acc += t1; ...`, in the
    # chain's order (the same rounding as the expression): the partial sums of a loop
    # ir.optimize wrote out, and (ordered_sums) a chain with a later term that prints
    # statements of its own. As one expression, or as a chain of single-use lets (which Mesa
    # grafts back into one expression), llvmpipe runs 32 players ~20 % slower
    # (bench/draw_time.py).
    sums: frozenset[int] = frozenset()


def schedule(root: Node, sums: frozenset[int] = frozenset()) -> Schedule:
    uses: dict[int, int] = {}
    deps: dict[int, frozenset[int]] = {}
    for node in walk(root):
        for a in node.args:
            uses[id(a)] = uses.get(id(a), 0) + 1
        dep = frozenset().union(*(deps[id(a)] for a in node.args)) if node.args else frozenset()
        if node.op == "loopvar":
            dep = frozenset({node.value})
        elif node.op == "sum":
            dep = dep - {node.value[1]}
        deps[id(node)] = dep
    return Schedule(root, uses, deps, sums | ordered_sums(root, sums, uses, deps))


def ordered_sums(
    root: Node,
    sums: frozenset[int],
    uses: Mapping[int, int],
    deps: Mapping[int, frozenset[int]],
) -> frozenset[int]:
    """The `+` chains `t0 + t1 + ... + tn` in which a term after the first prints statements
    (a loop, or a written-out sum): printed as an accumulator, so each term is computed in
    the chain's order, the statements of a term just before it is added, as one would write
    it by hand (`d = wind; d += flutter; <the players>; d += touch`). As one expression the
    statements all come first, and Mesa keeps that order: llvmpipe's code for the thesis's
    touch at 4 players then has 22 more stack accesses in its loop (177 against 155,
    bench/draw_instructions.py --native) and runs 1.5-2.5 % slower, shot at 4-8 shots too
    (bench/draw_time.py)."""
    statements: dict[int, bool] = {}
    chains: set[int] = set()
    for node in walk(root):
        statements[id(node)] = (
            node.op == "sum" or id(node) in sums or any(statements[id(a)] for a in node.args)
        )
        if not _chain_link(node) or id(node) in sums or not statements[id(node.args[1])]:
            continue
        chains.add(id(node))
        left = node.args[0]
        # a left part that depends on fewer loops stays one expression, computed once outside
        # the loops it does not depend on (not again at every iteration)
        while (
            _chain_link(left)
            and uses.get(id(left)) == 1
            and id(left) not in sums
            and deps[id(left)] == deps[id(node)]
        ):
            chains.add(id(left))
            left = left.args[0]
    return frozenset(chains)


def _is_add(node: Node) -> bool:
    return node.op == "binop" and node.value == "+"


def _chain_link(node: Node) -> bool:
    """`a + b` with both operands of the node's own type (`acc += b` needs no conversion)."""
    return (
        node.op == "binop"
        and node.value == "+"
        and node.args[0].type == node.type
        and node.args[1].type == node.type
    )


class _Emitter:
    def __init__(self, dialect: Dialect, refs: Mapping[str, str], plan: Schedule):
        self.d = dialect
        self.refs = refs
        self.uses = plan.uses
        self.deps = plan.deps
        self.sums = plan.sums
        self.names: dict[int, str] = {}
        self.loop_vars: dict[int, str] = {}
        self.scopes = [_Scope(None, 0)]
        self.counter = 0

    def fresh(self, stem: str) -> str:
        self.counter += 1
        return f"sway_{stem}{self.counter}"

    def home(self, node: Node) -> _Scope:
        """Innermost open scope whose loop the node depends on (outermost if none)."""
        deps = self.deps[id(node)]
        for scope in reversed(self.scopes):
            if scope.loop_id in deps:
                return scope
        return self.scopes[0]

    def bind(self, node: Node, text: str) -> str:
        name = self.fresh("t")
        scope = self.home(node)
        stmt = self.d.declare(node.type, name, text)
        scope.lines.append("    " * scope.depth + stmt + origin(node))
        self.names[id(node)] = name
        return name

    # The walk is written as generators that `yield` a child node and are sent back its
    # (text, precedence); `run` drives them from an explicit stack, so a chain of thousands of
    # lets (one expression as deep) needs no Python recursion. The order in which children are
    # visited, and so every temporary's name and place, is that of a plain recursive printer.
    def run(self, root: Node) -> tuple[str, int]:
        stack: list[Generator[Node, tuple[str, int], tuple[str, int]]] = [self.expr(root)]
        sent: tuple[str, int] | None = None
        while True:
            try:
                child = stack[-1].send(sent)  # type: ignore[arg-type]
            except StopIteration as done:
                stack.pop()
                if not stack:
                    return done.value
                sent = done.value
                continue
            sent = self.leaf(child)
            if sent is None:
                stack.append(self.expr(child))

    def leaf(self, node: Node) -> tuple[str, int] | None:
        """A named node's or a leaf's text, printed without a generator (most visits)."""
        name = self.names.get(id(node))
        if name is not None:
            return name, PREC_ATOM
        op = node.op
        if op == "const":
            return self.d.const(node.value, node.type), PREC_ATOM
        if op == "uniform":
            return self.refs[node.value], PREC_ATOM
        if op == "vertex":
            return self.d.vertex(node.value), PREC_ATOM
        if op == "loopvar":
            return self.loop_vars[node.value], PREC_ATOM
        return None

    def expr(self, node: Node) -> Generator[Node, tuple[str, int], tuple[str, int]]:
        if id(node) in self.names:
            return self.names[id(node)], PREC_ATOM
        if node.op == "sum":
            return (yield from self.sum(node)), PREC_ATOM
        if id(node) in self.sums and _is_add(node):
            return (yield from self.written_out_sum(node)), PREC_ATOM
        text, prec = yield from self.render(node)
        if node.op in _ATOMS or (node.op == "swizzle" and node.args[0].op in _LEAVES):
            return text, prec  # cheap to repeat: a temporary would only add a line
        if node.op == "index" and self.uses.get(id(node), 0) <= 1:
            return text, prec
        hoist = self.home(node) is not self.scopes[-1]
        if self.uses.get(id(node), 0) > 1 or hoist:
            return self.bind(node, text), PREC_ATOM
        return text, prec

    def operand(self, node: Node, min_prec: int) -> Generator[Node, tuple[str, int], str]:
        text, prec = yield node
        return f"({text})" if prec < min_prec else text

    def operands(self, nodes: tuple[Node, ...]) -> Generator[Node, tuple[str, int], list[str]]:
        out = []
        for a in nodes:
            text, _ = yield a
            out.append(text)
        return out

    def render(self, n: Node) -> Generator[Node, tuple[str, int], tuple[str, int]]:
        d = self.d
        op = n.op
        if op in _ATOMS:
            return self.leaf(n)
        if op == "index":
            arr = yield from self.operand(n.args[0], PREC_ATOM)
            idx, _ = yield n.args[1]
            return d.index(arr, idx), PREC_ATOM
        if op == "binop":
            p = _BINOP_PREC[n.value]
            # The right operand of equal precedence keeps its parentheses: the IR's evaluation
            # order is printed exactly, so every target rounds the same way.
            left = yield from self.operand(n.args[0], p)
            right = yield from self.operand(n.args[1], p + 1)
            return f"{left} {n.value} {right}", p
        if op == "matvec":
            matrix = yield from self.operand(n.args[0], PREC_MUL)
            vector = yield from self.operand(n.args[1], PREC_MUL + 1)
            return d.matvec(matrix, vector)
        if op == "compare":
            left = yield from self.operand(n.args[0], PREC_ADD)
            right = yield from self.operand(n.args[1], PREC_ADD)
            return f"{left} {n.value} {right}", PREC_COMPARE
        if op == "select":
            cond = yield from self.operand(n.args[0], PREC_COMPARE)
            yes = yield from self.operand(n.args[1], PREC_COMPARE)
            no = yield from self.operand(n.args[2], PREC_COMPARE)
            return d.select(cond, yes, no), PREC_ATOM
        if op == "neg":
            return f"-{(yield from self.operand(n.args[0], PREC_UNARY + 1))}", PREC_UNARY
        if op == "swizzle":
            return f"{(yield from self.operand(n.args[0], PREC_ATOM))}.{n.value}", PREC_ATOM
        if op == "call":
            return d.call(n.value, (yield from self.operands(n.args))), PREC_ATOM
        if op == "sample":
            uv, level = yield from self.operands(n.args)
            return d.sample(self.refs[n.value], uv, level), PREC_ATOM
        if op == "vec":
            return d.construct(n.type, (yield from self.operands(n.args))), PREC_ATOM
        if op == "splat":
            (scalar,) = yield from self.operands(n.args)
            return d.splat(n.type, scalar), PREC_ATOM
        raise AssertionError(f"cannot print {op}")

    def zero(self, ty: Type) -> str:
        return self.d.const(0.0 if ty.size == 1 else (0.0,) * ty.size, ty)

    def written_out_sum(self, node: Node) -> Generator[Node, tuple[str, int], str]:
        """A chain of partial sums ((e0 + e1) + e2) + ... as `acc = 0; acc += e0; acc += e1;
        ...`, in the chain's order (the same rounding as the expression)."""
        terms = []
        first = node
        # A link used elsewhere too is a term of its own (its own accumulator, named): taken
        # into this one, it would be computed again, unnamed, at its other uses.
        # (a written-out sum of constants folds: its partial sums can be constants, ending it)
        while id(first) in self.sums and id(first) not in self.names and _is_add(first):
            terms.append(first.args[1])
            first = first.args[0]
            if self.uses.get(id(first), 0) > 1:
                break
        scope = self.home(node)
        acc = self.fresh("sum")
        pad = "    " * scope.depth
        # From zero, as a hand-written accumulator starts (0.0 + t0 is t0, a -0.0 aside): started
        # at t0, Mesa's code for touch at 8 players runs 1.2 % slower (bench/draw_time.py).
        scope.lines.append(pad + self.d.declare_mutable(node.type, acc, self.zero(node.type)))
        start, _ = yield first
        scope.lines.append(pad + self.d.accumulate(acc, start) + origin(first))
        for term in reversed(terms):
            text, _ = yield term
            scope.lines.append(pad + self.d.accumulate(acc, text) + origin(term))
        self.names[id(node)] = acc
        return acc

    def sum(self, node: Node) -> Generator[Node, tuple[str, int], str]:
        axis, loop_id, count = node.value
        outer = self.home(node)
        acc = self.fresh("sum")
        outer.lines.append(
            "    " * outer.depth + self.d.declare_mutable(node.type, acc, self.zero(node.type))
        )
        var = self.fresh("i")
        self.loop_vars[loop_id] = var
        inner = _Scope(loop_id, outer.depth + 1)
        saved = self.scopes
        # The loop body may only hoist into scopes that enclose the loop itself.
        self.scopes = [*self.scopes[: self.scopes.index(outer) + 1], inner]
        body, _ = yield node.args[0]
        stmt = self.d.accumulate(acc, body)
        inner.lines.append("    " * inner.depth + stmt + origin(node.args[0]))
        self.scopes = saved
        bound = count if count is not None else axis  # unsized: printed by `explain` only
        outer.lines.append("    " * outer.depth + self.d.loop_open(var, bound) + origin(node))
        outer.lines.extend(inner.lines)
        outer.lines.append("    " * outer.depth + self.d.loop_close())
        self.names[id(node)] = acc
        return acc


def emit_function(
    dialect: Dialect, refs: Mapping[str, str], root: Node, plan: Schedule | None = None
) -> EmittedFunction:
    """Schedule `root` (a specialised displacement) into statements plus a result expression.
    `refs`: uniform name -> how the target's code reads it (its binding).
    Pass `plan` (from `schedule(root)`) when printing one DAG for several targets."""
    if plan is None or plan.root is not root:
        plan = schedule(root)
    em = _Emitter(dialect, refs, plan)
    result, _ = em.run(root)
    return EmittedFunction(em.scopes[0].lines, result, origin(root).lstrip())


def origin(node: Node) -> str:
    """A trailing comment naming the source location a statement came from; validators'
    messages about this line are mapped back to the .sway source through it. None for a
    constant: constants are interned, so its span is wherever the value was first written
    (a default, another term's literal), not where this statement's comes from."""
    if node.span is None or node.op == "const":
        return ""
    return f"  {ORIGIN_MARK}{_posix(node.span.path)}:{node.span.line}:{node.span.column}"


@functools.lru_cache(maxsize=256)
def _posix(path: str) -> str:
    return Path(path).as_posix()
