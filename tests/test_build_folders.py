"""Building named folders (issue: a new user's build-step bugs): every .sway file in a folder is
at least parsed, a named folder is the complete set of effect sources under it (as the default
`spec/` is), and the summary lines say what happened."""

from __future__ import annotations

import fcntl
import os
import threading
from pathlib import Path

import pytest
from click.testing import CliRunner
from test_build_step import SOURCE  # the small two-variant effect `grass`

from swaygen.cli import main

FILES = 35  # what one SOURCE-like effect writes (33 in its folder, 2 in swaygen-unity/)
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


def test_the_summary_of_a_named_source_that_fails_does_not_claim_success(fx):
    grass = fx / "fx" / "grass.sway"
    grass.write_text(grass.read_text().replace("effect grass", "efect grass"))
    check = _build("fx/grass.sway", "-o", "out", "--check")
    assert check.exit_code == 2
    assert check.stdout.splitlines()[0] == (
        "out: 1 source(s) failed and were not checked (2 files checked)"
    )
    result = _build("fx/grass.sway", "-o", "out", "--no-validate")
    assert result.exit_code == 2
    assert result.stdout.startswith(
        "1 source(s) failed; built 0 effect(s), 0 variant(s), 2 file(s) (0 written, "
        "2 unchanged, 0 removed) in "
    )
