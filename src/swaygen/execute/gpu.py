"""Run emitted shaders on the software GPU and read back displaced world positions.

Both runners are driven from a variant's manifest entry alone (uniform names, types, counts,
attribute names and locations, WGSL offsets), as an engine would be.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

SIZES = {"float": 1, "vec2": 2, "vec3": 3, "vec4": 4, "mat4": 16}


@dataclass(frozen=True)
class BoundTexture:
    """A texture parameter's value in a case: RGBA8 texels (height, width, 4), row 0 at v = 0,
    one level, bound with its sampler state (the manifest's filter and wrap)."""

    texels: np.ndarray
    filter: str
    wrap: str

    def data(self):
        """The texture as the IR evaluator samples it (swaygen.ir.sampling)."""
        from swaygen.ir.sampling import TextureData

        return TextureData(self.texels / 255.0, self.filter, self.wrap)


def texture_pattern(w: int, h: int, seed: int) -> np.ndarray:
    """A smooth deterministic RGBA8 pattern (neighbouring texels differ by at most ~0.2 in each
    channel, so a bilinear sample's error bound stays small)."""
    j, i = np.mgrid[0:h, 0:w]
    x, y = 2 * np.pi * i / w, 2 * np.pi * j / h
    chans = [0.5 + 0.45 * np.sin(x * (k + 1) + y * (2 - k % 2) + seed + k) for k in range(4)]
    return np.round(np.stack(chans, axis=-1) * 255).astype(np.uint8)


def random_model(rng: np.random.Generator) -> np.ndarray:
    """A rotation about y, a uniform scale and a translation (4x4, column-vector convention)."""
    a = rng.uniform(-np.pi, np.pi)
    s = rng.uniform(0.5, 2.0)
    m = np.eye(4)
    m[0, 0], m[0, 2], m[2, 0], m[2, 2] = np.cos(a) * s, np.sin(a) * s, -np.sin(a) * s, np.cos(a) * s
    m[1, 1] = s
    m[:3, 3] = rng.uniform(-3, 3, 3)
    return m


def random_case(variant: dict, rng: np.random.Generator, n: int = 512):
    """Random uniforms (within each parameter's range) and vertices for one variant."""
    values: dict[str, np.ndarray] = {}
    for u in variant["uniforms"]:
        name, ty = u["name"], u["type"]
        if ty == "texture2d":
            continue
        if u["semantic"] == "model":
            values[name] = random_model(rng)
        elif u["semantic"] == "view_projection":
            values[name] = np.eye(4)  # clip position = displaced world position
        elif u["semantic"] == "time":
            values[name] = np.array([rng.uniform(0, 10)])
        elif u.get("range"):
            lo, hi = u["range"]
            lo = max(lo, 0.2) if u["semantic"] == "stiffness" else lo
            values[name] = rng.uniform(lo, min(hi, lo + 5), SIZES[ty])
        elif u["array"]:
            arr = rng.uniform(-2, 2, (u["count"], 4))
            if u["semantic"] == "shot_position":
                arr[:, 3] = rng.uniform(0, 8, u["count"])  # hit times, before and after `time`
            values[name] = arr
        else:
            values[name] = rng.uniform(-1.5, 1.5, SIZES[ty])
    vertices = {
        "position": rng.uniform(-2, 2, (n, 3)),
        "normal": rng.normal(size=(n, 3)),
        "color": rng.uniform(0, 1, (n, 4)),
        "uv0": rng.uniform(0, 1, (n, 2)),
    }
    # the second UV set without another draw, so the cases of every seed stay as they were
    vertices["uv1"] = 1.0 - vertices["uv0"][:, ::-1]
    return values, vertices


def world_positions(values: dict, vertices: dict, variant: dict) -> np.ndarray:
    model = model_of(values, variant)
    p = np.c_[vertices["position"], np.ones(len(vertices["position"]))]
    return (p @ model.T)[:, :3]


def model_of(values: dict, variant: dict) -> np.ndarray:
    return next(values[u["name"]] for u in variant["uniforms"] if u["semantic"] == "model")


def world_normals(values: dict, vertices: dict, variant: dict) -> np.ndarray:
    """The mesh normals in world space, unit length: the model's inverse transpose (a zero
    normal gives a zero vector, as the emitted code does: back/maths.py's world_normal)."""
    n = vertices["normal"] @ np.linalg.inv(model_of(values, variant)[:3, :3])
    return n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-15)


def vertex_values(values: dict, vertices: dict, variant: dict) -> dict[str, np.ndarray]:
    """What the IR reads per vertex (`world`, `normal`, `uv1`, ...), float64, for a case."""
    return {
        "world": world_positions(values, vertices, variant),
        "position": vertices["position"],
        "normal": vertices["normal"],
        "color": vertices["color"],
        "uv": vertices["uv0"],
        "world_normal": world_normals(values, vertices, variant),
        "object_origin": np.tile(model_of(values, variant)[:3, 3], (len(vertices["position"]), 1)),
        "uv1": vertices.get("uv1", vertices["uv0"]),
        # column-major, as the IR's mat4
        "model": np.tile(
            model_of(values, variant).flatten(order="F"), (len(vertices["position"]), 1)
        ),
    }


def ir_offset(cv, variant: dict, values: dict, vertices: dict) -> np.ndarray:
    """The displacement of every vertex by the NumPy evaluation of a compiled variant's IR
    (float64): the reference the emitted code of every target is compared with."""
    from swaygen.ir.evaluate import evaluate

    ir_values = {
        k: v.data() if isinstance(v, BoundTexture) else v if np.ndim(v) == 2 else np.ravel(v)
        for k, v in values.items()
    }
    return evaluate(cv.displacement, ir_values, vertex_values(values, vertices, variant))


def ir_displaced(cv, variant: dict, values: dict, vertices: dict) -> np.ndarray:
    """Displaced world positions: world + ir_offset."""
    return world_positions(values, vertices, variant) + ir_offset(cv, variant, values, vertices)


def pack_vertices(vertices: dict) -> bytes:
    """One probe vertex per vertex: position, normal, color, uv (uv0 in xy, uv1 in zw), each
    padded to a vec4."""
    n = len(vertices["position"])
    packed = np.zeros((n, 4, 4), dtype="f4")
    packed[:, 0, :3] = vertices["position"]
    packed[:, 1, :3] = vertices["normal"]
    packed[:, 2, :] = vertices["color"]
    packed[:, 3, :2] = vertices["uv0"]
    packed[:, 3, 2:] = vertices.get("uv1", 0.0)
    return packed.tobytes()


# ---- GLSL ES through Mesa (moderngl), transform feedback of gl_Position ----
_GL = None


def gl_context():
    global _GL
    if _GL is None:
        import moderngl

        _GL = moderngl.create_standalone_context(backend="egl")
    return _GL


def write_uniform(prog, name: str | None, value, matrix: bool = False) -> None:
    """Write `value` (a matrix in the column-vector convention with `matrix`) to the uniform
    `name` of a linked moderngl program, as much of it as the program has: the driver trims an
    array to the last element the code reads (Mesa makes a `vec4[2]` read only at `[0]` a
    `vec4[1]`, and refuses a write of both), and drops a uniform nothing reads (or no name:
    nothing written)."""
    if name is None or name not in prog:
        return
    uniform = prog[name]
    v = np.asarray(value, dtype="f4")
    if matrix:
        v = v.T  # GL expects column-major
    kept = uniform.array_length * uniform.dimension  # floats, by the program's reflection
    flat = np.ascontiguousarray(v).reshape(-1)
    if flat.size < kept:
        raise ValueError(f"uniform {name}: {flat.size} value(s) for the program's {kept}")
    uniform.write(flat[:kept].tobytes())


def run_glsl(
    vertex_src: str,
    fragment_src: str,
    variant: dict,
    values: dict,
    vertices: dict,
    varying: str = "gl_Position",
    displacement_only: bool = False,
    textures: dict | None = None,
):
    """The first three components of `varying` (a vec3 or vec4 output) for every vertex. With
    `displacement_only`, gl_Position carries the offsets alone (far from the origin a float32
    world + offset would hide the offset's own precision)."""
    if displacement_only:
        added = "vec3 displaced = world + sway_offset;"
        assert added in vertex_src, "the vertex shader's main() changed: update the probe"
        vertex_src = vertex_src.replace(added, "vec3 displaced = sway_offset;")
    ctx = gl_context()
    # wgpu's GL backend makes its own EGL context current on this thread: take ours back.
    with ctx:
        return _run_glsl(
            ctx, vertex_src, fragment_src, variant, values, vertices, varying, textures or {}
        )


# A texture parameter's sampler state in each API (the manifest's filter and wrap).
_GL_FILTER = {"linear": 0x2601, "nearest": 0x2600}  # GL_LINEAR, GL_NEAREST
_GL_WRAP = {"repeat": 0x2901, "clamp": 0x812F, "mirror": 0x8370}


def _textures_in(variant: dict, values: dict) -> dict:
    """The BoundTextures among `values`, by uniform name, as (texels, filter, wrap)."""
    return {
        u["name"]: (t.texels, t.filter, t.wrap)
        for u in variant["uniforms"]
        if isinstance(t := values.get(u["name"]), BoundTexture)
    }


def _gl_wrap(mode: int) -> None:
    """glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S / _T, mode) on the bound texture."""
    import ctypes
    import ctypes.util

    gl = ctypes.CDLL(ctypes.util.find_library("OpenGL") or ctypes.util.find_library("GL"))
    for pname in (0x2802, 0x2803):  # GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T
        gl.glTexParameteri(0x0DE1, pname, mode)  # GL_TEXTURE_2D


def _run_glsl(ctx, vertex_src, fragment_src, variant, values, vertices, varying, textures):
    """`textures`: declared name -> (texels (height, width, 4) uint8, filter, wrap), each bound
    at the unit its position gives (1, 2, ...), one level, RGBA8; a BoundTexture in `values`
    is bound too."""
    import moderngl

    prog = ctx.program(vertex_shader=vertex_src, fragment_shader=fragment_src, varyings=[varying])
    textures = {**textures, **_textures_in(variant, values)}
    bound = []
    for unit, (name, (texels, filt, wrap)) in enumerate(textures.items(), 1):
        tex = ctx.texture(
            (texels.shape[1], texels.shape[0]), 4, np.ascontiguousarray(texels).tobytes()
        )
        tex.filter = (_GL_FILTER[filt], _GL_FILTER[filt])
        tex.repeat_x = tex.repeat_y = wrap == "repeat"  # GL_REPEAT or GL_CLAMP_TO_EDGE
        tex.use(unit)
        if wrap == "mirror":  # moderngl has no mirrored repeat: set it on the bound texture
            _gl_wrap(_GL_WRAP[wrap])
        if name in prog:
            prog[name].value = unit
        bound.append(tex)
    width = 4 if varying == "gl_Position" else 3
    for u in variant["uniforms"]:
        if u["name"] in values and u["type"] != "texture2d":
            write_uniform(prog, u["name"], values[u["name"]], matrix=u["type"] == "mat4")
    n = len(vertices["position"])
    content = []
    for a in variant["attributes"]:
        if a["name"] not in prog:
            continue
        data = np.ascontiguousarray(vertices[a["name"]], dtype="f4")
        content.append((ctx.buffer(data.tobytes()), f"{SIZES[a['type']]}f", a["name"]))
    vao = ctx.vertex_array(prog, content)
    fbo = ctx.simple_framebuffer((1, 1))  # transform feedback writes zeros with no framebuffer
    fbo.use()
    out = ctx.buffer(reserve=n * 4 * width)
    vao.transform(out, mode=moderngl.POINTS, vertices=n)
    clip = np.frombuffer(out.read(), dtype="f4").reshape(n, width)
    for obj in (out, vao, fbo, prog, *(c[0] for c in content), *bound):
        obj.release()
    return clip[:, :3].astype(np.float64)


# ---- WGSL through naga + llvmpipe (wgpu), a compute entry calling sway_displacement ----
_DEVICE = None


def wgpu_device():
    global _DEVICE
    if _DEVICE is None:
        # (before: setdefault(..., mkdtemp()) made a folder every time, and none was removed)
        from swaygen.validate.naga import ensure_runtime_dir

        ensure_runtime_dir()
        import wgpu

        _DEVICE = wgpu.gpu.request_adapter_sync().request_device_sync()
    return _DEVICE


PROBE = """
struct SwayProbeVertex { position: vec4<f32>, normal: vec4<f32>, color: vec4<f32>, uv: vec4<f32>, }
@group(3) @binding(0) var<storage, read> sway_probe_in: array<SwayProbeVertex>;
@group(3) @binding(1) var<storage, read_write> sway_probe_out: array<vec4<f32>>;
@compute @workgroup_size(64)
fn sway_probe(@builtin(global_invocation_id) id: vec3<u32>) {
    let k = id.x;
    if (k >= arrayLength(&sway_probe_out)) { return; }
    let v = sway_probe_in[k];
    let world = (object.model * vec4<f32>(v.position.xyz, 1.0)).xyz;
    let d = sway_displacement(world, v.position.xyz, v.normal.xyz, v.color, v.uv.xy);
    sway_probe_out[k] = vec4<f32>(world + d, 1.0);
}
"""
# The offset alone: far from the origin a float32 world + offset hides the offset's precision.
OFFSET_PROBE = PROBE.replace("vec4<f32>(world + d, 1.0)", "vec4<f32>(d, 1.0)")


def with_vertex_values(probe: str, module_src: str) -> str:
    """The probe's call with the arguments the module's sway_displacement takes only when the
    effect reads world_normal / object_origin (the model matrix) or uv1."""
    signature = module_src.split("fn sway_displacement(", 1)[1].split(")", 1)[0]
    extra = ", object.model" if "sway_model:" in signature else ""
    extra += ", v.uv.zw" if "sway_uv1:" in signature else ""
    call = "v.color, v.uv.xy)"
    return probe.replace(call, call[:-1] + extra + ")") if extra else probe


def pack_wgsl_uniforms(variant: dict, values: dict) -> dict[int, bytes]:
    """Bind group index -> the bytes of its uniform struct, packed from the manifest's
    `layout.wgsl` alone (groups without a struct are left out)."""
    out = {}
    for group in variant["layout"]["wgsl"]["groups"]:
        if "struct" not in group:
            continue
        buf = np.zeros(group["size"] // 4, dtype="f4")
        for f in group["fields"]:
            v = np.asarray(values[f["name"]], dtype="f4")
            u = next(x for x in variant["uniforms"] if x["name"] == f["name"])
            if u["type"] == "mat4":
                v = v.T  # column-major
            flat = np.ascontiguousarray(v).reshape(-1)
            buf[f["offset"] // 4 : f["offset"] // 4 + flat.size] = flat
        out[group["group"]] = buf.tobytes()
    return out


PROBE_GROUP = 3  # after the manifest's groups (0 frame, 1 material, 2 object)


def run_wgsl(
    module_src: str,
    variant: dict,
    values: dict,
    vertices: dict,
    probe: str = PROBE,
    textures: dict | None = None,
) -> np.ndarray:
    """Run the module's sway_displacement on every vertex, in a compute entry appended to it
    (`probe`, writing one vec4 per vertex: PROBE the displaced world position, OFFSET_PROBE the
    offset alone), with bind group layouts built from the manifest (not from the shader:
    layout="auto" would drop bindings the displacement does not read)."""
    import wgpu

    dev = wgpu_device()
    n = len(vertices["position"])
    module = dev.create_shader_module(code=module_src + with_vertex_values(probe, module_src))
    packed = pack_wgsl_uniforms(variant, values)
    compute = wgpu.ShaderStage.COMPUTE
    layouts, groups = [], []
    for group in variant["layout"]["wgsl"]["groups"]:
        assert group["group"] == len(layouts), "bind groups are numbered densely from 0"
        entries, resources = [], []
        if group["group"] in packed:
            ubuf = dev.create_buffer_with_data(
                data=packed[group["group"]], usage=wgpu.BufferUsage.UNIFORM
            )
            entries.append({"binding": group["binding"], "visibility": compute, "buffer": {}})
            resources.append(
                {"binding": group["binding"], "resource": {"buffer": ubuf, "size": ubuf.size}}
            )
        for t in group.get("textures", []):
            given = textures.get(t["name"]) if textures else None
            _wgsl_texture(
                dev, given or _textures_in(variant, values)[t["uniform"]], t, entries, resources
            )
        layout = dev.create_bind_group_layout(entries=entries)
        layouts.append(layout)
        groups.append(dev.create_bind_group(layout=layout, entries=resources))
    assert len(layouts) == PROBE_GROUP
    vin = dev.create_buffer_with_data(data=pack_vertices(vertices), usage=wgpu.BufferUsage.STORAGE)
    vout = dev.create_buffer(
        size=n * 16, usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC
    )
    storage = wgpu.BufferBindingType
    probe_layout = dev.create_bind_group_layout(
        entries=[
            {"binding": 0, "visibility": compute, "buffer": {"type": storage.read_only_storage}},
            {"binding": 1, "visibility": compute, "buffer": {"type": storage.storage}},
        ]
    )
    layouts.append(probe_layout)
    groups.append(
        dev.create_bind_group(
            layout=probe_layout,
            entries=[
                {"binding": 0, "resource": {"buffer": vin, "offset": 0, "size": vin.size}},
                {"binding": 1, "resource": {"buffer": vout, "offset": 0, "size": vout.size}},
            ],
        )
    )
    pipe = dev.create_compute_pipeline(
        layout=dev.create_pipeline_layout(bind_group_layouts=layouts),
        compute={"module": module, "entry_point": "sway_probe"},
    )
    enc = dev.create_command_encoder()
    cp = enc.begin_compute_pass()
    cp.set_pipeline(pipe)
    for index, group in enumerate(groups):
        cp.set_bind_group(index, group)
    cp.dispatch_workgroups((n + 63) // 64)
    cp.end()
    dev.queue.submit([enc.finish()])
    out = np.frombuffer(dev.queue.read_buffer(vout), dtype="f4").reshape(n, 4)
    return out[:, :3].astype(np.float64)


def _wgsl_texture(dev, texture, binding: dict, entries: list, resources: list) -> None:
    """A texture parameter (texels (height, width, 4) uint8, filter, wrap) and its sampler at
    the manifest's bindings, RGBA8 unorm, one level."""
    import wgpu

    view, sampler = wgpu_texture(dev, *texture)
    compute = wgpu.ShaderStage.COMPUTE
    entries.append({"binding": binding["binding"], "visibility": compute, "texture": {}})
    entries.append({"binding": binding["sampler_binding"], "visibility": compute, "sampler": {}})
    resources.append({"binding": binding["binding"], "resource": view})
    resources.append({"binding": binding["sampler_binding"], "resource": sampler})


def wgpu_texture(dev, texels: np.ndarray, filt: str, wrap: str):
    """(a view of an RGBA8 unorm texture of `texels`, one level; a sampler in that state)."""
    import wgpu

    h, w = texels.shape[:2]
    tex = dev.create_texture(
        size=(w, h, 1),
        format=wgpu.TextureFormat.rgba8unorm,
        usage=wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST,
    )
    dev.queue.write_texture(
        {"texture": tex},
        np.ascontiguousarray(texels).tobytes(),
        {"bytes_per_row": 4 * w},
        (w, h, 1),
    )
    mode = {"repeat": "repeat", "clamp": "clamp-to-edge", "mirror": "mirror-repeat"}[wrap]
    sampler = dev.create_sampler(
        address_mode_u=mode, address_mode_v=mode, mag_filter=filt, min_filter=filt
    )
    return tex.create_view(), sampler


def target_named(target: str, variant: dict, values: dict) -> tuple[dict, dict]:
    """The variant's manifest entry and the uniform values under the names `target`'s code
    declares (the manifest's `bind`: a reserved word is renamed there, `default` to
    `default_`), for runners that bind uniforms by name. Engine-supplied uniforms keep theirs."""
    names = {u["name"]: u["bind"].get(target) or u["name"] for u in variant["uniforms"]}
    renamed = {
        **variant,
        "uniforms": [{**u, "name": names[u["name"]]} for u in variant["uniforms"]],
    }
    return renamed, {names.get(k, k): v for k, v in values.items()}
