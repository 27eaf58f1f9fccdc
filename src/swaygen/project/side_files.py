"""The files a user names for a build to write beside its output (`--depfile`, `--list-file`,
`--format-output`): never one of the build's own sources or outputs, and written to what the
name stands for.

- `write`: a name that is (or links to) a pipe, a terminal or another device (`/dev/stdout`,
  `>(cat > f.json)`'s `/dev/fd/63`, a FIFO) is opened and written, as a shell's `>` does: never
  replaced by a regular file. A symlink to a regular file keeps being that link: its target is
  replaced (atomically, as any other file). Anything under `/dev` or `/proc` is opened.
- `clash`: why a name may not be written (it is a source the build reads, or a file it writes),
  as one line, or None. Checked before the build (sources: `sources_clash`) and after it (every
  file it read and wrote: `outputs_clash`), so nothing is overwritten either way.
"""

from __future__ import annotations

import os
import stat
from collections.abc import Iterable
from pathlib import Path

from swaygen.project.fileio import write_if_changed

_STREAMS = ("/dev/", "/proc/")


def _real(path: Path | str) -> str:
    return os.path.realpath(os.path.abspath(path))


def write(path: Path, data: bytes) -> bool:
    """Write `data` to the file `path` names (see the module's docstring). Returns whether it
    was written (an unchanged regular file is left alone). Raises OSError."""
    path = Path(path)
    real = _real(path)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        st = None
    except OSError:  # a link loop or a path through a file: the write says why
        st = None
    streams = real.startswith(_STREAMS) or _through_streams(path)
    if streams or (
        st is not None and not stat.S_ISREG(st.st_mode) and not stat.S_ISDIR(st.st_mode)
    ):
        # a pipe, terminal, FIFO or the file behind /dev/stdout: written where it stands, never
        # created (a missing /dev/stdout is an error, not a new file in /dev), and appended to
        # (`--format-output /dev/stdout > log` keeps what the command printed before it)
        fd = os.open(path, os.O_WRONLY | os.O_APPEND | getattr(os, "O_BINARY", 0))
        try:
            view = memoryview(data)
            while view:
                view = view[os.write(fd, view) :]
        finally:
            os.close(fd)
        return True
    if path.is_symlink():
        return write_if_changed(Path(real), data)  # the link stays a link
    return write_if_changed(path, data)


def _through_streams(path: Path) -> bool:
    """Whether `path`, or a link on the way from it, names something under /dev or /proc
    (`/proc/self/fd/1` resolves to the file that stdout is, which must not be replaced)."""
    hop = os.path.abspath(path)
    for _ in range(40):  # the kernel's own limit on links followed
        if hop.startswith(_STREAMS):
            return True
        if not os.path.islink(hop):
            return False
        hop = os.path.normpath(os.path.join(os.path.dirname(hop), os.readlink(hop)))
    return False


def sources_clash(option: str, path: Path, sources: Iterable[Path], out_dir: Path) -> str | None:
    """Before a build: whether `path` is a source (a named file, or a .sway file under a named
    folder) or swaygen's cache or shard record in `out_dir`. One line, or None."""
    from swaygen.project.cache import CACHE_FILE
    from swaygen.project.shard import RECORD

    real = _real(path)
    for src in sources:
        if src.is_dir():
            if real.endswith(".sway") and real.startswith(os.path.join(_real(src), "")):
                return _refusal(option, path, f"a .sway file under {src}")
        elif os.path.lexists(src) and _real(src) == real:
            return _refusal(option, path, "a source of this build")
    for name, what in ((CACHE_FILE, "the build's cache"), (RECORD, "the shard's record")):
        if real == _real(Path(out_dir) / name):
            return _refusal(option, path, what)
    return None


def outputs_clash(
    option: str, path: Path, inputs: Iterable[Path | str], outputs: Iterable[Path | str]
) -> str | None:
    """After a build: whether `path` is a file it read or one it wrote. One line, or None."""
    real = _real(path)
    if any(_real(p) == real for p in outputs):
        return _refusal(option, path, "one of the build's outputs")
    if any(not str(p).startswith("<") and _real(p) == real for p in inputs):
        return _refusal(option, path, "a file the build reads")
    return None


def _refusal(option: str, path: Path, what: str) -> str:
    return f"{option} {path} is {what}: not overwriting it (name another file)"
