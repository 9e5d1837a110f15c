"""Shared fixtures: the paper's Section 4 case (the shipped example) and spec variants."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest

from omnicert.core.spec import Spec
from omnicert.input.load import load_spec
from support import EXAMPLE, make_spec


@pytest.fixture(scope="session")
def example_path() -> Path:
    return EXAMPLE


@pytest.fixture(scope="session")
def paper_spec() -> Spec:
    """The shipped example, loaded from its file."""
    return load_spec(EXAMPLE)


@pytest.fixture
def spec_variant() -> Callable[..., Spec]:
    return make_spec
