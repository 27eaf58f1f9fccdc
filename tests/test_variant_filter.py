"""`--variant` and `-t` on every command that takes them: a filter that selects no variant is
the same error everywhere (exit 2, nothing written), saying why with what the effect has; a
mistyped target or axis gets a did-you-mean. Nothing here opens a GPU: the errors come first."""

from __future__ import annotations

import pytest
from click.testing import CliRunner
from test_preview import BUSH

from swaygen.compiler import check_file
from swaygen.targets import TARGET_NAMES
from swaygen.variant_filter import no_match, select_variants

NAMES = "bush_discard_p1, bush_discard_p4, bush_blend_p1, bush_blend_p4"


def _run(tmp_path, monkeypatch, command: str, *args: str):
    from swaygen.cli import main

    monkeypatch.chdir(tmp_path)
    (tmp_path / "bush.sway").write_text(BUSH)
    extra = {
        "build": ["-o", "out", "--no-validate"],
        "preview": ["-o", "bush.gif", "--frames", "1", "--size", "16x16"],
    }.get(command, [])
    return CliRunner().invoke(main, [command, "bush.sway", *extra, *args])


COMMANDS = ["build", "verify", "preview", "explain"]


@pytest.mark.parametrize("command", COMMANDS)
@pytest.mark.parametrize(
    ("variant", "message"),
    [
        (
            "nomatch*",
            f"error: no variant matches `--variant nomatch*`\n  = hint: variants: {NAMES}\n",
        ),
        (
            "bush_discrd_p4",
            "error: no variant matches `--variant bush_discrd_p4`\n"
            f"  = hint: did you mean `bush_discard_p4`? variants: {NAMES}\n",
        ),
        (
            "plyers=4",
            "error: unknown variant axis `plyers` in `--variant plyers=4`\n"
            "  = hint: did you mean `players`? axes: alpha, players\n",
        ),
        (
            "players=3",
            "error: no variant has players=3 (`--variant players=3`)\n  = hint: players: 1, 4\n",
        ),
        (
            "alpha=blnd,players=4",
            "error: no variant has alpha=blnd (`--variant alpha=blnd,players=4`)\n"
            "  = hint: did you mean `blend`? alpha: discard, blend\n",
        ),
    ],
    ids=["glob", "name typo", "axis typo", "missing size", "alpha typo"],
)
def test_a_filter_that_selects_nothing_is_one_error_on_every_command(
    tmp_path, monkeypatch, command, variant, message
):
    result = _run(tmp_path, monkeypatch, command, "--variant", variant)
    assert result.exit_code == 2, result.output
    # (verify's one note first: three is not run by it)
    errors = [line for line in result.output.splitlines(True) if not line.startswith("note: ")]
    assert "".join(errors) == message
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bush.sway"]  # nothing written


@pytest.mark.parametrize("command", ["build", "verify"])
def test_a_mistyped_target_gets_a_did_you_mean(tmp_path, monkeypatch, command):
    result = _run(tmp_path, monkeypatch, command, "-t", "wgls")
    assert result.exit_code == 2, result.output
    assert result.output.splitlines()[-1] == (
        "Error: Invalid value for '-t' / '--target': unknown target `wgls`; did you mean "
        f"`wgsl`? targets: {', '.join(TARGET_NAMES)}"
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bush.sway"]


def test_explain_shows_the_variants_a_filter_selects(tmp_path, monkeypatch):
    result = _run(tmp_path, monkeypatch, "explain", "--variant", "players=4")
    assert result.exit_code == 0, result.output
    shown = [line for line in result.output.splitlines() if line.startswith("variant bush")]
    assert shown == ["variant bush_discard_p4:", "variant bush_blend_p4:"]


def test_an_axis_term_matches_only_effects_with_that_axis(tmp_path):
    """`players=0` once matched every variant of an effect without players (its size 0), so
    a mistyped axis (`plyers=0`) selected everything; now a term needs its axis."""
    src = tmp_path / "two.sway"
    src.write_text(BUSH + "effect calm { displace = world * 0.0 }\n")
    bush, calm = check_file(src)
    assert [v.name for v in select_variants(bush.variants(), "players=4")] == [
        "bush_discard_p4",
        "bush_blend_p4",
    ]
    assert select_variants(calm.variants(), "players=0") == []
    assert select_variants(bush.variants(), "plyers=0") == []
    # over both effects: the axes and sizes of all of them
    d = no_match("players=2", [bush, calm])
    assert (d.message, d.hint) == (
        "no variant has players=2 (`--variant players=2`)",
        "players: 1, 4",
    )
    d = no_match("shots=2", [bush, calm])
    assert (d.message, d.hint) == (
        "unknown variant axis `shots` in `--variant shots=2`",
        "axes: alpha, players",
    )


def test_a_long_list_of_names_is_cut(tmp_path):
    src = tmp_path / "many.sway"
    sizes = ", ".join(str(n) for n in range(1, 11))
    src.write_text(BUSH.replace("players: 1, 4", f"players: {sizes}"))
    (bush,) = check_file(src)
    d = no_match("zz*", [bush])
    assert d.hint == (
        "variants: "
        + ", ".join(f"bush_discard_p{n}" for n in range(1, 11))
        + ", bush_blend_p1, bush_blend_p2 and 8 more"
    )
