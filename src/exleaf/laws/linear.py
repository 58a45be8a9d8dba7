"""Linear spring-damper baseline, F = k·x + c·v."""

from __future__ import annotations

import numpy as np

from ..params import LinearParams
from .base import ForceLaw, check_history


class LinearSpring(ForceLaw):
    """Linear spring with optional viscous damping.

    The velocity is the backward difference of the last two samples, so the state is
    ``[x_prev, t_prev]``.  With ``c = 0`` the law is rate independent.

    Parameters
    ----------
    params : LinearParams
        Stiffness k [N/m] and damping c [N·s/m].

    Examples
    --------
    >>> law = LinearSpring(LinearParams(k=1000.0))
    >>> s = law.initial_state(0.0)
    >>> F, s = law.force(-0.01, s, t=1.0)
    >>> float(round(F, 9))
    -10.0
    """

    state_size = 2
    name = "linear"

    def __init__(self, params: LinearParams):
        self.params = params

    def initial_state(self, x0: float, t0: float = 0.0) -> np.ndarray:
        return np.array([float(x0), float(t0)])

    def force(self, x: float, state, t: float = 0.0):
        dt = t - state[1]
        v = (x - state[0]) / dt if dt > 0 else 0.0
        return self.params.k * x + self.params.c * v, np.array([float(x), float(t)])

    def simulate(self, x, t=None) -> np.ndarray:
        x, t = check_history(x, t)
        v = np.zeros_like(x)
        if x.size > 1:
            v[1:] = np.diff(x) / np.diff(t)
        return self.params.k * x + self.params.c * v
