"""The typed JSON objects of the analyses: frozen dataclasses whose fields are the object's keys.

A :class:`Part` is a frozen dataclass whose fields are the keys of one JSON object, in the order
the object has them (docs/verdicts.md#json-analyses); a :class:`Record` is the part that is an
analysis' whole record.  Each field says, in its metadata (:func:`key`), whether it is a
contract key (null in the record of an analysis that did not run), a sweep column, an object of
its own (:class:`Part`), or a group of keys merged into its parent's object; the registry and
the sweep columns read these declarations, never lists of names.

:meth:`Part.to_dict` is the JSON object, as plain data (tuples become lists, parts objects);
:meth:`Part.from_dict` reads one back, tolerating keys a newer version adds and keys an older
one lacks (null).  A key the object leaves out is named in ``omitted``: the record of an
analysis that did not run has its contract keys only (:meth:`Record.null`).

The module imports nothing heavy: the registry, the pipeline and the reports read records
without numpy.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar, Self

__all__ = ["Key", "Part", "Record", "fields_of", "finite_or_none", "key", "key_of"]


def finite_or_none(x: float | None) -> float | None:
    """JSON has no inf or NaN: a missing or non-finite result is null (docs/verdicts.md#rates)."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


@dataclass(frozen=True, slots=True)
class Key:
    """What a record field is, besides a key of its object (the arguments of :func:`key`)."""

    contract: bool = False
    column: str | None = None
    part: type[Part] | None = None
    omit_none: bool = False
    merged: bool = False
    in_object: bool = True


def key(
    *,
    contract: bool = False,
    column: str | None = None,
    part: type[Part] | None = None,
    omit_none: bool = False,
    merged: bool = False,
    in_object: bool = True,
) -> Mapping[str, Key]:
    """The metadata of a record field: ``dataclasses.field(metadata=key(...))``.

    A field without it is a plain key of its object.

    Parameters
    ----------
    contract
        A contract key (docs/verdicts.md#json-analyses): present, and null, in the record of
        an analysis that did not run.
    column
        A sweep column of this type (``float``, ``int``, ``bool``, ``str``; ``max``: the
        largest entry of a list, a float), named ``<analysis>_<key>``.
    part
        The field is an object of this :class:`Part` (or a list of them).
    omit_none
        The key is left out of the object while the field is None.
    merged
        The field is a :class:`Part` whose keys are written into this object at its place
        (left out while None).
    in_object
        False for a field that is not a key of the object.
    """
    return {_KEY: Key(contract, column, part, omit_none, merged, in_object)}


_KEY = "omnicert"
_PLAIN = Key()


def key_of(f: dataclasses.Field[Any]) -> Key:
    """The :class:`Key` of a record field (a plain key without metadata)."""
    found = f.metadata.get(_KEY, _PLAIN)
    assert isinstance(found, Key)
    return found


#: Fields of the base classes written after a record's own, whatever its class declares.
_TRAILING = ("qualifiers",)


@dataclass(frozen=True, slots=True, kw_only=True)
class Part:
    """A typed JSON object: its fields are the object's keys, in order (module docstring).

    Attributes
    ----------
    omitted
        Keys this object leaves out (their fields are None): an older result that lacks them,
        a plan that does not compute them, or every non-contract key of :meth:`Record.null`.
    """

    omitted: frozenset[str] = field(default=frozenset(), repr=False, metadata=key(in_object=False))

    @classmethod
    def json_fields(cls) -> tuple[dataclasses.Field[Any], ...]:
        """The fields that are keys of the object, in the object's order."""
        return _json_fields(cls)

    @classmethod
    def json_keys(cls) -> tuple[str, ...]:
        """Every key the object may have, in order (the keys of merged parts included)."""
        out: list[str] = []
        for f in cls.json_fields():
            k = key_of(f)
            out.extend(k.part.json_keys() if k.merged and k.part else (f.name,))
        return tuple(out)

    def to_dict(self) -> dict[str, Any]:
        """The JSON object, as plain data."""
        out: dict[str, Any] = {}
        for f in self.json_fields():
            value = getattr(self, f.name)
            k = key_of(f)
            if k.merged:
                if isinstance(value, Part):
                    out.update(value.to_dict())
                continue
            if f.name in self.omitted or (value is None and k.omit_none):
                continue
            out[f.name] = _plain(value)
        return out

    def to_json(self, indent: int | None = None) -> str:
        """The JSON text of :meth:`to_dict`, ``indent`` as for :func:`json.dumps`."""
        return json.dumps(self.to_dict(), indent=indent, allow_nan=False)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Self:
        """The object of ``data`` (a JSON object): unknown keys ignored, missing ones null."""
        values: dict[str, object] = {}
        omitted: set[str] = set()
        for f in cls.json_fields():
            k = key_of(f)
            if k.merged and k.part is not None:
                present = any(name in data for name in k.part.json_keys())
                values[f.name] = k.part.from_dict(data) if present else None
            elif f.name in data:
                values[f.name] = _parsed(data[f.name], k.part)
            else:
                values[f.name] = None
                if not k.omit_none:
                    omitted.add(f.name)
        out: Self = _build(cls, {**values, "omitted": frozenset(omitted)})
        return out

    # Read access by key, for one release (docs/howto/notebook.md#analyses): attributes are the
    # interface.

    def __getitem__(self, name: str) -> Any:
        return self.to_dict()[name]

    def __contains__(self, name: object) -> bool:
        return name in self.to_dict()

    def __iter__(self) -> Iterator[str]:
        return iter(self.to_dict())

    def get(self, name: str, default: Any = None) -> Any:
        """The JSON value of key ``name``, or ``default`` (read access by key, for one release)."""
        return self.to_dict().get(name, default)

    def keys(self) -> list[str]:
        """The keys of :meth:`to_dict` (read access by key, for one release)."""
        return list(self.to_dict())

    def items(self) -> list[tuple[str, Any]]:
        """The items of :meth:`to_dict` (read access by key, for one release)."""
        return list(self.to_dict().items())


@dataclass(frozen=True, slots=True, kw_only=True)
class Record(Part):
    """The record of one analysis (docs/verdicts.md#json-analyses) but its status.

    ``sound``, ``status`` and ``reason`` are :class:`~omnicert.analyses.records.AnalysisResult`'s.

    Attributes
    ----------
    qualifiers
        The ``weak: …`` qualifiers of a certified sound record (docs/verdicts.md#qualifiers),
        written last; None (left out) for any other.
    """

    qualifiers: tuple[str, ...] | None = field(default=None, metadata=key(omit_none=True))

    #: The order of :meth:`contract_keys`, where the output's is not the fields' (None: theirs).
    CONTRACT_ORDER: ClassVar[tuple[str, ...] | None] = None
    #: The order of :meth:`sweep_columns` by key, where the sweep's is not the fields' (None:
    #: theirs).
    COLUMN_ORDER: ClassVar[tuple[str, ...] | None] = None

    def to_dict(self) -> dict[str, Any]:
        """The JSON object, as plain data; one of contract keys only in their order."""
        out = Part.to_dict(self)
        order = self.contract_keys()
        if self.CONTRACT_ORDER is not None and set(out) == set(order):
            return {k: out[k] for k in order}
        return out

    @classmethod
    def null(cls) -> Self:
        """The record of an analysis that did not run: every field None, its contract keys only."""
        names = [f.name for f in fields_of(cls)]
        contract = set(cls.contract_keys())
        omitted = frozenset(k for k in cls.json_keys() if k not in contract)
        out: Self = _build(cls, {**dict.fromkeys(names), "omitted": omitted})
        return out

    @classmethod
    def blank(cls, **values: object) -> Self:
        """A record with every key, null but for ``values`` (by field name)."""
        out: Self = _build(cls, {**dict.fromkeys(f.name for f in fields_of(cls)), **values})
        return out

    @classmethod
    def contract_keys(cls) -> tuple[str, ...]:
        """The contract keys (docs/verdicts.md#json-analyses), in the object's order.

        The order is :attr:`CONTRACT_ORDER` when the class sets one (the record of an analysis
        that did not run lists its keys in that order).
        """
        declared = tuple(f.name for f in cls.json_fields() if key_of(f).contract)
        if cls.CONTRACT_ORDER is None:
            return declared
        assert sorted(cls.CONTRACT_ORDER) == sorted(declared), cls
        return cls.CONTRACT_ORDER

    @classmethod
    def sweep_columns(cls) -> tuple[tuple[str, str], ...]:
        """(key, column type) of every sweep column, in the object's order.

        The order is :attr:`COLUMN_ORDER` when the class sets one (the sweep's columns).
        """
        out = []
        for f in cls.json_fields():
            column = key_of(f).column
            if column is not None:
                out.append((f.name, column))
        if cls.COLUMN_ORDER is None:
            return tuple(out)
        kinds = dict(out)
        assert sorted(cls.COLUMN_ORDER) == sorted(kinds), cls
        return tuple((name, kinds[name]) for name in cls.COLUMN_ORDER)

    def column(self, name: str) -> object:
        """The value of the sweep column of key ``name`` (a key of :meth:`sweep_columns`)."""
        value: object = getattr(self, name)
        return value


def fields_of(cls: type[Part]) -> tuple[dataclasses.Field[Any], ...]:
    """Every field of a part's class but ``omitted`` (what its constructor takes besides)."""
    return tuple(f for f in dataclasses.fields(cls) if f.name != "omitted")


def _json_fields(cls: type[Part]) -> tuple[dataclasses.Field[Any], ...]:
    if cls not in _FIELDS:
        keys = [f for f in dataclasses.fields(cls) if key_of(f).in_object]
        _FIELDS[cls] = tuple(sorted(keys, key=lambda f: f.name in _TRAILING))
    return _FIELDS[cls]


#: :func:`_json_fields` by class (computed once: a class's fields never change).
_FIELDS: dict[type[Part], tuple[dataclasses.Field[Any], ...]] = {}


def _build(cls: type[Part], values: Mapping[str, object]) -> Any:
    """``cls(**values)``: a part built whole from values read by field name."""
    factory: Callable[..., Part] = cls
    return factory(**values)


def _plain(value: object) -> object:
    if isinstance(value, Part):
        return value.to_dict()
    if isinstance(value, tuple | list):
        return [_plain(v) for v in value]
    return value


def _parsed(value: object, part: type[Part] | None) -> object:
    """A JSON value as a field holds it: lists as tuples, objects of a part as that part."""
    if part is not None and isinstance(value, Mapping):
        return part.from_dict(value)
    if isinstance(value, list | tuple):
        return tuple(_parsed(v, part) for v in value)
    if part is not None:
        return None
    return value
