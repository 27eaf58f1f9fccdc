"""swaygen.validate against the real compilers, with small hand-written shaders."""

from __future__ import annotations

from pathlib import Path

import pytest

from swaygen import check_toolchain, validate_jobs
from swaygen.targets import REGISTRY
from swaygen.targets.unity import shaderlab as unity
from swaygen.validate import (
    Finding,
    JobResult,
    ValidationJob,
    ValidatorUnavailable,
    mesa,
    naga,
    tools,
)

# --- sources --------------------------------------------------------------------------------

GLSL100_VERT = """#version 100
attribute vec3 a_position;
uniform mat4 u_mvp;
uniform float u_time;
varying vec2 v_uv;
void main() {
    v_uv = a_position.xy;
    gl_Position = u_mvp * vec4(a_position + vec3(sin(u_time)), 1.0);
}
"""
GLSL100_FRAG = """#version 100
precision mediump float;
varying vec2 v_uv;
void main() {
    gl_FragColor = vec4(v_uv, 0.0, 1.0);
}
"""
GLSL100_FRAG_UNDECLARED = GLSL100_FRAG.replace("0.0, 1.0", "missing_value, 1.0")  # line 5
GLSL100_FRAG_VEC3 = GLSL100_FRAG.replace("vec2 v_uv", "vec3 v_uv").replace(", 0.0", "")

GLSL300_VERT = """#version 300 es
in vec3 a_position;
uniform mat4 u_mvp;
out vec2 v_uv;
void main() {
    v_uv = a_position.xy;
    gl_Position = u_mvp * vec4(a_position, 1.0);
}
"""
GLSL300_FRAG = """#version 300 es
precision mediump float;
in vec2 v_uv;
out vec4 frag_color;
void main() {
    frag_color = vec4(v_uv, 0.0, 1.0);
}
"""
GLSL300_VERT_UNDECLARED = GLSL300_VERT.replace("a_position.xy", "a_positon.xy")  # line 6

HLSL_GOOD = """float4x4 u_mvp;
float4 u_time;
sampler2D _MainTex;
struct appdata { float4 vertex : POSITION; float2 uv : TEXCOORD0; };
struct v2f { float4 pos : SV_POSITION; float2 uv : TEXCOORD0; };
v2f vert(appdata v)
{
    v2f o;
    float s = sin(u_time.y);
    float3 offset = (float3)s + s.xxx + float3(s, s, s);
    o.pos = mul(u_mvp, float4(v.vertex.xyz + offset, 1.0));
    o.uv = v.uv;
    return o;
}
float4 frag(v2f i) : SV_Target
{
    float4 c = tex2D(_MainTex, i.uv);
    clip(c.a - 0.5);
    return c;
}
"""
HLSL_BAD = HLSL_GOOD.replace("return c;", "return c * undeclared_gain;")  # line 19

UNITY_GOOD = """Shader "Swaygen/Test"
{
    Properties { _MainTex ("Texture", 2D) = "white" {} }
    SubShader
    {
        Tags { "RenderType"="Opaque" }
        Pass
        {
            CGPROGRAM
            #pragma vertex vert
            #pragma fragment frag
            #include "UnityCG.cginc"
            sampler2D _MainTex;
            struct appdata { float4 vertex : POSITION; float2 uv : TEXCOORD0; };
            struct v2f { float4 pos : SV_POSITION; float2 uv : TEXCOORD0; };
            v2f vert(appdata v)
            {
                v2f o;
                float4 world = mul(unity_ObjectToWorld, v.vertex);
                world.xyz += (float3)(sin(_Time.y) * 0.1);
                o.pos = mul(UNITY_MATRIX_VP, world);
                o.uv = v.uv;
                return o;
            }
            fixed4 frag(v2f i) : SV_Target
            {
                fixed4 c = tex2D(_MainTex, i.uv);
                clip(c.a - 0.5);
                return c;
            }
            ENDCG
        }
        Pass
        {
            Tags { "LightMode"="ShadowCaster" }
            CGPROGRAM
            #pragma vertex vert_shadow
            #pragma fragment frag_shadow
            #pragma multi_compile_shadowcaster
            #include "UnityCG.cginc"
            struct appdata { float4 vertex : POSITION; };
            struct v2f { float4 pos : SV_POSITION; };
            v2f vert_shadow(appdata v)
            {
                v2f o;
                float4 world = mul(unity_ObjectToWorld, v.vertex);
                o.pos = UnityApplyLinearShadowBias(mul(UNITY_MATRIX_VP, world));
                return o;
            }
            float4 frag_shadow(v2f i) : SV_Target { return 0; }
            ENDCG
        }
    }
}
"""
# An error in the second (ShadowCaster) block, and one in the first block.
UNITY_BAD_SHADOW = UNITY_GOOD.replace("VP, world));", "VP, wrld));")
UNITY_BAD_MAIN = UNITY_GOOD.replace("o.uv = v.uv;", "o.uv = v.uvw;")
UNITY_NO_INCLUDE = UNITY_GOOD.replace('            #include "UnityCG.cginc"\n', "")

UNITY_CGINCLUDE = """Shader "Swaygen/Shared"
{
    CGINCLUDE
    float3 sway(float3 p) { return p + (float3)(sin(_Time.y + p.x) * 0.1); }
    ENDCG
    SubShader
    {
        Pass
        {
            CGPROGRAM
            #pragma vertex vert
            #pragma fragment frag
            float4 vert(float4 v : POSITION) : SV_POSITION
            {
                return mul(UNITY_MATRIX_VP, float4(sway(mul(unity_ObjectToWorld, v).xyz), 1));
            }
            fixed4 frag() : SV_Target { return 1; }
            ENDCG
        }
    }
}
"""

WGSL_GOOD = """struct VOut {
    @builtin(position) pos: vec4<f32>,
    @location(0) uv: vec2<f32>,
};
@group(0) @binding(0) var<uniform> u_time: vec4<f32>;

@vertex
fn vs_main(@location(0) p: vec3<f32>) -> VOut {
    var o: VOut;
    o.pos = vec4<f32>(p + vec3<f32>(sin(u_time.y)), 1.0);
    o.uv = p.xy;
    return o;
}

@fragment
fn fs_main(i: VOut) -> @location(0) vec4<f32> {
    return vec4<f32>(i.uv, 0.0, 1.0);
}
"""
WGSL_BAD_PARSE = WGSL_GOOD.replace("o.uv = p.xy;", "o.uv = q.xy;")  # line 11
WGSL_BAD_TYPE = WGSL_GOOD.replace("o.uv = p.xy;", "o.uv = p.xyz;")  # line 11
WGSL_ENTRIES = {"vertex": "vs_main", "fragment": "fs_main"}
HLSL_ENTRIES = {"vertex": "vert", "fragment": "frag"}


# Answers --version like a real tool, then does nothing useful.
FAKE_TOOL = """#!/bin/sh
if [ "$1" = "--version" ]; then echo "fake 1.0"; exit 0; fi
exit {exit_code}
"""


# --- helpers --------------------------------------------------------------------------------


def write(directory: Path, name: str, text: str) -> Path:
    path = directory / name
    path.write_text(text)
    return path


def glsl_job(tmp: Path, target: str, name: str, vert: str, frag: str) -> ValidationJob:
    files = {
        "vertex": write(tmp, f"{name}.vert", vert),
        "fragment": write(tmp, f"{name}.frag", frag),
    }
    return ValidationJob(target, files, label=name)


def module_job(tmp: Path, target: str, name: str, text: str, entries=None) -> ValidationJob:
    return ValidationJob(target, {"module": write(tmp, name, text)}, entries or {}, label=name)


def line_of(text: str, needle: str) -> int:
    return next(n for n, line in enumerate(text.splitlines(), 1) if needle in line)


def validators(result: JobResult) -> set[str]:
    return {check.validator for check in result.checks}


def errors(result: JobResult, validator: str | None = None) -> list[Finding]:
    return [
        f
        for f in result.findings
        if f.severity == "error" and (validator is None or f.validator == validator)
    ]


# --- toolchain ------------------------------------------------------------------------------


def test_check_toolchain_names_every_validator() -> None:
    options = {"godot_engine": "off"}  # the real Godot check: test_godot_*
    found = check_toolchain(options)
    assert set(found) == {v.name for t in REGISTRY for v in t.validators(options)}
    assert {"glslang-glsl", "mesa", "glslang-hlsl", "naga", "godot-fallback"} <= set(found)
    assert all(found.values())
    assert "spirv-val" in found["glslang-hlsl"]


def test_real_binaries_not_python_wrappers() -> None:
    for spec in (tools.GLSLANG, tools.SPIRV_VAL):
        tool = tools.find_tool(spec)
        assert tool.path.is_file()
        assert not tools._is_python_script(tool.path), tool.path


def test_missing_glslang_raises(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("SWAYGEN_GLSLANG", "/nonexistent/glslangValidator")
    job = glsl_job(tmp_path, "glsl100", "a", GLSL100_VERT, GLSL100_FRAG)
    with pytest.raises(ValidatorUnavailable, match="SWAYGEN_GLSLANG"):
        validate_jobs([job])
    with pytest.raises(ValidatorUnavailable):
        check_toolchain()


def test_broken_spirv_val_raises(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("SWAYGEN_SPIRV_VAL", "/bin/false")
    job = module_job(tmp_path, "hlsl", "a.hlsl", HLSL_GOOD, HLSL_ENTRIES)
    with pytest.raises(ValidatorUnavailable, match="spirv-val"):
        validate_jobs([job])


def test_env_override_to_cmeel_binary_runs(monkeypatch: pytest.MonkeyPatch) -> None:
    real = tools.find_tool(tools.GLSLANG).path
    monkeypatch.setenv("SWAYGEN_GLSLANG", str(real))
    tool = tools.find_tool(tools.GLSLANG)
    assert tool.path == real
    assert tool.run(["--version"]).returncode == 0


def test_mesa_unavailable_raises(monkeypatch: pytest.MonkeyPatch) -> None:
    import moderngl

    def no_egl(**kwargs: object) -> None:
        raise moderngl.Error("eglGetDisplay failed")

    monkeypatch.setattr(mesa, "_ctx", None)
    monkeypatch.setattr(moderngl, "create_standalone_context", no_egl)
    with pytest.raises(ValidatorUnavailable, match="Mesa"):
        mesa.ensure_context()


def test_naga_unavailable_raises(monkeypatch: pytest.MonkeyPatch) -> None:
    import wgpu

    monkeypatch.setattr(naga, "_device", None)
    monkeypatch.setattr(wgpu.gpu, "request_adapter_sync", lambda **kwargs: None)
    with pytest.raises(ValidatorUnavailable, match="naga"):
        naga.ensure_device()


@pytest.mark.parametrize("exit_code", [0, 139], ids=["silent", "crash"])
def test_misbehaving_glslang_never_passes(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, exit_code: int
) -> None:
    fake = write(tmp_path, "fake-glslang", FAKE_TOOL.format(exit_code=exit_code))
    fake.chmod(0o755)
    monkeypatch.setenv("SWAYGEN_GLSLANG", str(fake))
    jobs = [
        glsl_job(tmp_path, "glsl100", "g", GLSL100_VERT, GLSL100_FRAG),
        module_job(tmp_path, "hlsl", "h.hlsl", HLSL_GOOD, HLSL_ENTRIES),
        module_job(tmp_path, "unity", "u.shader", UNITY_GOOD),
    ]
    results = validate_jobs(jobs)
    for result in results:
        assert not result.ok
        assert all(not c.ok for c in result.checks if c.validator.startswith("glslang"))
        assert errors(result)


def test_bad_job_is_a_value_error(tmp_path: Path) -> None:
    with pytest.raises(ValueError):
        validate_jobs([ValidationJob("glsl100", {"module": tmp_path / "x"})])
    with pytest.raises(ValueError):
        validate_jobs([ValidationJob("hlsl", {"module": tmp_path / "x"})])  # no entries
    with pytest.raises(ValueError):
        validate_jobs([ValidationJob("metal", {"module": tmp_path / "x"})])


# --- GLSL ES --------------------------------------------------------------------------------


def test_glsl_good_pairs_pass_all_three_validators(tmp_path: Path) -> None:
    jobs = [
        glsl_job(tmp_path, "glsl100", "es100", GLSL100_VERT, GLSL100_FRAG),
        glsl_job(tmp_path, "glsl300es", "es300", GLSL300_VERT, GLSL300_FRAG),
    ]
    for result in validate_jobs(jobs):
        assert result.ok, result.findings
        assert validators(result) == {"glslang", "mesa"}
        assert len(result.checks) == 3  # glslang on each file, one Mesa program (it links)


def test_glsl_undeclared_identifier(tmp_path: Path) -> None:
    good = glsl_job(tmp_path, "glsl100", "good", GLSL100_VERT, GLSL100_FRAG)
    bad = glsl_job(tmp_path, "glsl100", "bad", GLSL100_VERT, GLSL100_FRAG_UNDECLARED)
    bad3 = glsl_job(tmp_path, "glsl300es", "bad3", GLSL300_VERT_UNDECLARED, GLSL300_FRAG)
    ok_result, bad_result, bad3_result = validate_jobs([good, bad, bad3])  # one batch for all
    assert ok_result.ok
    assert not bad_result.ok
    frag = bad.files["fragment"]
    for validator in ("glslang", "mesa"):
        found = errors(bad_result, validator)
        assert found and all(f.file == frag for f in found), found
        assert found[0].line == 5
    assert "missing_value" in errors(bad_result, "glslang")[0].message
    assert errors(bad_result, "mesa")[0].column is not None
    glslang_checks = [c for c in bad_result.checks if c.validator == "glslang"]
    assert [c.ok for c in glslang_checks] == [True, False]  # vertex fine, fragment not
    vert = bad3.files["vertex"]
    assert [(f.file, f.line) for f in errors(bad3_result, "glslang")][:1] == [(vert, 6)]


# Errors only a link finds. glslang -l (no longer run) caught the first five; Mesa, which links
# every pair, catches all of them (measured with glslang 13.1.1 and Mesa llvmpipe).
LINK_ONLY = {
    "varying type": (
        GLSL100_VERT,
        GLSL100_FRAG_VEC3,
        "vertex shader output `v_uv' declared as type `vec2', but fragment shader input "
        "declared as type `vec3'",
    ),
    "uniform type": (
        GLSL100_VERT,
        GLSL100_FRAG.replace(
            "varying vec2 v_uv;", "varying vec2 v_uv;\nuniform vec2 u_time;"
        ).replace("vec4(v_uv, 0.0", "vec4(v_uv + u_time, 0.0"),
        "uniform `u_time' declared as type `vec2' and type `float'",
    ),
    "uniform precision": (
        GLSL100_VERT.replace("uniform float u_time;", "uniform highp float u_time;"),
        GLSL100_FRAG.replace(
            "varying vec2 v_uv;", "varying vec2 v_uv;\nuniform mediump float u_time;"
        ).replace("0.0, 1.0", "u_time, 1.0"),
        "declarations for uniform `u_time` have mismatching precision qualifiers",
    ),
    "in type 300": (
        GLSL300_VERT,
        GLSL300_FRAG.replace("in vec2 v_uv;", "in vec3 v_uv;").replace("v_uv, 0.0", "v_uv"),
        "vertex shader output `v_uv' declared as type `vec2', but fragment shader input "
        "declared as type `vec3'",
    ),
    "uniform block 300": (
        GLSL300_VERT.replace("uniform mat4 u_mvp;", "uniform B { mat4 u_mvp; };"),
        GLSL300_FRAG.replace("in vec2 v_uv;", "in vec2 v_uv;\nuniform B { vec4 u_mvp; };").replace(
            "0.0, 1.0", "u_mvp.x, 1.0"
        ),
        "uniform `u_mvp' declared as type `vec4' and type `mat4'",
    ),
    "unwritten input 300": (
        GLSL300_VERT,
        GLSL300_FRAG.replace("in vec2 v_uv;", "in vec2 v_uv;\nin float v_extra;").replace(
            "0.0, 1.0", "v_extra, 1.0"
        ),
        "fragment shader input `v_extra' has no matching output in the previous stage",
    ),
    "interpolation 300": (
        GLSL300_VERT.replace("out vec2 v_uv", "flat out vec2 v_uv"),
        GLSL300_FRAG,
        "vertex shader output `v_uv' specifies flat interpolation qualifier, but fragment "
        "shader input specifies no interpolation qualifier",
    ),
}


@pytest.mark.parametrize("case", list(LINK_ONLY))
def test_glsl_link_only_errors_are_caught_by_mesa(tmp_path: Path, case: str) -> None:
    vert, frag, message = LINK_ONLY[case]
    target = "glsl300es" if "300" in case else "glsl100"
    (result,) = validate_jobs([glsl_job(tmp_path, target, "pair", vert, frag)])
    assert not result.ok
    assert [(c.validator, c.ok) for c in result.checks] == [
        ("glslang", True),
        ("glslang", True),
        ("mesa", False),
    ]
    assert [f.message for f in errors(result, "mesa")] == [message]


def test_glsl_files_with_any_names(tmp_path: Path) -> None:
    # Stage comes from the job, not the extension; odd characters in names are fine.
    odd = tmp_path / "dir with spaces"
    odd.mkdir()
    files = {
        "vertex": write(odd, "v:1.glsl", GLSL100_VERT),
        "fragment": write(odd, "f 1.txt", GLSL100_FRAG_UNDECLARED),
    }
    (result,) = validate_jobs([ValidationJob("glsl100", files)])
    assert not result.ok
    assert {(f.file, f.line) for f in errors(result, "glslang")} == {(files["fragment"], 5)}


def test_missing_source_file_fails(tmp_path: Path) -> None:
    files = {"vertex": write(tmp_path, "a.vert", GLSL100_VERT), "fragment": tmp_path / "no.frag"}
    (result,) = validate_jobs([ValidationJob("glsl100", files)])
    assert not result.ok
    assert errors(result)[0].file == files["fragment"]


# --- HLSL -----------------------------------------------------------------------------------


def test_hlsl_good(tmp_path: Path) -> None:
    (result,) = validate_jobs([module_job(tmp_path, "hlsl", "good.hlsl", HLSL_GOOD, HLSL_ENTRIES)])
    assert result.ok, result.findings
    # both stages compiled (and linked) in one glslang run, then spirv-val on each stage
    assert [c.validator for c in result.checks] == ["glslang", "spirv-val", "spirv-val"]


def test_hlsl_bad(tmp_path: Path) -> None:
    job = module_job(tmp_path, "hlsl", "bad.hlsl", HLSL_BAD, HLSL_ENTRIES)
    (result,) = validate_jobs([job])
    assert not result.ok
    found = errors(result, "glslang")
    assert found[0].file == job.files["module"]
    assert found[0].line == line_of(HLSL_BAD, "undeclared_gain") == 19
    assert "undeclared_gain" in found[0].message


def test_hlsl_missing_entry_point_is_an_error(tmp_path: Path) -> None:
    entries = {"vertex": "vert", "fragment": "no_such_frag"}
    (result,) = validate_jobs([module_job(tmp_path, "hlsl", "a.hlsl", HLSL_GOOD, entries)])
    assert not result.ok
    assert any("no_such_frag" in f.message for f in errors(result, "glslang"))


def test_hlsl_spirv_val_runs_on_each_entry(tmp_path: Path) -> None:
    jobs = [module_job(tmp_path, "hlsl", f"m{i}.hlsl", HLSL_GOOD, HLSL_ENTRIES) for i in range(3)]
    results = validate_jobs(jobs, jobs_n=2)
    assert all(r.ok for r in results)
    assert all(sum(c.validator == "spirv-val" for c in r.checks) == 2 for r in results)
    assert not list(tmp_path.glob("*.spv"))  # temporary SPIR-V never lands next to sources


# --- Unity ----------------------------------------------------------------------------------


def test_unity_good_two_passes(tmp_path: Path) -> None:
    (result,) = validate_jobs([module_job(tmp_path, "unity", "good.shader", UNITY_GOOD)])
    assert result.ok, result.findings
    # two blocks, each compiled once (both entry points), each entry point validated
    assert [c.validator for c in result.checks].count("glslang") == 2
    assert [c.validator for c in result.checks].count("spirv-val") == 4


@pytest.mark.parametrize(
    ("text", "needle"),
    [(UNITY_BAD_SHADOW, "wrld"), (UNITY_BAD_MAIN, "v.uvw")],
    ids=["shadowcaster-pass", "main-pass"],
)
def test_unity_bad_reports_shader_lines(tmp_path: Path, text: str, needle: str) -> None:
    job = module_job(tmp_path, "unity", "bad.shader", text)
    (result,) = validate_jobs([job])
    assert not result.ok
    found = errors(result, "glslang")
    assert found and all(f.file == job.files["module"] for f in found), found
    assert found[0].line == line_of(text, needle)


def test_unity_without_unitycg_include_fails(tmp_path: Path) -> None:
    (result,) = validate_jobs([module_job(tmp_path, "unity", "a.shader", UNITY_NO_INCLUDE)])
    assert not result.ok
    assert any("UnityApplyLinearShadowBias" in f.message for f in errors(result))


def test_unity_cginclude_and_builtin_variables(tmp_path: Path) -> None:
    (result,) = validate_jobs([module_job(tmp_path, "unity", "a.shader", UNITY_CGINCLUDE)])
    assert result.ok, result.findings
    bad_text = UNITY_CGINCLUDE.replace("p.x)", "p.w)")  # float3 has no .w: error in CGINCLUDE
    (bad,) = validate_jobs([module_job(tmp_path, "unity", "b.shader", bad_text)])
    assert not bad.ok
    assert errors(bad, "glslang")[0].line == line_of(bad_text, "p.w")


def test_unity_structure_problems(tmp_path: Path) -> None:
    no_blocks = module_job(tmp_path, "unity", "a.shader", 'Shader "X" { SubShader { Pass { } } }')
    no_pragma = module_job(
        tmp_path, "unity", "b.shader", UNITY_GOOD.replace("#pragma fragment frag\n", "\n")
    )
    unterminated = module_job(tmp_path, "unity", "c.shader", UNITY_GOOD.rsplit("ENDCG", 1)[0])
    results = validate_jobs([no_blocks, no_pragma, unterminated])
    for result in results:
        assert not result.ok
        assert "shaderlab" in validators(result)


def test_unity_line_directives_keep_columns() -> None:
    found = unity.extract_blocks("a\n  CGPROGRAM x\nfoo ENDCG\n")
    (block,) = found.programs
    assert block.first_line == 2
    assert block.lines == (" " * 12 + "x", "foo ")  # x stays in column 13


# --- WGSL -----------------------------------------------------------------------------------


def test_wgsl_good(tmp_path: Path) -> None:
    (result,) = validate_jobs([module_job(tmp_path, "wgsl", "a.wgsl", WGSL_GOOD, WGSL_ENTRIES)])
    assert result.ok, result.findings
    assert validators(result) == {"naga"}


@pytest.mark.parametrize("text", [WGSL_BAD_PARSE, WGSL_BAD_TYPE], ids=["parse", "type"])
def test_wgsl_bad(tmp_path: Path, text: str) -> None:
    job = module_job(tmp_path, "wgsl", "bad.wgsl", text, WGSL_ENTRIES)
    (result,) = validate_jobs([job])
    assert not result.ok
    (finding,) = errors(result, "naga")
    assert finding.file == job.files["module"]
    assert finding.line == 11
    assert finding.column is not None and finding.column > 1


def test_wgsl_missing_entry_point(tmp_path: Path) -> None:
    entries = {"vertex": "vs_main", "fragment": "fs_other"}
    (result,) = validate_jobs([module_job(tmp_path, "wgsl", "a.wgsl", WGSL_GOOD, entries)])
    assert not result.ok
    assert "fs_other" in errors(result, "naga")[0].message


# --- everything at once ---------------------------------------------------------------------


def test_mixed_jobs_keep_order_and_report_progress(tmp_path: Path) -> None:
    jobs = [
        module_job(tmp_path, "wgsl", "a.wgsl", WGSL_GOOD, WGSL_ENTRIES),
        glsl_job(tmp_path, "glsl100", "g", GLSL100_VERT, GLSL100_FRAG),
        module_job(tmp_path, "unity", "u.shader", UNITY_GOOD),
        module_job(tmp_path, "hlsl", "h.hlsl", HLSL_BAD, HLSL_ENTRIES),
        glsl_job(tmp_path, "glsl300es", "g3", GLSL300_VERT, GLSL300_FRAG),
    ]
    calls: list[tuple[int, int]] = []
    results = validate_jobs(jobs, jobs_n=2, progress=lambda *args: calls.append(args))
    assert [r.job for r in results] == jobs
    assert [r.ok for r in results] == [True, True, True, False, True]
    assert calls == [(done, len(jobs)) for done in range(1, len(jobs) + 1)]  # one call per job


def test_no_jobs() -> None:
    assert validate_jobs([]) == []


def test_validate_jobs_is_the_api_s_and_the_old_name_says_where_it_went() -> None:
    import swaygen
    import swaygen.validate

    assert swaygen.validate_jobs is validate_jobs
    with pytest.raises(AttributeError, match=r"swaygen\.validate\.validate_jobs is now swaygen"):
        swaygen.validate.validate_jobs  # noqa: B018
