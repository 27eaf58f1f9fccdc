"""Reserved vocabularies, one module per language family, each citing where its words come from.

A family module defines `FAMILY`, a `Family`: the words of the language (keywords, reserved
words, predeclared types and functions, engine-supplied names) and the patterns of the names it
reserves by rule (prefixes, type families). Every target of a family uses the family's list,
plus the names its own templates declare (`Target.generated_names`); the namer renames a
uniform whose name a target reserves, in that target only (`swaygen.back.target`).

    glsl   GLSL ES 1.00 + 3.00 + WebGL           glsl100, glsl300es, three, godot
    three  three.js's ShaderChunk declarations   three
    hlsl   HLSL (keywords, reserved, intrinsics)  hlsl, unity, urp
    unity  ShaderLab, UnityCG, URP/Core names     unity, urp
    wgsl   WGSL                                   wgsl
    godot  Godot 4's shading language             godot

tests/test_targets.py feeds every word of every family (and a sample of each pattern) to every
target, as parameter and as input names, and validates what comes out.
"""

from __future__ import annotations

import importlib
import re
from dataclasses import dataclass


@dataclass(frozen=True)
class Family:
    """One language family's reserved vocabulary."""

    name: str
    words: frozenset[str]
    patterns: tuple[re.Pattern[str], ...] = ()
    # Names the patterns match (and the word list need not hold): the cross-target test uses them.
    pattern_examples: tuple[str, ...] = ()


def words(text: str) -> frozenset[str]:
    """A whitespace-separated word list (as the specs print them) as a set."""
    return frozenset(text.split())


_MODULES = ("glsl", "three", "hlsl", "unity", "wgsl", "godot")


def families() -> tuple[Family, ...]:
    """Every family, in the order above."""
    return tuple(importlib.import_module(f"{__name__}.{m}").FAMILY for m in _MODULES)
