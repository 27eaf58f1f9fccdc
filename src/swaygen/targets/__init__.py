"""The registered targets. A target is one module (or package) here; it registers by one line
in `_MODULES`. Everything else in swaygen iterates `REGISTRY`.

Each module defines `TARGETS`, a tuple of `swaygen.back.target.Target` instances.
"""

from __future__ import annotations

import importlib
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


def _load() -> Registry:
    registry = Registry()
    for module in _MODULES:
        for target in importlib.import_module(module).TARGETS:
            registry.add(target)
    return registry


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
