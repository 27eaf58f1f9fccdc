"""The playground's builds, in a child process with a deadline.

A build is the compiler run on text from the page; text of a few hundred KiB can take minutes
(11,000 `let`s without their `;`: 198 s here) and a thread cannot be stopped. So a build runs in
a worker process (one per playground, started on the first build, builds one at a time); one
that takes longer than BUILD_SECONDS is stopped by ending the process, and the next build starts
a new one. The worker ignores Ctrl-C (the terminal's SIGINT reaches the whole process group: the
server stops it) and ends with the server (a daemon process).
"""

from __future__ import annotations

import contextlib
import multiprocessing
import signal
import threading
from pathlib import Path
from typing import Any

BUILD_SECONDS = 20.0  # a build running longer is stopped (foliage, 8 variants: 0.32 s)
START_SECONDS = 120.0  # for a new worker to import the compiler (about 1 s)
TARGETS = ["glsl300es", "wgsl"]  # what the page draws (WebGL2) and checks (WebGPU)

Result = tuple[bool, list[dict], dict[str, dict[str, bytes]]]


def compile_text(path: Path, text: str, roots: tuple[Path, ...]) -> Result:
    """Compile `text` as the file `path`: whether it compiled, the diagnostics as JSON objects
    (`--format json`) and each effect's files (name -> bytes, manifest.json among them)."""
    from swaygen.compiler import compile_program
    from swaygen.diagnostics import Diagnostic, SwayError
    from swaygen.front.loader import load_program
    from swaygen.project.manifests import effect_files
    from swaygen.report import Report

    effects: dict[str, dict[str, bytes]] = {}
    try:
        program = load_program(path, text, roots)
        compiled = compile_program(program, TARGETS)
        if not compiled:
            raise SwayError([Diagnostic("this file defines no effect")], program.sources)
        warnings = [w for ce in compiled for w in ce.warnings]
        for ce in compiled:
            # the same files `swaygen build` writes for these targets (owner and merge aside)
            effects[ce.name] = effect_files(ce, ce.manifest())
        ok = True
    except SwayError as exc:
        warnings, ok = exc.diagnostics, False
    except RecursionError:
        warnings, ok = [Diagnostic("effect too deeply nested to compile")], False
    return ok, Report(list(warnings)).json(), effects


def _work(conn: Any) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    import swaygen.compiler  # noqa: F401  (before "ready": a build's time is the build's)

    conn.send("ready")
    while True:
        try:
            path, text, roots = conn.recv()
        except EOFError:
            return
        conn.send(compile_text(path, text, roots))


class Overran(Exception):
    """The build took longer than its deadline and was stopped."""


class Worker:
    """A child process that compiles, one build at a time (thread-safe)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._proc: Any = None
        self._conn: Any = None

    def compile(self, path: Path, text: str, roots: tuple[Path, ...], seconds: float) -> Result:
        """compile_text in the worker. Raises Overran after `seconds` (the worker is ended)."""
        with self._lock:
            if self._proc is None or not self._proc.is_alive():
                self._start()
            try:
                self._conn.send((path, text, roots))
                if self._conn.poll(seconds):
                    return self._conn.recv()
            except (EOFError, OSError):  # the worker died (killed, out of memory)
                self._stop()
                raise Overran("the build process ended before the build did") from None
            self._stop()
            raise Overran(f"the build took longer than {seconds:g} s and was stopped")

    def _start(self) -> None:
        context = multiprocessing.get_context("spawn")
        ours, theirs = context.Pipe()
        proc = context.Process(target=_work, args=(theirs,), daemon=True, name="swaygen-build")
        proc.start()
        theirs.close()
        if not ours.poll(START_SECONDS) or ours.recv() != "ready":
            proc.kill()
            raise RuntimeError("the build process did not start")
        self._proc, self._conn = proc, ours

    def _stop(self) -> None:
        proc, conn, self._proc, self._conn = self._proc, self._conn, None, None
        if proc is not None:
            proc.kill()
            proc.join(10)
        if conn is not None:
            with contextlib.suppress(OSError):
                conn.close()

    def close(self) -> None:
        with self._lock:
            self._stop()
