"""Source spans and user-facing diagnostics (gcc/rustc style: path:line:col, source line, caret)."""

from __future__ import annotations

import re
import unicodedata
from dataclasses import dataclass, field

MAX_SHOWN = 120  # source characters shown in a diagnostic

# The language's line ends (see front/source.py): LF, CR LF, bare CR. Not str.splitlines(),
# which also splits at form feed, U+2028 and others the parser does not count as line ends.
_LINE_ENDS = re.compile(r"\r\n|\r|\n")


def source_lines(text: str) -> list[str]:
    """The lines of `text` as the parser numbers them (line 1 is element 0)."""
    lines = _LINE_ENDS.split(text)
    if lines and lines[-1] == "":
        lines.pop()  # a final line end does not start another line
    return lines


def line_col(prefix: str) -> tuple[int, int]:
    """The 1-based line and column just after `prefix` (the text before a position)."""
    ends = list(_LINE_ENDS.finditer(prefix))
    if not ends:
        return 1, len(prefix) + 1
    return len(ends) + 1, len(prefix) - ends[-1].end() + 1


def shown_line(line: str) -> str:
    """A source line as printed under a diagnostic: one cell per character, so the caret lines
    up. A tab becomes a space, any other control, format or separator character (form feed,
    U+2028, a byte-order mark, a zero-width space) becomes U+FFFD, so nothing invisible or
    cursor-moving reaches the terminal."""
    return "".join(
        " " if c == "\t" else c if c == " " or unicodedata.category(c)[0] not in "CZ" else "\ufffd"
        for c in line
    )


def cells(text: str) -> int:
    """Terminal columns `text` takes: East Asian wide characters take two, combining marks
    none (so the caret stands under the right character after `// 風` or `é`)."""
    return sum(
        0 if unicodedata.combining(c) else 2 if unicodedata.east_asian_width(c) in "WF" else 1
        for c in text
    )


@dataclass(frozen=True)
class Span:
    """A region of one source file; lines and columns are 1-based, end is exclusive."""

    path: str
    line: int
    column: int
    end_line: int
    end_column: int

    def __str__(self) -> str:
        return f"{self.path}:{self.line}:{self.column}"


@dataclass(frozen=True)
class FileLine:
    """A place in a file swaygen wrote (or a validator read): line and column when known."""

    path: str
    line: int | None = None
    column: int | None = None

    def __str__(self) -> str:
        where = self.path
        if self.line is not None:
            where += f":{self.line}" + (f":{self.column}" if self.column is not None else "")
        return where


TOOL = "swaygen"  # Diagnostic.tool of swaygen's own diagnostics (front end, checker, build)


@dataclass
class Diagnostic:
    """One message for the user. `tool` is who found it: swaygen, or a validator (glslang,
    spirv-val, mesa, naga, godot, mcs...). A validator's finding in an emitted file has
    `emitted` (where it was found) and, when that line has an origin mark, `span` (the .sway
    code the line came from)."""

    message: str
    span: Span | None = None
    hint: str | None = None
    severity: str = "error"  # 'error' | 'warning' | 'note'
    tool: str = TOOL
    emitted: FileLine | None = None

    def render(self, sources: dict[str, str] | None = None) -> str:
        """Format as `path:line:col: error: message`, the source line, a caret and a hint.
        A validator's finding heads with the emitted file's place, then a `note:` at the
        .sway line it came from."""
        tool = f"[{self.tool}] " if self.tool != TOOL else ""
        if self.emitted is not None:
            lines = [f"{self.emitted}: {self.severity}: {tool}{self.message}"]
            if self.span is not None:
                lines.append(
                    Diagnostic("emitted from here", self.span, severity="note").render(sources)
                )
            if self.hint:
                lines.append(f"  = hint: {self.hint}")
            return "\n".join(lines)
        where = f"{self.span}: " if self.span else ""
        lines = [f"{where}{self.severity}: {tool}{self.message}"]
        text = (sources or {}).get(self.span.path) if self.span else None
        if self.span and text is not None:
            src_lines = source_lines(text)
            if 1 <= self.span.line <= len(src_lines):
                src = shown_line(src_lines[self.span.line - 1])
                col = self.span.column
                width = (
                    self.span.end_column - col
                    if self.span.end_line == self.span.line
                    else len(src) - col + 1
                )
                if len(src) > MAX_SHOWN:  # show a window around the column, not the whole line
                    start = max(0, col - 1 - MAX_SHOWN // 2)
                    src = ("..." if start else "") + src[start : start + MAX_SHOWN] + "..."
                    col = col - start + (3 if start else 0)
                    width = min(width, MAX_SHOWN)
                gutter = f"{self.span.line:>4} | "
                lines.append(gutter + src)
                pad = cells(src[: col - 1])
                carets = cells(src[col - 1 : col - 1 + width]) if width > 0 else 1
                lines.append(" " * (len(gutter) + pad) + "^" * max(1, carets))
        if self.hint:
            lines.append(f"  = hint: {self.hint}")
        return "\n".join(lines)


@dataclass
class SwayError(Exception):
    """One or more user errors in effect sources; carries the texts needed to render them."""

    diagnostics: list[Diagnostic]
    sources: dict[str, str] = field(default_factory=dict)

    def __str__(self) -> str:
        return self.render()

    def render(self) -> str:
        return "\n".join(d.render(self.sources) for d in self.diagnostics)


def error(message: str, span: Span | None = None, hint: str | None = None) -> SwayError:
    return SwayError([Diagnostic(message, span, hint)])


def did_you_mean(name: str, candidates: list[str] | set[str]) -> str | None:
    import difflib

    close = difflib.get_close_matches(name, sorted(candidates), n=1, cutoff=0.6)
    return f"did you mean `{close[0]}`?" if close else None
