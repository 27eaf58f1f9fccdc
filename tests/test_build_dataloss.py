"""The build step's outputs never cost the user data nor pass stale output for fresh (issue 28,
"Data loss" and "Stale output reported fresh / half-written"): the files a build writes beside
its output (`--depfile`, `--format-output`, `--list-file`), the effect folders it replaces (their
mode, group, extended attributes, a user's folders in them, a symlinked one), the names it gives
them (on every disk), merges of shards and caches that no longer say what was built.

Kills are real: a child process that SIGKILLs itself at the step named (`_killed_build`)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from swaygen.project import fileio

WATER = "effect water {\n  param k: float = 1 in [0.5, 2]\n  displace = world * k\n}\n"
WATER2 = WATER.replace("world * k", "world * k * 2.0")
NO_GODOT = ("--godot-engine", "off")


def _swaygen(*args: str, cwd: Path, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "swaygen", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=300,
        **kwargs,
    )


# A build that kills itself (SIGKILL: no clean-up runs) at a step of writing its output.
_KILLER = """
import os, signal, sys
from swaygen.project import fileio
from swaygen.cli import main
when, args = sys.argv[1], sys.argv[2:]
real_exchange, real_replace = fileio.exchange, os.replace

def die():
    os.kill(os.getpid(), signal.SIGKILL)

def exchange(a, b):
    if ".probe" in str(a):  # the probe of whether the file system can swap: not a commit
        return real_exchange(a, b)
    if when == "before swap":
        die()
    done = real_exchange(a, b)
    if when == "after swap":
        die()
    return done

replaced = []
def replace(a, b, **kw):  # a rename of a staged file onto its name in the effect folder
    real_replace(a, b, **kw)
    if when == "mid commit" and f"/{os.environ['KILL_IN']}/" in str(b):
        replaced.append(b)
        if len(replaced) == 3:
            die()

fileio.exchange = exchange
os.replace = replace
main(args)
"""


def _killed_build(when: str, *args: str, cwd: Path, folder: str = "water") -> int:
    """`when`: "before swap", "after swap" (of an effect folder), or "mid commit": after the
    third file renamed into `out/<folder>/`."""
    proc = subprocess.run(
        [sys.executable, "-c", _KILLER, when, *args],
        cwd=cwd,
        capture_output=True,
        timeout=300,
        env={**os.environ, "KILL_IN": folder},
    )
    return proc.returncode


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {
        p.relative_to(folder).as_posix(): p.read_bytes()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def _leftovers(*folders: Path) -> list[str]:
    return sorted(
        p.name
        for f in folders
        for p in f.rglob("*")
        if ".swaygen-" in p.name and p.suffix != ".json"
    )


# ---- a kill around the folder swap, sources kept beside or in their effect folder ----


@pytest.mark.parametrize("layout", ["beside", "under"])
@pytest.mark.parametrize("when", ["before swap", "after swap"])
def test_a_kill_around_the_swap_with_sources_in_the_output_folder_is_repaired(
    tmp_path, layout, when
):
    """`swaygen build fx -o fx` with `fx/water.sway` (beside its folder) or `fx/water/water.sway`
    (in it: the stage folder then holds a link to the source). The next build repairs the kill
    and builds the one source once (before: the stage's copy of the source was built too, as a
    second `water`, and the build failed once)."""
    if not fileio._exchange_supported(tmp_path):
        pytest.skip("this file system cannot swap folders (renameat2 RENAME_EXCHANGE)")
    fx = tmp_path / "fx"
    src = fx / "water.sway" if layout == "beside" else fx / "water" / "water.sway"
    src.parent.mkdir(parents=True)
    src.write_text(WATER)
    args = ("build", "fx", "-o", "fx", "--no-validate")
    assert _swaygen(*args, cwd=tmp_path).returncode == 0
    src.write_text(WATER2)
    assert _killed_build(when, *args, cwd=tmp_path) == -9
    assert any(p.name.endswith(".stage") for p in fx.iterdir())  # the kill left a stage
    again = _swaygen(*args, cwd=tmp_path)
    assert again.returncode == 0, again.stderr
    assert "built 1 effect(s), 2 variant(s)" in again.stdout
    assert _leftovers(fx) == []
    assert src.read_text() == WATER2
    assert b"* 2.0" in (fx / "water" / "water_blend.wgsl").read_bytes()
    assert _swaygen("build", "fx", "-o", "fx", "--check", cwd=tmp_path).returncode == 0


# ---- a cache that no longer says what was built ----


@pytest.mark.parametrize("deps", ["empty", "another file"])
def test_a_cache_entry_that_does_not_hash_its_source_is_never_fresh(project, deps):
    """A cache entry whose `deps` are emptied (or name only some other file) matches any
    source: an edited source was reported unchanged and its old output kept."""
    import json

    from swaygen.project.cache import dep_digest

    assert _swaygen("build", "--no-validate", cwd=project).returncode == 0
    cache = project / "out" / ".swaygen-cache.json"
    data = json.loads(cache.read_text())
    (entry,) = data["sources"].values()
    other = project / "other.txt"  # unchanged since: its digest matches
    other.write_text("x")
    entry["deps"] = {} if deps == "empty" else {str(other): dep_digest(str(other))}
    cache.write_text(json.dumps(data))
    (project / "spec" / "grass.sway").write_text(
        (project / "spec" / "grass.sway").read_text().replace("sin(time)", "cos(time)")
    )
    again = _swaygen("build", "--no-validate", cwd=project)
    assert again.returncode == 0, again.stderr
    assert "source(s) unchanged" not in again.stdout
    assert b"cos(" in (project / "out" / "grass" / "grass_blend_p1.wgsl").read_bytes()
    third = _swaygen("build", "--no-validate", cwd=project)  # and the repaired entry is fresh
    assert "(0 written, 36 unchanged, 0 removed, 1 source(s) unchanged)" in third.stdout


# ---- the files a build writes beside its output ----

SIDE = {"--depfile": (), "--list-file": (), "--format-output": ("--format", "json")}


@pytest.mark.parametrize("option", SIDE)
@pytest.mark.parametrize("name", ["spec/grass.sway", "named.sway", "link.sway", "lib/up.sway"])
def test_a_side_file_naming_a_source_is_refused_before_the_build(project, option, name):
    """A source (in a named folder, named on the command line, through a link, in an `-I`
    folder) is never overwritten by the depfile, the list or the report: one line, exit 2,
    nothing built. (Before: the build wrote over the source.)"""
    (project / "named.sway").write_text(WATER)
    (project / "link.sway").symlink_to("spec/grass.sway")
    (project / "lib").mkdir()
    (project / "lib" / "up.sway").write_text("term up(k: float) -> vec3 { vec3(0, k, 0) }\n")
    before = {p: p.read_bytes() for p in [*project.rglob("*.sway")] if not p.is_symlink()}
    run = _swaygen(
        "build",
        "spec",
        "named.sway",
        "-I",
        "lib",
        "--no-validate",
        option,
        name,
        *SIDE[option],
        cwd=project,
    )
    assert run.returncode == 2, run.stdout + run.stderr
    assert run.stderr.startswith(f"error: {option} {name} is "), run.stderr
    assert run.stderr.endswith(": not overwriting it (name another file)\n"), run.stderr
    assert len(run.stderr.splitlines()) == 1
    assert {p: p.read_bytes() for p in before} == before
    assert not (project / "out").exists()


@pytest.mark.parametrize("option", SIDE)
@pytest.mark.parametrize(
    "name", ["out/grass/manifest.json", "out/grass/grass.shader", "out/.swaygen-cache.json"]
)
def test_a_side_file_naming_an_output_is_refused(project, option, name):
    """One of the build's outputs (or its cache) is not replaced by the depfile, the list or
    the report, which would leave `--check` saying "up to date" of output it overwrote."""
    assert _swaygen("build", "--no-validate", cwd=project).returncode == 0
    before = _snapshot(project / "out")
    run = _swaygen("build", "--no-validate", option, name, *SIDE[option], cwd=project)
    assert run.returncode == 2, run.stdout + run.stderr
    assert f"error: {option} {name} is " in run.stderr, run.stderr
    assert _snapshot(project / "out") == before
    assert _swaygen("build", "--check", cwd=project).returncode == 0


def _json_document(text: str) -> list:
    import json

    return json.loads(text)


def test_a_report_to_a_fifo_through_a_symlink_is_written_into_the_fifo(project):
    """`--format-output` naming a symlink to a FIFO writes into the FIFO (a reader gets the
    document) and the link stays a link (before: a regular file replaced the link)."""
    import threading

    os.mkfifo(project / "fifo")
    (project / "link.json").symlink_to("fifo")
    got = []
    reader = threading.Thread(target=lambda: got.append((project / "fifo").read_text()))
    reader.start()
    run = _swaygen(
        "build", "--no-validate", "--format", "json", "--format-output", "link.json", cwd=project
    )
    if reader.is_alive():  # the build failed before it opened the FIFO: let the reader go
        with open(project / "fifo", "w"):
            pass
    reader.join(30)
    assert run.returncode == 0, run.stderr
    assert (project / "link.json").is_symlink()
    assert _json_document(got[0]) == []


def test_a_report_to_a_pipe_s_fd_path_goes_down_the_pipe(project):
    """`--format-output >(cat > f.json)`: the shell passes `/dev/fd/63`, a pipe; it is opened
    and written (before: "cannot write /dev/fd/63", as a temp file cannot be made there)."""
    r, w = os.pipe()
    run = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "swaygen",
            "build",
            "--no-validate",
            "--format",
            "json",
            "--format-output",
            f"/dev/fd/{w}",
        ],
        cwd=project,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        pass_fds=[w],
        text=True,
    )
    os.close(w)
    with os.fdopen(r) as pipe:
        document = pipe.read()
    _out, err = run.communicate(timeout=300)
    assert run.returncode == 0, err
    assert _json_document(document) == []


@pytest.mark.parametrize("stdout", ["pipe", "file"])
def test_a_report_to_a_link_to_stdout_goes_to_stdout(project, stdout):
    """`--format-output` naming a link to `/proc/self/fd/1` (which `/dev/stdout` is): the
    document goes to standard output, after what the build printed, and the link stays (as
    root in a private /dev, `/dev/stdout` was replaced by a regular file). Tested through a
    link of the test's own, never the machine's /dev/stdout."""
    (project / "stdout").symlink_to("/proc/self/fd/1")
    args = [
        sys.executable,
        "-m",
        "swaygen",
        "build",
        "--no-validate",
        "--format",
        "json",
        "--format-output",
        "stdout",
    ]
    if stdout == "pipe":
        text = subprocess.run(args, cwd=project, capture_output=True, text=True, timeout=300).stdout
    else:
        with open(project / "log.txt", "w") as log:
            subprocess.run(args, cwd=project, stdout=log, timeout=300)
        text = (project / "log.txt").read_text()
    assert (project / "stdout").is_symlink()
    head, sep, document = text.partition("[]")
    assert "built 1 effect(s)" in head and sep, text
    assert "total" in head  # the build's last line comes before the document
    assert document == "\n"


def test_a_report_to_a_symlink_to_a_file_replaces_the_file_and_keeps_the_link(project):
    (project / "reports").mkdir()
    (project / "reports" / "r.json").write_text("old")
    (project / "r.json").symlink_to("reports/r.json")
    run = _swaygen(
        "build", "--no-validate", "--format", "json", "--format-output", "r.json", cwd=project
    )
    assert run.returncode == 0, run.stderr
    assert os.readlink(project / "r.json") == "reports/r.json"
    assert _json_document((project / "reports" / "r.json").read_text()) == []


# ---- names a Windows or macOS checkout cannot hold ----


@pytest.mark.parametrize("there", ["effect", "user's folder"])
def test_an_effect_differing_only_in_case_from_what_out_holds_is_refused(project, there):
    """`grass` built into an out/ that holds `Grass` (another build's effect, or a user's
    folder): on a case-insensitive disk they are one folder, and one build overwrote the
    other's files. Refused on every disk, so a repository builds alike on Linux, macOS and
    Windows."""
    (project / "upper").mkdir()
    (project / "upper" / "upper.sway").write_text(
        (project / "spec" / "grass.sway").read_text().replace("effect grass", "effect Grass")
    )
    if there == "effect":
        assert _swaygen("build", "upper", "--no-validate", cwd=project).returncode == 0
    else:
        (project / "out" / "Grass").mkdir(parents=True)
        (project / "out" / "Grass" / "notes.txt").write_text("mine")
    before = _snapshot(project / "out" / "Grass")
    run = _swaygen("build", "--no-validate", cwd=project)
    assert run.returncode == 2
    assert (
        "spec/grass.sway:2:1: error: effect `grass` differs only in case from out/Grass\n"
    ) in run.stderr, run.stderr
    assert "remove out/Grass or rename the effect" in run.stderr
    assert not (project / "out" / "grass").exists()
    assert _snapshot(project / "out" / "Grass") == before


# ---- what a replaced effect folder keeps ----


def _rebuild_changed(project: Path, *args: str) -> subprocess.CompletedProcess:
    """Edit spec/grass.sway (so its folder is replaced) and build."""
    src = project / "spec" / "grass.sway"
    text = src.read_text()
    src.write_text(
        text.replace("sin(time)", "cos(time)")
        if "sin" in text
        else text.replace("cos(time)", "sin(time)")
    )
    return _swaygen("build", "--no-validate", *args, cwd=project)


def test_a_rebuild_keeps_the_effect_folders_mode_group_owner_and_xattrs(project):
    """A team's folder (setgid 2750, its group, an extended attribute such as an ACL or a tag)
    stays so after a rebuild swaps in the new set (before: the new folder had the build's
    umask, group and no attribute). Owner: only root can give a folder another owner, so that
    part runs as root only; the group part needs root or a second group of this user."""
    assert _swaygen("build", "--no-validate", cwd=project).returncode == 0
    folder = project / "out" / "grass"
    root = os.geteuid() == 0
    others = [g for g in os.getgroups() if g != os.getegid()]
    owner = (1234, 4321) if root else (os.geteuid(), others[0] if others else os.getegid())
    os.chown(folder, *owner)
    os.chmod(folder, 0o2750)
    try:
        os.setxattr(folder, "user.team", b"fx")
        xattrs = True
    except OSError:  # a file system without user attributes
        xattrs = False
    inode = folder.stat().st_ino
    run = _rebuild_changed(project)
    assert run.returncode == 0, run.stderr
    st = folder.stat()
    assert st.st_ino != inode  # the new set was swapped in (not written in place)
    assert oct(st.st_mode & 0o7777) == oct(0o2750)
    assert (st.st_uid, st.st_gid) == owner
    if xattrs:
        assert os.getxattr(folder, "user.team") == b"fx"
    if not root and not others:
        pytest.skip("the owner and group parts need root or a second group (checked: mode, xattr)")


def _unmovable(folder: Path) -> None:
    """Make `folder` one this process cannot move (as another user's would be): immutable as
    root (root may move any folder), not writable otherwise."""
    if os.geteuid() == 0:
        subprocess.run(["chattr", "+i", str(folder)], check=True)
    else:
        folder.chmod(0o555)


def _movable_again(top: Path) -> None:
    if os.geteuid() == 0:
        subprocess.run(["chattr", "-R", "-i", str(top)], capture_output=True)
    for p in top.rglob("*"):
        if p.is_dir() and not p.is_symlink():
            p.chmod(0o755)


def test_a_users_folder_that_cannot_be_moved_keeps_its_place(project):
    """`out/grass/private/` that this build cannot move (another user's; here immutable or not
    writable): the folder is written in place and the user's folder stays where it was (before:
    the swap went ahead, the folder could not be moved back and stayed hidden in the stage,
    and the build reported a failure while the output had been replaced)."""
    assert _swaygen("build", "--no-validate", cwd=project).returncode == 0
    private = project / "out" / "grass" / "private"
    private.mkdir()
    (private / "notes.txt").write_text("mine")
    _unmovable(private)
    try:
        run = _rebuild_changed(project)
        assert run.returncode == 0, run.stderr
        assert (private / "notes.txt").read_text() == "mine"
        assert b"cos(" in (project / "out" / "grass" / "grass_blend_p1.wgsl").read_bytes()
        assert _leftovers(project / "out") == []
        assert _swaygen("build", "--check", cwd=project).returncode == 0
    finally:
        _movable_again(project)


# ---- a symlinked effect folder ----


def _linked_project(project: Path) -> tuple[Path, Path]:
    """out/grass is a link to elsewhere/grass (built there once)."""
    assert _swaygen("build", "--no-validate", cwd=project).returncode == 0
    target = project / "elsewhere" / "grass"
    target.parent.mkdir()
    (project / "out" / "grass").rename(target)
    (project / "out" / "grass").symlink_to("../elsewhere/grass")
    assert _swaygen("build", "--check", cwd=project).returncode == 0
    return project / "out" / "grass", target


@pytest.mark.parametrize("when", ["mid commit", "after swap"])
def test_a_kill_while_a_symlinked_folder_is_replaced_leaves_a_complete_set(project, when):
    """The folder a link names is swapped like any other (the link stays): a kill leaves the
    old or the new set, and the next build removes the stage beside it (before: its files were
    renamed one by one, and a kill in between left old and new files mixed)."""
    if not fileio._exchange_supported(project):
        pytest.skip("this file system cannot swap folders (renameat2 RENAME_EXCHANGE)")
    link, target = _linked_project(project)
    old = _snapshot(target)
    src = project / "spec" / "grass.sway"
    src.write_text(src.read_text().replace("sin(time)", "cos(time)"))
    assert _killed_build(when, "build", "--no-validate", cwd=project, folder="grass") in (0, -9)
    seen = _snapshot(target)
    src.write_text(src.read_text())
    ref = project / "ref"
    (ref / "spec").mkdir(parents=True)
    (ref / "spec" / "grass.sway").write_text(src.read_text())
    assert _swaygen("build", "--no-validate", cwd=ref).returncode == 0
    new = _snapshot(ref / "out" / "grass")
    strip = lambda files: {k: v for k, v in files.items() if k != "manifest.json"}  # noqa: E731
    assert strip(seen) in (strip(old), strip(new)), sorted(
        k for k in set(seen) | set(new) if seen.get(k) != new.get(k) and seen.get(k) != old.get(k)
    )
    run = _swaygen("build", "--no-validate", cwd=project)
    assert run.returncode == 0, run.stderr
    assert link.is_symlink()
    assert strip(_snapshot(target)) == strip(new)
    assert _leftovers(project / "out", project / "elsewhere") == []


def test_a_deleted_source_whose_folder_is_a_symlink_has_its_output_removed(project):
    """`--check` says the output of a deleted source is stale, and a build removes the files
    swaygen wrote in the linked folder (a user's stay; so does the link). Before: a symlinked
    folder was never pruned, and `--check` said "up to date"."""
    link, target = _linked_project(project)
    (target / "notes.txt").write_text("mine")
    (project / "spec" / "grass.sway").unlink()
    (project / "spec" / "water.sway").write_text(WATER)  # the build has a source left
    check = _swaygen("build", "--check", cwd=project)
    assert check.returncode == 1, check.stdout
    stale = [line for line in check.stdout.splitlines() if "grass/" in line]
    assert len(stale) == len(_snapshot(target)) - 1, check.stdout  # all but notes.txt
    run = _swaygen("build", "--no-validate", cwd=project)
    assert run.returncode == 0, run.stderr
    assert link.is_symlink()
    assert sorted(p.name for p in target.iterdir()) == ["notes.txt"]
    assert _swaygen("build", "--check", cwd=project).returncode == 0
