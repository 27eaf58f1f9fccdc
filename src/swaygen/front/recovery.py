"""Report every independent syntax error in a file, not only the first.

LALR parsers stop at the first error, and resuming inside a broken expression mostly produces
follow-on noise. This recovers at boundaries the language makes reliable instead: every
top-level item (`import`, `term`, `layout`, `effect`) and every statement of an effect starts
with a keyword at a known bracket depth. Each piece is parsed on its own, in a copy of the text
where everything else is blanked (newlines kept, so lines and columns stay exact), and each
piece's first error is reported.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import replace

TOP_KEYWORDS = ("import", "term", "layout", "effect")
STATEMENT_KEYWORDS = (
    "layout", "channel", "param", "input", "variants", "let", "displace", "coverage", "shade",
)  # fmt: skip
_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def blank(text: str, keep: list[tuple[int, int]]) -> str:
    """`text` with every character outside the kept ranges replaced by a space (newlines
    stay, so positions are unchanged)."""
    out = [c if c == "\n" else " " for c in text]
    for a, b in keep:
        out[a:b] = text[a:b]
    return "".join(out)


def code_only(text: str) -> str:
    """Comments and strings blanked, for scanning brackets and keywords. An unterminated block
    comment is left in place: parsing that piece reports it."""
    out = list(text)
    i, n = 0, len(text)
    while i < n:
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            if j < 0:
                break
            j += 2
        elif text[i] == '"':
            j = text.find('"', i + 1)
            j = n if j < 0 else j + 1
        else:
            i += 1
            continue
        for k in range(i, j):
            if out[k] != "\n":
                out[k] = " "
        i = j
    return "".join(out)


def split_at_keywords(
    code: str, start: int, end: int, keywords: tuple[str, ...]
) -> list[tuple[int, int]]:
    """Ranges of [start, end) that each begin with one of `keywords` at bracket depth 0
    (relative to `start`). Text before the first keyword is its own range."""
    cuts = [start]
    # A closer pops back to its own opener, so a `(` left open inside a statement does not
    # hide every later statement: `}` still ends the block it belongs to.
    stack: list[str] = []
    i = start
    while i < end:
        c = code[i]
        if c in "{([":
            stack.append(c)
        elif c in _OPENER:
            if _OPENER[c] in stack:
                while stack.pop() != _OPENER[c]:
                    pass
        elif not stack and _word_start(c) and (i == 0 or not _ident(code[i - 1])):
            m = _WORD.match(code, i)
            if m.group() in keywords and i != start:
                cuts.append(i)
            i = m.end()
            continue
        i += 1
    cuts.append(end)
    return [(a, b) for a, b in zip(cuts, cuts[1:], strict=False) if code[a:b].strip()]


_OPENER = {"}": "{", ")": "(", "]": "["}


def _word_start(c: str) -> bool:
    return c.isascii() and (c.isalpha() or c == "_")


def _ident(c: str) -> bool:
    return (c.isascii() and c.isalnum()) or c in "_."


def collect_errors(text: str, parse_one: Callable[[str], object | None]) -> list:
    """Every piece's first error. `parse_one(masked_text)` returns an error or None."""
    code = code_only(text)
    errors = []
    for a, b in split_at_keywords(code, 0, len(code), TOP_KEYWORDS):
        error = parse_one(blank(text, [(a, b)]))
        if error is None:
            continue
        inner = (
            _statement_errors(text, code, a, b, parse_one)
            if _starts_with(code, a, "effect")
            else []
        )
        errors.extend(inner or [error])
    return errors


def _statement_errors(text: str, code: str, a: int, b: int, parse_one) -> list:
    """For a broken effect: parse its header with one statement at a time."""
    brace = code.find("{", a, b)
    if brace < 0:
        return []
    close = _matching(code, brace, b)
    body_end = close if close is not None else b
    errors = []
    starts: list[int] | None = None
    for s, e in split_at_keywords(code, brace + 1, body_end, STATEMENT_KEYWORDS):
        keep = [(a, brace + 1), (s, e)]
        if close is not None:
            keep.append((close, close + 1))
            masked = blank(text, keep)
        else:
            masked = blank(text, keep) + "}"  # the effect's own unclosed brace is reported once
        error = parse_one(masked)
        if error is not None:
            if starts is None:  # line starts, for the errors' offsets: found once
                starts = [0] + [i + 1 for i, c in enumerate(text) if c == "\n"]
            errors.append(_within(error, text, code, starts, s, e, close is None))
    errors = [x for x in errors if x is not None]
    if close is None:
        # the whole effect, for its unclosed brace; its first error is a statement's (already
        # reported above) where a statement is broken before the end
        whole = parse_one(blank(text, [(a, b)]))
        if whole is not None and errors and "end of file" not in getattr(whole, "message", ""):
            whole = parse_one(blank(text, [(a, brace + 1)]))  # the header alone: its `{`
        if whole is not None:
            errors.append(whole)
    return errors


def _within(error, text: str, code: str, starts: list[int], s: int, e: int, synthetic: bool):
    """A statement's error found past its end: the parser reached the effect's `}` (or, for an
    unclosed effect, the `}` recovery added, which is no character of the file) still inside
    the statement. It is reported where the statement stops, as its own end. Except where the
    statement leaves a bracket open in an unclosed effect: the whole effect's error names that
    bracket (`this ( is never closed`), so this one is dropped."""
    span = getattr(error, "span", None)
    if span is None:
        return error
    at = starts[min(span.line, len(starts)) - 1] + span.column - 1
    if at < e:
        return error
    if synthetic and _leaves_open(code, s, e):
        return None
    last = len(code[s:e].rstrip()) + s  # just after the statement's last character
    line = text.count("\n", 0, last) + 1
    col = last - (text.rfind("\n", 0, last) + 1) + 1
    word = _WORD.match(code, s)
    what = f"`{word.group()}`" if word else "statement"
    expected = error.message.split(", expected ", 1)
    message = f"unexpected end of this {what}" + (
        f", expected {expected[1]}" if len(expected) == 2 else ""
    )
    return replace(
        error,
        message=message,
        span=replace(span, line=line, column=col, end_line=line, end_column=col + 1),
    )


def _leaves_open(code: str, s: int, e: int) -> bool:
    """Whether code[s:e] opens a bracket it does not close."""
    depth = 0
    for c in code[s:e]:
        if c in "{([":
            depth += 1
        elif c in "})]" and depth:
            depth -= 1
    return depth > 0


def _matching(code: str, open_at: int, end: int) -> int | None:
    """The `}` that closes the `{` at open_at, with the same rule as split_at_keywords."""
    stack: list[str] = []
    for i in range(open_at, end):
        c = code[i]
        if c in "{([":
            stack.append(c)
        elif c in _OPENER and _OPENER[c] in stack:
            while stack.pop() != _OPENER[c]:
                pass
            if not stack:
                return i
    return None


def _starts_with(code: str, i: int, word: str) -> bool:
    m = _WORD.match(code, i + len(code[i:]) - len(code[i:].lstrip()))
    return bool(m) and m.group() == word
