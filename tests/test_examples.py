"""The example gains files shipped in the package, and ``omnicert examples``.

The examples are copies of the committed cases, ``certificates/*/gains.yaml``; they must stay
equal (``python tools/regenerate.py`` copies them).
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import pytest

from omnicert.cli import main
from omnicert.cli.examples import example_names, example_text

ROOT = Path(__file__).resolve().parents[1]
CASES = sorted(p.parent.name for p in (ROOT / "certificates").glob("*/gains.yaml"))


def test_the_packaged_examples_are_the_committed_cases():
    assert example_names() == CASES
    for name in CASES:
        committed = (ROOT / "certificates" / name / "gains.yaml").read_text(encoding="utf-8")
        assert example_text(name) == committed, f"run python tools/regenerate.py ({name})"


def test_the_examples_are_package_data():
    assert resources.files("omnicert").joinpath("examples", "paper-table1", "gains.yaml").is_file()
    pyproject = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    assert '"examples/*/gains.yaml"' in pyproject


def test_examples_lists_every_example_with_what_it_is(capsys):
    assert main(["examples"]) == 0
    out = capsys.readouterr().out
    for name in CASES:
        assert name in out
    assert "The paper's Section 4 case" in out


def test_examples_name_prints_the_file(capsys):
    assert main(["examples", "paper-table1"]) == 0
    assert capsys.readouterr().out == example_text("paper-table1")


def test_examples_output_writes_one_or_all_and_never_overwrites(tmp_path, capsys):
    assert main(["examples", "paper-table1", "-o", str(tmp_path / "one")]) == 0
    written = tmp_path / "one" / "paper-table1" / "gains.yaml"
    assert written.read_text(encoding="utf-8") == example_text("paper-table1")
    assert main(["examples", "-o", str(tmp_path / "all")]) == 0
    assert sorted(p.name for p in (tmp_path / "all").iterdir()) == CASES
    capsys.readouterr()
    assert main(["examples", "paper-table1", "-o", str(tmp_path / "one")]) == 2
    assert "already exists" in capsys.readouterr().err


@pytest.mark.parametrize("argv", [["examples", "paper-tabel1"], ["examples", "nope", "-o", "x"]])
def test_an_unknown_example_is_an_input_error(argv, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "no such example" in err
    assert not (tmp_path / "x").exists()
    if argv[1] == "paper-tabel1":
        assert "did you mean 'paper-table1'" in err
