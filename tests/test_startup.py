"""The closed-form path stays light: no cvxpy, python-control or matplotlib.

See docs/methods/closed-forms.md#start-up.
"""

from __future__ import annotations

import json
import subprocess
import sys

from support import EXAMPLE, ROOT

HEAVY = ("cvxpy", "control", "matplotlib")

SCRIPT = """
import contextlib, io, json, sys
from omnicert.cli import main
out = io.StringIO()
with contextlib.redirect_stdout(out):
    code = main(["check", sys.argv[1], "--analyses", "closed_form", "--format", "json"])
loaded = sorted(m for m in sys.modules if m.split(".")[0] in {heavy!r})
verdict = json.loads(out.getvalue())["verdict"]
print(json.dumps({{"code": code, "verdict": verdict, "heavy": loaded}}))
"""


def run_script(script: str, *args: str) -> dict:
    proc = subprocess.run(
        [sys.executable, "-c", script, *args],
        cwd=ROOT, capture_output=True, text=True, timeout=120, check=False,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_closed_form_check_does_not_import_heavy_libraries():
    result = run_script(SCRIPT.format(heavy=set(HEAVY)), str(EXAMPLE))
    assert result["code"] == 0
    assert result["verdict"] == "certified"
    assert result["heavy"] == []


def test_help_does_not_import_heavy_libraries():
    script = (
        "import sys\nfrom omnicert.cli import main\ncode = main(['--help'])\n"
        f"print(__import__('json').dumps({{'code': code, 'heavy': sorted(m for m in sys.modules "
        f"if m.split('.')[0] in {set(HEAVY)!r})}}))\n"
    )
    result = run_script(script)
    assert result == {"code": 0, "heavy": []}


def test_help_and_json_output_do_not_import_rich():
    # rich draws the terminal table and the progress bars: imported only to draw one.  --help
    # neither validates an input (pydantic) nor reads the version strings (importlib.metadata).
    help_script = (
        "import contextlib, io, json, sys\nfrom omnicert.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n    code = main(['--help'])\n"
        "print(json.dumps({'code': code, 'heavy': sorted(m for m in sys.modules "
        "if m.split('.')[0] in {'rich', 'pydantic', 'numpy'} or m == 'importlib.metadata')}))\n"
    )
    assert run_script(help_script) == {"code": 0, "heavy": []}
    result = run_script(SCRIPT.format(heavy={"rich"}), str(EXAMPLE))
    assert result["code"] == 0 and result["heavy"] == []


def test_the_text_table_imports_rich():
    # The probe above would see it: the text output of the same check draws the table.
    script = SCRIPT.replace('"--format", "json"', "").replace(
        'json.loads(out.getvalue())["verdict"]', "out.getvalue().splitlines()[-2]"
    )
    result = run_script(script.format(heavy={"rich"}), str(EXAMPLE))
    assert result["code"] == 0 and "rich" in result["heavy"]


def test_the_probe_would_see_a_heavy_import():
    # The checks above cannot pass by accident: the same probe run on the same path does see
    # a library that path really imports (numpy).
    result = run_script(SCRIPT.format(heavy={"numpy"}), str(EXAMPLE))
    assert "numpy" in result["heavy"]


BLAS_SCRIPT = """
import contextlib, io, json, os, sys
from omnicert.cli import main
with contextlib.redirect_stdout(io.StringIO()):
    code = main(["check", sys.argv[1], "--analyses", sys.argv[2]])
print(json.dumps({"code": code, "threads": os.environ.get("OPENBLAS_NUM_THREADS")}))
"""


def _blas_threads(analyses: str, preset: str | None) -> dict:
    import os

    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    if preset is not None:
        env["OPENBLAS_NUM_THREADS"] = preset
    proc = subprocess.run(
        [sys.executable, "-c", BLAS_SCRIPT, str(EXAMPLE), analyses],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=120, check=False,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_a_closed_form_check_starts_openblas_with_one_thread():
    assert _blas_threads("closed_form", None) == {"code": 0, "threads": "1"}
    assert _blas_threads("closed_form_corrected", None) == {"code": 0, "threads": "1"}


def test_the_blas_threads_are_left_alone_otherwise():
    # The user's setting is kept; another analysis keeps OpenBLAS's default.
    assert _blas_threads("closed_form", "2")["threads"] == "2"
    assert _blas_threads("closed_form,linearised", None)["threads"] is None
