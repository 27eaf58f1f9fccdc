"""Back ends: one dialect and one template folder per target (see back/targets.py)."""

# The target names, kept here (import-light) for the build step's no-change path.
TARGET_NAMES = ("hlsl", "unity", "glsl100", "glsl300es", "wgsl")


def normalize_targets(targets: list[str] | None) -> list[str]:
    """The requested targets, known and without repeats, in the canonical order."""
    from swaygen.diagnostics import Diagnostic, SwayError

    if not targets:
        return list(TARGET_NAMES)
    unknown = [t for t in targets if t not in TARGET_NAMES]
    if unknown:
        hint = "targets: " + ", ".join(TARGET_NAMES)
        raise SwayError([Diagnostic(f"unknown target `{unknown[0]}`", hint=hint)])
    return [t for t in TARGET_NAMES if t in targets]
