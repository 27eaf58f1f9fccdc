"""Validation of generated shaders with real compilers; never a silent pass.

Each target names its validators (plugins, `plugin.py`); the runner (`runner.py`) runs every
job through its target's validators in parallel (`swaygen.validate_jobs` runs it with the
registry's targets: this package knows no target):

- glsl100 / glsl300es: glslang, each file on its own (from its library in the worker processes;
  one glslangValidator batch where the CLIs are used), and Mesa's GLSL compiler and linker
  in-process (moderngl, EGL), which links every pair.
- hlsl: glslang's HLSL front end to SPIR-V (both entry points in one program), then spirv-val,
  from their libraries in worker processes (`native.py`, `workers.py`); the CLIs where
  SWAYGEN_GLSLANG / SWAYGEN_SPIRV_VAL name them.
- unity: each CGPROGRAM block of the .shader, with a stand-in for Unity's includes, compiled as
  hlsl; lines are reported as lines of the .shader.
- wgsl: naga inside wgpu-native, in-process.
- godot: Godot 4.6 itself in headless Chromium, or glslang on a translation (said so).

A missing validator raises ValidatorUnavailable; it is never skipped. Imported lazily: the
registry (and so `swaygen --help`) needs only the plugin base class.

`report.py` is the command line's side: it runs the jobs of `swaygen build` and `validate`,
prints what they found and returns the exit status.
"""

from .model import (
    CheckResult,
    Finding,
    JobResult,
    ValidationJob,
    ValidatorUnavailable,
)

__all__ = [
    "CheckResult",
    "Finding",
    "JobResult",
    "ValidationJob",
    "ValidatorUnavailable",
]


def __getattr__(name: str):
    if name in ("glslang", "mesa", "naga", "spirv", "tools", "runner", "plugin"):
        import importlib

        return importlib.import_module(f"{__name__}.{name}")
    if name in ("check_toolchain", "validate_jobs"):  # they need the targets, which need us
        raise AttributeError(f"swaygen.validate.{name} is now swaygen.{name}")
    raise AttributeError(f"module 'swaygen.validate' has no attribute {name!r}")
