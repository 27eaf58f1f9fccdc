"""swaygen in the build systems and CI that engine teams run (issue 12): `build --depfile`, the
CMake package (`swaygen_add_effects`) under a real CMake + Ninja build, and the pre-commit hook.
cmake and ninja install from PyPI with the `test` extra: a missing one is a failure."""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
import tomllib
from pathlib import Path

import cmake
import ninja
import pytest
import yaml
from expected import effect_files, engine_files
from test_cli import _swaygen as _run_swaygen

from swaygen.diagnostics import SwayError
from swaygen.front.loader import library_path
from swaygen.hashes import package_files
from swaygen.project import depfile
from swaygen.project.cache import BuildCache
from swaygen.resources import PACKAGE_DIR

ROOT = Path(__file__).resolve().parent.parent
NINJA = str(Path(ninja.BIN_DIR) / "ninja")
CMAKE = str(Path(cmake.CMAKE_BIN_DIR) / "cmake")
# Child processes (swaygen, and the build steps under cmake and ninja) run in other folders: a
# relative PYTHONPATH would give them another swaygen than the one under test.
ENV = {
    **os.environ,
    "PYTHONPATH": os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")]),
}


def _swaygen(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    """`python -m swaygen ARGS` in a child process, in `cwd`, running this checkout's code."""
    return _run_swaygen(*args, cwd=cwd, env=ENV)


LIB = """
term bend(t: float) -> vec3 {
  vec3(0, 1, 0) * sin(t) * 0.5
}
"""
ALPHA = """import "lib/bend.sway"
import std
effect alpha {
  input time: float @time
  variants { alpha: discard }
  displace = bend(time) * color.r
}
"""
BETA = """effect beta {
  input time: float @time
  variants { alpha: discard }
  displace = vec3(1, 0, 0) * sin(time) * color.r
}
"""


def _project(root: Path) -> Path:
    """fx/a.sway (imports fx/lib/bend.sway and std) and more/b.sway (imports nothing): two
    folders, so each source alone has other import roots than both together."""
    (root / "fx" / "lib").mkdir(parents=True)
    (root / "more").mkdir()
    (root / "fx" / "lib" / "bend.sway").write_text(LIB)
    (root / "fx" / "a.sway").write_text(ALPHA)
    (root / "more" / "b.sway").write_text(BETA)
    return root


# ---- the depfile ----


def test_escape_follows_the_rules_make_and_ninja_read():
    assert depfile.escape("out/grass/grass.wgsl") == "out/grass/grass.wgsl"
    assert depfile.escape("my project/a.sway") == "my\\ project/a.sway"
    assert depfile.escape("a\tb") == "a\\\tb"
    assert depfile.escape("take#2/a.sway") == "take\\#2/a.sway"
    assert depfile.escape("$HOME/a.sway") == "$$HOME/a.sway"
    # backslashes before a blank are doubled (2N+1: N of them, then the blank); others stay
    assert depfile.escape("a\\ b") == "a\\\\\\ b"
    assert depfile.escape("a\\b") == "a\\b"
    assert depfile.escape("/p/a:b.sway") == "/p/a\\:b.sway"  # Make's bare `:` ends the targets
    with pytest.raises(SwayError, match="misread a final `:`"):
        depfile.escape("/p/a:")
    with pytest.raises(SwayError, match="contains a newline"):
        depfile.escape("a\nb")


def test_render_is_one_rule_sorted_without_repeats():
    text = depfile.render(
        [Path("out/b.wgsl"), Path("out/a b.wgsl"), Path("out/b.wgsl")],
        [Path("/p/z.sway"), Path("/p/a.sway"), Path("/p/z.sway")],
    )
    assert text == "out/a\\ b.wgsl \\\nout/b.wgsl: \\\n  /p/a.sway \\\n  /p/z.sway\n"


def test_real_ninja_reads_back_every_awkward_path(tmp_path):
    """The depfile parser that matters is the build tool's: Ninja (`deps = gcc`, as CMake sets
    it) must read back exactly the paths written."""
    names = ["plain.sway", "with space.sway", "cost$5.sway", "take#2.sway", "back\\ slash.sway"]
    names += ["a:b.sway", "c: d.sway"]
    inputs = []
    for name in names:
        (tmp_path / name).write_text("")
        inputs.append(tmp_path / name)
    (tmp_path / "pre.d").write_text(depfile.render([Path("o 1"), Path("o2")], inputs))
    (tmp_path / "build.ninja").write_text(
        "rule gen\n  command = cp pre.d out.d && touch 'o 1' o2\n  depfile = out.d\n"
        "  deps = gcc\nbuild o$ 1 o2: gen\n"
    )
    subprocess.run([NINJA], cwd=tmp_path, check=True, capture_output=True, timeout=60)
    listed = subprocess.run(
        [NINJA, "-t", "deps", "o2"], cwd=tmp_path, capture_output=True, text=True, timeout=60
    ).stdout.splitlines()
    assert listed[0].startswith(f"o2: #deps {len(names)}, ")
    assert [line.strip() for line in listed[1:] if line.strip()] == sorted(map(str, inputs))


def test_real_make_reads_back_a_colon_in_a_path(tmp_path):
    """GNU Make takes a bare `:` for the end of the targets (`o2: a:b` stops with "target
    pattern contains no '%'"): escaped, Make reads each path back whole, and a newer one
    reruns the rule."""
    inputs = [tmp_path / "a:b.sway", tmp_path / "c: d.sway", tmp_path / "plain.sway"]
    for path in inputs:
        path.write_text("")
        os.utime(path, (1_000_000, 1_000_000))
    (tmp_path / "pre.d").write_text(depfile.render([Path("o2")], inputs))
    (tmp_path / "Makefile").write_text("o2:\n\t@echo '$^' > o2\ninclude pre.d\n")
    make = lambda: subprocess.run(  # noqa: E731
        ["make"], cwd=tmp_path, capture_output=True, text=True, timeout=60
    )
    first = make()
    assert first.returncode == 0, first.stderr
    assert (tmp_path / "o2").read_text() == " ".join(map(str, inputs)) + "\n"
    assert "is up to date" in make().stdout
    os.utime(inputs[0])  # now: newer than o2
    (tmp_path / "o2").unlink()
    (tmp_path / "o2").write_text("")
    os.utime(tmp_path / "o2", (2_000_000, 2_000_000))
    assert make().returncode == 0
    assert (tmp_path / "o2").read_text() == " ".join(map(str, inputs)) + "\n"


def _rule(text: str) -> tuple[list[str], list[str]]:
    """The targets and prerequisites of a one-rule depfile of plain paths."""
    head, _, tail = text.partition(":")
    split = lambda part: [p for p in part.replace("\\\n", " ").split() if p]  # noqa: E731
    return split(head), split(tail)


def test_depfile_names_every_output_and_every_input_and_survives_a_cached_rebuild(tmp_path):
    project = _project(tmp_path)
    args = ["build", "fx", "more", "-o", "out", "-t", "wgsl", "-t", "glsl300es", "--no-validate"]
    listed = _swaygen(*args, "--list", "--depfile", "listed.d", cwd=project)
    assert listed.returncode == 0, listed.stderr
    assert not (project / "out").exists()  # --list with --depfile still writes no output
    built = _swaygen(*args, "--depfile", "deps/fx.d", cwd=project)
    assert built.returncode == 0, built.stderr
    text = (project / "deps" / "fx.d").read_text()
    assert (project / "listed.d").read_text() == text  # the same rule, without building
    outputs, inputs = _rule(text)
    files = sorted(
        p.relative_to(project).as_posix()
        for p in (project / "out").rglob("*")
        if p.is_file() and not p.name.startswith(".")
    )
    assert outputs == files == listed.stdout.split()
    assert len(outputs) == 8  # 2 effects x (wgsl, gles300 vert + frag, manifest)
    own = {str(p) for p in package_files()}
    assert set(inputs) == own | {
        str(project / "fx" / "a.sway"),
        str(project / "more" / "b.sway"),
        str(project / "fx" / "lib" / "bend.sway"),
        str(library_path("std")),
    }
    assert str(PACKAGE_DIR / "front" / "sway.lark") in own and len(own) > 50
    assert str(PACKAGE_DIR / "targets" / "wgsl" / "templates" / "shader.wgsl.j2") in own

    # a no-change rebuild (every source from the cache) writes the same depfile, untouched
    before = (project / "deps" / "fx.d").stat().st_mtime_ns
    again = _swaygen(*args, "--depfile", "deps/fx.d", cwd=project)
    assert "2 source(s) unchanged" in again.stdout
    assert (project / "deps" / "fx.d").read_text() == text
    assert (project / "deps" / "fx.d").stat().st_mtime_ns == before

    # a failing source: exit 2 and the depfile is left as it was
    (project / "more" / "b.sway").write_text("effect beta {")
    failed = _swaygen(*args, "--depfile", "deps/fx.d", cwd=project)
    assert failed.returncode == 2
    assert (project / "deps" / "fx.d").read_text() == text


def test_depfile_with_check_is_a_usage_error_and_an_unwritable_one_is_one_line(tmp_path):
    project = _project(tmp_path)
    check = _swaygen("build", "fx", "more", "--check", "--depfile", "x.d", cwd=project)
    assert check.returncode == 2
    assert "--depfile does not go with --check" in check.stderr
    (project / "ro").write_text("a file, not a folder")
    bad = _swaygen("build", "fx", "-t", "wgsl", "--no-validate", "--depfile", "ro/x.d", cwd=project)
    assert bad.returncode == 2
    assert "error: cannot write ro/x.d: ro is not a folder" in bad.stderr
    assert "Traceback" not in bad.stderr


def test_list_file_is_what_list_prints_and_is_left_alone_when_the_same(tmp_path):
    """--list-file: the CMake module's configure dependency, so it changes only with the set of
    files (a comment edit leaves it, and its modification time, alone)."""
    project = _project(tmp_path)
    args = ["build", "more", "-t", "wgsl", "--no-validate", "--list-file", "files.txt"]
    listed = _swaygen("build", "more", "-t", "wgsl", "--list", cwd=project).stdout
    assert listed == "out/beta/beta_discard.wgsl\nout/beta/manifest.json\n"
    assert _swaygen(*args, cwd=project).returncode == 0
    files = project / "files.txt"
    assert files.read_text() == listed
    stamp = files.stat().st_mtime_ns
    source = project / "more" / "b.sway"
    source.write_text("// a comment\n" + BETA)
    assert _swaygen(*args, cwd=project).returncode == 0
    assert files.stat().st_mtime_ns == stamp
    source.write_text(BETA.replace("alpha: discard", "alpha: discard, blend"))
    assert _swaygen(*args, cwd=project).returncode == 0
    assert files.read_text() == (
        "out/beta/beta_blend.wgsl\nout/beta/beta_discard.wgsl\nout/beta/manifest.json\n"
    )
    source.write_text("effect beta { displace = }\n")  # failed: the list stays as it was
    assert _swaygen(*args, cwd=project).returncode == 2
    assert "beta_blend.wgsl" in files.read_text()
    check = _swaygen("build", "more", "--check", "--list-file", "x.txt", cwd=project)
    assert check.returncode == 2 and "--list-file does not go with --check" in check.stderr


def test_validation_results_are_merged_into_the_cache_another_build_saved(tmp_path):
    """Validation runs after a build let the output lock go; a parallel build of another source
    of the same folder (the CMake steps) may have saved the cache since. Its entries stay."""
    project = _project(tmp_path)
    args = ["-o", "out", "-t", "wgsl", "--no-validate"]
    assert _swaygen("build", "fx/a.sway", *args, cwd=project).returncode == 0
    mine = BuildCache.load(project / "out")  # what build a's validation loaded
    assert _swaygen("build", "more/b.sway", *args, cwd=project).returncode == 0
    mine.validated["job"] = True
    mine.save_merged()
    saved = BuildCache.load(project / "out")
    assert sorted(saved.sources) == ["../fx/a.sway", "../more/b.sway"]
    assert saved.validated == {"job": True}


# ---- CMake + Ninja ----


def _configure(project: Path, targets: str) -> Path:
    proc = _run_cmake(project, targets)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return project / "build"


def _run_cmake(project: Path, targets: str) -> subprocess.CompletedProcess[str]:
    (project / "CMakeLists.txt").write_text(
        "cmake_minimum_required(VERSION 3.20)\nproject(fx NONE)\n"
        "find_package(swaygen CONFIG REQUIRED)\n"
        "swaygen_add_effects(TARGET shaders ALL SOURCES fx/a.sway more/b.sway\n"
        f"                    TARGETS {targets} NO_VALIDATE)\n"
    )
    cmake_dir = _swaygen("cmake-dir", cwd=project).stdout.strip()
    assert Path(cmake_dir) == PACKAGE_DIR / "cmake"
    return subprocess.run(
        [
            CMAKE,
            "-S",
            str(project),
            "-B",
            str(project / "build"),
            "-G",
            "Ninja",
            f"-DCMAKE_MAKE_PROGRAM={NINJA}",
            f"-Dswaygen_DIR={cmake_dir}",
            f"-DSWAYGEN_EXECUTABLE={sys.executable};-m;swaygen",
        ],
        env=ENV,
        capture_output=True,
        text=True,
        timeout=300,
    )


def _ninja(build: Path, *args: str) -> str:
    proc = subprocess.run(
        [NINJA, "-d", "explain", *args],
        cwd=build,
        env=ENV,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc.stdout + proc.stderr


def _steps(log: str) -> list[str]:
    """The steps ninja ran, by their description (`[1/2] swaygen fx/a.sway`)."""
    return sorted(re.findall(r"^\[\d+/\d+\] (.*)$", log, re.M))


def _mtimes(folder: Path) -> dict[str, int]:
    return {
        p.relative_to(folder).as_posix(): p.stat().st_mtime_ns
        for p in folder.rglob("*")
        if p.is_file() and not p.name.startswith(".")
    }


def test_cmake_and_ninja_rebuild_exactly_the_effects_whose_inputs_changed(tmp_path):
    project = _project(tmp_path / "my project")  # a space on the way, escaped in the depfile
    build = _configure(project, "wgsl glsl300es")
    out = build / "shaders"

    first = _ninja(build)
    assert _steps(first) == ["swaygen fx/a.sway", "swaygen more/b.sway"]
    stamps = _mtimes(out)
    assert sorted(stamps) == [
        "alpha/alpha_discard.gles300.frag",
        "alpha/alpha_discard.gles300.vert",
        "alpha/alpha_discard.wgsl",
        "alpha/manifest.json",
        "beta/beta_discard.gles300.frag",
        "beta/beta_discard.gles300.vert",
        "beta/beta_discard.wgsl",
        "beta/manifest.json",
    ]

    second = _ninja(build)
    assert "ninja: no work to do." in second and not _steps(second)

    # the library only fx/a.sway imports: only a's step runs, and only the files the
    # displacement is in change (the fragment shader and manifest do not mention it)
    lib = project / "fx" / "lib" / "bend.sway"
    lib.write_text(LIB.replace("0.5", "0.25"))
    edited = _ninja(build)
    assert _steps(edited) == ["swaygen fx/a.sway"]
    assert "most recent input" in edited and "lib/bend.sway" in edited  # ninja's reason
    now = _mtimes(out)
    assert sorted(k for k in now if now[k] != stamps[k]) == [
        "alpha/alpha_discard.gles300.vert",
        "alpha/alpha_discard.wgsl",
    ]
    assert "ninja: no work to do." in _ninja(build)

    # touched but not changed: a's step runs, finds it all fresh, rewrites nothing, and
    # ninja (restat) is then content
    stamps = _mtimes(out)
    os.utime(lib)
    assert _steps(_ninja(build)) == ["swaygen fx/a.sway"]
    assert _mtimes(out) == stamps
    assert "ninja: no work to do." in _ninja(build)

    # an effect source: b's step runs, and nothing else: no configure (the sources are not
    # configure dependencies; the lists of their files are, and b's is as it was)
    (project / "more" / "b.sway").write_text(BETA.replace("vec3(1, 0, 0)", "vec3(2, 0, 0)"))
    rebuilt = _ninja(build)
    assert _steps(rebuilt) == ["swaygen more/b.sway"]
    assert "Re-running CMake" not in rebuilt
    now = _mtimes(out)
    assert sorted(k for k in now if now[k] != stamps[k]) == [
        "beta/beta_discard.gles300.vert",
        "beta/beta_discard.wgsl",
    ]
    assert "ninja: no work to do." in _ninja(build)


def test_cmake_an_edit_reruns_one_step_and_never_configure(tmp_path):
    """The issue's case: a comment in one .sway is one step (ninja's log says which), no
    configure; a syntax error is that step's failure, with the .sway location, not a configure
    error; only a change in a source's set of files reconfigures, at the next build."""
    project = _project(tmp_path / "p")
    build = _configure(project, "wgsl")
    _ninja(build)
    source = project / "more" / "b.sway"
    regenerate = "Re-running CMake"

    logged = len((build / ".ninja_log").read_text().splitlines())
    source.write_text("// a comment\n" + BETA)
    edited = _ninja(build)
    assert _steps(edited) == ["swaygen more/b.sway"] and regenerate not in edited
    assert "most recent input" in edited and "more/b.sway" in edited  # ninja's reason
    # what ninja ran, from its log: b's step (its files and stamp), and no build.ninja
    log = (build / ".ninja_log").read_text().splitlines()
    # (CMake names each output twice, relative and absolute: ninja logs both)
    ran = {line.split("\t")[3].removeprefix(f"{build}/") for line in log[logged:]}
    assert sorted(ran) == [
        f"CMakeFiles/shaders.swaygen/{_stamp_of(build, 'b')}",
        "shaders/beta/beta_discard.wgsl",
        "shaders/beta/manifest.json",
    ]
    assert not any(line.endswith("build.ninja") for line in log)  # never configured again
    assert "ninja: no work to do." in _ninja(build)

    source.write_text(BETA.replace("displace =", "displace = ("))
    failed = _ninja_fails(build)
    assert _steps(failed) == ["swaygen more/b.sway"] and regenerate not in failed
    assert "FAILED: " in failed and "more/b.sway:4:" in failed and "error:" in failed
    assert "CMake Error" not in failed
    again = _ninja_fails(build)  # still failing: the step runs again (nothing was recorded)
    assert _steps(again) == ["swaygen more/b.sway"] and "more/b.sway:4:" in again

    # fixed, with a second variant: the step writes the new files; the next build
    # reconfigures (b's list of files changed) and the new files are then outputs
    source.write_text(BETA.replace("alpha: discard", "alpha: discard, blend"))
    fixed = _ninja(build)
    assert _steps(fixed) == ["swaygen more/b.sway"] and regenerate not in fixed
    assert (build / "shaders" / "beta" / "beta_blend.wgsl").is_file()
    after = _ninja(build)
    assert regenerate in after
    query = subprocess.run(
        [NINJA, "-t", "query", "shaders/beta/beta_blend.wgsl"],
        cwd=build,
        capture_output=True,
        text=True,
        timeout=60,
    ).stdout
    assert "input: CUSTOM_COMMAND" in query, query
    assert "ninja: no work to do." in _ninja(build)


def _stamp_of(build: Path, stem: str) -> str:
    (stamp,) = (build / "CMakeFiles" / "shaders.swaygen").glob(f"{stem}-*.stamp")
    return stamp.name


def _ninja_fails(build: Path) -> str:
    proc = subprocess.run(
        [NINJA, "-d", "explain"], cwd=build, env=ENV, capture_output=True, text=True, timeout=300
    )
    assert proc.returncode != 0, proc.stdout + proc.stderr
    return proc.stdout + proc.stderr


def test_cmake_configures_a_broken_source_and_its_step_fails(tmp_path):
    """A source that does not compile when CMake configures is no configure error (it once was,
    at swaygenConfig.cmake:123): configure says so in one line, and the build step fails with
    swaygen's diagnostic; fixed, it builds, and the next build declares its files."""
    project = _project(tmp_path / "p")
    source = project / "more" / "b.sway"
    source.write_text("effect beta { displace = }\n")
    proc = _run_cmake(project, "wgsl")
    assert proc.returncode == 0, proc.stderr
    assert "CMake Error" not in proc.stderr and "cmake_policy" not in proc.stderr
    assert "more/b.sway does not build now" in proc.stdout
    build = project / "build"
    failed = _ninja_fails(build)
    assert "more/b.sway:1:25: error: unexpected end of this `displace`" in failed
    assert "swaygen fx/a.sway" in _steps(failed)  # the other source builds
    source.write_text(BETA)
    assert _steps(_ninja(build)) == ["swaygen more/b.sway"]
    assert "Re-running CMake" in _ninja(build)
    assert "ninja: no work to do." in _ninja(build)


def test_cmake_unity_driver_is_one_step_after_the_effects(tmp_path):
    """out/swaygen-unity/ is written from every effect's manifest: one step owns it."""
    project = _project(tmp_path)
    build = _configure(project, "unity")
    first = _ninja(build)
    assert _steps(first) == [
        "swaygen Unity driver of shaders",
        "swaygen fx/a.sway",
        "swaygen more/b.sway",
    ]
    # the per-source steps share the cache with it (the same import roots): nothing compiled
    files = 2 * effect_files(1, ["unity"]) + engine_files(["unity"])
    assert (
        f"built 2 effect(s), 2 variant(s), {files} file(s) (0 written, {files} unchanged, "
        "0 removed, 2 source(s) unchanged)" in first
    )
    driver = build / "shaders" / "swaygen-unity" / "SwaygenDriver.cs"
    text = driver.read_text()
    assert "alpha" in text and "beta" in text
    query = subprocess.run(
        [NINJA, "-t", "query", "shaders/swaygen-unity/SwaygenDriver.cs"],
        cwd=build,
        capture_output=True,
        text=True,
        timeout=60,
    ).stdout
    assert "shaders/alpha/manifest.json" in query and "shaders/beta/manifest.json" in query
    assert "ninja: no work to do." in _ninja(build)


# ---- pre-commit ----


def test_pre_commit_hook_runs_the_real_check_fresh_0_stale_1(tmp_path):
    (hook,) = yaml.safe_load((ROOT / ".pre-commit-hooks.yaml").read_text())
    assert hook["id"] == "swaygen-check"
    assert hook["language"] == "python"  # pre-commit installs this package for it
    assert hook["pass_filenames"] is False  # the check is of the whole project
    files = re.compile(hook["files"])
    assert files.search("spec/grass.sway") and files.search("out/grass/manifest.json")
    assert not files.search("README.md") and not files.search("src/game.cpp")
    entry = shlex.split(hook["entry"])
    assert entry == ["swaygen", "build", "--check"]
    scripts = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
    assert scripts[entry[0]] == "swaygen.cli:main"  # the console script pip installs

    project = tmp_path
    (project / "spec").mkdir()
    (project / "spec" / "beta.sway").write_text(BETA)
    build = _swaygen("build", "--no-validate", cwd=project)
    assert build.returncode == 0, build.stderr
    fresh = _swaygen(*entry[1:], cwd=project)
    assert fresh.returncode == 0, fresh.stdout + fresh.stderr
    assert "out: up to date" in fresh.stdout
    (project / "spec" / "beta.sway").write_text(BETA.replace("sin(time)", "cos(time)"))
    stale = _swaygen(*entry[1:], cwd=project)
    assert stale.returncode == 1
    assert "stale: out/beta/beta_discard.wgsl" in stale.stdout
