"""Fetch three.js from npm for the three.js target's browser tests: every release the package's
peer range admits (RELEASES), each in its own folder.

    python -m swaygen.targets.three.fetch [DEST]

Runs `npm pack three@<version>` for each release, checks the tarball's sha512 integrity (the
registry's `dist.integrity`) and installs package/build/three.module.js and three.core.js into
its folder (SWAYGEN_THREE, SWAYGEN_THREE_188, else the cache folders the tests look in); with
DEST, the first release only, into DEST. Prints the destinations.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

from swaygen.npm import Pinned, fetch_main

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
# The releases the browser tests run (tests/test_three.py draws every mesh kind and material
# in each); the package's peer range is exactly these (swaygen.targets.three.package).
RELEASES = (
    THREE,
    dataclasses.replace(
        THREE,
        version="0.188.0",
        integrity="sha512-GaivmqgAanchd5Jcw3qV2BY6HwWjkJsYDIuG7MHFNAiVFqrJJjgUtZR+wfCNNIfoWb7pFGcI5nywzfeyvCamYg==",
        env="SWAYGEN_THREE_188",
        cache_name="three-0.188.0",
    ),
)
PACKAGE, VERSION, FILES = THREE.package, THREE.version, THREE.files


def default_dir() -> Path:
    return THREE.default_dir()


def locate() -> Path:
    """The folder holding three.module.js and three.core.js; raises ValidatorUnavailable."""
    return THREE.locate()


def fetch(dest: Path | None = None) -> list[Path]:
    """Every release into its folder, or with dest, the first release into dest."""
    if dest is not None:
        return [THREE.fetch(dest)]
    return [release.fetch() for release in RELEASES]


def main(argv: list[str] | None = None) -> int:
    what = " and ".join(release.spec for release in RELEASES) + " (three.js)"
    return fetch_main(argv, THREE.module, fetch, what)


if __name__ == "__main__":
    sys.exit(main())
