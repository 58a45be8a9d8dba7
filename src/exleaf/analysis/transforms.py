"""Unconstrained coordinates for fitted parameters: log for positive values, logit for fractions.

Optimisers work on unbounded numbers; a stiffness ``k > 0`` is fitted as ``log k`` and a
fraction ``0 < f < 1`` (a yield fraction, a stiffness ratio) as ``logit f``, so every trial an
optimiser makes is a valid parameter.  Used by the identification's refinement
(:mod:`exleaf.fit.identify`) and the campaign's optimisation task.
"""

from __future__ import annotations

import numpy as np


def logit(p):
    """``log(p / (1 − p))`` of a fraction ``0 < p < 1`` (scalar or array)."""
    return np.log(p / (1 - p))


def expit(z):
    """``1 / (1 + exp(−z))``, the inverse of :func:`logit`, in ``(0, 1)``."""
    return 1.0 / (1.0 + np.exp(-z))
