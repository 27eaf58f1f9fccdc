"""`swaygen package`: write each engine's package (swaygen.back.package) from a build's output.

A package folder is swaygen's only where it says so: `.swaygen-package.json` in it names the
package and every file swaygen wrote there. A run replaces those files, removes the ones the
new set lacks (and folders they leave empty), and leaves everything else: what the engine adds
beside them (Unity's .meta files for files it has none of, Godot's .import and .uid files) and
a user's own files. A folder that exists, is not empty and has no record is not swaygen's: it
is refused, not overwritten.

The new tree is made in a hidden stage beside the folder and swapped with it in one step
(swaygen.project.treeswap), so an error, a stop signal (held until the set is complete) or a
kill (SIGKILL, a power cut) leaves the old package or the new one, never a mix; the next run
removes what a killed one left beside it (its stage) before it writes. Where the swap is not
available (a symlinked folder, a file system without RENAME_EXCHANGE) every file is made as a
temp file beside its place before the first is renamed: an error still changes nothing, a kill
during the renames can mix old and new files, and the next run removes the temp files
(`.<name>.swaygen-<hex>.tmp`) and writes the whole set.
"""

from __future__ import annotations

import errno
import json
import os
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath

from swaygen.back.package import BuiltEffect, EnginePackage
from swaygen.bounded import read_json
from swaygen.console import shown_path
from swaygen.diagnostics import Diagnostic, SwayError
from swaygen.project import treeswap
from swaygen.project.fileio import folder_lock, write_if_changed, write_temp
from swaygen.project.manifests import load_manifests
from swaygen.stopping import held
from swaygen.version import __version__

RECORD = ".swaygen-package.json"


@dataclass
class PackageChange:
    folder: Path
    effects: list[str] = field(default_factory=list)
    written: list[Path] = field(default_factory=list)
    unchanged: list[Path] = field(default_factory=list)
    removed: list[Path] = field(default_factory=list)


def built_effects(out_dir: Path) -> list[BuiltEffect]:
    """Every effect a build left under out_dir (its manifests), sorted by folder."""
    if not out_dir.is_dir():
        raise SwayError(
            [Diagnostic(f"no build output in {shown_path(out_dir)}: run `swaygen build` first")]
        )
    return [BuiltEffect(path.parent, data) for path, data in load_manifests(out_dir)]


def package_files(package: EnginePackage, effects: list[BuiltEffect]) -> dict[str, bytes]:
    """The package's files for the effects that have files of its targets (checked paths)."""
    mine = [e for e in effects if any(e.has(t) for t in package.targets)]
    if not mine:
        wanted = ", ".join(package.targets)
        raise SwayError(
            [
                Diagnostic(
                    f"no effect in the build has files of {wanted}: build with those targets "
                    f"(`swaygen build -t {package.targets[0]}`) before `swaygen package "
                    f"{package.name}`"
                )
            ]
        )
    try:
        files = package.files(mine)
    except (KeyError, ValueError) as exc:
        raise SwayError([Diagnostic(f"cannot make the {package.name} package: {exc}")]) from None
    for name in files:
        path = PurePosixPath(name)
        if path.is_absolute() or ".." in path.parts or name in ("", RECORD) or "\\" in name:
            raise ValueError(f"{package.name} package: bad file name {name!r}")  # a bug
    return files


def write_package(
    package: EnginePackage, effects: list[BuiltEffect], dest: Path, check: bool = False
) -> PackageChange:
    """Write (or with `check`, only plan) `package` for `effects` under dest/package.folder."""
    if check:
        return _write(package, effects, dest, check=True)
    with folder_lock(dest):  # two runs on one folder take turns
        return _write(package, effects, dest, check=False)


def _write(
    package: EnginePackage, effects: list[BuiltEffect], dest: Path, check: bool
) -> PackageChange:
    folder = dest / package.folder
    files = package_files(package, effects)
    if not check:
        recover_leftovers(package, folder)
    owned = _owned(folder, package)
    change = PackageChange(folder, [e.name for e in effects if any(map(e.has, package.targets))])
    for name in sorted(files):
        path = folder / name
        same = path.is_file() and path.read_bytes() == files[name]
        (change.unchanged if same else change.written).append(path)
    change.removed = [folder / n for n in sorted(owned - set(files)) if (folder / n).exists()]
    record = _record(package, files)
    in_the_way = [p for p in change.written if p.is_dir() and not p.is_symlink()]
    if in_the_way:
        raise SwayError(
            [Diagnostic(f"cannot write {shown_path(in_the_way[0])}: a folder is in its place")]
        )
    for path in change.written:  # a file where the package needs a folder
        parent = path.parent
        while parent != folder and not parent.is_dir():
            if os.path.lexists(parent):
                raise _failed(
                    package,
                    folder,
                    OSError(
                        errno.ENOTDIR,
                        f"{parent.relative_to(folder).as_posix()} is a file where a folder goes",
                    ),
                )
            parent = parent.parent
    if check or (not change.written and not change.removed and _current(folder, record)):
        return change
    with held():  # a stop signal lands after the whole set (and its record) is written
        if treeswap.can_swap(folder):
            _swap_in(package, folder, files, record, owned, change)
        else:
            gone = [folder / name for name in sorted(owned - set(files))]
            _write_in_place(package, folder, files, record, change, gone)
    return change


def _failed(package: EnginePackage, folder: Path, exc: OSError, after: str = "") -> SwayError:
    reason = exc.strerror or exc
    return SwayError(
        [
            Diagnostic(
                f"cannot write the {package.name} package in {shown_path(folder)}: {reason}{after}"
            )
        ]
    )


def _ours(package: EnginePackage, *names: set[str]) -> set[str]:
    """What in a package folder is swaygen's: the records' files, their engine sidecars and
    the record itself."""
    files = set().union(*names)
    return files | {f + s for f in files for s in package.sidecars} | {RECORD}


def _swap_in(package, folder, files, record, owned, change) -> None:
    unchanged = [p.relative_to(folder).as_posix() for p in change.unchanged]
    gone = owned - set(files)  # removed now, or by an earlier run that was killed
    dropped = gone | {f + s for f in gone for s in package.sidecars}
    try:
        stage = treeswap.stage_tree(folder, {**files, RECORD: record}, unchanged, RECORD, dropped)
    except OSError as exc:  # nothing changed: the stage is gone
        raise _failed(package, folder, exc) from None
    try:
        treeswap.commit_tree(stage, folder, _ours(package, owned, set(files)), RECORD)
    except OSError as exc:
        raise _failed(package, folder, exc, " (run it again once that is fixed)") from None


def _write_in_place(package, folder, files, record, change, gone) -> None:
    made: list[tuple[Path, Path]] = []
    try:
        for path in change.written:  # every file made first: an error here changes nothing
            made.append((write_temp(path, files[path.relative_to(folder).as_posix()]), path))
    except OSError as exc:
        for tmp, _ in made:
            tmp.unlink(missing_ok=True)
        raise _failed(package, folder, exc) from None
    try:
        for tmp, path in made:
            os.replace(tmp, path)
        for path in change.removed:
            path.unlink(missing_ok=True)
        for path in gone:  # removed now, or by a run killed before its sidecars and folders
            for sidecar in package.sidecars:
                path.with_name(path.name + sidecar).unlink(missing_ok=True)
            _remove_empty_parents(path.parent, folder)
        write_if_changed(folder / RECORD, record)
    except OSError as exc:
        for tmp, _ in made:
            tmp.unlink(missing_ok=True)
        raise _failed(package, folder, exc, " (run it again once that is fixed)") from None


def recover_leftovers(package: EnginePackage, folder: Path) -> None:
    """What runs killed before they could clean up left: their stages beside the folder (the
    user's files in one that the folder lacks are moved back) and their temp files in it."""
    for stage in treeswap.stages_of(folder):
        names = _record_files(stage / RECORD) | _record_files(folder / RECORD)
        try:
            treeswap.recover_tree(stage, folder, _ours(package, names), RECORD)
        except OSError as exc:
            raise _failed(package, folder, exc) from None
    treeswap.remove_temps(folder)


def _record_files(path: Path) -> set[str]:
    try:
        files = json.loads(path.read_text("utf-8"))["files"]
    except (OSError, ValueError, KeyError, TypeError):
        return set()
    return {f for f in files if isinstance(f, str)} if isinstance(files, list) else set()


def _record(package: EnginePackage, files: dict[str, bytes]) -> bytes:
    data = {"package": package.name, "generator": f"swaygen {__version__}", "files": sorted(files)}
    return (json.dumps(data, indent=1) + "\n").encode()


def _current(folder: Path, record: bytes) -> bool:
    path = folder / RECORD
    return path.is_file() and path.read_bytes() == record


def _owned(folder: Path, package: EnginePackage) -> set[str]:
    """The files an earlier run wrote in folder (its record); refuses a folder not swaygen's."""
    record = folder / RECORD
    if not record.exists():
        if folder.is_dir() and any(folder.iterdir()):
            raise SwayError(
                [
                    Diagnostic(
                        f"{shown_path(folder)} is not empty and was not written by "
                        f"`swaygen package` (no {RECORD} in it): move it away, or write the "
                        "package elsewhere (-o)"
                    )
                ]
            )
        return set()
    try:
        data = read_json(record)
        files = data["files"]
        if data.get("package") != package.name or not all(isinstance(f, str) for f in files):
            raise ValueError(f"it is not the {package.name} package's record")
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise SwayError([Diagnostic(f"cannot use {shown_path(record)}: {exc}")]) from None
    for name in files:
        path = PurePosixPath(name)
        if path.is_absolute() or ".." in path.parts:
            raise SwayError([Diagnostic(f"{shown_path(record)} names {name!r}: not in it")])
    return set(files)


def _remove_empty_parents(folder: Path, top: Path) -> None:
    while folder != top and folder.is_dir() and not any(folder.iterdir()):
        folder.rmdir()
        folder = folder.parent
