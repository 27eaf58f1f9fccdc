"""Scalar products regrouped by what their factors depend on, after the other per-variant rewrites.

A term multiplies out left to right as it is written: touch_spring's
`3.136 * max(radius - b, 0) * pow(s, -0.0049) * below * lean` puts the per-vertex distance
between the constant and the material's `pow`, so the part that is the same for every player
(`3.136 * pow(s, -0.0049)`) is never a value of its own: every player's copy of the written-out
loop multiplies it in again. The same holds across points: a `normals finite_difference`
stage evaluates the displacement at three points, and a shot's factors that do not depend on
the point (its strength, its decay `exp(-damping dt)`) are shared by the three only if they are
multiplied together before the first factor that does.

A programmer groups them by hand; this rewrite does it for every scalar `*` chain (its links
used once; a link used elsewhere is a factor, so nothing shared is computed twice): its factors
in four groups, each kept in source order, multiplied as (uniform * per element) * (per vertex *
both), where "per element" is what reads an array element (a player's, a shot's: `index`), "per
vertex" what reads a vertex value. A chain of k factors is k - 1 multiplies however it is
grouped; the groups make the products that are the same for every element, or every point, one
node each, which hash-consing shares. The multiplies are reassociated: about one ulp, inside
`swaygen verify`'s bound as the other rewrites (ir/optimize.Options).
"""

from __future__ import annotations

from swaygen.ir.nodes import FLOAT, Graph, Node, walk


def regroup_products(g: Graph, root: Node, sums: frozenset[int]) -> tuple[Node, frozenset[int]]:
    """`root` with its scalar product chains regrouped, and `sums` (the written-out loops'
    accumulators, ir/optimize) for the new nodes."""
    uses: dict[int, int] = {}
    for node in walk(root):
        for a in node.args:
            uses[id(a)] = uses.get(id(a), 0) + 1
    inner: set[int] = set()  # links inside a chain (rebuilt as part of its top)
    for node in walk(root):
        if _is_link(node):
            inner.update(id(a) for a in node.args if _is_link(a) and uses.get(id(a)) == 1)
    depends: dict[int, int] = {}  # bit 1: reads an array element, bit 2: a vertex value
    done: dict[int, Node] = {}
    new_sums: set[int] = set()
    for node in walk(root):
        own = (1 if node.op in ("index", "loopvar") else 0) | (2 if node.op == "vertex" else 0)
        for a in node.args:
            own |= depends[id(a)]
        depends[id(node)] = own
        args = tuple(done[id(a)] for a in node.args)
        new = node
        if any(x is not y for x, y in zip(args, node.args, strict=True)):
            new = g.make(node.op, node.type, args, node.value, node.span)
        if _is_link(node) and id(node) not in inner:
            new = _regrouped(g, node, done, depends, inner) or new
        done[id(node)] = new
        depends[id(new)] = own
        if id(node) in sums:
            new_sums.add(id(new))
    return done[id(root)], frozenset(new_sums)


def _is_link(node: Node) -> bool:
    return node.op == "binop" and node.value == "*" and node.type == FLOAT


def _regrouped(g: Graph, top: Node, done, depends, inner: set[int]) -> Node | None:
    factors: list[Node] = []  # left to right, as written
    stack = [top]
    while stack:
        node = stack.pop()
        if node is top or id(node) in inner:
            stack.extend(reversed(node.args))
        else:
            factors.append(node)
    if len(factors) < 3:
        return None  # a * b: one multiply however it is grouped
    groups: dict[int, list[Node]] = {0: [], 1: [], 2: [], 3: []}
    for f in factors:
        groups[depends[id(f)]].append(done[id(f)])

    def product(nodes: list[Node]) -> Node | None:
        out = None
        for x in nodes:
            out = x if out is None else g.make("binop", FLOAT, (out, x), "*", top.span)
        return out

    parts = [p for p in (product(groups[0] + groups[1]), product(groups[2] + groups[3])) if p]
    return product(parts)
