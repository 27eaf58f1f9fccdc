"""Where the package's data lives (kept import-light: the no-change build path uses it)."""

from __future__ import annotations

import functools
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent


STDLIB_PACKAGE = "swaygen.stdlib"


@functools.cache  # a no-change build asks once per source that imports it
def library_path(name: str) -> Path | None:
    """A library name such as `std` -> the .sway file shipped in the package."""
    # the package's folder, as importlib.resources.files(STDLIB_PACKAGE) gives it for an
    # installed (not zipped) package, without importing importlib.resources (tempfile, random)
    candidate = Path(__file__).parent / "stdlib" / f"{name}.sway"  # as found: not resolved
    return candidate if candidate.is_file() else None
