"""The version strings of the JSON output, read without importing importlib.metadata.

``pipeline.versions._dist_info_versions`` reads ``<name>-*.dist-info/METADATA`` headers itself (the
import of importlib.metadata costs ~20 ms of the start-up, docs/methods/closed-forms.md#start-up);
the reference it must agree with is importlib.metadata, on the real environment and on
hand-made ``sys.path`` folders.
"""

from __future__ import annotations

import importlib.metadata
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from omnicert import __version__
from omnicert.pipeline.versions import _dist_info_versions, versions

STACK = ("numpy", "scipy", "cvxpy", "clarabel", "control", "python-flint")
# Spellings that importlib.metadata treats as the same distribution.
SPELLINGS = ("python_flint", "Python.Flint", "pydantic", "ruamel.yaml", "ruamel-yaml", "PyYAML")


def _reference(name: str) -> str | None:
    try:
        return importlib.metadata.version(name)
    except importlib.metadata.PackageNotFoundError:
        return None


def test_versions_agree_with_importlib_metadata():
    expected = {"omnicert": __version__}
    expected.update({n: _reference(n) or "not installed" for n in STACK})
    assert versions() == expected


def _read_plainly(names: tuple[str, ...]) -> dict[str, str | None]:
    """The reader on sys.meta_path without the extra distribution finders a library may add.

    Importing dask (the sweep's cluster executor) imports the importlib_metadata backport: its
    MetadataPathFinder joins sys.meta_path (and takes over the stdlib PathFinder's
    find_distributions), and the reader then hands every name back to importlib.metadata
    (tested below).  Which tests ran before in the same worker decides whether it is there,
    so the reading tests call the reader as a fresh process would, and take their references
    from importlib.metadata with the process's own finders.
    """
    import importlib.machinery

    plain = [
        f
        for f in sys.meta_path
        if getattr(f, "find_distributions", None) is None or f is importlib.machinery.PathFinder
    ]
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(sys, "meta_path", plain)
        return _dist_info_versions(names)


def test_an_extra_distribution_finder_hands_every_name_back(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    class Finder:
        def find_spec(self, *args: object) -> None:
            return None

        def find_distributions(self, *args: object) -> list[object]:
            return []

    monkeypatch.setattr(sys, "meta_path", [*sys.meta_path, Finder()])
    assert _dist_info_versions(("numpy", "scipy")) == {"numpy": None, "scipy": None}
    # ... and versions() still gives importlib.metadata's answers.
    assert versions()["numpy"] == importlib.metadata.version("numpy")


def test_every_installed_name_is_read_without_importlib_metadata():
    names = (*STACK, *SPELLINGS, "no-such-distribution-xyz")
    found = _read_plainly(names)
    for name in names:
        ref = _reference(name)
        # Found means equal; not found is allowed only where importlib.metadata finds nothing
        # or the folder is one the reader declines (none here: a plain venv).
        assert found[name] == ref, name
    assert found["numpy"] is not None


def test_a_fresh_process_does_not_import_importlib_metadata():
    code = (
        "import sys, json\nfrom omnicert.pipeline.versions import versions\nv = versions()\n"
        "print(json.dumps([v, 'importlib.metadata' in sys.modules]))"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True
    )
    v, imported = __import__("json").loads(proc.stdout)
    assert imported is False
    assert v["numpy"] == importlib.metadata.version("numpy")


def _dist(folder: Path, dirname: str, version: str | None, extra: str = "") -> None:
    d = folder / dirname
    d.mkdir(parents=True)
    header = f"Metadata-Version: 2.1\nName: {dirname.split('-')[0]}\n"
    if version is not None:
        header += f"Version: {version}\n"
    # A body line that looks like a header must not be read (the header ends at a blank line).
    (d / "METADATA").write_text(header + extra + "\nVersion: 9.9.9 (in the description)\n")


def test_hand_made_folders_agree_with_importlib_metadata(tmp_path, monkeypatch):
    first, second = tmp_path / "a", tmp_path / "b"
    _dist(first, "alpha_pkg-1.2.3.dist-info", "1.2.3")
    _dist(second, "alpha_pkg-7.0.dist-info", "7.0")  # shadowed: the first folder wins
    _dist(second, "Beta.Pkg-0.5rc1.dist-info", "0.5rc1")
    _dist(first, "gamma-2.0.dist-info", "2.0", extra="Summary: x\n")
    monkeypatch.setattr(sys, "path", [str(first), str(second)])
    names = ("alpha-pkg", "beta_pkg", "beta-pkg", "Gamma", "delta")
    found = _read_plainly(names)
    assert found == {
        "alpha-pkg": "1.2.3",
        "beta_pkg": "0.5rc1",
        "beta-pkg": "0.5rc1",
        "Gamma": "2.0",
        "delta": None,
    }
    for name in names:
        assert found[name] == _reference(name), name


@pytest.mark.parametrize("case", ["egg-info", "two dist-infos", "zip on the path", "no version"])
def test_doubtful_folders_are_left_to_importlib_metadata(tmp_path, monkeypatch, case):
    folder = tmp_path / "site"
    folder.mkdir()
    path = [str(folder)]
    if case == "egg-info":
        _dist(folder, "alpha-1.0.egg-info", "1.0")
    elif case == "two dist-infos":
        _dist(folder, "alpha-1.0.dist-info", "1.0")
        _dist(folder, "alpha-2.0.dist-info", "2.0")
    elif case == "zip on the path":
        archive = tmp_path / "lib.zip"
        with zipfile.ZipFile(archive, "w") as zf:
            zf.writestr("alpha-3.0.dist-info/METADATA", "Name: alpha\nVersion: 3.0\n")
        path.insert(0, str(archive))
        _dist(folder, "alpha-1.0.dist-info", "1.0")
    else:
        _dist(folder, "alpha-1.0.dist-info", None)
    monkeypatch.setattr(sys, "path", path)
    assert _dist_info_versions(["alpha"]) == {"alpha": None}
