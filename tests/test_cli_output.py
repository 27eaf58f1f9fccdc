"""What the command line prints when its output is cut short or asked for: a closed stdout
(`swaygen build --list | head -5`) ends a command quietly with status 141, as SIGPIPE would;
every --help is printed as written."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from swaygen.cli import main
from swaygen.exit_codes import EXIT_CLOSED_OUTPUT
from swaygen.targets import REGISTRY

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


# spec/meadow.sway's warnings, one per target without a field pass (and its source excerpt),
# which a build that compiles (--check) prints on stderr whatever happens to stdout
MEADOW_WARNING = re.compile(
    r"^\S*spec/meadow\.sway:\d+:1: warning: target \w+ builds no variant of `meadow`: .*\n"
    r"(?:  .*\n)*",
    re.M,
)


@pytest.mark.parametrize("args", COMMANDS.values(), ids=COMMANDS.keys())
def test_closed_stdout_ends_quietly(tmp_path, args):
    proc = _run_into_closed_pipe(tmp_path, args)
    stderr = proc.stderr
    if "--check" in args:
        no_pass = [t for t in REGISTRY if t.field_pass_outputs is None]
        assert len(MEADOW_WARNING.findall(stderr)) == len(no_pass), stderr
        stderr = MEADOW_WARNING.sub("", stderr)
    assert (proc.returncode, stderr) == (EXIT_CLOSED_OUTPUT, "")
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


ROOT = Path(__file__).resolve().parent.parent


def _swaygen(args: list[str], code: str = "", **kw) -> subprocess.CompletedProcess:
    """swaygen's command line in a fresh interpreter, `code` run first."""
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    prog = f"import sys\n{code}\nfrom swaygen.cli import main\nsys.argv = {['swaygen', *args]!r}\nmain()\n"
    return subprocess.run(
        [sys.executable, "-c", prog], env=env, capture_output=True, text=True, **kw
    )


def test_a_stdout_closed_at_start_is_no_crash(tmp_path):
    """`swaygen ... >&-`: Python's sys.stdout is None then (it was an AttributeError, exit 1)."""
    src = ROOT / "spec/thesis/wind.sway"
    args = ["build", str(src), "-o", str(tmp_path / "out"), "--no-validate", "-t", "hlsl"]
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    proc = subprocess.run(
        f"{sys.executable} -m swaygen {' '.join(args)} >&-",
        shell=True,
        env=env,
        capture_output=False,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr and (tmp_path / "out/wind/manifest.json").is_file()


def test_a_signal_ignored_at_start_stays_ignored():
    """`cmd &` in a script, `trap '' INT`: Python keeps an inherited SIG_IGN, and so does the
    command line (it installed its handler over it)."""
    code = (
        "import signal\nsignal.signal(signal.SIGINT, signal.SIG_IGN)\n"
        "import swaygen.cli as c\nreal = c._Group.invoke\n"
        "def seen(self, ctx):\n    print('during', signal.getsignal(signal.SIGINT) == signal.SIG_IGN)\n"
        "    return real(self, ctx)\nc._Group.invoke = seen"
    )
    proc = _swaygen(["targets"], code)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines()[0] == "during True"


def test_a_caller_of_main_keeps_its_signal_handlers():
    """main(standalone_mode=False) with sys.argv: the caller's handlers are back after it (they
    stayed ignored, for the rest of the caller's life and its children's)."""
    code = (
        "import signal\nbefore = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)"
    )
    prog = (
        f"import sys\n{code}\nfrom swaygen.cli import main\nsys.argv = ['swaygen', 'targets']\n"
        "main(standalone_mode=False)\n"
        "print((signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == before)\n"
    )
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    proc = subprocess.run([sys.executable, "-c", prog], env=env, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines()[-1] == "True"


def test_a_stop_in_the_commands_report_has_the_commands_status():
    """A SIGTERM outside the command's body (here in its report at the end) is status 143
    and one line, not click's `Aborted!` and status 1."""
    code = (
        "import os, signal\nimport swaygen.cli as c\nreal = c.finish_report\n"
        "def late(ctx, status):\n    os.kill(os.getpid(), signal.SIGTERM)\n"
        "    return real(ctx, status)\nc.finish_report = late"
    )
    proc = _swaygen(["targets"], code)
    assert proc.returncode == 143, (proc.returncode, proc.stderr)
    assert proc.stderr.strip().splitlines()[-1] == "terminated"


def test_serve_ends_with_143_on_sigterm(tmp_path):
    """serve's Ctrl-C is "stopped" and status 0; a SIGTERM is the status every command has for
    it (serve printed "stopped" and exited 0)."""
    import signal

    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    args = ["serve", str(ROOT / "spec/thesis/wind.sway"), "--port", "0", "--no-open"]
    proc = subprocess.Popen(
        [sys.executable, "-m", "swaygen", *args],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert "swaygen playground at http://127.0.0.1:" in proc.stdout.readline()
        proc.send_signal(signal.SIGTERM)
        out, errs = proc.communicate(timeout=20)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 143, errs
    assert errs.strip().splitlines()[-1] == "terminated" and "stopped" not in out
