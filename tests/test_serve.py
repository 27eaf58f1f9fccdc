"""`swaygen serve`: the playground server and its page.

Without a browser: the server binds 127.0.0.1 only, answers only requests addressed to
127.0.0.1/localhost, maps no URL onto the file system, rebuilds in memory without writing, and
saves (atomically, only a source given, only if it compiles). In headless Chromium (ANGLE on
SwiftShader, WebGPU with --enable-unsafe-webgpu): the page builds, draws the grass patch with
tips that move between two frames and roots that stay, takes an edit typed into its editor
(DevTools Input.insertText) to a rebuilt shader that draws differently, and shows a broken
edit's diagnostic at its line. Without Chromium those skip, except under CI, where they fail.
"""

from __future__ import annotations

import hashlib
import http.client
import json
import os
import shutil
import socket
import threading
from pathlib import Path

import pytest
from needs import unavailable

from swaygen.browser import WEBGPU_FLAGS, BrowserUnavailable, HeadlessChromium, find_chromium
from swaygen.serve import Playground, SaveRefused, make_server

ROOT = Path(__file__).resolve().parent.parent

EDIT = """import std

effect edit {
  layout thesis
  param amount: float = 1 in [0, 2]
  input time: float @time
  variants { alpha: discard }
  displace = vec3(0.25 * sin(time * 2), 0, 0) * amount * loose
}
"""


@pytest.fixture()
def sources(tmp_path) -> list[Path]:
    """Copies (the server may be asked to save): the shipped foliage, and a small effect."""
    foliage = tmp_path / "foliage.sway"
    shutil.copy(ROOT / "spec" / "foliage.sway", foliage)
    edit = tmp_path / "edit.sway"
    edit.write_text(EDIT)
    return [foliage, edit]


def _serving(playground: Playground):
    """A server for `playground` on a free port, served from a thread until the test ends."""
    srv = make_server(playground, port=0)
    thread = threading.Thread(target=srv.serve_forever, kwargs={"poll_interval": 0.05})
    thread.start()
    yield srv
    srv.shutdown()
    srv.server_close()
    thread.join()


@pytest.fixture()
def server(sources):
    yield from _serving(Playground(sources))


def _request(server, method: str, path: str, body=None, headers=None, token=True):
    """`path` below the server's token (`token=False`: as it is)."""
    port = server.server_address[1]
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    hdrs = {"Host": f"127.0.0.1:{port}", **(headers or {})}
    data = None
    if body is not None:
        data = json.dumps(body).encode()
        hdrs.setdefault("Content-Type", "application/json")
    conn.request(method, f"/{server.token}{path}" if token else path, body=data, headers=hdrs)
    r = conn.getresponse()
    payload = r.read()
    conn.close()
    return r.status, payload


def _other_addresses() -> set[str]:
    """Addresses of this machine other than 127.0.0.1: 127.0.0.2 (loopback too, so a server
    bound to every address would answer on it) and the address of the outward interface, if
    any (a UDP connect sends nothing)."""
    found = {"127.0.0.2"}
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        try:
            probe.connect(("192.0.2.1", 9))
            found.add(probe.getsockname()[0])
        except OSError:
            pass
    return found - {"127.0.0.1", "0.0.0.0"}


def test_binds_only_the_loopback_address(server):
    host, port = server.server_address
    assert host == "127.0.0.1"
    with socket.create_connection(("127.0.0.1", port), timeout=2):
        pass
    others = _other_addresses()
    assert "127.0.0.2" in others
    for addr in others:
        with pytest.raises(ConnectionRefusedError):
            socket.create_connection((addr, port), timeout=2).close()


def test_refuses_requests_not_addressed_to_localhost(server):
    port = server.server_address[1]
    for host in ("evil.example", f"evil.example:{port}", "127.0.0.1:1", f"192.168.0.1:{port}"):
        status, body = _request(server, "GET", "/", headers={"Host": host})
        assert (status, json.loads(body)) == (
            403,
            {"error": "this server answers only to 127.0.0.1 and localhost"},
        ), host
    assert _request(server, "GET", "/", headers={"Host": f"localhost:{port}"})[0] == 200
    assert _request(server, "GET", "/")[0] == 200
    # a cross-site POST, and a form-encoded one, are refused before anything is compiled
    status, _ = _request(
        server, "POST", "/api/build", {"source": 0, "text": EDIT}, {"Origin": "http://evil.example"}
    )
    assert status == 403
    status, _ = _request(
        server, "POST", "/api/build", {"source": 0, "text": EDIT}, {"Content-Type": "text/plain"}
    )
    assert status == 415


def test_no_url_reaches_the_file_system(server, sources):
    _request(server, "POST", "/api/build", {"source": 1, "text": EDIT})
    assert _request(server, "GET", "/build/1/edit/manifest.json")[0] == 200
    for path in (
        "/../../../etc/passwd",
        "/%2e%2e/%2e%2e/etc/passwd",
        "/build/1/edit/../../../etc/passwd",
        "/build/1/edit/..%2f..%2f..%2fetc%2fpasswd",
        "/build/1/edit/%2e%2e",
        f"/{sources[0]}",
        "/foliage.sway",
        "/serve.py",
        "/web/playground.js",
    ):
        status, body = _request(server, "GET", path)
        assert (status, json.loads(body)) == (404, {"error": "no such file"}), path


def test_build_is_in_memory_and_save_is_explicit(server, sources, tmp_path):
    before = sorted(p.name for p in tmp_path.iterdir())
    changed = EDIT.replace("0.25", "0.5")
    status, body = _request(server, "POST", "/api/build", {"source": 1, "text": changed})
    answer = json.loads(body)
    assert status == 200 and answer["ok"] and answer["diagnostics"] == []
    assert answer["effects"] == [{"name": "edit", "manifest": "build/1/edit/manifest.json"}]
    status, vert = _request(server, "GET", "/build/1/edit/edit_discard.gles300.vert")
    assert status == 200 and b"0.5" in vert
    # nothing written: the source is as it was and no out/ or temp file appeared
    assert sources[1].read_text() == EDIT
    assert sorted(p.name for p in tmp_path.iterdir()) == before

    base = hashlib.sha256(EDIT.encode()).hexdigest()
    assert [s["sha256"] for s in json.loads(_request(server, "GET", "/api/sources")[1])][1] == base
    broken = EDIT.replace("* amount", "* amont")
    status, body = _request(
        server, "POST", "/api/save", {"source": 1, "text": broken, "base": base}
    )
    answer = json.loads(body)
    assert status == 200 and answer["saved"] is False and not answer["ok"]
    assert [(d["line"], d["column"], d["message"]) for d in answer["diagnostics"]] == [
        (8, 49, "unknown name `amont`")
    ]
    assert sources[1].read_text() == EDIT  # a broken edit never replaces the file

    status, body = _request(
        server, "POST", "/api/save", {"source": 1, "text": changed, "base": base}
    )
    answer = json.loads(body)
    assert status == 200 and answer["saved"] is True
    assert answer["sha256"] == hashlib.sha256(changed.encode()).hexdigest()
    assert sources[1].read_text() == changed
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # renamed over, no temp left
    # only the sources given can be saved to
    for bad in (
        {"source": 2, "text": EDIT, "base": base},
        {"source": "../x", "text": EDIT, "base": base},
        {"source": 0},
        {"source": 1, "text": EDIT},  # no base: a save must say which file it replaces
    ):
        assert _request(server, "POST", "/api/save", bad)[0] == 400


def test_save_never_loses_the_file_on_disk(sources, tmp_path):
    """A save refuses a file changed on disk since the page loaded it (409), writes a symlink's
    target (the link stays a link) with the target's own mode, and refuses a read-only file."""
    target = tmp_path / "real" / "edit.sway"
    target.parent.mkdir()
    target.write_text(EDIT)
    target.chmod(0o600)
    link = tmp_path / "link.sway"
    link.symlink_to(target)
    playground = Playground([link])
    base = playground.listing()[0]["sha256"]
    changed = EDIT.replace("0.25", "0.5")
    build = playground.save(0, changed, base)
    assert build.saved == hashlib.sha256(changed.encode()).hexdigest()
    assert link.is_symlink() and target.read_text() == changed
    assert oct(target.stat().st_mode & 0o777) == "0o600"
    # an edit on disk meanwhile: the page's old base no longer matches, nothing is written
    target.write_text(EDIT + "// edited elsewhere\n")
    with pytest.raises(SaveRefused, match="changed on disk"):
        playground.save(0, changed, base)
    assert target.read_text() == EDIT + "// edited elsewhere\n"
    srv = make_server(playground, port=0)
    threading.Thread(target=srv.serve_forever, daemon=True).start()
    try:
        status, body = _request(
            srv, "POST", "/api/save", {"source": 0, "text": changed, "base": base}
        )
        assert status == 409 and "changed on disk" in json.loads(body)["error"]
    finally:
        srv.shutdown()
        srv.server_close()
    target.chmod(0o400)
    fresh = playground.listing()[0]["sha256"]
    with pytest.raises(SaveRefused, match="read-only"):
        playground.save(0, changed, fresh)
    assert target.read_text() == EDIT + "// edited elsewhere\n"


def test_save_keeps_the_files_hard_links_owner_and_group(tmp_path):
    """A source with a second name (a hard link) is saved in place, so both names have the new
    text (before: the rename cut it off, and the other name kept the old text); a source
    served as root keeps its owner and group (before: it became root's). The owner part needs
    root (only root can give a file another owner): as another user only the link is checked."""
    source = tmp_path / "edit.sway"
    source.write_text(EDIT)
    other = tmp_path / "other-name.sway"
    os.link(source, other)
    playground = Playground([source])
    changed = EDIT.replace("0.25", "0.5")
    build = playground.save(0, changed, playground.listing()[0]["sha256"])
    assert build.saved == hashlib.sha256(changed.encode()).hexdigest()
    assert other.read_text() == changed and source.stat().st_nlink == 2
    if os.geteuid() != 0:
        return
    other.unlink()  # one name: the save goes through a temp file and a rename
    os.chown(source, 1234, 4321)
    source.chmod(0o640)
    inode = source.stat().st_ino
    again = EDIT.replace("0.25", "0.75")
    playground.save(0, again, playground.listing()[0]["sha256"])
    st = source.stat()
    assert source.read_text() == again and st.st_ino != inode  # replaced, atomically
    assert (st.st_uid, st.st_gid, oct(st.st_mode & 0o777)) == (1234, 4321, "0o640")


# ---- in headless Chromium --------------------------------------------------------------------


def _browsing(url: str):
    """Headless Chromium on the page at `url`, once it is ready, until the test ends."""
    try:
        chromium = find_chromium()
    except BrowserUnavailable as exc:
        unavailable("headless Chromium with WebGL2", str(exc))
    browser = HeadlessChromium(
        chromium, Path("."), {}, flags=WEBGPU_FLAGS, prefix="swaygen-serve-", page_url=url
    )
    try:
        browser.start()
        browser.wait_for("window.playground && playground.ready.then(() => true)", 120)
    except BrowserUnavailable as exc:
        browser.close()
        unavailable("headless Chromium with WebGL2", str(exc))
    yield browser
    browser.close()


@pytest.fixture()
def page(server):
    yield from _browsing(server.url)


def _settled(page) -> dict:
    return page.evaluate("playground.pause(), playground.settled()", 120)


def _type_over(page, old: str, new: str) -> None:
    """Select `old` in the editor and type `new` over it, as a user would."""
    page.evaluate(
        f"""(() => {{
            const area = document.getElementById("source");
            const at = area.value.indexOf({json.dumps(old)});
            if (at < 0) throw new Error("not in the editor: " + {json.dumps(old)});
            area.focus();
            area.setSelectionRange(at, at + {len(old)});
        }})()"""
    )
    page.call("Input.insertText", {"text": new})


def _status(page) -> list[str]:
    return page.evaluate(
        "[...document.querySelectorAll('#status div')].map(d => d.className + ': ' + d.textContent)"
    )


def test_grass_tips_move_and_roots_stay(page):
    build = _settled(page)
    assert build["ok"] and [e["name"] for e in build["effects"]] == ["foliage"]
    status = _status(page)
    assert status[0] == "ok: WebGL2 (GLSL ES 3.00): ok"
    assert status[1] == "ok: WebGPU (WGSL): ok", status
    sliders = page.evaluate(
        "[...document.querySelectorAll('#params input')].map(i => "
        "[i.dataset.uniform + '.' + i.dataset.component, +i.min, +i.max, +i.value])"
    )
    # every param of the manifest, with its range and default (tint: 4 components in [0, 1])
    names = [s[0] for s in sliders]
    assert names == [
        "stiffness.0",
        "touch_radius.0",
        "gust_spread.0",
        "gust_speed.0",
        "blade_length.0",
        "tint.0",
        "tint.1",
        "tint.2",
        "tint.3",
        "alpha_cutoff.0",
    ]
    assert sliders[0][1:] == [0.1, 20, 1.5]
    assert sliders[3][1:] == [0.5, 50, 5]  # gust_speed, m/s
    assert sliders[4][1:] == [0.05, 10, 0.5]
    assert sliders[9][1:] == [0, 1, 0.5]
    for api in ("webgl2", "webgpu"):
        m = page.evaluate(f"playground.motion(2.0, 2.4, '{api}')")
        assert m["pixels"] == 480 * 360
        # Motion where the blades are (measured: ~21000 pixels of 172800 in 0.4 s), none in
        # the sky above them or on the ground in front
        top, *_, bottom = m["perBand"]
        assert m["changed"] > 10000, (api, m)
        assert top == 0 and bottom == 0, (api, m)
        # The same time twice is the same picture (the difference above is motion, not noise)
        assert page.evaluate(f"playground.motion(2.0, 2.0, '{api}').then(m => m.changed)") == 0
    # Without normals both APIs shade with the albedo alone: the emitted GLSL ES and WGSL draw
    # the same picture (measured: identical here; allowed: 0.1 % of the pixels)
    assert page.evaluate("playground.apis(2.0).then(m => m.changed)") <= 172


def test_an_edit_in_the_editor_rebuilds_and_a_broken_one_shows_its_line(page):
    page.evaluate(
        "(() => { const f = document.getElementById('file'); f.value = '1';"
        " f.dispatchEvent(new Event('change')); })()"
    )
    build = _settled(page)
    assert build["ok"] and build["effects"][0]["name"] == "edit"
    for api in ("webgl2", "webgpu"):
        moving = page.evaluate(f"playground.motion(0.5, 1.0, '{api}').then(m => m.changed)")
        assert moving > 500, api

    _type_over(page, "0.25 * sin", "0 * sin")  # the constant: no more motion
    build = _settled(page)
    assert build["ok"], build
    assert page.evaluate("playground.state.generation") == build["generation"]
    for api in ("webgl2", "webgpu"):
        assert page.evaluate(f"playground.motion(0.5, 1.0, '{api}').then(m => m.changed)") == 0

    _type_over(page, "* amount *", "* amont *")
    build = _settled(page)
    assert not build["ok"]
    marked = page.evaluate(
        "[...document.querySelectorAll('#gutter span.error')].map(s => [s.dataset.line, s.title])"
    )
    assert marked == [["8", "unknown name `amont`"]]
    shown = page.evaluate(
        "[...document.querySelectorAll('#diagnostics .diagnostic')].map(d => d.textContent)"
    )
    path = page.evaluate("playground.state.sources[1].path")
    # column 46: `amont` began at 49 before "0.25" became "0"
    assert shown == [f"{path}:8:46: error: unknown name `amont`\n  hint: did you mean `amount`?"]
    # the last good build keeps drawing
    assert page.evaluate("playground.state.generation") == build["generation"] - 1
    assert page.evaluate("playground.motion(0.5, 1.0).then(m => m.changed)") == 0


def test_a_port_in_use_is_bad_input_with_a_hint(sources):
    import subprocess
    import sys

    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        proc = subprocess.run(
            [sys.executable, "-m", "swaygen", "serve", "--no-open", "--port", str(port)]
            + [str(s) for s in sources],
            capture_output=True,
            text=True,
            timeout=60,
        )
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert proc.stderr.splitlines() == [
        f"error: cannot listen on 127.0.0.1:{port}: Address already in use",
        "hint: pick another port with --port N (0: any free port)",
    ]


def test_a_bug_in_a_build_is_a_500_and_the_server_keeps_serving(server, monkeypatch, capsys):
    def broken(self, index, text):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(Playground, "build", broken)
    status, body = _request(server, "POST", "/api/build", {"source": 1, "text": EDIT})
    assert (status, json.loads(body)) == (
        500,
        {"error": "internal error (a bug in swaygen): see the server's output"},
    )
    assert "ZeroDivisionError: a bug" in capsys.readouterr().err
    monkeypatch.undo()
    status, body = _request(server, "POST", "/api/build", {"source": 1, "text": EDIT})
    assert status == 200 and json.loads(body)["ok"]


def test_a_page_that_goes_away_mid_build_is_no_error_and_no_failed_save(server, monkeypatch, capfd):
    """The page closed its connection while its build ran (a reload, an edit superseding it):
    sending the answer breaks the pipe. That printed a BrokenPipeError traceback, after the
    error had been taken for a failed save ("could not save foliage.sway: [Errno 32] Broken
    pipe", for a build that saved nothing) and a 500 sent down the same broken pipe."""
    import struct
    import sys

    started, go = threading.Event(), threading.Event()
    real_build = Playground.build

    def held(self, index, text):
        started.set()
        assert go.wait(30)
        return real_build(self, index, text)

    monkeypatch.setattr(Playground, "build", held)
    errors: list[BaseException | None] = []
    real_error = server.handle_error

    def handle_error(request, address):
        errors.append(sys.exc_info()[1])
        real_error(request, address)

    monkeypatch.setattr(server, "handle_error", handle_error)
    port = server.server_address[1]
    body = json.dumps({"source": 1, "text": EDIT}).encode()
    client = socket.create_connection(("127.0.0.1", port), timeout=30)
    client.sendall(
        f"POST /{server.token}/api/build HTTP/1.1\r\n".encode()
        + f"Host: 127.0.0.1:{port}\r\nContent-Type: application/json\r\n".encode()
        + f"Content-Length: {len(body)}\r\n\r\n".encode()
        + body
    )
    assert started.wait(30)  # the server read the request and is building
    client.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
    client.close()  # a reset: the answer's first write fails
    go.set()
    for _ in range(600):
        if errors:
            break
        threading.Event().wait(0.05)
    assert len(errors) == 1 and isinstance(errors[0], ConnectionError), errors
    printed = capfd.readouterr()
    assert printed.err == "" and printed.out == ""
    monkeypatch.undo()
    status, answer = _request(server, "POST", "/api/build", {"source": 1, "text": EDIT})
    assert status == 200 and json.loads(answer)["ok"]


# ---- `serve --mesh`: the page draws the user's painted mesh ----


@pytest.fixture()
def painted(tmp_path) -> Path:
    """Kenney's grass tuft (tests/meshes/README.md), painted for spec/foliage.sway."""
    import subprocess
    import sys

    out = tmp_path / "grass-painted.glb"
    subprocess.run(
        [sys.executable, "-m", "swaygen", "paint", str(ROOT / "tests/meshes/grass.glb"),
         "--effect", str(ROOT / "spec/foliage.sway"), "-o", str(out)],
        check=True, capture_output=True, timeout=300,
    )  # fmt: skip
    return out


@pytest.fixture()
def mesh_server(sources, painted):
    yield from _serving(Playground(sources[:1], mesh=painted))


def test_api_mesh_is_the_meshs_triangles_as_verify_reads_them(mesh_server, server, painted):
    import base64

    import numpy as np

    from swaygen.paint.vertices import read_mesh

    status, body = _request(mesh_server, "GET", "/api/mesh")
    assert status == 200
    got = json.loads(body)
    m = read_mesh(painted)
    corners = m.triangles.reshape(-1)
    assert (got["name"], got["vertices"], got["painted"]) == (
        "grass-painted.glb",
        len(corners),
        True,
    )
    for name, width in (("position", 3), ("normal", 3), ("color", 4), ("uv0", 2), ("uv1", 2)):
        values = np.frombuffer(base64.b64decode(got[name]), "<f4").reshape(-1, width)
        assert np.array_equal(values, getattr(m, name)[corners].astype(np.float32)), name
    # the painted channels reach the page: the tips' looseness is not the roots'
    assert len(np.unique(np.frombuffer(base64.b64decode(got["color"]), "<f4"))) > 4
    status, body = _request(server, "GET", "/api/mesh")  # no --mesh: the page's own scenes
    assert status == 404 and b"without --mesh" in body


def test_a_mesh_it_cannot_read_is_bad_input(tmp_path):
    from click.testing import CliRunner

    from swaygen.cli import main

    bad = tmp_path / "broken.glb"
    bad.write_bytes(b"glTF\x02\x00\x00\x00garbage")
    result = CliRunner().invoke(
        main,
        ["serve", str(ROOT / "spec/foliage.sway"), "--mesh", str(bad), "--no-open", "--port", "0"],
    )
    assert result.exit_code == 2, result.output
    (line,) = result.output.splitlines()
    assert line.startswith(f"error: {bad}") or line.startswith("error: "), line
    assert "Traceback" not in result.output


@pytest.fixture()
def mesh_page(mesh_server):
    yield from _browsing(mesh_server.url)


def test_the_page_draws_the_mesh_and_its_tips_move(mesh_page):
    build = _settled(mesh_page)
    assert build["ok"]
    assert _status(mesh_page)[:2] == ["ok: WebGL2 (GLSL ES 3.00): ok", "ok: WebGPU (WGSL): ok"]
    scene = mesh_page.evaluate(
        "[playground.state.scene.kind, playground.state.scene.m.count, "
        "[...document.getElementById('scene').options].map(o => o.text)]"
    )
    # the tuft's 144 vertices as 3 per triangle, on a 6-vertex ground
    assert scene == ["mesh", 6 + mesh_page.evaluate("playground.state.mesh.count"), [
        "scene: auto", "grass patch", "hanging cloth", "mesh: grass-painted.glb"]]  # fmt: skip
    for api in ("webgl2", "webgpu"):
        m = mesh_page.evaluate(f"playground.motion(2.0, 2.4, '{api}')")
        # measured: 3741 of 172800 pixels in 0.4 s (WebGL2), all in the rows the tuft covers
        assert m["changed"] > 1000, (api, m)
        assert m["perBand"][-1] == 0, (api, m)  # the ground in front: still
        assert mesh_page.evaluate(f"playground.motion(2.0, 2.0, '{api}').then(m => m.changed)") == 0
