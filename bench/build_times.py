"""Benchmark: wall time of `swaygen build` on the shipped specs, split into codegen and validation.

    python bench/build_times.py [--repeat N]

Prints: file and variant counts; warm codegen time per file (parse, check, lower, render; median
of N in-process runs); a cold `swaygen build` in a fresh output folder as a subprocess, with its
codegen and validation parts timed in-process the same way the CLI does them; the subprocess
build without and with the real Godot check (headless Chromium).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    os.chdir(ROOT)
    os.environ["MESA_SHADER_CACHE_DISABLE"] = "true"  # time real compiles, not Mesa's disk cache

    from swaygen.build import build, discover_sources, validation_jobs
    from swaygen.compiler import compile_file
    from swaygen.validate import validate_jobs

    sources = discover_sources(None)
    # Warm codegen: everything from source text to emitted text, in memory.
    compile_file(sources[0])
    runs = []
    n_files = 0
    from swaygen.front.parser import parse

    for _ in range(args.repeat):
        parse.cache_clear()  # each run parses every source (the stdlib once per run, as a build)
        t0 = time.perf_counter()
        n_files = 0
        for src in sources:
            for ce in compile_file(src):
                n_files += sum(len(stages) for cv in ce.variants for stages in cv.files.values())
        runs.append(time.perf_counter() - t0)
    codegen = statistics.median(runs)
    print(f"specs: {len(sources)}, shader files: {n_files} (+ {len(sources)} manifests)")
    print(
        f"codegen warm: {codegen * 1000:.1f} ms total, {codegen / n_files * 1000:.3f} ms per file"
    )

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out"
        t0 = time.perf_counter()
        result = build(out_dir=out)
        t1 = time.perf_counter()
        jobs = validation_jobs(result.manifests)
        results = validate_jobs(jobs, os.cpu_count(), options={"godot_engine": "off"})
        t2 = time.perf_counter()
        variants = result.variant_count
        failed = sum(not r.ok for r in results)
        print(
            f"variants: {variants}, files written: {result.file_count}, failed validation jobs: {failed}"
        )
        print(
            f"in-process build: codegen+write {t1 - t0:.2f} s, "
            f"validation {t2 - t1:.2f} s (without the real Godot check)"
        )
        per_validator: dict[str, float] = {}
        for r in results:
            for c in r.checks:
                per_validator[c.validator] = per_validator.get(c.validator, 0.0) + c.seconds
        for name, secs in sorted(per_validator.items(), key=lambda kv: -kv[1]):
            print(f"  {name:<14} {secs:6.2f} s summed over checks (parallel, so > wall)")

    for godot in ("off", "on"):
        with tempfile.TemporaryDirectory() as tmp:
            cmd = [sys.executable, "-m", "swaygen", "build", "-o", str(Path(tmp) / "out")]
            cmd += ["--godot-engine", godot]
            t0 = time.perf_counter()
            proc = subprocess.run(cmd, capture_output=True, text=True)
            wall = time.perf_counter() - t0
            print(
                f"`swaygen build --godot-engine {godot}` (fresh out/, subprocess, incl. "
                f"interpreter start): {wall:.2f} s wall, exit {proc.returncode}"
            )
            if godot == "on" and proc.returncode:
                print("  (the real Godot check needs Chromium and the web export: see README)")
            t0 = time.perf_counter()
            proc = subprocess.run(cmd, capture_output=True, text=True)
            print(
                f"`swaygen build` again (no change): {time.perf_counter() - t0:.2f} s wall, "
                f"exit {proc.returncode}"
            )


if __name__ == "__main__":
    main()
