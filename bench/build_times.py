"""Benchmark: wall time of `swaygen build` on the shipped specs, split into codegen and validation.

    python bench/build_times.py [--repeat N]
    python bench/build_times.py --tree [--repeat N] [--baseline SRC]

Prints: file and variant counts; warm codegen time per file (parse, check, lower, render; median
of N in-process runs); a cold `swaygen build` in a fresh output folder as a subprocess, with its
codegen and validation parts timed in-process the same way the CLI does them; the subprocess
build without and with the real Godot check (headless Chromium).

--tree: wall and CPU time of the whole process tree (getrusage SELF + CHILDREN: swaygen, its
validator processes and workers) of `swaygen build --no-cache` into a fresh folder, medians of N
runs, without the real Godot check (SWAYGEN_CHROMIUM=/nonexistent), for the shipped specs and
for the 256-variant effect bench/shard256.sway, and (`--cases 1024`) for 4 copies of it, each
with its own factor on the displacement (1,024 variants of different code). --baseline SRC runs
the same builds with another checkout's sources (e.g. /work/main/src), interleaved with this
checkout's (A B A B), so both figures share the machine's load.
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
sys.path.insert(0, str(ROOT / "src"))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--tree", action="store_true", help="CPU of the process tree (see above)")
    ap.add_argument("--baseline", type=Path, help="with --tree: another checkout's src/ first")
    ap.add_argument(
        "--cases",
        default="shipped,256",
        help="with --tree: shipped, 256, 1024 (4 effects of 256), comma-separated (default: shipped,256)",
    )
    args = ap.parse_args()
    os.chdir(ROOT)
    if args.tree:
        tree(args.repeat, args.baseline, args.cases.split(","))
        return
    os.environ["MESA_SHADER_CACHE_DISABLE"] = "true"  # time real compiles, not Mesa's disk cache

    from swaygen import validate_jobs
    from swaygen.compiler import compile_file
    from swaygen.project.build import build
    from swaygen.project.jobs import validation_jobs
    from swaygen.project.sources import discover_sources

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
                print(
                    "  (the real Godot check needs Chromium and the web export: see docs/godot.md)"
                )
            t0 = time.perf_counter()
            proc = subprocess.run(cmd, capture_output=True, text=True)
            print(
                f"`swaygen build` again (no change): {time.perf_counter() - t0:.2f} s wall, "
                f"exit {proc.returncode}"
            )


# 2 alpha modes x 8 player counts x 16 shot counts: the most variants an effect may have (the
# effect bench/shard_times.py and tests/test_shard.py build too).
MANY_VARIANTS = ROOT / "bench" / "shard256.sway"


def tree_cpu() -> float:
    """CPU seconds so far (user + system) of this process and every waited-for descendant."""
    return sum(
        r.ru_utime + r.ru_stime
        for r in (
            resource.getrusage(resource.RUSAGE_SELF),
            resource.getrusage(resource.RUSAGE_CHILDREN),
        )
    )


def tree_run(cmd: list[str], env: dict[str, str] | None = None) -> tuple[float, float, int]:
    """Wall and CPU seconds of running `cmd` (its whole process tree), and its exit code."""
    c0, t0 = tree_cpu(), time.perf_counter()
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
    return time.perf_counter() - t0, tree_cpu() - c0, proc.returncode


def many_variants(folder: Path, variants: int) -> list[Path]:
    """bench/shard256.sway (256 variants), or `variants // 256` copies of it, each with its own
    factor on the displacement, so that every variant's code differs (1,024: 4 effects)."""
    if variants == 256:
        return [MANY_VARIANTS]
    text = MANY_VARIANTS.read_text("utf-8")
    made = []
    for k in range(variants // 256):
        copy = text.replace("effect big {", f"effect big{k} {{").replace(
            "displace = (sway + trample + hits) * loose",
            f"displace = (sway + trample + hits) * loose * {k + 1}.0",
        )
        path = folder / f"big{k}.sway"
        path.write_text(copy, "utf-8")
        made.append(path)
    return made


def tree(repeat: int, baseline: Path | None, wanted: list[str]) -> None:
    """The builds, each case's checkouts interleaved (baseline, this, baseline, this, ...), so
    that both see the same load."""
    with tempfile.TemporaryDirectory() as tmp:
        cases = {
            "shipped specs": [],
            "256 variants": [str(MANY_VARIANTS)],
            "1024 variants": [str(p) for p in many_variants(Path(tmp), 1024)],
        }
        cases = {k: v for k, v in cases.items() if k.split()[0] in wanted}
        checkouts = ([("baseline", baseline)] if baseline else []) + [("this", ROOT / "src")]
        print(
            f"medians of {repeat}; load average now {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores"
        )
        for case, sources in cases.items():
            runs = {name: ([], [], set()) for name, _ in checkouts}
            loads = []
            for i in range(repeat):
                for name, src in checkouts:
                    env = dict(os.environ, SWAYGEN_CHROMIUM="/nonexistent", PYTHONPATH=str(src))
                    out = Path(tmp) / f"out-{name}-{i}"
                    cmd = [sys.executable, "-m", "swaygen", "build", "--no-cache", "-o", str(out)]
                    wall, cpu_s, code = tree_run(cmd + sources, env)
                    walls, cpus, codes = runs[name]
                    walls.append(wall)
                    cpus.append(cpu_s)
                    codes.add(code)
                    loads.append(os.getloadavg()[0])
            for name, src in checkouts:
                walls, cpus, codes = runs[name]
                print(
                    f"{case:<14} {name:<8} ({src}): {statistics.median(walls):6.2f} s wall, "
                    f"{statistics.median(cpus):6.2f} s CPU (min {min(cpus):.2f}, max "
                    f"{max(cpus):.2f}), exit {sorted(codes)}"
                )
            print(f"  load average during: {min(loads):.1f} to {max(loads):.1f}")
        print(f"load average after: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
