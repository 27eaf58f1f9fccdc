"""What an engine package is: the folder a game project adds to use a build's effects in one
engine (a Unity UPM package, a Godot addon, an npm package for three.js).

`swaygen package` (swaygen.project.packaging) writes one per engine, from what `swaygen build`
left in its output folder: each effect's manifest and files. A target names the package its
files go into (`Target.package`); targets of one engine share it (unity and urp). A package
reads the build's files and returns its own (path in its folder -> bytes); the writer owns the
folder's safety: nothing written before every file is made, a user's or the engine's own files
(Unity's .meta, Godot's .import and .uid) left alone, stale files of an earlier run removed.

Kept import-light, like back/target.py: `swaygen --help` reads the registry.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar


@dataclass(frozen=True)
class BuiltEffect:
    """One effect of a build, as a package reads it: its folder and its manifest."""

    folder: Path
    manifest: dict

    @property
    def name(self) -> str:
        return self.manifest["effect"]

    def has(self, target: str) -> bool:
        return any(target in v["targets"] for v in self.manifest["variants"])

    def files_of(self, target: str) -> list[str]:
        """The file names this effect has for `target`, in the manifest's order, each once
        (an effect-scoped target's file is named by every variant), each variant's fields'
        update passes after its own files."""
        names: list[str] = []
        for variant in self.manifest["variants"]:
            entry = variant["files"].get(target)
            if entry is None:
                continue
            passes = [f[target]["files"] for f in variant.get("fields", {}).values() if target in f]
            for name in [*(entry.values() if isinstance(entry, dict) else [entry]),
                         *(n for p in passes for n in p.values())]:  # fmt: skip
                if name not in names:
                    names.append(name)
        return names

    def read(self, name: str) -> bytes:
        return (self.folder / name).read_bytes()


class EnginePackage:
    """One engine's package. Subclasses set the class attributes and `files`."""

    name: ClassVar[str]  # the engine, as `swaygen package ENGINE` takes it
    folder: ClassVar[str]  # where it goes under the destination (POSIX), e.g. "addons/swaygen"
    description: ClassVar[str]
    # The targets whose files it carries: an effect with none of them is not in the package.
    targets: ClassVar[tuple[str, ...]]
    # What the engine writes beside a file of the package (Godot's `x.gdshader.uid`): removed
    # with the file when a later run no longer makes it.
    sidecars: ClassVar[tuple[str, ...]] = ()

    def files(self, effects: list[BuiltEffect]) -> dict[str, bytes]:
        """The package's files (POSIX path in `folder` -> content) for these effects (each has
        files of at least one of `targets`). Deterministic: the same effects, the same bytes.
        Raises ValueError on manifests it cannot use."""
        raise NotImplementedError
