"""Headless Chromium driven over the DevTools protocol, serving pages from 127.0.0.1.

Shared by the real Godot check (`swaygen.targets.godot.engine`) and the manifest-driven web page
test: a local http server serves a folder plus a few fixed routes (the page itself), Chromium
runs with ANGLE on SwiftShader (WebGL 1/2; WebGPU with `--enable-unsafe-webgpu`) in its own
process group and temporary profile, and Python evaluates expressions in the page
(`Runtime.evaluate`, promises awaited, values returned as JSON).
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any, BinaryIO

from swaygen import scratch
from swaygen.stopping import held
from swaygen.validate.model import ValidatorUnavailable

if TYPE_CHECKING:
    import http.server

CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome")
CHROMIUM_HINT = "install Chromium (apt-get install chromium) or set SWAYGEN_CHROMIUM"

# Measured to work here (see the shared TOOLING notes): ANGLE on SwiftShader, no GPU needed.
BASE_FLAGS = (
    "--headless=new",
    "--no-sandbox",
    "--use-gl=angle",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--ignore-gpu-blocklist",
    "--disable-background-timer-throttling",
    "--disable-backgrounding-occluded-windows",
    "--disable-renderer-backgrounding",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-default-apps",
    "--disable-extensions",
    "--disable-sync",
    "--no-first-run",
    "--no-default-browser-check",
    "--mute-audio",
)
WEBGPU_FLAGS = ("--enable-unsafe-webgpu",)  # without it requestAdapter() returns null

MIME_TYPES = {
    ".wasm": "application/wasm",
    ".pck": "application/octet-stream",
    ".js": "text/javascript",
    ".json": "application/json",
    ".wgsl": "text/plain",
    ".vert": "text/plain",
    ".frag": "text/plain",
}


class BrowserUnavailable(ValidatorUnavailable):
    """Chromium is missing, would not start, or died; the message says which and why."""


def find_chromium() -> Path:
    """SWAYGEN_CHROMIUM, else chromium/chromium-browser/google-chrome on PATH."""
    env = os.environ.get("SWAYGEN_CHROMIUM")
    if env:
        path = Path(env)
        if not (path.is_file() and os.access(path, os.X_OK)):
            raise BrowserUnavailable(
                f"SWAYGEN_CHROMIUM={env} is not an executable file; {CHROMIUM_HINT}"
            )
        return path
    for name in CHROMIUM_NAMES:
        found = shutil.which(name)
        if found:
            return Path(found)
    raise BrowserUnavailable(
        f"Chromium not found (looked for {', '.join(CHROMIUM_NAMES)} on PATH); {CHROMIUM_HINT}"
    )


class DevTools:
    """A minimal DevTools protocol client for one page (commands only; events are dropped)."""

    def __init__(self, url: str, timeout_s: float) -> None:
        import websocket  # websocket-client; imported here so importing this module stays light

        self._ws = websocket.create_connection(
            url, timeout=timeout_s, suppress_origin=True, enable_multithread=False
        )
        self._next_id = 0

    def call(self, method: str, params: dict[str, Any], timeout_s: float) -> dict[str, Any]:
        self._next_id += 1
        ident = self._next_id
        self._ws.send(json.dumps({"id": ident, "method": method, "params": params}))
        deadline = time.monotonic() + timeout_s
        while True:
            self._ws.settimeout(max(0.01, deadline - time.monotonic()))
            reply = json.loads(self._ws.recv())
            if reply.get("id") == ident:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})

    def evaluate(self, expression: str, timeout_s: float) -> Any:
        result = self.call(
            "Runtime.evaluate",
            {"expression": expression, "awaitPromise": True, "returnByValue": True},
            timeout_s,
        )
        if "exceptionDetails" in result:
            details = result["exceptionDetails"]
            text = details.get("exception", {}).get("description") or details.get("text")
            raise RuntimeError(f"page script failed: {text}")
        return result.get("result", {}).get("value")

    def close(self) -> None:
        with contextlib.suppress(Exception):
            self._ws.close()


def serve_folder(folder: Path, routes: dict[str, bytes]) -> http.server.ThreadingHTTPServer:
    """An http server on 127.0.0.1 (free port) serving `routes` (path -> bytes; "/" is the
    page, served as HTML) and the folder's files; quiet. Not started: serve_forever() it."""
    import http.server  # imported here: most users of this module never start a browser

    class Handler(http.server.SimpleHTTPRequestHandler):
        extensions_map = {**http.server.SimpleHTTPRequestHandler.extensions_map, **MIME_TYPES}

        def __init__(self, *args: Any, **kwargs: Any) -> None:
            super().__init__(*args, directory=str(folder), **kwargs)

        def do_GET(self) -> None:
            path = "/" if self.path == "/index.html" else self.path.split("?", 1)[0]
            if path in routes:
                body = routes[path]
                suffix = Path(path).suffix
                kind = MIME_TYPES.get(suffix, "text/html") if path != "/" else "text/html"
                self.send_response(200)
                self.send_header("Content-Type", f"{kind}; charset=utf-8")
                self.send_header("Content-Length", str(len(body)))
                self.send_header("Cache-Control", "no-store")
                self.end_headers()
                self.wfile.write(body)
                return
            super().do_GET()

        def log_message(self, format: str, *args: Any) -> None:
            pass

    class Server(http.server.ThreadingHTTPServer):
        daemon_threads = True

        def handle_error(self, request: Any, client_address: Any) -> None:
            # the browser went away mid-file (closed, or stopped by Ctrl-C): nothing to report
            if not isinstance(sys.exc_info()[1], ConnectionError):
                super().handle_error(request, client_address)

    return Server(("127.0.0.1", 0), Handler)


def _die_with_parent() -> None:
    """In the child before exec: SIGKILL when the parent dies (Linux prctl PR_SET_PDEATHSIG;
    elsewhere nothing)."""
    if sys.platform.startswith("linux"):
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # 1 = PR_SET_PDEATHSIG


def _group_alive(pgid: int) -> bool:
    """Whether a process of the group is still running (zombies, dead but not yet reaped by
    whoever adopted them, do not count). Without /proc (not Linux), assume none is."""
    try:
        entries = os.listdir("/proc")
    except OSError:
        return False
    for entry in entries:
        if not entry.isdigit():
            continue
        try:
            stat = Path("/proc", entry, "stat").read_text()
        except OSError:
            continue
        # "pid (comm) state ppid pgrp ...": comm may hold spaces and parentheses.
        fields = stat[stat.rfind(")") + 2 :].split()
        if len(fields) > 2 and int(fields[2]) == pgid and fields[0] not in ("Z", "X"):
            return True
    return False


def kill_group(proc: subprocess.Popen[bytes]) -> None:
    """SIGKILL Chromium's whole process group (no graceful exit needed: its profile is a temp
    folder), leader gone or not, and wait a little until none of it runs."""
    deadline = time.monotonic() + 5.0
    while True:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            break
        with contextlib.suppress(subprocess.TimeoutExpired):
            proc.wait(timeout=0.02)
        if proc.poll() is not None and not _group_alive(proc.pid):
            break
        if time.monotonic() > deadline:
            break
    with contextlib.suppress(subprocess.TimeoutExpired):
        proc.wait(timeout=1)


class HeadlessChromium:
    """One headless Chromium showing one page served from 127.0.0.1.

    `folder` is served as is, `routes` (path -> bytes) on top of it; "/" is the page opened.
    `flags` are added to BASE_FLAGS (e.g. WEBGPU_FLAGS, "--single-process"). start() returns
    once the page's DevTools target is connected; then evaluate() expressions in it. close()
    kills the browser's process group and removes the temporary profile. Not thread-safe.
    With `page_url`, no server is started: Chromium opens that page (a server of the caller's,
    such as `swaygen serve`'s) and `folder` and `routes` are unused.
    """

    def __init__(
        self,
        chromium: Path,
        folder: Path,
        routes: dict[str, bytes],
        flags: tuple[str, ...] = (),
        timeout_s: float = 60.0,
        prefix: str = "swaygen-chromium-",
        page_url: str | None = None,
    ) -> None:
        self.chromium = Path(chromium)
        self.page_url = page_url
        self.folder = Path(folder)
        self.routes = dict(routes)
        self.flags = tuple(flags)
        self.timeout_s = timeout_s
        self.prefix = prefix
        self.url: str | None = None
        self._proc: subprocess.Popen[bytes] | None = None
        # how Chromium ended on its own, before close() killed it (None: it had not)
        self.exit_status: int | None = None
        self._server: http.server.ThreadingHTTPServer | None = None
        self._serving: threading.Thread | None = None
        self._tmp: Path | None = None
        self._devtools: DevTools | None = None
        self._log_file: BinaryIO | None = None

    def __enter__(self) -> HeadlessChromium:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def start(self, started: float | None = None) -> None:
        """Serve, launch, connect; within timeout_s of `started` (default: now). Raises
        BrowserUnavailable (after close()) when any of it fails."""
        started = time.monotonic() if started is None else started
        try:
            with held():  # a stop between the mkdir and the name kept would leak the folder
                self._tmp = Path(scratch.mkdtemp(self.prefix))
            if self.page_url is not None:
                self.url = self.page_url
            else:
                server = serve_folder(self.folder, self.routes)
                self._serving = threading.Thread(
                    target=server.serve_forever,
                    kwargs={"poll_interval": 0.05},
                    name="swaygen-http",
                    daemon=True,
                )
                self._server = server
                self._serving.start()
                self.url = f"http://127.0.0.1:{self._server.server_address[1]}/"
            self._launch()
            port = self._devtools_port(started)
            self._devtools = DevTools(self._page_ws_url(port, started), self.timeout_s)
        except BrowserUnavailable:
            self.close()
            raise
        except Exception as exc:
            reason = f"{type(exc).__name__}: {exc}{self.tail()}"
            self.close()
            raise BrowserUnavailable(f"Chromium failed to start: {reason}") from exc
        except BaseException:  # Ctrl-C, SIGTERM: the browser and its folder go too
            self.close()
            raise

    def left(self, started: float) -> float:
        return self.timeout_s - (time.monotonic() - started)

    def _launch(self) -> None:
        assert self._tmp is not None and self.url is not None
        profile = self._tmp / "profile"
        runtime = self._tmp / "runtime"
        for folder in (profile, runtime, self._tmp / "config", self._tmp / "cache"):
            folder.mkdir(mode=0o700)
        env = dict(os.environ)
        env.update(
            XDG_CONFIG_HOME=str(self._tmp / "config"),
            XDG_CACHE_HOME=str(self._tmp / "cache"),
            XDG_RUNTIME_DIR=str(runtime),
        )
        args = [
            str(self.chromium),
            *BASE_FLAGS,
            *self.flags,
            f"--user-data-dir={profile}",
            "--remote-debugging-address=127.0.0.1",
            "--remote-debugging-port=0",
            self.url,
        ]
        self._log_file = (self._tmp / "chromium.log").open("wb")
        with held():  # likewise a stop between the fork and the Popen kept: an orphan
            self._proc = subprocess.Popen(
                args,
                stdin=subprocess.DEVNULL,
                stdout=self._log_file,
                stderr=self._log_file,
                env=env,
                start_new_session=True,  # own process group: close() kills all of it
                # and if this process is killed before close() (a timeout's SIGKILL), the kernel
                # kills the browser too: in its own session nothing else would, and it spins on
                preexec_fn=_die_with_parent,
            )

    @property
    def alive(self) -> bool:
        return self._proc is not None and self._proc.poll() is None

    def check_alive(self) -> None:
        """Raise BrowserUnavailable if Chromium has exited."""
        if self._proc is not None and self._proc.poll() is not None:
            raise BrowserUnavailable(
                f"Chromium ({self.chromium}) exited with status {self._proc.returncode}"
                f"{self.tail()}"
            )

    def tail(self) -> str:
        """The end of Chromium's own output, as "; Chromium said: ..." (or "")."""
        if self._tmp is None:
            return ""
        try:
            text = (self._tmp / "chromium.log").read_text(errors="replace").strip()
        except OSError:
            return ""
        return f"; Chromium said: {text[-800:]}" if text else ""

    def _devtools_port(self, started: float) -> int:
        assert self._tmp is not None
        marker = self._tmp / "profile" / "DevToolsActivePort"
        while True:
            self.check_alive()
            with contextlib.suppress(OSError, ValueError, IndexError):
                lines = marker.read_text().splitlines()
                if len(lines) >= 2:
                    return int(lines[0])
            if self.left(started) <= 0:
                raise BrowserUnavailable(
                    f"Chromium did not open its DevTools port within {self.timeout_s:g} s"
                    f"{self.tail()}"
                )
            time.sleep(0.02)

    def _page_ws_url(self, port: int, started: float) -> str:
        import urllib.request

        assert self.url is not None
        while True:
            self.check_alive()
            with contextlib.suppress(OSError, ValueError):
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=5) as r:
                    targets = json.load(r)
                for target in targets:
                    if target.get("type") == "page" and target.get("url", "").startswith(self.url):
                        return target["webSocketDebuggerUrl"]
            if self.left(started) <= 0:
                raise BrowserUnavailable(
                    f"Chromium did not open the page within {self.timeout_s:g} s"
                )
            time.sleep(0.02)

    def evaluate(self, expression: str, timeout_s: float | None = None) -> Any:
        """Evaluate in the page (a promise is awaited); its value as JSON. RuntimeError when
        the page script throws."""
        if self._devtools is None:
            raise BrowserUnavailable("Chromium is not started")
        return self._devtools.evaluate(
            expression, self.timeout_s if timeout_s is None else timeout_s
        )

    def call(
        self, method: str, params: dict[str, Any], timeout_s: float | None = None
    ) -> dict[str, Any]:
        """Send one DevTools protocol command to the page (e.g. `Input.insertText`)."""
        if self._devtools is None:
            raise BrowserUnavailable("Chromium is not started")
        return self._devtools.call(
            method, params, self.timeout_s if timeout_s is None else timeout_s
        )

    def wait_for(self, expression: str, timeout_s: float | None = None) -> Any:
        """Evaluate until the value is truthy (the page may still be loading); return it."""
        started = time.monotonic()
        limit = self.timeout_s if timeout_s is None else timeout_s
        while True:
            try:
                value = self.evaluate(expression, max(0.5, limit - (time.monotonic() - started)))
            except RuntimeError as exc:
                if "execution context" not in str(exc):  # the page is still loading
                    raise
                value = None
            if value:
                return value
            self.check_alive()
            if time.monotonic() - started > limit:
                raise BrowserUnavailable(f"page did not get ready within {limit:g} s: {expression}")
            time.sleep(0.05)

    def close(self) -> None:
        """Kill Chromium, stop the server, remove temporary folders. Idempotent."""
        if self._devtools is not None:
            self._devtools.close()
            self._devtools = None
        if self._proc is not None:
            if self._proc.poll() is not None:
                self.exit_status = self._proc.returncode
            kill_group(self._proc)
            self._proc = None
        if self._log_file is not None:
            self._log_file.close()
            self._log_file = None
        if self._server is not None:
            # shutdown() waits for serve_forever to stop: it never returns where the thread
            # did not start (a signal between making the server and starting its thread)
            if self._serving is not None and self._serving.is_alive():
                self._server.shutdown()
            self._server.server_close()
            self._server = None
            self._serving = None
        if self._tmp is not None:
            _remove_socket_folder(self._tmp / "profile")
            shutil.rmtree(self._tmp, ignore_errors=True)
            self._tmp = None
        self.url = None


_SOCKET_FOLDERS = ("org.chromium.", ".com.google.Chrome.")  # Chromium's, Google Chrome's


def _remove_socket_folder(profile: Path) -> None:
    """Chromium keeps its singleton socket in a folder of its own in TMPDIR
    (org.chromium.Chromium.XXXXXX), which it removes only on a clean exit, not on the kill
    close() gives it; the profile's SingletonSocket link names it. (The folder is not moved
    into ours with TMPDIR: the socket's path would grow past the 107 bytes a socket's may.)"""
    try:
        socket = Path(os.readlink(profile / "SingletonSocket"))
    except OSError:
        return
    if socket.name == "SingletonSocket" and socket.parent.name.startswith(_SOCKET_FOLDERS):
        shutil.rmtree(socket.parent, ignore_errors=True)
