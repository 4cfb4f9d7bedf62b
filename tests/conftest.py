"""Shared fixtures. Tests are tiered: verification/ (closed forms), invariants/ (conservation,
objectivity), unit/ (formats and validation), cli/ (the command line), regression/."""

import pytest

from cutting import material


@pytest.fixture
def al():
    """Al 6061-T6 (built-in)."""
    return material.AL6061_T6
