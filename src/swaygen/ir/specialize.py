"""Specialise an effect's displacement for one variant: size every `sum` by the variant, and
resolve every `tier` node (a call of a term that has a cheap form) to the variant's quality.

A sum of size 1 becomes its body with the index fixed to 0 (no loop in the emitted code).
"""

from __future__ import annotations

from swaygen.ir.effect import EffectIR, Variant
from swaygen.ir.nodes import INT, Graph, Node, walk

# which argument of a `tier` node each quality tier is (ir/terms.py builds them full first)
TIER_INDEX = {"full": 0, "cheap": 1}


def resolve_tiers(graph: Graph, root: Node, quality: str) -> Node:
    """`root` with every `tier` node replaced by its form at `quality` (nested ones too)."""
    done: dict[int, Node] = {}
    for node in walk(root):
        args = tuple(done[id(a)] for a in node.args)
        if node.op == "tier":
            done[id(node)] = args[TIER_INDEX[quality]]
        elif all(x is y for x, y in zip(args, node.args, strict=True)):
            done[id(node)] = node
        else:
            done[id(node)] = graph.make(node.op, node.type, args, node.value, node.span)
    return done[id(root)]


def specialize(effect: EffectIR, variant: Variant, root: Node | None = None) -> Node:
    """The displacement (or `root`: a field's pass) with every sum sized by the variant."""
    g = effect.graph
    root = effect.displacement if root is None else root
    done: dict[int, Node] = {}
    for node in walk(root):
        args = tuple(done[id(a)] for a in node.args)
        if node.op == "tier":
            new = args[TIER_INDEX[variant.quality]]
        elif node.op == "sum":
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
