r"""The tabulated exponential leaf-spring law of Fancher et al., and a quadratic test spring.

Source: P. S. Fancher, R. D. Ervin, C. C. MacAdam and C. B. Winkler, "Measurement and
representation of the mechanical properties of truck leaf springs", SAE paper 800905 (1980).
This is the form in which vehicle-dynamics tools (TruckSim) and the UMTRI factbook of truck
properties give a leaf spring: a *loading* and an *unloading* curve, each a monotone table of
(displacement, force), and one decay length ``β`` [m] over which the force, after a reversal,
approaches the curve of the new direction of motion.

Signs and directions (exleaf's convention: compression negative)
-----------------------------------------------------------------
Displacement ``x`` [m] and force ``F`` [N] are negative in compression.  The direction of
motion is ``d = sign(Δx)``:

- ``d = −1``: moving towards compression (the spring is being loaded): the envelope ahead is
  the **loading** table ``E_L``;
- ``d = +1``: moving towards extension (unloading): the envelope ahead is the **unloading**
  table ``E_U``.

Friction opposes the motion, so the force while loading is the more compressive one: the
loading table lies *below* the unloading table, ``E_L(x) <= E_U(x)`` at every ``x`` (in the
third quadrant ``|E_L| >= |E_U|``).  Both tables hold over the whole range they cover,
compression and extension alike (no mirror image, as in the tools that use them); beyond
the tables' common range (from the lowest knot of either to the highest) both are extended
with one slope, the mean of their end segments' slopes (:func:`kernel_tables`), so the band keeps
the width it has at that end: tables taken from a measured loop, which closes at its ends, stay
closed beyond them instead of crossing.

The two forms of the approach (``approach``)
--------------------------------------------
``"closed-form"`` (Fancher's own): from the last turning point ``(x_tp, F_tp)`` the *gap* to
the envelope ahead decays exponentially with the distance travelled,

.. math:: F(x) = E(x) + (F_{tp} - E(x_{tp}))\,e^{-|x - x_{tp}|/\beta}.

``"integrated"``: the same decay written as a first-order lag along the path,

.. math:: \frac{dF}{d|x|} = \frac{E(x) - F}{\beta},

integrated exactly between samples (``E`` is piecewise linear: on a segment of slope ``s`` the
solution is ``F = E(x) − d·s·β + (F_a − E(x_a) + d·s·β)·e^{−|x − x_a|/β}``; a step is split at
the table's knots).  The two forms agree where the envelope is flat; on a segment of slope
``s`` they differ by ``d·s·β·(1 − e^{−|x − x_tp|/β})``: the integrated force never reaches a
sloped envelope but runs ``s·β`` inside it (loading: ``E_L + s·β``; unloading: ``E_U − s·β``),
so its loop is ``2·s·β`` narrower than the tables' band.  Tables identified with one form
(:mod:`exleaf.fit.fancher`) are meant for that form.

Both forms depend on the path's turning points and the current displacement alone: the law is
rate independent, and the force at a sample does not depend on how finely the path between
reversals was sampled.

State vector: ``[x_prev, F_prev, x_tp, F_tp, d]`` (5 floats).

The module also keeps the quadratic test spring of exleaf's identification checks
(:class:`QuadraticFancher`: straight or quadratic envelopes mirrored into tension, loading
meaning away from the origin), which generates the records of :mod:`exleaf.experiments.aside`.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from ..envelope import check_increasing_points
from ..errors import ExleafError
from .base import ForceLaw, check_history

MODEL = "fancher"
#: The two forms of the exponential approach (module notes).
APPROACHES = ("closed-form", "integrated")


# -- tables --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Table:
    """One monotone force table: displacement knots [m] and forces [N], both strictly increasing.

    Piecewise linear between the knots; beyond the ends the end segments are extended (inside a
    law both tables are extended as :func:`kernel_tables` says).

    Attributes
    ----------
    displacement : tuple of float
        Knots [m], strictly increasing, at least two (any sign; compression negative).
    force : tuple of float
        Forces [N] at the knots, strictly increasing with displacement.
    name : str
        What the table is (``"loading"``, ``"unloading"``), for error messages only.
    """

    displacement: tuple
    force: tuple
    name: str = field(default="table", compare=False, repr=False)

    def __post_init__(self):
        n = self.name
        try:
            xs = tuple(float(v) for v in self.displacement)
            Fs = tuple(float(v) for v in self.force)
        except (TypeError, ValueError):
            raise ExleafError(f"{n} table needs lists of numbers 'displacement' and 'force'") from None
        if any(isinstance(v, bool) for v in tuple(self.displacement) + tuple(self.force)):
            raise ExleafError(f"{n} table needs numbers, not true/false")
        if not all(math.isfinite(v) for v in xs + Fs):
            raise ExleafError(f"{n} table holds a non-finite number")
        check_increasing_points(xs, Fs, f"{n} table")
        object.__setattr__(self, "displacement", xs)
        object.__setattr__(self, "force", Fs)

    @classmethod
    def from_dict(cls, d, name: str) -> "Table":
        """A table from ``{"displacement": [m...], "force": [N...]}``."""
        if not isinstance(d, dict) or set(d) != {"displacement", "force"}:
            raise ExleafError(f'{name} table must be an object {{"displacement": [m...], "force": [N...]}}')
        if not all(isinstance(d[key], list) for key in d):
            raise ExleafError(f"{name} table needs lists 'displacement' and 'force'")
        return cls(tuple(d["displacement"]), tuple(d["force"]), name)

    def to_dict(self) -> dict:
        return {"displacement": list(self.displacement), "force": list(self.force)}

    def arrays(self) -> tuple:
        """``(x, F, s)``: knots [m], forces [N] and the segment slopes [N/m] (one fewer)."""
        x = np.asarray(self.displacement, dtype=float)
        F = np.asarray(self.force, dtype=float)
        return x, F, np.diff(F) / np.diff(x)

    def __call__(self, x):
        """Force [N] at ``x`` [m] (scalar or array)."""
        xs, Fs, ss = self.arrays()
        out = table_values(np.atleast_1d(np.asarray(x, dtype=float)), xs, Fs, ss)
        return out if np.ndim(x) else float(out[0])


@njit(cache=True, inline="always")
def _below(xs, x, right):
    """How many knots lie below ``x`` (``right``: at or below); a bisection (tables are short)."""
    lo, hi = 0, xs.size
    while lo < hi:
        mid = (lo + hi) >> 1
        if xs[mid] < x or (right and xs[mid] == x):
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(cache=True, inline="always")
def _segment(x, xs):
    """The segment ``i`` with ``xs[i] < x <= xs[i+1]`` (the end segments extended)."""
    i = _below(xs, x, False) - 1
    if i < 0:
        return 0
    if i > xs.size - 2:
        return xs.size - 2
    return i


@njit(cache=True, inline="always")
def table_value(x, xs, Fs, ss):
    """Force [N] of the table ``(xs, Fs, ss)`` at ``x`` [m]: segment ``i`` anchored at its left knot."""
    i = _segment(x, xs)
    return Fs[i] + ss[i] * (x - xs[i])


@njit(cache=True)
def table_values(x, xs, Fs, ss):
    """:func:`table_value` over an array ``x`` [m]."""
    out = np.empty(x.size)
    for j in range(x.size):
        out[j] = table_value(x[j], xs, Fs, ss)
    return out


@njit(cache=True, inline="always")
def segment_ahead(x, d, xs):
    """The segment that motion from ``x`` in direction ``d`` runs on (at a knot: the one ahead)."""
    i = _below(xs, x, d > 0.0) - 1
    if i < 0:
        return 0
    if i > xs.size - 2:
        return xs.size - 2
    return i


@njit(cache=True)
def integrate(x_a, F_a, x_b, d, beta, xs, Fs, ss):
    """``F(x_b)`` of ``dF/d|x| = (E(x) − F)/β`` from ``F(x_a) = F_a``, moving in direction ``d``
    (``d·(x_b − x_a) >= 0``) on the table ``(xs, Fs, ss)``: exact, one segment at a time."""
    x, F = x_a, F_a
    while d * (x_b - x) > 0.0:
        i = segment_ahead(x, d, xs)
        if d > 0.0:
            end = xs[i + 1] if i < xs.size - 2 else np.inf
            y = x_b if x_b < end else end
        else:
            end = xs[i] if i > 0 else -np.inf
            y = x_b if x_b > end else end
        s = ss[i]
        E_x = Fs[i] + s * (x - xs[i])
        E_y = Fs[i] + s * (y - xs[i])
        F = E_y - d * s * beta + (F - E_x + d * s * beta) * np.exp(-abs(y - x) / beta)
        x = y
    return F


@njit(cache=True)
def fancher_step(x, s, integrated, beta, xL, FL, sL, xU, FU, sU):
    """Force [N] at ``x`` reached from the state ``s`` (changed in place; module notes)."""
    x_prev, F_prev, d = s[0], s[1], s[4]
    dx = x - x_prev
    if dx == 0.0:
        return F_prev
    dn = 1.0 if dx > 0.0 else -1.0
    if dn != d:  # a reversal: the turning point
        s[2], s[3], s[4] = x_prev, F_prev, dn
    if integrated:
        if dn < 0.0:
            F = integrate(x_prev, F_prev, x, dn, beta, xL, FL, sL)
        else:
            F = integrate(x_prev, F_prev, x, dn, beta, xU, FU, sU)
    else:
        x_tp, F_tp = s[2], s[3]
        if dn < 0.0:
            F = table_value(x, xL, FL, sL) + (F_tp - table_value(x_tp, xL, FL, sL)) * np.exp(-abs(x - x_tp) / beta)
        else:
            F = table_value(x, xU, FU, sU) + (F_tp - table_value(x_tp, xU, FU, sU)) * np.exp(-abs(x - x_tp) / beta)
    s[0], s[1] = x, F
    return F


@njit(cache=True)
def _simulate(x, s, integrated, beta, xL, FL, sL, xU, FU, sU):
    out = np.empty(x.size)
    if integrated:
        x_prev, F_prev, x_tp, F_tp, d = s[0], s[1], s[2], s[3], s[4]
        for i in range(x.size):
            xi = x[i]
            dx = xi - x_prev
            if dx != 0.0:
                dn = 1.0 if dx > 0.0 else -1.0
                if dn != d:
                    x_tp, F_tp, d = x_prev, F_prev, dn
                if d < 0.0:
                    F_prev = integrate(x_prev, F_prev, xi, d, beta, xL, FL, sL)
                else:
                    F_prev = integrate(x_prev, F_prev, xi, d, beta, xU, FU, sU)
                x_prev = xi
            out[i] = F_prev
        s[0], s[1], s[2], s[3], s[4] = x_prev, F_prev, x_tp, F_tp, d
        return out
    # the closed form, with the turning point's gap worked out once per branch (the same
    # arithmetic as fancher_step)
    x_prev, F_prev, x_tp, F_tp, d = s[0], s[1], s[2], s[3], s[4]
    if d < 0.0:
        gap = F_tp - table_value(x_tp, xL, FL, sL)
    else:
        gap = F_tp - table_value(x_tp, xU, FU, sU)
    for i in range(x.size):
        xi = x[i]
        dx = xi - x_prev
        if dx != 0.0:
            dn = 1.0 if dx > 0.0 else -1.0
            if dn != d:
                x_tp, F_tp, d = x_prev, F_prev, dn
                if d < 0.0:
                    gap = F_tp - table_value(x_tp, xL, FL, sL)
                else:
                    gap = F_tp - table_value(x_tp, xU, FU, sU)
            if d < 0.0:
                F_prev = table_value(xi, xL, FL, sL) + gap * np.exp(-abs(xi - x_tp) / beta)
            else:
                F_prev = table_value(xi, xU, FU, sU) + gap * np.exp(-abs(xi - x_tp) / beta)
            x_prev = xi
        out[i] = F_prev
    s[0], s[1], s[2], s[3], s[4] = x_prev, F_prev, x_tp, F_tp, d
    return out


#: How far beyond the tables' range [m] :func:`kernel_tables` puts the knot that starts the
#: common extension slope (not a kink: the extension runs on beyond it with the same slope).
_FAR = 1.0


def kernel_tables(loading: "Table", unloading: "Table") -> tuple:
    """``(xL, FL, sL, xU, FU, sU)``: the two tables as the kernels take them, extended beyond
    their common range ``[x_lo, x_hi]`` with one slope per end (module notes; :func:`kernel_arrays`)."""
    return kernel_arrays(
        np.asarray(loading.displacement, dtype=float),
        np.asarray(loading.force, dtype=float),
        np.asarray(unloading.displacement, dtype=float),
        np.asarray(unloading.force, dtype=float),
    )


def kernel_arrays(xL, FL, xU, FU) -> tuple:
    """:func:`kernel_tables` of knot arrays (checked tables; the identification's fast path).

    Each table gets knots at ``x_lo`` and ``x_hi`` (its own end segment extended up to there,
    where it has no knot) and one more ``_FAR`` beyond each, so that its first and last segments
    have the common slope: the mean of the two tables' end slopes at ``x_lo`` and ``x_hi``.
    """
    x_lo, x_hi = min(xL[0], xU[0]), max(xL[-1], xU[-1])
    m_lo = 0.5 * ((FL[1] - FL[0]) / (xL[1] - xL[0]) + (FU[1] - FU[0]) / (xU[1] - xU[0]))
    m_hi = 0.5 * ((FL[-1] - FL[-2]) / (xL[-1] - xL[-2]) + (FU[-1] - FU[-2]) / (xU[-1] - xU[-2]))
    out = []
    for xs, Fs in ((xL, FL), (xU, FU)):
        if xs[0] > x_lo:
            s0 = (Fs[1] - Fs[0]) / (xs[1] - xs[0])
            xs, Fs = np.insert(xs, 0, x_lo), np.insert(Fs, 0, Fs[0] + s0 * (x_lo - xs[0]))
        if xs[-1] < x_hi:
            s1 = (Fs[-1] - Fs[-2]) / (xs[-1] - xs[-2])
            xs, Fs = np.append(xs, x_hi), np.append(Fs, Fs[-1] + s1 * (x_hi - xs[-1]))
        x = np.concatenate(([x_lo - _FAR], xs, [x_hi + _FAR]))
        F = np.concatenate(([Fs[0] - m_lo * _FAR], Fs, [Fs[-1] + m_hi * _FAR]))
        s = np.diff(F) / np.diff(x)
        s[0], s[-1] = m_lo, m_hi  # exactly (not rounded through the far knots)
        out += [x, F, s]
    return tuple(out)


# -- parameters ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class FancherParams:
    """Parameters of the tabulated exponential law (:class:`Fancher`; Fancher et al., SAE 800905).

    Attributes
    ----------
    loading : Table
        Force [N] against displacement [m] while moving towards compression (``d = −1``).
    unloading : Table
        Force while moving towards extension (``d = +1``); not below the loading table anywhere.
    beta : float
        Decay length [m] of the approach to the envelope ahead, > 0.
    approach : {"closed-form", "integrated"}
        Fancher's closed form from the turning point, or the same decay integrated along the
        path (module notes).
    source : str
        Where the numbers come from.
    """

    loading: Table
    unloading: Table
    beta: float
    approach: str = "closed-form"
    source: str = ""

    def __post_init__(self):
        if not (isinstance(self.loading, Table) and isinstance(self.unloading, Table)):
            raise ExleafError("a Fancher law needs a loading and an unloading Table")
        if isinstance(self.beta, bool) or not isinstance(self.beta, (int, float)) or not math.isfinite(self.beta):
            raise ExleafError(f"beta must be a finite number [m], got {self.beta!r}")
        if not self.beta > 0.0:
            raise ExleafError(f"beta must be positive, got {self.beta} m")
        object.__setattr__(self, "beta", float(self.beta))
        if self.approach not in APPROACHES:
            raise ExleafError(f"unknown approach {self.approach!r}; known: {', '.join(APPROACHES)}")
        # the difference of two piecewise-linear tables is linear between the union of their
        # knots, and beyond their common range the law extends them parallel (kernel_tables):
        # checking the knots covers every x
        L, U = self.loading, self.unloading
        knots = sorted(set(L.displacement) | set(U.displacement))
        for x in knots:
            if L(x) > U(x):
                raise ExleafError(
                    f"loading table above the unloading table at x = {x:g} m ({L(x):g} N vs "
                    f"{U(x):g} N): moving towards compression (loading) the force must be the lower "
                    "one (compression negative)"
                )
        if not any(L(x) < U(x) for x in knots):
            raise ExleafError("loading and unloading tables coincide: a Fancher law needs a band")

    @classmethod
    def from_dict(cls, d: dict) -> "FancherParams":
        """Parameters from the dictionary :meth:`to_dict` writes (a ``fit`` report is ignored)."""
        if not isinstance(d, dict) or d.get("model") != MODEL:
            raise ExleafError(f"not Fancher parameters (model {d.get('model') if isinstance(d, dict) else d!r})")
        unknown = sorted(set(d) - {"model", "tables", "beta", "approach", "source", "fit"})
        if unknown:
            raise ExleafError(f"unknown parameter key(s) for model 'fancher': {', '.join(unknown)}")
        missing = [k for k in ("tables", "beta") if k not in d]
        if missing:
            raise ExleafError(f"Fancher parameters lack {', '.join(missing)}")
        tables = d["tables"]
        if not isinstance(tables, dict) or set(tables) != {"loading", "unloading"}:
            raise ExleafError('tables must be an object {"loading": {...}, "unloading": {...}}')
        return cls(
            Table.from_dict(tables["loading"], "loading"),
            Table.from_dict(tables["unloading"], "unloading"),
            d["beta"],
            str(d.get("approach", "closed-form")),
            str(d.get("source", "")),
        )

    def to_dict(self) -> dict:
        """The parameter file's object: ``model``, ``approach``, ``beta``, ``tables``, ``source``."""
        return {
            "model": MODEL,
            "approach": self.approach,
            "beta": self.beta,
            "tables": {"loading": self.loading.to_dict(), "unloading": self.unloading.to_dict()},
            "source": self.source,
        }

    def to_json(self, extra: dict | None = None) -> str:
        """The parameters as a JSON text, with optional extra keys (e.g. a fit report)."""
        d = self.to_dict()
        if extra:
            d.update(extra)
        return json.dumps(d, indent=2) + "\n"


class Fancher(ForceLaw):
    """The tabulated exponential leaf-spring law (Fancher et al., SAE 800905; module notes).

    Rate independent; ``simulate`` is a compiled (numba) loop.

    Parameters
    ----------
    params : FancherParams

    Examples
    --------
    Straight tables 2 kN apart, a reversal from the loading table: the closed form's gap to the
    unloading table decays by ``e`` over one decay length.

    >>> import math
    >>> load = Table((-0.1, 0.0), (-1.02e5, -1.0e3), "loading")
    >>> unload = Table((-0.1, 0.0), (-1.0e5, 1.0e3), "unloading")
    >>> law = Fancher(FancherParams(load, unload, beta=0.004))
    >>> F = law.simulate([-0.05, -0.06, -0.06 + 0.004])
    >>> gap = unload(-0.056) - F[-1]
    >>> abs(gap - (unload(-0.06) - load(-0.06)) * math.exp(-1)) < 1e-6
    True
    """

    state_size = 5
    name = MODEL

    def __init__(self, params: FancherParams):
        if not isinstance(params, FancherParams):
            raise ExleafError("a Fancher law needs FancherParams")
        self.params = params
        xL, FL, sL, xU, FU, sU = kernel_tables(params.loading, params.unloading)
        #: the numba kernels' law arguments: integrated?, β and the two tables' (x, F, s)
        self.kernel_args = (params.approach == "integrated", params.beta, xL, FL, sL, xU, FU, sU)

    @property
    def integrated(self) -> bool:
        return self.params.approach == "integrated"

    def envelopes(self, x):
        """``(E_L(x), E_U(x))`` [N], the loading and unloading tables at ``x`` [m] (extended
        beyond their range as the law extends them)."""
        x1 = np.atleast_1d(np.asarray(x, dtype=float))
        _, _, xL, FL, sL, xU, FU, sU = self.kernel_args
        lo, hi = table_values(x1, xL, FL, sL), table_values(x1, xU, FU, sU)
        return (lo, hi) if np.ndim(x) else (float(lo[0]), float(hi[0]))

    def initial_state(self, x0: float, t0: float = 0.0) -> np.ndarray:
        """At rest at ``x0`` on the loading table, as if just loaded there (``d = −1``)."""
        x0 = float(x0)
        F0 = self.envelopes(x0)[0]
        return np.array([x0, F0, x0, F0, -1.0])

    def force(self, x: float, state, t: float = 0.0):
        new = np.array(state, dtype=float)
        F = fancher_step(float(x), new, *self.kernel_args)
        return float(F), new

    def simulate(self, x, t=None, state=None) -> np.ndarray:
        """Force history [N]; compiled loop, from ``state`` or the initial state at ``x[0]``."""
        x, _ = check_history(x, t)
        s0 = self.initial_state(x[0]) if state is None else np.array(state, dtype=float)
        return _simulate(x, s0, *self.kernel_args)


# -- the quadratic test spring -------------------------------------------------------------------
@dataclass(frozen=True)
class QuadraticFancherParams:
    """Parameters of :class:`QuadraticFancher`, the test spring of the identification checks.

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
def _quadratic_envelope(x, loading, k_L, k_UL, c_L, c_UL):
    if loading:
        return k_L * x + c_L * x * abs(x)
    return k_UL * x + c_UL * x * abs(x)


@njit(cache=True)
def _quadratic_simulate(x, state, k_L, k_UL, c_L, c_UL, beta):
    out = np.empty(x.size)
    x_prev, F_prev, x_tp, F_tp, d = state[0], state[1], state[2], state[3], state[4]
    for i in range(x.size):
        dx = x[i] - x_prev
        if dx != 0.0:
            dn = 1.0 if dx > 0.0 else -1.0
            if dn != d:
                x_tp, F_tp, d = x_prev, F_prev, dn
            loading = d * x_tp > 0.0 or x_tp == 0.0
            e_tp = _quadratic_envelope(x_tp, loading, k_L, k_UL, c_L, c_UL)
            e_x = _quadratic_envelope(x[i], loading, k_L, k_UL, c_L, c_UL)
            F_prev = e_x + (F_tp - e_tp) * np.exp(-abs(x[i] - x_tp) / beta)
        out[i] = F_prev
        x_prev = x[i]
    state[0], state[1], state[2], state[3], state[4] = x_prev, F_prev, x_tp, F_tp, d
    return out


class QuadraticFancher(ForceLaw):
    """Test spring with Fancher's exponential transitions on straight or quadratic envelopes
    (``E = k·x + c·x·|x|``, mirrored into tension; loading means away from the origin).

    Not a model kind of the registry: it generates the records of springs that are not EPLS
    (:mod:`exleaf.experiments.aside`).  State vector: ``[x_prev, F_prev, x_tp, F_tp, d]``.

    Parameters
    ----------
    params : QuadraticFancherParams
    """

    state_size = 5
    name = "fancher-quadratic"

    def __init__(self, params: QuadraticFancherParams):
        self.params = params
        p = params
        self._args = (p.k_L, p.k_UL, p.c_L, p.c_UL, p.beta)

    def initial_state(self, x0: float, t0: float = 0.0) -> np.ndarray:
        x0 = float(x0)
        F0 = float(_quadratic_envelope(x0, True, *self._args[:4]))
        return np.array([x0, F0, x0, F0, 1.0 if x0 > 0 else -1.0])

    def force(self, x: float, state, t: float = 0.0):
        new = np.array(state, dtype=float)
        F = _quadratic_simulate(np.array([float(x)]), new, *self._args)[0]
        return float(F), new

    def simulate(self, x, t=None) -> np.ndarray:
        x, _ = check_history(x, t)
        return _quadratic_simulate(x, self.initial_state(x[0]), *self._args)
