"""The target registry: each target is one unit; names and limits are per target."""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

from swaygen import validate_jobs
from swaygen.back import keywords as keyword_lists
from swaygen.back.keywords import families
from swaygen.back.target import RENAMED_PREFIX
from swaygen.compiler import compile_file
from swaygen.diagnostics import SwayError
from swaygen.ir.expressions import VERTEX_TYPES
from swaygen.ir.names import reserved_reason
from swaygen.targets import REGISTRY, TARGET_NAMES, markdown_table
from swaygen.validate import ValidationJob

ROOT = Path(__file__).resolve().parent.parent

# Words the effect language itself cannot take as a value name (`sum NAME in ...`), and its
# vertex values (a parameter of that name is a duplicate).
SWAY_VALUE_KEYWORDS = {"sum", *VERTEX_TYPES}  # names the language itself defines
LEGAL = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
# Parameters per effect: as many as a target's vertex uniform vectors hold beside its matrices
# (glsl100: 128), at most MOST_PER_EFFECT: Godot's compiler, the slowest check here, takes 20 s
# for 400 of them in 4 files of 100, 45 s in one file and 72 s in 16 files of 25 (measured).
MOST_PER_EFFECT = 100


def _per_effect(t) -> int:
    vectors = t.limits.vertex_uniform_vectors
    return MOST_PER_EFFECT if vectors is None else min(MOST_PER_EFFECT, vectors - 16)


def _family_words() -> list[str]:
    """Every word of every family list (and a sample of each family's patterns), and every
    target's own generated names: the ones a user may write as a name."""
    words: set[str] = set()
    for family in families():
        words |= family.words | set(family.pattern_examples)
    for t in REGISTRY:
        words |= t.keywords | t.generated_names
    return sorted(
        w
        for w in words
        if LEGAL.match(w) and w not in SWAY_VALUE_KEYWORDS and reserved_reason(w) is None
    )


def _balanced_sum(terms: list[str]) -> str:
    """`a + b + c + d` as `((a + b) + (c + d))`: an expression tree of logarithmic depth (a
    chain of hundreds of terms is slow for Godot's and ANGLE's compilers, and too deep for some)."""
    if len(terms) == 1:
        return terms[0]
    half = len(terms) // 2
    return f"({_balanced_sum(terms[:half])} + {_balanced_sum(terms[half:])})"


def _words_effect(path: Path, name: str, words: list[str], kind: str) -> Path:
    """An effect whose parameters (or inputs) are `words`, all read by the displacement."""
    if kind == "param":
        decls = "\n".join(f"  param {w}: float = 1" for w in words)
    else:
        decls = "\n".join(f"  input {w}: float" for w in words)
    path.write_text(
        f"effect {name} {{\n{decls}\n  variants {{ alpha: discard }}\n"
        f"  displace = world * {_balanced_sum(words)} * 0.001\n}}\n"
    )
    return path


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
        assert (ROOT / "src/swaygen/targets" / t.template_folder / "templates").is_dir()
        assert t.validators({}), f"{t.name} has no validator"
        suffixes = t.suffixes
        assert len(set(suffixes)) == len(suffixes)
    every = [s for t in REGISTRY for s in t.suffixes]
    assert len(every) == len(set(every)), "two targets would write the same file"


def test_every_family_word_builds_and_validates_on_every_target(tmp_path):
    """Every word of every family list, as a parameter name and as an input name, on every
    target: the namer renames what a target reserves, and the real validators pass it all."""
    words = _family_words()
    assert "textureGather" in words  # glslang predeclares it for `#version 300 es`
    assert len(words) > 1000  # the union of the families' lists, not a handful
    groups: dict[int, list[str]] = {}  # effect size -> targets
    for t in REGISTRY:
        groups.setdefault(_per_effect(t), []).append(t.name)
    sources = []  # (source, targets)
    for size, targets in groups.items():
        for kind in ("param", "input"):
            for i in range(0, len(words), size):
                name = f"{kind}{size}_{i // size}"
                src = _words_effect(tmp_path / f"{name}.sway", name, words[i : i + size], kind)
                sources.append((src, targets))
    jobs = []
    for src, targets in sources:
        (ce,) = compile_file(src, targets)
        (cv,) = ce.variants
        assert list(cv.files) == targets, cv.omitted
        for t in (REGISTRY[name] for name in targets):
            for u in (u for u in ce.effect.uniforms if u.kind in ("param", "input")):
                binding = ce.bindings[t.name][u.name]
                if binding.name is None:  # supplied by the engine
                    continue
                *preferred, last = t.name_candidates(u)
                free = [c for c in preferred if not t.is_reserved(c)]
                assert binding.name in (t.conventional_name(u), *free, last)
                assert not t.is_reserved(binding.name) or binding.name == t.conventional_name(u)
                # the plain targets keep a free name as written (an engine's own convention
                # aside: Godot names a per-frame input's global by its semantic)
                if t.scope == "variant" and binding.name != t.conventional_name(u):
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
    assert len(results) == sum(len(targets) for _, targets in sources)
    failed = [
        (r.job.target, r.job.label, [str(f) for f in r.findings][:3]) for r in results if not r.ok
    ]
    assert not failed


def test_texture_gather_is_renamed_where_glsl_declares_it():
    """glslang predeclares textureGather for GLSL ES 3.00 (a uniform of that name is a
    "redefinition"): every GLSL-family target renames it, the others keep it."""
    src = "effect e { param textureGather: float = 1\n displace = vec3(textureGather) }"
    (ce,) = compile_file("e.sway", text=src)
    names = {t: ce.bindings[t]["textureGather"].name for t in TARGET_NAMES}
    glsl_family = {t.name for t in REGISTRY if t.keywords >= keyword_lists.glsl.WORDS}
    assert glsl_family >= {"glsl100", "glsl300es", "three", "godot"}
    for t in REGISTRY:
        if t.name in glsl_family:
            assert names[t.name] == "textureGather_"
        elif t.scope == "variant":
            assert names[t.name] == "textureGather"
    cv = ce.variants[0]
    assert "uniform highp float textureGather_;" in cv.files["glsl300es"]["vertex"][1]


def test_the_targets_of_a_family_share_its_whole_list():
    """Each family's list (words and patterns) is reserved whole by every target of the family."""

    def takers(words) -> set[str]:
        return {t.name for t in REGISTRY if all(t.is_reserved(w) for w in words)}

    full = {f.name: takers(f.words | set(f.pattern_examples)) for f in families()}
    assert full["glsl"] >= {"glsl100", "glsl300es", "three", "godot"}
    assert full["three"] >= {"three"}
    assert full["godot"] >= {"godot"}
    assert full["hlsl"] >= {"hlsl", "unity", "urp"}
    assert full["unity"] >= {"unity", "urp"}
    # WGSL reads uniforms as struct members: its keywords, reserved words and types collide,
    # its predeclared functions cannot.
    wgsl = keyword_lists.wgsl
    assert takers(wgsl.MEMBER_RESERVED | set(wgsl.FAMILY.pattern_examples)) >= {"wgsl"}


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


PLUGIN = '''
from swaygen.back.target import Output
from swaygen.targets.glsl import GLSL300ES, GLSLTarget


class Demo(GLSL300ES):
    """A third-party target: GLSL ES 3.00 under its own name, suffixes and template folder."""

    name = "demo"
    description = "a target registered by entry point"
    template_folder = "demo"
    template_imports = (GLSLTarget,)
    outputs = (
        Output("vertex", "vertex.glsl.j2", ".demo.vert"),
        Output("fragment", "fragment.glsl.j2", ".demo.frag"),
    )


TARGETS = (Demo(),)
'''


def test_a_third_party_target_registers_by_entry_point(tmp_path):
    """A distribution that declares the `swaygen.targets` entry-point group adds its targets
    after the built-in ones: listed, built from its own templates, validated."""
    import shutil
    import subprocess
    import sys

    from swaygen.targets import GROUP

    site = tmp_path / "site"
    (site / "sway_demo_plugin").mkdir(parents=True)
    (site / "sway_demo_plugin" / "__init__.py").write_text(PLUGIN)
    # its templates: the GLSL target's, copied into the plugin's package
    shutil.copytree(REGISTRY["glsl300es"].template_dir, site / "sway_demo_plugin" / "templates")
    dist = site / "sway_demo_plugin-1.0.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: sway-demo-plugin\nVersion: 1.0\n")
    (dist / "entry_points.txt").write_text(f"[{GROUP}]\ndemo = sway_demo_plugin\n")
    env = {"PYTHONPATH": str(site), "PATH": os.environ["PATH"], "HOME": os.environ["HOME"]}

    def swaygen(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run(
            [sys.executable, "-m", "swaygen", *args],
            cwd=tmp_path,
            env=env,
            capture_output=True,
            text=True,
            check=False,
        )

    listed = swaygen("targets", "--markdown")
    assert listed.returncode == 0, listed.stderr
    assert listed.stdout.splitlines()[-1].startswith("| `demo` |")
    source = ROOT / "spec" / "thesis" / "wind.sway"
    built = swaygen("build", "-t", "demo", "-t", "glsl300es", "-o", "out", str(source))
    assert built.returncode == 0, built.stdout + built.stderr
    for stage, suffix in (("vert", "vertex"), ("frag", "fragment")):
        ours = (tmp_path / "out" / "wind" / f"wind_blend.demo.{stage}").read_text()
        assert ours == (tmp_path / "out" / "wind" / f"wind_blend.gles300.{stage}").read_text(), (
            suffix
        )
    manifest = (tmp_path / "out" / "wind" / "manifest.json").read_text()
    assert '"demo"' in manifest
    # Editing the plugin's template rebuilds what it made (the cache fingerprints its code
    # and templates as it does swaygen's own); the built-in target's files stay as they were.
    vertex = site / "sway_demo_plugin" / "templates" / "vertex.glsl.j2"
    vertex.write_text(vertex.read_text() + "// edited by the plugin's author\n")
    again = swaygen("build", "-t", "demo", "-t", "glsl300es", "-o", "out", str(source))
    assert again.returncode == 0, again.stdout + again.stderr
    ours = (tmp_path / "out" / "wind" / "wind_blend.demo.vert").read_text()
    assert ours.endswith("// edited by the plugin's author\n")


def test_no_entry_point_group_no_metadata_import(monkeypatch):
    """Without a distribution that declares the group, the registry never imports
    importlib.metadata (tens of modules the no-change build does without)."""
    import swaygen.targets as targets

    monkeypatch.setattr(targets, "_group_declared", lambda: False)

    def refuse(*args, **kwargs):
        raise AssertionError("entry_points() read without a declared group")

    monkeypatch.setattr("importlib.metadata.entry_points", refuse)
    assert targets._load().names() == TARGET_NAMES


def test_every_target_says_how_verify_runs_it_or_why_not(monkeypatch):
    """verify iterates the registry: a target without a runner is a note, never skipped
    silently (the base class's answer is a reason)."""
    from swaygen.back.target import Output, Target, VerifyRunner
    from swaygen.verify.engine import split_runnable

    for t in REGISTRY:
        runner = t.verify_runner()
        assert isinstance(runner, VerifyRunner) or (isinstance(runner, str) and runner), t.name

    class Bare(Target):
        name = "bare"
        description = "a target with no verify runner"
        template_folder = "bare"
        outputs = (Output("module", "bare.j2", ".bare"),)
        entry_points = {}

    monkeypatch.setitem(REGISTRY.targets, "bare", Bare())
    run, not_run = split_runnable([*TARGET_NAMES, "bare"])
    assert "bare" in not_run and "verify_runner" in not_run["bare"]
    assert set(run) | set(not_run) == {*TARGET_NAMES, "bare"}


def test_every_validator_describes_the_tools_its_findings_name():
    """SARIF's rule descriptions come from the validators themselves (Validator.tools)."""
    from swaygen.report import tool_descriptions

    described = tool_descriptions()
    for t in REGISTRY:
        for v in t.all_validators():
            assert v.tools, f"{t.name}: {v.name} describes no tool"
            assert set(v.tools) <= set(described)
    assert {"swaygen", "input"} <= set(described)
