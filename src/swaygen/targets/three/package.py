"""The three.js engine package (`swaygen package three` -> `swaygen-three/`): an ES module
package a bundler (or node) resolves as `swaygen-three`.

    package.json          name swaygen-three, type module, exports: "." (index.js) and
                          "./<effect>" (effects/<effect>.three.js), three as a peer dependency
    index.js              every effect as a namespace (`export * as wind from ...`), EFFECTS
    effects/*.three.js    the build's modules, byte for byte
    .npmrc                `npm install` in the package folder installs nothing (its peer
                          there would be a second three for an app that links the folder)
    example/              index.html + main.js: a lit, shadowed field of grass driven by one
                          of the effects; package.json: a project of its own whose one
                          dependency is three (`npm install` in example/ puts it in
                          example/node_modules, off the package's resolution path); the page's
                          import map gives "three" and "swaygen-three" one URL each
    README.md             what it holds and how to wire it

One copy of three, as three.js add-ons keep it: three is the package's peer dependency only
(never a dependency, never installed in the package folder), so `import "three"` in the modules
resolves to the app's three, whether the app installs the package from a tarball or links the
folder (npm's `npm install ./packages/swaygen-three`, where node and bundlers resolve the
link's real path and would find a three installed beside the modules first).

Deterministic: the same effects give the same bytes (sorted by name, no dates).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

from swaygen.back.package import BuiltEffect, EnginePackage
from swaygen.targets.three.fetch import RELEASES
from swaygen.version import __version__

# The three.js releases the modules are tested with (tests/test_three.py draws every mesh kind
# and material in Chromium on each of fetch.RELEASES): the chunks they patch (<project_vertex>,
# <defaultnormal_vertex>, <normal_vertex>) and the names they read (batchingMatrix, boneMat*,
# morphTargetInfluences) are three.js internals, so the range is the tested releases (0.x.y:
# a minor release is three's rNNN, where internals change), not a guess at later ones.
_OLDEST, _NEWEST = RELEASES[0].version, RELEASES[-1].version
THREE_PEER = f">={_OLDEST} <0.{int(_NEWEST.split('.')[1]) + 1}.0"

EXAMPLE = Path(__file__).with_name("example")
EXAMPLE_FILES = ("index.html", "main.js")  # copied; example/package.json is made
# The package folder's npm settings: an `npm install` there (the README's example once said
# to) installs no peer and writes no lock file. Only a command run in that folder reads it.
NPMRC = b"legacy-peer-deps=true\npackage-lock=false\n"

# A JavaScript IdentifierName an `export * as NAME` can take, not one index.js uses itself.
_NAME = re.compile(r"^[A-Za-z_$][A-Za-z0-9_$]*$")
_TAKEN = {"EFFECTS", "default"}


class ThreePackage(EnginePackage):
    name = "three"
    folder = "swaygen-three"
    description = "an ES module package for three.js (npm install ./packages/swaygen-three)"
    targets = ("three",)

    def files(self, effects: list[BuiltEffect]) -> dict[str, bytes]:
        modules: dict[str, str] = {}  # effect -> its module's path in the package
        out: dict[str, bytes] = {}
        for effect in sorted(effects, key=lambda e: e.name):
            if not _NAME.match(effect.name) or effect.name in _TAKEN:
                raise ValueError(f"effect {effect.name!r} cannot be an export of index.js")
            if effect.name in modules:
                raise ValueError(f"two effects are named {effect.name!r}")
            (module,) = effect.files_of("three")  # effect-scoped: one module per effect
            modules[effect.name] = f"effects/{module}"
            out[f"effects/{module}"] = effect.read(module)
        info = {e.name: e.manifest["shaders"]["three"] for e in effects}
        out["package.json"] = _package_json(modules)
        out["index.js"] = _index(modules).encode()
        out["README.md"] = _readme(modules, info).encode()
        for name in EXAMPLE_FILES:
            out[f"example/{name}"] = (EXAMPLE / name).read_bytes()
        out["example/package.json"] = _example_package_json()
        out[".npmrc"] = NPMRC
        return out


def _package_json(modules: dict[str, str]) -> bytes:
    exports = {".": "./index.js"}
    exports.update({f"./{name}": f"./{path}" for name, path in modules.items()})
    exports["./package.json"] = "./package.json"
    data = {
        "name": "swaygen-three",
        "version": __version__,
        "description": "swaygen effects for three.js: swayMaterial() and createSwayDriver() "
        "per effect",
        "private": True,
        "type": "module",
        "main": "./index.js",
        "exports": exports,
        "files": ["index.js", "effects/", "README.md"]
        + [f"example/{name}" for name in (*EXAMPLE_FILES, "package.json")],
        "sideEffects": False,
        "peerDependencies": {"three": THREE_PEER},
        "swaygen": {"generator": f"swaygen {__version__}", "effects": sorted(modules)},
    }
    return (json.dumps(data, indent=2) + "\n").encode()


def _example_package_json() -> bytes:
    """The example's own project: three, the one copy its page loads (through its import map,
    which sends the package's `import "three"` there too)."""
    data = {
        "name": "swaygen-three-example",
        "version": __version__,
        "private": True,
        "type": "module",
        "dependencies": {"three": THREE_PEER},
    }
    return (json.dumps(data, indent=2) + "\n").encode()


def _index(modules: dict[str, str]) -> str:
    lines = [
        f"// Generated by swaygen {__version__} (`swaygen package three`). Do not edit.",
        "// Every effect of the build as a namespace: swayMaterial, createSwayDriver, UNIFORMS, ...",
    ]
    lines += [f'export * as {name} from "./{path}";' for name, path in modules.items()]
    lines.append(f"export const EFFECTS = {json.dumps(sorted(modules))};")
    return "\n".join(lines) + "\n"


def _readme(modules: dict[str, str], info: dict[str, dict]) -> str:
    rows = []
    for name in modules:
        axes = info[name]["axes"]
        sizes = ", ".join(f"{a}: {', '.join(map(str, n))}" for a, n in axes.items()) or "none"
        rows.append(f"| `{name}` | `swaygen-three/{name}` | {sizes} |")
    # the snippet's effect: one with player slots, as the snippet drives them (4 of them, or its
    # largest size if 4 is not compiled)
    first = next((n for n in modules if "players" in info[n]["axes"]), next(iter(modules)))
    sizes = info[first]["axes"].get("players", [0])
    players = 4 if 4 in sizes else max(sizes)
    options = f", {{ players: {players} }}" if players else ""
    return f"""# swaygen-three

Generated by swaygen {__version__} (`swaygen package three`); regenerate it rather than edit it.
Each effect is an ES module for three.js ({THREE_PEER}, a peer dependency):
`swayMaterial(material, options)` patches any built-in material through `onBeforeCompile`
(with matching depth and distance materials, so shadows move), `createSwayDriver(materials)`
sets the per-frame inputs.

| effect | import | compiled loop sizes |
|---|---|---|
{chr(10).join(rows)}

## Use it

```sh
npm install ./packages/swaygen-three    # from your project; three is a peer dependency
```

```js
import * as THREE from "three";
import {{ {first} }} from "swaygen-three";        // or: import * as {first} from "swaygen-three/{first}"

const sway = {first}.swayMaterial(new THREE.MeshStandardMaterial({{ color: 0x5f9e3a }}){options});
sway.apply(mesh);                       // material + customDepthMaterial + customDistanceMaterial
mesh.castShadow = true;                 // the geometry's vertex colours hold the effect's data
const driver = {first}.createSwayDriver([sway]);
driver.setWind([1.2, 0, 0.5, 1.6]);     // xyz = direction * strength, w = speed
// every frame:
driver.setPlayers([{{ position: [x, 0, z], movement: [vx, 0, vz] }}]);
driver.update(clock.getElapsedTime());  // seconds
// on a hit:
driver.addShot(point, direction, strength);
```

The painted data (`CHANNELS` of each module: loose, flutter, phase, ...) is read by the
displacement only: it never tints the material.

## The example

`example/` is a lit, shadowed field of grass with every input wired. It is a project of its
own: `npm install` there brings three into `example/node_modules` (not into the package
folder, where an app that links the package would pick it up as a second copy), and its page's
import map loads the modules and three from one URL each:

```sh
(cd packages/swaygen-three/example && npm install)
python3 -m http.server 8000 --directory packages/swaygen-three
# open http://localhost:8000/example/ (?effect=NAME for another effect)
```

Serve it by its path, as above, rather than from a shell inside the folder: `swaygen package`
replaces the folder in one step, and a process whose working folder was the old one keeps it.
"""


PACKAGE = ThreePackage()
