"""Content hashes, and swaygen's own fingerprint (its version and the files that decide what it
writes). Below every stage: the build cache, the depfile and Unity's C# check all use them."""

from __future__ import annotations

import functools
import hashlib
from pathlib import Path

from swaygen.resources import PACKAGE_DIR
from swaygen.version import __version__


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def file_hash(path: Path | str) -> str | None:
    try:
        with open(path, "rb") as f:
            return sha256(f.read())
    except OSError:
        return None


# Every file of swaygen that decides an output or a verdict: code, grammar, library,
# templates, the validators' stand-ins (Unity/URP stubs, the C# API stubs) and node's script.
_OWN_SUFFIXES = (".py", ".lark", ".sway", ".j2", ".cginc", ".hlsl", ".cs", ".cjs")


@functools.cache
def _package_files() -> tuple[tuple[Path, Path], ...]:
    return tuple(
        (PACKAGE_DIR, f)
        for f in sorted(PACKAGE_DIR.rglob("*"))
        if f.is_file() and f.suffix in _OWN_SUFFIXES
    )


def package_files() -> list[Path]:
    """swaygen's own files that decide what it writes: code, grammar, stdlib and templates
    (what `fingerprint` hashes, and what a depfile names as swaygen itself)."""
    return [f for _root, f in _package_files()]


@functools.cache
def fingerprint() -> str:
    """swaygen's version plus a hash of its own code, grammar, stdlib and templates."""
    h = hashlib.sha256(__version__.encode())
    for root, f in _package_files():
        h.update(str(f.relative_to(root)).encode())
        h.update(f.read_bytes())
    return h.hexdigest()
