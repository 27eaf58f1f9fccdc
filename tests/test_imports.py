"""The short commands import only what they use (their cost: bench/cold_start.py)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner
from expected import effect_files, engine_files

from bench.cold_start import SOURCE  # the effect whose cost the bench measures
from swaygen.cli import main

ROOT = Path(__file__).resolve().parent.parent
SRC = ROOT / "src"
HEAVY = {"rich", "jinja2", "lark", "numpy", "wgpu", "moderngl"}
# thread pools (and logging with them), ctypes (folder swaps), processes, package metadata
NOT_ON_THE_NO_CHANGE_PATH = {"concurrent", "logging", "ctypes", "subprocess", "email", "zipfile"}

# Runs the command in a fresh interpreter, then writes the top-level packages it imported.
PROBE = """
import json, sys
from swaygen.cli import main
try:
    main(sys.argv[2:], prog_name="swaygen")
except SystemExit as exc:
    code = exc.code
with open(sys.argv[1], "w") as f:
    json.dump({"exit": code, "modules": sorted({m.split(".")[0] for m in sys.modules})}, f)
"""


def _imported(tmp_path: Path, *args: str) -> tuple[int, set[str], str]:
    report = tmp_path / "modules.json"
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(SRC), os.environ.get("PYTHONPATH", "")]),
    }
    proc = subprocess.run(
        [sys.executable, "-c", PROBE, str(report), *args],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    data = json.loads(report.read_text())
    return data["exit"], set(data["modules"]), proc.stdout + proc.stderr


@pytest.mark.parametrize(("args", "allowed"), [(["--help"], set()), (["targets"], {"rich"})])
def test_help_and_targets_import_no_heavy_package(tmp_path, args, allowed):
    code, modules, output = _imported(tmp_path, *args)
    assert code == 0, output
    assert modules & HEAVY == allowed  # `targets` prints a rich table; --help is click's


def test_a_no_change_build_imports_no_parser_template_engine_or_validator(tmp_path):
    spec = tmp_path / "spec"
    spec.mkdir()
    for i in (1, 2, 3):
        (spec / f"e{i}.sway").write_text(SOURCE.format(i=i))
    out = tmp_path / "out"
    first = CliRunner().invoke(main, ["build", "--no-validate", "-o", str(out), str(spec)])
    assert first.exit_code == 0, first.output
    assert (out / "swaygen-unity").is_dir()  # the engine files a no-change build keeps too
    code, modules, output = _imported(tmp_path, "build", "--no-validate", "-o", "out", "spec")
    assert code == 0, output
    files = 3 * effect_files(2) + engine_files()
    assert (
        f"built 3 effect(s), 6 variant(s), {files} file(s) (0 written, {files} unchanged, "
        "0 removed, 3 source(s) unchanged)" in output
    )
    # the standard library is found without the parser, the Unity driver is not made again,
    # and its two lines of plain text are printed without rich
    assert modules & HEAVY == set()
    # nor the parts of the standard library only validation, codegen or a write needs
    assert modules & NOT_ON_THE_NO_CHANGE_PATH == set()


@pytest.mark.parametrize(
    ("text", "kwargs"),
    [
        ("built 3 effect(s), 6 variant(s), 59 file(s) (0 written, 59 unchanged) in 0.01 s", {}),
        ("total 0.09 s", {}),
        ("out/e1/e1.wgsl " * 30, {"markup": False, "highlight": False, "soft_wrap": True}),
        ("stale: out/[x]/a.wgsl", {"markup": False}),
        ("a [bold]b[/bold]", {}),  # markup: rich's own print
        ("tab\there", {"markup": False}),  # expanded by rich
    ],
)
@pytest.mark.parametrize("stream", ["out", "err"])
def test_a_line_printed_without_rich_is_what_rich_prints(capsys, text, kwargs, stream):
    """With the command line's own consoles' options."""
    import io

    from rich.console import Console

    from swaygen import console

    options = object.__getattribute__(getattr(console, stream), "_options")()
    console.LazyConsole(lambda: options).print(text, **kwargs)
    by_rich = io.StringIO()
    rich_options = {k: v for k, v in options.items() if k != "stderr"}
    Console(file=by_rich, **rich_options).print(text, **kwargs)
    assert getattr(capsys.readouterr(), stream) == by_rich.getvalue()


def test_generating_the_shipped_specs_imports_no_numpy(tmp_path):
    """Codegen folds builtin calls of constants; those it folds in the shipped specs (floor)
    are folded without NumPy (~85 ms of every build that validates nothing)."""
    code, modules, output = _imported(
        tmp_path, "build", str(ROOT / "spec"), "--no-validate", "-o", str(tmp_path / "out")
    )
    assert code == 0, output
    assert "numpy" not in modules and {"jinja2", "lark"} <= modules


@pytest.mark.parametrize("name", ["floor", "fract", "abs", "sqrt"])
def test_folds_without_numpy_are_numpys_to_the_bit(name):
    import numpy as np

    from swaygen.ir.builtins import _EXACT, BUILTINS
    from swaygen.ir.types import FLOAT, VEC3

    rng = np.random.default_rng(9)
    values = np.concatenate(
        [rng.normal(0, 10, 500), rng.normal(0, 1e9, 100), [0.5, -0.5, 2.5, -1e-300, 1e300]]
    )
    if name == "sqrt":
        values = np.abs(values)
    spec = BUILTINS[name]
    for x in values.tolist():
        assert spec.fold(FLOAT, [x]) == spec.np_fn(np.float64(x)), (name, x)
        assert (
            np.float64(spec.fold(FLOAT, [x])).tobytes()
            == np.float64(spec.np_fn(np.float64(x))).tobytes()
        )
    # zero, -0.0, infinities and NaN still go through NumPy (it keeps -0.0's sign)
    with np.errstate(all="ignore"):
        numpys = tuple(float(v) for v in spec.np_fn(np.array([-0.0, np.inf, 1.0])))
    assert str(BUILTINS[name].fold(VEC3, [(-0.0, float("inf"), 1.0)])) == str(numpys)
    assert name in _EXACT
