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
    assert stiffness[1.0] == pytest.approx(0.661, abs=0.002)
    assert gravity_stiffness(0.2) < 0  # a 0.5 m blade of s = 0.2 buckles under its weight


def test_wind_and_shot_meet_the_issues_bounds_where_the_blade_stands(stiffness):
    wind = residuals("wind_gust", stiffness)  # s = 0.1, 0.2, 0.5, 1, 2, 4, 8
    assert wind[2:] == pytest.approx([0.015, 0.015, 0.004, 0.004, 0.001], abs=0.002)
    assert max(wind[2:]) <= 0.05
    # below s = 0.35 the blade droops under its weight: the term does not follow it
    assert wind[:2] == pytest.approx([0.817, 0.725], abs=0.005)
    shot = residuals("shot_gravity", stiffness)  # s = 0.5, 1, 2, 4
    assert shot == pytest.approx([0.027, 0.028, 0.030, 0.029], abs=0.002)
    assert max(shot) <= 0.08


def test_the_wind_filter_gives_a_step_its_rise_and_overshoot(stiffness):
    scores = G.blade_scores("wind_step", stiffness)
    assert scores[1.0]["residual"] == pytest.approx(0.015, abs=0.002)
    ref = game.step_figures(scores[1.0]["t"], scores[1.0]["ref"][:, 0])
    term = game.step_figures(scores[1.0]["t"], scores[1.0]["term"][:, 0])
    assert term["rise"] == pytest.approx(ref["rise"], abs=0.02)  # 0.195 s against 0.182 s
    assert term["overshoot"] == pytest.approx(ref["overshoot"], abs=0.06)  # 21 % against 26 %
    unfiltered = G.blade_scores("wind_step", None)
    assert game.step_figures(unfiltered[1.0]["t"], unfiltered[1.0]["term"][:, 0])["rise"] == 0


def test_touch_follows_walking_through_and_is_short_of_the_bound_elsewhere(stiffness):
    """Walking through is within 6 % for s = 1 .. 4 (14 % at s = 0.5), the pass-by within 12.2 %
    for s = 0.5 .. 2; a stiff blade's pass-by (s = 4) and running at s <= 2 are over the issue's
    12 %. It is the term, not the bend: the best tip path through bend_blade's shape
    (bend_floor) is within 0.9 % for both walks at every s."""
    assert residuals("pass_by", stiffness) == pytest.approx([0.109, 0.118, 0.122, 0.207], abs=0.003)
    assert residuals("walk_through", stiffness) == pytest.approx(
        [0.142, 0.058, 0.045, 0.050], abs=0.003
    )
    assert residuals("running", stiffness) == pytest.approx([0.248, 0.168, 0.131, 0.117], abs=0.003)
    for name in ("pass_by", "walk_through"):
        assert max(G.bend_floor(name).values()) < 0.01
    # before the refit (the term's stiffness = s, its old constants, the series bend):
    # 32.9 / 48.8 / 36.6 % at s = 1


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
