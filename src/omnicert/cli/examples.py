"""The ``omnicert examples`` command: the example gains files shipped inside the package.

The examples are the committed cases of the repository's ``certificates/`` folder, installed as
package data (``omnicert/examples/NAME/gains.yaml``), so an installed omnicert has them
without a clone.  ``omnicert examples`` lists them; ``omnicert examples NAME`` prints one
(pipe it to ``omnicert check -``); ``-o DIR`` writes ``DIR/NAME/gains.yaml`` for the one named,
or for all.  An existing file is never overwritten.
"""

from __future__ import annotations

import argparse
import difflib
import sys
from importlib import resources
from importlib.abc import Traversable
from pathlib import Path
from typing import Any

from omnicert.errors import InputError

__all__ = ["EPILOG", "add_parser", "example_names", "example_text", "run"]

EPILOG = """examples:
  omnicert examples                                  # the examples, one line each
  omnicert examples paper-table1 | omnicert check -  # check one without writing it
  omnicert examples paper-table1 -o cases/           # writes cases/paper-table1/gains.yaml
  omnicert examples -o cases/                        # every example"""


def _folder() -> Traversable:
    return resources.files("omnicert").joinpath("examples")


def example_names() -> list[str]:
    """The names of the shipped examples, sorted."""
    return sorted(
        p.name for p in _folder().iterdir() if p.is_dir() and p.joinpath("gains.yaml").is_file()
    )


def example_text(name: str) -> str:
    """The gains.yaml of example ``name``.

    Raises
    ------
    InputError
        For a name that is not an example (the closest one suggested).
    """
    names = example_names()
    if name not in names:
        close = difflib.get_close_matches(name, names, n=1)
        hint = f"did you mean {close[0]!r}? " if close else ""
        raise InputError(
            name, None, None, "", "no such example", hint + "allowed: " + ", ".join(names)
        )
    return _folder().joinpath(name, "gains.yaml").read_text(encoding="utf-8")


def _summary(text: str) -> str:
    """The first sentence of a file's leading comment: what the case is."""
    lines = []
    for line in text.splitlines():
        if not line.startswith("#"):
            break
        lines.append(line.lstrip("#").strip())
    words = " ".join(lines)
    for stop in (": ", ". ", "; "):
        words = words.split(stop, 1)[0]
    return words.rstrip(".")


def add_parser(sub: Any) -> None:
    """Register ``examples`` on the subparsers ``sub`` of the ``omnicert`` parser."""
    e = sub.add_parser(
        "examples",
        help="list the example gains files shipped with omnicert, or write them",
        description=(
            "The example cases of the documentation, shipped inside the package: list them, "
            "print one (NAME), or write one or all into DIR (-o). Exit: 0 done, 2 unknown name "
            "or a file that already exists."
        ),
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    e.add_argument("name", nargs="?", metavar="NAME", help="an example (all with -o, if none)")
    e.add_argument("--output", "-o", metavar="DIR", help="write DIR/NAME/gains.yaml")


def run(args: argparse.Namespace) -> int:
    """Run ``omnicert examples`` with its parsed arguments; returns the exit code."""
    if args.output is None and args.name is None:
        names = example_names()
        width = max(len(n) for n in names)
        for name in names:
            sys.stdout.write(f"{name:<{width}}  {_summary(example_text(name))}\n")
        sys.stdout.write(
            "\nomnicert examples NAME prints one; omnicert examples [NAME] -o DIR writes them.\n"
        )
        return 0
    if args.output is None:
        sys.stdout.write(example_text(args.name))
        return 0
    names = [args.name] if args.name is not None else example_names()
    texts = {name: example_text(name) for name in names}  # an unknown name: nothing written
    targets = {name: Path(args.output) / name / "gains.yaml" for name in names}
    for target in targets.values():
        if target.exists():
            raise InputError(str(target), None, None, "", "already exists", "a new folder")
    for name, target in targets.items():
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(texts[name], encoding="utf-8")
        sys.stdout.write(f"omnicert: wrote {target}\n")
    return 0
