"""The shipped non-thesis specs behave as designed (checked on the IR; the execution tests
prove every target computes the IR)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from swaygen.compiler import check_file
from swaygen.ir.evaluate import evaluate
from swaygen.ir.specialize import specialize

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from bench.physics import terms as T  # noqa: E402


def _effect(spec: str, variant: str):
    (effect,) = check_file(ROOT / spec)
    v = next(v for v in effect.variants() if v.name == variant)
    return effect, specialize(effect, v)


def _vertices(world: np.ndarray, color) -> dict:
    n = len(world)
    return {
        "world": world,
        "position": world,
        "normal": np.zeros((n, 3)),
        "world_normal": np.tile([0.0, 0, 1], (n, 1)),  # a sheet facing +z
        "object_origin": np.zeros((n, 3)),
        "color": np.tile(np.asarray(color, float), (n, 1)),
        "uv": np.full((n, 2), 0.5),
    }


def test_cloth_is_pushed_by_a_shot_and_springs_back_to_rest():
    effect, node = _effect("spec/cloth.sway", "cloth_discard_s1")
    hit = np.array([[0.0, 1.0, 0.0, 2.0]])  # at the origin-ish, at t = 2 s
    push = np.array([[0.0, 0.0, 1.0, 1.0]])  # along +z
    base = {"stiffness": [0.6], "shot_radius": [0.7], "shot_damping": [3.0], "wind": [0, 0, 0, 0]}
    base |= {"hanging": [0.0], "hang": [1.0], "width": [1.0], "hit_size": [0.05]}
    base |= {"stretch": [5000.0], "damping": [1.0]}  # a flag on a pole: the damped spring
    vertex = _vertices(np.array([[0.0, 1.0, 0.1]]), [1, 0, 0, 0])  # loose, no flutter

    def z_at(t: float, shot=hit) -> float:
        u = {**base, "time": [t], "shot_position": shot, "shot_vector": push}
        return float(evaluate(node, u, vertex)[0, 2])

    assert z_at(1.9) == 0.0  # nothing before the hit
    assert z_at(2.0) == 0.0  # a hit gives velocity: no jump (no pop) at the moment it lands
    assert z_at(2.15) > 0.2  # pushed along the shot right after
    later = [abs(z_at(2.15 + k * 0.25)) for k in range(12)]
    assert max(later[4:]) < 0.5 * later[0]  # the swing dies out
    assert abs(z_at(5.0)) < 1e-3  # back at rest
    signs = {np.sign(z_at(2.0 + k * 0.05)) for k in range(40)}
    assert signs >= {-1.0, 1.0}  # it overshoots: a spring, not a snap back
    far = np.array([[5.0, 1.0, 0.0, 2.0]])
    assert z_at(2.0, shot=far) == 0.0  # a shot elsewhere leaves this vertex alone


def test_hanging_cloth_is_the_calibrated_cloth_mode():
    """hanging = 1 (the default): the hit is std's cloth_mode with the effect's params, added to
    the loose-weighted wind (no wind here), so a sheet hit at its centre swings as cloth_mode."""
    effect, node = _effect("spec/cloth.sway", "cloth_discard_s1")
    assert effect.uniform("hanging").default == 1
    probe = T.probe(
        "cloth_mode(shot_position, shot_vector, 0.05, time, loose, 1, 1, 5000, 1)", layout="thesis"
    )
    shot = {"shot_position": [[0.0, 0.5, 0.0, 2.0]], "shot_vector": [[0, 0, 1, 0.0125]]}
    u = {"stiffness": [0.6], "wind": [0, 0, 0, 0], "hanging": [1.0], "hang": [1.0]}
    u |= {"width": [1.0], "hit_size": [0.05], "stretch": [5000.0], "shot_radius": [0.7]}
    u |= {"damping": [1.0]}
    u |= {"shot_damping": [3.0], **shot}
    vertex = _vertices(np.array([[0.0, 0.5, 0.0], [0.3, 0.8, 0.0]]), [0.5, 0, 0, 0])
    vertex["color"][1, 0] = 0.2
    for t in (1.9, 2.05, 2.3, 3.0):
        d = evaluate(node, {**u, "time": [t]}, vertex)
        inputs = {"time": np.array([t]), "shot_position": np.array(shot["shot_position"])}
        inputs |= {"shot_vector": np.array(shot["shot_vector"])}
        want = T.displacement(probe, inputs, {}, vertex)[0]
        np.testing.assert_allclose(d, want, atol=1e-9)
        assert (t < 2) == (np.abs(d).max() == 0)  # nothing before the hit, then a push


def test_foliage_bends_away_from_a_player_and_ignores_far_ones():
    effect, node = _effect("spec/foliage.sway", "foliage_discard_p4")
    still = {
        "stiffness": [1.5],
        "touch_radius": [0.8],
        "gust_spread": [1.0],
        "gust_speed": [5.0],
        "time": [0.0],
    }
    still |= {"wind": [0.0, 0.0, 0.0, 0.0], "blade_length": [0.5]}
    players = np.full((4, 4), 100.0)
    players[2] = [0.0, 0.0, 0.0, 0.0]  # one player at the origin; the others far away
    movement = np.zeros((4, 4))
    blade = _vertices(np.array([[0.3, 0.5, 0.0], [3.0, 0.5, 0.0]]), [0, 0, 1, 0])  # bendable
    d = evaluate(node, {**still, "player_position": players, "player_movement": movement}, blade)
    assert d[0, 0] > 0.05 and d[0, 1] < -0.05  # near blade: pushed away (+x) and down
    np.testing.assert_allclose(d[1], 0.0, atol=1e-12)  # out of reach: untouched
    root = _vertices(np.array([[0.3, 0.5, 0.0]]), [0, 0, 0, 0])  # blue 0: the anchored root
    r = evaluate(node, {**still, "player_position": players, "player_movement": movement}, root)
    np.testing.assert_allclose(r, 0.0, atol=1e-12)


def test_foliage_gusts_vary_over_time_and_across_the_field():
    effect, node = _effect("spec/foliage.sway", "foliage_discard_p1")
    u = {
        "stiffness": [1.5],
        "touch_radius": [0.8],
        "gust_spread": [1.0],
        "gust_speed": [5.0],
        "blade_length": [0.5],
    }
    u |= {"wind": [0.1, 0.0, 0.0, 2.0], "player_position": [[100, 0, 100, 0]]}
    u |= {"player_movement": [[0, 0, 0, 0]]}
    field = _vertices(np.array([[x, 0.5, 0.0] for x in np.linspace(0, 40, 9)]), [0, 0.3, 1, 0])
    sway = np.array(
        [evaluate(node, {**u, "time": [t]}, field)[:, 0] for t in np.linspace(0, 10, 21)]
    )
    m = np.abs(sway).mean()  # a tip offset of 0.1 m / 1.5, times the gusts
    assert 0.02 < m < 0.1 / 1.5
    assert sway.std(axis=0).min() > 0.25 * m  # every plant moves over time
    assert sway.std(axis=1).min() > 0.05 * m  # and not in lockstep with its neighbours


def test_the_flag_never_comes_closer_to_its_pole_than_at_rest():
    """spec/cloth.sway's flag branch (hanging = 0, flag_mode about the pivot's vertical axis):
    for wind strength 0 to 1 from 8 directions, no vertex of a 1 x 0.6 m flag comes closer to
    the pole than it is at rest (the nearest, 5 cm out, stays at 5 cm; before issue 24 the
    wind pushed it through the pole), none rises, and in calm air the flag is still."""
    effect, node = _effect("spec/cloth.sway", "cloth_discard_s1")
    u, v = (a.ravel() for a in np.meshgrid(np.linspace(0, 1, 21), np.linspace(0, 1, 7)))
    world = np.c_[u, 3.0 - 0.6 * v, 0 * u]
    vertex = _vertices(world, [0, 0, 0, 0])
    vertex["color"] = np.c_[u, np.clip((u - 0.6) / 0.4, 0, 1) * 0.3, 0 * u, 1 + 0 * u]
    vertex["uv"] = np.c_[u, v]
    rest = np.hypot(world[:, 0], world[:, 2])
    base = {"stiffness": [0.6], "shot_radius": [0.7], "shot_damping": [3.0], "hanging": [0.0]}
    base |= {"hang": [1.0], "width": [1.0], "hit_size": [0.05], "stretch": [5000.0]}
    base |= {"damping": [1.0], "shot_position": [[0, 0, 0, 1e9]], "shot_vector": [[0, 0, 0, 0]]}
    turned = 0.0
    for strength in (0.0, 0.05, 0.15, 0.46, 0.8, 1.0):
        for deg in range(0, 360, 45):
            a = np.radians(deg)
            wind = [np.cos(a) * strength, 0, np.sin(a) * strength, 3.14159]
            for t in np.arange(0, 6, 0.37):
                d = evaluate(node, {**base, "wind": wind, "time": [t]}, vertex)
                x = world + d
                assert np.all(np.hypot(x[:, 0], x[:, 2]) >= rest - 1e-12)
                assert np.abs(d[:, 1]).max() == 0
                if strength == 0:
                    assert np.abs(d).max() == 0
                turned = max(turned, float(np.abs(d).max()))
    assert turned > 1.5  # a wind from the free edge turns the flag round (1 m out: up to 2 m)
