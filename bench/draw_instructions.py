"""Benchmark: emitted vs hand-written vertex stage cost on llvmpipe, as instructions per vertex.

    python bench/draw_instructions.py [--vertices 16384] [--native] [VARIANT ...]

The deterministic companion of bench/draw_time.py (same temporary specs, same hand-written
reference, same transform-feedback draw): each vertex shader is drawn once under valgrind's
callgrind, and the instructions executed in llvmpipe's JIT-compiled draw function (vertex
fetch + the vertex shader, the largest function with no object file) are divided by the vertex
count. Other load on the machine changes the wall time of a run, not these figures, so a
difference of one instruction per vertex is visible where draw_time's ratios move by a few %.
Under valgrind llvmpipe sees valgrind's CPU (AVX2, no AVX-512): the code it runs natively may
differ. VARIANT: names such as touch_discard_p4 (default: a representative set). Needs
valgrind (callgrind_annotate); each shader takes a minute or more.

`--native` reads the code llvmpipe runs natively instead (no valgrind, a second per shader):
after one draw, the largest executable mapping the draw added to the process (the vertex
stage's JIT module, read-only and executable) is copied out and disassembled with objdump, and the longest loop (the
one over vertex batches) is counted: its instructions and its stack accesses (`(%rsp)`,
mostly spills). Static counts of one pass over a batch; two programs that compile to the same
code have the same figures, which the timing can't show to 1 %.
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(ROOT / "bench"))

DEFAULT = [
    "wind_discard",
    "touch_discard_p1",
    "touch_discard_p4",
    "touch_discard_p16",
    "touch_discard_p32",
    "shot_discard_s1",
    "shot_discard_s2",
    "shot_discard_s16",
]


def child(vert: Path, frag: Path, n: int, vertices: int) -> None:
    """Under callgrind: compile and draw once (draw_time's Runner, so the same inputs)."""
    from draw_time import Runner

    runner = Runner(vertices)
    with runner.ctx:
        _prog, vao = runner.program(vert.read_text(), frag.read_text(), n)
        runner.draw(vao)


def native_child(vert: Path, frag: Path, n: int, out: Path) -> None:
    """Compile and draw once, then write the code of the largest executable anonymous
    mapping the draw added (llvmpipe's vertex stage) to `out`."""
    import ctypes

    from draw_time import Runner

    def executable() -> dict[tuple[int, int], str]:
        maps = {}
        with open("/proc/self/maps") as f:
            for line in f:
                fields = line.split()
                # anonymous (no path), executable, not writable: the JIT's code sections
                # (llvmpipe's own small rwx arena holds stubs, not shaders)
                if fields[1].startswith("r-x") and len(fields) == 5:
                    lo, hi = (int(x, 16) for x in fields[0].split("-"))
                    maps[(lo, hi)] = fields[1]
        return maps

    runner = Runner(1024)
    with runner.ctx:
        before = executable()
        _prog, vao = runner.program(vert.read_text(), frag.read_text(), n)
        runner.draw(vao)
        added = [r for r in executable() if r not in before]
        if not added:
            raise SystemExit("the draw added no executable mapping")
        lo, hi = max(added, key=lambda r: len(ctypes.string_at(r[0], r[1] - r[0]).rstrip(b"\0")))
        out.write_bytes(ctypes.string_at(lo, hi - lo).rstrip(b"\0"))


def native_loop(vert: Path, frag: Path, n: int, work: Path) -> tuple[int, int]:
    """(instructions, stack accesses) of the longest loop in llvmpipe's native code."""
    code = work / "code.bin"
    env = dict(os.environ, MESA_SHADER_CACHE_DISABLE="true")
    cmd = [sys.executable, __file__, "--native-child", str(vert), str(frag), str(n), str(code)]
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if proc.returncode != 0:
        raise SystemExit(f"native code dump failed on {vert.name}:\n{proc.stderr[-2000:]}")
    asm = subprocess.run(
        ["objdump", "-D", "-b", "binary", "-m", "i386:x86-64", str(code)],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    ins = [
        (int(m.group(1), 16), m.group(2).strip())
        for m in re.finditer(r"^\s+([0-9a-f]+):\t(?:[0-9a-f]{2} )+\s*\t(.*)$", asm, re.M)
    ]
    best: list[str] = []
    for at, text in ins:
        jump = re.match(r"j\w+\s+0x([0-9a-f]+)$", text)
        if jump and int(jump.group(1), 16) <= at:  # a backward jump closes a loop
            start = int(jump.group(1), 16)
            body = [t for a, t in ins if start <= a <= at]
            best = max(best, body, key=len)
    if not best:
        raise SystemExit(f"no loop in llvmpipe's code for {vert.name}")
    return len(best), sum("(%rsp)" in t for t in best)


def jit_instructions(vert: Path, frag: Path, n: int, vertices: int, work: Path) -> float:
    out = work / "callgrind.out"
    env = dict(os.environ, MESA_SHADER_CACHE_DISABLE="true", LP_NUM_THREADS="0")
    cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", "--smc-check=all"]
    cmd += [sys.executable, __file__, "--child", str(vert), str(frag), str(n), str(vertices)]
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if proc.returncode != 0:
        raise SystemExit(f"callgrind run failed on {vert.name}:\n{proc.stderr[-2000:]}")
    report = subprocess.run(
        ["callgrind_annotate", "--inclusive=no", "--threshold=100", str(out)],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    # JIT code has no object file: callgrind names it `???:0x... [???]`
    counts = [
        int(m.group(1).replace(",", ""))
        for m in re.finditer(
            r"^\s*([\d,]+) \([^)]*\)\s+\?\?\?:0x[0-9a-f]+\S* \[\?\?\?\]", report, re.M
        )
    ]
    if not counts:
        raise SystemExit(f"no JIT code in the callgrind profile of {vert.name}")
    return max(counts) / vertices


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("variants", nargs="*", metavar="VARIANT")
    ap.add_argument("--vertices", type=int, default=16384)
    ap.add_argument("--native", action="store_true", help="llvmpipe's native code, static counts")
    ap.add_argument("--child", nargs=4, help=argparse.SUPPRESS)
    ap.add_argument("--native-child", nargs=4, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.native_child:
        vert, frag, n, out = args.native_child
        native_child(Path(vert), Path(frag), int(n), Path(out))
        return
    if args.child:
        vert, frag, n, vertices = args.child
        child(Path(vert), Path(frag), int(n), int(vertices))
        return
    if args.native and (platform.system(), platform.machine()) != ("Linux", "x86_64"):
        # /proc/self/maps and objdump's i386:x86-64 disassembly
        raise SystemExit(f"--native reads x86-64 code on Linux, not {platform.machine()}")
    tools = ("objdump",) if args.native else ("valgrind", "callgrind_annotate")
    missing = [t for t in tools if shutil.which(t) is None]
    if missing:
        package = "binutils" if args.native else "valgrind"
        raise SystemExit(f"needs {' and '.join(missing)} (Debian: apt-get install {package})")

    from draw_time import handwritten, tmp_specs

    from swaygen.compiler import compile_file

    wanted = args.variants or DEFAULT
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        jobs = []  # compile everything first: a misspelt name fails before the slow runs
        for effect, spec in tmp_specs(work).items():
            (ce,) = compile_file(spec, targets=["glsl300es"])
            for cv in ce.variants:
                if cv.name in wanted:
                    axis = {"touch": "players", "shot": "shots"}.get(effect)
                    n = cv.variant.size(axis) if axis else 1
                    vert, frag = (text for _name, text in cv.files["glsl300es"].values())
                    jobs.append((cv.name, n, vert, frag, handwritten(effect, n, written_out=True)))
        if unknown := sorted(set(wanted) - {job[0] for job in jobs}):
            raise SystemExit(f"no such variant: {', '.join(unknown)}")
        print(f"load average at start: {os.getloadavg()[0]:.1f} (does not change the figures)")
        for name, n, vert, frag, hand in jobs:
            (work / "frag.glsl").write_text(frag)
            if args.native:
                loops = {}
                for key, text in (("emitted", vert), ("hand", hand)):
                    (work / f"{key}.vert").write_text(text)
                    loops[key] = native_loop(work / f"{key}.vert", work / "frag.glsl", n, work)
                (ei, es), (hi, hs) = loops["emitted"], loops["hand"]
                print(
                    f"{name:<22} loop: emitted {ei:5d} instructions, {es:4d} stack accesses  "
                    f"hand-written {hi:5d}, {hs:4d}  emitted/hand {ei / hi:.3f}",
                    flush=True,
                )
                continue
            got = {}
            for key, text in (("emitted", vert), ("hand", hand)):
                (work / f"{key}.vert").write_text(text)
                got[key] = jit_instructions(
                    work / f"{key}.vert", work / "frag.glsl", n, args.vertices, work
                )
            print(
                f"{name:<22} emitted {got['emitted']:7.2f} instructions/vertex  "
                f"hand-written {got['hand']:7.2f}  emitted/hand {got['emitted'] / got['hand']:.3f}",
                flush=True,
            )


if __name__ == "__main__":
    main()
