"""`python -m swaygen.targets.unity.standins DIR`: write the stand-in sources for Unity's
assemblies (UnityEngine.cs, UnityEditor.cs: swaygen's stubs, the API the generated C# uses with
Unity's signatures) into DIR, so the package's C# can be compiled by `mcs` without Unity, as
docs/unity.md shows. Prints the paths written."""

from __future__ import annotations

import sys
from pathlib import Path

from swaygen.targets.unity.csharp import STUBS


def write_standins(folder: Path) -> list[Path]:
    """Copy the stubs into `folder` (made if missing); returns the files written."""
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for stub in STUBS:
        dest = folder / stub.name
        dest.write_bytes(stub.read_bytes())
        written.append(dest)
    return written


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 1:
        print("usage: python -m swaygen.targets.unity.standins DIR", file=sys.stderr)
        return 2
    for path in write_standins(Path(args[0])):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
