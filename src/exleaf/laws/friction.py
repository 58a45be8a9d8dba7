r"""Exudyn's native friction spring as a force law: a linear spring beside a Jenkins element.

This is the law that Exudyn's ``ObjectConnectorCoordinateSpringDamperExt`` computes with its
bristle friction model (``frictionProportionalZone = 0``, no damping, no viscous friction, no
limit stops), written for a displacement-driven path so that it can be identified, simulated
and compared like any other exleaf law.  :mod:`exleaf.exudyn.friction_connector` puts Exudyn's
own connector between two markers for this law.

The law
-------
With displacement ``x`` [m] (compression negative), the force [N] is

.. math:: F = k\,(x - x_\mathrm{off}) + f,

a linear spring of stiffness ``k`` [N/m] and offset ``x_off`` [m], plus the friction force
``f`` of a Jenkins element: a *sticking spring* of stiffness ``k_s`` [N/m] in series with a
Coulomb slider of friction force ``F_f`` [N].  While the slider sticks, ``f`` follows the
sticking spring, ``f = k_s·(x − x_stick)``; when ``|f|`` would exceed ``F_f`` the slider slips and
``f = ±F_f``, the sign of the motion, the sticking position moving along with ``x``.  After a
reversal the slider sticks again, at the force it slipped with.

Over one step from ``x_prev`` to ``x`` (monotone in between, as a sampled path is read) this is
exactly the return map

.. math:: f = \mathrm{clip}\bigl(f_\mathrm{prev} + k_s\,(x - x_\mathrm{prev}),\ -F_f,\ F_f\bigr),

so the law is rate independent and the force at a sample does not depend on how finely the path
between reversals is sampled.  A symmetric cycle of amplitude ``A > F_f/k_s`` about any centre
encloses the loop area ``4·F_f·(A − F_f/k_s)`` (a parallelogram of height ``2·F_f`` and width
``2·(A − F_f/k_s)``).

The native connector's data node holds the friction mode (0 sticking, else the slip force with
its sign) and the last sticking position; exleaf's state is the equivalent pair
``[x_prev, f]`` (2 floats; :func:`native_state` and :func:`law_state` convert between them).
The spring starts at rest on its loading branch: as if just moved towards compression, the
slider at the end of its sticking range, ``f = −F_f``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..errors import ExleafError
from .base import ForceLaw, check_history

MODEL = "exudyn-friction"
#: The parameters in the order of :meth:`FrictionParams.vector` (and the fit's report).
FIELDS = ("stiffness", "offset", "friction_force", "sticking_stiffness")


@dataclass(frozen=True)
class FrictionParams:
    """Parameters of :class:`ExudynFriction`, named after the native connector's.

    Attributes
    ----------
    stiffness : float
        Linear spring stiffness ``k`` [N/m], positive (``stiffness``).
    offset : float
        Displacement ``x_off`` [m] at which the linear spring is free (``offset``); any finite
        number.
    friction_force : float
        Coulomb friction force ``F_f`` [N] of the slider, positive (``dynamicFrictionForce``).
    sticking_stiffness : float
        Stiffness ``k_s`` [N/m] of the sticking (bristle) spring, positive
        (``stickingStiffness``).
    source : str
        Where the numbers come from.
    """

    stiffness: float
    offset: float
    friction_force: float
    sticking_stiffness: float
    source: str = ""

    def __post_init__(self):
        for name in FIELDS:
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ExleafError(f"{name} must be a finite number, got {v!r}")
            if name != "offset" and not v > 0.0:
                unit = "N" if name == "friction_force" else "N/m"
                raise ExleafError(f"{name} must be positive, got {v} {unit}")
            object.__setattr__(self, name, float(v))
        if not isinstance(self.source, str):
            raise ExleafError("source must be a string")

    @property
    def stick_range(self) -> float:
        """Displacement [m] the sticking spring takes from ``−F_f`` to ``+F_f``: ``2·F_f/k_s``."""
        return 2.0 * self.friction_force / self.sticking_stiffness

    def vector(self) -> np.ndarray:
        """``[k, x_off, F_f, k_s]`` (the order of :data:`FIELDS`)."""
        return np.array([getattr(self, n) for n in FIELDS])

    @classmethod
    def from_dict(cls, d: dict) -> "FrictionParams":
        """Parameters from the dictionary :meth:`to_dict` writes (a ``fit`` report is ignored)."""
        if not isinstance(d, dict) or d.get("model") != MODEL:
            raise ExleafError(f"not {MODEL} parameters (model {d.get('model') if isinstance(d, dict) else d!r})")
        unknown = sorted(set(d) - {"model", "source", "fit", *FIELDS})
        if unknown:
            raise ExleafError(f"unknown parameter key(s) for model {MODEL!r}: {', '.join(unknown)}")
        missing = [n for n in FIELDS if n not in d]
        if missing:
            raise ExleafError(f"{MODEL} parameters lack {', '.join(missing)}")
        return cls(*(d[n] for n in FIELDS), source=str(d.get("source", "")))

    def to_dict(self) -> dict:
        """The parameter file's object: ``model``, the four parameters, ``source``."""
        return {"model": MODEL, **{n: getattr(self, n) for n in FIELDS}, "source": self.source}

    def to_json(self, extra: dict | None = None) -> str:
        """The parameters as a JSON text, with optional extra keys (e.g. a fit report)."""
        d = self.to_dict()
        if extra:
            d.update(extra)
        return json.dumps(d, indent=2) + "\n"


@njit(cache=True, inline="always")
def friction_step(x, x_prev, f_prev, friction_force, sticking_stiffness):
    """Friction force [N] at ``x`` [m] from ``(x_prev, f_prev)``: the Jenkins return map."""
    f = f_prev + sticking_stiffness * (x - x_prev)
    if f > friction_force:
        return friction_force
    if f < -friction_force:
        return -friction_force
    return f


@njit(cache=True)
def _simulate(x, x_prev, f_prev, k, x_off, F_f, k_s):
    out = np.empty(x.size)
    for i in range(x.size):
        f_prev = friction_step(x[i], x_prev, f_prev, F_f, k_s)
        x_prev = x[i]
        out[i] = k * (x_prev - x_off) + f_prev
    return out


@njit(cache=True)
def friction_history(x, f0, F_f, k_s):
    """Friction force history [N] along ``x`` [m] from ``f0`` at ``x[0]`` (the fit's kernel)."""
    out = np.empty(x.size)
    f = f0
    x_prev = x[0]
    for i in range(x.size):
        f = friction_step(x[i], x_prev, f, F_f, k_s)
        x_prev = x[i]
        out[i] = f
    return out


def native_state(state, friction_force: float, sticking_stiffness: float, offset: float = 0.0) -> list:
    """The native connector's data coordinates for the law state ``[x_prev, f]``.

    Always the sticking mode (0) with the sticking position that gives ``f`` at ``x_prev``:
    ``x_stick = x_prev − f/k_s`` (plus ``offset``, the connector's coordinate at zero
    deflection); the third coordinate is the unused limit-stop state.
    """
    x_prev, f = float(state[0]), float(state[1])
    return [0.0, offset + x_prev - f / sticking_stiffness, 0.0]


def law_state(data, x: float, friction_force: float, sticking_stiffness: float, offset: float = 0.0) -> np.ndarray:
    """The law state ``[x, f]`` at deflection ``x`` [m] from the native connector's data coordinates
    ``[mode, x_stick, limit state]`` (``offset``: the connector's coordinate at zero deflection)."""
    mode, x_stick = float(data[0]), float(data[1])
    if mode != 0.0:
        f = math.copysign(friction_force, mode)
    else:
        f = sticking_stiffness * (x + offset - x_stick)
    return np.array([float(x), f])


class ExudynFriction(ForceLaw):
    """A linear spring beside a Jenkins friction element, as Exudyn's native connector computes it
    (module notes).

    Rate independent; ``simulate`` is a compiled (numba) loop.  State vector: ``[x_prev, f]``, the
    last displacement [m] and the friction force there [N].

    Parameters
    ----------
    params : FrictionParams

    Examples
    --------
    Load to -20 mm (slipping), then back by 1 mm: the slider sticks, and the friction force
    changes by ``k_s·1 mm`` from ``−F_f``.

    >>> law = ExudynFriction(FrictionParams(stiffness=1.0e5, offset=0.0, friction_force=500.0,
    ...                                     sticking_stiffness=1.0e6))
    >>> F = law.simulate([0.0, -0.02, -0.019])
    >>> [round(float(v), 6) for v in F]
    [-500.0, -2500.0, -1400.0]
    """

    state_size = 2
    name = MODEL

    def __init__(self, params: FrictionParams):
        if not isinstance(params, FrictionParams):
            raise ExleafError(f"an {MODEL} law needs FrictionParams")
        self.params = params
        p = params
        #: the numba kernel's law arguments ``(k, x_off, F_f, k_s)``
        self.kernel_args = (p.stiffness, p.offset, p.friction_force, p.sticking_stiffness)

    def initial_state(self, x0: float, t0: float = 0.0) -> np.ndarray:
        """At rest at ``x0`` on the loading branch: ``f = −F_f`` (module notes)."""
        return np.array([float(x0), -self.params.friction_force])

    def force(self, x: float, state, t: float = 0.0):
        p = self.params
        x = float(x)
        f = float(friction_step(x, float(state[0]), float(state[1]), p.friction_force, p.sticking_stiffness))
        return p.stiffness * (x - p.offset) + f, np.array([x, f])

    def simulate(self, x, t=None, state=None) -> np.ndarray:
        """Force history [N]; compiled loop, from ``state`` or the initial state at ``x[0]``."""
        x, _ = check_history(x, t)
        s0 = self.initial_state(x[0]) if state is None else np.asarray(state, dtype=float)
        return _simulate(x, float(s0[0]), float(s0[1]), *self.kernel_args)


__all__ = ["MODEL", "ExudynFriction", "FrictionParams", "friction_history", "friction_step", "law_state", "native_state"]
