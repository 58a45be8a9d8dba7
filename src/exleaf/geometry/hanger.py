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
end height (:func:`nip_preload`; ``preload`` of :class:`HangerGeometry`).  For the leaf-stack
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
models agree for ``a = b``, ``c = 0``.  ``tests/test_hanger.py`` checks both against a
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
numerically (:func:`beam_gains`); :func:`layered_bending_stiffness` gives the stack's ``EI(s)``
with the leaves sliding freely on each other, and :func:`geometry_for_spring` builds the
geometry of a spring described by :mod:`exleaf.geometry.stack` either as built (clamped seat, layered
``EI``) or with the end-slope formulas as written (pinned seat, uniform ``EI``).  The spans used in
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
records with hanger forces) replaces the beam theory's where the stack's nips, partial leaf
contact and rolling contacts make it differ.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ExleafError
from .loaded_length import cantilever_compliance, stiffness_ratio_array
from .layout import Layout
from ..paths import find_data_file
from .stack import load_spring
from ..validate import check_keys, number, read_json, read_json_object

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
            raise ExleafError(f"{where} must be an object {{\"kind\": ..., \"radius\": m}}")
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
        return {"name": self.name, "source": self.source,
                "layout": {"a": self.layout.a, "b": self.layout.b},
                "front": self.front.to_dict(), "rear": self.rear.to_dict()}


def hangers_from_dict(d, name: str = "") -> Hangers:
    """Build :class:`Hangers` from a JSON-like dict; unknown keys are refused.

    Keys: ``layout`` ``{"a": m, "b": m}``, ``front`` and ``rear`` profiles
    ``{"kind": "flat"|"arc", "radius": m}`` (or ``hangers`` for both at once), ``source``,
    optional ``name`` and ``note``.
    """
    if not isinstance(d, dict):
        raise ExleafError("hanger file must hold a JSON object")
    unknown = sorted(set(d) - {"name", "source", "layout", "front", "rear", "hangers", "note"})
    if unknown:
        raise ExleafError(f"hanger file: unknown key(s) {', '.join(unknown)}")
    lay = d.get("layout")
    if not isinstance(lay, dict) or set(lay) != {"a", "b"}:
        raise ExleafError("hanger file needs layout {\"a\": m, \"b\": m}")
    if "hangers" in d:
        if "front" in d or "rear" in d:
            raise ExleafError("hanger file: give either 'hangers' or 'front' and 'rear'")
        front = rear = HangerProfile.from_dict(d["hangers"], "hangers")
    else:
        if "front" not in d or "rear" not in d:
            raise ExleafError("hanger file needs 'front' and 'rear' profiles (or 'hangers')")
        front = HangerProfile.from_dict(d["front"], "front hanger")
        rear = HangerProfile.from_dict(d["rear"], "rear hanger")
    return Hangers(Layout(lay["a"], lay["b"]), front, rear, d.get("source", ""),
                   str(d.get("name", name)))


def load_hangers(path) -> Hangers:
    """Read a hanger geometry JSON file (``data/hangers/*.json``)."""
    path = Path(path)
    d = read_json(path, "hanger file")
    return hangers_from_dict(d, name=path.stem)


def hangers_from_value(h, base: Path) -> Hangers:
    """Hangers named in a description: a hanger file (path relative to ``base``, or a name in
    ``data/hangers``) or the file's object inline."""
    if isinstance(h, dict):
        return hangers_from_dict(h, name="inline")
    if not isinstance(h, str):
        raise ExleafError("hangers must be a hanger file (path or name in data/hangers) or an inline object")
    path = Path(base) / h
    return load_hangers(path if path.is_file() else find_data_file(h, "hangers"))


def geometry_from_dict(beam: dict, hangers: Hangers, base: Path) -> "HangerGeometry":
    """The :class:`HangerGeometry` of a description's ``beam`` block on ``hangers``.

    ``beam``: ``{"camber_radius": m (null: straight), "seat": "pinned"|"clamped",
    "clamp_half_length": m}``, or ``{"stack": spring file, "beam": "stack"|"layered"|"design"}``
    (:func:`geometry_for_spring`; the spring file's path relative to ``base`` or a name in
    ``data/springs``); either may add ``"vertical_share"`` (clamped seat: the front hanger's
    measured share of the vertical seat force).
    """
    check_keys(beam, {"camber_radius", "seat", "clamp_half_length", "stack", "beam", "vertical_share"}, "beam")
    share = _vertical_share_value(beam.get("vertical_share"), base)
    stack = stack_from_beam(beam, base)
    if stack is not None:
        return geometry_for_spring(stack, hangers, beam.get("beam", "stack"), vertical_share=share)
    if "camber_radius" not in beam:
        raise ExleafError("beam needs 'camber_radius' [m] (null: straight) or 'stack'")
    return HangerGeometry(hangers, beam["camber_radius"], beam.get("seat", "pinned"),
                          beam.get("clamp_half_length", 0.0), vertical_share=share)


def _vertical_share_value(value, base: Path):
    """A beam block's ``vertical_share``: a number, or a hanger-split file (relative to ``base``)
    holding ``{"vertical_share": ..., "source": ...}`` (as
    :func:`exleaf.experiments.vehicle.identify_vehicle_springs` writes them)."""
    if value is None or not isinstance(value, str):
        return value
    d = read_json_object(Path(base) / value, "hanger split file")
    check_keys(d, {"name", "vertical_share", "fit_nrmse", "source"}, "hanger split file")
    if "vertical_share" not in d:
        raise ExleafError(f"hanger split file {value} has no 'vertical_share'")
    return d["vertical_share"]


def fit_vertical_share(force, front_vertical, rear_vertical) -> tuple[float, float]:
    """The front hanger's share of the vertical seat force that fits measured hanger forces.

    Every split of a clamped seat gives ``front = share·V`` and ``rear = (1 − share)·V`` with
    ``V = −force`` (the vertical hanger forces carry the seat force whatever their inclination),
    so the least-squares share has a closed form.

    Parameters
    ----------
    force : array_like
        Seat force [N], compression negative.
    front_vertical, rear_vertical : array_like
        Measured vertical forces of the hangers [N] (positive carrying the spring).

    Returns
    -------
    share : float
    misfit : float
        NRMSE of the two fitted vertical forces (rms error / range of each, the larger).
    """
    V = -np.asarray(force, dtype=float)
    f, r = np.asarray(front_vertical, dtype=float), np.asarray(rear_vertical, dtype=float)
    if V.shape != f.shape or V.shape != r.shape or V.size < 2:
        raise ExleafError("fit_vertical_share needs seat and hanger force records of one length (>= 2 samples)")
    # front − share·V and rear − (1 − share)·V: residual [f, r − V] − share·[V, −V]
    share = float((np.dot(f, V) - np.dot(r - V, V)) / (2.0 * np.dot(V, V)))
    misfit = max(float(np.sqrt(np.mean((f - share * V) ** 2)) / np.ptp(f)),
                 float(np.sqrt(np.mean((r - (1.0 - share) * V) ** 2)) / np.ptp(r)))
    return share, misfit


def stack_from_beam(beam: dict, base: Path):
    """The leaf-stack description a ``beam`` block names (``"stack"``: a spring file's path
    relative to ``base`` or a name in ``data/springs``), or None when it names none."""
    if "stack" not in beam:
        return None
    path = Path(base) / beam["stack"]
    return load_spring(str(path) if path.is_file() else beam["stack"])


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
        Eq. 3.6 and the end-slope formulas (``docs/model_decisions.md``); ``clamped`` holds the slope over the clamp.
    clamp_half_length : float
        Half the clamped length c [m] (``clamped`` seat only), ``0 <= c < min(a, b)``.
    bending_stiffness : callable, optional
        ``EI(s)`` [N·m²] at distance ``s`` [m] from the seat, vectorised (a leaf stack: larger
        near the seat).  ``None``: uniform, and the closed forms of the module notes hold;
        otherwise the same beam is integrated numerically (:func:`beam_gains`).
    response : tuple, optional
        ``((gain_front, gain_rear), (area_front, area_rear))`` from another beam computation
        (e.g. :func:`tip_coupled_response`): ``∂θ/∂δ`` [rad/m] and ``∫ w dx / δ`` [m] per side.
    preload : tuple, optional
        ``((dθ_front, dθ_rear), (dz_front, dz_rear))``: how the assembled, unloaded spring's
        ends depart from the built arc at the free spans, slope [rad] and height [m]
        (:func:`nip_preload`); default none.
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
                raise ExleafError(f"camber radius {rho} m gives free end slopes beyond the "
                                  f"shallow-arch range (|θ0| <= {MAX_FREE_SLOPE} rad)")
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
                object.__setattr__(self, "_side_stiffness", tuple(
                    1.0 / cantilever_compliance(span, self.bending_stiffness, c) for span in (a, b)))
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
            pre = ((number("preload slope", sf), number("preload slope", sr)),
                   (number("preload height", zf), number("preload height", zr)))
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
        for prof, theta, theta0, area in zip((self.hangers.front, self.hangers.rear), (theta_f, theta_r),
                                             self.free_slopes, self._deflection_areas()):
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
        return HangerState(delta=d, a=a, b=b, L=a + b, theta_front=theta_f, theta_rear=theta_r,
                           front_contact=(a, zf), rear_contact=(-b, zr),
                           front_normal=nf, rear_normal=nr)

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
        return {"front": (Nf * nfx, Nf * nfz), "rear": (Nr * nrx, Nr * nrz),
                "N_front": Nf, "N_rear": Nr, "seat_x": -(Nf * nfx + Nr * nrx)}


def beam_gains(a: float, b: float, seat: str, clamp_half_length: float, bending_stiffness,
               n: int = 4001):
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
    from scipy.integrate import cumulative_trapezoid

    def EI_on(s):
        EI = np.asarray(bending_stiffness(s), dtype=float) * np.ones_like(s)
        if not np.all(np.isfinite(EI)) or np.any(EI <= 0):
            raise ExleafError("bending_stiffness must be positive and finite over the spans")
        return EI

    if seat == "clamped":
        c = clamp_half_length
        gains, areas = [], []
        for span in (a, b):
            s = np.linspace(c, span, n)
            m = (span - s) / EI_on(s)              # curvature per unit tip force
            slope = cumulative_trapezoid(m, s, initial=0.0)
            D = cumulative_trapezoid(slope, s, initial=0.0)   # deflection relative to the root
            gains.append(slope[-1] / D[-1])
            areas.append(c + np.trapezoid(1.0 - D / D[-1], s))
        return tuple(gains), tuple(areas)
    L = a + b
    u = np.concatenate([np.linspace(0.0, a, n), np.linspace(a, L, n)[1:]])  # from the front support
    kappa = (b / L * u - np.clip(u - a, 0.0, None)) / EI_on(np.abs(a - u))
    slope = cumulative_trapezoid(kappa, u, initial=0.0)
    v = cumulative_trapezoid(slope, u, initial=0.0)
    slope0 = -v[-1] / L
    v, slope = v + slope0 * u, slope + slope0
    delta = v[n - 1]
    front, rear = u <= a, u >= a
    return ((slope[0] / delta, -slope[-1] / delta),
            (np.trapezoid(v[front], u[front]) / delta, np.trapezoid(v[rear], u[rear]) / delta))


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
    return (tuple(float(np.interp(x, s, dtheta)) for x in spans),
            tuple(float(np.interp(x, s, dz)) for x in spans))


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
        return E * width * total ** 3 / 12.0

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
    rhs[0] = 1.0                                    # unit relative deflection at the hanger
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


def geometry_for_spring(spring, hangers: Hangers, beam: str = "stack",
                        vertical_share: float | None = None) -> HangerGeometry:
    """The hanger geometry of a leaf-stack spring description on a pair of hangers.

    Parameters
    ----------
    spring : object
        With ``camber_radius`` [m], ``clamp.half_length`` [m], ``leaves`` and ``material.E``
        (:class:`exleaf.geometry.stack.SpringStack`).
    hangers : Hangers
    beam : {"stack", "layered", "design"}
        ``stack``: the beam as the spring is built: a clamped seat (pinned if the clamp has no
        length) and, if the leaves touch along their length, the layered stack's ``EI(s)`` and
        the nip's preload of the free shape (:func:`nip_preload`), if they touch only at their
        tips (``contact == "tip"``), :func:`tip_coupled_response` (its nip preload is not
        modelled: the free shape is the built arc); ``layered``: the layered ``EI(s)`` and nip
        preload whatever the contact; ``design``: the end-slope formulas as written, a pinned
        seat, uniform ``EI`` and the built arc.
    vertical_share : float, optional
        A measured front share of the vertical seat force (:class:`HangerGeometry`).
    """
    if beam == "design":
        return HangerGeometry(hangers, spring.camber_radius, "pinned", vertical_share=vertical_share)
    if beam not in ("stack", "layered"):
        raise ExleafError(f"beam must be 'stack', 'layered' or 'design', got {beam!r}")
    c = float(spring.clamp.half_length)
    seat = "clamped" if c > 0 else "pinned"
    kinds = {getattr(lf, "contact", "full") for lf in tuple(spring.leaves)[1:]}
    lay = hangers.layout
    if beam == "stack" and kinds == {"tip"}:
        if seat != "clamped":
            raise ExleafError("tip-coupled leaves need a clamp of some length (clamped seat)")
        gf, af = tip_coupled_response(spring.leaves, spring.material.E, lay.a, c)
        gr, ar = tip_coupled_response(spring.leaves, spring.material.E, lay.b, c)
        return HangerGeometry(hangers, spring.camber_radius, seat, c, response=((gf, gr), (af, ar)),
                              vertical_share=vertical_share)
    if beam == "stack" and len(kinds) > 1:
        raise ExleafError("a stack mixing full and tip contact is not modelled; use beam='layered'")
    return HangerGeometry(hangers, spring.camber_radius, seat, c,
                          bending_stiffness=layered_bending_stiffness(spring.leaves, spring.material.E),
                          preload=nip_preload(spring.leaves, c, (lay.a, lay.b)), vertical_share=vertical_share)


def load_geometry(path, camber_radius: float | None = None, seat: str = "pinned",
                  clamp_half_length: float = 0.0) -> HangerGeometry:
    """A hanger file and the spring's camber radius [m] as a :class:`HangerGeometry`."""
    return HangerGeometry(load_hangers(path), camber_radius, seat, clamp_half_length)
