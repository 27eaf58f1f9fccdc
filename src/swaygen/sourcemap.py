"""Map a line of emitted code back to the effect source that produced it.

The printers end every generated statement with `// from <source>:<line>:<col>` (see
back/printer.py); this reads that comment back, so validator messages about emitted files can
point at the .sway line too, with no side files to keep in sync.
"""

from __future__ import annotations

import re
from pathlib import Path

from swaygen.back.printer import ORIGIN_MARK
from swaygen.diagnostics import Diagnostic, Span

# The marker the printers write (a path may contain spaces, so `.+`).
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


def render_origin(span: Span) -> str:
    """`note:` with the source line and a caret, when the source can be read."""
    from swaygen.front.loader import library_path

    path = span.path
    if path.startswith("<") and path.endswith(">"):
        lib = library_path(path[1:-1])
        file = lib if lib else None
    else:
        file = Path(path)
    sources = {}
    if file is not None:
        try:
            sources[path] = file.read_text("utf-8")
        except OSError:
            pass
    return Diagnostic("emitted from here", span, severity="note").render(sources)
