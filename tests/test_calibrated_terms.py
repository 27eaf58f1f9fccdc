"""The calibrated standard terms of issue 9 (bend_blade, wind_mode, touch_spring, shot_mode,
shot_ray, cloth_mode): the bend keeps the blade's length for any tip offset (analytic, through
the IR evaluator), the first-mode wind has the oscillator's gain and lag, the trample, the shot
and the cloth hit have the reference's figures (computed here from the cached reference runs),
and all compile and validate on every target."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from bench.physics import blade, cloth  # noqa: E402
from bench.physics import calibrated as C  # noqa: E402
from bench.physics import scenarios as sc  # noqa: E402
from bench.physics import terms as T  # noqa: E402
from swaygen.ir.nodes import walk  # noqa: E402

TIP = "  param tip_x: float = 0\n  param tip_y: float = 0\n  param tip_z: float = 0\n"
LEN = "  param blade_length: float = 0.5\n"


@pytest.fixture(scope="module")
def bend() -> T.Probe:
    return T.probe(
        "bend_blade(vec3(tip_x, tip_y, tip_z), bend_stiffness, blade_length)", params=TIP + LEN
    )


def _bent(p: T.Probe, tip, length: float = 0.5) -> np.ndarray:
    vertex = T.mesh_values(
        p.channels, blade.rest_vertices() * (length / blade.L), np.linspace(0, 1, blade.N + 1)
    )
    params = {"tip_x": tip[0], "tip_y": tip[1], "tip_z": tip[2], "blade_length": length}
    inputs = sc.frame_inputs("wind", np.zeros(1))
    return vertex["world"] + T.displacement(p, inputs, params, vertex)[0]


@pytest.mark.parametrize("length", [0.5, 2.0])
def test_bend_keeps_the_length_within_2_percent_for_any_tip_offset(bend, length):
    """The arc-and-straight bend keeps every length exactly: the polyline of 20 segments is
    within 0.09 % of the curve, and it does bend (a tip 100 lengths away lies down at the root's
    height, 0.80 of the length aside)."""
    rng = np.random.default_rng(9)
    worst = 0.0
    for a in [0.0, 0.01, 0.1, 0.2, 0.3, 0.4, 0.5, 0.62, 0.8, 1, 1.5, 3, 10, 100]:
        for _ in range(3):
            ang = rng.uniform(0, 2 * np.pi)
            tip = a * length * np.array([np.cos(ang), rng.uniform(-0.5, 0.5), np.sin(ang)])
            v = _bent(bend, tip, length)
            rel = np.sum(np.linalg.norm(np.diff(v, axis=0), axis=1)) / length - 1
            worst = max(worst, abs(rel))
            assert np.allclose(v[0], 0)  # the root stays put
    assert worst < 0.001
    flat = _bent(bend, (100 * length, 0, 0), length)[-1]
    assert flat[1] == pytest.approx(0, abs=1e-3 * length)  # down to the root's height ...
    assert flat[0] == pytest.approx(0.8037 * length, rel=1e-3)  # ... never through the ground


def test_bend_is_an_arc_below_half_the_blade_and_straight_above(bend):
    """Small offsets: the tip moves by the offset; the profile is the arc's xi^2 / 0.75 up to
    xi = 0.5 and straight above (within 0.030 of the tip offset from a clamped beam's mode,
    xi^2 (6 - 4 xi + xi^2) / 3); the tip drops by len theta^2 / 3 to second order (the arc's
    half len / 2 theta^2 / 6, the straight half's len / 2 theta^2 / 2); a blade at rest is
    exactly at rest."""
    v = _bent(bend, (0.01, 0.3, 0.0))  # the y part is ignored: the drop comes from the length
    xi = np.linspace(0, 1, blade.N + 1)
    arc = np.where(xi <= 0.5, xi**2, xi - 0.25) / 0.75
    assert np.allclose(v[:, 0], 0.01 * arc, rtol=1e-3, atol=1e-9)
    beam = xi**2 * (6 - 4 * xi + xi**2) / 3
    assert np.abs(arc - beam).max() == pytest.approx(0.030, abs=0.001)
    theta = 0.01 / (0.75 * blade.L)
    assert blade.L - v[-1, 1] == pytest.approx(blade.L * theta**2 / 3, rel=0.01)
    assert np.array_equal(_bent(bend, (0.0, 0.0, 0.0)), blade.rest_vertices())


def test_wind_mode_has_the_oscillators_gain_and_lag():
    p = T.probe("wind_mode(wind, stiffness, time, 0.5, 1000, 5) * bend_stiffness")
    # a long blade (1 km): the linear range. At w = wn the first mode's gain is wn / (2 sigma)
    # and its lag pi / 2, times its modal share 1.015 (the higher modes' -0.015 is in phase);
    # sigma = 1 + 6.908 sqrt(strength / length): the blade's own damping and the air's
    wn = 2 * np.pi * 1.494
    strength = np.linalg.norm(sc.frame_inputs("wind", np.zeros(1))["wind"][0, :3])
    sigma = 1 + 6.908 * np.sqrt(strength / 1000)
    gain, lag = T.wind_gain(p, 1.0, 1.494)
    assert gain == pytest.approx(1.015 * wn / (2 * sigma), rel=0.01)
    assert lag == pytest.approx(np.pi / 2, abs=0.02)
    # a stiffer blade: higher natural frequency (sqrt(s)), so at 1.494 Hz nearly static
    gain4, lag4 = T.wind_gain(p, 4.0, 1.494)
    assert gain4 == pytest.approx(1.015 / (1 - 0.25) - 0.015, rel=0.02)
    assert lag4 < 0.2


def test_calibrated_terms_stay_under_100_ir_operations(bend):
    for expr in (
        "bend_blade(vec3(tip_x, tip_y, tip_z), bend_stiffness, blade_length)",
        "shot_mode(shot_position, shot_vector, shot_radius, stiffness, time, bend_stiffness,"
        " blade_length)",
        "shot_ray(shot_position, shot_vector, shot_radius, stiffness, time, bend_stiffness,"
        " blade_length)",
        "cloth_mode(shot_position, shot_vector, 0.05, time, bend_stiffness, 1, 1, 5000, 1)",
    ):
        p = T.probe(expr, params=TIP + LEN)
        assert sum(1 for _ in walk(p.node)) <= 100
    # over the budget since issue 24's refit to the game reference: wind_mode -> 101 (the air's
    # damping, the unloading of the mean and of the gust; 103 before u^2 was shared), touch_spring 100 ->
    # 127 (a release carried by a squarer walk and stiffness, a lean that turns as the body
    # passes, a ring flung by the body's speed, and no touch from a body above the tips)
    counts = {
        "wind_mode(wind, stiffness, time, 0.5, blade_length, 5)": 101,
        "touch_spring(player_position, player_movement, touch_radius, stiffness, blade_length)": 127,
    }
    for expr, n in counts.items():
        assert sum(1 for _ in walk(T.probe(expr, params=TIP + LEN).node)) == n
    # cloth_mode as bench/physics counts it (its sizes uniforms, not constants): swing, dent
    # and the second mode's ring in one term, 97 before issue 24, and 4 more: the push along
    # the sheet's normal (its leaf and a dot) and the damping a uniform (its square in the
    # swing's frequency, its product with the time in the decay), one over the budget
    assert C.ir_ops(C.cloth_probe()) == 101


def _j0(x: np.ndarray) -> np.ndarray:
    """J0 by its power series (30 terms: exact to 1e-15 for x <= 2.5)."""
    from math import factorial

    return sum((-1) ** m * (x / 2) ** (2 * m) / factorial(m) ** 2 for m in range(30))


def test_hanging_mode_is_the_chains_first_mode():
    p = T.probe("vec3(hanging_mode(bend_stiffness), 0, 0)")
    xi = np.linspace(0, 1, 201)
    vertex = T.mesh_values(p.channels, np.zeros((len(xi), 3)), xi)
    phi = T.displacement(p, sc.frame_inputs("cloth", np.zeros(1)), {}, vertex)[0, :, 0]
    assert phi[0] == 0 and phi[-1] == pytest.approx(1, abs=1e-6)  # pinned edge, free edge
    err = np.abs(phi - _j0(cloth.J01 * np.sqrt(1 - xi)))
    assert 0.003 < err.max() < 0.0035  # the quadratic's error: 0.0034


def test_cloth_mode_without_a_hit_is_still():
    """No impulse (v.w = 0, as a shot slot an engine has not filled): no displacement at all,
    and no NaN from the ring, whose amplitude is the square root of the impulse."""
    p = C.cloth_probe()
    t = np.arange(0, 1, 0.01)
    rest = cloth.rest_grid().reshape(-1, 3)
    vertex = T.mesh_values(p.channels, rest, 1 - rest[:, 1] / cloth.SIZE)
    d = T.displacement(p, sc.frame_inputs("cloth", t, {"shot_scale": 0.0}), {}, vertex)
    assert np.all(np.isfinite(d)) and np.abs(d).max() < 1e-9


SPEC = """import std
effect calibrated {
  layout crysis
  param stiffness: float = 1 in [0.1, 20]
  param blade_length: float = 0.5 in [0.01, 10]
  param gust: float = 0.5 in [0, 1]
  param gust_speed: float = 5 in [0.5, 50]
  input time: float @time
  input wind: vec4 @wind "xyz = direction * static tip offset at s = 1 (m), w = gust (rad/s)"
  input player_position: vec4[players] @player_position
  input player_movement: vec4[players] @player_movement
  input shot_position: vec4[shots] @shot_position
  input shot_vector: vec4[shots] @shot_vector
  param touch_radius: float = 0.25 in [0, 5]
  param shot_radius: float = 1 in [0, 10]
  param hang: float = 1 in [0.1, 20]
  param hit_size: float = 0.05 in [0, 2]
  variants { alpha: discard  players: 2  shots: 2 }
  let tip = wind_mode(wind, stiffness, time, gust, blade_length, gust_speed)
    + sum i in players { touch_spring(player_position[i], player_movement[i], touch_radius, stiffness, blade_length) }
    + sum j in shots {
        shot_mode(shot_position[j], shot_vector[j], shot_radius, stiffness, time, bend_stiffness, blade_length)
          + shot_ray(shot_position[j], shot_vector[j], shot_radius, stiffness, time, bend_stiffness, blade_length)
      };
  let hit = sum j in shots { cloth_mode(shot_position[j], shot_vector[j], hit_size, time, bend_stiffness, hang, hang, 5000, 1) };
  displace = bend_blade(tip, bend_stiffness, blade_length) + hit
}
"""


def test_calibrated_terms_build_and_validate_on_every_target(tmp_path):
    src = tmp_path / "calibrated.sway"
    src.write_text(SPEC)
    proc = subprocess.run(
        [sys.executable, "-m", "swaygen", "build", str(src), "-o", str(tmp_path / "out")]
        + ["--godot-engine", "off"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        env={
            **os.environ,
            "PYTHONPATH": os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")]),
        },
        timeout=600,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "0 failed" in proc.stdout
    assert "warning" not in proc.stdout + proc.stderr


def test_wind_mode_is_periodic_in_time():
    """The time convention: `time` wraps at 3600 s, and the gust phase (angle()) with it."""
    p = T.probe("wind_mode(wind, stiffness, time, 0.5, 0.5, 5) * bend_stiffness")
    vertex = T.vertex_values(p.channels)
    t = np.linspace(0, 3, 31)
    inputs = sc.frame_inputs("wind", t, {"wind_scale": 0.05})
    later = {**inputs, "time": t + 3600}
    for s in (0.1, 1.0, 8.0):
        a = T.displacement(p, inputs, {"stiffness": s}, vertex)
        b = T.displacement(p, later, {"stiffness": s}, vertex)
        assert np.allclose(a, b, atol=1e-9)


def test_wind_mode_gust_travels_along_the_wind_at_its_speed():
    """Two blades 3 m apart along the wind (gust speed 5 m/s) are hit 0.6 s apart; one 3 m
    across the wind is hit with the one at the origin; the reference blade (at the origin) is
    scored as before the advection: 4.3 % at s = 1 with the reference's strength (its linear
    drag and no air damping of the blade's motion; 1.4 % before the term took the air's
    damping and the arc bend from the game reference)."""
    p = T.probe("wind_mode(wind, stiffness, time, 0.5, 0.5, 5) * bend_stiffness")
    t = np.arange(0, 4, 0.01)
    inputs = sc.frame_inputs("wind", t, {"wind_scale": 0.05})
    later = {**inputs, "time": t - 0.6}
    here = T.displacement(p, later, {"stiffness": 1.0}, T.vertex_values(p.channels))
    down = T.displacement(p, inputs, {"stiffness": 1.0}, T.vertex_values(p.channels, (3, 0, 0)))
    side = T.displacement(p, inputs, {"stiffness": 1.0}, T.vertex_values(p.channels, (0, 0, 3)))
    now = T.displacement(p, inputs, {"stiffness": 1.0}, T.vertex_values(p.channels))
    assert np.abs(down - now).max() > 0.01  # a different moment of the gust ...
    assert np.allclose(down, here, atol=1e-5)  # ... the origin's, 0.6 s earlier
    assert np.allclose(side, now, atol=1e-9)
    r = T.score(C.wind_mode_probe(), "wind", 1.0, params={"wind_scale": 0.05}, amplitude=False)
    assert r.residual == pytest.approx(0.043, abs=0.001)


# ---- touch_spring, shot_mode, shot_ray, cloth_mode against the reference (cached runs) ----


@pytest.fixture(scope="module")
def touch() -> dict:
    return C.touch_figures()


def test_touch_spring_on_the_first_reference_is_the_game_fits_pass_by(touch):
    """On bench/physics' first reference (frictionless, weightless) the term fitted to the game
    reference (friction 0.3, the blade's weight) scores 12.9 % at s = 1 (7.4 % when it was
    fitted to it): friction carries the tip further along the heading, so the term's peak is
    1.2x the frictionless blade's and its springback smaller (0.47 of the peak against 0.58);
    it settles within 0.3 s of it and keeps the blade's length."""
    i1 = list(touch["s"]).index(1.0)
    assert touch["residual"][i1] == pytest.approx(0.129, abs=0.005)
    assert touch["peak"][i1] / touch["ref_peak"][i1] == pytest.approx(1.20, abs=0.02)
    assert touch["overshoot"][i1] == pytest.approx(0.465, abs=0.02)
    assert touch["ref_overshoot"][i1] == pytest.approx(0.579, abs=0.01)
    assert touch["settled_at"][i1] == pytest.approx(touch["ref_settled_at"][i1], abs=0.3)
    assert np.abs(touch["length"]).max() < 0.001  # through bend_blade


def test_touch_spring_rings_at_the_first_mode_and_needs_no_time():
    """The springback's clock is the walk's geometry: the same player positions at another
    `time` give the same offsets, and the swing after the release has the damped first mode's
    frequency sqrt(w0^2 s - 1)."""
    p = T.probe("touch_spring(player_position, player_movement, 0.25, stiffness, 0.5)", params=LEN)
    vertex = T.vertex_values(p.channels)
    t = np.arange(0, 4, 0.002)
    inputs = sc.frame_inputs("touch", t)
    later = {**inputs, "time": t + 1234.5}
    for s in (0.5, 4.0):
        d = T.displacement(p, inputs, {"stiffness": s}, vertex)[:, -1]
        assert np.array_equal(d, T.displacement(p, later, {"stiffness": s}, vertex)[:, -1])
        after = t > 1.0  # the player left at 0.33 s + 0.44 h / 1.5 m/s
        hz = blade.zero_crossing_frequency(t[after], d[after, 0])
        assert hz == pytest.approx(np.sqrt(88.117 * s - 1) / (2 * np.pi), rel=0.005)
    # a player 0.3 m to the side (radius 0.25 m) touches nothing; a standing one leans
    far = {**inputs, "player_position": inputs["player_position"] + [0, 0, 0.18, 0]}
    assert np.abs(T.displacement(p, far, {"stiffness": 1.0}, vertex)).max() == 0
    still = {**inputs, "player_movement": np.zeros_like(inputs["player_movement"])}
    still["player_position"] = np.tile([0.0, 0.4, 0.12, 0], (len(t), 1))
    lean = T.displacement(p, still, {"stiffness": 1.0}, vertex)[:, -1]
    assert np.allclose(lean, lean[0]) and lean[0, 2] < -0.1  # away from the player, held


@pytest.fixture(scope="module")
def shot() -> dict:
    return C.shot_figures()


def test_shot_mode_is_the_first_modes_impulse_response(shot):
    # the reference's own kick (impulse over the first mode's mass), nothing fitted
    assert shot["residual"].max() == pytest.approx(0.038, abs=0.003)
    assert shot["residual"].min() > 0.025
    # peak ~ 1 / sqrt(s) with the damping: the reference's exponent
    assert sc.power_law(shot["s"], shot["peak"]) == pytest.approx(
        sc.power_law(shot["s"], shot["ref_peak"]), abs=0.02
    )
    # the decay is the air's, whatever the stiffness, and the ringing the first mode's
    i1 = list(shot["s"]).index(1.0)
    assert shot["decay"][i1] == pytest.approx(1.0, abs=0.03)
    assert shot["decay"][-1] == pytest.approx(shot["ref_decay"][-1], abs=0.05)
    assert shot["hz"] == pytest.approx(shot["ref_hz"], rel=0.01)
    assert np.abs(shot["length"]).max() < 0.001


def test_shot_ray_from_the_shooter_equals_shot_mode_at_the_hit_point(shot):
    mode, ray = C.shot_probe(), C.shot_probe(ray=True)
    vertex = T.vertex_values(mode.channels)
    t = np.arange(0, 1.5, 0.01)
    knobs = {"shot_scale": C.SHOT_KICK}
    params = {"stiffness": 2.0, "shot_radius": 1.0}
    at = T.displacement(mode, sc.frame_inputs("shot", t, knobs), params, vertex)
    inputs = sc.frame_inputs("shot_ray", t, knobs)
    assert np.abs(at).max() > 0.02
    assert np.allclose(T.displacement(ray, inputs, params, vertex), at, atol=1e-12)
    # a blade behind the shooter, or 1 m beside the ray (radius 1 m), is not hit
    behind = {**inputs, "shot_position": inputs["shot_position"] * [-1, 1, 1, 1]}
    assert np.abs(T.displacement(ray, behind, params, vertex)).max() == 0
    beside = {**inputs, "shot_position": inputs["shot_position"] + [0, 0, 1, 0]}
    assert np.abs(T.displacement(ray, beside, params, vertex)).max() == 0
    # the ray ends at the hit: one that stops 1 m short of the blade (the shooter 5 m back, the
    # probe's ray 5 m long: here the shooter 6 m back) leaves it alone, one 1 m longer is the same
    short = {**inputs, "shot_position": inputs["shot_position"] - [1, 0, 0, 0]}
    assert np.abs(T.displacement(ray, short, params, vertex)).max() == 0
    ahead = {**inputs, "shot_position": inputs["shot_position"] + [1, 0, 0, 0]}
    assert np.allclose(T.displacement(ray, ahead, params, vertex), at, atol=1e-12)


def test_shots_above_the_tips_move_nothing():
    """shot_mode's fade above the tip: a hit (or a ray, shot_ray) at the tip's height pushes as
    at the tip, one a quarter of the blade above it (0.125 m for 0.5 m) and higher nothing, and
    in between the fade is squared with the reach it multiplies: a quarter of the tip offset at
    1/8 of the blade above (0.7 % more through bend_blade's saturation)."""
    mode, ray = C.shot_probe(), C.shot_probe(ray=True)
    vertex = T.vertex_values(mode.channels)
    t = np.arange(0, 1.5, 0.01)
    knobs = {"shot_scale": C.SHOT_KICK}
    params = {"stiffness": 1.0, "shot_radius": 1.0}

    def peak(p, name, y):
        inputs = sc.frame_inputs(name, t, knobs)
        inputs["shot_position"][:, 1] = y
        return np.abs(T.displacement(p, inputs, params, vertex)).max()

    for p, name in ((mode, "shot"), (ray, "shot_ray")):
        tip = peak(p, name, 0.5)
        assert tip > 0.02
        assert peak(p, name, 0.5 + 0.0625) == pytest.approx(tip / 4 * 1.007, rel=0.002)
        assert peak(p, name, 0.5 + 0.125) == 0 and peak(p, name, 1.0) == 0
        assert peak(p, name, 1.7) == 0  # a shot at head height


def test_blade_length_at_keeps_every_blades_length():
    """One material (blade_length 0.5 m), blades of 0.25 to 1 m painted 0..1 over their own
    length: with the length read from the vertex (its height over xi) the bend keeps each
    within its 1 % for tip offsets to 3 m, where the material's figure stretched the 0.25 m
    blade by 42 % (bench/game_checks.py) and the same blades fed 0.5 m back the length."""
    expr = "bend_blade(vec3(tip_x, 0, tip_z), bend_stiffness, {len})"
    read = T.probe(
        expr.format(len="blade_length_at(bend_stiffness, world.y - object_origin.y, blade_length)"),
        params=TIP + LEN,
    )
    fixed = T.probe(expr.format(len="blade_length"), params=TIP + LEN)
    inputs = sc.frame_inputs("wind", np.zeros(1))
    for length in (0.25, 0.3, 0.5, 0.75, 1.0):
        rest = blade.rest_vertices() * (length / blade.L) + [2, 0.1, -1]  # pivot at the root
        vertex = T.mesh_values(read.channels, rest, np.linspace(0, 1, blade.N + 1), (2, 0.1, -1))
        worst = {"read": 0.0, "fixed": 0.0}
        for a in (0.01, 0.05, 0.1, 0.2, 0.5, 1.0, 3.0):
            params = {"tip_x": a * 0.8, "tip_z": a * 0.6}
            for name, p in (("read", read), ("fixed", fixed)):
                v = rest + T.displacement(p, inputs, params, vertex)[0]
                rel = np.sum(np.linalg.norm(np.diff(v, axis=0), axis=1)) / length - 1
                worst[name] = max(worst[name], abs(rel))
        assert worst["read"] < 0.0101, (length, worst)
        if length != 0.5:
            assert worst["fixed"] > 0.02, (length, worst)  # one figure per material stretches
    # at the root (xi below 0.02, the height too small to tell) it gives the nominal length
    p = T.probe("vec3(blade_length_at(bend_stiffness, world.y - object_origin.y, 0.5))")
    vertex = T.mesh_values(p.channels, np.array([[0, 0.0, 0], [0, 0.01, 0], [0, 0.3, 0]]),
                           np.array([0.0, 0.01, 0.6]))  # fmt: skip
    got = T.displacement(p, inputs, {}, vertex)[0, :, 0]
    np.testing.assert_allclose(got, [0.5, 0.5, 0.5])


def test_flutter_smooth_is_scaled_by_the_wind():
    """Nothing in calm air; at most 0.3 |w.xyz| / s * mask (0.75 of the two sines' sum times
    0.4), horizontal and across the wind, in a breeze or a gale alike."""
    p = T.probe("flutter_smooth(wind, stiffness, time, 1)")
    rng = np.random.default_rng(24)
    rest = rng.uniform(-20, 20, (200, 3))
    vertex = T.mesh_values(p.channels, rest, np.ones(200))
    t = np.arange(0, 60, 0.05)
    for strength, s in ((0.0, 1.0), (0.01, 1.0), (0.5, 0.3), (2.0, 4.0)):
        inputs = sc.frame_inputs("wind", t, {"wind_scale": strength})
        inputs["wind"][:, 2] = strength  # along (1, 0, 1): across it is (-1, 0, 1) / sqrt 2
        d = T.displacement(p, inputs, {"stiffness": s}, vertex)
        bound = 0.3 * np.sqrt(2) * strength / s
        size = np.linalg.norm(d, axis=-1)
        assert size.max() <= bound * (1 + 1e-12)
        if strength == 0:
            assert size.max() == 0
        else:
            assert size.max() > 0.9 * bound  # the two sines line up somewhere
            np.testing.assert_allclose(d[..., 1], 0, atol=1e-15)
            np.testing.assert_allclose(d[..., 0], -d[..., 2], atol=1e-15)


def test_cloth_mode_pushes_along_the_sheets_normal_at_its_damping():
    """The sheet moves along its normal (world_normal) by the shot's part along it: a shot from
    below, from above or from the side moves it not at all, one at 60 degrees to the normal by
    half of a normal one's; `damping` is the decay rate (1: the reference's, as before)."""
    expr = "cloth_mode(shot_position, shot_vector, hit_size, time, loose, hang, width, stretch, {})"
    p = T.probe(
        expr.format("damping"), layout="thesis", params=C.PARAMS + "  param damping: float = 1\n"
    )
    one = T.probe(expr.format("1"), layout="thesis", params=C.PARAMS)
    rest = cloth.rest_grid().reshape(-1, 3)
    vertex = T.mesh_values(p.channels, rest, 1 - rest[:, 1] / cloth.SIZE)
    t = np.arange(0, 3, 0.01)
    inputs = sc.frame_inputs("cloth", t, {"shot_scale": C.CLOTH_KICK})
    normal = T.displacement(p, inputs, C.CLOTH_PARAMS, vertex)
    np.testing.assert_array_equal(normal, T.displacement(one, inputs, C.CLOTH_PARAMS, vertex))
    assert np.abs(normal[..., :2]).max() == 0 and np.abs(normal).max() > 0.005
    for d, share in (((0, 1, 0), 0), ((0, -1, 0), 0), ((1, 0, 0), 0), ((0, 0.866025, 0.5), 0.5)):
        v = {**inputs, "shot_vector": inputs["shot_vector"] * [0, 0, 0, 1] + [*d, 0]}
        got = T.displacement(p, v, C.CLOTH_PARAMS, vertex)
        np.testing.assert_allclose(got, normal * share, rtol=1e-6, atol=1e-15)
    # damping 2: the same sheet at its frequency sqrt(14.183 / hang - 4), decaying as e^-2t
    two = T.displacement(p, inputs, {**C.CLOTH_PARAMS, "damping": 2.0}, vertex)
    i = np.argmin(np.linalg.norm(rest - [0, 0.2, 0], axis=1))  # near the free edge
    after = t > 1.0
    hz = blade.zero_crossing_frequency(t[after], two[after, i, 2])
    assert hz == pytest.approx(np.sqrt(14.183 - 4) / (2 * np.pi), rel=0.02)
    assert np.abs(two[t > 2.2, i, 2]).max() < 0.35 * np.abs(normal[t > 2.2, i, 2]).max()


def test_cloth_mode_swings_at_the_hanging_chains_frequency():
    # cloth.py's own 21 x 21 run: the term's constants are fitted to the 61 x 61 sheet (the
    # bench's), whose run takes minutes uncached; these pins are the same term on the grid the
    # tests can afford, not its fit
    cf = C.cloth_figures(cloth.M)
    # the whole sheet's swing: the reference's, whatever the spring stiffness (with its
    # bending stiffness, 0.587 / 0.588 / 0.586 Hz; the term is 0.6 % above them: the ring's
    # share of the mean offset moves both above the chain's damped 0.578 Hz)
    assert cf["ref_hz"] == pytest.approx([0.587, 0.588, 0.586], abs=0.001)
    assert cf["hz"] == pytest.approx(cf["ref_hz"].mean(), rel=0.007)
    assert cf["hz"] == pytest.approx(cloth.chain_frequency()[1], rel=0.025)
    # the hit point with the reference's kick and stretch k / rho, nothing fitted per run
    assert list(cf["k"]) == [250.0, 1000.0, 4000.0]
    assert cf["residual"] == pytest.approx([0.067, 0.078, 0.087], abs=0.003)
    np.testing.assert_array_equal(cf["residual"], cf["residual_coarse"])
    # the 21 x 21 grid's own 0.11 s average, scored against it
    assert cf["floor"] == pytest.approx([0.064, 0.081, 0.087], abs=0.003)
    # the 21 x 21 grid's jitter (peaks over the 0.2 s after the hit, at 100 frames a second);
    # the term rings no faster than its second mode (one bump of the dent and the ring at the
    # stiffest k counts as 7.7 Hz)
    assert cf["ref_ring_hz"] == pytest.approx([27.8, 31.2, 41.2], abs=0.1)
    assert np.isnan(cf["ring_hz"][:2]).all() and cf["ring_hz"][2] < 10
    # the amplitude is the model's: a fitted factor would change it by at most 4 %
    assert np.all(np.abs(cf["amplitude"] - 1) < 0.04)
    # and the frequency comes from the hanging length alone: a 4 m sheet swings at half of it
    # (seen at xi = 0.8 below the hit, the ring's node, where only the swing moves it then)
    p = C.cloth_probe()
    rest = cloth.rest_grid()[16:17, cloth.M // 2]
    vertex = T.mesh_values(p.channels, rest, 1 - rest[:, 1] / cloth.SIZE)
    t = np.arange(0, 12, 0.01)
    inputs = sc.frame_inputs("cloth", t, {"shot_scale": C.CLOTH_KICK})
    for hang in (1.0, 4.0):
        z = T.displacement(p, inputs, {"hit_size": 0.045, "hang": hang}, vertex)[:, 0, 2]
        w2 = 14.183 / hang - 1  # (j01 / 2)^2 g / hang - sigma^2
        hz = blade.zero_crossing_frequency(t[t > 1.0], z[t > 1.0])
        assert hz == pytest.approx(np.sqrt(w2) / (2 * np.pi), rel=0.01)


def test_cloth_mode_rings_where_the_reference_sheet_does():
    """The ring is the hanging chain's second mode stiffened by the stretch (std.sway): on the
    reference sheet (cloth.py's 21 x 21 run, its centre column, after the dent has passed), the
    motion at the term's ring frequency (1.47 / 1.57 / 1.74 Hz) has that mode's shape: a node
    low on the sheet (the chain's at xi = 0.81; the stretch moves it up, to 0.65 at the
    stiffest k) with the motion below it opposite to the middle's, and the free edge swinging
    wider than the hit point."""
    for k, node in ((250.0, 0.80), (1000.0, 0.75), (4000.0, 0.65)):
        r = C.ring_profile(k)
        inner = (r["xi"] > 0.3) & (r["xi"] < 1)  # below the pinned edge, above the free one
        assert r["xi"][inner][np.argmin(r["amplitude"][inner])] == pytest.approx(node)
        mid, edge = r["phase"][r["xi"] == 0.5][0], r["phase"][-1]
        assert abs(np.angle(np.exp(1j * (edge - mid)))) > 2.7  # opposite: pi apart
        assert r["amplitude"][-1] > 1.8 * r["amplitude"][r["xi"] == 0.5][0]
    assert [round(C.ring_profile(k)["hz"], 3) for k in cloth.STIFFNESSES] == [1.474, 1.566, 1.735]


# ---- the fitted presets (bench/physics/presets.py) ----


def test_blade_terms_are_scale_covariant():
    """What the presets rely on: a blade lam times longer (blade_length, the wind's strength, the
    hit point and the shot's reach x lam) moves lam times as far, so the bush and the branch
    are the reference blade's runs with their lengths scaled."""
    expr = (
        "bend_blade(wind_mode(wind, stiffness, time, 0.5, blade_length, 5)"
        " + shot_mode(shot_position, shot_vector, shot_radius, stiffness, time, bend_stiffness,"
        " blade_length), bend_stiffness, blade_length)"
    )
    p = T.probe(expr, params=LEN)
    t = np.arange(0, 3, 0.05)
    base = sc.frame_inputs("shot", t, {"shot_scale": C.SHOT_KICK})
    base["wind"] = sc.frame_inputs("wind", t, {"wind_scale": 0.05})["wind"]
    out = {}
    for lam in (1.0, 4.0):
        inputs = {**base, "wind": base["wind"] * [lam, lam, lam, 1]}
        inputs["shot_position"] = base["shot_position"] * [lam, lam, lam, 1]
        inputs["shot_vector"] = base["shot_vector"] * [1, 1, 1, lam]
        vertex = T.mesh_values(p.channels, blade.rest_vertices() * lam, np.linspace(0, 1, 21))
        params = {"stiffness": 2.0, "blade_length": 0.5 * lam, "shot_radius": lam}
        out[lam] = T.displacement(p, inputs, params, vertex)
    assert np.abs(out[1.0]).max() > 0.05
    np.testing.assert_allclose(out[4.0], 4 * out[1.0], rtol=1e-9, atol=1e-12)


def test_cloth_preset_gains_little_over_the_physical_values():
    """Fitting the cloth's stretch and hit size at k = 1000 N/m gains little over the physical
    k / rho and the kick's size. Against cloth.py's 21 x 21 run (what the tests can afford):
    the fit gains 0.22 point, at 0.63 of the stretch and 0.8 of the size; against the bench's
    61 x 61 sheet it goes to 0.38 of the stretch (1885 m^2/s^2, 0.033 m) for 0.34 point (python
    -m bench.physics presets): the residual is flat in the stretch, so the spec keeps the
    physical value."""
    from bench.physics import presets as P

    stretch, hit, fitted, physical = P.fit_cloth(m=cloth.M)
    assert physical == pytest.approx(0.0784, abs=0.002)
    assert 0 <= physical - fitted < 0.003
    assert stretch == pytest.approx(3142, rel=0.03)
    assert hit == pytest.approx(0.8 * C.HIT_SIZE, rel=0.03)
