"""glslangValidator: GLSL ES batches, HLSL to SPIR-V, and its output format.

glslang prints, for each input file, a header line with the file name as given, then that
file's messages: `ERROR: 0:4: 'x' : undeclared identifier` (GLSL: string index 0, line 4) or
`ERROR: file.hlsl:4: ...` (HLSL). Link messages follow the last header and start with
`Linking`. HLSL parse failures add `file.hlsl(15): error at column 15, HLSL parsing failed.`
"""

from __future__ import annotations

import re
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from .model import CheckResult, Finding
from .tools import Tool

if TYPE_CHECKING:
    from .workers import NativeTools

GLSL_EXT = {"vertex": "vert", "fragment": "frag"}
STAGE_FLAG = {"vertex": "vert", "fragment": "frag"}

_MSG = re.compile(r"^(ERROR|WARNING): (.*)$")
_POS = re.compile(r"^(.*?):(\d+): (.*)$")
_HLSL_COLUMN = re.compile(r"^(.*)\((\d+)\): error at column (\d+), (.*?)\.?$")
_NOISE = (
    re.compile(r"^\d+ compilation errors?\."),
    re.compile(r"^'' : compilation terminated"),
    re.compile(r"^SPIR-V is not generated"),
)


@dataclass
class Message:
    severity: str  # 'error' | 'warning'
    source: str | None  # file name as printed, or the GLSL string index; None for link messages
    line: int | None
    column: int | None
    text: str


def parse_messages(lines: Iterable[str]) -> list[Message]:
    """Parse glslang's messages; indented lines continue the message before them."""
    messages: list[Message] = []
    last: Message | None = None
    for raw in lines:
        line = raw.rstrip()
        if not line:
            last = None
            continue
        if last is not None and line[:1].isspace():
            last.text += " " + " ".join(line.split())
            continue
        last = _parse_line(line)
        if last is not None:
            messages.append(last)
    return messages


def _parse_line(line: str) -> Message | None:
    column_match = _HLSL_COLUMN.match(line)
    if column_match:
        src, ln, col, text = column_match.groups()
        return Message("error", src, int(ln), int(col), text)
    match = _MSG.match(line)
    if not match:
        return None
    severity = "error" if match.group(1) == "ERROR" else "warning"
    body = match.group(2)
    pos = _POS.match(body)
    if pos and not body.startswith("Linking"):
        message = Message(severity, pos.group(1), int(pos.group(2)), None, pos.group(3).strip())
    else:
        message = Message(severity, None, None, None, body.strip())
    return None if any(noise.match(message.text) for noise in _NOISE) else message


def has_error_line(lines: Iterable[str]) -> bool:
    """Any ERROR line at all, including summaries that parse_messages drops as noise."""
    return any(line.startswith("ERROR:") for line in lines)


def split_sections(output: str, names: Sequence[str]) -> tuple[dict[str, list[str]], int]:
    """Split batch output by the header lines (the file names, in argument order).

    Returns each name's lines and how many headers were seen (fewer: the process died).
    """
    sections: dict[str, list[str]] = {name: [] for name in names}
    current: str | None = None
    seen = 0
    for line in output.splitlines():
        if seen < len(names) and line.strip() == names[seen]:
            current = names[seen]
            seen += 1
        elif current is not None:
            sections[current].append(line)
    return sections, seen


def to_findings(
    validator: str, messages: Iterable[Message], default_file: Path, files: Mapping[str, Path]
) -> list[Finding]:
    """Attribute messages: a known source name maps through `files`, others to `default_file`.

    GLSL sources are string indices ('0'), so they land on `default_file`; HLSL sources are
    file names (an unknown name, e.g. an #include'd file, becomes a Path of its own).
    """
    findings = []
    for m in messages:
        if m.source is None or m.source.isdigit():
            file = default_file
        else:
            file = files.get(m.source, Path(m.source))
        findings.append(Finding(validator, file, m.line, m.column, m.severity, m.text))
    return findings


def failure(validator: str, file: Path, message: str, seconds: float = 0.0) -> CheckResult:
    """A failed check with one file-level error (for problems that are not compiler output)."""
    finding = Finding(validator, file, None, None, "error", message)
    return CheckResult(validator, file, False, [finding], seconds)


def output_tail(proc_stdout: str, proc_stderr: str, limit: int = 600) -> str:
    text = " | ".join(
        line.strip() for line in (proc_stdout + "\n" + proc_stderr).splitlines() if line.strip()
    )
    return text[-limit:] if text else "(no output)"


# --- GLSL ES ------------------------------------------------------------------------------


@dataclass(frozen=True)
class GlslUnit:
    """One GLSL ES file to compile on its own: its stage, text, and the file findings name."""

    stage: str  # 'vertex' | 'fragment'
    text: str
    source: Path


def compile_glsl(units: Sequence[GlslUnit], directory: Path, first: int = 0) -> list[CheckResult]:
    """Compile each unit on its own, as `glslangValidator FILE...` does: by the libraries in a
    worker (`workers.native_tools`), or by one CLI batch over copies written to `directory`
    (named from `first` on, so several batches can share it)."""
    from . import tools, workers

    native = workers.native_tools()
    if native is None:
        directory.mkdir(parents=True, exist_ok=True)
        staged = []
        for i, unit in enumerate(units, first):
            # short plain names make the header lines of the batch output unambiguous;
            # glslang picks the stage from the extension
            name = f"{i:04d}.{GLSL_EXT[unit.stage]}"
            (directory / name).write_text(unit.text, "utf-8")
            staged.append((name, unit.source))
        return compile_glsl_batch(tools.find_tool(tools.GLSLANG), directory, staged)
    start = time.perf_counter()
    answers = native.compile_glsl([(unit.stage, unit.text) for unit in units])
    seconds = (time.perf_counter() - start) / max(1, len(units))  # amortised over the batch
    if isinstance(answers, str):  # the worker died
        why = f"glslang batch failed: {answers}"
        return [failure("glslang", unit.source, why, seconds) for unit in units]
    return [
        _glsl_result(log.splitlines(), unit.source, seconds, failed=not parsed)
        for (parsed, log), unit in zip(answers, units, strict=True)
    ]


def compile_glsl_batch(
    tool: Tool, directory: Path, staged: Sequence[tuple[str, Path]]
) -> list[CheckResult]:
    """Compile every staged file (each on its own) in one glslangValidator process."""
    if not staged:
        return []
    names = [name for name, _ in staged]
    start = time.perf_counter()
    proc = tool.run(names, cwd=directory)
    seconds = (time.perf_counter() - start) / len(staged)  # amortised over the batch
    sections, seen = split_sections(proc.stdout, names)
    if len(names) == 1 and proc.returncode == 0 and not proc.stdout.strip():
        seen = 1  # glslang prints a lone file's name only when it has messages
    # Exit 2 means some file failed: if no section shows an ERROR, trust none of them.
    unexplained = proc.returncode == 2 and not any(map(has_error_line, sections.values()))
    if proc.returncode not in (0, 2) or seen != len(names) or unexplained:
        why = f"glslangValidator batch failed (exit {proc.returncode}): "
        why += output_tail(proc.stdout, proc.stderr)
        return [failure("glslang", source, why, seconds) for _, source in staged]
    return [_glsl_result(sections[name], source, seconds) for name, source in staged]


def _glsl_result(
    lines: list[str], source: Path, seconds: float, failed: bool = False
) -> CheckResult:
    findings = to_findings("glslang", parse_messages(lines), source, {})
    failed = failed or has_error_line(lines)
    if failed and not any(f.severity == "error" for f in findings):
        findings.append(Finding("glslang", source, None, None, "error", " ".join(lines).strip()))
    return CheckResult("glslang", source, not failed, findings, seconds)


# --- HLSL -----------------------------------------------------------------------------------


def compile_hlsl(
    tool: Tool | NativeTools,
    source: Path,
    entry: str,
    stage: str,
    spv: Path,
    *,
    report_as: Path | None = None,
    files: Mapping[str, Path] | None = None,
    include_dirs: Sequence[Path] = (),
    text: str | None = None,
) -> CheckResult:
    """Compile one HLSL entry point to SPIR-V (`-D -e <entry> -S <stage> -V`).

    --hlsl-dx9-compatible makes `sampler2D` a combined texture+sampler as in DX9/Cg; without
    it glslang emits invalid SPIR-V for tex2D and rejects tex2Dlod. It does not change how
    Texture2D/SamplerState code compiles.
    report_as: the file to report (default `source`); files: message source name -> file.
    `tool`: the CLI, or the libraries (which read no file: `text` is the source's text).
    """
    report = report_as or source
    names = {str(source): report, **(files or {})}
    args = ["-D", "--hlsl-dx9-compatible", "-e", entry, "-S", STAGE_FLAG[stage], "-V"]
    args += [f"-I{d}" for d in include_dirs] + [str(source), "-o", str(spv)]
    start = time.perf_counter()
    if isinstance(tool, Tool):
        proc = tool.run(args)
    else:
        proc, modules = tool.compile_hlsl([(stage, source, text or "")], entry, args)
        for module in modules.values():
            spv.parent.mkdir(parents=True, exist_ok=True)
            spv.write_bytes(module)
    seconds = time.perf_counter() - start
    lines = [line for line in proc.stdout.splitlines() if line.strip() != str(source)]
    messages = [_entry_point_error(m, entry, stage) for m in parse_messages(lines)]
    findings = to_findings("glslang", messages, report, names)
    failed = (
        proc.returncode != 0
        or any(m.severity == "error" for m in messages)
        or has_error_line(lines)
        or not spv.is_file()
    )
    if failed and not any(f.severity == "error" for f in findings):
        why = f"compile failed (exit {proc.returncode}): " + output_tail(proc.stdout, proc.stderr)
        findings.append(Finding("glslang", report, None, None, "error", why))
    return CheckResult("glslang", report, not failed, findings, seconds)


ENTRY_ALIAS = "sway_entry_point"


def compile_hlsl_program(
    tool: Tool | NativeTools,
    text: str,
    entries: Mapping[str, str],
    workdir: Path,
    *,
    report_as: Path,
    files: Mapping[str, Path] | None = None,
    include_dirs: Sequence[Path] = (),
    legalize: bool = True,
) -> tuple[CheckResult, dict[str, Path | bytes]]:
    """Compile a program's entry points (vertex, fragment) to SPIR-V in ONE glslang process,
    which also links the stages. glslang's HLSL start-up costs ~40 ms a process, more than the
    compile itself; `-e` names one entry for all stages, so each stage gets a copy of the source
    whose own entry is renamed to a common name by `#define`, and `#line 1` keeps line numbers.
    Returns the check and each stage's SPIR-V: the CLI's file, or the libraries' bytes (they
    are given the copies' texts and touch no file: making and removing a folder per program
    cost more wall time than the compiles on this machine's disk). legalize=False: `-Od`
    (see plugin.compile_hlsl_program)."""
    if isinstance(tool, Tool):
        workdir.mkdir(parents=True, exist_ok=True)
    staged: dict[str, Path] = {}
    units = []
    for stage, entry in entries.items():
        copy = workdir / f"program.{STAGE_FLAG[stage]}"
        unit = f"#define {entry} {ENTRY_ALIAS}\n#line 1\n{text}"
        if isinstance(tool, Tool):
            copy.write_text(unit, "utf-8")
        staged[stage] = copy
        units.append((stage, copy, unit))
    stage_of = {str(p): stage for stage, p in staged.items()} | {
        p.name: stage for stage, p in staged.items()
    }
    names = {name: report_as for name in stage_of} | dict(files or {})
    args = ["-D", "--hlsl-dx9-compatible", "-e", ENTRY_ALIAS, "-V"]
    args += [] if legalize else ["-Od"]
    args += [f"-I{d}" for d in include_dirs] + [str(p) for p in staged.values()]
    outputs: dict[str, Path | bytes]
    start = time.perf_counter()
    if isinstance(tool, Tool):
        proc = tool.run(args, cwd=workdir)
        files_out = {stage: workdir / f"{STAGE_FLAG[stage]}.spv" for stage in staged}
        outputs = {stage: path for stage, path in files_out.items() if path.is_file()}
    else:
        proc, modules = tool.compile_hlsl(units, ENTRY_ALIAS, args)
        outputs = dict(modules)
    seconds = time.perf_counter() - start
    lines = [line for line in proc.stdout.splitlines() if line.strip() not in stage_of]
    messages = []
    for m in parse_messages(lines):
        stage = stage_of.get(m.source or "")
        if stage is not None:
            m = _entry_point_error(m, entries[stage], stage)
        elif "Entry point not found" in m.text:
            m = Message("error", m.source, m.line, m.column, f"entry point not found: {m.text}")
        messages.append(m)
    findings = to_findings("glslang", messages, report_as, names)
    failed = (
        proc.returncode != 0
        or any(m.severity == "error" for m in messages)
        or has_error_line(lines)
        or set(outputs) != set(staged)
    )
    if failed and not any(f.severity == "error" for f in findings):
        why = f"compile failed (exit {proc.returncode}): " + output_tail(proc.stdout, proc.stderr)
        findings.append(Finding("glslang", report_as, None, None, "error", why))
    return CheckResult("glslang", report_as, not failed, findings, seconds), outputs


def _entry_point_error(message: Message, entry: str, stage: str) -> Message:
    # glslang only *warns* about a missing entry point (exit code 0): make it an error.
    if "Entry point not found" in message.text:
        text = f"entry point '{entry}' not found ({stage} stage)"
        return Message("error", message.source, message.line, message.column, text)
    return message
