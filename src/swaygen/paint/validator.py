"""The Khronos glTF validator (npm `gltf-validator`, the reference validator compiled to
JavaScript, run by node), for `swaygen paint`'s checks: a painted file must validate with no
new error or warning.

    python -m swaygen.paint.validator [DEST]

fetches it (`npm pack`, checked by its sha512) into DEST (default: SWAYGEN_GLTF_VALIDATOR,
else the cache folder the tests look in).
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

from swaygen.npm import Pinned
from swaygen.validate.model import ValidatorUnavailable

VALIDATOR = Pinned(
    package="gltf-validator",
    version="2.0.0-dev.3.10",
    integrity="sha512-odJ4k0tRkGXiDGn78yDBg+fBbAIvBnXxh3RwAta0emSxGtyagFE8B4xELB1oYe3S5RD8Ci3uZAsZaascH2LAEQ==",
    source="package/",
    files=("index.js", "gltf_validator.dart.js", "package.json"),
    env="SWAYGEN_GLTF_VALIDATOR",
    cache_name="gltf-validator-2.0.0-dev.3.10",
    module="swaygen.paint.validator",
    what="the Khronos glTF validator",
    take="tree",
)

# node: validate one file (GLB or .gltf, its external resources read beside it) and print the
# report as JSON
_RUN = r"""
const fs = require('fs'), path = require('path');
const validator = require(process.argv[1]);
const file = process.argv[2];
validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {
  uri: path.basename(file),
  maxIssues: 0,
  externalResourceFunction: (uri) => new Promise((ok, fail) => {
    fs.readFile(path.join(path.dirname(file), decodeURIComponent(uri)),
                (e, d) => e ? fail(e.toString()) : ok(new Uint8Array(d)));
  }),
}).then((r) => console.log(JSON.stringify(r)), (e) => { console.error(String(e)); process.exit(3); });
"""


def validate_gltf(path: Path) -> dict:
    """The validator's report of `path` (its `issues` has numErrors, numWarnings, messages);
    raises ValidatorUnavailable when node or the validator is missing."""
    node = shutil.which("node")
    if node is None:
        raise ValidatorUnavailable("node is not installed: the glTF validator runs on node")
    folder = VALIDATOR.locate()
    done = subprocess.run(
        [node, "-e", _RUN, "--", str(folder / "index.js"), str(path)],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    if done.returncode != 0:
        raise RuntimeError(f"the glTF validator failed on {path}: {done.stderr.strip()}")
    return json.loads(done.stdout)


def issues(report: dict) -> list[tuple[str, str, int]]:
    """(code, pointer, severity) of every message: severity 0 error, 1 warning, 2 info, 3 hint."""
    return [(m["code"], m.get("pointer", ""), m["severity"]) for m in report["issues"]["messages"]]


if __name__ == "__main__":
    sys.exit(VALIDATOR.main())
