"""The godot target end to end: build, the real Godot 4.6 check (or the fallback), messages
mapped back to the .sway line, the --godot-engine switch and the validation cache."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner
from needs import unavailable

from swaygen.cli import main
from swaygen.targets.godot import engine
from swaygen.targets.godot.validators import translate
from swaygen.validate.model import ValidatorUnavailable

ROOT = Path(__file__).resolve().parent.parent
SPEC = "spec/thesis/wind.sway"
SWAY_NOTE = "spec/thesis/wind.sway:15:14: note: emitted from here"


def _require_engine() -> None:
    try:
        engine.locate()
    except ValidatorUnavailable as exc:
        unavailable("the real Godot check", str(exc))


@pytest.fixture
def broken(tmp_path, monkeypatch):
    """wind.sway built for godot, with one builtin misspelt in the emitted displacement."""
    monkeypatch.chdir(ROOT)
    out = tmp_path / "out"
    result = CliRunner().invoke(
        main, ["build", SPEC, "-o", str(out), "--target", "godot", "--no-validate"]
    )
    assert result.exit_code == 0, result.output
    shader = out / "wind" / "wind_discard.gdshader"
    text = shader.read_text()
    assert text.count("0.5 * sin(") == 1
    shader.write_text(text.replace("0.5 * sin(", "0.5 * sinn("))
    return out


def _broken_line(out) -> int:
    """The line of the misspelt builtin in the broken file (found, not written down)."""
    lines = (out / "wind" / "wind_discard.gdshader").read_text().split("\n")
    return next(i for i, line in enumerate(lines, 1) if "sinn(" in line)


def test_a_broken_godot_file_gets_godots_message_at_the_sway_line(broken):
    _require_engine()
    result = CliRunner().invoke(main, ["validate", str(broken), "--godot-engine", "on", "-q"])
    assert result.exit_code == 1, result.output
    assert "validation: 2 files, 1 failed" in result.output
    assert (
        f"{broken}/wind/wind_discard.gdshader:{_broken_line(broken)}: error: [godot] "
        "No matching function found for: 'sinn'." in result.stderr
    )
    assert SWAY_NOTE in result.stderr
    assert "did not run" not in result.stderr


def test_without_the_engine_the_fallback_checks_and_says_so(broken, monkeypatch):
    monkeypatch.setenv("SWAYGEN_CHROMIUM", str(broken / "no-such-chromium"))
    result = CliRunner().invoke(main, ["validate", str(broken), "-q"])  # auto
    assert result.exit_code == 1, result.output
    notes = [line for line in result.stderr.splitlines() if line.startswith("note: godot:")]
    assert len(notes) == 1 and "the real Godot 4.6 check did not run" in notes[0]
    assert (
        f"{broken}/wind/wind_discard.gdshader:{_broken_line(broken)}: error: [glslang] "
        "'sinn' : no matching overloaded function found" in result.stderr
    )
    assert SWAY_NOTE in result.stderr


def test_on_without_the_engine_is_an_error_not_a_pass(broken, monkeypatch):
    monkeypatch.setenv("SWAYGEN_CHROMIUM", str(broken / "no-such-chromium"))
    result = CliRunner().invoke(main, ["validate", str(broken), "--godot-engine", "on"])
    assert result.exit_code == 1
    assert "validator unavailable" in result.stderr


def test_off_says_the_real_check_is_off(broken):
    result = CliRunner().invoke(main, ["validate", str(broken), "--godot-engine", "off", "-q"])
    assert result.exit_code == 1
    assert "note: godot: the real Godot check is off" in result.stderr


def test_the_real_check_is_cached_by_content(tmp_path, monkeypatch):
    _require_engine()
    monkeypatch.chdir(ROOT)
    out = tmp_path / "out"
    args = ["build", SPEC, "-o", str(out), "--target", "godot", "--godot-engine"]
    first = CliRunner().invoke(main, [*args, "on"])
    assert first.exit_code == 0, first.output
    assert "validation: 2 files, 0 failed" in first.output and "unchanged since" not in first.output
    again = CliRunner().invoke(main, [*args, "on"])
    assert "validation: 2 files, 0 failed, 2 unchanged since they passed" in again.output
    # A pass by the real check is not a pass by the fallback, nor the other way round.
    off = CliRunner().invoke(main, [*args, "off"])
    assert off.exit_code == 0, off.output
    assert "unchanged since" not in off.output
    on = CliRunner().invoke(main, [*args, "on"])
    assert "2 unchanged since they passed" in on.output


def test_translation_keeps_every_line_in_place():
    shader = "shader_type spatial;\nrender_mode cull_disabled;\nuniform float k : hint_range(0, 1) = 0.5;\nuniform vec4 p[4];\n"
    body = translate(shader).split("#line 1\n", 1)[1].split("\n")
    assert body[:4] == ["", "", "uniform float k = 0.5;", "uniform vec4 p[4];"]


def test_the_fallback_passes_every_shipped_spec(tmp_path):
    """The quick start without Chromium validates Godot files on the glslang translation:
    every shipped spec must pass it (it once lacked TANGENT, which `normals finite_difference`
    writes, and the quick start failed where the real check passed)."""
    out = tmp_path / "out"
    args = ["build", "spec", "-o", str(out), "--target", "godot", "--godot-engine", "off"]
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 0, result.output
    assert "0 failed" in result.output


def test_the_real_checks_results_are_kept_across_builds(broken, tmp_path, monkeypatch):
    """By content hash (validators.ResultCache), failures too: another output folder with the
    same files is not checked by the engine again, and gets the same messages."""
    import shutil

    from swaygen.targets.godot import validators

    _require_engine()
    cache = tmp_path / "godot-checks"
    monkeypatch.setenv("SWAYGEN_GODOT_CACHE", str(cache))
    message = (
        f"wind/wind_discard.gdshader:{_broken_line(broken)}: error: [godot] No matching "
        "function found for: 'sinn'."
    )
    args = ["--godot-engine", "on", "-q"]
    checked = validators.ENGINE.checked
    first = CliRunner().invoke(main, ["validate", str(broken), *args])
    assert first.exit_code == 1 and f"{broken}/{message}" in first.stderr
    assert validators.ENGINE.checked == checked + 2
    assert len(list(cache.glob("*/*.json"))) == 2

    other = tmp_path / "other"
    shutil.copytree(broken, other)
    again = CliRunner().invoke(main, ["validate", str(other), *args])
    assert again.exit_code == 1, again.output
    assert f"{other}/{message}" in again.stderr and SWAY_NOTE in again.stderr
    assert "validation: 2 files, 1 failed" in again.output
    assert validators.ENGINE.checked == checked + 2 and validators.ENGINE.cache.hits == 2

    # A damaged entry is a miss: that shader is checked again, and its entry written anew.
    entry = sorted(cache.glob("*/*.json"))[0]
    entry.write_text("{not json")
    third = CliRunner().invoke(main, ["validate", str(other), *args])
    assert third.exit_code == 1 and validators.ENGINE.checked == checked + 3
    assert json.loads(entry.read_text())["lines"] is not None

    monkeypatch.setenv("SWAYGEN_GODOT_CACHE", "off")
    CliRunner().invoke(main, ["validate", str(other), *args])
    assert validators.ENGINE.checked == checked + 5 and validators.ENGINE.cache is None


def test_translation_reads_godots_uniform_scopes_and_built_ins():
    """validators.translate itself (the fallback and `swaygen verify` share it) drops the
    `global` and `instance` scope words, hints and all, and declares NODE_POSITION_WORLD."""
    shader = (
        "shader_type spatial;\n"
        "global uniform vec4 sway_wind;\n"
        "instance uniform float stiffness : hint_range(0.05, 20) = 1.0;\n"
        "  instance uniform vec4 tint : source_color = vec4(1.0);\n"
        "void vertex() { VERTEX += sway_wind.xyz * NODE_POSITION_WORLD / stiffness; }\n"
        "void fragment() { ALBEDO = tint.rgb; }\n"
    )
    head, body = translate(shader).split("#line 1\n", 1)
    assert body.split("\n")[1:4] == [
        "uniform vec4 sway_wind;",
        "uniform float stiffness = 1.0;",
        "  uniform vec4 tint = vec4(1.0);",
    ]
    assert "vec3 NODE_POSITION_WORLD;" in head


def test_the_fallback_is_the_one_validator_with_no_wrapper():
    from swaygen.targets import REGISTRY
    from swaygen.targets.godot import validators

    godot = REGISTRY["godot"]
    assert godot.validators({"godot_engine": "off"}) == [validators.FALLBACK]
    assert godot.all_validators() == [validators.ENGINE, validators.FALLBACK]


def _script(path: Path, text: str) -> Path:
    path.write_text(text)
    path.chmod(0o755)
    return path


def test_the_cache_key_follows_the_browser_behind_a_launcher_script(tmp_path):
    """Debian's /usr/bin/chromium and a snap's are launcher scripts that an update of the
    browser leaves as they were: the key must change with the browser (its --version), not
    with the launcher's size and time."""
    import os

    from swaygen.targets.godot import validators

    web = tmp_path / "web"
    web.mkdir()
    for name in engine.WEB_FILES:
        (web / name).write_bytes(b"x")
    real = tmp_path / "lib" / "chromium"
    real.parent.mkdir()
    launcher = _script(tmp_path / "chromium", f'#!/bin/sh\nexec "{real}" "$@"\n')
    stamp = launcher.stat().st_mtime_ns

    def key(version: str) -> Path:
        _script(real, f"#!/bin/sh\necho 'Chromium {version} built on Debian'\n")
        os.utime(launcher, ns=(stamp, stamp))
        validators._BROWSERS.clear()  # a new process
        return validators.ResultCache(tmp_path / "cache", launcher, web)._path("shader")

    old = key("156.0.8078.159")
    assert validators.browser_identity(launcher)[1] == "Chromium 156.0.8078.159 built on Debian"
    assert key("157.0.1000.1") != old
    assert key("156.0.8078.159") == old


def test_two_engines_share_a_checks_shaders_and_give_the_same_verdicts(tmp_path, monkeypatch):
    """SWAYGEN_GODOT_ENGINES=2 (the default where there are 4 CPUs or more): the second engine
    starts while the first checks, and takes chunks from the same queue; every shader is
    checked once, by one of them, and a broken one is reported at its line as with one."""
    from swaygen.targets.godot import validators
    from swaygen.validate import texts

    _require_engine()
    monkeypatch.chdir(ROOT)
    monkeypatch.setenv("SWAYGEN_GODOT_CACHE", "off")
    monkeypatch.setenv(validators.ENGINES_ENV, "2")
    out = tmp_path / "out"
    built = CliRunner().invoke(
        main, ["build", "spec", "-o", str(out), "-t", "godot", "--no-validate"]
    )
    assert built.exit_code == 0, built.output
    shaders = sorted(out.glob("*/*.gdshader"))
    assert len(shaders) > 4 * validators.CHUNK  # enough chunks for the second engine's start
    broken = out / "wind" / "wind_discard.gdshader"
    text = broken.read_text()
    assert text.count("0.5 * sin(") == 1
    broken.write_text(text.replace("0.5 * sin(", "0.5 * sinn("))
    line = next(i for i, s in enumerate(broken.read_text().split("\n"), 1) if "sinn(" in s)
    before = [g._checks for g in validators.ENGINE._engines]
    checked = validators.ENGINE.checked
    try:
        result = CliRunner().invoke(main, ["validate", str(out), "--godot-engine", "on", "-q"])
        assert result.exit_code == 1, result.output
        assert f"validation: {len(shaders)} files, 1 failed" in result.output
        assert (
            f"{broken}:{line}: error: [godot] No matching function found for: 'sinn'."
            in result.stderr
        )
        # each distinct text once (validate.texts: the meadow's 3 vertex shaders differ only
        # in their header comment)
        distinct = len({texts.blind(p.read_text(), "godot") for p in shaders})
        assert distinct < len(shaders)
        assert validators.ENGINE.checked == checked + distinct
        engines = validators.ENGINE._engines
        assert len(engines) == 2
        done = [g._checks - (before[k] if k < len(before) else 0) for k, g in enumerate(engines)]
        assert sum(done) == distinct and min(done) > 0, done  # both took a share
    finally:
        for godot in validators.ENGINE._engines[1:]:  # the rest of the session runs one
            godot.close()
        del validators.ENGINE._engines[1:]


def test_a_chromium_that_crashes_while_godot_starts_is_started_once_more(tmp_path):
    """Headless Chromium can die by a signal as it starts (a SIGSEGV was seen once in a few CI
    runs, which failed a build with --godot-engine on): the engine starts one fresh browser
    and gives its verdict. A Chromium that segfaults on its first launch only is checked as
    the real one; one that segfaults every time is still unavailable, with why."""
    import stat

    from swaygen.browser import find_chromium
    from swaygen.targets.godot.engine import GodotEngine

    _require_engine()
    real = find_chromium()
    once = tmp_path / "crashed-once"
    for name, first_only in (("flaky", True), ("broken", False)):
        wrapper = tmp_path / name
        guard = (
            f'if [ ! -e "{once}" ]; then : > "{once}"; kill -SEGV $$; fi\n'
            if first_only
            else "kill -SEGV $$\n"
        )
        wrapper.write_text(f'#!/bin/sh\n{guard}exec {real} "$@"\n')
        wrapper.chmod(wrapper.stat().st_mode | stat.S_IXUSR)
    web = engine.locate()[1]
    with GodotEngine(tmp_path / "flaky", web) as godot:
        assert once.exists() and godot.version.startswith("Godot 4.6")
        assert godot.check("shader_type spatial;\nvoid vertex() { VERTEX.y += 1.0; }\n") == []
    with pytest.raises(ValidatorUnavailable, match="exited with status -11"):
        GodotEngine(tmp_path / "broken", web).start()
