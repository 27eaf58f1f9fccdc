"""The real Godot check's cost: the shipped specs' .gdshader files through one engine.

    python bench/godot_check.py [--repeat N] [--configs shipped,draw,draw+warmup]
    python bench/godot_check.py --builds [--profile]

Builds spec/ for the godot target (no validation) into a temporary folder, then, for each
configuration, starts an engine (timed), checks every shader in one call (timed, wall and the
CPU of Chromium's process tree) N times, and prints the figures. The configurations:

- shipped: as `swaygen build` runs it (draw calls kept out of WebGL, ANGLE's pipeline warm-up
  at link off);
- draw: Godot's draw calls reach WebGL (SwiftShader builds and runs the drawn pipelines);
- draw+warmup: and ANGLE's warm-up pipelines too (Chromium's default).

Each configuration must give the same verdicts, also on the known-bad shaders of
tests/test_godot_engine.py (a link error among them): a difference exits 1.

--builds: the figures a user sees, through `swaygen build spec -t godot --godot-engine on` with
SWAYGEN_GODOT_CACHE at an empty folder: cold (the cache empty, the engine started by the build),
warm (one engine, started once, checking the 32 shaders it has not seen: the shipped
configuration's first round above; wall and the CPU of Chromium's process tree, which is what
the wall comes to on an idle machine; then the same with 2 engines, or as many as a build
starts here, validators.engines_wanted, sharing the chunks as a build's do) and cached (a second build into another folder: every
verdict from the cache, no engine). Each figure with the load average at its start.

--profile: where a warm check's time goes: the page's WebGL calls wrapped, the GL programs
Godot compiles and links per shader counted, and the time spent waiting on the compile and link
status (where ANGLE translates and links them), against the check's wall time.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))


def tree_cpu(pid: int) -> float:
    """CPU seconds (user + system) of process `pid` and its children (Chromium's renderer,
    GPU and utility processes), from /proc."""
    tick = os.sysconf("SC_CLK_TCK")
    total = 0.0
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            fields = Path(f"/proc/{entry}/stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(entry) == pid or int(fields[1]) == pid:
            total += (int(fields[11]) + int(fields[12])) / tick
    return total


PROFILE_JS = """(function () {
  const gl = WebGL2RenderingContext.prototype;
  window.__sgGl = {};
  for (const name of ["getShaderParameter", "getProgramParameter", "linkProgram", "compileShader"]) {
    const call = gl[name];
    gl[name] = function () {
      const start = performance.now();
      try { return call.apply(this, arguments); } finally {
        const c = __sgGl[name] || (__sgGl[name] = [0, 0]);
        c[0] += 1; c[1] += performance.now() - start;
      }
    };
  }
  return true;
})()"""


def load() -> str:
    return f"load {os.getloadavg()[0]:.1f}"


def build_seconds(out: Path, cache: Path) -> tuple[float, float, str]:
    """(validation seconds as the build reports them, the build's wall seconds, the load at
    its start) of `swaygen build spec -t godot --godot-engine on` into `out`."""
    import re

    at = load()
    started = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-m", "swaygen", "build", "spec", "-o", str(out), "-t", "godot"]
        + ["--godot-engine", "on"],
        cwd=ROOT,
        check=True,
        capture_output=True,
        text=True,
        env={**os.environ, "SWAYGEN_GODOT_CACHE": str(cache)},
    )
    wall = time.perf_counter() - started
    found = re.search(r"validation: 32 files, 0 failed \(([\d.]+) s\)", done.stdout)
    assert found, done.stdout + done.stderr
    return float(found.group(1)), wall, at


def shared_check(codes: list[str]) -> tuple[float, int, str]:
    """The warm check as a build runs it where it starts more than one engine
    (validators.engines_wanted; at least 2 here): the shaders in chunks of validators.CHUNK,
    in one queue that each started engine's thread takes from."""
    import collections
    import threading

    from swaygen.targets.godot import engine, validators

    n = max(2, validators.engines_wanted())  # 2 even where a build starts 1 (to compare)
    engines = [engine.GodotEngine(*engine.locate()) for _ in range(n)]
    try:
        for godot in engines:
            godot.start()
        queue = collections.deque(
            codes[i : i + validators.CHUNK] for i in range(0, len(codes), validators.CHUNK)
        )
        failed: list = []

        def drain(godot) -> None:
            while queue:
                try:
                    chunk = queue.popleft()
                except IndexError:
                    return
                failed.extend(f for f in godot.check_many(chunk) if f)

        at = load()
        started = time.perf_counter()
        threads = [threading.Thread(target=drain, args=(g,)) for g in engines]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        wall = time.perf_counter() - started
        assert not failed, failed
        return wall, n, at
    finally:
        for godot in engines:
            godot.close()


def builds(codes: list[str], tmp: Path, profile: bool) -> None:
    from swaygen.targets.godot import engine

    cache = tmp / "godot-checks"
    cache.mkdir()
    cold = build_seconds(tmp / "cold", cache)
    at = load()
    godot = engine.GodotEngine(*engine.locate())
    godot.start()
    assert godot._browser is not None
    if profile:
        godot._browser.evaluate(PROFILE_JS, 10)
    assert godot._browser._proc is not None
    pid = godot._browser._proc.pid
    cpu, started = tree_cpu(pid), time.perf_counter()
    found = godot.check_many(codes)
    warm = time.perf_counter() - started
    cpu = tree_cpu(pid) - cpu
    assert not any(found), found
    gl = godot._browser.evaluate("window.__sgGl || null", 10)
    godot.close()
    shared = shared_check(codes)
    cached = build_seconds(tmp / "cached", cache)
    print(f"cold   {cold[0]:.2f} s validation ({cold[1]:.2f} s the build; {cold[2]})")
    print(f"warm   {warm:.2f} s for {len(codes)} shaders, {cpu:.2f} s CPU ({at})")
    print(
        f"warm   {shared[0]:.2f} s for {len(codes)} shaders with {shared[1]} engines ({shared[2]})"
    )
    print(f"cached {cached[0]:.2f} s validation ({cached[1]:.2f} s the build; {cached[2]})")
    if gl:
        programs = gl["linkProgram"][0]
        waits = (gl["getShaderParameter"][1] + gl["getProgramParameter"][1]) / 1000
        print(
            f"profile: {programs} GL programs linked ({programs / len(codes):.1f} a shader); "
            f"waiting on compile status {gl['getShaderParameter'][1] / 1000:.2f} s and link "
            f"status {gl['getProgramParameter'][1] / 1000:.2f} s: {waits / warm:.0%} of the "
            "warm check"
        )


def main() -> int:
    from test_godot_engine import (
        GOOD,
        MISSING_SEMICOLON,
        TYPE_ERROR,
        UNIFORM_ARRAY_DEFAULT,
        UNIFORM_BLOCK_TOO_BIG,
    )

    from swaygen.targets.godot import engine

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--configs", default="shipped,draw,draw+warmup")
    parser.add_argument("--builds", action="store_true", help="cold, warm and cached figures")
    parser.add_argument("--profile", action="store_true", help="with --builds: GL call times")
    args = parser.parse_args()
    configs = {
        "shipped": (engine.ENGINE_FLAGS, False),
        "draw": (engine.ENGINE_FLAGS, True),
        "draw+warmup": (tuple(f for f in engine.ENGINE_FLAGS if "warmUp" not in f), True),
    }
    bad = [GOOD, MISSING_SEMICOLON, TYPE_ERROR, UNIFORM_ARRAY_DEFAULT, UNIFORM_BLOCK_TOO_BIG]
    with tempfile.TemporaryDirectory(prefix="swaygen-bench-godot-") as tmp:
        subprocess.run(
            [sys.executable, "-m", "swaygen", "build", "spec", "-o", tmp, "-t", "godot"]
            + ["--no-validate"],
            cwd=ROOT,
            check=True,
            stdout=subprocess.DEVNULL,
        )
        shaders = sorted(Path(tmp).glob("*/*.gdshader"))
        codes = [p.read_text() for p in shaders]
        print(f"{len(codes)} shaders from spec/ (godot); load average {os.getloadavg()[0]:.1f}")
        if args.builds:
            builds(codes, Path(tmp), args.profile)
            return 0
        verdicts = {}
        for name in args.configs.split(","):
            flags, draw = configs[name]
            started = time.perf_counter()
            godot = engine.GodotEngine(*engine.locate(), flags=flags, draw=draw)
            godot.start()
            start_s = time.perf_counter() - started
            assert godot._browser is not None and godot._browser._proc is not None
            pid = godot._browser._proc.pid
            rows = []
            for _ in range(args.repeat):
                cpu, wall = tree_cpu(pid), time.perf_counter()
                found = godot.check_many(codes)
                rows.append((time.perf_counter() - wall, tree_cpu(pid) - cpu))
            known = godot.check_many(bad)
            verdicts[name] = (found, known, list(godot.frames))
            godot.close()
            figures = ", ".join(f"{w:.2f} s wall / {c:.2f} s CPU" for w, c in rows)
            print(f"{name:12} start {start_s:.2f} s; {len(codes)} shaders: {figures}")
        first = next(iter(verdicts.values()))
        same = all(v[:2] == first[:2] for v in verdicts.values())
        failed = sum(1 for messages in first[0] if messages)
        print(
            f"verdicts {'the same' if same else 'DIFFER'} in every configuration: "
            f"{failed} of {len(codes)} shipped shaders failed; the known-bad ones: "
            + "; ".join(str(m[0]) if m else "passed" for m in first[1])
            + f" (iterations run: {first[2]})"
        )
        return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
