"""What a replaced effect folder must keep: the new folder that a build swaps in for the old one
(fileio.StagedFolder) gets the old one's owner, group, mode and extended attributes (ACLs
included: they are `system.posix_acl_*` attributes), as `cp -a` or rsync's `-a -X` carry them.
Where one cannot be carried (another user's folder, a group this user is not in, an attribute
only the kernel sets), `carry` says so and the build writes the folder in place instead, which
keeps it as it is. So does a folder holding a user's folder that cannot be moved (another
user's, or one this user may not write): the swap would have to move it out of sight."""

from __future__ import annotations

import os
import stat
from pathlib import Path


def carry(old: Path, new: Path) -> bool:
    """Give the folder `new` the owner, group, mode and extended attributes of `old`. False
    (with `new` left as it may be: it is removed) where one of them cannot be given."""
    try:
        st = os.stat(old)
        now = os.stat(new)
        if (st.st_uid, st.st_gid) != (now.st_uid, now.st_gid):
            os.chown(new, st.st_uid, st.st_gid)  # first: a chown clears set-id bits
        os.chmod(new, stat.S_IMODE(st.st_mode))
        for name in _xattrs(old):
            value = os.getxattr(old, name)
            if name not in _xattrs(new) or os.getxattr(new, name) != value:
                # (one the new folder has already, as an SELinux label, is not set again:
                # setting it may need a privilege)
                os.setxattr(new, name, value)
    except OSError:
        return False
    return True


def _xattrs(path: Path) -> list[str]:
    if not hasattr(os, "listxattr"):  # not Linux: nothing to carry that Python can read
        return []
    try:
        return os.listxattr(path)
    except OSError:  # a file system without them
        return []


def movable(entry: Path, parent_stat: os.stat_result) -> bool:
    """Whether this process may move the folder `entry` out of its parent (whose stat is
    given): renaming a folder into another one updates its `..`, which needs write permission
    on it, and a sticky parent lets only the owners move it."""
    try:
        st = os.lstat(entry)
    except OSError:
        return True  # gone: nothing to move
    if not stat.S_ISDIR(st.st_mode):
        return True
    uid = os.geteuid() if hasattr(os, "geteuid") else 0
    sticky = bool(parent_stat.st_mode & stat.S_ISVTX)
    if sticky and uid not in (0, st.st_uid, parent_stat.st_uid):
        return False
    return os.access(entry, os.W_OK)  # False for root too where it is immutable
