"""Benchmark: what the short commands cost a fresh process, and what they import.

    python bench/cold_start.py [--repeat N] [--sources 100] [--validated M] [--no-pyc]

Prints, for `python -c pass` (the floor), `swaygen --help`, `swaygen targets` and a no-change
`swaygen build --no-validate` of N generated sources (after one build of them), the CPU time
(user + system, `resource.getrusage(RUSAGE_CHILDREN)`) and the wall time of the subprocess,
medians of --repeat runs, and which of the heavy packages (rich, jinja2, lark, numpy, wgpu,
moderngl) each imported, from `python -X importtime`, with their cumulative import times.

`--validated M` adds a no-change build with validation of M sources (after one validated
build of them, which costs ~2 s per source here: hence off by default).

The commands run as an installed swaygen does, with its modules' bytecode cached in
`__pycache__` (PYTHONDONTWRITEBYTECODE, which these sessions set, is dropped for them).
`--no-pyc` keeps it set: where no `__pycache__` was written yet, every process then compiles
swaygen's modules again (~0.1 s more for a build); an existing one is still read.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
HEAVY = ("rich", "click", "jinja2", "lark", "numpy", "wgpu", "moderngl")

SOURCE = """import std
effect e{i} {{
  layout thesis
  param stiffness: float = 1 in [0.05, 20]
  input time: float @time
  input wind: vec4 @wind
  displace = wind(wind, stiffness, time) * loose * {i}.0
}}
"""


def run(argv: list[str], cwd: Path) -> tuple[float, float, str]:
    """(CPU s, wall s, stderr) of one subprocess."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(argv, cwd=cwd, capture_output=True, text=True, check=False)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(argv)} failed ({proc.returncode}):\n{proc.stderr[-2000:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return cpu, wall, proc.stderr


def heavy_imports(argv: list[str], cwd: Path) -> str:
    """The heavy top-level packages `argv` imports, with cumulative import time (ms)."""
    _, _, stderr = run([argv[0], "-X", "importtime", *argv[1:]], cwd)
    found = {}
    for line in stderr.splitlines():
        if not line.startswith("import time:"):
            continue
        _self, cumulative, name = (part.strip() for part in line[12:].split("|"))
        if name in HEAVY and cumulative.isdigit():
            found[name] = int(cumulative) / 1000
    return ", ".join(f"{k} {v:.0f} ms" for k, v in found.items()) or "none of them"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--sources", type=int, default=100)
    ap.add_argument("--validated", type=int, default=0, metavar="M")
    ap.add_argument("--no-pyc", action="store_true")
    args = ap.parse_args()
    if not args.no_pyc:
        os.environ.pop("PYTHONDONTWRITEBYTECODE", None)
    env_path = os.environ.get("PYTHONPATH", "")
    os.environ["PYTHONPATH"] = str(ROOT / "src") + (os.pathsep + env_path if env_path else "")
    py = sys.executable
    with tempfile.TemporaryDirectory() as name:
        project = Path(name)
        (project / "spec").mkdir()
        for i in range(1, args.sources + 1):
            (project / "spec" / f"e{i}.sway").write_text(SOURCE.format(i=i))
        run([py, "-m", "swaygen", "build", "--no-validate"], project)  # the first build
        if args.validated:
            (project / "few").mkdir()
            for i in range(1, args.validated + 1):
                (project / "few" / f"e{i}.sway").write_text(SOURCE.format(i=i))
            validated = [py, "-m", "swaygen", "build", "-o", "out-few", "few"]
            run(validated, project)  # the first build, validated
        cases = [
            ("python -c pass", [py, "-c", "pass"]),
            ("swaygen --help", [py, "-m", "swaygen", "--help"]),
            ("swaygen targets", [py, "-m", "swaygen", "targets"]),
            (
                f"no-change build --no-validate, {args.sources} sources",
                [py, "-m", "swaygen", "build", "--no-validate"],
            ),
        ]
        if args.validated:
            cases.append((f"no-change build, validated, {args.validated} sources", validated))
        for label, argv in cases:
            runs = [run(argv, project) for _ in range(args.repeat)]
            cpu = statistics.median(c for c, _, _ in runs)
            wall = statistics.median(w for _, w, _ in runs)
            print(
                f"{label:<44} {cpu:6.3f} s CPU {wall:6.3f} s wall (median of {args.repeat}); "
                f"imports {heavy_imports(argv, project)}"
            )


if __name__ == "__main__":
    main()
