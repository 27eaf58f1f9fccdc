"""`swaygen package`'s writer (swaygen.project.packaging) with a package of the test's own: what
it owns, what it keeps, what it refuses; the engines' packages have their own tests."""

from __future__ import annotations

import json
import os
import re
import signal
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from swaygen.back.package import BuiltEffect, EnginePackage
from swaygen.cli import main
from swaygen.diagnostics import SwayError
from swaygen.project.build import build
from swaygen.project.packaging import RECORD, built_effects, write_package
from swaygen.targets import REGISTRY

ROOT = Path(__file__).resolve().parent.parent


class Listing(EnginePackage):
    """A package of one text file per effect listing its wgsl files, and a fixed readme."""

    name = "listing"
    folder = "pkgs/listing"
    description = "test package"
    targets = ("wgsl",)

    def __init__(self, fail: bool = False):
        self.fail = fail

    def files(self, effects: list[BuiltEffect]) -> dict[str, bytes]:
        if self.fail:
            raise ValueError("this manifest is not usable")
        found = {"README.txt": b"listing\n"}
        for e in effects:
            found[f"effects/{e.name}.txt"] = "\n".join(e.files_of("wgsl")).encode()
        return found


@pytest.fixture(scope="module")
def built(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("build") / "out"
    sources = [ROOT / "spec/thesis/wind.sway", ROOT / "spec/thesis/touch.sway"]
    build(sources, out, targets=["wgsl", "glsl100"])
    return out


def test_writes_the_files_and_a_record_then_nothing(built, tmp_path):
    effects = built_effects(built)
    first = write_package(Listing(), effects, tmp_path)
    folder = tmp_path / "pkgs/listing"
    assert sorted(p.relative_to(folder).as_posix() for p in first.written) == [
        "README.txt",
        "effects/touch.txt",
        "effects/wind.txt",
    ]
    assert (folder / "effects/wind.txt").read_text() == "\n".join(
        effects[[e.name for e in effects].index("wind")].files_of("wgsl")
    )
    record = json.loads((folder / RECORD).read_text())
    assert record["files"] == ["README.txt", "effects/touch.txt", "effects/wind.txt"]
    mtime = (folder / RECORD).stat().st_mtime_ns
    second = write_package(Listing(), effects, tmp_path)
    assert second.written == [] and second.removed == [] and len(second.unchanged) == 3
    assert (folder / RECORD).stat().st_mtime_ns == mtime


def test_removes_its_stale_files_and_keeps_the_engine_s_and_the_user_s(built, tmp_path):
    effects = built_effects(built)
    write_package(Listing(), effects, tmp_path)
    folder = tmp_path / "pkgs/listing"
    (folder / "effects/touch.txt.meta").write_text("guid: 1\n")  # what Unity adds
    (folder / "mine.txt").write_text("the user's\n")
    wind_only = [e for e in effects if e.name == "wind"]
    change = write_package(Listing(), wind_only, tmp_path)
    assert change.removed == [folder / "effects/touch.txt"]
    assert not (folder / "effects/touch.txt").exists()
    assert (folder / "effects/touch.txt.meta").read_text() == "guid: 1\n"
    assert (folder / "mine.txt").read_text() == "the user's\n"
    assert json.loads((folder / RECORD).read_text())["files"] == [
        "README.txt",
        "effects/wind.txt",
    ]


def test_a_folder_that_is_not_swaygen_s_is_refused_untouched(built, tmp_path):
    folder = tmp_path / "pkgs/listing"
    folder.mkdir(parents=True)
    (folder / "notes.txt").write_text("mine\n")
    with pytest.raises(SwayError, match=r"not empty and was not written by `swaygen package`"):
        write_package(Listing(), built_effects(built), tmp_path)
    assert sorted(p.name for p in folder.iterdir()) == ["notes.txt"]


def test_a_package_that_cannot_be_made_leaves_the_old_one(built, tmp_path):
    effects = built_effects(built)
    write_package(Listing(), effects, tmp_path)
    folder = tmp_path / "pkgs/listing"
    before = {p: p.read_bytes() for p in folder.rglob("*") if p.is_file()}
    with pytest.raises(SwayError, match="cannot make the listing package: this manifest"):
        write_package(Listing(fail=True), [e for e in effects if e.name == "wind"], tmp_path)
    assert {p: p.read_bytes() for p in folder.rglob("*") if p.is_file()} == before


def test_an_effect_without_the_package_s_targets_is_an_error(built, tmp_path):
    class Three(Listing):
        targets = ("three",)

    with pytest.raises(SwayError, match=r"no effect in the build has files of three"):
        write_package(Three(), built_effects(built), tmp_path)
    assert not (tmp_path / "pkgs").exists()


def test_the_command_names_its_engines_and_refuses_others(tmp_path):
    runner = CliRunner()
    help_text = runner.invoke(main, ["package", "--help"]).output
    named = re.search(r"ENGINE: (.+?) \(default", " ".join(help_text.split())).group(1)
    assert sorted(re.split(r", | or ", named)) == sorted(REGISTRY.packages())
    result = runner.invoke(main, ["package", "nosuch", "--from", str(tmp_path)])
    assert result.exit_code == 2
    assert "nosuch (one of" in result.output


def test_without_a_build_it_says_to_build_first(tmp_path):
    result = CliRunner().invoke(main, ["package", "--from", str(tmp_path / "none")])
    assert result.exit_code == 2, result.output
    assert "no build output in" in result.output and "run `swaygen build` first" in result.output


def test_a_folder_in_a_file_s_place_is_an_error_before_anything_is_written(built, tmp_path):
    effects = built_effects(built)
    write_package(Listing(), [e for e in effects if e.name == "wind"], tmp_path)
    folder = tmp_path / "pkgs/listing"
    (folder / "effects/touch.txt").mkdir()  # where the next run's file goes
    before = {p: p.read_bytes() for p in folder.rglob("*") if p.is_file()}
    with pytest.raises(SwayError, match=r"effects/touch.txt: a folder is in its place"):
        write_package(Listing(), effects, tmp_path)
    assert {p: p.read_bytes() for p in folder.rglob("*") if p.is_file()} == before


def test_a_file_that_cannot_be_made_changes_nothing(built, tmp_path):
    class Nested(Listing):
        def files(self, effects):
            return {**super().files(effects), "deeper/file.txt": b"x"}

    effects = built_effects(built)
    write_package(Listing(), effects, tmp_path)
    folder = tmp_path / "pkgs/listing"
    (folder / "deeper").write_text("a file where the package wants a folder\n")
    before = {p: p.read_bytes() for p in folder.rglob("*") if p.is_file()}
    with pytest.raises(SwayError, match=r"cannot write the listing package in .*pkgs/listing"):
        write_package(Nested(), effects, tmp_path)
    assert {p: p.read_bytes() for p in folder.rglob("*") if p.is_file()} == before


def test_the_engine_s_sidecar_of_a_removed_file_goes_with_it(built, tmp_path):
    class WithUid(Listing):
        sidecars = (".uid",)

    effects = built_effects(built)
    write_package(WithUid(), effects, tmp_path)
    folder = tmp_path / "pkgs/listing"
    (folder / "effects/touch.txt.uid").write_text("uid://b1\n")  # what Godot 4.4+ writes
    (folder / "effects/wind.txt.uid").write_text("uid://b2\n")
    write_package(WithUid(), [e for e in effects if e.name == "wind"], tmp_path)
    assert not (folder / "effects/touch.txt.uid").exists()
    assert (folder / "effects/wind.txt.uid").read_text() == "uid://b2\n"


# ---- killed with SIGKILL: the old or the new set, and the next run leaves nothing else --------


class Versioned(Listing):
    """Version 0: README, a file per effect; version 1: another README, no touch, a new folder.
    Godot-style `.uid` sidecars go with a removed file."""

    sidecars = (".uid",)

    def __init__(self, version: int):
        super().__init__()
        self.version = version

    def files(self, effects):
        found = super().files(effects)
        if self.version:
            found = {k: v for k, v in found.items() if "touch" not in k}
            found |= {"README.txt": b"listing, again\n", "deeper/notes.txt": b"new\n"}
        return found


def _tree(folder: Path) -> dict[str, bytes | None]:
    """Every file (its bytes) and folder (None) under `folder`, by POSIX path."""
    return {
        p.relative_to(folder).as_posix() + ("/" if p.is_dir() else ""): (
            None if p.is_dir() else p.read_bytes()
        )
        for p in sorted(folder.rglob("*"))
    }


def _with_users_files(folder: Path) -> None:
    """What a user and the engine keep in the package folder."""
    (folder / "art").mkdir(parents=True)
    (folder / "art/tree.png").write_bytes(b"\x89PNG user's")
    (folder / "empty").mkdir()
    (folder / "mine.txt").write_text("the user's\n")
    (folder / "effects").mkdir(exist_ok=True)
    (folder / "effects/wind.txt.meta").write_text("guid: 2\n")  # Unity's, kept


STEPS = ("_create", "_link_or_copy", "exchange")
OS_STEPS = ("rename", "replace", "unlink", "rmdir")


def _writer_child(effects, dest: Path, version: int, steps: int, acks: int, in_place: bool):
    """A forked child: one write of `Versioned(version)`; before each step that changes the
    disk (a file made or linked, a swap, a rename, an unlink, a folder removed) it writes a
    byte to `steps` and waits for a byte on `acks`."""
    from swaygen.project import fileio, treeswap

    code = 3
    try:

        def hooked(real):
            def step(*args, **kwargs):
                os.write(steps, b"s")
                os.read(acks, 1)
                return real(*args, **kwargs)

            return step

        for name in STEPS:
            setattr(fileio, name, hooked(getattr(fileio, name)))
        for name in OS_STEPS:
            setattr(os, name, hooked(getattr(os, name)))
        if in_place:
            treeswap.can_swap = lambda folder: False
        write_package(Versioned(version), effects, dest)
        code = 0
    finally:
        os._exit(code)


def _killed_write(effects, dest, version, in_place, at: int | None, into: float) -> int:
    """Run the child; kill it at step `at` (after acknowledging it and waiting `into` seconds
    when `into` > 0), or with `at` None let it finish. Returns the steps it took."""
    steps_r, steps_w = os.pipe()
    acks_r, acks_w = os.pipe()
    pid = os.fork()
    if pid == 0:
        _writer_child(effects, dest, version, steps_w, acks_r, in_place)
    os.close(steps_w)
    os.close(acks_r)
    taken = 0
    try:
        while True:
            if not os.read(steps_r, 1):
                break  # the child finished
            taken += 1
            if taken == at:
                if into > 0:
                    os.write(acks_w, b"a")
                    time.sleep(into)
                os.kill(pid, signal.SIGKILL)
                break
            os.write(acks_w, b"a")
        _, status = os.waitpid(pid, 0)
        if at is None:
            assert os.waitstatus_to_exitcode(status) == 0
    finally:
        os.close(steps_r)
        os.close(acks_w)
    return taken


@pytest.mark.parametrize("in_place", [False, True], ids=["swapped", "in place"])
def test_a_kill_at_any_step_leaves_the_old_or_the_new_set_and_the_next_run_nothing_else(
    built, tmp_path, monkeypatch, in_place
):
    """The writer killed with SIGKILL before (and a moment into) each of its steps, turn about
    from version 0 to 1 and back: with the folder swap, the package folder right after the kill
    is exactly the old tree or the new one (a user's files, folders and the engine's files
    included); in place (no swap), a kill may mix them. Either way the next run leaves exactly
    the new tree, and nothing else in the folder or beside it (no stage, no temp file)."""
    from swaygen.project import fileio, treeswap

    if not in_place and not fileio._exchange_supported(tmp_path):
        pytest.skip("this file system cannot swap folders (renameat2 RENAME_EXCHANGE)")
    if in_place:  # every run, the killed ones and the next
        monkeypatch.setattr(treeswap, "can_swap", lambda folder: False)
    effects = built_effects(built)
    written = {}
    for version in (0, 1):  # each version's tree from a clean run over the user's files
        ref = tmp_path / f"ref{version}"
        _with_users_files(ref / "pkgs/listing")
        (ref / "pkgs/listing" / RECORD).write_text(_record_for_nothing())
        write_package(Versioned(version), effects, ref)
        written[version] = _tree(ref / "pkgs/listing")
    assert "effects/touch.txt" in written[0] and "deeper/" in written[1]
    assert "deeper/" not in written[0] and "empty/" in written[1] and "art/tree.png" in written[1]
    uid = {"effects/touch.txt.uid": b"uid://b1\n"}
    settled = {0: {**written[0], **uid}, 1: written[1]}  # once the engine has seen it

    dest = tmp_path / "live"
    folder = dest / "pkgs/listing"
    _with_users_files(folder)
    (folder / RECORD).write_text(_record_for_nothing())

    def run_and_settle(version: int) -> None:
        write_package(Versioned(version), effects, dest)  # a whole run
        assert _tree(folder) == written[version]
        assert sorted(p.name for p in folder.parent.iterdir()) == ["listing"]  # no stage
        if version == 0:
            (folder / "effects/touch.txt.uid").write_bytes(uid["effects/touch.txt.uid"])

    run_and_settle(0)
    counts = [_killed_write(effects, dest, 1, in_place, None, 0)]  # steps of a whole run
    assert _tree(folder) == written[1]
    counts.append(_killed_write(effects, dest, 0, in_place, None, 0))
    assert _tree(folder) == written[0]
    (folder / "effects/touch.txt.uid").write_bytes(uid["effects/touch.txt.uid"])
    assert min(counts) >= 8, counts
    version, kills, swapped = 0, 0, 0
    for at in range(1, max(counts) + 1):
        for into in (0, 0.0002):
            old, version = _tree(folder), 1 - version
            assert old == settled[1 - version]
            _killed_write(effects, dest, version, in_place, at, into)
            kills += 1
            seen = _tree(folder)
            if not in_place:
                assert seen in (old, written[version]), (at, into, version, _diff(seen, old))
                swapped += seen == written[version]
            run_and_settle(version)  # the next run
            assert treeswap.remove_temps(folder) == []
    print(f"{kills} kills at {counts} steps; {swapped} after the swap")
    assert kills == 2 * max(counts)
    if not in_place:
        assert 0 < swapped < kills  # kills landed before the swap and after it


def _diff(seen: dict, old: dict) -> dict:
    return {k: "only now" if k not in old else "only before" for k in set(seen) ^ set(old)}


def _record_for_nothing() -> str:
    """The record of a package that wrote nothing yet: the folder is swaygen's to fill."""
    return json.dumps({"package": "listing", "generator": "swaygen", "files": []}) + "\n"


def test_a_file_made_while_the_new_tree_is_staged_is_kept(built, tmp_path, monkeypatch):
    """A user's file (and a folder of theirs) created in the package folder after the stage was
    made, just before the swap, is moved into the new tree, not dropped with the old one; so is
    a user's file that a tool replaced by a rename meanwhile (Unity does that to .meta files)."""
    from swaygen.project import fileio

    if not fileio._exchange_supported(tmp_path):
        pytest.skip("this file system cannot swap folders (renameat2 RENAME_EXCHANGE)")
    effects = built_effects(built)
    folder = tmp_path / "pkgs/listing"
    _with_users_files(folder)
    (folder / RECORD).write_text(_record_for_nothing())
    write_package(Versioned(0), effects, tmp_path)
    real = fileio.exchange

    def user_meanwhile(a, b):
        (folder / "late").mkdir()
        (folder / "late/new.txt").write_text("made meanwhile\n")
        (folder / "effects/wind.txt.meta.tmp").write_text("guid: 3\n")
        os.replace(folder / "effects/wind.txt.meta.tmp", folder / "effects/wind.txt.meta")
        return real(a, b)

    monkeypatch.setattr(fileio, "exchange", user_meanwhile)
    write_package(Versioned(1), effects, tmp_path)
    assert (folder / "late/new.txt").read_text() == "made meanwhile\n"
    assert (folder / "effects/wind.txt.meta").read_text() == "guid: 3\n"
    assert (folder / "deeper/notes.txt").read_text() == "new\n" and not (
        folder / "effects/touch.txt"
    ).exists()
    assert sorted(p.name for p in folder.parent.iterdir()) == ["listing"]
