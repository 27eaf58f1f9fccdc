"""WGSL validation by naga inside wgpu-native (wgpu-py), in a worker process.

One adapter+device per process, created lazily; each module then takes well under a
millisecond. Opening the device costs ~1.1 s of CPU, ~90 % of it cffi parsing wgpu's C
declarations, and holds the interpreter lock, so a thread cannot hide it: `NagaProcess` opens
it in a child process (`python -m swaygen.validate.naga`), started when validation starts or,
for a build that will validate everything, before codegen (`start_early`), and sends it every
module of a run at once. A bad module raises wgpu.GPUValidationError whose text is a codespan
diagnostic:

    Shader validation error: Entry point vs_main at Vertex is invalid
      ┌─ swaygen:3:97
      ...
      = The type of [6] doesn't match the type stored in [5]
"""

from __future__ import annotations

import atexit
import os
import re
import shutil
import sys
import threading
import time
from collections.abc import Mapping, Sequence
from concurrent.futures import Future
from pathlib import Path
from typing import Any

from swaygen import scratch
from swaygen.stopping import held

from .executor import Executor
from .model import CheckResult, Finding, ValidatorUnavailable

_LABEL = "swaygen"
_HINT = "install wgpu (pip install wgpu) and a GPU or Mesa (llvmpipe/lavapipe) driver"
_LOCATION = re.compile(r"(?:┌─|-->) .*:(\d+):(\d+)\s*$")  # unicode or ASCII codespan
_HEADLINE = re.compile(r"^Shader (?:'[^']*' )?(.*)$")
_STAGE_ATTR = {"vertex": "@vertex", "fragment": "@fragment", "compute": "@compute"}

_lock = threading.Lock()
_device: Any = None
_info = ""


def _get_device() -> Any:
    global _device, _info
    with _lock:
        if _device is None:
            _device, _info = _open_device()
        return _device


def ensure_runtime_dir() -> None:
    """Give this process an XDG_RUNTIME_DIR where it has none, removed at exit: the Vulkan
    loader warns on stderr without one; mkdtemp makes it private (0700)."""
    if not os.environ.get("XDG_RUNTIME_DIR"):
        runtime_dir = scratch.mkdtemp("swaygen-xdg-")
        atexit.register(shutil.rmtree, runtime_dir, ignore_errors=True)
        os.environ["XDG_RUNTIME_DIR"] = runtime_dir


def _open_device() -> tuple[Any, str]:
    ensure_runtime_dir()
    try:
        import wgpu

        adapter = wgpu.gpu.request_adapter_sync()
        if adapter is None:
            raise RuntimeError("no adapter found")
        device = adapter.request_device_sync()
    except Exception as exc:
        raise ValidatorUnavailable(f"naga (wgpu) unavailable: {exc}; {_HINT}") from exc
    info = adapter.info
    desc = f"{info.get('device', '?')} ({info.get('backend_type', '?')})"
    native = getattr(getattr(wgpu.backends, "wgpu_native", None), "__version__", "?")
    return device, f"wgpu {wgpu.__version__} (wgpu-native {native}), {desc}"


def ensure_device() -> str:
    """Open the device now (raises ValidatorUnavailable); returns a description of it."""
    _get_device()
    return _info


def validate_wgsl(path: Path, text: str, entries: Mapping[str, str]) -> CheckResult:
    """Parse and validate a WGSL module; check the named entry points are declared."""
    import wgpu

    device = _get_device()
    start = time.perf_counter()
    findings: list[Finding] = []
    try:
        device.create_shader_module(code=text, label=_LABEL)
    except wgpu.GPUValidationError as exc:
        findings.append(parse_diagnostic(str(getattr(exc, "message", exc)), path))
    findings += check_entry_points(path, text, entries)
    ok = not any(f.severity == "error" for f in findings)
    return CheckResult("naga", path, ok, findings, time.perf_counter() - start)


def parse_diagnostic(text: str, path: Path) -> Finding:
    """One finding from a codespan diagnostic: headline, `= note` lines, first location."""
    line = column = None
    headline = ""
    notes: list[str] = []
    for raw in text.splitlines():
        stripped = raw.strip()
        location = _LOCATION.search(stripped)
        if location and line is None:
            line, column = int(location.group(1)), int(location.group(2))
        elif stripped.startswith("Shader ") and not headline:
            match = _HEADLINE.match(stripped)
            headline = match.group(1) if match else stripped
        elif stripped.startswith("= ") and stripped[2:] not in notes:
            notes.append(stripped[2:])
    message = "; ".join([headline or " ".join(text.split())] + notes)
    return Finding("naga", path, line, column, "error", message)


def check_entry_points(path: Path, text: str, entries: Mapping[str, str]) -> list[Finding]:
    """An error for each entry in `entries` (stage -> name) not declared with its stage."""
    code = _strip_comments(text)
    findings = []
    for stage, name in entries.items():
        attr = _STAGE_ATTR.get(stage, f"@{stage}")
        if not re.search(rf"{attr}\s+fn\s+{re.escape(name)}\s*\(", code):
            message = f"{stage} entry point '{name}' not found (expected `{attr} fn {name}(`)"
            findings.append(Finding("naga", path, None, None, "error", message))
    return findings


def _strip_comments(text: str) -> str:
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.DOTALL)
    return re.sub(r"//[^\n]*", "", text)


# --- the worker process -------------------------------------------------------------------

Module = tuple[Path, str, dict[str, str]]  # path, text, entry points


class NagaProcess:
    """The naga worker: started without waiting; `submit` sends a run's modules from its own
    thread and returns their checks (ValidatorUnavailable if naga cannot run)."""

    def __init__(self) -> None:
        self._worker: Any = None
        self._lock = threading.Lock()
        self._thread = Executor(1, thread_name_prefix="swaygen-naga")
        self._info = ""
        self._runtime_dir: str | None = None  # the worker's XDG_RUNTIME_DIR, if made here

    def start(self) -> None:
        from . import workers

        with self._lock:
            if self._worker is None or self._worker.proc.poll() is not None:
                package = str(Path(__file__).resolve().parents[2])  # swaygen's own folder
                env = dict(os.environ)
                env["PYTHONPATH"] = os.pathsep.join(
                    p for p in (package, env.get("PYTHONPATH")) if p
                )
                if not env.get("XDG_RUNTIME_DIR"):
                    # Made (0700) and removed here, not in the worker: close() may kill the
                    # worker, and a signal may end it, before its own exit handlers run.
                    if self._runtime_dir is None:
                        with held():  # a stop between the mkdir and the name kept leaks it
                            self._runtime_dir = scratch.mkdtemp("swaygen-xdg-")
                    env["XDG_RUNTIME_DIR"] = self._runtime_dir
                self._worker = workers.Worker([sys.executable, "-m", __name__], env)
                self._info = ""

    def ready(self) -> str:
        """Wait for the device; its description. Raises ValidatorUnavailable."""
        self.start()
        with self._lock:
            if not self._info:
                try:
                    kind, detail = self._worker.receive()
                except EOFError:
                    raise ValidatorUnavailable(
                        f"naga (wgpu) worker {self._worker.died()} on start; {_HINT}"
                    ) from None
                if kind != "ready":
                    raise ValidatorUnavailable(detail)
                self._info = detail
            return self._info

    def submit(self, modules: Sequence[Module]) -> Future[list[CheckResult]]:
        self.start()
        return self._thread.submit(self._validate, list(modules))

    def _validate(self, modules: list[Module]) -> list[CheckResult]:
        self.ready()
        with self._lock:
            try:
                return self._worker.call("validate", modules)
            except EOFError:
                why = f"naga (wgpu) worker {self._worker.died()}"
        return [
            CheckResult("naga", path, False, [Finding("naga", path, None, None, "error", why)], 0.0)
            for path, _, _ in modules
        ]

    def close(self) -> None:
        with self._lock:
            if self._worker is not None:
                if not self._info:  # started early but never used: do not wait for the device
                    self._worker.proc.kill()
                self._worker.close()
                self._worker = None
            if self._runtime_dir is not None:
                shutil.rmtree(self._runtime_dir, ignore_errors=True)
                self._runtime_dir = None


_process: NagaProcess | None = None
_process_lock = threading.Lock()


def worker() -> NagaProcess:
    """The process's naga worker (created, not started)."""
    global _process
    with _process_lock:
        if _process is None:
            _process = NagaProcess()
            atexit.register(_process.close)
        return _process


def start_early() -> None:
    """Start the worker now, so that the device opens while swaygen generates code."""
    worker().start()


def serve() -> None:
    """Worker loop (python -m swaygen.validate.naga): open the device, then validate each
    request's modules. The answers go to the original stdout; wgpu's prints to stderr."""
    from .native import receive, send

    answers = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)
    try:
        info = ensure_device()
    except ValidatorUnavailable as exc:
        send(answers, ("error", str(exc)))
        return
    send(answers, ("ready", info))
    while True:
        try:
            _, (modules,) = receive(sys.stdin.buffer)  # type: ignore[misc]
        except EOFError:
            return
        send(answers, [validate_wgsl(path, text, entries) for path, text, entries in modules])


if __name__ == "__main__":
    serve()
