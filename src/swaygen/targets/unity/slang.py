"""URP ShaderLab programs through Slang's HLSL front end, pass by pass and keyword combination by
keyword combination, with the macros Unity's shader compiler predefines.

Why Slang: Unity's compilers (FXC, DXC) keep `half` and `min16float` apart from `float` when they
resolve overloads, and URP's Core library declares many functions for both (`Min3`, `Max3`,
`PositivePow`, `SafeNormalize`, `NormalizeNormalPerPixel`, `MixFog`, ...). glslang folds them
into `float` and cannot compile the real library ("function already has a body"); Slang keeps
them apart. Slang comes with PyPI's `slangpy` (the [test] extra), whose shared library exports
Slang's C API; this module calls it through ctypes, one compile request per stage, to SPIR-V.

Two uses, one code path:
- tests/test_urp_slang.py compiles every shipped `.urp.shader` against swaygen's stand-in
  (`urp_stub.hlsl`, with `SWAYGEN_STUB_DISTINCT_HALF`: the library's float/half/min16float
  overload sets declared as URP declares them);
- bench/urp_real_library.py compiles them against Unity's own URP ShaderLibrary, fetched by hand
  (its licence keeps it out of this repository).

Which combinations: a pass's keyword sets are its `multi_compile*` / `shader_feature*` lines,
those of the files it includes with `#include_with_pragmas` (shaderlab.PRAGMA_INCLUDES) and
Unity's shortcuts (`multi_compile_instancing`: INSTANCING_ON, and the XR single-pass keywords
Unity adds with it; `multi_compile_fog`). All of them is a product of thousands per pass, so:
every combination of swaygen's own keywords with Unity's at their defaults, then a pairwise
covering set over all the sets (every two options of any two sets appear together in some
combination). A `_vertex` / `_fragment` keyword is defined only in its stage, as Unity does.
"""

from __future__ import annotations

import ctypes
import functools
import itertools
import re
import threading
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from swaygen import scratch

from . import shaderlab

# Unity's predefined macros, Slang's prelude and the warnings kept quiet: predefined.py
from .predefined import _STAGE_MACRO, PREDEFINED, PRELUDE, QUIET, UNITY_VERSION  # noqa: F401

_PRAGMA = re.compile(
    r"^\s*#\s*pragma\s+(multi_compile|shader_feature|dynamic_branch)(_local)?(_vertex|_fragment)?\s+(.*)$"
)
_SHORTCUT = re.compile(r"^\s*#\s*pragma\s+(multi_compile_instancing|multi_compile_fog)\b")
_TARGET = re.compile(r"^\s*#\s*pragma\s+target\s+(\d)\.(\d)\s*(.*)$")
_NAME = re.compile(r'^\s*Name\s+"([^"]+)"')
_LIGHTMODE = re.compile(r'"LightMode"\s*=\s*"([^"]+)"')
# Unity's shortcuts -> the keyword sets they stand for (both stages)
SHORTCUTS = {
    "multi_compile_instancing": [
        ("", "INSTANCING_ON"),
        ("", "STEREO_INSTANCING_ON", "STEREO_MULTIVIEW_ON"),  # XR, added by Unity with it
    ],
    "multi_compile_fog": [("", "FOG_LINEAR", "FOG_EXP", "FOG_EXP2")],
}


@dataclass(frozen=True)
class KeywordSet:
    options: tuple[str, ...]  # "" is "no keyword"
    stage: str | None  # None: both stages; "vertex" / "fragment": `_vertex` / `_fragment`
    own: bool  # swaygen's own (SWAY_*, _SWAY_*, _NORMALMAP: shaderlab.is_own_keyword)


@dataclass
class Program:
    """One pass's program: its entry points, keyword sets and targets."""

    name: str  # the pass's Name (or its LightMode)
    light_mode: str
    block: shaderlab.Block
    includes: list[shaderlab.Block]
    entries: dict[str, str]
    sets: list[KeywordSet] = field(default_factory=list)
    target: int = 25  # `#pragma target`: 25 for 2.5 (Unity's default)
    targets_with: dict[str, int] = field(default_factory=dict)  # keyword -> its `target`


def programs(text: str) -> list[Program]:
    """The HLSLPROGRAM passes of a ShaderLab file, in order."""
    found = shaderlab.extract_blocks(text)
    lines = text.splitlines()
    out = []
    for block in found.programs:
        name, mode = "", ""
        for line in reversed(lines[: block.first_line - 1]):  # the pass header above it
            if not mode and (m := _LIGHTMODE.search(line)):
                mode = m.group(1)
            if m := _NAME.match(line):
                name = m.group(1)
                break
        includes = [b for b in found.includes if b.family == block.family]
        program = Program(
            name or mode, mode, block, includes, shaderlab.entries_of(block, includes)
        )
        for part in [*includes, block]:
            for line in shaderlab._pragma_lines(part):
                _read_pragma(program, line)
        out.append(program)
    return out


def _read_pragma(program: Program, line: str) -> None:
    if m := _TARGET.match(line):
        value = int(m.group(1)) * 10 + int(m.group(2))
        words = m.group(3).split("//")[0].split()
        if words:
            for w in words:
                program.targets_with[w] = value
        else:
            program.target = value
        return
    if m := _SHORTCUT.match(line):
        for options in SHORTCUTS[m.group(1)]:
            program.sets.append(KeywordSet(options, None, False))
        return
    m = _PRAGMA.match(line)
    if not m:
        return
    words = [w for w in m.group(4).split("//")[0].split() if re.fullmatch(r"\w+", w)]
    if m.group(1) == "shader_feature" and len(words) == 1:
        words = ["_", *words]
    options = tuple("" if not w.strip("_") else w for w in words)
    if not options:
        return
    stage = {"_vertex": "vertex", "_fragment": "fragment"}.get(m.group(3) or "")
    own = any(shaderlab.is_own_keyword(w) for w in options if w)
    program.sets.append(KeywordSet(options, stage, own))


def combinations(sets: Sequence[KeywordSet]) -> list[tuple[int, ...]]:
    """Option indices, one per set: every combination of the own sets (the others at their
    first option), then rows until every pair of options of any two sets is in some row."""
    own = [i for i, s in enumerate(sets) if s.own]
    rows: list[tuple[int, ...]] = []
    for choice in itertools.product(*(range(len(sets[i].options)) for i in own)):
        row = [0] * len(sets)
        for i, k in zip(own, choice, strict=True):
            row[i] = k
        rows.append(tuple(row))
    sizes = [len(s.options) for s in sets]
    uncovered = {
        (i, a, j, b)
        for i, j in itertools.combinations(range(len(sets)), 2)
        for a in range(sizes[i])
        for b in range(sizes[j])
    }
    for row in rows:
        uncovered -= _pairs(row)
    while uncovered:
        i, a, j, b = min(uncovered)
        row: list[int | None] = [None] * len(sets)
        row[i], row[j] = a, b
        for f in range(len(sets)):
            if row[f] is not None:
                continue
            best, gain = 0, -1
            for option in range(sizes[f]):
                g = sum(
                    _key(f, option, other, value) in uncovered
                    for other, value in enumerate(row)
                    if value is not None
                )
                if g > gain:
                    best, gain = option, g
            row[f] = best
        full = tuple(int(v) for v in row)  # type: ignore[arg-type]
        rows.append(full)
        uncovered -= _pairs(full)
    return rows


def _key(f: int, a: int, g: int, b: int) -> tuple[int, int, int, int]:
    return (f, a, g, b) if f < g else (g, b, f, a)


def _pairs(row: Sequence[int]) -> set[tuple[int, int, int, int]]:
    return {(i, row[i], j, row[j]) for i, j in itertools.combinations(range(len(row)), 2)}


def keywords_of(program: Program, row: Sequence[int], stage: str) -> list[str]:
    """The keywords a combination defines in one stage."""
    return [
        s.options[k]
        for s, k in zip(program.sets, row, strict=True)
        if s.options[k] and s.stage in (None, stage)
    ]


def defines_for(program: Program, api: str, stage: str, keywords: Sequence[str]) -> dict[str, str]:
    """Unity's predefined macros for one stage of one combination: the API's, the stage's,
    and SHADER_TARGET from `#pragma target` (raised by `#pragma target X KEYWORD` when the
    keyword is on)."""
    target = max([program.target, *(program.targets_with.get(k, 0) for k in keywords)])
    return {**PREDEFINED[api], _STAGE_MACRO[stage]: "1", "SHADER_TARGET": str(target)}


# --- Slang's C API through ctypes ---------------------------------------------------------


class SlangUnavailable(RuntimeError):
    pass


@functools.cache
def _library():
    from importlib.util import find_spec

    spec = find_spec("slangpy")  # its folder only: importing slangpy would start its runtime
    if spec is None or not spec.submodule_search_locations:  # the [test] extra
        raise SlangUnavailable("Slang is not installed: pip install 'swaygen[test]' (PyPI slangpy)")
    folder = Path(next(iter(spec.submodule_search_locations)))
    found = sorted(folder.glob("libslang-compiler.so*")) + sorted(folder.glob("slang-compiler.dll"))
    found += sorted(folder.glob("libslang-compiler*.dylib"))
    if not found:
        raise SlangUnavailable(f"no Slang compiler library in {folder}")
    lib = ctypes.CDLL(str(found[0]))
    lib.spCreateSession.restype = ctypes.c_void_p
    lib.spCreateSession.argtypes = [ctypes.c_char_p]
    lib.spCreateCompileRequest.restype = ctypes.c_void_p
    lib.spCreateCompileRequest.argtypes = [ctypes.c_void_p]
    lib.spProcessCommandLineArguments.argtypes = [
        ctypes.c_void_p,
        ctypes.POINTER(ctypes.c_char_p),
        ctypes.c_int,
    ]
    lib.spCompile.argtypes = [ctypes.c_void_p]
    lib.spGetDiagnosticOutput.restype = ctypes.c_char_p
    lib.spGetDiagnosticOutput.argtypes = [ctypes.c_void_p]
    lib.spDestroyCompileRequest.argtypes = [ctypes.c_void_p]
    lib.spGetEntryPointCode.restype = ctypes.c_void_p
    lib.spGetEntryPointCode.argtypes = [
        ctypes.c_void_p,
        ctypes.c_int,
        ctypes.POINTER(ctypes.c_size_t),
    ]
    return lib


_SESSIONS = threading.local()


def _session():
    """The library and this thread's Slang session (a session serves one thread at a time)."""
    lib = _library()
    if getattr(_SESSIONS, "session", None) is None:
        _SESSIONS.session = lib.spCreateSession(None)
    return lib, _SESSIONS.session


def slang_version() -> str:
    from importlib.metadata import version

    _library()
    return f"Slang (slangpy {version('slangpy')})"


@dataclass(frozen=True)
class StageResult:
    ok: bool
    spirv_bytes: int
    diagnostics: str  # errors only (warnings dropped)
    crashed: bool = False  # Slang itself died (a signal), in an isolated process


class IsolatedCompiler:
    """compile_stage in a worker process of its own, which is started again when it dies: a
    crash of Slang is a result (`crashed`), not the end of the run."""

    def __init__(self) -> None:
        self._worker = None

    def _start(self):
        import subprocess
        import sys

        self._worker = subprocess.Popen(
            [sys.executable, "-m", "swaygen.targets.unity.slang"],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            text=True,
        )
        return self._worker

    def __call__(
        self,
        source: Path,
        entry: str,
        stage: str,
        defines: dict[str, str],
        include_dirs: Sequence[Path],
    ) -> StageResult:
        import json

        worker = self._worker if self._worker and self._worker.poll() is None else self._start()
        request = [str(source), entry, stage, defines, [str(d) for d in include_dirs]]
        worker.stdin.write(json.dumps(request) + "\n")
        worker.stdin.flush()
        line = worker.stdout.readline()
        if not line:
            code = worker.wait()
            self._worker = None
            return StageResult(False, 0, f"Slang exited with {code}", crashed=True)
        ok, size, diagnostics = json.loads(line)
        return StageResult(ok, size, diagnostics)

    def close(self) -> None:
        if self._worker and self._worker.poll() is None:
            self._worker.stdin.close()
            self._worker.wait()
        self._worker = None


def compile_stage(
    source: Path, entry: str, stage: str, defines: dict[str, str], include_dirs: Sequence[Path]
) -> StageResult:
    """One entry point of one HLSL file to SPIR-V (slangc's arguments, through the C API)."""
    lib, session = _session()
    args = ["-lang", "hlsl", "-target", "spirv", "-entry", entry]
    args += ["-stage", stage, "-warnings-disable", QUIET]
    for folder in include_dirs:
        args += ["-I", str(folder)]
    args += [f"-D{k}={v}" for k, v in defines.items()]
    # with an output named, Slang keeps the entry point's code for spGetEntryPointCode (the C
    # API writes no file)
    args += ["-o", str(source.with_suffix(".spv")), str(source)]
    request = lib.spCreateCompileRequest(session)
    try:
        argv = (ctypes.c_char_p * len(args))(*[a.encode() for a in args])
        rc = lib.spProcessCommandLineArguments(request, argv, len(args))
        if rc >= 0:
            rc = lib.spCompile(request)
        text = (lib.spGetDiagnosticOutput(request) or b"").decode("utf-8", "replace")
        size = ctypes.c_size_t(0)
        if rc >= 0:
            lib.spGetEntryPointCode(request, 0, ctypes.byref(size))
    finally:
        lib.spDestroyCompileRequest(request)
    return StageResult(rc >= 0 and size.value > 0, size.value, errors_of(text))


def errors_of(text: str) -> str:
    """The error diagnostics of Slang's output (each with its source excerpt)."""
    blocks = re.split(r"\n(?=(?:warning|error|note|fatal error)\[)", text)
    return "\n".join(b.rstrip() for b in blocks if b.startswith(("error", "fatal")))


# --- sources --------------------------------------------------------------------------------


def program_text(
    program: Program, keywords: Sequence[str], shader: str, stub: str | None = None
) -> str:
    """The HLSL of one stage of one combination: Slang's min16float prelude, the keywords, the
    program's *INCLUDE blocks and the program (its `#line`s those of the .shader). With `stub`
    (urp_stub.hlsl's text), URP's includes become its sections (shaderlab.build_source); without,
    they stay `#include`s of the real library, and `#include_with_pragmas` of a file that holds
    pragmas only (shaderlab.PRAGMA_INCLUDES, read into the keyword sets) becomes blank."""
    head = [PRELUDE] + [f"#define {k} 1" for k in keywords]
    if stub is not None:
        head.append("#define SWAYGEN_STUB_DISTINCT_HALF 1")
        body = shaderlab.build_source(
            program.block, program.includes, {shaderlab.URP_STUB_TAG: stub}, []
        )
        return "\n".join(head) + "\n" + body.replace(shaderlab.SHADER_TAG, shader)
    out = list(head)
    for part in [*program.includes, program.block]:
        out.append(f'#line {part.first_line} "{shader}"')
        for line in part.lines:
            match = shaderlab._INCLUDE.match(line)
            if match and match.group(1) in shaderlab.PRAGMA_INCLUDES:
                out.append("")
            else:
                out.append(line.replace("#include_with_pragmas", "#include", 1))
    return "\n".join(out) + "\n"


def _included_entries(program: Program, library: Path) -> dict[str, str]:
    """`#pragma vertex|fragment` of the library files a program includes (URP's
    ObjectMotionVectors.hlsl declares its own)."""
    entries: dict[str, str] = {}
    for line in program.block.lines:
        match = shaderlab._INCLUDE.match(line)
        if match and (library / match.group(1)).is_file():
            for text in (library / match.group(1)).read_text("utf-8").splitlines():
                if m := shaderlab._ENTRY.match(text):
                    entries.setdefault(m.group(1), m.group(2))
    return entries


@dataclass
class Outcome:
    shader: str
    program: str
    keywords: tuple[str, ...]
    ok: bool
    errors: str
    crashed: bool = False  # Slang crashed on a stage (no verdict)


def check_shader(
    path: Path,
    api: str = "vulkan",
    library: Path | None = None,
    stub: str | None = None,
    rows_of=combinations,
    isolate: bool = False,
    passes: Sequence[str] | None = None,
    threads: int = 2,
) -> list[Outcome]:
    """Every pass x combination of one .shader, both stages; against the real library (the
    folder holding `Packages/`) or the stand-in's text. `isolate`: each stage in a process of
    its own (Slang 2026.12 crashes on some of URP's own programs); `passes`: only these (names);
    `threads`: compiles at once (each thread its own Slang session or worker)."""
    text = path.read_text("utf-8")
    jobs: list[tuple[Program, tuple[int, ...]]] = []
    for p in programs(text):
        if passes is not None and p.name not in passes:
            continue
        if library is not None and len(p.entries) < 2:
            p.entries = {**_included_entries(p, library), **p.entries}
        jobs += [(p, row) for row in rows_of(p.sets)]
    with scratch.temporary_directory("swaygen-slang-") as tmp:

        def one(k: int) -> Outcome:
            p, row = jobs[k]
            ok, crashed, errors, union = True, False, [], []
            for stage in ("vertex", "fragment"):
                words = keywords_of(p, row, stage)
                union += [w for w in words if w not in union]
                source = Path(tmp) / f"{k}-{stage}.hlsl"
                source.write_text(program_text(p, words, str(path), stub), "utf-8")
                result = compiler()(
                    source,
                    p.entries[stage],
                    stage,
                    defines_for(p, api, stage, words),
                    [library] if library else [],
                )
                if not result.ok:
                    ok = False
                    crashed = crashed or result.crashed
                    errors.append(f"{stage}: {result.diagnostics or 'no SPIR-V'}")
            return Outcome(str(path), p.name, tuple(union), ok, "\n".join(errors), crashed)

        local = threading.local()
        isolated: list[IsolatedCompiler] = []

        def compiler():
            if not isolate:
                return compile_stage
            if getattr(local, "compiler", None) is None:
                local.compiler = IsolatedCompiler()
                isolated.append(local.compiler)
            return local.compiler

        from concurrent.futures import ThreadPoolExecutor

        with ThreadPoolExecutor(max_workers=max(1, threads)) as pool:
            outcomes = list(pool.map(one, range(len(jobs))))
        for c in isolated:
            c.close()
    return outcomes


if __name__ == "__main__":  # IsolatedCompiler's worker: a JSON request a line, a result a line
    import json
    import sys

    for line in sys.stdin:
        source, entry, stage, defines, dirs = json.loads(line)
        result = compile_stage(Path(source), entry, stage, defines, [Path(d) for d in dirs])
        print(json.dumps([result.ok, result.spirv_bytes, result.diagnostics]), flush=True)
