"""Each variant's static cost (swaygen.validate.cost), computed while a source is compiled so
the manifest carries it, and cached with the source's build-cache entry (an unchanged source
reuses its manifest, costs included). Variants whose HLSL text is the same are counted once.
A variant with a field is counted too: its vertex and fragment stages, reading the field's
texture (the pass's own cost is not in these figures).

Where the compilers are missing, the variants carry no cost (validation reports the missing
tools); a text that does not compile carries none either (validation reports why), nor one
whose compile found no writable temporary folder (the build's own writes then report it)."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

from swaygen.compiler import CompiledEffect, compile_effect
from swaygen.targets import REGISTRY
from swaygen.targets.field_pass import no_field_pass
from swaygen.validate.model import ValidatorUnavailable


def hlsl_texts(ce: CompiledEffect) -> dict[str, str]:
    """Variant name -> its standalone HLSL module (emitted for the cost alone where the build
    leaves the hlsl target out)."""
    texts = {cv.name: cv.files["hlsl"]["module"][1] for cv in ce.variants if "hlsl" in cv.files}
    # a variant hlsl leaves out for its field (were hlsl to generate no pass): counted too
    fieldless = no_field_pass(ce.effect, REGISTRY["hlsl"])
    missing = [
        cv.name
        for cv in ce.variants
        if cv.name not in texts and cv.omitted.get("hlsl") in (None, fieldless)
    ]
    if missing:
        extra = compile_effect(ce.effect, ["hlsl"], None, missing, field_passes=False)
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
        except OSError:  # no temporary folder (disk full): the build's write reports it
            return None

    with ThreadPoolExecutor(max_workers=4) as pool:
        figures = dict(zip(distinct, pool.map(one, distinct), strict=True))
    for ce, texts in zip(effects, per_effect, strict=True):
        ce.costs = {name: figures[text] for name, text in texts.items() if figures[text]}
