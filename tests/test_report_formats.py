"""`--format json|sarif`: the diagnostics of `swaygen build` and `swaygen validate` as one
document for CI, with the same content as the terminal output and the same exit codes.

SARIF documents are checked against the official SARIF 2.1.0 JSON Schema (tests/sarif/,
with its format checks: a URI with a space in it fails)."""

from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path

import jsonschema
import pytest
from click.testing import CliRunner
from needs import unavailable
from test_bad_inputs import BAD, CASES, ROOT
from test_build_step import SOURCE as GRASS

from swaygen.cli import main
from swaygen.diagnostics import Diagnostic, Span
from swaygen.front.loader import library_path
from swaygen.report import Report
from swaygen.targets.unity import csharp

SCHEMA = Path(__file__).resolve().parent / "sarif" / "sarif-schema-2.1.0.json"
SCHEMA_SHA256 = "c3b4bb2d6093897483348925aaa73af03b3e3f4bd4ca38cef26dcb4212a2682e"
HEAD = re.compile(r"^(\S.*?):(\d+):(\d+): (error|warning|note): (.*)$")
HINT = re.compile(r"^  = hint: (.*)$")


@pytest.fixture(scope="module")
def sarif_schema() -> jsonschema.Draft4Validator:
    data = SCHEMA.read_bytes()
    assert hashlib.sha256(data).hexdigest() == SCHEMA_SHA256  # as vendored (tests/sarif/)
    schema = json.loads(data)
    assert schema["title"] == "Static Analysis Results Format (SARIF) Version 2.1.0 JSON Schema"
    assert schema["id"] == (
        "https://docs.oasis-open.org/sarif/sarif/v2.1.0/errata01/os/schemas/sarif-schema-2.1.0.json"
    )
    jsonschema.Draft4Validator.check_schema(schema)
    checker = jsonschema.FormatChecker()
    assert "uri-reference" in checker.checkers  # rfc3986-validator is installed (test extra)
    return jsonschema.Draft4Validator(schema, format_checker=checker)


def _valid(validator: jsonschema.Draft4Validator, log: dict) -> dict:
    errors = [f"{list(e.absolute_path)}: {e.message}" for e in validator.iter_errors(log)]
    assert errors == []
    return log


def _swaygen(*args: str):
    return CliRunner().invoke(main, list(args))


def _terminal(text: str) -> list[dict]:
    """The diagnostics in terminal output: path, line, column, severity, message, hint."""
    found: list[dict] = []
    for line in text.splitlines():
        if m := HEAD.match(line):
            path, ln, col, severity, message = m.groups()
            found.append(
                {"path": path, "line": int(ln), "column": int(col), "severity": severity}
                | {"message": message, "hint": None}
            )
        elif (m := HINT.match(line)) and found:
            found[-1]["hint"] = m.group(1)
    return found


def _bad(name: str, tmp_path: Path, *args: str):
    source = (BAD / name).relative_to(ROOT).as_posix()
    return _swaygen("build", source, "-o", str(tmp_path / "out"), "--no-validate", *args)


# ---- the bad-input suite ----------------------------------------------------------------------


@pytest.mark.parametrize("name", CASES)
def test_json_of_a_bad_input_has_the_terminals_diagnostics(name, tmp_path, monkeypatch):
    monkeypatch.chdir(ROOT)
    expected = (BAD / name.replace(".sway", ".expected")).read_text("utf-8")
    result = _bad(name, tmp_path, "--format", "json")
    assert result.exit_code == 2, result.output
    # the terminal output is unchanged; with the document on stdout, the summary joins stderr
    assert result.stderr.startswith(expected)
    assert "built 0 effect(s)" in result.stderr and "Traceback" not in result.output
    document = json.loads(result.stdout)
    shown = _terminal(expected)
    assert len(shown) >= 1
    assert [
        {k: d[k] for k in ("path", "line", "column", "severity", "message", "hint")}
        for d in document
    ] == shown
    assert {(d["tool"], d["emitted"]) for d in document} == {("swaygen", None)}
    for d in document:
        assert (d["end_line"], d["end_column"]) >= (d["line"], d["column"])


@pytest.mark.parametrize("name", CASES)
def test_sarif_of_a_bad_input_is_valid_sarif_at_the_same_places(
    name, tmp_path, monkeypatch, sarif_schema
):
    monkeypatch.chdir(ROOT)
    expected = (BAD / name.replace(".sway", ".expected")).read_text("utf-8")
    result = _bad(name, tmp_path, "--format", "sarif")
    assert result.exit_code == 2, result.output
    assert result.stderr.startswith(expected)
    log = _valid(sarif_schema, json.loads(result.stdout))
    (run,) = log["runs"]
    assert run["tool"]["driver"]["name"] == "swaygen"
    assert [r["id"] for r in run["tool"]["driver"]["rules"]] == ["swaygen"]
    assert run["invocations"] == [{"executionSuccessful": True, "exitCode": 2}]
    assert run["originalUriBaseIds"]["%SRCROOT%"]["uri"] == ROOT.as_uri() + "/"
    places = []
    for r in run["results"]:
        (loc,) = r["locations"]
        where = loc["physicalLocation"]
        assert where["artifactLocation"]["uriBaseId"] == "%SRCROOT%"
        region = where["region"]
        places.append(
            (where["artifactLocation"]["uri"], region["startLine"], region["startColumn"])
            + (r["level"], r["message"]["text"])
        )
    assert places == [
        (d["path"], d["line"], d["column"], d["severity"])
        + (d["message"] + (f"\nhint: {d['hint']}" if d["hint"] else ""),)
        for d in _terminal(expected)
    ]


# ---- validators, warnings, --check, errors about the run itself -----------------------------


@pytest.fixture
def broken_glsl(tmp_path, monkeypatch) -> tuple[Path, Path, int]:
    """wind.sway built for GLSL ES 3.00, with an undeclared name put into the emitted
    displacement: (out folder, broken file, its broken line)."""
    monkeypatch.chdir(ROOT)
    out = tmp_path / "out"
    result = _swaygen(
        "build", "spec/thesis/wind.sway", "-o", str(out), "-t", "glsl300es", "--no-validate"
    )
    assert result.exit_code == 0, result.output
    vert = out / "wind" / "wind_discard.gles300.vert"
    text = vert.read_text("utf-8")
    assert text.count("return (") == 1
    vert.write_text(text.replace("return (", "return not_declared + ("), "utf-8")
    line = next(i for i, s in enumerate(text.splitlines(), 1) if "return (" in s)
    return out, vert, line


def test_validator_findings_are_at_the_sway_line_with_the_emitted_file_related(
    broken_glsl, sarif_schema
):
    out, vert, line = broken_glsl
    result = _swaygen("validate", str(out), "--format", "sarif")
    assert result.exit_code == 1, result.output
    log = _valid(sarif_schema, json.loads(result.stdout))
    (run,) = log["runs"]
    rules = [r["id"] for r in run["tool"]["driver"]["rules"]]
    assert rules == ["glslang", "mesa"]  # Mesa links the pair (no glslang -l run)
    by_tool: dict[str, list[dict]] = {}
    for r in run["results"]:
        assert r["level"] == "error" and rules[r["ruleIndex"]] == r["ruleId"]
        by_tool.setdefault(r["ruleId"], []).append(r)
    (glslang,) = by_tool["glslang"]
    assert glslang["message"]["text"] == "'not_declared' : undeclared identifier"
    assert glslang["locations"][0]["physicalLocation"] == {
        "artifactLocation": {"uri": "spec/thesis/wind.sway", "uriBaseId": "%SRCROOT%"},
        "region": {"startLine": 15, "startColumn": 14, "endLine": 15, "endColumn": 15},
    }
    (related,) = glslang["relatedLocations"]
    assert related["physicalLocation"] == {
        "artifactLocation": {"uri": vert.as_uri()},
        "region": {"startLine": line},
    }
    assert related["message"]["text"] == "found here by glslang (emitted file)"
    assert any("not_declared" in r["message"]["text"] for r in by_tool["mesa"])
    for r in by_tool["mesa"]:
        assert r["locations"][0]["physicalLocation"]["region"]["startLine"] == 15
        assert r["relatedLocations"][0]["physicalLocation"]["region"]["startLine"] == line


def test_validator_findings_in_json_are_the_terminals(broken_glsl):
    out, vert, line = broken_glsl
    text = _swaygen("validate", str(out), "-q")
    result = _swaygen("validate", str(out), "-q", "--format", "json")
    assert text.exit_code == result.exit_code == 1
    document = json.loads(result.stdout)
    heads = [ln for ln in text.stderr.splitlines() if ln.startswith(f"{vert}")]
    # glslang's undeclared identifier, and Mesa's three (the name, the arithmetic, the return)
    assert [d["tool"] for d in document] == ["glslang", "mesa", "mesa", "mesa"]
    assert len(heads) == len(document)
    for head, d in zip(heads, document, strict=True):
        e = d["emitted"]
        where = e["path"] + "".join(f":{n}" for n in (e["line"], e["column"]) if n is not None)
        assert head == f"{where}: error: [{d['tool']}] {d['message']}"
        assert e["path"] == str(vert) and e["line"] in (line, None)
        if e["line"] is not None:  # mapped back through the line's origin mark
            assert (d["path"], d["line"], d["column"]) == ("spec/thesis/wind.sway", 15, 14)
    assert document[0] | {"emitted": None} == {
        "severity": "error",
        "tool": "glslang",
        "path": "spec/thesis/wind.sway",
        "line": 15,
        "column": 14,
        "end_line": 15,
        "end_column": 15,
        "message": "'not_declared' : undeclared identifier",
        "hint": None,
        "emitted": None,
    }
    assert text.stderr.count("note: emitted from here") == sum(1 for d in document if d["path"])


WARNINGS = """effect hz {
  param r: float = 1 in [0, 5]
  input time: float @time
  input gust: vec4
  let a = world / r;
  displace = a + vec3(sqrt(sin(time)))
}
"""


def test_warnings_are_results_at_their_level(tmp_path, monkeypatch, sarif_schema):
    monkeypatch.chdir(tmp_path)
    Path("hz.sway").write_text(WARNINGS, "utf-8")
    # each into its own folder: a rebuild of an unchanged source reads the cache, not the source
    text = _swaygen("build", "hz.sway", "--no-validate", "-o", "a")
    sarif = _swaygen("build", "hz.sway", "--no-validate", "-o", "b", "--format", "sarif")
    as_json = _swaygen("build", "hz.sway", "--no-validate", "-o", "c", "--format", "json")
    assert text.exit_code == sarif.exit_code == as_json.exit_code == 0  # warnings never fail
    shown = _terminal(text.stderr)
    assert [(d["line"], d["column"], d["severity"]) for d in shown] == [
        (4, 3, "warning"),
        (5, 11, "warning"),
        (6, 23, "warning"),
    ]
    assert shown[0]["message"] == "input `gust` is never used"
    assert shown[1]["message"] == "division by a value that can be 0: the divisor is in [0, 5]"
    document = json.loads(as_json.stdout)
    assert [{k: d[k] for k in shown[0]} for d in document] == shown
    (run,) = _valid(sarif_schema, json.loads(sarif.stdout))["runs"]
    assert [(r["level"], r["message"]["text"].partition("\n")[0]) for r in run["results"]] == [
        ("warning", d["message"]) for d in shown
    ]
    assert run["invocations"] == [{"executionSuccessful": True, "exitCode": 0}]


def test_check_reports_each_stale_file(tmp_path, monkeypatch, sarif_schema):
    monkeypatch.chdir(tmp_path)
    Path("spec").mkdir()
    Path("spec/grass.sway").write_text(GRASS, "utf-8")
    assert _swaygen("build", "--no-validate").exit_code == 0
    Path("out/grass/grass_discard_p1.wgsl").write_text("// edited\n", "utf-8")
    result = _swaygen("build", "--check", "--format", "json")
    assert result.exit_code == 1, result.output
    assert "stale: out/grass/grass_discard_p1.wgsl" in result.stderr  # the human line moved
    stale = "stale: a build would change, add or remove this file (run `swaygen build`)"
    assert json.loads(result.stdout) == [
        {
            "severity": "error",
            "tool": "swaygen",
            "path": None,
            "line": None,
            "column": None,
            "end_line": None,
            "end_column": None,
            "message": stale,
            "hint": None,
            "emitted": {"path": "out/grass/grass_discard_p1.wgsl", "line": None, "column": None},
        }
    ]
    sarif = _swaygen("build", "--check", "--format", "sarif")
    assert sarif.exit_code == 1
    (run,) = _valid(sarif_schema, json.loads(sarif.stdout))["runs"]
    assert [r["locations"][0]["physicalLocation"] for r in run["results"]] == [
        {"artifactLocation": {"uri": "out/grass/grass_discard_p1.wgsl", "uriBaseId": "%SRCROOT%"}}
    ]


def test_an_error_with_no_place_is_a_notification_of_a_failed_run(tmp_path, sarif_schema):
    missing = tmp_path / "no such dir"
    result = _swaygen("validate", str(missing), "--format", "sarif")
    assert result.exit_code == 2
    assert f"error: no such directory: {missing}" in result.stderr
    (run,) = _valid(sarif_schema, json.loads(result.stdout))["runs"]
    assert run["results"] == [] and run["tool"]["driver"]["rules"] == []
    assert run["invocations"] == [
        {
            "executionSuccessful": False,
            "exitCode": 2,
            "toolExecutionNotifications": [
                {"level": "error", "message": {"text": f"no such directory: {missing}"}}
            ],
        }
    ]


def test_a_path_with_a_space_is_a_valid_uri(tmp_path, monkeypatch, sarif_schema):
    monkeypatch.chdir(tmp_path)
    Path("my effects").mkdir()
    Path("my effects/bad é.sway").write_text("effect e { displace = world.xq }\n", "utf-8")
    result = _swaygen("build", "my effects/bad é.sway", "--format", "sarif")
    assert result.exit_code == 2
    (run,) = _valid(sarif_schema, json.loads(result.stdout))["runs"]
    (r,) = run["results"]
    location = r["locations"][0]["physicalLocation"]["artifactLocation"]
    assert location == {"uri": "my%20effects/bad%20%C3%A9.sway", "uriBaseId": "%SRCROOT%"}


def test_format_output_writes_the_document_to_a_file_and_keeps_stdout(tmp_path, monkeypatch):
    monkeypatch.chdir(ROOT)
    report = tmp_path / "swaygen.sarif"
    result = _bad("bad_swizzle.sway", tmp_path, "--format", "sarif", "--format-output", str(report))
    assert result.exit_code == 2
    # the human output stays on stdout
    assert result.stdout.startswith("1 source(s) failed; built 0 effect(s)")
    (run,) = json.loads(report.read_text("utf-8"))["runs"]
    assert [
        r["locations"][0]["physicalLocation"]["region"]["startColumn"] for r in run["results"]
    ] == [20]
    listed = _swaygen("build", "spec/thesis/wind.sway", "--list", "-t", "wgsl", "--format", "json")
    assert listed.exit_code == 2 and "--format-output FILE" in listed.output
    assert _swaygen("validate", "--format-output", str(report)).exit_code == 2  # needs --format


# ---- exit codes do not depend on --format ----------------------------------------------------


@pytest.mark.parametrize("fmt", ["text", "json", "sarif"])
def test_exit_codes_are_the_same_in_every_format(fmt, broken_glsl, tmp_path):
    out, _vert, _line = broken_glsl
    assert _swaygen("validate", str(out), "--format", fmt).exit_code == 1
    good = tmp_path / "good"
    args = ["build", "spec/thesis/wind.sway", "-o", str(good), "-t", "wgsl", "--format", fmt]
    assert _swaygen(*args, "--no-validate").exit_code == 0
    assert _swaygen(*args, "--check").exit_code == 0
    (good / "wind" / "wind_blend.wgsl").unlink()
    assert _swaygen(*args, "--check").exit_code == 1
    assert _bad("duplicate.sway", tmp_path, "--format", fmt).exit_code == 2
    assert _swaygen("validate", str(tmp_path / "none"), "--format", fmt).exit_code == 2


def test_an_mcs_error_is_a_diagnostic_at_its_cs_file(tmp_path):
    if csharp.find_mcs() is None:
        unavailable("mcs (for the C# diagnostics)", "not installed (apt-get install mono-mcs)")
    source = tmp_path / "Broken.cs"
    source.write_text("class Broken {\n  int F() { return missing_name; }\n}\n", "utf-8")
    (line,) = csharp.compile_csharp([source], tmp_path / "build")
    d = csharp.error_diagnostic(line)
    assert (d.severity, d.tool, d.span) == ("error", "mcs", None)
    assert d.message == "CS0103: The name `missing_name' does not exist in the current context"
    assert (d.emitted.path, d.emitted.line, d.emitted.column) == (str(source), 2, 20)
    assert d.render() == f"{source}:2:20: error: [mcs] {d.message}"
    unplaced = csharp.error_diagnostic("mcs exited with 1: boom")
    assert (unplaced.message, unplaced.emitted, unplaced.render()) == (
        "mcs exited with 1: boom",
        None,
        "error: [mcs] mcs exited with 1: boom",
    )


def test_a_library_span_points_at_the_shipped_file(tmp_path, sarif_schema):
    report = Report([Diagnostic("in the library", Span("<std>", 3, 1, 3, 5), severity="note")])
    (run,) = _valid(sarif_schema, report.sarif(0, tmp_path))["runs"]
    (r,) = run["results"]
    assert r["level"] == "note"
    assert r["locations"][0]["physicalLocation"]["artifactLocation"] == {
        "uri": library_path("std").as_uri()
    }
