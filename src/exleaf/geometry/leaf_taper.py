r"""The drawing of a tapered (parabolic) leaf: centre thickness, end thickness, where the taper runs.

A parabolic leaf is thick over its clamped centre and thins towards its ends so that the bending
stress along it is nearly constant under a load at its tip.  For a cantilever of width ``w``
loaded at its tip ``l_t`` the bending moment is ``F·(l_t − s)`` and the stress
``6 F (l_t − s) / (w t²)``, so constant stress needs ``t(s)² ∝ l_t − s``: the thickness varies as
the square root of the distance from the tip.  Real leaves keep a constant centre (where the
U-bolts clamp them) and a constant end thickness (for the shear at the tip and the eye), so a
drawing gives four numbers per leaf: centre thickness ``t_c``, end thickness ``t_e``, the taper
start ``s_1`` (end of the constant centre, from the seat) and the taper end ``s_2`` where the
thickness reaches ``t_e``::

    t(s) = t_c                                           s <= s_1
    t(s) = sqrt(t_c² − (t_c² − t_e²)·(s − s_1)/(s_2 − s_1))   s_1 < s < s_2
    t(s) = t_e                                           s_2 <= s <= tip

Without ``s_2`` the taper is the constant-stress one aimed at the leaf's own tip,
``t² ∝ (tip − s)``: ``s_2 = s_1 + (tip − s_1)·(1 − t_e²/t_c²)``.  This is how spring-design
practice describes parabolic leaves (the taper defined from the leaf end, constant-thickness
centre and end portions; see the study 02 page for the sources).  The leaves of a parabolic
spring are separated by liners and touch only at the clamp and at the tips of the shorter leaves.

:meth:`LeafTaper.leaves` draws the leaves of a spring from this description and the leaf half
lengths, for the tip-coupled beam theory of :func:`exleaf.geometry.beam.tip_coupled_stiffness`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ExleafError
from ..validate import check_keys, number

_KEYS = {"centre_thickness", "end_thickness", "taper_start", "taper_end"}


@dataclass(frozen=True)
class LeafTaper:
    """A drawing's description of tapered leaves (see the module notes).

    Attributes
    ----------
    centre_thickness : float
        ``t_c`` [m] over the constant centre.
    end_thickness : float
        ``t_e`` [m] from the taper end to the tip, ``0 < t_e <= t_c``.
    taper_start : float
        ``s_1`` [m] from the seat: where the taper begins (half the constant centre's length).
    taper_end : tuple of float
        ``s_2`` [m] of each leaf, master first, or ``()``: the constant-stress taper aimed at
        each leaf's tip.
    """

    centre_thickness: float
    end_thickness: float
    taper_start: float
    taper_end: tuple = ()

    def __post_init__(self):
        t_c = number("taper centre_thickness [m]", self.centre_thickness, positive=True)
        t_e = number("taper end_thickness [m]", self.end_thickness, positive=True)
        if t_e > t_c:
            raise ExleafError(f"taper: end_thickness {t_e:g} m is thicker than centre_thickness {t_c:g} m")
        s_1 = number("taper taper_start [m]", self.taper_start, nonneg=True)
        if not isinstance(self.taper_end, (list, tuple)):
            raise ExleafError("taper: taper_end must be a list, one taper end [m] per leaf (master first)")
        ends = tuple(number("taper taper_end [m]", s, positive=True) for s in self.taper_end)
        if any(s <= s_1 for s in ends):
            raise ExleafError(f"taper: every taper_end must lie beyond taper_start = {s_1:g} m, got {ends}")
        for name, v in (("centre_thickness", t_c), ("end_thickness", t_e), ("taper_start", s_1), ("taper_end", ends)):
            object.__setattr__(self, name, v)

    def ends(self, half_lengths) -> tuple:
        """Taper end ``s_2`` [m] of each leaf of half lengths ``half_lengths`` [m] (master first)."""
        if self.taper_end:
            if len(self.taper_end) != len(half_lengths):
                raise ExleafError(f"taper: {len(self.taper_end)} taper_end values for {len(half_lengths)} leaves")
            ends = self.taper_end
        else:
            keep = 1.0 - (self.end_thickness / self.centre_thickness) ** 2
            ends = tuple(self.taper_start + (h - self.taper_start) * keep for h in half_lengths)
        for h, s_2 in zip(half_lengths, ends):
            if h <= self.taper_start or s_2 > h + 1e-12:
                raise ExleafError(f"taper: a leaf of half length {h:g} m cannot hold a taper from {self.taper_start:g} m to {s_2:g} m")
        return ends

    def leaves(self, half_lengths) -> tuple:
        """The drawn leaves (unit width; master first, the others touching it only at their tips)."""
        return tuple(
            DrawnLeaf(float(h), self, float(s_2), "full" if i == 0 else "tip")
            for i, (h, s_2) in enumerate(zip(half_lengths, self.ends(half_lengths)))
        )

    @property
    def label(self) -> str:
        return f"tapered {self.centre_thickness * 1e3:g} to {self.end_thickness * 1e3:g} mm from {self.taper_start * 1e3:g} mm"

    def to_dict(self) -> dict:
        d = {"centre_thickness": self.centre_thickness, "end_thickness": self.end_thickness, "taper_start": self.taper_start}
        if self.taper_end:
            d["taper_end"] = list(self.taper_end)
        return d


def taper_from_dict(d) -> LeafTaper:
    """A :class:`LeafTaper` from ``{"centre_thickness": m, "end_thickness": m, "taper_start": m[,
    "taper_end": [m per leaf]]}`` (one-line :class:`ExleafError` on anything else)."""
    if isinstance(d, LeafTaper):
        return d
    if not isinstance(d, dict):
        raise ExleafError('layout law taper must be an object {"centre_thickness": m, "end_thickness": m, "taper_start": m}')
    check_keys(d, _KEYS, "layout law taper")
    missing = sorted({"centre_thickness", "end_thickness", "taper_start"} - set(d))
    if missing:
        raise ExleafError(f"layout law taper needs {', '.join(missing)} [m]")
    return LeafTaper(d["centre_thickness"], d["end_thickness"], d["taper_start"], d.get("taper_end", ()))


@dataclass(frozen=True)
class DrawnLeaf:
    """One leaf drawn from a :class:`LeafTaper`, with the attributes the beam theory of
    :mod:`exleaf.geometry.hanger` reads (``half_length``, ``width``, ``contact``, ``thickness_at``)."""

    half_length: float
    taper: LeafTaper
    taper_end: float
    contact: str = "tip"
    width: float = 1.0

    def thickness_at(self, s: float) -> float:
        """Thickness [m] at ``|s|`` [m] from the seat."""
        tp, s = self.taper, abs(s)
        if s <= tp.taper_start:
            return tp.centre_thickness
        if s >= self.taper_end:
            return tp.end_thickness
        drop = (tp.centre_thickness**2 - tp.end_thickness**2) * (s - tp.taper_start) / (self.taper_end - tp.taper_start)
        return float(np.sqrt(tp.centre_thickness**2 - drop))


def taper_of_spring(spec):
    """``(LeafTaper, half lengths)`` read off a spring file's tapered leaves, or ``None``.

    The drawing's numbers of :mod:`exleaf.geometry.stack` leaves whose profiles share one centre
    thickness (held from the seat to ``taper_start``) and one end thickness, the shorter leaves
    touching at their tips (a parabolic spring); ``None`` for any other stack.
    """
    leaves = tuple(spec.leaves)
    if not all(isinstance(lf.thickness, tuple) for lf in leaves) or any(lf.contact != "tip" for lf in leaves[1:]):
        return None
    t_c, t_e = leaves[0].thickness[0][1], leaves[0].thickness[-1][1]
    if t_e >= t_c or any(lf.thickness[0][1] != t_c or lf.thickness[-1][1] != t_e for lf in leaves):
        return None
    starts = {max(s for s, t in lf.thickness if t == t_c) for lf in leaves}
    if len(starts) != 1:
        return None
    return LeafTaper(t_c, t_e, starts.pop()), tuple(lf.half_length for lf in leaves)
