"""`swaygen explain`: a readable account of what an effect compiles to."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from swaygen.back.printer import Dialect, emit_function
from swaygen.compiler import check_file, compile_effect
from swaygen.ir.specialize import resolve_tiers
from swaygen.variant_filter import require_match


class IRDialect(Dialect):
    """The IR printed in the effect language's own spelling."""

    name = "ir"
    types = {t: t for t in ("float", "vec2", "vec3", "vec4", "int", "mat4", "texture2d")}

    def declare(self, ty, name, expr):
        return f"let {name}: {ty.name} = {expr}"

    def declare_mutable(self, ty, name, expr):
        return f"var {name}: {ty.name} = {expr}"

    def vertex(self, name):
        return name

    def loop_open(self, var, count):
        return f"for {var} in 0..{count} {{"

    def sample(self, texture, uv, level):
        return f"sample_level({texture}, {uv}, {level})"


def explain_file(
    path: Path, variant_filter: str | None = None, include: Sequence[Path] = ()
) -> str:
    """The account of every effect in `path`; with `variant_filter`, each selected variant's
    own IR too. Raises SwayError when the filter selects no variant (as build does)."""
    lines: list[str] = []
    effects = check_file(path, include=include)
    if not effects:  # checked all the same: its terms and layouts are reported where wrong
        return f"{path}: no effect here; a library of terms and layouts for effects to import\n"
    require_match(variant_filter, effects)
    for effect in effects:
        shown = compile_effect(effect, ["wgsl"], variant_filter).variants if variant_filter else []
        lines.append(f"effect {effect.name}  ({effect.path})")
        lines.append("")
        lines.append("channels:")
        for c in effect.channels:
            origin = f"  (layout {c.layout})" if c.layout else ""
            lines.append(f"  {c.name:<16} = {c.source}{origin}")
        lines.append("uniforms:")
        for u in effect.uniforms:
            arr = f"[{u.array_axis}]" if u.array_axis else ""
            extra = []
            if u.default is not None:
                extra.append(f"default {u.default}")
            if u.sampler is not None:
                s = u.sampler
                extra.append(f"default {s.default}, filter {s.filter}, wrap {s.wrap}")
            if u.range:
                extra.append(f"range [{u.range[0]:g}, {u.range[1]:g}]")
            lines.append(
                f"  {u.name:<16} {u.type.name + arr:<16} {u.kind:<8} @{u.semantic}"
                + (f"  ({', '.join(extra)})" if extra else "")
            )
        axes = ", ".join(f"{k}: {', '.join(map(str, v))}" for k, v in effect.axes.items())
        if effect.quality != ["full"]:
            axes = "; ".join(x for x in (f"quality: {', '.join(effect.quality)}", axes) if x)
        lines.append(
            f"variant axes: alpha: {', '.join(effect.alpha_modes)}" + (f"; {axes}" if axes else "")
        )
        lines.append(f"variants ({len(effect.variants())}):")
        for v in effect.variants():
            lines.append(f"  {v.name}")
        lines.extend(_costs(effect))
        lines.append("")
        for tier in effect.quality:  # one tier: the displacement holds no `tier` node
            which = "all variants" if len(effect.quality) == 1 else f"the {tier} variants"
            lines.append(f"displacement IR ({which}; sums unsized):")
            root = resolve_tiers(effect.graph, effect.displacement, tier)
            fn = emit_function(IRDialect(), _names(effect), root)
            lines.extend("  " + s for s in fn.lines)
            lines.append(f"  displace = {fn.result}")
            for name, node in effect.fragment.items():  # ir/fragment.py
                if name == next(iter(effect.fragment)):
                    lines.append(
                        f"fragment stage ({which}; sums unsized): per fragment, from the rest "
                        "position and normal (object space), colour, uv and the uniforms"
                    )
                fn = emit_function(
                    IRDialect(), _names(effect), resolve_tiers(effect.graph, node, tier)
                )
                lines.extend("  " + s for s in fn.lines)
                lines.append(f"  {name} = {fn.result}")
        for cv in shown:
            lines.append("")
            lines.append(f"variant {cv.name}:")
            attrs = ", ".join(f"{a.name}@{a.location}" for a in cv.interface.attributes)
            lines.append(f"  attributes: {attrs}")
            lines.append(f"  pipeline: {cv.interface.pipeline}")
            fn = emit_function(IRDialect(), _names(effect), cv.displacement)
            lines.extend("  " + s for s in fn.lines)
            lines.append(f"  displace = {fn.result}")
        lines.append("")
    return "\n".join(lines)


def _costs(effect) -> list[str]:
    """The cost table: each variant's stages in optimised SPIR-V (swaygen.validate.cost)."""
    from swaygen.project.costs import attach

    ce = compile_effect(effect, ["hlsl"], field_passes=False)  # a field's stages: see costs.py
    attach([ce])
    head = (
        "cost (SPIR-V instructions after spirv-opt -O, of the standalone HLSL; docs/manifest.md):"
    )
    if not ce.costs:
        return [head, "  not counted: glslang or spirv-opt is missing (swaygen doctor)"]
    width = max(len(v.name) for v in ce.variants)
    lines = [head, f"  {'':<{width}}  {'vertex':>31}  {'fragment':>31}"]
    columns = "instr  transc  fetch  uniform  vary"
    lines.append(f"  {'variant':<{width}}  {columns:>31}  {columns:>31}")
    for cv in ce.variants:
        cost = ce.costs.get(cv.name)
        if cost is None:
            lines.append(f"  {cv.name:<{width}}  (does not compile: see swaygen build)")
            continue
        cells = [
            f"{c['instructions']:>5}  {c['transcendentals']:>6}  {c['texture_fetches']:>5}  "
            f"{c['uniform_vectors']:>7}  {c['varyings']:>4}"
            for c in (cost["vertex"], cost["fragment"])
        ]
        lines.append(f"  {cv.name:<{width}}  {cells[0]:>31}  {cells[1]:>31}")
    return lines


def _names(effect) -> dict[str, str]:
    """The IR reads uniforms by their source names."""
    return {u.name: u.name for u in effect.uniforms}
