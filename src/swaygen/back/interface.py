"""What one variant needs from the engine: uniforms, vertex attributes and pipeline state.
Target-independent; the manifest is written from it (each target adds its names and layout)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from swaygen.ir.effect import FRAGMENT_UNIFORMS, EffectIR, Uniform, Variant
from swaygen.ir.fragment import fragment_reads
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
    Attribute("uv1", "vec2", 4, "uv1", "uv1"),
)
# Vertex values computed from an attribute (and the model matrix).
COMPUTED_FROM = {"world_normal": "normal"}


@dataclass(frozen=True)
class BoundUniform:
    uniform: Uniform
    count: int | None  # array length in this variant
    fragment_only: bool = False  # read by the effect's fragment outputs alone (ir/fragment.py)

    @property
    def name(self) -> str:
        return self.uniform.name

    @property
    def stage(self) -> str:
        """Where it is read: "fragment" (the fixed stage's tint, alpha cutoff and albedo, and
        what only `coverage` / `shade` read) or "vertex" (the GLSL fragment stage declares
        again those of them its outputs read too: `fragment_reads`)."""
        fragment = self.uniform.name in FRAGMENT_UNIFORMS or self.fragment_only
        return "fragment" if fragment else "vertex"


@dataclass
class VariantInterface:
    variant: Variant
    uniforms: list[BoundUniform]  # what the material's stages declare
    attributes: list[Attribute]
    pipeline: dict
    # Uniforms only a field's update pass reads (issue 23: the meadow's player arrays, 2 KB of
    # WGSL uniform buffer at 64 players, and its spring's params): no material stage declares
    # them; the manifest lists them with stage "field" (their semantic, default, range for the
    # drivers) and each pass's `fields.NAME.TARGET.uniforms` names them by `source`.
    field_only: list[BoundUniform] = field(default_factory=list)
    # The fragment outputs this variant computes ('coverage', 'shade'), the vertex values they
    # read (the varyings the vertex stage passes them: 'position', 'normal', 'color', 'uv', in
    # ir/fragment.FRAGMENT_VALUES' order) and the uniforms they read.
    fragment_outputs: tuple[str, ...] = ()
    varyings: tuple[str, ...] = ()
    fragment_reads: frozenset[str] = frozenset()


def variant_interface(
    effect: EffectIR,
    variant: Variant,
    displacement: Node,
    fragment: Mapping[str, Node] | None = None,
) -> VariantInterface:
    """The variant's interface; `fragment`: its specialised fragment outputs (ir/fragment.py)."""
    fragment = fragment or {}
    read_uniforms, varyings = fragment_reads(dict(fragment))
    used = {n.value for n in walk(displacement) if n.op == "vertex"} | set(varyings)
    used |= {COMPUTED_FROM[v] for v in used if v in COMPUTED_FROM}
    if effect.normals is not None:
        used.add("normal")  # the tangents of the finite differences are built from it
    attributes = [a for a in ATTRIBUTES if a.vertex_value in used or a.name in ("position", "uv0")]
    vertex_reads = {n.value for n in walk(displacement) if n.op in ("uniform", "sample")}
    vertex_reads |= {
        n.value
        for f in effect.fields
        for root in (f.update, f.init, f.focus)
        for n in walk(root)
        if n.op == "uniform"
    }
    uniforms = [
        BoundUniform(
            u,
            variant.size(u.array_axis) if u.array_axis else None,
            fragment_only=u.name in read_uniforms and u.name not in vertex_reads,
        )
        for u in effect.uniforms
        if not (u.name == "alpha_cutoff" and variant.alpha == "blend")
    ]
    only = _field_only(effect, displacement) - read_uniforms
    field_only = [b for b in uniforms if b.name in only]
    uniforms = [b for b in uniforms if b.name not in only]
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
    return VariantInterface(
        variant,
        uniforms,
        attributes,
        pipeline,
        field_only,
        fragment_outputs=tuple(fragment),
        varyings=varyings,
        fragment_reads=read_uniforms,
    )


def _field_only(effect: EffectIR, displacement: Node) -> set[str]:
    """The params and inputs a field's pass (its update, init or focus) reads and the vertex
    stage's displacement does not (nor the fragment stage: FRAGMENT_UNIFORMS). A uniform
    nothing reads stays declared, as in an effect without a field."""
    if not effect.fields:
        return set()
    read = {n.value for n in walk(displacement) if n.op in ("uniform", "sample")}
    passes = {
        n.value
        for f in effect.fields
        for root in (f.update, f.init, f.focus)
        for n in walk(root)
        if n.op == "uniform"
    }
    return {
        u.name
        for u in effect.uniforms
        if u.name in passes and u.name not in read and u.kind != "builtin"
        and u.name not in FRAGMENT_UNIFORMS
    }  # fmt: skip


def uniform_vectors(iface: VariantInterface, stage: str | None = None) -> int:
    """vec4 slots the variant's uniforms take (of one stage, or all): one per non-array
    uniform, four per matrix, one per array element. Counted the conservative way GLSL ES
    counts gl_MaxVertexUniformVectors."""
    used = 0
    for b in iface.uniforms:
        if b.uniform.type.name == "texture2d" or (stage and b.stage != stage):
            continue
        used += b.count if b.count else (4 if b.uniform.type.name == "mat4" else 1)
    return used


def vertex_uniform_vectors(iface: VariantInterface) -> int:
    return uniform_vectors(iface, "vertex")


def fragment_uniform_vectors(iface: VariantInterface) -> int:
    """vec4 slots of what the fragment stage reads: its fixed uniforms and every uniform its
    outputs read (those the vertex stage reads too included: a GLSL fragment shader declares
    them again)."""
    used = 0
    for b in iface.uniforms:
        texture = b.uniform.type.name == "texture2d"
        if texture or not (b.stage == "fragment" or b.name in iface.fragment_reads):
            continue
        used += b.count if b.count else (4 if b.uniform.type.name == "mat4" else 1)
    return used
