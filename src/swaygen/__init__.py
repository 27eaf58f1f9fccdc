"""swaygen: a shader code generator for vertex-displacement game effects.

API (imported lazily, so `swaygen --help` stays fast):
    compile_file(path, targets=None, variant_filter=None) -> list[CompiledEffect]
    check_file(path) -> list[EffectIR]
    build(sources=None, out_dir="out", targets=None, variant_filter=None) -> BuildResult
    validate_jobs(jobs, jobs_n=None, progress=None, options=None) -> list[JobResult]
    check_toolchain(options=None) -> {validator: description}
    ValidationJob, JobResult, ValidatorUnavailable: see swaygen.validate

`swaygen.build` is the function (the build step's modules are `swaygen.project.*`).
"""

from swaygen.version import __version__

_API = {
    "compile_file": "swaygen.compiler",
    "compile_effect": "swaygen.compiler",
    "check_file": "swaygen.compiler",
    "CompiledEffect": "swaygen.compiler",
    "CompiledVariant": "swaygen.compiler",
    "build": "swaygen.project.build",
    "BuildResult": "swaygen.project.result",
    "SwayError": "swaygen.diagnostics",
    "validate_jobs": "swaygen.project.validation",
    "check_toolchain": "swaygen.project.validation",
    "ValidationJob": "swaygen.validate.model",
    "JobResult": "swaygen.validate.model",
    "ValidatorUnavailable": "swaygen.validate.model",
}

__all__ = ["__version__", *_API]


def __getattr__(name: str):
    if name in _API:
        import importlib

        value = getattr(importlib.import_module(_API[name]), name)
        globals()[name] = value  # found from now on without this function
        return value
    raise AttributeError(f"module 'swaygen' has no attribute {name!r}")
