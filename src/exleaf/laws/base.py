"""The interface every exleaf force law has.

A law is a small object with explicit state.  The state is a short float vector (it fits an
Exudyn data node); the law never keeps history of its own, so the same law object can serve
many springs and the caller decides when a state is committed.

- ``state_size``: length of the state vector.
- ``initial_state(x0, t0=0.0)``: the spring at rest at ``x0`` on its loading envelope.
- ``force(x, state, t=0.0) -> (F, new_state)``: force [N] at displacement ``x`` [m] and time
  ``t`` [s] reached from ``state``; ``state`` is not modified.
- ``simulate(x, t=None) -> F``: the whole history, starting from ``initial_state(x[0])``.

Rate-independent laws ignore ``t``.
"""

from __future__ import annotations

import numpy as np

from ..errors import ExleafError


class ForceLaw:
    """Base class: shared input checks and the generic ``simulate`` loop."""

    state_size: int = 0
    name: str = "law"

    def initial_state(self, x0: float, t0: float = 0.0) -> np.ndarray:
        raise NotImplementedError

    def force(self, x: float, state: np.ndarray, t: float = 0.0):
        raise NotImplementedError

    def simulate(self, x, t=None) -> np.ndarray:
        """Force history [N] for a displacement history ``x`` [m] at times ``t`` [s]."""
        x, t = check_history(x, t)
        state = self.initial_state(x[0], t[0])
        out = np.empty_like(x)
        for i in range(len(x)):
            out[i], state = self.force(x[i], state, t[i])
        return out


def check_history(x, t=None):
    """Validate a displacement history and its times; default times are 0, 1, 2, ... s."""
    x = np.ascontiguousarray(x, dtype=float)
    if x.ndim != 1 or x.size == 0:
        raise ExleafError("displacement history must be a non-empty 1-D array")
    if not np.all(np.isfinite(x)):
        raise ExleafError("displacement history contains NaN or infinite values")
    if t is None:
        t = np.arange(x.size, dtype=float)
    else:
        t = np.ascontiguousarray(t, dtype=float)
        if t.shape != x.shape:
            raise ExleafError("time and displacement histories differ in length")
        if not np.all(np.isfinite(t)):
            raise ExleafError("time history contains NaN or infinite values")
        if x.size > 1 and np.any(np.diff(t) <= 0):
            raise ExleafError("time must increase strictly")
    return x, t


def is_force_law(obj) -> bool:
    """True if ``obj`` offers the state interface (duck typed, so user laws work too)."""
    return all(callable(getattr(obj, n, None)) for n in ("initial_state", "force")) and isinstance(getattr(obj, "state_size", None), int)
