"""Run emitted HLSL (standalone and Unity CGPROGRAM blocks) on a real executor.

Path: HLSL text + an appended compute entry `sway_probe` -> glslangValidator (HLSL front end,
SPIR-V out) -> spirv-val -> naga's SPIR-V front end in wgpu -> Mesa llvmpipe. The probe only
reads vertices, calls the emitted functions and writes what they return; all the displacement
arithmetic that runs is the emitted code's.

glslang invocation (one process per shader: with -V several HLSL files would be linked):

    glslangValidator -D --hlsl-dx9-compatible -V -S comp -e sway_probe -q probe.hlsl -o probe.spv
    spirv-val --target-env vulkan1.0 probe.spv

* `-D -V -S comp -e sway_probe`: HLSL in, Vulkan SPIR-V out, compute stage, our entry only
  (`vert`/`frag` become ordinary functions; what the probe does not reach is dropped).
* `--hlsl-dx9-compatible`: as swaygen's own validator, so Unity's `sampler2D` declarations
  compile as in Cg/DX9; it does not change Texture2D/SamplerState code.
* `-q`: reflection (member offsets, types, array sizes and strides, block size) of `$Global`.
* No binding options: glslang puts the `$Global` block (the loose global uniforms) at
  descriptor set 0, binding 0 when nothing names a register for it (its `-q` prints
  `binding -1` all the same); with `--auto-map-bindings` it moves to binding 1, after the
  (unused) `register(t0)` texture. The probe's buffers use `register(t0, space1)` and
  `register(u1, space1)`: set 1, bindings 0 and 1. run_probe binds every block where the
  SPIR-V's DescriptorSet/Binding decorations say, so none of this is assumed.
  `--hlsl-offsets` changes nothing (not even `$Global`'s offsets).

Uniform offsets come from glslang, never from a packing rule written here: the reflection
(`-q`) gives names, types, array sizes and strides, and the SPIR-V's own `Offset` decorations
(what naga executes) must agree with it. They agree for `$Global`, which uses std140-like
offsets, but not for an explicit `cbuffer`: there the SPIR-V gets D3D-like offsets (a float3
after a float at 4) while `-q` still reports std140 ones (16), so the cross-check is kept.
For the types swaygen emits (float, float4, float4[N], float4x4) std140 and D3D packing agree.

Matrix layout (measured on this path, see test_matrix_byte_layout): HLSL's default is
`column_major`; glslang turns an HLSL float4x4 into a SPIR-V matrix whose columns are the HLSL
rows and decorates it `RowMajor` with `MatrixStride 16`; naga honours that. So: write a NumPy
matrix `m` column by column (`m.T.ravel()`, column j of `m` at byte offset 16*j) and
`mul(m, v)` equals `m @ v`. That is the GLSL/WGSL harness's upload, D3D's default constant
layout and what Unity uploads. (A `row_major float4x4` flips it: the same bytes then give
`m.T @ v`.)
"""

from __future__ import annotations

import re
import struct
import tempfile
from collections.abc import Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from swaygen.targets.unity import shaderlab as unity
from swaygen.validate.tools import GLSLANG, SPIRV_VAL, find_tool
from swaygen.verify.gpu import pack_vertices, wgpu_device

ENTRY = "sway_probe"
GLSLANG_FLAGS = ("-D", "--hlsl-dx9-compatible", "-V", "-S", "comp", "-e", ENTRY, "-q")
SPIRV_VAL_FLAGS = ("--target-env", "vulkan1.0")
GLOBAL_BLOCK = "$Global"

# GL type enums that glslang's reflection prints -> float count of one element
_REFLECTED_TYPES = {0x1406: 1, 0x8B50: 2, 0x8B51: 3, 0x8B52: 4, 0x8B5C: 16}

# ---- the probe ----

_PROBE_HEAD = """
// ---- appended by swaygen.verify.hlsl: a compute entry that calls the emitted code ----
struct SwayProbeVertex { float4 position; float4 normal; float4 color; float4 uv; };
StructuredBuffer<SwayProbeVertex> sway_probe_in : register(t0, space1);
RWStructuredBuffer<float4> sway_probe_out : register(u1, space1);
[numthreads(64, 1, 1)]
void sway_probe(uint3 sway_probe_id : SV_DispatchThreadID) {
    uint sway_probe_n, sway_probe_stride;
    sway_probe_out.GetDimensions(sway_probe_n, sway_probe_stride);
    uint sway_probe_k = sway_probe_id.x;
    if (sway_probe_k >= sway_probe_n / {outputs}u) return;
    SwayProbeVertex sway_probe_v = sway_probe_in[sway_probe_k];
"""

# vertex-input semantics -> the probe vertex member that feeds them
_SEMANTIC_SOURCE = {
    "POSITION": "position",
    "NORMAL": "normal",
    "COLOR": "color",
    "COLOR0": "color",
    "TEXCOORD": "uv",
    "TEXCOORD0": "uv",
    "TEXCOORD1": "uv1",  # in the probe vertex's uv.zw
}
_STRUCT = r"struct\s+{name}\s*\{{(?P<body>[^}}]*)\}}\s*;"
_FIELD = re.compile(r"(\w+)\s+(\w+)\s*:\s*(\w+)\s*;")


@dataclass(frozen=True)
class Probe:
    """HLSL source with the probe appended; `outputs` names what each float4 slot holds."""

    source: str
    outputs: tuple[str, ...]


def probe_source(source: str, setup: Sequence[str], outputs: Sequence[str]) -> str:
    """`source` plus the compute entry: run the `setup` statements, then write the float4
    expressions `outputs` for vertex k to sway_probe_out[k * len(outputs) + i]. Both may use
    `sway_probe_v`, the vertex (a SwayProbeVertex)."""
    k = len(outputs)
    lines = [f"    {s}" for s in setup]
    lines += [
        f"    sway_probe_out[sway_probe_k * {k}u + {i}u] = {e};" for i, e in enumerate(outputs)
    ]
    return source + "\n" + _PROBE_HEAD.replace("{outputs}", str(k)) + "\n".join(lines) + "\n}\n"


def hlsl_probe(module: str, vertex_entry: str, normal: bool = False) -> Probe:
    """The standalone .hlsl: [world + sway_displacement(world, ...), <vertex_entry>(v) clip],
    and with `normal` the entry's displaced normal output (`normals finite_difference`)."""
    setup, arg = _entry_input(module, vertex_entry, "sway_probe_a")
    setup.append("float3 sway_probe_w = mul(model, float4(sway_probe_v.position.xyz, 1.0)).xyz;")
    displaced = (
        "float4(sway_probe_w + sway_displacement(sway_probe_w, sway_probe_v.position.xyz, "
        "sway_probe_v.normal.xyz, sway_probe_v.color, sway_probe_v.uv.xy"
        f"{_vertex_value_args(module)}), 1.0)"
    )
    clip = f"{vertex_entry}({arg}).{_clip_field(module, vertex_entry)}"
    outputs = [displaced, clip]
    names = ["world + sway_displacement(world, ...)", f"{vertex_entry}(v) clip position"]
    if normal:
        outputs.append(f"float4({vertex_entry}({arg}).normal, 0.0)")
        names.append(f"{vertex_entry}(v) displaced normal")
    return Probe(probe_source(module, setup, outputs), tuple(names))


def unity_blocks(shader: str, keywords: Sequence[str] = ()) -> list[tuple[str, str]]:
    """(vertex entry, plain HLSL) for each program block, built as swaygen's validator builds
    it for one keyword combination (`keywords`: a variant's, from the manifest): Unity's
    built-in declarations from unity_stub.cginc in front, and in place of its includes; a
    Surface Shader gets the validator's entry points around `surf` and the vertex modifier."""
    found = unity.extract_blocks(shader)
    if found.problems:
        raise ValueError(f"cannot extract program blocks: {found.problems}")
    stubs = {
        unity.STUB_TAG: unity.STUB_PATH.read_text(),
        unity.URP_STUB_TAG: unity.URP_STUB_PATH.read_text(),
    }
    out = []
    for block in found.programs:
        combos = unity.keyword_combinations(block, found.includes)
        # the combination of this variant: its own keywords, plus Unity's fixed ones
        fixed = [k for k in combos[0] if not unity.is_own_keyword(k)]
        defines = [*fixed, *keywords]
        out.append(
            (
                unity.entries_of(block, found.includes)["vertex"],
                unity.build_source(block, found.includes, stubs, defines),
            )
        )
    return out


def unity_probe(block_source: str, vertex_entry: str, normal: bool = False) -> Probe:
    """One program block: [the displaced world position, <vertex_entry>(v) clip position],
    and with `normal` the world-space normal the block lights with. A Surface Shader's
    displaced position (and normal) is its vertex modifier's output in world space; other
    blocks' is sway_world_position(v) (and sway_world_normal(v))."""
    if "void sway_vert(inout appdata_full" in block_source:
        setup = ["appdata_full sway_probe_a = (appdata_full)0;"]
        for ty, name, semantic in _fields(block_source, "appdata_full"):
            member = _SEMANTIC_SOURCE.get(semantic.upper())
            if member is None:
                continue
            n = int(re.fullmatch(r"(?:float|half|fixed)([1-4]?)", ty).group(1) or 1)
            value = _member_value(member, n)
            setup.append(f"sway_probe_a.{name} = {value};")
        setup += ["appdata_full sway_probe_b = sway_probe_a;", "sway_vert(sway_probe_b);"]
        world = "float4(mul(unity_ObjectToWorld, float4(sway_probe_b.vertex.xyz, 1.0)).xyz, 1.0)"
        clip = f"{vertex_entry}(sway_probe_a)"
        outputs = [world, clip]
        names = ["sway_vert(v) in world space", f"{vertex_entry}(v) clip position"]
        if normal:  # as UnityObjectToWorldNormal takes it to world space
            outputs.append(
                "float4(normalize(mul(sway_probe_b.normal, (float3x3)unity_WorldToObject)), 0.0)"
            )
            names.append("sway_vert(v) normal in world space")
        return Probe(probe_source(block_source, setup, outputs), tuple(names))
    setup, arg = _entry_input(block_source, vertex_entry, "sway_probe_a")
    clip = f"{vertex_entry}({arg}).{_clip_field(block_source, vertex_entry)}"
    outputs = [f"float4(sway_world_position({arg}), 1.0)", clip]
    names = ["sway_world_position(v)", f"{vertex_entry}(v) clip position"]
    if normal:
        outputs.append(f"float4(sway_world_normal({arg}), 0.0)")
        names.append("sway_world_normal(v)")
    return Probe(probe_source(block_source, setup, outputs), tuple(names))


def _signature(source: str, entry: str) -> tuple[str, str]:
    """(return struct, input struct) of `Ret entry(In v) {`."""
    match = re.search(rf"\b(\w+)\s+{entry}\s*\(\s*(\w+)\s+\w+\s*\)\s*\{{", source)
    if not match:
        raise ValueError(f"vertex entry `<struct> {entry}(<struct> v)` not found")
    return match.group(1), match.group(2)


def _fields(source: str, struct_name: str) -> list[tuple[str, str, str]]:
    """(type, name, semantic) of each member of `struct struct_name { ... };`."""
    match = re.search(_STRUCT.format(name=struct_name), source)
    if not match:
        raise ValueError(f"struct {struct_name} not found")
    # Unity's shadow-caster member macro, as the validation stub (SHADOWS_DEPTH) expands it.
    body = match.group("body").replace("V2F_SHADOW_CASTER;", "float4 pos : SV_POSITION;")
    return _FIELD.findall(body)


def _entry_input(source: str, entry: str, var: str) -> tuple[list[str], str]:
    """Statements that declare `var`, the entry's input struct, and fill each member from
    sway_probe_v by its semantic (as the input assembler would); and `var` itself."""
    _ret, in_struct = _signature(source, entry)
    setup = [f"{in_struct} {var} = ({in_struct})0;"]
    for ty, name, semantic in _fields(source, in_struct):
        member = _SEMANTIC_SOURCE.get(semantic.upper())
        size = re.fullmatch(r"(?:float|half|fixed)([1-4]?)", ty)
        if member is None or size is None:
            raise ValueError(f"{in_struct}.{name} : {semantic} ({ty}): the probe cannot feed it")
        value = _member_value(member, int(size.group(1) or 1))
        setup.append(f"{var}.{name} = {value};")
    return setup, var


def _member_value(member: str, n: int) -> str:
    """The probe vertex's value for an input of `n` floats fed from `member`."""
    if member == "uv1":  # uv1 rides in the uv member's zw
        return "sway_probe_v.uv.zw" if n == 2 else "float4(sway_probe_v.uv.zw, 0.0, 1.0)"
    if n == 4 and member == "position":
        return "float4(sway_probe_v.position.xyz, 1.0)"  # a mesh's float3 gets w = 1
    if n == 4 and member == "uv":
        return "float4(sway_probe_v.uv.xy, 0.0, 1.0)"
    return f"sway_probe_v.{member}.{'xyzw'[:n]}"


def _vertex_value_args(module: str) -> str:
    """The arguments the standalone sway_displacement takes only when the effect reads
    world_normal / object_origin (the model matrix) or uv1."""
    signature = module.split("float3 sway_displacement(", 1)[1].split(")", 1)[0]
    extra = ", model" if "sway_model" in signature else ""
    return extra + (", sway_probe_v.uv.zw" if "sway_uv1" in signature else "")


def _clip_field(source: str, entry: str) -> str:
    ret, _ = _signature(source, entry)
    for _ty, name, semantic in _fields(source, ret):
        if semantic.upper() == "SV_POSITION":
            return name
    raise ValueError(f"{ret} has no SV_Position member")


# ---- compiling: glslang + spirv-val, with the `$Global` layout ----


@dataclass(frozen=True)
class Member:
    """One `$Global` member that the probe reaches, as glslang laid it out."""

    name: str
    offset: int  # bytes, from -q and equal to the SPIR-V Offset decoration
    floats: int  # floats in one element: 1, 2, 3, 4 or 16 (float4x4)
    count: int  # array elements (1 for a non-array)
    stride: int  # bytes between array elements (0 for a non-array)
    hlsl_column_major: bool | None  # float4x4 only: SPIR-V RowMajor (= HLSL column_major)


@dataclass(frozen=True)
class Compiled:
    spirv: bytes
    global_size: int  # bytes of the `$Global` block (0: no block)
    members: dict[str, Member]
    outputs: tuple[str, ...]
    bindings: dict[str, tuple[int, int]]  # block name -> (descriptor set, binding)


class CompileError(AssertionError):
    """glslang or spirv-val refused the probe; the message has their output."""


def compile_probe(probe: Probe) -> Compiled:
    """Compile with glslang (flags in GLSLANG_FLAGS), validate with spirv-val, and read the
    `$Global` layout from glslang's reflection, cross-checked against the SPIR-V."""
    glslang, spirv_val = find_tool(GLSLANG), find_tool(SPIRV_VAL)
    with tempfile.TemporaryDirectory(prefix="sway-hlsl-") as tmp:
        src, spv = Path(tmp, "probe.hlsl"), Path(tmp, "probe.spv")
        src.write_text(probe.source)
        proc = glslang.run([*GLSLANG_FLAGS, str(src), "-o", str(spv)])
        if proc.returncode != 0 or not spv.is_file() or "ERROR" in proc.stdout:
            raise CompileError(f"glslang failed:\n{proc.stdout}\n{proc.stderr}\n{_numbered(src)}")
        val = spirv_val.run([*SPIRV_VAL_FLAGS, str(spv)])
        if val.returncode != 0:
            raise CompileError(f"spirv-val failed:\n{val.stdout}\n{val.stderr}")
        code = spv.read_bytes()
    size, members = _reflected_globals(proc.stdout)
    spirv = read_spirv(code)
    decorated = spirv.members.get(GLOBAL_BLOCK, {})
    for m in members.values():
        offset, major = decorated.get(m.name, (-1, None))
        if offset != m.offset:
            raise CompileError(f"{m.name}: -q says offset {m.offset}, the SPIR-V says {offset}")
        members[m.name] = Member(m.name, m.offset, m.floats, m.count, m.stride, major)
    return Compiled(code, size, members, probe.outputs, spirv.bindings)


def compile_all(probes: Sequence[Probe]) -> list[Compiled]:
    """compile_probe over many probes in parallel (one glslang process each)."""
    with ThreadPoolExecutor(max_workers=4) as pool:
        return list(pool.map(compile_probe, probes))


def _numbered(path: Path) -> str:
    lines = path.read_text().splitlines()
    return "\n".join(f"{i + 1:4d} {line}" for i, line in enumerate(lines))


_REFLECT_LINE = re.compile(
    r"^(?P<name>[^:]+): offset (?P<offset>-?\d+), type (?P<type>[0-9a-f]+), size (?P<size>\d+), index (?P<index>-?\d+)(?P<rest>.*)$"
)


def _reflected_globals(stdout: str) -> tuple[int, dict[str, Member]]:
    sections: dict[str, list[str]] = {}
    current = None
    for line in stdout.splitlines():
        if line.endswith("reflection:"):
            current = sections.setdefault(line[:-1].strip(), [])
        elif current is not None and line.strip():
            current.append(line.strip())
    blocks = {}
    for line in sections.get("Uniform block reflection", []):
        match = _REFLECT_LINE.match(line)
        if match:
            blocks[match["name"]] = (int(match["index"]), int(match["size"]))
    if GLOBAL_BLOCK not in blocks:
        return 0, {}
    index, size = blocks[GLOBAL_BLOCK]
    members: dict[str, Member] = {}
    for line in sections.get("Uniform reflection", []):
        match = _REFLECT_LINE.match(line)
        if not match or int(match["index"]) != index:
            continue
        type_code = int(match["type"], 16)
        if type_code not in _REFLECTED_TYPES:
            raise CompileError(f"$Global member of unsupported type 0x{type_code:x}: {line}")
        stride = re.search(r"arrayStride (\d+)", match["rest"])
        members[match["name"]] = Member(
            match["name"],
            int(match["offset"]),
            _REFLECTED_TYPES[type_code],
            int(match["size"]),
            int(stride.group(1)) if stride else 0,
            None,
        )
    return size, members


# SPIR-V opcodes and decorations read by read_spirv
_OP_NAME, _OP_MEMBER_NAME, _OP_TYPE_POINTER, _OP_VARIABLE = 5, 6, 32, 59
_OP_DECORATE, _OP_MEMBER_DECORATE = 71, 72
_DEC_ROW_MAJOR, _DEC_COL_MAJOR, _DEC_BINDING, _DEC_SET, _DEC_OFFSET = 4, 5, 33, 34, 35


@dataclass(frozen=True)
class SpirvBlocks:
    """What the SPIR-V binary itself says about its blocks, by block (struct type) name."""

    members: dict[str, dict[str, tuple[int, bool | None]]]  # member -> (Offset, RowMajor?)
    bindings: dict[str, tuple[int, int]]  # (DescriptorSet, Binding) of the block's variable


def read_spirv(code: bytes) -> SpirvBlocks:
    """Read OpName / OpMemberName / OpMemberDecorate / OpDecorate / OpVariable from a SPIR-V
    binary. RowMajor? is None for members that are not matrices."""
    words = struct.unpack(f"<{len(code) // 4}I", code)
    if words[0] != 0x07230203:
        raise ValueError("not little-endian SPIR-V")
    names: dict[int, str] = {}
    member_names: dict[tuple[int, int], str] = {}
    offsets: dict[tuple[int, int], int] = {}
    major: dict[tuple[int, int], bool] = {}
    decorations: dict[tuple[int, int], int] = {}
    pointee: dict[int, int] = {}  # pointer type -> pointed-to type
    variables: dict[int, int] = {}  # variable -> its pointer type
    i = 5
    while i < len(words):
        count, op = words[i] >> 16, words[i] & 0xFFFF
        args = words[i + 1 : i + count]
        if op == _OP_NAME:
            names[args[0]] = _spirv_string(args[1:])
        elif op == _OP_MEMBER_NAME:
            member_names[args[0], args[1]] = _spirv_string(args[2:])
        elif op == _OP_MEMBER_DECORATE and args[2] == _DEC_OFFSET:
            offsets[args[0], args[1]] = args[3]
        elif op == _OP_MEMBER_DECORATE and args[2] in (_DEC_ROW_MAJOR, _DEC_COL_MAJOR):
            major[args[0], args[1]] = args[2] == _DEC_ROW_MAJOR
        elif op == _OP_DECORATE and args[1] in (_DEC_SET, _DEC_BINDING):
            decorations[args[0], args[1]] = args[2]
        elif op == _OP_TYPE_POINTER:
            pointee[args[0]] = args[2]
        elif op == _OP_VARIABLE:
            variables[args[1]] = args[0]
        i += max(count, 1)
    members: dict[str, dict[str, tuple[int, bool | None]]] = {}
    for (type_id, index), member in member_names.items():
        block = members.setdefault(names.get(type_id, ""), {})
        block[member] = (offsets.get((type_id, index), -1), major.get((type_id, index)))
    bindings = {}
    for var, ptr in variables.items():
        if (var, _DEC_BINDING) in decorations:
            block = names.get(pointee.get(ptr, -1), "")
            bindings[block] = (decorations.get((var, _DEC_SET), 0), decorations[var, _DEC_BINDING])
    return SpirvBlocks(members, bindings)


def _spirv_string(words: Sequence[int]) -> str:
    raw = struct.pack(f"<{len(words)}I", *words)
    return raw.split(b"\0", 1)[0].decode()


# ---- running on wgpu (naga's SPIR-V front end, Mesa llvmpipe) ----


def pack_globals(compiled: Compiled, values: Mapping[str, np.ndarray]) -> bytes:
    """The `$Global` bytes: every member the probe reaches must have a value (by name).
    float4x4 values are NumPy matrices in the column-vector convention, written column-major
    (see the module docstring); arrays are (count, floats) arrays, of which the leading
    `m.count` are written: glslang's reflection sizes an array up to the last element the code
    reads (a `float4[2]` read only at `[0]` has size 1), and the rest is never read."""
    buf = np.zeros(max(16, -(-compiled.global_size // 16) * 16) // 4, dtype="f4")
    for m in compiled.members.values():
        if m.name not in values:
            raise KeyError(f"no value for $Global member {m.name!r}")
        v = np.asarray(values[m.name], dtype=np.float64)
        if m.floats == 16:
            v = np.ascontiguousarray(v.reshape(4, 4).T)  # column j of the matrix at 16*j
        elems = v.reshape(-1, m.floats)
        if len(elems) < m.count:
            raise ValueError(f"$Global member {m.name!r}: {len(elems)} of {m.count} element(s)")
        elems = elems[: m.count]
        for k, elem in enumerate(elems):
            start = (m.offset + k * m.stride) // 4
            buf[start : start + m.floats] = elem
    return buf.tobytes()


def run_probe(
    compiled: Compiled, values: Mapping[str, np.ndarray], vertices: Mapping[str, np.ndarray]
) -> np.ndarray:
    """Dispatch the probe over all vertices; returns (vertices, len(outputs), 4) float64."""
    import wgpu

    dev = wgpu_device()
    n, k = len(vertices["position"]), len(compiled.outputs)
    module = dev.create_shader_module(code=compiled.spirv)
    pipe = dev.create_compute_pipeline(
        layout="auto", compute={"module": module, "entry_point": ENTRY}
    )
    vin = dev.create_buffer_with_data(data=pack_vertices(vertices), usage=wgpu.BufferUsage.STORAGE)
    vout = dev.create_buffer(
        size=n * k * 16, usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC
    )
    buffers = {"sway_probe_in": vin, "sway_probe_out": vout}
    if compiled.members:
        buffers[GLOBAL_BLOCK] = dev.create_buffer_with_data(
            data=pack_globals(compiled, values), usage=wgpu.BufferUsage.UNIFORM
        )
    groups: dict[int, list[dict]] = {}
    for name, buf in buffers.items():  # where the SPIR-V says each block is bound
        group, binding = compiled.bindings[name]
        resource = {"buffer": buf, "offset": 0, "size": buf.size}
        groups.setdefault(group, []).append({"binding": binding, "resource": resource})
    enc = dev.create_command_encoder()
    cp = enc.begin_compute_pass()
    cp.set_pipeline(pipe)
    for group, entries in groups.items():
        layout = pipe.get_bind_group_layout(group)
        cp.set_bind_group(group, dev.create_bind_group(layout=layout, entries=entries))
    cp.dispatch_workgroups((n + 63) // 64)
    cp.end()
    dev.queue.submit([enc.finish()])
    out = np.frombuffer(dev.queue.read_buffer(vout), dtype="f4").reshape(n, k, 4)
    return out.astype(np.float64)


# ---- every program of a target ----

# URP's material values sit in CBUFFER_START(UnityPerMaterial); pack_globals reads the $Global
# block only, so the probes run them as globals (the layout is the validator's business, the
# math is the probe's).
_MATERIAL_CBUFFER = re.compile(r"^\s*(CBUFFER_START\(UnityPerMaterial\)|CBUFFER_END)\s*$", re.M)


def target_probes(target: str, cv, variant: dict, normal: bool = False) -> list[tuple[str, Probe]]:
    """(label, probe) of every program `target` (hlsl, unity or urp) has for one compiled
    variant (`variant`: its manifest entry): the standalone vertex entry, or each program
    block in the variant's keyword combination."""
    shader = cv.files[target]["module"]
    if target == "hlsl":
        entry = variant["entry_points"]["hlsl"]["vertex"]
        return [(shader[0], hlsl_probe(shader[1], entry, normal=normal))]
    out = []
    for k, (entry, source) in enumerate(unity_blocks(shader[1], variant["keywords"][target])):
        if target == "urp":
            source = _MATERIAL_CBUFFER.sub("", source)
        out.append((f"{shader[0]} block {k} ({entry})", unity_probe(source, entry, normal=normal)))
    return out


def target_programs(target: str, cv, variant: dict, normal: bool = False):
    """(labels, compiled programs) of target_probes, compiled in parallel."""
    probes = target_probes(target, cv, variant, normal)
    return [label for label, _ in probes], compile_all([p for _, p in probes])


def _zeros(member: Member) -> np.ndarray:
    return np.zeros((member.count, member.floats)) if member.stride else np.zeros(member.floats)


def target_values(
    target: str, variant: dict, values: Mapping[str, np.ndarray], compiled: Compiled
) -> dict[str, np.ndarray]:
    """The uniform values a program of `target` reads, by its own names. URP's own globals
    (fog, lights, shadow bias) feed only the entry's clip position and varyings, not the
    displacement or its normal: zeros."""
    if target == "hlsl":
        from swaygen.verify.gpu import target_named

        return target_named(target, variant, values)[1]
    out = unity_values(variant, values, target)
    if target == "urp":
        out = {**{m.name: _zeros(m) for m in compiled.members.values()}, **out}
    return out


# ---- Unity's built-in uniforms ----

# Unity's built-in for each swaygen uniform semantic, with Unity's documented meaning.
# The values are set from that meaning, not from the manifest, so a wrong mapping in the
# emitted code (say `_Time.x` for seconds) shows up as a wrong result.
UNITY_BUILTINS = {"model": "unity_ObjectToWorld", "view_projection": "UNITY_MATRIX_VP"}


def unity_values(
    variant: dict, values: Mapping[str, np.ndarray], target: str = "unity"
) -> dict[str, np.ndarray]:
    """Uniform values under the names a Unity program reads: the manifest's `bind` name for
    material properties and globals; unity_ObjectToWorld, UNITY_MATRIX_VP and
    `_Time = (t/20, t, 2t, 3t)` for the model matrix, view-projection and time."""
    out: dict[str, np.ndarray] = {}
    for u in variant["uniforms"]:
        name, semantic = u["name"], u["semantic"]
        if name not in values:
            continue
        bound = u["bind"][target]
        if bound is not None:
            out[bound] = values[name]
        elif semantic == "time":
            t = float(np.ravel(values[name])[0])
            out["_Time"] = np.array([t / 20, t, 2 * t, 3 * t])
        elif semantic in UNITY_BUILTINS:
            out[UNITY_BUILTINS[semantic]] = values[name]
            if semantic == "model":
                out["unity_WorldToObject"] = np.linalg.inv(values[name])
        else:
            raise AssertionError(f"{name}: engine-supplied, but not by a known Unity name")
    return out
