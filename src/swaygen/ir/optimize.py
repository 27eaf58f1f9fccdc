"""IR rewrites beyond folding, applied once for all targets."""

from __future__ import annotations

from swaygen.ir.nodes import Graph, Node, walk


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
    if inner.type != body.type:
        return g.make("sum", body.type, (body,), value, span)
    out = g.make("sum", inner.type, (inner,), value, span)
    for op, x in invariant:
        out = g.make("binop", _wider(out, x), (out, x), op, span)
    return out


def _wider(a: Node, b: Node):
    return a.type if a.type.size >= b.type.size else b.type
