"""`swaygen serve` against hostile clients and other local users (issue 28): the token, single
Host and Origin headers, bounded connections, request times, bodies and JSON nesting, and saves
that keep the file on disk what it is. Real sockets against a real server (a thread, or a
`swaygen serve` process where the fd limit matters); every wait is an event or a generous
timeout, never a sleep that can lose a race."""

from __future__ import annotations

import contextlib
import http.client
import json
import os
import resource
import shutil
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

import swaygen
from swaygen.serve import Playground, SaveRefused, make_server
from swaygen.serve import server as server_module

ROOT = Path(__file__).resolve().parent.parent
EDIT = (ROOT / "tests" / "test_serve.py").read_text().split('EDIT = """')[1].split('"""')[0]
SRC = str(Path(swaygen.__file__).resolve().parents[1])  # the tree under test
SLACK = 60  # seconds: what a loaded 2-core machine may take for what takes milliseconds here


@pytest.fixture()
def source(tmp_path) -> Path:
    path = tmp_path / "edit.sway"
    path.write_text(EDIT)
    return path


@contextlib.contextmanager
def running(playground: Playground):
    srv = make_server(playground, port=0)
    thread = threading.Thread(target=srv.serve_forever, kwargs={"poll_interval": 0.05})
    thread.start()
    try:
        yield srv
    finally:
        srv.shutdown()
        srv.server_close()
        thread.join()


def _raw(port: int, request: bytes, timeout: float = SLACK) -> bytes:
    """Send `request` as it is; the whole answer (the server closes every connection)."""
    with socket.create_connection(("127.0.0.1", port), timeout=timeout) as s:
        s.sendall(request)
        chunks = []
        while chunk := s.recv(65536):
            chunks.append(chunk)
    return b"".join(chunks)


def _status(answer: bytes) -> tuple[int, dict | None]:
    head, _, body = answer.partition(b"\r\n\r\n")
    status = int(head.split(b" ", 2)[1])
    return status, json.loads(body) if body else None


def _get(port: int, path: str, timeout: float = SLACK) -> int:
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=timeout)
    conn.request("GET", path, headers={"Host": f"127.0.0.1:{port}"})
    status = conn.getresponse().status
    conn.close()
    return status


def test_every_url_needs_the_token(source):
    """Another local user (or process) can connect to 127.0.0.1 too: without the token in the
    printed URL it reads no source and saves nothing."""
    with running(Playground([source])) as srv:
        port, token = srv.server_address[1], srv.token
        assert len(token) >= 40 and srv.url == f"http://127.0.0.1:{port}/{token}/"
        for path in ("/", "/api/sources", "/playground.js", f"/{token[:-1]}/", "/x/api/sources"):
            status, body = _status(_raw(port, _get_request(port, path)))
            assert (status, body) == (
                403,
                {"error": "this server needs the URL it printed (with its token)"},
            ), path
        save = json.dumps({"source": 0, "text": EDIT + "// x\n", "base": "0" * 64}).encode()
        status, _ = _status(_raw(port, _post_request(port, "/api/save", save)))
        assert status == 403
        assert _get(port, f"/{token}/") == 200
        assert _get(port, f"/{token}/api/sources") == 200
        status = _status(_raw(port, _get_request(port, f"/{token}")))[0]
        assert status == 301  # to /<token>/, where the page's relative URLs resolve
    assert source.read_text() == EDIT


def _get_request(port: int, path: str, extra: str = "") -> bytes:
    return f"GET {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n{extra}\r\n".encode()


def _post_request(port: int, path: str, body: bytes, extra: str = "") -> bytes:
    return (
        f"POST {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nContent-Type: application/json\r\n"
        f"Content-Length: {len(body)}\r\n{extra}\r\n"
    ).encode() + body


def test_a_second_host_or_origin_header_is_refused(source):
    """Behind a proxy that adds its own, a request with our Host and evil.com's passed the
    check, which read the first; the Origin check the same."""
    with running(Playground([source])) as srv:
        port, token = srv.server_address[1], srv.token
        for extra in ("Host: evil.com\r\n", f"Host: 127.0.0.1:{port}\r\n"):
            answer = _raw(port, _get_request(port, f"/{token}/api/sources", extra))
            assert _status(answer) == (400, {"error": "more than one Host header"}), extra
        body = json.dumps({"source": 0, "text": EDIT}).encode()
        ours = f"Origin: http://127.0.0.1:{port}\r\n"
        answer = _raw(port, _post_request(port, f"/{token}/api/build", body, ours))
        assert _status(answer)[0] == 200
        answer = _raw(
            port,
            _post_request(port, f"/{token}/api/build", body, ours + "Origin: http://evil.com\r\n"),
        )
        assert _status(answer) == (400, {"error": "more than one Origin header"})
        answer = _raw(
            port,
            _post_request(port, f"/{token}/api/build", body, "Content-Length: 2\r\n"),
        )
        assert _status(answer) == (400, {"error": "more than one Content-Length header"})


def test_a_save_through_a_repointed_symlink_writes_nothing(tmp_path):
    """A source linked to a file in the project, repointed (by anyone who can write the link)
    to a file outside it with the same text (so the page's sha256 matches): the save wrote the
    outside file. Now the file the link named when the server started is the only one."""
    project, outside = tmp_path / "project", tmp_path / "outside"
    project.mkdir()
    outside.mkdir()
    (project / "real.sway").write_text(EDIT)
    (outside / "credentials").write_text(EDIT)
    link = project / "edit.sway"
    link.symlink_to("real.sway")
    playground = Playground([link])
    base = playground.listing()[0]["sha256"]
    link.unlink()
    link.symlink_to(outside / "credentials")
    why = f"{link} now links to another file than when serve started: not read or saved"
    with pytest.raises(SaveRefused, match=why):
        playground.save(0, EDIT + "// saved\n", base)
    assert (outside / "credentials").read_text() == EDIT
    assert (project / "real.sway").read_text() == EDIT
    listed = playground.listing()[0]
    assert listed["sha256"] is None and listed["text"].startswith(f"// {why}")


def test_a_save_keeps_hard_links_owner_group_and_mode(tmp_path, monkeypatch):
    """The rename of a save gave the file a new inode: the other name of a hard link kept the
    old text, and a file served as root became root's. Now a hard-linked file is written in
    place and a replacement is given the old file's owner, group and mode first; where it
    cannot be (fchown refused: here a stand-in for another user's file), in place too."""
    linked, other = tmp_path / "edit.sway", tmp_path / "other-name.sway"
    linked.write_text(EDIT)
    os.link(linked, other)
    playground = Playground([linked])
    inode = linked.stat().st_ino
    text = EDIT + "// one\n"
    assert playground.save(0, text, playground.listing()[0]["sha256"]).saved
    assert other.read_text() == text and linked.stat().st_ino == inode
    assert linked.stat().st_nlink == 2

    if os.geteuid() != 0:
        pytest.skip("giving a file another user's owner needs root")
    owned = tmp_path / "owned.sway"
    owned.write_text(EDIT)
    os.chown(owned, 4321, 4322)
    owned.chmod(0o640)
    playground = Playground([owned])
    old = owned.stat()
    text = EDIT + "// two\n"
    assert playground.save(0, text, playground.listing()[0]["sha256"]).saved
    new = owned.stat()
    assert owned.read_text() == text and new.st_ino != old.st_ino  # renamed over
    assert (new.st_uid, new.st_gid, oct(new.st_mode & 0o7777)) == (4321, 4322, "0o640")
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "edit.sway",
        "other-name.sway",
        "owned.sway",
    ]

    def refused(*args):
        raise PermissionError(1, "Operation not permitted")

    monkeypatch.setattr(os, "fchown", refused)
    text = EDIT + "// three\n"
    assert playground.save(0, text, playground.listing()[0]["sha256"]).saved
    kept = owned.stat()
    assert owned.read_text() == text and kept.st_ino == new.st_ino  # in place
    assert (kept.st_uid, kept.st_gid, oct(kept.st_mode & 0o7777)) == (4321, 4322, "0o640")
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "edit.sway",
        "other-name.sway",
        "owned.sway",
    ]


def test_json_nested_100000_deep_is_a_400(source, capfd):
    with running(Playground([source])) as srv:
        port, token = srv.server_address[1], srv.token
        body = b'{"source": 0, "text": ' + b"[" * 100_000 + b"]" * 100_000 + b"}"
        answer = _raw(port, _post_request(port, f"/{token}/api/build", body))
        assert _status(answer) == (400, {"error": "bad request: JSON nested too deeply"})
        assert _get(port, f"/{token}/api/sources") == 200
    assert capfd.readouterr().err == ""


def test_a_huge_source_is_refused_at_once(source):
    """4 MiB of 150,000 `let`s was built (minutes of one CPU) before any answer."""
    lets = "".join(f"  let v{i} = {i}.0;\n" for i in range(150_000))
    text = EDIT.replace("  displace", lets + "  displace")
    body = json.dumps({"source": 0, "text": text}).encode()
    assert 3_500_000 < len(body) <= 4 * 1024 * 1024  # within the bound there was (4 MiB)
    with running(Playground([source])) as srv:
        port, token = srv.server_address[1], srv.token
        answer = _raw(port, _post_request(port, f"/{token}/api/build", body), timeout=SLACK)
        assert _status(answer) == (413, {"error": "send 1 to 1048576 bytes"})
        small = json.dumps({"source": 0, "text": text[: 600 * 1024]}).encode()
        answer = _raw(port, _post_request(port, f"/{token}/api/build", small), timeout=SLACK)
        assert _status(answer) == (413, {"error": "a source of at most 256 KiB can be built"})


def test_a_build_past_its_deadline_is_stopped(source):
    """Within the size bound a build can still take minutes (11,000 `let`s without their `;`,
    230 KB: 198 s measured). It runs in a worker process, ended at the deadline (here 3 s)."""
    lets = "".join(f"  let v{i} = {i}.0\n" for i in range(11_000))
    text = EDIT.replace("  displace", lets + "  displace")
    assert len(text.encode()) < 256 * 1024
    playground = Playground([source])
    with running(playground) as srv:
        port, token = srv.server_address[1], srv.token
        playground.build(0, EDIT)  # the worker started (its start is not the build's time)
        playground.build_seconds = 3.0
        body = json.dumps({"source": 0, "text": text}).encode()
        started = time.monotonic()
        status, answer = _status(_raw(port, _post_request(port, f"/{token}/api/build", body)))
        took = time.monotonic() - started
        assert status == 200 and not answer["ok"] and 3.0 <= took < SLACK, took
        assert [(d["message"], d["hint"]) for d in answer["diagnostics"]] == [
            (
                "the build took longer than 3 s and was stopped",
                "a source this long or this deep is more than the playground builds",
            )
        ]
        playground.build_seconds = SLACK  # the next build, in a new worker, is a build again
        body = json.dumps({"source": 0, "text": EDIT}).encode()
        status, answer = _status(_raw(port, _post_request(port, f"/{token}/api/build", body)))
        assert status == 200 and answer["ok"]


def test_twenty_concurrent_clients_are_all_answered(tmp_path):
    """With the listen backlog of socketserver's default (5), some of 20 clients that connect
    at once, to a server busy building foliage (8 variants), got a reset instead of an answer
    (measured: in about half of such rounds; here 5 rounds)."""
    foliage = tmp_path / "foliage.sway"
    shutil.copy(ROOT / "spec" / "foliage.sway", foliage)
    with running(Playground([foliage])) as srv:
        port, token = srv.server_address[1], srv.token
        body = json.dumps({"source": 0, "text": foliage.read_text()}).encode()
        for _round in range(5):
            ready = threading.Barrier(20)
            results: list[object] = []

            def client(i: int, ready=ready, results=results) -> None:
                ready.wait(SLACK)
                try:  # half of them build (the server is busy), half list the sources
                    if i % 2:
                        conn = http.client.HTTPConnection("127.0.0.1", port, timeout=SLACK * 2)
                        conn.request(
                            "POST",
                            f"/{token}/api/build",
                            body,
                            {"Content-Type": "application/json", "Host": f"127.0.0.1:{port}"},
                        )
                        answer = conn.getresponse()
                        answer.read()
                        results.append(answer.status)
                        conn.close()
                    else:
                        results.append(_get(port, f"/{token}/api/sources"))
                except OSError as exc:
                    results.append(repr(exc))

            threads = [threading.Thread(target=client, args=(i,)) for i in range(20)]
            for t in threads:
                t.start()
            for t in threads:
                t.join(SLACK * 4)
            assert results == [200] * 20


@pytest.fixture()
def serve_process(source):
    """`swaygen serve` as a process whose fd limit is 1024 (the usual soft limit); its URL."""

    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_NOFILE, (1024, 1024))

    env = {**os.environ, "PYTHONPATH": SRC}
    proc = subprocess.Popen(
        [sys.executable, "-u", "-m", "swaygen", "serve", "--no-open", "--port", "0", str(source)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        preexec_fn=limit,
    )
    try:
        line = proc.stdout.readline()  # blocks until it prints (or exits: "")
        assert line.startswith("swaygen playground at http://127.0.0.1:"), line + proc.stderr.read()
        yield line.split()[3]
    finally:
        proc.terminate()
        proc.wait(SLACK)


def test_1026_stalled_connections_leave_a_normal_request_answered(serve_process):
    """Past the fd limit, accept() failed and a normal request hung for ever. Now at most
    MAX_CONNECTIONS are open, a new one dropping the one that has waited longest for its
    request."""
    url = urllib_split(serve_process)
    port, token = url.port, url.path.strip("/")
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    if soft < 2000:  # this process holds the 1,026 client ends
        resource.setrlimit(resource.RLIMIT_NOFILE, (min(hard, 4096), hard))
    stalled = []
    try:
        for _ in range(1026):  # each connected (accepted by the kernel), never a byte sent
            stalled.append(socket.create_connection(("127.0.0.1", port), timeout=SLACK))
        assert _get(port, f"/{token}/api/sources", timeout=SLACK) == 200
    finally:
        for s in stalled:
            s.close()


def urllib_split(url: str):
    from urllib.parse import urlsplit

    return urlsplit(url)


def test_requests_that_never_arrive_are_dropped(source, monkeypatch):
    """200 POSTs whose body never comes, and a client sending its headers a byte at a time
    (each read within the socket's timeout): each held a thread and a connection for ever.
    Now each connection is dropped READ_SECONDS after it opened (here 2 s), and a normal
    request meanwhile is answered."""
    monkeypatch.setattr(server_module, "READ_SECONDS", 2.0)
    with running(Playground([source])) as srv:
        port, token = srv.server_address[1], srv.token
        head = (
            f"POST /{token}/api/build HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n"
            "Content-Type: application/json\r\nContent-Length: 1000\r\n\r\n{"
        ).encode()
        stalled = [socket.create_connection(("127.0.0.1", port), timeout=SLACK) for _ in range(200)]
        try:
            for s in stalled:
                s.sendall(head)
            assert _get(port, f"/{token}/api/sources") == 200
            started = time.monotonic()
            for s in stalled:  # each is closed by the server: EOF (or a reset), no answer
                with contextlib.suppress(ConnectionResetError):
                    assert s.recv(100) == b""
            assert time.monotonic() - started < SLACK
        finally:
            for s in stalled:
                s.close()

        dropped = threading.Event()
        with socket.create_connection(("127.0.0.1", port), timeout=SLACK) as drip:

            def reader() -> None:
                try:
                    if drip.recv(100) == b"":
                        dropped.set()  # closed by the server (a timeout is not)
                except ConnectionResetError:
                    dropped.set()
                except OSError:
                    pass

            threading.Thread(target=reader, daemon=True).start()
            request = _get_request(port, f"/{token}/api/sources")
            for byte in request[:-2]:  # a byte every 0.1 s: never the end of the headers
                if dropped.wait(0.1):
                    break
                with contextlib.suppress(OSError):
                    drip.send(bytes([byte]))
            assert dropped.wait(SLACK)


def test_a_client_that_goes_away_mid_request_is_no_error(source, capfd):
    import struct

    with running(Playground([source])) as srv:
        port, token = srv.server_address[1], srv.token
        for partial in (
            _post_request(port, f"/{token}/api/build", b'{"source": 0, "text": "' + b"x" * 5000)[
                :-100
            ],
            _get_request(port, f"/{token}/api/sources")[:20],
        ):
            s = socket.create_connection(("127.0.0.1", port), timeout=SLACK)
            s.sendall(partial)
            s.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
            s.close()  # a reset
        assert _get(port, f"/{token}/api/sources") == 200
        deadline = time.monotonic() + SLACK
        while time.monotonic() < deadline:
            with srv._open_lock:
                if not srv._open:
                    break
            threading.Event().wait(0.05)
    printed = capfd.readouterr()
    assert printed.err == "" and printed.out == ""
