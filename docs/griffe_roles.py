"""A griffe extension of the API reference: Sphinx roles in docstrings become cross-references.

omnicert's docstrings are numpydoc with Sphinx roles (``:func:`check```, ``:class:`~x.Spec```,
``:mod:`.figures```, ``:meth:``, ``:data:``, ``:attr:``, ``:exc:``).  mkdocstrings renders
Markdown, where a role is plain text.  This extension (``extensions:`` of the Python handler in
mkdocs.yml) rewrites each role, once the package is loaded, as an optional autorefs
cross-reference to the object's full path: a link where the API page renders the object, its
name in code where it does not.  ``~`` shows the last component only; a leading ``.`` is
relative to the docstring's package.  A ``*`` right after a word (x2*, ρ*) is escaped, so that
Markdown does not read two of them as italics.
"""

from __future__ import annotations

import re
from typing import Any

from griffe import Extension, Object

__all__ = ["SphinxRoles"]

_ROLE = re.compile(r":(?:py:)?(func|class|mod|meth|data|attr|exc|obj|const):`([^`]+)`")
_STAR = re.compile(r"(?<=[\w)′*])\*(?!\*)")
_CODE = re.compile(r"(``?)(?:(?!\1).)+\1|^ {4}.*$", re.MULTILINE)


def _full_path(obj: Object, target: str) -> str | None:
    """The full dotted path that ``target`` names from the docstring of ``obj``, or None."""
    if target.startswith("."):
        module = obj.module
        base = module.path if module.is_package else module.parent.path  # type: ignore[union-attr]
        dots = len(target) - len(target.lstrip("."))
        parts = base.split(".")
        parts = parts[: len(parts) - (dots - 1)] if dots > 1 else parts
        return ".".join([*parts, target.lstrip(".")])
    if target.startswith("omnicert"):
        return target
    try:
        return obj.resolve(target.split(".")[0]) + target[len(target.split(".")[0]) :]
    except Exception:
        return None


def _rewrite(obj: Object, text: str) -> str:
    def role(m: re.Match[str]) -> str:
        target = m.group(2).strip().lstrip("!")
        short = target.startswith("~")
        target = target.lstrip("~")
        shown = target.rsplit(".", 1)[-1] if short else target.lstrip(".")
        path = _full_path(obj, target)
        if path is None:
            return f"`{shown}`"
        return f'<autoref identifier="{path}" optional><code>{shown}</code></autoref>'

    text = _ROLE.sub(role, text)
    out, last = [], 0
    for code in _CODE.finditer(text):  # stars in code spans and blocks stay as written
        out.append(_STAR.sub(r"\\*", text[last : code.start()]))
        out.append(code.group(0))
        last = code.end()
    out.append(_STAR.sub(r"\\*", text[last:]))
    return "".join(out)


class SphinxRoles(Extension):
    """Rewrite the Sphinx roles of every docstring as cross-references (module docstring)."""

    def on_object(self, *, obj: Object, **kwargs: Any) -> None:
        """Rewrite ``obj``'s docstring once the whole package is loaded."""
        if obj.docstring is not None and not obj.is_alias:
            obj.docstring.value = _rewrite(obj, obj.docstring.value)
