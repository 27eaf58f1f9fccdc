"""Fetch esbuild (its WebAssembly build, which runs on node anywhere) from npm for the
three.js package's test: the test bundles a project that imports `swaygen-three` as a
bundler would.

    python -m swaygen.targets.three.esbuild [DEST]

Runs `npm pack esbuild-wasm@0.28.2`, checks the tarball's sha512 (the registry's
`dist.integrity`) and installs the package's files into DEST (default: SWAYGEN_ESBUILD, else
the cache folder the test looks in). Prints the destination. `node DEST/bin/esbuild` is esbuild.
"""

from __future__ import annotations

import sys
from pathlib import Path

from swaygen.npm import Pinned

ESBUILD = Pinned(
    package="esbuild-wasm",
    version="0.28.2",
    integrity="sha512-GccVwhv3mmOUVQHCQm2Ox/rby8n/EqUwvZxE6Pjfikrq/lWw9g9WX/u9EykWnpot3Ko6j426DgQdea2xWKIAQA==",
    source="package/",
    files=("bin/esbuild", "lib/main.js", "esbuild.wasm", "wasm_exec.js", "wasm_exec_node.js"),
    env="SWAYGEN_ESBUILD",
    cache_name="esbuild-wasm-0.28.2",
    module="swaygen.targets.three.esbuild",
    what="esbuild",
    take="tree",
)
PACKAGE, VERSION, FILES = ESBUILD.package, ESBUILD.version, ESBUILD.files


def locate() -> Path:
    """The folder holding bin/esbuild and its WebAssembly; raises ValidatorUnavailable."""
    return ESBUILD.locate()


def fetch(dest: Path | None = None) -> Path:
    return ESBUILD.fetch(dest)


if __name__ == "__main__":
    sys.exit(ESBUILD.main())
