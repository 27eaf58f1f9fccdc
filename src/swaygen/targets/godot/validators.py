"""The Godot target's validators: the real Godot 4.6 compiler, or glslang on a translated copy.

`--godot-engine` (validator option `godot_engine`): `on` needs the real engine (a missing one
is an error), `off` uses the fallback, `auto` (default) the real engine when Chromium and the
Godot web export are found, else the fallback plus one notice saying so and how to enable it.
"""

from __future__ import annotations

import re
import threading
from concurrent.futures import Future
from pathlib import Path

from swaygen.validate.executor import Executor
from swaygen.validate.model import CheckResult, Finding, ValidatorUnavailable
from swaygen.validate.plugin import GLSLANG, Checks, Run, Validator, Work

OPTION = "godot_engine"
MODES = ("auto", "on", "off")


class GodotEngineCheck(Validator):
    """Each .gdshader through Godot 4.6 itself (compiled and drawn), one engine per process,
    on its own thread."""

    name = "godot"
    tools = {"godot": "Godot 4.6's own shader compiler (headless) on an emitted .gdshader"}

    def __init__(self) -> None:
        self._engine = None
        self._located: tuple[Path, Path] | None = None
        self._version = ""
        self._lock = threading.Lock()
        self._thread = Executor(max_workers=1, thread_name_prefix="swaygen-godot")

    def available(self) -> str | None:
        """Why the real engine cannot run here, or None."""
        from . import engine

        try:
            engine.locate()
        except ValidatorUnavailable as exc:
            return str(exc)
        return None

    def prepare(self) -> str:
        from . import engine

        located = engine.locate()  # every time: the environment may have changed
        with self._lock:
            if self._engine is not None and self._located != located:
                self._engine.close()
                self._engine = None
            if self._engine is None:
                godot = engine.GodotEngine(*located)
                self._version = godot.start()
                self._engine, self._located = godot, located
        return self._version

    def identity(self) -> str:
        from . import engine

        return f"godot {engine.WEB_PACKAGE}@{engine.WEB_VERSION}"

    def plan(self, work: list[Work], run: Run) -> None:
        for w in work:
            path, text = Path(w.job.files["module"]), w.texts["module"]
            future: Future[Checks] = self._thread.submit(
                lambda i=w.index, p=path, t=text: [(i, self._check(p, t))]
            )
            run.future([w.index], future)

    def _check(self, path: Path, text: str) -> CheckResult:
        import time

        assert self._engine is not None
        start = time.perf_counter()
        try:
            messages = self._engine.check(text)
        except ValidatorUnavailable as exc:
            finding = Finding("godot", path, None, None, "error", f"Godot check failed: {exc}")
            return CheckResult("godot", path, False, [finding], time.perf_counter() - start)
        findings = [Finding("godot", path, m.line, None, "error", m.message) for m in messages]
        return CheckResult("godot", path, not findings, findings, time.perf_counter() - start)


# --- the fallback ----------------------------------------------------------------------------

# Godot's built-ins that generated code uses, as plain variables: enough for glslang to
# type-check the shader's own code. Not Godot: the real check is GodotEngineCheck.
_PRELUDE = """#version 450
float TIME; vec3 VERTEX; vec3 NORMAL; vec3 TANGENT; vec3 BINORMAL; vec4 COLOR; vec2 UV; vec2 UV2;
mat4 MODEL_MATRIX; mat4 VIEW_MATRIX; mat4 PROJECTION_MATRIX; mat3 MODEL_NORMAL_MATRIX;
vec3 ALBEDO; float ALPHA; float ALPHA_SCISSOR_THRESHOLD;
const float PI = 3.14159265358979; const float TAU = 6.28318530717959;
#line 1
"""
_EPILOGUE = "\nvoid main() { vertex(); fragment(); }\n"
_HEADER = re.compile(r"^\s*(?:shader_type|render_mode)\b[^;]*;")
# `uniform T name[N] : hints = default;` -> `uniform T name[N] = default;`
_HINTS = re.compile(r"^(\s*uniform\s+\w+\s+\w+(?:\[\d+\])?)\s*:[^=;]*(=[^;]*)?;")


def translate(text: str) -> str:
    """A .gdshader as desktop GLSL 4.50, line for line (line N of the result's body is line
    N of the shader)."""
    lines = []
    for line in text.split("\n"):
        if _HEADER.match(line):
            line = ""
        else:
            line = _HINTS.sub(lambda m: f"{m.group(1)} {m.group(2) or ''};", line)
        lines.append(line)
    return _PRELUDE + "\n".join(lines) + _EPILOGUE


class GodotFallback(Validator):
    """glslang on a GLSL translation of each .gdshader: checks the generated code's types,
    names and syntax, not Godot's own rules."""

    name = "godot-fallback"
    tools = GLSLANG

    def warm_up(self):
        from swaygen.validate.plugin import warm_glslang

        return warm_glslang

    def prepare(self) -> str:
        from swaygen.validate.plugin import glslang_description

        return f"{glslang_description()} on a GLSL translation (not Godot itself)"

    def plan(self, work: list[Work], run: Run) -> None:
        from swaygen.validate.glslang import GlslUnit
        from swaygen.validate.plugin import submit_glsl

        units = [
            GlslUnit("fragment", translate(w.texts["module"]), Path(w.job.files["module"]))
            for w in work
        ]
        submit_glsl(run, units, [w.index for w in work], run.tmp / "godot")


ENGINE = GodotEngineCheck()
FALLBACK = GodotFallback()


def _mode(options: dict[str, str]) -> str:
    mode = options.get(OPTION, "auto")
    if mode not in MODES:
        raise ValueError(f"{OPTION} must be one of {MODES}, got {mode!r}")
    return mode


def chosen(options: dict[str, str]) -> list[Validator]:
    mode = _mode(options)
    if mode == "on" or (mode == "auto" and ENGINE.available() is None):
        return [ENGINE]
    return [FALLBACK]


def notices(options: dict[str, str]) -> list[str]:
    mode = _mode(options)
    if mode == "off":
        return [
            "godot: the real Godot check is off (--godot-engine off); glslang checked a translation"
        ]
    if mode == "auto":
        why = ENGINE.available()
        if why is not None:
            return [
                "godot: the real Godot 4.6 check did not run (glslang checked a translation): "
                + why
            ]
    return []
