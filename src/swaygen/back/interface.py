"""What one variant needs from the engine: uniforms, vertex attributes, pipeline state, and the
WGSL uniform-buffer layout. Target-independent; the manifest is written from it."""

from __future__ import annotations

from dataclasses import dataclass

from swaygen.ir.effect import FRAGMENT_UNIFORMS, EffectIR, Uniform, Variant
from swaygen.ir.nodes import Node, walk


@dataclass(frozen=True)
class Attribute:
    name: str
    type: str  # IR type name
    location: int
    semantic: str
    vertex_value: str  # the IR vertex value it provides


# Fixed locations, so every variant and target of every effect agrees.
ATTRIBUTES = (
    Attribute("position", "vec3", 0, "position", "position"),
    Attribute("normal", "vec3", 1, "normal", "normal"),
    Attribute("color", "vec4", 2, "color", "color"),
    Attribute("uv0", "vec2", 3, "uv0", "uv"),
)


@dataclass(frozen=True)
class BoundUniform:
    uniform: Uniform
    count: int | None  # array length in this variant

    @property
    def name(self) -> str:
        return self.uniform.name

    @property
    def stage(self) -> str:
        return "fragment" if self.uniform.name in FRAGMENT_UNIFORMS else "vertex"


@dataclass
class VariantInterface:
    variant: Variant
    uniforms: list[BoundUniform]
    attributes: list[Attribute]
    pipeline: dict
    wgsl_layout: dict


def variant_interface(effect: EffectIR, variant: Variant, displacement: Node) -> VariantInterface:
    used = {n.value for n in walk(displacement) if n.op == "vertex"}
    attributes = [a for a in ATTRIBUTES if a.vertex_value in used or a.name in ("position", "uv0")]
    uniforms = [
        BoundUniform(u, variant.size(u.array_axis) if u.array_axis else None)
        for u in effect.uniforms
        if not (u.name == "alpha_cutoff" and variant.alpha == "blend")
    ]
    blend = variant.alpha == "blend"
    cutoff = next((u.default for u in effect.uniforms if u.name == "alpha_cutoff"), None)
    pipeline = {
        "blend": {"src": "src_alpha", "dst": "one_minus_src_alpha", "op": "add"} if blend else None,
        "depth_write": not blend,
        "depth_test": "less_equal",
        "cull": "none",
        "alpha_cutoff": None if blend else cutoff,
        "queue": "transparent" if blend else "alpha_test",
    }
    return VariantInterface(variant, uniforms, attributes, pipeline, wgsl_layout(uniforms))


# WGSL uniform address space: (alignment, size) per type; arrays of vec4 have a 16-byte stride.
_WGSL_LAYOUT = {
    "float": (4, 4),
    "vec2": (8, 8),
    "vec3": (16, 12),
    "vec4": (16, 16),
    "mat4": (16, 64),
}


def wgsl_layout(uniforms: list[BoundUniform]) -> dict:
    """Offsets of the one uniform struct; members sorted by alignment so padding is minimal."""
    members = [b for b in uniforms if b.uniform.type.name != "texture2d"]
    order = sorted(
        members, key=lambda b: -(16 if b.count else _WGSL_LAYOUT[b.uniform.type.name][0])
    )
    offset = 0
    fields = []
    for b in order:
        align, size = _WGSL_LAYOUT[b.uniform.type.name]
        if b.count:
            align, size = 16, 16 * b.count
        offset = (offset + align - 1) // align * align
        entry = {"name": b.name, "offset": offset, "size": size}
        if b.count:
            entry["stride"] = 16
        fields.append(entry)
        offset += size
    total = (offset + 15) // 16 * 16
    return {
        "struct": "SwayUniforms",
        "group": 0,
        "binding": 0,
        "size": total,
        "fields": fields,
        "texture": {"name": "albedo", "group": 0, "binding": 1},
        "sampler": {"name": "albedo_sampler", "group": 0, "binding": 2},
    }
