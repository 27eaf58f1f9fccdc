"""IR rewrites beyond folding, applied once for all targets."""

from __future__ import annotations

from dataclasses import dataclass

from swaygen.ir.nodes import FLOAT, INT, Graph, Node, rebuild, walk
from swaygen.ir.regroup import regroup_products
from swaygen.ir.vectorize import vectorize_sums


def depends_on(node: Node, loopvar: Node) -> bool:
    return any(n is loopvar for n in walk(node))


def sum_of(g: Graph, body: Node, loopvar: Node, value, span) -> Node:
    """`sum i { a_i * c / d }` -> `sum i { a_i } * c / d` for factors c, d that do not depend
    on i: each player or shot then costs only what differs between them (the thesis's touch
    term multiplies by the mask, 0.2 and 1/stiffness, which are the same for every player).
    Only a product chain at the top of the body is factored; reassociation changes rounding by
    about one ulp."""
    chain: list[tuple[str, Node]] = []
    node = body
    while node.op == "binop" and node.value in "*/":
        chain.append((node.value, node.args[1]))
        node = node.args[0]
    chain.append(("*", node))
    chain.reverse()
    varying = [(op, x) for op, x in chain if depends_on(x, loopvar)]
    invariant = [(op, x) for op, x in chain if not depends_on(x, loopvar)]
    if not invariant or not varying or varying[0][0] == "/":
        return g.make("sum", body.type, (body,), value, span)
    inner = varying[0][1]
    for op, x in varying[1:]:
        inner = g.make("binop", _wider(inner, x), (inner, x), op, span)
    # a scalar sum scaled by a vector that is the same for every element (cloth_mode's
    # `world_normal * (...)`): the vector multiplies the sum once
    if inner.type != body.type and (inner.type != FLOAT or any(op == "/" for op, _ in invariant)):
        return g.make("sum", body.type, (body,), value, span)
    out = g.make("sum", inner.type, (inner,), value, span)
    for op, x in invariant:
        out = g.make("binop", _wider(out, x), (out, x), op, span)
    return out


def _wider(a: Node, b: Node):
    return a.type if a.type.size >= b.type.size else b.type


# ---- per-variant rewrites, after specialisation (compiler.compile_effect) ----


@dataclass(frozen=True)
class Options:
    """Which per-variant rewrites run. Each changes rounding by a few ulp at most, far inside
    `swaygen verify`'s per-vertex bound, so all are on by default; the bench turns them off
    to measure what each buys."""

    reciprocals: bool = True  # x / u -> x * (1 / u) for a u that is the same for every vertex
    scalars_first: bool = True  # (v * a) * b -> v * (a * b) for a vector v and scalars a, b
    unroll: bool = True  # a sum of constant size written out, one term per element
    constants: bool = True  # (x * c) * d -> x * (c * d) for scalar constants c, d
    vectors: bool = True  # f(v.x) + f(v.y) + f(v.z) -> dot(f(v), vec3(1)) (ir/vectorize.py)
    # a * v * b -> (a * b) * v: a product's uniform factors, and those the same for every
    # player or shot, multiplied together first (ir/regroup.py)
    regroup: bool = True

    @classmethod
    def off(cls) -> Options:
        """Every rewrite off: the specialised IR as written (the benches' `--before`)."""
        return cls(**{name: False for name in cls.__dataclass_fields__})


DEFAULTS = Options()

# Ops whose value differs between vertices (or loop iterations); anything else is uniform.
_VARYING_OPS = frozenset({"vertex", "loopvar", "param", "channel"})


def optimize_variant(
    g: Graph, root: Node, options: Options | None = None, points: int = 1
) -> tuple[Node, frozenset[int]]:
    """Rewrite one specialised displacement so the emitted code does what a hand-written
    shader does: a reciprocal of a uniform is computed once (hash-consing shares `1 / s`, so
    the printers hoist it into one `let`), scalar factors are multiplied together before they
    scale a vector, constant loops are written out, and per-component sums are vector
    operations (ir/vectorize.py). Mesa's llvmpipe stops unrolling a loop once iterations x
    body cost exceed its budget (32 players of the touch body: 5.5x the cost per player,
    TOOLING.md); written out, every target's compiler sees straight-line code.
    Returns the new root and the ids of the partial sums of the written-out loops, which the
    printers write as one accumulator, a statement per element (printer.Schedule.sums). Iterative over the DAG (no recursion).
    `points`: how many points each vertex evaluates the displacement at (ir/regroup.py)."""
    opts = options or DEFAULTS
    root, sums = _rewritten(g, root, opts)
    if opts.vectors:
        root, sums = vectorize_sums(g, root, sums)
    if opts.regroup:
        root, sums = regroup_products(g, root, sums, points)
    if opts.reciprocals:
        root, sums = _lone_reciprocals(g, root, sums)
    return root, sums


def _lone_reciprocals(g: Graph, root: Node, sums: frozenset[int]) -> tuple[Node, frozenset[int]]:
    """`x * (1 / u)` -> `x / u` where nothing else reads `1 / u`: the reciprocal pays only
    when it is shared (the `reciprocals` rewrite makes one of every uniform divisor, for the
    uses the other rewrites may give it); alone it is a division and a multiply, not one
    division (std's `w.w * (1 / max(speed, 0.01))` in wind_mode)."""
    uses: dict[int, int] = {}
    for node in walk(root):
        for a in node.args:
            uses[id(a)] = uses.get(id(a), 0) + 1

    def rule(node: Node, copy: Node, done: dict) -> Node | None:
        if node.op != "binop" or node.value != "*":
            return None
        for x, r, orig in (
            (copy.args[0], copy.args[1], node.args[1]),
            (copy.args[1], copy.args[0], node.args[0]),
        ):
            if _is_reciprocal(r) and uses.get(id(orig)) == 1 and x.type.size >= r.type.size:
                return g.make("binop", node.type, (x, r.args[1]), "/", node.span)
        return None

    return rebuild(g, root, rule, sums)


def _is_reciprocal(node: Node) -> bool:
    """`1 / u` for a scalar u."""
    if node.op != "binop" or node.value != "/" or node.type != FLOAT:
        return False
    one = node.args[0]
    return one.is_const and one.value == 1


def _rewritten(g: Graph, root: Node, opts: Options) -> tuple[Node, frozenset[int]]:
    """The rewrites of `_rewrite`, bottom-up over the DAG."""
    if not (opts.reciprocals or opts.scalars_first or opts.unroll or opts.constants):
        return root, frozenset()
    uses: dict[int, int] = {}
    for node in walk(root):
        for a in node.args:
            uses[id(a)] = uses.get(id(a), 0) + 1
    varying: dict[int, bool] = {}
    done: dict[int, Node] = {}
    sums: set[int] = set()
    for node in walk(root):
        args = tuple(done[id(a)] for a in node.args)
        varying[id(node)] = node.op in _VARYING_OPS or any(varying[id(a)] for a in node.args)
        new = _rewrite(g, node, args, opts, varying, uses, sums)
        done[id(node)] = new
        varying[id(new)] = varying[id(node)]
    return done[id(root)], frozenset(sums)


def _rewrite(g: Graph, node: Node, args, opts: Options, varying, uses, sums: set[int]) -> Node:
    op, span = node.op, node.span
    if op == "sum" and opts.unroll and node.value[2] is not None:
        axis, loop_id, count = node.value
        var = g.make("loopvar", INT, (), loop_id)
        out: Node | None = None
        for i in range(count):
            k = g.const(i, INT)
            term = g.substitute(args[0], lambda n, var=var, k=k: k if n is var else None)
            if out is None:
                out = term
            else:
                out = g.make("binop", node.type, (out, term), "+", span)
                sums.add(id(out))
        assert out is not None
        return out
    if op == "binop" and node.value == "/" and opts.reciprocals:
        a, b = args
        if (
            b.type != INT
            and not varying[id(node.args[1])]
            and not b.is_const
            and not (a.is_const and a.value == 1)
        ):
            one = g.const(1.0, FLOAT) if b.type.size == 1 else g.const((1.0,) * b.type.size, b.type)
            inv = g.make("binop", b.type, (one, b), "/", span)
            return _scale(g, node.type, a, inv, span, opts, uses, node.args[0])
    if op == "binop" and node.value == "*" and node.type.size == 1:
        return _mul(g, args[0], args[1], span, opts)
    if op == "binop" and node.value == "*":
        return _scale(g, node.type, args[0], args[1], span, opts, uses, node.args[0])
    if all(x is y for x, y in zip(args, node.args, strict=True)):
        return node
    return g.make(op, node.type, args, node.value, span)


def _scale(g: Graph, ty, a: Node, b: Node, span, opts: Options, uses, orig_a: Node) -> Node:
    """a * b, with a vector a that is itself `v * s` (or `splat(s)`) for a scalar s, used
    nowhere else, and a scalar b rewritten as v * (s * b): one vector multiply, not two."""
    if opts.scalars_first and b.type.size == 1 and ty.size > 1 and uses.get(id(orig_a)) == 1:
        if a.op == "splat":
            return g.make("splat", ty, (_mul(g, a.args[0], b, span, opts),), None, span)
        if a.op == "binop" and a.value == "*" and a.type == ty and a.args[1].type.size == 1:
            v, s = a.args
            return g.make("binop", ty, (v, _mul(g, s, b, span, opts)), "*", span)
    return g.make("binop", ty, (a, b), "*", span)


def _mul(g: Graph, a: Node, b: Node, span, opts: Options) -> Node:
    """a * b for scalars a, b, with a constant factor folded into the constant of a product
    it multiplies: `2 / s * 0.15915494` (space_angle's `vec3(2 / s) * 0.15915494`) is
    `(2 * (1 / s)) * 0.15915494` after the other rewrites, and becomes `(1 / s) * 0.31830988`,
    one multiply. Applied bottom-up, a longer chain folds one constant at a time. The product
    of the constants is taken in float64 and rounded to the target's float when printed: the
    same float as the two multiplies where it is exact (2 x 0.15915494, a power of two), else
    within the ulp or so that Options allows."""
    if opts.constants:
        for x, c in ((a, b), (b, a)):
            if not c.is_const or x.op != "binop" or x.value != "*" or x.type.size != 1:
                continue
            for k, y in ((x.args[0], x.args[1]), (x.args[1], x.args[0])):
                if k.is_const and k.type == FLOAT and c.type == FLOAT:
                    return g.make("binop", FLOAT, (y, g.const(k.value * c.value, FLOAT)), "*", span)
    return g.make("binop", FLOAT, (a, b), "*", span)
