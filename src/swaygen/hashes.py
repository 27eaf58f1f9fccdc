"""Content hashes, and swaygen's own fingerprint (its version and the files that decide what it
writes). Below every stage: the build cache, the depfile and Unity's C# check all use them."""

from __future__ import annotations

import functools
import hashlib
from pathlib import Path

from swaygen.bounded import MAX_EMITTED_BYTES, read_regular
from swaygen.resources import PACKAGE_DIR
from swaygen.version import __version__


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def file_hash(path: Path | str) -> str | None:
    try:
        return sha256(read_regular(path, MAX_EMITTED_BYTES))
    except OSError:
        return None


# Every file of swaygen that decides an output or a verdict: code, grammar, library,
# templates, the validators' stand-ins (Unity/URP stubs, the C# API stubs), node's script and
# the Godot check's page.
_OWN_SUFFIXES = (".py", ".lark", ".sway", ".j2", ".cginc", ".hlsl", ".cs", ".cjs", ".html")


# A third-party target's code and templates (swaygen.targets adds them as it loads the plugin):
# (the folder its names are taken relative to, the files).
_PLUGIN_FILES: list[tuple[Path, tuple[Path, ...]]] = []


def add_plugin_code(module_file: Path, template_dir: Path) -> None:
    """Make a plugin target's module and templates part of the fingerprint, so that editing
    them rebuilds what they made (as editing swaygen's own does)."""
    root = module_file.parent
    files = [module_file]
    if template_dir.is_dir():
        files += [f for f in sorted(template_dir.rglob("*")) if f.is_file()]
    entry = (root, tuple(files))
    if entry not in _PLUGIN_FILES:
        _PLUGIN_FILES.append(entry)
        _package_files.cache_clear()
        fingerprint.cache_clear()


@functools.cache
def _package_files() -> tuple[tuple[Path, Path], ...]:
    own = tuple(
        (PACKAGE_DIR, f)
        for f in sorted(PACKAGE_DIR.rglob("*"))
        if f.is_file() and f.suffix in _OWN_SUFFIXES
    )
    return own + tuple((root, f) for root, files in _PLUGIN_FILES for f in files)


def package_files() -> list[Path]:
    """swaygen's own files that decide what it writes: code, grammar, stdlib and templates, and
    those of the plugin targets loaded (what `fingerprint` hashes, and what a depfile names as
    swaygen itself)."""
    return [f for _root, f in _package_files()]


@functools.cache
def fingerprint() -> str:
    """swaygen's version plus a hash of its own code, grammar, stdlib and templates (and the
    plugin targets' code and templates)."""
    h = hashlib.sha256(__version__.encode())
    for root, f in _package_files():
        h.update(f.relative_to(root).as_posix().encode())
        h.update(f.read_bytes())
    return h.hexdigest()
