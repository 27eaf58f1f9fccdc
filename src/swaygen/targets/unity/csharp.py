"""Type-check generated C# with Mono's compiler (mcs) against stand-ins for Unity's assemblies.

`stubs/UnityEngine.cs` and `stubs/UnityEditor.cs` declare exactly the Unity API the generated
code uses, with Unity's documented signatures. They are compiled with the sources, in one mcs
process, so a misspelt member or a wrong signature in the generated code is a compile error here
instead of in the user's Unity project.

One compilation instead of UnityEngine.dll, UnityEditor.dll and then the sources (three mono
processes, over twice the CPU): what differs between a reference and a source of the
same assembly is `internal` access, and the stubs declare every type public and nothing
internal (a test holds them to that); a generated type that redefines a stub type is an error
(CS0101) instead of a warning that the imported one is ignored (CS0436).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import warnings
from collections.abc import Sequence
from pathlib import Path

from swaygen.diagnostics import Diagnostic, FileLine

STUBS_DIR = Path(__file__).with_name("stubs")
STUBS = (STUBS_DIR / "UnityEngine.cs", STUBS_DIR / "UnityEditor.cs")
# `file(line,col): error CS0103: message`, or without a location (`error CS2001: ...`).
_DIAGNOSTIC = re.compile(r"^(?:.*\(\d+,\d+\): )?(?:error|warning) CS\d+: ")
_PLACED = re.compile(r"^(.*)\((\d+),(\d+)\): (error|warning) (CS\d+: .*)$")


def error_diagnostic(line: str) -> Diagnostic:
    """One of compile_csharp's error lines as a Diagnostic found by mcs in that .cs file."""
    m = _PLACED.match(line)
    if m is None:  # no file and place (`error CS2001: ...`, or mcs failing outright)
        return Diagnostic(line, tool="mcs")
    file, ln, col, severity, message = m.groups()
    return Diagnostic(
        message, severity=severity, tool="mcs", emitted=FileLine(file, int(ln), int(col))
    )


class McsNotFound(RuntimeError):
    """mcs (Debian/Ubuntu: `apt-get install mono-mcs`) is not on PATH."""


class CSharpWarning(UserWarning):
    """A warning mcs reported for a compiled source."""


def find_mcs() -> str | None:
    """Path of the Mono C# compiler, or None."""
    return shutil.which("mcs")


def compile_key(folder: Path, sources: Sequence[Path]) -> str | None:
    """What decides whether `sources` (files in `folder`) compile as `compile_csharp` compiles
    them: swaygen (this code), mcs (path and modification time), the stubs, and the sources'
    names in `folder` and contents (not where `folder` is: a merged build's key is a full
    build's). None without mcs, or where a file cannot be read."""
    from swaygen.hashes import file_hash, fingerprint, sha256

    mcs = find_mcs()
    if mcs is None:
        return None
    try:
        stamp = os.stat(mcs).st_mtime_ns
    except OSError:
        return None
    parts = ["mcs", fingerprint(), f"{mcs}@{stamp}"]
    stubs = [(path, path.name) for path in STUBS]
    for path, name in stubs + [(s, s.relative_to(folder).as_posix()) for s in sources]:
        digest = file_hash(path)
        if digest is None:
            return None
        parts.append(f"{name}:{digest}")
    return sha256("\n".join(parts).encode())


def compile_csharp(
    sources: Sequence[Path],
    out_dir: Path,
    defines: Sequence[str] = (),
    output: str = "Swaygen.dll",
) -> list[str]:
    """Compile `sources` with the Unity stubs into `out_dir/output` (an .exe name builds a
    console program, which `mono` can run: the stubs are inside it).

    Returns the errors as `file(line,col): error CS....: message` lines; an empty list means
    it compiled. Warnings do not fail the compile; each is issued as a CSharpWarning.
    `defines` are preprocessor symbols, e.g. `UNITY_2022_2_OR_NEWER`.
    """
    mcs = find_mcs()
    if mcs is None:
        raise McsNotFound("mcs, the Mono C# compiler, is not installed (apt-get install mono-mcs)")
    out_dir.mkdir(parents=True, exist_ok=True)
    target = "exe" if output.endswith(".exe") else "library"
    errors = _mcs(mcs, [*STUBS, *sources], out_dir / output, list(defines), target)
    stub_errors = [e for e in errors if any(e.startswith(f"{stub}(") for stub in STUBS)]
    if stub_errors:  # a broken stub is swaygen's bug, not the caller's
        raise RuntimeError("the Unity stubs do not compile:\n" + "\n".join(stub_errors))
    return errors


def _mcs(
    mcs: str,
    sources: list[Path],
    out: Path,
    defines: list[str],
    target: str,
) -> list[str]:
    args = [mcs, "-nologo", f"-target:{target}", f"-out:{out}", "-warn:4"]
    if defines:
        args.append("-define:" + ";".join(defines))
    args += [str(s) for s in sources]
    proc = subprocess.run(args, capture_output=True, text=True, check=False)
    lines = [ln.strip() for ln in (proc.stdout + proc.stderr).splitlines()]
    found = [ln for ln in lines if _DIAGNOSTIC.match(ln)]
    for ln in found:
        if " warning CS" in ln or ln.startswith("warning CS"):
            warnings.warn(ln, CSharpWarning, stacklevel=3)
    errors = [ln for ln in found if " error CS" in ln or ln.startswith("error CS")]
    if proc.returncode != 0 and not errors:  # failed without a diagnostic we recognise
        errors = [f"mcs exited with {proc.returncode}: " + " ".join(lines)[-2000:]]
    return errors
