"""Drawing preview frames with the emitted GLSL ES 3.00 vertex shader on Mesa (moderngl).

The vertex stage is the emitted `.gles300.vert`, byte for byte, fed by the manifest's uniform
and attribute names. The fragment stage is the preview's own (`_FRAGMENT`): it samples
`albedo` x `tint` and alpha-tests against `alpha_cutoff` as the emitted fragment does, and adds
a directional light and ambient, which the emitted (unlit) fragment stage does not have. The
emitted vertex stage hands on no normal unless the effect asks for `normals
finite_difference` (`sway_normal`): otherwise the facet normal of the displaced surface is
taken from the screen-space derivatives of the world position, itself recovered from the depth
(`gl_FragCoord`) and the inverse view-projection, so the vertex shader stays untouched.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from swaygen.execute.gpu import write_uniform

from .scenes import Mesh

_HINT = "(Debian/Ubuntu: apt install libegl1 libegl-mesa0 libgl1-mesa-dri)"


class NoGPU(Exception):
    """No OpenGL context (software or not) could be opened."""


def open_context():
    """A standalone EGL context (Mesa llvmpipe where there is no GPU), as the validators use."""
    try:
        import moderngl

        return moderngl.create_standalone_context(backend="egl")  # type: ignore[arg-type]
    except Exception as exc:  # ImportError, or moderngl.Error from EGL
        text = " ".join(str(exc).split()) or type(exc).__name__
        raise NoGPU(f"OpenGL through EGL: {text} {_HINT}") from None


@dataclass
class Camera:
    """A perspective camera looking at a target from azimuth/elevation/distance."""

    az: float = 15.0  # degrees about +y (0: looking from +z towards -z)
    el: float = 30.0  # degrees above the horizon
    dist: float = 5.0  # metres from the target
    fov: float = 45.0  # vertical field of view, degrees
    y: float = 0.3  # target height (m)
    x: float = 0.0  # target x (m)
    aspect: float = 4 / 3

    @property
    def eye(self) -> np.ndarray:
        a, e = math.radians(self.az), math.radians(self.el)
        offset = np.array([math.sin(a) * math.cos(e), math.sin(e), math.cos(a) * math.cos(e)])
        return np.array([self.x, self.y, 0.0]) + self.dist * offset

    def view_projection(self) -> np.ndarray:
        """World -> GL clip space (z in [-1, 1]), column-vector convention."""
        eye, target = self.eye, np.array([self.x, self.y, 0.0])
        f = target - eye
        f /= np.linalg.norm(f)
        s = np.cross(f, [0.0, 1.0, 0.0])
        s /= np.linalg.norm(s)
        u = np.cross(s, f)
        view = np.eye(4)
        view[0, :3], view[1, :3], view[2, :3] = s, u, -f
        view[:3, 3] = -view[:3, :3] @ eye
        near, far = 0.05, 100.0
        t = 1 / math.tan(math.radians(self.fov) / 2)
        proj = np.zeros((4, 4))
        proj[0, 0], proj[1, 1] = t / self.aspect, t
        proj[2, 2], proj[2, 3] = (far + near) / (near - far), 2 * far * near / (near - far)
        proj[3, 2] = -1
        return proj @ view

    def project(self, points: np.ndarray, size: tuple[int, int]) -> np.ndarray:
        """World points (n, 3) -> pixel (column, row) in a frame of `size` (row 0 at the top)."""
        p = (
            np.c_[np.atleast_2d(points), np.ones(len(np.atleast_2d(points)))]
            @ self.view_projection().T
        )
        ndc = p[:, :2] / p[:, 3:4]
        w, h = size
        return np.c_[(ndc[:, 0] + 1) / 2 * w, (1 - ndc[:, 1]) / 2 * h]


LIGHT = np.array([0.45, 0.8, 0.35]) / np.linalg.norm([0.45, 0.8, 0.35])  # towards the light
SKY = (0.62, 0.75, 0.90)

_LIGHTING = f"""
uniform highp mat4 sway_preview_inverse_vp;
uniform highp vec2 sway_preview_viewport;
uniform highp vec3 sway_preview_eye;
const highp vec3 sway_preview_light = vec3({LIGHT[0]:.6f}, {LIGHT[1]:.6f}, {LIGHT[2]:.6f});

highp vec3 sway_preview_world() {{
    highp vec4 ndc = vec4(gl_FragCoord.xy / sway_preview_viewport * 2.0 - 1.0, gl_FragCoord.z * 2.0 - 1.0, 1.0);
    highp vec4 w = sway_preview_inverse_vp * ndc;
    return w.xyz / w.w;
}}

vec3 sway_preview_lit(vec3 albedo, highp vec3 n) {{
    highp vec3 p = sway_preview_world();
    if (dot(n, sway_preview_eye - p) < 0.0) n = -n;  // two-sided: blades and cloth
    float d = max(dot(n, sway_preview_light), 0.0);
    return albedo * (0.38 + 0.72 * d);
}}

highp vec3 sway_preview_facet() {{
    highp vec3 p = sway_preview_world();
    return normalize(cross(dFdx(p), dFdy(p)));
}}
"""

_FRAGMENT = """#version 300 es
precision highp float;
{declarations}
in vec2 sway_uv;
{normal_in}
out vec4 sway_preview_color;
{lighting}
void main() {{
    vec4 c = {albedo};
    {alpha_test}
    sway_preview_color = vec4(sway_preview_lit(c.rgb, {normal}), c.a);
}}
"""

_PROP_VERTEX = """#version 300 es
precision highp float;
uniform highp mat4 model;
uniform highp mat4 view_projection;
layout(location = 0) in vec3 position;
layout(location = 2) in vec4 color;
out vec4 sway_preview_rgb;
void main() {
    gl_Position = view_projection * (model * vec4(position, 1.0));
    sway_preview_rgb = color;
}
"""

_PROP_FRAGMENT = (
    "#version 300 es\nprecision highp float;\nin vec4 sway_preview_rgb;\n"
    "out vec4 sway_preview_color;\n"
    + _LIGHTING
    + "void main() { sway_preview_color = vec4(sway_preview_lit(sway_preview_rgb.rgb, "
    "sway_preview_facet()), 1.0); }\n"
)


def fragment_source(variant: dict, emitted: str = "") -> str:
    """The preview's fragment stage for a variant, with the manifest's names for the
    fragment-stage uniforms it has (`alpha_cutoff` only in discard variants) and the varyings
    the emitted vertex stage writes. A variant with fragment outputs (`coverage`, `shade`:
    issue 26) gets the emitted fragment stage's own functions and calls (`emitted`, its
    .gles300.frag), and the uniforms and varyings they read."""
    names = {u["semantic"]: u["bind"]["glsl300es"] for u in variant["uniforms"]}
    has_normal = any(v["name"] == "sway_normal" for v in variant.get("varyings", []))
    types = {"albedo": "sampler2D", "tint": "vec4", "alpha_cutoff": "float"}
    declarations = "\n".join(f"uniform {types[k]} {names[k]};" for k in types if k in names)
    albedo = f"texture({names['albedo']}, sway_uv)" if "albedo" in names else "vec4(1.0)"
    if "tint" in names:
        albedo += f" * {names['tint']}"
    alpha_test = ""
    if variant["alpha"] == "discard" and "alpha_cutoff" in names:
        alpha_test = f"if (c.a < {names['alpha_cutoff']}) discard;"
    if variant.get("fragment") and emitted:
        extra, calls = _fragment_outputs(variant, emitted)
        declarations += "\n" + extra
        alpha_test = calls + "\n    " + alpha_test
    return _FRAGMENT.format(
        declarations=declarations,
        albedo=albedo,
        normal_in="in vec3 sway_normal;" if has_normal else "",
        normal="normalize(sway_normal)" if has_normal else "sway_preview_facet()",
        alpha_test=alpha_test,
        lighting=_LIGHTING,
    )


def _fragment_outputs(variant: dict, emitted: str) -> tuple[str, str]:
    """(the declarations and functions, the calls in main) of the emitted fragment stage's
    outputs: its uniforms by the manifest, its rest-space varyings, the functions between its
    `sway-fragment-begin` / `-end` markers and its `c.a *= sway_coverage(...)` lines."""
    by_name = {u["name"]: u for u in variant["uniforms"]}
    lines = []
    for name in variant["fragment"]["reads"]:
        u = by_name[name]
        size = f"[{u['count']}]" if u["array"] else ""
        lines.append(f"uniform {u['type']} {u['bind']['glsl300es']}{size};")
    rest = [v["name"] for v in variant["varyings"] if v["name"].startswith("sway_rest_")]
    lines += [f"in vec3 {name};" for name in rest]
    calls = [
        ln.strip()
        for ln in emitted.split("void main()", 1)[1].splitlines()
        if re.match(r"\s*c\.(a|rgb) \*= sway_\w+\(", ln)
    ]
    if any("sway_color" in c for c in calls):
        lines.append("in vec4 sway_color;")
    begin, end = "// sway-fragment-begin\n", "// sway-fragment-end"
    lines.append(emitted[emitted.index(begin) + len(begin) : emitted.index(end)])
    return "\n".join(lines), "\n    ".join(calls)


def set_uniform(prog, name: str | None, value, matrix: bool = False) -> None:
    """Write a uniform by name, as much of it as the linked program keeps (see
    execute.gpu.write_uniform); one the compiler optimised away (or no name) is skipped."""
    if np.size(value) == 0:
        return  # an array of 0 slots
    write_uniform(prog, name, value, matrix)


class Renderer:
    """One framebuffer, the effect's program and the props' program."""

    def __init__(self, ctx, size: tuple[int, int]) -> None:
        import moderngl

        self.ctx, self.size = ctx, size
        self._mgl = moderngl
        self.fbo = ctx.framebuffer(
            color_attachments=[ctx.renderbuffer(size, 4)],
            depth_attachment=ctx.depth_renderbuffer(size),
        )
        self.props = ctx.program(vertex_shader=_PROP_VERTEX, fragment_shader=_PROP_FRAGMENT)
        self._buffers: list = []
        self._programs: list = [self.props]

    def effect_program(self, vertex_source: str, variant: dict, fragment: str = ""):
        return self.ctx.program(
            vertex_shader=vertex_source, fragment_shader=fragment_source(variant, fragment)
        )

    def vao(self, prog, mesh: Mesh, attributes: list[dict], order: np.ndarray | None = None):
        content = []
        for a in attributes:
            if a["name"] not in prog:
                continue
            data = np.ascontiguousarray(mesh.attribute(a["semantic"]), dtype="f4")
            buf = self.ctx.buffer(data.tobytes())
            self._buffers.append(buf)
            content.append((buf, f"{data.shape[1]}f", a["name"]))
        indices = mesh.indices if order is None else mesh.indices[order]
        ibo = self.ctx.buffer(np.ascontiguousarray(indices, dtype="u4").tobytes())
        self._buffers.append(ibo)
        return self.ctx.vertex_array(prog, content, index_buffer=ibo, index_element_size=4)

    def texture(self, image: np.ndarray):
        tex = self.ctx.texture(
            (image.shape[1], image.shape[0]), 4, np.ascontiguousarray(image).tobytes()
        )
        tex.filter = (self._mgl.LINEAR, self._mgl.LINEAR)
        self._buffers.append(tex)
        return tex

    def begin(self, camera: Camera) -> np.ndarray:
        self.fbo.use()
        self.ctx.viewport = (0, 0, *self.size)
        self.fbo.clear(*SKY, 1.0, depth=1.0)
        vp = camera.view_projection()
        inverse = np.linalg.inv(vp)
        for prog in self._programs:
            set_uniform(prog, "sway_preview_inverse_vp", inverse, matrix=True)
            set_uniform(prog, "sway_preview_viewport", self.size)
            set_uniform(prog, "sway_preview_eye", camera.eye)
        return vp

    def use_programs(self, *programs) -> None:
        self._programs = [self.props, *programs]

    def draw_props(self, items: list[tuple], vp: np.ndarray) -> None:
        """items: (vao, model matrix)."""
        self.ctx.disable(self._mgl.BLEND)
        self.ctx.enable(self._mgl.DEPTH_TEST)
        self.ctx.depth_mask = True
        set_uniform(self.props, "view_projection", vp, matrix=True)
        for vao, model in items:
            set_uniform(self.props, "model", model, matrix=True)
            vao.render(self._mgl.TRIANGLES)

    def float_texture(self, size: int):
        """A size x size RGBA32F texture sampled nearest with repeat (a field's state)."""
        tex = self.ctx.texture((size, size), 4, dtype="f4")
        tex.filter = (self._mgl.NEAREST, self._mgl.NEAREST)
        tex.repeat_x = tex.repeat_y = True
        self._buffers.append(tex)
        return tex

    def draw_effect(self, vao, pipeline: dict, prog=None, model=None, mesh=None) -> None:
        """Draw with the variant's pipeline state (blend, depth writes) from the manifest. A
        mesh of objects (`Mesh.objects`) is drawn one object at a time, the `model` uniform of
        `prog` set to each object's translation; otherwise with the identity."""
        self.ctx.enable(self._mgl.DEPTH_TEST)
        if pipeline.get("blend"):
            self.ctx.enable(self._mgl.BLEND)
            self.ctx.blend_func = self._mgl.SRC_ALPHA, self._mgl.ONE_MINUS_SRC_ALPHA
        else:
            self.ctx.disable(self._mgl.BLEND)
        self.ctx.depth_mask = bool(pipeline.get("depth_write", True))
        if mesh is None or mesh.objects is None:
            if prog is not None:
                set_uniform(prog, model, np.eye(4), matrix=True)
            vao.render(self._mgl.TRIANGLES)
        else:
            count = 3 * mesh.object_triangles
            m = np.eye(4)
            for k, origin in enumerate(mesh.objects):
                m[:3, 3] = origin
                set_uniform(prog, model, m, matrix=True)
                vao.render(self._mgl.TRIANGLES, vertices=count, first=k * count)
        self.ctx.depth_mask = True

    def read(self) -> np.ndarray:
        """The frame as (h, w, 3) uint8, row 0 at the top."""
        w, h = self.size
        data = np.frombuffer(self.fbo.read(components=3), dtype=np.uint8).reshape(h, w, 3)
        return data[::-1].copy()

    def release(self) -> None:
        for b in self._buffers:
            b.release()
        self.fbo.release()
