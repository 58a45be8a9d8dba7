r"""The leaves' own mass lumped on two coordinates: the axle seat and the chassis (both hangers).

A massless connector between seat and chassis has no inertia; the leaves of a real spring do.
With the leaves' deflection approximated by one shape ``phi(s)`` (``s`` the distance from the
seat along the spring) between the seat's vertical displacement ``z_s`` and the hangers' ``z_c``,
a point of a leaf moves by ``phi(s)·z_s + (1 − phi(s))·z_c``, and the leaves' kinetic energy is
that of the consistent (Rayleigh) mass matrix

.. math::

    M_{ss} = \int m\,\phi^2\,ds,\qquad M_{sc} = \int m\,\phi(1-\phi)\,ds,\qquad
    M_{cc} = \int m\,(1-\phi)^2\,ds,

``m(s)`` the mass per length of the leaves that reach ``s`` (density × width × thickness,
summed over the leaves), the integrals over both halves of the spring.  The entries add up to
the leaves' mass (``M_ss + 2 M_sc + M_cc = ∫ m ds``).  The shape is the static deflection of
the seat-loaded beam of :mod:`exleaf.geometry.beam` (:func:`~exleaf.geometry.beam.seat_load_shapes`:
the stack's layered ``EI(s)``, the leaves sliding on each other; a clamped seat holds ``phi = 1``
over the clamp), continued straight beyond a hanger (a leaf's overhang carries no load).  The
shape is the spring's, not fitted to any dynamic response: it leaves out the leaves' own modes.

Equations of motion with it (vertical, up positive, ``a_s`` and ``a_c`` the seat's and the
chassis' accelerations, ``F`` the connector's force, compression negative): the actuator's force
on the spring is ``F − M_ss a_s − M_sc a_c`` and the hangers' vertical force on the chassis
``−F − M_sc a_s − M_cc a_c`` (each hanger its own half's ``M_sc`` and ``M_cc``); their sum is
minus the leaves' momentum rate.  Nothing here imports Exudyn.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ExleafError
from ..validate import number
from .beam import layered_bending_stiffness, seat_load_shapes
from .stack import SpringStack

SEATS = ("clamped", "pinned")


@dataclass(frozen=True)
class LeafMass:
    """Consistent mass of the leaves on the seat and chassis coordinates, per half [kg].

    Attributes
    ----------
    front, rear : tuple of float
        ``(M_ss, M_sc, M_cc)`` of the half towards the front (rear) hanger [kg].
    """

    front: tuple
    rear: tuple

    @property
    def seat(self) -> float:
        """``M_ss`` [kg]."""
        return self.front[0] + self.rear[0]

    @property
    def coupling(self) -> float:
        """``M_sc`` [kg]."""
        return self.front[1] + self.rear[1]

    @property
    def chassis(self) -> float:
        """``M_cc`` [kg]."""
        return self.front[2] + self.rear[2]

    @property
    def total(self) -> float:
        """The leaves' mass, ``M_ss + 2 M_sc + M_cc`` [kg]."""
        return self.seat + 2.0 * self.coupling + self.chassis

    def matrix(self) -> np.ndarray:
        """``[[M_ss, M_sc], [M_sc, M_cc]]`` [kg] (seat, chassis)."""
        return np.array([[self.seat, self.coupling], [self.coupling, self.chassis]])


def _phi_on(s, shape):
    """The shape ``(s_beam, phi, tail_slope)`` at distances ``s`` [m], straight beyond the hanger."""
    s_beam, phi, tail = shape
    span = s_beam[-1]
    return np.where(s <= span, np.interp(s, s_beam, phi), tail * (s - span))


def leaf_mass(spring: SpringStack, a: float, b: float, seat: str = "clamped", n: int = 4001) -> LeafMass:
    """The leaves' consistent mass on the seat and chassis coordinates (see the module notes).

    Parameters
    ----------
    spring : SpringStack
        The leaves (half-lengths, widths, thickness profiles), clamp and material (``E``,
        ``density``).
    a, b : float
        Distances from the seat to the front and rear hangers [m] (the main leaf reaches both).
    seat : {"clamped", "pinned"}
        Beam of the shape: the clamp holds the leaves over its half-length, or a simply
        supported beam under a point load at the seat.
    n : int
        Grid points per half for the beam and for the integrals.

    Returns
    -------
    LeafMass
    """
    if not isinstance(spring, SpringStack):
        raise ExleafError(f"leaf mass needs a SpringStack, got {type(spring).__name__}")
    if seat not in SEATS:
        raise ExleafError(f"seat must be one of {', '.join(SEATS)}, got {seat!r}")
    a, b = number("front span a", a, positive=True), number("rear span b", b, positive=True)
    if not (isinstance(n, int) and n >= 101):
        raise ExleafError(f"n must be an integer >= 101, got {n!r}")
    c = spring.clamp.half_length if seat == "clamped" else 0.0
    main = spring.leaves[0].half_length
    if max(a, b) > main + 1e-12:
        raise ExleafError(f"the main leaf (half-length {main} m) does not reach a hanger at a = {a} m, b = {b} m")
    if c >= min(a, b):
        raise ExleafError(f"the clamp (half-length {c} m) reaches a hanger at a = {a} m, b = {b} m")
    rho = spring.material.density
    shapes = seat_load_shapes(a, b, seat, c, layered_bending_stiffness(spring.leaves, spring.material.E), n)
    halves = []
    for span, shape in zip((a, b), shapes):
        tips = [lf.half_length for lf in spring.leaves]
        s = np.unique(np.concatenate([np.linspace(0.0, main, n), tips, [c, span]]))
        phi = _phi_on(s, shape)
        entries = np.zeros(3)
        for lf in spring.leaves:
            on = s <= lf.half_length + 1e-12
            si = s[on]
            m = rho * lf.width * np.array([lf.thickness_at(float(x)) for x in si])
            p = phi[on]
            entries += [np.trapezoid(m * p * p, si), np.trapezoid(m * p * (1.0 - p), si), np.trapezoid(m * (1.0 - p) ** 2, si)]
        halves.append(tuple(float(e) for e in entries))
    return LeafMass(*halves)


__all__ = ["LeafMass", "SEATS", "leaf_mass"]
