"""Variant axes: the alpha modes, the quality tiers and the loop-size axes (players, shots, user
axes)."""

from __future__ import annotations

import math

from swaygen.diagnostics import did_you_mean
from swaygen.front import ast
from swaygen.ir.effect import ALPHA_MODES, QUALITY_TIERS
from swaygen.ir.report import Report

MAX_AXIS_SIZE = 64  # loop bounds beyond this are a mistake, not an effect
MAX_VARIANTS = 256  # per effect: each is a set of files and validator runs


def check_axes(
    eff: ast.EffectDef, report: Report
) -> tuple[list[str], dict[str, list[int]], list[str]]:
    """The effect's alpha modes (default: both), integer axes (a missing one: [1]) and quality
    tiers (default: `full` only, every term as written)."""
    alpha: list[str] | None = None
    axes: dict[str, list[int]] = {}
    quality: list[str] | None = None
    for ax in eff.axes:
        if ax.name == "quality":
            if quality is not None:
                report.err("variant axis `quality` is defined twice", ax.span)
                continue
            quality = _tiers(ax, report)
            continue
        if ax.name == "alpha" and alpha is None and "alpha" not in axes:
            alpha = []
            for v in ax.values:
                if v not in ALPHA_MODES:
                    report.err(
                        f"unknown alpha mode `{v}`",
                        ax.span,
                        did_you_mean(str(v), set(ALPHA_MODES)) or "alpha modes: discard, blend",
                    )
                elif v in alpha:
                    report.err(f"alpha mode `{v}` listed twice", ax.span)
                else:
                    alpha.append(v)
            continue
        if ax.name in axes or ax.name == "alpha":
            report.err(f"variant axis `{ax.name}` is defined twice", ax.span)
            continue
        same = next((a for a in axes if a.upper() == ax.name.upper()), None)
        if same is None and ax.name.upper() in ("ALPHA", "QUALITY"):
            same = ax.name.lower()
        if same is not None:
            # Unity's keywords are the upper-cased names (SWAY_PLAYERS_2), and the variants'
            # files would differ only in case, which a Windows or macOS disk doesn't keep apart
            report.err(
                f"variant axes `{same}` and `{ax.name}` differ only in case",
                ax.span,
                f"both would be Unity's keywords SWAY_{ax.name.upper()}_<size>; rename one",
            )  # still declared below: its uses are not reported again
        sizes: list[int] = []
        for v in ax.values:
            if not isinstance(v, int):
                report.err(f"axis `{ax.name}` takes loop sizes (integers), not `{v}`", ax.span)
            elif not 1 <= v <= MAX_AXIS_SIZE:
                report.err(
                    f"axis `{ax.name}` size {v} is out of range",
                    ax.span,
                    f"sizes must be between 1 and {MAX_AXIS_SIZE}",
                )
            elif v in sizes:
                report.err(f"size {v} listed twice on axis `{ax.name}`", ax.span)
            else:
                sizes.append(v)
        axes[ax.name] = sizes or [1]
    quality = quality or ["full"]
    count = len(alpha or ALPHA_MODES) * len(quality) * math.prod(len(v) for v in axes.values())
    if count > MAX_VARIANTS:
        span = next((ax.span for ax in eff.axes), eff.span)
        report.err(
            f"{count} variants is too many (at most {MAX_VARIANTS} per effect)",
            span,
            "each variant is a set of shader files; trim the axis values",
        )
    return alpha or list(ALPHA_MODES), axes, quality


def _tiers(ax: ast.Axis, report: Report) -> list[str]:
    """`quality: full, cheap`: the tiers, each known and listed once ([full] if none is)."""
    tiers: list[str] = []
    for v in ax.values:
        if v not in QUALITY_TIERS:
            report.err(
                f"unknown quality tier `{v}`",
                ax.span,
                did_you_mean(str(v), set(QUALITY_TIERS))
                or "quality tiers: " + ", ".join(QUALITY_TIERS),
            )
        elif v in tiers:
            report.err(f"quality tier `{v}` listed twice", ax.span)
        else:
            tiers.append(v)
    return tiers or ["full"]
