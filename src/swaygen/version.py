"""swaygen's version: a module of its own, so that any layer may read it (the package's
`__init__` is the public API, which names the compiler and the build)."""

__version__ = "0.1.0"
