"""What the test folders share: the zoo models as fixtures (frozen, so one load serves every
test), and the hypothesis profile.

Shared mechanism texts live in :mod:`tests.models`, the CLI runner in :mod:`tests.cli_helpers`,
the hypothesis strategies in :mod:`tests.strategies` and independent reference algorithms in
:mod:`tests.oracles`: tests import them, never each other.
"""

from __future__ import annotations

import pytest
from hypothesis import settings

import leglab
from leglab.linkage.model import Linkage
from leglab.walker import Walker

# examples are derived from the test's name: a failure reproduces on every machine and in CI
settings.register_profile("leglab", derandomize=True, deadline=None)
settings.load_profile("leglab")


@pytest.fixture(scope="session")
def jansen() -> Linkage:
    """Theo Jansen's leg, holy numbers (the zoo's)."""
    return leglab.load("jansen")


@pytest.fixture(scope="session")
def mini() -> Walker:
    """The zoo's small Strandbeest (``mini_beest``)."""
    return leglab.load("mini_beest")


@pytest.fixture(scope="session")
def strandbeest() -> Walker:
    """The zoo's twelve-leg Strandbeest."""
    return leglab.load("strandbeest")
