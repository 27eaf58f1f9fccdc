"""`swaygen package`'s writer (swaygen.project.packaging) with a package of the test's own: what
it owns, what it keeps, what it refuses; the engines' packages have their own tests."""

from __future__ import annotations

import json
import re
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
