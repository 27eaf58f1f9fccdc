"""The fragment stage's outputs: `coverage` and `shade` (issue 26: bullet holes, scorch rings).

    coverage = 1 - saturate(sum k in holes { bullet_hole(hole_position[k], hole_direction[k], 0.004) })
    shade = vec3(1) - vec3(0.6) * saturate(sum k in holes { scorch(...) })

`coverage` (float) multiplies the fragment's alpha: 1 is opaque, 0 a hole (the `discard`
variants cut where alpha x coverage falls under the cutoff, the `blend` variants fade there, so
the rim is soft). `shade` (vec3) multiplies its colour. Both are computed per fragment, in the
fragment stage, from:

- what the vertex stage passes on, interpolated: `position` and `normal` (the vertex's rest
  position and normal in object space, before any displacement: a hole recorded there stays
  on the cloth while it moves, whatever the model matrix), `color` (and the channels bound to
  it) and `uv`;
- the effect's parameters and inputs (uniforms), `sum`s over their axes included.

Everything else is the vertex stage's alone: `world` (the world position before the
displacement), `world_normal`, `object_origin`, `model`, `uv1`; the checker rejects a fragment
output that reads one of them, directly or through a `let`, and one that samples a texture or
reads a field (the fragment stage declares neither yet).
"""

from __future__ import annotations

from swaygen.front import ast
from swaygen.ir.nodes import FLOAT, VEC3, Node, walk
from swaygen.ir.report import Abort

# The vertex values the vertex stage passes to the fragment stage (its varyings, by IR name).
FRAGMENT_VALUES = ("position", "normal", "color", "uv")
# output -> its type
OUTPUTS = {"coverage": FLOAT, "shade": VEC3}
_MEANING = {
    "coverage": "a float: 1 opaque, 0 a hole (it multiplies the alpha)",
    "shade": "a vec3 that multiplies the colour",
}


def check_fragment(eff: ast.EffectDef, scope, exprs) -> dict[str, Node]:
    """The effect's fragment outputs, checked: {name: its DAG}, in OUTPUTS' order. Errors go to
    the report; an output with one is left out."""
    report = exprs.report
    seen: dict[str, ast.FragmentOutput] = {}
    for stmt in eff.fragment:
        if stmt.name in seen:
            report.err(
                f"`{stmt.name}` is defined twice",
                stmt.span,
                f"first at {seen[stmt.name].span}; combine them in one expression",
            )
        else:
            seen[stmt.name] = stmt
    out: dict[str, Node] = {}
    for name in OUTPUTS:
        stmt = seen.get(name)
        if stmt is None:
            continue
        try:
            node = exprs.expr(stmt.value, scope)
        except Abort:
            continue
        if node.type != OUTPUTS[name]:
            report.err(
                f"`{name}` must be {_MEANING[name]}, not {node.type}",
                stmt.value.span,
                "e.g. `shade = vec3(1)` for no change" if name == "shade" else None,
            )
            continue
        if _stage_errors(name, node, stmt, report):
            continue
        out[name] = node
    return out


def _stage_errors(name: str, node: Node, stmt: ast.FragmentOutput, report) -> bool:
    """Report what the fragment stage cannot read; whether there was any."""
    failed = False
    vertex_only = sorted(
        {n.value for n in walk(node) if n.op == "vertex" and n.value not in FRAGMENT_VALUES}
    )
    for value in vertex_only:
        report.err(
            f"`{name}` is computed in the fragment stage, which cannot read `{value}`",
            stmt.value.span,
            "it has the vertex's rest `position` and `normal` (object space), `color` (and "
            "the channels) and `uv`, interpolated, and the uniforms; "
            f"`{value}` is the vertex stage's alone (directly or through a `let`)",
        )
        failed = True
    if any(n.op == "sample" for n in walk(node)):
        report.err(
            f"`{name}` samples a texture or reads a field: the fragment stage declares neither yet",
            stmt.value.span,
            "compute it from `position`, `normal`, `color`, `uv` and the uniforms",
        )
        failed = True
    return failed


def fragment_reads(nodes: dict[str, Node]) -> tuple[frozenset[str], tuple[str, ...]]:
    """(the uniforms the outputs read, the vertex values they read in FRAGMENT_VALUES' order)."""
    uniforms = {n.value for r in nodes.values() for n in walk(r) if n.op == "uniform"}
    values = {n.value for r in nodes.values() for n in walk(r) if n.op == "vertex"}
    return frozenset(uniforms), tuple(v for v in FRAGMENT_VALUES if v in values)
