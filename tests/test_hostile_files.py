"""Odd files, paths and limits (issue 28, "hangs and tracebacks"): every read is bounded
(regular files only, of a bounded size), every recursion too, and the operating system's
limits are one line each, never a hang or a trace.

The cases that hung or ran out of memory before run the command as a process with a timeout
or an address-space limit, so that a regression fails here instead of hanging the suite."""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from swaygen.cli import main

ROOT = Path(__file__).resolve().parent.parent
SOURCE = "effect a {\n  param k: float = 0.5 in [0, 1]\n  displace = vec3(0, k, 0)\n}\n"


@pytest.fixture
def proj(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "spec").mkdir()
    (tmp_path / "spec" / "a.sway").write_text(SOURCE)
    return tmp_path


def _swaygen(*args: str, cwd: Path, timeout: float = 120, **limits: tuple[int, int]):
    """`python -m swaygen ARGS` as a process (with these resource limits: RLIMIT_AS=...)."""

    def limit() -> None:
        for name, value in limits.items():
            resource.setrlimit(getattr(resource, name), value)

    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    return subprocess.run(
        [sys.executable, "-m", "swaygen", *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
        preexec_fn=limit if limits else None,
    )


def _build(*args: str):
    return CliRunner().invoke(main, ["build", "--no-validate", *args])


# ---- bounded reads: regular files only ----


def test_a_fifo_in_the_spec_folder_is_refused_at_once_not_waited_on(proj):
    os.mkfifo(proj / "spec" / "pipe.sway")
    proc = _swaygen("build", "--no-validate", cwd=proj, timeout=60)  # hung forever before
    assert proc.returncode == 2, proc.stderr
    assert (
        "error: cannot read spec/pipe.sway: not a regular file: it is a FIFO (named pipe)\n"
        in proc.stderr
    )
    assert (proj / "out" / "a" / "manifest.json").is_file()  # the other source built


def test_a_source_linked_to_dev_zero_is_refused_without_reading_it(proj):
    (proj / "spec" / "zero.sway").symlink_to("/dev/zero")
    # 1 GiB of address space: before, reading /dev/zero ran out of it (MemoryError, a trace).
    # Named on the command line: found by scanning `spec/`, a link out of the folder is refused
    # before any read (test_leaks.py), so only a named one reaches the bounded read.
    limit = {"RLIMIT_AS": (1 << 30, 1 << 30)}
    proc = _swaygen("build", "--no-validate", "spec/zero.sway", cwd=proj, **limit)
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    assert (
        "error: cannot read /dev/zero: not a regular file: it is a character device\n"
        "1 source(s) failed: spec/zero.sway\n" in proc.stderr
    )
    scanned = _swaygen("build", "--no-validate", cwd=proj, **limit)
    assert scanned.returncode == 2, scanned.stderr
    assert "spec/zero.sway links to a file outside spec: not read" in scanned.stderr


def test_validate_refuses_a_file_of_a_manifest_that_is_a_fifo(proj):
    assert _build().exit_code == 0
    shader = proj / "out" / "a" / "a_discard.wgsl"
    shader.unlink()
    os.mkfifo(shader)
    proc = _swaygen("validate", "out", "-q", "--godot-engine", "off", cwd=proj, timeout=300)
    assert proc.returncode == 1, proc.stderr
    assert (
        "out/a/a_discard.wgsl: error: [input] cannot read source: not a regular file: it is a "
        "FIFO (named pipe)" in proc.stdout + proc.stderr
    )


def test_a_source_over_the_size_bound_is_refused_from_its_size(proj):
    from swaygen.bounded import MAX_SOURCE_BYTES

    with open(proj / "spec" / "big.sway", "wb") as f:
        f.truncate(MAX_SOURCE_BYTES + 1)  # sparse: no disk used
    result = _build()
    assert result.exit_code == 2
    assert (
        f"error: cannot read spec/big.sway: larger than 64 MiB ({MAX_SOURCE_BYTES + 1} bytes)\n"
        in result.output
    )


# ---- JSON nested 100,000 deep: malformed, not a RecursionError ----

DEEP = "[" * 100_000 + "]" * 100_000


def test_a_cache_nested_100000_deep_is_ignored_with_one_warning(proj):
    assert _build().exit_code == 0
    (proj / "out" / ".swaygen-cache.json").write_text(DEEP)
    result = _build()
    assert result.exit_code == 0, result.output
    assert (
        "warning: ignoring out/.swaygen-cache.json (it is nested too deeply): rebuilding every "
        "source\n" in result.output
    )


def test_a_manifest_nested_100000_deep_is_one_error_for_validate(proj):
    assert _build().exit_code == 0
    (proj / "out" / "a" / "manifest.json").write_text(DEEP)
    result = CliRunner().invoke(main, ["validate", "out"])
    assert result.exit_code == 2
    assert result.output == "error: cannot read out/a/manifest.json: JSON nested too deeply\n"


def test_a_shard_record_nested_100000_deep_is_one_error_for_merge(proj):
    for k in (1, 2):
        assert _build("--shard", f"{k}/2", "-o", f"s{k}").exit_code == 0
    (proj / "s1" / ".swaygen-shard.json").write_text('{"a":' * 100_000 + "1" + "}" * 100_000)
    result = CliRunner().invoke(main, ["merge", "s1", "s2", "-o", "m"])
    assert result.exit_code == 2
    assert result.output == "error: cannot read s1/.swaygen-shard.json: JSON nested too deeply\n"
    assert not (proj / "m").exists()


# ---- names and paths ----


def test_a_source_whose_file_name_is_not_utf8_fails_alone(proj):
    (proj / "spec" / os.fsdecode(b"caf\xe9.sway")).write_text(
        SOURCE.replace("effect a", "effect b")
    )
    result = _build()
    assert result.exit_code == 2, result.output
    assert (
        "error: cannot build spec/caf\\xe9.sway: its file name is not UTF-8 (byte 0xe9)\n"
        "  = hint: rename it: file names are written into the output, which is UTF-8\n"
    ) in result.output
    assert (proj / "out" / "a" / "manifest.json").is_file()  # the build is not lost


def _long(base: Path) -> Path:
    """A folder 21 x 200 characters below `base` (4,221 bytes: past Linux's PATH_MAX)."""
    return base.joinpath(*["d" * 200] * 21)


def test_an_output_path_past_the_os_limit_is_one_line(proj):
    result = _build("-o", str(_long(Path("x"))))
    assert result.exit_code == 2
    assert result.output == (
        "error: a path is longer than this system allows (4222 bytes): "
        f"x/{'d' * 58}...{'d' * 60}: use a shorter one\n"
    )


def test_a_source_path_past_the_os_limit_is_one_line(proj):
    folder = proj / "deep"
    os.mkdir(folder)
    fd = os.open(folder, os.O_RDONLY)
    for _ in range(21):  # made one step at a time: the whole path is too long for mkdir
        os.mkdir("d" * 200, dir_fd=fd)
        fd, old = os.open("d" * 200, os.O_RDONLY, dir_fd=fd), fd
        os.close(old)
    os.close(fd)
    result = _build("deep")
    assert result.exit_code == 2
    assert result.output == (
        "error: a path is longer than this system allows (4225 bytes): "
        f"deep/{'d' * 55}...{'d' * 60}: use a shorter one\n"
    )


# ---- bounded recursion and work ----


def _chain(spec: Path, n: int) -> None:
    for i in range(n):
        imp = f'import "m{i + 1}.sway"\n' if i + 1 < n else ""
        (spec / f"m{i}.sway").write_text(f"{imp}term t{i}(x: float) -> float {{ x }}\n")
    (spec / "main.sway").write_text(
        'import "m0.sway"\neffect e { param k: float = 0.5 in [0, 1]\n'
        "displace = vec3(0, t0(k), 0) }\n"
    )


def test_a_10000_file_import_chain_is_one_error_not_a_recursion_error(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "spec").mkdir()
    _chain(tmp_path / "spec", 10_000)
    result = _build("spec/main.sway")
    assert result.exit_code == 2, result.output
    # stderr alone: where the summary on stdout falls among its lines depends on whether an
    # earlier test in the process made the rich consoles (a test-order dependence)
    assert result.stderr == (
        "spec/m198.sway:1:1: error: imports nest more than 200 files deep (`spec/main.sway` "
        "-> `spec/m0.sway` -> `spec/m1.sway` -> ... -> `spec/m198.sway` -> `spec/m199.sway`)\n"
        '   1 | import "m199.sway"\n'
        "       ^^^^^^^^^^^^^^^^^^\n"
        "  = hint: import the libraries side by side from one file, not each through the one "
        "before\n"
        "1 source(s) failed: spec/main.sway\n"
    ), result.output


def test_a_folder_of_chained_libraries_parses_each_file_once(tmp_path, monkeypatch):
    """Each of 400 libraries importing the next: each library was loaded with its whole chain
    (40,000 parses, 20 s; a 1,000-file folder took 232 s); now each file is parsed once."""
    import swaygen.front.loader as loader

    monkeypatch.chdir(tmp_path)
    (tmp_path / "spec").mkdir()
    _chain(tmp_path / "spec", 400)
    parses = []
    real = loader.parse
    monkeypatch.setattr(loader, "parse", lambda text, path: parses.append(path) or real(text, path))
    result = _build()
    assert result.exit_code == 2, result.output
    assert len(parses) <= 2 * 401, len(parses)  # main's chain, then the rest once more at most
    # one error per 200-deep stretch of the chain, not one per library
    assert result.output.count("error: imports nest more than 200 files deep") == 2


def test_a_validating_build_under_ulimit_n_9_says_so_in_one_line(proj):
    proc = _swaygen("build", "--godot-engine", "off", cwd=proj, RLIMIT_NOFILE=(9, 9))
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr == (
        "error: too few open files allowed: the limit is 9 (`ulimit -n`) and swaygen needs "
        "64; raise it (`ulimit -n 64`)\n"
    )


def test_a_low_soft_limit_on_open_files_is_raised_to_what_a_build_needs(proj):
    proc = _swaygen("build", "--no-validate", cwd=proj, RLIMIT_NOFILE=(9, resource.getrlimit(7)[1]))
    assert proc.returncode == 0, proc.stderr


# ---- option values ----


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ["verify", "--seed", "-1", "spec/a.sway"],
            "Invalid value for '--seed': -1 is not in the range 0<=x<=4294967295.",
        ),
        (
            ["preview", "--camera", "az=inf", "spec/a.sway"],
            "Invalid value for '--camera': az='inf' is not a finite number",
        ),
        (
            ["preview", "--start", "nan", "spec/a.sway"],
            "Invalid value for '--start': 'nan' is not a finite number",
        ),
        (
            ["preview", "--wind", "nan", "spec/a.sway"],
            "Invalid value for '--wind': 'nan' is not a finite number",
        ),
        (
            ["preview", "--shots", "0.5,inf", "spec/a.sway"],
            "Invalid value for '--shots': '0.5,inf': give hit times in seconds, e.g. 0.5,1.8",
        ),
    ],
)
def test_option_values_that_are_no_number_are_usage_errors(proj, args, message):
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 2, result.output
    assert result.output.endswith(f"Error: {message}\n"), result.output


def test_json_nested_too_deeply_is_a_value_error():
    from swaygen.bounded import loads_json

    with pytest.raises(ValueError, match="^JSON nested too deeply$"):
        loads_json(DEEP)
    assert loads_json(json.dumps([[[1]]])) == [[[1]]]


def test_term_calls_that_copy_too_much_are_one_error_not_a_long_stall(tmp_path, monkeypatch):
    """400 lets each calling a 400-deep chain of terms that add 1 (each call copies the
    chain's 400 operations): 240,000 operations, 55 s and a shader of that size before
    (2,000 lets over a 1,000-deep chain: over 300 s and 3.8 GB); now an error at once."""
    monkeypatch.chdir(tmp_path)
    lines = ["term t0(x: float) -> float { x }"]
    lines += [f"term t{i}(x: float) -> float {{ t{i - 1}(x) + 1 }}" for i in range(1, 400)]
    lines += ["effect s {", "  param k: float = 0.5 in [0, 1]", "  let a0 = t1(k);"]
    lines += [f"  let a{i} = t399(a{i - 1});" for i in range(1, 400)]
    lines += ["  displace = vec3(0, a399, 0)", "}"]
    Path("s.sway").write_text("\n".join(lines) + "\n")
    result = _build("s.sway")
    assert result.exit_code == 2, result.output
    assert result.output.startswith(
        "s.sway:653:14: error: term calls add up to over 100000 operations once inlined "
        "(`t399` adds 401 here): too large to emit\n"
    ), result.output
    assert (
        "  = hint: each call of a term is a copy of its body in the shader: compute a value "
        "once with `let` and reuse it, or make the terms smaller\n"
    ) in result.output
    assert result.output.count("error:") == 1


def test_a_long_chain_of_terms_each_calling_the_one_before_is_an_error_not_minutes(
    tmp_path, monkeypatch
):
    """Each term's checked body holds a copy of every body below it, so checking 10,000 such
    terms copied about 150 million operations (minutes; the issue's case ran over 300 s) with no
    effect over its own budget; now the copies of all term bodies are bounded (MAX_CHECKED)
    and the chain stops where they pass it, at the 632nd term (2,000 here: the effect's own call
    checks the last ~720 first, as far as the stack goes; 10,000 terms take about 8 s, most of
    it parsing)."""
    from swaygen.ir.terms import MAX_CHECKED

    monkeypatch.chdir(tmp_path)
    lines = ["term t0(x: float) -> float { x }"]
    lines += [f"term t{i}(x: float) -> float {{ t{i - 1}(x) * 1.0001 }}" for i in range(1, 2000)]
    lines += [
        "effect chain {",
        "  param k: float = 1 in [0, 2]",
        "  displace = vec3(0, t1999(k), 0)",
    ]
    Path("chain.sway").write_text("\n".join([*lines, "}"]) + "\n")
    result = _build("chain.sway")
    assert result.exit_code == 2, result.output
    # t_i's body is i + 2 operations: the copies of t0..t629's bodies add up to 199,395, and
    # t630's (632) takes them past 200,000
    assert sum(i + 2 for i in range(630)) <= MAX_CHECKED < sum(i + 2 for i in range(631))
    assert (
        f"chain.sway:632:32: error: term calls copy over {MAX_CHECKED} operations into the "
        "program's terms (`t630`'s body of 632, copied here): too large to check\n"
    ) in result.stderr
    assert result.stderr.count("error:") == 2  # and the effect's call, about 720 terms deep
    assert "terms call each other" in result.stderr
