"""What the command line prints when its output is cut short or asked for: a closed stdout
(`swaygen build --list | head -5`) ends a command quietly with status 141, as SIGPIPE would;
every --help is printed as written."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from swaygen.cli import main
from swaygen.exit_codes import EXIT_CLOSED_OUTPUT

ROOT = Path(__file__).resolve().parent.parent
SPEC = str(ROOT / "spec")


def _run_into_closed_pipe(cwd: Path, args: list[str], stderr_too: bool = False):
    """Run swaygen with stdout (and stderr, if asked) a pipe whose reader has gone."""
    read, write = os.pipe()
    os.close(read)  # the reader (`head`) is gone before the first line: every write fails
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    try:
        return subprocess.run(
            [sys.executable, "-m", "swaygen", *args],
            cwd=cwd,
            env=env,
            stdout=write,
            stderr=write if stderr_too else subprocess.PIPE,
            text=True,
            timeout=120,
        )
    finally:
        os.close(write)


COMMANDS = {
    "help": ["--help"],
    "version": ["--version"],
    "build-help": ["build", "--help"],
    "targets": ["targets"],  # a rich table
    "list": ["build", SPEC, "-o", "out", "--list"],  # plain lines
    "check": ["build", SPEC, "-o", "out", "--check"],
    "cmake-dir": ["cmake-dir"],
    "list-sarif": ["build", SPEC, "-o", "out", "--list", "--format", "sarif"]
    + ["--format-output", "report.sarif"],
}


@pytest.mark.parametrize("args", COMMANDS.values(), ids=COMMANDS.keys())
def test_closed_stdout_ends_quietly(tmp_path, args):
    proc = _run_into_closed_pipe(tmp_path, args)
    assert (proc.returncode, proc.stderr) == (EXIT_CLOSED_OUTPUT, "")
    assert sorted(p.name for p in tmp_path.iterdir()) == (
        ["report.sarif"] if "report.sarif" in args else []
    )


def test_closed_stdout_and_stderr_end_quietly(tmp_path):
    """`2>&1 | head`: the error stream is gone as well; nothing is printed anywhere."""
    proc = _run_into_closed_pipe(tmp_path, COMMANDS["check"], stderr_too=True)
    assert proc.returncode == EXIT_CLOSED_OUTPUT


def test_every_help_prints_percent_signs_once():
    runner = CliRunner()
    texts = {"": runner.invoke(main, ["--help"])}
    texts.update({name: runner.invoke(main, [name, "--help"]) for name in main.commands})
    for name, result in texts.items():
        assert result.exit_code == 0, (name, result.output)
        assert "%%" not in result.output, name
    preview = " ".join(texts["preview"].output.split())
    assert "(default: at 20 % and 55 % of the clip; '' for none)" in preview
