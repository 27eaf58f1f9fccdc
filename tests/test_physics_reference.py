"""The reference blade of bench/physics/ against beam theory (issue 9), and the harness's
batched IR evaluation against the IR evaluator itself. A few seconds of CPU."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from bench.physics import blade, cloth  # noqa: E402
from bench.physics import scenarios as sc  # noqa: E402
from bench.physics import terms as T  # noqa: E402
from swaygen.ir.evaluate import evaluate  # noqa: E402

N = blade.N


@pytest.fixture(scope="module")
def checks() -> dict[str, tuple[float, float]]:
    return blade.beam_checks()


def test_ei0_gives_1_5_hz_by_beam_theory():
    f = blade.BETA1**2 / (2 * np.pi * blade.L**2) * np.sqrt(blade.EI0 / blade.RHO_A)
    assert f == pytest.approx(1.5, rel=1e-12)
    assert blade.EI0 == pytest.approx(8.9815e-4, rel=1e-4)


def test_tip_load_within_1_percent_of_beam_theory(checks):
    sim, theory = checks["tip load deflection (m)"]
    assert abs(sim / theory - 1) < 0.01
    # the midpoint-rule chain's own figure, (N^2 / 2 + (N - 1) N (2N - 1) / 6) / (N^3 / 3),
    # less a 1e-4 geometric (large-deflection) correction
    chain = (N**2 / 2 + (N - 1) * N * (2 * N - 1) / 6) / (N**3 / 3)
    assert chain == pytest.approx(1.00125)
    assert sim / theory == pytest.approx(chain, abs=2e-4)


def test_uniform_load_within_1_percent_of_beam_theory(checks):
    sim, theory = checks["uniform load deflection (m)"]
    assert abs(sim / theory - 1) < 0.01
    chain = (N**3 / 2 + ((N - 1) * N / 2) ** 2) / (2 * N**4 / 8)  # = 1.0025 at N = 20
    assert sim / theory == pytest.approx(chain, abs=2e-4)


def test_first_frequency_within_1_percent_of_beam_theory(checks):
    sim, theory = checks["first frequency (Hz)"]
    assert theory == 1.5
    assert abs(sim / theory - 1) < 0.01
    assert sim == pytest.approx(1.4942, abs=5e-4)  # 0.38 % low at N = 20


def test_stiff_blade_is_stable_and_keeps_its_length():
    """s = 16 (twice the stiffest scenario) given the scenario's kick at 0.7 L: bounded, and
    the length kept to 0.1 % (0.045 % measured; the stretch springs give a little)."""
    v0 = np.zeros((1, N, 3))
    v0[0, sc.SHOT_NODE - 1, 0] = sc.SHOT_DV
    run = blade.simulate(np.array([16.0]), 0.2, v0=v0)
    assert np.isfinite(run.x).all()
    length = blade.blade_length(run.vertices()[:, 0])
    assert np.abs(length / blade.L - 1).max() < 1e-3


def test_batched_evaluation_matches_the_ir_evaluator_frame_by_frame():
    """terms.displacement evaluates all frames at once (one row per frame and vertex, array
    inputs per row); it must agree with swaygen.ir.evaluate at every frame."""
    p = T.load(ROOT / "spec/thesis/touch.sway")
    t = np.arange(0, 0.6, 0.05)
    inputs = sc.frame_inputs("touch", t)
    inputs["wind"][:] = [0.3, 0, 0.1, 2.0]
    vertex = T.vertex_values(p.channels)
    params = {"stiffness": 0.7, "touch_radius": 0.4}
    batched = T.displacement(p, inputs, params, vertex)
    assert np.abs(batched).max() > 0.01
    for i in range(len(t)):
        uniforms = {"stiffness": 0.7, "touch_radius": 0.4, "time": t[i], "wind": inputs["wind"][i]}
        for name, sem in p.uniforms.items():
            if sem in ("player_position", "player_movement"):
                uniforms[name] = inputs[sem][i][None]  # (count = 1, 4)
        one = evaluate(p.node, uniforms, vertex)
        np.testing.assert_allclose(batched[i], one, rtol=1e-12, atol=1e-15)


def test_the_finer_cloth_grid_is_kicked_over_the_references_area():
    """bench/physics/resolution.py: cloth.py's own code at another grid size, kicked over the
    reference's five cells of 0.05 m (the same impulse, 0.0125 m^3/s); at 21 x 21 that is the
    reference's kick, 1 m/s on the centre node and its four neighbours."""
    from bench.physics import resolution

    same = resolution.grid_module(21)
    assert same.M == 21 and same.DT == cloth.DT
    w = resolution.kick_weights(same)
    c = cloth.M // 2
    kicked = np.zeros((21, 21))
    for dr, dc in resolution.PLUS:
        kicked[c + dr, c + dc] = 1
    np.testing.assert_allclose(w, kicked, atol=1e-12)
    fine = resolution.grid_module(41)
    assert fine.M == 41 and fine.A == 0.025 and fine.DT == pytest.approx(5e-5)
    w41 = resolution.kick_weights(fine)
    assert (w41 * fine.A**2).sum() == pytest.approx(5 * cloth.A**2, rel=1e-12)
    assert w41.max() == 1 and np.count_nonzero(w41) == 33  # 13 whole, 16 half, 4 quarter cells
    # 31 x 31 (a = 1 / 30: the plus's 0.05 m cells are 1.5 of its cells), the convergence
    # check's middle grid: the same impulse, spread over 5 whole cells and 16 parts
    mid = resolution.grid_module(31)
    assert mid.M == 31 and mid.DT == pytest.approx(1e-4 * 20 / 30)
    w31 = resolution.kick_weights(mid)
    assert (w31 * mid.A**2).sum() == pytest.approx(5 * cloth.A**2, rel=1e-12)
    assert np.count_nonzero(w31 == 1) == 5 and np.count_nonzero(w31) == 21


def test_the_order_of_convergence_is_recovered_from_three_grids():
    """resolution.power_order: distances d_m = e(m) - e(41) of an error e = C h^p give back p
    and e(41); a coarser grid nearer than a finer one is no power law (nan)."""
    from bench.physics.resolution import power_order

    for p, c in ((1.0, 0.3), (2.0, 5.0), (0.7, 1.0)):
        e = {m: c / (m - 1) ** p for m in (21, 31, 41)}
        order, error = power_order(e[21] - e[41], e[31] - e[41], (21, 31, 41))
        assert order == pytest.approx(p, rel=1e-9)
        assert error == pytest.approx(e[41], rel=1e-9)
    assert np.isnan(power_order(0.05, 0.05, (21, 31, 41))).all()
    assert np.isnan(power_order(0.05, 0.06, (21, 31, 41))).all()


def test_the_cloth_fit_scores_cloth_mode_itself():
    """bench/physics/cloth_fit.py fits cloth_mode's three constants as params of a copy of its
    own source: at std.sway's values the copy moves exactly as cloth_mode, and each constant is
    one the copy reads (changing it changes the hit point)."""
    from bench.physics import calibrated as C
    from bench.physics import cloth_fit

    ours, today = C.cloth_probe(), cloth_fit.term()[1]
    assert set(today) == {"c_wave", "c_ring", "c_amp"}
    fit = cloth_fit.fit_probe()
    rest = cloth.rest_grid().reshape(-1, 3)[::37]
    vertex = T.mesh_values(ours.channels, rest, 1 - rest[:, 1] / cloth.SIZE)
    t = np.arange(0, 1.5, 0.01)
    inputs = sc.frame_inputs("cloth", t, {"shot_scale": C.CLOTH_KICK})
    params = C.cloth_params(1000.0)
    want = T.displacement(ours, inputs, params, vertex)
    assert np.abs(want).max() > 1e-3
    got = T.displacement(fit, inputs, {**params, **today}, vertex)
    np.testing.assert_array_equal(got, want)
    for name, value in today.items():
        moved = T.displacement(fit, inputs, {**params, **today, name: value * 1.1}, vertex)
        assert np.abs(moved - want).max() > 1e-5, name


def _bend_force(mod, x: np.ndarray) -> np.ndarray:
    f = np.zeros_like(x)
    mod._bend(x, f)
    return f


def test_the_cloth_bends_as_a_plate_of_stiffness_d():
    """cloth._bend: the force is minus the gradient of E = D / (2 a^2) sum over row and column
    triples of |x_{j-1} - 2 x_j + x_{j+1}|^2 (edge lines weighted a half), nothing for a rigid
    motion, and a sheet bent as w = w0 cos(pi x) stores D / 2 integral w_xx^2 dA on every grid
    (D in N m is the grid's own, not the spacing's), closing in as the spacing squared."""
    from bench.physics import resolution

    assert cloth.BEND == 1e-3
    rng = np.random.default_rng(1)
    x = cloth.rest_grid()[None] + 0.01 * rng.standard_normal((1, cloth.M, cloth.M, 3))
    w = np.ones(cloth.M)
    w[[0, -1]] = 0.5

    def energy(x: np.ndarray) -> float:
        rows = x[0, :, :-2] - 2 * x[0, :, 1:-1] + x[0, :, 2:]  # along each row
        cols = x[0, :-2] - 2 * x[0, 1:-1] + x[0, 2:]  # along each column
        e = (w[:, None] * (rows**2).sum(-1)).sum() + (w[None, :] * (cols**2).sum(-1)).sum()
        return cloth.BEND / (2 * cloth.A**2) * e

    u = rng.standard_normal(x.shape)
    eps = 1e-6  # E is quadratic: the central difference is its exact derivative along u
    slope = (energy(x + eps * u) - energy(x - eps * u)) / (2 * eps)
    assert (-_bend_force(cloth, x) * u).sum() == pytest.approx(slope, rel=1e-7)
    # a rigid motion (turned and shifted) bends nothing
    c, s = np.cos(0.3), np.sin(0.3)
    turn = np.array([[1, 0, 0], [0, c, -s], [0, s, c]]) @ np.array(
        [[c, 0, s], [0, 1, 0], [-s, 0, c]]
    )
    moved = cloth.rest_grid()[None] @ turn.T + [0.2, -0.1, 0.3]
    assert np.abs(_bend_force(cloth, moved)).max() < 1e-12
    # w = w0 cos(pi x), x in [-0.5, 0.5]: D / 2 w0^2 pi^4 / 2 per metre of height
    w0 = 1e-3
    exact = cloth.BEND / 2 * w0**2 * np.pi**4 / 2
    off = {}
    for m in (21, 41):
        mod = resolution.grid_module(m)
        g = mod.rest_grid()[None].copy()
        g[..., 2] = w0 * np.cos(np.pi * g[..., 0])
        off[m] = -0.5 * (g * _bend_force(mod, g)).sum() / exact - 1  # E = -x.F / 2
    assert off[21] == pytest.approx(-0.0041, abs=2e-4)
    assert off[41] == pytest.approx(off[21] / 4, rel=0.02)


def test_the_cloth_floor_recovers_a_ringing_and_splits_the_bands():
    """bench/physics/cloth_floor.py's bound: a damped sinusoid hidden in a run is found (its
    frequency, decay, amplitude and phase) and, added to the term, leaves nothing; the bands
    split a signal into parts whose squares add up."""
    from bench.physics import cloth_floor as F

    t = np.arange(300) * 0.01
    dt = np.clip(t - 0.2, 0, None)
    hidden = 2e-3 * np.exp(-0.6 * dt) * np.sin(2 * np.pi * 1.43 * dt + 0.7) * (t > 0.2)
    ref = np.zeros((300, 3))
    ref[:, 0] = 1e-3 * np.exp(-t)  # along x: no ringing along z fits it
    term = np.zeros((300, 3))
    term[:, 2] = 5e-3 * np.exp(-3 * dt) * (t > 0.2)
    ref[:, 2] = term[:, 2] + hidden
    peak = float(np.linalg.norm(ref, axis=-1).max())
    fit = F.with_ringings(t, 0.2, term, ref, 1)
    ((f, s, a, ph),) = fit.ringings(1)
    assert (f, s, a, ph) == pytest.approx((1.43, 0.6, 2e-3, 0.7), rel=1e-3)
    assert fit.residual == pytest.approx(F.share(ref * [1, 0, 0], peak), rel=1e-4)
    # a second sinusoid has nothing left to fit; the first stays where it was
    two = F.with_ringings(t, 0.2, term, ref, 2)
    assert two.ringings(2)[0] == pytest.approx((f, s, a, ph), rel=5e-3)
    assert two.residual == pytest.approx(fit.residual, rel=1e-4)
    parts = [F.band(ref, 0.01, lo, hi) for lo, hi in zip(F.BANDS, F.BANDS[1:], strict=False)]
    np.testing.assert_allclose(sum(parts), ref, atol=1e-15)
    assert sum(F.share(x, peak) ** 2 for x in parts) == pytest.approx(F.share(ref, peak) ** 2)


# ---- issue 24: the game reference (elastica, pressure drag, friction, weight, scenarios) ----


def test_the_exact_elastica_has_the_classical_tip_and_the_linear_limit():
    """elastica.exact_tip by quadrature: for P L^2 / EI -> 0 the tip goes to beam theory's
    alpha / 3 (the first correction is -alpha^3 / 105... of relative size ~alpha^2); Bisshopp and
    Drucker's table gives x / L = 0.30172 and y / L = 0.94357 at alpha = 1."""
    from bench.physics import elastica

    x, y, theta0 = elastica.exact_tip(1e-3)
    assert x == pytest.approx(1e-3 / 3, rel=1e-6)
    assert theta0 == pytest.approx(1e-3 / 2, rel=1e-6)  # beam theory: P L^2 / 2 EI
    x, y, theta0 = elastica.exact_tip(1.0)
    assert x == pytest.approx(0.30172, abs=1e-5) and y == pytest.approx(0.94357, abs=1e-5)
    # the closed form of the axial coordinate, sqrt(2 sin theta0 / alpha)
    assert y == pytest.approx(np.sqrt(2 * np.sin(theta0)), rel=1e-12)


def test_the_chain_reaches_the_exact_elastica_within_0_2_percent():
    """The reference blade under a dead tip load of P L^2 / EI = 1 and 3 (30 % and 60 % of L
    across): within 0.2 % of the exact elastica along the load, and there at the midpoint-rule
    chain's small-load factor 1.00125 (test_tip_load_...) to 1e-4: the large deflection adds
    nothing to the chain's own error."""
    from bench.physics import elastica

    chain = (N**2 / 2 + (N - 1) * N * (2 * N - 1) / 6) / (N**3 / 3)
    for name, (sim, exact) in elastica.elastica_checks().items():
        assert abs(sim / exact - 1) < 0.002, name
        if " x / L" in name:
            assert sim / exact == pytest.approx(chain, abs=1e-4), name


def test_pressure_drag_goes_as_the_square_of_the_leans_cosine():
    """aero.blade_drag on a straight blade leaning by phi in a wind across it: the load per
    length is C_Q U^2 cos^2 phi (blade.drag, linear, gives cos phi); U0 loads the upright
    blade with the issue-9 WIND_Q, at a Reynolds number of 10^2-10^3."""
    from bench.physics import aero

    assert aero.C_Q * aero.U0**2 == pytest.approx(sc.WIND_Q, rel=1e-12)
    assert 100 < aero.reynolds(aero.U0) < 1000
    length = blade.SHARE.sum()  # L less the half segment at the clamp: the nodes' share
    for phi in (0.0, 0.4, 1.0):
        e = np.array([np.sin(phi), np.cos(phi), 0])
        x = np.outer(np.arange(1, N + 1) * blade.H, e)[None]
        f = aero.blade_drag(x, np.zeros_like(x), np.array([[aero.U0, 0, 0]]))
        total = np.linalg.norm(f.sum(axis=1))
        assert total == pytest.approx(sc.WIND_Q * np.cos(phi) ** 2 * length, rel=1e-9)
        lin = np.linalg.norm(blade.drag(x, np.array([[sc.WIND_Q, 0, 0]])).sum(axis=1))
        assert lin == pytest.approx(sc.WIND_Q * np.cos(phi) * length, rel=1e-9)
    # the blade moving with the wind feels none
    x = blade.rest_nodes()[None]
    v = np.tile([aero.U0, 0, 0], (1, N, 1)).astype(float)
    assert np.abs(aero.blade_drag(x, v, np.array([[aero.U0, 0, 0]]))).max() == 0


def test_friction_opposes_the_sliding_at_mu_times_the_push():
    """contact.friction_contact: a node 0.1 mm inside the sphere, sliding along its surface at
    1 m/s, is pushed out by 2000 N/m x 0.1 mm and held back by 0.3 of that, along -slip."""
    from bench.physics import contact

    path = contact.Path(speed=1e-9, x0=0.0, side=0.0)  # the body (nearly) at rest at x = 0
    c, _ = path.at(0.0)
    x = np.tile(c + [0, 0, contact.RADIUS - 1e-4], (1, N, 1))
    v = np.tile([0.0, 1.0, 0.0], (1, N, 1))  # along y: tangent to the surface there
    f = contact.friction_contact(path)(0.0, x, v)[0, 0]
    push = sc.K_CONTACT * 1e-4
    assert f[2] == pytest.approx(push, rel=1e-6)
    assert f[1] == pytest.approx(-contact.MU * push, rel=1e-6)
    # slow sliding: never more than stops the node in one step
    v = np.tile([0.0, 1e-4, 0.0], (1, N, 1))
    f = contact.friction_contact(path)(0.0, x, v)[0, 0]
    assert -f[1] * blade.DT / blade.MASS[0] == pytest.approx(1e-4, rel=1e-6)


def test_the_paths_stop_and_turn_where_they_say():
    from bench.physics import contact

    stop = contact.Path(kind="stop", turn_x=0.0)
    c, u = stop.at(np.array([0.0, 10.0]))
    assert c[0, 0] == pytest.approx(sc.PLAYER_X0) and c[1, 0] == pytest.approx(0.0, abs=1e-12)
    assert u[1, 0] == 0
    t_turn = (0.0 - sc.PLAYER_X0) / sc.PLAYER_V
    c, u = contact.Path(kind="turn90").at(np.array([t_turn + 1.0]))
    np.testing.assert_allclose(c[0], [0, sc.PLAYER_Y, sc.PLAYER_SIDE + sc.PLAYER_V], atol=1e-12)
    c, u = contact.Path(kind="turn180", turn_x=0.1).at(np.array([(0.1 + 0.5) / 1.5 + 1.0]))
    assert c[0, 0] == pytest.approx(0.1 - 1.5) and u[0, 0] == -1.5
    c, u = contact.Path(kind="step_in", speed=1.0).at(np.array([-1.0, 0.0]))
    assert c[0, 2] == pytest.approx(sc.PLAYER_SIDE + 0.5) and c[1, 2] == sc.PLAYER_SIDE


def test_the_step_response_figures_of_a_damped_oscillator():
    """game.step_figures on 1 - e^(-z w t) (cos wd t + z w / wd sin wd t): overshoot
    exp(-pi z / sqrt(1 - z^2)), ringing at wd / 2 pi."""
    from bench.physics import game

    t = np.arange(0, 12, 1e-3)
    z, w = 0.1, 2 * np.pi * 1.5
    wd = w * np.sqrt(1 - z * z)
    y = 1 - np.exp(-z * w * t) * (np.cos(wd * t) + z * w / wd * np.sin(wd * t))
    f = game.step_figures(t, 0.05 * y, start=0.0)
    assert f["overshoot"] == pytest.approx(np.exp(-np.pi * z / np.sqrt(1 - z * z)), abs=1e-4)
    assert f["ring_hz"] == pytest.approx(wd / (2 * np.pi), rel=2e-3)
    assert f["final"] == pytest.approx(0.05, rel=1e-3)


def test_self_weight_buckling_and_the_length_variants():
    """q L^3 / EI = 7.837 (Greenhill): below s = 0.349 a 0.5 m blade buckles under its own
    weight; a blade of another length in the same material keeps EI0 and EA = 75 N."""
    from bench.physics import game

    assert game.buckling_stiffness() == pytest.approx(
        blade.RHO_A * 9.81 * blade.L**3 / (7.837347 * blade.EI0), rel=1e-12
    )
    assert game.buckling_stiffness() == pytest.approx(0.3485, abs=1e-4)
    mod = game.length_module(2.0)
    assert mod.L == 1.0 and mod.EI0 == blade.EI0 and mod.N == blade.N
    assert mod.K_STRETCH * mod.H == pytest.approx(blade.K_STRETCH * blade.H)
    assert game.length_module(0.5).DT == pytest.approx(blade.DT / 4)


def test_every_game_scenario_runs(monkeypatch):
    """Each blade scenario (coarse: 0.05 s settled, 0.05 s run), weight and all, stays finite;
    the calm blade stays put; contact scenarios touch the blade."""
    from dataclasses import replace

    from bench.physics import game

    r = game.simulate(replace(game.CALM, t_end=0.05))  # settled for the full 1 s
    assert np.abs(r.x - r.x[0]).max() < 1e-8
    monkeypatch.setattr(game, "SETTLE", 0.02)
    for g in [*game.SCENARIOS.values(), game.CALM]:
        r = game.simulate(replace(g, s=g.s[:1], t_end=0.25 if g.shot else 0.05))
        assert np.isfinite(r.x).all(), g.name
        if g.name == "stand_beside":  # settled against the body: bent
            assert np.abs(r.x[0, 0, -1] - blade.rest_nodes()[-1]).max() > 0.01


def test_the_sheet_is_hit_along_any_direction_and_the_flag_keeps_off_its_pole():
    from bench.physics import sheet

    rows = ((1000.0, 1.0, (0.0, 0.0, 1.0), 1.0), (1000.0, 2.0, (0.0, 1.0, 0.0), 1.0))
    xs = sheet.hit_run(rows, t_end=0.3, settle=0.05)
    c = cloth.M // 2
    moved = xs[-1, :, c, c] - xs[0, :, c, c]
    assert abs(moved[0, 2]) > 1e-3 and abs(moved[1, 2]) < 1e-9  # in-plane stays in plane
    # the pole pushes a node inside it outwards, and leaves one outside alone
    x = np.broadcast_to(cloth.rest_grid(), (1, cloth.M, cloth.M, 3)).copy()
    x[0, 5, 3] = [-0.5 + 0.01, 0.5, 0]  # inside the pole (radius 2 cm)
    f = sheet.pole_force(x, np.zeros_like(x), -0.5)
    assert f[0, 5, 3, 0] == pytest.approx(sheet.K_POLE * 0.01)
    f[0, 5, 3] = 0
    assert np.abs(f).max() == 0  # the rest grid's nodes are all at 5 cm or more
    xf = sheet.flag_run((0.0, 10.0), t_end=0.05, settle=0.02)
    assert np.isfinite(xf).all()
    assert (sheet.pole_distance(xf, -0.5) > sheet.POLE_R).all()


def test_the_game_inputs_follow_the_scenario():
    """game_report.inputs: the wind steps at game.STEP_T to the preset's strength; the player's
    position and movement are the path's (here: stopping beside the blade)."""
    from bench.physics import game, game_report

    t = np.array([0.0, game.STEP_T, 10.0])
    w = game_report.inputs(game.SCENARIOS["wind_step"], t)["wind"]
    np.testing.assert_allclose(w[:, 0], [0, game_report.STRENGTH, game_report.STRENGTH])
    assert (w[:, 3] == 2 * np.pi * sc.GUST_HZ).all()
    # braking from x = -0.225 m (1.5^2 / (2 x 5)), reached at t = 0.275 / 1.5 = 0.183 s
    t = np.array([0.1, 0.2, 10.0])
    inp = game_report.inputs(game.SCENARIOS["stopping"], t)
    np.testing.assert_allclose(inp["player_position"][-1, :3], [0, sc.PLAYER_Y, sc.PLAYER_SIDE])
    brake = sc.PLAYER_V - 5.0 * (0.2 - (sc.PLAYER_V**2 / 10 + sc.PLAYER_X0) / -sc.PLAYER_V)
    np.testing.assert_allclose(inp["player_movement"][:, 0], [sc.PLAYER_V, brake, 0])
