"""The command line's habits (docs/verdicts.md#input-error, docs/howto/pre-commit.md).

Machine-readable input errors under ``--format json`` (every problem, validated against the
published schema), several files and ``-`` for stdin, the pre-commit hook run the way
pre-commit runs it against a temporary git repository, help, ``--version``, warnings on
stderr, analysis names, and no colour when piped or under NO_COLOR.  The expected problems come
from the ``# expect:`` line that each file in ``tests/bad_inputs/`` carries (see
``tests/test_cli.py``), never from the code's own output.  Checks run the closed forms only
(plus the linearised check where a refutation is needed), so the file stays fast.
"""

from __future__ import annotations

import io
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from omnicert.cli import main
from omnicert.cli.exits import exit_summary, worst_exit_code
from omnicert.cli.main import _build_parser
from omnicert.cli.text import verdict_line
from omnicert.pipeline.schemas import InputErrorOutput, error_schema
from support import EXAMPLE, ROOT

BAD = Path(__file__).parent / "bad_inputs"
ENV = {**os.environ, "PYTHONWARNINGS": "error", "COLUMNS": "100"}
ENV.pop("OMNICERT_DEBUG", None)
ENV.pop("NO_COLOR", None)
PROBLEM_KEYS = {"file", "line", "column", "field", "message", "allowed", "suggestion"}
ANSI = re.compile(r"\x1b\[")

#: Fifteen kinds of bad input, each a file of tests/bad_inputs/ with its expected first problem.
JSON_CASES = (
    "missing_field.yaml",
    "unknown_key_typo.yaml",  # a misspelt key: one problem, with its suggestion
    "gain_key_case.yaml",  # k2 for K2
    "misspelt_trajectory_type.yaml",  # cirlce for circle
    "unknown_top_key.yaml",
    "duplicate_key.yaml",
    "syntax_error.yaml",
    "negative_mass.yaml",
    "nonsymmetric_gain.yaml",
    "wrong_list_length.yaml",
    "yaml11_boolean.yaml",
    "huge_number.yaml",
    "csv_bad_header.yaml",
    "csv_bad_content.yaml",
    "csv_time_not_increasing.yaml",
)
_PREFIX = re.compile(r"^(?P<file>[^:]+):(?P<line>\d+):(?P<column>\d+): (?:(?P<field>.+?): )?$")


def expectation(name: str) -> tuple[dict[str, Any], str]:
    """The first problem a bad input must report, from its ``# expect:`` line."""
    second = (BAD / name).read_text(encoding="utf-8").split("\n")[1]
    assert second.startswith("# expect: "), name
    prefix, text = second[len("# expect: ") :].split("|", 1)
    m = _PREFIX.match(prefix)
    assert m is not None, prefix
    where = {
        "file": m["file"],
        "line": int(m["line"]),
        "column": int(m["column"]),
        "field": m["field"] or "",
    }
    return where, text


def run(
    *args: str, cwd: Path = ROOT, stdin: str | None = None, env: dict[str, str] | None = None
) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "omnicert", *args],
        cwd=cwd, env=env or ENV, input=stdin, capture_output=True, text=True, timeout=120,
        check=False,
    )  # fmt: skip


def validate(document: Any) -> None:
    """Validate an error object against ``omnicert schema --errors``.

    With jsonschema installed, against the JSON Schema itself; always against its pydantic
    model (the schema is generated from it).
    """
    try:
        import jsonschema
    except ImportError:
        pass
    else:
        jsonschema.validate(document, error_schema())
    InputErrorOutput.model_validate(document, strict=True)


def variant(tmp_path: Path, name: str, old: str, new: str) -> Path:
    """A copy of the example with one line changed."""
    text = EXAMPLE.read_text(encoding="utf-8")
    assert old in text, old
    path = tmp_path / name
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    return path


# ---- --format json on bad input ------------------------------------------------------------


@pytest.mark.parametrize("name", JSON_CASES)
def test_json_error_object_lists_every_problem(name, monkeypatch, capsys):
    monkeypatch.chdir(BAD)  # the expected file names are relative to that folder
    code = main(["check", name, "--format", "json", "--analyses", "closed_form"])
    out, err = capsys.readouterr()
    assert code == 2, err
    document = json.loads(out)
    validate(document)
    assert document["error"] == "input_error" and document["exit_code"] == 2
    problems = document["problems"]
    assert problems and all(set(p) == PROBLEM_KEYS for p in problems)
    # The human form on stderr lists the same problems, one line each.
    assert len(err.splitlines()) == len(problems), err
    where, text = expectation(name)
    first = problems[0]
    assert {k: first[k] for k in where} == where
    # The message and its "(allowed: …)" make the human line.
    allowed = f" ({first['allowed']})" if first["allowed"] else ""
    assert text in first["message"] + allowed


def test_a_misspelt_key_is_one_problem_with_its_suggestion(monkeypatch, capsys):
    # The unknown key stands for the missing one it was meant to be: one line, not two.
    monkeypatch.chdir(BAD)
    assert main(["check", "unknown_key_typo.yaml", "--format", "json"]) == 2
    out, err = capsys.readouterr()
    problems = json.loads(out)["problems"]
    assert [(p["field"], p["suggestion"]) for p in problems] == [
        ("robot.wheel_raduis", "wheel_radius")
    ]
    assert err == (
        "unknown_key_typo.yaml:8:3: robot.wheel_raduis: unknown key 'wheel_raduis' in robot; "
        "did you mean 'wheel_radius'? (allowed: mass, yaw_inertia, wheel_inertia, wheel_radius, "
        "wheel_distance, wheel_angle_deg)\n"
    )


@pytest.mark.parametrize(
    ("name", "suggestion"),
    [
        ("gain_key_case.yaml", "K2"),
        ("misspelt_trajectory_type.yaml", "circle"),
        ("misspelt_heading.yaml", "tangent"),
    ],
)
def test_misspelt_names_and_values_are_suggested(name, suggestion, monkeypatch, capsys):
    monkeypatch.chdir(BAD)
    assert main(["check", name, "--format", "json"]) == 2
    (problem,) = json.loads(capsys.readouterr().out)["problems"]
    assert problem["suggestion"] == suggestion


def test_every_problem_of_every_bad_input_but_a_syntax_error_says_what_is_allowed(
    monkeypatch, capsys
):
    monkeypatch.chdir(BAD)
    for path in sorted(BAD.glob("*.yaml")):
        assert main(["check", path.name, "--format", "json"]) == 2
        for problem in json.loads(capsys.readouterr().out)["problems"]:
            if problem["message"].startswith("YAML syntax error"):
                assert problem["allowed"] is None
            else:
                assert problem["allowed"], (path.name, problem)


def test_two_independent_problems_are_both_listed(tmp_path, capsys):
    text = EXAMPLE.read_text(encoding="utf-8").replace("mass: 9.58", "mass: -9.58", 1)
    text = text.replace("R:  [200, 200, 30]", "R:  [200, 200]", 1)
    path = tmp_path / "gains.yaml"
    path.write_text(text, encoding="utf-8")
    assert main(["check", str(path), "--format", "json"]) == 2
    document = json.loads(capsys.readouterr().out)
    validate(document)
    assert sorted(p["field"] for p in document["problems"]) == ["gains.R", "robot.mass"]
    assert all(p["file"] == str(path) for p in document["problems"])


def test_json_error_object_through_a_subprocess():
    result = run("check", "negative_mass.yaml", "--format", "json", cwd=BAD)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    document = json.loads(result.stdout)
    validate(document)
    where, _text = expectation("negative_mass.yaml")
    assert {k: document["problems"][0][k] for k in where} == where


# ---- several files, and stdin --------------------------------------------------------------


@pytest.fixture(scope="module")
def cases(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Files with known verdicts under --analyses closed_form,linearised.

    certified: the example (the corrected closed form certifies it); not certified: the same
    circle at 3 rad/s (ρ* = 1.5 m/s, far beyond the corrected speed condition); refuted: a
    required rate of 1 1/s above the true linearised rate (0.207 1/s); bad: a negative mass.
    """
    tmp = tmp_path_factory.mktemp("cases")
    return {
        "certified": EXAMPLE,
        "not_certified": variant(tmp, "fast.yaml", "angular_rate: 0.5", "angular_rate: 3"),
        "refuted": variant(tmp, "slow.yaml", "min_decay_rate: 0.0", "min_decay_rate: 1"),
        "bad": BAD / "negative_mass.yaml",
    }


CHEAP = ("--analyses", "closed_form,linearised")


def _lines_of(out: str, files: list[Path]) -> list[str]:
    lines = out.splitlines()
    assert len(lines) == len(files) + 1, out  # one line per file, then the summary
    for line, path in zip(lines, files, strict=False):
        assert line.startswith(f"{path}: "), line
    return lines


def test_several_files_one_line_each_and_the_worst_exit_code(cases, capsys):
    files = [cases[k] for k in ("certified", "not_certified", "refuted")]
    code = main(["check", *map(str, files), *CHEAP])
    out, _err = capsys.readouterr()
    # Exit 1 (refuted) is worse than 3 (not certified): the order is 4, 2, 1, 3, 0.
    assert code == 1
    lines = _lines_of(out, files)
    assert [line.split(": ")[1] for line in lines[:3]] == [
        "CERTIFIED (exit 0)",
        "NOT CERTIFIED (exit 3)",
        "REFUTED (exit 1)",
    ]
    assert lines[3] == "3 files: 1 certified, 1 refuted, 1 not certified; exit 1"


def test_an_input_error_among_several_files_is_the_worst(cases, capsys):
    files = [cases["certified"], cases["bad"], cases["refuted"]]
    code = main(["check", *map(str, files), *CHEAP])
    out, err = capsys.readouterr()
    assert code == 2
    lines = _lines_of(out, files)
    assert lines[1].startswith(f"{cases['bad']}: INPUT ERROR (exit 2): ")
    assert "robot.mass" in lines[1] and "robot.mass" in err
    assert lines[3].endswith("; exit 2")


@pytest.mark.parametrize(
    ("codes", "worst"),
    [([], 0), ([0, 0], 0), ([0, 3], 3), ([3, 1], 1), ([1, 2, 3], 2), ([2, 4, 0], 4), ([4, 7], 7)],
)
def test_the_exit_code_of_several_files_is_the_worst(codes, worst):
    # docs/verdicts.md#exit-codes: 4, 2, 1, 3, 0 from the worst; a code outside them is worse.
    assert worst_exit_code(codes) == worst


def test_the_summary_counts_each_exit_code():
    summary = "4 files: 1 certified, 1 input error, 2 not certified; exit 2"
    assert exit_summary([3, 0, 3, 2]) == summary


def test_several_files_as_json_hold_every_result(cases, capsys):
    files = [cases["certified"], cases["bad"]]
    assert main(["check", *map(str, files), "--format", "json", *CHEAP]) == 2
    document = json.loads(capsys.readouterr().out)
    assert document["exit_code"] == 2
    first, second = document["results"]
    assert first["verdict"] == "certified" and first["exit_code"] == 0
    validate({k: v for k, v in second.items() if k != "input"})
    assert second["problems"][0]["field"] == "robot.mass"


def test_stdin_through_main(monkeypatch, capsys):
    # A real stdin: text over bytes (the loader reads the bytes, to check the encoding).
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(EXAMPLE.read_bytes())))
    code = main(["check", "-", "--analyses", "closed_form"])
    out, _err = capsys.readouterr()
    assert code == 0
    assert "VERDICT: CERTIFIED (exit 0)" in out
    assert out.splitlines()[0].endswith("(<stdin>)")  # the source, named as stdin


def test_stdin_with_other_files_through_a_subprocess(cases):
    result = run(
        "check", "-", str(cases["not_certified"]), "--analyses", "closed_form",
        stdin=EXAMPLE.read_text(encoding="utf-8"),
    )  # fmt: skip
    assert result.returncode == 3, result.stderr
    lines = result.stdout.splitlines()
    assert lines[0].startswith("-: CERTIFIED (exit 0)")  # each file as given
    assert lines[1].startswith(f"{cases['not_certified']}: NOT CERTIFIED (exit 3)")
    assert lines[2] == "2 files: 1 certified, 1 not certified; exit 3"


def test_bad_stdin_names_stdin_in_its_error():
    result = run("check", "-", "--format", "json", stdin="name: x\n")
    assert result.returncode == 2
    problems = json.loads(result.stdout)["problems"]
    assert {p["field"] for p in problems} >= {"robot", "gains", "trajectory"}
    assert all(p["file"] == "<stdin>" for p in problems)


# ---- the pre-commit hook -------------------------------------------------------------------


def _hook() -> dict[str, Any]:
    from ruamel.yaml import YAML

    hooks = YAML(typ="safe").load((ROOT / ".pre-commit-hooks.yaml").read_text(encoding="utf-8"))
    (hook,) = [h for h in hooks if h["id"] == "omnicert-check"]
    return dict(hook)


def _git(repo: Path, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        ["git", "-c", "user.name=t", "-c", "user.email=t@example.com", *args],
        cwd=repo, capture_output=True, text=True, check=True, timeout=60,
    )  # fmt: skip


def _run_hook(repo: Path, config: dict[str, Any]) -> subprocess.CompletedProcess[str]:
    """Run the hook as pre-commit does: entry, then args, then the staged files it matches."""
    staged = _git(repo, "diff", "--cached", "--name-only").stdout.split()
    names = [n for n in staged if re.search(config["files"], n)]
    command = shlex.split(config["entry"]) + list(config.get("args", [])) + names
    # The console script of this environment (pre-commit installs the package the same way).
    command[0] = str(Path(sys.executable).with_name(command[0]))
    return subprocess.run(
        command, cwd=repo, env=ENV, capture_output=True, text=True, timeout=120, check=False
    )


@pytest.mark.skipif(shutil.which("git") is None, reason="git is not installed")
def test_pre_commit_hook_blocks_a_bad_gains_file(tmp_path):
    hook = _hook()
    assert Path(sys.executable).with_name(shlex.split(hook["entry"])[0]).exists()
    config = {
        "id": hook["id"],
        "name": hook["name"],
        "entry": hook["entry"],
        "language": "system",
        "files": hook["files"],
        "args": ["--analyses", "closed_form"],  # a user's args; pre-commit puts them before files
    }
    repo = tmp_path / "repo"
    repo.mkdir()
    _git(repo, "init", "-q")
    (repo / ".pre-commit-config.yaml").write_text(
        json.dumps({"repos": [{"repo": "local", "hooks": [config]}]}, indent=2),
        encoding="utf-8",
    )  # JSON is YAML: pre-commit reads this file as it is
    (repo / "robots").mkdir()
    (repo / "robots" / "gains.yaml").write_text(EXAMPLE.read_text(encoding="utf-8"))
    bad = (BAD / "negative_mass.yaml").read_text(encoding="utf-8")
    (repo / "robots" / "bad-gains.yml").write_text(bad, encoding="utf-8")
    (repo / "notes.txt").write_text("not a gains file\n", encoding="utf-8")
    _git(repo, "add", "-A")
    blocked = _run_hook(repo, config)
    assert blocked.returncode == 2, blocked.stdout + blocked.stderr
    lines = blocked.stdout.splitlines()
    assert lines[0].startswith("robots/bad-gains.yml: INPUT ERROR (exit 2): ")
    assert "robots/bad-gains.yml:5:9: robot.mass" in lines[0]  # the expect line's place
    assert lines[1].startswith("robots/gains.yaml: CERTIFIED (exit 0)")
    assert lines[2] == "2 files: 1 certified, 1 input error; exit 2"
    assert "notes.txt" not in blocked.stdout
    # Fix the bad file: the hook passes and the commit goes through.
    (repo / "robots" / "bad-gains.yml").write_text(bad.replace("mass: -9.58", "mass: 9.58"))
    _git(repo, "add", "-A")
    passed = _run_hook(repo, config)
    assert passed.returncode == 0, passed.stdout + passed.stderr
    assert passed.stdout.splitlines()[-1] == "2 files: 2 certified; exit 0"
    _git(repo, "commit", "-q", "-m", "gains")
    assert _git(repo, "log", "--oneline").stdout.count("\n") == 1


def test_the_hook_pattern_matches_gains_files_only():
    pattern = _hook()["files"]
    for name in ("gains.yaml", "robots/gains.yml", "certificates/x/gains-fast.yaml"):
        assert re.search(pattern, name), name
    for name in ("notes.txt", "gains.json", "other.yaml"):
        assert not re.search(pattern, name), name


# ---- help, version, warnings, names, colour ------------------------------------------------


def test_bare_omnicert_prints_help(capsys):
    assert main([]) == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: omnicert") and "examples:" in out and "check" in out


def test_help_of_each_command_has_examples(capsys):
    for command in ("check", "verify", "report", "sweep", "schema"):
        assert main([command, "--help"]) == 0
        assert "examples:\n  omnicert " in capsys.readouterr().out, command


def test_version_names_the_solver_stack():
    result = run("--version")
    assert result.returncode == 0
    assert re.match(r"omnicert \S+ \(", result.stdout)
    for name in ("cvxpy", "clarabel", "numpy", "python-flint"):
        assert re.search(rf"\b{name} \d", result.stdout), name


def test_warnings_go_to_stderr(tmp_path):
    # A heading of 90 rad (> 2π) is almost surely meant in degrees: a warning, not an error.
    path = variant(tmp_path, "h90.yaml", "heading: tangent", "heading: 90")
    result = run("check", str(path), "--analyses", "closed_form")
    assert result.returncode in (0, 1, 3), result.stderr
    # FILE:LINE:COL: warning: field: ..., as a compiler's warning (docs/input.md#plausibility).
    assert f"{path}:21:12: warning: trajectory.heading: 90 rad is more than 2π" in result.stderr
    assert "warning:" not in result.stdout and "more than 2π" not in result.stdout
    json_run = run("check", str(path), "--analyses", "closed_form", "--format", "json")
    assert "warning: trajectory.heading" in json_run.stderr
    # The JSON holds it as data: the same line, without "warning:".
    assert json.loads(json_run.stdout)["warnings"] == [
        line.replace(" warning:", "", 1) for line in json_run.stderr.splitlines()
    ]


def test_every_analysis_name_printed_is_accepted(capsys):
    assert main(["check", str(EXAMPLE), "--analyses", "closed_form"]) == 0
    out = capsys.readouterr().out
    table = out.split("\n\n")[1].splitlines()
    assert table[0].split()[:2] == ["analysis", "sound"]
    names = [line.split()[0] for line in table[1:]]
    assert {"closed_form_paper", "closed_form_corrected", "lmi", "linearised"} <= set(names)
    parser = _build_parser()
    for name in names:
        args = parser.parse_args(["check", str(EXAMPLE), "--analyses", name])
        assert args.analyses == [name]


class _Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_colour_only_on_a_terminal_without_no_color(monkeypatch):
    monkeypatch.delenv("NO_COLOR", raising=False)
    assert ANSI.search(verdict_line("certified", 0, _Tty()))  # a terminal: coloured
    assert not ANSI.search(verdict_line("certified", 0, io.StringIO()))  # piped: plain
    monkeypatch.setenv("NO_COLOR", "1")
    assert verdict_line("refuted", 1, _Tty()) == "VERDICT: REFUTED (exit 1)"


def test_piped_output_has_no_escapes(cases):
    for env in (ENV, {**ENV, "NO_COLOR": "1"}):
        result = run("check", str(EXAMPLE), str(cases["bad"]), "--analyses", "closed_form", env=env)
        assert result.returncode == 2
        assert not ANSI.search(result.stdout) and not ANSI.search(result.stderr)
