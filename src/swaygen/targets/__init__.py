"""The registered targets. A built-in target is one package here (`swaygen/targets/<name>/`:
its code, its templates/, its validators and verify runner); it registers by one line in
`_MODULES`. Everything else in swaygen iterates `REGISTRY`.

Each module defines `TARGETS`, a tuple of `swaygen.back.target.Target` instances.

Third-party targets register through the entry-point group `swaygen.targets` (GROUP): each
entry point names a module (or any object) with `TARGETS`, e.g. in a plugin's pyproject.toml

    [project.entry-points."swaygen.targets"]
    glsl450 = "my_plugin.glsl450"

They follow the built-in targets, in the order of their entry points' names; a name that is
already registered is an error.
"""

from __future__ import annotations

import importlib
import os
import sys
from collections.abc import Sequence

from swaygen.back.target import Registry

_MODULES = (
    "swaygen.targets.hlsl",
    "swaygen.targets.unity",
    "swaygen.targets.glsl",
    "swaygen.targets.wgsl",
    "swaygen.targets.godot",
    "swaygen.targets.three",
)


GROUP = "swaygen.targets"


def _load() -> Registry:
    registry = Registry()
    for module in _MODULES:
        for target in importlib.import_module(module).TARGETS:
            registry.add(target)
    for target in _plugin_targets():
        registry.add(target)
        _fingerprint_plugin(target)
    return registry


def _fingerprint_plugin(target) -> None:
    """A plugin's code and templates decide what it writes: the build cache must see them."""
    from pathlib import Path

    from swaygen.hashes import add_plugin_code

    module = sys.modules[type(target).__module__]
    if getattr(module, "__file__", None):
        add_plugin_code(Path(module.__file__), target.template_dir)


def _plugin_targets() -> list:
    """The targets of the installed distributions' GROUP entry points."""
    if not _group_declared():
        return []
    from importlib.metadata import entry_points

    return [
        target
        for ep in sorted(entry_points(group=GROUP), key=lambda ep: ep.name)
        for target in ep.load().TARGETS
    ]


def _group_declared() -> bool:
    """Whether any distribution on sys.path declares GROUP. importlib.metadata costs tens of
    modules (email, zipfile, csv, ...) that the no-change build never imports, so the
    entry_points.txt files are read first, as text."""
    header = f"[{GROUP}]"
    for entry in sys.path:
        try:
            names = os.listdir(entry or ".")
        except OSError:
            continue
        for name in names:
            if name.endswith((".dist-info", ".egg-info")):
                try:
                    with open(os.path.join(entry or ".", name, "entry_points.txt")) as f:
                        if header in f.read():
                            return True
                except OSError:
                    continue
    return False


REGISTRY = _load()
TARGET_NAMES = REGISTRY.names()


class TargetList(tuple):
    """Target names as `normalize_targets` returns them: known, without repeats, in
    registration order. Normalised once: `normalize_targets` hands one back as it is."""


def normalize_targets(targets: Sequence[str] | None) -> TargetList:
    """The requested targets, known and without repeats, in registration order."""
    from swaygen.diagnostics import Diagnostic, SwayError, did_you_mean

    if isinstance(targets, TargetList):
        return targets
    if not targets:
        return TargetList(TARGET_NAMES)
    unknown = [t for t in targets if t not in REGISTRY]
    if unknown:
        hint = "targets: " + ", ".join(TARGET_NAMES)
        close = did_you_mean(unknown[0], TARGET_NAMES)
        raise SwayError(
            [
                Diagnostic(
                    f"unknown target `{unknown[0]}`", hint=f"{close} {hint}" if close else hint
                )
            ]
        )
    return TargetList(t for t in TARGET_NAMES if t in targets)


def markdown_table() -> str:
    """The README's target table (`swaygen targets --markdown` prints it)."""
    rows = ["| target | files | what |", "|---|---|---|"]
    for t in REGISTRY:
        files = ", ".join(f"`{f.strip()}`" for f in t.describe_files().split(","))
        rows.append(f"| `{t.name}` | {files} | {t.description} |")
    return "\n".join(rows) + "\n"
