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
