"""swaygen: a shader code generator for vertex-displacement game effects."""

__version__ = "0.1.0"
