"""Stop signals (Ctrl-C, SIGTERM) that wait for the end of a short critical section.

The command line's handlers (swaygen.cli) raise through `stop`; code that must not be cut
short in the middle runs under `held()`, and the exception is raised when the outermost such
block ends. Used for ThreadPoolExecutor.submit (swaygen.validate.executor). Only the main
thread counts: signal handlers run there.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

_held = 0
_pending: type[BaseException] | None = None


def _main_thread() -> bool:
    import threading  # only where held() is used, which has it loaded already

    return threading.current_thread() is threading.main_thread()


@contextmanager
def held() -> Iterator[None]:
    """A stop signal arriving in the block is raised at its end (in the main thread)."""
    global _held, _pending
    if not _main_thread():
        yield
        return
    _held += 1
    try:
        yield
    finally:
        _held -= 1
        if _held == 0 and _pending is not None:
            exc, _pending = _pending, None
            raise exc


def stop(exc: type[BaseException]) -> None:
    """Raise `exc` now, or at the end of the outermost `held()` block running."""
    global _pending
    if _held:
        _pending = exc
        return
    raise exc
