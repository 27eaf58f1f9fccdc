"""Fetch three.js from npm for the three.js target's browser tests.

    python -m swaygen.targets.three.fetch [DEST]

Runs `npm pack three@0.187.0`, checks the tarball's sha512 integrity (the registry's
`dist.integrity`) and installs package/build/three.module.js and three.core.js into DEST
(default: SWAYGEN_THREE, else the cache folder the tests look in). Prints the destination.
"""

from __future__ import annotations

import sys
from pathlib import Path

from swaygen.npm import Pinned

THREE = Pinned(
    package="three",
    version="0.187.0",
    integrity="sha512-Qiu7R+Cmh8CstZsY1uJOSWnVlfo7ZtNLV7mF8Jltk3LB3AtDu9cRZlcnRKkAk8Y4z6KKw35z7Y7Urd7jWY8etA==",
    source="package/build/",
    files=("three.module.js", "three.core.js"),  # the ES module and what it imports
    env="SWAYGEN_THREE",
    cache_name="three-0.187.0",
    module="swaygen.targets.three.fetch",
    what="three.js",
)
PACKAGE, VERSION, FILES = THREE.package, THREE.version, THREE.files


def default_dir() -> Path:
    return THREE.default_dir()


def locate() -> Path:
    """The folder holding three.module.js and three.core.js; raises ValidatorUnavailable."""
    return THREE.locate()


def fetch(dest: Path | None = None) -> Path:
    return THREE.fetch(dest)


if __name__ == "__main__":
    sys.exit(THREE.main())
