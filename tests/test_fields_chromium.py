"""Fields in headless Chromium (issue 23, items 4 and 5): the three.js module's driver and the
web manifest driver (WebGL 2 and WebGPU) run tests/fields/trample.sway's update pass for 300
frames (tests/test_fields.py's walk: the window scrolls, the player stops and turns) and
spec/meadow.sway's (256 x 256) with no console error. Every frame's state is read back and
checked against one NumPy step of the IR from the GPU's own previous state, within the float32
bound swaygen.verify.field derives (as tests/test_fields.py checks Mesa's and wgpu's runs).

Without Chromium (or WebGPU in it) or three.js the tests skip, except under CI (CI set): fail.
"""

from __future__ import annotations

import base64
import json
from pathlib import Path

import numpy as np
import pytest
from needs import build_into, unavailable
from test_fields import DT, TRAMPLE, _frames

from swaygen.browser import WEBGPU_FLAGS, BrowserUnavailable, HeadlessChromium, find_chromium
from swaygen.compiler import check_file, compile_file
from swaygen.ir.field import pass_node
from swaygen.ir.nodes import walk
from swaygen.ir.specialize import specialize
from swaygen.targets.three import fetch as three_fetch
from swaygen.validate.model import ValidatorUnavailable
from swaygen.verify.field import agreement
from swaygen.web import DRIVER_JS, DRIVER_PAGE, FIELDS_JS

ROOT = Path(__file__).resolve().parent.parent
PAGE = Path(__file__).resolve().parent / "three"
PLAYERS = 4
CHUNK = 30  # frames per call into the page (each frame's 64 x 64 state is 64 KiB)
# collects console errors and warnings, uncaught errors and rejections, from the page's start
COLLECT = """(() => {
  if (window.swayLog) return true;
  window.swayLog = { errors: [], warnings: [] };
  const keep = (list, f) => (...a) => { list.push(a.map(String).join(" ")); f.apply(console, a); };
  console.error = keep(swayLog.errors, console.error);
  console.warn = keep(swayLog.warnings, console.warn);
  addEventListener("error", (e) => swayLog.errors.push("uncaught: " + e.message));
  addEventListener("unhandledrejection", (e) => swayLog.errors.push("unhandled: " + e.reason));
  window.swayB64 = (f) => {
    const b = new Uint8Array(f.buffer, f.byteOffset, f.byteLength);
    let s = "";
    for (let i = 0; i < b.length; i += 0x8000) s += String.fromCharCode.apply(null, b.subarray(i, i + 0x8000));
    return btoa(s);
  };
  return true;
})()"""


@pytest.fixture(scope="module")
def out(tmp_path_factory) -> Path:
    spec = str(TRAMPLE.relative_to(ROOT))
    return build_into(tmp_path_factory.mktemp("fields") / "out", spec, "spec/meadow.sway")


def _states(encoded: list[str], size: int) -> np.ndarray:
    raw = [np.frombuffer(base64.b64decode(s), np.float32).reshape(size * size, 4) for s in encoded]
    return np.stack(raw)


def _js_frames(frames: list[dict]) -> list[dict]:
    """The page's frames: time, dt and the players as the drivers take them."""
    return [
        {
            "t": k * DT, "dt": DT,
            "players": [{"position": p.tolist(), "movement": m.tolist()}
                        for p, m in zip(f["player_position"], f["player_movement"], strict=True)],
        }
        for k, f in enumerate(frames)
    ]  # fmt: skip


def _check(gpu: np.ndarray, origins: list, frames: list[dict], players: int):
    """The window origins the driver computed, and every frame within the bound."""
    (eff,) = check_file(TRAMPLE)
    (f,) = eff.fields
    v = next(v for v in eff.variants() if v.size("players") == players)
    assert origins == [fr["sway_origin"].tolist() for fr in frames]
    a = agreement(f, specialize(eff, v, pass_node(eff.graph, f)), gpu, frames)
    print(f"players {players}: {a}")
    assert a.frames == 300 and a.state_max > 1.0  # the body pushed blades
    assert 0 < a.step_max and a.step_ratio <= 1.0
    return a


def _trample_frames(players: int) -> list[dict]:
    (eff,) = check_file(TRAMPLE)
    return _frames(eff, eff.fields[0], players)


# ---- three.js --------------------------------------------------------------------------


@pytest.fixture(scope="module")
def three_page(out):
    try:
        chromium = find_chromium()
        three = three_fetch.locate()
    except (BrowserUnavailable, ValidatorUnavailable) as exc:
        unavailable(f"headless Chromium and three@{three_fetch.VERSION}", str(exc))
    routes = {
        "/": (PAGE / "field_page.html").read_bytes(),
        "/field_page.js": (PAGE / "field_page.js").read_bytes(),
        **{f"/three/{name}": (three / name).read_bytes() for name in three_fetch.FILES},
    }
    browser = HeadlessChromium(chromium, out, routes, prefix="swaygen-three-field-")
    try:
        browser.start()
        ready = browser.wait_for("window.swayReady && swayReady")
    except BrowserUnavailable as exc:
        browser.close()
        unavailable("headless Chromium", str(exc))
    if not ready.get("ok"):
        browser.close()
        unavailable("headless Chromium's WebGL2", str(ready.get("reason")))
    yield browser
    browser.close()


def test_three_runs_the_field_as_the_numpy_evaluation(three_page):
    """createSwayDriver([sway], {renderer}) runs trample's pass (RawShaderMaterial, GLSL3,
    two FloatType render targets) each update() before the patch is drawn; the material
    reads the target just written with `trample_origin` set; 300 frames within the bound."""
    frames = _trample_frames(PLAYERS)
    started = three_page.evaluate(
        f'startField("/trample/trample.three.js", {{players: {PLAYERS}}}, "trample")'
    )
    assert started["size"] == 64 and started["sizes"] == {"players": PLAYERS}
    assert started["fields"] == [{
        "name": "trample", "size": 64, "texture": "trample", "origin": "trample_origin",
        "focus": {"uniform": "player_position", "index": 0, "swizzle": "xz"},
    }]  # fmt: skip
    encoded, origins = [], []
    js = _js_frames(frames)
    for k in range(0, len(js), CHUNK):
        r = three_page.evaluate(f"stepField({json.dumps(js[k : k + CHUNK])}, true)", timeout_s=120)
        assert r["errors"] == [] and r["warnings"] == [] and r["glError"] == 0, r
        assert r["reads"]
        encoded += r["states"]
        origins += r["origins"]
    _check(_states(encoded, 64), origins, frames, PLAYERS)


def test_three_runs_the_meadow_for_300_frames(three_page):
    """spec/meadow.sway's 256 x 256 field (the 1-player variant: on SwiftShader the 64-player
    pass costs seconds a frame on a loaded machine; bench/field_chromium.py times it), 300
    frames drawn with no console error; the last state holds no more than lying flat (|tip| <=
    blade_length, 0.5 m) and the player has bent blades."""
    three_page.evaluate('startField("/meadow/meadow.three.js", {players: 1}, "trample")')
    frames = _js_frames(_trample_frames(1))
    for k in range(0, 300, 100):
        r = three_page.evaluate(
            f"stepField({json.dumps(frames[k : k + 100])}, false)", timeout_s=300
        )
        assert r["errors"] == [] and r["warnings"] == [] and r["glError"] == 0, r
    r = three_page.evaluate(f"stepField({json.dumps(frames[-1:])}, true)", timeout_s=60)
    (state,) = _states(r["states"], 256)
    tip = np.hypot(state[:, 0], state[:, 1])
    assert 0.05 < tip.max() <= 0.5 * (1 + 2**-20)


# ---- the web manifest driver ------------------------------------------------------------


@pytest.fixture(scope="module")
def web_page(out):
    try:
        chromium = find_chromium()
    except BrowserUnavailable as exc:
        unavailable("headless Chromium with WebGL2 and WebGPU", str(exc))
    routes = {
        "/": DRIVER_PAGE.read_bytes(),
        "/manifest_driver.js": DRIVER_JS.read_bytes(),
        "/manifest_fields.js": FIELDS_JS.read_bytes(),
    }
    page = HeadlessChromium(chromium, out, routes, flags=WEBGPU_FLAGS, prefix="swaygen-web-field-")
    try:
        page.start()
        ready = page.wait_for(
            "window.swayReady && swayReady.then(r => [!!r.gl, !!r.device, r.webgpuReason])"
        )
        page.evaluate(COLLECT)
    except BrowserUnavailable as exc:
        page.close()
        unavailable("headless Chromium with WebGL2 and WebGPU", str(exc))
    if not ready[0] or not ready[1]:
        page.close()
        unavailable("headless Chromium", "no WebGL2 context" if not ready[0] else ready[2])
    yield page
    page.close()


def _start(page, api: str, effect: str, variant: str) -> None:
    """window.swayField: the manifest driver's runner of field `trample` of one variant."""
    page.evaluate(
        f"""(async () => {{
            const {{gl, device}} = await swayReady;
            const url = new URL("{effect}/manifest.json", location.href);
            const manifest = await (await fetch(url)).json();
            const v = manifest.variants.find((x) => x.name === "{variant}");
            if (window.swayField) swayField.dispose();
            window.swayField = await SwayManifestDriver.field{"WebGL2" if api == "webgl2" else "WebGPU"}(
                {"gl" if api == "webgl2" else "device"}, manifest, v, "trample", url);
            window.swayCtx = {{gl, device, api: "{api}"}};
            return true;
        }})()""",
        timeout_s=60,
    )


def _step(page, frames: list[dict], read: bool) -> dict:
    """Run frames (values by uniform name) through window.swayField; states if `read`."""
    return page.evaluate(
        f"""(async () => {{
            const {{device, gl, api}} = swayCtx;
            const scopes = ["validation", "out-of-memory", "internal"];
            if (api === "webgpu") scopes.forEach((s) => device.pushErrorScope(s));
            const states = [], origins = [];
            for (const values of {json.dumps(frames)}) {{
                swayField.step(values);
                origins.push(swayField.origin);
                if ({json.dumps(read)}) states.push(swayB64(await swayField.readState()));
            }}
            const gpuErrors = [];
            if (api === "webgpu")
                for (const s of scopes.reverse()) {{
                    const e = await device.popErrorScope();
                    if (e) gpuErrors.push(s + ": " + e.message);
                }}
            else for (let e = gl.getError(); e !== gl.NO_ERROR; e = gl.getError()) gpuErrors.push(e);
            return {{states, origins, gpuErrors, errors: swayLog.errors, warnings: swayLog.warnings}};
        }})()""",
        timeout_s=300,
    )


def _values(frames: list[dict]) -> list[dict]:
    """Each frame's values as the manifest driver takes them: by uniform name (the params are
    the manifest's defaults, as in `frames`)."""
    return [
        {"dt": DT, "player_position": f["player_position"].tolist(),
         "player_movement": f["player_movement"].tolist()}
        for f in frames
    ]  # fmt: skip


@pytest.mark.parametrize("api", ["webgl2", "webgpu"])
def test_the_manifest_driver_runs_the_field_as_the_numpy_evaluation(web_page, api):
    """From manifest.json alone: the .gles300 pass into RGBA32F (EXT_color_buffer_float) or
    the .update.wgsl module's render pass into rgba32float, uniforms from the variant's
    `fields` (WGSL: its layout's offsets), 300 frames within the bound."""
    frames = _trample_frames(PLAYERS)
    _start(web_page, api, "trample", f"trample_discard_p{PLAYERS}")
    encoded, origins = [], []
    values = _values(frames)
    for k in range(0, len(values), CHUNK):
        r = _step(web_page, values[k : k + CHUNK], True)
        assert r["gpuErrors"] == [] and r["errors"] == [] and r["warnings"] == [], r
        encoded += r["states"]
        origins += r["origins"]
    _check(_states(encoded, 64), origins, frames, PLAYERS)


@pytest.mark.parametrize("api", ["webgl2", "webgpu"])
def test_the_manifest_driver_runs_the_meadow_for_300_frames(web_page, api):
    """spec/meadow.sway's 256 x 256 field (1 player, as the three.js run), 300 frames with no
    error; the state stays within lying flat and the walk bent blades."""
    _start(web_page, api, "meadow", "meadow_discard_p1")
    values = _values(_trample_frames(1))
    for k in range(0, 300, 100):
        r = _step(web_page, values[k : k + 100], k == 200)
        assert r["gpuErrors"] == [] and r["errors"] == [] and r["warnings"] == [], r
    state = _states(r["states"][-1:], 256)[0]
    tip = np.hypot(state[:, 0], state[:, 1])
    assert 0.05 < tip.max() <= 0.5 * (1 + 2**-20)


def test_the_manifest_driver_draws_every_meadow_variant_with_its_field(web_page):
    """drawManifest() runs each variant's field first (2 frames) and draws the variant reading
    it: in WebGPU the field's texture bound unfilterable-float with a non-filtering sampler,
    as the manifest's vertex_binding says (a filterable binding is a validation error)."""
    reports = web_page.evaluate(
        """(async () => {
            const {gl, device} = await swayReady;
            return await SwayManifestDriver.drawManifest("meadow/manifest.json", {gl, device});
        })()""",
        timeout_s=300,
    )
    names = [f"meadow_discard_p{n}" for n in (1, 16, 64)]
    assert [(r["variant"], r["api"]) for r in reports] == [
        (n, a) for n in names for a in ("webgl2", "webgpu")
    ]
    # in WebGL 2 the vertex program drops what only the pass reads (a warning each): the
    # pass's uniforms less those the vertex stage's displacement reads
    (ce,) = compile_file(ROOT / "spec" / "meadow.sway", targets=["glsl300es"])
    pass_only = {}
    for cv in ce.variants:
        read = {n.value for n in walk(cv.displacement) if n.op == "uniform"}
        sources = {u.source for u in cv.field_uniforms["glsl300es"]["trample"] if u.source}
        pass_only[cv.name] = sorted(sources - read)
    assert pass_only["meadow_discard_p1"] == [
        "body_height", "body_radius", "dt", "ground", "omega", "player_movement",
        "player_position", "sigma",
    ]  # fmt: skip
    for r in reports:
        assert r["ok"], (r["variant"], r["api"], r["errors"])
        if r["api"] == "webgl2":
            assert sorted(r["inactiveUniforms"]) == pass_only[r["variant"]]
            assert sorted(r["warnings"]) == [
                f"manifest uniform {n} is not active in the program"
                for n in pass_only[r["variant"]]
            ]
        else:
            assert r["warnings"] == [], r["warnings"]
        assert r["drawnPixels"] > 0
        (field,) = r["fields"]
        assert field["name"] == "trample" and len(field["origin"]) == 2
    log = web_page.evaluate("swayLog")
    assert log == {"errors": [], "warnings": []}


def test_a_wrong_frame_in_the_browser_exceeds_the_bound(web_page):
    """The comparison can fail: WebGPU's pass run with dt off by 1 % for 60 frames, checked
    against the frames as they should be."""
    frames = _trample_frames(PLAYERS)[:60]
    _start(web_page, "webgpu", "trample", f"trample_discard_p{PLAYERS}")
    values = [{**v, "dt": DT * 1.01} for v in _values(frames)]
    r = _step(web_page, values, True)
    assert r["gpuErrors"] == [] and r["errors"] == [], r
    (eff,) = check_file(TRAMPLE)
    (f,) = eff.fields
    v = next(v for v in eff.variants() if v.size("players") == PLAYERS)
    a = agreement(f, specialize(eff, v, pass_node(eff.graph, f)), _states(r["states"], 64), frames)
    assert a.step_ratio > 10
