"""spirv-val over the SPIR-V that glslang produced from HLSL.

spirv-val reports `error: line 34: <what>` where 34 counts instructions of the binary, not
lines of the source, so findings carry no source line; the instruction follows, indented.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path
from typing import TYPE_CHECKING

from .glslang import output_tail
from .model import CheckResult, Finding
from .tools import Tool

if TYPE_CHECKING:
    from .workers import NativeTools

# glslang -V targets Vulkan 1.0 (SPIR-V 1.0) by default: validate under the same rules.
TARGET_ENV = "vulkan1.0"


def validate_spirv(
    tool: Tool | NativeTools, spv: Path | bytes, source: Path, context: str
) -> CheckResult:
    """Run spirv-val (the CLI, or the library) on `spv` (a file, or a module's bytes),
    compiled from `source`; `context` (e.g. "entry 'vert'") prefixes each message, since the
    findings of several entry points share one file."""
    start = time.perf_counter()
    if isinstance(tool, Tool):
        if isinstance(spv, bytes):  # the CLI reads a file
            with tempfile.NamedTemporaryFile(suffix=".spv") as module:
                module.write(spv)
                module.flush()
                proc = tool.run(["--target-env", TARGET_ENV, module.name])
        else:
            proc = tool.run(["--target-env", TARGET_ENV, str(spv)])
    else:
        proc = tool.validate_spirv(spv)  # the library runs under TARGET_ENV too
    seconds = time.perf_counter() - start
    findings = [
        Finding("spirv-val", source, None, None, severity, f"{context}: {text}")
        for severity, text in parse_spirv_val(proc.stdout + "\n" + proc.stderr)
    ]
    ok = proc.returncode == 0
    if not ok and not any(f.severity == "error" for f in findings):
        why = f"spirv-val failed (exit {proc.returncode}): " + output_tail(proc.stdout, proc.stderr)
        findings.append(Finding("spirv-val", source, None, None, "error", why))
    return CheckResult("spirv-val", source, ok, findings, seconds)


def parse_spirv_val(output: str) -> list[tuple[str, str]]:
    """(severity, message) pairs; indented lines (the offending instruction) are appended."""
    messages: list[tuple[str, str]] = []
    for raw in output.splitlines():
        line = raw.rstrip()
        head, _, rest = line.partition(": ")
        if head in ("error", "warning") and rest:
            messages.append((head, rest.strip()))
        elif messages and line[:1].isspace() and line.strip():
            severity, text = messages[-1]
            messages[-1] = (severity, f"{text} [{line.strip()}]")
    return messages
