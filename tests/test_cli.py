"""The ``omnicert`` command through a real subprocess and through ``omnicert.cli.main``.

Bad inputs live in ``tests/bad_inputs/``, one file per case.  Each YAML file's second line says
what the error must be::

    # expect: <stderr prefix>|<text the message contains>

where the prefix is ``FILE:LINE:COL: field.path: `` (or ``FILE: `` for a problem with the whole
file), with FILE as given on the command line from inside that folder (a CSV's own name when
the problem is in the CSV).  Every case must exit 2 with exactly one line on stderr, no
traceback, nothing on stdout and nothing written to ``--output``.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from omnicert.cli import main
from support import EXAMPLE, ROOT

BAD = Path(__file__).parent / "bad_inputs"
BAD_FILES = sorted(p.name for p in BAD.glob("*.yaml"))
ENV = {**os.environ, "PYTHONWARNINGS": "error", "COLUMNS": "100"}
ENV.pop("OMNICERT_DEBUG", None)


def expectation(name: str) -> tuple[str, str]:
    second = (BAD / name).read_bytes().split(b"\n")[1].decode("utf-8")
    assert second.startswith("# expect: "), name
    prefix, text = second[len("# expect: ") :].split("|", 1)
    return prefix, text


def run(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "omnicert", *args],
        cwd=cwd, env=ENV, capture_output=True, text=True, timeout=120, check=False,
    )  # fmt: skip


def assert_one_line_input_error(code: int, out: str, err: str, prefix: str, text: str) -> None:
    assert code == 2, err
    assert "Traceback" not in err
    if out:  # --format json: the error object lists the same problems (issue 12)
        doc = json.loads(out)
        assert doc["error"] == "input_error" and doc["exit_code"] == 2
        assert len(doc["problems"]) == len(err.splitlines())
    assert err.endswith("\n")
    # Every problem is listed (issue 12), one line each, the first being the expected one.
    lines = err.splitlines()
    assert lines and all(line.strip() for line in lines), err
    assert lines[0].startswith(prefix), lines[0]
    assert text in lines[0], lines[0]
    file = prefix.split(":", 1)[0]
    assert all(line.startswith(file) for line in lines), err


# ---- the JSON contract of docs/verdicts.md#json ----------------------------------------------

TOP_KEYS = {
    "schema_version", "omnicert_version", "input", "verdict", "exit_code", "reasons", "model",
    "reference", "analyses",
}  # fmt: skip
ANALYSIS_KEYS = {
    "closed_form_paper": {
        "sound", "status", "eq23_bound", "eq23_holds", "gamma1", "gamma2", "gamma2_half_restored",
        "gamma3", "epsilon_interval", "eq23_speed_margin", "gamma3_speed_margin", "speed_margin",
    },
    "closed_form_corrected": {
        "sound", "status", "eq23_bound", "pointwise_margin", "epsilon", "epsilon_interval",
        "decay_rate", "region_level", "initial_error_inside", "speed_margin",
        "speed_margin_capped", "verified",
    },
    "lmi": {
        "sound", "status", "method", "local_decay_rate", "decay_rate", "speed_margin",
        "speed_margin_capped", "region_level", "initial_error_inside",
        "certified_peak_wheel_torque", "verified", "min_pivot", "certificate",
    },
    "linearised": {"sound", "status", "decay_rate", "method"},
    "simulation": {
        "sound", "status", "converged", "final_error", "peak_wheel_torque", "peak_wheel",
        "peak_time", "comparison",
    },
}  # fmt: skip
STATUSES = {
    "certified",
    "not_certified",
    "refuted",
    "corroborates",
    "informational",
    "failed",
    "skipped",
}


def assert_contract(doc: dict, exit_code: int) -> None:
    assert set(doc) >= TOP_KEYS
    assert doc["schema_version"] == 2
    assert isinstance(doc["spec"], dict) and doc["spec"]["name"] == doc["name"]
    assert isinstance(doc["omnicert_version"], str) and doc["omnicert_version"]
    assert {"path", "sha256"} <= set(doc["input"])
    assert doc["exit_code"] == exit_code
    assert doc["verdict"] == {0: "certified", 1: "refuted", 3: "not_certified"}[exit_code]
    assert isinstance(doc["reasons"], list) and doc["reasons"]
    assert all(isinstance(r, str) and "\n" not in r for r in doc["reasons"])
    assert {"a", "d1", "d3"} <= set(doc["model"])
    assert {"max_speed_norm", "max_planar_speed", "max_yaw_rate"} <= set(doc["reference"])
    assert set(ANALYSIS_KEYS) <= set(doc["analyses"])
    for name, keys in ANALYSIS_KEYS.items():
        record = doc["analyses"][name]
        assert keys <= set(record), (name, keys - set(record))
        assert record["status"] in STATUSES
    assert doc["analyses"]["closed_form_paper"]["sound"] is False
    assert doc["analyses"]["closed_form_corrected"]["sound"] is True
    assert doc["analyses"]["lmi"]["sound"] is True
    assert doc["analyses"]["linearised"]["sound"] is False
    assert doc["analyses"]["simulation"]["sound"] is False


def assert_example_values(doc: dict) -> None:
    # Hand values (docs/paper-errata.md#table-1): a = 536.771, d1 = 546.351, d3 = 37.992 kg m²;
    # the circle ρ = 0.5 m, w = 0.5 rad/s: n* = 0.5√1.25, ρ* = 0.25 m/s, sup|φ̇*| = 0.5 rad/s.
    assert doc["model"]["a"] == pytest.approx(536.771, rel=1e-6)
    assert doc["model"]["d1"] == pytest.approx(546.351, rel=1e-6)
    assert doc["model"]["d3"] == pytest.approx(37.992, abs=5e-4)
    ref = doc["reference"]
    assert ref["max_speed_norm"] == pytest.approx(0.5 * math.sqrt(1.25), rel=1e-12)
    assert ref["max_planar_speed"] == pytest.approx(0.25, rel=1e-12)
    assert ref["max_yaw_rate"] == pytest.approx(0.5, rel=1e-12)
    corrected = doc["analyses"]["closed_form_corrected"]
    assert corrected["status"] == "certified"
    assert corrected["verified"] == "exact"
    assert corrected["initial_error_inside"] is True
    assert corrected["decay_rate"] > 0
    assert doc["analyses"]["closed_form_paper"]["status"] == "informational"
    assert doc["analyses"]["closed_form_paper"]["eq23_bound"] == pytest.approx(0.242189, rel=1e-6)
    for name in ("lmi", "linearised", "simulation"):
        assert doc["analyses"][name]["status"] == "skipped"


# ---- the shipped example -------------------------------------------------------------------------


@pytest.fixture(scope="module")
def example_json_run():
    return run(
        "check", str(EXAMPLE.relative_to(ROOT)), "--analyses", "closed_form", "--format", "json"
    )


def test_example_is_certified_by_closed_form_subprocess(example_json_run):
    proc = example_json_run
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    doc = json.loads(proc.stdout)
    assert_contract(doc, 0)
    assert_example_values(doc)
    assert doc["input"]["path"] == "certificates/paper-table1/gains.yaml"
    assert doc["input"]["sha256"] == hashlib.sha256(EXAMPLE.read_bytes()).hexdigest()


def test_example_text_output_subprocess():
    proc = run("check", str(EXAMPLE), "--analyses", "closed_form")
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout
    assert "VERDICT: CERTIFIED (exit 0)" in out
    for name in ("closed_form_paper", "closed_form_corrected", "lmi", "linearised", "simulation"):
        assert name in out
    assert "informational" in out and "certified" in out


def test_example_through_main(capsys, tmp_path):
    out_file = tmp_path / "result.json"
    code = main(
        [
            "check",
            str(EXAMPLE),
            "--analyses",
            "closed_form",
            "--format",
            "json",
            "--output",
            str(out_file),
        ]
    )
    captured = capsys.readouterr()
    assert code == 0, captured.err
    doc = json.loads(captured.out)
    assert_contract(doc, 0)
    assert_example_values(doc)
    # --output holds the same JSON document.
    assert json.loads(out_file.read_text()) == doc
    assert not [p for p in tmp_path.iterdir() if p.name != "result.json"]  # no temp files left


def test_json_is_strict_json(example_json_run):
    # No NaN or Infinity: every missing value is null (docs/verdicts.md#json-conventions).
    json.loads(
        example_json_run.stdout, parse_constant=lambda c: pytest.fail(f"non-JSON constant {c}")
    )


def test_not_certified_exit_code(tmp_path, capsys):
    # A circle at 3 rad/s is beyond the exact pointwise limit w < 1.69931
    # (docs/paper-errata.md#table-1).
    text = EXAMPLE.read_text().replace("angular_rate: 0.5 ", "angular_rate: 3 ")
    assert "angular_rate: 3 " in text
    path = tmp_path / "fast.yaml"
    path.write_text(text)
    code = main(["check", str(path), "--analyses", "closed_form", "--format", "json"])
    doc = json.loads(capsys.readouterr().out)
    assert code == 3
    assert_contract(doc, 3)
    assert doc["analyses"]["closed_form_corrected"]["status"] == "not_certified"
    assert doc["analyses"]["closed_form_corrected"]["decay_rate"] is None


# ---- bad inputs ----------------------------------------------------------------------------------


def test_there_are_enough_bad_input_cases():
    assert len(BAD_FILES) >= 20


@pytest.mark.parametrize("name", BAD_FILES)
def test_bad_input_through_main(name, capsys, monkeypatch, tmp_path):
    prefix, text = expectation(name)
    monkeypatch.chdir(BAD)
    out_file = tmp_path / "result.json"
    code = main(["check", name, "--analyses", "closed_form", "--output", str(out_file)])
    captured = capsys.readouterr()
    assert_one_line_input_error(code, captured.out, captured.err, prefix, text)
    assert not out_file.exists()
    assert list(tmp_path.iterdir()) == []


#: Bad inputs of each kind through a real process in the default run: a whole-file problem, a
#: YAML syntax error, a field's value, a CSV's own line.  Every file goes through ``main`` above,
#: and through subprocesses in the slow run.
SUBPROCESS_SAMPLE = [
    "empty.yaml",
    "syntax_error.yaml",
    "negative_mass.yaml",
    "csv_bad_content.yaml",
]


@pytest.mark.parametrize(
    "names",
    [
        pytest.param(SUBPROCESS_SAMPLE, id="sample"),
        pytest.param(BAD_FILES, id="all", marks=pytest.mark.slow),
    ],
)
def test_bad_inputs_through_subprocesses(names, tmp_path):
    assert set(names) <= set(BAD_FILES)

    def one(name: str) -> tuple[str, subprocess.CompletedProcess[str], Path]:
        out_file = tmp_path / f"{name}.json"
        proc = run(
            "check",
            name,
            "--analyses",
            "closed_form",
            "--format",
            "json",
            "--output",
            str(out_file),
            cwd=BAD,
        )
        return name, proc, out_file

    with ThreadPoolExecutor(max_workers=4) as pool:
        results = list(pool.map(one, names))
    for name, proc, out_file in results:
        prefix, text = expectation(name)
        assert_one_line_input_error(proc.returncode, proc.stdout, proc.stderr, prefix, text)
        assert not out_file.exists(), name
    assert list(tmp_path.iterdir()) == []


def test_oversized_file(tmp_path, capsys):
    # Over 1 MiB (docs/input.md#file-format), even when the YAML itself would be valid.
    path = tmp_path / "big.yaml"
    path.write_text(EXAMPLE.read_text() + "#" + "x" * (1 << 20) + "\n")
    code = main(
        ["check", str(path), "--analyses", "closed_form", "--output", str(tmp_path / "o.json")]
    )
    captured = capsys.readouterr()
    assert_one_line_input_error(
        code, captured.out, captured.err, f"{path}: ", "larger than 1048576 bytes"
    )
    assert not (tmp_path / "o.json").exists()
    proc = run("check", str(path), "--analyses", "closed_form")
    assert_one_line_input_error(
        proc.returncode, proc.stdout, proc.stderr, f"{path}: ", "larger than"
    )


def test_file_of_exactly_the_limit_is_read(tmp_path, capsys):
    text = EXAMPLE.read_text()
    pad = (1 << 20) - len(text.encode()) - 2
    path = tmp_path / "edge.yaml"
    path.write_text(text + "#" + "x" * pad + "\n")
    assert path.stat().st_size == 1 << 20
    assert main(["check", str(path), "--analyses", "closed_form"]) == 0
    capsys.readouterr()


@pytest.mark.parametrize(
    "target,text",
    [("no_such_file.yaml", "no such file"), (".", "is a directory")],
)
def test_unreadable_paths(target, text, capsys, tmp_path):
    path = str(tmp_path / target)
    code = main(["check", path, "--analyses", "closed_form"])
    captured = capsys.readouterr()
    assert_one_line_input_error(code, captured.out, captured.err, f"{path}: ", text)


def test_file_level_messages_name_the_file_only():
    # A whole-file problem has no line; the message starts with the file and says what is wrong.
    prefix, _ = expectation("empty.yaml")
    assert prefix == "empty.yaml: "


def test_usage_errors_exit_2(capsys):
    assert main(["check"]) == 2
    assert main(["check", str(EXAMPLE), "--analyses", "closed_form,frobnicate"]) == 2
    assert main(["frobnicate"]) == 2
    err = capsys.readouterr().err
    assert "frobnicate" in err
    assert "Traceback" not in err


def test_help_and_version(capsys):
    assert main(["--help"]) == 0
    assert "check" in capsys.readouterr().out
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.startswith("omnicert ")


# ---- omnicert schema ----------------------------------------------------------------------------


def _validate(instance, schema, root):
    """Validate against the subset of JSON Schema that pydantic emits; return a list of errors."""
    if "$ref" in schema:
        target = root
        for part in schema["$ref"].removeprefix("#/").split("/"):
            target = target[part]
        return _validate(instance, target, root)
    errors = []
    if "const" in schema and instance != schema["const"]:
        errors.append(f"{instance!r} is not {schema['const']!r}")
    if "oneOf" in schema:
        ok = sum(not _validate(instance, s, root) for s in schema["oneOf"])
        if ok != 1:
            errors.append(f"{instance!r} matches {ok} of oneOf")
    if "anyOf" in schema and not any(not _validate(instance, s, root) for s in schema["anyOf"]):
        errors.append(f"{instance!r} matches none of anyOf")
    kind = schema.get("type")
    checks = {
        "object": lambda x: isinstance(x, dict),
        "array": lambda x: isinstance(x, list),
        "number": lambda x: isinstance(x, int | float) and not isinstance(x, bool),
        "string": lambda x: isinstance(x, str),
        "boolean": lambda x: isinstance(x, bool),
        "null": lambda x: x is None,
    }
    if kind is not None and not checks[kind](instance):
        return [*errors, f"{instance!r} is not of type {kind}"]
    if kind == "object":
        props = schema.get("properties", {})
        for key in schema.get("required", []):
            if key not in instance:
                errors.append(f"missing {key}")
        for key, value in instance.items():
            if key in props:
                errors += _validate(value, props[key], root)
            elif schema.get("additionalProperties") is False:
                errors.append(f"unknown {key}")
    if kind == "array":
        if len(instance) < schema.get("minItems", 0) or len(instance) > schema.get("maxItems", 1e9):
            errors.append(f"wrong length {len(instance)}")
        for item in instance:
            errors += _validate(item, schema.get("items", {}), root)
    if kind == "number":
        if "minimum" in schema and instance < schema["minimum"]:
            errors.append(f"{instance} < {schema['minimum']}")
        if "maximum" in schema and instance > schema["maximum"]:
            errors.append(f"{instance} > {schema['maximum']}")
        if "exclusiveMinimum" in schema and instance <= schema["exclusiveMinimum"]:
            errors.append(f"{instance} ≤ {schema['exclusiveMinimum']}")
    if kind == "string" and len(instance) > schema.get("maxLength", math.inf):
        errors.append("too long")
    return errors


def _defaults(schema, path=""):
    if isinstance(schema, dict):
        if "default" in schema and schema["default"] is not None:
            yield path, schema
        for k, v in schema.items():
            yield from _defaults(v, f"{path}/{k}")
    elif isinstance(schema, list):
        for i, v in enumerate(schema):
            yield from _defaults(v, f"{path}/{i}")


@pytest.fixture(scope="module")
def schema():
    proc = run("schema")
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    return json.loads(proc.stdout)


EXAMPLE_DOC = {
    "name": "paper-table1",
    "robot": {
        "mass": 9.58, "yaw_inertia": 0.17, "wheel_inertia": 0.52, "wheel_radius": 0.03812,
        "wheel_distance": 0.1877, "wheel_angle_deg": 30,
    },
    "gains": {"K1": [200, 200, 200], "K2": [200, 200, 100], "R": [200, 200, 30]},
    "trajectory": {
        "type": "circle", "radius": 0.5, "center": [0, 0], "angular_rate": 0.5,
        "heading": "tangent",
    },
    "initial_state": {"pose": [0, 0, 1.5], "velocity": [0, 0, 0]},
    "requirements": {"min_decay_rate": 0.0},
}  # fmt: skip


def test_schema_is_a_json_schema_with_the_required_fields(schema):
    assert schema["$schema"].startswith("https://json-schema.org/")
    assert schema["type"] == "object"
    assert schema["additionalProperties"] is False
    assert {"robot", "gains", "trajectory"} <= set(schema["required"])
    assert {"name", "initial_state", "limits", "requirements"} <= set(schema["properties"])
    defs = schema["$defs"]
    robot = defs["RobotIn"]
    assert set(robot["required"]) == {
        "mass",
        "yaw_inertia",
        "wheel_inertia",
        "wheel_radius",
        "wheel_distance",
    }
    assert set(defs["GainsIn"]["required"]) == {"K1", "K2", "R"}
    kinds = {
        defs[ref["$ref"].split("/")[-1]]["properties"]["type"]["const"]
        for ref in schema["properties"]["trajectory"]["oneOf"]
    }
    assert kinds == {"circle", "lemniscate", "line", "waypoints"}
    assert set(defs["CircleIn"]["required"]) == {"type", "radius", "angular_rate"}
    assert set(defs["LemniscateIn"]["required"]) == {"type", "size", "angular_rate"}
    assert set(defs["LineIn"]["required"]) == {"type", "start", "velocity", "heading"}
    assert set(defs["WaypointsIn"]["required"]) == {"type", "file"}
    for name, d in defs.items():
        if d.get("type") == "object":
            assert d["additionalProperties"] is False, name


def test_schema_accepts_the_example_and_rejects_typos(schema):
    assert _validate(EXAMPLE_DOC, schema, schema) == []
    typo = json.loads(json.dumps(EXAMPLE_DOC))
    typo["robot"]["wheel_raduis"] = typo["robot"].pop("wheel_radius")
    assert _validate(typo, schema, schema)
    angle = json.loads(json.dumps(EXAMPLE_DOC))
    angle["robot"]["wheel_angle_deg"] = 45
    assert _validate(angle, schema, schema)
    short = json.loads(json.dumps(EXAMPLE_DOC))
    short["gains"]["K1"] = [200, 200]
    assert _validate(short, schema, schema)


def test_schema_defaults_are_valid_under_their_own_schema(schema):
    found = list(_defaults(schema))
    assert len(found) >= 5
    for path, sub in found:
        assert (
            _validate(sub["default"], {k: v for k, v in sub.items() if k != "default"}, schema)
            == []
        ), path


def test_schema_through_main(capsys, schema):
    assert main(["schema"]) == 0
    assert json.loads(capsys.readouterr().out) == schema
