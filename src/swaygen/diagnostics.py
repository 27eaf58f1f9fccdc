"""Source spans and user-facing diagnostics (gcc/rustc style: path:line:col, source line, caret)."""

from __future__ import annotations

from dataclasses import dataclass, field

MAX_SHOWN = 120  # source characters shown in a diagnostic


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


@dataclass
class Diagnostic:
    message: str
    span: Span | None = None
    hint: str | None = None
    severity: str = "error"

    def render(self, sources: dict[str, str] | None = None) -> str:
        """Format as `path:line:col: error: message`, the source line, a caret and a hint."""
        where = f"{self.span}: " if self.span else ""
        lines = [f"{where}{self.severity}: {self.message}"]
        text = (sources or {}).get(self.span.path) if self.span else None
        if self.span and text is not None:
            src_lines = text.splitlines()
            if 1 <= self.span.line <= len(src_lines):
                src = src_lines[self.span.line - 1].expandtabs(1)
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
                lines.append(" " * (len(gutter) + col - 1) + "^" * max(1, width))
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
