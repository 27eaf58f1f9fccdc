"""One folder tree replaced as a unit (a `swaygen package` folder): the new tree is staged in a
hidden sibling, `.<name>.swaygen-<hex>.stage`, and swapped with the old one in one
`renameat2(RENAME_EXCHANGE)` (swaygen.project.fileio.exchange), so a reader, or a run killed at
any moment, sees the old complete tree or the new one.

What the tree holds besides swaygen's files (the engine's sidecars, a user's files and folders)
is hard-linked into the stage, so it keeps its inode and modification time. After the swap the
stage holds the old tree: anything in it that is not swaygen's and the new tree lacks (a file
created while the stage was being made) is moved across, then the stage is removed, its record
(the file naming what in it is swaygen's) last. A run killed before that leaves the stage; the
next run recovers it the same way (`recover_tree`) before it writes: every file of the user's
is where it was, nothing of swaygen's is left beside the folder.

Where the swap is not available (a symlinked folder, a file system without it) the caller
writes in place, through temp files named as fileio names them (`.<name>.swaygen-<hex>.tmp`);
`remove_temps` removes what a killed run left of those.
"""

from __future__ import annotations

import errno
import os
import re
import shutil
import stat
from collections.abc import Iterable
from pathlib import Path

from swaygen.project import fileio

_STAGE = re.compile(r"^\.(.+)\.swaygen-[0-9a-f]{12}\.stage$")
_TEMP = re.compile(r"^\..+\.swaygen-[0-9a-f]{12}\.tmp$")


def can_swap(folder: Path) -> bool:
    """Whether `folder` can be replaced by a swap (not a symlink; the file system can)."""
    folder.parent.mkdir(parents=True, exist_ok=True)
    return not folder.is_symlink() and fileio._exchange_supported(folder.parent)


def stages_of(folder: Path) -> list[Path]:
    """The stage folders runs killed before they could clean up left beside `folder`."""
    if not folder.parent.is_dir():
        return []
    return sorted(
        p
        for p in folder.parent.iterdir()
        if (m := _STAGE.match(p.name)) and m.group(1) == folder.name and p.is_dir()
    )


def stage_tree(
    folder: Path,
    files: dict[str, bytes],
    unchanged: Iterable[str],
    record: str,
    dropped: set[str],
) -> Path:
    """The new tree of `folder` in a new stage beside it: `record` (one of `files`) first, then
    the other files (those in `unchanged` hard-linked from the folder, the rest written), then
    every other file, link and empty folder of the old tree linked or made, except `dropped`
    (POSIX paths: the old set's files the new one lacks, their sidecars, the old record).
    Returns the stage; removes it and raises on any error."""
    stage = folder.with_name(f".{folder.name}{fileio.TEMP_MARK}{fileio._token()}.stage")
    os.mkdir(stage)
    try:
        if folder.is_dir():
            os.chmod(stage, stat.S_IMODE(folder.stat().st_mode))
        same = set(unchanged)
        for name in sorted(files, key=lambda n: n != record):
            target = stage.joinpath(*name.split("/"))
            target.parent.mkdir(parents=True, exist_ok=True)
            if name in same:
                fileio._link_or_copy(folder.joinpath(*name.split("/")), target)
            else:
                fileio._create(target, files[name])
        if folder.is_dir():
            _link_the_rest(folder, stage, set(files) | dropped)
    except BaseException:
        remove_stage(stage, record)
        raise
    return stage


def _link_the_rest(folder: Path, stage: Path, skip: set[str]) -> None:
    # folders of swaygen's files: made in the stage for the new files only (one left empty by a
    # killed in-place run is not a user's empty folder)
    theirs = {"/".join(p.split("/")[:i]) for p in skip for i in range(1, p.count("/") + 1)}
    for top, dirs, names in os.walk(folder):
        here = Path(top)
        rel = here.relative_to(folder).as_posix()
        prefix = "" if rel == "." else rel + "/"
        for name in names + [d for d in dirs if (here / d).is_symlink()]:
            path = prefix + name
            if path in skip or _TEMP.match(name):
                continue
            target = stage / path
            target.parent.mkdir(parents=True, exist_ok=True)
            fileio._link_or_copy(here / name, target)
        if not dirs and not names and prefix and rel not in theirs:  # a user's empty folder
            (stage / prefix).mkdir(parents=True, exist_ok=True)
        for d in dirs:
            if not (here / d).is_symlink() and (stage / (prefix + d)).is_dir():
                os.chmod(stage / (prefix + d), stat.S_IMODE((here / d).stat().st_mode))


def commit_tree(stage: Path, folder: Path, ours: set[str], record: str) -> None:
    """Make the stage the folder: a rename where there is none yet, else a swap, after which
    the old tree (now in `stage`) hands back what of it is not `ours` and is removed."""
    if not folder.exists():
        os.rename(stage, folder)  # a new folder appears complete
        return
    if not fileio.exchange(stage, folder):
        remove_stage(stage, record)
        raise OSError(errno.EXDEV, "cannot swap folders", str(folder))
    recover_tree(stage, folder, ours, record, swapped=True)


def recover_tree(
    stage: Path, folder: Path, ours: set[str], record: str, swapped: bool = False
) -> None:
    """Move into `folder` every file of `stage` that is not `ours` (POSIX paths) and that
    `folder` lacks, then remove the stage (its record last). `swapped`: the stage is the tree
    that was live until this run's swap; a file of the user's in it that is no longer the one
    linked into the new tree (a tool replaced it by rename while the stage was made, as Unity
    does with .meta files) is the newer one, and replaces it."""
    if folder.is_dir() and not folder.is_symlink():
        for top, dirs, names in os.walk(stage):
            here = Path(top)
            rel = here.relative_to(stage).as_posix()
            prefix = "" if rel == "." else rel + "/"
            for name in names + [d for d in dirs if (here / d).is_symlink()]:
                path = prefix + name
                if path in ours or path == record or _TEMP.match(name):
                    continue
                entry, target = here / name, folder / path
                if not os.path.lexists(target):
                    target.parent.mkdir(parents=True, exist_ok=True)
                    os.rename(entry, target)
                elif swapped and entry.is_file() and not entry.is_symlink() and target.is_file():
                    a, b = entry.stat(), target.stat()
                    if (a.st_ino, a.st_dev) != (b.st_ino, b.st_dev):
                        os.replace(entry, target)
    remove_stage(stage, record)


def remove_stage(stage: Path, record: str) -> None:
    """Remove a stage folder, its record last (a kill meanwhile leaves it recognisable)."""
    if not stage.is_dir():
        return
    keep = stage / record
    for entry in sorted(stage.iterdir()):
        if entry == keep:
            continue
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry)
        else:
            entry.unlink(missing_ok=True)
    keep.unlink(missing_ok=True)
    stage.rmdir()


def remove_temps(folder: Path) -> list[Path]:
    """Remove the temp files (fileio's `.<name>.swaygen-<hex>.tmp`) in the folder's tree."""
    removed = []
    if folder.is_dir() and not folder.is_symlink():
        for top, _, names in os.walk(folder):
            for name in names:
                if _TEMP.match(name):
                    (Path(top) / name).unlink(missing_ok=True)
                    removed.append(Path(top) / name)
    return removed
