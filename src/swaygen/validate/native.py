"""glslang and SPIRV-Tools from their libraries, in persistent worker processes.

Why: a glslangValidator process costs ~46 ms, ~85 % of it start-up, and the HLSL, Unity and
URP targets need one per keyword combination (~190 for the shipped specs), each followed by
spirv-val processes. The cmeel wheels that install those binaries also ship their libraries, so
the same code runs here without a process per shader. Measured with `bench/build_times.py
--tree` (swaygen build --no-cache of the shipped specs, CPU of the whole process tree, medians
of 5, on 2 cores under a load average of ~20 from other work): 15.3 s -> 5.6 s CPU.

How, and why this way:
- glslang 13's C API cannot set an entry point (HLSL has no default: without one nothing is an
  entry point, and `#define vert main` in a preamble does not help), nor name a source, and its
  `glslang_shader_parse` parses the *preprocessed* text, not the source as the CLI does. The
  wheel's libglslang.so exports the C++ API as well, so the few calls the C API lacks are made
  on the `glslang::TShader` that `glslang_shader_t` holds (its first member): `setEntryPoint`,
  `setStringsWithLengthsAndNames` and `parse` (Itanium C++ ABI: `this` is the first argument).
  Program link, I/O mapping and SPIR-V generation go through the C API. These are exactly the
  calls glslangValidator makes for `-D --hlsl-dx9-compatible -e <entry> -V`, and this module
  reproduces its output text, exit code and `.spv` files, so `glslang.py` parses both alike.
  tests/test_native.py compares the SPIR-V bytes with the CLI's over the shipped specs.
- A compiled shim would need a C++ compiler and a build step on every install (hatchling has
  none); no PyPI binding of glslang 13 with entry points exists for these wheels; a batch CLI
  cannot help, as `-V` links every HLSL file of a run into one program.
- The libraries run in worker processes (one per core at most, started once, fed over a pipe)
  rather than in swaygen itself: glslang has crashed on broken inputs before, and a crash must
  become a finding, not kill the build. A dead worker is replaced.
- `#include` needs glslang's C++ Includer class; a program with an `#include` line is compiled
  by the CLI instead (generated code has none: Unity's and URP's stand-ins are inlined).
- spirv-val: `spvValidateWithOptions` from the spirv-tools wheel's libSPIRV-Tools-shared.so
  (the CLI's own code and version), under the same target environment. Its C API returns one
  diagnostic (validation stops at the first error, as the CLI does).
- The SPIRV-Tools copy inside libSPIRV.so (glslang's optimizer) and libSPIRV-Tools-shared.so
  export the same symbols: the validator library is loaded first, privately and bound at
  once, so neither binds to the other's code.
"""

from __future__ import annotations

import ctypes
import os
import pickle
import struct
import sys

# glslang_c_shader_types.h
_STAGE = {"vertex": 0, "fragment": 4}  # GLSLANG_STAGE_VERTEX / _FRAGMENT (EShLanguage)
_SOURCE_GLSL, _CLIENT_NONE, _TARGET_NONE = 1, 0, 0
_SOURCE_HLSL, _CLIENT_VULKAN, _VULKAN_1_0, _TARGET_SPV, _SPV_1_0 = 2, 1, 1 << 22, 1, 1 << 16
_NO_PROFILE = 1  # ENoProfile
# glslangValidator -V -D --hlsl-dx9-compatible: SPIR-V rules, Vulkan rules, HLSL, DX9 compat.
_MESSAGES = (1 << 3) | (1 << 4) | (1 << 6) | (1 << 13)
_DEFAULT_VERSION = 100  # the CLI's default without --default-desktop
_CXX = {
    "set_entry": "_ZN7glslang7TShader13setEntryPointEPKc",
    "set_strings": "_ZN7glslang7TShader29setStringsWithLengthsAndNamesEPKPKcPKiS4_i",
    "parse": "_ZN7glslang7TShader5parseEPK16TBuiltInResourcei8EProfilebb11EShMessagesRNS0_8IncluderE",
    "forbid_vtable": "_ZTVN7glslang7TShader14ForbidIncluderE",
}

_vp = ctypes.c_void_p


class _Callbacks(ctypes.Structure):
    _fields_ = [("include_system", _vp), ("include_local", _vp), ("free_include_result", _vp)]


class _Input(ctypes.Structure):  # glslang_input_t
    _fields_ = [
        ("language", ctypes.c_int),
        ("stage", ctypes.c_int),
        ("client", ctypes.c_int),
        ("client_version", ctypes.c_int),
        ("target_language", ctypes.c_int),
        ("target_language_version", ctypes.c_int),
        ("code", ctypes.c_char_p),
        ("default_version", ctypes.c_int),
        ("default_profile", ctypes.c_int),
        ("force_default_version_and_profile", ctypes.c_int),
        ("forward_compatible", ctypes.c_int),
        ("messages", ctypes.c_int),
        ("resource", _vp),
        ("callbacks", _Callbacks),
        ("callbacks_ctx", _vp),
    ]


class _SpvOptions(ctypes.Structure):  # glslang_spv_options_t; all false = the CLI's defaults
    _fields_ = [
        (name, ctypes.c_bool)
        for name in (
            "generate_debug_info",
            "strip_debug_info",
            "disable_optimizer",
            "optimize_size",
            "disassemble",
            "validate",
            "emit_nonsemantic_shader_debug_info",
            "emit_nonsemantic_shader_debug_source",
            "compile_only",
        )
    ]


class _Binary(ctypes.Structure):  # spv_const_binary_t
    _fields_ = [("code", ctypes.POINTER(ctypes.c_uint32)), ("wordCount", ctypes.c_size_t)]


class _Position(ctypes.Structure):
    _fields_ = [("line", ctypes.c_size_t), ("column", ctypes.c_size_t), ("index", ctypes.c_size_t)]


class _Diagnostic(ctypes.Structure):
    _fields_ = [
        ("position", _Position),
        ("error", ctypes.c_char_p),
        ("isTextSource", ctypes.c_bool),
    ]


def _bind(lib: ctypes.CDLL, name: str, restype, *argtypes) -> ctypes._CFuncPtr:  # type: ignore[name-defined]
    fn = lib[name]
    fn.restype = restype
    fn.argtypes = list(argtypes)
    return fn


class Libraries:
    """The loaded libraries (worker side). One per process: glslang's process state is global."""

    def __init__(self, glslang_lib: str, spirv_tools_lib: str) -> None:
        load = ctypes.RTLD_GLOBAL
        # Validator first, private, bound now: see the module docstring.
        tools = ctypes.CDLL(os.path.join(spirv_tools_lib, "libSPIRV-Tools-shared.so"))
        gl = ctypes.CDLL(os.path.join(glslang_lib, "libglslang.so"), mode=load)
        spv = ctypes.CDLL(os.path.join(glslang_lib, "libSPIRV.so"), mode=load)
        limits = ctypes.CDLL(
            os.path.join(glslang_lib, "libglslang-default-resource-limits.so"), mode=load
        )
        self._libs = (tools, gl, spv, limits)
        self.resource = _bind(limits, "glslang_default_resource", _vp)()
        _bind(gl, "glslang_initialize_process", ctypes.c_int)()
        self.shader_create = _bind(gl, "glslang_shader_create", _vp, ctypes.POINTER(_Input))
        self.shader_delete = _bind(gl, "glslang_shader_delete", None, _vp)
        self.shader_log = _bind(gl, "glslang_shader_get_info_log", ctypes.c_char_p, _vp)
        self.shader_debug_log = _bind(gl, "glslang_shader_get_info_debug_log", ctypes.c_char_p, _vp)
        self.program_create = _bind(gl, "glslang_program_create", _vp)
        self.program_delete = _bind(gl, "glslang_program_delete", None, _vp)
        self.program_add = _bind(gl, "glslang_program_add_shader", None, _vp, _vp)
        self.program_link = _bind(gl, "glslang_program_link", ctypes.c_int, _vp, ctypes.c_int)
        self.program_map_io = _bind(gl, "glslang_program_map_io", ctypes.c_int, _vp)
        self.program_log = _bind(gl, "glslang_program_get_info_log", ctypes.c_char_p, _vp)
        self.program_debug_log = _bind(
            gl, "glslang_program_get_info_debug_log", ctypes.c_char_p, _vp
        )
        self.generate = _bind(
            spv,
            "glslang_program_SPIRV_generate_with_options",
            None,
            _vp,
            ctypes.c_int,
            ctypes.POINTER(_SpvOptions),
        )
        self.spirv_size = _bind(spv, "glslang_program_SPIRV_get_size", ctypes.c_size_t, _vp)
        self.spirv_ptr = _bind(spv, "glslang_program_SPIRV_get_ptr", _vp, _vp)
        self.spirv_messages = _bind(spv, "glslang_program_SPIRV_get_messages", ctypes.c_char_p, _vp)
        self.set_entry = _bind(gl, _CXX["set_entry"], None, _vp, ctypes.c_char_p)
        self.set_strings = _bind(gl, _CXX["set_strings"], None, _vp, _vp, _vp, _vp, ctypes.c_int)
        self.parse = _bind(
            gl,
            _CXX["parse"],
            ctypes.c_bool,
            _vp,
            _vp,
            ctypes.c_int,
            ctypes.c_int,
            ctypes.c_bool,
            ctypes.c_bool,
            ctypes.c_int,
            _vp,
        )
        # A glslang::TShader::ForbidIncluder is just its vtable pointer (Itanium ABI: the
        # symbol's address + 2 words, past offset-to-top and typeinfo).
        vtable = ctypes.c_void_p.in_dll(gl, _CXX["forbid_vtable"])
        self._forbid = (ctypes.c_void_p * 1)(ctypes.addressof(vtable) + 2 * ctypes.sizeof(_vp))
        env = ctypes.c_int()
        parse_env = _bind(tools, "spvParseTargetEnv", ctypes.c_bool, ctypes.c_char_p, _vp)
        if not parse_env(b"vulkan1.0", ctypes.byref(env)):
            raise RuntimeError("SPIRV-Tools does not know target environment vulkan1.0")
        self.spv_context = _bind(tools, "spvContextCreate", _vp, ctypes.c_int)(env.value)
        self.spv_options = _bind(tools, "spvValidatorOptionsCreate", _vp)()
        self.spv_validate = _bind(
            tools,
            "spvValidateWithOptions",
            ctypes.c_int,
            _vp,
            _vp,
            ctypes.POINTER(_Binary),
            ctypes.POINTER(ctypes.POINTER(_Diagnostic)),
        )
        self.spv_diagnostic_destroy = _bind(
            tools, "spvDiagnosticDestroy", None, ctypes.POINTER(_Diagnostic)
        )
        version = _bind(tools, "spvSoftwareVersionString", ctypes.c_char_p)()
        self.spirv_tools_version = (version or b"?").decode()

    def _parse(
        self, language: int, stage: str, text: str, name: str | None = None, entry: str = ""
    ) -> tuple[int, bool, tuple]:
        """A new glslang shader with `text` parsed as glslangValidator does: GLSL with no
        options (unnamed: messages say `0:LINE`), or HLSL with the -V -D --hlsl-dx9-compatible
        rules, source `name` and entry point `entry`. Returns (shader, parsed, what glslang
        points into): the caller keeps the last alive until it deletes the shader."""
        hlsl = language == _SOURCE_HLSL
        code = text.encode("utf-8")
        messages = _MESSAGES if hlsl else 0  # EShMsgDefault
        given = _Input(
            language=language,
            stage=_STAGE[stage],
            client=_CLIENT_VULKAN if hlsl else _CLIENT_NONE,
            client_version=_VULKAN_1_0 if hlsl else 0,
            target_language=_TARGET_SPV if hlsl else _TARGET_NONE,
            target_language_version=_SPV_1_0 if hlsl else 0,
            code=code,
            default_version=_DEFAULT_VERSION,
            default_profile=_NO_PROFILE,
            messages=messages,
            resource=self.resource,
        )
        shader = self.shader_create(ctypes.byref(given))
        tshader = ctypes.cast(shader, ctypes.POINTER(_vp))[0]  # glslang_shader_s.shader
        strings = (ctypes.c_char_p * 1)(code)
        names = (ctypes.c_char_p * 1)(name.encode("utf-8")) if name is not None else None
        self.set_strings(tshader, strings, None, names, 1)
        if entry:
            self.set_entry(tshader, entry.encode("utf-8"))
        parsed = self.parse(
            tshader,
            self.resource,
            _DEFAULT_VERSION,
            _NO_PROFILE,
            False,
            False,
            messages,
            ctypes.addressof(self._forbid),
        )
        return shader, bool(parsed), (given, code, strings, names)

    def compile_hlsl(
        self, units: list[tuple[str, str, str]], entry: str, legalize: bool = True
    ) -> tuple[int, str, dict[str, bytes]]:
        """glslangValidator -D --hlsl-dx9-compatible -e ENTRY -V over `units` (stage, name,
        text), as one program: returns its exit code, stdout and each stage's SPIR-V.
        legalize=False: as with `-Od` (no HLSL legalization passes; see plugin.py)."""
        out: list[str] = []

        def puts(text: bytes | None) -> None:  # the CLI's PutsIfNonEmpty
            if text:
                out.append(text.decode("utf-8", "replace") + "\n")

        program = self.program_create()
        shaders = []
        keep = []  # what glslang points into, alive until the shaders are deleted
        compile_failed = False
        try:
            for stage, name, text in units:
                shader, parsed, inputs = self._parse(_SOURCE_HLSL, stage, text, name, entry)
                shaders.append(shader)
                keep.append(inputs)
                compile_failed |= not parsed
                self.program_add(program, shader)
                puts(name.encode("utf-8"))
                puts(self.shader_log(shader))
                puts(self.shader_debug_log(shader))
            # The CLI links even after a failed compile, and then often crashes (SIGSEGV), so
            # its caller compiles each entry on its own for the messages: do not link then.
            link_failed = compile_failed or not self.program_link(program, _MESSAGES)
            link_failed |= not compile_failed and not self.program_map_io(program)
            puts(self.program_log(program))
            puts(self.program_debug_log(program))
            spirv: dict[str, bytes] = {}
            if compile_failed or link_failed:
                out.append("SPIR-V is not generated for failed compile or link\n")
            else:
                options = _SpvOptions(disable_optimizer=not legalize)
                words = ctypes.cast(program, ctypes.POINTER(_vp))
                for stage, _, _ in sorted(units, key=lambda u: _STAGE[u[0]]):
                    # glslang_program_s.spirv is a std::vector the C API appends to, and the
                    # optimizer reads all of it: empty it (end = begin) as the CLI's fresh one.
                    words[2] = words[1]
                    self.generate(program, _STAGE[stage], ctypes.byref(options))
                    size = self.spirv_size(program) * 4
                    spirv[stage] = ctypes.string_at(self.spirv_ptr(program), size)
                    messages = self.spirv_messages(program)
                    if messages:
                        out.append(messages.decode("utf-8", "replace"))
            code = 2 if compile_failed else 3 if link_failed else 0  # the CLI's exit codes
            return code, "".join(out), spirv
        finally:
            self.program_delete(program)
            for shader in shaders:
                self.shader_delete(shader)

    def compile_glsl(self, units: list[tuple[str, str]]) -> list[tuple[bool, str]]:
        """`glslangValidator FILE...` (no options: GLSL, each file compiled on its own, not
        linked) over `units` (stage, text): each one's verdict and what the CLI prints under
        its file name. Unnamed strings, as the CLI's: messages say `0:LINE`."""
        answers = []
        for stage, text in units:
            shader, parsed, inputs = self._parse(_SOURCE_GLSL, stage, text)
            try:
                log = b"".join(
                    text + b"\n"
                    for text in (self.shader_log(shader), self.shader_debug_log(shader))
                    if text
                )
                answers.append((parsed, log.decode("utf-8", "replace")))
            finally:
                self.shader_delete(shader)
                del inputs
        return answers

    def validate_spirv(self, module: bytes) -> tuple[int, str]:
        """spirv-val --target-env vulkan1.0: exit code and output, as the CLI prints them."""
        if len(module) % 4:
            return 1, "error: Corrupt module: length is not a multiple of 4 bytes\n"
        words = (ctypes.c_uint32 * (len(module) // 4)).from_buffer_copy(module)
        binary = _Binary(words, len(words))
        diagnostic = ctypes.POINTER(_Diagnostic)()
        status = self.spv_validate(
            self.spv_context, self.spv_options, ctypes.byref(binary), ctypes.byref(diagnostic)
        )
        text = ""
        if diagnostic:
            d = diagnostic.contents
            where = f"line {d.position.index}: " if d.position.index > 0 else ""
            text = f"error: {where}{(d.error or b'').decode('utf-8', 'replace')}\n"
            self.spv_diagnostic_destroy(diagnostic)
        return (0 if status == 0 else 1), text


# --- the worker process -------------------------------------------------------------------

_HEADER = struct.Struct("<I")


def send(stream, obj: object) -> None:
    data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    stream.write(_HEADER.pack(len(data)) + data)
    stream.flush()


def receive(stream) -> object:
    header = stream.read(_HEADER.size)
    if len(header) < _HEADER.size:
        raise EOFError
    (size,) = _HEADER.unpack(header)
    data = stream.read(size)
    if len(data) < size:
        raise EOFError
    return pickle.loads(data)


def serve(glslang_lib: str, spirv_tools_lib: str) -> None:
    """Worker loop: requests on stdin, answers on the original stdout. The libraries' own
    prints go to stderr, never into the answers."""
    answers = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)
    requests = sys.stdin.buffer
    try:
        libs = Libraries(glslang_lib, spirv_tools_lib)
    except (OSError, AttributeError, RuntimeError) as exc:
        send(answers, ("error", f"{type(exc).__name__}: {exc}"))
        return
    send(answers, ("ready", libs.spirv_tools_version))
    while True:
        try:
            kind, args = receive(requests)  # type: ignore[misc]
        except EOFError:
            return
        if kind == "compile":
            send(answers, libs.compile_hlsl(*args))
        elif kind == "glsl":
            send(answers, libs.compile_glsl(*args))
        elif kind == "validate":
            send(answers, libs.validate_spirv(*args))
        else:  # not a request of workers.py: end, so the caller sees a dead worker at once
            return


if __name__ == "__main__":
    serve(sys.argv[1], sys.argv[2])
