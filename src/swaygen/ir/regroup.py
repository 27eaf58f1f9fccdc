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

from swaygen.ir.nodes import FLOAT, Graph, Node, rebuild, walk

UNIFORM, ELEMENT, VERTEX, BOTH = 0, 1, 2, 3  # what a factor or a term depends on (bits)
# The vertex values that differ between the points a finite-difference normal evaluates the
# displacement at; the others (channels, uv, the normal, the pivot) are the same at the three,
# as a uniform is: once per vertex.
POINT_VALUES = frozenset({"world", "position"})


def regroup_products(
    g: Graph, root: Node, sums: frozenset[int], points: int = 1
) -> tuple[Node, frozenset[int]]:
    """`root` with its scalar product and sum chains regrouped, and `sums` (the written-out
    loops' accumulators, ir/optimize) for the new nodes. `points`: how many points the
    displacement is evaluated at per vertex (3 for `normals finite_difference`)."""
    elements = max(
        [1]
        + [n.value[2] or 1 for n in walk(root) if n.op == "sum"]
        + [int(n.args[1].value) + 1 for n in walk(root) if n.op == "index" and n.args[1].is_const]
    )
    uses: dict[int, int] = {}
    for node in walk(root):
        for a in node.args:
            uses[id(a)] = uses.get(id(a), 0) + 1

    def link(node: Node) -> str | None:
        """Which chain `node` is a link of: '*' (products), '+' (sums and differences)."""
        if node.op != "binop" or node.type != FLOAT or any(a.type != FLOAT for a in node.args):
            return None
        if node.value == "*":
            return "*"
        return "+" if node.value in "+-" and id(node) not in sums else None

    inner: set[int] = set()  # links inside a chain (rebuilt as part of its top)
    for node in walk(root):
        kind = link(node)
        if kind is not None:
            inner.update(id(a) for a in node.args if link(a) == kind and uses.get(id(a)) == 1)
    depends: dict[int, int] = {}

    def rule(node: Node, copy: Node, done: dict) -> Node | None:
        own = (ELEMENT if node.op in ("index", "loopvar") else 0) | (
            VERTEX if node.op == "vertex" and node.value in POINT_VALUES else 0
        )
        for a in node.args:
            own |= depends[id(a)]
        depends[id(node)] = own
        kind = link(node)
        if kind is None or id(node) in inner:
            return None
        terms = _flatten(node, kind, inner)
        groups: dict[int, list[tuple[int, Node]]] = {c: [] for c in range(4)}
        for sign, t in terms:
            groups[depends[id(t)]].append((sign, done[id(t)]))
        classes = sum(1 for members in groups.values() if members)
        if len(terms) < 3 or classes < 2:
            return None  # one multiply (or add) however it is grouped, or one class
        # the uniform part goes with the per-element part (computed once per element, shared
        # by the points), unless the chain has per-point terms too and the elements outnumber
        # the points: then with those (once per point, shared by the elements)
        crowded = elements > points and bool(groups[ELEMENT] and groups[VERTEX])
        return _rebuilt(g, kind, groups, VERTEX if crowded else ELEMENT, node)

    return rebuild(g, root, rule, sums)


def _flatten(top: Node, kind: str, inner: set[int]) -> list[tuple[int, Node]]:
    """The chain's terms (factors), left to right, each with its sign (+1; -1 for a term
    subtracted)."""
    out: list[tuple[int, Node]] = []
    stack: list[tuple[int, Node]] = [(1, top)]
    while stack:
        sign, node = stack.pop()
        if node is top or id(node) in inner:
            a, b = node.args
            b_sign = -sign if kind == "+" and node.value == "-" else sign
            stack.extend([(b_sign, b), (sign, a)])
        else:
            out.append((sign, node))
    return out


def _rebuilt(g: Graph, kind: str, groups, first: int, top: Node) -> Node | None:
    span = top.span
    pairs = [UNIFORM, first]
    rest = [c for c in (ELEMENT, VERTEX, BOTH) if c != first]
    parts = [
        p
        for p in (_combine(g, kind, groups[pairs[0]] + groups[pairs[1]], span),
                  _combine(g, kind, [t for c in rest for t in groups[c]], span))
        if p is not None
    ]  # fmt: skip
    sign, out = parts[0]
    if len(parts) == 2:
        sign, out = _join(g, kind, parts[0], parts[1], span)
    if sign < 0:
        out = g.make("neg", FLOAT, (out,), None, span)
    return out


def _combine(g: Graph, kind: str, terms: list[tuple[int, Node]], span) -> tuple[int, Node] | None:
    """The terms in order as one node and its sign (a sum of only subtracted terms is their
    sum, negated); None for no terms."""
    if not terms:
        return None
    if kind == "*":
        out = terms[0][1]
        for _sign, t in terms[1:]:
            out = g.make("binop", FLOAT, (out, t), "*", span)
        return 1, out
    lead = next((i for i, (sign, _t) in enumerate(terms) if sign > 0), None)
    if lead is None:  # -a - b - c = -(a + b + c)
        out = terms[0][1]
        for _sign, t in terms[1:]:
            out = g.make("binop", FLOAT, (out, t), "+", span)
        return -1, out
    out = terms[lead][1]
    for i, (sign, t) in enumerate(terms):
        if i != lead:
            out = g.make("binop", FLOAT, (out, t), "+" if sign > 0 else "-", span)
    return 1, out


def _join(g: Graph, kind: str, a: tuple[int, Node], b: tuple[int, Node], span) -> tuple[int, Node]:
    (sa, na), (sb, nb) = a, b
    if kind == "*":
        return 1, g.make("binop", FLOAT, (na, nb), "*", span)
    if sa > 0 and sb > 0:
        return 1, g.make("binop", FLOAT, (na, nb), "+", span)
    if sa > 0:
        return 1, g.make("binop", FLOAT, (na, nb), "-", span)
    if sb > 0:
        return 1, g.make("binop", FLOAT, (nb, na), "-", span)
    return -1, g.make("binop", FLOAT, (na, nb), "+", span)
