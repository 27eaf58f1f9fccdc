"""The manifests in an output folder: reading them (once per build), checking that one is
usable, the files of one effect folder, and a partial build's merge into an existing one."""

from __future__ import annotations

import json
import os
from pathlib import Path

from swaygen.bounded import read_json
from swaygen.diagnostics import Diagnostic, SwayError
from swaygen.project.fileio import manifest_files, plain_name, resolves_outside
from swaygen.project.messages import shown_file
from swaygen.targets import REGISTRY, TARGET_NAMES

MANIFEST = "manifest.json"
# The folders of the targets' project files (Target.project_folder: Unity's C# driver and
# ShaderGUI), made from every effect's manifest. Not effect folders: an effect name cannot
# contain a hyphen.
ENGINE_FOLDERS = tuple(dict.fromkeys(t.project_folder for t in REGISTRY if t.project_folder))


class Manifests:
    """The manifests in the output folder, each parsed once per build: the leftover clean-up,
    the reuse of cached sources and the pruning each read every one. A manifest is read again
    when its inode, size or modification time changed (this build replaced it: swaygen writes
    by rename, so a new manifest is a new inode). Shared dicts: callers must not change them."""

    _UNREADABLE = object()

    def __init__(self) -> None:
        self._seen: dict[Path, tuple[tuple[int, int, int], object]] = {}

    def read(self, path: Path) -> object | None:
        """The parsed manifest, or None where it cannot be read or is not JSON."""
        try:
            st = os.stat(path)
        except OSError:
            return None
        stamp = (st.st_ino, st.st_size, st.st_mtime_ns)
        seen = self._seen.get(path)
        if seen is None or seen[0] != stamp:
            try:
                data = read_json(path)
            except (OSError, ValueError):
                data = self._UNREADABLE
            seen = self._seen[path] = (stamp, data)
        return None if seen[1] is self._UNREADABLE else seen[1]


def folder_owner(folder: Path, on_disk: Manifests) -> str | None:
    """The `owner` a swaygen manifest in `folder` records (None: no such manifest, or one
    written before swaygen recorded owners)."""
    manifest = on_disk.read(folder / MANIFEST)
    if not manifest_files(manifest):
        return None
    owner = manifest.get("owner")
    return owner if isinstance(owner, str) else None


def effect_files(ce, manifest: dict) -> dict[str, bytes]:
    """File name -> content, for one effect folder."""
    files: dict[str, bytes] = {}
    for cv in ce.variants:
        passes = [st for per_field in cv.field_files.values() for st in per_field.values()]
        for stages in [*cv.files.values(), *passes]:
            for fname, text in stages.values():
                if fname not in files:  # effect-scoped files serve every variant
                    files[fname] = text.encode("utf-8")
    files[MANIFEST] = (json.dumps(manifest, indent=2) + "\n").encode("utf-8")
    return files


def effect_manifests(
    out_dir: Path, on_disk: Manifests, known: set[Path], skip: set[str]
) -> list[tuple[Path, dict]]:
    """The swaygen manifests of the effect folders in out_dir (`<effect>/manifest.json`) but
    the `known` ones (this build's) and those of the folders in `skip`, read through `on_disk`.
    A manifest swaygen wrote that lacks what the engine files need is an error naming it; one
    of the user's is not looked at."""
    found = []
    for folder in sorted(out_dir.iterdir()):
        if folder.name.startswith(".") or folder.name in skip or folder.name in ENGINE_FOLDERS:
            continue
        path = folder / MANIFEST
        if path in known:
            continue
        data = on_disk.read(path)
        if not manifest_files(data):
            continue
        problem = manifest_problem(data)
        if problem:
            raise unusable(path, problem)
        found.append((path, data))
    return found


def load_manifests(out_dir: Path, skipped: list[Path] | None = None) -> list[tuple[Path, dict]]:
    """Every `<effect>/manifest.json` under out_dir, sorted by path (hidden folders, such as
    the stage folders of a build in progress, skipped). A manifest that cannot be read, or that
    lacks what validation reads, is an error naming the file and what is wrong. A JSON object
    of another tool (no `generator` that is swaygen's: a web app's manifest.json kept beside
    the output) is not swaygen's to read: it is left out, and added to `skipped`."""
    found = []
    for m in _manifest_paths(out_dir):
        try:
            data = read_json(m)
        except (OSError, ValueError, RuntimeError) as exc:
            reason = getattr(exc, "strerror", None) or exc
            raise SwayError([Diagnostic(f"cannot read {shown_file(m)}: {reason}")]) from None
        if isinstance(data, dict) and not str(data.get("generator", "")).startswith("swaygen"):
            if skipped is not None:
                skipped.append(m)
            continue
        problem = manifest_problem(data)
        if problem:
            raise unusable(m, problem)
        _confined(m.parent, data)
        found.append((m, data))
    return found


def _confined(folder: Path, manifest: dict) -> None:
    """Raise SwayError naming each file the manifest names that is a link to a file outside
    its effect folder: validation prints a file's first token in its diagnostics, and committed
    output's `out/wind/wind.wgsl -> ~/.ssh/id_rsa` would print the key's in a CI log."""
    names = manifest_files(manifest) - {MANIFEST}  # the manifest itself is read already
    outside = sorted(n for n in names if resolves_outside(folder / n, folder))
    if outside:
        raise SwayError(
            [
                Diagnostic(
                    f"{shown_file(folder / n)} links to a file outside {shown_file(folder)}:"
                    " not read",
                    hint="swaygen writes regular files; rebuild the folder with `swaygen build`",
                )
                for n in outside
            ]
        )


def _manifest_paths(out_dir: Path) -> list[Path]:
    """Every `manifest.json` under out_dir, sorted, hidden folders skipped. An effect folder
    that is a link elsewhere (a layout the build supports) is followed, each real folder
    once (a link loop ends there)."""
    found, seen = [], set()
    for folder, subfolders, files in os.walk(out_dir, followlinks=True):
        real = os.path.realpath(folder)
        if real in seen:
            subfolders.clear()
            continue
        seen.add(real)
        subfolders[:] = [d for d in subfolders if not d.startswith(".")]
        if MANIFEST in files:
            found.append(Path(folder) / MANIFEST)
    return sorted(found)


def unusable(manifest: Path, problem: str) -> SwayError:
    return SwayError(
        [
            Diagnostic(
                f"{shown_file(manifest)} is not a usable swaygen manifest: {problem}",
                hint="rebuild it with `swaygen build`",
            )
        ]
    )


def manifest_problem(data: object) -> str | None:
    """What validation and the engine files need of a manifest, checked before they read it."""
    if not isinstance(data, dict):
        return f"expected an object, found {type(data).__name__}"
    variants = data.get("variants")
    if variants is None:
        return "`variants` is missing"
    if not isinstance(variants, list):
        return "`variants` is not a list"
    for i, v in enumerate(variants):
        if not isinstance(v, dict):
            return f"variant {i + 1} is not an object"
        if not isinstance(v.get("name"), str):
            return f"variant {i + 1} has no `name`"
        files = v.get("files")
        if not isinstance(files, dict) or not all(
            isinstance(f, str)
            or (isinstance(f, dict) and all(isinstance(x, str) for x in f.values()))
            for f in files.values()
        ):
            return f"`files` of variant {v['name']} is missing or malformed"
        for f in files.values():
            for name in f.values() if isinstance(f, dict) else [f]:
                if not plain_name(name):  # `../../../token`, `/etc/passwd`: never read
                    return f"variant {v['name']} names `{name}`, not a file in its folder"
        for key in ("entry_points", "keywords"):
            if key in v and not isinstance(v[key], dict):
                return f"`{key}` of variant {v['name']} is not an object"
    if "shaders" in data and not isinstance(data["shaders"], dict):
        return "`shaders` is not an object"
    return None


def merge_manifest(path: Path, new: dict, order: list[str]) -> dict:
    """A partial build (--target, --variant) updates the entries it built and keeps the rest of
    an existing manifest for the same effect, so no file on disk drops out of it."""
    try:
        old = read_json(path)
    except (OSError, ValueError):
        return new
    if not isinstance(old, dict) or old.get("effect") != new["effect"]:
        return new
    if old.get("owner", new["owner"]) != new["owner"] or manifest_problem(old):
        return new
    merged = {v["name"]: v for v in old.get("variants", []) if v.get("name") in order}
    shaders = {**(old.get("shaders") or {}), **new.get("shaders", {})}
    new = {**new, "shaders": {t: shaders[t] for t in TARGET_NAMES if t in shaders}}
    for v in new["variants"]:
        prev = merged.get(v["name"])
        if prev is not None:
            v = _merge_variant(prev, v)
        merged[v["name"]] = v
    if "textures" in new:  # each texture's bindings: those of the targets of both builds
        was = {t.get("name"): t for t in old.get("textures") or [] if isinstance(t, dict)}
        new["textures"] = [
            {**t, "bind": _per_target(was.get(t["name"], {}).get("bind") or {}, t["bind"])}
            for t in new["textures"]
        ]
    return {**new, "variants": [merged[n] for n in order if n in merged]}


def _per_target(a: dict, b: dict) -> dict:
    both = {**a, **b}
    return {t: both[t] for t in TARGET_NAMES if t in both}


def _merge_variant(prev: dict, new: dict) -> dict:
    """One variant's entry: per-target fields from both builds, the new build's winning."""

    def per_target(a: dict, b: dict) -> dict:
        both = {**a, **b}
        return {t: both[t] for t in TARGET_NAMES if t in both}

    merged = {**new}
    for key in ("files", "entry_points", "keywords", "layout", "omitted"):
        merged[key] = per_target(prev.get(key) or {}, new.get(key) or {})
    if not merged["omitted"]:
        del merged["omitted"]
    merged["targets"] = list(merged["files"])
    old_uniforms = {u.get("name"): u for u in prev.get("uniforms", []) if isinstance(u, dict)}
    merged["uniforms"] = []
    for u in new["uniforms"]:
        was = old_uniforms.get(u["name"], {})
        u = {**u, "bind": per_target(was.get("bind") or {}, u["bind"])}
        engine = per_target(was.get("engine") or {}, u.get("engine") or {})
        if engine:
            u["engine"] = engine
        merged["uniforms"].append(u)
    return merged
