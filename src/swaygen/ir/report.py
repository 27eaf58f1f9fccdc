"""The checker's diagnostics: collected (several per file), raised together at the end."""

from __future__ import annotations

from swaygen.diagnostics import Diagnostic, Span


class Abort(Exception):
    """Stop checking the current statement; a diagnostic has been recorded."""


class Report:
    def __init__(self) -> None:
        self.diags: list[Diagnostic] = []

    def err(self, message: str, span: Span | None, hint: str | None = None) -> None:
        self.diags.append(Diagnostic(message, span, hint))

    def fail(self, message: str, span: Span | None, hint: str | None = None):
        self.err(message, span, hint)
        raise Abort

    def unique(self) -> list[Diagnostic]:
        """Each diagnostic once, in source order: by file (in the order the files first came
        up), then line and column. Checking order is not source order (term bodies are checked
        after the effects that call them)."""
        seen = set()
        out = []
        for d in self.diags:
            key = (d.message, d.span)
            if key not in seen:
                seen.add(key)
                out.append(d)
        files: dict[str, int] = {}
        for d in out:
            if d.span is not None:
                files.setdefault(d.span.path, len(files))

        def place(d: Diagnostic) -> tuple[int, int, int]:
            if d.span is None:
                return (len(files), 0, 0)
            return (files[d.span.path], d.span.line, d.span.column)

        return sorted(out, key=place)  # stable: one place's diagnostics keep their order
