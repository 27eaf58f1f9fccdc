"""The playground's state: the sources being edited, the builds made from them in memory, and
a save back to a source (see swaygen.serve for what the server makes of them)."""

from __future__ import annotations

import hashlib
import os
import stat
import threading
import weakref
from collections import OrderedDict
from dataclasses import dataclass, field
from pathlib import Path

from swaygen.diagnostics import Diagnostic
from swaygen.report import Report
from swaygen.serve.saving import write_source
from swaygen.serve.worker import BUILD_SECONDS, Overran, Worker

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


def mesh_json(path: Path) -> bytes:
    """The page's mesh (api/mesh): its triangles' vertices, three per triangle, each
    attribute the effects read (position, normal, color as painted, uv0, uv1) as base64 of
    its little-endian float32s, as swaygen.paint.vertices reads them for verify and preview
    (+Y up, metres)."""
    import base64
    import json

    from swaygen.paint.vertices import read_mesh

    m = read_mesh(path)
    corners = m.triangles.reshape(-1)
    attributes = {
        name: base64.b64encode(getattr(m, name)[corners].astype("<f4").tobytes()).decode("ascii")
        for name in ("position", "normal", "color", "uv0", "uv1")
    }
    return json.dumps(
        {"name": path.name, "vertices": int(len(corners)), "painted": m.has_color, **attributes}
    ).encode("utf-8")


class Playground:
    """The sources being edited and the builds made from them (thread-safe)."""

    def __init__(
        self, sources: list[Path], include: list[Path] | None = None, mesh: Path | None = None
    ) -> None:
        """`mesh`: a glTF file the page draws instead of its own grass and cloth (read here:
        swaygen.paint.gltf.GltfError for one it cannot read)."""
        from swaygen.front.roots import project_roots

        self.mesh = mesh_json(mesh) if mesh is not None else None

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
        self.build_seconds = BUILD_SECONDS
        self._worker = Worker()
        weakref.finalize(self, self._worker.close)  # the process ends with the playground

    def close(self) -> None:
        """End the build process (a later build starts another)."""
        self._worker.close()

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
        """Compile `text` as source `index` (imports resolve from that file's folder), in the
        worker process: one that runs past `build_seconds` is stopped (a diagnostic says so)."""
        try:
            ok, diagnostics, effects = self._worker.compile(
                self.sources[index], text, self.roots, self.build_seconds
            )
        except Overran as exc:
            hint = "a source this long or this deep is more than the playground builds"
            ok, diagnostics, effects = False, Report([Diagnostic(str(exc), hint=hint)]).json(), {}
        with self._lock:
            self._generation += 1
            build = Build(self._generation, ok, diagnostics, effects)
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
