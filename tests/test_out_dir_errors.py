"""An output folder that cannot be made is one error line, before anything is compiled, with
the folder as it was given; paths outside the working folder are shown absolute."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SPEC = ROOT / "spec"


def _build(cwd: Path, *args: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    return subprocess.run(
        [sys.executable, "-m", "swaygen", "build", "fx", "--no-validate", *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )


@pytest.fixture
def project(tmp_path: Path) -> Path:
    """Two effects in fx/, and a regular file `afile`."""
    (tmp_path / "fx").mkdir()
    for name in ("foliage.sway", "cloth.sway"):
        (tmp_path / "fx" / name).write_bytes((SPEC / name).read_bytes())
    (tmp_path / "afile").write_text("not a folder\n")
    return tmp_path


@pytest.mark.parametrize(
    ("out", "message"),
    [
        ("/proc/swayout", "cannot make the output folder /proc/swayout: No such file or directory"),
        ("afile/sub", "cannot make the output folder afile/sub: afile is not a folder"),
        (
            "afile/sub/deeper",
            "cannot make the output folder afile/sub/deeper: afile is not a folder",
        ),
        ("afile", "output folder afile exists and is not a folder"),
    ],
)
def test_an_output_folder_that_cannot_be_made_is_one_line(project, out, message):
    proc = _build(project, "-o", out)
    assert (proc.returncode, proc.stdout, proc.stderr) == (2, "", f"error: {message}\n")
    assert sorted(p.name for p in project.iterdir()) == ["afile", "fx"]


def test_an_absolute_path_outside_is_shown_absolute(project, tmp_path_factory):
    out = tmp_path_factory.mktemp("elsewhere") / "out"
    out.mkdir()
    (out / ".swaygen-cache.json").write_text("junk")
    proc = _build(project, "-o", str(out))
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr.splitlines()[0] == (
        f"warning: ignoring {out.as_posix()}/.swaygen-cache.json (it is not JSON): "
        "rebuilding every source"
    )
