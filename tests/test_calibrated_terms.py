"""The calibrated standard terms of issue 9 (bend_blade, wind_mode): the bend keeps the blade's
length for any tip offset (analytic, through the IR evaluator), the first-mode wind has the
oscillator's gain and lag, and both compile and validate on every target."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from bench.physics import blade  # noqa: E402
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
    assert worst < 0.02
    assert worst > 0.005  # it does saturate at about 1 %, not by freezing the blade


def test_bend_follows_the_beam_profile_for_small_offsets(bend):
    v = _bent(bend, (0.01, 0.3, 0.0))  # the y part is ignored: the drop comes from the length
    xi = np.linspace(0, 1, blade.N + 1)
    assert np.allclose(v[:, 0], 0.01 * xi**2 * (6 - 4 * xi + xi**2) / 3, rtol=1e-3, atol=1e-9)
    # the drop at the tip: G(1) |tip|^2 / L with G(1) = 4/7
    assert blade.L - v[-1, 1] == pytest.approx(4 / 7 * 0.01**2 / 0.5, rel=0.01)


def test_wind_mode_has_the_oscillators_gain_and_lag():
    p = T.probe("wind_mode(wind, stiffness, time, 0.5, 1000) * bend_stiffness")
    # a long blade (1 km): the linear range. At w = wn the first mode's gain is wn / (2 sigma)
    # and its lag pi / 2, times its modal share 1.015 (the higher modes' -0.015 is in phase)
    wn = 2 * np.pi * 1.494
    gain, lag = T.wind_gain(p, 1.0, 1.494)
    assert gain == pytest.approx(1.015 * wn / 2, rel=0.01)
    assert lag == pytest.approx(np.pi / 2, abs=0.02)
    # a stiffer blade: higher natural frequency (sqrt(s)), so at 1.494 Hz nearly static
    gain4, lag4 = T.wind_gain(p, 4.0, 1.494)
    assert gain4 == pytest.approx(1.015 / (1 - 0.25) - 0.015, rel=0.02)
    assert lag4 < 0.2


def test_calibrated_terms_stay_under_100_ir_operations(bend):
    for expr in (
        "bend_blade(vec3(tip_x, tip_y, tip_z), bend_stiffness, blade_length)",
        "wind_mode(wind, stiffness, time, 0.5, blade_length)",
    ):
        p = T.probe(expr, params=TIP + LEN)
        assert sum(1 for _ in walk(p.node)) <= 100


SPEC = """import std
effect calibrated {
  layout crysis
  param stiffness: float = 1 in [0.1, 20]
  param blade_length: float = 0.5 in [0.01, 10]
  param gust: float = 0.5 in [0, 1]
  input time: float @time
  input wind: vec4 @wind "xyz = direction * static tip offset at s = 1 (m), w = gust (rad/s)"
  variants { alpha: discard }
  displace = bend_blade(wind_mode(wind, stiffness, time, gust, blade_length), bend_stiffness, blade_length)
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
    p = T.probe("wind_mode(wind, stiffness, time, 0.5, 0.5) * bend_stiffness")
    vertex = T.vertex_values(p.channels)
    t = np.linspace(0, 3, 31)
    inputs = sc.frame_inputs("wind", t, {"wind_scale": 0.05})
    later = {**inputs, "time": t + 3600}
    for s in (0.1, 1.0, 8.0):
        a = T.displacement(p, inputs, {"stiffness": s}, vertex)
        b = T.displacement(p, later, {"stiffness": s}, vertex)
        assert np.allclose(a, b, atol=1e-9)
