"""Where 32-bit floats turn a declared range into NaN or another value (issue 28, "numerics
with no warning"): each case is one warning at the effect's line, with the figures of the
range and a hint; what float32 holds exactly stays silent."""

from __future__ import annotations

import pytest

from swaygen.compiler import check_file

SMALL = (
    "  = hint: 32-bit floats have no normal value below 1.2e-38, and GPUs may flush smaller "
    "ones to 0; use a larger value (1e-6 is a safe guard)"
)


def _warnings(body: str, param: str = "param r: float = 0.5 in [0, 1]") -> list[str]:
    src = f"effect e {{\n  {param}\n  {body}\n}}\n"
    (effect,) = check_file("t.sway", src)
    return [
        d.render(effect.sources).splitlines()[0] + "\n" + d.render(effect.sources).splitlines()[-1]
        for d in effect.warnings
        if not d.message.endswith("never used")
    ]


def test_a_guard_that_squares_below_the_smallest_normal_float_is_reported():
    assert _warnings("displace = normalize(vec3(0, max(r, 1e-20), 0))") == [
        "t.sway:3:14: warning: `normalize` of a vector whose squared length can underflow to 0 "
        "in 32-bit floats: its components are in ([0, 0], [1e-20, 1], [0, 0])\n"
        "  = hint: a vector shorter than 1.1e-19 squares below the smallest normal 32-bit float "
        "(NaN where the GPU flushes it): keep it longer, e.g. `max(r, 1e-6)`"
    ]


def test_a_guard_constant_that_is_subnormal_is_reported_once():
    assert _warnings("displace = vec3(0, 1e-10 / max(r, 1e-40), 0)") == [
        f"t.sway:3:37: warning: 1e-40 is a subnormal number as a 32-bit float\n{SMALL}"
    ]


def test_a_subnormal_range_bound_and_the_normalize_it_breaks():
    assert _warnings(
        "displace = normalize(vec3(r, 0, 0))", "param r: float = 1 in [1e-45, 10]"
    ) == [
        "t.sway:2:3: warning: `r`: its range's lower bound 1e-45 is a subnormal number as a "
        f"32-bit float\n{SMALL}",
        "t.sway:3:14: warning: `normalize` of a vector whose squared length can underflow to 0 "
        "in 32-bit floats: its components are in ([1e-45, 10], [0, 0], [0, 0])\n"
        "  = hint: a vector shorter than 1.1e-19 squares below the smallest normal 32-bit float "
        "(NaN where the GPU flushes it): keep it longer, e.g. `max(r, 1e-6)`",
    ]


def test_a_divisor_that_can_come_below_the_smallest_normal_float():
    assert _warnings("displace = vec3(0, 1e-3 / r, 0)", "param r: float = 1 in [1e-39, 1]") == [
        "t.sway:2:3: warning: `r`: its range's lower bound 1e-39 is a subnormal number as a "
        f"32-bit float\n{SMALL}",
        "t.sway:3:22: warning: division by a value that can be 0 in 32-bit floats: the divisor "
        "is in [1e-39, 1], which comes below the smallest normal 32-bit float (1.2e-38)\n"
        "  = hint: GPUs may flush it to 0 (inf or NaN): guard with a normal value, e.g. "
        "`x / max(d, 1e-6)`",
    ]


@pytest.mark.parametrize(
    ("param", "message"),
    [
        ("param k: float = 1e-50 in [0, 1]", "`k`: its default 1e-50 is 0 as a 32-bit float"),
        (
            "param k: float = 0.5 in [1e-50, 1]",
            "`k`: its range's lower bound 1e-50 is 0 as a 32-bit float",
        ),
    ],
)
def test_a_parameter_value_that_float32_makes_0_is_reported(param, message):
    assert _warnings("displace = vec3(0, k + 1, 0)", param) == [
        f"t.sway:2:3: warning: {message}\n{SMALL}"
    ]


def test_clamp_whose_bounds_cross_is_reported():
    assert _warnings("displace = vec3(0, clamp(r, 1, 0), 0)") == [
        "t.sway:3:22: warning: `clamp` bounds can cross: its min is in [1, 1], its max in "
        "[0, 0]\n"
        "  = hint: clamp(x, lo, hi) is undefined for lo > hi (targets differ): keep lo <= hi, or "
        "write min(max(x, lo), hi)"
    ]


def test_smoothstep_edges_equal_once_rounded_to_32_bits_are_reported():
    from swaygen.ir.float32 import f32

    assert f32(1.00000001) == 1.0
    (warning,) = _warnings("displace = vec3(0, smoothstep(1, 1.00000001, r), 0)")
    assert warning.startswith(
        "t.sway:3:22: warning: `smoothstep` edges can be equal (as 32-bit floats): edge0 is in "
        "[1, 1], edge1 in [1, 1]\n"
    )
    assert _warnings("displace = vec3(0, smoothstep(1, 1.0000002, r), 0)") == []  # 2 ulp apart


@pytest.mark.parametrize(
    ("param", "shown"),
    [
        ("param tint: vec4 = vec4(70000, 1, 1, 1)", "`tint` can be 70000"),
        ("param alpha_cutoff: float = 0.5 in [0, 100000]", "`alpha_cutoff` can be 100000"),
    ],
)
def test_a_fragment_uniform_past_mediump_is_reported(param, shown):
    name = shown.split("`")[1]
    assert _warnings("displace = vec3(0, 1, 0)", param) == [
        f"t.sway:2:3: warning: {shown}: past the range of GLSL ES 1.00's mediump floats "
        "(guaranteed to 16384)\n"
        f"  = hint: the GLSL ES 1.00 fragment shader declares `{name}` mediump (fp16 on mobile "
        "GPUs: at most 65504, and only 2^14 guaranteed): keep it within [-16384, 16384]"
    ]


def test_values_float32_holds_stay_silent():
    from swaygen.ir.float32 import too_small

    assert _warnings("displace = normalize(vec3(0, max(r, 1e-6), 0)) * 1e-30") == []
    assert _warnings("displace = vec3(0, clamp(1, 0, 1), 0)", "param tint: vec4 = vec4(2)") == []
    assert too_small(2.0**-126) is None and too_small(2.0**-127) == "a subnormal number"
    assert too_small(2.0**-151) == "0" and too_small(0.0) is None


def test_world_normal_of_a_zero_mesh_normal_is_zero_not_nan_on_every_executing_target():
    """A degenerate vertex (mesh normal 0) made `world_normal` normalize(0): NaN on Mesa and
    naga; now a zero vector there and in the reference, and a unit normal elsewhere."""
    import numpy as np

    from swaygen.compiler import compile_file
    from swaygen.execute.gpu import (
        ir_displaced,
        random_case,
        run_glsl,
        run_wgsl,
        world_positions,
    )

    src = "effect e {\n  param k: float = 1 in [0, 2]\n  displace = world_normal * k\n}\n"
    (ce,) = compile_file("t.sway", targets=["glsl100", "glsl300es", "wgsl"], text=src)
    cv = ce.variants[0]
    mv = ce.manifest()["variants"][0]
    vertices = {
        "position": np.array([[1.0, 0.5, 2.0], [0.0, 1.0, 0.0]]),
        "normal": np.array([[0.0, 0.0, 0.0], [0.0, 2.0, 0.0]]),  # zero, and not unit length
        "color": np.ones((2, 4)),
        "uv0": np.full((2, 2), 0.5),
    }
    values, _ = random_case(mv, np.random.default_rng(3), n=2)
    k = next(u["name"] for u in mv["uniforms"] if u["name"] == "k")
    values[k] = np.asarray(1.0)
    world = ir_displaced(cv, mv, values, vertices)
    assert np.isfinite(world).all()
    offset = world - world_positions(values, vertices, mv)
    assert offset[0].tolist() == [0.0, 0.0, 0.0]  # the zero normal: no displacement
    assert np.linalg.norm(offset[1]) == pytest.approx(1.0)  # a unit normal, times k = 1
    for target in ("glsl100", "glsl300es"):
        files = cv.files[target]
        got = run_glsl(files["vertex"][1], files["fragment"][1], mv, values, vertices)
        assert np.isfinite(got).all(), target
        np.testing.assert_allclose(got, world, atol=1e-4, err_msg=target)
    got = run_wgsl(cv.files["wgsl"]["module"][1], mv, values, vertices)
    assert np.isfinite(got).all()
    np.testing.assert_allclose(got, world, atol=1e-4)
