"""Who owns what in the output folder: a killed build's leftovers, the files swaygen wrote in
an effect folder (and a user's it never overwrites), effect names claiming their folders, and
pruning the output of effects that are gone."""

from __future__ import annotations

import contextlib
import glob
import os
from pathlib import Path
from typing import TYPE_CHECKING

from swaygen.diagnostics import Diagnostic, SwayError
from swaygen.ir.names import CASE_HINT
from swaygen.project.cache import CACHE_FILE, BuildCache
from swaygen.project.fileio import (
    TEMP_MARK,
    StagedFolder,
    clean_leftovers,
    is_leftover,
    manifest_files,
    plan_folder,
    recover_stage,
    stage_of,
    write_if_changed,
)
from swaygen.project.manifests import ENGINE_FOLDERS, MANIFEST, Manifests, folder_owner
from swaygen.project.messages import shown_file
from swaygen.project.result import BuildResult
from swaygen.project.sources import source_of

if TYPE_CHECKING:
    from swaygen.compiler import CompiledEffect


def remove_leftovers(
    out_dir: Path, cache: BuildCache, result: BuildResult, check: bool, on_disk: Manifests
) -> None:
    """Temp files and stage folders a killed build left: in out/, in each effect folder and in
    the engine folder. A stage folder still holding a user's file gives it back first."""
    if not out_dir.is_dir():
        return
    folders = [(out_dir, {CACHE_FILE})]
    linked = []  # (the folder a symlinked effect folder names, what swaygen wrote in it)
    for d in sorted(out_dir.iterdir()):
        if d.is_dir() and not d.name.startswith("."):
            owned = owned_files(d, cache, on_disk)
            folders.append((d, owned))
            if d.is_symlink():  # its folder is swapped where it is: a stage may be beside it
                linked.append((Path(os.path.realpath(d)), owned))
            elif d.name in ENGINE_FOLDERS:
                folders.extend((sub, set()) for sub in d.rglob("*") if sub.is_dir())
    owned_in = {folder.name: owned for folder, owned in folders[1:]}
    for folder, owned in folders:
        if check:
            result.stale.extend(p for p in sorted(folder.iterdir()) if is_leftover(p, owned))
        else:
            result.removed.extend(clean_leftovers(folder, owned, owned_in))
    for target, owned in linked:
        name = glob.escape(target.name)
        for stage in sorted(target.parent.glob(f".{name}{TEMP_MARK}*.stage")):
            if stage_of(stage) != target.name or not stage.is_dir() or stage.is_symlink():
                continue
            if check:
                result.stale.append(stage)
            else:
                recover_stage(stage, target, owned)
                result.removed.append(stage)
        if not check:  # what a build killed while probing that folder's file system left
            for probe in target.parent.glob(f".probe{TEMP_MARK}*.stage"):
                with contextlib.suppress(OSError):
                    probe.rmdir()  # empty: the probe swaps two empty folders


def owned_files(folder: Path, cache: BuildCache, on_disk: Manifests) -> set[str]:
    """The names of the files in an effect folder that swaygen wrote: those its manifest names
    (if swaygen wrote that manifest) and those the cache records."""
    if folder.name in ENGINE_FOLDERS:
        return set()
    return manifest_files(on_disk.read(folder / MANIFEST)) | cache.written_in(folder.name)


def refuse_foreign(folder: Path, files: dict[str, bytes], owned: set[str]) -> None:
    """A file swaygen would write but did not write before (a user's file of the same name) is
    never overwritten: the source fails instead."""
    for name, data in files.items():
        path = folder / name
        if name not in owned and os.path.lexists(path):
            try:
                same = not path.is_symlink() and path.read_bytes() == data
            except OSError:
                same = False
            if not same:
                raise SwayError(
                    [
                        Diagnostic(
                            f"{shown_file(path)} exists and was not written by swaygen: not "
                            "overwriting it",
                            hint="move it away (or delete it) and build again",
                        )
                    ]
                )


def claim_names(
    effects: list[CompiledEffect],
    owner: dict[str, str],
    source: str,
    shown: dict[str, str],
    out_dir: Path,
    in_build: set[str],
    on_disk: Manifests,
) -> None:
    """Claim the output folders of a source's effects, or fail the whole source: a folder is
    taken by another source of this build, or was written by a source outside this build that
    still exists."""
    folded = {name.casefold(): name for name in owner}
    # what out/ holds already (another build's effect, a user's file): `grass` beside `Grass`
    # shares one folder on a Windows or macOS disk, so it is refused on every disk
    listing = {p.name.casefold(): p.name for p in out_dir.iterdir()} if out_dir.is_dir() else {}
    for ce in effects:
        there = listing.get(ce.name.casefold(), ce.name)
        if there != ce.name and ce.name.casefold() not in folded:
            raise SwayError(
                [
                    Diagnostic(
                        f"effect `{ce.name}` differs only in case from "
                        f"{shown_file(out_dir / there)}",
                        ce.effect.span,
                        hint=f"{CASE_HINT}: remove {shown_file(out_dir / there)} or rename the "
                        "effect",
                    )
                ],
                ce.effect.sources,
            )
        like = folded.get(ce.name.casefold(), ce.name)
        if like != ce.name:  # another source's effect, by another case
            where = shown.get(owner[like]) or shown_file(source_of(owner[like], out_dir))
            raise SwayError(
                [
                    Diagnostic(
                        f"effect `{ce.name}` differs only in case from `{like}` in {where}",
                        ce.effect.span,
                        hint=CASE_HINT,
                    )
                ],
                ce.effect.sources,
            )
        other = owner.get(ce.name, source)
        if other == source:
            other = folder_owner(out_dir / ce.name, on_disk)
            if other in (None, source) or other in in_build:
                continue
            if not os.path.lexists(source_of(other, out_dir)):
                continue  # its source is gone: the folder is free
        where = shown.get(other) or shown_file(source_of(other, out_dir))
        raise SwayError(
            [
                Diagnostic(
                    f"effect `{ce.name}` is also defined in {where}",
                    ce.effect.span,
                    hint="effect names name output folders: they must be unique",
                )
            ],
            ce.effect.sources,
        )
    for ce in effects:
        owner[ce.name] = source


def emit(path: Path, data: bytes, result: BuildResult, check: bool) -> None:
    result.outputs.append(path)
    if check:
        try:
            same = path.read_bytes() == data
        except OSError:
            same = False
        (result.unchanged if same else result.stale).append(path)
        return
    (result.written if write_if_changed(path, data) else result.unchanged).append(path)


def prune_removed_effects(
    out_dir: Path,
    cache: BuildCache,
    owner: dict[str, str],
    built: set[str],
    folders: list[Path],
    result: BuildResult,
    check: bool,
    on_disk: Manifests,
) -> set[str]:
    """Remove the output of effects whose source was under one of the named `folders` and is
    gone, or was built and no longer defines them: only the files swaygen wrote there (a user's
    files stay, and so does the folder then). Output of a source that failed, or whose source
    is outside those folders, stays. The owner is the manifest's `owner` (a path from the
    output folder, so the working directory does not matter); for a manifest written before
    owners were recorded, the cache's record. Returns the names of the effect folders whose
    output is removed (with `check`: would be)."""
    pruned: set[str] = set()
    if not out_dir.is_dir():
        return pruned
    scope = _scope(folders)
    recorded = {e: ident for ident, entry in cache.sources.items() for e in entry["effects"]}
    # (a symlinked effect folder too: the files swaygen wrote in the folder it names go)
    for folder in sorted(p for p in out_dir.iterdir() if p.is_dir()):
        if folder.name.startswith(".") or folder.name in ENGINE_FOLDERS:
            continue
        ident = folder_owner(folder, on_disk) or (
            recorded.get(folder.name) if (folder / MANIFEST).is_file() else None
        )
        if ident is None:
            continue  # not ours, or no record of whose
        src = source_of(ident, out_dir)
        if not _in_scope(src, scope):
            continue  # another folder's, or a named file's
        gone = not os.path.lexists(src)
        dropped = ident in built and owner.get(folder.name) != ident
        if not (gone or dropped):
            continue
        pruned.add(folder.name)
        owned = owned_files(folder, cache, on_disk)
        if check:
            result.stale.extend(plan_folder(folder, {}, owned).removed)
            continue
        change = StagedFolder(folder, {}, owned).commit()
        result.removed.extend(change.removed)
        with contextlib.suppress(OSError):
            folder.rmdir()  # only if nothing of the user's is left in it
        if gone:
            cache.forget(ident)
    return pruned


def _scope(folders: list[Path]) -> list[str]:
    """The named folders as `_in_scope` compares them: lexically, as `source_id` makes owners
    (a source found under a named folder has an owner under it)."""
    return [os.path.join(os.path.normpath(os.path.abspath(f)), "") for f in folders]


def _in_scope(source: Path, scope: list[str]) -> bool:
    return any(str(source).startswith(folder) for folder in scope)


def owns_output(out_dir: Path, folders: list[Path], on_disk: Manifests) -> bool:
    """Whether an effect folder in out_dir was written by a source under one of `folders`."""
    if not folders or not out_dir.is_dir():
        return False
    scope = _scope(folders)
    for folder in out_dir.iterdir():
        ident = folder_owner(folder, on_disk)
        if ident is not None and _in_scope(source_of(ident, out_dir), scope):
            return True
    return False
