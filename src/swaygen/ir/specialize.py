"""Specialise an effect's displacement for one variant: size every `sum` by the variant.

A sum of size 1 becomes its body with the index fixed to 0 (no loop in the emitted code).
"""

from __future__ import annotations

from swaygen.ir.effect import EffectIR, Variant
from swaygen.ir.nodes import INT, Node, walk


def specialize(effect: EffectIR, variant: Variant, root: Node | None = None) -> Node:
    """The displacement (or `root`: a field's pass) with every sum sized by the variant."""
    g = effect.graph
    root = effect.displacement if root is None else root
    done: dict[int, Node] = {}
    for node in walk(root):
        args = tuple(done[id(a)] for a in node.args)
        if node.op == "sum":
            axis, loop_id, _ = node.value
            count = variant.size(axis)
            if count == 1:
                var = g.make("loopvar", INT, (), loop_id)
                zero = g.const(0, INT)
                new = g.substitute(
                    args[0], lambda n, var=var, zero=zero: zero if n is var else None
                )
            else:
                new = g.make("sum", node.type, args, (axis, loop_id, count), node.span)
        elif all(x is y for x, y in zip(args, node.args, strict=True)):
            new = node
        else:
            new = g.make(node.op, node.type, args, node.value, node.span)
        done[id(node)] = new
    return done[id(root)]
