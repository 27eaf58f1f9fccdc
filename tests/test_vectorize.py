"""Per-component sums written over vectors (ir/vectorize.py): which sums are rewritten, into
what, and that the value is the same (the IR evaluator, float64)."""

from __future__ import annotations

import numpy as np

from swaygen.ir.evaluate import evaluate
from swaygen.ir.nodes import FLOAT, VEC3, Graph, Node
from swaygen.ir.vectorize import vectorize_sums


def _graph() -> tuple[Graph, Node, Node]:
    g = Graph()
    world = g.make("vertex", VEC3, (), "world", None)
    s = g.make("uniform", FLOAT, (), "s", None)
    return g, world, s


def _c(g: Graph, name: str, world: Node) -> Node:
    return g.make("swizzle", FLOAT, (world,), name, None)


def _add(g: Graph, *terms: Node) -> Node:
    out = terms[0]
    for t in terms[1:]:
        out = g.make("binop", FLOAT, (out, t), "+", None)
    return out


def _call(g: Graph, name: str, *args: Node) -> Node:
    return g.make("call", args[0].type, args, name, None)


def _mul(g: Graph, a: Node, b: Node) -> Node:
    return g.make("binop", a.type if a.type.size >= b.type.size else b.type, (a, b), "*", None)


def _show(node: Node) -> str:
    """The expression as text (enough to compare shapes)."""
    if node.op == "const":
        return repr(node.value)
    if node.op in ("vertex", "uniform"):
        return str(node.value)
    if node.op == "swizzle":
        return f"{_show(node.args[0])}.{node.value}"
    if node.op == "binop":
        return f"({_show(node.args[0])} {node.value} {_show(node.args[1])})"
    if node.op == "splat":
        return f"{node.type.name}({_show(node.args[0])})"
    return f"{node.value}({', '.join(_show(a) for a in node.args)})"


def _same_value(g: Graph, before: Node, after: Node) -> None:
    rng = np.random.default_rng(3)
    world = rng.uniform(-100, 100, (64, 3))
    vertex = {"world": world}
    to3 = lambda n: g.make("splat", VEC3, (n,), None, None)  # noqa: E731 (evaluate wants vec3)
    want = evaluate(to3(before), {"s": 0.37}, vertex)
    got = evaluate(to3(after), {"s": 0.37}, vertex)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-9)


def test_space_angle_is_one_vector_fract_and_a_dot() -> None:
    g, world, s = _graph()
    terms = [_call(g, "fract", _mul(g, _c(g, x, world), s)) for x in "xyz"]
    before = _mul(g, g.const(6.2831853, FLOAT), _add(g, *terms))
    after, sums = vectorize_sums(g, before, frozenset())
    assert _show(after) == "(6.2831853 * dot(fract((world * s)), (1.0, 1.0, 1.0)))"
    assert sums == frozenset()
    _same_value(g, before, after)


def test_weighted_components_are_a_dot_with_the_constants() -> None:
    g, world, _s = _graph()
    k = (0.31, 0.17, 0.23)
    before = _add(
        g, *[_mul(g, _c(g, x, world), g.const(c, FLOAT)) for x, c in zip("xyz", k, strict=True)]
    )
    after, _ = vectorize_sums(g, before, frozenset())
    assert _show(after) == "dot(world, (0.31, 0.17, 0.23))"
    _same_value(g, before, after)


def test_a_group_among_other_terms_keeps_its_place_and_a_swizzle() -> None:
    g, world, s = _graph()
    before = _add(g, s, _call(g, "sin", _c(g, "z", world)), _call(g, "sin", _c(g, "x", world)))
    after, _ = vectorize_sums(g, before, frozenset())
    assert _show(after) == "(s + dot(sin(world.zx), (1.0, 1.0)))"
    _same_value(g, before, after)


def test_a_shared_scalar_in_a_call_is_splat() -> None:
    g, world, s = _graph()
    before = _add(g, *[_call(g, "pow", _call(g, "abs", _c(g, x, world)), s) for x in "xy"])
    after, _ = vectorize_sums(g, before, frozenset())
    assert _show(after) == "dot(pow(abs(world.xy), vec2(s)), (1.0, 1.0))"
    _same_value(g, before, after)


def test_what_is_not_a_per_component_sum_is_left_alone() -> None:
    g, world, s = _graph()
    x, y = _c(g, "x", world), _c(g, "y", world)
    for before in (
        _add(g, _call(g, "fract", x), _call(g, "fract", x)),  # the same component twice
        _add(g, _mul(g, x, s), _mul(g, x, g.const(2.0, FLOAT))),  # x * s + x * 2
        _add(g, _mul(g, x, g.const(3.0, FLOAT)), _mul(g, x, g.const(2.0, FLOAT))),
        _add(g, _call(g, "fract", x), _call(g, "sin", y)),  # different operations
        _add(g, _mul(g, x, s), _mul(g, y, g.const(2.0, FLOAT))),  # a uniform, a constant
        _add(g, s, g.const(1.0, FLOAT)),  # no component at all
        _call(g, "length", world),
    ):
        after, _ = vectorize_sums(g, before, frozenset())
        assert after is before, _show(after)


def test_a_loop_accumulator_is_a_term_never_taken_apart() -> None:
    g, world, _s = _graph()
    x, y, z = (_c(g, c, world) for c in "xyz")
    partial = _add(g, x, y)  # as an unrolled loop's partial sum, printed as an accumulator
    before = _add(g, partial, z)
    after, sums = vectorize_sums(g, before, frozenset({id(partial)}))
    assert after is before and sums == frozenset({id(partial)})
    inside, _ = vectorize_sums(g, before, frozenset())
    assert _show(inside) == "dot(world, (1.0, 1.0, 1.0))"
