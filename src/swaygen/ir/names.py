"""The names the effect language itself keeps from parameters and inputs.

Target languages' reserved words are not the language's business: a target renames a
uniform whose name it reserves, in its own code only (`swaygen.back.target`). What stays here
holds in every target, present and future: the prefix of generated code, GLSL-style
underscore rules (`_x`, `a__b`), and the names the generated shader declares for the effect.
"""

from __future__ import annotations

# Names a user may not give a parameter in any target: the effect language reserves them for
# generated code. Everything else that a target reserves is renamed in that target only.
LANGUAGE_PREFIX = "sway_"

# Effect names name output folders and files, and a Windows or macOS disk does not tell names
# apart by case: two effects whose names differ only in case are refused, in one source
# (ir.check) and across the sources of a build (project/outputs.py).
CASE_HINT = "effect names name output folders, which a Windows or macOS disk does not tell apart"

# Names Windows gives its devices, in any case and with any extension (`con`, `con.shader`): no
# file or folder may have them, so an effect named so could not be checked out there (its
# folder, `<effect>.shader`). Refused in every build, so a repository builds alike everywhere.
WINDOWS_DEVICES = frozenset(
    {"con", "prn", "aux", "nul"}
    | {
        f"{port}{n}"
        for port in ("com", "lpt")
        for n in (*"0123456789", "\u00b9", "\u00b2", "\u00b3")
    }
)


def effect_name_reason(name: str) -> str | None:
    """Why `name` cannot name an effect (its output folder and files), or None if it can."""
    if name.casefold() in WINDOWS_DEVICES:
        return f"`{name}` is a Windows device name ({name.upper()}): no Windows checkout can hold its folder or files"
    return None


# Every name is at most front.source.MAX_NAME_LENGTH (255) characters: the parser says so.
# A variant's name (`<effect>_<alpha>_<axis><size>...`) names its files, and a file name is at
# most 255 bytes (ext4, APFS, NTFS): keep room for a target's suffix (`.gles300.vert`) and the
# decoration of a temporary file next to it. tests/test_front_hardening.py holds every
# registered target to it.
MAX_VARIANT_NAME = 200

# Uniforms every generated shader declares (the interface), and the vertex values.
INTERFACE_NAMES = frozenset({"model", "view_projection", "albedo"})


def reserved_reason(name: str) -> str | None:
    """Why `name` cannot be a parameter or input name in any target, or None if it can."""
    if name.startswith(LANGUAGE_PREFIX):
        return f"names starting with `{LANGUAGE_PREFIX}` are reserved for generated code"
    if name.startswith("_") or "__" in name:
        return "names may not start with `_` or contain `__` (reserved in shading languages)"
    if name in INTERFACE_NAMES:
        return f"`{name}` is declared by the generated shader"
    return None
