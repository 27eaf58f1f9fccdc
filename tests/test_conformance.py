"""What every registered target must do, checked for each one (ids: the target names), so that
a new target is tested by registering it: its files for every variant, with its suffixes; the
same bytes from a second build; every file through its validators; complete manifest entries;
its reserved words renamed; `describe_files` as written; and `swaygen verify` runs it or says
why not.

One small effect, built once for all targets (and once more, in another process, for
determinism): parameters named after a sample of every target's reserved words, time, wind,
a player array, both alpha modes and two player counts.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner
from expected import effect_files, engine_files

import swaygen
from swaygen import validate_jobs
from swaygen.cli import main
from swaygen.compiler import compile_file
from swaygen.ir.expressions import VERTEX_TYPES
from swaygen.ir.names import reserved_reason
from swaygen.targets import REGISTRY, TARGET_NAMES
from swaygen.validate import ValidationJob

EFFECT = "conform"
VARIANTS = ["conform_discard_p1", "conform_discard_p2", "conform_blend_p1", "conform_blend_p2"]
FIXED = {"stiffness", "time", "wind", "player_position"}  # the effect's own uniforms
WORDS_PER_TARGET = 3
# Every target option that can turn a slow check off, off (the real Godot check starts
# Chromium: tests/test_godot_target.py runs it); the target then says what did not run.
OPTIONS = {o.key: "off" if "off" in o.choices else o.default for t in REGISTRY for o in t.options}
TARGETS = pytest.mark.parametrize("target", list(TARGET_NAMES))


def _own_words(target) -> list[str]:
    """A few of the target's reserved words (keywords, builtins, generated names) that the
    language lets a parameter take: spread over its sorted list, so each target brings its
    own."""
    legal = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
    words = sorted(
        w
        for w in target.keywords | target.generated_names
        if legal.match(w) and w not in {"sum", *VERTEX_TYPES, *FIXED} and reserved_reason(w) is None
    )
    step = max(1, len(words) // WORDS_PER_TARGET)
    return words[step // 2 :: step][:WORDS_PER_TARGET]


WORDS = {t.name: _own_words(t) for t in REGISTRY}
PARAMS = sorted({w for words in WORDS.values() for w in words})


def _source() -> str:
    params = "\n".join(f"  param {w}: float = 1 in [0, 2]" for w in PARAMS)
    total = " + ".join(PARAMS) or "0.0"
    return f"""
effect {EFFECT} {{
  param stiffness: float = 1 in [0.1, 10] "how stiff"
{params}
  input time: float @time
  input wind: vec4 @wind
  input player_position: vec4[players] @player_position "xyz = world position"
  variants {{ alpha: discard, blend  players: 1, 2 }}
  let push = sum i in players {{ (player_position[i].xyz - world) * 0.05 }};
  let words = {total};
  displace = (vec3(0, 1, 0) * sin(time + wind.x) / stiffness + push) * color.r * (1.0 + 0.001 * words)
}}
"""


class Built:
    def __init__(self, root: Path):
        self.root = root
        self.relative = Path("spec", f"{EFFECT}.sway")
        self.source = root / self.relative
        self.source.parent.mkdir()
        self.source.write_text(_source())
        self.out = root / "out"
        self.again = root / "again"
        with pytest.MonkeyPatch.context() as mp:  # the manifest names the source as given
            mp.chdir(root)
            result = swaygen.build([self.relative], out_dir=self.out, use_cache=False)
            (self.compiled,) = compile_file(self.relative)
        assert not result.failures, result.failures
        # the second build in another process, under another hash seed: no set order leaks
        proc = subprocess.run(
            [sys.executable, "-m", "swaygen", "build", str(self.relative)]
            + ["-o", str(self.again), "--no-validate", "--no-cache"],
            capture_output=True,
            text=True,
            env={**os.environ, "PYTHONHASHSEED": "12345"},
            cwd=root,
            timeout=300,
        )
        assert proc.returncode == 0, proc.stdout + proc.stderr
        self.folder = self.out / EFFECT
        self.manifest = json.loads((self.folder / "manifest.json").read_text("utf-8"))
        self.variants = {cv.name: cv for cv in self.compiled.variants}

    def entries(self, target: str) -> list[dict]:
        """The manifest's variants that the target has files for."""
        return [v for v in self.manifest["variants"] if target in v["targets"]]

    def files(self, target: str) -> dict[str, dict[str, str]]:
        """variant -> file key -> file name, as the manifest names them."""
        out = {}
        for v in self.entries(target):
            entry = v["files"][target]
            out[v["name"]] = entry if isinstance(entry, dict) else {"module": entry}
        return out


@pytest.fixture(scope="module")
def built(tmp_path_factory) -> Built:
    return Built(tmp_path_factory.mktemp("conformance"))


def _roundtrip(value):
    return json.loads(json.dumps(value))


def _stem(target, variant: str) -> str:
    return EFFECT if target.scope == "effect" else variant


# ---- the whole registry ---------------------------------------------------------------------


def test_the_build_writes_exactly_the_registry_files(built):
    """The effect's folder holds each target's files and the manifest, nothing else."""
    wanted = {"manifest.json"}
    for t in REGISTRY:
        stems = {EFFECT} if t.scope == "effect" else set(VARIANTS)
        wanted |= {name for stem in stems for name in t.filenames(stem).values()}
    written = {p.name for p in built.folder.iterdir() if not p.name.startswith(".")}
    assert written == wanted
    assert len(written) == effect_files(len(VARIANTS))
    assert [v["name"] for v in built.manifest["variants"]] == VARIANTS
    engine = [p for p in built.out.iterdir() if p.is_dir() and p.name != EFFECT]
    assert sum(1 for d in engine for p in d.rglob("*") if p.is_file()) == engine_files()


def test_the_manifest_is_the_same_from_another_process(built):
    again = (built.again / EFFECT / "manifest.json").read_bytes()
    assert (built.folder / "manifest.json").read_bytes() == again


# ---- each target ----------------------------------------------------------------------------


@TARGETS
def test_writes_its_files_for_every_variant_with_its_suffixes(built, target):
    t = REGISTRY[target]
    assert [v["name"] for v in built.entries(target)] == VARIANTS  # none left out
    for variant, files in built.files(target).items():
        assert files == t.filenames(_stem(t, variant))
        assert list(files) == [o.key for o in t.outputs]
        for output, name in zip(t.outputs, files.values(), strict=True):
            assert name == _stem(t, variant) + output.suffix
            assert (built.folder / name).is_file(), name
        # and what the build wrote is what the compiler printed
        for key, (name, text) in built.variants[variant].files[target].items():
            assert files[key] == name
            assert (built.folder / name).read_text("utf-8") == text


@TARGETS
def test_a_second_build_is_byte_identical(built, target):
    names = {name for files in built.files(target).values() for name in files.values()}
    assert names
    for name in sorted(names):
        first = (built.folder / name).read_bytes()
        assert first == (built.again / EFFECT / name).read_bytes(), name


@TARGETS
def test_describe_files_says_what_it_writes(built, target):
    t = REGISTRY[target]
    stem = "<effect>" if t.scope == "effect" else "<variant>"
    described = [d.strip() for d in t.describe_files().split(",")]
    for variant, files in built.files(target).items():
        real = _stem(t, variant)
        assert [d.replace(stem, real) for d in described] == list(files.values())


@TARGETS
def test_every_file_passes_its_validators(built, target):
    t = REGISTRY[target]
    assert t.validators(dict(OPTIONS)), f"{target} has no validator"
    if any(OPTIONS[o.key] != o.default for o in t.options):  # a check turned off: said so
        assert t.notices(dict(OPTIONS)), f"{target} does not say which check it left out"
    jobs, seen = [], set()
    for v in built.entries(target):
        files = {k: built.folder / f for k, f in built.files(target)[v["name"]].items()}
        key = tuple(sorted((k, str(p)) for k, p in files.items()))
        if key in seen:  # an effect-scoped target's files serve every variant: one job
            continue
        seen.add(key)
        entries = {
            k: e for k, e in v["entry_points"][target].items() if k in ("vertex", "fragment")
        }
        label = EFFECT if t.scope == "effect" else v["name"]
        jobs.append(ValidationJob(target, files, entries, label))
    assert len(jobs) == (1 if t.scope == "effect" else len(VARIANTS))
    results = validate_jobs(jobs, options=OPTIONS)
    assert len(results) == len(jobs)
    for r in results:
        assert r.checks, f"{r.job.label}: no check ran"
        assert r.ok, [str(f) for f in r.findings][:5]
        checked = {Path(c.file).name for c in r.checks}
        assert {p.name for p in r.job.files.values()} <= checked, checked


@TARGETS
def test_its_manifest_entries_are_complete(built, target):
    t = REGISTRY[target]
    ce, m = built.compiled, built.manifest
    bindings = ce.bindings[target]
    assert m["clip_space"][target] == _roundtrip(t.clip_space)
    if t.scope == "effect":
        info = t.shader_info(ce.effect)
        assert info is not None and m["shaders"][target] == _roundtrip(info)
    else:
        assert target not in m["shaders"]
    for v in built.entries(target):
        cv = built.variants[v["name"]]
        assert v["entry_points"][target] == t.entry_points
        files = built.files(target)[v["name"]]
        for stage, entry in t.entry_points.items():  # each entry point is in its file
            name = files.get(stage) or files["module"]
            text = (built.folder / name).read_text("utf-8")
            assert re.search(rf"\b{re.escape(entry)}\b", text), (stage, entry, name)
        if t.scope == "effect":
            assert v["keywords"][target] == t.variant_keywords(ce.effect, cv.variant)
        else:
            assert target not in v["keywords"]
        declared = []
        for u in v["uniforms"]:  # a binding for every uniform
            assert target in u["bind"], (u["name"], u["bind"])
            binding = bindings[u["name"]]
            assert u["bind"][target] == binding.name
            if binding.name is None:  # the engine supplies it, and the manifest says as what
                assert u["engine"][target] == binding.code == t.engine_names[u["semantic"]]
            else:
                declared.append(binding.name)
        assert len(declared) == len(set(declared)), declared  # no two uniforms share a name
        layout = t.layout(cv.interface, bindings)
        if layout is None:
            assert target not in v["layout"]
        else:
            assert v["layout"][target] == _roundtrip(layout)


@TARGETS
def test_its_reserved_words_are_renamed(built, target):
    """A parameter named after one of the target's reserved words is declared under another
    name in this target's code (and validated so, above); no declared name is reserved."""
    t = REGISTRY[target]
    bindings = built.compiled.bindings[target]
    words = WORDS[target]
    assert words, f"{target} declares no reserved word to test"
    params = [u for u in built.compiled.effect.uniforms if u.kind == "param"]
    assert set(words) <= {u.name for u in params}
    for u in params:
        name = bindings[u.name].name
        assert name is not None
        if name != t.conventional_name(u):
            assert not t.is_reserved(name), (u.name, name)
        if u.name in words:
            assert t.is_reserved(u.name)
            assert name != u.name, f"{target} keeps its reserved word {u.name}"
    for v in built.entries(target):  # and the manifest tells an engine the new name
        for u in v["uniforms"]:
            if u["name"] in words:
                assert u["bind"][target] == bindings[u["name"]].name != u["name"]


def _verify_rows(output: str) -> dict[tuple[str, str], str]:
    found = re.findall(r"^│ (\w+) +│ (\w+) +│[^│]+│[^│]+│[^│]+│[^│]+│ (ok|FAIL) ", output, re.M)
    return {(v, t): r for v, t, r in found}


@TARGETS
def test_verify_runs_it_or_says_why_not(built, target):
    """`swaygen verify -t TARGET` either compares its code with the IR (and it agrees) or
    prints one line saying why it does not run it: never a silent skip."""
    args = ["verify", str(built.source), "-t", target, "--variant", "conform_discard_p2"]
    result = CliRunner().invoke(main, [*args, "--cases", "1", "--vertices", "32"])
    note = re.search(rf"^note: {target} is not run by verify: (\S.*)$", result.output, re.M)
    rows = _verify_rows(result.output)
    if note:
        assert not rows, result.output
        return
    assert result.exit_code == 0, result.output
    assert rows == {("conform_discard_p2", target): "ok"}, result.output
