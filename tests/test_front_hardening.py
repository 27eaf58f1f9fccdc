"""The front end against hostile or odd input (issue 8): imports stay in the project, comments
cost bounded memory, line ends and stray characters are reported as they are, and every name
the checker accepts builds and validates on every target.

The exact diagnostics of each case are in tests/bad/ (test_bad_inputs.py); these tests cover
what a single file there cannot: options, symlinks, memory limits, the whole validator set.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from click.testing import CliRunner

from swaygen.cli import main
from swaygen.compiler import check_file
from swaygen.diagnostics import SwayError, source_lines
from swaygen.front.source import describe_unexpected, lexer_text
from swaygen.ir.names import MAX_VARIANT_NAME
from swaygen.targets import REGISTRY

ROOT = Path(__file__).resolve().parent.parent
NO_GODOT = ("--godot-engine", "off")  # glslang checks the .gdshader translation instead


def _diagnostics(exc: pytest.ExceptionInfo[SwayError]) -> list[str]:
    return [d.render(exc.value.sources) for d in exc.value.diagnostics]


# ---- imports stay inside the project ----


def _project(tmp_path: Path) -> tuple[Path, Path]:
    """spec/main.sway importing ../shared/lib.sway, and that library."""
    spec, shared = tmp_path / "spec", tmp_path / "shared"
    spec.mkdir()
    shared.mkdir()
    (shared / "lib.sway").write_text("term up(k: float) -> vec3 { vec3(0, k, 0) }\n")
    (spec / "main.sway").write_text('import "../shared/lib.sway"\neffect e { displace = up(2) }\n')
    return spec, shared


def test_an_import_outside_the_project_is_refused_and_include_allows_it(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    spec, shared = _project(tmp_path)
    with pytest.raises(SwayError) as exc:
        check_file(spec / "main.sway")
    assert _diagnostics(exc) == [
        "spec/main.sway:1:1: error: `../shared/lib.sway` is outside the project (spec)\n"
        '   1 | import "../shared/lib.sway"\n'
        "       ^^^^^^^^^^^^^^^^^^^^^^^^^^^\n"
        "  = hint: imports read only the folders of the sources given; to import from another "
        "folder, name it with `-I DIR` (`--include DIR`)"
    ]
    (effect,) = check_file(spec / "main.sway", include=[shared])
    assert effect.name == "e"


def test_build_takes_include_folders_and_a_folder_source_is_a_root(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    spec, shared = _project(tmp_path)
    (spec / "sub").mkdir()
    (spec / "sub" / "deep.sway").write_text(
        'import "../../shared/lib.sway"\neffect deep { displace = up(1) }\n'
    )
    args = ["build", "-o", "out", "--no-validate", "-t", "wgsl"]
    refused = CliRunner().invoke(main, args)
    assert refused.exit_code == 2
    assert refused.stderr.count("is outside the project (spec)") == 2
    built = CliRunner().invoke(main, [*args, "-I", "shared"])
    assert built.exit_code == 0, built.output
    assert (tmp_path / "out" / "deep" / "deep_discard.wgsl").is_file()
    # the cache remembers what imports could read: without -I the import is refused again
    again = CliRunner().invoke(main, args)
    assert again.exit_code == 2 and "outside the project" in again.stderr
    # a library beside the source, in a folder below it, is inside the project
    (spec / "lib.sway").write_text((shared / "lib.sway").read_text())
    (spec / "sub" / "deep.sway").write_text(
        'import "../lib.sway"\neffect deep { displace = up(1) }\n'
    )
    (spec / "main.sway").write_text('import "lib.sway"\neffect e { displace = up(2) }\n')
    assert CliRunner().invoke(main, args).exit_code == 0


def test_a_symlink_counts_where_it_points(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    spec, shared = _project(tmp_path)
    (spec / "linked").symlink_to(shared, target_is_directory=True)
    (spec / "main.sway").write_text('import "linked/lib.sway"\neffect e { displace = up(2) }\n')
    with pytest.raises(SwayError, match=r"`linked/lib.sway` is outside the project \(spec\)"):
        check_file(spec / "main.sway")
    (effect,) = check_file(spec / "main.sway", include=[shared])
    assert effect.name == "e"
    (spec / "loop.sway").symlink_to(spec / "loop.sway")
    (spec / "main.sway").write_text('import "loop.sway"\neffect e { displace = world }\n')
    with pytest.raises(SwayError) as exc:
        check_file(spec / "main.sway")
    assert _diagnostics(exc)[0].startswith(
        "spec/main.sway:1:1: error: imported file `loop.sway` is a symlink loop"
    )


def test_no_error_shows_a_file_that_is_not_a_sway_source(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "secret.txt").write_text("hunter2\n")
    (tmp_path / "looks.sway").symlink_to(tmp_path / "secret.txt")
    for target in ("secret.txt", "looks.sway", "/etc/passwd", "../" * 12 + "etc/passwd"):
        (tmp_path / "main.sway").write_text(f'import "{target}"\neffect e {{ displace = world }}\n')
        result = CliRunner().invoke(main, ["build", "main.sway", "-o", "out", "--no-validate"])
        assert result.exit_code == 2
        assert "hunter2" not in result.output and "root:" not in result.output, target
        assert result.stderr.startswith("main.sway:1:1: error: "), result.stderr


def test_the_standard_library_needs_no_include(tmp_path):
    (effect,) = check_file(
        tmp_path / "e.sway",
        "import std\neffect e {\n  layout thesis\n  displace = world * loose\n}\n",
    )
    assert [c.name for c in effect.channels][:2] == ["loose", "flutter_mask"]


# ---- comments in bounded memory ----

_MEMORY_PROBE = textwrap.dedent(
    """
    import resource, sys
    limit = int(sys.argv[2]) << 20
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    from swaygen.front.loader import load_program
    program = load_program(sys.argv[1])
    # VmHWM, this process's own peak: ru_maxrss would count the parent's peak too (Linux keeps
    # it across exec, and a spawned child starts on the pytest process's memory)
    status = open("/proc/self/status").read().split("VmHWM:")[1].split()[0]
    print(len(program.root.effects), status)
    """
)


@pytest.mark.parametrize("kind", ["block", "line"])
def test_a_20_mb_comment_parses_under_a_1_gib_address_space_limit(tmp_path, kind):
    """Before: the block comment took 3.0 GB (lark's `(.|\\n)*?` terminal) and raised
    MemoryError here; now ~130 MB peak."""
    body = "x" * 79 + "\n"
    n = 20_000_000 // len(body)
    text = "/*\n" + body * n + "*/\n" if kind == "block" else ("// " + body) * n
    src = tmp_path / "big.sway"
    src.write_text(text + "effect e { displace = world * 0 }\n")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}
    run = subprocess.run(
        [sys.executable, "-c", _MEMORY_PROBE, str(src), "1024"],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert run.returncode == 0, run.stderr[-2000:]
    effects, max_rss_kib = map(int, run.stdout.split())
    assert effects == 1
    assert max_rss_kib < 400_000  # 20 MB of comment: a few copies of the text, not 150 per byte


def test_an_unclosed_comment_followed_by_many_openers_is_linear_and_reported_once(tmp_path):
    text = "effect e { displace = world }\n/* never closed " + "/* " * 500_000
    with pytest.raises(SwayError) as exc:
        check_file(tmp_path / "e.sway", text)
    (d,) = exc.value.diagnostics
    assert (d.message, d.span.line, d.span.column) == ("unterminated block comment", 2, 1)


def test_blanking_keeps_every_offset_and_leaves_strings_alone():
    text = 'import "a//b.sway" // c\r\n/* x\r y */ effect'
    lexed = lexer_text(text)
    assert len(lexed.text) == len(text)
    assert lexed.text == 'import "a//b.sway"      \n    \n      effect'
    assert lexed.unterminated_comment is None


# ---- line ends and characters ----


@pytest.mark.parametrize(
    ("sep", "ends_line"),
    [
        ("\n", True),
        ("\r\n", True),
        ("\r", True),
        ("\u2028", False),
        ("\u2029", False),
        ("\x85", False),
        ("\f", False),
        ("\v", False),
    ],
)
def test_the_shown_line_is_the_line_the_parser_counted(tmp_path, sep, ends_line):
    """Before: U+2028, form feed or a bare CR in a comment shifted the shown line."""
    text = f"// one{sep}// two\n// three{sep}// four\neffect e {{ displace = wrld }}\n"
    with pytest.raises(SwayError) as exc:
        check_file(tmp_path / "e.sway", text)
    (d,) = exc.value.diagnostics
    assert d.span.line == (5 if ends_line else 3)
    assert source_lines(text)[d.span.line - 1] == "effect e { displace = wrld }"
    rendered = d.render(exc.value.sources)
    assert f"{d.span.line:>4} | effect e {{ displace = wrld }}\n" in rendered


def test_a_leading_byte_order_mark_is_accepted_and_columns_are_an_editors(tmp_path):
    src = tmp_path / "e.sway"
    src.write_bytes("\ufeffeffect e { displace = wrld }\n".encode())
    with pytest.raises(SwayError) as exc:
        check_file(src)
    (d,) = exc.value.diagnostics
    assert (d.span.line, d.span.column) == (1, 23)
    assert "   1 | effect e { displace = wrld }\n" in d.render(exc.value.sources)
    src.write_bytes("\ufeffeffect e { displace = world }\n".encode())
    assert [e.name for e in check_file(src)] == ["e"]
    (effect,) = check_file("t.sway", "\ufeffeffect e { displace = world }\n")  # API text too
    assert effect.name == "e"


@pytest.mark.parametrize(
    ("ch", "message", "hint"),
    [
        ("$", "unexpected character '$'", None),
        ("\u0445", "unexpected character `х` (U+0445 CYRILLIC SMALL LETTER HA)", "`x`"),
        ("\u03bf", "unexpected character `ο` (U+03BF GREEK SMALL LETTER OMICRON)", "`o`"),
        ("\uff58", "unexpected character `ｘ` (U+FF58 FULLWIDTH LATIN SMALL LETTER X)", "`x`"),
        ("\u2212", "unexpected character `−` (U+2212 MINUS SIGN)", "`-`"),
        ("\u201c", "unexpected character `“` (U+201C LEFT DOUBLE QUOTATION MARK)", '`"`'),
        ("\ufeff", "unexpected character U+FEFF ZERO WIDTH NO-BREAK SPACE", "byte-order mark"),
        ("\u00a0", "unexpected character U+00A0 NO-BREAK SPACE", "looks like a space"),
        ("\x01", "unexpected character U+0001 a control character", "invisible"),
        ("\u00e9", "unexpected character `é` (U+00E9 LATIN SMALL LETTER E WITH ACUTE)", "ASCII"),
    ],
)
def test_a_stray_character_is_named(ch, message, hint):
    got_message, got_hint = describe_unexpected(ch)
    assert got_message == message
    assert (got_hint is None) if hint is None else (hint in got_hint)


def test_wide_characters_before_the_caret_keep_it_under_the_error(tmp_path):
    text = "effect e { /* 風 */ displace = wrld }\n"
    with pytest.raises(SwayError) as exc:
        check_file(tmp_path / "e.sway", text)
    shown, caret = _diagnostics(exc)[0].split("\n")[1:3]
    assert caret.index("^") == shown.index("wrld") + 1  # 風 takes two terminal cells


# ---- the command line ----


def test_a_bad_variant_filter_is_one_usage_error(tmp_path, monkeypatch):
    monkeypatch.chdir(ROOT)
    result = CliRunner().invoke(main, ["build", "--variant", "=", "-o", str(tmp_path / "o")])
    assert result.exit_code == 2
    assert result.stderr.count("bad variant filter term `=`") == 1, result.stderr
    assert not (tmp_path / "o").exists()
    result = CliRunner().invoke(main, ["explain", "spec/foliage.sway", "--variant", "a=,b"])
    assert result.exit_code == 2 and result.stderr.count("bad variant filter term") == 1


def test_file_names_with_markup_or_emoji_codes_print_as_they_are(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    src = tmp_path / "[bold]x[red]:warning:.sway"
    src.write_text("effect e { displace = wrld }\n")
    result = CliRunner().invoke(main, ["build", src.name, "-o", "out", "--no-validate"])
    assert result.exit_code == 2
    assert result.stderr.startswith("[bold]x[red]:warning:.sway:1:23: error: unknown name")
    assert "1 source(s) failed: [bold]x[red]:warning:.sway" in result.stderr


# ---- names the checker accepts build and validate everywhere ----

TARGET_WORDS = ("atomic_uint", "globallycoherent", "UNITY_MATRIX_VP", "SHADOWS_DEPTH")
LONG = "n" * 255  # the longest name the language takes
LONG_T, LONG_C = "t" * 255, "c" * 255


def test_names_targets_reserve_build_and_validate_on_every_target(tmp_path, monkeypatch):
    """Before: some of these were found only by the validators (exit 1), or crashed glslang."""
    monkeypatch.chdir(tmp_path)
    spec = tmp_path / "spec"
    spec.mkdir()
    params = "\n".join(f"  param {w}: float = 1 in [0.5, 2] @{w}" for w in TARGET_WORDS)
    uses = " * ".join(TARGET_WORDS)
    (spec / "UNITY_MATRIX_VP.sway").write_text(
        "import std\n"
        f"term V2F_SHADOW_CASTER(TRANSFER_SHADOW_CASTER: vec3, {LONG_T}: float) -> vec3 {{\n"
        f"  let SHADOWS_SCREEN = TRANSFER_SHADOW_CASTER * {LONG_T};\n  SHADOWS_SCREEN\n}}\n"
        f"layout UNITY_PASS_SHADOWCASTER {{ {LONG_C} = color.b }}\n"
        "effect UNITY_MATRIX_VP {\n  layout thesis\n  layout UNITY_PASS_SHADOWCASTER\n"
        f"{params}\n  param {LONG}: float = 1\n"
        f"  input V2F_SHADOW_CASTER: vec4[{'a' * 100}] @{LONG}\n"
        f"  variants {{ alpha: discard  {'a' * 100}: 1, 2 }}\n"
        f"  let atomic_uint_x = sum i in {'a' * 100} {{ V2F_SHADOW_CASTER[i].xyz }};\n"
        f"  displace = V2F_SHADOW_CASTER(world, {uses} * {LONG}) * loose * {LONG_C}"
        " + atomic_uint_x * 0.001\n}\n"
    )
    e = "e" * (MAX_VARIANT_NAME - len("_discard_") - 100 - 1)  # the longest variant name
    (spec / "long.sway").write_text(
        f"effect {e} {{\n  variants {{ alpha: discard  {'a' * 100}: 1 }}\n"
        "  displace = world * 0\n}\n"
    )
    result = CliRunner().invoke(main, ["build", *NO_GODOT])
    assert result.exit_code == 0, result.output
    assert "0 failed" in result.output and "warning" not in result.stderr
    assert len(f"{e}_discard_{'a' * 100}1") == MAX_VARIANT_NAME
    assert (tmp_path / "out" / e / f"{e}_discard_{'a' * 100}1.gles300.vert").is_file()


def test_every_targets_file_names_fit_with_the_longest_variant_name():
    """The variant-name limit leaves room for every registered target's suffix and for the
    temporary file written next to it (`.<name>.<random>.tmp`), within 255 bytes."""
    decoration = 40
    for t in REGISTRY:
        for suffix in t.suffixes:
            assert MAX_VARIANT_NAME + len(suffix.encode()) + decoration <= 255, (t.name, suffix)


def test_a_one_variant_effect_validates_alone_on_the_godot_fallback(tmp_path, monkeypatch):
    """glslang prints a lone file's name only when it has messages: a batch of one passing
    .gdshader translation was reported as "batch failed (exit 0)"."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "e.sway").write_text(
        "effect e {\n  variants { alpha: discard }\n  displace = world * 0\n}\n"
    )
    result = CliRunner().invoke(main, ["build", "e.sway", "-t", "godot", *NO_GODOT])
    assert result.exit_code == 0, result.output
    assert "validation: 1 files, 0 failed" in result.output
