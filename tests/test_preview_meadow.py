"""`swaygen preview` of an effect with a field (spec/meadow.sway, the `meadow` scene): the
field's update pass runs on the CPU each frame (the IR's NumPy evaluation) from the scenario's
per-frame inputs, and the emitted vertex stage reads it. Renders are small (80x60)."""

from __future__ import annotations

import numpy as np
import pytest
from needs import ROOT, unavailable

import swaygen
from swaygen.ir import field_eval as fe
from swaygen.ir.field import pass_node
from swaygen.ir.specialize import specialize
from swaygen.preview import NoGPU, Scenario, render
from swaygen.preview.meadow import DECK, PATHS, meadow
from swaygen.preview.render import open_context

SIZE = (80, 60)
N = 256  # the meadow's field: 256 x 256 texels of 5 cm


@pytest.fixture(scope="module")
def ctx():
    try:
        context = open_context()
    except NoGPU as exc:
        unavailable("an EGL context (Mesa llvmpipe)", str(exc))
    yield context
    context.release()


@pytest.fixture(scope="module")
def effect():
    (ce,) = swaygen.compile_file(ROOT / "spec/meadow.sway", targets=["glsl300es"])
    return ce


@pytest.fixture(scope="module")
def clip(ctx, effect):
    """The default scenario (3 players: p16) over 32 frames at 16 fps, 2 s."""
    return render(effect, Scenario(frames=32), SIZE, ctx=ctx, keep_fields=True)


def _at(frame: dict, x: float, z: float) -> np.ndarray:
    """The field's state at the cell of world xz, as field_at reads it (cell mod size)."""
    state, _origin = frame["trample"]
    k = np.floor(np.array([x, z]) * 20).astype(int) % N
    return state.reshape(N, N, 4)[k[1], k[0]]


def test_the_meadow_scene_is_picked_and_draws_every_player(clip):
    assert clip.scene.name == "meadow" and clip.cells[0].label == "meadow_discard_p16"
    assert len(clip.fields) == 32
    # the bridge player stands on the deck, the walkers on the ground
    first = clip.players[0]
    assert first.tolist() == [list(p[0][1:]) for p in PATHS]
    assert first[0, 1] == DECK == 1.0
    assert "texture wind_noise: a built-in smooth pattern (linear, repeat)" in clip.notes


def test_the_previews_field_is_a_direct_field_eval_run(clip, effect):
    """The same frames by field_eval directly, from the scenario's inputs as a driver passes
    them: the variant's 16 slots (the 13 unused out of reach), dt = 1 / fps, the window on
    player 0 (the bridge player at x 1.1, z -1.1: origin floor(22, -22) - 128). The preview
    binds the state as float32, exactly the float64 state rounded."""
    eff = effect.effect
    (f,) = eff.fields
    variant = next(cv.variant for cv in effect.variants if cv.name == "meadow_discard_p16")
    node = specialize(eff, variant, pass_node(eff.graph, f))
    params = {u.name: np.float64(u.default) for u in eff.uniforms
              if u.kind == "param" and isinstance(u.default, float)}  # fmt: skip
    scenario, scene = Scenario(frames=32), meadow()
    state, prev = np.zeros((N * N, 4)), None
    for t, shown in zip(scenario.times(), clip.fields, strict=True):
        pos, mov = scenario.players_at(t, 16, scene)
        origin = fe.window_origin(f, pos[0, [0, 2]])
        before = fe.first_prev_origin(f, origin) if prev is None else prev
        values = {**params, "dt": 1 / 16, "time": t, "player_position": pos,
                  "player_movement": mov, "wind": scenario.wind_at(t, scene)}  # fmt: skip
        state = fe.step(f, node, state, origin, before, values)
        prev = origin
        assert shown["trample"][1].tolist() == origin.tolist() == [-106.0, -150.0]
        assert np.array_equal(shown["trample"][0], state.astype(np.float32))
    assert np.abs(state[:, :2]).max() > 0.1  # the walkers did bend blades


def test_the_player_on_the_bridge_bends_nothing(ctx, effect, clip):
    """Alone (--players 1: the p1 variant), the bridge player's body (centre 1.4 m up, 0.25 m
    radius) is 0.65 m above the 0.5 m tips: every texel stays exactly at init, 0; and with the
    walkers on, nothing within 0.5 m of the cell under it moves (no walker comes near)."""
    alone = render(effect, Scenario(frames=6, players=1), SIZE, ctx=ctx, keep_fields=True)
    assert alone.cells[0].label == "meadow_discard_p1"
    for frame in alone.fields:
        assert not frame["trample"][0].any()
    x, _y, z = PATHS[0][0][1:]
    for frame in clip.fields:
        for dx in np.arange(-0.5, 0.51, 0.05):
            for dz in np.arange(-0.5, 0.51, 0.05):
                assert not _at(frame, x + dx, z + dz).any()


def test_a_trail_remains_after_a_walker_passes(clip):
    """Walker 1 (along z = 0.7, 1.47 m/s from x = -2) passes the blade at x = -1: its tip lean
    peaks as the body leaves it, then springs back as the blade's damped first mode (omega
    9.39 rad/s, sigma 1/s): 1 s (16 frames) after the peak it still leans over 30 % of the
    peak, with the walker (stopped at x = 0.2) 1.2 m away; a blade 0.6 m beside the lane never moves."""
    lean = np.array([np.linalg.norm(_at(frame, -1.0, 0.7)[:2]) for frame in clip.fields])
    peak = int(lean.argmax())
    assert lean[:9].max() == 0 and peak == 13  # reached at frame 9, 0.56 s: 1.47 m/s * 0.56 s
    assert 0.49 < lean[peak] < 0.5  # pressed near flat (0.5 m blade)
    later = lean[peak + 16] / lean[peak]
    assert round(later, 3) == 0.340
    walker = clip.players[peak + 16][1]
    assert round(np.hypot(walker[0] + 1.0, walker[2] - 0.7), 9) == 1.2  # stopped at x = 0.2
    for frame in clip.fields:
        assert not _at(frame, -1.0, 1.3).any()
