"""`swaygen merge`: the folders of shards 1..N of one build (`swaygen build --shard K/N`, see
shard.py) combined into one, as a full build writes it.

Each shard folder holds `.swaygen-shard.json` (which shard, the whole split, the build
key and, after validation, what its split jobs found). `merge` checks that the shards are one
complete, disjoint set of one build, then writes into a fresh folder, in one rename, what a
full build writes: the effect folders, `swaygen-unity/` and a `.swaygen-cache.json` naming the
same sources, outputs and passed validation jobs, so a later `swaygen build` there does
nothing. Merge reads no source and compiles nothing: it runs where the CI matrix's artifacts
are, from the checkout the shards built (the cache names sources by their path).
"""

from __future__ import annotations

import contextlib
import glob
import json
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

from swaygen.bounded import read_json
from swaygen.diagnostics import Diagnostic, SwayError
from swaygen.project.cache import CACHE_FILE, BuildCache, sha256
from swaygen.project.engine_files import write_engine_files
from swaygen.project.fileio import folder_lock, manifest_files
from swaygen.project.manifests import MANIFEST
from swaygen.project.result import BuildResult
from swaygen.project.shard import FORMAT, RECORD, job_id
from swaygen.project.sources import source_id
from swaygen.targets import REGISTRY, TARGET_NAMES


@dataclass
class MergeResult:
    effects: int = 0
    variants: int = 0
    files: int = 0
    validated: bool = False  # the shards were validated (merge then compiles the Unity C#)


def _refuse(message: str, hint: str | None = None) -> SwayError:
    return SwayError([Diagnostic(message, hint=hint)])


def _load_shard(folder: Path) -> dict:
    path = folder / RECORD
    if not folder.is_dir():
        raise _refuse(f"{folder}: no such folder")
    try:
        data = read_json(path)
    except FileNotFoundError:
        raise _refuse(
            f"{folder} is not a shard's output (no {RECORD})",
            "build it with `swaygen build --shard K/N -o FOLDER`",
        ) from None
    except (OSError, ValueError) as exc:
        raise _refuse(f"cannot read {path}: {getattr(exc, 'strerror', None) or exc}") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise _refuse(f"{path} was written by another swaygen version", "rebuild the shards")
    if _record_problem(data):
        raise _refuse(f"{path} is damaged: {_record_problem(data)}", "rebuild the shards")
    return data


def _record_problem(data: dict) -> str | None:
    """What a record lacks that merge reads (a hand-edited or truncated one), or None."""
    shard = data.get("shard")
    if not (
        isinstance(shard, list)
        and len(shard) == 2
        and all(isinstance(x, int) and not isinstance(x, bool) for x in shard)
        and 1 <= shard[0] <= shard[1]
    ):
        return "`shard` is not [K, N]"
    kinds = {"split": str, "key": str, "sources": dict, "source_ids": dict, "variants": dict}
    for name, kind in kinds.items():
        if not isinstance(data.get(name), kind):
            return f"`{name}` is missing or not a {kind.__name__}"
    for effect, v in data["variants"].items():
        if not (
            isinstance(v, dict)
            and isinstance(v.get("all"), list)
            and isinstance(v.get("own"), list)
        ):
            return f"`variants.{effect}` lacks its `all` and `own` lists"
    validation = data.get("validation")
    if validation is not None and not (
        isinstance(validation, dict)
        and isinstance(validation.get("options"), dict)
        and isinstance(validation.get("split_jobs"), dict)
    ):
        return "`validation` lacks its `options` and `split_jobs`"
    return None


def merge(shard_dirs: list[Path], out_dir: Path) -> MergeResult:
    """Combine the folders of shards 1..N of one build into `out_dir` (which must not exist,
    or be empty), exactly as one full build writes it. Raises SwayError (nothing written)
    when the shards are not one complete, disjoint set of one build."""
    if not shard_dirs:
        raise _refuse("no shard folders to merge")
    records = [(Path(d), _load_shard(Path(d))) for d in shard_dirs]
    first_dir, first = records[0]
    count = first["shard"][1]
    by_index: dict[int, Path] = {}
    recs: dict[int, dict] = {}
    for folder, rec in records:
        k, n = rec["shard"]
        if n != count:
            raise _refuse(
                f"{folder} is shard {k}/{n}, {first_dir} is shard {first['shard'][0]}/{count}: "
                "these are parts of different splits"
            )
        if k in by_index:
            raise _refuse(f"shard {k}/{n} is given twice: {by_index[k]} and {folder}")
        by_index[k] = folder
        recs[k] = rec
        for what, why in (
            ("key", "targets, --variant, import folders or swaygen version"),
            ("sources", "source files"),
            ("split", "source files"),
        ):
            if rec[what] != first[what]:
                raise _refuse(
                    f"{folder} and {first_dir} are shards of different builds (their {why} differ)",
                    "build every shard from the same checkout with the same options",
                )
        if (rec["validation"] is None) != (first["validation"] is None):
            done, not_done = (folder, first_dir) if rec["validation"] else (first_dir, folder)
            raise _refuse(
                f"{done} was validated and {not_done} was not (--no-validate, or its "
                "validation did not finish)",
                "build every shard alike",
            )
        if rec["validation"] and rec["validation"]["options"] != first["validation"]["options"]:
            raise _refuse(f"{folder} and {first_dir} were validated with different options")
    missing = sorted(set(range(1, count + 1)) - set(by_index))
    if missing:
        raise _refuse(
            f"shard(s) {', '.join(f'{k}/{count}' for k in missing)} missing: "
            f"{len(by_index)} of {count} given"
        )

    # every variant in exactly one shard
    all_variants = {e: v["all"] for e, v in first["variants"].items()}
    holder: dict[tuple[str, str], int] = {}
    for k in sorted(by_index):
        for effect, v in recs[k]["variants"].items():
            if v["all"] != all_variants.get(effect):
                raise _refuse(f"{by_index[k]} and {first_dir} split different variants")
            for name in v["own"]:
                if (effect, name) in holder:
                    raise _refuse(
                        f"variant {name} is in shard {holder[effect, name]} and shard {k}: the "
                        "shards overlap"
                    )
                holder[effect, name] = k
    lost = [n for e, names in all_variants.items() for n in names if (e, n) not in holder]
    if lost:
        raise _refuse(f"{len(lost)} variant(s) are in no shard, e.g. {lost[0]}")

    out_dir = Path(out_dir)
    if out_dir.is_symlink():  # the merged folder is renamed into place: it would replace the link
        raise _refuse(
            f"{out_dir} is a symlink (to {os.readlink(out_dir)}): merge writes a fresh folder "
            "in its place",
            "name the folder itself with -o, or remove the link",
        )
    if out_dir.exists() and (not out_dir.is_dir() or any(out_dir.iterdir())):
        raise _refuse(
            f"{out_dir} exists and is not an empty folder",
            "merge writes a fresh folder: remove it or name another",
        )
    for folder in by_index.values():
        if not (folder / CACHE_FILE).is_file():
            raise _refuse(
                f"{folder} has no {CACHE_FILE} (built with --no-cache?): merge writes the "
                "cache a full build writes, from the shards'",
                "build the shards without --no-cache",
            )
    shard_caches = {k: _read_json(by_index[k] / CACHE_FILE) for k in by_index}
    built = {k: _written(shard_caches[k]) for k in by_index}  # rel path -> digest, as built

    # the files of every effect folder, and each effect's complete manifest
    files: dict[str, bytes] = {}  # path relative to out_dir -> content
    manifests: dict[str, dict] = {}
    split_parts: dict[str, set[int]] = {}  # split job -> the shards with a part of it
    for effect, names in all_variants.items():
        parts = []
        for k in sorted({holder[effect, n] for n in names}):  # none: --variant left none
            folder = by_index[k] / effect
            manifest = _read_json(folder / MANIFEST)
            _as_built(folder / MANIFEST, f"{effect}/{MANIFEST}", built[k], k, count)
            parts.append(manifest)
            for job in _split_jobs(manifest):
                split_parts.setdefault(job, set()).add(k)
            for name in sorted(_named(manifest)):
                rel = f"{effect}/{name}"
                data = _as_built(folder / name, rel, built[k], k, count)
                if files.setdefault(rel, data) != data:
                    raise _refuse(f"{rel} differs between the shards: they built different sources")
        if parts:
            manifests[effect] = _merged_manifest(parts, names)

    # the cache and the manifests' owner: the sources as a build into out_dir names them
    cache = BuildCache(out_dir)
    for path, source_effects in sorted(first["sources"].items()):
        if not os.path.lexists(path):
            raise _refuse(
                f"{path} (a source of the shards) does not exist here",
                "run the merge in the checkout the shards were built from: the cache and the "
                "manifests name each source by its path",
            )
        owner = source_id(Path(path), out_dir)
        deps = [
            shard_caches[k].get("sources", {}).get(recs[k]["source_ids"][path], {})
            for k in sorted(by_index)
        ]
        if any("deps" not in d or d["deps"] != deps[0]["deps"] for d in deps):
            raise _refuse(f"the shards' caches disagree on {path}", "rebuild the shards")
        effects = [e for e in source_effects if all_variants.get(e)]
        outputs = {}
        for effect in effects:
            manifests[effect]["owner"] = owner
            files[f"{effect}/{MANIFEST}"] = (json.dumps(manifests[effect], indent=2) + "\n").encode(
                "utf-8"
            )
            for name in sorted(_named(manifests[effect]) | {MANIFEST}):
                outputs[f"{effect}/{name}"] = sha256(files[f"{effect}/{name}"])
        cache.record(owner, first["key"], deps[0]["deps"], effects, outputs)

    # validation: the shards' passed jobs, and a split job passed where every part did
    if first["validation"] is not None:
        for k in sorted(by_index):
            cache.validated.update(shard_caches[k].get("validated", {}))
        for job, holders in split_parts.items():
            found = [recs[k]["validation"]["split_jobs"].get(job) for k in sorted(holders)]
            # every part passed, under one key (shards on machines with other validators, or
            # other validator files, have other keys: a later build validates that job again)
            if all(f and f["ok"] for f in found) and len({f["key"] for f in found}) == 1:
                if found[0]["key"] is not None:
                    cache.validated[found[0]["key"]] = True

    parent = out_dir.absolute().parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise _refuse(f"cannot write {out_dir}: {exc.strerror or exc}") from None
    # Merges into one folder take turns (a build of it, before it exists, locks the parent
    # too), so a stage folder found while holding the lock is what a killed merge left.
    with folder_lock(parent) as locked:
        # (without the lock a stage may be a running merge's: it stays)
        for stale in parent.glob(f".{glob.escape(out_dir.name)}.merge-*") if locked else ():
            if stale.is_dir() and not stale.is_symlink():
                shutil.rmtree(stale, ignore_errors=True)
        result = _write_merged(files, manifests, cache, out_dir, parent)
    return MergeResult(
        effects=len(manifests),
        variants=len(holder),
        files=len(files) + len(result.written),
        validated=first["validation"] is not None,
    )


def _write_merged(files: dict[str, bytes], manifests, cache, out_dir: Path, parent: Path):
    """Stage the merged folder beside `out_dir` and rename it into place: a failure (or a kill,
    whose stage the next merge removes) leaves no half-written `out_dir`."""
    try:
        stage = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.merge-", dir=parent))
    except OSError as exc:
        raise _refuse(f"cannot write {out_dir}: {exc.strerror or exc}") from None
    try:
        for rel, data in sorted(files.items()):
            path = stage / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(data)
        result = BuildResult(manifests=[(stage / e / MANIFEST, m) for e, m in manifests.items()])
        cache.path = stage / CACHE_FILE
        write_engine_files(stage, result, True, False, cache)  # records them in the cache
        cache.save()
        _match_modes(stage)
        with contextlib.suppress(FileNotFoundError):
            out_dir.rmdir()  # empty (checked above)
        os.replace(stage, out_dir)
    except BaseException as exc:
        shutil.rmtree(stage, ignore_errors=True)
        if isinstance(exc, OSError):
            raise _refuse(f"cannot write {out_dir}: {exc.strerror or exc}") from None
        raise
    return result


def _written(cache: dict) -> dict[str, str]:
    """What a shard's cache records it wrote: path relative to its folder -> sha256."""
    sources = cache.get("sources")
    written: dict[str, str] = {}
    for entry in sources.values() if isinstance(sources, dict) else ():
        outputs = entry.get("outputs") if isinstance(entry, dict) else None
        written.update(outputs if isinstance(outputs, dict) else {})
    return written


def _as_built(path: Path, rel: str, built: dict[str, str], k: int, count: int) -> bytes:
    """A shard's file, as its build wrote it: one edited (or replaced) since would be copied
    into the merge, and recorded in its cache as fresh output, so it is refused."""
    data = _read_bytes(path)
    if built.get(rel) != sha256(data):
        raise _refuse(
            f"{path} is not the file shard {k}/{count}'s build wrote (changed since, or not "
            "in its cache)",
            "build that shard again",
        )
    return data


def _read_bytes(path: Path) -> bytes:
    try:
        return path.read_bytes()
    except OSError as exc:
        raise _refuse(
            f"cannot read {path}: {exc.strerror or exc}", "is this shard's output complete?"
        ) from None


def _read_json(path: Path) -> dict:
    try:
        data = read_json(path)
    except (OSError, ValueError) as exc:
        raise _refuse(f"cannot read {path}: {getattr(exc, 'strerror', None) or exc}") from None
    if not isinstance(data, dict):
        raise _refuse(f"{path} is not a JSON object")
    return data


def _split_jobs(manifest: dict) -> set[str]:
    """The split validation jobs (`job_id`) a shard's manifest names."""
    jobs = set()
    for v in manifest["variants"]:
        for target, files in v["files"].items():
            if target in v.get("keywords", {}) and REGISTRY[target].validates_keyword_parts:
                names = files.values() if isinstance(files, dict) else [files]
                jobs.add(job_id(target, [f"{manifest['effect']}/{n}" for n in names]))
    return jobs


def _named(manifest: dict) -> set[str]:
    return manifest_files(manifest) - {"manifest.json"}


def _merged_manifest(parts: list[dict], order: list[str]) -> dict:
    """One effect's manifest from its shards' (each lists its own variants): the variants in
    effect order; `clip_space` and `shaders` name every target some shard built (a target
    may leave a shard's variants out: over a resource limit). `owner` is set by the caller."""
    per_shard = {"clip_space", "shaders", "variants", "owner"}
    common = {k: v for k, v in parts[0].items() if k not in per_shard}
    if any({k: v for k, v in m.items() if k not in per_shard} != common for m in parts[1:]):
        raise _refuse(
            f"the shards' manifests of effect {parts[0].get('effect')} disagree: they built "
            "different sources"
        )
    merged = dict(parts[0])
    for key in ("clip_space", "shaders"):
        both = {t: v for m in parts for t, v in m.get(key, {}).items()}
        merged[key] = {t: both[t] for t in TARGET_NAMES if t in both}
    variants = {v["name"]: v for m in parts for v in m["variants"]}
    merged["variants"] = [variants[n] for n in order if n in variants]
    return merged


def _match_modes(stage: Path) -> None:
    """The stage folder gets mkdtemp's 0700: give it the mode a build's folder gets."""
    umask = os.umask(0)
    os.umask(umask)
    stage.chmod(0o777 & ~umask)
