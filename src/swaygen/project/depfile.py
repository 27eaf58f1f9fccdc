"""`swaygen build --depfile FILE`: a Make/Ninja depfile, so a build system reruns swaygen exactly
when one of its inputs changed (CMake's `add_custom_command(... DEPFILE ...)`, Ninja's
`depfile =`, Make's `-include`).

One rule: every output of the build (as `BuildResult.outputs` names them, joined to `-o` as
given) depends on every file that was read to make them: the sources, everything they import
(the shipped `std` library included) and swaygen itself. "swaygen itself" is the set of package
files the build cache's fingerprint hashes (its code, grammar, stdlib and templates,
`cache.package_files`): the same notion of "swaygen changed" as the cache's, and it covers both
an edited checkout and a reinstall (pip writes every file anew). A stamp file would need
someone to touch it on every change; a missing listed file (a release that dropped one) just
makes Ninja and Make rebuild once, and the new depfile no longer names it.

Inputs are written as absolute paths: they are only stat'ed, and an absolute path means the
same whichever folder the build tool runs in (CMake reads a custom command's depfile relative
to its binary folder, while swaygen runs in the source folder). Outputs keep the spelling of
`-o`, as a compiler's `-MF` rule names its `-o` target: plain Ninja (without `deps = gcc`)
compares the first one with its rule's first output.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from swaygen.diagnostics import Diagnostic, SwayError
from swaygen.hashes import package_files
from swaygen.project import side_files
from swaygen.project.cache import dep_path


def escape(path: str) -> str:
    """One path in the syntax GCC writes and both Make and Ninja read: a space (and the
    backslashes before it), `#` and `:` are backslash-escaped, `$` is doubled. (A bare `:` ends
    Make's targets: `out: a:b` is "target pattern contains no '%'"; Ninja's parser turns `\\:`
    back into `:` where no blank follows, as it does `\\#`.) A newline cannot be written at
    all (Make and Ninja end a rule there), nor a `:` that ends the path (Ninja reads `a\\:`
    before a blank as `a\\`): SwayError."""
    if "\n" in path or "\r" in path:
        raise SwayError([Diagnostic(f"cannot name {path!r} in a depfile: it contains a newline")])
    if path.endswith(":"):
        raise SwayError(
            [Diagnostic(f"cannot name {path!r} in a depfile: Make and Ninja misread a final `:`")]
        )
    out: list[str] = []
    backslashes = 0
    for ch in path:
        if ch == "\\":
            backslashes += 1
            out.append(ch)
            continue
        if ch in " \t":
            out.append("\\" * backslashes + "\\")  # 2N+1 backslashes: N of them, then a blank
        elif ch in "#:":
            out.append("\\")
        elif ch == "$":
            out.append("$")
        backslashes = 0
        out.append(ch)
    return "".join(out)


def render(outputs: Iterable[Path], inputs: Iterable[Path]) -> str:
    """The depfile's text: `out1 out2 ...: in1 in2 ...`, one path a line (continued with `\\`),
    each side sorted with repeats dropped (a cached rebuild writes the same text)."""
    outs = [escape(str(p)) for p in sorted(set(outputs))]
    ins = [escape(str(p)) for p in sorted(set(inputs))]
    if not outs:
        raise SwayError([Diagnostic("nothing to write a depfile for: the build has no output")])
    head = " \\\n".join(outs)
    return head + ":" + "".join(f" \\\n  {p}" for p in ins) + "\n"


def inputs_of(deps: Iterable[str]) -> list[Path]:
    """The files behind a build's recorded dependencies (`BuildResult.deps`: absolute paths as
    reached, and `<std>` for a shipped library), plus swaygen's own files."""
    found = {Path(dep_path(d)).absolute() for d in deps}
    found.update(p.absolute() for p in package_files())
    return sorted(found)


def write(path: Path, outputs: Iterable[Path], deps: Iterable[str]) -> bool:
    """Write the depfile atomically (a temp file and a rename; an unchanged one keeps its
    modification time; a pipe or device is written as it is: `side_files.write`). Returns
    whether it was written. Raises OSError."""
    return side_files.write(Path(path), render(outputs, inputs_of(deps)).encode("utf-8"))
