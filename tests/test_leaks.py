"""Nothing outside the project is read because a file in it says so (issue 28): a symlinked
source found by scanning a folder, and a hand-edited manifest naming `../../../token` or an
absolute path for `swaygen validate`. Before, each printed the outside file's first line (a
diagnostic quoting the source; naga's parse error quoting its first token)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import swaygen

ROOT = Path(__file__).resolve().parent.parent
SECRET = "SECRET-TOKEN-4f2a9c"


def _swaygen(cwd: Path, *args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(Path(swaygen.__file__).resolve().parents[1])}
    return subprocess.run(
        [sys.executable, "-m", "swaygen", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=300,
        env=env,
    )


def test_a_scanned_source_linking_outside_its_folder_is_not_read(tmp_path):
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "credentials").write_text(f"{SECRET} effect\n")
    project = tmp_path / "project"
    (project / "spec").mkdir(parents=True)
    (project / "spec" / "leak.sway").symlink_to(outside / "credentials")
    for name in ("leak.sway", "inner.sway"):  # the default spec/; then a link to ../x.sway
        if name == "inner.sway":
            (project / "spec" / name).symlink_to("../shared.sway")
        proc = _swaygen(project, "build", "--no-validate", "-o", "out")
        assert proc.returncode == 2, proc.stdout + proc.stderr
        assert SECRET not in proc.stdout + proc.stderr
        links = sorted(p.name for p in (project / "spec").iterdir())
        assert proc.stderr.splitlines() == [  # each of them named, not only the first
            line
            for link in links
            for line in (
                f"error: spec/{link} links to a file outside spec: not read",
                "  = hint: name it on the command line to build it",
            )
        ]
    assert links == ["inner.sway", "leak.sway"]
    # inside the folder, a link is a source as before
    (project / "spec" / "leak.sway").unlink()
    (project / "spec" / "inner.sway").unlink()
    (project / "spec" / "real").mkdir()
    (project / "spec" / "real" / "edit.sway").write_text(
        (ROOT / "spec" / "thesis" / "wind.sway").read_text()
    )
    (project / "spec" / "edit.sway").symlink_to("real/edit.sway")
    proc = _swaygen(project, "build", "--no-validate", "-o", "out", "spec")
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_validate_reads_no_file_a_manifest_names_outside_its_folder(tmp_path):
    (tmp_path / "token").write_text(f"{SECRET}\n")
    out = tmp_path / "a" / "b" / "out"
    (out / "leak").mkdir(parents=True)
    for name in ("../../../../token", str(tmp_path / "token"), "/dev/zero"):
        manifest = {
            "generator": "swaygen 0.1",
            "effect": "leak",
            "variants": [{"name": "leak", "files": {"wgsl": name}}],
        }
        (out / "leak" / "manifest.json").write_text(json.dumps(manifest))
        proc = _swaygen(tmp_path, "validate", str(out))
        assert proc.returncode == 2, proc.stdout + proc.stderr
        assert SECRET not in proc.stdout + proc.stderr
        assert proc.stderr.splitlines() == [
            "error: a/b/out/leak/manifest.json is not a usable swaygen manifest: "
            f"variant leak names `{name}`, not a file in its folder",
            "  = hint: rebuild it with `swaygen build`",
        ]


def test_validate_reads_no_file_of_an_effect_folder_that_links_outside_it(tmp_path):
    """Committed output in CI: `out/wind/wind_blend.wgsl -> ~/token` made naga print the
    token as its parse error. Every such file is named and nothing is read; a link to a file
    in the folder, and an effect folder that is itself a link elsewhere, are validated."""
    (tmp_path / "token").write_text(f"{SECRET}\n")
    spec = ROOT / "spec" / "thesis" / "wind.sway"
    built = _swaygen(tmp_path, "build", str(spec), "-o", "out", "-t", "wgsl", "--no-validate")
    assert built.returncode == 0, built.stderr
    folder = tmp_path / "out" / "wind"
    for name in ("wind_blend.wgsl", "wind_discard.wgsl"):
        (folder / name).unlink()
        (folder / name).symlink_to(tmp_path / "token")
    proc = _swaygen(tmp_path, "validate", "out")
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert SECRET not in proc.stdout + proc.stderr
    assert proc.stderr.splitlines() == [
        line
        for name in ("wind_blend.wgsl", "wind_discard.wgsl")
        for line in (
            f"error: out/wind/{name} links to a file outside out/wind: not read",
            "  = hint: swaygen writes regular files; rebuild the folder with `swaygen build`",
        )
    ]
    # links that stay inside: a file to its neighbour's copy, the folder to another place
    built = _swaygen(tmp_path, "build", str(spec), "-o", "real", "-t", "wgsl", "--no-validate")
    assert built.returncode == 0, built.stderr
    os.replace(tmp_path / "real" / "wind" / "wind_blend.wgsl", folder / "blend.wgsl")
    (folder / "wind_blend.wgsl").unlink()
    (folder / "wind_blend.wgsl").symlink_to("blend.wgsl")
    (folder / "wind_discard.wgsl").unlink()
    os.replace(tmp_path / "real" / "wind" / "wind_discard.wgsl", folder / "wind_discard.wgsl")
    (tmp_path / "linked").mkdir()
    (tmp_path / "linked" / "wind").symlink_to(folder)
    (tmp_path / "linked" / "loop").symlink_to(tmp_path / "linked")  # walked once
    for out in ("out", "linked"):
        proc = _swaygen(tmp_path, "validate", out)
        assert proc.returncode == 0, proc.stdout + proc.stderr
        assert proc.stdout.startswith("validation: 2 files, 0 failed"), proc.stdout


def test_control_characters_in_a_source_name_reach_the_terminal_as_escapes(tmp_path):
    """A file named with ESC (a colour change, a cursor move) or a C1 control (CSI, 0x9b)
    is printed as `\\x1b` / `\\x9b`, as git quotes a path: the diagnostic and the summary name
    it, and nothing on stderr is a control character but line breaks."""
    spec = tmp_path / "spec"
    spec.mkdir()
    name = "a\x1b[31mred\x9b2J\x07.sway"
    (spec / name).write_text("effect x { displace = vec3(0, 0, 0) oops }\n")
    proc = _swaygen(tmp_path, "build", "--no-validate")
    assert proc.returncode == 2, proc.stderr
    shown = "spec/a\\x1b[31mred\\x9b2J\\x07.sway"
    assert f"{shown}:1:37: error: unexpected `oops`" in proc.stderr
    assert f"1 source(s) failed: {shown}\n" in proc.stderr
    assert not [c for c in proc.stderr if c not in "\n" and not c.isprintable()]
