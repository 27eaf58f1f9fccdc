"""How the build step names files in its messages, and its errors about writing them."""

from __future__ import annotations

import os
from pathlib import Path

from swaygen.diagnostics import Diagnostic, SwayError
from swaygen.project.fileio import shown_part


def write_message(exc: OSError, fallback: Path) -> str:
    where = getattr(exc, "filename", None) or fallback
    return f"cannot write {shown_file(where)}: {exc.strerror or exc}"


def cannot_write(exc: OSError, fallback: Path) -> SwayError:
    return SwayError([Diagnostic(write_message(exc, fallback))])


def shown_file(path: Path | str) -> str:
    """A path in a message: relative to the working folder where it is inside it, else as it
    is (an absolute path outside is not shown as `../../..`)."""
    path = Path(*[shown_part(p) for p in Path(path).parts])  # a temp file: the file it becomes
    if not path.is_absolute():
        return path.as_posix()
    try:
        relative = Path(os.path.relpath(path))
    except ValueError:  # another drive (Windows)
        return path.as_posix()
    return path.as_posix() if relative.parts[:1] == ("..",) else relative.as_posix()


def out_dir_error(out_dir: Path, exc: OSError) -> SwayError:
    """The output folder cannot be made: one error, before any source is compiled (each
    source's write would fail the same way, and name no source). The folder as it was given."""
    reason = exc.strerror or str(exc)
    if isinstance(exc, (NotADirectoryError, FileExistsError)):
        blocker = next((p for p in out_dir.parents if p.exists() and not p.is_dir()), None)
        if blocker is not None:
            reason = f"{blocker.as_posix()} is not a folder"
    return SwayError([Diagnostic(f"cannot make the output folder {out_dir.as_posix()}: {reason}")])
