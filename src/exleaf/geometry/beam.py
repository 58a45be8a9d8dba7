r"""Beam theory of a leaf stack: bending stiffness along the spring, end-slope gains, nip.

The seat-loaded beams of :mod:`exleaf.geometry.hanger` (pinned seat: simply supported, point
load at the seat; clamped seat: two cantilevers from the clamp's ends to the hangers) with a
bending stiffness ``EI(s)`` that varies with the distance ``s`` [m] from the seat, integrated
numerically (:func:`beam_gains`); the stack's ``EI(s)`` with its leaves sliding freely
(:func:`layered_bending_stiffness`) or stuck together (:func:`solid_bending_stiffness`); the
assembled spring's free shape bent by the leaves' nip (:func:`nip_preload`); and a parabolic
spring whose leaves touch only at their tips (:func:`tip_coupled_response`,
:func:`tip_coupled_stiffness`).  Nothing here imports Exudyn.
"""

from __future__ import annotations

import numpy as np

from ..errors import ExleafError
from ..validate import number


def beam_gains(a: float, b: float, seat: str, clamp_half_length: float, bending_stiffness, n: int = 4001):
    """End-slope gains and deflection areas of the seat-loaded beam with a varying ``EI``.

    The moment–curvature relation ``w'' = M/EI`` integrated numerically (trapezoidal rule) for
    the same two beams as the closed forms: ``pinned`` (simply supported, point load at the
    seat) and ``clamped`` (two cantilevers from the clamp's ends, ``c``, to the hangers).

    Parameters
    ----------
    a, b : float
        Front and rear spans [m].
    seat : {"pinned", "clamped"}
    clamp_half_length : float
        c [m] (clamped only).
    bending_stiffness : callable
        ``EI(s)`` [N·m²], ``s`` the distance from the seat [m], vectorised, positive.
    n : int
        Grid points per side.

    Returns
    -------
    ((gain_front, gain_rear), (area_front, area_rear))
        ``∂θ/∂δ`` [rad/m] and ``∫ w dx / δ`` [m] of each side.
    """
    if seat == "clamped":
        gains, areas = [], []
        for s, slope, D in _seat_loaded(a, b, seat, clamp_half_length, bending_stiffness, n):
            gains.append(slope[-1] / D[-1])
            areas.append(clamp_half_length + np.trapezoid(1.0 - D / D[-1], s))
        return tuple(gains), tuple(areas)
    u, slope, v = _seat_loaded(a, b, seat, clamp_half_length, bending_stiffness, n)
    delta = v[n - 1]
    front, rear = u <= a, u >= a
    return ((slope[0] / delta, -slope[-1] / delta), (np.trapezoid(v[front], u[front]) / delta, np.trapezoid(v[rear], u[rear]) / delta))


def _seat_loaded(a, b, seat, c, bending_stiffness, n):
    """The integrated seat-loaded beam of :func:`beam_gains`: clamped, per side ``(s, slope,
    D)`` (``s`` from the clamp's end to the hanger, ``D`` the deflection relative to the root per
    unit tip force); pinned, ``(u, slope, v)`` (``u`` from the front support, ``v`` the
    deflection per unit seat load, ``v[n - 1]`` at the seat)."""
    from scipy.integrate import cumulative_trapezoid

    def EI_on(s):
        EI = np.asarray(bending_stiffness(s), dtype=float) * np.ones_like(s)
        if not np.all(np.isfinite(EI)) or np.any(EI <= 0):
            raise ExleafError("bending_stiffness must be positive and finite over the spans")
        return EI

    if seat == "clamped":
        sides = []
        for span in (a, b):
            s = np.linspace(c, span, n)
            m = (span - s) / EI_on(s)  # curvature per unit tip force
            slope = cumulative_trapezoid(m, s, initial=0.0)
            sides.append((s, slope, cumulative_trapezoid(slope, s, initial=0.0)))
        return sides
    L = a + b
    u = np.concatenate([np.linspace(0.0, a, n), np.linspace(a, L, n)[1:]])  # from the front support
    kappa = (b / L * u - np.clip(u - a, 0.0, None)) / EI_on(np.abs(a - u))
    slope = cumulative_trapezoid(kappa, u, initial=0.0)
    v = cumulative_trapezoid(slope, u, initial=0.0)
    slope0 = -v[-1] / L
    return u, slope + slope0, v + slope0 * u


def seat_load_shapes(a: float, b: float, seat: str, clamp_half_length: float, bending_stiffness, n: int = 4001):
    """Deflection shape of the seat-loaded beam of :func:`beam_gains`, 1 at the seat, 0 at the hangers.

    Parameters
    ----------
    a, b, seat, clamp_half_length, bending_stiffness, n
        As in :func:`beam_gains`.

    Returns
    -------
    tuple of two (s, phi, tail_slope)
        Front then rear: distances from the seat ``s`` [m] (increasing, 0 to the hanger), the
        shape ``phi(s)`` [-] and its slope at the hanger ``dphi/ds`` [1/m] (a leaf beyond its
        hanger carries no load, so it continues straight with that slope).
    """
    if seat == "clamped":
        out = []
        for s, slope, D in _seat_loaded(a, b, seat, clamp_half_length, bending_stiffness, n):
            out.append((np.concatenate([[0.0], s]), np.concatenate([[1.0], 1.0 - D / D[-1]]), float(-slope[-1] / D[-1])))
        return tuple(out)
    u, slope, v = _seat_loaded(a, b, seat, clamp_half_length, bending_stiffness, n)
    delta = v[n - 1]
    front = (a - u[:n][::-1], v[:n][::-1] / delta, float(-slope[0] / delta))
    rear = (u[n - 1 :] - a, v[n - 1 :] / delta, float(slope[-1] / delta))
    return front, rear


def _leaf_thickness(leaf, s: np.ndarray) -> np.ndarray:
    """Thickness [m] of ``leaf`` at distances ``s`` [m] (>= 0) from the seat; 0 beyond its end."""
    t = np.array([leaf.thickness_at(float(si)) for si in s.ravel()]).reshape(s.shape)
    return np.where(s <= leaf.half_length, t, 0.0)


def layered_bending_stiffness(leaves, E: float):
    """``EI(s)`` of a leaf stack whose leaves slide freely on each other (the layered beam).

    The sum of the leaves' own ``E·w·t(s)³/12`` over the leaves that reach ``s``.

    Parameters
    ----------
    leaves : sequence
        Objects with ``half_length`` [m], ``width`` [m] and ``thickness_at(s)`` [m]
        (:class:`exleaf.geometry.stack.Leaf`).
    E : float
        Young's modulus [Pa].

    Returns
    -------
    callable
        Vectorised ``EI(s)`` [N·m²], ``s`` the distance from the seat [m].
    """
    leaves = tuple(leaves)

    def EI(s):
        s = np.abs(np.asarray(s, dtype=float))
        total = np.zeros_like(s)
        for lf in leaves:
            total += E * lf.width * _leaf_thickness(lf, s) ** 3 / 12.0
        return total

    return EI


def nip_preload(leaves, clamp_half_length: float, spans, n: int = 2001):
    """How far the nip of leaves touching along their length bends the assembled main leaf.

    See the module notes (Free camber): ``Δκ(s) = Σ EI_i(s)·nip_i / Σ EI_i(s)`` over the leaves
    reaching ``s``, zero inside the clamp; integrated once for the slope and twice for the height.

    Parameters
    ----------
    leaves : sequence
        Objects with ``half_length`` [m], ``width`` [m], ``thickness_at(s)`` [m] and ``nip``
        [1/m] (:class:`exleaf.geometry.stack.Leaf`), all of one material.
    clamp_half_length : float
        Half the clamped length [m].
    spans : sequence of float
        Distances [m] from the seat at which to report (the free spans ``a``, ``b``).

    Returns
    -------
    tuple
        ``(slopes, heights)``: per span the extra end slope [rad] (steeper, ``> 0`` for a
        positive nip) and the extra end height [m] (lower, ``< 0``).
    """
    leaves = tuple(leaves)
    spans = [number("span", x) for x in spans]
    s = np.linspace(0.0, max(spans), n)
    weight = np.zeros_like(s)
    weighted_nip = np.zeros_like(s)
    for lf in leaves:
        ei = lf.width * _leaf_thickness(lf, s) ** 3
        weight += ei
        weighted_nip += ei * float(getattr(lf, "nip", 0.0))
    if np.any(weight <= 0.0):
        raise ExleafError("nip_preload: a span reaches beyond every leaf")
    dkappa = np.where(s > clamp_half_length, weighted_nip / weight, 0.0)
    dtheta = np.concatenate([[0.0], np.cumsum(0.5 * (dkappa[1:] + dkappa[:-1]) * np.diff(s))])
    dz = -np.concatenate([[0.0], np.cumsum(0.5 * (dtheta[1:] + dtheta[:-1]) * np.diff(s))])
    return (tuple(float(np.interp(x, s, dtheta)) for x in spans), tuple(float(np.interp(x, s, dz)) for x in spans))


def solid_bending_stiffness(leaves, E: float):
    """``EI(s)`` of a leaf stack whose leaves are stuck together (the solid beam).

    ``E·w·T(s)³/12`` with ``T(s)`` the summed thickness of the leaves that reach ``s`` and ``w``
    the main leaf's width (all leaves assumed as wide).  With :func:`layered_bending_stiffness`
    it brackets a frictional stack: solid before the leaves slip, layered after.

    Parameters
    ----------
    leaves : sequence
        As for :func:`layered_bending_stiffness`.
    E : float
        Young's modulus [Pa].

    Returns
    -------
    callable
        Vectorised ``EI(s)`` [N·m²].
    """
    leaves = tuple(leaves)
    width = float(leaves[0].width)

    def EI(s):
        s = np.abs(np.asarray(s, dtype=float))
        total = np.zeros_like(s)
        for lf in leaves:
            total += _leaf_thickness(lf, s)
        return E * width * total**3 / 12.0

    return EI


def tip_coupled_response(leaves, E: float, span: float, clamp_half_length: float, n: int = 2001):
    """Gain and deflection area of one side of a stack whose leaves touch only at their tips.

    A parabolic spring's leaves meet at the clamp and, through liners, at the tips of the
    shorter leaves: between those points they bend independently, so their ``EI`` do not add
    as in the layered beam.  Each leaf is a cantilever from the clamp's end ``c``, the main
    leaf (0) loaded by the hanger at ``span`` and by leaf 1's tip, leaf ``k`` by its own tip
    contact and by leaf ``k+1``'s tip; the tip contact forces follow from compatibility (the
    leaves' deflections agree at every tip).  Tips may lie beyond the hanger.

    Parameters
    ----------
    leaves : sequence
        Main leaf first; objects with ``half_length``, ``width``, ``thickness_at(s)`` [m].
    E : float
        Young's modulus [Pa].
    span : float
        Distance from the seat to the hanger contact [m].
    clamp_half_length : float
        c [m].
    n : int
        Grid points of the numerical integration.

    Returns
    -------
    (gain, area)
        ``∂θ/∂δ`` [rad/m] at the hanger and ``∫ w dx / δ`` [m] from the seat to the hanger.
    """
    s, w, slope, _ = _tip_coupled(leaves, E, span, clamp_half_length, n)
    D = float(np.interp(span, s, w))
    gain = float(np.interp(span, s, slope)) / D
    inside = s <= span
    area = float(clamp_half_length) + np.trapezoid(1.0 - w[inside] / D, s[inside])
    return gain, area


def tip_coupled_stiffness(leaves, E: float, span: float, clamp_half_length: float, n: int = 2001) -> float:
    """Hanger stiffness [N/m] of one side of a tip-coupled stack (:func:`tip_coupled_response`'s
    beam): the hanger force per unit deflection of the hanger point relative to the clamp."""
    return float(_tip_coupled(leaves, E, span, clamp_half_length, n)[3])


def _tip_coupled(leaves, E, span, clamp_half_length, n):
    """``(s, w, slope, P)`` of :func:`tip_coupled_response`'s beam for a unit hanger deflection:
    the main leaf's deflection and slope on the grid ``s`` and the hanger force ``P``."""
    from scipy.integrate import cumulative_trapezoid

    leaves = tuple(leaves)
    c = float(clamp_half_length)
    tips = [float(lf.half_length) for lf in leaves]
    s = np.linspace(c, max(tips + [span]), n)
    EI = [np.array([E * lf.width * lf.thickness_at(float(si)) ** 3 / 12.0 for si in s]) for lf in leaves]

    def unit(i, s_load):
        """Deflection and slope of leaf i (relative to the clamp) under a unit load at s_load."""
        kappa = np.clip(s_load - s, 0.0, None) / EI[i]
        slope = cumulative_trapezoid(kappa, s, initial=0.0)
        return cumulative_trapezoid(slope, s, initial=0.0), slope

    def at(curve, where):
        return float(np.interp(where, s, curve))

    m = len(leaves)
    # unknowns: hanger force P on the main leaf (up), tip forces Q_k of leaf k on leaf k-1 (down)
    A = np.zeros((m, m))
    rhs = np.zeros(m)
    wP, _ = unit(0, span)
    A[0, 0] = at(wP, span)
    if m > 1:
        A[0, 1] = -at(unit(0, tips[1])[0], span)
    rhs[0] = 1.0  # unit relative deflection at the hanger
    for k in range(1, m):
        below = k - 1
        if below == 0:
            A[k, 0] += at(wP, tips[k])
        else:
            A[k, below] += at(unit(below, tips[below])[0], tips[k])
        A[k, k] -= at(unit(below, tips[k])[0], tips[k])
        A[k, k] -= at(unit(k, tips[k])[0], tips[k])
        if k + 1 < m:
            A[k, k + 1] += at(unit(k, tips[k + 1])[0], tips[k])
    forces = np.linalg.solve(A, rhs)
    w, slope = forces[0] * wP, forces[0] * unit(0, span)[1]
    if m > 1:
        w1, slope1 = unit(0, tips[1])
        w, slope = w - forces[1] * w1, slope - forces[1] * slope1
    return s, w, slope, forces[0]
