"""WGSL validation by naga inside wgpu-native (wgpu-py), in-process.

One adapter+device per process, created lazily (~0.3-0.8 s); each module then takes well under
a millisecond. A bad module raises wgpu.GPUValidationError whose text is a codespan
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
import tempfile
import threading
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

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


def _open_device() -> tuple[Any, str]:
    if not os.environ.get("XDG_RUNTIME_DIR"):
        # The Vulkan loader warns on stderr without one; mkdtemp makes it private (0700).
        runtime_dir = tempfile.mkdtemp(prefix="swaygen-xdg-")
        atexit.register(shutil.rmtree, runtime_dir, ignore_errors=True)
        os.environ["XDG_RUNTIME_DIR"] = runtime_dir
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
