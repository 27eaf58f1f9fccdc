"""The manifest of a compiled effect: what an engine needs to drive every variant (the
uniforms with their semantics, defaults and ranges, the attributes, varyings and pipeline state,
each target's files, entry points and layout, the fields and the fragment outputs).
docs/manifest.md describes it; src/swaygen/schema/manifest.schema.json is its schema."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from swaygen.ir.channels import meaning_entry
from swaygen.ir.effect import EffectIR
from swaygen.ir.uniforms import TIME_PERIOD
from swaygen.targets import REGISTRY
from swaygen.targets.field_pass import fields_manifest, variant_fields
from swaygen.version import __version__

if TYPE_CHECKING:
    from swaygen.back.interface import VariantInterface
    from swaygen.compiler import CompiledEffect, CompiledVariant

GENERATOR = f"swaygen {__version__}"


def build_manifest(ce: CompiledEffect) -> dict:
    eff = ce.effect
    return {
        "effect": eff.name,
        "source": Path(eff.path).as_posix(),
        "generator": GENERATOR,
        "matrix_convention": "column-major; clip = view_projection * vec4(displaced_world, 1)",
        # Per target: clip-space depth range and the direction of +y in framebuffer space, so
        # one view_projection can be built for each API (GL: z in [-1, 1]; D3D/WebGPU: [0, 1]).
        "clip_space": {t: REGISTRY[t].clip_space for t in _built_targets(ce)},
        "channels": [
            {
                "name": c.name,
                "source": f"{_ATTRIBUTE_OF[c.attribute]}.{c.components}",
                "attribute": _ATTRIBUTE_OF[c.attribute],
                "components": c.components,
                "written": c.source,
                "layout": c.layout,
                **meaning_entry(c.name),  # a standard channel: what to paint (ir.channels)
            }
            for c in eff.channels
        ],
        "texture": {
            "uniform": "albedo",
            "color_space": "srgb",  # decode to linear when sampling (an sRGB texture format)
            "sampler": {
                "min_filter": "linear",
                "mag_filter": "linear",
                "mipmap_filter": "linear",
                "address_u": "repeat",
                "address_v": "repeat",
            },
        },
        **_textures(ce),
        **fields_manifest(eff),
        **({"wind_filter": eff.wind_filter.manifest()} if eff.wind_filter else {}),
        "axes": {"alpha": eff.alpha_modes, **_quality(eff, eff.quality), **eff.axes},
        # Whether the vertex stage recomputes the displaced normal (standalone targets hand it
        # on as the `sway_normal` varying, in world space; engine targets light with it).
        "normals": _normals(eff),
        # Effect-scoped targets (one shader per effect, variants as keywords): shader name,
        # file and the keyword of each axis value.
        "shaders": _shaders(ce),
        "variants": [_variant_manifest(ce, cv) for cv in ce.variants],
    }


def _textures(ce: CompiledEffect) -> dict:
    """`textures`: the effect's texture parameters (none: no key), each with its default,
    sampler state and, per target that builds it, how an engine binds it."""
    textures = [u for u in ce.effect.uniforms if u.is_texture]
    if not textures:
        return {}
    built = _built_targets(ce)
    out = []
    for k, u in enumerate(textures, 1):
        s = u.sampler
        wrap = {"repeat": "repeat", "clamp": "clamp-to-edge", "mirror": "mirror-repeat"}[s.wrap]
        entry = {
            "name": u.name,
            "doc": u.doc,
            "stage": "vertex",
            "default": s.default,
            "default_rgba": list(s.rgba),
            "filter": s.filter,
            "wrap": s.wrap,
            "range": list(u.range) if u.range is not None else [0.0, 1.0],
            "color_space": "linear",
            "levels": 1,
            "sampler": {
                "min_filter": s.filter,
                "mag_filter": s.filter,
                "mipmap_filter": "nearest",
                "address_u": wrap,
                "address_v": wrap,
            },
            "bind": {t: REGISTRY[t].texture_binding(k, ce.bindings[t][u.name].name) for t in built},
        }
        if any(f.name == u.name for f in ce.effect.fields):
            entry["field"] = u.name
        out.append(entry)
    return {"textures": out}


def _normals(eff: EffectIR) -> dict:
    if eff.normals is None:
        return {"method": "keep"}
    return {
        "method": eff.normals.method,
        "epsilon": eff.normals.epsilon,
        "epsilon_space": "object",
        "varying": "sway_normal",
    }


# The IR's vertex values -> the attribute names of the manifest (`uv` is the first UV set).
_ATTRIBUTE_OF = {
    "color": "color",
    "uv": "uv0",
    "uv1": "uv1",
    "normal": "normal",
    "position": "position",
}


def _quality(effect: EffectIR, value) -> dict:
    return {"quality": value} if effect.tiered else {}


def _built_targets(ce: CompiledEffect) -> list[str]:
    built = {t for cv in ce.variants for t in cv.files}
    return [t.name for t in REGISTRY if t.name in built]


def _shaders(ce: CompiledEffect) -> dict:
    built = {t for cv in ce.variants for t in cv.files}
    out = {}
    for target in REGISTRY:
        if target.scope == "effect" and target.name in built:
            out[target.name] = target.shader_info(ce.effect)
    return out


def _varyings(effect: EffectIR, iface: VariantInterface) -> list[dict]:
    """What the vertex stage hands the fragment stage (standalone targets)."""
    out = [{"name": "sway_uv", "type": "vec2", "location": 0, "meaning": "uv0"}]
    if any(a.vertex_value == "color" for a in iface.attributes):
        out.append({"name": "sway_color", "type": "vec4", "location": 1, "meaning": "color"})
    if effect.normals is not None:
        out.append(
            {"name": "sway_normal", "type": "vec3", "location": 2, "meaning": "displaced_normal"}
        )
    # the fragment outputs' rest position and normal (object space, before the displacement)
    for location, value in ((3, "position"), (4, "normal")):
        if value in iface.varyings:
            name = f"sway_rest_{value}"
            out.append(
                {"name": name, "type": "vec3", "location": location, "meaning": f"rest_{value}"}
            )
    return out


def _variant_manifest(ce: CompiledEffect, cv: CompiledVariant) -> dict:
    iface = cv.interface
    v = cv.variant
    files: dict[str, object] = {}
    for target, stages in cv.files.items():
        if set(stages) == {"module"}:
            files[target] = stages["module"][0]
        else:
            files[target] = {key: fname for key, (fname, _text) in stages.items()}
    uniforms = []
    # the material's uniforms, then those only a field's pass reads (stage "field": declared
    # by no material stage; listed for their semantic, default and range: issue 23)
    for b in [*iface.uniforms, *iface.field_only]:
        u = b.uniform
        entry = {
            "name": u.name,
            "type": u.type.name,
            "count": b.count or 1,
            "array": b.count is not None,
            "semantic": u.semantic,
            "doc": u.doc,
            "default": list(u.default) if isinstance(u.default, tuple) else u.default,
            "kind": u.kind,
            "stage": "field" if b in iface.field_only else b.stage,
        }
        if u.range is not None:
            entry["range"] = list(u.range)
        if u.semantic == "time":
            entry["period"] = TIME_PERIOD  # drivers pass time mod period (the time convention)
        # Per target: the name to bind (renamed where the target reserves the source name),
        # or null where the engine supplies the value itself (then `engine` says as what).
        entry["bind"] = {t: ce.bindings[t][u.name].name for t in cv.files}
        engine = {t: ce.bindings[t][u.name].code for t in cv.files if entry["bind"][t] is None}
        if engine:
            entry["engine"] = engine
        uniforms.append(entry)
    layouts = {}
    for t in cv.files:
        layout = REGISTRY[t].layout(iface, ce.bindings[t])
        if layout is not None:
            layouts[t] = layout
    manifest = {
        "name": v.name,
        "alpha": v.alpha,
        "players": v.size("players"),
        "shots": v.size("shots"),
        "sizes": dict(v.sizes),
        **_quality(ce.effect, v.quality),  # absent where not declared: a reader takes `full`
        "targets": list(cv.files),
        "files": files,
        "entry_points": {t: REGISTRY[t].entry_points for t in cv.files},
        "keywords": {
            t: REGISTRY[t].variant_keywords(ce.effect, v)
            for t in cv.files
            if REGISTRY[t].scope == "effect"
        },
        "uniforms": uniforms,
        "attributes": [
            {"name": a.name, "type": a.type, "location": a.location, "semantic": a.semantic}
            for a in iface.attributes
        ],
        "varyings": _varyings(ce.effect, iface),
        "pipeline": iface.pipeline,
        "layout": layouts,
    }
    manifest.update(variant_fields(cv, REGISTRY))
    if iface.fragment_outputs:  # ir/fragment.py: what the fragment stage computes, from what
        manifest["fragment"] = {
            "outputs": list(iface.fragment_outputs),
            "reads": sorted(iface.fragment_reads),
        }
    if cv.omitted:
        manifest["omitted"] = dict(cv.omitted)
    if cv.name in ce.costs:  # see swaygen.validate.cost: what each figure counts
        manifest["cost"] = ce.costs[cv.name]
    return manifest
