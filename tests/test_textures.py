"""Texture parameters (issue 23, item 1): the language, the checker, the evaluator's sampling,
every target's spelling, and execution on Mesa (GLSL ES 3.00) and naga/llvmpipe (WGSL) against
the NumPy evaluation of the IR."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from swaygen.compiler import check_file, compile_file
from swaygen.diagnostics import SwayError
from swaygen.execute.gpu import texture_pattern
from swaygen.ir.effect import Sampler
from swaygen.ir.ranges import value_range
from swaygen.ir.sampling import TextureData, bound, sample, texel_step

HERE = Path(__file__).parent / "textures"
WIND = HERE / "wind_texture.sway"
PROBE = HERE / "probe.sway"


def _errors(text: str) -> list[str]:
    with pytest.raises(SwayError) as info:
        check_file("t.sway", text)
    return [f"{d.span.line}: {d.message}" for d in info.value.diagnostics]


def _effect(body: str) -> str:
    return "effect t {\n  param tex: texture2d = gray\n" + body + "\n}\n"


def test_declaration_and_manifest():
    (ce,) = compile_file(WIND)
    m = ce.manifest()
    noise, mask = m["textures"]
    assert (noise["name"], noise["default"], noise["filter"], noise["wrap"]) == (
        "wind_noise", "gray", "linear", "repeat",
    )  # fmt: skip
    assert noise["default_rgba"] == [0.5, 0.5, 0.5, 1.0]
    assert mask["sampler"]["address_u"] == "clamp-to-edge"
    assert noise["bind"]["wgsl"] == {
        "group": 1, "name": "wind_noise", "binding": 3,
        "sampler": "sway_sampler_wind_noise", "sampler_binding": 4,
    }  # fmt: skip
    assert mask["bind"]["hlsl"]["register"] == "t2"
    assert noise["bind"]["urp"] == {
        "property": "_WindNoise", "texel_size": "_WindNoise_TexelSize",
        "sampler": "sampler_WindNoise",
    }  # fmt: skip
    assert "glsl100" not in noise["bind"]
    (variant,) = m["variants"]
    assert variant["omitted"] == {
        "glsl100": "samples 2 texture(s) in the vertex stage (`wind_noise`, `mask`); "
        "GLSL ES 1.00 / WebGL 1 guarantees 0 vertex texture units"
    }
    (warning,) = [w for w in ce.warnings if "glsl100" in w.message]
    assert warning.span.line == 5  # the effect's line
    assert warning.message.startswith("target glsl100 builds no variant of `wind_texture`: ")


def test_every_target_spells_the_sample():
    (ce,) = compile_file(WIND)
    (cv,) = ce.variants
    text = {t: "\n".join(x for _, x in files.values()) for t, files in cv.files.items()}
    assert "textureLod(mask, sway_uv, 0.0)" in text["glsl300es"]
    assert "uniform highp sampler2D mask;" in text["glsl300es"]
    assert "textureSampleLevel(mask, sway_sampler_mask, sway_uv, 0.0)" in text["wgsl"]
    assert "@group(1) @binding(5) var mask: texture_2d<f32>;" in text["wgsl"]
    assert "mask.SampleLevel(sway_sampler_mask, sway_uv, 0.0)" in text["hlsl"]
    assert "Texture2D mask : register(t2);" in text["hlsl"]
    assert "tex2Dlod(_Mask, float4(sway_uv, 0.0, 0.0))" in text["unity"]
    assert "float4 _Mask_TexelSize;" in text["unity"]
    assert "SAMPLE_TEXTURE2D_LOD(_Mask, sampler_Mask, sway_uv, 0.0)" in text["urp"]
    assert "SAMPLER(sampler_Mask);" in text["urp"]
    assert "UnityTexture2D _Mask" in text["urp"]  # the Shader Graph include's port
    assert (
        "uniform sampler2D mask : hint_default_white, filter_nearest, repeat_disable;"
        in text["godot"]
    )
    assert "textureLod(mask, sway_uv, 0.0)" in text["godot"]
    assert "uniform highp sampler2D mask;" in text["three"]
    assert "export function configureTexture(texture, name)" in text["three"]


def test_godot_has_no_mirrored_repeat():
    (ce,) = compile_file(PROBE)
    (cv,) = ce.variants
    assert cv.omitted["godot"] == (
        "wraps `mirrored` with `mirror`; Godot 4's sampler hints have no mirrored repeat"
    )


@pytest.mark.parametrize(
    ("body", "expected"),
    [
        ("  let t = tex;\n  displace = vec3(0)", "3: `tex` is a texture; it can only be the first argument of `sample_level`"),
        ("  displace = sample_level(1.0, uv, 0.0).xyz", "3: the first argument of `sample_level` is a texture parameter, not a float"),
        ("  displace = sample_level(tex, world, 0.0).xyz", "3: the uv of `sample_level` is a vec2 in texture space, not a vec3"),
        ("  displace = sample_level(tex, uv).xyz", "3: `sample_level` takes 3 argument(s), got 2"),
        ("  displace = sample_level(tex, uv, uv).xyz", "3: the level of `sample_level` is a float, not a vec2"),
        ("  param k: float = 1 filter linear\n  displace = vec3(k)", "3: `filter` is a texture's sampler state; `k` is a float"),
        ("  input n: texture2d\n  displace = vec3(0)", "3: a texture is a material parameter, not a per-frame input"),
    ],
)  # fmt: skip
def test_misuse_is_reported_at_its_line(body, expected):
    assert expected in _errors(_effect(body))


def test_bad_defaults_and_sampler_states():
    errors = _errors(
        "effect t {\n  param a: texture2d = grey\n  param b: texture2d = white filter cubic\n"
        "  param c: texture2d = white wrap clamp wrap repeat\n  displace = vec3(0)\n}\n"
    )
    assert errors == [
        "2: a texture's default is one of white, black, gray, normal",
        "3: unknown filter `cubic`",
        "4: `wrap` is given twice",
    ]


def test_sample_range_is_unorm_unless_declared():
    text = (
        "effect t {\n  param a: texture2d = black\n  param b: texture2d = black in [-2, 3]\n"
        "  displace = sample_level(a, uv, 0.0).xyz + sample_level(b, uv, 0.0).xyz\n}\n"
    )
    (eff,) = check_file("t.sway", text)
    first, second = eff.displacement.args
    assert value_range(first, eff.uniforms, eff.axes) == ((0.0, 1.0),) * 3
    assert value_range(second, eff.uniforms, eff.axes) == ((-2.0, 3.0),) * 3


def test_numpy_sampling_filters_and_wraps():
    texels = np.array([[[0.0] * 4, [1.0] * 4], [[0.5] * 4, [0.25] * 4]])  # row 0 at v = 0
    linear = TextureData(texels, "linear", "repeat")
    uv = np.array([[0.25, 0.25], [0.5, 0.25], [0.0, 0.0], [0.5, 0.5]])
    # texel centres at 0.25 and 0.75: between them halfway, and across the repeat at 0
    assert sample(linear, uv)[:, 0].tolist() == [0.0, 0.5, 0.4375, 0.4375]
    clamp = TextureData(texels, "linear", "clamp")
    assert sample(clamp, uv[2:3])[0, 0] == 0.0
    mirror = TextureData(texels, "nearest", "mirror")
    # u in [1, 1.5) mirrors to texel 1, [1.5, 2) to texel 0
    assert sample(mirror, np.array([[1.2, 0.2], [1.7, 0.2], [-0.2, 0.2]]))[:, 0].tolist() == [
        1.0, 0.0, 0.0,
    ]  # fmt: skip
    assert texel_step(linear) == 1.0


def _case():
    (ce,) = compile_file(PROBE, targets=["glsl300es", "wgsl"])
    (cv,) = ce.variants
    m = ce.manifest()["variants"][0]
    rng = np.random.default_rng(23)
    n = 2048
    uv = rng.uniform(0, 1, (n, 2))
    # nearest: keep the coordinates away from texel edges (a float32 rounding there flips texels)
    t = (uv * 1.5 - 0.25) * 4
    keep = np.all(np.abs(t - np.round(t)) > 1e-3, axis=1)
    uv = uv[keep]
    n = len(uv)
    vertices = {"position": rng.uniform(-2, 2, (n, 3)), "uv0": uv, "normal": np.zeros((n, 3))}
    vertices["color"] = np.ones((n, 4))
    values = {
        "model": np.eye(4),
        "view_projection": np.eye(4),
        "tint": np.ones(4),
        "alpha_cutoff": np.array([0.5]),
    }
    texels = {
        "pattern": texture_pattern(8, 8, 1),
        "cells": texture_pattern(4, 4, 2),
        "mirrored": texture_pattern(8, 4, 3),
    }
    samplers = {u.name: u.sampler for u in ce.effect.uniforms if u.is_texture}
    data = {k: bound(v / 255.0, samplers[k]) for k, v in texels.items()}
    world = np.c_[vertices["position"]]
    ir = __import__("swaygen.ir.evaluate", fromlist=["evaluate"]).evaluate(
        cv.displacement,
        data,
        {
            "world": world,
            "uv": uv,
            "position": world,
            "color": vertices["color"],
            "normal": vertices["normal"],
        },
    )
    gpu = {k: (v, samplers[k].filter, samplers[k].wrap) for k, v in texels.items()}
    # The bound per component, from the sampling rules GL ES 3.0 / Vulkan allow: bilinear
    # weights with 4 sub-texel bits (Vulkan's minimum subTexelPrecisionBits), in each direction,
    # times the largest neighbour step; the filtered value rounded to 8 bits; the uv's float32
    # rounding (|uv * 3 - 1| < 2: 2 ulp) times the texture size and step; nearest: exact.
    steps = np.array([texel_step(data[k]) for k in ("pattern", "cells", "mirrored")])
    uv_error = 2 * 2.0**-23 * 2 * np.array([8, 0, 8])
    bound_ = np.where([True, False, True], steps * (2 * 2.0**-4 + uv_error) + 2.0**-8, 2.0**-8)
    return cv, m, values, vertices, ir, gpu, bound_


def test_mesa_glsl300es_samples_as_the_ir():
    from swaygen.execute.gpu import run_glsl

    cv, m, values, vertices, ir, gpu, bound_ = _case()
    files = cv.files["glsl300es"]
    out = run_glsl(
        files["vertex"][1], files["fragment"][1], m, values, vertices,
        displacement_only=True, textures=gpu,
    )  # fmt: skip
    err = np.max(np.abs(out - ir), axis=0)
    print("glsl300es max |gpu - ir| per component:", err, "bound:", bound_)
    assert np.all(err <= bound_)


def test_wgsl_samples_as_the_ir():
    from swaygen.execute.gpu import OFFSET_PROBE, run_wgsl

    cv, m, values, vertices, ir, gpu, bound_ = _case()
    out = run_wgsl(cv.files["wgsl"]["module"][1], m, values, vertices, OFFSET_PROBE, textures=gpu)
    err = np.max(np.abs(out - ir), axis=0)
    print("wgsl max |gpu - ir| per component:", err, "bound:", bound_)
    assert np.all(err <= bound_)


def test_default_texture_rgba():
    assert Sampler("normal").rgba == (0.5, 0.5, 1.0, 1.0)


def test_verify_runs_textures_where_its_runners_bind_them():
    from swaygen.verify.engine import verify_effect

    targets = ["glsl300es", "wgsl", "godot", "hlsl", "urp", "unity"]
    (ce,) = compile_file(WIND, targets=targets)
    rows = {r.target: r for r in verify_effect(ce, targets)}
    for target in targets:
        row = rows[target]
        print(f"verify {target}: max abs {row.max_abs:.3g}, err/bound {row.ratio:.3f}")
        assert not row.skipped and row.vertices >= 512 and row.ok and row.ratio > 0


def test_verify_says_why_a_runner_cannot_bind_textures(monkeypatch):
    import dataclasses

    from swaygen.verify import engine

    real = engine.runner
    plain = dataclasses.replace(real("wgsl"), textures=False, no_textures="no textures here")
    monkeypatch.setattr(engine, "runner", lambda t: plain if t == "wgsl" else real(t))
    (ce,) = compile_file(WIND, targets=["wgsl"])
    (row,) = engine.verify_effect(ce, ["wgsl"])
    assert (row.skipped, row.vertices, row.ok) == ("no textures here", 0, True)


def test_a_wrong_sampler_state_exceeds_the_bound():
    """The comparison can fail: `pattern` bound with nearest filtering instead of linear."""
    from swaygen.execute.gpu import run_glsl

    cv, m, values, vertices, ir, gpu, bound_ = _case()
    texels, _filter, wrap = gpu["pattern"]
    gpu = {**gpu, "pattern": (texels, "nearest", wrap)}
    files = cv.files["glsl300es"]
    out = run_glsl(
        files["vertex"][1], files["fragment"][1], m, values, vertices,
        displacement_only=True, textures=gpu,
    )  # fmt: skip
    err = np.max(np.abs(out - ir), axis=0)
    assert err[0] > bound_[0] and err[1] <= bound_[1]


def test_a_partial_build_keeps_the_other_targets_texture_bindings(tmp_path):
    import json
    import subprocess
    import sys

    def build(*targets: str) -> dict:
        flags = [x for t in targets for x in ("-t", t)]
        cmd = [sys.executable, "-m", "swaygen", "build", "--no-validate", str(WIND), *flags]
        proc = subprocess.run([*cmd, "-o", str(tmp_path)], capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr
        return json.loads((tmp_path / "wind_texture" / "manifest.json").read_text())

    assert list(build("wgsl")["textures"][0]["bind"]) == ["wgsl"]
    assert list(build("hlsl")["textures"][0]["bind"]) == ["hlsl", "wgsl"]
