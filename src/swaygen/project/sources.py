"""Which files a build reads: effect sources and library files in the named folders (default
`spec/`), and who owns output (`source_id`: a source as the output folder names it)."""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path

from swaygen.bounded import read_regular
from swaygen.diagnostics import Diagnostic, SwayError
from swaygen.front.source import lexer_text
from swaygen.project.fileio import is_leftover

DEFAULT_SPEC_DIR = Path("spec")


_EFFECT_DEF = re.compile(r"(?<![A-Za-z0-9_])effect\s+[A-Za-z_]")


@dataclass
class Found:
    """What `find_sources` found: the effect sources to build, the library files (in a named
    folder, with no `effect` keyword: they are parsed by the build, not compiled) and the
    folders that were named (the default `spec/` included)."""

    sources: list[Path]
    libraries: list[Path]
    folders: list[Path]


def find_sources(paths: list[Path] | None) -> Found:
    """Explicit files as given; directories (default `spec/`) searched for *.sway, sorted.
    In a directory, a file with no `effect` keyword (a cheap test: no parse) is a library, and
    one in a stage folder a killed build left is skipped. A link that cannot be followed (a
    symlink loop) is kept as a source: the build reports it as that source's error. A file
    found in a folder that is a symlink to a file outside the folder is refused (nothing of it
    is read: a build prints a source's lines in its diagnostics, and a repository's
    `spec/x.sway -> ~/.ssh/id_rsa` would print the key's first line in a CI log); name such a
    file on the command line to build it. Raises SwayError for a path that does not exist, or
    for such a link."""
    found = Found([], [], [])
    seen: set[str] = set()
    # a file named on the command line is a source, even where a named folder holds it too
    named = {os.path.realpath(p) for p in paths or [] if not p.is_dir()}
    for p in paths or [DEFAULT_SPEC_DIR]:
        if p.is_dir():
            found.folders.append(p)
            # not a copy in the stage folder a killed build left (a source kept in its effect
            # folder is linked into it): the build removes that, it builds nothing from it
            files = sorted(f for f in p.rglob("*.sway") if not _in_leftover(f, p))
            _confined(files, p)
        elif p.exists() or p.is_symlink():
            files = [p]
        else:
            raise SwayError([Diagnostic(f"no such file or directory: {p}")])
        for f in files:
            key = os.path.realpath(f)  # the same file named twice is built once
            if key in seen or (f is not p and key in named):
                continue
            seen.add(key)
            (found.libraries if f is not p and _is_library(f) else found.sources).append(f)
    return found


def _confined(files: list[Path], folder: Path) -> None:
    """Raise SwayError for the first of `files` (found in `folder`) that resolves outside it."""
    root = Path(os.path.realpath(folder))
    for f in files:
        real = Path(os.path.realpath(f))
        if real != root and not real.is_relative_to(root):
            raise SwayError(
                [
                    Diagnostic(
                        f"{f} links to a file outside {folder}: not read",
                        hint="name it on the command line to build it",
                    )
                ]
            )


def _in_leftover(path: Path, top: Path) -> bool:
    return any(is_leftover(Path(part)) for part in path.relative_to(top).parts[:-1])


def discover_sources(paths: list[Path] | None) -> list[Path]:
    """The effect sources `find_sources` finds. Raises SwayError when there is none."""
    found = find_sources(paths)
    if not found.sources:
        raise nothing_to_build(paths, len(found.libraries))
    return found.sources


def nothing_to_build(paths: list[Path] | None, libraries: int) -> SwayError:
    where = ", ".join(str(p) for p in paths or [DEFAULT_SPEC_DIR])
    libs = f" ({libraries} library file(s) that define no effect)" if libraries else ""
    return SwayError([Diagnostic(f"nothing to build: no effect source (.sway) in {where}{libs}")])


def _is_library(path: Path) -> bool:
    """A readable text file with content but no `effect` keyword (cheap: no parse)."""
    try:
        text = read_regular(path).decode("utf-8")
    except (OSError, UnicodeDecodeError):
        return False  # let the build report it
    # comments blanked as the lexer blanks them (a `//` inside a doc string is not one)
    return bool(text.strip()) and not _EFFECT_DEF.search(lexer_text(text).text)


def read_paths(deps: object) -> set[str]:
    """The real paths of the files a source read (its cache `deps` or its diagnostics'
    `sources`), shipped libraries (`<std>`) left out."""
    return {os.path.realpath(d) for d in deps if not str(d).startswith("<")}


def source_id(source: Path, out_dir: Path) -> str:
    """Who owns output: a source's path relative to the output folder, from both absolute paths
    as written (symlinks not resolved). The working directory does not change it (building from
    `tools/` with `-o ../out` names the same source as building from the root with `-o out`), and
    neither does moving the project with its output. Where no relative path exists (another
    drive) it is the absolute path."""
    src, out = os.path.abspath(source), os.path.abspath(out_dir)
    try:
        return Path(os.path.relpath(src, out)).as_posix()
    except ValueError:
        return Path(src).as_posix()


def source_of(ident: str, out_dir: Path) -> Path:
    """The file a `source_id` names (joined lexically, as it was made)."""
    return Path(os.path.normpath(os.path.join(os.path.abspath(out_dir), ident)))
