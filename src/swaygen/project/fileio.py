"""Writing output so that readers never see a half-written file or a half-replaced folder.

- `write_if_changed`: one file, through a temp file in the same folder and a rename.
- `StagedFolder`: every file of one effect folder at once. The new set is staged in a hidden
  sibling folder (unchanged files and files swaygen did not write are hard-linked into it, so they
  keep their inode and modification time) and swapped with the old folder in one
  `renameat2(RENAME_EXCHANGE)`: a reader, or a build killed at any moment, sees the old complete
  set or the new one. The new folder gets the old one's owner, group, mode and extended
  attributes; a symlinked folder's target is the one swapped (the link stays). Where the swap
  is not available (not Linux, or a file system without it) or would lose something (an owner
  or group this user cannot give, a user's folder inside it cannot move: see folder_meta),
  the files are staged as temp files inside the folder and renamed one by one once all are
  written: a write error (disk full, EFBIG, permission) still leaves the old set complete, but a
  kill during the renames can mix old and new files until the next build.
- Temp files and stage folders carry `.swaygen-` in their names, so a later build recognises and
  removes what a killed one left (`clean_leftovers`).

Files are created with mode 0666 less the umask, as `open()` would create them (mkstemp's 0600
would hide them from other users and tools in a pipeline).
"""

from __future__ import annotations

import contextlib
import errno
import functools
import os
import re
import shutil
import stat
import sys
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

TEMP_MARK = ".swaygen-"
_TEMP_FILE = re.compile(r"^\.(.+)\.swaygen-[0-9a-f]{12}\.tmp$")
_STAGE_DIR = re.compile(r"^\.(.+)\.swaygen-[0-9a-f]{12}\.(stage)$")
# What swaygen 0.1 (tempfile.mkstemp) left: `.<name>.<8 random characters>.tmp`.
_LEGACY_TEMP = re.compile(r"^\.(.+)\.[a-z0-9_]{8}\.tmp$")


def _token() -> str:
    return os.urandom(6).hex()  # what secrets.token_hex(6) does, without importing random


def _create(path: Path, data: bytes) -> None:
    """Create `path` (which must not exist) with `data`, mode 0666 less the umask."""
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0), 0o666)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
    except BaseException:
        path.unlink(missing_ok=True)
        raise


def normal_mode() -> int:
    """The mode `open()` gives a new file: 0666 less the umask. Read from /proc where it can be:
    setting the umask to read it would, for a moment, give other threads' new files mode 0666."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return 0o666 & ~int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)  # elsewhere: briefly a safe mask, not 0
    os.umask(mask)
    return 0o666 & ~mask


def fix_private_modes(paths: Iterable[Path]) -> None:
    """Files swaygen 0.1 created with mkstemp's 0600 get the normal mode, in place (content and
    modification time untouched). Any other mode is left as it is."""
    wanted = normal_mode()
    if wanted == 0o600:
        return
    for path in paths:
        try:
            st = path.lstat()
            if stat.S_ISREG(st.st_mode) and stat.S_IMODE(st.st_mode) == 0o600:
                path.chmod(wanted)
        except OSError:
            pass


def _temp_name(path: Path) -> Path:
    return path.with_name(f".{path.name}{TEMP_MARK}{_token()}.tmp")


def write_temp(path: Path, data: bytes) -> Path:
    """`data` in a new temp file beside `path` (its folders made), to be renamed onto it."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = _temp_name(path)
    _create(tmp, data)
    return tmp


def _same_content(path: Path, data: bytes) -> bool:
    try:
        return path.is_file() and not path.is_symlink() and path.read_bytes() == data
    except OSError:
        return False


def write_if_changed(path: Path, data: bytes) -> bool:
    """Write through a temp file and rename, so a reader never sees a half-written file; leave
    the file (and its mtime) alone when the content is already right. Returns True if written."""
    if _same_content(path, data):
        return False
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = _temp_name(path)
    _create(tmp, data)
    try:
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return True


# ---- swapping two folders in one step ----

_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


@functools.cache
def _renameat2() -> Callable | None:
    """libc's renameat2, loaded on first use (ctypes: a no-change build swaps no folder)."""
    if not sys.platform.startswith("linux"):
        return None
    import ctypes

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return None
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    fn.restype = ctypes.c_int
    return fn


def exchange(a: Path, b: Path) -> bool:
    """Swap two folders atomically. False where the system or file system cannot; raises
    OSError for any other failure."""
    renameat2 = _renameat2()
    if renameat2 is None:
        return False
    rc = renameat2(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE)
    if rc == 0:
        return True
    import ctypes  # loaded by _renameat2 already

    code = ctypes.get_errno()
    if code in (errno.EINVAL, errno.ENOSYS, errno.EOPNOTSUPP, errno.EXDEV):
        return False
    raise OSError(code, os.strerror(code), str(b))


# ---- one effect folder as a unit ----


@dataclass
class FolderChange:
    written: list[Path] = field(default_factory=list)
    unchanged: list[Path] = field(default_factory=list)
    removed: list[Path] = field(default_factory=list)


def plan_folder(folder: Path, files: dict[str, bytes], prune: set[str]) -> FolderChange:
    """What `stage_folder(...).commit()` will do (`--check` stops here)."""
    change = FolderChange()
    for name, data in files.items():
        (change.unchanged if _same_content(folder / name, data) else change.written).append(
            folder / name
        )
    if folder.is_dir():
        for entry in sorted(folder.iterdir()):
            if entry.name not in files and (entry.name in prune or is_leftover(entry, prune)):
                change.removed.append(entry)
    return change


def shown_part(name: str) -> str:
    """The name a temp file or stage folder stands for (`.a.wgsl.swaygen-….tmp` -> `a.wgsl`)."""
    for pattern in (_TEMP_FILE, _STAGE_DIR):
        m = pattern.match(name)
        if m:
            return m.group(1)
    return name


def stage_of(entry: Path) -> str | None:
    """The folder a stage folder's name stands for (`.water.swaygen-….stage` -> `water`)."""
    m = _STAGE_DIR.match(entry.name)
    return m.group(1) if m else None


def is_leftover(entry: Path, owned: Iterable[str] = ()) -> bool:
    """A temp file or stage folder a swaygen build left (killed before it could clean up)."""
    name = entry.name
    if _TEMP_FILE.match(name) or _STAGE_DIR.match(name):
        return True
    legacy = _LEGACY_TEMP.match(name)
    return bool(legacy) and legacy.group(1) in set(owned)


class StagedFolder:
    """The new content of one folder, written but not yet visible. `commit()` makes it the
    folder's content in one step; `discard()` drops it. Everything in the folder that is neither
    in `files` nor in `prune` (a user's files and folders) stays."""

    def __init__(self, folder: Path, files: dict[str, bytes], prune: set[str]):
        self.folder = folder
        self.change = plan_folder(folder, files, prune)
        self.prune = prune
        self._stage: Path | None = None
        self._temps: list[tuple[Path, Path]] = []
        # a symlinked folder: the folder it names is swapped (the link stays as it is)
        self.target = Path(os.path.realpath(folder)) if folder.is_symlink() else folder
        if not self.change.written and not self.change.removed:
            return
        folder.parent.mkdir(parents=True, exist_ok=True)
        try:
            if not (_exchange_supported(self.target.parent) and self._stage_aside(files)):
                self._stage_in_place(files)
        except BaseException:
            self.discard()
            raise

    def _stage_aside(self, files: dict[str, bytes]) -> bool:
        """Stage the new set in a sibling of the folder. False (nothing staged) where the swap
        would lose what the folder is (see folder_meta): then it is written in place."""
        from swaygen.project import folder_meta

        folder, target = self.folder, self.target
        if target.is_dir():
            parent = os.stat(target)
            if not all(folder_meta.movable(e, parent) for e in target.iterdir()):
                return False
        stage = target.with_name(f".{target.name}{TEMP_MARK}{_token()}.stage")
        stage.mkdir()
        self._stage = stage
        if target.is_dir() and not folder_meta.carry(target, stage):
            self.discard()
            return False
        # The manifest first: should this build be killed, the stage's manifest names what in
        # it is swaygen's (see recover_stage).
        for name in sorted(files, key=lambda n: n != "manifest.json"):
            if folder / name in self.change.unchanged:
                _link_or_copy(folder / name, stage / name)
            else:
                _create(stage / name, files[name])
        removed = {p.name for p in self.change.removed}
        if folder.is_dir():
            for entry in folder.iterdir():
                if entry.name in files or entry.name in removed:
                    continue
                if not entry.is_dir() or entry.is_symlink():
                    _link_or_copy(entry, stage / entry.name)
                # a user's folder is moved across after the swap (recover_stage)
        return True

    def _stage_in_place(self, files: dict[str, bytes]) -> None:
        self.folder.mkdir(exist_ok=True)
        for name in sorted(files, key=lambda n: n == "manifest.json"):  # manifest last
            if self.folder / name in self.change.written:
                tmp = _temp_name(self.folder / name)
                _create(tmp, files[name])
                self._temps.append((tmp, self.folder / name))

    def commit(self) -> FolderChange:
        folder, stage = self.target, self._stage
        if stage is not None:
            self._stage = None
            try:
                if not folder.exists():
                    os.rename(stage, folder)  # a new folder appears complete
                    return self.change
            except OSError as exc:
                if exc.errno not in (errno.ENOTEMPTY, errno.EEXIST):
                    with contextlib.suppress(OSError):
                        _remove_tree(stage)
                    raise
            if not exchange(stage, folder):
                with contextlib.suppress(OSError):
                    _remove_tree(stage)
                raise OSError(errno.EXDEV, "cannot swap folders", str(folder))
            # `stage` now holds the old set: hand back anything of the user's that is only there
            # (their folders, or a file created while this build was staging); drop the rest.
            recover_stage(stage, folder, self.prune, swapped=True)
            return self.change
        for tmp, final in self._temps:
            os.replace(tmp, final)
        self._temps = []
        for old in self.change.removed:
            if old.is_dir() and not old.is_symlink():
                shutil.rmtree(old)
            else:
                old.unlink(missing_ok=True)
        return self.change

    def discard(self) -> None:
        if self._stage is not None:
            with contextlib.suppress(OSError):
                _remove_tree(self._stage)
            self._stage = None
        for tmp, _ in self._temps:
            tmp.unlink(missing_ok=True)
        self._temps = []


_EXCHANGE_WORKS: dict[int, bool] = {}


def _exchange_supported(parent: Path) -> bool:
    """Whether the file system holding `parent` can swap two folders (probed once per device)."""
    if _renameat2() is None:
        return False
    try:
        dev = os.stat(parent).st_dev
    except OSError:
        return False
    if dev not in _EXCHANGE_WORKS:
        a = parent / f".probe{TEMP_MARK}{_token()}.stage"
        b = parent / f".probe{TEMP_MARK}{_token()}.stage"
        try:
            a.mkdir()
            b.mkdir()
            _EXCHANGE_WORKS[dev] = exchange(a, b)
        except OSError:
            _EXCHANGE_WORKS[dev] = False
        finally:
            for p in (a, b):
                with contextlib.suppress(OSError):
                    p.rmdir()
    return _EXCHANGE_WORKS[dev]


def recover_stage(
    stage: Path, folder: Path, owned: Iterable[str] = (), swapped: bool = False
) -> None:
    """Remove a stage folder (this build's old set, or what a killed build left), first moving
    into `folder` every entry of it that swaygen did not write and `folder` lacks. What swaygen
    wrote is known from the stage's own manifest, which is removed last (`_remove_tree`), so a
    kill during this clean-up never makes an old shader look like a user's file.

    `swapped`: `stage` is the set that was live until this build's swap. A user's file in it
    that is no longer the file linked into the new set (a tool replaced it by rename while the
    build was staging, as Unity does with .meta files) is the newer one: it replaces the link."""
    ours = {"manifest.json"} | set(owned) | _manifest_files(stage / "manifest.json")
    ours |= _manifest_files(folder / "manifest.json")
    if folder.is_dir() and not folder.is_symlink():
        for entry in sorted(stage.iterdir()):
            if entry.name in ours or is_leftover(entry, ours):
                continue
            target = folder / entry.name
            if not os.path.lexists(target):
                os.rename(entry, target)
            elif swapped and entry.is_file() and not entry.is_symlink() and target.is_file():
                a, b = entry.stat(), target.stat()
                if (a.st_ino, a.st_dev) != (b.st_ino, b.st_dev):
                    os.replace(entry, target)
    _remove_tree(stage)


def _remove_tree(stage: Path) -> None:
    """Remove a stage folder, its manifest last."""
    entries = sorted(stage.iterdir(), key=lambda p: p.name == "manifest.json")
    for entry in entries:
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry)
        else:
            entry.unlink(missing_ok=True)
    stage.rmdir()


def _manifest_files(path: Path) -> set[str]:
    from swaygen.bounded import read_json

    try:
        return manifest_files(read_json(path))
    except (OSError, ValueError):
        return set()


def manifest_files(manifest: object) -> set[str]:
    """The file names a swaygen manifest names (its own name included): what swaygen wrote in
    that folder. Only plain names count: a hand-edited `../x` never names a file elsewhere."""
    if not isinstance(manifest, dict) or not str(manifest.get("generator", "")).startswith(
        "swaygen"
    ):
        return set()
    names = {"manifest.json"}
    variants = manifest.get("variants")
    for v in variants if isinstance(variants, list) else []:
        files = v.get("files") if isinstance(v, dict) else None
        for entry in files.values() if isinstance(files, dict) else []:
            for name in entry.values() if isinstance(entry, dict) else [entry]:
                if isinstance(name, str) and plain_name(name):
                    names.add(name)
    return names


def plain_name(name: str) -> bool:
    """A file name alone: no folder, no `..`, not absolute (on POSIX or Windows)."""
    return bool(name) and name not in (".", "..") and not any(c in name for c in "/\\:\0")


def _link_or_copy(src: Path, dst: Path) -> None:
    """Hard link (same inode, same mtime); a copy with the same mtime where links fail."""
    if src.is_symlink():
        os.symlink(os.readlink(src), dst)
        return
    try:
        os.link(src, dst)
    except OSError:
        shutil.copy2(src, dst)


def clean_leftovers(
    folder: Path, owned: Iterable[str] = (), owned_in: dict[str, set[str]] | None = None
) -> list[Path]:
    """Remove the temp files and stage folders killed builds left directly in `folder`.
    `owned`: names of files swaygen writes there; `owned_in`: the same for its subfolders (what a
    stage folder for that subfolder may hold that is swaygen's)."""
    removed = []
    if not folder.is_dir():
        return removed
    owned = set(owned)
    for entry in sorted(folder.iterdir()):
        if not is_leftover(entry, owned):
            continue
        stage = _STAGE_DIR.match(entry.name)
        if stage and entry.is_dir() and not entry.is_symlink():
            name = stage.group(1)
            recover_stage(entry, folder / name, (owned_in or {}).get(name, set()))
        else:
            entry.unlink(missing_ok=True)
        removed.append(entry)
    return removed


@contextlib.contextmanager
def folder_lock(out_dir: Path | str, waiting: Callable[[], None] | None = None) -> Iterator[bool]:
    """An exclusive flock on the output folder itself (or, before the first build made it, on
    its nearest existing parent): no lock file, so a failed build writes nothing. A build holds
    it from start to end (`build.build`), and so does a save of validation results into its
    cache (`BuildCache.save_merged`). Yields whether the lock is held: False where there is no
    flock (not POSIX) or the folder cannot be opened. `waiting` is called once, before waiting,
    when another process holds the lock (so that a build can say why it does nothing)."""
    try:
        import fcntl
    except ImportError:  # not POSIX: builds of one folder must not overlap
        yield False
        return
    folder = Path(out_dir).absolute()
    while not folder.is_dir() and folder != folder.parent:
        folder = folder.parent
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        yield False  # an unusable folder: the build reports why it cannot write
        return
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            if waiting is not None:
                waiting()
            fcntl.flock(fd, fcntl.LOCK_EX)
        yield True
    finally:
        os.close(fd)  # releases the lock
