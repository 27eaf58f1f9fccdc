"""How a command ends when it is stopped (Ctrl-C, SIGTERM) or its output is closed (`| head`).

Ctrl-C and SIGTERM raise in the main thread (KeyboardInterrupt, `Terminated`), so that the
command unwinds and cleans up, and then end it with one line and its own status (130, 143);
a write to a closed stdout ends it quietly with status 141. The group (swaygen.cli) puts
every command inside these.
"""

from __future__ import annotations

import signal
import sys
from contextlib import contextmanager
from signal import SIGINT, SIGTERM
from typing import NoReturn

from swaygen.console import err
from swaygen.exit_codes import EXIT_CLOSED_OUTPUT, EXIT_INTERRUPTED, EXIT_TERMINATED
from swaygen.stopping import stop


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread as Ctrl-C raises KeyboardInterrupt."""


class StopSignals:
    """While the command line runs, SIGINT and SIGTERM raise in the main thread
    (KeyboardInterrupt, Terminated), so that the command unwinds: temporary folders removed,
    child processes ended and waited for, staged output discarded. (SIGTERM's default would end
    the process at once, leaving all of them.) After the first, both are ignored: the cleanup
    takes seconds at most, and a second Ctrl-C, or the second copy `timeout` sends (to the
    command, then to its process group), would cut it short. They stay ignored when the
    program ends, for the same reason: its exit handlers end the validators' processes.
    Installed by the command line only, and undone when it is called with arguments (a test's
    CliRunner): a program using the API keeps its own handlers."""

    def __init__(self, program: bool) -> None:
        self.program = program
        self.previous: dict[int, object] = {}

    def __enter__(self) -> None:
        try:
            # a signal ignored when the program started (`cmd &` in a script, `trap '' INT`)
            # stays ignored, as Python itself leaves it
            self.previous = {
                s: signal.signal(s, self._raise)
                for s in (SIGINT, SIGTERM)
                if signal.getsignal(s) is not signal.SIG_IGN
            }
        except ValueError:  # not the main thread
            self.previous = {}

    def _raise(self, signum: int, _frame) -> None:
        for s in self.previous:
            signal.signal(s, signal.SIG_IGN)
        stop(Terminated if signum == SIGTERM else KeyboardInterrupt)

    def __exit__(self, *exc: object) -> None:
        for s, handler in self.previous.items():
            signal.signal(s, signal.SIG_IGN if self.program else handler)


def closed_output() -> bool:
    """Whether stdout or stderr is a pipe (or socket) whose reader has gone (`| head`); those
    are pointed at /dev/null, so that nothing more, not even the exit's flush, fails."""
    import os
    import select

    if not hasattr(select, "poll"):  # Windows: a broken pipe there is taken as closed
        closed = [1]
    else:
        closed = _hung_up()
    for fd in closed:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, fd)
        os.close(devnull)
    return bool(closed)


def _hung_up() -> list[int]:
    """Of stdout and stderr, those whose reader has gone (poll's POLLERR or POLLHUP)."""
    import select

    closed = []
    for fd in (1, 2):
        poll = select.poll()
        try:
            poll.register(fd, 0)  # POLLERR and POLLHUP are reported whatever is asked
            events = poll.poll(0)
        except (OSError, ValueError):
            continue
        if events and events[0][1] & (select.POLLERR | select.POLLHUP):
            closed.append(fd)
    return closed


@contextmanager
def exit_on_stop():
    """Ctrl-C or SIGTERM anywhere in the command, its report and its context included (not
    only in the command's body), ends it with its own status and one line, not click's
    `Aborted!` and status 1."""
    try:
        yield
    except KeyboardInterrupt as exc:
        stopped(exc)


def stopped(exc: KeyboardInterrupt) -> NoReturn:
    """Say how the command was stopped, in one line, and exit with that status."""
    terminated = isinstance(exc, Terminated)
    err.print("terminated" if terminated else "interrupted", markup=False)
    sys.exit(EXIT_TERMINATED if terminated else EXIT_INTERRUPTED)


@contextmanager
def quiet_on_closed_output():
    """A write to a closed stdout ends the command quietly, the standard way (see the Python
    docs' note on SIGPIPE): status EXIT_CLOSED_OUTPUT, no traceback. Any other broken pipe is
    left to the caller (an internal error)."""
    try:
        try:
            yield
        finally:
            sys.stdout.flush()  # here, where a failure can be handled, not at the exit's flush
    except BrokenPipeError:
        if not closed_output():
            raise
        sys.exit(EXIT_CLOSED_OUTPUT)
