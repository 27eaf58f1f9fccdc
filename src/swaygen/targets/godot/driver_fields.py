"""The Godot driver's fields: what `swaygen_driver.gd` needs to run each field's update pass
(targets/godot/field_pass.py), read from the build's manifests alone.

One entry per (effect, field): its window (texels, texels per metre), where its focus comes
from, the global its window origin goes to, the vertex shaders' texture parameter, each vertex
shader's pass file and the lengths of the pass's arrays, and the pass's params (their defaults)
and inputs (their semantics).
"""

from __future__ import annotations

import re

from swaygen.back.package import BuiltEffect

_FOCUS = re.compile(r"^\s*(\w+)\s*(?:\[\s*(\d+)\s*\])?\s*$")


def pass_files(effect: BuiltEffect) -> list[str]:
    """The effect's Godot update-pass files, in the manifest's order, each once."""
    out: list[str] = []
    for v in effect.manifest["variants"]:
        for per_target in v.get("fields", {}).values():
            name = per_target.get("godot", {}).get("files", {}).get("module")
            if name and name not in out:
                out.append(name)
    return out


def _focus(text: str, uniforms: dict) -> list:
    """[semantic, slot] of a focus that is an input (`player_position[0]`), else ["", 0]: the
    game sets the focus itself (set_field_focus)."""
    found = _FOCUS.match(text)
    u = uniforms.get(found.group(1)) if found else None
    if u is None or u["kind"] != "input" or u["type"] not in ("vec3", "vec4"):
        return ["", 0]
    return [u["semantic"], int(found.group(2) or 0)]


def field_entries(effects: list[BuiltEffect], root: str, file_of) -> list[dict]:
    """The driver's FIELDS, sorted by key ("effect/field")."""
    out = []
    for e in sorted(effects, key=lambda e: e.name):
        for f in e.manifest.get("fields", []):
            passes: dict[str, list] = {}
            params: dict[str, object] = {}
            inputs: dict[str, str] = {}
            origin = texture = None
            focus = ["", 0]
            for v in e.manifest["variants"]:
                entry = v.get("fields", {}).get(f["name"], {}).get("godot")
                if "godot" not in v["targets"] or entry is None:
                    continue
                uniforms = {u["name"]: u for u in v["uniforms"]}
                origin = uniforms[f["origin_uniform"]]["bind"]["godot"]
                texture = uniforms[f["vertex_texture"]]["bind"]["godot"]
                focus = _focus(f["focus"], uniforms)
                counts = {}
                for pu in entry["uniforms"]:
                    u = uniforms.get(pu["source"]) if pu["source"] else None
                    if u is None:
                        continue  # the pass's own origins
                    if u["kind"] == "param":
                        params[pu["name"]] = (pu["type"], u["default"])
                    else:
                        inputs[pu["name"]] = u["semantic"]
                    if pu["array"]:
                        counts[pu["name"]] = pu["count"]
                passes[f"{root}/{e.name}/{file_of(v)}"] = [
                    f"{root}/{e.name}/{entry['files']['module']}",
                    sorted(counts.items()),
                ]
            if not passes:
                continue
            out.append(
                {
                    "key": f"{e.name}/{f['name']}",
                    "size": f["size"][0],
                    "scale": f["size"][0] / f["extent"][0],
                    "focus": focus,
                    "origin": origin,
                    "texture": texture,
                    "passes": sorted(passes.items()),
                    "params": sorted(params.items()),
                    "inputs": sorted(inputs.items()),
                }
            )
    return out
