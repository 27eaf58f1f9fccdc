"""The validators' thread pools, and a future of several."""

from __future__ import annotations

import threading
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


def all_of(futures: list[Future[Any]], convert: Callable[[list[Any]], Any]) -> Future[Any]:
    """A future of convert(every future's result, in order), set when the last one is done;
    cancelling it cancels them (those not started)."""
    out: Future[Any] = Future()
    left = [len(futures)]
    lock = threading.Lock()

    def one_done(_: Future[Any]) -> None:
        with lock:  # the callbacks run on the threads that finish the futures
            left[0] -= 1
            if left[0]:
                return
        if any(f.cancelled() for f in futures) or not out.set_running_or_notify_cancel():
            out.cancel()
            return
        failed = next((f.exception() for f in futures if f.exception() is not None), None)
        if failed is not None:
            out.set_exception(failed)
        else:
            out.set_result(convert([f.result() for f in futures]))

    for f in futures:
        f.add_done_callback(one_done)
    out.add_done_callback(lambda o: o.cancelled() and [f.cancel() for f in futures])
    return out
