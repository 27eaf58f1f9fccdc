"""A field's update pass for Godot 4: a `canvas_item` shader drawn by a SubViewport.

Why a SubViewport and not a compute shader: a game runs the pass with nodes every renderer
has. The driver (templates/driver.gd.j2) keeps two SubViewports per field (ping-pong), each
`size` x `size` pixels, `use_hdr_2d` on, `transparent_bg` on (the state's fourth component is
the alpha channel), `disable_3d`, never cleared, and in each a ColorRect of the viewport's size
with this shader. Each frame one of them renders (`UPDATE_ONCE`) from the other's texture. A
compute shader through RenderingDevice would give RGBA32F, but RenderingDevice exists in the
Forward+ and Mobile renderers only: not in Compatibility, which is what the web export runs (and
what the real Godot 4.6 check here runs, targets/godot/engine.py), so the pass could neither
ship to the web nor be checked.

Precision: the render target is half float. With `use_hdr_2d` Godot's RenderingDevice
renderers (Forward+, Mobile: `TextureStorage::render_target_get_color_format`) and the
Compatibility renderer (gles3 `_update_render_target`) allocate RGBA16F; the class reference
says RGB10_A2 on Mobile (unsigned: a signed state does not fit), so Mobile is not claimed.
Measured in Godot 4.6's web export (Compatibility): the viewport's image is FORMAT_RGBAH and a
negative state comes back negative (tests/test_godot_field.py). Each frame's stored state is
the float32 result rounded to half: at most one unit in its last place, 2^-10 of its magnitude
(GL lets the conversion round toward zero; 2^-11 to nearest), so up to 2.4e-4 m for a meadow
tip offset under 0.5 m (4.9e-4 m at 0.5 m itself) and 2.0e-3 m/s for a rate under 4 m/s,
against the float32 step bound (about 3e-5) the GLSL ES 3.00 and WGSL passes meet: a tenth
of a millimetre on a half-metre blade, below a pixel at any sane distance.

The shader reads its previous state with an exact texel fetch at FRAGCOORD (the pixel it
writes: the same texel of the other texture in GL and in Vulkan, whatever way Godot's 2D
projection faces) and writes COLOR with `blend_disabled`, so the value lands as it is. The
uniforms are material uniforms of the pass's own material (the driver sets them each frame,
arrays whole), named as targets/field_pass.py's `pass_uniforms` gives them.
"""

from __future__ import annotations

from swaygen.back.printer import Dialect, emit_function
from swaygen.ir.field import ORIGIN, PREV, PREV_ORIGIN, TEXEL, Field
from swaygen.ir.nodes import Node
from swaygen.targets.field_pass import OWN, STATE, PassUniform, _banner, _pad, _state_swizzle, _ty

# The render target: what the driver asks Godot for, and what it gives (the module docstring).
FORMAT = "RGBA16F"
BYTES_PER_TEXEL = 8
# half float: 11 significant bits, so a value rounded to nearest is within 2^-11 of its
# magnitude, and within 2^-10 rounded toward zero, which GL allows for the conversion of a
# fragment's float to a half-float attachment (Mesa's llvmpipe does it: 1.99 x the 2^-11
# bound, tests/test_godot_field.py). The bound is one unit in the last place: 2^-10, and
# 2^-24 (half's smallest subnormal) near zero.
RELATIVE_ROUNDING = 2.0**-10
SUBNORMAL_STEP = 2.0**-24


def canvas_item(
    f: Field, node: Node, uniforms: list[PassUniform], variant: str, d: Dialect
) -> dict[str, str]:
    """{'module': ...}: the pass as one Godot canvas_item shader."""
    refs = {**OWN, **{u.source: u.name for u in uniforms if u.source}}
    fn = emit_function(d, refs, node)
    decls = "".join(
        f"uniform {d.type_name(_ty(u.type))} {u.name}{f'[{u.count}]' if u.count else ''};\n"
        for u in uniforms
    )
    ty = d.type_name(f.type)
    body = "".join(f"    {line}\n" for line in fn.lines)
    origin = f"  {fn.result_origin}" if fn.result_origin else ""
    assert OWN[ORIGIN] in decls and OWN[PREV_ORIGIN] in decls, "pass_uniforms adds the origins"
    module = f"""shader_type canvas_item;
render_mode blend_disabled, unshaded;
// {_banner(f, variant)}
// Drawn by a SubViewport ({f.size} x {f.size}, use_hdr_2d: {FORMAT}, transparent_bg, never
// cleared) over a ColorRect of its size, into the texture not read this frame (ping-pong).
// One fragment per texel: texel (i, j) holds the world cell k = origin + ((i, j) - origin)
// mod {f.size} (cell k spans [k, k + 1) * {f.texel_size:g} m in x and z); its new state, or init
// where k was outside last frame's window.
uniform sampler2D {STATE} : filter_nearest, repeat_disable;
{decls}
{ty} sway_update(vec2 {OWN[TEXEL]}, {ty} {OWN[PREV]}) {{
{body}    return {fn.result};{origin}
}}

void fragment() {{
    ivec2 texel = ivec2(FRAGCOORD.xy);
    vec4 state = texelFetch({STATE}, texel, 0);
    COLOR = {_pad(f, f"sway_update(vec2(texel), state{_state_swizzle(f)})", "vec4")};
}}
"""
    return {"module": module}


# ---- the pass outside Godot: GLSL ES 3.00 for Mesa (tests/test_godot_field.py) ----

_VERTEX = """#version 300 es
// A full-screen triangle: Godot's ColorRect over the SubViewport, as the other passes draw it.
void main() {
    vec2 p = vec2(float((gl_VertexID & 1) << 2) - 1.0, float((gl_VertexID & 2) << 1) - 1.0);
    gl_Position = vec4(p, 0.0, 1.0);
}
"""
_ES_HEADER = """#version 300 es
precision highp float;
precision highp int;
precision highp sampler2D;
out vec4 sway_next;
"""


def as_glsl300es(text: str) -> dict[str, str]:
    """{'vertex': ..., 'fragment': ...}: the canvas_item pass as GLSL ES 3.00, line for line
    (the header lines blanked, the sampler's hints dropped, FRAGCOORD as gl_FragCoord, COLOR
    as the output, fragment() as main()), to run where Godot cannot: Mesa."""
    out = []
    for line in text.split("\n"):
        if line.startswith(("shader_type ", "render_mode ")):
            line = ""
        elif line.startswith(f"uniform sampler2D {STATE} :"):
            line = f"uniform highp sampler2D {STATE};"
        elif line == "void fragment() {":
            line = "void main() {"
        line = line.replace("FRAGCOORD", "gl_FragCoord").replace("    COLOR = ", "    sway_next = ")
        out.append(line)
    return {"vertex": _VERTEX, "fragment": _ES_HEADER + "\n".join(out)}
