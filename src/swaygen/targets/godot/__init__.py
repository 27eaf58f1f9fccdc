"""Godot 4 spatial shaders (.gdshader): the displacement in `vertex()`, lit by Godot.

The model matrix is Godot's own (`MODEL_MATRIX`; an object's pivot is `NODE_POSITION_WORLD`);
time is the global `sway_time` the driver sets (Godot's TIME cannot be read by a script, so hit
times could not be put on its clock); the displacement is computed in world space and added in model space,
or, where the effect reads no object-space position or normal, added to the world-space VERTEX
of `render_mode world_vertex_coords` (no per-vertex inverse of the model matrix). Per-frame
inputs are `global uniform`s named `sway_<semantic>` (an array input one global per element,
`sway_<semantic>_<i>`: Godot has no global arrays), declared in the project by the addon
(`package.py`); parameters are `instance uniform`s where Godot allows (no more than 16 per
shader), else material uniforms. Validated by the real Godot 4.6 compiler (its web export in
headless Chromium, `engine.py`) when Chromium is found, else by glslang on a translated copy
(`validators.py`), with one line saying that the real check did not run. A field's update
pass is a canvas_item shader a SubViewport draws (`field_pass.py`), run by the driver.
"""

from __future__ import annotations

from swaygen.back.keywords import glsl as glsl_words
from swaygen.back.keywords import godot as godot_words
from swaygen.back.printer import Dialect
from swaygen.back.target import ENGINE_CLIP, Binding, Limits, Output, Target, ValidatorOption
from swaygen.ir.uniforms import PER_OBJECT
from swaygen.targets.glsl import GLSLDialect, GLSLTarget
from swaygen.targets.godot.filtered_wind import FILTERED, FILTERED_WIND

# Godot: "Too many 'instance' uniforms in shader, maximum supported is 16." (measured with
# Godot 4.6's compiler, tests/test_godot_package.py); an effect with more parameters keeps them
# all as material uniforms.
MAX_INSTANCE_UNIFORMS = 16
GLOBAL_PREFIX = (
    "sway_"  # per-frame inputs: the global `sway_<semantic>` (sway_ is generated code's)
)
# The holes' inputs (issue 26) are each object's own, in its rest space: material uniform
# arrays under their own names (all zero by default: empty slots), not globals.
HOLES = PER_OBJECT - {"motion_fade"}


class GodotDialect(GLSLDialect):
    """Godot's shading language is GLSL ES 3.00's expression language."""

    name = "godot"


class GodotTarget(Target):
    comments = "godot"  # which comments are blind to its validators (validate/texts.py)
    clip_space = ENGINE_CLIP
    name = "godot"
    description = "Godot 4 spatial shader (.gdshader), lit by Godot, global uniforms"
    template_folder = "godot"
    template_imports = (GLSLTarget,)
    outputs = (Output("module", "shader.gdshader.j2", ".gdshader"),)
    # A field's update pass: a canvas_item shader a SubViewport draws (field_pass.py says why)
    field_pass_outputs = {"module": ".update.gdshader"}
    field_pass_entry_points = {"fragment": "fragment"}
    fragment_stage = True
    entry_points = {"vertex": "vertex", "fragment": "fragment"}
    # Godot's own words, and GLSL ES's (Godot's language is GLSL ES 3.00's expressions).
    keywords = glsl_words.WORDS | godot_words.WORDS
    # The surface's uniforms (templates/shader.gdshader.j2) are named as StandardMaterial3D's.
    generated_names = frozenset(
        {
            "sway_displacement",
            "sway_tangent_frame",
            FILTERED_WIND,
            FILTERED,
            "normal_map",
            "normal_scale",
            "roughness",
            "metallic",
            "backlight",
        }
    )
    reserved_patterns = (*glsl_words.PATTERNS, *godot_words.PATTERNS)
    # @time is not Godot's TIME: a script can neither set nor read TIME (it is not the sum of
    # the frames' steps: measured, an autoload's summed _process steps trail it by about
    # 0.3 s, read back through an 8-bit colour in tests/test_godot_package.py's project;
    # Godot's docs: "not affected by time_scale or pausing ... add your own global shader
    # uniform and update it each frame"). So time is
    # the global `sway_time`, seconds into the manifest's period, which the driver sets each
    # frame and stamps shot hit times on (tests/test_godot_package.py).
    engine_names = {
        "model": "MODEL_MATRIX",
        "view_projection": "PROJECTION_MATRIX * VIEW_MATRIX",
    }
    # Material uniforms are one uniform block: GL_MAX_UNIFORM_BLOCK_SIZE in the Compatibility
    # renderer (65536 on the WebGL 2 / ANGLE build Godot was checked with).
    limits = Limits(uniform_buffer_bytes=65536, reason="Godot's material uniform block")
    options = (
        ValidatorOption(
            "--godot-engine",
            "godot_engine",
            ("auto", "on", "off"),
            "auto",
            "Check .gdshader files with the real Godot 4.6 compiler (headless Chromium): auto = "
            "when Chromium and the Godot web export are found (else glslang checks a "
            "translation, and one line says so).",
        ),
    )

    @property
    def dialect(self) -> Dialect:
        return GodotDialect()

    def conventional_name(self, u) -> str | None:
        # A per-frame input is one global for every material and effect, named by what it
        # means (`sway_wind` for @wind), as the driver and the project settings name it; a
        # field's window origin by its field (`sway_trample_origin`: one global per field).
        if u.kind == "input" and u.semantic == "field_origin":
            return GLOBAL_PREFIX + u.name
        if u.kind == "input" and u.semantic in HOLES:  # per object: material uniform arrays
            return None
        if u.kind == "input" and u.semantic not in self.engine_names:
            return GLOBAL_PREFIX + u.semantic
        return None

    def displacement_bindings(self, effect, bindings: dict[str, Binding]) -> dict[str, Binding]:
        if effect.wind_filter is None:
            return bindings
        wind = bindings[effect.wind_filter.wind]
        return {**bindings, effect.wind_filter.wind: Binding(FILTERED, wind.name)}

    def context(self, effect, iface) -> dict:
        params = [u for u in effect.uniforms if u.kind == "param" and u.type.name != "texture2d"]
        # a `@motion_fade` input and the filtered wind are always instance uniforms (per
        # object): they count too
        fades = any(u.kind == "input" and u.semantic == "motion_fade" for u in effect.uniforms)
        filtered = effect.wind_filter is not None
        fits = len(params) + fades + filtered <= MAX_INSTANCE_UNIFORMS
        return {
            "wind_filter": {
                "uniform": FILTERED_WIND,
                "local": FILTERED,
                "wind": effect.wind_filter.wind,
            }
            if filtered
            else None,
            "instance_params": fits,
            "instance_note": ""
            if fits
            else f"{len(params)} of them: Godot allows "
            f"{MAX_INSTANCE_UNIFORMS} instance uniforms per shader",
        }

    def field_pass(self, field, node, uniforms, variant: str) -> dict[str, str]:
        from swaygen.targets.godot.field_pass import canvas_item

        return canvas_item(field, node, uniforms, variant, self.dialect)

    def field_pass_layout(self, uniforms) -> dict | None:
        from swaygen.targets.godot.field_pass import BYTES_PER_TEXEL, FORMAT

        # not the uniforms' (material uniforms, set by name): the render target the pass needs
        return {
            "render_target": "SubViewport, use_hdr_2d, transparent_bg, a ColorRect of its size",
            "format": FORMAT,
            "bytes_per_texel": BYTES_PER_TEXEL,
        }

    def texture_binding(self, k: int, declared: str) -> dict:
        """A sampler2D material uniform (ShaderMaterial.set_shader_parameter); its hints carry
        the default, filter and repeat (gray has no Godot hint: it reads white unassigned)."""
        return {"uniform": declared}

    def over_budget(self, iface, bindings) -> str | None:
        mirrored = [
            b.name
            for b in iface.uniforms
            if b.uniform.is_texture and b.uniform.sampler.wrap == "mirror"
        ]
        if mirrored:
            names = ", ".join(f"`{t}`" for t in mirrored)
            return f"wraps {names} with `mirror`; Godot 4's sampler hints have no mirrored repeat"
        return super().over_budget(iface, bindings)

    def package(self):
        from swaygen.targets.godot.package import PACKAGE

        return PACKAGE

    def verify_runner(self):
        from swaygen.targets.godot.verify import RUNNER

        return RUNNER

    def validators(self, options: dict[str, str]) -> list:
        from . import validators

        return validators.chosen(options)

    def all_validators(self) -> list:
        from . import validators

        return [validators.ENGINE, validators.FALLBACK]

    def notices(self, options: dict[str, str]) -> list[str]:
        from . import validators

        return validators.notices(options)


TARGETS = (GodotTarget(),)
