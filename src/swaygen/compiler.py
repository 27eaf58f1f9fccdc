"""The compiler's public API: source -> checked effects -> emitted files per variant and target."""

from __future__ import annotations

import sys
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from swaygen.back.interface import VariantInterface, variant_interface
from swaygen.back.printer import schedule
from swaygen.back.render import render, render_effect
from swaygen.back.target import Binding
from swaygen.diagnostics import Diagnostic, SwayError
from swaygen.front.loader import Program, load_program
from swaygen.front.roots import project_roots
from swaygen.ir.channels import meaning_entry
from swaygen.ir.check import check_program
from swaygen.ir.effect import EffectIR, Variant
from swaygen.ir.nodes import Node
from swaygen.ir.optimize import optimize_variant
from swaygen.ir.specialize import specialize
from swaygen.ir.uniforms import TIME_PERIOD
from swaygen.targets import REGISTRY, normalize_targets
from swaygen.targets.field_pass import (
    effect_passes,
    fields_manifest,
    no_field_pass,
    pass_nodes,
    render_passes,
    variant_fields,
)
from swaygen.variant_filter import VariantFilter, parse_filter
from swaygen.version import __version__

# The checker recurses over syntax trees (the parser caps their depth at 200) and into each
# term a term calls; everything after it (ranges, printers, evaluator) walks the IR with explicit
# stacks, so a chain of lets of any length needs no depth. Python 3.11 frames are cheap, so
# allow terms calling terms ~700 deep rather than ~90.
sys.setrecursionlimit(max(sys.getrecursionlimit(), 8000))

GENERATOR = f"swaygen {__version__}"


@dataclass
class CompiledVariant:
    variant: Variant
    interface: VariantInterface
    displacement: Node  # specialised IR, after ir.optimize's rewrites (what is printed)
    # the specialised IR before them: swaygen verify's reference value and error bound, so it
    # checks the emitted code against the program as written
    reference: Node | None = None
    # target -> stage key ('module' | 'vertex' | 'fragment') -> (file name, text)
    files: dict[str, dict[str, tuple[str, str]]] = field(default_factory=dict)
    # targets that leave this variant out -> why (over a resource limit of theirs)
    omitted: dict[str, str] = field(default_factory=dict)
    # target -> field -> key -> (file name, text): each field's update pass (targets.field_pass)
    field_files: dict[str, dict[str, dict[str, tuple[str, str]]]] = field(default_factory=dict)
    field_uniforms: dict[str, dict[str, list]] = field(default_factory=dict)  # target -> field

    @property
    def name(self) -> str:
        return self.variant.name


@dataclass
class CompiledEffect:
    effect: EffectIR
    variants: list[CompiledVariant]
    bindings: dict[str, dict[str, Binding]] = field(default_factory=dict)  # target -> uniform
    warnings: list[Diagnostic] = field(default_factory=list)  # the checker's, and omissions
    # variant -> stage -> static cost (swaygen.validate.cost), set by the build
    costs: dict[str, dict[str, dict[str, int]]] = field(default_factory=dict)

    @property
    def name(self) -> str:
        return self.effect.name

    def manifest(self) -> dict:
        return build_manifest(self)


def compile_effect(
    effect: EffectIR,
    targets: Sequence[str] | None = None,
    variant_filter: str | VariantFilter | None = None,
    only: Collection[str] | None = None,
    field_passes: bool = True,
) -> CompiledEffect:
    """`only`: the names of the variants to emit (a shard's part, see swaygen.project.shard): their
    per-variant files and manifest entries. An effect-scoped target's file is still rendered
    from every selected variant, since that one file serves them all. `targets` and
    `variant_filter` as the caller has them: already normalised and parsed ones (a build's,
    `compile_program`'s) are taken as they are. `field_passes=False` renders a variant's own
    stages even for a target that generates no update pass for its fields (the cost counts the
    stages in the standalone HLSL, which builds no field pass: swaygen.project.costs)."""
    chosen = [REGISTRY[t] for t in normalize_targets(targets)]
    variant_filter = parse_filter(variant_filter)
    bindings = {t.name: t.bindings(effect.uniforms) for t in chosen}
    scoped = any(t.scope == "effect" for t in chosen)
    out = []
    plans = []
    passes = pass_nodes(effect)
    selected = variant_filter.select(effect.variants()) if variant_filter else effect.variants()
    for variant in selected:
        mine = only is None or variant.name in only
        if not mine and not scoped:
            continue
        written = specialize(effect, variant)
        # `normals finite_difference` evaluates it at the vertex and two neighbours
        points = 3 if effect.normals is not None else 1
        node, sums = optimize_variant(effect.graph, written, points=points)
        iface = variant_interface(effect, variant, node)
        cv = CompiledVariant(variant, iface, node, written)
        plan = schedule(node, sums)  # the DAG analysis is the same for every target
        plans.append(plan)
        for target in chosen:
            reason = (field_passes and no_field_pass(effect, target)) or target.over_budget(
                iface, bindings[target.name]
            )
            if reason:
                cv.omitted[target.name] = reason
                continue
            if target.scope == "effect" or not mine:
                continue  # rendered below, from all its variants at once
            reads = target.displacement_bindings(effect, bindings[target.name])
            texts = render(target, effect, iface, node, reads, plan)
            fnames = target.filenames(variant.name)
            cv.files[target.name] = {key: (fnames[key], texts[key]) for key in texts}
            if effect.fields and target.field_pass_outputs is not None:
                files, uniforms = render_passes(
                    target, effect, variant, passes, bindings[target.name]
                )
                cv.field_files[target.name] = files
                cv.field_uniforms[target.name] = uniforms
        out.append(cv)
    for target in chosen:
        if target.scope != "effect":
            continue
        kept = [(cv, p) for cv, p in zip(out, plans, strict=True) if target.name not in cv.omitted]
        if not kept:
            continue
        parts = [(cv.interface, cv.displacement, p) for cv, p in kept]
        reads = target.displacement_bindings(effect, bindings[target.name])
        texts = render_effect(target, effect, parts, reads)
        fnames = target.filenames(effect.name)
        files = {key: (fnames[key], texts[key]) for key in texts}
        for cv, _p in kept:
            cv.files[target.name] = files  # the same files select this variant by keywords
        # one pass per field (three.js: none of its own, its module holds the passes)
        if effect.fields and target.field_pass_outputs:
            variants = [cv.variant for cv, _p in kept]
            files, uniforms = effect_passes(target, effect, variants, passes, bindings[target.name])
            for cv, _p in kept:
                cv.field_files[target.name] = files
                cv.field_uniforms[target.name] = uniforms[cv.name]
    order = [t.name for t in chosen]
    # an effect with a field that none of the chosen targets can run (`-t three`, a folder
    # holding spec/meadow.sway) builds nothing and says so, one warning line per target, as
    # in a build for every target: no size of its axes would make a pass appear
    no_pass = bool(effect.fields) and all(
        cv.omitted.get(t.name) == no_field_pass(effect, t) for cv in out for t in chosen
    )
    if only is None and out and not no_pass and all(set(cv.omitted) >= set(order) for cv in out):
        target = order[-1]
        reason = out[-1].omitted[target]
        fix = "make the axes' sizes or the arrays smaller"
        if reason == no_field_pass(effect, chosen[-1]):  # no size makes a field pass appear
            fix = "build it for a target that generates the update pass"
        raise SwayError(
            [
                Diagnostic(
                    f"no target can hold any variant of effect `{effect.name}`: nothing would "
                    "be built",
                    effect.axes_span or effect.span,
                    f"for {target}, the largest {reason}: {fix}",
                )
            ],
            effect.sources,
        )
    if only is not None:
        out = [cv for cv in out if cv.name in only]
    for cv in out:  # registration order, whatever order the targets were rendered in
        cv.files = {t: cv.files[t] for t in order if t in cv.files}
    warnings = [*effect.warnings, *_omissions(effect, out, order)]
    return CompiledEffect(effect, out, bindings, warnings)


def _omissions(
    effect: EffectIR, variants: list[CompiledVariant], targets: list[str]
) -> list[Diagnostic]:
    """One warning per target that leaves variants out, naming them and why; the variants no
    target holds (nothing is built for them) in one warning of their own."""
    no_pass = bool(effect.fields) and all(
        cv.omitted.get(t) == no_field_pass(effect, REGISTRY[t]) for cv in variants for t in targets
    )
    # (a field no chosen target runs: each target's own line says so)
    nobody = [] if no_pass else [cv for cv in variants if set(cv.omitted) >= set(targets)]
    by_target: dict[str, list[CompiledVariant]] = {}
    for cv in variants:
        for target in cv.omitted if cv not in nobody else ():
            by_target.setdefault(target, []).append(cv)
    warnings = []
    if nobody:
        target = targets[-1]
        warnings.append(
            Diagnostic(
                f"no target holds {len(nobody)} variant(s): "
                f"{', '.join(cv.name for cv in nobody)}: nothing is built for them",
                effect.axes_span or effect.span,
                f"for {target}, the largest {nobody[-1].omitted[target]}",
                severity="warning",
            )
        )
    for target, left_out in by_target.items():
        reasons = {cv.omitted[target] for cv in left_out}
        if len(left_out) == len(variants) and len(reasons) == 1:  # e.g. no vertex textures
            message = f"target {target} builds no variant of `{effect.name}`: {reasons.pop()}"
            warnings.append(Diagnostic(message, effect.span, None, severity="warning"))
            continue
        names = ", ".join(cv.name for cv in left_out)
        warnings.append(
            Diagnostic(
                f"target {target} leaves out {len(left_out)} variant(s): {names}",
                effect.axes_span or effect.span,
                f"the largest {left_out[-1].omitted[target]}; the other targets have them",
                severity="warning",
            )
        )
    return warnings


def compile_program(
    program: Program,
    targets: Sequence[str] | None = None,
    variant_filter: str | VariantFilter | None = None,
    only: Mapping[str, Collection[str]] | None = None,
    effects: list[EffectIR] | None = None,
) -> list[CompiledEffect]:
    """Check and compile an already loaded program (its root file's effects). `only`: effect
    name -> the variants to emit (see `compile_effect`); `effects`: already checked ones."""
    targets = normalize_targets(targets)  # once for every effect
    variant_filter = parse_filter(variant_filter)
    if effects is None:
        effects = check_loaded(program)
    return [
        _guarded(
            lambda e=e: compile_effect(
                e, targets, variant_filter, None if only is None else only.get(e.name, ())
            ),
            program,
        )
        for e in effects
    ]


def check_loaded(program: Program) -> list[EffectIR]:
    """Check an already loaded program: its root file's effects, typed."""
    return _guarded(lambda: check_program(program), program)


def _guarded(fn, program: Program):
    """Input too deep for a stage must not surface as a RecursionError traceback. The checker
    reports its own (nesting, terms calling terms); no later stage should recurse with depth."""
    try:
        return fn()
    except RecursionError:
        span = program.root.effects[0].span if program.root.effects else None
        hint = "a limit of swaygen's, not of the language (lets may chain without end): please report it"
        raise SwayError(
            [Diagnostic("effect too deeply nested to compile", span, hint)], program.sources
        ) from None


def check_file(
    path: str | Path, text: str | None = None, include: Sequence[str | Path] = ()
) -> list[EffectIR]:
    """Parse and check one source file; raises SwayError on any user error. Imports may read
    the file's folder and the `include` folders (`swaygen -I`)."""
    program = load_program(path, text, project_roots([path], include))
    return _guarded(lambda: check_program(program), program)


def compile_file(
    path: str | Path,
    targets: Sequence[str] | None = None,
    variant_filter: str | VariantFilter | None = None,
    text: str | None = None,
    include: Sequence[str | Path] = (),
) -> list[CompiledEffect]:
    """Compile every effect in one source file, for the given targets (default: all). Imports
    may read the file's folder and the `include` folders (`swaygen -I`)."""
    program = load_program(path, text, project_roots([path], include))
    return compile_program(program, targets, variant_filter)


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
    if cv.omitted:
        manifest["omitted"] = dict(cv.omitted)
    if cv.name in ce.costs:  # see swaygen.validate.cost: what each figure counts
        manifest["cost"] = ce.costs[cv.name]
    return manifest
