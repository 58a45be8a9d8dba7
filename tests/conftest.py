import os

import numpy as np
import pytest
from hypothesis import settings

# CI explores the same examples every run (a red CI then means a change broke something);
# locally hypothesis draws new examples each run and keeps failures in its database.
settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")

from exleaf.params import EPLSParams


@pytest.fixture
def multileaf_nonlinear():
    return EPLSParams("elastic-nonlinear", k=2.6e6, k_L=1.0e6, k_UL=0.8e6, yield_fraction=0.88)


@pytest.fixture
def multileaf_linear():
    return EPLSParams("elastic-linear", k=2.6e6, k_L=1.0e6, k_UL=0.8e6)


def envelopes(params, x):
    x = np.asarray(x)
    a, b = params.k_L * x, params.k_UL * x
    return np.minimum(a, b), np.maximum(a, b)
