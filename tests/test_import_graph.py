"""bench/import_graph.py's counts, held: no import cycle and no import from a lower layer up
to a higher one anywhere in src/ (the build step, swaygen.project and the modules it moved
down, also on its own)."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = ROOT / "bench" / "import_graph.py"
BUILD_STEP = [
    "swaygen.project",
    "swaygen.version",
    "swaygen.hashes",
    "swaygen.bounded",
    "swaygen.variant_filter",
    "swaygen.validate.sourcemap",
    "swaygen.ir.names",
]


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, str(SCRIPT), *args], capture_output=True, text=True, timeout=120
    )


def test_no_import_cycle_and_no_import_up_a_layer_in_src():
    proc = _run()
    assert proc.returncode == 0, proc.stdout
    assert proc.stdout.startswith("import cycles: 0\n"), proc.stdout
    assert "\nimports up a layer: 0\n" in proc.stdout, proc.stdout
    assert "modules in no layer" not in proc.stdout, proc.stdout


def test_the_build_step_imports_nothing_from_a_higher_layer():
    proc = _run("--only", *BUILD_STEP)
    assert proc.returncode == 0, proc.stdout
    assert proc.stdout.startswith("import cycles: 0\nimports up a layer: 0\n"), proc.stdout


def test_no_module_is_over_500_lines():
    """The structure's rule: a module that grows over 500 lines is split (as targets/unity's
    Slang check was: its Unity macro tables are predefined.py)."""
    proc = _run()
    sizes = [
        (int(m.group(1)), m.group(2))
        for m in re.finditer(r"^\s+(\d+)\s+(swaygen/\S+\.py)$", proc.stdout, re.M)
    ]
    assert sizes, proc.stdout
    lines, module = max(sizes)
    assert lines <= 500, f"{module}: {lines} lines"
