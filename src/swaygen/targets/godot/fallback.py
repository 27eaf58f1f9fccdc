"""The glslang fallback for the Godot shaders that use Godot's uniform scopes.

`validators.translate` turns a .gdshader into desktop GLSL line for line; this module first
drops the `global` and `instance` scope words (a global or instance uniform is a plain uniform
to GLSL) and declares the built-in `NODE_POSITION_WORLD`, so the fallback and `swaygen
verify` read the shaders this target now emits. The real check (Godot 4.6 itself) needs none
of it.
"""

from __future__ import annotations

import re
from pathlib import Path

from swaygen.validate.plugin import Run, Validator, Work

from . import validators

_SCOPE = re.compile(r"^(\s*)(?:global|instance)\s+(uniform\b)", re.MULTILINE)
# Godot built-ins the emitted code reads that the fallback's prelude lacks.
_EXTRA = "vec3 NODE_POSITION_WORLD;\n"


def translate(text: str) -> str:
    """A .gdshader as desktop GLSL 4.50, line for line (validators.translate after the scope
    words are dropped)."""
    out = validators.translate(_SCOPE.sub(r"\1\2", text))
    head, body = out.split("#line 1\n", 1)
    return f"{head}{_EXTRA}#line 1\n{body}"


class ScopedFallback(validators.GodotFallback):
    """glslang on the GLSL translation, global and instance uniforms read as plain ones."""

    def plan(self, work: list[Work], run: Run) -> None:
        from swaygen.validate.glslang import GlslUnit
        from swaygen.validate.plugin import submit_glsl

        units = [
            GlslUnit("fragment", translate(w.texts["module"]), Path(w.job.files["module"]))
            for w in work
        ]
        submit_glsl(run, units, [w.index for w in work], run.tmp / "godot")


_SCOPED = ScopedFallback()


def scoped(validator: Validator) -> Validator:
    """The validator to run: the fallback reads Godot's scopes; the real check is unchanged."""
    return _SCOPED if validator is validators.FALLBACK else validator
