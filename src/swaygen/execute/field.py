"""Run a field's emitted GLSL ES 3.00 update pass on Mesa (moderngl, llvmpipe) frame after
frame, ping-ponging two RGBA32F textures as an engine does, and read every frame's state back.

Driven from the pass's files and the values an engine would pass: the rule's params and inputs
by name, and each frame's window origin and previous origin (swaygen.ir.field_eval's
window_origin and first_prev_origin say how an engine computes them).
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from swaygen.execute.gpu import gl_context, write_uniform

STATE = "sway_state"


def run_glsl_pass(
    vertex_src: str,
    fragment_src: str,
    size: int,
    frames: Iterable[dict],
    initial: np.ndarray | None = None,
    dtype: str = "f4",
) -> np.ndarray:
    """The state after each frame, (frames, size * size, 4) float32, row j major. Each frame
    is a dict of uniform values by declared name (`sway_origin` and `sway_prev_origin`
    included); `initial` (size * size, 4) is the texture's content before the first frame
    (zeros by default: the first frame resets every texel anyway). `dtype` "f2": RGBA16F
    textures (Godot's SubViewport, targets/godot/field_pass.py)."""
    ctx = gl_context()
    with ctx:
        return _run(ctx, vertex_src, fragment_src, size, list(frames), initial, dtype)


def _run(ctx, vertex_src, fragment_src, size, frames, initial, dtype="f4") -> np.ndarray:
    import moderngl

    prog = ctx.program(vertex_shader=vertex_src, fragment_shader=fragment_src)
    data = np.zeros((size * size, 4), "f4") if initial is None else np.asarray(initial, "f4")
    data = data.astype(np.float16) if dtype == "f2" else data
    textures = [ctx.texture((size, size), 4, data.tobytes(), dtype=dtype) for _ in range(2)]
    for t in textures:
        t.filter = (moderngl.NEAREST, moderngl.NEAREST)
        t.repeat_x = t.repeat_y = False
    fbos = [ctx.framebuffer(color_attachments=[t]) for t in textures]
    vao = ctx.vertex_array(prog, [])
    if STATE in prog:
        prog[STATE].value = 0
    out = np.empty((len(frames), size * size, 4), np.float32)
    try:
        for k, values in enumerate(frames):
            src, dst = k % 2, (k + 1) % 2
            for name, value in values.items():
                write_uniform(prog, name, value)
            textures[src].use(0)
            fbos[dst].use()
            ctx.viewport = (0, 0, size, size)
            vao.render(moderngl.TRIANGLES, vertices=3)
            raw = fbos[dst].read(components=4, dtype="f4")
            out[k] = np.frombuffer(raw, np.float32).reshape(size * size, 4)
    finally:
        for obj in (vao, *fbos, *textures, prog):
            obj.release()
    return out


def pack_pass_uniforms(layout: dict, values: dict) -> bytes:
    """The bytes of the WGSL pass's uniform struct, from the manifest's `layout` alone
    (members by declared name and offset)."""
    buf = np.zeros(layout["size"] // 4, "f4")
    for m in layout["members"]:
        flat = np.ascontiguousarray(np.asarray(values[m["name"]], "f4")).reshape(-1)
        buf[m["offset"] // 4 : m["offset"] // 4 + flat.size] = flat
    return buf.tobytes()


def _probe(size: int, components: int) -> str:
    """A compute entry calling the module's sway_update on texel k of a size x size field."""
    prev = "sway_probe_in[k]" + ("" if components == 4 else "." + "xyzw"[:components])
    new = f"sway_update(texel, {prev})"
    if components != 4:
        new = f"vec4<f32>({new}{', 0.0' * (4 - components)})"
    return f"""
@group(1) @binding(0) var<storage, read> sway_probe_in: array<vec4<f32>>;
@group(1) @binding(1) var<storage, read_write> sway_probe_out: array<vec4<f32>>;

@compute @workgroup_size(64)
fn sway_field_probe(@builtin(global_invocation_id) id: vec3<u32>) {{
    let k = id.x;
    if (k >= {size}u * {size}u) {{
        return;
    }}
    let texel = vec2<f32>(f32(k % {size}u), f32(k / {size}u));
    sway_probe_out[k] = {new};
}}
"""


def run_wgsl_pass(
    module_src: str, layout: dict, size: int, components: int, frames: Iterable[dict]
) -> np.ndarray:
    """The WGSL pass's `sway_update` on every texel, frame after frame, through naga and the
    wgpu device swaygen.execute.gpu opens (llvmpipe through wgpu's GL backend), as
    `run_glsl_pass` returns it. The module's uniform struct is bound from the manifest's
    `layout` alone. The update runs in a compute entry appended to the module (as
    execute.gpu.run_wgsl runs a vertex stage's displacement), the state ping-ponged in storage
    buffers: that backend cannot render to rgba32float (a downlevel restriction of GL; core
    WebGPU can), so the fragment entry's two lines (the texel index and its textureLoad) are
    what Mesa's GLSL ES 3.00 run executes and this one does not."""
    import wgpu

    from swaygen.execute.gpu import wgpu_device

    dev = wgpu_device()
    n = size * size
    module = dev.create_shader_module(code=module_src + _probe(size, components))
    comp = wgpu.ShaderStage.COMPUTE
    storage = wgpu.BufferBindingType
    uniforms_layout = dev.create_bind_group_layout(
        entries=[{"binding": layout["binding"], "visibility": comp, "buffer": {}}]
    )
    probe_layout = dev.create_bind_group_layout(
        entries=[
            {"binding": 0, "visibility": comp, "buffer": {"type": storage.read_only_storage}},
            {"binding": 1, "visibility": comp, "buffer": {"type": storage.storage}},
        ]
    )
    pipe = dev.create_compute_pipeline(
        layout=dev.create_pipeline_layout(bind_group_layouts=[uniforms_layout, probe_layout]),
        compute={"module": module, "entry_point": "sway_field_probe"},
    )
    buf = wgpu.BufferUsage
    ubuf = dev.create_buffer(size=layout["size"], usage=buf.UNIFORM | buf.COPY_DST)
    states = [
        dev.create_buffer(size=n * 16, usage=buf.STORAGE | buf.COPY_SRC | buf.COPY_DST)
        for _ in range(2)
    ]
    ugroup = dev.create_bind_group(
        layout=uniforms_layout,
        entries=[
            {
                "binding": layout["binding"],
                "resource": {"buffer": ubuf, "offset": 0, "size": ubuf.size},
            }
        ],
    )
    groups = [
        dev.create_bind_group(
            layout=probe_layout,
            entries=[
                {"binding": 0, "resource": {"buffer": states[src], "offset": 0, "size": n * 16}},
                {"binding": 1, "resource": {"buffer": states[1 - src], "offset": 0, "size": n * 16}},
            ],
        )
        for src in range(2)
    ]  # fmt: skip
    frames = list(frames)
    out = np.empty((len(frames), n, 4), np.float32)
    for k, values in enumerate(frames):
        src = k % 2
        dev.queue.write_buffer(ubuf, 0, pack_pass_uniforms(layout, values))
        enc = dev.create_command_encoder()
        cp = enc.begin_compute_pass()
        cp.set_pipeline(pipe)
        cp.set_bind_group(0, ugroup)
        cp.set_bind_group(1, groups[src])
        cp.dispatch_workgroups((n + 63) // 64)
        cp.end()
        dev.queue.submit([enc.finish()])
        out[k] = np.frombuffer(dev.queue.read_buffer(states[1 - src]), np.float32).reshape(n, 4)
    return out


def run_hlsl_pass(module_src: str, size: int, components: int, frames: Iterable[dict]):
    """The HLSL pass's `sway_update` on every texel, frame after frame, through the path that
    runs every emitted HLSL (swaygen.execute.hlsl: glslang's HLSL front end, spirv-val, naga's
    SPIR-V front end, wgpu on llvmpipe), as `run_glsl_pass` returns it. The probe entry hands
    each texel its index (the probe vertex's uv) and previous state (its colour) and returns
    `sway_update`'s result; the `$Global` values are placed where glslang's reflection says.
    As for WGSL, the state is ping-ponged in buffers, not rendered: the fragment entry's two
    lines (the texel index and its `Load`) are what it leaves out."""
    from swaygen.execute import hlsl
    from swaygen.ir.field_eval import texels

    prev = "sway_probe_v.color" + ("" if components == 4 else "." + "xyzw"[:components])
    new = f"sway_update(sway_probe_v.uv.xy, {prev})"
    if components != 4:
        new = f"float4({new}{', 0.0' * (4 - components)})"
    compiled = hlsl.compile_probe(hlsl.Probe(hlsl.probe_source(module_src, [], [new]), ("next",)))
    n = size * size
    state = np.zeros((n, 4), np.float32)
    vertices = {"position": np.zeros((n, 3)), "normal": np.zeros((n, 3)), "uv0": texels(size)}
    frames = list(frames)
    out = np.empty((len(frames), n, 4), np.float32)
    for k, values in enumerate(frames):
        got = hlsl.run_probe(compiled, values, {**vertices, "color": state})
        state = out[k] = got[:, 0, :].astype(np.float32)
    return out
