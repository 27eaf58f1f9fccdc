"""`swaygen verify` for the standalone HLSL: a compute entry that calls the emitted code, through
glslang (HLSL -> SPIR-V), spirv-val and wgpu (swaygen.execute.hlsl: the shared probe path)."""

from __future__ import annotations

from swaygen.back.target import VerifyRunner
from swaygen.execute import hlsl
from swaygen.execute.hlsl import Probe


def hlsl_probe(module: str, vertex_entry: str, normal: bool = False) -> Probe:
    """The standalone .hlsl: [world + sway_displacement(world, ...), <vertex_entry>(v) clip],
    and with `normal` the entry's displaced normal output (`normals finite_difference`)."""
    setup, arg = hlsl.entry_input(module, vertex_entry, "sway_probe_a")
    setup.append("float3 sway_probe_w = mul(model, float4(sway_probe_v.position.xyz, 1.0)).xyz;")
    displaced = (
        "float4(sway_probe_w + sway_displacement(sway_probe_w, sway_probe_v.position.xyz, "
        "sway_probe_v.normal.xyz, sway_probe_v.color, sway_probe_v.uv.xy"
        f"{vertex_value_args(module)}), 1.0)"
    )
    clip = f"{vertex_entry}({arg}).{hlsl.clip_field(module, vertex_entry)}"
    outputs = [displaced, clip]
    names = ["world + sway_displacement(world, ...)", f"{vertex_entry}(v) clip position"]
    if normal:
        outputs.append(f"float4({vertex_entry}({arg}).normal, 0.0)")
        names.append(f"{vertex_entry}(v) displaced normal")
    return Probe(hlsl.probe_source(module, setup, outputs), tuple(names))


def vertex_value_args(module: str) -> str:
    """The arguments the standalone sway_displacement takes only when the effect reads
    world_normal / object_origin (the model matrix) or uv1."""
    signature = module.split("float3 sway_displacement(", 1)[1].split(")", 1)[0]
    extra = ", model" if "sway_model" in signature else ""
    return extra + (", sway_probe_v.uv.zw" if "sway_uv1" in signature else "")


def _probes(target: str, cv, variant: dict, normal: bool = False) -> list[tuple[str, Probe]]:
    """The standalone vertex entry's probe."""
    shader = cv.files[target]["module"]
    entry = variant["entry_points"][target]["vertex"]
    return [(shader[0], hlsl_probe(shader[1], entry, normal=normal))]


def _values(target: str, variant: dict, values, compiled) -> dict:
    from swaygen.execute.gpu import target_named

    return target_named(target, variant, values)[1]  # a renamed reserved word, by its new name


RUNNER = VerifyRunner(
    "wgpu", hlsl.spirv_run(_probes, _values), probes=_probes, values=_values, textures=True
)
