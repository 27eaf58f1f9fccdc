"""Validation of generated shaders with real compilers; never a silent pass.

- glsl100 / glsl300es: glslangValidator (one batch for all files, plus `-l` per pair) and
  Mesa's GLSL compiler and linker in-process (moderngl, EGL).
- hlsl: glslangValidator `-D -V` per entry point, then spirv-val.
- unity: each CGPROGRAM block of the .shader, with unity_stub.cginc in place of Unity's
  includes, compiled as hlsl; lines are reported as lines of the .shader.
- wgsl: naga inside wgpu-native, in-process.

A missing validator raises ValidatorUnavailable; it is never skipped.
"""

from .model import (
    CheckResult,
    Finding,
    JobResult,
    ValidationJob,
    ValidatorUnavailable,
)
from .runner import check_toolchain, validate_jobs

__all__ = [
    "CheckResult",
    "Finding",
    "JobResult",
    "ValidationJob",
    "ValidatorUnavailable",
    "check_toolchain",
    "validate_jobs",
]
