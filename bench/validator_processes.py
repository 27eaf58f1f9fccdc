"""Benchmark: how many node and mcs processes a validated build starts, and their CPU time.

    python bench/validator_processes.py [--repeat N] [--baseline SRC]

Runs `swaygen build --no-cache` of the shipped specs into a fresh folder (without the real
Godot check, SWAYGEN_CHROMIUM=/nonexistent) with `node` and `mcs` on PATH replaced by shims
that run the real tool under /usr/bin/time and log each process's user + system CPU. Prints,
per tool, the process count and their total CPU (medians of N builds), and every process of
the last build. --baseline SRC builds with another checkout's sources (e.g. /work/main/src)
first, so both figures share the machine's load.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TOOLS = ("node", "mcs")


def _shims(folder: Path, log: Path) -> None:
    """`node` and `mcs` in `folder` that log `tool user system` per process to `log`."""
    for tool in TOOLS:
        real = shutil.which(tool)
        if real is None:
            sys.exit(f"{tool} is not on PATH: nothing to measure")
        shim = folder / tool
        shim.write_text(
            f'#!/bin/sh\nexec /usr/bin/time -a -o "{log}" -f "{tool} %U %S" "{real}" "$@"\n'
        )
        shim.chmod(0o755)


def _build(src: Path, out: Path, shims: Path, log: Path) -> dict[str, list[float]]:
    log.write_text("")
    env = dict(
        os.environ,
        SWAYGEN_CHROMIUM="/nonexistent",
        PYTHONPATH=str(src),
        PATH=f"{shims}{os.pathsep}{os.environ['PATH']}",
    )
    cmd = [sys.executable, "-m", "swaygen", "build", "--no-cache", "-o", str(out)]
    proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
    if proc.returncode != 0:
        sys.exit(f"build failed (exit {proc.returncode}):\n{proc.stdout}{proc.stderr}")
    per_tool: dict[str, list[float]] = {tool: [] for tool in TOOLS}
    for line in log.read_text().splitlines():
        tool, user, system = line.split()
        per_tool[tool].append(float(user) + float(system))
    return per_tool


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--baseline", type=Path, help="another checkout's src/, built first")
    args = ap.parse_args()
    checkouts = ([("baseline", args.baseline)] if args.baseline else []) + [("this", ROOT / "src")]
    print(
        f"medians of {args.repeat}; load average {os.getloadavg()[0]:.1f}, {os.cpu_count()} cores"
    )
    with tempfile.TemporaryDirectory() as tmp:
        shims, log = Path(tmp) / "shims", Path(tmp) / "log"
        shims.mkdir()
        _shims(shims, log)
        for name, src in checkouts:
            runs = [
                _build(src, Path(tmp) / f"out-{name}-{i}", shims, log) for i in range(args.repeat)
            ]
            for tool in TOOLS:
                counts = {len(r[tool]) for r in runs}
                cpu = statistics.median(sum(r[tool]) for r in runs)
                each = " + ".join(f"{s:.2f}" for s in runs[-1][tool])
                print(
                    f"{name:<8} {tool:<4} {sorted(counts)} process(es), {cpu:.2f} s CPU "
                    f"(last build: {each or 'none'}) ({src})"
                )


if __name__ == "__main__":
    main()
