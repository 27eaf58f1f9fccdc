"""The calibrated blade terms on issue 24's game reference (bench/physics/game.py: the blade's
weight, quadratic drag, friction 0.3), with each material's stiffness refitted once for all its
scenarios (bench/physics/game_report.material_stiffness). The figures are those
`python -m bench.physics --game` prints (docs/calibration.md); runs are simulated on first use
and cached in bench/physics/.cache."""

from __future__ import annotations

import numpy as np
import pytest

from bench.physics import game
from bench.physics import game_report as G
from bench.physics.game_fit import gravity_stiffness


@pytest.fixture(scope="module")
def stiffness() -> dict[float, float]:
    return G.material_stiffness()


def residuals(name: str, stiffness: dict[float, float]) -> list[float]:
    scores = G.blade_scores(name, stiffness)
    return [scores[s]["residual"] for s in game.SCENARIOS[name].s]


def test_each_materials_stiffness_is_its_blade_softened_by_its_weight(stiffness):
    """Fitted over the gust and the shot, every material that stands under its weight (s >= 0.5
    at 0.5 m) gets s (1 - gamma / 7.837), Greenhill's column law, within 0.02."""
    for s in (0.5, 1.0, 2.0, 4.0, 8.0):
        assert stiffness[s] == pytest.approx(gravity_stiffness(s), abs=0.02)
    assert stiffness[1.0] == pytest.approx(0.664, abs=0.002)
    assert gravity_stiffness(0.2) < 0  # a 0.5 m blade of s = 0.2 buckles under its weight


def test_wind_and_shot_meet_the_issues_bounds_where_the_blade_stands(stiffness):
    wind = residuals("wind_gust", stiffness)  # s = 0.1, 0.2, 0.5, 1, 2, 4, 8
    assert wind[2:] == pytest.approx([0.048, 0.034, 0.012, 0.006, 0.002], abs=0.002)
    assert max(wind[2:]) <= 0.05
    # below s = 0.35 the blade droops under its weight: nothing upright bend_blade makes is it
    assert wind[:2] == pytest.approx([0.818, 0.727], abs=0.005)
    assert min(G.bend_floor("wind_gust")[s] for s in (0.1, 0.2)) > 0.5
    shot = residuals("shot_gravity", stiffness)  # s = 0.5, 1, 2, 4
    assert shot == pytest.approx([0.026, 0.030, 0.030, 0.029], abs=0.002)
    assert max(shot) <= 0.08


def test_the_wind_filter_gives_a_step_its_rise_and_overshoot(stiffness):
    scores = G.blade_scores("wind_step", stiffness)
    assert scores[1.0]["residual"] == pytest.approx(0.041, abs=0.002)
    ref = game.step_figures(scores[1.0]["t"], scores[1.0]["ref"][:, 0])
    term = game.step_figures(scores[1.0]["t"], scores[1.0]["term"][:, 0])
    assert term["rise"] == pytest.approx(ref["rise"], abs=0.05)  # 0.228 s against 0.182 s
    assert 0.05 < term["overshoot"] < ref["overshoot"]  # 11 % against 26 %
    unfiltered = G.blade_scores("wind_step", None)
    assert game.step_figures(unfiltered[1.0]["t"], unfiltered[1.0]["term"][:, 0])["rise"] == 0


def test_touch_is_bounded_by_what_bend_blade_can_shape(stiffness):
    """The pass-by at s = 1 and 2 is within 13 %; walking through and running are not within
    the issue's 12 %: a trampled blade's tip reaches 0.85 of its length sideways, bend_blade's
    0.62, so even the best tip path through the bend (bend_floor) leaves 14-16 % walking
    through, at every stiffness."""
    assert residuals("pass_by", stiffness) == pytest.approx([0.195, 0.129, 0.111, 0.205], abs=0.003)
    assert residuals("walk_through", stiffness) == pytest.approx(
        [0.201, 0.165, 0.162, 0.180], abs=0.003
    )
    assert residuals("running", stiffness) == pytest.approx([0.365, 0.272, 0.201, 0.145], abs=0.003)
    floor = G.bend_floor("walk_through")
    assert min(floor.values()) > 0.14
    # before the refit (the term's stiffness = s, its old constants): 32.9 / 48.8 / 36.6 % at s = 1


def test_a_body_above_the_tips_moves_no_grass_and_lengths_are_kept(stiffness):
    rows = G.above_rows()
    assert len(rows) == 2 and all("moves the tip 0 mm" in r for r in rows)
    worst = max(
        abs(v["length"])
        for n in ("pass_by", "walk_through", "running", "wind_gust", "shot_gravity")
        for v in G.blade_scores(n, stiffness).values()
    )
    assert worst < 0.01
    # blades 0.5x-2x the material's length, each reading its own (blade_length_at)
    changes = [float(r.split("length change ")[1].split(" %")[0]) for r in G.length_rows(3.658)]
    assert len(changes) == len(game.LENGTHS) and np.abs(changes).max() <= 2.0
