"""Temporary folders, and the clean-up of those a killed swaygen left behind.

A SIGKILL runs no clean-up: 100 killed validating builds left about 140 folders (Chromium
profiles, Godot exports of about 50 MB each) in $TMPDIR, about 2 GB. So every temporary folder
swaygen makes is `$TMPDIR/swaygen-<uid>/<prefix><pid>-<random>`, and the first one a process
makes removes the folders there whose process is gone. A folder of a live process (another
build running beside this one) is kept; so is one whose pid a new process has taken (it goes
at a later run). Where the per-user folder cannot be trusted (not a folder of this user's, or a
link: another local user may have made it first in a shared /tmp), folders go straight into
$TMPDIR as before, and nothing is swept.
"""

from __future__ import annotations

import os
import re
import shutil
import stat
import tempfile
import threading
from pathlib import Path

_NAME = re.compile(r"^[a-z][a-z0-9-]*?-(?P<pid>[0-9]+)-[^/]+$")
_swept = False
_lock = threading.Lock()


def root() -> Path | None:
    """This user's folder for swaygen's temporary folders (made 0700), swept once per process;
    None where it cannot be trusted."""
    global _swept
    base = Path(tempfile.gettempdir()) / f"swaygen-{_uid()}"
    try:
        base.mkdir(mode=0o700, exist_ok=True)
        st = os.lstat(base)
    except OSError:
        return None
    if not stat.S_ISDIR(st.st_mode) or st.st_uid != _uid() or st.st_mode & 0o077:
        return None
    with _lock:
        if not _swept:
            _swept = True
            sweep(base)
    return base


def mkdtemp(prefix: str) -> str:
    """`tempfile.mkdtemp(prefix=prefix)` in this user's folder, named for this process."""
    return tempfile.mkdtemp(prefix=f"{prefix}{os.getpid()}-", dir=root())


def temporary_directory(prefix: str) -> tempfile.TemporaryDirectory:
    """`tempfile.TemporaryDirectory(prefix=prefix)` in this user's folder, named for this
    process."""
    return tempfile.TemporaryDirectory(prefix=f"{prefix}{os.getpid()}-", dir=root())


def sweep(base: Path) -> list[str]:
    """Remove the folders in `base` named for a process that no longer runs; their names."""
    removed = []
    try:
        entries = list(os.scandir(base))
    except OSError:
        return removed
    for entry in entries:
        match = _NAME.match(entry.name)
        if match is None or _alive(int(match.group("pid"))):
            continue
        if entry.is_dir(follow_symlinks=False):
            shutil.rmtree(entry.path, ignore_errors=True)
        else:
            Path(entry.path).unlink(missing_ok=True)
        removed.append(entry.name)
    return removed


def _alive(pid: int) -> bool:
    if pid == os.getpid() or os.name == "nt":  # Windows' os.kill(pid, 0) would end the process
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, OSError):
        return True  # another user's process, or a pid this system cannot ask about: keep
    return True


def _uid() -> int | str:
    return os.getuid() if hasattr(os, "getuid") else os.environ.get("USERNAME", "user")
