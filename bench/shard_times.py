"""Benchmark: a 256-variant build (bench/shard256.sway), validated, as one full build and as
4 shards (`--shard K/4`, one after the other on this machine) merged with `swaygen merge`.

    python bench/shard_times.py [--shards N] [--jobs J]

Each build is a `swaygen build` subprocess in a fresh output folder; wall time, and CPU time
of it and every process it waited for (the validators). Prints one line per run, then what a
CI matrix with one machine per shard would take (the slowest shard plus the merge) against
the full build, and whether the merged folder is byte-identical to the full build's.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SPEC = ROOT / "bench" / "shard256.sway"


def run(args: list[str], cwd: Path) -> tuple[float, float, str]:
    """(wall s, CPU s of the process and its waited-for children, stdout)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-m", "swaygen", *args], cwd=cwd, capture_output=True, text=True
    )
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        sys.exit(
            f"swaygen {' '.join(args)} failed ({proc.returncode}):\n{proc.stdout}{proc.stderr}"
        )
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, proc.stdout


def summary(stdout: str) -> str:
    """The build's `built ...` and `validation: ...` lines, shortened."""
    keep = []
    for line in stdout.splitlines():
        if line.startswith("built "):
            keep.append(line.split(" (")[0].removeprefix("built "))
        elif line.startswith("validation:"):
            keep.append(line.split(" (")[0].removeprefix("validation: "))
    return "; ".join(keep)


def tree(folder: Path) -> dict[str, bytes]:
    return {
        p.relative_to(folder).as_posix(): p.read_bytes() for p in folder.rglob("*") if p.is_file()
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--shards", type=int, default=4)
    ap.add_argument("--jobs", type=int, default=os.cpu_count())
    args = ap.parse_args()
    env_note = f"{os.cpu_count()} cores, -j {args.jobs}"
    os.environ["MESA_SHADER_CACHE_DISABLE"] = "true"  # real compiles, not Mesa's disk cache
    os.environ["PYTHONPATH"] = os.pathsep.join(
        [str(ROOT / "src"), *filter(None, [os.environ.get("PYTHONPATH")])]
    )
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        (work / "spec").mkdir()
        (work / "spec" / SPEC.name).write_text(SPEC.read_text("utf-8"))
        jobs = ["-j", str(args.jobs)]
        print(f"256-variant build of {SPEC.relative_to(ROOT)}, validated ({env_note})")
        full_wall, full_cpu, out = run(["build", "-o", "full", *jobs], work)
        print(f"  full build        wall {full_wall:7.1f} s  cpu {full_cpu:7.1f} s  {summary(out)}")
        walls = []
        cpus = []
        for k in range(1, args.shards + 1):
            wall, cpu, out = run(
                ["build", "--shard", f"{k}/{args.shards}", "-o", f"shards/{k}", *jobs], work
            )
            walls.append(wall)
            cpus.append(cpu)
            print(
                f"  shard {k}/{args.shards}         wall {wall:7.1f} s  cpu {cpu:7.1f} s  "
                f"{summary(out)}"
            )
        shard_dirs = [f"shards/{k}" for k in range(1, args.shards + 1)]
        merge_wall, merge_cpu, _ = run(["merge", *shard_dirs, "-o", "merged"], work)
        print(f"  merge             wall {merge_wall:7.1f} s  cpu {merge_cpu:7.1f} s")
        print(
            f"  shards in sequence: wall {sum(walls):.1f} s, cpu {sum(cpus):.1f} s "
            f"(full: {full_wall:.1f} s, {full_cpu:.1f} s)"
        )
        matrix = max(walls) + merge_wall
        print(
            f"  CI matrix (one machine per shard): slowest shard {max(walls):.1f} s + merge "
            f"{merge_wall:.1f} s = {matrix:.1f} s, {full_wall / matrix:.2f}x faster than the "
            f"full build; shard walls within {100 * (max(walls) / min(walls) - 1):.0f} %"
        )
        merged, full = tree(work / "merged"), tree(work / "full")
        differ = sorted(p for p in merged.keys() | full.keys() if merged.get(p) != full.get(p))
        print(f"  merged == full build, byte for byte: {not differ} ({len(full)} files)")
        if differ:
            print("  differ: " + ", ".join(differ[:10]))
            for rel in differ:
                if rel.endswith(".json") and rel in merged and rel in full:
                    describe(json.loads(merged[rel]), json.loads(full[rel]))
            sys.exit(1)


def describe(merged: dict, full: dict, where: str = "") -> None:
    """Where two JSON objects differ (a failed comparison's first clue)."""
    for key in sorted(merged.keys() | full.keys()):
        a, b = merged.get(key), full.get(key)
        if a == b:
            continue
        if isinstance(a, dict) and isinstance(b, dict):
            describe(a, b, f"{where}/{key}")
        else:
            print(f"    {where}/{key}: merged {str(a)[:80]} / full {str(b)[:80]}")


if __name__ == "__main__":
    main()
