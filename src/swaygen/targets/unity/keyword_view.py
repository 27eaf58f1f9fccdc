"""One keyword combination's view of a ShaderLab program: the `#if` groups that swaygen's own
keywords decide, resolved before glslang sees the text.

Why: a .shader holds every variant of its effect, each under `#if SWAY_PLAYERS == P &&
SWAY_SHOTS == S`, and the validator compiles every keyword combination. glslang's
preprocessor reads all of them each time: for an effect of 256 variants each program is 459 KB
of which 12 KB is live, and preprocessing is ~75 % of its compile. So each group whose
condition is decided by the combination's keywords (and by integer macros the live text
defines from them, like SWAY_PLAYERS) is resolved here: its directive lines and the branches
not taken become empty lines (line numbers do not move), the branch taken stays as written.

It resolves only what it can decide exactly as the C preprocessor would: conditions made of
`defined`, integers, `! && || == != < > <= >=` and parentheses over the block's own keywords
(defined exactly when in the combination), macros `#define NAME <integer>` met in live text,
and swaygen's own names (SWAYGEN_*, SWAY_*) not defined before (so undefined: the text holds
everything glslang reads, stubs included, and no compiler predefines such a name). Any other group, and everything inside it, is left to glslang as it is; a name that such
a group, or a `#define` of another form, or an `#undef`, could change is no longer known. An
own keyword that the text itself defines or undefines is not decided at all: `view` then
returns the text unchanged. tests/test_keyword_view.py checks that glslang gives the same
SPIR-V and findings for the view as for the whole text, for every program of the shipped specs
and a sample of 256 variants.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass

_DIRECTIVE = re.compile(r"^[ \t]*#[ \t]*(\w+)(.*)$", re.MULTILINE)
_TOKEN = re.compile(r"\s*(?:(\d+)[uUlL]*\b|([A-Za-z_]\w*)|(&&|\|\||==|!=|<=|>=|[()!<>]))")
_DEFINE = re.compile(r"^\s+([A-Za-z_]\w*)(\(?)\s*(.*?)\s*$")
_COMMENTS = re.compile(r'//[^\n]*|"(?:[^"\\\n]|\\.)*"|/\*.*?(?:\*/|\Z)', re.S)
_OWN_PREFIXES = ("SWAYGEN_", "SWAY_", "_SWAY_")
_CONDITIONALS = {"if", "ifdef", "ifndef", "elif", "else", "endif"}


@dataclass(frozen=True)
class _Line:
    start: int  # offset of the directive line in the text
    end: int  # offset just past its newline
    name: str  # if, ifdef, ifndef, elif, else, endif, define, undef, or another directive
    rest: str  # what follows the directive's name, comments removed
    plain: bool  # no line continuation and no block comment left open


UNDEFINED = -(2**70)  # a macro known to be undefined (no #if value can be this)


class Undecided(Exception):
    """A condition outside the subset this module evaluates."""


@functools.lru_cache(maxsize=16)
def _skeleton(text: str) -> tuple[_Line, ...] | None:
    """The directive lines of `text`; None where a directive line lies inside a block comment
    (the preprocessor skips it; telling which `/*` opens a comment needs a tokenizer)."""
    # left to right, as the lexer reads: a `/*` inside a line comment or a string opens nothing
    comments = [
        (m.start(), m.end()) for m in _COMMENTS.finditer(text) if m.group(0).startswith("/*")
    ]
    lines = []
    for match in _DIRECTIVE.finditer(text):
        if any(start < match.start() < end for start, end in comments):
            return None
        end = match.end() + 1 if match.end() < len(text) else match.end()
        rest = match.group(2)
        plain = not rest.rstrip().endswith("\\")
        rest = re.sub(r"/\*.*?\*/", " ", rest)
        if "/*" in rest:
            plain = False
        rest = rest.split("//")[0]
        lines.append(_Line(match.start(), end, match.group(1), rest, plain))
    return tuple(lines)


def program(body: str, keywords: Collection[str], defines: Sequence[str]) -> str:
    """A keyword combination's program: `#define D 1` for each of `defines`, then the view of
    `body` (the program's text without them; `keywords`: the block's own keywords)."""
    own = [d for d in defines if d in keywords]
    others = {d: 1 for d in defines if d not in keywords}
    head = "".join(f"#define {d} 1\n" for d in defines)
    return head + view(body, keywords, own, others)


def view(
    text: str,
    keywords: Collection[str],
    defined: Collection[str],
    predefined: Mapping[str, int] | None = None,
) -> str:
    """`text` as glslang would see it with `defined` (a subset of `keywords`, the block's own
    keywords) enabled and the `predefined` macros defined before it, its keyword-decided
    groups resolved; `text` itself if that cannot be done exactly."""
    keywords, defined = frozenset(keywords), frozenset(defined)
    skeleton = _skeleton(text)
    if skeleton is None or any(line.name == "include" for line in skeleton):
        return text  # a directive in a comment; an #include of text not seen here
    for line in skeleton:
        if line.name in ("define", "undef"):
            match = _DEFINE.match(line.rest)
            if match and match.group(1) in keywords:
                if line.name == "undef" or match.group(1) not in defined:
                    return text  # the text changes an own keyword: decide nothing
    macros: dict[str, int | None] = dict(predefined or {})  # an integer, UNDEFINED, or None
    # Open groups: ["decided", live branch, a branch taken, #else seen], ["opaque"] (left to
    # glslang, with all it holds), or ["dead"] (nested in a branch that is dropped).
    stack: list[list] = []
    drop: list[tuple[int, int]] = []  # [start, end) ranges to blank
    at = 0

    def live() -> bool:
        return all(f[0] == "opaque" or (f[0] == "decided" and f[1]) for f in stack)

    def opaque() -> bool:
        return any(f[0] == "opaque" for f in stack)

    def evaluate(expression: str) -> bool:
        return _Parser(expression, keywords, defined, macros).parse() != 0

    for line in skeleton:
        was_live = live()
        if not was_live:
            drop.append((at, line.start))
        blank = not was_live
        name = line.name
        if name in ("if", "ifdef", "ifndef"):
            if not was_live:
                stack.append(["dead"])
            elif opaque() or not line.plain:
                stack.append(["opaque"])
            else:
                try:
                    if name == "if":
                        value = evaluate(line.rest)
                    else:
                        value = evaluate(f"defined({line.rest.strip()})") == (name == "ifdef")
                except Undecided:
                    stack.append(["opaque"])
                else:
                    stack.append(["decided", value, value, False])
                    blank = True
        elif name in ("elif", "else", "endif"):
            if not stack:
                return text  # unbalanced: glslang reports it
            frame = stack[-1]
            if frame[0] == "decided":
                if frame[3] and name != "endif" or name != "elif" and line.rest.strip():
                    return text  # #else or #elif after #else, tokens after one: an error
                blank = True
                if name == "endif":
                    stack.pop()
                elif name == "else":
                    frame[1], frame[2], frame[3] = not frame[2], True, True
                elif frame[2]:
                    frame[1] = False
                else:
                    if not line.plain:
                        return text
                    try:
                        frame[1] = frame[2] = evaluate(line.rest)
                    except Undecided:
                        return text  # an #elif we cannot decide after ones we did
            elif name == "endif":
                stack.pop()
        elif was_live and name in ("define", "undef"):
            match = _DEFINE.match(line.rest)
            if match and match.group(1) not in keywords:
                macro, paren, value = match.groups()
                certain = line.plain and not opaque()  # else it may or may not happen
                if certain and name == "undef":
                    macros[macro] = UNDEFINED
                elif certain and not paren and re.fullmatch(r"0|[1-9]\d*", value):
                    macros[macro] = int(value)
                else:
                    macros[macro] = None
        if blank:
            drop.append((line.start, line.end))
        at = line.end
    if stack:
        return text
    return _blank(text, drop)


def _blank(text: str, drop: list[tuple[int, int]]) -> str:
    """text with each [start, end) range replaced by its newlines."""
    out = []
    at = 0
    for start, end in sorted(drop):
        if start < at:
            start = at
        if end <= start:
            continue
        out.append(text[at:start])
        out.append("\n" * text.count("\n", start, end))
        at = end
    out.append(text[at:])
    return "".join(out)


class _Parser:
    """The C preprocessor's #if expression, over the subset described above."""

    def __init__(
        self,
        text: str,
        keywords: frozenset[str],
        defined: frozenset[str],
        macros: dict[str, int | None],
    ) -> None:
        self.tokens = self._tokens(text)
        self.at = 0
        self.keywords, self.defined, self.macros = keywords, defined, macros

    @staticmethod
    @functools.lru_cache(maxsize=4096)
    def _tokens(text: str) -> tuple[str, ...]:
        tokens, at = [], 0
        while at < len(text):
            if text[at:].strip() == "":
                break
            match = _TOKEN.match(text, at)
            if not match:
                raise Undecided(text)
            number = match.group(1)
            if number and len(number) > 1 and number[0] == "0":
                raise Undecided(number)  # octal
            tokens.append(number or match.group(2) or match.group(3))
            at = match.end()
        return tuple(tokens)

    def parse(self) -> int:
        value = self.disjunction()
        if self.at != len(self.tokens):
            raise Undecided(self.tokens)
        return value

    def peek(self) -> str | None:
        return self.tokens[self.at] if self.at < len(self.tokens) else None

    def take(self, expected: str | None = None) -> str:
        token = self.peek()
        if token is None or (expected is not None and token != expected):
            raise Undecided(self.tokens)
        self.at += 1
        return token

    def disjunction(self) -> int:
        value = self.conjunction()
        while self.peek() == "||":
            self.take()
            right = self.conjunction()
            value = int(bool(value) or bool(right))
        return value

    def conjunction(self) -> int:
        value = self.comparison()
        while self.peek() == "&&":
            self.take()
            right = self.comparison()
            value = int(bool(value) and bool(right))
        return value

    def comparison(self) -> int:
        value = self.unary()
        while self.peek() in ("==", "!=", "<", ">", "<=", ">="):
            op = self.take()
            right = self.unary()
            value = int(
                {
                    "==": value == right,
                    "!=": value != right,
                    "<": value < right,
                    ">": value > right,
                    "<=": value <= right,
                    ">=": value >= right,
                }[op]
            )
        return value

    def unary(self) -> int:
        token = self.take()
        if token == "!":
            return int(not self.unary())
        if token == "(":
            value = self.disjunction()
            self.take(")")
            return value
        if token.isdigit():
            return int(token)
        if token == "defined":
            if self.peek() == "(":
                self.take()
                name = self.take()
                self.take(")")
            else:
                name = self.take()
            if name in self.keywords:
                return int(name in self.defined)
            known = self._macro(name)
            if known is None:
                raise Undecided(name)
            return int(known != UNDEFINED)
        if token in self.keywords:
            return 1 if token in self.defined else 0  # `#define KW 1`, or undefined: 0
        value = self._macro(token)
        if value is None:
            raise Undecided(token)
        return 0 if value == UNDEFINED else value

    def _macro(self, name: str) -> int | None:
        if name not in self.macros and name.startswith(_OWN_PREFIXES):
            # swaygen's own names (include guards, SWAY_PLAYERS) that nothing before has
            # defined: no compiler predefines them, and the text before this line is all here
            return UNDEFINED
        return self.macros.get(name)
