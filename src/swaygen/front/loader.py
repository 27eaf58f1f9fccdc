"""Load an effect source and everything it imports (`import std`, `import "lib.sway"`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from swaygen.diagnostics import Diagnostic, Span, SwayError
from swaygen.front import ast
from swaygen.front.parser import parse

STDLIB_PACKAGE = "swaygen.stdlib"


@dataclass
class Program:
    root: ast.Module
    modules: dict[str, ast.Module]  # every module reachable from root, root included
    sources: dict[str, str]  # path -> text, for diagnostics and cache keys
    # Every file read, by the path it was reached through (the source as given, each import as
    # written, symlinks not resolved) -> its key in `sources`. The build cache records these, so
    # that an edit or a repointed link is noticed.
    reached: dict[Path, str] = field(default_factory=dict)


def library_path(name: str) -> Path | None:
    """A library name such as `std` -> the .sway file shipped in the package."""
    candidate = resources.files(STDLIB_PACKAGE).joinpath(f"{name}.sway")
    return Path(str(candidate)) if candidate.is_file() else None


def read_source(path: Path, display: str) -> str:
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise SwayError([Diagnostic(f"cannot read {display}: {exc.strerror}")]) from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        col = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
        raise SwayError(
            [
                Diagnostic(
                    f"invalid UTF-8 byte 0x{data[exc.start]:02x}",
                    Span(display, line, col, line, col + 1),
                    hint="effect sources must be UTF-8 text",
                )
            ],
            {display: data.decode("utf-8", "replace")},
        ) from None
    if "\x00" in text:
        line = text[: text.index("\x00")].count("\n") + 1
        raise SwayError(
            [
                Diagnostic(
                    "file contains NUL bytes; is it a binary file?", Span(display, line, 1, line, 2)
                )
            ]
        )
    return text


def load_program(path: Path | str, text: str | None = None) -> Program:
    """Parse `path` (or `text`, shown as `path`) and its imports, depth first."""
    path = Path(path)
    # The same spelling as imports get, so an import cycle back to the root is recognised.
    display = _display(_resolve(path, str(path))) if text is None else str(path)
    sources: dict[str, str] = {}
    modules: dict[str, ast.Module] = {}
    reached: dict[Path, str] = {}
    if text is None:
        text = read_source(path, display)
        reached[path] = display
    sources[display] = text
    try:
        root = parse(text, display)
    except SwayError as exc:
        exc.sources.update(sources)
        raise
    modules[display] = root
    _load_imports(root, path, sources, modules, [display], reached)
    return Program(root, modules, sources, reached)


def _resolve(path: Path, shown: str, span: Span | None = None, sources: dict | None = None) -> Path:
    try:
        return path.resolve()
    except (RuntimeError, OSError):  # Python < 3.13 raises RuntimeError for a symlink loop
        error = Diagnostic(f"cannot read {shown}: symlink loop", span)
        raise SwayError([error], dict(sources or {})) from None


def _load_imports(
    mod: ast.Module,
    path: Path,
    sources: dict[str, str],
    modules: dict[str, ast.Module],
    stack: list[str],
    reached: dict[Path, str],
) -> None:
    for imp in mod.imports:
        if imp.is_path:
            written = path.parent / imp.target
            target = _resolve(written, f"imported file `{imp.target}`", imp.span, sources)
            target_display = _display(target)
            if not target.is_file():
                raise SwayError(
                    [Diagnostic(f"cannot find imported file `{imp.target}`", imp.span)], sources
                )
            reached[written] = target_display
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
        try:
            text = read_source(target, target_display)
            sources[target_display] = text
            sub = parse(text, target_display)
        except SwayError as exc:
            exc.sources.update(sources)
            raise
        modules[target_display] = sub
        _load_imports(sub, target, sources, modules, [*stack, target_display], reached)


def _display(p: Path) -> str:
    try:
        return str(p.relative_to(Path.cwd()))
    except ValueError:
        return str(p)
