"""`swaygen verify` for Godot: the .gdshader's own vertex() on Mesa, Godot's built-ins bound as
uniforms and attributes by the manifest's Godot names (Godot itself only compiles shaders)."""

from __future__ import annotations

import re

import numpy as np

from swaygen.back.target import VerifyRunner
from swaygen.execute.gpu import run_glsl
from swaygen.targets.godot.validators import FRAGMENT_BUILT_INS, translate

# ---- Godot: the .gdshader's own vertex() on Mesa, Godot's built-ins as uniforms/attributes ----
_GODOT_MAIN = """
void main() {
    VERTEX = position; NORMAL = normal; COLOR = color; UV = uv0; UV2 = uv1;
    NODE_POSITION_WORLD = MODEL_MATRIX[3].xyz;
    vertex();
    gl_Position = vec4((MODEL_MATRIX * vec4(VERTEX, 1.0)).xyz, 1.0);  // displaced, world space
}
"""
# render_mode world_vertex_coords: Godot hands vertex() world-space VERTEX and NORMAL
# (MODEL_MATRIX, and its normal matrix) and takes VERTEX as world space after it.
_GODOT_WORLD_MAIN = """
void main() {
    VERTEX = (MODEL_MATRIX * vec4(position, 1.0)).xyz;
    NORMAL = normalize(transpose(inverse(mat3(MODEL_MATRIX))) * normal);
    COLOR = color; UV = uv0; UV2 = uv1;
    NODE_POSITION_WORLD = MODEL_MATRIX[3].xyz;
    vertex();
    gl_Position = vec4(VERTEX, 1.0);  // displaced, world space
}
"""
# The world-space normal Godot lights with: MODEL_NORMAL_MATRIX * NORMAL.
_GODOT_NORMAL_MAIN = """
void main() {
    VERTEX = position; NORMAL = normal; COLOR = color; UV = uv0; UV2 = uv1;
    NODE_POSITION_WORLD = MODEL_MATRIX[3].xyz;
    TANGENT = vec3(0.0); BINORMAL = vec3(0.0);
    vertex();
    gl_Position = vec4(normalize(transpose(inverse(mat3(MODEL_MATRIX))) * NORMAL), 1.0);
}
"""
_GODOT_WORLD_NORMAL_MAIN = """
void main() {
    VERTEX = (MODEL_MATRIX * vec4(position, 1.0)).xyz;
    NORMAL = normalize(transpose(inverse(mat3(MODEL_MATRIX))) * normal);
    COLOR = color; UV = uv0; UV2 = uv1;
    NODE_POSITION_WORLD = MODEL_MATRIX[3].xyz;
    TANGENT = vec3(0.0); BINORMAL = vec3(0.0);
    vertex();
    gl_Position = vec4(normalize(NORMAL), 1.0);
}
"""
_GODOT_PRELUDE = (
    """#version 450
uniform float TIME; uniform mat4 MODEL_MATRIX;
in vec3 position; in vec3 normal; in vec4 color; in vec2 uv0; in vec2 uv1;
vec3 VERTEX; vec3 NORMAL; vec3 TANGENT; vec3 BINORMAL; vec4 COLOR; vec2 UV; vec2 UV2;
vec3 NODE_POSITION_WORLD;
"""
    + FRAGMENT_BUILT_INS
    + "\n"
)


def run_godot(
    shader: str, variant: dict, values: dict, vertices: dict, normal: bool = False
) -> np.ndarray:
    """Displaced world positions (with `normal`, world-space normals) from a .gdshader's
    vertex() (its text as Godot gets it, with shader_type/render_mode lines and uniform hints
    dropped). Uniforms are bound by the manifest's Godot names: `bind.godot`, or
    `engine.godot` where Godot supplies the value."""
    body = translate(shader).split("#line 1\n", 1)[1].rsplit("\nvoid main()", 1)[0]
    names = {
        u["name"]: u["bind"]["godot"] or u["engine"]["godot"]
        for u in variant["uniforms"]
        if "godot" in u["bind"]
    }
    renamed = {
        **variant,
        "uniforms": [
            {**u, "name": names[u["name"]]} for u in variant["uniforms"] if u["name"] in names
        ],
    }
    bound = {names[k]: v for k, v in values.items() if k in names}
    # An array input is one global per element in Godot (`sway_player_position_0`, ...).
    arrays = [u for u in renamed["uniforms"] if u["kind"] == "input" and u["array"]]
    for u in arrays:
        renamed["uniforms"].remove(u)
        value = bound.pop(u["name"], None)
        for i in range(u["count"]):
            element = f"{u['name']}_{i}"
            renamed["uniforms"].append({**u, "name": element, "count": 1, "array": False})
            if value is not None:
                bound[element] = value[i]
    fragment = "#version 450\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n"
    world = re.search(r"^render_mode[^;]*\bworld_vertex_coords\b", shader, re.MULTILINE)
    mains = {
        (False, False): _GODOT_MAIN,
        (False, True): _GODOT_WORLD_MAIN,
        (True, False): _GODOT_NORMAL_MAIN,
        (True, True): _GODOT_WORLD_NORMAL_MAIN,
    }
    main = mains[(normal, bool(world))]
    vertex = _GODOT_PRELUDE + body + main
    return run_glsl(vertex, fragment, renamed, bound, vertices)


def _note() -> str:
    from swaygen.targets.godot import engine
    from swaygen.validate.model import ValidatorUnavailable

    ran = "godot rows run each .gdshader's vertex() on Mesa, Godot's built-ins bound as uniforms"
    try:
        engine.locate()
    except ValidatorUnavailable as exc:
        return f"{ran}; the real Godot was not run ({exc})"
    return f"{ran}; the real Godot only compiles shaders (swaygen build checks them with it)"


def _run(target: str, cv, mv: dict, values: dict, vertices: dict, programs=None) -> list:
    files = cv.files[target]
    return [(files["module"][0], run_godot(files["module"][1], mv, values, vertices))]


# Godot takes the offset back to object space (VERTEX) and out again (MODEL_MATRIX).
RUNNER = VerifyRunner("gl", _run, round_trip="offset", note=_note, textures=True)
