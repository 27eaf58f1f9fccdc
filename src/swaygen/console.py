"""The command line's two rich consoles (stdout and stderr), each made on its first use.

Importing rich costs about as much CPU as the rest of `swaygen --help`, which click prints
without it: commands that print through a console import rich then, and only then.
"""

from __future__ import annotations

import sys
from typing import Any


class LazyConsole:
    """Stands for a `rich.console.Console`: attribute reads and writes go to the console,
    which is made with `options()` the first time one is needed."""

    def __init__(self, options) -> None:
        object.__setattr__(self, "_options", options)
        object.__setattr__(self, "_console", None)

    def console(self) -> Any:
        """The rich Console itself (made now if it was not yet)."""
        console = object.__getattribute__(self, "_console")
        if console is None:
            from rich.console import Console

            console = Console(**object.__getattribute__(self, "_options")())
            object.__setattr__(self, "_console", console)
        return console

    def __getattr__(self, name: str) -> Any:
        return getattr(self.console(), name)

    def __setattr__(self, name: str, value: Any) -> None:
        setattr(self.console(), name, value)


# Piped output (CI logs) gets wide tables instead of rich's 80-column default. No emoji codes:
# text from sources and file names (`// :warning:`, `root:x:0`) is printed as it is, never as
# pictures; markup is off for every line that carries such text (`markup=False`, `Text`).
out = LazyConsole(
    lambda: dict(
        highlight=False, soft_wrap=True, emoji=False, width=None if sys.stdout.isatty() else 160
    )
)
err = LazyConsole(lambda: dict(stderr=True, highlight=False, soft_wrap=True, emoji=False))
