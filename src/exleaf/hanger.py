r"""Hanger geometry: where a simply supported leaf spring touches its hangers as it deflects.

The spring rests on two hangers fixed to the chassis, a front one at spacing ``a`` and a rear one
at spacing ``b`` from the axle seat (seed §4, Figs 3.24–3.25).  On a curved hanger the contact
point moves along the hanger's face as the spring's end slope changes, so the spans ``a``, ``b``
and the loaded length ``L = a + b`` depend on the seat deflection ``δ``; this module turns
(hanger profiles, the spring's free camber, ``δ``) into ``a(δ)``, ``b(δ)``, ``L(δ)``, the contact
points and the directions of the hanger forces.  Nothing here imports Exudyn.

Frame and signs
---------------
Rig frame, in metres: ``X`` along the spring, seat at ``X = 0``, front hanger at ``X = −a``,
rear hanger at ``X = +b``; ``Z`` up, ``Z = 0`` at the level of the free-state contact points.
The seat is pushed down: compression is negative (``δ < 0``, force ``F < 0``), the exleaf
convention.  A vehicle (chassis above, hangers above the spring's ends, axle pushing the seat up)
is the mirror image in ``Z``; spans and loaded length are the same.

The *end slope* ``θ`` [rad] at either end is the angle by which the spring rises from its contact
point towards the seat, so a cambered (arched) free spring has ``θ_front,0 > 0`` and
``θ_rear,0 > 0`` and compression lowers both.

The layout ``(a, b)`` of a :class:`Hangers` set is where the free spring (``δ = 0``) touches:
the free-state spans, for every profile.

Free camber
-----------
``free_camber`` ``h`` [m] is the height of the free spring's seat above the chord through the
free contact points.  The free shape is taken as a shallow arc of constant curvature through the
contact points, ``z0(X) = (κ0/2)·(X + a)·(b − X)`` with ``κ0 = 2h/(a·b)``, so both free end slopes
are ``tan θ_0 = h·L/(a·b)`` (``2h/a`` for a symmetric spring).

End slopes (beam theory)
------------------------
A simply supported beam of span ``L = a + b``, load ``P`` at ``a`` from the front support, has
(Gere, the seed's Eq. 3.5 with ``x`` from the front support)::

    v(x) = −P·b·x·(L² − b² − x²) / (6·L·EI)                      (0 ≤ x ≤ a)

so the seat deflection is ``δ = v(a) = −P·a²·b²/(3·L·EI)`` (using ``L² − a² − b² = 2ab``) and
the slope at the front support is ``v'(0) = −P·b·(L² − b²)/(6·L·EI) = −P·a·b·(a + 2b)/(6·L·EI)``
(using ``L² − b² = a·(a + 2b)``).  Their ratio is independent of ``EI`` and ``P``::

    v'(0) / δ = (a + 2b) / (2·a·b)

The beam descends from the front support towards the load when ``δ < 0``, i.e. the rise ``θ``
towards the seat changes by ``δ·(a + 2b)/(2ab)``.  By mirror symmetry (swap ``a`` and ``b``) the
rear end's rise changes by ``δ·(b + 2a)/(2ab)``.  With the free slopes superposed (linear theory,
the deflection adds to the free shape)::

    θ_front(δ) = θ_front,0 + δ·(a + 2b)/(2ab)
    θ_rear(δ)  = θ_rear,0  + δ·(b + 2a)/(2ab)

with ``a``, ``b`` the free-state spans.  For ``a = b`` both gains are ``3/(2a)``, the tip slope
of a cantilever of length ``a``, as symmetry demands.  ``tests/test_hanger.py`` checks these
gains against a numerical integration of the moment–curvature relation.

Profiles and contact points
---------------------------
``arc`` (radius ``R``): the hanger's face is a circle, convex towards the spring; the spring's end
is tangent to it, so the contact is the point of the circle whose tangent has the spring's slope.
A line with slope angle ``α`` touches the circle of centre ``C`` at ``C + R·(−sin α, cos α)``.
At the front ``α = θ_front``, at the rear ``α = −θ_rear``; the circles are placed so that the
free spring touches at the layout points, hence::

    a(δ) = a + R·(sin θ_front(δ) − sin θ_front,0)
    b(δ) = b + R·(sin θ_rear(δ)  − sin θ_rear,0)
    Z_contact(δ) = R·(cos θ(δ) − cos θ_0)

As the spring is compressed and flattens, the contacts roll inwards, the loaded length falls and
the spring stiffens (a progressive spring); ``a(δ) − a`` is proportional to ``R``.

``flat``: the spring's end slides on a flat, level face.  The contact is the spring's end, which
moves outward as the camber flattens (the main leaf's length is fixed while its arch flattens).
For an inextensible shallow arch, linear in the deflection ``w`` (shallow-arch theory)::

    Δa = −∫_{−a}^{0} z0'·w' dX,      Δb = −∫_{0}^{b} z0'·w' dX

Integrating by parts with ``w`` the simply supported beam's deflection above (``w = 0`` at the
supports, ``w(0) = δ``, ``∫_{−a}^{0} w dX = δ·a·(a + 4b)/(8b)``, ``z0'' = −κ0``,
``z0'(0) = κ0·(b − a)/2``)::

    a(δ) = a − κ0·δ·[(b − a)/2 + a·(a + 4b)/(8b)]
    b(δ) = b − κ0·δ·[(a − b)/2 + b·(b + 4a)/(8a)]

so with no camber the spans do not change at all.  The quadratic sag term ``−∫ w'²/2`` (the
ends pulled in by the deflection itself) is of the order neglected by linear beam theory and is
left out, as the end-slope formulas leave it out.

Hanger forces
-------------
The hangers are frictionless: the force on the spring acts along the contact normal, pointing
from the hanger into the spring: ``(−sin θ_front, cos θ_front)`` at the front and
``(sin θ_rear, cos θ_rear)`` at the rear on an arc, ``(0, 1)`` on a flat face.  The seat carries
the vertical force ``F`` and whatever horizontal force balances the hangers' (the rig's seat is
guided horizontally); it transmits no moment.  :meth:`HangerGeometry.hanger_forces` solves the
vertical and moment balance for the two normal forces.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import ExleafError
from .params import Layout

HANGER_KINDS = ("flat", "arc")

#: Largest free end slope accepted [rad]: beyond it the shallow-arch formulas mean nothing.
MAX_FREE_SLOPE = 0.6


def _finite(name: str, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ExleafError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise ExleafError(f"{name} must be finite, got {value!r}")
    return v


@dataclass(frozen=True)
class HangerProfile:
    """The face of one hanger.

    Attributes
    ----------
    kind : {"flat", "arc"}
        ``flat``: level face, the spring's end slides on it; ``arc``: circular arc, convex
        towards the spring, the spring's end rolls and slides on it.
    radius : float or None
        Arc radius R [m], positive; ``None`` for a flat face.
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
            r = _finite("hanger radius", self.radius)
            if r <= 0:
                raise ExleafError(f"hanger radius must be positive, got {r} m")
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
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ExleafError(f"hanger file not found: {path}") from None
    except OSError as e:
        raise ExleafError(f"cannot read hanger file {path}: {e.strerror}") from None
    try:
        d = json.loads(text)
    except json.JSONDecodeError as e:
        raise ExleafError(f"broken JSON in {path}: {e.msg} at line {e.lineno}") from None
    return hangers_from_dict(d, name=path.stem)


def stiffness_ratio(a, b, layout_ref: Layout) -> np.ndarray:
    """Eq. 3.8 for arrays of spans: ``k(a, b) / k(layout_ref)``.

    With ``L = a + b`` the bracket of Eq. 3.6 is ``−2ab``, so Eq. 3.8 reduces to
    ``(L/L_ref)·(a_ref·b_ref)²/(a·b)²``; :func:`exleaf.loaded_length.stiffness_ratio` is the
    scalar form (the tests check that both agree).
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if np.any(a <= 0) or np.any(b <= 0):
        raise ExleafError("a hanger contact crossed the axle seat (span <= 0)")
    ar, br = layout_ref.a, layout_ref.b
    return ((a + b) / (ar + br)) * (ar * br) ** 2 / (a * b) ** 2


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
        Contact points ``(X, Z)`` [m] in the rig frame (front ``X = −a``, rear ``X = +b``).
    front_normal, rear_normal : tuple of ndarray
        Unit directions ``(X, Z)`` of the hanger forces on the spring.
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
    free_camber : float
        Height h [m] of the free spring's seat above the chord through the free contact points
        (0: flat free spring; the free end slopes are ``arctan(h·L/(a·b))``).

    Examples
    --------
    A symmetric spring (a = b = 0.5 m, 50 mm camber) on 100 mm arcs, pressed down 40 mm:

    >>> from exleaf.params import Layout
    >>> arc = HangerProfile("arc", 0.100)
    >>> g = HangerGeometry(Hangers(Layout(0.5, 0.5), arc, arc, source="example"), 0.050)
    >>> a, b = g.spans(-0.040)
    >>> round(float(a), 4), round(float(b), 4)           # contacts rolled 11.9 mm inwards
    (0.4881, 0.4881)
    """

    hangers: Hangers
    free_camber: float = 0.0

    def __post_init__(self):
        if not isinstance(self.hangers, Hangers):
            raise ExleafError("HangerGeometry needs a Hangers object")
        h = _finite("free_camber", self.free_camber)
        object.__setattr__(self, "free_camber", h)
        if abs(self.free_slope) > MAX_FREE_SLOPE:
            raise ExleafError(f"free camber {h} m gives end slopes of {self.free_slope:.2f} rad, "
                              f"beyond the shallow-arch range (|θ0| <= {MAX_FREE_SLOPE} rad)")

    # free shape ------------------------------------------------------------------------------
    @property
    def layout(self) -> Layout:
        return self.hangers.layout

    @property
    def free_curvature(self) -> float:
        """κ0 = 2h/(ab) [1/m] of the free shallow arc (positive for an arched spring)."""
        a, b = self.layout.a, self.layout.b
        return 2.0 * self.free_camber / (a * b)

    @property
    def free_slope(self) -> float:
        """Free end slope θ0 [rad], the same at both ends: ``arctan(h·L/(a·b))``."""
        a, b = self.layout.a, self.layout.b
        return math.atan(self.free_camber * (a + b) / (a * b))

    @property
    def slope_gains(self) -> tuple[float, float]:
        """``(∂θ_front/∂δ, ∂θ_rear/∂δ) = ((a + 2b)/(2ab), (b + 2a)/(2ab))`` [rad/m]."""
        a, b = self.layout.a, self.layout.b
        return (a + 2.0 * b) / (2.0 * a * b), (b + 2.0 * a) / (2.0 * a * b)

    # geometry at a deflection ---------------------------------------------------------------
    def end_slopes(self, delta):
        """End slopes ``(θ_front, θ_rear)`` [rad] at seat deflection ``delta`` [m]."""
        d = np.asarray(delta, dtype=float)
        gf, gr = self.slope_gains
        return self.free_slope + d * gf, self.free_slope + d * gr

    def _span_changes(self, d, theta_f, theta_r):
        a, b = self.layout.a, self.layout.b
        out = []
        for prof, theta, flat_gain in (
                (self.hangers.front, theta_f, (b - a) / 2.0 + a * (a + 4.0 * b) / (8.0 * b)),
                (self.hangers.rear, theta_r, (a - b) / 2.0 + b * (b + 4.0 * a) / (8.0 * a))):
            if prof.kind == "arc":
                out.append(prof.radius * (np.sin(theta) - math.sin(self.free_slope)))
            else:
                out.append(-self.free_curvature * d * flat_gain)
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
        return stiffness_ratio(a, b, self.layout if layout_ref is None else layout_ref)

    def state(self, delta) -> HangerState:
        """Everything at once: spans, slopes, contact points and force directions."""
        d = np.asarray(delta, dtype=float)
        theta_f, theta_r = self.end_slopes(d)
        da, db = self._span_changes(d, theta_f, theta_r)
        a, b = self.layout.a + da, self.layout.b + db
        zf, nf = self._contact_z_and_normal(self.hangers.front, theta_f, -1.0)
        zr, nr = self._contact_z_and_normal(self.hangers.rear, theta_r, +1.0)
        return HangerState(delta=d, a=a, b=b, L=a + b, theta_front=theta_f, theta_rear=theta_r,
                           front_contact=(-a, zf), rear_contact=(b, zr),
                           front_normal=nf, rear_normal=nr)

    def _contact_z_and_normal(self, prof: HangerProfile, theta, side: float):
        if prof.kind == "arc":
            z = prof.radius * (np.cos(theta) - math.cos(self.free_slope))
            return z, (side * np.sin(theta), np.cos(theta))
        zero = np.zeros_like(theta)
        return zero, (zero, np.ones_like(theta))

    def hanger_forces(self, delta, force):
        """Normal forces of the hangers on the spring for a seat force ``force`` [N].

        Vertical balance and moment balance about the seat (which transmits no moment); the
        seat's horizontal reaction takes the rest.

        Parameters
        ----------
        delta : float or array_like
            Seat deflection [m].
        force : float or array_like
            Seat force [N], compression negative (the seat pushes the spring down).

        Returns
        -------
        dict
            ``front``, ``rear``: force vectors ``(X, Z)`` [N] on the spring; ``N_front``,
            ``N_rear``: their magnitudes (>= 0 in compression); ``seat_x``: the seat's
            horizontal force on the spring [N].
        """
        st = self.state(delta)
        F = np.asarray(force, dtype=float)
        h = self.free_camber + st.delta  # seat height above the free contact level
        rfx, rfz = st.front_contact[0], st.front_contact[1] - h
        rrx, rrz = st.rear_contact[0], st.rear_contact[1] - h
        nfx, nfz = st.front_normal
        nrx, nrz = st.rear_normal
        mf = rfx * nfz - rfz * nfx  # moment about the seat of a unit front force
        mr = rrx * nrz - rrz * nrx
        # nfz·Nf + nrz·Nr = −F ;  mf·Nf + mr·Nr = 0
        det = nfz * mr - nrz * mf
        Nf = -F * mr / det
        Nr = F * mf / det
        return {"front": (Nf * nfx, Nf * nfz), "rear": (Nr * nrx, Nr * nrz),
                "N_front": Nf, "N_rear": Nr, "seat_x": -(Nf * nfx + Nr * nrx)}


def load_geometry(path, free_camber: float = 0.0) -> HangerGeometry:
    """A hanger file and a free camber [m] as a :class:`HangerGeometry`."""
    return HangerGeometry(load_hangers(path), free_camber)
