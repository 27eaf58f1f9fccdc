"""Benchmark: validator runs against distinct texts, for a build of many variants.

    python bench/validator_runs.py [--variants 256,1024] [--baseline]

Builds (in-process, no cache, without the real Godot check) bench/shard256.sway for 256
variants, or 4 copies of it with a different factor on the displacement (4 x 256 = 1,024
variants of different code) for 1,024, and validates every job. Prints, per validator, the jobs
it was given and the distinct ones it ran (`validate/shared.py`), glslang's units likewise, and,
counted here on their own from the files on disk, how many files there are of each kind and how
many distinct texts once blind comments are blanked (`validate/texts.py`). --baseline: the same
build with the sharing turned off (every job planned and every unit compiled).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(ROOT / "bench"))
from build_times import many_variants  # noqa: E402


def distinct_texts(manifests) -> dict[str, tuple[int, int]]:
    """File kind (target, key) -> (files, distinct blind texts), counted from the files."""
    from swaygen.project.jobs import validation_jobs
    from swaygen.targets import REGISTRY
    from swaygen.validate.texts import blind

    seen: dict[str, set[str]] = {}
    files: Counter[str] = Counter()
    for job in validation_jobs(manifests):
        syntax = REGISTRY[job.target].comments
        for key, path in job.files.items():
            kind = f"{job.target} {key}"
            files[kind] += 1
            seen.setdefault(kind, set()).add(blind(Path(path).read_text("utf-8"), syntax))
    return {kind: (files[kind], len(seen[kind])) for kind in sorted(files)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variants", default="256,1024")
    ap.add_argument("--baseline", action="store_true", help="every job planned (no sharing)")
    args = ap.parse_args()
    os.environ.setdefault("SWAYGEN_CHROMIUM", "/nonexistent")
    from swaygen import validate_jobs
    from swaygen.project.build import build
    from swaygen.project.jobs import validation_jobs
    from swaygen.validate import texts

    texts.ENABLED = not args.baseline
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    for variants in [int(v) for v in args.variants.split(",")]:
        texts.RUNS.clear()
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            result = build(
                many_variants(Path(tmp), variants), out_dir=Path(tmp) / "out", use_cache=False
            )
            jobs = validation_jobs(result.manifests)
            results = validate_jobs(jobs, os.cpu_count(), options={"godot_engine": "off"})
            wall = time.perf_counter() - t0
            failed = sum(not r.ok for r in results)
            print(
                f"{result.variant_count} variants, {len(jobs)} jobs, {failed} failed: "
                f"{wall:.1f} s wall, load {os.getloadavg()[0]:.1f} (CPU: bench/build_times.py --tree)"
            )
            names = sorted({name for name, _ in texts.RUNS})
            for name in names:
                given, planned = texts.RUNS[name, "given"], texts.RUNS[name, "planned"]
                print(f"  {name:<16} given {given:5d}, ran {planned:5d}")
            total = [0, 0]
            for kind, (n, d) in distinct_texts(result.manifests).items():
                total[0] += n
                total[1] += d
                print(f"  {kind:<20} {n:5d} files, {d:5d} distinct blind texts")
            print(f"  all files          {total[0]:5d} files, {total[1]:5d} distinct blind texts")


if __name__ == "__main__":
    main()
