"""Which folders an `import "path.sway"` may read: the project, and the folders named with `-I`.

An effect source is text someone else may have written (an asset pack, a mod, a pull request);
compiling it must not read, or print in a diagnostic, a file outside the project. The project is
the folder of each source given (a folder given is itself a root), plus the standard library's
folder. Paths are compared with `..` and symlinks resolved, so what counts is where a file
really is: a folder linked in from elsewhere is named with `-I` like any other.

Import-light (no lark): the build step computes roots before it knows whether it will parse.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path


def project_roots(
    sources: Iterable[Path | str], include: Iterable[Path | str] = ()
) -> tuple[Path, ...]:
    """The folders imports may read from (resolved, deduplicated, in order): each source
    folder given, the folder of each source file given, then each include folder."""
    roots: list[Path] = []
    for s in sources:
        p = Path(s)
        roots.append(p if p.is_dir() else p.parent)
    roots.extend(Path(i) for i in include)
    out: list[Path] = []
    for r in roots:
        resolved = resolve(r)
        if resolved is not None and resolved not in out:
            out.append(resolved)
    return tuple(out)


def resolve(path: Path) -> Path | None:
    """`path` made absolute with `..` and symlinks resolved; None for a symlink loop or a
    path the system cannot resolve."""
    try:
        return Path(os.path.realpath(path, strict=False))
    except (OSError, RuntimeError, ValueError):
        return None


def inside(path: Path, roots: Iterable[Path]) -> bool:
    """Whether the resolved `path` lies in one of the resolved `roots`."""
    return any(path == r or path.is_relative_to(r) for r in roots)
