r"""An extended Masing law bounded by the EPLS band: one reversal curve with return-point memory.

Why this law
------------
With the chassis free on its own mass the leaf spring works in small cycles (1-4 mm) around
the static load, and there EPLS, identified on the outer loop, misses the leaf stack by about
13 % NRMSE of the seat force even when it is driven by the leaf stack's own deflection
(study 05; ``benchmarks/leafstack_free_chassis.py``).  Two things of the stack's small cycles
are beyond EPLS:

- *The reversal curve.*  After a reversal the stack is stiffer than EPLS's solid beam for a
  fraction of a millimetre (about 5.5 MN/m against k = 2.7 MN/m) and then softer (about
  1.8 MN/m), the same shape wherever in the band the reversal happens.  EPLS's branch is a
  straight solid line to the yield force ``f_y·F_tp`` and a transition whose size is the gap to
  the envelope, so a small cycle's shape depends on where it starts.
- *Return-point memory.*  A minor loop that returns to the turning point where it began
  carries on along the branch it interrupted (Madelung's rule, as a stack of friction contacts
  behaves); EPLS remembers only the last turning point.

The law
-------
The band is the EPLS band (its loading and unloading envelopes, :mod:`exleaf.envelope`); the
force never leaves it.  After a turning point ``(x_tp, F_tp)`` the force follows the reversal
curve ``F = F_tp + d·R(u)``, ``u = d·(x − x_tp) ≥ 0`` the distance travelled in the direction
of motion ``d = ±1``, with

.. math:: R(u) = A\,(1 - e^{-u/\lambda}) + A_2\,(1 - e^{-u/\lambda_2}) + B\,u

(``A`` the reversal force [N], ``λ`` its length [m], ``A_2`` and ``λ_2`` a second, slower
part, ``B`` the reversal stiffness [N/m]): the initial stiffness is ``A/λ + A_2/λ_2 + B``,
falling to ``B``.  The second part lets the curve bend over two lengths: the stack's
sub-millimetre stiffening after a reversal and its softening over the next centimetres,
which one exponential and a line must trade against each other (``A_2 = 0`` is the
one-length curve).  ``R`` is the same after every reversal; a branch that reaches the envelope
ahead follows it.

What kind of law this is
------------------------
Masing's rule (G. Masing, "Eigenspannungen und Verfestigung beim Messing", Proc. 2nd
International Congress of Applied Mechanics, Zürich, 1926) builds every branch from the virgin
(first-loading) curve ``f`` doubled: after a reversal ``F − F_tp = 2·f((x − x_tp)/2)``.  This
law keeps the part of that rule that makes every branch one curve, but not the virgin curve:
its first loading follows the EPLS loading envelope, not the curve ``R(2x)/2`` that Masing's
rule would take from the reversal curve (for the vehicle's multi-leaf file,
``data/params/multileaf_masing.json``, −6850 N at −10 mm where ``R(2x)/2`` gives −9973 N), and
its branches are cut off by the band's envelopes.  It is an *extended Masing law bounded by the
EPLS band*: the extended Masing rules (R. Pyke, "Nonlinear soil models for irregular cyclic
loadings", J. Geotech. Eng. Div. ASCE 105(GT6):715–726, 1979; P. Jayakumar, "Modeling and
identification in structural dynamics", PhD thesis, California Institute of Technology, 1987)
add to Masing's branch rule the memory rules below: a branch that returns to an earlier
turning point continues the branch interrupted there (return-point memory, closure), and a
branch that reaches the outer curve forgets what lay inside it (wiping out; here the outer
curve is the EPLS band).  Memory, wiping out and closure hold exactly; the branch curve and the
first loading are not related by Masing's factor of two.

Memory: the turning points form a stack.  When the motion passes the turning point at which
the current branch's predecessor was interrupted (``d·(x − x_{n−1}) ≥ 0``), the minor loop is
closed: its two turning points are dropped and the force continues along the older branch.
Because every branch has the same ``R``, the closing branch arrives at that turning point's
force exactly (the closure of the extended Masing rules), so the force is continuous there.  Reaching the envelope
wipes the memory out (the envelope is the band's edge: nothing inside is remembered beyond
it).  The stack keeps ``depth`` entries; a deeper nesting forgets its oldest loop, and until
the force next reaches the envelope no loop closes onto the envelope entry (the forgotten loop
would have closed elsewhere: closing there would make the force jump).

The force is a function of the path's turning points alone: the law is rate independent.

State vector (``3 + 3·depth`` floats): ``[x_prev, F_prev, n, (x_i, F_i, d_i) for i < depth]``,
``n`` the entries in use.  Entry 0 is the envelope branch (``x_0`` is 1 while a forgotten loop
bars closing onto it, else 0; ``F_0`` unused); entry ``n − 1`` is the current branch's turning
point, ``d_i`` the direction of the branch leaving it.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..envelope import curve_value
from ..errors import ExleafError
from ..params import EPLSParams, params_from_dict, params_to_json
from .base import ForceLaw, check_history
from .epls import EPLS

MODEL = "masing"
#: Default depth of the turning-point stack (the envelope entry included).
DEPTH = 9


@dataclass(frozen=True)
class MasingParams:
    """Parameters of :class:`Masing`.

    Attributes
    ----------
    band : EPLSParams
        The EPLS whose loading and unloading envelopes bound the force (its ``k``, yield
        fraction and transition are not used).
    reversal_force : float
        ``A`` [N], the force the fast part of the reversal curve adds (>= 0).
    reversal_length : float
        ``λ`` [m], the length over which it is added (> 0).
    reversal_stiffness : float
        ``B`` [N/m], the reversal curve's slope after the exponential parts (>= 0).
    depth : int
        Turning points remembered, the envelope entry included (>= 3, odd: an envelope entry
        and pairs of turning points).
    source : str
        Where the numbers come from.
    slow_force : float
        ``A_2`` [N], the force the second, slower exponential part adds (>= 0; 0: none).
    slow_length : float
        ``λ_2`` [m], its length (> 0).
    """

    band: EPLSParams
    reversal_force: float
    reversal_length: float
    reversal_stiffness: float
    depth: int = DEPTH
    source: str = ""
    slow_force: float = 0.0
    slow_length: float = 0.01

    def __post_init__(self):
        if not isinstance(self.band, EPLSParams):
            raise ExleafError("the Masing law's band must be EPLS parameters")
        if self.band.lift_off:
            raise ExleafError("the Masing law does not model lift-off; give a band without lift_off")
        A, lam, B = self.reversal_force, self.reversal_length, self.reversal_stiffness
        A2, lam2 = self.slow_force, self.slow_length
        if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in (A, lam, B, A2, lam2)):
            raise ExleafError("reversal_force, reversal_length, reversal_stiffness, slow_force and slow_length must be finite numbers")
        if A < 0 or lam <= 0 or B < 0 or A2 < 0 or lam2 <= 0 or A / lam + A2 / lam2 + B <= 0:
            raise ExleafError(
                f"the reversal curve needs reversal_force, slow_force, reversal_stiffness >= 0, "
                f"reversal_length, slow_length > 0 and a positive initial slope; got A = {A} N, "
                f"length = {lam} m, A_2 = {A2} N, length {lam2} m, B = {B} N/m"
            )
        if not (isinstance(self.depth, int) and self.depth >= 3 and self.depth % 2 == 1):
            raise ExleafError(f"depth must be an odd integer >= 3, got {self.depth!r}")

    def to_json(self) -> str:
        """The parameters as a JSON text (``model: "masing"``, the band as an EPLS parameter set)."""
        return (
            json.dumps(
                {
                    "model": MODEL,
                    "reversal_force": self.reversal_force,
                    "reversal_length": self.reversal_length,
                    "reversal_stiffness": self.reversal_stiffness,
                    "slow_force": self.slow_force,
                    "slow_length": self.slow_length,
                    "depth": self.depth,
                    "source": self.source,
                    "band": json.loads(params_to_json(self.band)),
                },
                indent=2,
            )
            + "\n"
        )

    @classmethod
    def from_dict(cls, d: dict) -> "MasingParams":
        """Parameters from the dictionary :meth:`to_json` writes."""
        if d.get("model") != MODEL:
            raise ExleafError(f"not Masing parameters (model {d.get('model')!r})")
        missing = [k for k in ("band", "reversal_force", "reversal_length", "reversal_stiffness") if k not in d]
        if missing:
            raise ExleafError(f"Masing parameters lack {', '.join(missing)}")
        return cls(
            params_from_dict(d["band"]),
            float(d["reversal_force"]),
            float(d["reversal_length"]),
            float(d["reversal_stiffness"]),
            int(d.get("depth", DEPTH)),
            str(d.get("source", "")),
            float(d.get("slow_force", 0.0)),
            float(d.get("slow_length", 0.01)),
        )


@njit(cache=True)
def branch_force(x, x_tp, F_tp, d, A, lam, A2, lam2, B):
    """The force [N] at ``x`` of the branch leaving the turning point ``(x_tp, F_tp)`` in direction
    ``d``: ``F_tp + d·R(u)``, ``u = d·(x − x_tp)`` (module notes)."""
    u = d * (x - x_tp)
    return F_tp + d * (A * (1.0 - np.exp(-u / lam)) + A2 * (1.0 - np.exp(-u / lam2)) + B * u)


@njit(cache=True)
def push_turning_point(s, n, x_tp, F_tp, d):
    """Push the turning point ``(x_tp, F_tp)`` with the direction ``d`` of the branch leaving it
    onto the stack of the state ``s`` (``n`` entries in use; changed in place); a full stack first
    forgets its oldest loop and bars closing onto the envelope entry.  Returns the entries in use."""
    if n == (s.size - 3) // 3:
        for j in range(3 + 3, s.size - 6):
            s[j] = s[j + 6]
        n -= 2
        s[3] = 1.0
    s[3 + 3 * n], s[4 + 3 * n], s[5 + 3 * n] = x_tp, F_tp, d
    return n + 1


@njit(cache=True)
def masing_step(x, s, A, lam, A2, lam2, B, xL, FL, sL, xU, FU, sU):
    """The force at ``x`` reached from state ``s``, and the new state (a copy)."""
    new = s.copy()
    x_prev, F_prev, n = s[0], s[1], int(s[2])
    dx = x - x_prev
    if dx == 0.0:
        return F_prev, new
    d = 1.0 if dx > 0.0 else -1.0
    if d != s[3 + 3 * (n - 1) + 2]:  # a reversal: push the turning point
        n = push_turning_point(new, n, x_prev, F_prev, d)
    while n >= 3 and not (n == 3 and new[3] != 0.0) and d * (x - new[3 + 3 * (n - 2)]) >= 0.0:
        n -= 2  # a minor loop closed
    e1 = curve_value(x, xL, FL, sL)
    e2 = curve_value(x, xU, FU, sU)
    lo, hi = min(e1, e2), max(e1, e2)
    if n == 1:  # the envelope ahead
        F = lo if d < 0.0 else hi
        new[3], new[5] = 0.0, d
    else:
        i = 3 + 3 * (n - 1)
        F = branch_force(x, new[i], new[i + 1], d, A, lam, A2, lam2, B)
        if F <= lo or F >= hi:  # on the envelope: the memory is wiped out
            F = lo if F <= lo else hi
            n = 1
            new[3], new[5] = 0.0, d
    new[0], new[1], new[2] = x, F, n
    return F, new


@njit(cache=True)
def _simulate(x, s, A, lam, A2, lam2, B, xL, FL, sL, xU, FU, sU):
    out = np.empty(x.size)
    for i in range(x.size):
        out[i], s = masing_step(x[i], s, A, lam, A2, lam2, B, xL, FL, sL, xU, FU, sU)
    return out


class Masing(ForceLaw):
    """Extended Masing law bounded by the EPLS band: one reversal curve, return-point memory (module notes).

    Parameters
    ----------
    params : MasingParams

    Examples
    --------
    A minor loop inside the band closes on its first turning point and the force carries on
    along the branch it interrupted:

    >>> from exleaf.params import EPLSParams
    >>> band = EPLSParams("elastic-linear", k=3e6, k_L=1e6, k_UL=0.8e6)
    >>> law = Masing(MasingParams(band, reversal_force=500.0, reversal_length=2e-4, reversal_stiffness=2e6))
    >>> s = law.initial_state(-0.010)
    >>> F1, s = law.force(-0.009, s)          # unloading from the loading envelope
    >>> F2, s = law.force(-0.0095, s)         # reloading: a minor loop
    >>> F3, s = law.force(-0.009, s)          # back at its turning point: the same force
    >>> abs(float(F3 - F1)) < 1e-9
    True
    >>> F4, s = law.force(-0.0085, s)         # and on along the unloading branch
    >>> F5 = law.simulate([-0.010, -0.0085])[-1]
    >>> abs(float(F4 - F5)) < 1e-9
    True
    """

    def __init__(self, params: MasingParams):
        self.params = params
        self.name = MODEL
        self.state_size = 3 + 3 * params.depth
        c = EPLS(params.band).constants
        #: the numba kernels' law arguments: A, λ, A2, λ2, B and the two envelopes' constants
        self.kernel_args = (
            float(params.reversal_force),
            float(params.reversal_length),
            float(params.slow_force),
            float(params.slow_length),
            float(params.reversal_stiffness),
            c.xL,
            c.FL,
            c.sL,
            c.xU,
            c.FU,
            c.sU,
        )

    def initial_state(self, x0: float, t0: float = 0.0) -> np.ndarray:
        """At rest at ``x0`` on the loading envelope, moving further from the origin."""
        x0 = float(x0)
        xL, FL, sL = self.kernel_args[5:8]
        s = np.zeros(self.state_size)
        s[0], s[1], s[2] = x0, curve_value(x0, xL, FL, sL), 1.0
        s[5] = 1.0 if x0 > 0.0 else -1.0
        return s

    def force(self, x: float, state, t: float = 0.0):
        return masing_step(float(x), np.asarray(state, dtype=float), *self.kernel_args)

    def simulate(self, x, t=None, state=None) -> np.ndarray:
        """Force history [N]; compiled loop, from ``state`` or the initial state at ``x[0]``."""
        x, _ = check_history(x, t)
        s0 = self.initial_state(x[0]) if state is None else np.asarray(state, dtype=float)
        return _simulate(x, s0, *self.kernel_args)
