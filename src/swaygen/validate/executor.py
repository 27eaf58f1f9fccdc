"""The validators' thread pools."""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from typing import Any

from swaygen.stopping import held


class Executor(ThreadPoolExecutor):
    """A ThreadPoolExecutor whose submit() a stop signal does not cut short. submit() may start
    a thread and wait for it to run; a KeyboardInterrupt in that wait leaves a thread that the
    executor has not recorded yet, so shutdown never tells it to end, and the interpreter's exit
    waits for it forever (a build stopped by Ctrl-C then hung)."""

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future[Any]:
        with held():
            return super().submit(fn, *args, **kwargs)
