"""Shared fixtures and hypothesis strategies for the tests."""

from __future__ import annotations

import os

import pytest
from hypothesis import HealthCheck, settings

from reut import Column

# the default profile draws the same examples every run (derandomize): a run of the suite,
# in CI or on a fresh clone, passes or fails on the code alone, not on the draw. The
# "thorough" profile keeps drawing at random to hunt for new failures; add what it finds as
# @example, where every run then checks it.
settings.register_profile(
    "reut", deadline=None, max_examples=60, derandomize=True,
    suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile("thorough", deadline=None, max_examples=1500)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "reut"))


@pytest.fixture(scope="session")
def rig() -> Column:
    """The paper's rig, Appendix B."""
    return Column.preset("bigoni2020")
