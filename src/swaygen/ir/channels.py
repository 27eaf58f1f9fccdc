"""What each standard vertex channel means: the rules an artist paints by and `swaygen paint`
computes from a mesh's geometry, written once for the docs, the manifest and paint.

Conventions (glTF's, which every engine swaygen targets converts to on import): +Y up, metres,
each plant's pivot (its root) at the bottom; 0 means "does not move" for every weight.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Meaning:
    kind: str  # what paint computes: looseness | flutter | per_plant
    meaning: str
    range: tuple[float, float]
    paint: str  # how `swaygen paint` computes it


LOOSENESS = (
    "how much the vertex moves with the whole plant or cloth: 0 at the root (or where the cloth "
    "is pinned), 1 at the tip (or the free edge)"
)
_PAINT_LOOSE = (
    "plants: the height above the plant's root along +Y over the plant's height, raised to the "
    "preset's exponent (grass 1, bush 1.5, tree 2: a trunk stays stiff); cloth: the distance "
    "from the pinned row (the highest) over the piece's height; flag: the distance from the "
    "pole's axis over the cloth's width; 0 on the ground, poles and anything pinned"
)
_PAINT_FLUTTER = (
    "1 on the free edges of each piece (edges of one triangle), falling to 0 at 10 % of the "
    "piece's size along its surface, times the looseness; on a closed piece, the distance from "
    "the plant's axis over its largest, times the looseness"
)
_PAINT_PLANT = (
    "one value per plant (a ground-rooted piece and the pieces stacked on it), uniform in "
    "[0, 1) from a hash of --seed and the plant's root position: the same plant keeps its value "
    "when other plants are added or moved"
)

MEANINGS: dict[str, Meaning] = {
    "loose": Meaning("looseness", LOOSENESS, (0.0, 1.0), _PAINT_LOOSE),
    "bend_stiffness": Meaning(
        "looseness",
        LOOSENESS + " (CryEngine's main bending: it multiplies the motion, so 0 is the stiffest)",
        (0.0, 1.0),
        _PAINT_LOOSE,
    ),
    "flutter_mask": Meaning(
        "flutter",
        "how much a loose edge flutters: 1 on leaf and cloth edges and tips, 0 inside and at the "
        "root",
        (0.0, 1.0),
        _PAINT_FLUTTER,
    ),
    "edge_flutter": Meaning(
        "flutter", "edge flutter (CryEngine's red): as flutter_mask", (0.0, 1.0), _PAINT_FLUTTER
    ),
    "phase": Meaning(
        "per_plant",
        "a time offset per plant, in cycles: neighbours do not move in lockstep; one value over "
        "a whole plant so it does not tear",
        (0.0, 1.0),
        _PAINT_PLANT,
    ),
    "stiffness_variation": Meaning(
        "per_plant",
        "scales the material's stiffness per plant (0 = as the material, 1 = the most "
        "variation the effect allows)",
        (0.0, 1.0),
        _PAINT_PLANT,
    ),
}


def meaning_entry(name: str) -> dict:
    """The manifest's description of a channel: meaning, range, up axis, units and how paint
    computes it; {} for a channel without a standard meaning."""
    m = MEANINGS.get(name)
    if m is None:
        return {}
    return {
        "meaning": m.meaning,
        "range": list(m.range),
        "up_axis": "+y",
        "units": "metres",
        "paint": m.paint,
    }


def markdown_table() -> str:
    """The rules as docs/paint.md shows them (a test keeps the two the same)."""
    rows = [
        "| channel | meaning | range | how `swaygen paint` computes it |",
        "|---|---|---|---|",
    ]
    for name, m in MEANINGS.items():
        rows.append(f"| `{name}` | {m.meaning} | {m.range[0]:g} to {m.range[1]:g} | {m.paint} |")
    return "\n".join(rows) + "\n"
