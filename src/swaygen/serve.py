"""`swaygen serve`: a playground page on 127.0.0.1 that rebuilds an effect on every edit.

The page (web/playground.html + playground.js) shows a source in an editor, draws the chosen
variant on a procedural grass patch or cloth through the manifest driver (web/manifest_driver.js,
the same driver the manifest test runs): its emitted GLSL ES 3.00 in WebGL2 and, where the
browser has WebGPU, its emitted WGSL beside it; and makes a slider of every parameter the
manifest declares. On each edit (debounced in the page) it POSTs the text to /api/build; the server
compiles it in memory with the compiler API (glsl300es and wgsl only: what the page draws),
keeps the files of the last few builds in memory under /build/<generation>/<effect>/<file>, and
answers with the diagnostics as `--format json` writes them. Nothing is written into out/.

Edits stay in the page until the Save button: /api/save writes the text to the source file it
came from (only a source given on the command line, by its index), atomically (temp file +
rename), and only if it compiles, so a broken edit never replaces a working file, and only if
the file on disk is still the one the page loaded (the page sends back its sha256: an edit made
in another editor meanwhile gets 409, not overwritten). A symlinked source's target is written,
with its own owner, group and mode (a file with other hard links in place, so they see the new
text); a read-only one is refused.

Safety: the socket is bound to 127.0.0.1 only; a request whose Host header is not
127.0.0.1/localhost at this port is refused (403: a DNS-rebinding page cannot reach it); a POST
must be application/json with no foreign Origin (a cross-site form cannot send it); URLs name
fixed routes or in-memory build files, never paths on disk, so no path reaches the file system.
"""

from __future__ import annotations

import contextlib
import hashlib
import http.server
import json
import os
import re
import stat
import sys
import threading
import traceback
from collections import OrderedDict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from urllib.parse import unquote, urlsplit

from swaygen.diagnostics import Diagnostic, SwayError
from swaygen.project.side_files import save_user_file
from swaygen.report import Report
from swaygen.web import DRIVER_JS, HERE

HOST = "127.0.0.1"
DEFAULT_PORT = 8470
TARGETS = ["glsl300es", "wgsl"]  # what the page draws (WebGL2) and checks (WebGPU)
KEEP_BUILDS = 8  # generations kept in memory: a page may still fetch the one before last
MAX_BODY = 4 * 1024 * 1024  # bytes of one POST (a source): anything larger is refused

PAGE = HERE / "playground.html"
SCRIPT = HERE / "playground.js"
_BUILD_PATH = re.compile(r"^/build/(\d+)/([A-Za-z_][A-Za-z0-9_]*)/([A-Za-z0-9_.-]+)$")


@dataclass
class Build:
    """The outcome of compiling one text: diagnostics (JSON objects) and, when it compiled,
    each effect's files (name -> bytes, manifest.json among them)."""

    generation: int
    ok: bool
    diagnostics: list[dict]
    effects: dict[str, dict[str, bytes]] = field(default_factory=dict)
    saved: str | None = None  # a save's new sha256 of the file

    def answer(self) -> dict:
        return {
            "generation": self.generation,
            "ok": self.ok,
            "diagnostics": self.diagnostics,
            "effects": [
                {"name": name, "manifest": f"/build/{self.generation}/{name}/manifest.json"}
                for name in self.effects
            ],
        }


class Playground:
    """The sources being edited and the builds made from them (thread-safe)."""

    def __init__(self, sources: list[Path], include: list[Path] | None = None) -> None:
        from swaygen.front.roots import project_roots

        self.sources = [Path(s) for s in sources]
        # Imports may read what `swaygen build` of these sources may read: nothing else.
        self.roots = project_roots(self.sources, include or [])
        self._lock = threading.Lock()
        self._save_lock = threading.Lock()  # one save at a time: check and write together
        self._generation = 0
        self._builds: OrderedDict[int, Build] = OrderedDict()

    def listing(self) -> list[dict]:
        """Each source's index, path, current text on disk and its hash (`sha256`: a save
        names it, so that an edit made on disk since the page loaded is never overwritten)."""
        out = []
        for i, path in enumerate(self.sources):
            digest = _disk_hash(path)
            try:
                text = path.read_text("utf-8")
            except (OSError, UnicodeDecodeError) as exc:
                text, digest = f"// cannot read {path}: {exc}\n", None
            out.append({"index": i, "path": path.as_posix(), "text": text, "sha256": digest})
        return out

    def build(self, index: int, text: str) -> Build:
        """Compile `text` as source `index` (imports resolve from that file's folder)."""
        from swaygen.compiler import compile_program
        from swaygen.front.loader import load_program

        path = self.sources[index]
        effects: dict[str, dict[str, bytes]] = {}
        try:
            program = load_program(path, text, self.roots)
            compiled = compile_program(program, TARGETS)
            if not compiled:
                raise SwayError([Diagnostic("this file defines no effect")], program.sources)
            warnings = [w for ce in compiled for w in ce.warnings]
            for ce in compiled:
                effects[ce.name] = _effect_files(ce)
            ok = True
        except SwayError as exc:
            warnings, ok = exc.diagnostics, False
        except RecursionError:
            warnings, ok = [Diagnostic("effect too deeply nested to compile")], False
        with self._lock:
            self._generation += 1
            build = Build(self._generation, ok, Report(list(warnings)).json(), effects)
            self._builds[build.generation] = build
            while len(self._builds) > KEEP_BUILDS:
                self._builds.popitem(last=False)
        return build

    def file(self, generation: int, effect: str, name: str) -> bytes | None:
        with self._lock:
            build = self._builds.get(generation)
        if build is None:
            return None
        return build.effects.get(effect, {}).get(name)

    def save(self, index: int, text: str, base: str) -> Build:
        """Write `text` to source `index`, atomically, if it compiles and the file on disk is
        still the one the page loaded (its sha256 is `base`); the build either way. The file
        a symlink names is written (the link stays a link), with the file's own owner, group
        and mode, and its other hard links (`side_files.save_user_file`).
        Raises SaveRefused when the file changed on disk or cannot be written."""
        build = self.build(index, text)
        if not build.ok:
            return build
        path = Path(os.path.realpath(self.sources[index]))
        with self._save_lock:
            if _disk_hash(path) != base:
                raise SaveRefused(
                    f"{self.sources[index]} changed on disk since the page loaded it: "
                    "reload the page (your edit is still in the editor: copy it first)"
                )
            mode = stat.S_IMODE(path.stat().st_mode)
            # no write bit (as root too, whom os.access lets write anything): kept as it is
            if not mode & 0o222 or not os.access(path, os.W_OK):
                raise SaveRefused(f"{self.sources[index]} is read-only: not saved")
            data = text.encode("utf-8")
            save_user_file(path, data)  # its owner, group, mode and hard links kept
            build.saved = hashlib.sha256(data).hexdigest()
        return build


class SaveRefused(Exception):
    """A save that would lose or cannot keep the file on disk (its message says why)."""


def _disk_hash(path: Path) -> str | None:
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError:
        return None


def _effect_files(ce: Any) -> dict[str, bytes]:
    from swaygen.project.manifests import effect_files as files_of

    # The same files `swaygen build` writes for these targets (owner and merge aside).
    return files_of(ce, ce.manifest())


def _allowed_hosts(port: int) -> set[str]:
    return {f"{HOST}:{port}", f"localhost:{port}"}


def make_server(
    playground: Playground, port: int = DEFAULT_PORT
) -> http.server.ThreadingHTTPServer:
    """The playground's http server on 127.0.0.1:`port` (0: any free port); not started.
    Raises OSError when the port cannot be bound."""
    static = {
        "/": (PAGE, "text/html"),
        "/playground.js": (SCRIPT, "text/javascript"),
        "/manifest_driver.js": (DRIVER_JS, "text/javascript"),
    }

    class Handler(http.server.BaseHTTPRequestHandler):
        server_version = "swaygen-serve"

        def _send(self, status: int, body: bytes, kind: str = "application/json") -> None:
            self.send_response(status)
            self.send_header("Content-Type", f"{kind}; charset=utf-8")
            self.send_header("Content-Length", str(len(body)))
            self.send_header("Cache-Control", "no-store")
            self.send_header("X-Content-Type-Options", "nosniff")
            self.end_headers()
            if self.command != "HEAD":
                self.wfile.write(body)

        def _json(self, status: int, value: Any) -> None:
            self._send(status, json.dumps(value).encode("utf-8"))

        def _refuse(self, status: int, why: str) -> None:
            self._json(status, {"error": why})

        def _local(self) -> bool:
            port = self.server.server_address[1]
            if self.headers.get("Host", "") not in _allowed_hosts(port):
                self._refuse(403, "this server answers only to 127.0.0.1 and localhost")
                return False
            return True

        def do_GET(self) -> None:
            if not self._local():
                return
            path = unquote(urlsplit(self.path).path)
            if path in static:
                file, kind = static[path]
                self._send(200, file.read_bytes(), kind)
            elif path == "/api/sources":
                self._json(200, playground.listing())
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
            if not self._local():
                return
            origin = self.headers.get("Origin")
            if origin is not None and urlsplit(origin).netloc not in _allowed_hosts(
                self.server.server_address[1]
            ):
                self._refuse(403, "cross-origin request refused")
                return
            if self.headers.get_content_type() != "application/json":
                self._refuse(415, "send application/json")
                return
            action = urlsplit(self.path).path
            if action not in ("/api/build", "/api/save"):
                self._refuse(404, "no such endpoint")
                return
            try:
                length = int(self.headers.get("Content-Length", "0"))
                if not 0 < length <= MAX_BODY:
                    raise ValueError(f"a body of 1 to {MAX_BODY} bytes is needed")
                request = json.loads(self.rfile.read(length))
                index, text = request["source"], request["text"]
                if not (isinstance(index, int) and 0 <= index < len(playground.sources)):
                    raise ValueError("no such source")
                if not isinstance(text, str):
                    raise ValueError("text must be a string")
            except (ValueError, KeyError, TypeError) as exc:
                self._refuse(400, f"bad request: {exc}")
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

    server = _Server((HOST, port), Handler)
    server.daemon_threads = True
    return server


class _Server(http.server.ThreadingHTTPServer):
    def handle_error(self, request: Any, client_address: Any) -> None:
        """A client that closed its connection before the answer was sent (a reload, a closed
        tab, an edit that superseded a build the page no longer waits for) is no error: nothing
        is printed. Anything else is printed as socketserver does (a traceback)."""
        if isinstance(sys.exc_info()[1], ConnectionError):  # BrokenPipe, ConnectionReset, ...
            return
        super().handle_error(request, client_address)


def _has_desktop() -> bool:
    """Whether a graphical browser can open: without a display on Linux, `webbrowser` would
    start a text browser (lynx, w3m) in this terminal, on top of the server's output."""
    if not sys.platform.startswith("linux"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def serve(
    playground: Playground,
    port: int,
    open_browser: bool,
    started: Any = None,
) -> None:
    """Serve until interrupted; `started(url)` is called once the socket is bound."""
    server = make_server(playground, port)
    url = f"http://{HOST}:{server.server_address[1]}/"
    if started is not None:
        started(url)
    if open_browser and _has_desktop():
        import webbrowser

        with contextlib.suppress(Exception):  # no browser here: the printed URL is enough
            webbrowser.open(url)
    try:
        server.serve_forever(poll_interval=0.2)
    finally:
        server.server_close()
