"""Golden snapshots of the thesis presets per target (like naga's tests/out/<target>/).

A change to emitted code shows up here as a diff to review. To accept it:
    SWAYGEN_UPDATE_GOLDEN=1 pytest tests/test_golden.py
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from swaygen.compiler import compile_file

ROOT = Path(__file__).resolve().parent.parent
GOLDEN = Path(__file__).resolve().parent / "golden"
CASES = [
    ("spec/thesis/wind.sway", "wind_discard"),
    ("spec/thesis/wind.sway", "wind_blend"),
    ("spec/thesis/touch.sway", "touch_discard_p1"),
    ("spec/thesis/touch.sway", "touch_blend_p4"),
    ("spec/thesis/shot.sway", "shot_discard_s2"),
]


@pytest.mark.parametrize(("spec", "variant"), CASES)
def test_emitted_code_matches_golden(spec, variant, monkeypatch):
    monkeypatch.chdir(ROOT)  # the banner names the source as given: keep it relative
    (ce,) = compile_file(spec, variant_filter=variant)
    (cv,) = ce.variants
    update = os.environ.get("SWAYGEN_UPDATE_GOLDEN") == "1"
    for target, stages in cv.files.items():
        for fname, text in stages.values():
            golden = GOLDEN / target / fname
            if update:
                golden.parent.mkdir(parents=True, exist_ok=True)
                golden.write_text(text, encoding="utf-8")
            assert golden.is_file(), (
                f"missing golden file {golden}; run with SWAYGEN_UPDATE_GOLDEN=1"
            )
            assert text == golden.read_text(encoding="utf-8"), (
                f"{target}/{fname} differs from golden"
            )
