"""The reduced forward pass of a one-hidden-layer network and the windows that stand for it.

What the compiled network connector (:mod:`exleaf.exudyn.network_connector`) evaluates:
:class:`NetworkAlgebra` holds the constants of the reduced forward pass, numba kernels fit a
window's polynomial and find where its stiffness changes, and :func:`symbolic_force` writes
the expression that Exudyn evaluates.

Why the forward pass is short
-----------------------------
The network has one tansig hidden layer; its inputs are ``x``, ``x − x_tp`` and ``F_tp``,
scaled by ``s_i = α_i·u_i + β_i``.  Within a branch ``x_tp`` and ``F_tp`` are constants, so the
hidden neuron ``j`` sees ``z_j = a_j·x + B_j`` with a constant slope
``a_j = W_j0·α_0 + W_j1·α_1`` and a branch constant ``B_j = e_j + p_j·x_tp + q_j·F_tp``
(``e_j = b_j + Σ_i W_ji·β_i``, ``p_j = −W_j1·α_1``, ``q_j = W_j2·α_2``).  The anchored output
``F_tp + net(x, x − x_tp, F_tp) − net(x_tp, 0, F_tp)`` is then

    F(x) = C + Σ_j g_j·tanh(a_j·x + B_j),    C = F_tp − Σ_j g_j·tanh(a_j·x_tp + B_j),

with ``g_j`` the output weights in newtons, clipped into the force band.  ``B_j`` and ``C``
change only at turning points: they are published then, one named Real each (a named
symbolic Vector would be one name, but indexing one of more than 7 entries aborts the
process).  Per neuron that expression costs a product, two sums, a ``tanh`` and a read, and
Exudyn evaluates it about 2.2 times per step (Newton's residuals, Jacobians).

Windows: a polynomial where the network would be evaluated
----------------------------------------------------------
Along a branch ``F`` is an analytic function of ``x`` alone, so over a short stretch a
polynomial of degree :data:`WINDOW_DEGREE` in ``x − m`` stands for it to any accuracy wanted.
The post-step function fits one ahead of the branch's extreme ``x_ext`` (from the point
``x_ext − d·tol`` behind it where a reversal would begin) by Chebyshev interpolation at 13
points of the branch force, in numba, and publishes its coefficients, middle ``m`` and end; the
window is as wide as the Chebyshev coefficients above the degree, which bound the truncation
error, allow for :data:`WINDOW_TOLERANCE` (1e-12) of the largest training force: a thousandth of
the 1e-9 to which the connector must equal the core network (in the bench vehicle the widths
come out at 0.3-0.9 mm, median 0.5 mm, of the spring's 80 mm).  The expression is then

    F(x) = reversed branch                 if d·(x − x_ext) < −tol,
           Σ_k P_k·(x − m)^k               if d·x < d·(window end),
           the network, clipped            otherwise,

so that the network itself (and its reversed branch, as before) is evaluated only in the rare
evaluations outside the window: Exudyn's ``IfThenElse`` evaluates one side only.  The clip is
folded into the polynomial when the band is known to cut in all through the window or
nowhere in it (each sample farther from both bounds than the branch's curvature bound could
come back between two samples); otherwise the expression clips the polynomial.  Where no
polynomial fits after a dozen halvings of the width (the connector's), the window is marked empty
and the network is evaluated over that stretch.  About 50 nodes and no ``tanh`` per evaluation
whatever the number of neurons, for a fit (about 10 µs) every 160 steps in the bench vehicle.
"""

from __future__ import annotations

import exudyn as exu
import numpy as np
from numba import njit

from ..laws.network import TurningPointNetwork, horner

#: Degree of the polynomial that stands for the branch force inside a window.
WINDOW_DEGREE = 6
#: Largest error of that polynomial, relative to the largest force of the network's training
#: range: a thousandth of the 1e-9 to which the connector must equal the core network.
WINDOW_TOLERANCE = 1e-12
#: ``cos(π·i·k/N)`` for the N + 1 = 13 Chebyshev-Lobatto points at which the branch is sampled
#: to fit and check a window.
_LOBATTO_COSINES = np.cos(np.pi * np.outer(np.arange(13), np.arange(13)) / 12)


def hidden_layer(net):
    """``(W, b, v, b_out, alpha, beta)`` of a one-hidden-layer MLP, with the input scaling ``α·u + β``."""
    n_in, n_hidden, _ = net.sizes
    theta = net.theta
    W = theta[: n_in * n_hidden].reshape(n_hidden, n_in)
    b = theta[n_in * n_hidden : n_in * n_hidden + n_hidden]
    v = theta[n_in * n_hidden + n_hidden : n_in * n_hidden + 2 * n_hidden]
    span = net.input_max - net.input_min
    return W, b, v, float(theta[-1]), 2.0 / span, -2.0 * net.input_min / span - 1.0


class NetworkAlgebra:
    """The constants of the reduced forward pass (see the module docstring), as arrays.

    Attributes
    ----------
    a, e, p, q, g : numpy.ndarray
        Per hidden neuron: slope in ``x`` [1/m], the branch constant's offset [-] and its
        coefficients of ``x_tp`` [1/m] and ``F_tp`` [1/N], output weight [N].
    lower, upper : numpy.ndarray or None
        Force band coefficients (``numpy.polyval`` order).
    tol : float
        Reversal tolerance [m].
    span : float
        Training range of the deflection [m].
    window_tolerance : float
        Largest error [N] of a window's polynomial (:data:`WINDOW_TOLERANCE` of the largest force
        of the training range).
    """

    def __init__(self, law: TurningPointNetwork):
        net = law.net
        W, b, v, _, alpha, beta = hidden_layer(net)
        self.a = W[:, 0] * alpha[0] + W[:, 1] * alpha[1]
        self.e = b + W @ beta
        self.p = -W[:, 1] * alpha[1]
        self.q = W[:, 2] * alpha[2]
        self.g = 0.5 * v * (net.output_max - net.output_min)
        band = law.force_band
        self.lower = None if band is None else band.lower
        self.upper = None if band is None else band.upper
        self.tol = law.reversal_tolerance
        self.span = float(net.input_max[0] - net.input_min[0])
        self.window_tolerance = WINDOW_TOLERANCE * max(abs(net.output_min), abs(net.output_max))
        no_band = np.empty(0)
        lower, upper = (no_band, no_band) if band is None else (band.lower, band.upper)
        # max |tanh''| = 4/(3·sqrt(3)) bounds the branch force's curvature
        curvature = 4.0 / (3.0 * np.sqrt(3.0)) * float(np.sum(np.abs(self.g) * self.a**2))
        self._kernel_args = (self.window_tolerance, self.a, self.g, curvature, lower, upper, _LOBATTO_COSINES)

    def window(self, x0: float, x1: float, degree: int, B, C: float):
        """``(fits, P, m, clipped)``: the branch force on ``[x0, x1]`` as a polynomial in
        ``x − m`` (:func:`_fit_window`)."""
        tol, a, g, curvature, lower, upper, cosines = self._kernel_args
        return _fit_window(float(x0), float(x1), degree, tol, a, B, float(C), g, curvature, lower, upper, cosines)

    def branch(self, x_tp: float, F_tp: float):
        """``(B, C)`` of the branch through ``(x_tp, F_tp)``."""
        B = self.e + self.p * x_tp + self.q * F_tp
        return B, F_tp - float(np.dot(self.g, np.tanh(self.a * x_tp + B)))

    def force(self, x: float, B, C: float) -> float:
        """Branch force [N] at ``x`` [m], clipped into the band."""
        _, a, g, _, lower, upper, _ = self._kernel_args
        return _branch_force(float(x), a, B, float(C), g, lower, upper)


@njit(cache=True)
def _neuron_sum(x, a, B, C, g):
    """The branch's unclipped force [N] at ``x``: ``C + Σ g_j·tanh(a_j·x + B_j)``."""
    F = C
    for j in range(a.size):
        F += g[j] * np.tanh(a[j] * x + B[j])
    return F


@njit(cache=True)
def _branch_force(x, a, B, C, g, lower, upper):
    """Branch force [N] at ``x`` (:meth:`NetworkAlgebra.force`)."""
    F = _neuron_sum(x, a, B, C, g)
    if lower.size:
        F = min(max(F, horner(lower, x)), horner(upper, x))
    return F


@njit(cache=True)
def polynomial_slope(P, u):
    """Slope of ``Σ_k P_k·u^k`` at ``u``."""
    k = 0.0
    for n in range(P.size - 1, 0, -1):
        k = k * u + n * P[n]
    return k


@njit(cache=True)
def stiffness_changes(P, m, x, d, end, k_ref, rel, points):
    """``(changes, k_ref)``: where along the window, from ``x`` to its end (``end = d·x_end``),
    the slope of its polynomial ``Σ_k P_k·(x − m)^k`` has changed by more than ``rel`` since
    the last such point (from ``k_ref`` at the start), checked at ``points`` points, as ``d·x``
    from the farthest to the nearest; and the slope at the last of them."""
    step = (end - d * x) / points
    changes = np.empty(points)
    n = 0
    for i in range(1, points + 1):
        k = polynomial_slope(P, x + d * step * i - m)
        if abs(k - k_ref) > rel * abs(k_ref):
            changes[n] = d * x + step * i
            n += 1
            k_ref = k
    return changes[:n][::-1].copy(), k_ref


@njit(cache=True)
def _curvature_bound(coeffs, R):
    """A bound of ``|p''(x)|`` for ``|x| <= R``, ``p`` with ``numpy.polyval``-ordered ``coeffs``."""
    n = coeffs.size - 1
    bound = 0.0
    for i in range(coeffs.size):
        k = n - i
        if k >= 2:
            bound += k * (k - 1) * abs(coeffs[i]) * R ** (k - 2)
    return bound


@njit(cache=True)
def _fit_window(x0, x1, degree, tol, a, B, C, g, curvature, lower, upper, cosines):
    """Polynomial ``Σ_k P_k·(x − m)^k`` (``m`` the window's middle) of the clipped branch force on
    ``[x0, x1]`` (either order), or of the unclipped one where the band may cut in.

    The branch force is sampled at the ``N + 1`` Chebyshev-Lobatto points (``cosines[i, k] =
    cos(π·i·k/N)``, :data:`_LOBATTO_COSINES`); the
    Chebyshev coefficients above ``degree`` bound the error of the truncated series (they
    decay geometrically for the smooth functions fitted here).  Clipped: at every point the
    force is farther from both bounds than a smooth function with the branch's curvature
    (``curvature`` bounds that of the unclipped force) could come back between two points, and
    on the same side of them everywhere, so the clip is the same all through the window.

    Returns
    -------
    (fits, P, m, clipped) : (bool, numpy.ndarray, float, bool)
        ``fits``: the error is below ``tol`` [N]; ``clipped``: ``P`` is the clipped force
        (otherwise the expression still has to clip).
    """
    N = cosines.shape[0] - 1
    m = 0.5 * (x0 + x1)
    h = 0.5 * abs(x1 - x0)
    banded = lower.size > 0
    margin = 0.0
    if banded:
        R = max(abs(x0), abs(x1))
        spacing = h * np.pi / N  # the widest gap between two Chebyshev-Lobatto points
        margin = (curvature + _curvature_bound(lower, R) + _curvature_bound(upper, R)) * spacing * spacing / 8.0
    unclipped = np.empty(N + 1)
    clipped = np.empty(N + 1)
    side = -2  # of the band, the same at every point: 0 inside, 1 lower, 2 upper
    for i in range(N + 1):
        x = m + h * cosines[i, 1]
        F = _neuron_sum(x, a, B, C, g)
        unclipped[i] = F
        clipped[i] = F
        if banded:
            lo, hi = horner(lower, x), horner(upper, x)
            if F - lo > margin and hi - F > margin:
                here = 0
            elif lo - F > margin and hi - lo > margin:
                here = 1
                clipped[i] = lo
            elif F - hi > margin or lo - hi > margin:
                here = 2
                clipped[i] = hi
            else:
                here = -1
            side = here if side == -2 or side == here else -1
    clip_known = not banded or side >= 0
    y = clipped if clip_known else unclipped
    # Chebyshev coefficients of the interpolant (a type-I discrete cosine transform)
    c = np.empty(N + 1)
    for k in range(N + 1):
        s = 0.5 * (y[0] + y[N] * (-1.0) ** k)
        for i in range(1, N):
            s += y[i] * cosines[i, k]
        c[k] = 2.0 * s / N
    c[0] *= 0.5
    c[N] *= 0.5
    tail = 0.0
    for k in range(degree + 1, N + 1):
        tail += abs(c[k])
    # the truncated series as powers of t = (x − m)/h, then of x − m
    P = np.zeros(degree + 1)
    T_prev = np.zeros(degree + 1)
    T = np.zeros(degree + 1)
    T_prev[0] = 1.0
    P[0] = c[0]
    if degree >= 1:
        T[1] = 1.0
        P[1] += c[1]
    for k in range(2, degree + 1):
        T_next = -T_prev
        for i in range(1, k + 1):
            T_next[i] += 2.0 * T[i - 1]
        for i in range(k + 1):
            P[i] += c[k] * T_next[i]
        T_prev = T
        T = T_next
    scale = 1.0
    for k in range(1, degree + 1):
        scale /= h
        P[k] *= scale
    return tail <= tol, P, m, clip_known


def symbolic_force(algebra: NetworkAlgebra, x_ext, d, B, C, window):
    """A function of symbolic ``x`` recording one step of the law from the published state.

    ``x_ext``, ``d``, ``C`` and the entries of ``B`` are named symbolic Reals; ``window`` is
    ``(P, m, end, clip)``: the named Reals of the window's polynomial coefficients ``P_k``, its
    middle ``m`` [m], its end ``d·x`` [m] and whether the expression must clip (1) or not (0).
    """
    esym = exu.symbolic
    A = algebra
    a, e, p, q, g = (A.a.tolist(), A.e.tolist(), A.p.tolist(), A.q.tolist(), A.g.tolist())
    P, m, end, must_clip = window

    def polyval(coeffs, x):
        y = coeffs[0] * x + coeffs[1]  # the band has degree >= 1 (training gives 2)
        for c in coeffs[2:]:
            y = y * x + c
        return y

    def clip(F, x):
        if A.lower is None:
            return F
        return esym.min(esym.max(F, polyval(A.lower.tolist(), x)), polyval(A.upper.tolist(), x))

    def hidden_sum(x, Bs):
        s = g[0] * esym.tanh(a[0] * x + Bs[0])
        for j in range(1, len(a)):
            s = s + g[j] * esym.tanh(a[j] * x + Bs[j])
        return s

    def current(x):
        return clip(C + hidden_sum(x, B), x)

    def windowed(x):
        # Horner in x − m; no shared subexpressions in Exudyn, so x − m is written out each time
        F = P[-1]
        for coefficient in reversed(P[:-1]):
            F = F * (x - m) + coefficient
        return F if A.lower is None else esym.IfThenElse(must_clip, clip(F, x), F)  # 1 or 0

    def reversed_at(x):
        # the branch leaving (x_ext, F(x_ext)): NetworkAlgebra.branch written out
        F_ext = current(x_ext)
        B_new = [e[j] + p[j] * x_ext + q[j] * F_ext for j in range(len(a))]
        C_new = F_ext - hidden_sum(x_ext, B_new)
        return clip(C_new + hidden_sum(x, B_new), x)

    def force(x):
        on_branch = esym.IfThenElse(d * x < end, windowed(x), current(x))
        return esym.IfThenElse(d * (x - x_ext) < -A.tol, reversed_at(x), on_branch)

    return force
