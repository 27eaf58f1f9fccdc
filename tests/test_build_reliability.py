"""The build step under a hostile environment (issue 8): nothing of the user's is lost, nothing
stale survives, and every environment or data error is one clear line with exit 1 or 2.

Disk full is simulated for real where it can be (a child process under RLIMIT_FSIZE, SIGXFSZ
ignored, so writes fail with EFBIG), and by fault injection where one exact call must fail.
A read-only folder is simulated by fault injection (EROFS) because the tests may run as root,
where chmod does not stop writes."""

from __future__ import annotations

import errno
import json
import os
import random
import re
import resource
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest
from click.testing import CliRunner
from expected import effect_files, engine_files
from test_build_step import SOURCE  # the same small two-variant effect

from swaygen.cli import main
from swaygen.project import cache as cache_module
from swaygen.project import fileio
from swaygen.project.build import build

WATER = "effect water {\n  param k: float = 1 in [0.5, 2]\n  displace = world * k\n}\n"
NO_GODOT = ("--godot-engine", "off")


def _run(*args: str, cwd: Path, fsize: int | None = None) -> subprocess.CompletedProcess:
    """`swaygen ARGS` in a child process; with `fsize`, no file may grow past that many bytes
    (writes beyond fail with EFBIG, as on a full disk)."""

    def limit():
        if fsize is not None:
            signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
            resource.setrlimit(resource.RLIMIT_FSIZE, (fsize, fsize))

    return subprocess.run(
        [sys.executable, "-m", "swaygen", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        preexec_fn=limit,
        timeout=300,
    )


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {
        p.relative_to(folder).as_posix(): p.read_bytes() for p in folder.rglob("*") if p.is_file()
    }


def _leftovers(folder: Path) -> list[str]:
    return sorted(
        p.name for p in folder.rglob("*") if ".swaygen-" in p.name and p.suffix != ".json"
    )


# ---- data loss and stale output ----


def test_files_swaygen_did_not_write_survive_every_build(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    water = tmp_path / "assets" / "shaders" / "water"
    water.mkdir(parents=True)
    (water / "water.hlsl").write_text("// mine\n")
    (water / "settings.json").write_text("{}\n")
    (water / "notes").mkdir()
    (water / "notes" / "todo.txt").write_text("keep\n")
    (tmp_path / "fx").mkdir()
    (tmp_path / "fx" / "water.sway").write_text(WATER)
    args = ["build", "fx/water.sway", "-o", "assets/shaders", "--no-validate"]
    first = CliRunner().invoke(main, args)
    assert first.exit_code == 0, first.output
    assert "0 removed" in first.output
    (tmp_path / "fx" / "water.sway").write_text(WATER.replace("world * k", "world * k * 2"))
    second = CliRunner().invoke(main, args)
    assert second.exit_code == 0 and "0 removed" in second.output
    assert (water / "water.hlsl").read_text() == "// mine\n"
    assert (water / "settings.json").read_text() == "{}\n"
    assert (water / "notes" / "todo.txt").read_text() == "keep\n"
    assert json.loads((water / "manifest.json").read_text())["owner"] == "../../fx/water.sway"


def test_files_of_a_dropped_variant_are_removed_but_only_those(project):
    build()
    folder = project / "out" / "grass"
    (folder / "grass.meta").write_text("engine bookkeeping\n")
    (project / "spec" / "grass.sway").write_text(SOURCE.replace("players: 1, 2", "players: 1"))
    result = build()
    removed = sorted(p.name for p in result.removed)
    assert removed and all("_p2" in n for n in removed)
    assert not any("_p2" in p.name for p in folder.iterdir())
    assert (folder / "grass.meta").read_text() == "engine bookkeeping\n"


def test_a_user_file_with_a_generated_name_is_never_overwritten(project):
    folder = project / "out" / "grass"
    folder.mkdir(parents=True)
    (folder / "grass_discard_p1.wgsl").write_text("// hand-written\n")
    result = CliRunner().invoke(main, ["build", "--no-validate"])
    assert result.exit_code == 2
    assert (
        "error: out/grass/grass_discard_p1.wgsl exists and was not written by swaygen: "
        "not overwriting it" in result.stderr
    )
    assert sorted(p.name for p in folder.iterdir()) == ["grass_discard_p1.wgsl"]
    assert (folder / "grass_discard_p1.wgsl").read_text() == "// hand-written\n"


def test_a_build_from_another_folder_does_not_decide_ownership(project, monkeypatch):
    tools = project / "tools"
    (tools / "fx2").mkdir(parents=True)
    (tools / "fx2" / "extra.sway").write_text(SOURCE.replace("grass", "extra"))
    monkeypatch.chdir(tools)
    assert (
        CliRunner()
        .invoke(main, ["build", "fx2/extra.sway", "-o", "../out", "--no-validate"])
        .exit_code
        == 0
    )
    monkeypatch.chdir(project)
    result = CliRunner().invoke(main, ["build", "--no-validate"])
    assert result.exit_code == 0, result.output
    assert "0 removed" in result.output
    assert (project / "out" / "extra" / "manifest.json").is_file()
    assert (project / "out" / "grass" / "manifest.json").is_file()
    manifest = json.loads((project / "out" / "extra" / "manifest.json").read_text())
    assert manifest["owner"] == "../tools/fx2/extra.sway"
    # ... and the output of a source that is really gone is removed by a build of the folder
    # it was under (from any working folder), and by no other build
    (tools / "fx2" / "extra.sway").unlink()
    monkeypatch.chdir(tools)
    assert (
        CliRunner().invoke(main, ["build", "../spec", "-o", "../out", "--no-validate"]).exit_code
        == 0
    )
    assert (project / "out" / "extra").exists()  # not under spec/
    monkeypatch.chdir(project)
    assert CliRunner().invoke(main, ["build", "--no-validate"]).exit_code == 0
    assert (project / "out" / "extra").exists()  # the default build is `build spec`
    monkeypatch.chdir(tools)
    assert (
        CliRunner().invoke(main, ["build", "fx2", "-o", "../out", "--no-validate"]).exit_code == 0
    )
    assert not (project / "out" / "extra").exists()
    assert (project / "out" / "grass" / "manifest.json").is_file()


def test_another_source_cannot_take_over_a_folder_built_from_elsewhere(project):
    (project / "other").mkdir()
    (project / "other" / "grass.sway").write_text(SOURCE.replace("sin(time)", "cos(time)"))
    assert CliRunner().invoke(main, ["build", "other/grass.sway", "--no-validate"]).exit_code == 0
    before = _snapshot(project / "out" / "grass")
    result = CliRunner().invoke(main, ["build", "--no-validate"])
    assert result.exit_code == 2
    assert "error: effect `grass` is also defined in other/grass.sway" in result.stderr
    assert _snapshot(project / "out" / "grass") == before


def test_effects_whose_names_differ_only_in_case_are_refused(project):
    """`grass` and `Grass` would share one folder on a Windows or macOS disk (and one would
    overwrite the other's manifest): across sources of a build, and within one source."""
    (project / "spec" / "upper.sway").write_text(SOURCE.replace("effect grass", "effect Grass"))
    result = CliRunner().invoke(main, ["build", "--no-validate"])
    assert result.exit_code == 2
    assert (
        "spec/upper.sway:2:1: error: effect `Grass` differs only in case from `grass` in "
        "spec/grass.sway"
    ) in result.stderr, result.stderr
    assert (project / "out" / "grass" / "manifest.json").is_file()  # the first source built
    assert not (project / "out" / "Grass").exists()
    (project / "spec" / "upper.sway").unlink()
    both = SOURCE + SOURCE.replace("effect grass", "effect GRASS")
    (project / "spec" / "grass.sway").write_text(both)
    result = CliRunner().invoke(main, ["build", "--no-validate"])
    assert result.exit_code == 2
    assert "error: effects `grass` and `GRASS` differ only in case" in result.stderr


@pytest.mark.parametrize("kind", ["source", "import"])
def test_a_repointed_symlink_is_noticed(project, kind):
    spec = project / "spec"
    (spec / "grass.sway").unlink()
    (spec / "lib").mkdir()
    if kind == "source":
        (spec / "lib" / "one.sway").write_text(SOURCE)
        (spec / "lib" / "two.sway").write_text(SOURCE.replace("sin(time)", "cos(time)"))
        link, main_file = spec / "grass.sway", None
    else:
        (spec / "lib" / "one.sway").write_text(
            "term wave(t: float) -> vec3 { vec3(0, sin(t), 0) }\n"
        )
        (spec / "lib" / "two.sway").write_text(
            "term wave(t: float) -> vec3 { vec3(0, cos(t), 0) }\n"
        )
        main_file = SOURCE.replace("vec3(0, 1, 0) * sin(time)", "wave(time)")
        (spec / "grass.sway").write_text('import "wave.sway"\n' + main_file)
        link = spec / "wave.sway"
    link.symlink_to("lib/one.sway")
    assert CliRunner().invoke(main, ["build", "spec/grass.sway", "--no-validate"]).exit_code == 0
    shader = project / "out" / "grass" / "grass_discard_p1.wgsl"
    assert "sin(" in shader.read_text()
    link.unlink()
    link.symlink_to("lib/two.sway")
    check = CliRunner().invoke(main, ["build", "spec/grass.sway", "--check"])
    assert check.exit_code == 1 and "stale: out/grass/grass_discard_p1.wgsl" in check.output
    result = CliRunner().invoke(main, ["build", "spec/grass.sway", "--no-validate"])
    assert result.exit_code == 0 and "source(s) unchanged" not in result.output
    assert "cos(" in shader.read_text() and "sin(" not in shader.read_text()


def test_disk_full_part_way_keeps_the_previous_set_complete(project):
    assert _run("build", "--no-validate", cwd=project).returncode == 0
    folder = project / "out" / "grass"
    before = _snapshot(folder)
    sizes = sorted(len(b) for b in before.values())
    # A change to every file; the limit lets the small files through and stops the large ones.
    (project / "spec" / "grass.sway").write_text(SOURCE.replace("sin(time)", "cos(time * 2.0)"))
    proc = _run("build", "--no-validate", cwd=project, fsize=sizes[len(sizes) // 2])
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert "File too large" in proc.stderr and "1 source(s) failed: spec/grass.sway" in proc.stderr
    assert "Traceback" not in proc.stderr
    assert _snapshot(folder) == before
    assert _leftovers(project / "out") == []
    # With room again the build completes, and --check agrees.
    assert _run("build", "--no-validate", cwd=project).returncode == 0
    assert "cos(" in (folder / "grass_discard_p1.wgsl").read_text()
    assert _run("build", "--check", cwd=project).returncode == 0


def test_an_error_in_the_second_effect_folder_of_a_source_changes_neither(project, monkeypatch):
    two = SOURCE + SOURCE.replace("grass", "moss")
    (project / "spec" / "grass.sway").write_text(two)
    build()
    before = _snapshot(project / "out")
    (project / "spec" / "grass.sway").write_text(two.replace("sin(time)", "cos(time)"))
    real = fileio._create

    def full_in_moss(path, data):
        if "moss" in path.parent.name:
            raise OSError(errno.ENOSPC, "No space left on device", str(path))
        real(path, data)

    monkeypatch.setattr(fileio, "_create", full_in_moss)
    result = build()
    assert [f.path for f in result.failures] == ["spec/grass.sway"]
    assert "No space left on device" in result.failures[0].error.render()
    after = _snapshot(project / "out")
    assert {k: v for k, v in after.items() if not k.startswith(".")} == {
        k: v for k, v in before.items() if not k.startswith(".")
    }
    assert _leftovers(project / "out") == []


def test_check_compares_the_files_on_disk_not_the_cache(project):
    assert CliRunner().invoke(main, ["build", "--no-validate"]).exit_code == 0
    shader = project / "out" / "grass" / "grass_discard_p1.wgsl"
    shader.write_text(shader.read_text() + "// hand edit\n")
    cache_file = project / "out" / ".swaygen-cache.json"
    data = json.loads(cache_file.read_text())
    entry = data["sources"]["../spec/grass.sway"]
    entry["outputs"]["grass/grass_discard_p1.wgsl"] = cache_module.sha256(shader.read_bytes())
    cache_file.write_text(json.dumps(data))
    check = CliRunner().invoke(main, ["build", "--check"])
    assert check.exit_code == 1
    assert "stale: out/grass/grass_discard_p1.wgsl" in check.output
    assert "1 stale" in check.output


def test_emitted_files_get_the_mode_open_would_give_them(project):
    old = os.umask(0o027)
    try:
        build()
        folder = project / "out" / "grass"
        modes = {stat.S_IMODE(p.stat().st_mode) for p in folder.iterdir()}
        assert modes == {0o640}
        shader = folder / "grass_discard_p1.wgsl"
        shader.chmod(0o600)
        os.umask(0o022)
        (project / "spec" / "grass.sway").write_text(SOURCE.replace("sin(time)", "cos(time)"))
        build()
        assert stat.S_IMODE(shader.stat().st_mode) == 0o644  # rewritten: a normal mode again
        cache = stat.S_IMODE((project / "out" / ".swaygen-cache.json").stat().st_mode)
        assert cache == 0o644
    finally:
        os.umask(old)


def test_leftovers_of_a_killed_build_are_cleaned_and_a_users_file_is_given_back(project):
    build()
    out = project / "out"
    folder = out / "grass"
    (folder / ".grass_discard_p1.wgsl.swaygen-0123456789ab.tmp").write_text("half")
    (folder / ".grass_blend_p1.wgsl.k2j4_9xq.tmp").write_text("half (swaygen 0.1 named it so)")
    (out / "..swaygen-cache.json.abcd1234.tmp").write_text("half")
    # A stage folder left between the swap and the clean-up: the old set, and a user's file.
    stage = out / ".grass.swaygen-0123456789ab.stage"
    stage.mkdir()
    (stage / "manifest.json").write_text((folder / "manifest.json").read_text())
    (stage / "grass_discard_p1.wgsl").write_text("old")
    (stage / "mine.txt").write_text("the user's")
    (folder / ".hidden.tmp").write_text("not swaygen's")  # not a name swaygen uses
    check = CliRunner().invoke(main, ["build", "--check"])
    assert check.exit_code == 1 and "4 stale" in check.output
    result = build()
    assert sorted(p.name for p in result.removed) == [
        "..swaygen-cache.json.abcd1234.tmp",
        ".grass.swaygen-0123456789ab.stage",
        ".grass_blend_p1.wgsl.k2j4_9xq.tmp",
        ".grass_discard_p1.wgsl.swaygen-0123456789ab.tmp",
    ]
    assert _leftovers(out) == []
    assert (folder / "mine.txt").read_text() == "the user's"
    assert (folder / ".hidden.tmp").read_text() == "not swaygen's"
    assert (folder / "grass_discard_p1.wgsl").read_text() != "old"


def test_unchanged_files_keep_their_inode_when_others_change(project):
    build()
    folder = project / "out" / "grass"
    inodes = {p.name: p.stat().st_ino for p in folder.iterdir()}
    (project / "spec" / "grass.sway").write_text(SOURCE.replace("in [0.1, 10]", "in [0.1, 12]"))
    result = build()
    changed = {p.name for p in result.written}
    assert changed and len(changed) < len(inodes)
    for p in folder.iterdir():
        if p.name not in changed:
            assert p.stat().st_ino == inodes[p.name], p.name


# ---- environment and data errors: exit 1 or 2, one clear line, never a traceback ----


def test_symlink_loops_among_sources_fail_those_sources_only(project):
    (project / "spec" / "l1.sway").symlink_to("l2.sway")
    (project / "spec" / "l2.sway").symlink_to("l1.sway")
    result = CliRunner().invoke(main, ["build", "--no-validate"])
    assert result.exit_code == 2
    assert result.stderr.splitlines() == [
        "error: cannot read spec/l1.sway: symlink loop",
        "error: cannot read spec/l2.sway: symlink loop",
        "2 source(s) failed: spec/l1.sway, spec/l2.sway",
    ]
    assert "built 1 effect(s)" in result.output  # grass still built
    assert (project / "out" / "grass" / "manifest.json").is_file()


def test_an_import_of_a_symlink_loop_is_an_error_at_the_import(project):
    (project / "spec" / "l1.sway").symlink_to("l2.sway")
    (project / "spec" / "l2.sway").symlink_to("l1.sway")
    (project / "spec" / "grass.sway").write_text('import "l1.sway"\n' + SOURCE)
    result = CliRunner().invoke(main, ["build", "spec/grass.sway", "--no-validate"])
    assert result.exit_code == 2
    assert result.stderr.splitlines()[0] == (
        "spec/grass.sway:1:1: error: imported file `l1.sway` is a symlink loop"
    )
    assert "internal error" not in result.stderr


@pytest.mark.parametrize(
    ("cache", "reason"),
    [
        ("[1,2,3]", "expected an object, found list"),
        ('{"format": 2, "sources": {"../spec/grass.sway": {"deps": null}}, "validated": {}}',
         "`key` of ../spec/grass.sway is missing"),
        ('{"format": 2, "sources": {"../spec/grass.sway": {"key": "k", "deps": null, "effects": [], '
         '"outputs": {}}}, "validated": {}}', "`deps` of ../spec/grass.sway is malformed"),
        ('{"format": 2, "sources": {"../spec/grass.sway": {"key": "k", "deps": {}, "effects": [], '
         '"outputs": {}, "warnings": [{"message": 1}]}}, "validated": {}}',
         "`warnings` of ../spec/grass.sway is malformed"),
        ('{"format": 2, "sources": {}, "validated": []}', "`validated` is not an object of booleans"),
        ('{"format": 2, "sources": {}}', "`validated` is missing"),
        ('{"format": 2, "sources": ', "it is not JSON"),
        ("\xff\xfe", "it is not JSON"),
    ],
)  # fmt: skip
def test_a_malformed_cache_is_a_full_rebuild_with_one_warning(project, cache, reason):
    assert CliRunner().invoke(main, ["build", "--no-validate"]).exit_code == 0
    (project / "out" / ".swaygen-cache.json").write_text(cache, "latin-1")
    result = CliRunner().invoke(main, ["build", "--no-validate"])
    assert result.exit_code == 0, result.output
    assert result.stderr.splitlines() == [
        f"warning: ignoring out/.swaygen-cache.json ({reason}): rebuilding every source"
    ]
    assert re.search(r"\(0 written, \d+ unchanged, 0 removed\) in", result.output)  # all compiled
    again = CliRunner().invoke(main, ["build", "--no-validate"])  # the cache is whole again
    assert again.stderr == "" and "1 source(s) unchanged" in again.output


def test_a_read_only_output_folder_for_the_cache_still_reports_the_sources(project, monkeypatch):
    real = fileio._create

    def read_only(path, data):
        if path.name.startswith("..swaygen-cache.json"):
            raise OSError(errno.EROFS, "Read-only file system", str(path))
        real(path, data)

    monkeypatch.setattr(fileio, "_create", read_only)
    (project / "spec" / "bad.sway").write_text("effect bad { displace = nope }\n")
    result = CliRunner().invoke(main, ["build", "--no-validate"])
    assert result.exit_code == 2
    assert "built 1 effect(s)" in result.output
    lines = result.stderr.splitlines()
    cache_error = (
        "error: cannot write out/.swaygen-cache.json: Read-only file system (the outputs above "
        "were written; the next build rebuilds every source)"
    )
    assert lines.count(cache_error) == 1
    assert "1 source(s) failed: spec/bad.sway" in lines
    assert "Traceback" not in result.stderr and "internal error" not in result.stderr


def test_disk_full_while_writing_the_cache_is_one_error_line(project):
    assert _run("build", "--no-validate", cwd=project).returncode == 0
    # A new comment changes the cache (the source's hash) but no output file.
    (project / "spec" / "grass.sway").write_text(SOURCE + "// a comment\n")
    proc = _run("build", "--no-validate", cwd=project, fsize=0)
    assert proc.returncode == 2, proc.stderr
    assert re.search(r"\(0 written, \d+ unchanged, 0 removed\)", proc.stdout), proc.stdout
    assert proc.stderr.splitlines() == [
        "error: cannot write out/.swaygen-cache.json: File too large (the outputs above were "
        "written; the next build rebuilds every source)"
    ]


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda m: m.pop("variants"), "`variants` is missing"),
        (lambda m: m.update(variants={}), "`variants` is not a list"),
        (lambda m: m["variants"][0].pop("files"), "`files` of variant grass_discard_p1 is missing or malformed"),
    ],
)  # fmt: skip
def test_validate_of_a_broken_manifest_is_a_clear_error(project, edit, message):
    assert CliRunner().invoke(main, ["build", "--no-validate"]).exit_code == 0
    path = project / "out" / "grass" / "manifest.json"
    manifest = json.loads(path.read_text())
    edit(manifest)
    path.write_text(json.dumps(manifest))
    result = CliRunner().invoke(main, ["validate", "out", *NO_GODOT])
    assert result.exit_code == 2
    assert result.stderr.splitlines()[0] == (
        f"error: out/grass/manifest.json is not a usable swaygen manifest: {message}"
    )


def test_an_empty_output_folder_name_is_an_error(project):
    result = CliRunner().invoke(main, ["build", "-o", "", "--no-validate"])
    assert result.exit_code == 2
    assert "the output folder is empty" in result.stderr
    assert sorted(p.name for p in project.iterdir()) == ["spec"]  # nothing built into cwd
    with pytest.raises(Exception, match="output folder is empty"):
        build(out_dir="")


def test_a_folder_without_effects_has_nothing_to_build(project):
    (project / "empty").mkdir()
    result = CliRunner().invoke(main, ["build", "empty", "--no-validate"])
    assert result.exit_code == 2
    assert result.stderr.splitlines() == [
        "error: nothing to build: no effect source (.sway) in empty"
    ]
    (project / "empty" / "lib.sway").write_text("term up(k: float) -> vec3 { vec3(0, k, 0) }\n")
    result = CliRunner().invoke(main, ["build", "empty", "--no-validate"])
    assert result.exit_code == 2
    assert "(1 library file(s) that define no effect)" in result.stderr
    assert not (project / "out").exists()


# ---- the random-kill test ----

KILL_SOURCES = {
    name: (
        f"effect {name} {{\n  param k: float = 1 in [0.5, 2]\n  input time: float @time\n"
        "  displace = vec3(0, 1, 0) * sin(time) * k * color.r\n}\n",
        f"effect {name} {{\n  param k: float = 1 in [0.5, 3]\n  input time: float @time\n"
        "  variants { players: 1, 2 }\n  displace = vec3(1, 0, 0) * cos(time * 2.0) * k\n}\n",
    )
    for name in ("alpha", "beta")
}


def _mix(seen: dict, expected: dict, name: str) -> dict:
    return {
        f: "".join(str(v) for v in (0, 1) if expected[name, v].get(f) == data) or "neither"
        for f, data in sorted(seen.items())
    } | {f"missing {v}": sorted(set(expected[name, v]) - set(seen)) for v in (0, 1)}


def _build_child(project: Path, steps: int | None, acks: int | None) -> None:
    """A forked child: one CLI build, then exit without running the parent's clean-up. With
    `steps`, before each step of writing its output (a file written or linked, a swap of two
    folders, the clean-up of the old set) it writes a byte to `steps` and waits for the parent
    to answer on `acks`: the parent kills it at the step it chose."""
    code = 3
    try:
        os.chdir(project)
        log = os.open(project.parent / "child.log", os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
        os.dup2(log, 1)
        os.dup2(log, 2)
        if steps is not None:
            for fn in ("_create", "_link_or_copy", "exchange", "recover_stage", "_remove_tree"):
                real = getattr(fileio, fn)

                def step(*args, _real=real, **kwargs):
                    os.write(steps, b"s")
                    os.read(acks, 1)
                    return _real(*args, **kwargs)

                setattr(fileio, fn, step)
        main(["build", "--no-validate"])
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else 3
    finally:
        os._exit(code)


def test_random_kills_leave_the_old_or_the_new_complete_set(tmp_path):
    """100 builds killed with SIGKILL at random moments (seeded): after each kill every effect
    folder is exactly the old or the new set of files (manifest included); the next build
    repairs any leftovers; `swaygen validate` passes at the end. A third of the kills land at a
    random time in a build; the rest at a random step of writing its output, a random fraction
    of a millisecond into that step (so also in the middle of writing a file)."""
    if not fileio._exchange_supported(tmp_path):
        pytest.skip("this file system cannot swap folders (renameat2 RENAME_EXCHANGE)")
    rng = random.Random(8)
    # The two complete sets of every effect, from clean builds (same layout: same `owner`).
    expected: dict[tuple[str, int], dict[str, bytes]] = {}
    for version in (0, 1):
        ref = tmp_path / f"ref{version}"
        (ref / "spec").mkdir(parents=True)
        for name, texts in KILL_SOURCES.items():
            (ref / "spec" / f"{name}.sway").write_text(texts[version])
        assert _run("build", "--no-validate", cwd=ref).returncode == 0
        for name in KILL_SOURCES:
            expected[name, version] = _snapshot(ref / "out" / name)
    old, new = set(expected["alpha", 0]), set(expected["alpha", 1])
    assert old - new and new - old and old & new  # files come, go, and change

    project = tmp_path / "project"
    (project / "spec").mkdir(parents=True)
    out = project / "out"
    current = {name: 0 for name in KILL_SOURCES}
    for name in KILL_SOURCES:
        (project / "spec" / f"{name}.sway").write_text(KILL_SOURCES[name][0])
    # Warm this process (imports, parser, templates), so a forked build spends its time on
    # compiling and writing.
    build(out_dir=tmp_path / "warm" / "out", sources=[project / "spec"])
    durations = [0.2]
    t_start = time.perf_counter()
    kinds = {"at a random time": 0, "at a random step": 0, "left a stage": 0}
    for i in range(100):
        for name in KILL_SOURCES:
            if rng.random() < 0.6:
                current[name] = 1 - current[name]
                (project / "spec" / f"{name}.sway").write_text(KILL_SOURCES[name][current[name]])
        repair = i % 10 == 9  # every tenth build runs to the end: it repairs what kills left
        at_step = not repair and rng.random() >= 1 / 3
        steps_r, steps_w = os.pipe()
        acks_r, acks_w = os.pipe()
        t0 = time.perf_counter()
        pid = os.fork()
        if pid == 0:
            _build_child(project, steps_w if at_step else None, acks_r)
        os.close(steps_w)
        os.close(acks_r)
        try:
            if repair:
                _, status = os.waitpid(pid, 0)
                log = (project.parent / "child.log").read_text()
                assert os.waitstatus_to_exitcode(status) == 0, log
                durations.append(time.perf_counter() - t0)
                for name in KILL_SOURCES:
                    assert _snapshot(out / name) == expected[name, current[name]], (i, name)
                assert _leftovers(out) == []
                continue
            if at_step:
                kinds["at a random step"] += 1
                for _ in range(rng.randint(1, 40)):
                    if not os.read(steps_r, 1):
                        break  # the build ended first
                    os.write(acks_w, b"a")
                time.sleep(rng.uniform(0, 0.0005))
            else:
                kinds["at a random time"] += 1
                time.sleep(rng.uniform(0, max(durations) * 1.1))
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
        finally:
            for fd in (steps_r, acks_w):
                os.close(fd)
        kinds["left a stage"] += out.is_dir() and any(
            p.name.endswith(".stage") for p in out.iterdir()
        )
        for name in KILL_SOURCES:
            folder = out / name
            if not folder.exists() and i < 9:
                continue  # no build has completed yet
            seen = _snapshot(folder)
            assert seen in (expected[name, 0], expected[name, 1]), (
                i,
                name,
                _mix(seen, expected, name),
            )
    elapsed = time.perf_counter() - t_start
    print(f"100 builds in {elapsed:.1f} s; kills: {kinds}")
    assert kinds["left a stage"] >= 20  # enough kills landed while output was being replaced
    proc = _run("build", "--no-validate", cwd=project)
    assert proc.returncode == 0, proc.stderr
    for name in KILL_SOURCES:
        assert _snapshot(out / name) == expected[name, current[name]]
    assert _leftovers(out) == []
    assert _run("build", "--check", cwd=project).returncode == 0
    proc = _run("validate", "out", *NO_GODOT, cwd=project)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_a_read_only_output_folder_fails_each_source_in_one_line(project, monkeypatch):
    """Read-only for real (chmod) where the tests do not run as root; as root, chmod does not
    stop writes, so every new file fails with EROFS instead."""
    assert CliRunner().invoke(main, ["build", "--no-validate"]).exit_code == 0
    before = _snapshot(project / "out")
    (project / "spec" / "grass.sway").write_text(SOURCE.replace("sin(time)", "cos(time)"))
    out = project / "out"
    if os.geteuid() == 0:
        reason = "Read-only file system"

        def read_only(path, data):
            raise OSError(errno.EROFS, reason, str(path))

        monkeypatch.setattr(fileio, "_create", read_only)
        monkeypatch.setattr(os, "mkdir", lambda p, *a, **k: read_only(p, b""))
    else:
        reason = "Permission denied"
        for d in (out, *(p for p in out.rglob("*") if p.is_dir())):
            d.chmod(0o555)
    try:
        result = CliRunner().invoke(main, ["build", "--no-validate"])
    finally:
        for d in (out, *(p for p in out.rglob("*") if p.is_dir())):
            d.chmod(0o755)
    assert result.exit_code == 2, result.output
    # The cache did not change (the failed source keeps its entry), so it is not written.
    assert result.stderr.splitlines() == [
        f"error: cannot write out/grass: {reason}",
        "1 source(s) failed: spec/grass.sway",
    ]
    assert "Traceback" not in result.stderr
    assert _snapshot(out) == before


def test_the_owner_keeps_its_folder_when_both_sources_changed(project):
    build()
    (project / "spec" / "grass.sway").write_text(SOURCE.replace("sin(time)", "sin(time * 2.0)"))
    (project / "spec" / "a_copy.sway").write_text(SOURCE.replace("sin(time)", "cos(time)"))
    result = build()  # a_copy.sway comes first, but grass.sway wrote out/grass
    assert [f.path for f in result.failures] == ["spec/a_copy.sway"]
    assert "also defined in spec/grass.sway" in result.failures[0].error.render()
    assert "time * 2.0" in (project / "out" / "grass" / "grass_discard_p1.wgsl").read_text()
    (project / "spec" / "grass.sway").write_text("effect e { displace = nope }\n")
    result = build()  # the owner fails: its folder stays its own
    assert sorted(f.path for f in result.failures) == ["spec/a_copy.sway", "spec/grass.sway"]
    assert "time * 2.0" in (project / "out" / "grass" / "grass_discard_p1.wgsl").read_text()


@pytest.mark.parametrize("changed", [False, True])
def test_files_swaygen_0_1_left_private_get_the_normal_mode(project, changed):
    old = os.umask(0o022)
    try:
        build()
        folder = project / "out" / "grass"
        for p in folder.iterdir():
            p.chmod(0o600)  # as mkstemp created them
        mtimes = {p.name: p.stat().st_mtime_ns for p in folder.iterdir()}
        if changed:
            (project / "spec" / "grass.sway").write_text(
                SOURCE.replace("in [0.1, 10]", "in [0.1, 12]")
            )
        result = build()
        assert {stat.S_IMODE(p.stat().st_mode) for p in folder.iterdir()} == {0o644}
        written = {p.name for p in result.written}
        assert bool(written) == changed
        for p in folder.iterdir():
            if p.name not in written:
                assert p.stat().st_mtime_ns == mtimes[p.name], p.name
    finally:
        os.umask(old)


def test_a_second_build_of_the_same_folder_waits_for_the_first(tmp_path):
    """Two builds of one `out/` (a watcher's and a manual one) must not overlap: the second
    would take the first's staged files for a killed build's leftovers. It waits on the
    flock of out/ itself, which a build holds from start to end."""
    import fcntl
    import time

    src = tmp_path / "fx"
    src.mkdir()
    (src / "grass.sway").write_text(SOURCE)
    out = tmp_path / "out"
    out.mkdir()
    fd = os.open(out, os.O_RDONLY)
    fcntl.flock(fd, fcntl.LOCK_EX)  # as a running build holds it
    try:
        cmd = [sys.executable, "-m", "swaygen", "build", str(src), "-o", str(out), "--no-validate"]
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        time.sleep(3)
        assert proc.poll() is None, "the second build ran while the first held the lock"
        assert not (out / "grass").exists()
    finally:
        os.close(fd)
    output, _ = proc.communicate(timeout=300)
    assert proc.returncode == 0, output
    assert (out / "grass" / "manifest.json").is_file()


def test_builds_into_a_folder_not_made_yet_still_exclude_each_other(tmp_path, monkeypatch):
    """The first build of a new `out/` used to lock its parent, and a second one, started once
    the first had made out/, locked out/ itself: both ran at once. A writing build now makes
    the folder before it locks it."""
    import importlib
    import threading
    import time

    build_step = importlib.import_module("swaygen.project.build")

    log = []

    def slow_build(*args, **kwargs):
        log.append("in")
        Path(args[1]).mkdir(parents=True, exist_ok=True)  # as a build writes its files
        time.sleep(0.5)
        log.append("out")
        return build_step.BuildResult()

    monkeypatch.setattr(build_step, "_build", slow_build)
    out = tmp_path / "new" / "out"
    first = threading.Thread(target=build_step.build, kwargs={"out_dir": out})
    second = threading.Thread(target=build_step.build, kwargs={"out_dir": out})
    first.start()
    time.sleep(0.2)
    second.start()
    first.join()
    second.join()
    assert log == ["in", "out", "in", "out"]


def test_a_user_file_replaced_while_the_build_staged_keeps_the_new_version(tmp_path):
    """A user's file is hard-linked into the stage; if a tool replaces it by rename before the
    swap (Unity rewrites .meta files so), the old folder, now the stage, holds the new version:
    it must win over the stale link. A killed build's stage is older than the folder: there
    the folder's file stays."""
    from swaygen.project.fileio import recover_stage

    for swapped, expected in ((True, "new"), (False, "current")):
        folder, stage = tmp_path / f"grass{swapped}", tmp_path / f".grass{swapped}.stage"
        folder.mkdir()
        stage.mkdir()
        (folder / "grass.shader.meta").write_text("current")
        (stage / "grass.shader.meta").write_text("new")  # another inode
        recover_stage(stage, folder, swapped=swapped)
        assert (folder / "grass.shader.meta").read_text() == expected
        assert not stage.exists()


def test_build_list_prints_exactly_what_a_build_then_writes(tmp_path):
    """`build --list` (issue 12) writes nothing and prints one path a line: the very files the
    build then writes (the manifest and the Unity driver included)."""
    src = tmp_path / "fx"
    src.mkdir()
    (src / "grass.sway").write_text(SOURCE)
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "swaygen", "build", str(src), "-o", str(out), "--no-validate"]
    listed = subprocess.run([*cmd, "--list"], capture_output=True, text=True, timeout=300)
    assert listed.returncode == 0, listed.stderr
    assert not out.exists()
    subprocess.run(cmd, check=True, capture_output=True, timeout=300)
    written = sorted(str(p) for p in out.rglob("*") if p.is_file() and not p.name.startswith("."))
    assert listed.stdout.splitlines() == written
    # 4 variants (alpha x players 1, 2): the effect's folder and the Unity C# files
    assert len(written) == effect_files(4) + engine_files()
