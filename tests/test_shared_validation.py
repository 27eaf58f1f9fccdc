"""Each distinct text validated once (validate/texts.py, validate/shared.py): which comments are
blind in each syntax, that files differing only in them are validated once in a run and share
a cache key across builds, and that the shared findings name each file at its own line."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from swaygen import validate_jobs
from swaygen.project.cache import BuildCache
from swaygen.validate import ValidationJob, glslang, mesa, texts
from swaygen.validate.texts import blind

VERT = """#version 300 es
// Generated for {name}. Do not edit.
in vec3 a_position;
uniform mat4 u_mvp;
out vec2 v_uv;
void main() {{
    v_uv = a_position.xy; // from a.sway:{line}:1
    gl_Position = u_mvp * vec4(a_position, 1.0);{error}
}}
"""
FRAG = """#version 300 es
// Generated for {name}. Do not edit.
precision mediump float;
in vec2 v_uv;
out vec4 frag_color;
void main() {{
    frag_color = vec4(v_uv, 0.0, 1.0);
}}
"""


# --- blind texts ------------------------------------------------------------------------------


def test_c_comments_are_blanked_keeping_lines_and_columns() -> None:
    text = '#version 300 es // x\n/* a\n b */ int i; /* c */ int j; // d\n#include "a//b"\n'
    assert blind(text, "c") == '#version 300 es\n\n      int i;         int j;\n#include "a//b"\n'


def test_a_directive_in_a_comment_is_a_comment_and_a_directive_is_kept() -> None:
    assert blind("// #line 5\n#line 7\n#pragma x // y\n", "c") == "\n#line 7\n#pragma x\n"


@pytest.mark.parametrize(
    "text",
    [
        "int a; // continued \\\nint b;\n",  # a backslash-newline continues the comment
        "int a; /* never closed\n",
        'int a; "never closed // x\n',
    ],
)
def test_an_uncertain_comment_end_keeps_the_text_whole(text: str) -> None:
    assert blind(text, "c") == text


def test_wgsl_block_comments_nest() -> None:
    assert blind("/* a /* b */ c */ x /* d */\n", "wgsl") == "                  x\n"
    assert blind("/* a /* b */ x\n", "wgsl") == "/* a /* b */ x\n"  # never closed


def test_godot_keeps_block_comments_its_line_scans_would_read() -> None:
    text = "shader_type spatial;\n/*\nuniform float x : hint_range(0, 1);\n*/ // note\n"
    assert (
        blind(text, "godot")
        == "shader_type spatial;\n/*\nuniform float x : hint_range(0, 1);\n*/\n"
    )


def test_shaderlab_keeps_comments_its_scan_or_unity_reads() -> None:
    text = (
        'Shader "a//b" {\n// plain\n// ENDHLSL\n// Tags {"LightMode"="X"}\n'
        "// UNITY_SHADER_NO_UPGRADE\n/* block */\n}\n"
    )
    assert blind(text, "shaderlab") == (
        'Shader "a//b" {\n\n// ENDHLSL\n// Tags {"LightMode"="X"}\n'
        "// UNITY_SHADER_NO_UPGRADE\n/* block */\n}\n"
    )


def test_no_syntax_keeps_everything() -> None:
    assert blind("const r = /\\/\\//; // x\n", "") == "const r = /\\/\\//; // x\n"


# --- one validation per distinct text ---------------------------------------------------------


def _job(tmp: Path, name: str, line: int, error: str = "") -> ValidationJob:
    files = {}
    for stage, text in (("vertex", VERT), ("fragment", FRAG)):
        path = tmp / f"{name}.{stage[:4]}"
        path.write_text(text.format(name=name, line=line, error=error))
        files[stage] = path
    return ValidationJob("glsl300es", files, label=name)


@pytest.fixture
def counted(monkeypatch: pytest.MonkeyPatch) -> dict[str, int]:
    """How many units glslang compiles and how many pairs Mesa links, counted at the calls."""
    counts = {"glslang": 0, "mesa": 0}
    compile_glsl, submit_pair = glslang.compile_glsl, mesa.submit_pair

    def counting_compile(units, *args):
        counts["glslang"] += len(units)
        return compile_glsl(units, *args)

    def counting_pair(*args):
        counts["mesa"] += 1
        return submit_pair(*args)

    monkeypatch.setattr(glslang, "compile_glsl", counting_compile)
    monkeypatch.setattr(mesa, "submit_pair", counting_pair)
    return counts


def test_files_differing_in_comments_are_validated_once(
    tmp_path: Path, counted: dict[str, int]
) -> None:
    jobs = [_job(tmp_path, f"v{i}", line=10 + i) for i in range(3)]
    results = validate_jobs(jobs)
    assert all(r.ok for r in results)
    assert counted == {"glslang": 2, "mesa": 1}  # 6 files, 3 pairs: 2 distinct texts, 1 pair
    for job, result in zip(jobs, results, strict=True):  # each job has its own checks
        assert [c.file for c in result.checks] == [
            job.files["vertex"],
            job.files["fragment"],
            job.files["vertex"],
        ]
        assert [c.validator for c in result.checks] == ["glslang", "glslang", "mesa"]


def test_comments_of_other_lengths_are_validated_once(
    tmp_path: Path, counted: dict[str, int]
) -> None:
    # the emitted files' header comments name the variant: grass_discard_p1, grass_blend_p16
    jobs = [_job(tmp_path, name, line) for name, line in (("a", 9), ("grass_blend_p16", 120))]
    assert all(r.ok for r in validate_jobs(jobs))
    assert counted == {"glslang": 2, "mesa": 1}


def test_a_shared_error_is_reported_in_each_file_at_its_line(
    tmp_path: Path, counted: dict[str, int]
) -> None:
    jobs = [_job(tmp_path, f"v{i}", line=10 + i, error=" undeclared;") for i in range(2)]
    results = validate_jobs(jobs)
    assert counted == {"glslang": 2, "mesa": 1}
    for job, result in zip(jobs, results, strict=True):
        assert not result.ok
        found = {(f.validator, f.file, f.line) for f in result.findings if f.severity == "error"}
        assert found == {("glslang", job.files["vertex"], 8), ("mesa", job.files["vertex"], 8)}
        # the sourcemap reads each file's own `// from` tags: file and line are each job's own
        assert all(str(jobs[0].files["vertex"]) not in f.message for f in result.findings[1:])


def test_different_code_is_validated_apart(tmp_path: Path, counted: dict[str, int]) -> None:
    jobs = [_job(tmp_path, "a", 1), _job(tmp_path, "b", 1, error=" float k = 1.0;")]
    assert all(r.ok for r in validate_jobs(jobs))
    assert counted == {"glslang": 3, "mesa": 2}  # the fragment stages are one text


def test_sharing_off_validates_every_file(
    tmp_path: Path, counted: dict[str, int], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(texts, "ENABLED", False)
    validate_jobs([_job(tmp_path, f"v{i}", line=i) for i in range(3)])
    assert counted == {"glslang": 6, "mesa": 3}


# --- once across builds -----------------------------------------------------------------------


def test_cache_key_is_blind_to_comments_per_syntax(tmp_path: Path) -> None:
    a, b = _job(tmp_path, "a", 1), _job(tmp_path, "b", 2)
    changed = _job(tmp_path, "c", 1, error=" float k = 1.0;")
    key = [BuildCache.job_key("glsl300es", {}, j.files, ["glslang"], "c") for j in (a, b, changed)]
    assert key[0] == key[1] != key[2]
    exact = [BuildCache.job_key("glsl300es", {}, j.files, ["glslang"], "") for j in (a, b)]
    assert exact[0] != exact[1]  # no syntax: only identical files share a key
    other = BuildCache.job_key("glsl300es", {}, a.files, ["glslang", "mesa"], "c")
    assert other != key[0]  # other validators: another verdict


def test_cache_key_of_an_including_text_names_no_folder(tmp_path: Path) -> None:
    # a --shard build writes into its own folder and merge keeps its keys for the full build's
    # folder: the key of a job whose text has an #include (URP's .urp.shader includes the graph,
    # which is one of the job's files) is the same in both folders (tests/test_shard.py checks
    # the merged cache against a full build's)
    keys = []
    for folder in ("full/grass", "shards/1/grass"):
        (tmp_path / folder).mkdir(parents=True)
        module, graph = tmp_path / folder / "grass.urp.shader", tmp_path / folder / "g.sway.hlsl"
        module.write_text(f'// built into {folder}\n#include "g.sway.hlsl"\n')
        graph.write_text("float3 displace() { return 0; }\n")
        files = {"module": module, "graph": graph}
        keys.append(BuildCache.job_key("urp", {}, files, ["glslang"], "shaderlab"))
    assert keys[0] == keys[1] is not None
    graph.write_text("float3 displace() { return 1; }\n")  # what it includes is in the key
    assert BuildCache.job_key("urp", {}, files, ["glslang"], "shaderlab") != keys[0]


def test_cache_key_of_a_fifo_is_none_without_waiting(tmp_path: Path) -> None:
    # the key reads the files through swaygen.bounded: a FIFO put where a shader was is
    # refused at once (open with no writer would block), and the job is validated, not cached
    a = _job(tmp_path, "a", 1)
    a.files["vertex"].unlink()
    os.mkfifo(a.files["vertex"])
    assert BuildCache.job_key("glsl300es", {}, a.files, ["glslang"], "c") is None
