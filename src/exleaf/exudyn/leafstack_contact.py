"""Contact kinematics and forces of the leaf-stack model (plain Python, no Exudyn import).

Two contact kinds, both penalty contact with Coulomb friction through an elastic stick
(a Jenkins element: tangential spring of stiffness ``kt`` whose force is clipped to ``mu*N``):

- *station*: a pair of ANCF nodes at the same station of two adjacent leaves.  The contact
  points are the facing *surfaces* (centre line offset by half the thickness along the current
  normal), so the relative slip between leaves that bending causes (rotation times the
  half-thicknesses) is what the friction sees, and the friction force acts on the leaves with
  its lever arm: it bends them.
- *hanger*: the main leaf's lower surface on a fixed circle (radius ``R`` >= 0) with the contact
  point found on the ANCF cubic centre line by a closest-point search, so the leaf can roll and
  slide on the hanger.

Node coordinates are those of Exudyn's ``NodePoint2DSlope1``: ``[x, y, x', y']`` (position and
slope w.r.t. arc length).  Forces returned are generalised forces on these coordinates (the
right-hand side of the equations of motion).
"""

from __future__ import annotations

import math

#: Normal force of the smoothed unilateral penalty law at zero gap [N]:
#: N = kn*(sqrt(g² + eps²) - g)/2 with eps = 2*N0/kn.
N_AT_ZERO_GAP = 100.0

#: Half-width of the rounded corner of the friction law, relative to mu*N.
CORNER = 0.2


def normal_force(gap: float, kn: float) -> float:
    """Penalty normal force [N] for a gap [m] (negative = penetration), smoothed at 0."""
    eps = 2.0 * N_AT_ZERO_GAP / kn
    return kn * 0.5 * (math.sqrt(gap * gap + eps * eps) - gap)


def clip(v: float, limit: float) -> float:
    """Friction force for a trial (stick) force: the Coulomb clip with a rounded corner.

    Identity for ``|v| <= (1 - CORNER)*limit``, ``sign(v)*limit`` for ``|v| >= (1 + CORNER)*limit``,
    a quadratic blend in between (value and slope continuous, so Newton sees no kink).
    """
    if limit <= 0.0:
        return 0.0
    a = abs(v)
    lo, hi = (1.0 - CORNER) * limit, (1.0 + CORNER) * limit
    if a <= lo:
        return v
    f = limit if a >= hi else a - (a - lo) ** 2 / (4.0 * CORNER * limit)
    return f if v > 0 else -f


def unclip(force: float, limit: float) -> float:
    """The stick force whose :func:`clip` is ``force``.

    Committing this instead of the clipped force makes a commit idempotent: a step without slip
    keeps the friction force.  (Committing the clipped force, as the quasi-static rig does,
    re-clips it at every step: inside the rounded corner each commit lowers it a little, and
    over the hundreds of steps per second of a dynamic solve a slipping contact at rest relaxes
    towards ``(1 - CORNER) * mu * N``: the chassis crept 0.4 mm in 0.2 s at rest.)
    """
    if limit <= 0.0:
        return 0.0
    a = abs(force)
    lo = (1.0 - CORNER) * limit
    if a <= lo:
        return force
    band = CORNER * limit
    u = 2.0 * band * (1.0 - math.sqrt(max(1.0 - (a - lo) / band, 0.0)))
    return math.copysign(lo + u, force)


def station_kinematics(q):
    """Gap, slip coordinate and frame of a station.

    Parameters
    ----------
    q : sequence of 8 float
        Absolute coordinates ``[lower node (4), upper node (4)]``; the lower node's values come
        first.  The offsets are applied by :func:`station_force`.

    Returns
    -------
    tuple
        ``(tau_lower, |r'_lower|, tau_upper, |r'_upper|)`` unit tangents and slope lengths.
    """
    l1 = math.hypot(q[2], q[3])
    l2 = math.hypot(q[6], q[7])
    return (q[2] / l1, q[3] / l1), l1, (q[6] / l2, q[7] / l2), l2


def station_state(q, y_lo: float, y_up: float):
    """Gap [m] and slip coordinate [m] of a station (lower leaf's frame).

    ``y_lo``: offset of the lower leaf's upper surface from its centre line (+t/2);
    ``y_up``: offset of the upper leaf's lower surface (+t/2 plus liner), applied downwards.
    """
    (t1x, t1y), _, (t2x, t2y), _ = station_kinematics(q)
    p1x, p1y = q[0] - y_lo * t1y, q[1] + y_lo * t1x  # n = (-ty, tx)
    p2x, p2y = q[4] + y_up * t2y, q[5] - y_up * t2x
    dx, dy = p2x - p1x, p2y - p1y
    return -dx * t1y + dy * t1x, dx * t1x + dy * t1y, (t1x, t1y)


def station_force(q, y_lo, y_up, kn, kt, mu, anchor):
    """Generalised forces of one station and its contact values.

    Parameters
    ----------
    q : sequence of 8 float
        Absolute node coordinates (lower node, upper node).
    y_lo, y_up : float
        Surface offsets [m] (see :func:`station_state`).
    kn, kt, mu : float
        Normal penalty [N/m], stick stiffness [N/m], friction coefficient.
    anchor : float
        Committed slip coordinate of the stick spring's anchor [m].

    Returns
    -------
    Q : list of 8 float
        Generalised forces on [lower node, upper node].
    gap, slip, N, Ft : float
        Gap [m], slip coordinate [m], normal force [N], friction force [N] (on the upper leaf
        it acts along ``-tau_lower * Ft``).
    """
    (t1x, t1y), l1, (t2x, t2y), l2 = station_kinematics(q)
    n1x, n1y = -t1y, t1x
    n2x, n2y = -t2y, t2x
    p1x, p1y = q[0] + y_lo * n1x, q[1] + y_lo * n1y
    p2x, p2y = q[4] - y_up * n2x, q[5] - y_up * n2y
    dx, dy = p2x - p1x, p2y - p1y
    gap = dx * n1x + dy * n1y
    slip = dx * t1x + dy * t1y
    N = normal_force(gap, kn)
    Ft = clip(kt * (slip - anchor), mu * N)
    # force on the upper leaf's surface point; the lower leaf gets the opposite
    fx = N * n1x - Ft * t1x
    fy = N * n1y - Ft * t1y
    # slope terms: d(p)/d(r') = y * (1/|r'|) * Rot * (I - tau tau^T); f·that -> y/|r'| (I-tt^T) Rot^T f
    w1x, w1y = -fy, fx  # Rot^T applied to -f (force on lower = -f): Rot^T(-f) = (-fy, fx)
    s1 = w1x * t1x + w1y * t1y
    w1x, w1y = (w1x - s1 * t1x) * y_lo / l1, (w1y - s1 * t1y) * y_lo / l1
    w2x, w2y = fy, -fx  # Rot^T f
    s2 = w2x * t2x + w2y * t2y
    w2x, w2y = -(w2x - s2 * t2x) * y_up / l2, -(w2y - s2 * t2y) * y_up / l2
    return [-fx, -fy, w1x, w1y, fx, fy, w2x, w2y], gap, slip, N, Ft


# ----------------------------------------------------------------------------- hanger contact


def _hermite(xi: float, ell: float):
    """ANCF cubic shape functions and their arc-length derivatives on one element."""
    x2, x3 = xi * xi, xi * xi * xi
    S = (1 - 3 * x2 + 2 * x3, ell * (xi - 2 * x2 + x3), 3 * x2 - 2 * x3, ell * (-x2 + x3))
    dS = ((-6 * xi + 6 * x2) / ell, 1 - 4 * xi + 3 * x2, (6 * xi - 6 * x2) / ell, -2 * xi + 3 * x2)
    ddS = ((-6 + 12 * xi) / ell**2, (-4 + 6 * xi) / ell, (6 - 12 * xi) / ell**2, (-2 + 6 * xi) / ell)
    return S, dS, ddS


def _combine(c, qe):
    """sum_a c_a * (component block a) for element coordinates qe = [r0, r0', r1, r1']."""
    return (c[0] * qe[0] + c[1] * qe[2] + c[2] * qe[4] + c[3] * qe[6], c[0] * qe[1] + c[1] * qe[3] + c[2] * qe[5] + c[3] * qe[7])


def closest_point(q, ell: float, cx: float, cy: float):
    """Closest point of a chain of ANCF elements to a point (foot of the normal).

    Parameters
    ----------
    q : sequence of float
        Absolute coordinates of ``n`` consecutive nodes (4 each).
    ell : float
        Element length [m].
    cx, cy : float
        The point [m].

    Returns
    -------
    (element index, xi) with ``xi`` in [0, 1]; the element whose foot point lies inside it, else
    the end of the chain nearest the point.
    """
    n_el = len(q) // 4 - 1
    best, best_d = (0, 0.0), float("inf")
    for e in range(n_el):
        qe = q[4 * e : 4 * e + 8]
        xi = 0.5
        for _ in range(8):
            S, dS, ddS = _hermite(xi, ell)
            rx, ry = _combine(S, qe)
            tx, ty = _combine(dS, qe)
            kx, ky = _combine(ddS, qe)
            f = (cx - rx) * tx + (cy - ry) * ty
            df = -(tx * tx + ty * ty) + (cx - rx) * kx + (cy - ry) * ky
            xi_new = min(1.0, max(0.0, xi - f / (df * ell))) if df != 0 else xi
            if abs(xi_new - xi) < 1e-12:
                xi = xi_new
                break
            xi = xi_new
        S, _, _ = _hermite(xi, ell)
        rx, ry = _combine(S, qe)
        d = math.hypot(rx - cx, ry - cy)
        if d < best_d:
            best, best_d = (e, xi), d
    return best


def surface_point(q, e: int, xi: float, ell: float, y: float):
    """Point at offset ``y`` along the normal of element ``e`` at ``xi``; with frame."""
    qe = q[4 * e : 4 * e + 8]
    S, dS, _ = _hermite(xi, ell)
    rx, ry = _combine(S, qe)
    tx, ty = _combine(dS, qe)
    lt = math.hypot(tx, ty)
    tx, ty = tx / lt, ty / lt
    return rx - y * ty, ry + y * tx, tx, ty, lt, S, dS


def hanger_force(q, ell, half_t, cx, cy, R, kn, kt, mu, q_prev, Ft_prev):
    """Generalised forces of the main leaf's lower surface on a fixed circular hanger.

    Parameters
    ----------
    q : sequence of float
        Absolute coordinates of the nodes covered by the hanger (4 per node).
    ell : float
        Element length [m].
    half_t : float
        Half the leaf thickness at the hanger [m].
    cx, cy, R : float
        Circle centre and radius [m] (R = 0: knife edge).
    kn, kt, mu : float
        Normal penalty [N/m], stick stiffness [N/m], friction coefficient.
    q_prev : sequence of float
        The same coordinates at the start of the step (slip is measured from there).
    Ft_prev : float
        Committed friction force at the start of the step [N].

    Returns
    -------
    Q : list of float
        Generalised forces on the nodes.
    info : tuple
        (element, xi, gap, N, Ft, px, py, fx, fy): contact point, normal and friction force,
        force on the spring (global).
    """
    e, xi = closest_point(q, ell, cx, cy)
    px, py, tx, ty, lt, S, dS = surface_point(q, e, xi, ell, -half_t)
    nx, ny = -ty, tx
    if ny < 0:  # orientation: normal pointing away from the hanger (up)
        nx, ny = -nx, -ny
    rx, ry = px + half_t * nx, py + half_t * ny
    gap = (rx - cx) * nx + (ry - cy) * ny - R - half_t
    ppx, ppy, _, _, _, _, _ = surface_point(q_prev, e, xi, ell, -half_t)
    dslip = (px - ppx) * tx + (py - ppy) * ty
    N = normal_force(gap, kn)
    Ft = clip(Ft_prev + kt * dslip, mu * N)
    fx = N * nx - Ft * tx
    fy = N * ny - Ft * ty
    y = -half_t
    wx, wy = fy, -fx
    s = wx * tx + wy * ty
    wx, wy = (wx - s * tx) * y / lt, (wy - s * ty) * y / lt
    Q = [0.0] * len(q)
    b = 4 * e
    # position blocks (S0, S2) multiply node positions, slope blocks (S1, S3) node slopes
    for k, off in enumerate((0, 2, 4, 6)):
        Q[b + off] += S[k] * fx + dS[k] * wx
        Q[b + off + 1] += S[k] * fy + dS[k] * wy
    return Q, (e, xi, gap, N, Ft, px, py, fx, fy)
