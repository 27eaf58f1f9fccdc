"""The target registry: each target is one unit; names and limits are per target."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from swaygen.back.target import RENAMED_PREFIX
from swaygen.compiler import compile_file
from swaygen.diagnostics import SwayError
from swaygen.ir.expressions import VERTEX_TYPES
from swaygen.ir.names import reserved_reason
from swaygen.targets import REGISTRY, TARGET_NAMES, markdown_table
from swaygen.validate import ValidationJob, validate_jobs

ROOT = Path(__file__).resolve().parent.parent

# Words the effect language itself cannot take as a value name (`sum NAME in ...`), and its
# vertex values (a parameter of that name is a duplicate).
SWAY_VALUE_KEYWORDS = {"sum", *VERTEX_TYPES}  # names the language itself defines
# Names matched by a target's patterns rather than listed: a sample of each family.
PATTERN_SAMPLES = """float3x3 min16float2 RWTexture2DArray gl_Position gl_x uvec2 dmat2x3 mat3
    sampler2DArray image2D vec3f mat4x4h texture_2d texture_depth_2d UNITY_MATRIX_VP
    SHADOWS_DEPTH V2F_SHADOW_CASTER unity_ObjectToWorld UnityObjectToClipPos tex2Dlod
    TIME VERTEX MODEL_MATRIX hint_range filter_linear repeat_enable""".split()


def _reserved_words() -> list[str]:
    words = set(PATTERN_SAMPLES)
    for t in REGISTRY:
        words |= t.keywords | t.generated_names
    legal = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
    return sorted(
        w
        for w in words
        if legal.match(w) and w not in SWAY_VALUE_KEYWORDS and reserved_reason(w) is None
    )


def test_readme_target_table_is_the_registry():
    readme = (ROOT / "README.md").read_text("utf-8")
    begin, end = "<!-- targets:begin -->\n", "<!-- targets:end -->"
    shown = readme[readme.index(begin) + len(begin) : readme.index(end)]
    assert shown == markdown_table(), "regenerate it with `swaygen targets --markdown`"


def test_every_target_is_one_registered_unit():
    assert TARGET_NAMES == tuple(t.name for t in REGISTRY)
    for t in REGISTRY:
        # an effect-scoped target's entry points are in its files (Unity's #pragma lines)
        assert t.outputs and (t.entry_points or t.scope == "effect") and t.description
        assert (ROOT / "templates" / t.template_folder).is_dir()
        assert t.validators({}), f"{t.name} has no validator"
        suffixes = t.suffixes
        assert len(set(suffixes)) == len(suffixes)
    every = [s for t in REGISTRY for s in t.suffixes]
    assert len(every) == len(set(every)), "two targets would write the same file"


def test_every_reserved_word_of_every_target_builds_and_validates(tmp_path):
    words = _reserved_words()
    assert len(words) > 500  # the union of the targets' lists, not a handful
    sources = []
    for n, start in enumerate(range(0, len(words), 100)):
        chunk = words[start : start + 100]
        decls = "\n".join(f"  param {w}: float = 1" for w in chunk)
        lets = []
        for k in range(0, len(chunk), 20):
            lets.append(f"  let s{k} = " + " + ".join(chunk[k : k + 20]) + ";")
        total = " + ".join(f"s{k}" for k in range(0, len(chunk), 20))
        src = tmp_path / f"words{n}.sway"
        src.write_text(
            f"effect words{n} {{\n{decls}\n"
            + "\n".join(lets)
            + f"\n  variants {{ alpha: discard }}\n  displace = world * ({total}) * 0.001\n}}\n"
        )
        sources.append(src)
    jobs = []
    for src in sources:
        (ce,) = compile_file(src)
        (cv,) = ce.variants
        assert list(cv.files) == list(TARGET_NAMES), cv.omitted
        for t in REGISTRY:
            for u in (u for u in ce.effect.uniforms if u.kind == "param"):
                binding = ce.bindings[t.name][u.name]
                *preferred, last = t.name_candidates(u)
                free = [c for c in preferred if not t.is_reserved(c)]
                assert binding.name in (t.conventional_name(u), *free, last)
                assert not t.is_reserved(binding.name) or binding.name == t.conventional_name(u)
                if t.scope == "variant":  # the plain targets keep a free name as written
                    assert binding.name == u.name or t.is_reserved(u.name)
                    assert binding.name in (u.name, f"{u.name}_", RENAMED_PREFIX + u.name)
            files = {}
            for key, (fname, text) in cv.files[t.name].items():
                path = tmp_path / t.name / fname
                path.parent.mkdir(exist_ok=True)
                path.write_text(text)
                files[key] = path
            entries = {k: v for k, v in t.entry_points.items() if k in ("vertex", "fragment")}
            jobs.append(ValidationJob(t.name, files, entries, cv.name))
    results = validate_jobs(jobs)
    failed = [
        (r.job.target, r.job.label, [str(f) for f in r.findings][:3]) for r in results if not r.ok
    ]
    assert not failed


def test_a_renamed_parameter_is_bound_by_its_target_name():
    src = "effect e { param sample: float = 1 in [0, 2]\n displace = vec3(sample) }"
    (ce,) = compile_file("e.sway", text=src)
    variant = ce.manifest()["variants"][0]
    (u,) = [u for u in variant["uniforms"] if u["name"] == "sample"]
    # Unity's targets name material properties the Unity way; the others rename reserved names
    unity_style = {"unity": "_Sample", "urp": "_Sample"}
    assert u["bind"] == {
        t.name: unity_style.get(t.name) or ("sample_" if t.is_reserved("sample") else "sample")
        for t in REGISTRY
    }
    assert u["bind"]["hlsl"] == u["bind"]["glsl300es"] == "sample_"  # HLSL, GLSL ES 3.00 words
    assert u["bind"]["wgsl"] == "sample"  # free in WGSL
    cv = ce.variants[0]
    assert "uniform highp float sample_;" in cv.files["glsl300es"]["vertex"][1]
    assert "    sample: f32," in cv.files["wgsl"]["module"][1]
    assert '_Sample ("sample", Range(0, 2)) = 1' in cv.files["unity"]["module"][1]


def test_renaming_never_collides_with_another_parameter():
    src = "effect e { param sample: float = 1\n param sample_: float = 2\n displace = vec3(sample * sample_) }"
    (ce,) = compile_file("e.sway", text=src)
    names = {u: ce.bindings["hlsl"][u].name for u in ("sample", "sample_")}
    assert names == {"sample": RENAMED_PREFIX + "sample", "sample_": "sample_"}


SIXTY_FOUR = """
effect crowd {
  input time: float @time
  input player_position: vec4[players] @player_position
  input player_movement: vec4[players] @player_movement
  variants { alpha: discard  players: 1, 16, 64 }
  displace = sum i in players { player_movement[i].xyz * sin(time) * 0.01 }
}
"""


def test_a_limit_applies_to_its_own_target_only(tmp_path):
    src = tmp_path / "crowd.sway"
    src.write_text(SIXTY_FOUR)
    (ce,) = compile_file(src)
    by_name = {cv.name: cv for cv in ce.variants}
    assert set(by_name) == {"crowd_discard_p1", "crowd_discard_p16", "crowd_discard_p64"}
    p64 = by_name["crowd_discard_p64"]
    assert list(p64.files) == [t for t in TARGET_NAMES if t != "glsl100"]
    # 2 matrices, time, 2 x 64 array elements
    assert p64.omitted == {"glsl100": "needs 137 vec4 vertex uniforms; GLSL ES 1.00 guarantees 128"}
    assert all(
        list(by_name[n].files) == list(TARGET_NAMES)
        for n in ("crowd_discard_p1", "crowd_discard_p16")
    )
    (warning,) = [w for w in ce.warnings if "leaves out" in w.message]
    assert warning.severity == "warning"
    assert warning.message == "target glsl100 leaves out 1 variant(s): crowd_discard_p64"
    assert warning.span.line == 6
    manifest = {v["name"]: v for v in ce.manifest()["variants"]}
    assert manifest["crowd_discard_p64"]["targets"] == list(p64.files)
    assert manifest["crowd_discard_p64"]["omitted"] == p64.omitted
    assert "omitted" not in manifest["crowd_discard_p16"]


def test_the_build_validates_a_variant_omitted_by_one_target(tmp_path, monkeypatch):
    from swaygen.project.build import build
    from swaygen.project.jobs import validation_jobs

    monkeypatch.chdir(tmp_path)
    (tmp_path / "crowd.sway").write_text(SIXTY_FOUR)
    result = build([Path("crowd.sway")], out_dir=Path("out"))
    assert not result.failures
    [warnings] = result.warnings
    assert any("leaves out" in d.message for d in warnings.diagnostics)
    assert not (tmp_path / "out" / "crowd" / "crowd_discard_p64.gles100.vert").exists()
    assert (tmp_path / "out" / "crowd" / "crowd_discard_p64.gles300.vert").is_file()
    results = validate_jobs(validation_jobs(result.manifests))
    # 3 variants per variant-scoped target, less the omitted one; one job per effect-scoped
    per_variant = sum(1 for t in REGISTRY if t.scope == "variant")
    assert len(results) == 3 * per_variant - 1 + (len(TARGET_NAMES) - per_variant)
    assert all(r.ok for r in results), [str(f) for r in results for f in r.findings]


def test_an_unknown_target_is_a_clean_error():
    with pytest.raises(SwayError, match="unknown target `metal`"):
        compile_file("e.sway", targets=["metal"], text="effect e { displace = world * 0 }")


def test_the_wgsl_budget_is_per_bind_group_struct(tmp_path):
    # Axes stop at 64, so the interface is widened by hand. frame = view_projection 64 + 2
    # arrays of n vec4 + time (padded to 16): 65520 bytes at n = 2045, within WebGPU's
    # 65536-byte binding although all uniforms together (with material and object) are over
    # it; 65552 bytes at n = 2046: over.
    import dataclasses

    from swaygen.back.interface import variant_interface

    src = tmp_path / "crowd.sway"
    src.write_text(SIXTY_FOUR)
    (ce,) = compile_file(src, targets=["wgsl"])
    wgsl = REGISTRY["wgsl"]
    iface = variant_interface(ce.effect, ce.effect.variants()[0], ce.effect.displacement)

    def widened(n):
        uniforms = [dataclasses.replace(b, count=n) if b.count else b for b in iface.uniforms]
        return dataclasses.replace(iface, uniforms=uniforms)

    bindings = ce.bindings["wgsl"]
    groups = wgsl.layout(widened(2045), bindings)["groups"]
    assert [g["size"] for g in groups] == [65520, 32, 64]
    assert wgsl.over_budget(widened(2045), bindings) is None
    assert wgsl.over_budget(widened(2046), bindings) == (
        "needs 65552 bytes of uniforms; WebGPU's default uniform buffer binding allows 65536"
    )
