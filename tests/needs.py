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
