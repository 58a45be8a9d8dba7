"""Fancher-type leaf spring law: exponential approach to the envelopes.

Fancher, Ervin, MacAdam and Winkler ("Measurement and representation of the mechanical
properties of truck leaf springs", SAE paper 800905, 1980) describe a leaf spring by an
upper and a lower envelope and an exponential decay of the force towards the envelope ahead,
with the distance travelled since the last reversal as the decay variable.  exleaf writes it
in closed form from the turning point ``(x_tp, F_tp)``::

    F(x) = E(x) + (F_tp − E(x_tp))·exp(−|x − x_tp| / beta)

with ``E`` the envelope ahead (loading: away from the origin; unloading: towards it).  The
envelopes here may be curved, ``E(x) = k_e·x + c_e·x·|x|``, to mimic the stiffening seen on
parabolic springs.  exleaf uses this law as an *independent* spring for checking EPLS
identification (a record that is not EPLS), and as a comparison model.

State vector: ``[x_prev, F_prev, x_tp, F_tp, d]`` as for EPLS.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from ..errors import ExleafError
from .base import ForceLaw, check_history


@dataclass(frozen=True)
class FancherParams:
    """Parameters of :class:`FancherSpring`.

    Attributes
    ----------
    k_L, k_UL : float
        Linear envelope slopes, loading and unloading [N/m], ``k_L >= k_UL > 0``.
    beta : float
        Decay length [m] > 0; small beta means a sharp, short transition.
    c_L, c_UL : float
        Quadratic envelope terms [N/m²] (``E = k·x + c·x·|x|``); 0 for straight envelopes.
    """

    k_L: float
    k_UL: float
    beta: float
    c_L: float = 0.0
    c_UL: float = 0.0

    def __post_init__(self):
        for n in ("k_L", "k_UL", "beta", "c_L", "c_UL"):
            if not np.isfinite(getattr(self, n)):
                raise ExleafError(f"{n} must be finite")
        if not (self.k_L >= self.k_UL > 0):
            raise ExleafError(f"need k_L >= k_UL > 0, got k_L={self.k_L}, k_UL={self.k_UL}")
        if self.beta <= 0:
            raise ExleafError(f"beta must be positive, got {self.beta} m")


@njit(cache=True)
def _envelope(x, loading, k_L, k_UL, c_L, c_UL):
    if loading:
        return k_L * x + c_L * x * abs(x)
    return k_UL * x + c_UL * x * abs(x)


@njit(cache=True)
def _simulate(x, state, k_L, k_UL, c_L, c_UL, beta):
    out = np.empty(x.size)
    x_prev, F_prev, x_tp, F_tp, d = state[0], state[1], state[2], state[3], state[4]
    for i in range(x.size):
        dx = x[i] - x_prev
        if dx != 0.0:
            dn = 1.0 if dx > 0.0 else -1.0
            if dn != d:
                x_tp, F_tp, d = x_prev, F_prev, dn
            loading = d * x_tp > 0.0 or x_tp == 0.0
            e_tp = _envelope(x_tp, loading, k_L, k_UL, c_L, c_UL)
            e_x = _envelope(x[i], loading, k_L, k_UL, c_L, c_UL)
            F_prev = e_x + (F_tp - e_tp) * np.exp(-abs(x[i] - x_tp) / beta)
        out[i] = F_prev
        x_prev = x[i]
    state[0], state[1], state[2], state[3], state[4] = x_prev, F_prev, x_tp, F_tp, d
    return out


class FancherSpring(ForceLaw):
    """Leaf spring with exponential transitions (Fancher et al. 1980), rate independent.

    Parameters
    ----------
    params : FancherParams
    """

    state_size = 5
    name = "fancher"

    def __init__(self, params: FancherParams):
        self.params = params
        p = params
        self._args = (p.k_L, p.k_UL, p.c_L, p.c_UL, p.beta)

    def initial_state(self, x0: float, t0: float = 0.0) -> np.ndarray:
        x0 = float(x0)
        F0 = float(_envelope(x0, True, *self._args[:4]))
        return np.array([x0, F0, x0, F0, 1.0 if x0 > 0 else -1.0])

    def force(self, x: float, state, t: float = 0.0):
        new = np.array(state, dtype=float)
        F = _simulate(np.array([float(x)]), new, *self._args)[0]
        return float(F), new

    def simulate(self, x, t=None) -> np.ndarray:
        x, _ = check_history(x, t)
        return _simulate(x, self.initial_state(x[0]), *self._args)
