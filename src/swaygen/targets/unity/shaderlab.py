"""Unity ShaderLab (.shader): pull out the CGPROGRAM blocks and turn each into plain HLSL.

Each block becomes a temporary .hlsl file that glslang compiles like the hlsl target. The
file is laid out with `#line` directives so that glslang reports lines of the .shader file:

    #define <keyword> 1                 first keyword of each multi_compile (one real variant)
    #line 1 "unity_stub.cginc"          stub part 1: what Unity puts in front of every block
    ...stub...
    #line <L> "swaygen-shader"          each CGINCLUDE block, then the CGPROGRAM block itself
    ...block lines; #include "UnityCG.cginc" becomes the stub again (with part 2 enabled)
       followed by #line <next line> "swaygen-shader"...

Findings whose file is "swaygen-shader" belong to the .shader; "unity_stub.cginc" to the stub.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

STUB_PATH = Path(__file__).with_name("unity_stub.cginc")
SHADER_TAG = "swaygen-shader"
STUB_TAG = "unity_stub.cginc"

_START = re.compile(r"^\s*(CGPROGRAM|CGINCLUDE|HLSLPROGRAM|HLSLINCLUDE)\b")
_END = {"CG": re.compile(r"\bENDCG\b"), "HLSL": re.compile(r"\bENDHLSL\b")}
_ENTRY = re.compile(r"^\s*#\s*pragma\s+(vertex|fragment)\s+(\w+)")
_KEYWORDS = re.compile(
    r"^\s*#\s*pragma\s+(multi_compile|shader_feature)(?:_local)?(?:_vertex|_fragment)?\s+(.*)$"
)
_SHADOWCASTER = re.compile(r"^\s*#\s*pragma\s+multi_compile_shadowcaster\b")
_INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^">]+)[">]')
_BUILTIN_INCLUDES = ("HLSLSupport.cginc", "UnityShaderVariables.cginc")  # stub part 1 has them


@dataclass(frozen=True)
class Block:
    kind: str  # 'CGPROGRAM' | 'CGINCLUDE'
    first_line: int  # line of the .shader that lines[0] is (the CGPROGRAM line itself)
    lines: tuple[str, ...]


@dataclass
class Extracted:
    programs: list[Block] = field(default_factory=list)
    includes: list[Block] = field(default_factory=list)
    problems: list[tuple[int | None, str]] = field(default_factory=list)  # (line, message)


def extract_blocks(text: str) -> Extracted:
    """Find CGPROGRAM/CGINCLUDE ... ENDCG blocks (keywords at the start of a line).

    Text before and including the keyword is blanked with spaces so columns stay right.
    """
    found = Extracted()
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        start = _START.match(lines[i])
        if not start:
            i += 1
            continue
        kind = start.group(1)
        if kind.startswith("HLSL"):
            found.problems.append((i + 1, f"{kind} blocks are not validated (use CGPROGRAM)"))
        start_line = i + 1
        block, i = _read_block(lines, i, start.end(), kind)
        if block is None:
            found.problems.append((start_line, f"{kind} without a matching END"))
        elif kind == "CGPROGRAM":
            found.programs.append(block)
        elif kind == "CGINCLUDE":
            found.includes.append(block)
    if not found.programs and not found.problems:
        found.problems.append((None, "no CGPROGRAM ... ENDCG block found"))
    return found


def _read_block(lines: list[str], i: int, body_col: int, kind: str) -> tuple[Block | None, int]:
    """Read from line i (keyword ends at body_col) to the END line; returns (block, next i)."""
    end = _END["CG" if kind.startswith("CG") else "HLSL"]
    body = [" " * body_col + lines[i][body_col:]]
    first = i + 1
    while True:
        hit = end.search(body[-1])
        if hit:
            body[-1] = body[-1][: hit.start()]
            return Block(kind, first, tuple(body)), i + 1
        i += 1
        if i >= len(lines):
            return None, i
        body.append(lines[i])


def entries_of(block: Block, includes: Sequence[Block]) -> dict[str, str]:
    """stage -> entry name from `#pragma vertex|fragment NAME` (the block's own lines first)."""
    entries: dict[str, str] = {}
    for part in (block, *includes):
        for line in part.lines:
            match = _ENTRY.match(line)
            if match:
                entries.setdefault(match.group(1), match.group(2))
    return entries


def keyword_defines(block: Block, includes: Sequence[Block]) -> list[str]:
    """Keywords of one real variant: the first of each multi_compile/shader_feature set.

    `shader_feature FOO` alone means `_ FOO` (off by default); `_`/`__` means no keyword.
    multi_compile_shadowcaster compiles SHADOWS_DEPTH (and SHADOWS_CUBE) variants.
    """
    defines: list[str] = []
    for part in (*includes, block):
        for line in part.lines:
            if _SHADOWCASTER.match(line):
                defines.append("SHADOWS_DEPTH")
                continue
            match = _KEYWORDS.match(line)
            if not match:
                continue
            words = match.group(2).split("//")[0].split()
            if match.group(1) == "shader_feature" and len(words) == 1:
                continue
            if words and words[0].strip("_") and re.fullmatch(r"\w+", words[0]):
                defines.append(words[0])
    return list(dict.fromkeys(defines))


def build_source(block: Block, includes: Sequence[Block], stub_text: str) -> str:
    """The text of the temporary .hlsl for one CGPROGRAM block (see the module docstring)."""
    out = [f"#define {name} 1" for name in keyword_defines(block, includes)]
    out += _stub(stub_text)
    for part in (*includes, block):
        out.append(f'#line {part.first_line} "{SHADER_TAG}"')
        for offset, line in enumerate(part.lines):
            match = _INCLUDE.match(line)
            name = match.group(1) if match else None
            if name == "UnityCG.cginc":
                out += ["#define SWAYGEN_STUB_UNITYCG", *_stub(stub_text)]
                out.append(f'#line {part.first_line + offset + 1} "{SHADER_TAG}"')
            elif name in _BUILTIN_INCLUDES:
                out.append("")  # already declared by stub part 1
            else:
                out.append(line)
    return "\n".join(out) + "\n"


def _stub(stub_text: str) -> list[str]:
    return [f'#line 1 "{STUB_TAG}"', *stub_text.splitlines()]
