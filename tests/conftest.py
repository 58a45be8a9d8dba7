"""Shared test set-up: the hypothesis profile and the rule that ties markers to folders.

``tests/unit`` holds fast tests of the pure numpy core; ``tests/integration`` holds the tests
that run the Exudyn solvers, the CLI or campaigns. Every test under ``tests/integration`` gets
the ``integration`` marker from its folder. A test file in neither folder, or a test under
``tests/unit`` marked ``exudyn``, is a collection error, so ``pytest tests/unit`` never needs Exudyn.
"""

import os
from pathlib import Path

import pytest
from hypothesis import settings

from exleaf.params import EPLSParams

# CI explores the same examples every run (a red CI then means a change broke something);
# locally hypothesis draws new examples each run and keeps failures in its database.
settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")

TESTS = Path(__file__).resolve().parent
UNIT, INTEGRATION = TESTS / "unit", TESTS / "integration"


def pytest_collection_modifyitems(config, items):
    misplaced = set()
    for item in items:
        path = Path(item.path).resolve()
        if INTEGRATION in path.parents:
            item.add_marker(pytest.mark.integration)
        elif UNIT not in path.parents:
            misplaced.add(f"{path.relative_to(TESTS.parent)} (move it into tests/unit or tests/integration)")
        elif item.get_closest_marker("exudyn"):
            misplaced.add(f"{item.nodeid} (marked exudyn: it belongs in tests/integration)")
    if misplaced:
        raise pytest.UsageError("misplaced tests: " + "; ".join(sorted(misplaced)))


# The multileaf spring's EPLS of the seed's order of magnitude, shared by unit and integration tests.
@pytest.fixture
def multileaf_nonlinear():
    return EPLSParams("elastic-nonlinear", k=2.6e6, k_L=1.0e6, k_UL=0.8e6, yield_fraction=0.88)


@pytest.fixture
def multileaf_linear():
    return EPLSParams("elastic-linear", k=2.6e6, k_L=1.0e6, k_UL=0.8e6)
