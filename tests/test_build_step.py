"""The build step an engine pipeline relies on: atomic writes, unchanged files untouched,
incremental rebuilds, `--check`, and removal of stale output."""

from __future__ import annotations

import importlib
import os
from pathlib import Path

import pytest
from click.testing import CliRunner

from swaygen import bounded
from swaygen.cli import main
from swaygen.project import cache as cache_module
from swaygen.project.build import build
from swaygen.project.cache import BuildCache
from swaygen.project.fileio import write_if_changed
from swaygen.targets import TARGET_NAMES
from swaygen.targets.unity import csharp
from swaygen.validate import runner as validation_runner

compiling = importlib.import_module("swaygen.project.compiling")

SOURCE = """
effect grass {
  param stiffness: float = 1 in [0.1, 10]
  input time: float @time
  variants { players: 1, 2 }
  displace = vec3(0, 1, 0) * sin(time) / stiffness * color.r
}
"""


def _mtimes(folder: Path) -> dict[Path, int]:
    return {p: p.stat().st_mtime_ns for p in folder.rglob("*") if p.is_file()}


def test_write_is_atomic_and_a_failed_write_leaves_the_old_file(tmp_path, monkeypatch):
    target = tmp_path / "a.wgsl"
    target.write_bytes(b"old content")

    def interrupted(src, dst):
        raise KeyboardInterrupt  # e.g. Ctrl-C between writing the temp file and renaming it

    monkeypatch.setattr(os, "replace", interrupted)
    with pytest.raises(KeyboardInterrupt):
        write_if_changed(target, b"new content " * 1000)
    assert target.read_bytes() == b"old content"
    assert [p.name for p in tmp_path.iterdir()] == ["a.wgsl"]  # no temp file left behind


def test_unchanged_files_keep_their_mtime_and_sources_are_not_reparsed(project, monkeypatch):
    first = build()
    assert len(first.written) == first.file_count > 0 and not first.failures
    before = _mtimes(project / "out" / "grass")
    calls = []
    real = compiling.compile_source
    monkeypatch.setattr(compiling, "compile_source", lambda *a: calls.append(a) or real(*a))
    second = build()
    assert calls == []  # the cache answered: no parse, no codegen
    assert second.cached_sources == ["spec/grass.sway"]
    assert not second.written and len(second.unchanged) == first.file_count
    assert _mtimes(project / "out" / "grass") == before


def test_a_no_change_build_parses_each_manifest_once_and_does_not_save(project, monkeypatch):
    (project / "spec" / "moss.sway").write_text(SOURCE.replace("grass", "moss"))
    build()
    reads: dict[str, int] = {}
    real_read = bounded.read_regular  # what every JSON read (bounded.read_json) goes through

    def counting_read(path, *args, **kwargs):
        if Path(path).name == "manifest.json":
            reads[Path(path).parent.name] = reads.get(Path(path).parent.name, 0) + 1
        return real_read(path, *args, **kwargs)

    saves = []
    real_write = cache_module.write_if_changed
    monkeypatch.setattr(bounded, "read_regular", counting_read)
    monkeypatch.setattr(
        cache_module,
        "write_if_changed",
        lambda path, data: saves.append(path) or real_write(path, data),
    )
    result = build()
    assert sorted(result.cached_sources) == ["spec/grass.sway", "spec/moss.sway"]
    # the leftover clean-up, the reuse and the pruning share one parse of each
    assert reads == {"grass": 1, "moss": 1}
    assert saves == []  # the cache holds what was loaded: not dumped again
    (project / "spec" / "moss.sway").write_text(
        SOURCE.replace("grass", "moss").replace("1, 2", "1, 3")
    )
    result = build()
    assert result.cached_sources == ["spec/grass.sway"]
    assert saves == [Path("out/.swaygen-cache.json")]  # a change is saved


def test_written_in_lists_a_folders_files_and_follows_record_and_forget(tmp_path):
    cache = BuildCache(tmp_path)
    cache.record("a.sway", "k", {}, ["a"], {"a/a.wgsl": "1", "a/manifest.json": "2", "a/s/x": "3"})
    cache.record("b.sway", "k", {}, ["b"], {"b/b.wgsl": "4", "a/extra.hlsl": "5", "top": "6"})
    assert cache.written_in("a") == {"a.wgsl", "manifest.json", "extra.hlsl"}
    assert cache.written_in("b") == {"b.wgsl"}
    assert cache.written_in("s") == set()
    cache.record("b.sway", "k", {}, ["b"], {"b/b.wgsl": "4"})  # b no longer writes in a/
    assert cache.written_in("a") == {"a.wgsl", "manifest.json"}
    cache.forget("a.sway")
    assert cache.written_in("a") == set()
    cache.written_in("b").add("x")  # a copy: the index does not change through it
    assert cache.written_in("b") == {"b.wgsl"}


def test_a_validated_no_change_build_runs_no_validator_and_no_mcs(project, monkeypatch):
    mcs = project / "bin" / "mcs"  # a stand-in: compile_key stats it, nothing runs it
    mcs.parent.mkdir()
    mcs.write_text("")
    compiled = []
    monkeypatch.setattr(csharp, "find_mcs", lambda: str(mcs))
    monkeypatch.setattr(
        csharp, "compile_csharp", lambda sources, _out: compiled.append(len(sources)) or []
    )
    runner = CliRunner()
    first = runner.invoke(main, ["build", "-t", "unity"])
    assert first.exit_code == 0, first.output
    assert compiled == [3]
    assert "unity scripts: 3 C# file(s) in out/swaygen-unity compiled (mcs" in first.output

    def no_validation(*_args, **_kwargs):
        raise AssertionError("a validator ran on unchanged files")

    monkeypatch.setattr(validation_runner, "run_jobs", no_validation)
    second = runner.invoke(main, ["build", "-t", "unity"])
    assert second.exit_code == 0, second.output
    assert compiled == [3]  # not compiled again
    assert "validation: 1 files, 0 failed, 1 unchanged since they passed" in second.output
    assert (
        "unity scripts: 3 C# file(s) in out/swaygen-unity unchanged since they compiled "
        "(mcs, stub Unity API)" in second.output
    )
    os.utime(mcs, ns=(0, 0))  # another mcs: the C# files are compiled again
    third = runner.invoke(main, ["build", "-t", "unity"])
    assert third.exit_code == 0, third.output
    assert compiled == [3, 3]


def test_an_edit_rewrites_only_what_changed(project):
    build()
    before = _mtimes(project / "out" / "grass")
    src = project / "spec" / "grass.sway"
    src.write_text(SOURCE + "\n// a comment changes no output\n")
    result = build()
    assert result.cached_sources == [] and not result.written
    src.write_text(SOURCE.replace("in [0.1, 10]", "in [0.1, 12]"))
    result = build()
    changed = {p.name for p in result.written}
    # Exactly the files that show the range (Unity's Range, Godot's hint_range) and the manifest.
    folder = project / "out" / "grass"
    showing = {p.name for p in folder.iterdir() if "(0.1, 12)" in p.read_text()}
    assert showing and changed == showing | {"manifest.json"}
    after = _mtimes(project / "out" / "grass")
    assert all(after[p] == before[p] for p in before if p.name not in changed)


def test_check_reports_stale_output_without_writing(project):
    runner = CliRunner()
    assert runner.invoke(main, ["build", "--check"]).exit_code == 1  # nothing built yet
    assert not (project / "out").exists()
    assert runner.invoke(main, ["build", "--no-validate"]).exit_code == 0
    result = runner.invoke(main, ["build", "--check"])
    assert result.exit_code == 0 and "up to date" in result.output
    (project / "spec" / "grass.sway").write_text(SOURCE.replace("sin(time)", "cos(time)"))
    before = _mtimes(project / "out")
    result = runner.invoke(main, ["build", "--check"])
    assert result.exit_code == 1
    assert "stale: out/grass/grass_discard_p1.wgsl" in result.output
    assert _mtimes(project / "out") == before


def test_files_of_removed_variants_and_effects_are_deleted(project):
    build()
    assert (project / "out" / "grass" / "grass_blend_p2.wgsl").exists()
    (project / "spec" / "grass.sway").write_text(SOURCE.replace("players: 1, 2", "players: 1"))
    result = build()
    assert not (project / "out" / "grass" / "grass_blend_p2.wgsl").exists()
    assert Path("out/grass/grass_blend_p2.wgsl") in result.removed
    (project / "out" / "notes.txt").write_text("not ours")
    (project / "spec" / "grass.sway").unlink()
    (project / "spec" / "moss.sway").write_text(SOURCE.replace("grass", "moss"))
    build()
    assert not (project / "out" / "grass").exists()
    assert (project / "out" / "moss" / "manifest.json").exists()
    assert (project / "out" / "notes.txt").exists()  # never delete what swaygen did not write


def test_validation_results_are_cached_by_content(project):
    runner = CliRunner()
    first = runner.invoke(main, ["build"])
    assert first.exit_code == 0, first.output
    second = runner.invoke(main, ["build"])
    assert second.exit_code == 0
    assert "unchanged since they passed" in second.output
    wgsl = project / "out" / "grass" / "grass_discard_p1.wgsl"
    wgsl.write_text(wgsl.read_text().replace("return c;", "return c * broken;"))
    third = runner.invoke(main, ["build"])  # the file no longer matches the cache: rebuilt
    assert third.exit_code == 0
    assert "broken" not in wgsl.read_text()


def test_partial_builds_never_prune_and_keep_the_manifest_whole(project):
    build()
    files = sorted(p.name for p in (project / "out" / "grass").iterdir())
    result = build(targets=["wgsl", "wgsl", "wgsl", "wgsl", "wgsl"])  # repeats are not "all"
    assert not result.removed
    assert sorted(p.name for p in (project / "out" / "grass").iterdir()) == files
    import json

    manifest = json.loads((project / "out" / "grass" / "manifest.json").read_text())
    # the other targets are still listed
    assert all(list(v["files"]) == list(TARGET_NAMES) for v in manifest["variants"])
    build(variant_filter="alpha=blend,players=2")
    manifest = json.loads((project / "out" / "grass" / "manifest.json").read_text())
    assert len(manifest["variants"]) == 4


def test_default_build_keeps_effects_built_from_other_sources(project):
    (project / "other").mkdir()
    (project / "other" / "moss.sway").write_text(SOURCE.replace("grass", "moss"))
    build([project / "other" / "moss.sway"])
    build()
    assert (project / "out" / "moss" / "manifest.json").exists()
    assert (project / "out" / "grass" / "manifest.json").exists()


def test_a_file_swaygen_did_not_write_next_to_fresh_output_is_left_alone(project):
    build()
    stray = project / "out" / "grass" / "grass_old_variant.wgsl"
    stray.write_text("// the user's\n")
    check = CliRunner().invoke(main, ["build", "--check"])
    assert check.exit_code == 0, check.output  # not stale: a build would not touch it
    assert build(use_cache=False).removed == []
    assert stray.read_text() == "// the user's\n"


def test_a_new_duplicate_effect_cannot_take_over_existing_output(project):
    build()
    before = {p: p.read_bytes() for p in (project / "out" / "grass").iterdir()}
    (project / "spec" / "a_copy.sway").write_text(SOURCE.replace("sin(time)", "cos(time)"))
    result = build()
    assert [f.path for f in result.failures] == ["spec/a_copy.sway"]
    assert "also defined in spec/grass.sway" in result.failures[0].error.render()
    assert {p: p.read_bytes() for p in (project / "out" / "grass").iterdir()} == before


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--variant", "alpha=blend,oops"], "bad variant filter term `oops`"),
        (["--variant", "nothing_like_this*"], "no variant matches"),
        (["-o", "spec/grass.sway"], "is not a folder"),
    ],
)
def test_bad_options_are_usage_errors(project, args, message):
    result = CliRunner().invoke(main, ["build", "--no-validate", *args])
    assert result.exit_code == 2, result.output
    assert message in result.stderr
    assert "internal error" not in result.stderr


def test_a_build_result_prints_as_its_counts(tmp_path):
    # (wind's 2 variants' files and the Unity scripts; its repr was megabytes before)
    from expected import effect_files, engine_files

    root = Path(__file__).resolve().parent.parent
    result = build([root / "spec/thesis/wind.sway"], out_dir=tmp_path / "out")
    written = effect_files(2) + engine_files()
    assert repr(result) == (
        f"BuildResult(1 effect(s), 2 variant(s), {written} written, 0 unchanged, 0 removed, "
        "0 failed)"
    )


def test_a_cached_build_says_the_sources_warnings_again(project):
    """A build that reuses a source's files (its source unchanged) shows the warnings the build
    that compiled it showed, the same lines with the same source excerpt, so a second build in
    CI still says what is wrong; a build that compiles it again has them from the compile."""
    (project / "spec" / "grass.sway").write_text(
        SOURCE.replace("input time", "param unused: float = 1\n  input time")
    )

    def warnings() -> tuple[str, str]:
        result = CliRunner().invoke(main, ["build", "--no-validate", "-t", "wgsl"])
        assert result.exit_code == 0, result.output
        summary = next(s for s in result.output.splitlines() if s.startswith("built "))
        return result.stderr, summary

    first, compiled = warnings()
    assert "spec/grass.sway:4:3: warning: param `unused` is never used" in first
    assert "   4 |   param unused: float = 1" in first and "= hint: the compilers drop it" in first
    again, cached = warnings()
    assert "1 source(s) unchanged" in cached and "source(s) unchanged" not in compiled
    assert again == first
