"""omnicert imports where POSIX-only modules are missing (Windows), and its sweep lock is portable.

Windows has no ``fcntl`` (nor ``termios``, ``resource``, ``pwd``, ``grp``): no module of
``src/omnicert`` may import one at its top, and every module must import with them hidden.
The sweep folder's lock is :mod:`filelock`'s, which picks ``msvcrt`` there.
"""

from __future__ import annotations

import ast
import subprocess
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "omnicert"
POSIX_ONLY = ("fcntl", "termios", "resource", "pwd", "grp")


def _top_level_imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names: set[str] = set()
    for node in tree.body:  # module level only (not inside functions); try blocks included
        for sub in ast.walk(node) if isinstance(node, ast.Try | ast.If) else (node,):
            if isinstance(sub, ast.Import):
                names.update(a.name.split(".")[0] for a in sub.names)
            elif isinstance(sub, ast.ImportFrom) and sub.module and not sub.level:
                names.add(sub.module.split(".")[0])
    return names


def test_no_module_imports_a_posix_only_module_at_its_top():
    offenders = {
        str(path.relative_to(ROOT)): sorted(_top_level_imports(path) & set(POSIX_ONLY))
        for path in sorted(SRC.rglob("*.py"))
    }
    assert {k: v for k, v in offenders.items() if v} == {}


def test_every_module_imports_with_posix_only_modules_hidden():
    script = textwrap.dedent(
        f"""
        import importlib, importlib.abc, pkgutil, sys

        HIDDEN = {POSIX_ONLY!r}

        class Hide(importlib.abc.MetaPathFinder):
            def find_spec(self, name, path=None, target=None):
                if name.split(".")[0] in HIDDEN:
                    raise ImportError(f"no module named {{name!r}} (hidden: as on Windows)")
                return None

        for name in HIDDEN:
            sys.modules.pop(name, None)
        sys.meta_path.insert(0, Hide())
        import omnicert
        names = [
            m.name for m in pkgutil.walk_packages(omnicert.__path__, "omnicert.")
            if not m.name.endswith("__main__")
        ]
        for name in names:
            importlib.import_module(name)
        assert not any(n in sys.modules for n in HIDDEN), [n for n in HIDDEN if n in sys.modules]
        print(len(names))
        """
    )
    proc = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=300, check=False
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert int(proc.stdout.strip()) > 50


def test_the_sweep_lock_is_filelock_and_excludes_a_second_holder(tmp_path):
    from omnicert.errors import InputError
    from omnicert.sweeps import run

    with run._folder_lock(tmp_path):
        try:
            with run._folder_lock(tmp_path):
                raise AssertionError("a second lock on the same folder was granted")
        except InputError as exc:
            assert "in use by another running sweep" in str(exc)
    with run._folder_lock(tmp_path):  # released: it can be taken again
        pass


def test_time_left_counts_only_the_points_computed_since_the_bar_started():
    from omnicert.sweeps.run import time_left

    assert time_left(0, 100, 0.0) == "-:--:-- left"
    assert time_left(40, 100, 2.0) == "0:00:30 left"
    assert time_left(10, 10_000, 1.0) == "2:46:30 left"
    assert time_left(100, 100, 5.0) == "done"
