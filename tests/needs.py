"""What a test does when a tool from outside PyPI (Chromium, mcs, an npm package) is missing:
under CI (CI set), which installs them all, it fails; elsewhere it skips, saying why."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def unavailable(what: str, reason: str, hint: str = "") -> None:
    """Fail (under CI) or skip: `what` is needed and missing because of `reason`."""
    if os.environ.get("CI"):
        pytest.fail(f"{what} is needed under CI: {reason}")
    pytest.skip(f"{what} unavailable: {reason}{hint}")


def build_into(out: Path, *args: str) -> Path:
    """`swaygen build --no-validate ARGS -o OUT` of the shipped specs, from the repository root."""
    proc = subprocess.run(
        [sys.executable, "-m", "swaygen", "build", "--no-validate", *args, "-o", str(out)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return out


# gdtoolkit 4.x pins lark[regex]==1.2.2 and swaygen pins lark==1.3.1, so it cannot be in the
# [test] extra (pip cannot resolve both): .ci/run installs this pin into .venv-gdtoolkit/.
GDTOOLKIT = "gdtoolkit==4.5.0"


def gdtoolkit(tool: str) -> str:
    """The path of gdtoolkit's `gdparse` / `gdlint`: .venv-gdtoolkit/bin, $SWAYGEN_GDTOOLKIT
    (a folder), or PATH; fails under CI and skips elsewhere when missing."""
    import shutil

    folders = [ROOT / ".venv-gdtoolkit" / "bin"]
    if os.environ.get("SWAYGEN_GDTOOLKIT"):
        folders.append(Path(os.environ["SWAYGEN_GDTOOLKIT"]))
    for folder in folders:
        if (folder / tool).is_file():
            return str(folder / tool)
    found = shutil.which(tool)
    if found:
        return found
    unavailable(
        f"gdtoolkit's {tool}",
        "not found",
        f": python3 -m venv .venv-gdtoolkit && .venv-gdtoolkit/bin/pip install {GDTOOLKIT}",
    )
    raise AssertionError("unreachable")


def gd_check(paths: list[Path]) -> None:
    """gdparse and gdlint (gdtoolkit's defaults) on GDScript files: both clean."""
    for tool in ("gdparse", "gdlint"):
        proc = subprocess.run(
            [gdtoolkit(tool), *map(str, paths)], capture_output=True, text=True, timeout=120
        )
        assert proc.returncode == 0, f"{tool}: {proc.stdout}{proc.stderr}"


def run_godot_project(files: dict[str, bytes]):
    """targets/godot/project_run.run_project, failing under CI and skipping elsewhere when
    Chromium or the Godot web export is missing."""
    from swaygen.targets.godot.project_run import run_project
    from swaygen.validate.model import ValidatorUnavailable

    try:
        return run_project(files)
    except ValidatorUnavailable as exc:
        unavailable("the real Godot 4.6 (web export)", str(exc))
        raise AssertionError("unreachable") from exc
