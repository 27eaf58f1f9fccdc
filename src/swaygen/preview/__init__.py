"""`swaygen preview`: an effect's emitted GLSL ES 3.00 shaders, drawn on a built-in scene.

    effects = compile_file(source, targets=["glsl300es"])
    result = render(effects[0], Scenario(frames=48), size=(320, 240))
    result.frames  # list of (h, w, 3) uint8, grid cells side by side, labelled

The scene fits the effect (`scenes.scene_for`); its meshes are painted through the effect's
channel bindings from the manifest, and every uniform is fed by its manifest name and semantic.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from swaygen.execute.gpu import texture_pattern

from . import meadow as _meadow
from . import media
from .fieldsim import FieldSim
from .render import Camera, NoGPU, Renderer, open_context, set_uniform
from .scenario import Scenario
from .scenario import lanes as scenario_lanes
from .scenes import SCENES as _SCENES
from .scenes import Scene, marker, paint_channels, scene_for

__all__ = ["Camera", "NoGPU", "PreviewError", "Result", "Scenario", "SCENES", "render", "media"]

TARGET = "glsl300es"
SCENES = {**_SCENES, "meadow": _meadow.meadow}
MARKER_COLORS = [(0.85, 0.15, 0.15), (0.15, 0.35, 0.9), (0.95, 0.75, 0.1), (0.6, 0.2, 0.8)]


class PreviewError(Exception):
    """Bad input to a preview (an unknown scene, parameter or variant): exit 2."""


@dataclass
class Cell:
    label: str
    variant: dict  # the manifest's entry
    vertex: str  # the emitted .gles300.vert
    params: dict[str, float] = field(default_factory=dict)
    fragment: str = ""  # the emitted .gles300.frag (its fragment outputs: issue 26)


@dataclass
class Result:
    frames: list[np.ndarray]
    times: list[float]
    scene: Scene
    camera: Camera
    cells: list[Cell]
    players: list[np.ndarray]  # per frame: positions (n x 3) of the walkers drawn
    notes: list[str]
    # per frame, field -> (state (size * size, 4) float32, window origin) as the last cell's
    # vertex stage read it; kept only with render(..., keep_fields=True)
    fields: list[dict[str, tuple[np.ndarray, np.ndarray]]] = field(default_factory=list)


def _entries(ce) -> list[tuple[dict, str]]:
    """(manifest variant, emitted vertex shader) of every variant that has a glsl300es pair."""
    manifest = ce.manifest()
    out = []
    for entry, cv in zip(manifest["variants"], ce.variants, strict=True):
        if TARGET in cv.files:
            out.append((entry, cv.files[TARGET]["vertex"][1]))
    return out


def pick_variant(
    entries: list[tuple[dict, str]], scenario: Scenario, default_players: int = 2
) -> tuple[dict, str]:
    """The default variant: alpha discard, then the fewest player slots that hold the
    scenario's walkers (`--players`, default the scene's: 2, the meadow's 3), or the most
    slots where no variant holds them all (`_render_cell` notes the walkers left out); then
    the same for its shots."""
    players = default_players if scenario.players is None else scenario.players
    shots = len(scenario.shot_times())

    def fit(slots: int, wanted: int) -> tuple[bool, int]:
        return (False, slots) if slots >= wanted else (True, -slots)

    def key(item):
        v = item[0]
        return (v["alpha"] != "discard", *fit(v["players"], players), *fit(v["shots"], shots))

    return min(entries, key=key)


def _walker_note(
    scenario: Scenario, cells: list[Cell], sizes: list[int], scene: Scene
) -> str | None:
    """One line when fewer walkers cross the scene than `--players` asked for, saying why
    (the variant's slots, the scene's lanes); None when every cell draws them all."""
    wanted = scenario.players
    if wanted is None:
        return None
    short = [
        c.variant
        for c in cells
        if c.variant["players"] and scenario.walkers(c.variant["players"], scene) < wanted
    ]
    if not short:
        return None
    sizes_text = ", ".join(map(str, sizes))
    if len(cells) == 1:
        v = short[0]
        drawn = f"{scenario.walkers(v['players'], scene)} walker(s) drawn"
        slots = (
            f"{v['name']} has {v['players']} player slot(s) (the effect's variants have "
            f"{sizes_text})"
        )
    else:
        each = ", ".join(f"{v['name']} {scenario.walkers(v['players'], scene)}" for v in short)
        drawn = f"walkers drawn: {each}"
        slots = f"the effect's variants have {sizes_text} player slot(s)"
    why = [slots] if any(v["players"] < wanted for v in short) else []
    lanes = scenario_lanes(scene)
    if lanes < wanted:
        why.append(f"the {scene.name} scene has {lanes} walking lane(s)")
    return f"--players {wanted}: {drawn}: {'; '.join(why)}"


def cells_for(ce, scenario: Scenario, grid: str | None, default_players: int = 2) -> list[Cell]:
    """One cell, or one per grid value: `PARAM=v1,v2,...` or `variants`."""
    entries = _entries(ce)
    if not entries:
        raise PreviewError(f"effect {ce.name}: no variant has {TARGET} shaders to preview")
    frags = {cv.name: cv.files[TARGET]["fragment"][1] for cv in ce.variants if TARGET in cv.files}
    if grid == "variants":
        return [
            Cell(e["name"], e, src, dict(scenario.params), frags[e["name"]]) for e, src in entries
        ]
    entry, src = pick_variant(entries, scenario, default_players)
    frag = frags[entry["name"]]
    if not grid:
        return [Cell(entry["name"], entry, src, dict(scenario.params), frag)]
    name, sep, values = grid.partition("=")
    name = name.strip()
    params = {
        u["name"]: u for u in entry["uniforms"] if u["kind"] == "param" and u["type"] == "float"
    }
    if not sep or not values.strip():
        raise PreviewError(f"--grid takes PARAM=v1,v2,... or `variants`, not {grid!r}")
    if name not in params:
        known = ", ".join(sorted(params)) or "none"
        raise PreviewError(
            f"--grid: effect {ce.name} has no float parameter {name!r} (it has: {known})"
        )
    try:
        numbers = [float(x) for x in values.split(",")]
    except ValueError:
        raise PreviewError(f"--grid {name}=...: {values!r} is not a list of numbers") from None
    lo, hi = params[name].get("range") or (-math.inf, math.inf)
    for x in numbers:
        if not lo <= x <= hi:
            raise PreviewError(
                f"--grid: {name} = {x:g} is outside its declared range [{lo:g}, {hi:g}]"
            )
    return [
        Cell(f"{name} = {x:g}", entry, src, {**scenario.params, name: x}, frag) for x in numbers
    ]


def _check_params(cells: list[Cell]) -> None:
    for cell in cells:
        params = {u["name"]: u for u in cell.variant["uniforms"] if u["kind"] == "param"}
        for name, value in cell.params.items():
            if name not in params or params[name]["type"] != "float":
                known = ", ".join(n for n, u in params.items() if u["type"] == "float")
                raise PreviewError(f"--param: no float parameter {name!r} (there are: {known})")
            lo, hi = params[name].get("range") or (-math.inf, math.inf)
            if not lo <= value <= hi:
                raise PreviewError(f"--param: {name} = {value:g} is outside [{lo:g}, {hi:g}]")


def render(
    ce,
    scenario: Scenario,
    size: tuple[int, int] = (320, 240),
    scene: str | None = None,
    camera: dict[str, float] | None = None,
    grid: str | None = None,
    progress: Callable[[int, int], None] | None = None,
    ctx=None,
    keep_fields: bool = False,
    mesh: Path | None = None,
) -> Result:
    """Render the clip of one compiled effect (compiled with the glsl300es target). Raises
    PreviewError for bad options and NoGPU when no OpenGL context can be opened. An effect
    with a field has its update pass run on the CPU each frame (`fieldsim.FieldSim`);
    `keep_fields` keeps each frame's state in the result."""
    manifest = ce.manifest()
    name = scene or scene_for(manifest)
    if name not in SCENES:
        raise PreviewError(f"unknown scene {name!r}: choose one of {', '.join(SCENES)}")
    the_scene = SCENES[name]()
    if mesh is not None:  # the user's mesh in the scene's place (preview.mesh_scene)
        from swaygen.paint.gltf import GltfError
        from swaygen.preview.mesh_scene import mesh_scene

        try:
            the_scene = mesh_scene(mesh, the_scene)
        except GltfError as exc:
            raise PreviewError(str(exc)) from exc
    cells = cells_for(ce, scenario, grid, the_scene.players)
    _check_params(cells)
    for cell in cells:  # the scene's own params, where the effect has them and none is set
        declared = {u["name"] for u in cell.variant["uniforms"] if u["kind"] == "param"}
        for key, value in the_scene.params.items():
            if key in declared:
                cell.params.setdefault(key, value)
    notes = []
    note = _walker_note(scenario, cells, sorted(ce.effect.axes.get("players", ())), the_scene)
    if note:
        notes.append(note)
    for shown in the_scene.meshes:
        if shown.painted:
            continue
        unknown = paint_channels(shown, manifest["channels"])
        if unknown:
            notes.append(
                f"channel(s) {', '.join(unknown)}: no known meaning in a preview scene; painted 0"
            )
    cam = Camera(
        **{**the_scene.camera, "x": the_scene.target_x, **(camera or {})}, aspect=size[0] / size[1]
    )
    own = ctx is None
    ctx = ctx or open_context()
    times = [float(t) for t in scenario.times()]
    per_cell: list[list[np.ndarray]] = []
    walkers: list[np.ndarray] = []
    kept: list[dict] | None = [] if keep_fields else None
    total = len(cells) * len(times)
    count = [0]

    def tick() -> None:
        count[0] += 1
        if progress:
            progress(count[0], total)

    with ctx:  # current on this thread (a wgpu GL context may have taken it)
        renderer = Renderer(ctx, size)
        try:
            for cell in cells:
                if kept:
                    kept.clear()
                frames, walkers = _render_cell(
                    renderer, the_scene, cam, cell, scenario, times, notes, tick, (ce, kept)
                )
                per_cell.append(frames)
        finally:
            renderer.release()
    if own:
        ctx.release()
    if len(cells) == 1:
        frames = per_cell[0]
    else:
        cols = media.grid_columns(len(cells))
        frames = [
            media.tile(
                [media.label(per_cell[c][i], cells[c].label) for c in range(len(cells))], cols
            )
            for i in range(len(times))
        ]
    notes = list(dict.fromkeys(notes))
    return Result(frames, times, the_scene, cam, cells, walkers, notes, kept or [])


def _render_cell(renderer, scene, cam, cell, scenario, times, notes, tick, effect):
    ce, kept = effect
    variant = cell.variant
    prog = renderer.effect_program(cell.vertex, variant, cell.fragment)
    renderer.use_programs(prog)
    vp = cam.view_projection()
    blend = bool(variant["pipeline"].get("blend"))
    if any(a["semantic"] == "uv1" for a in variant["attributes"]) and not any(
        m.uv1 is not None for m in scene.meshes
    ):
        notes.append("uv1: the preview's meshes have one UV set, used for uv1 too")
    vaos = []
    for mesh in scene.meshes:
        order = None
        if blend and mesh.objects is None:  # transparent: back to front, as an engine sorts
            centre = mesh.position[mesh.indices].mean(axis=1)
            order = np.argsort(-np.linalg.norm(centre - cam.eye, axis=1))
        vaos.append(renderer.vao(prog, mesh, variant["attributes"], order))
    prop_attrs = [
        {"name": "position", "semantic": "position"},
        {"name": "color", "semantic": "color"},
    ]
    props = [(renderer.vao(renderer.props, p, prop_attrs), np.eye(4)) for p in scene.props]
    slots = {"players": variant["players"], "shots": variant["shots"]}
    walkers = scenario.walkers(slots["players"], scene) if slots["players"] else 0
    markers = [
        renderer.vao(renderer.props, marker(MARKER_COLORS[i % 4]), prop_attrs)
        for i in range(walkers)
    ]
    texture = renderer.texture(scene.albedo)
    uniforms = {u["semantic"]: u for u in variant["uniforms"]}
    hit_time = "w unused" not in (uniforms.get("shot_position", {}).get("doc") or "")
    period = uniforms.get("time", {}).get("period", 3600.0)
    fields = {f.name: f for f in ce.effect.fields}
    per_frame = {"model", "view_projection", "time", "delta_time", "wind", "field_origin"}
    per_frame |= {"player_position", "player_movement", "shot_position", "shot_vector"}
    per_frame |= {"hole_position", "hole_direction"}  # the shots' holes: scenario.holes_at
    holes = uniforms.get("hole_position", {}).get("count", 0)
    if holes and "hole_direction" not in uniforms:
        notes.append("holes: the effect has no @hole_direction; they are not drawn")
        holes = 0
    fixed: dict[str, object] = {}
    for u in variant["uniforms"]:
        if u["type"] == "texture2d" or u["semantic"] in per_frame:
            continue
        value = cell.params.get(u["name"], u["default"])
        if value is None:
            notes.append(
                f"input {u['name']} (@{u['semantic']}): no preview scenario for it; set to 0"
            )
            value = np.zeros(
                u["count"] * {"float": 1, "vec2": 2, "vec3": 3, "vec4": 4}.get(u["type"], 16)
            )
        fixed[u["name"]] = value
    bind = {u["name"]: u["bind"][TARGET] for u in variant["uniforms"]}
    for uname, value in fixed.items():
        set_uniform(prog, bind[uname], value)
    sem = {s: bind[u["name"]] for s, u in uniforms.items()}
    if "albedo" in sem and sem["albedo"] in prog:
        prog[sem["albedo"]].value = 0
    texture.use(0)
    # texture parameters: a smooth pattern each (the one verify binds), at units 1, 2, ...;
    # a field: its state, simulated below
    params = [u for u in variant["uniforms"] if u["type"] == "texture2d" and u["stage"] == "vertex"]
    states = {}
    for unit, u in enumerate(params, 1):
        if u["name"] in fields:
            f = fields[u["name"]]
            states[u["name"]] = renderer.float_texture(f.size)
            states[u["name"]].use(unit)
        else:
            renderer.texture(texture_pattern(64, 64, unit)).use(unit)
            notes.append(f"texture {u['name']}: a built-in smooth pattern (linear, repeat)")
        if bind[u["name"]] in prog:
            prog[bind[u["name"]]].value = unit
    sim = FieldSim(ce.effect, _ir_variant(ce, variant["name"])) if fields else None
    if sim is not None:
        notes.append(
            f"field(s) {', '.join(fields)}: the update pass run on the CPU each frame "
            f"(the IR's NumPy evaluation), dt = 1/{scenario.fps:g} s"
        )
    set_uniform(prog, sem.get("view_projection"), vp, matrix=True)
    frames, walker_positions = [], []
    for t in times:
        ppos, pmov = scenario.players_at(t, max(slots["players"], 1), scene)
        spos, svec = scenario.shots_at(t, slots["shots"], scene, hit_time)
        inputs = {
            "time": t % period,
            "delta_time": scenario.delta_time(),
            "wind": scenario.wind_at(t, scene),
            "player_position": ppos[: slots["players"]],
            "player_movement": pmov[: slots["players"]],
            "shot_position": spos,
            "shot_vector": svec,
        }
        if holes:
            # the mesh is drawn with the identity model matrix: its rest space is the world's
            inputs["hole_position"], inputs["hole_direction"] = scenario.holes_at(t, holes, scene)
        for semantic, value in inputs.items():
            set_uniform(prog, sem.get(semantic), value)
        if sim is not None:
            values = _field_values(ce.effect, cell.params, inputs)
            shown_fields = {}
            for name, f in fields.items():
                state, origin = sim.step(name, values)
                image = sim.texture_data(f, state)
                states[name].write(image.tobytes())
                set_uniform(prog, bind.get(f.origin_uniform), origin)
                shown_fields[name] = (image.reshape(-1, 4), origin)
            if kept is not None:
                kept.append(shown_fields)
        renderer.begin(cam)
        shown = []
        if scenario.markers:
            for i, vao in enumerate(markers):
                m = np.eye(4)
                m[:3, 3] = ppos[i, :3]
                shown.append((vao, m))
        renderer.draw_props(props + shown, vp)
        for mesh, vao in zip(scene.meshes, vaos, strict=True):
            renderer.draw_effect(vao, variant["pipeline"], prog, sem.get("model"), mesh)
        frames.append(renderer.read())
        walker_positions.append(ppos[:walkers, :3].copy())
        tick()
    for vao, _m in props:
        vao.release()
    for vao in [*vaos, *markers]:
        vao.release()
    prog.release()
    return frames, walker_positions


def _ir_variant(ce, name: str):
    return next(cv.variant for cv in ce.variants if cv.name == name)


def _field_values(effect, params: dict[str, float], inputs: dict) -> dict:
    """The update pass's uniforms by name, from the effect's own declarations (the pass may
    read params and inputs the vertex stage does not): float params at their default or
    `--param`, inputs by semantic from the frame's scenario."""
    values: dict[str, object] = {}
    for u in effect.uniforms:
        if u.kind == "param" and isinstance(u.default, float):
            values[u.name] = np.float64(params.get(u.name, u.default))
        elif u.semantic in inputs:
            values[u.name] = np.asarray(inputs[u.semantic], np.float64)
    return values
