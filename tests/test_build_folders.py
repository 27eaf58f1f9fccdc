"""Building named folders (issue: a new user's build-step bugs): every .sway file in a folder is
at least parsed, a named folder is the complete set of effect sources under it (as the default
`spec/` is), and the summary lines say what happened."""

from __future__ import annotations

import fcntl
import json
import os
import threading
from pathlib import Path

import pytest
from click.testing import CliRunner
from expected import effect_files, engine_files
from test_build_step import SOURCE  # the small two-variant effect `grass`

from swaygen.cli import main

# What one SOURCE-like effect (4 variants) writes: FOLDER files in its folder, ENGINE in
# swaygen-unity/ (shared by every effect of the output folder).
FOLDER = effect_files(4)
ENGINE = engine_files()
FILES = FOLDER + ENGINE
LIB = "term up(k: float) -> vec3 { vec3(0, k, 0) }\n"


def _build(*args: str):
    return CliRunner().invoke(main, ["build", *args])


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {
        p.relative_to(folder).as_posix(): p.read_bytes() for p in folder.rglob("*") if p.is_file()
    }


@pytest.fixture
def fx(tmp_path, monkeypatch) -> Path:
    """fx/grass.sway and fx/moss.sway, built into out/ (the working directory is tmp_path)."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "fx").mkdir()
    (tmp_path / "fx" / "grass.sway").write_text(SOURCE.lstrip())
    (tmp_path / "fx" / "moss.sway").write_text(SOURCE.lstrip().replace("grass", "moss"))
    first = _build("fx", "-o", "out", "--no-validate")
    assert first.exit_code == 0, first.output
    return tmp_path


BROKEN = {
    "mistyped": (
        lambda text: text.replace("effect grass", "efect grass"),
        [
            "fx/grass.sway:1:1: error: unexpected `efect`, expected `effect`, `import`, "
            "`layout` or `term`",
            "   1 | efect grass {",
            "       ^^^^^",
        ],
    ),
    "capitalised": (
        lambda text: text.replace("effect grass", "Effect grass"),
        [
            "fx/grass.sway:1:1: error: unexpected `Effect`, expected `effect`, `import`, "
            "`layout` or `term`",
            "   1 | Effect grass {",
            "       ^^^^^^",
        ],
    ),
    "unclosed comment": (
        lambda text: "/* header\n" + text,
        [
            "fx/grass.sway:1:1: error: unterminated block comment",
            "   1 | /* header",
            "       ^^",
            "  = hint: close it with `*/`",
        ],
    ),
}


@pytest.mark.parametrize("kind", sorted(BROKEN))
def test_an_effect_file_a_folder_build_cannot_parse_is_an_error(fx, kind):
    edit, diagnostic = BROKEN[kind]
    grass = fx / "fx" / "grass.sway"
    grass.write_text(edit(grass.read_text()))
    before = _snapshot(fx / "out")
    named = _build("fx/grass.sway", "-o", "out", "--no-validate")
    result = _build("fx", "-o", "out", "--no-validate")
    assert result.exit_code == named.exit_code == 2
    # the same located diagnostic as when the file is named
    assert result.stderr.splitlines() == named.stderr.splitlines()
    assert result.stderr.splitlines() == [*diagnostic, "1 source(s) failed: fx/grass.sway"]
    assert result.stdout.startswith(
        f"1 source(s) failed; built 1 effect(s), 4 variant(s), {FILES} file(s) (0 written, "
        f"{FILES} unchanged, 0 removed, 1 source(s) unchanged) in "
    )
    assert _snapshot(fx / "out") == before  # grass's previous output is left as it was
    check = _build("fx", "-o", "out", "--check")
    assert check.exit_code == 2
    assert check.stdout.splitlines()[0] == (
        f"out: 1 source(s) failed and were not checked ({FILES} files checked)"
    )
    listed = _build("fx", "-o", "out", "--list")
    assert listed.exit_code == 2
    assert listed.stderr.splitlines()[0] == diagnostic[0]
    assert "out/moss/manifest.json" in listed.stdout.splitlines()


def test_a_folder_whose_only_effect_is_broken_says_why_not_nothing_to_build(fx):
    (fx / "fx" / "moss.sway").unlink()
    grass = fx / "fx" / "grass.sway"
    grass.write_text(grass.read_text().replace("effect grass", "efect grass"))
    result = _build("fx", "-o", "out", "--no-validate")
    assert result.exit_code == 2
    assert result.stderr.splitlines()[0] == BROKEN["mistyped"][1][0]
    assert "nothing to build" not in result.output
    assert (fx / "out" / "grass" / "manifest.json").is_file()  # kept: its source failed


def test_a_library_nothing_imports_is_one_warning_and_an_imported_one_none(fx):
    (fx / "fx" / "lib.sway").write_text(LIB)
    result = _build("fx", "-o", "out", "--no-validate")
    assert result.exit_code == 0, result.output
    assert result.stderr.splitlines() == [
        "warning: fx/lib.sway defines no effect and no source of this build imports it: "
        "nothing was built from it"
    ]
    grass = fx / "fx" / "grass.sway"
    grass.write_text('import "lib.sway"\n' + grass.read_text().replace("vec3(0, 1, 0)", "up(1)"))
    for _ in range(2):  # compiled, then fresh in the cache (its deps name the library)
        result = _build("fx", "-o", "out", "--no-validate")
        assert result.exit_code == 0, result.output
        assert result.stderr == ""
    assert "2 source(s) unchanged" in result.stdout


def test_a_broken_library_is_reported_once_whoever_imports_it(fx):
    (fx / "fx" / "lib.sway").write_text("term up(k: float) -> vec3 { vec3(0, k, 0 }\n")
    result = _build("fx", "-o", "out", "--no-validate")  # nothing imports it: parsed alone
    assert result.exit_code == 2
    assert result.stderr.splitlines()[0].startswith("fx/lib.sway:1:")
    assert result.stderr.splitlines()[-1] == "1 source(s) failed: fx/lib.sway"
    grass = fx / "fx" / "grass.sway"
    grass.write_text('import "lib.sway"\n' + grass.read_text())
    result = _build("fx", "-o", "out", "--no-validate")  # grass imports it: grass fails
    assert result.exit_code == 2
    assert [line for line in result.stderr.splitlines() if ": error:" in line] == [
        result.stderr.splitlines()[0]
    ]
    assert result.stderr.splitlines()[-1] == "1 source(s) failed: fx/grass.sway"


def test_an_effect_commented_out_in_a_folder_drops_its_output(fx):
    moss = fx / "fx" / "moss.sway"
    moss.write_text("".join(f"// {line}\n" for line in moss.read_text().splitlines()))
    (fx / "out" / "moss" / "moss.meta").write_text("the user's\n")
    check = _build("fx", "-o", "out", "--check")
    assert check.exit_code == 1
    assert "stale: out/moss/moss_blend_p2.wgsl" in check.stdout.splitlines()
    assert (
        check.stdout.splitlines()[-1] == f"out: {FILES} stale ({FOLDER * 2 + ENGINE} files checked)"
    )
    result = _build("fx", "-o", "out", "--no-validate")
    assert result.exit_code == 0, result.output
    assert "warning: fx/moss.sway defines no effect" in result.stderr
    assert (
        f"({ENGINE} written, {FOLDER} unchanged, {FOLDER} removed, 1 source(s) unchanged)"
        in result.stdout
    )
    assert sorted(p.name for p in (fx / "out" / "moss").iterdir()) == ["moss.meta"]
    driver = (fx / "out" / "swaygen-unity" / "SwaygenDriver.cs").read_text()
    assert "moss" not in driver and "grass" in driver


# ---- a named folder is the complete set of effects under it ----


def test_a_named_folder_prunes_like_the_default_build(fx, tmp_path):
    (tmp_path / "spec").mkdir()
    for name in ("fern", "bush"):
        (tmp_path / "spec" / f"{name}.sway").write_text(SOURCE.replace("grass", name))
    assert _build("spec", "--no-validate").exit_code == 0  # out/ now has fx's and spec's
    (tmp_path / "spec" / "bush.sway").unlink()
    for args in (["spec", "-o", "out"], []):  # `build spec -o out` is `build`
        check = _build(*args, "--check")
        assert check.exit_code == 1, check.output
        stale = [line for line in check.stdout.splitlines() if line.startswith("stale: ")]
        assert len(stale) == FILES  # bush's folder, and the driver that names it
        assert "stale: out/bush/manifest.json" in stale
        assert "stale: out/swaygen-unity/SwaygenDriver.cs" in stale
        assert (
            check.stdout.splitlines()[-1]
            == f"out: {FILES} stale ({FOLDER * 2 + ENGINE} files checked)"
        )
    result = _build("spec", "--no-validate")
    assert result.exit_code == 0, result.output
    assert (
        f"({ENGINE} written, {FOLDER} unchanged, {FOLDER} removed, 1 source(s) unchanged)"
        in result.stdout
    )
    assert not (tmp_path / "out" / "bush").exists()
    # fx's effects, from another folder, are left alone and stay in the Unity driver
    assert (tmp_path / "out" / "moss" / "manifest.json").is_file()
    driver = (tmp_path / "out" / "swaygen-unity" / "SwaygenDriver.cs").read_text()
    assert all(name in driver for name in ("moss", "grass", "fern")) and "bush" not in driver
    assert _build("--check").stdout.splitlines()[-1] == f"out: up to date ({FILES} files checked)"


def test_outputs_of_sources_outside_the_named_folders_are_left_alone(fx, tmp_path):
    (tmp_path / "fx" / "moss.sway").unlink()  # gone, but not under the folder built
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "fern.sway").write_text(SOURCE.replace("grass", "fern"))
    assert _build("other", "-o", "out", "--no-validate").exit_code == 0
    before = _snapshot(tmp_path / "out" / "moss")
    check = _build("other", "-o", "out", "--check")
    assert check.exit_code == 0, check.output
    assert _build("other", "-o", "out", "--no-validate").exit_code == 0
    assert _snapshot(tmp_path / "out" / "moss") == before
    # the folder it was under, now without an effect source, removes it
    (tmp_path / "fx" / "grass.sway").unlink()
    result = _build("fx", "-o", "out", "--no-validate")
    assert result.exit_code == 0, result.output
    assert not (tmp_path / "out" / "moss").exists() and not (tmp_path / "out" / "grass").exists()
    assert (tmp_path / "out" / "fern" / "manifest.json").is_file()
    assert _build("fx", "-o", "out", "--no-validate").exit_code == 2  # now: nothing to build


# ---- the command line ----


def test_check_and_list_do_not_go_together(fx):
    result = _build("fx", "-o", "out", "--check", "--list")
    assert result.exit_code == 2
    assert result.stderr.splitlines()[-1] == (
        "Error: --check and --list do not go together: --check compares OUT with a build, "
        "--list prints what a build would write"
    )
    assert result.stdout == ""


def test_a_build_that_must_wait_for_the_lock_says_so(fx):
    fd = os.open(fx / "out", os.O_RDONLY)
    fcntl.flock(fd, fcntl.LOCK_EX)  # another build of out/, as far as flock can tell
    released = threading.Event()

    def release() -> None:
        released.set()
        os.close(fd)

    timer = threading.Timer(0.5, release)
    timer.start()
    try:
        result = _build("fx", "-o", "out", "--no-validate")
    finally:
        timer.cancel()
        if not released.is_set():
            os.close(fd)
    assert released.is_set()
    assert result.exit_code == 0, result.output
    assert result.stderr.splitlines() == ["waiting for another build of out to finish"]
    # and without another build, no word
    assert _build("fx", "-o", "out", "--no-validate").stderr == ""


def test_the_manifest_of_a_user_folder_is_not_read_for_the_unity_driver(fx):
    notes = fx / "out" / "notes"
    notes.mkdir()
    (notes / "manifest.json").write_text(json.dumps({"mine": True}))
    result = _build("fx", "-o", "out", "--no-validate")
    assert result.exit_code == 0, result.output
    assert result.stdout.startswith(
        f"built 2 effect(s), 8 variant(s), {FOLDER * 2 + ENGINE} file(s) (0 written, "
        f"{FOLDER * 2 + ENGINE} unchanged, 0 removed, "
        "2 source(s) unchanged) in "
    )


def test_the_summary_of_a_named_source_that_fails_does_not_claim_success(fx):
    grass = fx / "fx" / "grass.sway"
    grass.write_text(grass.read_text().replace("effect grass", "efect grass"))
    check = _build("fx/grass.sway", "-o", "out", "--check")
    assert check.exit_code == 2
    assert check.stdout.splitlines()[0] == (
        f"out: 1 source(s) failed and were not checked ({ENGINE} files checked)"
    )
    result = _build("fx/grass.sway", "-o", "out", "--no-validate")
    assert result.exit_code == 2
    assert result.stdout.startswith(
        f"1 source(s) failed; built 0 effect(s), 0 variant(s), {ENGINE} file(s) (0 written, "
        f"{ENGINE} unchanged, 0 removed) in "
    )


def test_an_unused_library_is_parsed_again_only_when_it_changed(fx, monkeypatch):
    from swaygen.front import loader
    from swaygen.project.build import build

    calls = []
    real = loader.load_program

    def counted(path, *a, **k):
        if Path(path).name == "lib.sway":
            calls.append(path)
        return real(path, *a, **k)

    monkeypatch.setattr(loader, "load_program", counted)
    lib = fx / "fx" / "lib.sway"
    lib.write_text(LIB)
    warning = (
        "fx/lib.sway defines no effect and no source of this build imports it: "
        "nothing was built from it"
    )
    for edit, parses in ((None, 1), (None, 0), (LIB.replace("k, 0", "k, 1"), 1), (None, 0)):
        if edit is not None:
            lib.write_text(edit)
        calls.clear()
        result = build([Path("fx")], "out")
        assert result.notes == [warning] and not result.failures
        assert len(calls) == parses  # the cache records a library that parsed
    calls.clear()
    assert build([Path("fx")], "out", check=True).notes == [warning]
    assert len(calls) == 1  # --check trusts no cache
    lib.write_text(LIB.replace("{ vec3", "{ vec3("))  # broken now: never taken from the cache
    assert [f.path for f in build([Path("fx")], "out").failures] == ["fx/lib.sway"]
    lib.unlink()
    build([Path("fx")], "out")
    assert json.loads((fx / "out" / ".swaygen-cache.json").read_text()).get("libraries") is None


def test_an_effect_after_another_item_on_its_line_is_still_a_source(fx):
    """The cheap test for `effect` finds the keyword anywhere (comments blanked): an effect
    written after its import on one line is built, not taken for a library and pruned."""
    moss = fx / "fx" / "moss.sway"
    moss.write_text("// one line\nimport std " + moss.read_text())
    result = _build("fx", "-o", "out", "--no-validate")
    assert result.exit_code == 0, result.output
    assert result.stderr == "" and (fx / "out" / "moss" / "manifest.json").is_file()
    assert " 0 removed" in result.stdout


def test_a_file_named_beside_its_folder_is_a_source(fx):
    """Named on the command line, a file is a source even where a named folder holds it too:
    one that defines no effect is an error, as when it is named alone."""
    (fx / "fx" / "lib.sway").write_text(LIB)
    result = _build("fx", "fx/lib.sway", "-o", "out", "--no-validate")
    assert result.exit_code == 2
    assert result.stderr.splitlines()[-1] == "1 source(s) failed: fx/lib.sway"


def test_an_unused_library_does_not_repeat_a_sources_error(fx):
    """A broken file imported by a source and by a library nothing uses: one error."""
    (fx / "fx" / "lib.sway").write_text("term up(k: float) -> vec3 { vec3(0, k, 0 }\n")
    (fx / "fx" / "lib2.sway").write_text('import "lib.sway"\n' + LIB.replace("up(", "up2("))
    grass = fx / "fx" / "grass.sway"
    grass.write_text('import "lib.sway"\n' + grass.read_text())
    result = _build("fx", "-o", "out", "--no-validate")
    assert result.exit_code == 2
    assert len([line for line in result.stderr.splitlines() if ": error:" in line]) == 1
    assert result.stderr.splitlines()[-1] == "1 source(s) failed: fx/grass.sway"
