"""The Godot 4 addon `swaygen package godot` writes: `addons/swaygen/`.

    plugin.cfg, plugin.gd       the EditorPlugin: on enable it adds the shaders' global
                                uniforms to the project settings ([shader_globals], from
                                shader_globals.cfg) and the driver as the autoload `Swaygen`
    shader_globals.cfg          every global uniform, its type and the value nobody has set
                                (players and shots far away), as project.godot holds them
    swaygen_driver.gd           the GDScript driver (templates/driver.gd.j2)
    <effect>/<variant>.gdshader the build's shaders
    <effect>/<effect>.gdshaderinc  the displacement to #include in one's own shader: every
                                variant's uniforms and function, chosen by a #define of the
                                loop sizes
    <effect>/<variant>.<field>.update.gdshader  a field's update pass (canvas_item), which
                                the driver draws in its SubViewports (driver_fields.py)

Read from the build's manifests and .gdshader files only. Deterministic: the same effects, the
same bytes (sorted everywhere, no dates).
"""

from __future__ import annotations

import re
from pathlib import Path

import jinja2

from swaygen.back.package import BuiltEffect, EnginePackage
from swaygen.ir.effect import K_AIR, W0
from swaygen.ir.uniforms import PER_OBJECT
from swaygen.targets.godot.driver_fields import field_entries, pass_files
from swaygen.targets.godot.filtered_wind import FILTERED_WIND
from swaygen.version import __version__

ROOT = "res://addons/swaygen"
AUTOLOAD = "Swaygen"
# What an input is until the driver sets it: players and shots far away, no wind (as the
# three.js driver's FAR and tests/drivers/frames.json).
FAR = {
    "player_position": (1e6, 1e6, 1e6, 0.0),
    "shot_position": (1e6, 1e6, 1e6, -1e4),
    "shot_vector": (0.0, 1.0, 0.0, 0.0),
}
_SIZES = {"float": 1, "vec2": 2, "vec3": 3, "vec4": 4}
_INCLUDE = re.compile(r"// sway-include-begin\n(.*?)// sway-include-end\n", re.DOTALL)
# vertex()'s calls: their arguments after UV (after the offset, for the normal's)
_CALL = re.compile(r"= sway_displacement\([^,;]*, VERTEX, NORMAL, COLOR, UV([^;]*)\);")
_NORMAL_CALL = re.compile(
    r"= sway_displaced_normal\(sway_world_position, .*?, sway_offset([^;]*)\);"
)

PLUGIN_CFG = f"""[plugin]

name="swaygen"
description="swaygen's vertex-displacement shaders, their global uniforms and their driver."
author="swaygen"
version="{__version__}"
script="plugin.gd"
"""

PLUGIN_GD = """@tool
extends EditorPlugin
## Adds what the swaygen shaders need to the project: their global uniforms
## ([shader_globals] in project.godot, from shader_globals.cfg) and the driver as the
## autoload `Swaygen`. A global the project already has is left as it is.

const GLOBALS_FILE := "res://addons/swaygen/shader_globals.cfg"
const DRIVER := "res://addons/swaygen/swaygen_driver.gd"
const AUTOLOAD := "Swaygen"
const TYPES := {
	"float": RenderingServer.GLOBAL_VAR_TYPE_FLOAT,
	"vec2": RenderingServer.GLOBAL_VAR_TYPE_VEC2,
	"vec3": RenderingServer.GLOBAL_VAR_TYPE_VEC3,
	"vec4": RenderingServer.GLOBAL_VAR_TYPE_VEC4,
}


func _enable_plugin() -> void:
	var added := add_shader_globals()
	if not ProjectSettings.has_setting("autoload/" + AUTOLOAD):
		add_autoload_singleton(AUTOLOAD, DRIVER)
	ProjectSettings.save()
	print("swaygen: %d global shader uniforms added to the project settings" % added)


func _enter_tree() -> void:
	# An addon written again with more effects brings globals the project lacks: add them
	# whenever the editor loads the plugin, not only when it is first enabled.
	if add_shader_globals() > 0:
		ProjectSettings.save()


func _disable_plugin() -> void:
	# The globals stay: shaders in the project still read them.
	remove_autoload_singleton(AUTOLOAD)


## Adds each global of shader_globals.cfg the project lacks, to the project settings and to
## the running editor's RenderingServer (so the shaders compile at once). Returns how many.
static func add_shader_globals() -> int:
	var config := ConfigFile.new()
	var err := config.load(GLOBALS_FILE)
	if err != OK:
		push_error("swaygen: cannot read %s (error %d)" % [GLOBALS_FILE, err])
		return 0
	var added := 0
	for name in config.get_section_keys("shader_globals"):
		var setting := "shader_globals/" + name
		if ProjectSettings.has_setting(setting):
			continue
		var entry: Dictionary = config.get_value("shader_globals", name)
		ProjectSettings.set_setting(setting, entry)
		RenderingServer.global_shader_parameter_add(name, TYPES[entry["type"]], entry["value"])
		added += 1
	return added
"""


def _file(variant: dict) -> str:
    entry = variant["files"]["godot"]
    return entry if isinstance(entry, str) else entry["module"]


def gd_number(x: float) -> str:
    """A float as GDScript and Godot's variant text write it (always with a point or e)."""
    text = repr(float(x))
    return text if any(c in text for c in ".en") else text + ".0"


def gd_value(type_: str, value: tuple[float, ...]) -> str:
    """The value of a global as GDScript / project.godot text: `Vector4(1e6, ...)`."""
    if type_ == "float":
        return gd_number(value[0])
    inner = ", ".join(gd_number(v) for v in value)
    return f"Vector{_SIZES[type_]}({inner})"


def _globals(effects: list[BuiltEffect]) -> tuple[dict, dict, float]:
    """(global name -> (type, value), semantic -> its globals by slot, time period)."""
    found: dict[str, tuple[str, tuple[float, ...]]] = {}
    inputs: dict[str, list[str]] = {}
    periods: set[float] = set()
    for e in effects:
        for variant in e.manifest["variants"]:
            if "godot" not in variant["targets"]:
                continue
            for u in variant["uniforms"]:
                if u["kind"] != "input":
                    continue
                if u["semantic"] == "motion_fade":  # an instance uniform, not a global
                    inputs.setdefault("motion_fade", [u["bind"]["godot"]])
                    continue
                if u["semantic"] in PER_OBJECT:  # the holes: each object's material uniforms
                    continue
                if u["semantic"] == "time" and "period" in u:
                    periods.add(float(u["period"]))
                name = u["bind"].get("godot")
                if name is None:
                    continue
                if u["type"] not in _SIZES:
                    raise ValueError(
                        f"{e.name}: input `{u['name']}` is a {u['type']}; a Godot global "
                        "uniform of swaygen's is a float or vector"
                    )
                value = FAR.get(u["semantic"], (0.0,) * _SIZES[u["type"]])
                names = [f"{name}_{i}" for i in range(u["count"])] if u["array"] else [name]
                for n in names:
                    if found.setdefault(n, (u["type"], value)) != (u["type"], value):
                        raise ValueError(
                            f"global uniform `{n}` is a {found[n][0]} in one effect and a "
                            f"{u['type']} in {e.name}"
                        )
                slots = inputs.setdefault(u["semantic"], [])
                slots.extend(n for n in names if n not in slots)
    if len(periods) > 1:
        raise ValueError(f"effects declare different time periods: {sorted(periods)}")
    for slots in inputs.values():
        slots.sort(key=_natural)
    ordered = sorted(found.items(), key=lambda item: _natural(item[0]))
    return dict(ordered), dict(sorted(inputs.items())), next(iter(periods), 3600.0)


def _natural(name: str) -> tuple[str, int]:
    """`sway_wind` < `sway_x_2` < `sway_x_10`."""
    head, _, tail = name.rpartition("_")
    return (head, int(tail)) if tail.isdigit() else (name, -1)


def shader_globals_cfg(found: dict) -> str:
    """shader_globals.cfg: a ConfigFile holding the [shader_globals] section of project.godot
    as the plugin adds it (each global's type and its value until the driver sets it)."""
    lines = [
        "; The global shader uniforms of the swaygen shaders, as the shader_globals section of",
        "; project.godot holds them: the plugin adds each one the project lacks.",
        "[shader_globals]",
        "",
    ]
    for name, (type_, value) in found.items():
        lines.append(f'{name}={{\n"type": "{type_}",\n"value": {gd_value(type_, value)}\n}}')
    return "\n".join(lines) + "\n"


def plugin_settings(globals_cfg: str, autoload: bool = True) -> str:
    """What enabling the plugin adds to project.godot: the autoload `Swaygen` (the driver) and
    the [shader_globals] section of shader_globals.cfg (for tests that run a project without
    the editor; the plugin itself goes through ProjectSettings)."""
    entries = globals_cfg.split("\n[shader_globals]\n", 1)[1]
    lines = ["", "[autoload]", "", f'{AUTOLOAD}="*{ROOT}/swaygen_driver.gd"'] if autoload else []
    return "\n".join([*lines, "", "[shader_globals]", entries])


def include_text(effect: BuiltEffect, texts: dict[str, str]) -> str:
    """<effect>.gdshaderinc: each loop-size combination's (and quality tier's) declarations and
    displacement (from its first variant's shader), chosen by `#define SWAYGEN_<EFFECT>_<AXIS>
    N` (default: the smallest sizes) and, for an effect with the `quality` axis, `#define
    SWAYGEN_<EFFECT>_CHEAP` (default: the full tier)."""
    upper = effect.name.upper()
    cheap = f"SWAYGEN_{upper}_CHEAP"
    variants = [v for v in effect.manifest["variants"] if "godot" in v["targets"]]
    axes = [a for a in effect.manifest.get("axes", {}) if a not in ("alpha", "quality")]
    tiered = len({v.get("quality", "full") for v in variants}) > 1
    groups: dict[tuple, str] = {}
    for v in variants:
        sizes = tuple(sorted((a, int(n)) for a, n in v.get("sizes", {}).items()))
        key = (sizes, v.get("quality", "full"))
        if key in groups:
            continue
        found = _INCLUDE.search(texts[_file(v)])
        if not found:
            raise ValueError(f"{v['name']}: no sway-include markers in its shader")
        groups[key] = found.group(1)
    axes = sorted({a for sizes, _ in groups for a, _ in sizes}) or axes
    # the calls as the effect's own vertex() makes them: an effect that reads the model matrix
    # or the pivot (object_origin: NODE_POSITION_WORLD) takes them as extra arguments
    shader = texts[_file(variants[0])]
    found = _CALL.search(shader)
    extra = found.group(1) if found else ""
    found = _NORMAL_CALL.search(shader)
    after = found.group(1) if found else ""
    out = [
        f"// swaygen {__version__}: the displacement of effect `{effect.name}`, to #include in",
        "// your own spatial shader. World-space offset of a vertex:",
        "//   vec3 world = (MODEL_MATRIX * vec4(VERTEX, 1.0)).xyz;",
    ]
    if effect.manifest.get("normals", {}).get("method") == "finite_difference":
        out += [
            f"//   vec3 offset = sway_displacement(world, VERTEX, NORMAL, COLOR, UV{extra});",
            "// and the displaced normal, and the tangent frame after it for a normal map:",
            "//   NORMAL = normalize(transpose(mat3(MODEL_MATRIX)) * sway_displaced_normal(world,",
            f"//       VERTEX, NORMAL, COLOR, UV, MODEL_MATRIX, offset{after}));",
            "//   sway_tangent_frame(NORMAL, TANGENT, BINORMAL);",
            "//   VERTEX += inverse(mat3(MODEL_MATRIX)) * offset;",
        ]
    else:
        out.append(
            "//   VERTEX += inverse(mat3(MODEL_MATRIX)) * sway_displacement(world, VERTEX, NORMAL, "
            f"COLOR, UV{extra});"
        )
    out.append("// (its shaders in this folder show the full call, with any extra arguments).")
    for axis in axes:
        sizes = sorted({n for s, _ in groups for a, n in s if a == axis})
        macro = f"SWAYGEN_{upper}_{axis.upper()}"
        out += [
            f"// {macro}: {', '.join(map(str, sizes))} (compiled sizes; default {sizes[0]})",
            f"#ifndef {macro}",
            f"#define {macro} {sizes[0]}",
            "#endif",
        ]
    if tiered:
        out.append(
            f"// {cheap}: define it for the cheap tier of the calibrated terms (default full)"
        )
    for i, ((sizes, quality), body) in enumerate(groups.items()):
        tests = [f"SWAYGEN_{upper}_{a.upper()} == {n}" for a, n in sizes]
        if tiered:
            tests.append(f"{'' if quality == 'cheap' else '!'}defined({cheap})")
        test = " && ".join(tests) or "1"
        out.append(f"#{'if' if i == 0 else 'elif'} {test}")
        out.append(body.rstrip("\n"))
    out.append("#else")
    out.append(f'#error "swaygen {effect.name}: no compiled variant has these loop sizes"')
    out.append("#endif")
    return "\n".join(out) + "\n"


class GodotPackage(EnginePackage):
    name = "godot"
    folder = "addons/swaygen"
    description = "Godot 4 addon: the shaders, a .gdshaderinc per effect, the plugin, the driver"
    targets = ("godot",)
    sidecars = (".uid", ".import")  # Godot 4.4+ writes a .uid beside each script and shader

    def files(self, effects: list[BuiltEffect]) -> dict[str, bytes]:
        found, inputs, period = _globals(effects)
        out: dict[str, str] = {
            "plugin.cfg": PLUGIN_CFG,
            "plugin.gd": PLUGIN_GD,
            "shader_globals.cfg": shader_globals_cfg(found),
        }
        shaders = []
        for e in sorted(effects, key=lambda e: e.name):
            texts = {name: e.read(name).decode("utf-8") for name in e.files_of("godot")}
            for name, text in texts.items():
                out[f"{e.name}/{name}"] = text
            for v in e.manifest["variants"]:
                if "godot" in v["targets"]:
                    shaders.append(
                        {
                            "path": f"{ROOT}/{e.name}/{_file(v)}",
                            "effect": e.name,
                            "alpha": v["alpha"],
                            "sizes": sorted((a, int(n)) for a, n in v.get("sizes", {}).items()),
                            "quality": v.get("quality", "full"),
                            "holes": _holes(v),
                        }
                    )
            out[f"{e.name}/{e.name}.gdshaderinc"] = include_text(e, texts)
            for name in pass_files(e):
                out[f"{e.name}/{name}"] = e.read(name).decode("utf-8")
        fields = field_entries(effects, ROOT, _file)
        origins = [f["origin"] for f in fields]
        for f in fields:
            if origins.count(f["origin"]) > 1:
                raise ValueError(
                    f"{f['key']}: another effect's field has the same name, and each field's "
                    f"window origin is the global `{f['origin']}`: rename one of the fields"
                )
        filters = wind_filters(effects)
        out["swaygen_driver.gd"] = driver_text(
            effects, found, inputs, period, shaders, fields, filters
        )
        return {path: text.encode("utf-8") for path, text in sorted(out.items())}


def wind_filters(effects: list[BuiltEffect]) -> dict:
    """The driver's wind filter: each filtered effect -> the Godot names of the params it
    reads ("" where the effect has none) and their defaults."""
    found = {}
    law = set()
    for e in effects:
        f = e.manifest.get("wind_filter")
        godot = [v for v in e.manifest["variants"] if "godot" in v["targets"]]
        if not f or not godot:
            continue
        names = {u["name"]: u["bind"].get("godot") for u in godot[0]["uniforms"]}
        found[e.name] = {
            "stiffness_param": names.get(f["stiffness_param"]) or "",
            "length_param": names.get(f["length_param"]) or "",
            "stiffness": f["stiffness"],
            "length": f["length"],
        }
        law.add((f["w0"], f["k_air"]))
    if law - {(W0, K_AIR)}:  # the driver has one law, this swaygen's
        raise ValueError(
            f"effects were built with another wind filter law than this swaygen's "
            f"({sorted(law)}): rebuild them"
        )
    return found


def _holes(variant: dict) -> list:
    """A variant's hole ring (issue 26): [its @hole_position uniform, its @hole_direction
    uniform (or ""), the slots], or [] for none."""
    by = {u["semantic"]: u for u in variant["uniforms"] if u["semantic"] in PER_OBJECT}
    position = by.get("hole_position")
    if position is None:
        return []
    direction = by.get("hole_direction")
    return [
        position["bind"]["godot"],
        direction["bind"]["godot"] if direction else "",
        position["count"],
    ]


def driver_text(
    effects,
    found: dict,
    inputs: dict,
    period: float,
    shaders: list,
    fields: list,
    filters: dict,
) -> str:
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(Path(__file__).with_name("templates"))),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        autoescape=False,
    )
    return env.get_template("driver.gd.j2").render(
        version=__version__,
        effects=sorted(e.name for e in effects),
        gd=gd_number,
        time_period=period,
        player_slots=len(inputs.get("player_position", inputs.get("player_movement", []))),
        shot_slots=len(inputs.get("shot_position", inputs.get("shot_vector", []))),
        globals=[{"name": n, "type": t, "value": gd_value(t, v)} for n, (t, v) in found.items()],
        inputs=list(inputs.items()),
        shaders=sorted(shaders, key=lambda s: s["path"]),
        fields=fields,
        wind_filter=filters,
        wind_law=(W0, K_AIR, FILTERED_WIND),
        gd_value=lambda t, v: gd_value(t, tuple(v) if isinstance(v, list) else (v,)),
    )


PACKAGE = GodotPackage()
