"""Load an effect source and everything it imports (`import std`, `import "lib.sway"`)."""

from __future__ import annotations

import errno
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from swaygen.bounded import read_regular
from swaygen.diagnostics import Diagnostic, Span, SwayError, line_col
from swaygen.front import ast
from swaygen.front.parser import parse
from swaygen.front.roots import inside, resolve
from swaygen.front.source import strip_bom
from swaygen.resources import STDLIB_PACKAGE, library_path

# How many files deep imports may nest (a imports b imports c ...): each level is a parse and
# a load inside the one that imports it, so a chain of thousands would run out of Python's
# stack inside lark. Far above any real project (the shipped specs nest 2 deep).
MAX_IMPORT_DEPTH = 200


@dataclass
class Program:
    root: ast.Module
    modules: dict[str, ast.Module]  # every module reachable from root, root included
    sources: dict[str, str]  # path -> text, for diagnostics and cache keys
    # Every file read, by the path it was reached through (the source as given; each import as
    # written, joined to the folder of the file that imports it as that file was resolved, so
    # links are not resolved in the last step) -> its key in `sources`. The build cache records
    # these, so that an edit or a repointed link is noticed. (A repointed link in the folder
    # path of a nested import's parent is noticed through that parent's own entry.)
    reached: dict[Path, str] = field(default_factory=dict)


def read_source(path: Path, display: str) -> str:
    try:
        data = read_regular(path)
    except OSError as exc:
        raise SwayError([Diagnostic(f"cannot read {display}: {exc.strerror}")]) from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line, col = line_col(strip_bom(data[: exc.start].decode("utf-8", "replace")))
        raise SwayError(
            [
                Diagnostic(
                    f"invalid UTF-8 byte 0x{data[exc.start]:02x}",
                    Span(display, line, col, line, col + 1),
                    hint="effect sources must be UTF-8 text",
                )
            ],
            {display: strip_bom(data.decode("utf-8", "replace"))},
        ) from None
    text = strip_bom(text)
    if "\x00" in text:
        line, _ = line_col(text[: text.index("\x00")])
        raise SwayError(
            [
                Diagnostic(
                    "file contains NUL bytes; is it a binary file?", Span(display, line, 1, line, 2)
                )
            ]
        )
    return text


# (shown path, text) -> its parse: what a caller that loads many programs sharing imports
# passes to `load_program` (`parsed=`), so that each file is parsed once, not once per program
# that reaches it (a folder of 600 libraries importing each other in a chain: 40,000 parses,
# 200 s, before).
ParseCache = dict[tuple[str, str], ast.Module]


def load_program(
    path: Path | str,
    text: str | None = None,
    roots: Sequence[Path] | None = None,
    parsed: ParseCache | None = None,
) -> Program:
    """Parse `path` (or `text`, shown as `path`) and its imports, depth first.

    `roots` are the resolved folders imports may read (`front.roots.project_roots`); by
    default the folder of `path`. The standard library's folder is always one. `parsed`: a
    cache of parses shared with other calls (the modules are not changed by loading)."""
    path = Path(path)
    _check_name(str(path))
    # The same spelling as imports get, so an import cycle back to the root is recognised.
    display = _display(_resolve(path, str(path))) if text is None else str(path)
    sources: dict[str, str] = {}
    modules: dict[str, ast.Module] = {}
    reached: dict[Path, str] = {}
    if text is None:
        text = read_source(path, display)
        reached[path] = display
    else:
        text = strip_bom(text)
    sources[display] = text
    if roots is None:
        roots = [r for r in [resolve(path.parent)] if r is not None]
    roots = [*roots, *_stdlib_roots()]
    try:
        root = _parse(text, display, parsed)
    except SwayError as exc:
        exc.sources.update(sources)
        raise
    modules[display] = root
    _load_imports(root, path, sources, modules, [display], roots, reached, parsed)
    return Program(root, modules, sources, reached)


def _check_name(name: str) -> None:
    """A file name that is not UTF-8 (a Latin-1 `café.sway`: Python holds its bytes as lone
    surrogates) is refused with one line: the name is written into the output (manifests,
    `// from` comments), which is UTF-8 text."""
    try:
        name.encode("utf-8")
    except UnicodeEncodeError as exc:
        raw = os.fsencode(name)
        shown = raw.decode("utf-8", "backslashreplace")
        bad = os.fsencode(name[exc.start])[0]
        raise SwayError(
            [
                Diagnostic(
                    f"cannot build {shown}: its file name is not UTF-8 (byte 0x{bad:02x})",
                    hint="rename it: file names are written into the output, which is UTF-8",
                )
            ]
        ) from None


def _resolve(path: Path, shown: str) -> Path:
    try:
        return path.resolve()
    except (RuntimeError, OSError):  # Python < 3.13 raises RuntimeError for a symlink loop
        raise SwayError([Diagnostic(f"cannot read {shown}: symlink loop")]) from None


def _stdlib_roots() -> list[Path]:
    folder = resolve(Path(str(resources.files(STDLIB_PACKAGE))))
    return [folder] if folder is not None else []


def _import_target(imp: ast.Import, path: Path, roots: Sequence[Path]) -> Path:
    """The file `import "..."` names, checked before anything reads it: inside a root (so no
    file outside the project is read, or shown in an error), a `.sway` file, there."""

    def fail(message: str, hint: str | None = None) -> SwayError:
        return SwayError([Diagnostic(message, imp.span, hint)])

    target = resolve(path.parent / imp.target)
    if target is None:
        raise fail(f"cannot resolve imported path `{imp.target}`")
    project = [r for r in roots if r not in _stdlib_roots()]
    if not inside(target, roots):
        shown = ", ".join(_display(r) or "." for r in project) or "(none)"
        raise fail(
            f"`{imp.target}` is outside the project ({shown})",
            "imports read only the folders of the sources given; to import from another "
            "folder, name it with `-I DIR` (`--include DIR`)",
        )
    if not (imp.target.endswith(".sway") and target.suffix == ".sway"):
        raise fail(
            f"`{imp.target}` is not a `.sway` file",
            'imports name effect sources, such as `import "lib/terms.sway"`',
        )
    # where it looked: imports are relative to the importing file, and `-I` is no search path
    missing = (
        f"cannot find imported file `{imp.target}` (no {_display(target) or target})",
        "an import is relative to the file that imports it; `-I DIR` only lets imports read "
        "that folder",
    )
    try:
        os.stat(target)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise fail(f"imported file `{imp.target}` is a symlink loop") from None
        raise fail(*missing) from None
    if not target.is_file():
        raise fail(*missing)
    return target


def _load_imports(
    mod: ast.Module,
    path: Path,
    sources: dict[str, str],
    modules: dict[str, ast.Module],
    stack: list[str],
    roots: Sequence[Path],
    reached: dict[Path, str],
    parsed: ParseCache | None = None,
) -> None:
    for imp in mod.imports:
        if imp.is_path:
            try:
                target = _import_target(imp, path, roots)
            except SwayError as exc:
                exc.sources.update(sources)
                raise
            target_display = _display(target)
            reached[path.parent / imp.target] = target_display
        else:
            lib = library_path(imp.target)
            if lib is None:
                raise SwayError(
                    [
                        Diagnostic(
                            f"unknown library `{imp.target}`",
                            imp.span,
                            hint='the shipped library is `std`; import files as "path.sway"',
                        )
                    ],
                    sources,
                )
            target, target_display = lib, f"<{imp.target}>"
        if target_display in stack:
            cycle = " -> ".join([*stack[stack.index(target_display) :], target_display])
            raise SwayError([Diagnostic(f"import cycle: {cycle}", imp.span)], sources)
        if target_display in modules:
            continue
        if len(stack) >= MAX_IMPORT_DEPTH:
            shown = [f"`{s}`" for s in [*stack, target_display]]
            raise SwayError(
                [
                    Diagnostic(
                        f"imports nest more than {MAX_IMPORT_DEPTH} files deep "
                        f"({' -> '.join([*shown[:3], '...', *shown[-2:]])})",
                        imp.span,
                        hint="import the libraries side by side from one file, not each "
                        "through the one before",
                    )
                ],
                sources,
            )
        try:
            text = read_source(target, target_display)
            sources[target_display] = text
            sub = _parse(text, target_display, parsed)
        except SwayError as exc:
            exc.sources.update(sources)
            raise
        modules[target_display] = sub
        _load_imports(
            sub, target, sources, modules, [*stack, target_display], roots, reached, parsed
        )


def _parse(text: str, display: str, parsed: ParseCache | None) -> ast.Module:
    if parsed is None:
        return parse(text, display)
    module = parsed.get((display, text))
    if module is None:
        module = parsed[display, text] = parse(text, display)
    return module


def _display(p: Path) -> str:
    try:
        return str(p.relative_to(Path.cwd()))
    except ValueError:
        return str(p)
