"""Mesa's own GLSL compiler and linker, in-process through a moderngl EGL context.

One context per process, created lazily. A GL context is current on one thread only, so every
GL call (creation included) runs on one dedicated worker thread.
Errors look like `0:12(21): error: ...` (string 0, line 12, column 21) under a section header
(`vertex_shader`, `fragment_shader`, or `Program` for link errors).
"""

from __future__ import annotations

import re
import time
from concurrent.futures import Future
from pathlib import Path
from typing import Any

from .executor import Executor
from .model import CheckResult, Finding, ValidatorUnavailable

_HINT = (
    "install moderngl (pip install moderngl) and an EGL driver "
    "(Debian/Ubuntu: apt install libegl1 libegl-mesa0 libgl1-mesa-dri)"
)
_POSITIONED = re.compile(r"^(\d+):(\d+)\((\d+)\): (error|warning): (.*)$")
_PLAIN = re.compile(r"^(error|warning): (.*)$")

_gl_thread = Executor(max_workers=1, thread_name_prefix="swaygen-mesa")
_ctx: Any = None
_info = ""


def _context() -> Any:
    """The process's standalone EGL context (call on the GL thread only)."""
    global _ctx, _info
    if _ctx is None:
        try:
            import moderngl

            # moderngl's stubs type `backend` as a dict; at run time it is the backend name.
            ctx = moderngl.create_standalone_context(backend="egl")  # type: ignore[arg-type]
        except Exception as exc:  # ImportError, or moderngl.Error from EGL
            raise ValidatorUnavailable(f"Mesa (moderngl, EGL) unavailable: {exc}; {_HINT}") from exc
        _info = (
            f"moderngl {getattr(moderngl, '__version__', '?')}, "
            f"{ctx.info.get('GL_RENDERER', '?')}, "
            f"GL {ctx.info.get('GL_VERSION', '?')}"
        )
        _ctx = ctx
    return _ctx


def ensure_context() -> str:
    """Create the context now (raises ValidatorUnavailable); returns a description of it."""
    _gl_thread.submit(_context).result()
    return _info


def submit_pair(
    vertex: Path, fragment: Path, vertex_text: str, fragment_text: str
) -> Future[CheckResult]:
    """Compile and link a vertex+fragment pair on the GL thread."""
    return _gl_thread.submit(compile_pair, vertex, fragment, vertex_text, fragment_text)


def compile_pair(vertex: Path, fragment: Path, vertex_text: str, fragment_text: str) -> CheckResult:
    """Compile and link in Mesa (GL thread only); `file` of the result is the vertex shader."""
    ctx = _context()
    start = time.perf_counter()
    try:
        # wgpu's GL backend may make its own EGL context current on a thread: take ours back.
        with ctx:
            program = ctx.program(vertex_shader=vertex_text, fragment_shader=fragment_text)
            program.release()
    except Exception as exc:  # moderngl.Error carries the info log
        seconds = time.perf_counter() - start
        findings = parse_info_log(str(exc), vertex, fragment)
        return CheckResult("mesa", vertex, False, findings, seconds)
    return CheckResult("mesa", vertex, True, [], time.perf_counter() - start)


def parse_info_log(text: str, vertex: Path, fragment: Path) -> list[Finding]:
    """Turn moderngl's error text into findings, by section (shader) and position."""
    sections = {"vertex_shader": vertex, "fragment_shader": fragment}
    file = vertex
    findings: list[Finding] = []
    lines = text.splitlines()
    for i, raw in enumerate(lines):
        line = raw.strip()
        if i + 1 < len(lines) and line and set(lines[i + 1].strip()) == {"="}:
            file = sections.get(line, vertex)  # a section header; 'Program' -> the pair
            continue
        finding = _parse_line(line, file)
        if finding is not None:
            findings.append(finding)
    if not any(f.severity == "error" for f in findings):
        message = " ".join(text.split()) or "compile/link failed without a message"
        findings.append(Finding("mesa", vertex, None, None, "error", message))
    return findings


def _parse_line(line: str, file: Path) -> Finding | None:
    positioned = _POSITIONED.match(line)
    if positioned:
        _, ln, col, severity, message = positioned.groups()
        return Finding("mesa", file, int(ln), int(col), severity, message.strip())
    plain = _PLAIN.match(line)
    if plain:
        return Finding("mesa", file, None, None, plain.group(1), plain.group(2).strip())
    return None
