"""The targets' project-level files (Target.project_files: Unity's C# driver and ShaderGUI in
`<out>/swaygen-unity/`), made from every effect's manifest."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from swaygen.diagnostics import Diagnostic, SwayError
from swaygen.project.cache import BuildCache, file_hash, fingerprint, sha256
from swaygen.project.manifests import Manifests, effect_manifests
from swaygen.project.outputs import emit
from swaygen.project.result import BuildResult
from swaygen.targets import REGISTRY


def write_engine_files(
    out_dir: Path,
    result: BuildResult,
    complete: bool,
    check: bool,
    cache: BuildCache,
    on_disk: Manifests | None = None,
    pruned: set[str] = frozenset(),
) -> None:
    """The targets' project files (Target.project_files: Unity's driver and ShaderGUI), for
    every effect with files of a target that has them under out_dir:
    this build's manifests, plus (unless `complete`) those of the other effect folders there
    (of sources outside this build, or that failed), except the `pruned` ones (a --check
    build has not removed them). When the manifests and swaygen are those the files on disk
    were made from, they are not made again (a no-change build then imports no template
    engine)."""
    manifests = {p: m for p, m in result.manifests}
    if not complete and out_dir.is_dir():
        for path, m in effect_manifests(out_dir, on_disk or Manifests(), set(manifests), pruned):
            manifests[path] = m
    wanted = _project_manifests(manifests)
    if not wanted:
        return
    fresh = key = None
    if not check:  # --check makes them again whatever the cache says
        used = dict.fromkeys(sorted(p for _target, chosen in wanted.values() for p in chosen))
        key = _engine_key(used, result.manifest_digests)
        fresh = cache.engine_fresh(key)
    if fresh is not None:
        result.outputs.extend(out_dir / rel for rel in fresh)
        result.unchanged.extend(out_dir / rel for rel in fresh)
        return
    outputs = {}
    for name, (target, chosen) in wanted.items():
        folder = out_dir / name
        try:
            texts = target.project_files(list(chosen.values()))
        except (KeyError, ValueError) as exc:  # manifests that disagree, or a hand-edited one
            what = f"`{exc.args[0]}` is missing" if isinstance(exc, KeyError) else str(exc)
            raise SwayError(
                [
                    Diagnostic(
                        f"cannot write {target.project_label}: {what}", hint="rebuild every effect"
                    )
                ]
            ) from None
        for rel, text in sorted(texts.items()):
            data = text.encode("utf-8")
            emit(folder / rel, data, result, check)
            outputs[(folder / rel).relative_to(out_dir).as_posix()] = sha256(data)
    if not check:
        cache.engine = {"key": key, "outputs": outputs}


def _project_manifests(manifests: dict[Path, dict]) -> dict[str, tuple[Any, dict[Path, dict]]]:
    """Project folder -> (the target that makes its files, the manifests with files of any
    target that shares the folder, by path in order)."""
    groups: dict[str, tuple[Any, set[str]]] = {}
    for target in REGISTRY:
        if target.project_folder is not None:
            groups.setdefault(target.project_folder, (target, set()))[1].add(target.name)
    wanted = {}
    for name, (target, names) in groups.items():
        chosen = {p: m for p, m in sorted(manifests.items()) if names & set(m.get("shaders", {}))}
        if chosen:
            wanted[name] = (target, chosen)
    return wanted


def _engine_key(unity: dict[Path, dict], digests: dict[Path, str]) -> str:
    """What the engine files are made from: swaygen and the manifests' files. A manifest file
    is a function of its content (one JSON dump), so its hash stands for it: this build knows
    most of those hashes already, and dumping ~2 MB of manifests again cost ~35 ms."""
    # a file gone since it was read hashes as None: the key then matches no earlier one
    parts = [fingerprint(), *(digests.get(path) or file_hash(path) for path in unity)]
    return sha256(json.dumps(parts).encode())
