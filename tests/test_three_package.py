"""The three.js engine package (`swaygen package three` -> packages/swaygen-three/): what it
holds, byte-identical on a second run; node resolves it in a project as npm lays it out, and
esbuild (npm's esbuild-wasm) bundles that project with one copy of three; its example page
renders a lit, shadowed, moving field in headless Chromium with no console error or warning.

The project layout is a stand-in for `npm install ./packages/swaygen-three`: npm links a
folder dependency (node_modules/swaygen-three -> ../packages/swaygen-three) and installs its
peer, three (here the fetched build files under three's own `exports`). Without node, the
fetched three, esbuild or Chromium the tests that need them skip, except under CI: fail.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from expected import shipped_specs
from needs import unavailable
from test_three import node_with_three

from swaygen.browser import BrowserUnavailable, HeadlessChromium, find_chromium
from swaygen.targets import REGISTRY
from swaygen.targets.three import esbuild
from swaygen.targets.three.package import EXAMPLE_FILES, PACKAGE, THREE_PEER
from swaygen.validate.model import ValidatorUnavailable

ROOT = Path(__file__).resolve().parent.parent
# the shipped specs three builds (spec/meadow.sway too: its module runs the field's pass)
EFFECTS = sorted(p.stem for p in shipped_specs("three"))


def _swaygen(cwd: Path, *args: str) -> str:
    proc = subprocess.run(
        [sys.executable, "-m", "swaygen", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc.stdout


def _project(folder: Path) -> Path:
    """A game project's folder: the shipped specs, `swaygen build`, `swaygen package three`."""
    folder.mkdir(parents=True)
    shutil.copytree(ROOT / "spec", folder / "spec")
    _swaygen(folder, "build", "--no-validate", "-t", "three")
    said = _swaygen(folder, "package", "three")
    assert said.strip() == (
        f"three: packages/swaygen-three ({len(EFFECTS)} effect(s)): "
        f"{len(EFFECTS) + 7} written, 0 unchanged, 0 removed"
    ), said
    return folder


@pytest.fixture(scope="module")
def project(tmp_path_factory) -> Path:
    return _project(tmp_path_factory.mktemp("three-package") / "game")


def _files(folder: Path) -> dict[str, bytes]:
    return {
        p.relative_to(folder).as_posix(): p.read_bytes() for p in folder.rglob("*") if p.is_file()
    }


def test_the_package_holds_the_modules_an_index_and_its_package_json(project):
    assert REGISTRY["three"].package() is PACKAGE and PACKAGE.folder == "swaygen-three"
    folder = project / "packages" / "swaygen-three"
    files = _files(folder)
    modules = [f"effects/{e}.three.js" for e in EFFECTS]
    assert sorted(files) == sorted(
        [".npmrc", ".swaygen-package.json", "README.md", "index.js", "package.json"]
        + [f"example/{n}" for n in (*EXAMPLE_FILES, "package.json")]
        + modules
    )
    for effect, module in zip(EFFECTS, modules, strict=True):
        assert files[module] == (project / "out" / effect / f"{effect}.three.js").read_bytes()
    meta = json.loads(files["package.json"])
    assert meta["name"] == "swaygen-three" and meta["type"] == "module"
    assert meta["peerDependencies"] == {"three": THREE_PEER}
    assert "dependencies" not in meta and "devDependencies" not in meta  # three: the app's
    example = json.loads(files["example/package.json"])
    assert example["dependencies"] == {"three": THREE_PEER} and example["private"] is True
    assert files[".npmrc"] == b"legacy-peer-deps=true\npackage-lock=false\n"
    assert meta["exports"] == {
        ".": "./index.js",
        **{f"./{e}": f"./effects/{e}.three.js" for e in EFFECTS},
        "./package.json": "./package.json",
    }
    index = files["index.js"].decode()
    for effect in EFFECTS:
        assert f'export * as {effect} from "./effects/{effect}.three.js";' in index
    assert f"export const EFFECTS = {json.dumps(EFFECTS)};" in index
    # the peer range is the releases the browser tests run: from the oldest up to the minor
    # release (three's rNNN) after the newest
    from swaygen.targets.three import THREE_VERSION
    from swaygen.targets.three.fetch import RELEASES

    tested = [_semver(r.version) for r in RELEASES]
    low, high = (_semver(part.split("=")[-1].lstrip("<")) for part in THREE_PEER.split())
    assert THREE_PEER.startswith(">=") and THREE_PEER.split()[1].startswith("<")
    assert low == min(tested) == _semver(THREE_VERSION) and high == (0, max(tested)[1] + 1, 0)


def _semver(text: str) -> tuple[int, ...]:
    return tuple(int(x) for x in text.split("."))


def test_the_package_is_the_same_bytes_every_run(project, tmp_path):
    """A second project built from the same specs gets a byte-identical package, and a second
    `swaygen package` in the same project writes nothing."""
    again = _project(tmp_path / "other")
    first = _files(project / "packages" / "swaygen-three")
    assert _files(again / "packages" / "swaygen-three") == first
    said = _swaygen(project, "package", "three")
    assert "0 written" in said and f"{len(first) - 1} unchanged" in said, said


def _linked(project: Path, folder: Path) -> tuple[str, Path]:
    """`folder` as a project npm installed the package into: node_modules/three and a link
    node_modules/swaygen-three -> the package folder (what npm does for a folder)."""
    node, folder = node_with_three(folder)
    shutil.copytree(project / "packages", folder / "packages")
    (folder / "node_modules" / "swaygen-three").symlink_to(
        Path("..") / "packages" / "swaygen-three", target_is_directory=True
    )
    return node, folder


ENTRY = """import * as THREE from "three";
import { foliage, EFFECTS } from "swaygen-three";
import * as wind from "swaygen-three/wind";
import * as all from "swaygen-three";
const sway = foliage.swayMaterial(new THREE.MeshStandardMaterial(), { players: 4 });
const driver = foliage.createSwayDriver([sway]);
driver.setWind([1, 0, 0, 2]);
driver.update(3612.5);
console.log(JSON.stringify({
  effects: EFFECTS, sizes: sway.sizes, time: sway.uniforms.time.value,
  wind: sway.uniforms.wind.value.toArray(), sameModule: all.wind === wind,
  windEffect: wind.EFFECT, revision: THREE.REVISION,
  oneThree: sway.customDepthMaterial instanceof THREE.MeshDepthMaterial
    && sway.customDistanceMaterial instanceof THREE.MeshDistanceMaterial,
}));
"""


def _expected() -> dict:
    return {
        "effects": EFFECTS,
        "sizes": {"players": 4},
        "time": 12.5,
        "wind": [1, 0, 0, 2],
        "sameModule": True,
        "windEffect": "wind",
        "revision": "187",
        "oneThree": True,
    }


def _npm_install_in_the_package_folder(folder: Path) -> None:
    """What a user may do in the package folder: `npm install` (offline: a package that asks
    for nothing needs no registry; one that installed its peer there would fetch three)."""
    npm = shutil.which("npm")
    if npm is None:
        unavailable("npm", "not on PATH", " (apt-get install npm)")
    ran = subprocess.run(
        [npm, "install", "--offline", "--no-audit", "--no-fund"],
        cwd=folder,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert ran.returncode == 0, ran.stdout + ran.stderr
    left = [name for name in ("node_modules", "package-lock.json") if (folder / name).exists()]
    assert left == [], "npm install in the package folder installs nothing, writes no lock file"


def test_node_resolves_the_package_and_esbuild_bundles_it(project, tmp_path):
    """With the package linked into an app (as `npm install ./packages/swaygen-three` does),
    after `npm install` in the package folder (real npm) and in its example (three put in
    example/node_modules, as npm would): node and esbuild resolve one three, the app's (the
    depth material the package makes is an instance of the app's MeshDepthMaterial)."""
    node, folder = _linked(project, tmp_path / "app")
    package = folder / "packages" / "swaygen-three"
    _npm_install_in_the_package_folder(package)
    node_with_three(package / "example")
    (folder / "main.js").write_text(ENTRY)
    (folder / "package.json").write_text('{"name": "app", "type": "module", "private": true}')
    ran = subprocess.run([node, "main.js"], cwd=folder, capture_output=True, text=True, timeout=60)
    assert ran.returncode == 0, ran.stderr
    assert json.loads(ran.stdout) == _expected()
    try:
        tool = esbuild.locate()
    except ValidatorUnavailable as exc:
        unavailable(f"esbuild-wasm@{esbuild.VERSION}", str(exc))
    bundled = subprocess.run(
        [node, str(tool / "bin" / "esbuild"), "main.js", "--bundle", "--format=esm"]
        + ["--platform=node", "--outfile=dist/bundle.js", "--log-level=warning"],
        cwd=folder,
        capture_output=True,
        text=True,
        timeout=180,
    )
    assert bundled.returncode == 0 and not bundled.stderr.strip(), bundled.stderr
    text = (folder / "dist" / "bundle.js").read_text()
    # esbuild renames a second copy's names (REVISION2): count every copy's header
    copies = re.findall(r'^var REVISION\d* = "(\d+)";$', text, flags=re.M)
    assert copies == ["187"], "one copy of three: the package's peer is the app's"
    ran = subprocess.run(
        [node, "dist/bundle.js"], cwd=folder, capture_output=True, text=True, timeout=60
    )
    assert ran.returncode == 0, ran.stderr
    assert json.loads(ran.stdout) == _expected()


# ---- the example page, in headless Chromium --------------------------------------------------

# Installed before the page's scripts: every console error and warning, and uncaught errors.
CAPTURE = """window.__sway = { errors: [], warnings: [] };
for (const [level, list] of [["error", "errors"], ["warn", "warnings"]]) {
  const original = console[level].bind(console);
  console[level] = (...args) => { window.__sway[list].push(args.map(String).join(" ")); original(...args); };
}
addEventListener("error", (e) => window.__sway.errors.push(String(e.message || e)));
addEventListener("unhandledrejection", (e) => window.__sway.errors.push(String(e.reason)));
"""

# The example's own scene, posed by hand (its animation loop stopped), into a 320 x 240
# target: the background alone, two times, the sun's shadow off and on again.
CHECK = """(async () => {
  const ex = window.swayExample;
  const { THREE, renderer, scene, camera, sun } = ex;
  renderer.setAnimationLoop(null);
  const W = 320, H = 240;
  const rt = new THREE.WebGLRenderTarget(W, H);
  const shot = (t) => {
    ex.frameAt(t);
    renderer.setRenderTarget(rt);
    renderer.render(scene, camera);
    renderer.setRenderTarget(null);
    const px = new Uint8Array(W * H * 4);
    renderer.readRenderTargetPixels(rt, 0, 0, W, H, px);
    return px;
  };
  const differ = (a, b) => {
    let n = 0;
    for (let i = 0; i < a.length; i += 4) if (a[i] !== b[i] || a[i + 1] !== b[i + 1] || a[i + 2] !== b[i + 2]) n++;
    return n;
  };
  const visible = scene.children.map((c) => c.visible);
  scene.children.forEach((c) => { c.visible = false; });
  const background = shot(0.5);
  scene.children.forEach((c, i) => { c.visible = visible[i]; });
  const early = shot(0.5), late = shot(1.7);
  sun.castShadow = false;
  const unshadowed = shot(1.7);
  sun.castShadow = true;
  const again = shot(1.7);
  return {
    pixels: W * H, nonBackground: differ(early, background), moved: differ(early, late),
    shadowed: differ(late, unshadowed), repeat: differ(late, again),
    shadowMap: renderer.shadowMap.enabled, castShadow: ex.grass.castShadow,
    receiveShadow: ex.grass.receiveShadow, effect: ex.effect, frames: ex.frames(),
    errors: window.__sway.errors, warnings: window.__sway.warnings,
  };
})()"""


@pytest.fixture(scope="module")
def example(project, tmp_path_factory):
    """Chromium on the package folder as `npm install` there leaves it (three in its own
    node_modules), at a blank page that the tests navigate from."""
    try:
        chromium = find_chromium()
    except BrowserUnavailable as exc:
        unavailable("headless Chromium", str(exc))
    served = tmp_path_factory.mktemp("example")
    shutil.copytree(project / "packages" / "swaygen-three", served, dirs_exist_ok=True)
    node_with_three(served / "example")  # `npm install` in example/: its one dependency
    browser = HeadlessChromium(chromium, served, {"/": b"<!doctype html><title>-</title>"})
    try:
        browser.start()
        browser.call("Page.enable", {})
        browser.call("Page.addScriptToEvaluateOnNewDocument", {"source": CAPTURE})
    except BrowserUnavailable as exc:
        browser.close()
        unavailable("headless Chromium", str(exc))
    yield browser
    browser.close()


# spec/meadow.sway's field keeps state from frame to frame, so posing the same time twice
# cannot give the same pixels: tests/test_fields_chromium.py runs it through the driver
STATELESS = [e for e in EFFECTS if e != "meadow"]


@pytest.mark.parametrize("effect", STATELESS)
def test_the_example_page_renders_a_lit_shadowed_moving_field(example, effect):
    """Every effect on the example page (example/index.html?effect=NAME): it renders (the
    field covers more than a third of the frame), moves between two times, the sun's shadow
    changes pixels (shadows on, from the patched depth material), posing the same time twice
    gives the same pixels, and nothing was logged as an error or a warning."""
    example.call("Page.navigate", {"url": f"{example.url}example/index.html?effect={effect}"})
    example.wait_for(
        f"window.swayExample && swayExample.effect === {json.dumps(effect)} "
        "&& swayExample.frames() > 2",
        timeout_s=60,
    )
    got = example.evaluate(CHECK, timeout_s=120)
    print(effect, {k: v for k, v in got.items() if k not in ("errors", "warnings")})
    assert got["errors"] == [] and got["warnings"] == [], got
    assert got["effect"] == effect and got["shadowMap"] and got["castShadow"]
    assert got["receiveShadow"]
    assert got["nonBackground"] > got["pixels"] / 3, got
    assert got["moved"] > 0.01 * got["pixels"], got
    assert got["shadowed"] > 0.01 * got["pixels"], got
    assert got["repeat"] == 0, got
