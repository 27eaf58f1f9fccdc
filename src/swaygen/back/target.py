"""What a target is: one object that owns everything about one output language.

A target package (`swaygen/targets/<name>/`) defines `Target` subclass instances and registers
them in one line of `swaygen/targets/__init__.py` (or by entry point: see there). The rest of swaygen
only iterates the registry: the build step, the manifest, the validation runner, the CLI and
the tests never name a target.

A target owns:
- its files (`outputs`: stage key, template, suffix) and entry points: one set per variant, or,
  for `scope = "effect"` (engine shaders such as Unity's), one set per effect in which each
  variant is a keyword combination (`variant_keywords`, and `shader_info` for the manifest);
- its spelling (`dialect`, a `back.printer.Dialect`) and templates (`templates/` in its package,
  `template_folder`; `template_imports`: the targets whose folders they import);
- its names: reserved words, builtin and generated names (`reserved`), which the namer avoids
  by renaming a user's uniform in this target's code only, and the names its engine supplies
  (`engine_names`: semantic -> expression, e.g. Unity's `_Time.y`);
- its resource limits (`Limits`), applied to its own files only;
- its uniform layout (`layout`), if its engine needs one (WGSL's bind groups and structs);
- its validators (`validators`), plugins of `swaygen.validate.plugin.Validator`;
- how `swaygen verify` runs its code on the software GPUs (`verify_runner`: a `VerifyRunner`,
  or the reason it is not run, which verify prints);
- its project-level files (`project_files`: written once per output folder, beside the
  effects, e.g. Unity's C# driver) and their validators (`project_validators`).

Kept import-light (no jinja2, no compiler): the build step's no-change path reads the registry.
"""

from __future__ import annotations

import re
import sys
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar

if TYPE_CHECKING:
    from swaygen.back.interface import VariantInterface
    from swaygen.back.package import EnginePackage
    from swaygen.back.printer import Dialect
    from swaygen.ir.effect import EffectIR, Uniform, Variant
    from swaygen.validate.plugin import ProjectValidator, Validator


@dataclass(frozen=True)
class Output:
    """One file a variant (or, for an effect-scoped target, an effect) has in a target."""

    key: str  # 'module' (both stages in one file) | 'vertex' | 'fragment' | a target's own
    template: str  # file under the target's template folder
    suffix: str  # appended to the variant (or effect) name


@dataclass(frozen=True)
class Limits:
    """Resource limits of a target, checked per variant against its interface."""

    vertex_uniform_vectors: int | None = None  # vec4 slots for vertex-stage uniforms
    fragment_uniform_vectors: int | None = None  # and for the fragment stage's
    uniform_buffer_bytes: int | None = None  # one uniform block / struct
    max_array_length: int | None = None  # elements of one uniform array
    reason: str = ""  # where the figure comes from, for the warning
    fragment_reason: str = ""  # where the fragment stage's comes from, if not from `reason`
    # texture units the vertex stage is guaranteed (GLSL ES 1.00: 0), and where that comes from
    vertex_textures: int | None = None
    textures_reason: str = ""


@dataclass(frozen=True)
class ValidatorOption:
    """A command-line option a target's validators take (`--NAME`, passed on as `key`)."""

    flag: str  # e.g. "--godot-engine"
    key: str  # the validator option key, e.g. "godot_engine"
    choices: tuple[str, ...]
    default: str
    help: str


@dataclass(frozen=True)
class VerifyRunner:
    """How `swaygen verify` (and the execution tests) run a target's emitted code on a
    software GPU and read back the displaced world positions (swaygen.verify.engine).

    The callables take the target's name first, so one runner serves a family of targets."""

    device: str  # "gl": Mesa through moderngl; "wgpu": naga and llvmpipe (opened before a run)
    # (target, compiled variant, manifest variant, values, vertices, programs)
    #   -> [(program label, displaced world positions (n, 3))]
    run: Callable[..., list]
    # SPIR-V runners: (target, compiled variant, manifest variant, normal) -> [(label, Probe)],
    # which verify compiles for every target and variant in one batch and passes to `run`
    probes: Callable[..., list] | None = None
    # SPIR-V runners: (target, manifest variant, values, compiled) -> the program's uniforms
    values: Callable[..., dict] | None = None
    # What it takes back to object space and out again (accuracy.transform_round_trip):
    # "displaced" (the displaced position), "offset" (the offset alone) or None.
    round_trip: str | None = None
    # A line verify prints when the target runs (what the rows do and do not show), or None.
    note: Callable[[], str] | None = None
    # Whether `run` binds texture parameters (execute.gpu.BoundTexture values); verify skips,
    # with the reason, the variants of an effect that has some on a runner that does not.
    textures: bool = False
    no_textures: str = "its runner binds no texture parameters yet"  # why not, when not


@dataclass(frozen=True)
class Binding:
    """How one uniform appears in one target's code."""

    code: str  # the expression the displacement reads (`stiffness`, `u.stiffness`, `_Time.y`)
    name: str | None  # the declared name the engine binds; None when the engine supplies it


# Clip-space conventions (the manifest's `clip_space`): NDC z at the near and far planes, whether
# +y in NDC is up on screen, the framebuffer's origin, and whether the engine builds
# view_projection itself (then the rest is the engine's business: Unity reverses z on D3D).
GL_CLIP = {
    "depth": [-1, 1],
    "ndc_y_up": True,
    "framebuffer_origin": "bottom-left",
    "engine_matrix": False,
}
D3D_CLIP = {
    "depth": [0, 1],
    "ndc_y_up": True,
    "framebuffer_origin": "top-left",
    "engine_matrix": False,
}
ENGINE_CLIP = {
    "depth": "engine",
    "ndc_y_up": True,
    "framebuffer_origin": "engine",
    "engine_matrix": True,
}

# Everything a target reserves is renamed in that target only (the prefix no target allows,
# `sway_`, is the language's: ir.names.LANGUAGE_PREFIX).
RENAMED_PREFIX = "sway_u_"  # renamed uniforms; never produced by anything else
# WebGL 1.0 "Maximum GLSL Token Size" (6.24 in 1.0.3): a token over 256 characters is an
# error ("token too long"), though GLSL ES itself allows 1024: a renamed uniform stays within.
MAX_IDENTIFIER = 256


def renamed(name: str) -> str:
    """`sway_u_NAME`, or, where that is over MAX_IDENTIFIER characters (a 250-character
    `gl_...` name), the prefix, NAME's start and 8 hex digits of NAME's hash: unique still
    (names never contain `__` nor start with `_`, so no `__` is made)."""
    full = RENAMED_PREFIX + name
    if len(full) <= MAX_IDENTIFIER:
        return full
    import hashlib

    digest = hashlib.sha256(name.encode("utf-8")).hexdigest()[:8]
    return RENAMED_PREFIX + name[: MAX_IDENTIFIER - len(RENAMED_PREFIX) - 8] + digest


class Target:
    """Base class of a target. Subclasses set the class attributes and override hooks."""

    name: ClassVar[str]
    description: ClassVar[str]
    template_folder: ClassVar[str]  # the name its templates are loaded under ("glsl/x.j2")
    # Targets whose template folders this target's templates import (Unity's import "hlsl/...").
    template_imports: ClassVar[tuple[type[Target], ...]] = ()
    outputs: ClassVar[tuple[Output, ...]]
    entry_points: ClassVar[dict[str, str]]  # stage -> entry point name
    keywords: ClassVar[frozenset[str]] = frozenset()  # reserved words and builtin names
    generated_names: ClassVar[frozenset[str]] = frozenset()  # what the templates declare
    reserved_patterns: ClassVar[tuple[re.Pattern[str], ...]] = ()  # type families, prefixes
    engine_names: ClassVar[dict[str, str]] = {}  # semantic -> expression the engine supplies
    # "variant": files per variant; "effect": one set of files per effect, variants selected
    # by keywords (`variant_keywords`), rendered from every variant at once (`render_effect`).
    scope: ClassVar[str] = "variant"
    # Effect-scoped targets whose validators compile each keyword combination on its own, so
    # that a shard (`--shard`) can validate the combinations of its own variants only
    # (ValidationJob.part); any other effect-scoped file is validated whole by one shard.
    validates_keyword_parts: ClassVar[bool] = False
    limits: ClassVar[Limits] = Limits()
    # Clip-space conventions of the target's API (the manifest's `clip_space`).
    clip_space: ClassVar[dict[str, object]] = GL_CLIP
    options: ClassVar[tuple[ValidatorOption, ...]] = ()  # added to `build` and `validate`
    # Its files' comment syntax (`swaygen.validate.texts.SYNTAXES`): which comments cannot
    # change a validator's verdict, so that files differing only in them are validated once.
    # "": none (only identical files share a validation).
    comments: ClassVar[str] = ""
    # A field's update pass (swaygen.ir.field): the file suffixes of one pass by key and its
    # entry points, or None: this target builds no variant of an effect that has a field.
    field_pass_outputs: ClassVar[dict[str, str] | None] = None
    # whether it prints an effect's fragment outputs (`coverage`, `shade`: ir/fragment.py);
    # one that does not builds no variant of such an effect (targets/fragment_stage.py)
    fragment_stage: ClassVar[bool] = False
    field_pass_entry_points: ClassVar[dict[str, str]] = {}

    def field_pass(self, field, node, uniforms, variant: str) -> dict[str, str]:
        """The update pass's files (key -> text) of one field for one variant."""
        raise NotImplementedError

    def field_pass_effect(self, field, effect, parts) -> dict[str, str]:
        """Effect-scoped targets: one field's update pass (key -> text) for every variant at
        once, selected by keywords; `parts`: each variant's (variant, pass DAG, uniforms)."""
        raise NotImplementedError

    def field_pass_layout(self, uniforms) -> dict | None:
        """How the pass's uniforms are laid out for the engine, where the target has a layout."""
        return None

    @property
    def dialect(self) -> Dialect:
        raise NotImplementedError

    @property
    def template_dir(self) -> Path:
        """The folder of `template_folder`: `templates/` beside the module that defines the
        target's class (a target package's own, `swaygen/targets/<name>/templates/`)."""
        return Path(sys.modules[type(self).__module__].__file__).parent / "templates"

    def template_dirs(self) -> dict[str, Path]:
        """Every template folder this target's templates load from, by name: its own and
        those of `template_imports`."""
        out: dict[str, Path] = {}
        for imported in self.template_imports:
            out.update(imported().template_dirs())
        out[self.template_folder] = self.template_dir
        return out

    # ---- files ----
    def filenames(self, name: str) -> dict[str, str]:
        """File key -> file name, for a variant (or an effect, for an effect-scoped target)."""
        return {o.key: f"{name}{o.suffix}" for o in self.outputs}

    def variant_keywords(self, effect: EffectIR, variant: Variant) -> list[str]:
        """Effect-scoped targets: the keywords that select `variant` in the effect's files."""
        return []

    def shader_info(self, effect: EffectIR) -> dict | None:
        """Effect-scoped targets: the manifest's `shaders.<target>` entry (shader name, file,
        keyword per axis value), or None."""
        return None

    @property
    def suffixes(self) -> tuple[str, ...]:
        return tuple(o.suffix for o in self.outputs)

    def job_problem(self, files: dict, entries: dict[str, str]) -> str | None:
        """Why a validation job for this target is malformed, or None."""
        wanted = {o.key for o in self.outputs}
        if set(files) != wanted:
            return f"{self.name} needs files {sorted(wanted)}, got {sorted(files)}"
        return None

    # ---- names ----
    def is_reserved(self, name: str) -> bool:
        return (
            name in self.keywords
            or name in self.generated_names
            or any(p.match(name) for p in self.reserved_patterns)
        )

    def bindings(self, uniforms: Iterable[Uniform]) -> dict[str, Binding]:
        """Uniform name -> how this target spells it: the first of `name_candidates` that
        this target does not reserve and no other uniform has. By default a reserved name
        becomes `name_`, or `sway_u_name` when `name_` is taken or reserved too:
        deterministic, and never a collision (the language keeps `sway_` for generated code)."""
        uniforms = list(uniforms)
        taken = {u.name for u in uniforms}
        out: dict[str, Binding] = {}
        for u in uniforms:
            supplied = self.engine_names.get(u.semantic)
            if supplied is not None and u.kind in ("input", "builtin"):
                out[u.name] = Binding(supplied, None)
                continue
            *preferred, last = self.name_candidates(u)
            free = (
                c for c in preferred if not self.is_reserved(c) and (c == u.name or c not in taken)
            )
            name = self.conventional_name(u) or next(free, last)
            taken.add(name)
            out[u.name] = Binding(self.reference(name, u), name)
        return out

    def conventional_name(self, u: Uniform) -> str | None:
        """A name the target's engine gives this uniform by convention (Unity's `_MainTex`
        for the albedo texture): taken outright; the target reserves it for everyone else."""
        return None

    def name_candidates(self, u: Uniform) -> tuple[str, ...]:
        """Declared names to try for a uniform, best first; the last is used whatever happens,
        so it must be unique by construction."""
        return (u.name, f"{u.name}_", renamed(u.name))

    def reference(self, declared: str, uniform: Uniform) -> str:
        """How the displacement reads a declared uniform (WGSL: a member of the struct of the
        uniform's bind group)."""
        return declared

    # ---- limits ----
    def over_budget(self, iface: VariantInterface, bindings: dict[str, Binding]) -> str | None:
        """Why this variant cannot be emitted for this target, or None."""
        from swaygen.back.interface import fragment_uniform_vectors, vertex_uniform_vectors

        lim = self.limits
        textures = [b.name for b in iface.uniforms if b.uniform.is_texture]
        if lim.vertex_textures is not None and len(textures) > lim.vertex_textures:
            names = ", ".join(f"`{t}`" for t in textures)
            return (
                f"samples {len(textures)} texture(s) in the vertex stage ({names}); "
                f"{lim.textures_reason or self.name} guarantees {lim.vertex_textures} "
                "vertex texture units"
            )
        for stage, limit, count, source in (
            ("vertex", lim.vertex_uniform_vectors, vertex_uniform_vectors, lim.reason),
            (
                "fragment",
                lim.fragment_uniform_vectors,
                fragment_uniform_vectors,
                lim.fragment_reason or lim.reason,
            ),
        ):
            used = count(iface) if limit is not None else 0
            if limit is not None and used > limit:
                return (
                    f"needs {used} vec4 {stage} uniforms; {source or self.name} guarantees {limit}"
                )
        if lim.uniform_buffer_bytes is not None:
            size = self.uniform_bytes(iface, bindings)
            if size > lim.uniform_buffer_bytes:
                return (
                    f"needs {size} bytes of uniforms; {lim.reason or self.name} allows "
                    f"{lim.uniform_buffer_bytes}"
                )
        if lim.max_array_length is not None:
            longest = max((b.count or 0 for b in iface.uniforms), default=0)
            if longest > lim.max_array_length:
                return (
                    f"has a {longest}-element uniform array; {lim.reason or self.name} "
                    f"allows {lim.max_array_length}"
                )
        return None

    def uniform_bytes(self, iface: VariantInterface, bindings: dict[str, Binding]) -> int:
        """Bytes of the variant's uniform block: by default one 16-byte slot per uniform and
        array element (how constant buffers and std140 lay out our vec4-based interface)."""
        from swaygen.back.interface import uniform_vectors

        return 16 * uniform_vectors(iface)

    def texture_binding(self, k: int, declared: str) -> dict[str, Any]:
        """How an engine binds the k-th texture parameter (1, 2, ...) in this target's code
        (the manifest's `textures[].bind`): by default a sampler uniform and the texture unit
        it is suggested (unit 0 is the albedo's)."""
        return {"uniform": declared, "unit": k}

    # ---- emitting ----
    def layout(self, iface: VariantInterface, bindings: dict[str, Binding]) -> dict | None:
        """The engine-facing memory layout of the uniforms, if this target has one."""
        return None

    def context(self, effect: EffectIR, iface: VariantInterface) -> dict[str, Any]:
        """Extra template variables of this target."""
        return {}

    def displacement_bindings(
        self, effect: EffectIR, bindings: dict[str, Binding]
    ) -> dict[str, Binding]:
        """How the material's displacement reads each uniform, where that is not the uniform
        itself (Godot: a filtered effect's wind, a local choosing the instance's filtered wind
        or the global): by default `bindings`."""
        return bindings

    # ---- validation ----
    def validators(self, options: dict[str, str]) -> list[Validator]:
        """The checks every file of this target goes through (`options`: `validate_jobs`)."""
        raise NotImplementedError

    def all_validators(self) -> list[Validator]:
        """Every validator this target may run, whatever the options (their descriptions are
        SARIF's rules): by default those of the default options, and the project files'."""
        return [*self.validators({}), *self.project_validators()]  # type: ignore[list-item]

    def notices(self, options: dict[str, str]) -> list[str]:
        """One-line notes about checks that will not run with these options (never silent)."""
        return []

    # ---- verify ----
    def verify_runner(self) -> VerifyRunner | str:
        """How `swaygen verify` runs this target, or why it does not (printed as a note)."""
        return "it has no verify runner (Target.verify_runner)"

    # ---- project-level files ----
    # The folder under the output folder of the files this target writes once per project
    # (not per effect) from every effect's manifest, or None: it has none. Targets that share
    # a folder (Unity's built-in and URP) share its files, made by the first of them. Not an
    # effect folder: an effect name cannot contain a hyphen.
    project_folder: ClassVar[str | None] = None
    project_label: ClassVar[str] = "the project files"  # in "cannot write <label>: ..."

    def project_files(self, manifests: list[dict]) -> dict[str, str]:
        """The project files (path in project_folder -> text) for the manifests of every
        effect that has files of this target (or of one that shares the folder). Raises
        KeyError or ValueError on manifests it cannot use (they disagree, or were edited)."""
        return {}

    def project_validators(self) -> list[ProjectValidator]:
        """The checks of this target's project files (swaygen.validate.plugin)."""
        return []

    # ---- the engine package (`swaygen package`) ----
    def package(self) -> EnginePackage | None:
        """The engine package this target's files go into (shared by the targets of one
        engine: the same object), or None."""
        return None

    def describe_files(self) -> str:
        stem = "<effect>" if self.scope == "effect" else "<variant>"
        return ", ".join(f"{stem}{o.suffix}" for o in self.outputs)


@dataclass
class Registry:
    """The targets, in registration order (the order of the manifest and of listings)."""

    targets: dict[str, Target] = field(default_factory=dict)

    def add(self, target: Target) -> None:
        if target.name in self.targets:
            raise ValueError(f"target {target.name!r} is registered twice")
        self.targets[target.name] = target

    def __getitem__(self, name: str) -> Target:
        return self.targets[name]

    def __iter__(self):
        return iter(self.targets.values())

    def __contains__(self, name: object) -> bool:
        return name in self.targets

    def names(self) -> tuple[str, ...]:
        return tuple(self.targets)

    def packages(self) -> dict[str, EnginePackage]:
        """The engine packages of the targets, by engine name, in registration order."""
        found: dict[str, EnginePackage] = {}
        for target in self:
            package = target.package()
            if package is None:
                continue
            if found.setdefault(package.name, package) is not package:
                raise ValueError(f"two engine packages are named {package.name!r}")
        return found
