"""docs/input.md is the page the loader's models generate now, and it documents every field."""

from __future__ import annotations

from pathlib import Path

from ruamel.yaml import YAML

from omnicert.input import models
from omnicert.input.schema_doc import input_reference

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "input.md"


def test_committed_page_is_current() -> None:
    assert PAGE.read_text(encoding="utf-8") == input_reference(), (
        "docs/input.md is stale: run python -m omnicert.input.schema_doc --write docs/input.md"
    )


def test_every_field_of_every_model_is_documented() -> None:
    text = PAGE.read_text(encoding="utf-8")
    sections = {
        "robot": models.RobotIn,
        "gains": models.GainsIn,
        "initial_state": models.InitialStateIn,
        "limits": models.LimitsIn,
        "requirements": models.RequirementsIn,
    }
    for prefix, model in sections.items():
        for key in model.model_fields:
            assert f"| `{prefix}.{key}` |" in text, f"{prefix}.{key} is not documented"
    for kind, model in (
        ("circle", models.CircleIn),
        ("lemniscate", models.LemniscateIn),
        ("line", models.LineIn),
        ("waypoints", models.WaypointsIn),
    ):
        assert f"{{#trajectory-{kind}}}" in text
        for key in model.model_fields:
            assert f"| `trajectory.{key}` |" in text
    for key in models.SpecIn.model_fields:
        assert f"| `{key}` |" in text


def test_pre_commit_hook_is_the_documented_one() -> None:
    import re

    hooks = YAML(typ="safe").load((ROOT / ".pre-commit-hooks.yaml").read_text(encoding="utf-8"))
    assert [h["id"] for h in hooks] == ["omnicert-check"]
    hook = hooks[0]
    assert hook["entry"] == "omnicert check"
    assert hook["files"] == r"gains.*\.ya?ml$"
    # pre-commit matches `files` with re.search on the repository-relative path.
    pattern = re.compile(hook["files"])
    for path in ("gains.yaml", "certificates/paper-table1/gains.yaml", "robots/gains-fast.yml"):
        assert pattern.search(path), path
    for path in ("notes.yaml", "gains.yaml.bak", "gains.json"):
        assert not pattern.search(path), path
