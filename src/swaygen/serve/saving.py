"""Writing a source back for `swaygen serve`'s Save, keeping what the file on disk is.

A save replaces the text and nothing else: the file keeps its inode's owner, group, mode and
extended attributes (ACLs, labels), and every name of it (a hard link) sees the new text.

- Usually through a temp file in the same folder and a rename (a reader, or a kill, never sees
  half a file), the temp file given the old file's mode, owner, group and extended attributes
  first.
- In place (the inode kept) where a rename could not keep the file what it is: it has more than
  one name (a rename would leave the other name with the old text), or its owner, group or
  extended attributes cannot be given to a new file (another user's file in a shared folder),
  or the folder cannot take a new file. This is what editors do (Vim's `backupcopy=auto`, Emacs's
  `backup-by-copying-when-linked`). The space is reserved first (posix_fallocate), so a full disk
  fails before the old text is touched; a kill in the middle of the write is the one way left
  to leave it half-written.
"""

from __future__ import annotations

import contextlib
import errno
import os
import stat
from pathlib import Path

from swaygen.project.fileio import TEMP_MARK


def write_source(path: Path, data: bytes) -> str:
    """Replace the content of the existing file `path` (no symlink: its resolved path) with
    `data`, keeping its inode's metadata as described above. Returns how: "renamed" or "in
    place". Raises OSError where neither can be done (the disk, permissions)."""
    st = os.stat(path)
    if st.st_nlink == 1 and _replace(path, data, st):
        return "renamed"
    _in_place(path, data)
    return "in place"


def _replace(path: Path, data: bytes, st: os.stat_result) -> bool:
    """Through a temp file and a rename; False (nothing changed) where the temp file cannot be
    made the file's equal: its owner or group or an extended attribute refused, or no new file
    allowed in the folder."""
    tmp = path.parent / f".{path.name}{TEMP_MARK}{os.urandom(6).hex()}.tmp"
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    except PermissionError:
        return False
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            mine = os.fstat(f.fileno())
            try:
                if (mine.st_uid, mine.st_gid) != (st.st_uid, st.st_gid):
                    os.fchown(f.fileno(), st.st_uid, st.st_gid)
                _copy_xattrs(path, f.fileno())
            except PermissionError:
                return False
            os.fchmod(f.fileno(), stat.S_IMODE(st.st_mode))  # after fchown, which clears setuid
            os.fsync(f.fileno())
        os.replace(tmp, path)
        tmp = None
        return True
    finally:
        if tmp is not None:
            with contextlib.suppress(OSError):
                os.unlink(tmp)


def _copy_xattrs(path: Path, fd: int) -> None:
    if not hasattr(os, "listxattr"):
        return
    try:
        names = os.listxattr(path)
    except OSError as exc:
        if exc.errno in (errno.ENOTSUP, errno.EOPNOTSUPP):
            return
        raise
    for name in names:
        try:
            os.setxattr(fd, name, os.getxattr(path, name))
        except OSError as exc:
            if exc.errno in (errno.ENOTSUP, errno.EOPNOTSUPP, errno.EPERM, errno.EACCES):
                raise PermissionError(exc.errno, exc.strerror) from None
            raise


def _in_place(path: Path, data: bytes) -> None:
    fd = os.open(path, os.O_WRONLY)  # no O_TRUNC: the old text stays until the space is there
    try:
        if hasattr(os, "posix_fallocate") and data:
            try:
                os.posix_fallocate(fd, 0, len(data))
            except OSError as exc:
                if exc.errno not in (errno.EOPNOTSUPP, errno.EINVAL, errno.ENOSYS):
                    raise  # ENOSPC, EFBIG: nothing written
        view = memoryview(data)
        at = 0
        while at < len(view):
            at += os.pwrite(fd, view[at:], at)
        os.ftruncate(fd, len(data))
        os.fsync(fd)
    finally:
        os.close(fd)
