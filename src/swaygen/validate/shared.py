"""Each distinct text validated once: jobs that a validator would see the same (the same blind
texts, `texts.py`) are planned once, and the first job's checks are copied to the others with
their own file names (the lines and columns are the same by construction), so every file's
row and every finding's file, and so its `// from` source position, are right for each.

`texts.RUNS` counts, per validator name, the jobs it was given and the distinct ones it planned
(bench/validator_runs.py reports them).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from . import texts
from .plugin import Checks, Run, Validator, Work, _derived
from .texts import RUNS, folders_if_included, renamed, text_key


def plan_distinct(
    validator: Validator, work: list[Work], run: Run, syntax: Callable[[str], str]
) -> None:
    """validator.plan over the distinct jobs of `work`; `syntax(target)`: its files' comment
    syntax (`texts.SYNTAXES`)."""
    firsts: dict[str, Work] = {}
    copies: dict[int, list[tuple[int, dict[Path, Path]]]] = {}
    distinct: list[Work] = []
    for w in work:
        job = w.job
        if not texts.ENABLED:
            distinct.append(w)
            continue
        extra = [repr(job.part), *folders_if_included(w.texts, job.files)]
        key = text_key(job.target, w.texts, syntax(job.target), job.entries, extra)
        first = firsts.setdefault(key, w)
        if first is w:
            distinct.append(w)
        else:
            names = {Path(first.job.files[k]): Path(job.files[k]) for k in job.files}
            copies.setdefault(first.index, []).append((w.index, names))
    RUNS[validator.name, "given"] += len(work)
    RUNS[validator.name, "planned"] += len(distinct)
    validator.plan(distinct, CopyingRun(run, copies) if copies else run)


class CopyingRun(Run):
    """A Run whose slots (the same list as the run's) also yield each planned job's checks
    for the jobs that share its text, renamed."""

    def __init__(self, run: Run, copies: dict[int, list[tuple[int, dict[Path, Path]]]]):
        super().__init__(run.tmp, run.pool, run.slots)
        self.copies = copies

    def future(self, jobs: Sequence[int], future: Any) -> None:
        also = [index for j in jobs for index, _ in self.copies.get(j, ())]
        if not also:
            super().future(jobs, future)
            return
        super().future([*jobs, *also], _derived(future, self._with_copies))

    def _with_copies(self, checks: Checks) -> Checks:
        out = list(checks)
        for index, check in checks:
            for other, names in self.copies.get(index, ()):
                out.append((other, renamed(check, names)))
        return out
