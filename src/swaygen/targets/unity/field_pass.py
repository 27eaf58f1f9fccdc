"""A field's update pass for Unity's built-in pipeline and URP: one update shader per effect and
field (`Hidden/Swaygen/<effect>/<field> update`, URP's under `Hidden/Swaygen/urp/`), one pass,
its variant axes as the effect shader's own keywords (`SWAY_PLAYERS_16`), so SwaygenVariants
picks them for it as for the effect's material.

The pass is the standalone HLSL one (swaygen.targets.hlsl.field_pass) in ShaderLab: a
full-screen triangle from SV_VertexID, Cull Off, ZWrite Off, ZTest Always, no blending, drawn
by SwaygenDriver with CommandBuffer.DrawProcedural (3 vertices, no mesh) into the RenderTexture
not read this frame (ARGBFloat, point filter, repeat wrap): one call that works the same in
the built-in pipeline and in URP, where Graphics.Blit's quad and its `_MainTex` conventions
differ between the two, and a CustomRenderTexture would update on its own schedule and read
its own previous frame through `_SelfTexture2D` with no way to pass last frame's origin with it.
"""

from __future__ import annotations

from swaygen.targets.hlsl.field_pass import (
    ENTRY_POINTS,
    comment,
    declarations,
    entries,
    update_function,
)
from swaygen.version import __version__

SHADER_PREFIX = "Hidden/Swaygen/"


def size_keyword(axis: str, size: int) -> str:
    """The keyword that compiles an axis's loops at `size` (the effect's shaders' and these)."""
    return f"SWAY_{axis.upper()}_{size}"


def quality_keyword(tier: str) -> str:
    """The keyword of a quality tier below `full` (none enabled: full). A global
    `multi_compile` one, so that a game drops every swaygen material to the cheap tier at once
    (Shader.EnableKeyword, on a low-end phone) and a material can still set its own; not a
    `shader_feature`, which would strip the tier no material asset enables."""
    return f"SWAY_QUALITY_{tier.upper()}"


class UnityFieldPasses:
    """What UnityTarget and URPTarget add for fields (before UnityFamily in their bases)."""

    field_pass_entry_points = ENTRY_POINTS
    field_pass_scope = "effect"  # one update shader per effect and field, variants as keywords

    @property
    def field_pass_outputs(self) -> dict[str, str]:
        return {"module": ".update.urp.shader" if self.name == "urp" else ".update.shader"}

    def field_pass_shader(self, effect_name: str, field_name: str) -> str:
        """Its name for Shader.Find."""
        pipeline = "urp/" if self.name == "urp" else ""
        return f"{SHADER_PREFIX}{pipeline}{effect_name}/{field_name} update"

    def shader_info(self, effect) -> dict:
        info = super().shader_info(effect)
        if effect.fields:
            info["fields"] = {
                f.name: {
                    "name": self.field_pass_shader(effect.name, f.name),
                    "file": f"{effect.name}.{f.name}{self.field_pass_outputs['module']}",
                }
                for f in effect.fields
            }
        return info

    def job_problem(self, files: dict, entries: dict[str, str]) -> str | None:
        if set(files) == {"module"} and set(entries) == set(ENTRY_POINTS):
            return None  # a field's update shader: one .shader, validated as the effect's is
        return super().job_problem(files, entries)

    def field_pass_effect(self, f, effect, parts) -> dict[str, str]:
        """{'module': the update shader}, from each variant's (variant, pass DAG, uniforms)."""
        d = self.dialect
        urp = self.name == "urp"
        axes = {a: sorted(s) for a, s in effect.axes.items() if len(s) > 1}
        groups: dict[str, list[dict[str, int]]] = {}
        declared: dict[str, object] = {}
        for variant, node, uniforms in parts:
            sizes = {a: n for a, n in variant.sizes if a in axes}
            text = update_function(f, node, uniforms, d)
            if sizes not in groups.setdefault(text, []):
                groups[text].append(sizes)
            for u in uniforms:
                declared.setdefault(u.name, u)
        by_source = {u.name: u for u in effect.uniforms}

        def count(u) -> str:
            axis = by_source[u.source].array_axis if u.source else None
            return f"SWAY_{axis.upper()}" if axis in axes else str(u.count)

        pragmas = "".join(
            f"            #pragma multi_compile_local "
            f"{' '.join(size_keyword(a, n) for n in sizes)}\n"
            for a, sizes in axes.items()
        )
        ladders = ""
        for a, sizes in axes.items():
            ladders += (
                "            // Loop sizes from the keywords; with none enabled Unity "
                "compiles the first (smallest).\n"
            )
            for k, n in enumerate(reversed(sizes[1:])):
                ladders += (
                    f"            #{'if' if k == 0 else 'elif'} "
                    f"defined({size_keyword(a, n)})\n            #define SWAY_{a.upper()} {n}\n"
                )
            ladders += (
                f"            #else\n            #define SWAY_{a.upper()} {sizes[0]}\n"
                "            #endif\n"
            )
        functions = ""
        many = len(groups) > 1
        for k, (text, combos) in enumerate(groups.items()):
            if many:
                cond = " || ".join(
                    "(" + " && ".join(f"SWAY_{a.upper()} == {n}" for a, n in c.items()) + ")"
                    for c in combos
                )
                functions += f"#{'if' if k == 0 else 'elif'} {cond}\n"
            functions += text
        if many:
            functions += "#endif\n"
        body = (
            declarations(list(declared.values()), d, count)
            + "Texture2D<float4> sway_state;\n\n"
            + functions
            + "\n"
            + entries(f)
        )
        indented = "".join(f"            {line}" if line.strip() else line
                           for line in body.splitlines(keepends=True))  # fmt: skip
        kind, end = ("HLSLPROGRAM", "ENDHLSL") if urp else ("CGPROGRAM", "ENDCG")
        tags = '        Tags { "RenderPipeline"="UniversalPipeline" }\n' if urp else ""
        banner = (
            f"Generated by swaygen {__version__}: the update pass of field `{f.name}` ({f.size} x "
            f"{f.size} texels over {f.extent:g} m, toroidal) of effect `{effect.name}`, "
            f"{len(parts)} variants as keywords. Do not edit."
        )
        header = "".join(f"// {line}\n" for line in comment(f).replace("// ", "").splitlines())
        module = f"""// {banner}
{header}// SwaygenDriver draws it each frame with CommandBuffer.DrawProcedural (3 vertices, no mesh)
// into the RenderTexture it does not read this frame, `sway_state` the one it wrote last frame.
Shader "{self.field_pass_shader(effect.name, f.name)}"
{{
    SubShader
    {{
{tags}        Pass
        {{
            Name "SwayFieldUpdate"
            Cull Off
            ZWrite Off
            ZTest Always
            Blend Off

            {kind}
            #pragma vertex {ENTRY_POINTS["vertex"]}
            #pragma fragment {ENTRY_POINTS["fragment"]}
            // SV_VertexID and Texture2D.Load
            #pragma target 3.5
{pragmas}
{ladders}
{indented}            {end}
        }}
    }}
}}
"""
        return {"module": module}
