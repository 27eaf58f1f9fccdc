"""Per-component sums (and constructors) as vector operations, after the other per-variant rewrites.

`fract(v.x * c.x) + fract(v.y * c.y) + fract(v.z * c.z)` (std's `space_angle`) is one
expression written once per component: the same operations, with `v.x`, `v.y`, `v.z` (one
vector's components) and constants or shared scalars in the same places. Written as
`dot(fract(v * c), vec3(1))` it is one vector multiply, one vector fract and a dot, where the
per-component form extracts each component and does every operation three times and the
adds: 3 SPIR-V instructions instead of 11 after `spirv-opt -O`, as a programmer would write it.

In a `+` chain of scalars, terms of the same shape (`_shape`) that differ only in which
component of the same vector they read (each a different one), in float constants, or not at
all, are replaced by one `dot(T, 1)` of the term `T` written over vectors (`dot(a, b)` where
`T` is `a * b` of two vectors), at the first such term's place. Componentwise operations only:
+ - * /, negation and the componentwise builtins. A sum that a written-out loop prints as an
accumulator (`sums`) is a term of the chain, never taken apart. The adds are reassociated (the
dot's own order): about one ulp, inside `swaygen verify`'s bound as the other rewrites.
"""

from __future__ import annotations

from swaygen.ir.nodes import FLOAT, Graph, Node, rebuild, vec, walk

# Builtins that apply per component, so that f(v).x is f(v.x) (ir/builtins.py, returns="T").
COMPONENTWISE = frozenset(
    {"sin", "cos", "fract", "floor", "exp", "sqrt", "abs", "sign", "saturate", "pow", "min"}
    | {"max", "step", "clamp", "mix", "smoothstep"}
)
_DEPTH = 24  # deeper terms are left as they are (the IR is walked without recursion elsewhere)


def vectorize_sums(g: Graph, root: Node, sums: frozenset[int]) -> tuple[Node, frozenset[int]]:
    """`root` with its per-component sums written over vectors, and `sums` (the accumulators'
    ids) for the new nodes."""
    inner: set[int] = set()  # nodes inside a chain (rewritten as part of its top)
    for node in walk(root):
        if _is_link(node, sums):
            inner.update(id(a) for a in node.args if _is_link(a, sums))

    def rule(node: Node, copy: Node, done: dict) -> Node | None:
        if _is_link(node, sums) and id(node) not in inner:
            return _chain(g, node, done, sums)
        return _constructor(g, copy) if node.op == "vec" else None

    return rebuild(g, root, rule, sums)


def _is_link(node: Node, sums: frozenset[int]) -> bool:
    return node.op == "binop" and node.value == "+" and node.type == FLOAT and id(node) not in sums


def _chain(g: Graph, top: Node, done: dict[int, Node], sums: frozenset[int]) -> Node | None:
    """The chain under `top` with its per-component groups as dots; None if it has none."""
    terms: list[Node] = []
    stack = [top]
    while stack:  # left to right
        node = stack.pop()
        if _is_link(node, sums):
            stack.extend(reversed(node.args))
        else:
            terms.append(done[id(node)])
    if len(terms) < 2:
        return None
    groups: dict[object, list[int]] = {}
    for i, t in enumerate(terms):
        shape = _shape(t, 0)
        if shape is not None:
            groups.setdefault(shape, []).append(i)
    out: list[Node | None] = list(terms)
    changed = False
    for members in groups.values():
        if not 2 <= len(members) <= 4:
            continue
        dot = _as_dot(g, [terms[i] for i in members])
        if dot is None:
            continue
        changed = True
        out[members[0]] = dot
        for i in members[1:]:
            out[i] = None
    if not changed:
        return None
    kept = [t for t in out if t is not None]
    total = kept[0]
    for t in kept[1:]:
        total = g.make("binop", FLOAT, (total, t), "+", top.span)
    return total


def _constructor(g: Graph, node: Node) -> Node | None:
    """`vec2(f(a.x), f(a.y))` -> `f(a)` (`.xy` of it where a is wider): a constructor whose
    components are one term over a vector's components, each another (spec/meadow.sway's
    `vec2(floor(k * dir.x * 572.9578 + 0.5), floor(k * dir.y * 572.9578 + 0.5))`)."""
    parts = list(node.args)
    if len(parts) < 2 or any(a.type != FLOAT for a in parts):
        return None
    shapes = {_shape(a, 0) for a in parts}
    if len(shapes) != 1 or None in shapes:
        return None
    vector = _over_vectors(g, parts)
    return vector if vector is not None and vector.type == node.type else None


def _shape(node: Node, depth: int) -> object | None:
    """What terms of one group share: the operations, and where a component or a constant
    is read (which component, which constant: not part of the shape). None: no component."""
    shape = _shape_of(node, depth)
    return shape if shape is not None and _reads_component(shape) else None


def _shape_of(node: Node, depth: int) -> object | None:
    if depth > _DEPTH:
        return None
    if node.op == "swizzle" and len(node.value) == 1:
        return ("component", id(node.args[0]))
    if node.op == "const" and node.type == FLOAT:
        return ("constant",)
    if node.type == FLOAT and _componentwise(node):
        parts = tuple(_shape_of(a, depth + 1) for a in node.args)
        if any(p is None for p in parts):
            return None
        return (node.op, node.value, parts)
    if node.type == FLOAT:
        return ("same", id(node))
    return None


def _reads_component(shape: object) -> bool:
    if not isinstance(shape, tuple) or not shape:
        return False
    return shape[0] == "component" or any(_reads_component(p) for p in shape)


def _componentwise(node: Node) -> bool:
    if node.op in ("binop", "neg"):
        return all(a.type == FLOAT for a in node.args)
    return (
        node.op == "call"
        and node.value in COMPONENTWISE
        and all(a.type == FLOAT for a in node.args)
    )


def _as_dot(g: Graph, terms: list[Node]) -> Node | None:
    """dot(T, 1) (or dot(a, b)) for terms of one shape, if each reads another component."""
    vector = _over_vectors(g, terms)
    if vector is None:
        return None
    n = len(terms)
    span = terms[0].span
    if vector.op == "binop" and vector.value == "*" and all(a.type.size == n for a in vector.args):
        return g.make("call", FLOAT, vector.args, "dot", span)
    ones = g.const((1.0,) * n, vec(n))
    return g.make("call", FLOAT, (vector, ones), "dot", span)


def _over_vectors(g: Graph, nodes: list[Node]) -> Node | None:
    """The vector whose component i is nodes[i] (nodes of one shape); None if two of them
    read the same component (`v.x + v.x` is not a per-component sum), or all of them one."""
    first, n = nodes[0], len(nodes)
    ty = vec(n)
    if all(x is first for x in nodes):  # the same scalar in every component
        if _reads_one(first):
            return None  # the same component in every term: not a per-component sum
        return g.make("splat", ty, (first,), None, first.span)
    if first.op == "swizzle" and len(first.value) == 1:
        letters = "".join(x.value for x in nodes)
        if len(set(letters)) != n:
            return None
        source = first.args[0]
        if letters == "xyzw"[: source.type.size]:
            return source
        return g.make("swizzle", ty, (source,), letters, first.span)
    if first.op == "const":
        return g.const(tuple(float(x.value) for x in nodes), ty)
    args = []
    for k in range(len(first.args)):
        part = [x.args[k] for x in nodes]
        same = all(x is part[0] for x in part) and not _reads_one(part[0])
        if first.op == "binop" and first.value in "*/" and same:
            if k == 1 or first.value == "*":  # v * s, s * v, v / s: the scalar as it is
                args.append(part[0])
                continue
        arg = _over_vectors(g, part)
        if arg is None:
            return None
        args.append(arg)
    return g.make(first.op, ty, tuple(args), first.value, first.span)


def _reads_one(node: Node) -> bool:
    """Whether `node` reads one component of a vector (`v.x`) anywhere."""
    return any(x.op == "swizzle" and len(x.value) == 1 for x in walk(node))
