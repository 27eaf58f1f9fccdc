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
        seen = set()
        out = []
        for d in self.diags:
            key = (d.message, d.span)
            if key not in seen:
                seen.add(key)
                out.append(d)
        return out
