"""Every kind of bad input gets a located diagnostic, exit code 2 and no output.

Each tests/bad/NAME.sway has the exact diagnostics in tests/bad/NAME.expected (what `swaygen
build` prints to stderr). To accept a deliberate change of wording:
    SWAYGEN_UPDATE_GOLDEN=1 pytest tests/test_bad_inputs.py
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from click.testing import CliRunner

from swaygen.cli import main

ROOT = Path(__file__).resolve().parent.parent
BAD = Path(__file__).resolve().parent / "bad"
HELPERS = {"cycle_b.sway"}  # imported by another case, not a case itself
CASES = sorted(p.name for p in BAD.glob("*.sway") if p.name not in HELPERS)


@pytest.mark.parametrize("name", CASES)
def test_bad_input_is_reported_exactly_and_writes_nothing(name, tmp_path, monkeypatch):
    monkeypatch.chdir(ROOT)
    out = tmp_path / "out"
    source = (BAD / name).relative_to(ROOT)
    result = CliRunner().invoke(main, ["build", str(source), "-o", str(out), "--no-validate"])
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output and "internal error" not in result.output
    diagnostics = result.stderr.replace(f"1 source(s) failed: {source.as_posix()}\n", "")
    expected = BAD / name.replace(".sway", ".expected")
    if os.environ.get("SWAYGEN_UPDATE_GOLDEN") == "1":
        expected.write_text(diagnostics, encoding="utf-8")
    assert diagnostics == expected.read_text(encoding="utf-8")
    assert diagnostics.startswith(f"{source.as_posix()}:") or "cycle" in name
    assert not any(p.is_file() and p.suffix != ".json" for p in out.rglob("*"))


def test_a_bad_file_does_not_stop_the_others_and_keeps_its_old_output(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    spec = tmp_path / "spec"
    spec.mkdir()
    (spec / "a.sway").write_text("effect a { displace = world * 0.1 }\n")
    (spec / "b.sway").write_text("effect b { displace = world * 0.2 }\n")
    assert CliRunner().invoke(main, ["build", "--no-validate"]).exit_code == 0
    before = {p: p.read_bytes() for p in (tmp_path / "out" / "b").iterdir()}
    (spec / "a.sway").write_text("effect a { displace = world * 0.3 }\n")
    (spec / "b.sway").write_text("effect b { displace = world * }\n")
    result = CliRunner().invoke(main, ["build", "--no-validate"])
    assert result.exit_code == 2
    assert "1 source(s) failed: spec/b.sway" in result.stderr
    assert b"0.3" in (tmp_path / "out" / "a" / "a_discard.wgsl").read_bytes()
    assert {p: p.read_bytes() for p in (tmp_path / "out" / "b").iterdir()} == before
