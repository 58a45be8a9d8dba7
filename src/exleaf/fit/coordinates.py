r"""The unconstrained coordinates θ that the least-squares refinement works in.

Every θ within the bounds is a valid :class:`~exleaf.params.EPLSParams`, so the optimiser never
meets a refused parameter set:

- straight envelopes (the seed's lines): ``log k_L``, ``logit(k_UL/k_L)``, ``log(k/k_L − 1)``;
- curved envelopes: ``log k``; per segment ``j`` of the knot table (the last segment runs to
  the origin) the loading slope as a fraction of ``k``, ``logit(s_L,j / k)``, so the loading
  curve is monotone and flatter than ``k``; per knot the band's gap ``g_j = F_UL,j − F_L,j > 0``
  as a fraction of its admissible interval, filled from the origin outwards
  (:func:`unloading_forces`): the unloading curve is then monotone, flatter than ``k``, inside
  the loading one at every knot, and its outermost segment no steeper than the loading one,
  as :class:`~exleaf.envelope.Envelope` requires;
- elastic-nonlinear: ``logit f_y`` (none when the yield fraction is fixed, ``fixed_yield``); an
  exponential transition also ``log(transition length)`` (none when the length is fixed,
  ``fixed_length``).

The bounds keep the sigmoids away from 0 and 1; a parameter whose coordinate ends within
:data:`BOUND_MARGIN` of a bound is *at a bound* (the record pushed it to a limit of the model).
"""

from __future__ import annotations

import numpy as np

from ..analysis.transforms import expit, logit
from ..envelope import Curve, Envelope
from ..params import EPLSParams

#: distance from a bound [θ units] within which a coordinate counts as at the bound
BOUND_MARGIN = 0.05

_FRACTION = 9.0  # logit bound of a stiffness ratio: 1.2e-4 .. 0.99988
_SOLID = 7.0  # log bound of k/k_L − 1: k from 1.0009 k_L to 1100 k_L
_YIELD = 7.0  # logit bound of the yield fraction: 0.0009 .. 0.9991

#: the shortest transition length, as a fraction of the record's displacement span (the lower
#: bound of its coordinate; the longest is the span)
SHORTEST_LENGTH = 1e-4


def knots_over(x, count: int) -> np.ndarray:
    """``count`` knot displacements [m] spread evenly over the compression part of ``x``.

    The deepest knot is the record's most compressed sample; the shallowest lies at the least
    compressed one if that is in compression, else at ``x_min / count``.
    """
    x_min = float(np.min(x))
    x_hi = float(np.max(x))
    if x_hi >= 0.0:
        x_hi = x_min / count
    return np.linspace(x_min, x_hi, count)


def gap_interval(j, g_next, knots, F_L, k):
    """Admissible gap ``(lo, hi)`` [N] at knot ``j`` given the gap ``g_next`` at knot ``j + 1``.

    ``F_UL,j = F_L,j + g_j`` must lie below ``F_UL,j+1`` (monotone), above the solid-beam slope
    from it (``k`` steeper than the segment) and, on the outermost segment, keep the unloading
    slope at most the loading one (``g_0 ≥ g_1``).
    """
    h = knots[j + 1] - knots[j]
    rise = F_L[j + 1] - F_L[j]
    lo = g_next if j == 0 else max(0.0, g_next + rise - k * h)
    return lo, g_next + rise


def unloading_forces(knots, F_L, k, fractions) -> np.ndarray:
    """Unloading knot forces [N] from the gap ``fractions`` in (0, 1) (module docstring)."""
    m = knots.size
    g = np.empty(m)
    g[-1] = fractions[-1] * -F_L[-1]  # F_UL at the shallowest knot between F_L and 0
    for j in range(m - 2, -1, -1):
        lo, hi = gap_interval(j, g[j + 1], knots, F_L, k)
        g[j] = lo + fractions[j] * (hi - lo)
    return F_L + g


def gap_fractions(knots, F_L, F_UL, k) -> np.ndarray:
    """The inverse of :func:`unloading_forces`, clipped into (0, 1)."""
    m = knots.size
    g = np.asarray(F_UL, dtype=float) - F_L
    f = np.empty(m)
    f[-1] = g[-1] / -F_L[-1]
    for j in range(m - 2, -1, -1):
        lo, hi = gap_interval(j, g[j + 1], knots, F_L, k)
        f[j] = (g[j] - lo) / (hi - lo)
    return np.clip(f, 1e-4, 1 - 1e-4)


def curve_forces(knots, slopes) -> np.ndarray:
    """Knot forces [N] of the piecewise-linear curve with segment ``slopes`` [N/m] (the last
    segment runs from the shallowest knot to the origin)."""
    F = np.empty(knots.size)
    F[-1] = slopes[-1] * knots[-1]
    for j in range(knots.size - 2, -1, -1):
        F[j] = F[j + 1] + slopes[j] * (knots[j] - knots[j + 1])
    return F


class Coordinates:
    """θ of one identification problem (module docstring).

    Parameters
    ----------
    model : {"elastic-linear", "elastic-nonlinear"}
    envelope : {"line", "curve"}
    transition : {"linear", "exponential"}
    knots : array_like, optional
        Knot displacements [m] of the curved envelopes (increasing, negative).
    span : float
        Displacement span of the record [m]: the transition length lies in
        ``[SHORTEST_LENGTH, 1]·span``.
    fixed_yield : float, optional
        Elastic-nonlinear: a yield fraction in (0, 1] that is held, not fitted.
    fixed_length : float, optional
        Exponential transition: a transition length [m] that is held, not fitted.
    """

    def __init__(self, model, envelope="line", transition="linear", knots=None, span=1.0, fixed_yield=None, fixed_length=None):
        self.model, self.envelope, self.transition = model, envelope, transition
        self.fixed_yield = None if fixed_yield is None else float(fixed_yield)
        self.fixed_length = None if fixed_length is None else float(fixed_length)
        self.knots = None if knots is None else np.asarray(knots, dtype=float)
        self.span = float(span)
        if envelope == "line":
            names = ["k_L", "k_UL/k_L", "k/k_L"]
            lo, hi = [-np.inf, -_FRACTION, -_SOLID], [np.inf, _FRACTION, _SOLID]
        else:
            m = self.knots.size
            names = ["k"] + [f"envelope.loading.slope[{j}]" for j in range(m)] + [f"envelope.unloading.gap[{j}]" for j in range(m)]
            lo = [-np.inf] + [-_FRACTION] * (2 * m)
            hi = [np.inf] + [_FRACTION] * (2 * m)
        if model == "elastic-nonlinear":
            if self.fixed_yield is None:
                names.append("yield_fraction")
                lo.append(-_YIELD)
                hi.append(_YIELD)
            if transition == "exponential" and self.fixed_length is None:
                names.append("transition_length")
                lo.append(np.log(SHORTEST_LENGTH * self.span))
                hi.append(np.log(self.span))
        self.names = names
        self.lower, self.upper = np.array(lo), np.array(hi)

    # -- θ <-> values -------------------------------------------------------------------------
    def values(self, theta) -> dict:
        """Physical values of ``theta``: ``k`` [N/m]; ``k_L``, ``k_UL`` [N/m] (line) or
        ``loading``, ``unloading`` knot forces [N] (curve); ``yield_fraction``;
        ``transition_length`` [m]."""
        th = np.asarray(theta, dtype=float)
        if self.envelope == "line":
            k_L = np.exp(th[0])
            v = {"k_L": k_L, "k_UL": expit(th[1]) * k_L, "k": k_L * (1.0 + np.exp(th[2]))}
            i = 3
        else:
            m = self.knots.size
            k = np.exp(th[0])
            F_L = curve_forces(self.knots, k * expit(th[1 : 1 + m]))
            v = {"k": k, "loading": F_L, "unloading": unloading_forces(self.knots, F_L, k, expit(th[1 + m : 1 + 2 * m]))}
            i = 1 + 2 * m
        if self.model == "elastic-nonlinear":
            if self.fixed_yield is None:
                v["yield_fraction"] = expit(th[i])
                i += 1
            else:
                v["yield_fraction"] = self.fixed_yield
            if self.transition == "exponential":
                v["transition_length"] = np.exp(th[i]) if self.fixed_length is None else self.fixed_length
        return v

    def theta(self, values) -> np.ndarray:
        """θ of ``values`` (as :meth:`values` returns them; a curve may also start from the
        lines ``k_L``, ``k_UL``), clipped inside the bounds."""
        if self.envelope == "line":
            th = [np.log(values["k_L"]), logit(values["k_UL"] / values["k_L"]), np.log(values["k"] / values["k_L"] - 1.0)]
        else:
            k = values["k"]
            if "loading" in values:
                F_L, F_UL = np.asarray(values["loading"]), np.asarray(values["unloading"])
            else:
                F_L, F_UL = values["k_L"] * self.knots, values["k_UL"] * self.knots
            s_L = self._slopes(F_L)
            th = [np.log(k), *logit(np.clip(s_L / k, 1e-4, 1 - 1e-4)), *logit(gap_fractions(self.knots, F_L, F_UL, k))]
        if self.model == "elastic-nonlinear":
            if self.fixed_yield is None:
                th.append(logit(min(values["yield_fraction"], 1 - 1e-12)))
            if self.transition == "exponential" and self.fixed_length is None:
                th.append(np.log(values["transition_length"]))
        th = np.array(th, dtype=float)
        inside = 1e-6 * np.maximum(1.0, np.abs(th))
        return np.clip(th, self.lower + inside, self.upper - inside)

    def values_of(self, params) -> dict:
        """The values of the parameter set ``params`` as :meth:`theta` takes them (its envelopes
        of this problem's kind; the held yield fraction or length as they are)."""
        if self.envelope == "line":
            v = {"k": params.k, "k_L": params.k_L, "k_UL": params.k_UL}
        else:
            e = params.envelope
            v = {"k": params.k, "loading": np.array(e.loading.force), "unloading": np.array(e.unloading.force)}
        if self.model == "elastic-nonlinear":
            v["yield_fraction"] = params.yield_fraction
            if self.transition == "exponential":
                v["transition_length"] = params.transition_length
        return v

    def _slopes(self, forces) -> np.ndarray:
        xs = np.append(self.knots, 0.0)
        Fs = np.append(forces, 0.0)
        return np.diff(Fs) / np.diff(xs)

    def params(self, theta, layout, source="") -> EPLSParams:
        """The parameter set of ``theta``."""
        v = self.values(theta)
        extra = {}
        if self.envelope == "line":
            extra.update(k_L=float(v["k_L"]), k_UL=float(v["k_UL"]))
        else:
            xs = tuple(float(x) for x in self.knots)
            extra["envelope"] = Envelope(
                Curve(xs, tuple(float(F) for F in v["loading"]), "envelope.loading"),
                Curve(xs, tuple(float(F) for F in v["unloading"]), "envelope.unloading"),
            )
        if self.model == "elastic-nonlinear":
            extra["yield_fraction"] = float(v["yield_fraction"])
            if self.transition == "exponential":
                extra.update(transition="exponential", transition_length=float(v["transition_length"]))
        return EPLSParams(self.model, k=float(v["k"]), layout=layout, source=source, **extra)

    # -- what the report shows -----------------------------------------------------------------
    def reported(self, theta) -> dict:
        """Flat ``{name: value}`` of the parameters a fit report lists (SI)."""
        v = self.values(theta)
        out = {"k": float(v["k"])}
        if self.envelope == "line":
            out.update(k_L=float(v["k_L"]), k_UL=float(v["k_UL"]))
        else:
            for c in ("loading", "unloading"):
                out.update({f"envelope.{c}.force[{j}]": float(F) for j, F in enumerate(v[c])})
        for name in ("yield_fraction", "transition_length"):
            if name in v:
                out[name] = float(v[name])
        return out

    def at_bound(self, theta) -> list[str]:
        """Names of the reported parameters whose coordinate sits on a bound."""
        th = np.asarray(theta, dtype=float)
        hit = (th - self.lower < BOUND_MARGIN) | (self.upper - th < BOUND_MARGIN)
        names = []
        for name, h in zip(self.names, hit):
            if not h:
                continue
            if name == "k_UL/k_L":
                name = "k_UL"
            elif name == "k/k_L":
                name = "k"
            elif "[" in name:  # a segment slope or a gap limits the force at its knot
                name = name.replace(".slope[", ".force[").replace(".gap[", ".force[")
            names.append(name)
        return names
