"""The command line's package: the group (swaygen.cli) registers the commands, each command's
module imports only the shared modules (options, signals), and these import no command."""

from __future__ import annotations

import ast
from pathlib import Path

import click

from swaygen.cli import main

CLI = Path(__file__).resolve().parent.parent / "src/swaygen/cli"
SHARED = {"options", "signals"}


def _cli_imports(path: Path) -> set[str]:
    """The swaygen.cli modules `path` imports ('' for the group itself)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module == "swaygen.cli":
                found |= {alias.name for alias in node.names}
            elif node.module.startswith("swaygen.cli."):
                found.add(node.module.removeprefix("swaygen.cli."))
        elif isinstance(node, ast.ImportFrom) and node.level:
            found.add(node.module or "")
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name == "swaygen.cli" or alias.name.startswith("swaygen.cli."):
                    found.add(alias.name.removeprefix("swaygen.cli").lstrip("."))
    return found


def test_command_modules_import_only_the_shared_modules():
    modules = sorted(p for p in CLI.glob("*.py") if p.name not in ("__init__.py", "__main__.py"))
    assert {p.stem for p in modules} >= SHARED
    for path in modules:
        allowed = set() if path.stem in SHARED else SHARED
        assert _cli_imports(path) <= allowed, path.name
    assert _cli_imports(CLI / "signals.py") == set()


def test_every_command_has_its_own_module():
    ctx = click.Context(main)
    names = main.list_commands(ctx)
    assert names  # (the group's --help lists them)
    for name in names:
        command = main.get_command(ctx, name)
        module = command.callback.__module__
        assert module == f"swaygen.cli.{name.replace('-', '_')}", (name, module)
        assert (CLI / f"{module.rpartition('.')[2]}.py").is_file()
