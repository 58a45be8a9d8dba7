r"""Bending stress in a leaf spring's leaves from the seat force and the nip, and its fatigue damage.

Pure numpy (no Exudyn).  The spring is the description of :mod:`exleaf.geometry.stack` (leaves, widths,
thickness profiles, clamp, material, nips) on a hanger layout ``a`` (front), ``b`` (rear).

Stress from the seat force
--------------------------
The seat force ``F`` (compression negative) is shared by the hangers: the front hanger carries
``share·|F|``, the rear one ``(1 − share)·|F|``.  A spring with a centre clamp (half-length
``c``: U-bolts and seat) is two cantilevers from the clamp edges, and its share is the one the
hangers carry (:attr:`exleaf.geometry.hanger.HangerGeometry.front_share`: the share fitted to the
rig records' hanger forces where the vehicle file names one, else the cantilevers' stiffness
ratio); without a given share the spring is taken as pinned at the seat, whose statics give
``share = b/L``, ``L = a + b``.  The bending moment at a distance ``s`` from the seat on the
front side is ``M(s) = share·|F|·(a − s)`` (the rear side likewise with ``1 − share`` and
``b``), zero at the hanger and largest at the clamp edge ``s = c``, where a leaf spring's
stress is rated (SAE Spring Design Manual, HS-788).  With a clamped seat the seat takes the
moment the two sides' moments differ by, so the side with the larger ``share·(a − c)``
governs: for the vehicle's multi-leaf spring, whose fitted front share (0.43) is below the
pinned seat's ``b/L`` (0.48), the rear cantilever.

The leaves present at ``s`` bend with one curvature (the layered beam of
:func:`exleaf.geometry.beam.layered_bending_stiffness`), so they share the moment in proportion to
their ``E·I``, and leaf ``i``'s surface stress is ``σ_i = M·E·t_i/(2·EI_stack(s))``.  For leaves of
one thickness ``t`` this is the textbook ``σ = 6·M/(n·w·t²)``.  Leaves that touch only at
their tips (parabolic springs) do not share one curvature between the tips; the layered share
is then an approximation (exact when the leaves have one profile, as the data's nearly do).
Stress is positive on the face a compressive seat force puts in tension; it is linear in
``F``, so :func:`stress_points` gives it per newton once.

Assembly stress (the nip)
-------------------------
A leaf's nip is extra free curvature (:mod:`exleaf.geometry.stack`): clamped together, the
leaves are bent away from their free shapes and are stressed with no load.  Leaves touching
along their length share one curvature change (the free shape of
:func:`exleaf.geometry.beam.nip_preload`), ``Δκ(s) = Σ EI_i·nip_i / Σ EI_i`` over the leaves
reaching ``s`` outside the clamp, so leaf ``i`` is bent by ``Δκ − nip_i`` from its own free
shape and carries ``σ_i = E·t_i·(nip_i − Δκ)/2`` on the load's tension face: the main leaf (no
nip) is bent further than it wants, against the load (negative), the leaves of more than the
mean nip are held flatter than they want, with it (positive).  Leaves touching only at their
tips (``contact = "tip"``) are cantilevers from the clamp edge joined at the tips: each wants to
curl its tip down by ``nip_k·(l_k − c)²/2`` onto the leaf below, and the tip forces that make
the leaves' deflections agree there (compatibility, the free spring: no hanger force) bend them
(:func:`assembly_stress`).  The assembly stress adds to the load's at every point.

S–N line and damage
-------------------
:data:`SPRING_STEEL` is a Basquin line ``σ_a = σ_f'·(2N)^b`` of 51CrV4 (the European leaf
spring steel, close to SAE 6150/5160): Gomes, Fiorentin, Dantas, Silva, Correia, de Jesus,
"Probabilistic modelling of fatigue behaviour of 51CrV4 steel for railway parabolic leaf
springs", *Metals* 15(2):152, 2025, doi:10.3390/met15020152, Table 6: rotating bending
(stress ratio −1), turned and polished specimens, ``σ_f' = 3715 MPa``, ``b = −0.146``.  The
line is of fully reversed smooth specimens, not of a shot-peened leaf: residual compressive
stress from shot or stress peening raises it, a rolled surface with decarburisation lowers it;
its damage sums compare runs, they do not predict the life of a particular spring.  A leaf's
cycles have a large mean stress (the static load); Morrow's correction on the Basquin line
(``σ_a = (σ_f' − σ_m)·(2N)^b``) takes it without a further material constant.  Cycles are
counted by rainflow (:func:`exleaf.analysis.ride.rainflow_cycles`) and summed by Palmgren–Miner.

Limits
------
:data:`STATIC_LIMIT` and :data:`PEAK_LIMIT` (600 and 1000 MPa) are the springs' design limits
(``docs/model_decisions.md``) for the static and the largest stress over the roads; beyond them
:func:`stress_summary` adds a warning.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..analysis.ride import rainflow_cycles
from ..errors import ExleafError
from .beam import layered_bending_stiffness

#: Design limits [Pa]: the static stress and the largest stress over the roads.
STATIC_LIMIT = 600e6
PEAK_LIMIT = 1000e6


@dataclass(frozen=True)
class BasquinLine:
    """An S–N line ``σ_a = sigma_f·(2N)^b`` with Morrow's mean-stress correction.

    Attributes
    ----------
    sigma_f : float
        Fatigue strength coefficient σ_f' [Pa].
    b : float
        Basquin exponent (negative).
    source : str
    """

    sigma_f: float
    b: float
    source: str = ""

    def __post_init__(self):
        if not (self.sigma_f > 0 and math.isfinite(self.sigma_f)) or not (-1.0 < self.b < 0.0):
            raise ExleafError("a Basquin line needs sigma_f > 0 [Pa] and -1 < b < 0")

    def cycles_to_failure(self, amplitude, mean=0.0) -> np.ndarray:
        """Cycles to failure at stress ``amplitude`` and ``mean`` [Pa] (inf for no amplitude)."""
        amplitude = np.asarray(amplitude, dtype=float)
        room = np.maximum(self.sigma_f - np.asarray(mean, dtype=float), 1e-9 * self.sigma_f)
        with np.errstate(divide="ignore"):
            return 0.5 * (amplitude / room) ** (1.0 / self.b)


SPRING_STEEL = BasquinLine(
    3715e6,
    -0.146,
    "51CrV4, rotating bending (R = -1), turned and polished: Gomes et al., Metals 15(2):152, 2025, "
    "doi:10.3390/met15020152, Table 6; Morrow mean-stress correction",
)


SIDES = ("front", "rear")


def _thickness(leaf, s: np.ndarray) -> np.ndarray:
    """Thickness [m] of ``leaf`` at distances ``s`` [m] from the seat; 0 beyond its tip."""
    t = np.array([leaf.thickness_at(float(si)) for si in np.ravel(s)]).reshape(np.shape(s))
    return np.where(np.asarray(s) <= leaf.half_length + 1e-12, t, 0.0)


def _contact(spring) -> str:
    kinds = {getattr(lf, "contact", "full") for lf in tuple(spring.leaves)[1:]} or {"full"}
    if len(kinds) > 1:
        raise ExleafError("a stack mixing full and tip contact has no assembly stress model")
    return kinds.pop()


def _tip_contact_moments(spring, s: np.ndarray, n: int = 2001) -> np.ndarray:
    """Bending moments [N·m] (load sense: positive as under a compressive seat force) of
    tip-contact leaves held together by their nips, at ``s`` [m] (module notes)."""
    leaves = tuple(spring.leaves)
    E, c = float(spring.material.E), float(spring.clamp.half_length)
    tips = np.array([float(lf.half_length) for lf in leaves])
    grid = np.linspace(c, tips.max(), n)
    EI = [E * lf.width * np.maximum(_thickness(lf, grid), 1e-9) ** 3 / 12.0 for lf in leaves]

    def deflection(i, load_at, where):
        """Deflection [m] of leaf i (cantilever from c) at ``where`` under a unit upward load at ``load_at``."""
        kappa = np.clip(load_at - grid, 0.0, None) / EI[i]
        slope = np.concatenate([[0.0], np.cumsum(0.5 * (kappa[1:] + kappa[:-1]) * np.diff(grid))])
        w = np.concatenate([[0.0], np.cumsum(0.5 * (slope[1:] + slope[:-1]) * np.diff(grid))])
        return float(np.interp(where, grid, w))

    m = len(leaves)
    # unknowns Q_1..Q_{m-1}: the upward force of leaf k-1 on leaf k at leaf k's tip
    A = np.zeros((m - 1, m - 1))
    rhs = np.zeros(m - 1)
    for k in range(1, m):
        row, lk = k - 1, tips[k]
        curl = lambda i: -float(getattr(leaves[i], "nip", 0.0)) * (lk - c) ** 2 / 2.0
        # leaf k at its tip: its curl, Q_k up, Q_{k+1} down at tip k+1
        A[row, row] += deflection(k, lk, lk)
        if k + 1 < m:
            A[row, row + 1] -= deflection(k, tips[k + 1], lk)
        # minus leaf k-1 there: its curl, Q_{k-1} up at its own tip (k-1 >= 1), Q_k down
        if k - 1 >= 1:
            A[row, row - 1] -= deflection(k - 1, tips[k - 1], lk)
        A[row, row] += deflection(k - 1, lk, lk)
        rhs[row] = curl(k - 1) - curl(k)
    Q = np.r_[0.0, np.linalg.solve(A, rhs), 0.0]
    if np.any(Q[1:-1] < 0.0):
        raise ExleafError("assembly stress: a tip-contact leaf would lift off the leaf below (negative tip force)")
    s = np.asarray(s, dtype=float)
    return np.array(
        [
            Q[i] * np.clip(tips[i] - s, 0.0, None) - Q[i + 1] * np.clip(tips[i + 1] - s, 0.0, None)
            if i + 1 < m
            else Q[i] * np.clip(tips[i] - s, 0.0, None)
            for i in range(m)
        ]
    )


def assembly_stress(spring, s) -> np.ndarray:
    """Surface stress [Pa] of every leaf of the assembled, unloaded spring (its nip), positive on
    the face a compressive seat force puts in tension (module notes).

    Parameters
    ----------
    spring : exleaf.geometry.stack.SpringStack
    s : array_like
        Distances from the seat [m] (>= 0); inside the clamp (``s < c``, the leaves held to the
        seat) none is reported: 0.

    Returns
    -------
    ndarray (leaves, len(s))
        0 where a leaf does not reach ``s``.
    """
    s = np.atleast_1d(np.asarray(s, dtype=float))
    leaves = tuple(spring.leaves)
    E, c = float(spring.material.E), float(spring.clamp.half_length)
    t = np.array([_thickness(lf, s) for lf in leaves])
    outside = s >= c - 1e-12
    if _contact(spring) == "tip":
        M = _tip_contact_moments(spring, s)
        I = np.array([lf.width for lf in leaves])[:, None] * np.maximum(t, 1e-12) ** 3 / 12.0
        sigma = M * t / (2.0 * I)
    else:
        ei = np.array([lf.width for lf in leaves])[:, None] * t**3
        nips = np.array([float(getattr(lf, "nip", 0.0)) for lf in leaves])[:, None]
        dkappa = np.sum(ei * nips, axis=0) / np.where(ei.sum(axis=0) > 0, ei.sum(axis=0), 1.0)
        sigma = E * t * (nips - dkappa) / 2.0
    return np.where((t > 0) & outside, sigma, 0.0)


@dataclass(frozen=True)
class StressPoints:
    """Surface stress of every leaf at points between the clamp edges and the hangers.

    The stress at point ``p`` under the seat force ``F`` [N] (compression negative) is
    ``−per_newton[p]·F + assembly[p]`` [Pa] (tension positive).

    Attributes
    ----------
    side : ndarray of str
        ``"front"`` or ``"rear"`` cantilever.
    s : ndarray
        Distance from the seat [m].
    leaf : ndarray of int
        Leaf index (0: the main leaf).
    per_newton : ndarray
        Load stress per newton of compressive seat force [Pa/N].
    assembly : ndarray
        Assembly (nip) stress [Pa].
    front_share : float
        The front hanger's share of the vertical seat force used.
    """

    side: np.ndarray
    s: np.ndarray
    leaf: np.ndarray
    per_newton: np.ndarray
    assembly: np.ndarray
    front_share: float

    def at(self, force, assembly: bool = True) -> np.ndarray:
        """Stress [Pa] at every point (last axis) for the seat force(s) ``force`` [N]."""
        f = np.asarray(force, dtype=float)[..., None]
        return -f * self.per_newton + (self.assembly if assembly else 0.0)

    def governing(self, force, assembly: bool = True) -> int:
        """Index of the point with the largest stress under the seat force ``force`` [N]."""
        return int(np.argmax(self.at(float(force), assembly)))

    def history(self, force, assembly: bool = True) -> tuple[np.ndarray, int]:
        """``(stress history [Pa], point index)`` at the point where the history's most
        compressive seat force (``force`` [N], a history) gives the largest stress."""
        force = np.asarray(force, dtype=float)
        p = self.governing(force.min(), assembly)
        return -force * self.per_newton[p] + (self.assembly[p] if assembly else 0.0), p

    def describe(self, p: int) -> dict:
        """``{"side", "s" [m], "leaf"}`` of point ``p``."""
        return {"side": str(self.side[p]), "s": float(self.s[p]), "leaf": int(self.leaf[p])}

    def main_leaf(self, side: str) -> np.ndarray:
        """Indices of the main leaf's points on ``side``, from the clamp edge outwards."""
        idx = np.flatnonzero((self.side == side) & (self.leaf == 0))
        return idx[np.argsort(self.s[idx])]


def stress_points(spring, layout, front_share: float | None = None, n: int = 401) -> StressPoints:
    """Load and assembly stress of every leaf between the clamp edges and the hangers.

    Parameters
    ----------
    spring : exleaf.geometry.stack.SpringStack
        Leaves (main leaf first), clamp, material.
    layout : exleaf.geometry.layout.Layout
        Hanger spacings ``a`` (front), ``b`` (rear) from the seat [m].
    front_share : float, optional
        The front hanger's share of the vertical seat force (the hangers' split,
        :attr:`exleaf.geometry.hanger.HangerGeometry.front_share`); default the pinned seat's
        ``b/(a + b)``.
    n : int
        Points along each side between the clamp edge and the hanger.

    Returns
    -------
    StressPoints
    """
    a, b = float(layout.a), float(layout.b)
    share = b / (a + b) if front_share is None else float(front_share)
    if not 0.0 < share < 1.0:
        raise ExleafError(f"front_share must lie in (0, 1), got {share}")
    c = float(spring.clamp.half_length)
    E = float(spring.material.E)
    EI = layered_bending_stiffness(spring.leaves, E)
    leaves = tuple(spring.leaves)
    cols = {"side": [], "s": [], "leaf": [], "per_newton": [], "assembly": []}
    for side, span, part in (("front", a, share), ("rear", b, 1.0 - share)):
        if span <= c:
            raise ExleafError(f"the {side} hanger ({span} m) lies inside the clamp ({c} m)")
        s = np.linspace(c, span, n)
        sigma0 = assembly_stress(spring, s)
        EIs = EI(s)
        for i, lf in enumerate(leaves):
            t = _thickness(lf, s)
            there = t > 0
            cols["side"].append(np.full(int(there.sum()), side))
            cols["s"].append(s[there])
            cols["leaf"].append(np.full(int(there.sum()), i))
            cols["per_newton"].append((part * (span - s) * E * t / (2.0 * EIs))[there])
            cols["assembly"].append(sigma0[i][there])
    return StressPoints(*(np.concatenate(cols[k]) for k in ("side", "s", "leaf", "per_newton", "assembly")), front_share=share)


def stress_factors(spring, layout, front_share: float | None = None, n: int = 401) -> dict:
    """Main-leaf load stress per newton of seat force [Pa/N] (see the module notes).

    Parameters
    ----------
    spring : exleaf.geometry.stack.SpringStack
        Leaves (main leaf first), clamp, material.
    layout : exleaf.geometry.layout.Layout
        Hanger spacings ``a`` (front), ``b`` (rear) from the seat [m].
    front_share : float, optional
        The front hanger's share of the vertical seat force (:func:`stress_points`); default
        the pinned seat's ``b/(a + b)``.
    n : int
        Points along each side between the clamp edge and the hanger.

    Returns
    -------
    dict
        ``clamp``: at the clamp edge (the larger of the two sides), ``clamp_front`` and
        ``clamp_rear`` each side's; ``peak``: the largest along the main leaf, at ``peak_s``
        [m] from the seat on side ``peak_side``; ``front_share``.  The main leaf's load stress
        of a seat force ``F`` [N] is ``−peak·F`` (tension positive); the assembly stress is
        not in these (:func:`stress_points`).
    """
    pts = stress_points(spring, layout, front_share, n)
    out = {"front_share": pts.front_share, "peak": 0.0}
    for side in SIDES:
        idx = pts.main_leaf(side)
        f = pts.per_newton[idx]
        out[f"clamp_{side}"] = float(f[0])
        i = int(np.argmax(f))
        if f[i] > out["peak"]:
            out.update(peak=float(f[i]), peak_s=float(pts.s[idx][i]), peak_side=side)
    out["clamp"] = max(out["clamp_front"], out["clamp_rear"])
    return out


def fatigue_damage(stress, line: BasquinLine = SPRING_STEEL) -> float:
    """Palmgren–Miner damage sum of a stress history [Pa]: rainflow cycles on ``line``."""
    ranges, means, counts = rainflow_cycles(stress, with_means=True)
    if ranges.size == 0:
        return 0.0
    return float(np.sum(counts / line.cycles_to_failure(0.5 * ranges, means)))


def stress_summary(stress, duration: float, static: float, line: BasquinLine = SPRING_STEEL) -> dict:
    """Static, largest and smallest stress [Pa], damage sum and life of one run.

    Parameters
    ----------
    stress : array_like
        Stress history [Pa] of the run.
    duration : float
        Its length [s].
    static : float
        Stress at the static load [Pa].
    line : BasquinLine

    Returns
    -------
    dict
        ``static``, ``max``, ``min`` [Pa], ``damage`` (Miner sum of the run), ``life_h`` (hours
        of this road to a damage sum of 1), ``warnings`` (list of str).
    """
    stress = np.asarray(stress, dtype=float)
    damage = fatigue_damage(stress, line)
    top = float(stress.max())
    warnings = []
    if static > STATIC_LIMIT:
        warnings.append(f"static stress {static / 1e6:.0f} MPa > {STATIC_LIMIT / 1e6:.0f} MPa")
    if top > PEAK_LIMIT:
        warnings.append(f"peak stress {top / 1e6:.0f} MPa > {PEAK_LIMIT / 1e6:.0f} MPa")
    return {
        "static": float(static),
        "max": top,
        "min": float(stress.min()),
        "damage": damage,
        "life_h": float(duration / damage / 3600.0) if damage > 0 else math.inf,
        "warnings": warnings,
    }


def redesign(spring, static: float, peak: float, static_limit: float = STATIC_LIMIT, peak_limit: float = PEAK_LIMIT, step: float = 0.5e-3) -> dict:
    """Leaf thickness and count that meet the stress limits at the same spring rate.

    At a given seat deflection a leaf's bending stress is proportional to its thickness (the
    curvature is set by the deflection), whatever the number and width of the leaves; the
    rate is proportional to ``n·w·t³``.  So the leaves are made thinner by the ratio that
    brings the worse of ``static``/``static_limit`` and ``peak``/``peak_limit`` to 1 (rounded
    down to ``step``), and ``n·w`` grows by the cube of the inverse ratio, keeping the rate
    and so the static deflection and the peak deflections of the runs.

    Parameters
    ----------
    spring : exleaf.geometry.stack.SpringStack
    static, peak : float
        Stresses [Pa] of the current design (static, largest over the runs).
    static_limit, peak_limit : float
        Limits [Pa].
    step : float
        Thickness rounding [m] (leaf bar stock comes in 0.5 mm steps).

    Returns
    -------
    dict
        ``ratio`` (new / old thickness), ``thickness`` [m] (main leaf at the seat),
        ``leaves`` (count at the current width), ``width`` [m] (at the current count),
        ``static``, ``peak`` [Pa] (of the proposal).
    """
    main = spring.leaves[0]
    t0 = main.thickness_at(0.0)
    need = min(1.0, static_limit / static, peak_limit / peak)
    t_new = math.floor(t0 * need / step) * step
    ratio = t_new / t0
    n = len(spring.leaves)
    width = main.width
    return {
        "ratio": ratio,
        "thickness": t_new,
        "leaves": int(math.ceil(n / ratio**3 - 1e-9)),
        "width": width / ratio**3,
        "static": static * ratio,
        "peak": peak * ratio,
    }
