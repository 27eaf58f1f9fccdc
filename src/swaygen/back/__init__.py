"""Back ends: one dialect and one template folder per target (see back/targets.py)."""

# The target names, kept here (import-light) for the build step's no-change path.
TARGET_NAMES = ("hlsl", "unity", "glsl100", "glsl300es", "wgsl")
