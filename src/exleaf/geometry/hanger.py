r"""Hanger geometry: where a simply supported leaf spring touches its hangers as it deflects.

The spring rests on two hangers fixed to the chassis, a front one at spacing ``a`` and a rear one
at spacing ``b`` from the axle seat (seed §4, Figs 3.24–3.25).  On a curved hanger the contact
point moves along the hanger's face as the spring's end slope changes, so the spans ``a``, ``b``
and the loaded length ``L = a + b`` depend on the seat deflection ``δ``; this module turns
(hanger profiles, the spring's free camber, ``δ``) into ``a(δ)``, ``b(δ)``, ``L(δ)``, the contact
points and the directions of the hanger forces.  Nothing here imports Exudyn.

Frame and signs
---------------
The leaf-stack rig's frame (:mod:`exleaf.exudyn.leafstack`), in metres: ``x`` along the spring
from the rear hanger towards the front hanger, seat at ``x = 0``, front contact at ``x = +a``,
rear contact at ``x = −b``; ``z`` up, the free spring's seat at ``z = 0``.  The seat is pushed
down: compression is negative (``δ < 0``, force ``F < 0``), the exleaf convention.  A vehicle
(chassis above, hangers above the spring's ends, axle pushing the seat up) is the mirror image in
``z``; spans and loaded length are the same.

The *end slope* ``θ`` [rad] at either end is the angle by which the spring rises from its contact
point towards the seat: an arched free spring has ``θ_front,0 > 0`` and ``θ_rear,0 > 0``, and
compression lowers both.  The layout ``(a, b)`` of a :class:`Hangers` set is where the free
spring (``δ = 0``) touches, for every profile (the rig places its hangers so).

Free camber
-----------
The free spring's main leaf is a circular arc of radius ``camber_radius`` ``ρ`` with its apex at
the seat (the leaf-stack rig's shape; ``None``: a straight free spring), so the free end slopes
are ``sin θ_front,0 = a/ρ`` and ``sin θ_rear,0 = b/ρ``, and the free curvature is ``κ0 = 1/ρ``.

A leaf stack is built on that arc, but its leaves have *nip* (extra free curvature, see
:mod:`exleaf.geometry.stack`): clamped together, the nipped leaves bend the main leaf further, so the
unloaded, assembled spring's ends are steeper and lower than the built arc's.  Where the leaves
touch along their length they share one curvature change ``Δκ(s)``, and with no load the
moments ``EI_i(s)·(Δκ − nip_i)`` of the leaves reaching ``s`` sum to zero::

    Δκ(s) = Σ EI_i(s)·nip_i / Σ EI_i(s)        (outside the clamp; 0 inside it)

which adds ``Δθ = ∫_0^a Δκ ds`` to the free end slope and ``Δz = −∫_0^a Δθ(s) ds`` to the free
end height (:func:`exleaf.geometry.beam.nip_preload`; ``preload`` of :class:`HangerGeometry`).  For the leaf-stack
multi-leaf spring this is about 2.4° at the hangers.

End slopes (beam theory)
------------------------
``seat="pinned"`` (the beam of Eq. 3.6: point load, the seat free to rotate).  A simply
supported beam of span ``L = a + b``, load ``P`` at ``a`` from the front support, has (Gere, the
seed's Eq. 3.5, ``u`` measured from the front support)::

    v(u) = −P·b·u·(L² − b² − u²) / (6·L·EI)                      (0 ≤ u ≤ a)

so the seat deflection is ``δ = v(a) = −P·a²·b²/(3·L·EI)`` (using ``L² − a² − b² = 2ab``) and
the slope at the front support is ``v'(0) = −P·b·(L² − b²)/(6·L·EI) = −P·a·b·(a + 2b)/(6·L·EI)``
(using ``L² − b² = a·(a + 2b)``).  Their ratio is independent of ``EI`` and ``P``::

    v'(0) / δ = (a + 2b) / (2·a·b)

``v'(0)`` is the change of the rise from the front support towards the load, so
``Δθ_front = δ·(a + 2b)/(2ab)``; swapping ``a`` and ``b`` gives the rear.  With the free slopes
superposed (linear theory: the deflection adds to the free shape, the supports stay put)::

    θ_front(δ) = θ_front,0 + δ·(a + 2b)/(2ab)
    θ_rear(δ)  = θ_rear,0  + δ·(b + 2a)/(2ab)

with ``a``, ``b`` the free-state spans.  For ``a = b`` both gains are ``3/(2a)``, the tip slope
of a cantilever of length ``a``, as symmetry demands.

``seat="clamped"`` (the leaf-stack rig: the centre clamp, half-length ``c``, holds the leaves'
slope at the seat).  Each side is a cantilever of free length ``l = a − c`` (``b − c``) from the
clamp to the hanger; a cantilever whose tip moves by ``Δ`` relative to its root turns its tip by
``3Δ/(2l)``, so ``Δθ_front = 3δ/(2(a − c))`` and ``Δθ_rear = 3δ/(2(b − c))``.  The two seat
models agree for ``a = b``, ``c = 0``.  ``tests/unit/test_hanger.py`` checks both against a
numerical integration of the moment–curvature relation.  Both assume a uniform ``EI``; a leaf
stack is stiffer near the seat, which turns the ends faster (a beam of uniform strength,
``EI ∝`` distance from the tip, turns them by ``2Δ/l``).

Profiles and contact points
---------------------------
``arc`` (radius ``R >= 0``, ``0``: a knife edge): the hanger's face is a circle, convex towards
the spring; the spring's lower surface is tangent to it.  A line of slope angle ``α`` touches
the circle of centre ``C`` at ``C + R·(−sin α, cos α)``; at the front ``α = −θ_front``, at the
rear ``α = θ_rear``; the circles are placed so that the free spring touches at the layout
points, hence::

    a(δ) = a + R·(sin θ_front(δ) − sin θ_front,0)
    b(δ) = b + R·(sin θ_rear(δ)  − sin θ_rear,0)
    z_contact(δ) = z_contact(0) + R·(cos θ(δ) − cos θ_0)

As the spring is compressed and flattens, the contacts roll inwards, the loaded length falls
and the spring stiffens (a progressive spring); ``a(δ) − a`` is proportional to ``R``, zero on
a knife edge.

``flat``: the spring's end slides on a flat, level face.  The contact is the spring's end, which
moves outward as the camber flattens (the leaf's length is fixed while its arch flattens).  For
an inextensible shallow arch, linear in the deflection ``w`` (shallow-arch theory)::

    Δa = −∫_{0}^{a} z0'·w' dx,     z0' = −κ0·x

Integrating by parts (``w = 0`` at the support, ``w = δ`` and ``z0' = 0`` at the seat,
``z0'' = −κ0``) gives ``Δa = −κ0·∫_{0}^{a} w dx``, with ``∫ w dx = δ·a·(a + 4b)/(8b)`` for
the pinned seat and ``δ·(c + 5(a − c)/8)`` for the clamped one; the rear by symmetry.  With no
camber the spans do not change.  The quadratic sag term ``−∫ w'²/2`` (the ends pulled in by the
deflection itself) is of the order linear beam theory neglects, and is left out as the end-slope
formulas leave it out.

Varying bending stiffness
-------------------------
A leaf stack is stiffer near the seat.  Given ``EI(s)`` the same two beams are integrated
numerically (:func:`exleaf.geometry.beam.beam_gains`);
:func:`exleaf.geometry.beam.layered_bending_stiffness` gives the stack's ``EI(s)`` with the
leaves sliding freely on each other, and :func:`exleaf.geometry.hanger_files.geometry_for_spring`
builds the geometry of a spring described by :mod:`exleaf.geometry.stack` either as built
(clamped seat, layered ``EI``) or with the design formulas above as written (pinned seat,
uniform ``EI``).  The spans used in
the gains are the free-state ones throughout (linear theory).

Hanger forces
-------------
Frictionless hangers: the force on the spring acts along the contact normal, from the hanger
into the spring: ``(sin θ_front, cos θ_front)`` at the front and ``(−sin θ_rear, cos θ_rear)``
at the rear on an arc, ``(0, 1)`` on a flat face.  The seat carries the vertical force ``F``
and whatever horizontal force balances the hangers'.  With a pinned seat it transmits no moment
(vertical and moment balance fix the two normal forces); with a clamped seat the vertical
forces share as the two cantilevers' stiffnesses, ``1/(a − c)³ : 1/(b − c)³`` for a uniform
beam, ``1/C(a) : 1/C(b)`` with ``C(l) = ∫_c^l (l − s)²/EI(s) ds`` for a given ``EI(s)``
(:func:`exleaf.geometry.loaded_length.cantilever_compliance`), and the seat takes the moment.  A
measured share (``vertical_share``: the front hanger's part of the vertical seat force, fitted to
records with hanger forces,
:func:`exleaf.geometry.hanger_split.fit_vertical_share`) replaces the beam theory's where the stack's nips, partial leaf
contact and rolling contacts make it differ.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ExleafError
from ..validate import number
from .beam import beam_gains
from .layout import Layout
from .loaded_length import cantilever_compliance, stiffness_ratio_array

HANGER_KINDS = ("flat", "arc")

SEAT_KINDS = ("pinned", "clamped")

#: Largest free end slope accepted [rad]: beyond it the shallow-arch formulas mean nothing.
MAX_FREE_SLOPE = 0.7


@dataclass(frozen=True)
class HangerProfile:
    """The face of one hanger.

    Attributes
    ----------
    kind : {"flat", "arc"}
        ``flat``: level face, the spring's end slides on it; ``arc``: circular arc, convex
        towards the spring, the spring's end rolls and slides on it.
    radius : float or None
        Arc radius R [m], ``>= 0`` (0: knife edge, a fixed contact point); ``None`` for a flat
        face.
    """

    kind: str
    radius: float | None = None

    def __post_init__(self):
        if self.kind not in HANGER_KINDS:
            raise ExleafError(f"unknown hanger profile {self.kind!r}; known: {', '.join(HANGER_KINDS)}")
        if self.kind == "flat":
            if self.radius is not None:
                raise ExleafError("a flat hanger has no radius")
        else:
            if self.radius is None:
                raise ExleafError("an arc hanger needs a radius [m]")
            r = number("hanger radius", self.radius)
            if r < 0:
                raise ExleafError(f"hanger radius must be >= 0 (0: knife edge), got {r} m")
            object.__setattr__(self, "radius", r)

    @classmethod
    def from_dict(cls, d, where: str = "hanger") -> "HangerProfile":
        if not isinstance(d, dict):
            raise ExleafError(f'{where} must be an object {{"kind": ..., "radius": m}}')
        unknown = sorted(set(d) - {"kind", "radius"})
        if unknown:
            raise ExleafError(f"{where}: unknown key(s) {', '.join(unknown)}")
        if "kind" not in d:
            raise ExleafError(f"{where} has no 'kind'")
        return cls(d["kind"], d.get("radius"))

    def to_dict(self) -> dict:
        return {"kind": self.kind} if self.radius is None else {"kind": self.kind, "radius": self.radius}

    @property
    def label(self) -> str:
        """``flat`` or ``R=<mm>`` (the key used in result files)."""
        return "flat" if self.kind == "flat" else f"R={self.radius * 1e3:g}"


@dataclass(frozen=True)
class Hangers:
    """A pair of hangers fixed to the chassis.

    Attributes
    ----------
    layout : Layout
        Free-state spans: where the unloaded spring touches, front ``a`` and rear ``b`` [m].
    front, rear : HangerProfile
        Faces of the front and rear hanger.
    source : str
        Where the geometry comes from (required, non-empty).
    name : str
        Short name, e.g. the data file's stem.
    """

    layout: Layout
    front: HangerProfile
    rear: HangerProfile
    source: str
    name: str = ""

    def __post_init__(self):
        if not isinstance(self.layout, Layout):
            raise ExleafError("hanger layout must be a Layout")
        for end in ("front", "rear"):
            if not isinstance(getattr(self, end), HangerProfile):
                raise ExleafError(f"{end} hanger must be a HangerProfile")
        if not isinstance(self.source, str) or not self.source.strip():
            raise ExleafError("hanger geometry needs a non-empty 'source'")

    @property
    def label(self) -> str:
        """``flat``, ``R=<mm>`` or ``<front>/<rear>`` when the two differ."""
        f, r = self.front.label, self.rear.label
        return f if f == r else f"{f}/{r}"

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "source": self.source,
            "layout": {"a": self.layout.a, "b": self.layout.b},
            "front": self.front.to_dict(),
            "rear": self.rear.to_dict(),
        }


@dataclass(frozen=True)
class HangerState:
    """Geometry at a set of seat deflections (arrays of the shape of ``delta``).

    Attributes
    ----------
    delta : ndarray
        Seat deflection [m], compression negative.
    a, b, L : ndarray
        Front span, rear span, loaded length [m].
    theta_front, theta_rear : ndarray
        End slopes [rad], rise from the contact towards the seat.
    front_contact, rear_contact : tuple of ndarray
        Contact points ``(x, z)`` [m] in the rig frame (front ``x = +a``, rear ``x = −b``).
    front_normal, rear_normal : tuple of ndarray
        Unit directions ``(x, z)`` of the (frictionless) hanger forces on the spring.
    """

    delta: np.ndarray
    a: np.ndarray
    b: np.ndarray
    L: np.ndarray
    theta_front: np.ndarray
    theta_rear: np.ndarray
    front_contact: tuple
    rear_contact: tuple
    front_normal: tuple
    rear_normal: tuple


@dataclass(frozen=True)
class HangerGeometry:
    """A spring of given free camber on a pair of hangers.

    Parameters
    ----------
    hangers : Hangers
        Profiles and free-state spans.
    camber_radius : float or None
        Radius ρ [m] of the free main leaf's arc, apex at the seat; ``None``: straight.
    seat : {"pinned", "clamped"}
        Seat boundary condition of the beam model (module notes): ``pinned`` is the beam of
        Eq. 3.6 and the module notes' end-slope formulas; ``clamped`` holds the slope over the clamp.
    clamp_half_length : float
        Half the clamped length c [m] (``clamped`` seat only), ``0 <= c < min(a, b)``.
    bending_stiffness : callable, optional
        ``EI(s)`` [N·m²] at distance ``s`` [m] from the seat, vectorised (a leaf stack: larger
        near the seat).  ``None``: uniform, and the closed forms of the module notes hold;
        otherwise the same beam is integrated numerically (:func:`exleaf.geometry.beam.beam_gains`).
    response : tuple, optional
        ``((gain_front, gain_rear), (area_front, area_rear))`` from another beam computation
        (e.g. :func:`exleaf.geometry.beam.tip_coupled_response`): ``∂θ/∂δ`` [rad/m] and ``∫ w dx / δ`` [m] per side.
    preload : tuple, optional
        ``((dθ_front, dθ_rear), (dz_front, dz_rear))``: how the assembled, unloaded spring's
        ends depart from the built arc at the free spans, slope [rad] and height [m]
        (:func:`exleaf.geometry.beam.nip_preload`); default none.
    vertical_share : float, optional
        The front hanger's share of the vertical seat force, ``0 < share < 1`` (``clamped`` seat
        only; a pinned seat's share follows from statics); ``None``: the cantilevers' stiffness
        ratio.

    Examples
    --------
    A symmetric spring (a = b = 0.5 m, camber radius 2.5 m) on 100 mm arcs, pressed down 40 mm:

    >>> from exleaf.params import Layout
    >>> arc = HangerProfile("arc", 0.100)
    >>> g = HangerGeometry(Hangers(Layout(0.5, 0.5), arc, arc, source="example"), 2.5)
    >>> a, b = g.spans(-0.040)
    >>> round(float(a), 4), round(float(b), 4)           # contacts rolled 11.9 mm inwards
    (0.4881, 0.4881)
    """

    hangers: Hangers
    camber_radius: float | None = None
    seat: str = "pinned"
    clamp_half_length: float = 0.0
    bending_stiffness: object = None
    response: tuple | None = None
    preload: tuple | None = None
    vertical_share: float | None = None

    def __post_init__(self):
        if not isinstance(self.hangers, Hangers):
            raise ExleafError("HangerGeometry needs a Hangers object")
        a, b = self.layout.a, self.layout.b
        if self.camber_radius is not None:
            rho = number("camber_radius", self.camber_radius)
            if rho <= 0:
                raise ExleafError(f"camber_radius must be positive (None: straight), got {rho} m")
            object.__setattr__(self, "camber_radius", rho)
            if max(a, b) / rho > math.sin(MAX_FREE_SLOPE):
                raise ExleafError(f"camber radius {rho} m gives free end slopes beyond the shallow-arch range (|θ0| <= {MAX_FREE_SLOPE} rad)")
        if self.seat not in SEAT_KINDS:
            raise ExleafError(f"seat must be one of {', '.join(SEAT_KINDS)}, got {self.seat!r}")
        c = number("clamp_half_length", self.clamp_half_length)
        if self.seat == "pinned" and c != 0.0:
            raise ExleafError("a pinned seat has no clamp length")
        if not 0.0 <= c < min(a, b):
            raise ExleafError(f"clamp_half_length must lie in [0, min(a, b)), got {c} m")
        object.__setattr__(self, "clamp_half_length", c)
        if self.bending_stiffness is not None:
            if not callable(self.bending_stiffness):
                raise ExleafError("bending_stiffness must be a callable EI(s) [N*m^2]")
            if self.response is not None:
                raise ExleafError("give either bending_stiffness or response, not both")
            object.__setattr__(self, "_numeric", beam_gains(a, b, self.seat, c, self.bending_stiffness))
            if self.seat == "clamped":
                object.__setattr__(self, "_side_stiffness", tuple(1.0 / cantilever_compliance(span, self.bending_stiffness, c) for span in (a, b)))
        elif self.response is not None:
            try:
                (gf, gr), (af, ar) = self.response
                numeric = ((number("gain", gf), number("gain", gr)), (number("area", af), number("area", ar)))
            except (TypeError, ValueError):
                raise ExleafError("response must be ((gain_front, gain_rear), (area_front, area_rear))") from None
            if min(numeric[0]) <= 0 or min(numeric[1]) <= 0:
                raise ExleafError("response gains and areas must be positive")
            object.__setattr__(self, "_numeric", numeric)
        pre = ((0.0, 0.0), (0.0, 0.0)) if self.preload is None else self.preload
        try:
            (sf, sr), (zf, zr) = pre
            pre = ((number("preload slope", sf), number("preload slope", sr)), (number("preload height", zf), number("preload height", zr)))
        except (TypeError, ValueError):
            raise ExleafError("preload must be ((dtheta_front, dtheta_rear), (dz_front, dz_rear))") from None
        object.__setattr__(self, "_preload", pre)
        if not hasattr(self, "_side_stiffness"):
            object.__setattr__(self, "_side_stiffness", ((a - c) ** -3, (b - c) ** -3))
        if self.vertical_share is not None:
            share = number("vertical_share", self.vertical_share)
            if self.seat != "clamped":
                raise ExleafError("vertical_share needs a clamped seat (a pinned seat's share follows from statics)")
            if not 0.0 < share < 1.0:
                raise ExleafError(f"vertical_share must lie in (0, 1), got {share}")
            object.__setattr__(self, "vertical_share", share)

    @property
    def beam_share(self) -> float:
        """The front hanger's share of the vertical seat force by the cantilevers' stiffnesses
        (clamped seat, beam theory)."""
        kf, kr = self._side_stiffness
        return kf / (kf + kr)

    @property
    def front_share(self) -> float:
        """The front hanger's share of the vertical seat force (clamped seat): the measured
        ``vertical_share`` where given, else :attr:`beam_share`."""
        return self.beam_share if self.vertical_share is None else self.vertical_share

    # free shape ------------------------------------------------------------------------------
    @property
    def layout(self) -> Layout:
        return self.hangers.layout

    @property
    def free_curvature(self) -> float:
        """κ0 = 1/ρ [1/m] of the free arc (0 for a straight spring)."""
        return 0.0 if self.camber_radius is None else 1.0 / self.camber_radius

    @property
    def free_slopes(self) -> tuple[float, float]:
        """Free end slopes ``(θ_front,0, θ_rear,0)`` [rad]: ``arcsin(a/ρ)``, ``arcsin(b/ρ)``,
        plus the nip preload's ``dθ``."""
        k = self.free_curvature
        (pf, pr), _ = self._preload
        return math.asin(self.layout.a * k) + pf, math.asin(self.layout.b * k) + pr

    def free_height(self, x):
        """Height [m] of the built arc at ``x`` [m] from the seat (``<= 0``; without preload)."""
        x = np.asarray(x, dtype=float)
        if self.camber_radius is None:
            return np.zeros_like(x)
        rho = self.camber_radius
        return -(rho - np.sqrt(rho * rho - x * x))

    @property
    def slope_gains(self) -> tuple[float, float]:
        """``(∂θ_front/∂δ, ∂θ_rear/∂δ)`` [rad/m] of the seat model (module notes)."""
        if self.bending_stiffness is not None or self.response is not None:
            return self._numeric[0]
        a, b = self.layout.a, self.layout.b
        if self.seat == "pinned":
            return (a + 2.0 * b) / (2.0 * a * b), (b + 2.0 * a) / (2.0 * a * b)
        c = self.clamp_half_length
        return 1.5 / (a - c), 1.5 / (b - c)

    def _deflection_areas(self) -> tuple[float, float]:
        """``∫ w dx / δ`` [m] over the front and the rear part of the beam."""
        if self.bending_stiffness is not None or self.response is not None:
            return self._numeric[1]
        a, b = self.layout.a, self.layout.b
        if self.seat == "pinned":
            return a * (a + 4.0 * b) / (8.0 * b), b * (b + 4.0 * a) / (8.0 * a)
        c = self.clamp_half_length
        return c + 5.0 * (a - c) / 8.0, c + 5.0 * (b - c) / 8.0

    # geometry at a deflection ---------------------------------------------------------------
    def end_slopes(self, delta):
        """End slopes ``(θ_front, θ_rear)`` [rad] at seat deflection ``delta`` [m]."""
        d = np.asarray(delta, dtype=float)
        (tf0, tr0), (gf, gr) = self.free_slopes, self.slope_gains
        return tf0 + d * gf, tr0 + d * gr

    def _span_changes(self, d, theta_f, theta_r):
        out = []
        for prof, theta, theta0, area in zip((self.hangers.front, self.hangers.rear), (theta_f, theta_r), self.free_slopes, self._deflection_areas()):
            if prof.kind == "arc":
                out.append(prof.radius * (np.sin(theta) - math.sin(theta0)))
            else:
                out.append(-self.free_curvature * area * d)
        return out

    def spans(self, delta):
        """Spans ``(a(δ), b(δ))`` [m] at seat deflection ``delta`` [m] (scalar or array)."""
        d = np.asarray(delta, dtype=float)
        theta_f, theta_r = self.end_slopes(d)
        da, db = self._span_changes(d, theta_f, theta_r)
        return self.layout.a + da, self.layout.b + db

    def loaded_length(self, delta):
        """Loaded length ``L(δ) = a(δ) + b(δ)`` [m]."""
        a, b = self.spans(delta)
        return a + b

    def stiffness_ratio(self, delta, layout_ref: Layout | None = None):
        """``s(δ) = k(a(δ), b(δ)) / k(layout_ref)`` by Eq. 3.8 (default reference: free spans)."""
        a, b = self.spans(delta)
        return stiffness_ratio_array(a, b, self.layout if layout_ref is None else layout_ref)

    def state(self, delta) -> HangerState:
        """Everything at once: spans, slopes, contact points and force directions."""
        d = np.asarray(delta, dtype=float)
        theta_f, theta_r = self.end_slopes(d)
        da, db = self._span_changes(d, theta_f, theta_r)
        a, b = self.layout.a + da, self.layout.b + db
        tf0, tr0 = self.free_slopes
        zf, nf = self._contact_z_and_normal(self.hangers.front, theta_f, tf0, self.layout.a, +1.0)
        zr, nr = self._contact_z_and_normal(self.hangers.rear, theta_r, tr0, self.layout.b, -1.0)
        return HangerState(
            delta=d,
            a=a,
            b=b,
            L=a + b,
            theta_front=theta_f,
            theta_rear=theta_r,
            front_contact=(a, zf),
            rear_contact=(-b, zr),
            front_normal=nf,
            rear_normal=nr,
        )

    def _contact_z_and_normal(self, prof: HangerProfile, theta, theta0, span0, side: float):
        dz_front, dz_rear = self._preload[1]
        z0 = float(self.free_height(span0)) + (dz_front if side > 0 else dz_rear)
        if prof.kind == "arc":
            z = z0 + prof.radius * (np.cos(theta) - math.cos(theta0))
            return z, (side * np.sin(theta), np.cos(theta))
        return np.full_like(theta, z0), (np.zeros_like(theta), np.ones_like(theta))

    def hanger_forces(self, delta, force, lean=0.0, lean_rear=None):
        """Normal forces of the hangers on the spring for a seat force ``force`` [N].

        Pinned seat: vertical balance and moment balance about the seat.  Clamped seat: the
        vertical forces share as the cantilevers' stiffnesses.  The seat's horizontal reaction
        takes the rest.

        Parameters
        ----------
        delta : float or array_like
            Seat deflection [m].
        force : float or array_like
            Seat force [N], compression negative (the seat pushes the spring down).
        lean : float or array_like
            Angle [rad] by which the force directions are turned from the contact normals,
            positive towards the seat (hanger friction leans them by up to ``atan(μ)``,
            :mod:`exleaf.geometry.hanger_friction`); 0: the normals.
        lean_rear : float or array_like, optional
            The rear hanger's angle if it differs from the front's (default: ``lean``).

        Returns
        -------
        dict
            ``front``, ``rear``: force vectors ``(x, z)`` [N] on the spring; ``N_front``,
            ``N_rear``: their magnitudes (>= 0 in compression); ``seat_x``: the seat's
            horizontal force on the spring [N].
        """
        st = self.state(delta)
        F = np.asarray(force, dtype=float)
        nfx, nfz = st.front_normal
        nrx, nrz = st.rear_normal
        lean_rear = lean if lean_rear is None else lean_rear
        if np.any(np.asarray(lean) != 0.0) or np.any(np.asarray(lean_rear) != 0.0):
            tf = np.arctan2(nfx, nfz) + lean
            tr = np.arctan2(-np.asarray(nrx), nrz) + lean_rear
            nfx, nfz = np.sin(tf), np.cos(tf)
            nrx, nrz = -np.sin(tr), np.cos(tr)
        if self.seat == "pinned":
            rfx, rfz = st.front_contact[0], st.front_contact[1] - st.delta
            rrx, rrz = st.rear_contact[0], st.rear_contact[1] - st.delta
            mf = rfx * nfz - rfz * nfx  # moment about the seat of a unit front force
            mr = rrx * nrz - rrz * nrx
            # nfz·Nf + nrz·Nr = −F ;  mf·Nf + mr·Nr = 0
            det = nfz * mr - nrz * mf
            Nf = -F * mr / det
            Nr = F * mf / det
        else:
            share = self.front_share
            Nf = -F * share / nfz
            Nr = -F * (1.0 - share) / nrz
        return {"front": (Nf * nfx, Nf * nfz), "rear": (Nr * nrx, Nr * nrz), "N_front": Nf, "N_rear": Nr, "seat_x": -(Nf * nfx + Nr * nrx)}
