"""The playground's state: the sources being edited, the builds made from them in memory, and
a save back to a source (see swaygen.serve for what the server makes of them)."""

from __future__ import annotations

import hashlib
import os
import stat
import threading
from collections import OrderedDict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from swaygen.diagnostics import Diagnostic, SwayError
from swaygen.report import Report
from swaygen.serve.saving import write_source

TARGETS = ["glsl300es", "wgsl"]  # what the page draws (WebGL2) and checks (WebGPU)
KEEP_BUILDS = 8  # generations kept in memory: a page may still fetch the one before last


@dataclass
class Build:
    """The outcome of compiling one text: diagnostics (JSON objects) and, when it compiled,
    each effect's files (name -> bytes, manifest.json among them)."""

    generation: int
    ok: bool
    diagnostics: list[dict]
    effects: dict[str, dict[str, bytes]] = field(default_factory=dict)
    saved: str | None = None  # a save's new sha256 of the file

    def answer(self) -> dict:
        return {
            "generation": self.generation,
            "ok": self.ok,
            "diagnostics": self.diagnostics,
            "effects": [
                # relative to the page's URL, which holds the server's token
                {"name": name, "manifest": f"build/{self.generation}/{name}/manifest.json"}
                for name in self.effects
            ],
        }


class Playground:
    """The sources being edited and the builds made from them (thread-safe)."""

    def __init__(self, sources: list[Path], include: list[Path] | None = None) -> None:
        from swaygen.front.roots import project_roots

        self.sources = [Path(s) for s in sources]
        # Imports may read what `swaygen build` of these sources may read: nothing else.
        self.roots = project_roots(self.sources, include or [])
        # The file each source names, resolved once: a save writes that file and no other (a
        # symlinked source repointed since, to a file outside the project, is refused).
        self._files = [Path(os.path.realpath(s)) for s in self.sources]
        self._lock = threading.Lock()
        self._save_lock = threading.Lock()  # one save at a time: check and write together
        self._generation = 0
        self._builds: OrderedDict[int, Build] = OrderedDict()

    def listing(self) -> list[dict]:
        """Each source's index, path, current text on disk and its hash (`sha256`: a save
        names it, so that an edit made on disk since the page loaded is never overwritten)."""
        out = []
        for i, path in enumerate(self.sources):
            try:
                file = self.file_of(i)
                digest = _disk_hash(file)
                text = file.read_text("utf-8")
            except SaveRefused as exc:
                text, digest = f"// {exc}\n", None
            except (OSError, UnicodeDecodeError) as exc:
                text, digest = f"// cannot read {path}: {exc}\n", None
            out.append({"index": i, "path": path.as_posix(), "text": text, "sha256": digest})
        return out

    def build(self, index: int, text: str) -> Build:
        """Compile `text` as source `index` (imports resolve from that file's folder)."""
        from swaygen.compiler import compile_program
        from swaygen.front.loader import load_program

        path = self.sources[index]
        effects: dict[str, dict[str, bytes]] = {}
        try:
            program = load_program(path, text, self.roots)
            compiled = compile_program(program, TARGETS)
            if not compiled:
                raise SwayError([Diagnostic("this file defines no effect")], program.sources)
            warnings = [w for ce in compiled for w in ce.warnings]
            for ce in compiled:
                effects[ce.name] = _effect_files(ce)
            ok = True
        except SwayError as exc:
            warnings, ok = exc.diagnostics, False
        except RecursionError:
            warnings, ok = [Diagnostic("effect too deeply nested to compile")], False
        with self._lock:
            self._generation += 1
            build = Build(self._generation, ok, Report(list(warnings)).json(), effects)
            self._builds[build.generation] = build
            while len(self._builds) > KEEP_BUILDS:
                self._builds.popitem(last=False)
        return build

    def file(self, generation: int, effect: str, name: str) -> bytes | None:
        with self._lock:
            build = self._builds.get(generation)
        if build is None:
            return None
        return build.effects.get(effect, {}).get(name)

    def file_of(self, index: int) -> Path:
        """The file source `index` names: where it resolved when the server started. Raises
        SaveRefused where a symlink on its path now names another file."""
        now = Path(os.path.realpath(self.sources[index]))
        if now != self._files[index]:
            raise SaveRefused(
                f"{self.sources[index]} now links to another file than when serve started: "
                "not read or saved (restart serve to edit that file)"
            )
        return now

    def save(self, index: int, text: str, base: str) -> Build:
        """Write `text` to source `index` if it compiles and the file on disk is still the one
        the page loaded (its sha256 is `base`); the build either way. The file a symlink named
        when the server started is written (the link stays a link), keeping its owner, group,
        mode, extended attributes and hard links (see swaygen.serve.saving).
        Raises SaveRefused when the file changed on disk or cannot be written."""
        build = self.build(index, text)
        if not build.ok:
            return build
        with self._save_lock:
            path = self.file_of(index)
            if _disk_hash(path) != base:
                raise SaveRefused(
                    f"{self.sources[index]} changed on disk since the page loaded it: "
                    "reload the page (your edit is still in the editor: copy it first)"
                )
            mode = stat.S_IMODE(path.stat().st_mode)
            # no write bit (as root too, whom os.access lets write anything): kept as it is
            if not mode & 0o222 or not os.access(path, os.W_OK):
                raise SaveRefused(f"{self.sources[index]} is read-only: not saved")
            data = text.encode("utf-8")
            if path.read_bytes() != data:
                write_source(path, data)
            build.saved = hashlib.sha256(data).hexdigest()
        return build


class SaveRefused(Exception):
    """A save that would lose or cannot keep the file on disk (its message says why)."""


def _disk_hash(path: Path) -> str | None:
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError:
        return None


def _effect_files(ce: Any) -> dict[str, bytes]:
    from swaygen.project.manifests import effect_files as files_of

    # The same files `swaygen build` writes for these targets (owner and merge aside).
    return files_of(ce, ce.manifest())
