r"""Bending stress in a leaf spring's main leaf from the seat force, and its fatigue damage.

Pure numpy (no Exudyn).  The spring is the description of :mod:`exleaf.geometry.stack` (leaves, widths,
thickness profiles, clamp, material) on a hanger layout ``a`` (front), ``b`` (rear).

Stress from the seat force
--------------------------
The spring is simply supported at its hangers and loaded at the seat by the force ``F``
(compression negative).  The hangers carry ``|F|·b/L`` (front) and ``|F|·a/L`` (rear),
``L = a + b``, so the bending moment at a distance ``s`` from the seat on the front side is
``M(s) = |F|·(b/L)·(a − s)`` (the rear side likewise with ``a`` and ``b`` exchanged), zero at
the hanger and largest at the seat.  Inside the centre clamp (``s < c``, U-bolts and seat) the
leaves are held together; the clamp edge ``s = c`` is where a leaf spring's stress is rated
(SAE Spring Design Manual, HS-788).

The leaves present at ``s`` bend with one curvature (the layered beam of
:func:`exleaf.geometry.hanger.layered_bending_stiffness`), so they share the moment in proportion to
their ``E·I``, and a leaf's surface stress is ``σ = M·E·t/(2·EI_stack(s))``.  For leaves of
one thickness ``t`` this is the textbook ``σ = 6·M/(n·w·t²)``.  Leaves that touch only at
their tips (parabolic springs) do not share one curvature between the tips; the layered share
is then an approximation (exact when the leaves have one profile, as the data's nearly do).
Stress is positive on the tension face of a leaf under a compressive seat force; it is linear
in ``F``, so :func:`stress_factors` gives it per newton once.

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
:data:`STATIC_LIMIT` and :data:`PEAK_LIMIT` (600 and 1000 MPa) are the design limits of
issue 15 for the static and the largest stress over the roads; beyond them
:func:`stress_summary` adds a warning.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ExleafError
from .beam import layered_bending_stiffness
from ..analysis.ride import rainflow_cycles

#: Design limits [Pa]: the static stress and the largest stress over the roads (issue 15).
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
    3715e6, -0.146,
    "51CrV4, rotating bending (R = -1), turned and polished: Gomes et al., Metals 15(2):152, 2025, "
    "doi:10.3390/met15020152, Table 6; Morrow mean-stress correction")


def _sides(layout):
    a, b = float(layout.a), float(layout.b)
    L = a + b
    return (("front", a, b / L), ("rear", b, a / L))


def stress_factors(spring, layout, n: int = 401) -> dict:
    """Main-leaf surface stress per newton of seat force [Pa/N] (see the module notes).

    Parameters
    ----------
    spring : exleaf.geometry.stack.SpringStack
        Leaves (main leaf first), clamp, material.
    layout : exleaf.geometry.layout.Layout
        Hanger spacings ``a`` (front), ``b`` (rear) from the seat [m].
    n : int
        Points along each side between the clamp edge and the hanger.

    Returns
    -------
    dict
        ``clamp``: at the clamp edge (the larger of the two sides); ``peak``: the largest along
        the main leaf, at ``peak_s`` [m] from the seat on side ``peak_side``.  The stress of a
        seat force ``F`` [N] is ``−peak·F`` (tension positive).
    """
    c = float(spring.clamp.half_length)
    E = float(spring.material.E)
    EI = layered_bending_stiffness(spring.leaves, E)
    main = spring.leaves[0]
    clamp, peak = 0.0, (0.0, 0.0, "")
    for side, span, share in _sides(layout):
        if span <= c:
            raise ExleafError(f"the {side} hanger ({span} m) lies inside the clamp ({c} m)")
        s = np.linspace(c, span, n)
        t = np.array([main.thickness_at(float(si)) for si in s])
        f = share * (span - s) * E * t / (2.0 * EI(s))
        clamp = max(clamp, float(f[0]))
        i = int(np.argmax(f))
        if f[i] > peak[0]:
            peak = (float(f[i]), float(s[i]), side)
    return {"clamp": clamp, "peak": peak[0], "peak_s": peak[1], "peak_side": peak[2]}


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
    return {"static": float(static), "max": top, "min": float(stress.min()), "damage": damage,
            "life_h": float(duration / damage / 3600.0) if damage > 0 else math.inf, "warnings": warnings}


def redesign(spring, static: float, peak: float, static_limit: float = STATIC_LIMIT,
             peak_limit: float = PEAK_LIMIT, step: float = 0.5e-3) -> dict:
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
    return {"ratio": ratio, "thickness": t_new, "leaves": int(math.ceil(n / ratio ** 3 - 1e-9)),
            "width": width / ratio ** 3, "static": static * ratio, "peak": peak * ratio}
