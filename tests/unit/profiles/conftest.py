"""Shared helpers of the profile tests."""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

import pytest


@pytest.fixture
def data_dir() -> Path:
    """The packaged profile data (src/raildyn/profiles/library/data)."""
    return Path(str(files("raildyn.profiles.library").joinpath("data")))
