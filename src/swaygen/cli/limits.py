"""The operating system's limits a command can run into, as one line each instead of a trace:
too few file descriptors (`ulimit -n 9`: a validating build runs compilers through pipes) and
a path longer than the system takes (ENAMETOOLONG, past PATH_MAX's 4,096 bytes on Linux)."""

from __future__ import annotations

import errno
import os

# A validating build holds a few descriptors per validator process (its pipes) besides its own
# files: with the 2 workers of a 2-core machine it needs about 30 (measured: `ulimit -n 32`
# builds spec/); 64 leaves room for more workers (each -j adds about 6).
MIN_OPEN_FILES = 64


def ensure_open_files() -> str | None:
    """Raise the soft limit on open files to MIN_OPEN_FILES where the hard limit allows (as
    Go and Node do at start); None if it is enough, else the one line that says why not."""
    try:
        import resource
    except ImportError:  # Windows: no such limit
        return None
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    if soft == resource.RLIM_INFINITY or soft >= MIN_OPEN_FILES:
        return None
    if hard == resource.RLIM_INFINITY or hard >= MIN_OPEN_FILES:
        try:
            resource.setrlimit(resource.RLIMIT_NOFILE, (MIN_OPEN_FILES, hard))
            return None
        except (ValueError, OSError):
            pass
    return (
        f"too few open files allowed: the limit is {soft} (`ulimit -n`) and swaygen needs "
        f"{MIN_OPEN_FILES}; raise it (`ulimit -n {MIN_OPEN_FILES}`)"
    )


def _shorten(path: str, keep: int = 60) -> str:
    return path if len(path) <= 2 * keep else f"{path[:keep]}...{path[-keep:]}"


def os_limit_message(exc: BaseException) -> str | None:
    """The one line for an OSError that is the system's limit, not a bug; else None."""
    if not isinstance(exc, OSError):
        return None
    if exc.errno == errno.ENAMETOOLONG:
        name = exc.filename if isinstance(exc.filename, str) else None
        if name is None:
            return "a path is longer than this system allows: use a shorter one"
        return (
            f"a path is longer than this system allows ({len(os.fsencode(name))} bytes): "
            f"{_shorten(name)}: use a shorter one"
        )
    if exc.errno in (errno.EMFILE, errno.ENFILE):
        return (
            "too many open files: raise the limit (`ulimit -n`), or validate with fewer "
            "workers (-j)"
        )
    return None
