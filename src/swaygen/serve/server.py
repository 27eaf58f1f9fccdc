"""The playground's HTTP server (see swaygen.serve for what it serves and whom it trusts)."""

from __future__ import annotations

import contextlib
import hmac
import http.server
import json
import os
import re
import secrets
import socket
import sys
import tempfile
import threading
import time
import traceback
from pathlib import Path
from typing import Any
from urllib.parse import unquote, urlsplit

from swaygen.serve.playground import Playground, SaveRefused
from swaygen.web import DRIVER_JS, HERE

HOST = "127.0.0.1"
DEFAULT_PORT = 8470
MAX_BODY = 1024 * 1024  # bytes of one POST: anything larger is refused before it is read
MAX_SOURCE = 256 * 1024  # bytes of a source's text (the largest shipped spec is 3 KB)
READ_SECONDS = 10.0  # a request (line, headers, body) must arrive within this
MAX_CONNECTIONS = 32  # open at once: past it the one waiting longest for its request is dropped
BACKLOG = 128  # connections the kernel queues before accept (5, the default, reset some)

PAGE = HERE / "playground.html"
SCRIPT = HERE / "playground.js"
_BUILD_PATH = re.compile(r"^/build/(\d+)/([A-Za-z_][A-Za-z0-9_]*)/([A-Za-z0-9_.-]+)$")
_SINGLE = ("Host", "Origin", "Content-Type", "Content-Length", "Transfer-Encoding")


def _allowed_hosts(port: int) -> set[str]:
    return {f"{HOST}:{port}", f"localhost:{port}"}


def make_server(
    playground: Playground, port: int = DEFAULT_PORT, token: str | None = None
) -> _Server:
    """The playground's http server on 127.0.0.1:`port` (0: any free port); not started. Every
    URL starts with /`token`/ (default: a new random one; `server.url` is the page's URL).
    Raises OSError when the port cannot be bound."""
    static = {
        "/": (PAGE, "text/html"),
        "/playground.js": (SCRIPT, "text/javascript"),
        "/manifest_driver.js": (DRIVER_JS, "text/javascript"),
    }

    class Handler(http.server.BaseHTTPRequestHandler):
        server_version = "swaygen-serve"
        timeout = READ_SECONDS  # each read and write of the connection
        server: _Server

        def _send(self, status: int, body: bytes, kind: str = "application/json") -> None:
            self.send_response(status)
            self.send_header("Content-Type", f"{kind}; charset=utf-8")
            self.send_header("Content-Length", str(len(body)))
            self.send_header("Cache-Control", "no-store")
            self.send_header("X-Content-Type-Options", "nosniff")
            self.send_header("Referrer-Policy", "no-referrer")  # the URL holds the token
            self.send_header("Connection", "close")
            self.end_headers()
            if self.command != "HEAD":
                self.wfile.write(body)

        def _json(self, status: int, value: Any) -> None:
            self._send(status, json.dumps(value).encode("utf-8"))

        def _refuse(self, status: int, why: str) -> None:
            self._json(status, {"error": why})

        def _route(self) -> str | None:
            """The request's path below the token, once the headers are checked; None where
            it was refused (the answer is sent)."""
            for name in _SINGLE:
                if len(self.headers.get_all(name) or []) > 1:
                    self._refuse(400, f"more than one {name} header")
                    return None
            port = self.server.server_address[1]
            if self.headers.get("Host", "") not in _allowed_hosts(port):
                self._refuse(403, "this server answers only to 127.0.0.1 and localhost")
                return None
            origin = self.headers.get("Origin")
            if origin is not None and urlsplit(origin).netloc not in _allowed_hosts(port):
                self._refuse(403, "cross-origin request refused")
                return None
            path = urlsplit(self.path).path
            head, sep, rest = path.removeprefix("/").partition("/")
            if not hmac.compare_digest(head.encode(), self.server.token.encode()):
                self._refuse(403, "this server needs the URL it printed (with its token)")
                return None
            if not sep:  # /<token>: the page's relative URLs need the slash
                self.send_response(301)
                self.send_header("Location", f"/{self.server.token}/")
                self.send_header("Content-Length", "0")
                self.send_header("Referrer-Policy", "no-referrer")
                self.end_headers()
                return None
            return unquote("/" + rest)

        def do_GET(self) -> None:
            path = self._route()
            if path is None:
                return
            self.server.working(self.connection)
            if path in static:
                file, kind = static[path]
                self._send(200, file.read_bytes(), kind)
            elif path == "/api/sources":
                self._json(200, playground.listing())
            elif path == "/api/mesh":  # `serve --mesh`: the page draws it (404: its own scenes)
                if playground.mesh is None:
                    self._refuse(404, "no mesh: serve was started without --mesh")
                    return
                self._send(200, playground.mesh)
            else:
                match = _BUILD_PATH.match(path)
                body = match and playground.file(int(match[1]), match[2], match[3])
                if not body:
                    self._refuse(404, "no such file")
                    return
                kind = "application/json" if match[3].endswith(".json") else "text/plain"
                self._send(200, body, kind)

        do_HEAD = do_GET

        def do_POST(self) -> None:
            action = self._route()
            if action is None:
                return
            if self.headers.get_content_type() != "application/json":
                self._refuse(415, "send application/json")
                return
            if action not in ("/api/build", "/api/save"):
                self._refuse(404, "no such endpoint")
                return
            try:
                length = int(self.headers.get("Content-Length", "0"))
            except ValueError:
                length = -1
            if not 0 < length <= MAX_BODY:
                self._refuse(413 if length > MAX_BODY else 400, f"send 1 to {MAX_BODY} bytes")
                return
            body = self.rfile.read(length)  # the socket's timeout and the server's deadline
            if len(body) < length:
                return  # the client went away, or took too long: no one to answer
            self.server.working(self.connection)
            try:
                request = json.loads(body)
                index, text = request["source"], request["text"]
                if not (isinstance(index, int) and 0 <= index < len(playground.sources)):
                    raise ValueError("no such source")
                if not isinstance(text, str):
                    raise ValueError("text must be a string")
            except RecursionError:
                self._refuse(400, "bad request: JSON nested too deeply")
                return
            except (ValueError, KeyError, TypeError) as exc:
                self._refuse(400, f"bad request: {exc}")
                return
            if len(text.encode("utf-8", "surrogatepass")) > MAX_SOURCE:
                self._refuse(413, f"a source of at most {MAX_SOURCE // 1024} KiB can be built")
                return
            # The answer is made first and sent after: an error in sending it (the page went
            # away: a broken pipe) is the connection's, never this request's outcome. It was
            # once caught below as a failed save, "could not save <file>: [Errno 32] Broken
            # pipe", of a build that saved nothing, and the 500 then sent broke the pipe again.
            try:
                if action == "/api/build":
                    answer = playground.build(index, text).answer()
                else:
                    base = request.get("base")
                    if not isinstance(base, str):
                        self._refuse(400, "bad request: a save names the file's sha256 as `base`")
                        return
                    try:
                        build = playground.save(index, text, base)
                    except OSError as exc:  # writing the source: its folder, the disk
                        self._refuse(500, f"could not save {playground.sources[index]}: {exc}")
                        return
                    saved = build.saved
                    answer = {**build.answer(), "saved": saved is not None, "sha256": saved}
            except SaveRefused as exc:
                self._refuse(409, str(exc))
                return
            except Exception:  # a bug: say so in the page, keep serving, print the trace
                traceback.print_exc()
                self._refuse(500, "internal error (a bug in swaygen): see the server's output")
                return
            self._json(200, answer)

        def log_message(self, format: str, *args: Any) -> None:
            pass

    server = _Server((HOST, port), Handler, token or secrets.token_urlsafe(32))
    return server


class _Server(http.server.ThreadingHTTPServer):
    """Bounded: at most MAX_CONNECTIONS open at once, each given READ_SECONDS to send its
    request. A new connection past the bound drops the one that has waited longest for its
    request (a stalled client), so clients that send theirs are answered whatever number of
    connections others hold open; only when every open one is being answered is it refused."""

    request_queue_size = BACKLOG
    daemon_threads = True

    def __init__(self, address: tuple[str, int], handler: Any, token: str) -> None:
        super().__init__(address, handler)
        self.token = token
        # connection -> when its request must have arrived (None: it did, it is answered)
        self._open: dict[socket.socket, float | None] = {}
        self._open_lock = threading.Lock()

    @property
    def url(self) -> str:
        return f"http://{HOST}:{self.server_address[1]}/{self.token}/"

    def process_request(self, request: Any, client_address: Any) -> None:
        with self._open_lock:
            if len(self._open) >= MAX_CONNECTIONS:
                waiting = [(d, i, c) for i, (c, d) in enumerate(self._open.items()) if d]
                if not waiting:
                    with contextlib.suppress(OSError):
                        request.sendall(
                            b"HTTP/1.0 503 Service Unavailable\r\nContent-Length: 0\r\n\r\n"
                        )
                    self.shutdown_request(request, tracked=False)
                    return
                oldest = min(waiting)[2]
                _drop(oldest)
                del self._open[oldest]
            self._open[request] = time.monotonic() + READ_SECONDS
        super().process_request(request, client_address)

    def working(self, connection: socket.socket) -> None:
        """The connection's request has arrived: no deadline, not to be dropped."""
        with self._open_lock:
            if connection in self._open:
                self._open[connection] = None

    def service_actions(self) -> None:
        """Each turn of serve_forever (every poll interval): drop the connections whose request
        is overdue (a client sending a byte now and then keeps each read within the timeout)."""
        now = time.monotonic()
        with self._open_lock:
            for conn, deadline in list(self._open.items()):
                if deadline is not None and deadline < now:
                    _drop(conn)
                    self._open[conn] = None  # dropped once; its thread closes it

    def shutdown_request(self, request: Any, tracked: bool = True) -> None:
        if tracked:
            with self._open_lock:
                self._open.pop(request, None)
        super().shutdown_request(request)

    def handle_error(self, request: Any, client_address: Any) -> None:
        """A client that closed its connection before the answer was sent (a reload, a closed
        tab, an edit that superseded a build the page no longer waits for), or one dropped for
        stalling, is no error: nothing is printed. Anything else is printed as socketserver
        does (a traceback)."""
        if isinstance(sys.exc_info()[1], (ConnectionError, TimeoutError)):
            return
        super().handle_error(request, client_address)


def _drop(conn: socket.socket) -> None:
    """End a connection another thread reads: its read returns at once, with nothing."""
    with contextlib.suppress(OSError):
        conn.shutdown(socket.SHUT_RDWR)


def _has_desktop() -> bool:
    """Whether a graphical browser can open: without a display on Linux, `webbrowser` would
    start a text browser (lynx, w3m) in this terminal, on top of the server's output."""
    if not sys.platform.startswith("linux"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def _open_page(url: str) -> Path | None:
    """Open the page in a browser through a private file that redirects to `url`: a browser
    started with the URL itself would show the token in its command line, which every local
    user can read (Jupyter does the same). Returns the file (removed when serving ends)."""
    import webbrowser

    fd, name = tempfile.mkstemp(prefix="swaygen-serve-", suffix=".html")  # mode 0600
    with os.fdopen(fd, "w") as f:
        f.write(f'<!doctype html><meta http-equiv="refresh" content="0; url={url}">\n')
    with contextlib.suppress(Exception):  # no browser here: the printed URL is enough
        webbrowser.open(Path(name).as_uri())
    return Path(name)


def serve(
    playground: Playground,
    port: int,
    open_browser: bool,
    started: Any = None,
) -> None:
    """Serve until interrupted; `started(url)` is called once the socket is bound."""
    server = make_server(playground, port)
    if started is not None:
        started(server.url)
    opened = _open_page(server.url) if open_browser and _has_desktop() else None
    try:
        server.serve_forever(poll_interval=0.2)
    finally:
        server.server_close()
        playground.close()
        if opened is not None:
            opened.unlink(missing_ok=True)
