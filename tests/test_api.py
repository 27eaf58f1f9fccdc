"""The Python API as docs/cli.md documents it: `swaygen.build` is the build function however it
is reached (the build step's modules are `swaygen.project.*`), and takes sources as str or
Path."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SPEC = ROOT / "spec" / "foliage.sway"

# Runs in a fresh interpreter (this one has long imported the build step): each line of the
# result is what one step saw.
SCRIPT = """
import json, sys
from pathlib import Path
seen = []
if sys.argv[1] == "from":
    from swaygen import build
    seen.append(type(build).__name__)
    r1 = build([Path("fx")], out_dir="out1")
    seen.append(type(build).__name__)
else:
    import swaygen
    seen.append(type(swaygen.build).__name__)
    r1 = swaygen.build([Path("fx")], out_dir="out1")
    seen.append(type(swaygen.build).__name__)
    import swaygen.project.build as module  # the module that defines it
    seen.append(type(module).__name__)
    seen.append(module.build is swaygen.build)
    build = swaygen.build
r2 = build(["fx"], out_dir="out2")  # a str source
from swaygen import BuildResult
from swaygen.project.result import BuildResult as defined
seen.append(BuildResult is defined)
seen.append([len(r.manifests) for r in (r1, r2)])
seen.append([isinstance(r, BuildResult) for r in (r1, r2)])
print(json.dumps(seen))
"""


def _run(tmp_path: Path, how: str) -> list:
    (tmp_path / "fx").mkdir()
    (tmp_path / "fx" / "foliage.sway").write_bytes(SPEC.read_bytes())
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    proc = subprocess.run(
        [sys.executable, "-c", SCRIPT, how],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


def test_swaygen_build_stays_the_function_after_use(tmp_path):
    seen = _run(tmp_path, "attribute")
    assert seen == ["function", "function", "module", True, True, [1, 1], [True, True]]
    assert (tmp_path / "out2" / "foliage" / "manifest.json").is_file()


def test_from_swaygen_import_build_is_the_function(tmp_path):
    seen = _run(tmp_path, "from")
    assert seen == ["function", "function", True, [1, 1], [True, True]]
    manifest = json.loads((tmp_path / "out2" / "foliage" / "manifest.json").read_text())
    assert manifest["effect"] == "foliage"
