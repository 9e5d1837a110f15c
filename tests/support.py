"""Shared test helpers: the paper's Section 4 case (the shipped example) and spec variants.

A plain module (not ``conftest``) so that test files import it by a unique name; fixtures
live in ``conftest.py``.
"""

from __future__ import annotations

import copy
from fractions import Fraction
from pathlib import Path
from typing import Any

from omnicert.core.spec import Spec
from omnicert.input.load import spec_from_data

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "certificates" / "paper-table1" / "gains.yaml"

#: A cheap case (a straight line: constant reference velocity, LTI error dynamics): a full
#: ``check`` of it takes about 0.25 s, so both a sweep and ``check`` can run on every point.
LINE_YAML = """\
name: line-table1
robot:
  mass: 9.58
  yaw_inertia: 0.17
  wheel_inertia: 0.52
  wheel_radius: 0.03812
  wheel_distance: 0.1877
gains:
  K1: [200, 200, 200]
  K2: [200, 200, 100]
  R:  [200, 200, 30]
trajectory:
  type: line
  start: [0, 0]
  velocity: [0.3, 0.1]
  heading: 0.5
"""

#: The paper's Section 4 case as plain data (what the example file says), numbers exact.
PAPER_DATA: dict[str, Any] = {
    "name": "paper-table1",
    "robot": {
        "mass": Fraction("9.58"),
        "yaw_inertia": Fraction("0.17"),
        "wheel_inertia": Fraction("0.52"),
        "wheel_radius": Fraction("0.03812"),
        "wheel_distance": Fraction("0.1877"),
        "wheel_angle_deg": Fraction(30),
    },
    "gains": {
        "K1": [Fraction(200), Fraction(200), Fraction(200)],
        "K2": [Fraction(200), Fraction(200), Fraction(100)],
        "R": [Fraction(200), Fraction(200), Fraction(30)],
    },
    "trajectory": {
        "type": "circle",
        "radius": Fraction("0.5"),
        "center": [Fraction(0), Fraction(0)],
        "angular_rate": Fraction("0.5"),
        "heading": "tangent",
    },
    "initial_state": {
        "pose": [Fraction(0), Fraction(0), Fraction("1.5")],
        "velocity": [Fraction(0), Fraction(0), Fraction(0)],
    },
    "requirements": {"min_decay_rate": Fraction(0)},
}

_DROP = object()


def _merge(base: dict[str, Any], changes: dict[str, Any]) -> dict[str, Any]:
    out = copy.deepcopy(base)
    for key, value in changes.items():
        if value is _DROP:
            out.pop(key, None)
        elif isinstance(value, dict) and isinstance(out.get(key), dict) and not value.get("type"):
            out[key] = _merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def make_data(**changes: Any) -> dict[str, Any]:
    """The paper's data with sections changed: nested dicts merge, ``DROP`` removes a key.

    A dict with a ``type`` replaces the section whole (a different trajectory).
    """
    return _merge(PAPER_DATA, changes)


def make_spec(**changes: Any) -> Spec:
    """A validated spec from :func:`make_data` (through the same validation as a file)."""
    return spec_from_data(make_data(**changes))


DROP = _DROP


def rate_context(rate: float | None) -> Any:
    """A check context whose shared linearised decay rate is ``rate`` [1/s] (for one analysis).

    Lets a test fix the horizon or the periodic bracket without running the Floquet check.
    """
    from types import SimpleNamespace

    from omnicert.analyses.context import Context

    return Context(linearised_provider=lambda: SimpleNamespace(decay_rate=rate, error_estimate=0.0))
