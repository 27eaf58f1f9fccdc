"""Fetch three.js from npm for the three.js target's browser test.

    python -m swaygen.targets.three.fetch [DEST]

Runs `npm pack three@0.187.0`, checks the tarball's sha512 integrity (the registry's
`dist.integrity`) and installs package/build/three.module.js and three.core.js into DEST
(default: the cache folder the test looks in, or SWAYGEN_THREE). Prints the destination.
"""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

from swaygen.npm import fetch_main
from swaygen.validate.model import ValidatorUnavailable

PACKAGE = "three"
VERSION = "0.187.0"
INTEGRITY = "sha512-Qiu7R+Cmh8CstZsY1uJOSWnVlfo7ZtNLV7mF8Jltk3LB3AtDu9cRZlcnRKkAk8Y4z6KKw35z7Y7Urd7jWY8etA=="
FILES = ("three.module.js", "three.core.js")  # package/build/: the ES module and what it imports
HINT = f"run `python -m swaygen.targets.three.fetch` (npm pack {PACKAGE}@{VERSION})"


def default_dir() -> Path:
    """SWAYGEN_THREE, else the cache folder the fetched files live in."""
    env = os.environ.get("SWAYGEN_THREE")
    if env:
        return Path(env)
    cache = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(cache) / "swaygen" / f"three-{VERSION}"


def locate() -> Path:
    """The folder holding three.module.js and three.core.js; raises ValidatorUnavailable."""
    folder = default_dir()
    missing = [name for name in FILES if not (folder / name).is_file()]
    if missing:
        raise ValidatorUnavailable(
            f"three.js {VERSION} not found: {folder} lacks {', '.join(missing)}; {HINT}"
        )
    return folder


def fetch(dest: Path | None = None) -> Path:
    """npm pack, verify the sha512, extract the build files into dest (replaced in one go)."""
    from swaygen.npm import fetch_package

    def extract(tar, staging: Path) -> None:
        for name in FILES:
            member = tar.getmember(f"package/build/{name}")
            source = tar.extractfile(member) if member.isfile() else None
            if source is not None:
                with source, (staging / name).open("wb") as out:
                    shutil.copyfileobj(source, out)

    dest = Path(dest) if dest is not None else default_dir()
    return fetch_package(f"{PACKAGE}@{VERSION}", INTEGRITY, dest, extract, FILES, "package/build/")


def main(argv: list[str] | None = None) -> int:
    return fetch_main(argv, "swaygen.targets.three.fetch", fetch, f"{PACKAGE}@{VERSION}")


if __name__ == "__main__":
    sys.exit(main())
