"""swaygen: a shader code generator for vertex-displacement game effects.

API (imported lazily, so `swaygen --help` stays fast):
    compile_file(path, targets=None, variant_filter=None) -> list[CompiledEffect]
    check_file(path) -> list[EffectIR]
    build(sources=None, out_dir="out", targets=None, variant_filter=None) -> BuildResult
    validate_jobs / ValidationJob: see swaygen.validate
"""

__version__ = "0.1.0"

_API = {
    "compile_file": "swaygen.compiler",
    "compile_effect": "swaygen.compiler",
    "check_file": "swaygen.compiler",
    "CompiledEffect": "swaygen.compiler",
    "CompiledVariant": "swaygen.compiler",
    "build": "swaygen.build",
    "BuildResult": "swaygen.build",
    "SwayError": "swaygen.diagnostics",
}

__all__ = ["__version__", *_API]


def __getattr__(name: str):
    if name in _API:
        import importlib

        return getattr(importlib.import_module(_API[name]), name)
    raise AttributeError(f"module 'swaygen' has no attribute {name!r}")
