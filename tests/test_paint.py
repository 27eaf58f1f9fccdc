"""`swaygen paint` on real game meshes (tests/meshes: Kenney's grass, trees and flag, which
nobody modelled for swaygen): the Khronos glTF validator before and after, every accessor the
paint does not replace byte-identical, and the painted channels checked against the rules
(swaygen.ir.channels)."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from needs import ROOT, unavailable

import swaygen
from swaygen.compiler import check_file
from swaygen.ir.channels import MEANINGS
from swaygen.paint import ATTRIBUTE, COMPONENT
from swaygen.paint import gltf as G
from swaygen.paint.geometry import weld

MESHES = ROOT / "tests" / "meshes"
# (mesh, preset, the shipped spec whose channels are painted)
CASES = [
    ("grass.glb", "grass", "spec/foliage.sway"),
    ("grass-trees.glb", "tree", "spec/foliage.sway"),
    ("flag.glb", "flag", "spec/cloth.sway"),
]


def _paint(src: Path, out: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "swaygen", "paint", str(src), "-o", str(out), *args],
        cwd=ROOT, capture_output=True, text=True, timeout=120,
    )  # fmt: skip


@pytest.fixture
def meshes(tmp_path: Path) -> Path:
    """A copy of tests/meshes (the models refer to Textures/colormap.png beside them)."""
    shutil.copytree(MESHES, tmp_path / "meshes")
    return tmp_path / "meshes"


def _channels(spec: str) -> dict[str, tuple[str, int]]:
    """channel -> (glTF attribute, component) of every effect in spec."""
    out = {}
    for effect in check_file(ROOT / spec):
        for c in effect.channels:
            out[c.name] = (ATTRIBUTE[c.attribute], COMPONENT[c.components[0]])
    return out


def _validate(path: Path) -> dict:
    from swaygen.paint.validator import validate_gltf
    from swaygen.validate.model import ValidatorUnavailable

    try:
        return validate_gltf(path)
    except ValidatorUnavailable as exc:
        unavailable("the Khronos glTF validator", str(exc), ": python -m swaygen.paint.validator")
        raise


def _problems(report: dict) -> set[tuple[str, str]]:
    """Errors and warnings (severity 0 and 1), as (code, pointer)."""
    return {(m["code"], m.get("pointer", "")) for m in report["issues"]["messages"]
            if m["severity"] <= 1}  # fmt: skip


@pytest.mark.parametrize(("name", "preset", "spec"), CASES)
def test_painted_file_validates_as_before_and_keeps_every_other_accessor(
    meshes: Path, name: str, preset: str, spec: str
):
    src = meshes / name
    out = meshes / f"painted-{name}"
    before = _validate(src)
    assert before["issues"]["numErrors"] == 0, before["issues"]["messages"]
    proc = _paint(src, out, "--effect", spec, "--preset", preset)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    after = _validate(out)
    assert _problems(after) == _problems(before) == set()
    a, b = G.load(src), G.load(out)
    # every accessor of the source is still there with the same bytes
    assert len(b.gltf.accessors) == len(a.gltf.accessors) + 1  # one new COLOR_0
    for i in range(len(a.gltf.accessors)):
        assert _raw(b, i) == _raw(a, i), f"accessor {i} changed"
    # and the rest of the document is what it was: materials, images, nodes, samplers
    for part in ("materials", "images", "textures", "samplers", "nodes", "scenes"):
        assert _plain(getattr(b.gltf, part)) == _plain(getattr(a.gltf, part)), part
    assert b.gltf.extensionsUsed == a.gltf.extensionsUsed


def _raw(doc, index: int) -> bytes:
    acc = doc.gltf.accessors[index]
    view = doc.gltf.bufferViews[acc.bufferView]
    start = (view.byteOffset or 0) + (acc.byteOffset or 0)
    return bytes(doc.blob[start : (view.byteOffset or 0) + view.byteLength])


def _plain(objects) -> list:
    return [o.to_dict() if hasattr(o, "to_dict") else o for o in objects or []]


def _painted(meshes: Path, name: str, preset: str, spec: str, *args: str):
    out = meshes / f"painted-{name}"
    proc = _paint(meshes / name, out, "--effect", spec, "--preset", preset, *args)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    doc = G.load(out)
    prim = doc.gltf.meshes[0].primitives[0]
    position = G.read_accessor(doc, prim.attributes.POSITION)
    mesh = weld(position, G.indices(doc, prim))
    values = {}
    for channel, (attribute, component) in _channels(spec).items():
        values[channel] = G.read_accessor(doc, getattr(prim.attributes, attribute))[:, component]
    return mesh, values, proc.stdout


@pytest.mark.parametrize(("name", "preset"), [("grass.glb", "grass"), ("grass-trees.glb", "tree")])
def test_plants_follow_the_rules(meshes: Path, name: str, preset: str):
    mesh, values, stdout = _painted(meshes, name, preset, "spec/foliage.sway")
    loose, phase, flutter = values["bend_stiffness"], values["phase"], values["edge_flutter"]
    h = mesh.position[:, 1]
    plant = _plants_by_phase(mesh, phase, loose)
    # Kenney's tuft: 4 blades; the tile: 4 trees (trunk and two cones each) and the ground
    assert ", 4 plant(s)" in stdout and len(plant) == 4
    for members in plant.values():
        order = np.argsort(h[members], kind="stable")
        lv = loose[members][order]
        assert np.all(np.diff(lv) >= -1e-6), "looseness must not fall with height in a plant"
        assert lv[0] == 0.0 and lv[-1] == pytest.approx(1.0, abs=1e-6)  # root 0, tip 1
        assert np.ptp(phase[members]) == 0.0  # one phase per plant
    assert np.all((0 <= flutter) & (flutter <= loose + 1e-6))  # nothing flutters at a root
    assert len({float(p) for p in phase if p}) == 4  # the plants do not share a phase


def _plants_by_phase(mesh, phase, loose) -> dict[float, np.ndarray]:
    """The vertices of each plant, grouped by the phase paint gave it (the ground, which never
    moves, has phase 0 and looseness 0 and is left out)."""
    out = {}
    for p in np.unique(phase):
        members = np.flatnonzero(phase == p)
        if p == 0 and not loose[members].any():
            continue
        out[float(p)] = members
    return out


def test_the_flag_is_pinned_at_its_pole(meshes: Path):
    mesh, values, _ = _painted(meshes, "flag.glb", "flag", "spec/cloth.sway")
    loose = values["loose"]
    point_loose = np.zeros(len(mesh.points))
    point_loose[mesh.point] = loose
    moving = {int(p) for p in np.unique(mesh.piece[point_loose > 0])}
    assert len(moving) == 1  # the cloth; the base, the pole and its two rings stay still
    cloth = np.flatnonzero(mesh.piece == moving.pop())
    r = np.linalg.norm(mesh.points[cloth][:, [0, 2]], axis=1)  # the pole stands on y
    order = np.argsort(r)
    assert np.all(np.diff(point_loose[cloth][order]) >= -1e-6)
    assert point_loose[cloth][order[0]] == 0.0 and point_loose[cloth][order[-1]] == 1.0


def test_existing_channels_are_kept_unless_overwrite(meshes: Path):
    first = meshes / "painted-grass.glb"
    assert _paint(meshes / "grass.glb", first, "--effect", "spec/foliage.sway").returncode == 0
    again = meshes / "again.glb"
    proc = _paint(first, again, "--effect", "spec/foliage.sway", "--seed", "7")
    assert proc.returncode == 0, proc.stderr
    kept = [line for line in proc.stderr.splitlines() if line.startswith("warning: kept")]
    assert len(kept) == len(_channels("spec/foliage.sway"))
    a, b = G.load(first), G.load(again)
    colour = a.gltf.meshes[0].primitives[0].attributes.COLOR_0
    assert b.gltf.meshes[0].primitives[0].attributes.COLOR_0 == colour  # untouched
    proc = _paint(first, again, "--effect", "spec/foliage.sway", "--seed", "7", "--overwrite")
    assert proc.returncode == 0 and "warning" not in proc.stderr
    b = G.load(again)
    new = G.read_accessor(b, b.gltf.meshes[0].primitives[0].attributes.COLOR_0)
    old = G.read_accessor(a, colour)
    g = _channels("spec/foliage.sway")["phase"][1]
    assert not np.array_equal(new[:, g], old[:, g])  # another seed, other phases
    others = [k for k in range(4) if k != g]
    assert np.array_equal(new[:, others], old[:, others])  # the geometry's rules: the same


def test_the_same_input_paints_the_same_bytes(meshes: Path):
    a, b = meshes / "a.glb", meshes / "b.glb"
    for out in (a, b):
        assert (
            _paint(meshes / "grass-trees.glb", out, "--effect", "spec/foliage.sway").returncode == 0
        )
    assert a.read_bytes() == b.read_bytes()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["-o", "{mesh}"], "write the painted mesh to a new file"),
        (["-o", "{dir}/x.obj"], "name a .glb or .gltf file"),
    ],
)
def test_bad_output_is_refused(meshes: Path, args, message):
    mesh = meshes / "grass.glb"
    args = [a.format(mesh=mesh, dir=meshes) for a in args]
    proc = subprocess.run(
        [sys.executable, "-m", "swaygen", "paint", str(mesh), "--effect", "spec/foliage.sway", *args],
        cwd=ROOT, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 2 and message in proc.stderr, proc.stderr
    assert mesh.read_bytes() == (MESHES / "grass.glb").read_bytes()


def test_not_a_gltf_file_is_a_clear_error(meshes: Path):
    bad = meshes / "bad.glb"
    bad.write_bytes(b"not a mesh")
    proc = _paint(bad, meshes / "out.glb", "--effect", "spec/foliage.sway")
    assert proc.returncode == 2, proc.stderr
    assert "bad.glb is not a glTF 2.0 file" in proc.stderr and "Traceback" not in proc.stderr
    assert not (meshes / "out.glb").exists()


def test_a_channel_without_a_meaning_is_refused(meshes: Path, tmp_path: Path):
    spec = tmp_path / "mine.sway"
    spec.write_text(
        "effect mine {\n  channel wobble = color.r\n  displace = vec3(wobble, 0, 0)\n}\n"
    )
    proc = _paint(meshes / "grass.glb", meshes / "out.glb", "--effect", str(spec))
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert "channel `wobble` (color.r) has no standard meaning" in proc.stderr
    known = ", ".join(sorted(MEANINGS))
    assert known in proc.stderr


def test_docs_show_the_rules_as_the_code_has_them():
    from swaygen.ir.channels import markdown_table

    text = (ROOT / "docs" / "paint.md").read_text("utf-8")
    between = text.split("<!-- channels:begin -->\n", 1)[1].split("<!-- channels:end -->", 1)[0]
    assert between == markdown_table()


def _verify(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "swaygen", "verify", *args, "-t", "glsl300es"],
        cwd=ROOT, capture_output=True, text=True, timeout=600,
        env={**__import__("os").environ, "COLUMNS": "200", "NO_COLOR": "1"},
    )  # fmt: skip


def test_verify_runs_on_the_painted_mesh(meshes: Path):
    painted = meshes / "painted-grass.glb"
    assert _paint(meshes / "grass.glb", painted, "--effect", "spec/foliage.sway").returncode == 0
    proc = _verify("spec/foliage.sway", "--mesh", str(painted), "--cases", "1")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    (effect,) = check_file(ROOT / "spec/foliage.sway")
    variants = len(effect.variants())
    assert f"verify --mesh painted-grass.glb: {variants} variant rows, 0 failed" in proc.stdout
    doc = G.load(painted)
    vertices = doc.gltf.accessors[doc.gltf.meshes[0].primitives[0].attributes.POSITION].count
    assert f"1 case(s) x {vertices} vertices of painted-grass.glb each" in proc.stdout


def test_verify_fails_an_effect_that_moves_what_is_painted_still(meshes: Path, tmp_path: Path):
    painted = meshes / "painted-flag.glb"
    proc = _paint(meshes / "flag.glb", painted, "--effect", "spec/cloth.sway", "--preset", "flag")
    assert proc.returncode == 0, proc.stderr
    spec = tmp_path / "slides.sway"
    spec.write_text(
        "import std\neffect slides {\n  layout thesis\n  displace = vec3(0.25 + loose, 0, flutter_mask)\n}\n"
    )
    proc = _verify(str(spec), "--mesh", str(painted), "--cases", "1")
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert "vertices painted with looseness 0 move up to 0.25 m" in proc.stderr


def test_verify_checks_the_length_where_the_effect_keeps_it(meshes: Path, tmp_path: Path):
    """An effect whose displacement is bend_blade's claims each blade keeps its length: on the
    painted tuft (its blades 0.3 m) no vertex ends up further from its root than its height
    (spec/foliage.sway reads each blade's length from its vertices; bend_blade's arc keeps the
    length along the blade, so a bent blade's vertices end nearer their root than their height,
    the chord: -2.88 % where the case bends the tuft, -0.00 where it barely does, measured with
    the seeded cases), while
    the same bend told a 2 m blade stretches them (exit 1, and why); an effect that claims
    nothing shows "-"."""
    from swaygen.verify.mesh import keeps_length

    painted = meshes / "painted-grass.glb"
    assert _paint(meshes / "grass.glb", painted, "--effect", "spec/foliage.sway").returncode == 0
    proc = _verify("spec/foliage.sway", "--mesh", str(painted), "--cases", "1")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    stretch = re.findall(r"^│ foliage_\w+ .*│ +([-+][0-9.]+) % │ ok +│$", proc.stdout, re.M)
    assert len(stretch) == len(check_file(ROOT / "spec/foliage.sway")[0].variants())
    assert stretch == ["-2.88"] * 4 + ["-0.00", "-0.60", "-2.88", "-2.88"]
    told = tmp_path / "told.sway"
    told.write_text(
        "import std\neffect told {\n  layout crysis\n  input wind: vec4 @wind\n"
        "  displace = bend_blade(wind.xyz, bend_stiffness, 2.0)\n}\n"
    )
    proc = _verify(str(told), "--mesh", str(painted), "--cases", "1")
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert re.search(r"error: told_discard on painted-grass.glb: vertices end up [0-9.]+ % "
                     r"further from their root than their height \(bend_blade keeps a blade's "
                     r"length within 1 %", proc.stderr), proc.stderr  # fmt: skip
    # which displacements claim it: bend_blade's, directly or through bend_trodden
    claims = {}
    for spec in (
        "spec/foliage.sway",
        "spec/meadow.sway",
        "spec/cloth.sway",
        "spec/thesis/touch.sway",
    ):
        (ce,) = swaygen.compile_file(ROOT / spec, targets=["glsl300es"])
        claims[spec] = {keeps_length(cv.displacement) for cv in ce.variants}
    assert claims == {"spec/foliage.sway": {True}, "spec/meadow.sway": {True},
                      "spec/cloth.sway": {False}, "spec/thesis/touch.sway": {False}}  # fmt: skip
    proc = _verify("spec/thesis/touch.sway", "--mesh", str(painted), "--cases", "1")
    (touch,) = check_file(ROOT / "spec/thesis/touch.sway")
    shown = re.findall(r"^│ touch_\w+ .*│ +(\S+) │ ok +│$", proc.stdout, re.M)
    assert shown == ["-"] * len(touch.variants()), proc.stdout


def test_the_shipped_flag_leaves_its_pole_still(meshes: Path):
    """spec/cloth.sway's flag branch turns the flag about its pole: on Kenney's flag the pole,
    its base and its rings (painted loose 0, off the pole's axis) stay put in every variant
    (they turned with the flag, up to 0.41 m, until flag_mode held what is pinned)."""
    painted = meshes / "painted-flag.glb"
    proc = _paint(meshes / "flag.glb", painted, "--effect", "spec/cloth.sway", "--preset", "flag")
    assert proc.returncode == 0, proc.stderr
    # random cases: `hanging` uniform in [0, 1], so each variant's cases take the flag branch
    proc = _verify("spec/cloth.sway", "--mesh", str(painted), "--cases", "4")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    (cloth,) = check_file(ROOT / "spec/cloth.sway")
    assert (
        f"verify --mesh painted-flag.glb: {len(cloth.variants())} variant rows, 0 failed"
        in proc.stdout
    )


def _preview_frames(mesh: Path) -> list:
    import swaygen
    from swaygen.preview import NoGPU, Scenario, render
    from swaygen.preview.render import open_context

    (effect,) = swaygen.compile_file(ROOT / "spec/foliage.sway", targets=["glsl300es"])
    try:
        ctx = open_context()
    except NoGPU as exc:
        unavailable("an EGL context (Mesa llvmpipe)", str(exc))
    try:
        result = render(effect, Scenario(frames=6, fps=4, players=0, markers=False), (96, 72),
                        ctx=ctx, mesh=mesh)  # fmt: skip
    finally:
        ctx.release()
    assert result.scene.name == f"mesh {mesh.name}"
    return result.frames


def test_preview_draws_the_mesh_moving_as_painted(meshes: Path):
    # unpainted, every channel reads 0: nothing bends, every frame is the same
    still = _preview_frames(meshes / "grass.glb")
    assert len(still) == 6 and all(np.array_equal(still[0], f) for f in still[1:])
    painted = meshes / "painted-grass.glb"
    assert _paint(meshes / "grass.glb", painted, "--effect", "spec/foliage.sway").returncode == 0
    moving = _preview_frames(painted)
    assert len(moving) == 6 and not all(np.array_equal(moving[0], f) for f in moving[1:])


def test_preview_cli_takes_a_mesh(meshes: Path):
    painted = meshes / "painted-grass.glb"
    assert _paint(meshes / "grass.glb", painted, "--effect", "spec/foliage.sway").returncode == 0
    out = meshes / "grass.png"
    proc = subprocess.run(
        [sys.executable, "-m", "swaygen", "preview", "spec/foliage.sway", "--mesh", str(painted),
         "-o", str(out), "--frames", "8", "--size", "96x72"],
        cwd=ROOT, capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "foliage on mesh painted-grass.glb" in proc.stdout and out.stat().st_size > 0


def test_preview_writes_an_mp4_of_the_mesh(meshes: Path):
    import imageio_ffmpeg

    painted = meshes / "painted-grass.glb"
    assert _paint(meshes / "grass.glb", painted, "--effect", "spec/foliage.sway").returncode == 0
    clips = []
    for name in ("a.mp4", "b.mp4"):
        out = meshes / name
        proc = subprocess.run(
            [sys.executable, "-m", "swaygen", "preview", "spec/foliage.sway", "--mesh",
             str(painted), "-o", str(out), "--frames", "12", "--size", "97x71"],
            cwd=ROOT, capture_output=True, text=True, timeout=600,
        )  # fmt: skip
        assert proc.returncode == 0, proc.stdout + proc.stderr
        clips.append(out.read_bytes())
    frames, _seconds = imageio_ffmpeg.count_frames_and_secs(str(meshes / "a.mp4"))
    assert frames == 12
    reader = imageio_ffmpeg.read_frames(str(meshes / "a.mp4"))
    meta = next(reader)
    assert meta["size"] == (98, 72) and meta["codec"] == "h264"  # padded to even sizes
    reader.close()
    assert clips[0] == clips[1]  # the same frames, the same bytes
