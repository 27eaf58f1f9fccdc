"""Unity ShaderLab (.shader, built-in pipeline): a main pass and a ShadowCaster, Cg/HLSL.

Unity supplies time and the matrices under its own names. Validated by pulling out each
CGPROGRAM block (`shaderlab.py`), compiling it like the hlsl target against a stand-in for
Unity's includes (`unity_stub.cginc`), then spirv-val.
"""

from __future__ import annotations

import functools
import re
from pathlib import Path

from swaygen.back.printer import Dialect
from swaygen.back.target import Limits, Output, Target
from swaygen.targets.hlsl import KEYWORDS as HLSL_KEYWORDS
from swaygen.targets.hlsl import TYPE_NAMES, HLSLDialect
from swaygen.validate.plugin import Validator

# Names UnityCG.cginc and ShaderLab own: property types and block keywords, the shader
# variables and helpers that do not follow the `unity_`/`Unity` prefix or macro conventions.
UNITY_NAMES = frozenset(
    """Shader Properties SubShader Pass Tags Cull ZWrite ZTest Blend BlendOp Offset Fallback
    CustomEditor Range Float Int Integer Color Vector Cube LOD Name UsePass GrabPass Stencil
    ColorMask AlphaToMask Lighting SeparateSpecular Material CGPROGRAM ENDCG CGINCLUDE
    HLSLPROGRAM ENDHLSL HLSLINCLUDE On Off Back Front
    appdata_base appdata_tan appdata_full appdata_img v2f_img vert_img LinearEyeDepth
    Linear01Depth ObjSpaceViewDir ObjSpaceLightDir WorldSpaceViewDir WorldSpaceLightDir
    ShadeVertexLights ShadeSH9 EncodeFloatRGBA DecodeFloatRGBA EncodeViewNormalStereo
    DecodeViewNormalStereo EncodeDepthNormal DecodeDepthNormal GammaToLinearSpace
    LinearToGammaSpace ComputeScreenPos ComputeGrabScreenPos""".split()
)
# Unity's own prefixes, and ALL_CAPS names: UnityCG is full of macros (UNITY_MATRIX_VP,
# SHADOWS_DEPTH, V2F_SHADOW_CASTER, ...) that would replace a uniform of that name.
UNITY_PATTERNS = (
    re.compile(r"^(?:unity_|Unity|UNITY_)"),
    re.compile(r"^[A-Z][A-Z0-9_]*$"),
    re.compile(r"^(?:tex2D|texCUBE|sampler)\w*$"),
)


class UnityDialect(HLSLDialect):
    """Cg/HLSL inside ShaderLab."""

    name = "unity"
    types = {**HLSLDialect.types, "texture2d": "sampler2D"}


class ShaderLabPrograms(Validator):
    """Each CGPROGRAM block of a .shader, compiled as HLSL to SPIR-V then spirv-val, with
    unity_stub.cginc for Unity's includes; lines are reported as lines of the .shader."""

    name = "unity-shaderlab"

    def prepare(self) -> str:
        from swaygen.validate.plugin import GLSLANG_HLSL

        return GLSLANG_HLSL.prepare()

    def plan(self, work, run) -> None:
        from swaygen.validate.model import STAGES, CheckResult, Finding
        from swaygen.validate.plugin import HlslProgram, compile_hlsl_program

        from . import shaderlab

        for w in work:
            shader = Path(w.job.files["module"])
            found = shaderlab.extract_blocks(w.texts["module"])
            problems = list(found.problems)
            for number, block in enumerate(found.programs):
                entries = shaderlab.entries_of(block, found.includes)
                where = f"CGPROGRAM at line {block.first_line}"
                for stage in STAGES:
                    if stage not in entries:
                        problems.append(
                            (block.first_line, f"{where} has no '#pragma {stage} NAME'")
                        )
                text = shaderlab.build_source(block, found.includes, stub_text())
                names = {shaderlab.SHADER_TAG: shader, shaderlab.STUB_TAG: shaderlab.STUB_PATH}
                program = HlslProgram(
                    text,
                    entries,
                    run.tmp / f"unity{w.index}-{number}",
                    shader,
                    names,
                    (shader.parent,),
                    f" ({where})",
                )
                run.submit_job(w.index, compile_hlsl_program, program)
            if problems:
                findings = [
                    Finding("shaderlab", shader, ln, None, "error", msg) for ln, msg in problems
                ]
                run.done(w.index, [CheckResult("shaderlab", shader, False, findings, 0.0)])


@functools.cache
def stub_text() -> str:
    from . import shaderlab

    return shaderlab.STUB_PATH.read_text("utf-8")


class UnityTarget(Target):
    name = "unity"
    description = "Unity ShaderLab: Properties, queue/tags per alpha mode, ShadowCaster pass"
    template_folder = "unity"
    outputs = (Output("module", "shader.shader.j2", ".shader"),)
    entry_points = {"vertex": "vert", "fragment": "frag", "shadow_vertex": "vert_shadow"}
    keywords = HLSL_KEYWORDS | UNITY_NAMES
    generated_names = frozenset(
        """appdata v2f v2f_shadow vert frag vert_shadow frag_shadow sway_world_position
        sway_displacement""".split()
    )
    reserved_patterns = (TYPE_NAMES, *UNITY_PATTERNS)
    engine_names = {
        "time": "_Time.y",  # _Time = (t/20, t, 2t, 3t)
        "model": "unity_ObjectToWorld",
        "view_projection": "UNITY_MATRIX_VP",
    }
    limits = Limits(uniform_buffer_bytes=65536, reason="a D3D11 constant buffer")

    @property
    def dialect(self) -> Dialect:
        return UnityDialect()

    def validators(self, options: dict[str, str]) -> list[Validator]:
        return [SHADERLAB]


SHADERLAB = ShaderLabPrograms()
TARGETS = (UnityTarget(),)
