"""The standard library's reference tables, generated from `std.sway`'s own comments.

Each term's and layout's row is its signature (from the parser) and the first sentence of the
comment block just above it (up to the first `.` followed by white space, or the block's end);
terms are grouped under the `// ---- section ----` line they follow. docs/language.md shows
this text between `<!-- std:begin -->` and `<!-- std:end -->`; a test checks it is current.
Regenerate it with `python -m swaygen.front.stdlib_reference`.
"""

from __future__ import annotations

import re

from swaygen.front.parser import parse
from swaygen.resources import library_path

_SECTION = re.compile(r"^// ---- (.+?) ----$")
_SENTENCE_END = re.compile(r"\.(?=\s)")


def _comment_above(lines: list[str], line: int) -> str:
    """The `//` comment block that ends on the line above `line` (1-based), as one string."""
    block: list[str] = []
    i = line - 2
    while i >= 0 and lines[i].startswith("//") and not _SECTION.match(lines[i]):
        block.insert(0, lines[i][2:].strip())
        i -= 1
    return " ".join(block)


def _first_sentence(text: str) -> str:
    m = _SENTENCE_END.search(text)
    return text[: m.end()] if m else text


def _section_of(lines: list[str], line: int) -> str:
    for i in range(line - 2, -1, -1):
        m = _SECTION.match(lines[i])
        if m:
            return m.group(1)
    return ""


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def markdown_tables() -> str:
    """The terms table (grouped by section) and the layouts table of `import std`."""
    path = library_path("std")
    assert path is not None, "the package ships std.sway"
    text = path.read_text("utf-8")
    lines = text.split("\n")
    module = parse(text, "<std>")
    out = ["| term | what it does |", "|---|---|"]
    section = None
    for t in module.terms:
        here = _section_of(lines, t.span.line)
        if here != section:
            section = here
            out.append(f"| **{_cell(here)}** | |")
        params = ", ".join(p.name for p in t.params)
        summary = _first_sentence(_comment_above(lines, t.span.line))
        out.append(f"| `{t.name}({params})` | {_cell(summary)} |")
    columns: list[str] = []
    for layout in module.layouts:
        for c in layout.channels:
            col = f"{c.attribute}.{c.component}"
            if col not in columns:
                columns.append(col)
    out += ["", "| layout | " + " | ".join(f"`{c}`" for c in columns) + " | what it is |"]
    out.append("|---" * (len(columns) + 2) + "|")
    for layout in module.layouts:
        bound = {f"{c.attribute}.{c.component}": c.name for c in layout.channels}
        cells = [f"`{bound[c]}`" if c in bound else "" for c in columns]
        summary = _first_sentence(_comment_above(lines, layout.span.line))
        out.append(f"| `{layout.name}` | " + " | ".join(cells) + f" | {_cell(summary)} |")
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    print(markdown_tables(), end="")
