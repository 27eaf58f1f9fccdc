"""Bounded reads: every file swaygen reads that a user or another tool wrote (sources, the
build cache, manifests, shard records) is read through here.

A read never waits and never grows without bound: a FIFO, a device (`/dev/zero`), a socket
or a folder is refused before a byte is read (the open does not block: O_NONBLOCK, so a FIFO
with no writer opens at once and is then refused), a regular file larger than the limit is
refused from its size, and what is read stops at the limit even if the file grows meanwhile.
The error is an OSError whose `strerror` says why, so every caller's `cannot read X: {strerror}`
line reads as one clear sentence. JSON nested deeper than the parser recurses is a ValueError
(not Python's RecursionError), as any other malformed JSON is.
"""

from __future__ import annotations

import errno
import json
import os
import stat
from pathlib import Path

# An effect source (and each file it imports): 64 MiB, far above any real one (the shipped
# specs are a few KiB; the front end was measured on a 20 MB comment).
MAX_SOURCE_BYTES = 64 << 20
# swaygen's own JSON (the build cache, manifests, shard and package records): 256 MiB.
MAX_JSON_BYTES = 256 << 20

# A file a build emitted (a shader, a script), as validation or a hash reads it back: 1 GiB.
MAX_EMITTED_BYTES = 1 << 30

_KINDS = (
    (stat.S_ISDIR, "a folder"),
    (stat.S_ISFIFO, "a FIFO (named pipe)"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def _mib(n: int) -> str:
    return f"{n / (1 << 20):g} MiB"


def kind_of(mode: int) -> str:
    """What a file of this `st_mode` is, in words ("a FIFO (named pipe)")."""
    for test, name in _KINDS:
        if test(mode):
            return name
    return "not a regular file"


def read_regular(path: Path | str, limit: int = MAX_SOURCE_BYTES) -> bytes:
    """The bytes of the regular file `path` (symlinks followed), at most `limit` of them.
    Raises OSError (its `strerror` one clause: "not a regular file: it is a FIFO (named
    pipe)", "larger than 64 MiB") for anything else, as for a file that cannot be opened."""
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0)
    fd = os.open(path, flags | getattr(os, "O_CLOEXEC", 0))
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise OSError(errno.EINVAL, f"not a regular file: it is {kind_of(st.st_mode)}")
        if st.st_size > limit:
            raise OSError(errno.EFBIG, f"larger than {_mib(limit)} ({st.st_size} bytes)")
        chunks: list[bytes] = []
        left = limit + 1
        while left > 0:
            chunk = os.read(fd, min(left, 1 << 20))
            if not chunk:
                break
            chunks.append(chunk)
            left -= len(chunk)
        if left <= 0:  # it grew past the limit while being read
            raise OSError(errno.EFBIG, f"larger than {_mib(limit)}")
        return b"".join(chunks)
    finally:
        os.close(fd)


class JSONTooDeep(ValueError):
    """JSON nested deeper than the parser recurses."""


def loads_json(text: str | bytes) -> object:
    """`json.loads`, with nesting deeper than the parser can recurse a ValueError (as other
    malformed JSON is) instead of a RecursionError."""
    try:
        return json.loads(text)
    except RecursionError:
        raise JSONTooDeep("JSON nested too deeply") from None


def read_json(path: Path | str, limit: int = MAX_JSON_BYTES) -> object:
    """A JSON file swaygen wrote (or a user edited): read bounded (`read_regular`), decoded
    as UTF-8 and parsed. Raises OSError (unreadable, not a regular file, too large) or
    ValueError (not UTF-8, not JSON, nested too deeply)."""
    return loads_json(read_regular(path, limit).decode("utf-8"))
