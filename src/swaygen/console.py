"""The command line's two rich consoles (stdout and stderr), each made on its first use.

Importing rich costs about as much CPU as the rest of `swaygen --help`, which click prints
without it: commands that print through a console import rich then, and only then.
"""

from __future__ import annotations

import errno
import sys
import unicodedata
from pathlib import Path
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
            console.on_broken_pipe = _broken_pipe
            object.__setattr__(self, "_console", console)
        return console

    def print(self, *objects: Any, **kwargs: Any) -> None:
        """`Console.print`. One line of plain text, printed before anything needed the console,
        is written as it is, without importing rich: rich would print it unchanged (no markup,
        tabs or control characters; soft wrap), and a no-change build prints only such lines.
        Control characters in a text (a file name's ESC) are printed as escapes."""
        objects = tuple(terminal_safe(o) if type(o) is str else o for o in objects)
        if object.__getattribute__(self, "_console") is None and _plain(objects, kwargs):
            stderr = object.__getattribute__(self, "_options")().get("stderr", False)
            (sys.stderr if stderr else sys.stdout).write(objects[0] + "\n")
            return
        self.console().print(*objects, **kwargs)

    def __getattr__(self, name: str) -> Any:
        return getattr(self.console(), name)

    def __setattr__(self, name: str, value: Any) -> None:
        setattr(self.console(), name, value)


def _broken_pipe() -> None:
    """rich's own answer to a closed output (`| head`) is exit 1, which is swaygen's status for
    failed validation: the command line answers it instead, as for any write (swaygen.cli)."""
    raise BrokenPipeError(errno.EPIPE, "the output was closed")


def _plain(objects: tuple, kwargs: dict) -> bool:
    """A single ASCII line that rich, with these options, would print exactly as it is."""
    if len(objects) != 1 or type(objects[0]) is not str:
        return False
    text = objects[0]
    if set(kwargs) - {"markup", "highlight", "soft_wrap"} or not text.isascii():
        return False
    if not text.isprintable() or kwargs.get("highlight") or kwargs.get("soft_wrap") is False:
        return False
    return kwargs.get("markup") is False or "[" not in text


# Piped output (CI logs) gets wide tables instead of rich's 80-column default. No emoji codes:
# text from sources and file names (`// :warning:`, `root:x:0`) is printed as it is, never as
# pictures; markup is off for every line that carries such text (`markup=False`, `Text`).
out = LazyConsole(
    lambda: dict(
        highlight=False, soft_wrap=True, emoji=False, width=None if sys.stdout.isatty() else 160
    )
)
err = LazyConsole(lambda: dict(stderr=True, highlight=False, soft_wrap=True, emoji=False))


def terminal_safe(text: str) -> str:
    """`text` with every control character but line break and tab written as an escape
    (`\\x1b`, `\\x9b`, `\\x7f`), as git quotes a path: a file named `a<ESC>[31m.sway` must not
    recolour, move the cursor or retitle the terminal a diagnostic is printed on."""
    if text.isprintable():
        return text
    return "".join(
        c if c in "\n\t" or not unicodedata.category(c) == "Cc" else f"\\x{ord(c):02x}"
        for c in text
    )


def shown_path(path: Path) -> str:
    """A path as the command line prints it: relative to the working folder where it is in it."""
    try:
        return str(path.resolve().relative_to(Path.cwd()))
    except ValueError:
        return str(path)
