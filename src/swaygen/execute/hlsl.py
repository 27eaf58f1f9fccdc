"""Run emitted HLSL (standalone and Unity CGPROGRAM blocks) on a real executor.

Path: HLSL text + an appended compute entry `sway_probe` -> glslangValidator (HLSL front end,
SPIR-V out) -> spirv-val -> naga's SPIR-V front end in wgpu -> Mesa llvmpipe. The probe only
reads vertices, calls the emitted functions and writes what they return; all the displacement
arithmetic that runs is the emitted code's.

glslang invocation (one process per shader: with -V several HLSL files would be linked):

    glslangValidator -D --hlsl-dx9-compatible --shift-sampler-binding 16 --auto-map-bindings \
        -V -S comp -e sway_probe -q probe.hlsl -o probe.spv
    spirv-val --target-env vulkan1.0 probe.spv

* `-D -V -S comp -e sway_probe`: HLSL in, Vulkan SPIR-V out, compute stage, our entry only
  (`vert`/`frag` become ordinary functions; what the probe does not reach is dropped).
* `--hlsl-dx9-compatible`: as swaygen's own validator, so Unity's `sampler2D` declarations
  compile as in Cg/DX9; it does not change Texture2D/SamplerState code.
* `-q`: reflection (member offsets, types, array sizes and strides, block size) of `$Global`.
* Binding options (for texture parameters): `--auto-map-bindings` gives resources without a
  register (URP's `TEXTURE2D`) bindings of their own, `--shift-sampler-binding 16` moves
  `register(sN)` samplers away from the `register(tN)` textures' bindings. glslang puts the
  `$Global` block (the loose global uniforms) at descriptor set 0, binding 0 without them
  (its `-q` prints `binding -1` all the same), at binding 1 with `--auto-map-bindings`
  (after the `register(t0)` texture). The probe's buffers use `register(t0, space1)` and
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
from collections.abc import Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from swaygen import scratch
from swaygen.execute.gpu import BoundTexture, pack_vertices, wgpu_device, wgpu_texture
from swaygen.validate.tools import GLSLANG, SPIRV_VAL, find_tool

ENTRY = "sway_probe"
# Samplers (`register(sN)`) move up by SAMPLER_SHIFT: a Texture2D at tK and its SamplerState at
# sK would otherwise share binding K of set 0 (a descriptor set layout cannot).
SAMPLER_SHIFT = 16


def SAMPLER_NAMES(texture: str) -> tuple[str, ...]:  # noqa: N802 - a table, as a function
    """The sampler variables a texture's may be: the standalone HLSL's, URP's."""
    return (f"sway_sampler_{texture}", f"sampler{texture}")


# `--auto-map-bindings`: resources with no register (URP's TEXTURE2D, SAMPLER) get bindings
# of their own (without, all of them binding 0).
GLSLANG_FLAGS = (
    "-D", "--hlsl-dx9-compatible", "--shift-sampler-binding", str(SAMPLER_SHIFT),
    "--auto-map-bindings", "-V", "-S", "comp", "-e", ENTRY, "-q",
)  # fmt: skip
SPIRV_VAL_FLAGS = ("--target-env", "vulkan1.0")
GLOBAL_BLOCK = "$Global"

# GL type enums that glslang's reflection prints -> float count of one element
_REFLECTED_TYPES = {0x1406: 1, 0x8B50: 2, 0x8B51: 3, 0x8B52: 4, 0x8B5C: 16}

# ---- the probe ----

_PROBE_HEAD = """
// ---- appended by swaygen.execute.hlsl: a compute entry that calls the emitted code ----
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
SEMANTIC_SOURCE = {
    "POSITION": "position",
    "NORMAL": "normal",
    "COLOR": "color",
    "COLOR0": "color",
    "TEXCOORD": "uv",
    "TEXCOORD0": "uv",
    "TEXCOORD1": "uv1",  # in the probe vertex's uv.zw
    "TEXCOORD2": "zero",  # URP's dynamic lightmap UVs: the displacement never reads them
    "TEXCOORD4": "position",  # URP's previous position (a skinned mesh's): the same vertex
    "TANGENT": "zero",  # URP's normal-map frame: the fragment stage's, the displacement never reads it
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


def signature(source: str, entry: str) -> tuple[str, str]:
    """(return struct, input struct) of `Ret entry(In v) {`."""
    match = re.search(rf"\b(\w+)\s+{entry}\s*\(\s*(\w+)\s+\w+\s*\)\s*\{{", source)
    if not match:
        raise ValueError(f"vertex entry `<struct> {entry}(<struct> v)` not found")
    return match.group(1), match.group(2)


def struct_fields(source: str, struct_name: str) -> list[tuple[str, str, str]]:
    """(type, name, semantic) of each member of `struct struct_name { ... };`."""
    match = re.search(_STRUCT.format(name=struct_name), source)
    if not match:
        raise ValueError(f"struct {struct_name} not found")
    # Unity's shadow-caster member macro, as the validation stub (SHADOWS_DEPTH) expands it.
    body = match.group("body").replace("V2F_SHADOW_CASTER;", "float4 pos : SV_POSITION;")
    return _FIELD.findall(body)


def entry_input(source: str, entry: str, var: str) -> tuple[list[str], str]:
    """Statements that declare `var`, the entry's input struct, and fill each member from
    sway_probe_v by its semantic (as the input assembler would); and `var` itself."""
    _ret, in_struct = signature(source, entry)
    setup = [f"{in_struct} {var} = ({in_struct})0;"]
    for ty, name, semantic in struct_fields(source, in_struct):
        member = SEMANTIC_SOURCE.get(semantic.upper())
        size = re.fullmatch(r"(?:float|half|fixed)([1-4]?)", ty)
        if member is None or size is None:
            raise ValueError(f"{in_struct}.{name} : {semantic} ({ty}): the probe cannot feed it")
        value = member_value(member, int(size.group(1) or 1))
        setup.append(f"{var}.{name} = {value};")
    return setup, var


def member_value(member: str, n: int) -> str:
    """The probe vertex's value for an input of `n` floats fed from `member`."""
    if member == "zero":
        return "0.0" if n == 1 else f"float{n}(0.0{', 0.0' * (n - 1)})"
    if member == "uv1":  # uv1 rides in the uv member's zw
        return "sway_probe_v.uv.zw" if n == 2 else "float4(sway_probe_v.uv.zw, 0.0, 1.0)"
    if n == 4 and member == "position":
        return "float4(sway_probe_v.position.xyz, 1.0)"  # a mesh's float3 gets w = 1
    if n == 4 and member == "uv":
        return "float4(sway_probe_v.uv.xy, 0.0, 1.0)"
    return f"sway_probe_v.{member}.{'xyzw'[:n]}"


def clip_field(source: str, entry: str) -> str:
    ret, _ = signature(source, entry)
    for _ty, name, semantic in struct_fields(source, ret):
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
    # every bound variable by its own name (textures, samplers) -> (descriptor set, binding)
    resources: dict[str, tuple[int, int]] = None  # type: ignore[assignment]


class CompileError(AssertionError):
    """glslang or spirv-val refused the probe; the message has their output."""


def compile_probe(probe: Probe) -> Compiled:
    """Compile with glslang (flags in GLSLANG_FLAGS), validate with spirv-val, and read the
    `$Global` layout from glslang's reflection, cross-checked against the SPIR-V."""
    glslang, spirv_val = find_tool(GLSLANG), find_tool(SPIRV_VAL)
    with scratch.temporary_directory("swaygen-hlsl-") as tmp:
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
    return Compiled(code, size, members, probe.outputs, spirv.bindings, spirv.resources)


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
    resources: dict[str, tuple[int, int]]  # the same by the variable's own name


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
    bindings, resources = {}, {}
    for var, ptr in variables.items():
        if (var, _DEC_BINDING) in decorations:
            block = names.get(pointee.get(ptr, -1), "")
            where = (decorations.get((var, _DEC_SET), 0), decorations[var, _DEC_BINDING])
            bindings[block] = where
            if var in names:
                resources[names[var]] = where
    return SpirvBlocks(members, bindings, resources)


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
    for name, texture in values.items():  # texture parameters the probe reaches, and samplers
        if isinstance(texture, BoundTexture) and name in (compiled.resources or {}):
            view, sampler = wgpu_texture(dev, texture.texels, texture.filter, texture.wrap)
            sampler_name = next(s for s in SAMPLER_NAMES(name) if s in compiled.resources)
            for var, resource in ((name, view), (sampler_name, sampler)):
                group, binding = compiled.resources[var]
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


# ---- a SPIR-V target's runner ----


def spirv_run(probes, values):
    """A VerifyRunner's `run` for a target whose programs run through SPIR-V: every program of
    the variant (its `probes(target, cv, variant, normal)`) on wgpu, each given the uniform
    values its `values(target, variant, values, compiled)` names. `programs`: (labels,
    compiled), when the caller compiled them already."""

    def run(target: str, cv, mv: dict, vals: dict, vertices: dict, programs=None) -> list:
        if programs is None:
            found = probes(target, cv, mv, False)
            programs = [label for label, _ in found], compile_all([p for _, p in found])
        labels, compiled = programs
        out = []
        for label, program in zip(labels, compiled, strict=True):
            got = run_probe(program, values(target, mv, vals, program), vertices)
            out.append((label, got[:, 0, :3]))
        return out

    return run
