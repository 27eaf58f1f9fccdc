"""Comment-blind texts: what a validator's verdict depends on, so that files that differ only
in comments (every emitted file names its variant in a header comment) are validated once.

`blind(text, syntax)` replaces each comment that cannot change a verdict by spaces (its newlines
kept), then drops trailing blanks: two texts with the same blind text have the same code on the
same lines at the same columns, so one validation's findings hold for the other with only the
file names changed (`share`). Which comments are blind depends on who reads the file:

- "c" (GLSL ES for glslang and Mesa, HLSL for glslang): a real preprocessor reads it, and
  comments are gone before directives are read (`#version`, `#line`, `#pragma` are code, not
  comments, and are kept; `// #line 5` is only a comment to them). Every `//` and `/* */`
  comment is blind; string literals (`#include "a//b"`) are skipped.
- "wgsl" (naga): `//` and nested `/* */` comments are blind; WGSL has no strings.
- "godot": swaygen's own line scans read the file too (`^\\s*shader_type`, `^\\s*uniform`, the
  fallback's `global uniform`), and a line inside a block comment would be read by them: only
  `//` comments are blind (a line scan anchored at the line's start never sees them).
- "shaderlab" (Unity's .shader and the HLSL it includes): swaygen's ShaderLab scan looks for
  `ENDCG` / `ENDHLSL` and `"LightMode"` anywhere on a line, and Unity reads the comment
  `UNITY_SHADER_NO_UPGRADE`: only `//` comments without a `"` and without those words are blind.
- "" (anything else, e.g. JavaScript, where `/` may start a regular expression): no comment
  is blind; only identical texts are validated once.

A text where a comment's end is uncertain (a backslash-newline, which continues a `//` comment
onto the next line; an unterminated string or block comment) is kept whole.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import re
from collections import Counter
from collections.abc import Iterable, Mapping
from pathlib import Path

from .model import CheckResult

SYNTAXES = ("c", "wgsl", "godot", "shaderlab", "")
RUNS: Counter[tuple[str, str]] = Counter()  # (validator, "given" | "planned") -> jobs or units
ENABLED = True  # False: every job and unit is validated (bench/validator_runs.py --baseline)

_TOKEN = {
    "c": re.compile(r'"|//|/\*'),
    "godot": re.compile(r'"|//|/\*'),
    "shaderlab": re.compile(r'"|//|/\*'),
    "wgsl": re.compile(r"//|/\*"),
}
_STRING = re.compile(r'"(?:[^"\\\n]|\\.)*"')
_NESTED = re.compile(r"/\*|\*/")
_SHADERLAB_KEPT = re.compile(r'"|ENDCG|ENDHLSL|UNITY_SHADER_NO_UPGRADE')
_TRAILING = re.compile(r"[ \t]+$", re.MULTILINE)


def blind(text: str, syntax: str) -> str:
    """`text` with its blind comments (see the module docstring) blanked and trailing blanks
    dropped; the text itself for syntax "" and where a comment's end is uncertain."""
    token = _TOKEN.get(syntax)
    if token is None or "\\\n" in text or "\\\r" in text:
        return text
    pieces: list[str] = []
    at = 0
    while (m := token.search(text, at)) is not None:
        start = m.start()
        if m.group() == '"':
            s = _STRING.match(text, start)
            if s is None:
                return text  # unterminated: where it ends is the compiler's business
            pieces.append(text[at : s.end()])
            at = s.end()
            continue
        if m.group() == "//":
            end = text.find("\n", start)
            end = len(text) if end < 0 else end
            comment = text[start:end]
            keep = syntax == "shaderlab" and _SHADERLAB_KEPT.search(comment)
        else:
            end = _block_end(text, start, nested=syntax == "wgsl")
            if end < 0:
                return text
            comment = text[start:end]
            keep = syntax in ("godot", "shaderlab")
        pieces.append(text[at:start])
        pieces.append(comment if keep else re.sub(r"[^\n]", " ", comment))
        at = end
    pieces.append(text[at:])
    return _TRAILING.sub("", "".join(pieces))


def _block_end(text: str, start: int, nested: bool) -> int:
    """The index just past the block comment opened at `start`; -1 if it never closes."""
    if not nested:
        end = text.find("*/", start + 2)
        return -1 if end < 0 else end + 2
    depth, at = 0, start
    while (m := _NESTED.search(text, at)) is not None:
        depth += 1 if m.group() == "/*" else -1
        at = m.end()
        if depth == 0:
            return at
    return -1


def text_key(
    target: str,
    texts: Mapping[str, str],
    syntax: str,
    entries: Mapping[str, str] = {},  # noqa: B006 (read only)
    extra: Iterable[str] = (),
) -> str:
    """A key that two jobs share when a validator's verdict on them is the same: the target,
    the entry points, the blind texts by file key, and `extra` (what else decides it)."""
    h = hashlib.sha256(json.dumps([target, sorted(entries.items()), list(extra)]).encode())
    for key in sorted(texts):
        text = blind(texts[key], syntax).encode("utf-8", "surrogateescape")
        h.update(f"\0{key}\0{len(text)}\0".encode())  # the blind text's length, not the file's
        h.update(text)
    return h.hexdigest()


def folders_if_included(texts: Mapping[str, str], files: Mapping[str, object]) -> list[str]:
    """The files' folders when a text has an `#include` (what it includes is found from its
    folder, so the same text elsewhere may include something else); else nothing."""
    if not any("#include" in t for t in texts.values()):
        return []
    return sorted({str(Path(str(p)).resolve().parent) for p in files.values()})


def renamed(check: CheckResult, names: dict[Path, Path]) -> CheckResult:
    """`check` as it reads for the files `names` maps its files to (no time of its own)."""

    def rename(path: Path) -> Path:
        return names.get(Path(path), path)

    def message(text: str) -> str:
        for old, new in names.items():
            text = text.replace(str(old), str(new))
        return text

    findings = [
        dataclasses.replace(f, file=rename(f.file), message=message(f.message))
        for f in check.findings
    ]
    return CheckResult(check.validator, rename(check.file), check.ok, findings, 0.0)
