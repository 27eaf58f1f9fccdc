"""three.js's side of a field (swaygen.ir.field): the update pass inside the module.

The pass is the GLSL ES 3.00 one (swaygen.targets.field_pass.glsl300es) without its
`#version 300 es` line, which three.js prepends to a RawShaderMaterial with glslVersion GLSL3.
The module runs it with two WebGLRenderTargets (FloatType, RGBAFormat, NearestFilter, no
depth) and a geometry with a draw range of 3 and no attributes (the pass's full-screen
triangle comes from gl_VertexID). Its uniforms are declared under three's names (the manifest's
`bind.three`), so the pass shares the material's uniform objects and the driver's writes reach
both; the origins are the pass's own.
"""

from __future__ import annotations

from swaygen.ir.nodes import Node

VERSION_LINE = "#version 300 es\n"


def focus_source(node: Node) -> dict | None:
    """The focus as the module reads it from a uniform's value: {uniform (source name), index
    (an array element, or None), swizzle "xz" of a vec3/vec4 or "xy" of a vec2}; None for any
    other expression (the driver's setFocus() then gives it)."""
    swizzle = ""
    if node.op == "swizzle" and node.value in ("xz", "xy"):
        swizzle, node = node.value, node.args[0]
    index = None
    if node.op == "index" and node.args[1].op == "const":
        index, node = int(node.args[1].value), node.args[0]
    if node.op != "uniform":
        return None
    if not swizzle:  # a vec2 used as it is: its x and y are the world's x and z
        swizzle = "xy"
    return {"uniform": node.value, "index": index, "swizzle": swizzle}


def three_fields(target, effect, variant) -> list[dict]:
    """The module's description of each field of one variant (the template's `fields`)."""
    from swaygen.ir.field import ORIGIN, PREV_ORIGIN, pass_node
    from swaygen.ir.specialize import specialize
    from swaygen.targets.field_pass import OWN, STATE, glsl300es, pass_uniforms
    from swaygen.targets.glsl import GLSLDialect

    if not effect.fields:
        return []
    bindings = target.bindings(effect.uniforms)
    names = {n: b.name for n, b in bindings.items() if b.name}
    by_name = {u.name: u for u in effect.uniforms}
    out = []
    for f in effect.fields:
        node = specialize(effect, variant, pass_node(effect.graph, f))
        us = pass_uniforms(node, dict(variant.sizes), by_name, names)
        texts = glsl300es(f, node, us, variant.name, GLSLDialect())
        focus = focus_source(f.focus)
        if focus is not None:
            focus["uniform"] = names.get(focus["uniform"], focus["uniform"])
        out.append(
            {
                "name": f.name,
                "texture": names[f.name],
                "origin": names[f.origin_uniform],
                "size": f.size,
                "scale": f.size / f.extent,  # as swaygen.ir.field_eval.window_origin has it
                "focus": focus,
                "uniforms": [
                    {"name": u.name, "type": u.type, "count": u.count, "own": u.source is None}
                    for u in us
                ],
                "origins": [OWN[ORIGIN], OWN[PREV_ORIGIN]],
                "state": STATE,
                "vertex": _strip(texts["vertex"]),
                "fragment": _strip(texts["fragment"]),
            }
        )
    return out


def _strip(text: str) -> str:
    """The pass without its #version line, fit for a JS template literal (its comments' code
    quotes `x` become 'x'; the GLSL has no other backtick and no `${`)."""
    if not text.startswith(VERSION_LINE) or "${" in text:
        raise ValueError("the GLSL ES 3.00 pass is not what the module can embed")
    return text[len(VERSION_LINE) :].replace("`", "'")
