"""`swaygen build --shard K/N` and `swaygen merge`: one build split across a CI matrix.

The split. Every variant of every source (after `--variant`) is one unit. They are ordered by
effect name, then in each effect's own order (the product of its axes), and dealt to the N
shards in a snake: 1..N, N..1, 1..N, ... So the split depends only on the sources' content,
never on the order they are named in or on the machine; shard sizes differ by one variant at
most, and since an effect's order grows its loop sizes along the last axis, the snake gives
each shard a like mix of small and large variants.

Effect-scoped files (Unity's `<effect>.shader`, URP's, three.js's module) serve every variant
of an effect: their text depends on all of them, so every shard that has a variant of the
effect renders and writes the whole file (the same bytes in every shard; merge checks that).
Their validation, which is most of a build's time (every keyword combination of every pass),
is split: a shard compiles the keyword combinations of its own variants only. A combination is
the part of the first variant (in effect order) whose keywords include its own (a pass that
does not use a keyword has fewer combinations); one that selects no variant is the part of
the shard holding the effect's first variant, its lead shard. Files that cannot be split by
keywords (three.js's, one check of all its chunks) are validated by the lead shard. The
per-effect manifest lists the shard's variants only; merge puts them back in effect order.
The Unity C# files (`swaygen-unity/`) are generated from every effect's complete manifest,
so shards do not write them: merge does, and compiles them.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from swaygen.bounded import read_json
from swaygen.project.fileio import write_if_changed
from swaygen.version import __version__

RECORD = ".swaygen-shard.json"
FORMAT = 1


def parse_shard(text: str) -> tuple[int, int]:
    """`K/N` (1 <= K <= N) -> (K, N); raises ValueError with the reason."""
    k, sep, n = text.partition("/")
    if not sep or not k.strip().isdigit() or not n.strip().isdigit():
        raise ValueError(f"`{text}` is not K/N (e.g. `--shard 2/4`: the second of four parts)")
    index, count = int(k), int(n)
    if count < 1:
        raise ValueError(f"`{text}`: N must be at least 1")
    if not 1 <= index <= count:
        raise ValueError(f"`{text}`: K counts from 1 to N ({count})")
    return index, count


@dataclass(frozen=True)
class KeywordPart:
    """Which keyword combinations of an effect-scoped file a shard validates (see the module
    docstring). `variants`: every variant's keyword set, in effect order; `mine`: the positions
    of this shard's variants."""

    variants: tuple[frozenset[str], ...]
    mine: frozenset[int]

    def covers(self, words: Iterable[str]) -> bool:
        """Whether the combination with these (swaygen) keywords is this shard's to compile.
        A keyword no variant has (a material feature, as Unity's `_SWAY_NORMALMAP`) does not
        decide: the combination goes with the variant of its other keywords."""
        named = frozenset().union(*self.variants)
        own = {w for w in words if w in named}
        for i, kw in enumerate(self.variants):
            if own <= kw:
                return i in self.mine
        return 0 in self.mine  # selects no variant: the lead shard's


@dataclass
class ShardPlan:
    """Shard `index` of `count`: the whole split and this shard's part of it."""

    index: int
    count: int
    variants: dict[str, list[str]]  # effect -> every variant of the build, in effect order
    own: dict[str, list[str]]  # effect -> this shard's variants, in effect order
    keywords: dict[str, dict[str, tuple[frozenset[str], ...]]] = field(default_factory=dict)
    digest: str = ""  # of the whole split: every shard of one build has the same
    out_dir: Path = Path()  # the shard's output folder (its record is written there)

    def lead(self, effect: str) -> bool:
        """This shard holds the effect's first variant (it validates the unsplittable files)."""
        return bool(self.own.get(effect)) and self.own[effect][0] == self.variants[effect][0]

    def part(self, effect: str, target: str) -> KeywordPart | None:
        """The keyword part of `target`'s file of `effect` (None: the target is not split)."""
        sets = self.keywords.get(effect, {}).get(target)
        if sets is None:
            return None
        mine = set(self.own.get(effect, ()))
        return KeywordPart(
            sets, frozenset(i for i, v in enumerate(self.variants[effect]) if v in mine)
        )


def split(effects: list[tuple[object, list[object]]], index: int, count: int) -> ShardPlan:
    """The split of `effects` ((EffectIR, its selected variants) of every source) into
    `count` parts, and part `index` of it (1-based)."""
    from swaygen.targets import REGISTRY

    ordered = sorted(effects, key=lambda ev: ev[0].name)
    variants: dict[str, list[str]] = {}
    own: dict[str, list[str]] = {}
    keywords: dict[str, dict[str, tuple[frozenset[str], ...]]] = {}
    deal = []
    position = 0
    for effect, selected in ordered:
        names = variants.setdefault(effect.name, [])
        mine = own.setdefault(effect.name, [])
        for v in selected:
            turn, place = divmod(position, count)
            shard = place if turn % 2 == 0 else count - 1 - place  # the snake
            names.append(v.name)
            deal.append([effect.name, v.name, shard + 1])
            if shard + 1 == index:
                mine.append(v.name)
            position += 1
        keywords[effect.name] = {
            t.name: tuple(frozenset(t.variant_keywords(effect, v)) for v in selected)
            for t in REGISTRY
            if t.scope == "effect" and t.validates_keyword_parts
        }
    digest = hashlib.sha256(json.dumps([count, deal]).encode()).hexdigest()
    return ShardPlan(index, count, variants, own, keywords, digest)


# ---- the record each shard folder keeps ----


def write_record(
    out_dir: Path, plan: ShardPlan, key: str, sources: dict[str, tuple[str, list[str]]]
) -> None:
    """`sources`: absolute path -> (its id in this shard's cache, the names of its effects)."""
    data = {
        "format": FORMAT,
        "generator": f"swaygen {__version__}",
        "shard": [plan.index, plan.count],
        "split": plan.digest,
        "key": key,
        "sources": {path: effects for path, (_ident, effects) in sorted(sources.items())},
        "source_ids": {path: ident for path, (ident, _effects) in sorted(sources.items())},
        "variants": {e: {"all": plan.variants[e], "own": plan.own[e]} for e in plan.variants},
        "validation": None,
    }
    write_if_changed(out_dir / RECORD, _dump(data))


def job_id(target: str, files: Iterable[Path | str]) -> str:
    """A split job, the same in every shard: its target and files (`<effect>/<name>`)."""
    return target + ":" + ",".join(sorted("/".join(Path(f).parts[-2:]) for f in files))


def record_validation(out_dir: Path, options: dict[str, str], split_jobs: dict[str, dict]) -> None:
    """After the shard's validation: the options it ran with, and for each split job (`job_id`)
    the key the whole job has in a full build's cache (None: a file was unreadable) and
    whether this shard's part passed."""
    path = out_dir / RECORD
    try:
        data = read_json(path)
    except (OSError, ValueError):  # not written (the build reported why): merge refuses it
        return
    data["validation"] = {"options": dict(sorted(options.items())), "split_jobs": split_jobs}
    write_if_changed(path, _dump(data))


def _dump(data: dict) -> bytes:
    return (json.dumps(data, indent=1, sort_keys=True) + "\n").encode("utf-8")
