"""Temporary folders a SIGKILLed swaygen leaves are removed by the next swaygen (issue 28:
100 killed validating builds left about 140 folders, about 2 GB, in $TMPDIR)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import swaygen

SRC = str(Path(swaygen.__file__).resolve().parents[1])
# a process that makes a Chromium-profile-like scratch folder the way swaygen does, says where,
# and waits to be killed
MAKE_AND_WAIT = (
    "import sys, time; from swaygen import scratch; "
    "d = scratch.mkdtemp('swaygen-chromium-'); open(d + '/big', 'wb').write(b'x' * 1000); "
    "print(d, flush=True); time.sleep(600)"
)


def _start(tmp: Path) -> tuple[subprocess.Popen, Path]:
    env = {**os.environ, "PYTHONPATH": SRC, "TMPDIR": str(tmp)}
    proc = subprocess.Popen(
        [sys.executable, "-c", MAKE_AND_WAIT], env=env, stdout=subprocess.PIPE, text=True
    )
    return proc, Path(proc.stdout.readline().strip())


def test_the_next_swaygen_removes_what_a_killed_one_left_and_keeps_a_live_ones(tmp_path):
    killed, left = _start(tmp_path)
    live, kept = _start(tmp_path)
    try:
        assert left.parent == kept.parent == tmp_path / f"swaygen-{os.getuid()}"
        assert left.name.startswith(f"swaygen-chromium-{killed.pid}-")
        killed.send_signal(signal.SIGKILL)  # no clean-up runs
        killed.wait(30)
        assert (left / "big").is_file()
        # the next swaygen: a build's first temporary folder sweeps
        env = {**os.environ, "PYTHONPATH": SRC, "TMPDIR": str(tmp_path)}
        code = "from swaygen import scratch; import shutil; shutil.rmtree(scratch.mkdtemp('x-'))"
        subprocess.run([sys.executable, "-c", code], env=env, check=True, timeout=60)
        assert not left.exists()
        assert (kept / "big").is_file()  # another swaygen still running beside it
        assert sorted(p.name for p in kept.parent.iterdir()) == [kept.name]
    finally:
        for proc in (killed, live):
            proc.kill()
            proc.wait(30)


def test_a_per_user_folder_someone_else_made_is_not_used_or_swept(tmp_path, monkeypatch):
    """In a shared /tmp another user may make swaygen-<uid> first (or a link in its place):
    then folders go straight into $TMPDIR and nothing there is removed."""
    from swaygen import scratch

    monkeypatch.setattr(scratch.tempfile, "tempdir", str(tmp_path))
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "swaygen-chromium-999999999-abc").mkdir()
    (tmp_path / f"swaygen-{os.getuid()}").symlink_to(elsewhere)
    made = Path(scratch.mkdtemp("swaygen-chromium-"))
    assert made.parent == tmp_path
    assert (elsewhere / "swaygen-chromium-999999999-abc").is_dir()
    made.rmdir()


def test_a_validating_build_killed_with_sigkill_leaves_nothing_after_the_next_build(tmp_path):
    """The issue's case end to end: a build SIGKILLed (process group, as the OOM killer or a CI
    timeout does) while it validates with Chromium and the Godot engine up leaves their folders;
    the next build removes them and leaves only its own (empty) per-user folder."""
    import time

    from needs import unavailable

    from swaygen.targets.godot import engine
    from swaygen.validate.model import ValidatorUnavailable

    try:
        engine.locate()
    except ValidatorUnavailable as exc:
        unavailable("the Godot web engine", str(exc), "; see python -m swaygen.targets.godot.fetch")
    spec = Path(__file__).resolve().parents[1] / "spec" / "thesis" / "wind.sway"
    # the Godot check's own cache off: a shader checked before starts no engine
    env = {**os.environ, "PYTHONPATH": SRC, "TMPDIR": str(tmp_path), "SWAYGEN_GODOT_CACHE": "off"}
    args = [sys.executable, "-m", "swaygen", "build", str(spec), "-o", "out", "--no-cache"]
    args += ["-t", "godot", "--godot-engine", "on"]
    mine = tmp_path / f"swaygen-{os.getuid()}"
    proc = subprocess.Popen(args, cwd=tmp_path, env=env, start_new_session=True)
    deadline = time.monotonic() + 240
    while not list(mine.glob("swaygen-godot-*")):  # the engine starts: validation is under way
        assert proc.poll() is None, "the build ended before it validated"
        assert time.monotonic() < deadline, "no validation within 240 s"
        time.sleep(0.01)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(30)
    left = sorted(p.name.split("-")[1] for p in mine.iterdir())
    assert "validate" in left and "godot" in left, left  # what a SIGKILL leaves
    again = subprocess.run(args, cwd=tmp_path, env=env, capture_output=True, text=True)
    assert again.returncode == 0, again.stdout + again.stderr
    assert [str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*") if "out" not in p.parts] == [
        mine.name
    ]
