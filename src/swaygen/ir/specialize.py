"""Specialise an effect's displacement for one variant: size every `sum` by the variant, and
resolve every `tier` node (a call of a term that has a cheap form) to the variant's quality.

A sum of size 1 becomes its body with the index fixed to 0 (no loop in the emitted code).
"""

from __future__ import annotations

from collections.abc import Callable

from swaygen.ir.effect import EffectIR, Variant
from swaygen.ir.nodes import INT, Graph, Node, rebuild
from swaygen.ir.optimize import sum_of

# which argument of a `tier` node each quality tier is (ir/terms.py builds them full first)
TIER_INDEX = {"full": 0, "cheap": 1}


def resolve_tiers(graph: Graph, root: Node, quality: str) -> Node:
    """`root` with every `tier` node replaced by its form at `quality` (nested ones too)."""
    return _rebuild(graph, root, lambda node, args: _tier(node, args, quality))


def specialize(effect: EffectIR, variant: Variant, root: Node | None = None) -> Node:
    """The displacement (or `root`: a field's pass) with every sum sized by the variant."""
    g = effect.graph

    def sized(node: Node, args: tuple[Node, ...]) -> Node | None:
        if node.op != "sum":
            return _tier(node, args, variant.quality)
        axis, loop_id, _ = node.value
        count = variant.size(axis)
        var = g.make("loopvar", INT, (), loop_id)
        if count != 1:
            # factored again: a resolved tier can put a factor the same for every element on
            # top of the body (cloth_mode's `world_normal * (...)`)
            return sum_of(g, args[0], var, (axis, loop_id, count), node.span)
        zero = g.const(0, INT)
        return g.substitute(args[0], lambda n: zero if n is var else None)

    return _rebuild(g, effect.displacement if root is None else root, sized)


def _tier(node: Node, args: tuple[Node, ...], quality: str) -> Node | None:
    """A `tier` node's form at `quality` (its rebuilt argument); None for any other node."""
    return args[TIER_INDEX[quality]] if node.op == "tier" else None


def _rebuild(
    graph: Graph, root: Node, rule: Callable[[Node, tuple[Node, ...]], Node | None]
) -> Node:
    """`root` rebuilt bottom-up: each node is `rule(node, its rebuilt args)`, or where that is
    None the node itself (its args unchanged) or a copy over the new args."""
    return rebuild(graph, root, lambda node, copy, _done: rule(node, copy.args))[0]
