"""Source text before the grammar sees it: line ends, comments, and what a stray character is.

Line ends (the language's definition, the one GLSL ES uses in its section 3.1): LF, CR LF and
a bare CR each end a line; nothing else does. Form feed and vertical tab are white space;
U+2028, U+2029 and U+0085 are ordinary characters (allowed in comments and strings, an error
elsewhere). `diagnostics.source_lines` splits text by the same rule, so the line a diagnostic
shows is the line the parser counted.

Comments are removed here, not by the grammar: `lexer_text` replaces every comment by spaces
(line ends kept) in one linear scan, so a 20 MB comment costs a few copies of the text, never a
20 MB regular-expression match inside lark (the old `/\\*(.|\\n)*?\\*/` terminal needed ~150
bytes per character of comment). Every offset, line and column is unchanged.
"""

from __future__ import annotations

import re
import unicodedata
from dataclasses import dataclass

BOM = "\ufeff"

# The longest name (identifier) the language takes. Names become parts of longer names and of
# file names (`sway_u_NAME`, `_SwayNAME`, `<effect>_<variant>.gles300.vert`); GLSL ES 1.00
# allows 1024 characters per identifier and file systems 255 bytes per file name.
MAX_NAME_LENGTH = 255

# What the scan stops at: a whole line comment, a whole string (a `//` inside one is not a
# comment; strings end at a line end, as the grammar's STRING does), or the start of a block
# comment, whose end is found with str.find. Every character is looked at once: linear time.
_NEXT = re.compile(r'//[^\r\n]*|/\*|"[^"\r\n]*"?')
_NOT_LINE_END = re.compile(r"[^\r\n]+")


@dataclass(frozen=True)
class LexerText:
    """The text lark parses: comments blanked, each CR made a line end that lark counts."""

    text: str
    unterminated_comment: int | None  # offset of a `/*` that is never closed, if any


def lexer_text(text: str) -> LexerText:
    """`text` with comments replaced by spaces, CR LF as space + LF and a bare CR as LF (lark
    counts only LF). Same length, so offsets into it are offsets into `text`. An unclosed
    `/*` is blanked to the end and reported by offset."""
    pieces: list[str] = []
    copied = scan = 0  # text[:copied] is in `pieces`; the next search starts at `scan`
    unterminated = None
    search = _NEXT.search
    while (m := search(text, scan)) is not None:
        start, end = m.span()
        if text[start] == '"':
            scan = end
            continue
        if text[start + 1] == "*":
            close = text.find("*/", start + 2)
            if close < 0:
                unterminated, end = start, len(text)
            else:
                end = close + 2
        pieces.append(text[copied:start])
        pieces.append(_blank(text[start:end]))
        copied = scan = end
    pieces.append(text[copied:])
    out = "".join(pieces)
    if "\r" in out:
        out = out.replace("\r\n", " \n").replace("\r", "\n")
    if out.startswith(BOM):
        out = " " + out[1:]  # API callers' text: a leading byte-order mark is white space
    return LexerText(out, unterminated)


def _blank(chunk: str) -> str:
    """Spaces for every character of `chunk` but its line ends."""
    if "\r" in chunk:
        return _NOT_LINE_END.sub(lambda g: " " * len(g.group()), chunk)
    if "\n" in chunk:
        return "\n".join(" " * len(line) for line in chunk.split("\n"))
    return " " * len(chunk)


def strip_bom(text: str) -> str:
    """A leading byte-order mark is accepted and dropped: editors on Windows write one, it
    carries nothing, and dropping it keeps line 1's columns as an editor counts them."""
    return text[1:] if text.startswith(BOM) else text


# Letters that look like ASCII ones (Cyrillic and Greek homoglyphs), and punctuation that word
# processors and web pages substitute. Anything whose NFKC form is ASCII (fullwidth `ｘ`,
# mathematical `𝐱`) is found without a table.
CONFUSABLES = {
    # Cyrillic
    "\u0430": "a", "\u0435": "e", "\u043e": "o", "\u0440": "p", "\u0441": "c", "\u0443": "y",
    "\u0445": "x", "\u0456": "i", "\u0458": "j", "\u0455": "s", "\u0501": "d", "\u051b": "q",
    "\u051d": "w", "\u04bb": "h", "\u04cf": "l", "\u0410": "A", "\u0412": "B", "\u0415": "E",
    "\u041a": "K", "\u041c": "M", "\u041d": "H", "\u041e": "O", "\u0420": "P", "\u0421": "C",
    "\u0422": "T", "\u0425": "X", "\u0406": "I", "\u0408": "J", "\u0405": "S", "\u0423": "Y",
    # Greek
    "\u03bf": "o", "\u03bd": "v", "\u03b9": "i", "\u03ba": "k", "\u03c1": "p", "\u03c5": "u",
    "\u03c7": "x", "\u03b1": "a", "\u0391": "A", "\u0392": "B", "\u0395": "E", "\u0396": "Z",
    "\u0397": "H", "\u0399": "I", "\u039a": "K", "\u039c": "M", "\u039d": "N", "\u039f": "O",
    "\u03a1": "P", "\u03a4": "T", "\u03a5": "Y", "\u03a7": "X",
    # punctuation
    "\u2212": "-", "\u2010": "-", "\u2011": "-", "\u2013": "-", "\u2014": "-", "\u00d7": "*",
    "\u2215": "/", "\u201c": '"', "\u201d": '"', "\u201e": '"', "\u2018": "'", "\u2019": "'",
}  # fmt: skip


def lookalike(ch: str) -> str | None:
    """The ASCII character `ch` is easily mistaken for, or None."""
    if ch in CONFUSABLES:
        return CONFUSABLES[ch]
    folded = unicodedata.normalize("NFKC", ch)
    return folded if len(folded) == 1 and folded.isascii() and folded.isprintable() else None


def char_name(ch: str) -> str:
    """`U+0445 CYRILLIC SMALL LETTER HA`; control characters have no name in Unicode."""
    name = unicodedata.name(ch, None)
    if name is None:
        name = "a control character" if unicodedata.category(ch) == "Cc" else "unnamed"
    return f"U+{ord(ch):04X} {name}"


def is_visible(ch: str) -> bool:
    """Whether printing `ch` shows a glyph (not a control, format or separator character)."""
    return unicodedata.category(ch)[0] not in "CZ" or ch == " "


def describe_unexpected(ch: str) -> tuple[str, str | None]:
    """The message and hint for a character the grammar does not allow here."""
    if ch.isascii() and ch.isprintable():
        return f"unexpected character {ch!r}", None
    shown = f"`{ch}` ({char_name(ch)})" if is_visible(ch) else char_name(ch)
    message = f"unexpected character {shown}"
    if ch == BOM:
        return message, (
            "a byte-order mark; one is accepted only as the very first character of a file: "
            "delete this one"
        )
    ascii_twin = lookalike(ch)
    if ascii_twin == " ":
        return message, "it looks like a space but is not: type a plain space"
    if ascii_twin is not None:
        return message, f"it looks like ASCII `{ascii_twin}` but is not: retype it"
    if not is_visible(ch):
        return message, "an invisible character: delete it"
    return message, "outside comments and strings, sources are ASCII"
