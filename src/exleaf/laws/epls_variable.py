r"""EPLS with a loaded length that changes continuously as the spring deflects.

The proposal of ``docs/model_decisions.md`` ("Continuous loaded length"), to be tested against the high-fidelity
leaf-stack rig, not a fact.  On curved hangers the spans ``a(x)``, ``b(x)`` follow the seat
deflection ``x`` (:mod:`exleaf.geometry.hanger`).  For a beam whose spans depend on its deflection the
secant relation ``F = k(a, b)·x`` holds at each configuration, so with the stiffness ratio of
the spring's layout law (:mod:`exleaf.geometry.layout_law`; Eq. 3.8 by default)::

    s(x) = k(a(x), b(x)) / k(layout_ref)

(``layout_ref`` the layout at which the EPLS parameters hold) the layered-beam envelopes become::

    F = s(x)·k_L·x   (loading)        F = s(x)·k_UL·x   (unloading)

and the solid-beam branch after a turning point moves as ``ΔF = k·Δ(s·x)``.  Every line of EPLS
is thus the same line in the variable

    ξ(x) = s(x)·x

and the law is exactly :class:`exleaf.laws.epls.EPLS` applied to ``ξ``: the same envelopes,
turning points, frictional yield (``F_y = f_y·F_tp`` unloading, ``F_tp/f_y`` loading) and the
same transition, for both formulations.  Since ``ξ`` is a function of ``x`` alone, the law is
rate independent like EPLS.  With fixed spans ``s ≡ 1`` and it *is* EPLS.

The mapping must keep the order of displacements (``dξ/dx = s + x·s' > 0``): a turning point in
``x`` must be one in ``ξ``.  It always does for a spring that stiffens as it is compressed on
convex hangers; a geometry for which it fails is refused with an :class:`ExleafError` as soon
as a step reverses ``ξ`` against ``x``.

State vector (6 floats): EPLS's five in the variable ``ξ``, ``[ξ_prev, F_prev, ξ_tp, F_tp, d]``,
followed by ``x_prev`` [m] for the order check.
"""

from __future__ import annotations

import numpy as np

from ..errors import ExleafError
from ..geometry.layout_law import LayoutLaw
from ..geometry.loaded_length import stiffness_ratio
from ..params import EPLSParams, Layout
from .base import ForceLaw, check_history
from .epls import EPLS, State
from .epls import STATE_SIZE as _EPLS_STATE_SIZE

#: Deflections [m] over which :meth:`EPLSVariable.ratio_polynomial` fits ``s(x)`` by default:
#: a vehicle spring's whole stroke, from 250 mm of compression to 100 mm of extension.
XI_RANGE = (-0.25, 0.10)
#: Position of ``x_prev`` [m] in the state, after EPLS's five entries in ``ξ``.
RAW_X_PREV = _EPLS_STATE_SIZE
STATE_SIZE = _EPLS_STATE_SIZE + 1


class EPLSVariable(ForceLaw):
    """EPLS in the variable ``ξ = s(x)·x``: continuous loaded length (either formulation).

    Parameters
    ----------
    params : EPLSParams
        Stiffnesses [N/m] and yield fraction identified at ``params.layout``.
    spans : object with ``spans(x) -> (a, b)``, or callable ``x -> (a, b)``
        Spans [m] as functions of the seat deflection [m], vectorised over numpy arrays
        (e.g. :class:`exleaf.geometry.hanger.HangerGeometry`).
    layout_ref : Layout, optional
        Layout of the reference stiffness; default ``params.layout``.
    law : LayoutLaw, optional
        Law of the stiffness ratio ``k(a, b)``; default Eq. 3.8.

    Examples
    --------
    Spans that do not change give plain EPLS:

    >>> from exleaf.params import EPLSParams, Layout
    >>> p = EPLSParams("elastic-linear", k=3e6, k_L=1e6, k_UL=0.8e6, layout=Layout(0.5, 0.5))
    >>> law = EPLSVariable(p, lambda x: (0.5 + 0 * x, 0.5 + 0 * x))
    >>> s = law.initial_state(0.0)
    >>> F, s = law.force(-0.010, s)
    >>> round(F)
    -10000

    Spans that shrink by 1 % per 10 mm of compression stiffen the envelope:

    >>> law = EPLSVariable(p, lambda x: (0.5 * (1 + x), 0.5 * (1 + x)))
    >>> F, s = law.force(-0.010, law.initial_state(0.0))
    >>> round(F)                 # k_L·x·(L/L_ref)·(ab_ref/ab)² = -10000 / 0.99**3
    -10306
    """

    state_size = STATE_SIZE

    def __init__(self, params: EPLSParams, spans, layout_ref: Layout | None = None, law: LayoutLaw | None = None):
        if not isinstance(params, EPLSParams):
            raise ExleafError("EPLSVariable needs EPLSParams")
        fn = getattr(spans, "spans", spans)
        if not callable(fn):
            raise ExleafError("spans must be a HangerGeometry-like object or a callable x -> (a, b)")
        self.params = params
        self.layout_ref = params.layout if layout_ref is None else layout_ref
        if not isinstance(self.layout_ref, Layout):
            raise ExleafError("layout_ref must be a Layout")
        self.law = LayoutLaw() if law is None else law
        if not isinstance(self.law, LayoutLaw):
            raise ExleafError("law must be a LayoutLaw")
        self._spans = fn
        # a geometry may say where its spans hold (``valid_range`` [m], None: everywhere); the
        # compiled connector's polynomial is fitted there
        self.valid_range = getattr(spans, "deflection_range", None)
        self.fit_range = tuple(XI_RANGE if self.valid_range is None else self.valid_range)
        self._polynomials = {}
        self._epls = EPLS(params)
        self.name = f"{params.model} (continuous loaded length)"

    @property
    def epls(self) -> EPLS:
        """The EPLS law that this law applies to ``ξ`` (the compiled connector's expression)."""
        return self._epls

    # mapping -------------------------------------------------------------------------------
    def ratio(self, x):
        """``s(x)``, the layout law's ratio at the spans of deflection ``x`` [m] (scalar or array)."""
        x = np.asarray(x, dtype=float)
        a, b = self._spans(x)
        if x.ndim == 0:
            a, b = float(a), float(b)
            if not (a > 0 and b > 0):
                raise ExleafError("loaded length: a span became zero or negative (contact crossed the seat)")
            if self.law.kind == "eq3.8":
                return stiffness_ratio(a, b, self.layout_ref)
            return float(self.law.ratio(a, b, self.layout_ref))
        return self.law.ratio(a, b, self.layout_ref)

    def xi(self, x):
        """The EPLS variable ``ξ = s(x)·x`` [m]."""
        return self.ratio(x) * np.asarray(x, dtype=float)

    def ratio_polynomial(self, x_range=None, tol: float = 1e-10, max_degree: int = 24):
        """``s(x)`` as a polynomial over ``x_range`` [m], for a compiled expression.

        ``x_range`` defaults to :attr:`fit_range`: the spans' ``deflection_range`` where the
        geometry has one (an eye and shackle: up to where the main leaf is flat), else
        :data:`XI_RANGE`.

        A Chebyshev fit at Chebyshev points of growing degree, until the power-basis form in
        ``u = (x − centre)/half_width`` reproduces ``s`` on a fine grid to ``tol`` (absolute;
        ``s`` is near 1).

        Returns
        -------
        (centre, half_width, coefficients)
            [m], [m] and the coefficients of ``s`` in ``u``, highest power first (Horner order).

        Raises
        ------
        ExleafError
            ``s`` cannot be fitted to ``tol`` over the range (a geometry with kinks).
        """
        lo, hi = (float(v) for v in (self.fit_range if x_range is None else x_range))
        key = (lo, hi, float(tol), int(max_degree))
        if key not in self._polynomials:  # each compiled connector of the law asks again
            self._polynomials[key] = self._fit_ratio(lo, hi, tol, max_degree)
        return self._polynomials[key]

    def _fit_ratio(self, lo, hi, tol, max_degree):
        from numpy.polynomial import chebyshev

        centre, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
        check = np.linspace(-1.0, 1.0, 4001)
        s_check = self.ratio(centre + half * check)
        for degree in range(2, max_degree + 1):
            nodes = np.cos(np.pi * (np.arange(degree + 1) + 0.5) / (degree + 1))
            coefficients = chebyshev.cheb2poly(chebyshev.chebfit(nodes, self.ratio(centre + half * nodes), degree))
            horner = coefficients[::-1]
            if np.max(np.abs(np.polyval(horner, check) - s_check)) <= tol:
                return centre, half, tuple(float(c) for c in horner)
        raise ExleafError(
            f"the stiffness ratio s(x) of this loaded length cannot be fitted to {tol:g} by a "
            f"polynomial of degree {max_degree} over {lo:g} .. {hi:g} m (compiled connector)"
        )

    def envelopes(self, x):
        """Loading and unloading envelopes [N] at ``ξ(x)``: ``(s·k_L·x, s·k_UL·x)`` for the seed's lines."""
        return self._epls.envelopes(self.xi(x))

    # state interface ------------------------------------------------------------------------
    def initial_state(self, x0: float, t0: float = 0.0) -> np.ndarray:
        x0 = float(x0)
        return np.append(self._epls.initial_state(float(self.xi(x0))), x0)

    def force(self, x: float, state, t: float = 0.0):
        x = float(x)
        state = np.asarray(state, dtype=float)
        xi = float(self.xi(x))
        if (xi - state[State.X_PREV]) * (x - state[RAW_X_PREV]) < 0.0:
            raise ExleafError(f"loaded length changes too fast at x = {x:.6g} m: s(x)·x no longer follows x")
        F, new = self._epls.force(xi, state[:RAW_X_PREV])
        return F, np.append(new, x)

    def simulate(self, x, t=None, state=None) -> np.ndarray:
        """Force history [N] for displacements ``x`` [m]; compiled EPLS loop on ``ξ(x)``."""
        x, _ = check_history(x, t)
        xi = self.xi(x)
        if state is None:
            s0 = self.initial_state(x[0])
        else:
            s0 = np.asarray(state, dtype=float)
            if s0.shape != (STATE_SIZE,):
                raise ExleafError(f"state must have {STATE_SIZE} entries")
        xi_all = np.concatenate(([s0[State.X_PREV]], xi))
        x_all = np.concatenate(([s0[RAW_X_PREV]], x))
        if np.any(np.diff(xi_all) * np.diff(x_all) < 0.0):
            i = int(np.argmax(np.diff(xi_all) * np.diff(x_all) < 0.0))
            raise ExleafError(f"loaded length changes too fast at x = {x[i]:.6g} m: s(x)·x no longer follows x")
        return self._epls.simulate(xi, state=s0[:RAW_X_PREV])
