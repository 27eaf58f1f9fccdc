"""Map a line of emitted code back to the effect source that produced it.

The printers end every generated statement with `// from <source>:<line>:<col>` (see
back/printer.py); this reads that comment back, so validator messages about emitted files can
point at the .sway line too, with no side files to keep in sync.
"""

from __future__ import annotations

import re
from pathlib import Path

from swaygen.diagnostics import Diagnostic, FileLine, Span
from swaygen.validate.model import Finding

# What the printers write before a statement's source location (back/printer.py's `origin`);
# defined here, with its reader, so the validators need nothing of the back end.
ORIGIN_MARK = "// from "
# (a path may contain spaces, so `.+`)
_ORIGIN = re.compile(re.escape(ORIGIN_MARK) + r"(.+):(\d+):(\d+)\s*$")


def origin_of(emitted: Path, line: int) -> Span | None:
    try:
        lines = emitted.read_text("utf-8").splitlines()
    except OSError:
        return None
    if not 1 <= line <= len(lines):
        return None
    m = _ORIGIN.search(lines[line - 1])
    if not m:
        return None
    ln, col = int(m.group(2)), int(m.group(3))
    return Span(m.group(1), ln, col, ln, col + 1)


def source_file(path: str) -> Path | None:
    """The file a span's path names: a `<library>` is the .sway file shipped in the package."""
    from swaygen.resources import library_path  # import-light: no parser

    return library_path(path[1:-1]) if path.startswith("<") and path.endswith(">") else Path(path)


def origin_sources(span: Span) -> dict[str, str]:
    """{span.path: its text} when the source can be read, so a diagnostic can show the line
    under the caret; else {}."""
    file = source_file(span.path)
    if file is None:
        return {}
    try:
        return {span.path: file.read_text("utf-8")}
    except OSError:
        return {}


def finding_diagnostic(finding: Finding) -> tuple[Diagnostic, dict[str, str]]:
    """A validator's finding as a Diagnostic: found at its line of the emitted file, coming
    from the .sway code that line's origin mark names; with the source text to show."""
    line = finding.line or None
    column = finding.column or None if line else None
    span = origin_of(Path(finding.file), line) if line else None
    diagnostic = Diagnostic(
        finding.message,
        span,
        severity=finding.severity,
        tool=finding.validator,
        emitted=FileLine(str(finding.file), line, column),
    )
    return diagnostic, origin_sources(span) if span else {}
