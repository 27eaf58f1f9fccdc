"""A field's update pass (swaygen.ir.field) in HLSL: the standalone `hlsl` target's module, and
the pieces Unity's update shaders (swaygen.targets.unity.field_pass) wrap in ShaderLab.

The same pass as the GLSL ES 3.00 one (swaygen.targets.field_pass): a full-screen triangle from
SV_VertexID (3 vertices, no vertex buffer), one fragment per texel that `Load`s its previous
state from `sway_state` at its pixel and returns the new one as float4 to SV_Target (RGBA32F).
D3D's pixel row 0 is the top row and `Load`'s row 0 is the texture's first row in memory, so
texel (i, j) is still pixel (i, j) and row 0 first: the convention of every other pass.
"""

from __future__ import annotations

from swaygen.back.printer import Dialect, emit_function
from swaygen.ir.field import PREV, TEXEL, Field
from swaygen.ir.nodes import Node
from swaygen.targets.field_pass import (
    OWN,
    STATE,
    PassUniform,
    _banner,
    _pad,
    _state_swizzle,
    _ty,
)

VERTEX_ENTRY = "sway_field_vs"
FRAGMENT_ENTRY = "sway_field_fs"
ENTRY_POINTS = {"vertex": VERTEX_ENTRY, "fragment": FRAGMENT_ENTRY}


def declarations(uniforms: list[PassUniform], d: Dialect, count=None) -> str:
    """The pass's uniforms as loose globals (`$Global` / Unity's per-material and global
    values); `count(u)`: an array's length as written (a keyword's macro in Unity)."""
    out = []
    for u in uniforms:
        n = (count(u) if count else u.count) if u.count else None
        out.append(f"{d.type_name(_ty(u.type))} {u.name}{f'[{n}]' if n else ''};\n")
    return "".join(out)


def update_function(f: Field, node: Node, uniforms: list[PassUniform], d: Dialect) -> str:
    """`sway_update(texel, prev)`: the texel's new state."""
    refs = {**OWN, **{u.source: u.name for u in uniforms if u.source}}
    fn = emit_function(d, refs, node)
    ty = d.type_name(f.type)
    body = "".join(f"    {line}\n" for line in fn.lines)
    origin = f"  {fn.result_origin}" if fn.result_origin else ""
    return (
        f"{ty} sway_update(float2 {OWN[TEXEL]}, {ty} {OWN[PREV]}) {{\n"
        f"{body}    return {fn.result};{origin}\n}}\n"
    )


def entries(f: Field) -> str:
    """The vertex and fragment entry points (after `sway_update` and `sway_state`)."""
    new = _pad(f, f"sway_update(float2(texel), state{_state_swizzle(f)})", "float4")
    return f"""// A full-screen triangle (draw 3 vertices, no vertex buffer): (-1, -1), (3, -1), (-1, 3).
float4 {VERTEX_ENTRY}(uint sway_vertex : SV_VertexID) : SV_Position {{
    float2 p = float2(float((sway_vertex & 1u) << 2u) - 1.0, float((sway_vertex & 2u) << 1u) - 1.0);
    return float4(p, 0.0, 1.0);
}}

float4 {FRAGMENT_ENTRY}(float4 sway_position : SV_Position) : SV_Target {{
    int2 texel = int2(sway_position.xy);
    float4 state = {STATE}.Load(int3(texel, 0));
    return {new};
}}
"""


def comment(f: Field) -> str:
    return (
        "// One fragment per texel: texel (i, j), at pixel (i, j), holds the world cell\n"
        f"// k = origin + ((i, j) - origin) mod {f.size} (cell k spans [k, k + 1) * "
        f"{f.texel_size:g} m in x and z):\n// its new state, or init where k was outside last "
        f"frame's window.\n// Render target: RGBA32F (Unity's ARGBFloat), {f.size} x {f.size}, "
        "one level, point filter.\n"
    )


def hlsl(
    f: Field, node: Node, uniforms: list[PassUniform], variant: str, d: Dialect
) -> dict[str, str]:
    """{'module': ...}: the standalone pass, entry points sway_field_vs and sway_field_fs."""
    module = (
        f"// {_banner(f, variant)}\n{comment(f)}\n{declarations(uniforms, d)}"
        f"Texture2D<float4> {STATE} : register(t0);\n\n"
        f"{update_function(f, node, uniforms, d)}\n{entries(f)}"
    )
    return {"module": module}
