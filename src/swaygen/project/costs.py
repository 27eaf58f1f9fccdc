"""Each variant's static cost (swaygen.validate.cost), computed while a source is compiled so
the manifest carries it, and cached with the source's build-cache entry (an unchanged source
reuses its manifest, costs included). Variants whose HLSL text is the same are counted once.

Where the compilers are missing, the variants carry no cost (validation reports the missing
tools); a text that does not compile carries none either (validation reports why)."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

from swaygen.compiler import CompiledEffect, compile_effect
from swaygen.validate.model import ValidatorUnavailable


def hlsl_texts(ce: CompiledEffect) -> dict[str, str]:
    """Variant name -> its standalone HLSL module (emitted for the cost alone where the build
    leaves the hlsl target out)."""
    texts = {cv.name: cv.files["hlsl"]["module"][1] for cv in ce.variants if "hlsl" in cv.files}
    missing = [cv.name for cv in ce.variants if cv.name not in texts and "hlsl" not in cv.omitted]
    if missing:
        extra = compile_effect(ce.effect, ["hlsl"], None, missing)
        texts |= {cv.name: cv.files["hlsl"]["module"][1] for cv in extra.variants if cv.files}
    return texts


def attach(effects: list[CompiledEffect]) -> None:
    """Set `ce.costs` (variant -> stage -> figures) on each effect."""
    from swaygen.validate import cost

    per_effect = [hlsl_texts(ce) for ce in effects]
    distinct = sorted({text for texts in per_effect for text in texts.values()})
    try:
        cost.tool_versions()
    except ValidatorUnavailable:
        return

    def one(text: str) -> dict | None:
        try:
            return {s: c.as_dict() for s, c in cost.program_cost(text).items()}
        except RuntimeError:
            return None

    with ThreadPoolExecutor(max_workers=4) as pool:
        figures = dict(zip(distinct, pool.map(one, distinct), strict=True))
    for ce, texts in zip(effects, per_effect, strict=True):
        ce.costs = {name: figures[text] for name, text in texts.items() if figures[text]}
