"""swaygen: a shader code generator for vertex-displacement game effects.

API (imported lazily, so `swaygen --help` stays fast):
    compile_file(path, targets=None, variant_filter=None) -> list[CompiledEffect]
    check_file(path) -> list[EffectIR]
    build(sources=None, out_dir="out", targets=None, variant_filter=None) -> BuildResult
    validate_jobs / ValidationJob: see swaygen.validate

`swaygen.build` is the function, however it is reached (`swaygen.build`, `from swaygen import
build`, before or after the module of the same name is imported): the module is
`sys.modules["swaygen.build"]`, and `from swaygen.build import ...` reads it as usual.
"""

import sys
import types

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

        value = getattr(importlib.import_module(_API[name]), name)
        globals()[name] = value  # found from now on without this function
        return value
    raise AttributeError(f"module 'swaygen' has no attribute {name!r}")


class _Package(types.ModuleType):
    """The swaygen package. Once a submodule is loaded, the import system sets it as an
    attribute of its package; for swaygen.build that attribute is the API's `build`, so the
    module would replace the function (`swaygen.build(...)` worked once, then was a module).
    The function stays: what an eager `from swaygen.build import build` here would give,
    without its import cost."""

    def __setattr__(self, name: str, value: object) -> None:
        if (
            name in _API
            and isinstance(value, types.ModuleType)
            and value.__name__ == f"{__name__}.{name}"
        ):
            return
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package
