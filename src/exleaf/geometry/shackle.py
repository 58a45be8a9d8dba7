r"""Eye-and-shackle spring ends: a fixed eye on a chassis pin and a swinging shackle.

Most trucks' leaf springs hang from an *eye* on a fixed chassis pin at one end and from a
*shackle* at the other: a short link, a two-force member, pinned to the chassis at its upper
end and to the spring's other eye at its lower end, which swings as the spring's eye-to-eye
length changes.  This module turns (the spring's unloaded end positions, the shackle's length,
design angle and kind, the seat deflection ``δ``) into the shackle angle, the spans ``a(δ)``,
``b(δ)`` and the loaded length ``L(δ) = a + b``, and the forces at the eye pin and the shackle
pin that balance a seat force.  Pure numpy; nothing here imports Exudyn.

Frame and signs
---------------
The frame of the leaf-stack rig and of :mod:`exleaf.geometry.hanger`, in metres: ``x`` along
the spring from the rear end towards the front end, the seat (axle clamp) at ``x = 0``, the
front end at ``x = +a``, the rear end at ``x = −b``; ``z`` up, the unloaded spring's seat at
``z = 0`` and its ends *below* it (the arched spring is ``∩``-shaped; the chassis is on the
side of the ends).  The seat is pushed down towards the chassis: compression is negative
(``δ < 0``, seat force ``F < 0``), the exleaf convention.  A vehicle (chassis above the spring,
the axle pushing the seat up) is the mirror image of this frame in ``z``: the spans, the loaded
length, the shackle angle and the horizontal forces are the same, vertical positions and forces
change sign.

Shackle kinds (named in the vehicle, where the chassis pin is above or below the spring eye):
``compression`` — the shackle hangs from its chassis pin, the spring eye below it in the
vehicle (in this frame: the eye on the seat side of the pin); the spring's end load pushes the
eye towards the pin and the link is in compression.  ``tension`` — the spring eye above the
chassis pin in the vehicle (the link stands below the eye); the end load pulls the link.  The
shackle angle ``φ`` [rad] is measured from the vertical, positive when the spring eye lies
*outboard* of (farther from the seat than) the chassis pin.  The design angle ``φ0`` is the
angle of the unloaded spring (``δ = 0``), where the chassis pins are placed.

Kinematics (the assumption)
---------------------------
The main leaf between its eyes is taken as inextensible and, at every deflection, a circular arc
through the two eye centres: its arc length ``Λ`` between the eyes, and the arc-length fraction
``f`` from the fixed eye at which the seat sits, keep their unloaded values.  The unloaded arc
is the circle through the fixed eye ``E``, the seat ``Q0 = (0, 0)`` and the shackle eye ``S0``.
For a chord ``C = |S − E|`` the arc's half angle ``α`` solves ``sin α / α = C / Λ``, its radius
is ``ρ = Λ / (2α)``, and the seat lies at::

    Q = M + ρ·sin γ · t + ρ·(cos γ − cos α) · n,      γ = α·(2f − 1)

with ``M`` the chord's mid point, ``t`` the unit chord from ``E`` to ``S`` and ``n`` its normal
on the seat's side (``+z``).  The shackle eye moves on the circle of radius ``ℓ`` (the shackle
length) about the chassis pin ``P``::

    S(φ) = P + ℓ·(o·sin φ, c·cos φ)

(``o = +1`` for a shackle at the front end, ``−1`` at the rear; ``c = +1`` for a compression
shackle, ``−1`` for a tension one), and ``E`` stays put.  For each seat deflection the one
unknown ``φ`` solves ``z_Q(φ) = δ`` (Newton's method on a numerical derivative); then::

    a(δ) = x_S − x_Q,   b(δ) = x_Q − x_E      (shackle at the front; swapped at the rear)

As the spring is compressed its arc flattens, the chord grows (``C ≈ Λ − 8h²/(3Λ)`` for a rise
``h``), the shackle swings outboard and the loaded length grows, for either kind.  The kinds
differ in the eye's vertical motion as it swings outboard: a compression shackle's eye (at
``φ0 ≥ 0``) moves towards the chassis (down in this frame), a tension shackle's away from it.
What the arc assumption leaves out: the concentrated seat load and the clamp make the loaded
leaf flatter at the seat and more curved towards the eyes than a circle (the chord change
``Λ − C`` is a second-order quantity of the shape and changes by a few per cent between a
circle and a parabola of the same rise), and the leaf's axial strain.

Forces (statics, exact)
-----------------------
The shackle is a two-force member: its force on the spring acts along the link, ``T·(P − S)/ℓ``
(``T > 0``: tension).  The seat carries the vertical force ``F`` (on the spring, at ``Q``), an
optional horizontal force ``H`` and couple ``M`` (both zero for an axle free to slide and
turn, the default); the eye pin carries ``(E_x, E_z)``.  The moment balance about the eye gives
``T``, then the force balance the eye's two components::

    T = −[(Q − E) × (H, F) + M] / [(S − E) × (P − S)/ℓ]
    (E_x, E_z) = −T·(P − S)/ℓ − (H, F)

(``×`` the plane cross product ``u_x v_z − u_z v_x``, moments counter-clockwise positive).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ExleafError
from ..paths import find_data_file
from ..validate import check_keys, number, read_json
from .layout import Layout

SHACKLE_KINDS = ("tension", "compression")
SHACKLE_ENDS = ("front", "rear")
#: Largest design angle of a shackle from the vertical [deg]: beyond it the link no longer
#: carries the vertical load as a shackle.
MAX_SHACKLE_ANGLE = 60.0
_NEWTON_STEPS = 80


@dataclass(frozen=True)
class Shackle:
    """A swinging shackle: a rigid link between a chassis pin and a spring eye.

    Attributes
    ----------
    end : {"front", "rear"}
        The spring end that hangs from the shackle (the other has the fixed eye).
    length : float
        Pin-to-pin length ℓ [m], > 0.
    angle : float
        Design angle φ0 from the vertical [rad] at zero deflection, positive with the spring
        eye outboard of the chassis pin; ``|φ0| <= 60°``.
    kind : {"tension", "compression"}
        ``compression``: the link hangs from its chassis pin (the spring eye below it in the
        vehicle); ``tension``: the spring eye above the chassis pin in the vehicle.
    """

    end: str
    length: float
    angle: float
    kind: str

    def __post_init__(self):
        if self.end not in SHACKLE_ENDS:
            raise ExleafError(f"shackle end must be 'front' or 'rear', got {self.end!r}")
        if self.kind not in SHACKLE_KINDS:
            raise ExleafError(f"shackle kind must be 'tension' or 'compression', got {self.kind!r}")
        ell = number("shackle length [m]", self.length, positive=True)
        if ell > 0.5:
            raise ExleafError(f"shackle length {ell:g} m is longer than 0.5 m (millimetres given as metres?)")
        phi = number("shackle angle [rad]", self.angle)
        if abs(phi) > math.radians(MAX_SHACKLE_ANGLE):
            raise ExleafError(f"shackle angle {math.degrees(phi):.1f} deg is beyond +-{MAX_SHACKLE_ANGLE:g} deg from the vertical")
        object.__setattr__(self, "length", ell)
        object.__setattr__(self, "angle", phi)

    @property
    def outboard(self) -> float:
        """``o``: +1 at the front end (outboard is +x), −1 at the rear."""
        return 1.0 if self.end == "front" else -1.0

    @property
    def side(self) -> float:
        """``c``: +1 for a compression shackle (eye on the seat's side of the pin), −1 for tension."""
        return 1.0 if self.kind == "compression" else -1.0

    def direction(self, phi):
        """Unit vector from the chassis pin to the spring eye at angle ``phi`` [rad]."""
        phi = np.asarray(phi, dtype=float)
        return self.outboard * np.sin(phi), self.side * np.cos(phi)

    def to_dict(self) -> dict:
        return {"end": self.end, "length": self.length, "angle_deg": math.degrees(self.angle), "kind": self.kind}


def shackle_from_dict(d) -> Shackle:
    """A :class:`Shackle` from ``{"end", "length" [m], "angle_deg" [deg], "kind"}``."""
    if not isinstance(d, dict):
        raise ExleafError('shackle must be an object {"end", "length", "angle_deg", "kind"}')
    check_keys(d, {"end", "length", "angle_deg", "kind"}, "shackle")
    missing = [k for k in ("end", "length", "angle_deg", "kind") if k not in d]
    if missing:
        raise ExleafError(f"shackle needs {', '.join(missing)}")
    return Shackle(d["end"], d["length"], math.radians(number("shackle angle_deg", d["angle_deg"])), d["kind"])


@dataclass(frozen=True)
class EyeShackleState:
    """Geometry at a set of seat deflections (arrays of the shape of ``delta``).

    Attributes
    ----------
    delta : ndarray
        Seat deflection [m].
    angle : ndarray
        Shackle angle φ from the vertical [rad].
    a, b : ndarray
        Front and rear spans, seat to eye centre, horizontal [m].
    loaded_length : ndarray
        ``a + b`` [m].
    seat_x : ndarray
        Horizontal position of the seat relative to its unloaded position [m].
    eye_x, eye_z, shackle_x, shackle_z : ndarray
        Fixed eye and shackle eye centres [m] (the frame of the chassis pins).
    """

    delta: np.ndarray
    angle: np.ndarray
    a: np.ndarray
    b: np.ndarray
    loaded_length: np.ndarray
    seat_x: np.ndarray
    eye_x: np.ndarray
    eye_z: np.ndarray
    shackle_x: np.ndarray
    shackle_z: np.ndarray


@dataclass(frozen=True)
class EyeShackleGeometry:
    """A spring with a fixed eye at one end and a swinging shackle at the other.

    Parameters
    ----------
    layout : Layout
        Unloaded spans [m]: horizontal distances from the seat to the front (``a``) and rear
        (``b``) eye centres.
    drop : tuple of float
        ``(front, rear)``: how far each eye centre lies below the seat in the unloaded spring
        [m], ``>= 0`` (the spring's camber at its eyes; in the vehicle the eyes are above the
        seat by these amounts).
    shackle : Shackle
    source : str
        Where the geometry comes from.
    name : str

    Examples
    --------
    >>> g = EyeShackleGeometry(Layout(0.6, 0.6), (0.12, 0.12), Shackle("rear", 0.1, 0.1, "compression"), "doc")
    >>> float(np.degrees(g.angle(0.0)))     # the design angle at zero deflection
    5.729577951308...
    >>> bool(g.loaded_length(-0.05) > g.loaded_length(0.0))   # compressed: the arc flattens, L grows
    True
    """

    layout: Layout
    drop: tuple
    shackle: Shackle
    source: str = ""
    name: str = ""

    def __post_init__(self):
        if not isinstance(self.layout, Layout):
            raise ExleafError("eye-and-shackle layout must be a Layout")
        if not isinstance(self.shackle, Shackle):
            raise ExleafError("eye-and-shackle geometry needs a Shackle")
        if not isinstance(self.drop, (tuple, list)) or len(self.drop) != 2:
            raise ExleafError("eye drop must be (front, rear) [m]")
        drop = tuple(number(f"{w} eye drop below the seat [m]", v, nonneg=True) for w, v in zip(("front", "rear"), self.drop))
        for w, v, span in zip(("front", "rear"), drop, (self.layout.a, self.layout.b)):
            if v >= span:
                raise ExleafError(f"{w} eye drop {v:g} m is not below its span {span:g} m: not a leaf spring's camber")
        object.__setattr__(self, "drop", drop)
        if not isinstance(self.source, str):
            raise ExleafError("eye-and-shackle source must be a string")
        # unloaded arc through E, Q0 and S0
        E, S = self._ends0()
        Q = np.zeros(2)
        C = float(np.hypot(*(S - E)))
        chord_z = E[1] + (S[1] - E[1]) * (Q[0] - E[0]) / (S[0] - E[0])
        if not Q[1] > chord_z:
            raise ExleafError(
                "the unloaded seat must lie above the eye-to-eye chord (an arched spring); a straight or reversed spring is not modelled"
            )
        # circle through three points
        rho, alpha, f = _arc_through(E, Q, S)
        object.__setattr__(self, "_arc", (float(2 * rho * alpha), float(f), C))
        P = S - self.shackle.length * np.array(self.shackle.direction(self.shackle.angle))
        object.__setattr__(self, "_pin", P)

    # unloaded geometry -----------------------------------------------------------------------
    def _ends0(self):
        """Unloaded fixed-eye and shackle-eye centres ``(E, S)`` [m]."""
        front = np.array([self.layout.a, -self.drop[0]])
        rear = np.array([-self.layout.b, -self.drop[1]])
        return (rear, front) if self.shackle.end == "front" else (front, rear)

    @property
    def eye_pin(self) -> np.ndarray:
        """Fixed eye's chassis pin ``(x, z)`` [m]."""
        return self._ends0()[0]

    @property
    def shackle_pin(self) -> np.ndarray:
        """Shackle's chassis pin ``(x, z)`` [m]."""
        return self._pin.copy()

    @property
    def arc_length(self) -> float:
        """Main leaf's arc length between the eye centres, ``Λ`` [m]."""
        return self._arc[0]

    @property
    def seat_fraction(self) -> float:
        """Arc-length fraction ``f`` of the seat from the fixed eye."""
        return self._arc[1]

    @property
    def flat_deflection(self) -> float:
        """Seat deflection [m] (< 0) at which the main leaf's arc is straight: the shackle angle
        where the eye-to-eye chord reaches the arc length (bisection), the seat then on that
        chord.  The kinematics holds above it."""
        E, lam = self.eye_pin, self.arc_length

        def chord(phi):
            sx, sz = self._shackle_eye(phi)
            return math.hypot(float(sx) - E[0], float(sz) - E[1])

        lo, hi = self.shackle.angle, self.shackle.angle
        while chord(hi) < lam:  # the chord grows as the shackle swings outboard
            hi += 0.05
            if hi > math.pi / 2:
                raise ExleafError("eye-and-shackle geometry: the shackle cannot stretch the spring flat")
        for _ in range(100):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if chord(mid) < lam else (lo, mid)
        sx, sz = self._shackle_eye(0.5 * (lo + hi))
        return float(E[1] + self.seat_fraction * (float(sz) - E[1]))

    @property
    def deflection_range(self) -> tuple:
        """Deflections [m] over which a compiled connector fits the spans: from 98 % of
        :attr:`flat_deflection` to an extension of a quarter of the smaller eye drop (up to 100 mm;
        beyond it the arc curls, the shackle swings far inboard and s(x) needs a high degree)."""
        return (0.98 * self.flat_deflection, min(0.10, 0.25 * min(self.drop)))

    # kinematics ------------------------------------------------------------------------------
    def _shackle_eye(self, phi):
        ux, uz = self.shackle.direction(phi)
        return self._pin[0] + self.shackle.length * ux, self._pin[1] + self.shackle.length * uz

    def _seat(self, phi):
        """Seat point ``(x, z)`` of the arc through the fixed eye and the shackle eye at ``phi``."""
        E = self.eye_pin
        sx, sz = self._shackle_eye(phi)
        dx, dz = sx - E[0], sz - E[1]
        C = np.hypot(dx, dz)
        alpha = _half_angle(C / self.arc_length)  # nan where the arc would be flatter than straight
        rho = self.arc_length / (2 * alpha)
        tx, tz = dx / C, dz / C
        nx, nz = -tz * np.sign(tx), tx * np.sign(tx)  # normal towards +z (the seat's side)
        g = alpha * (2 * self.seat_fraction - 1)
        along = 0.5 * C + rho * np.sin(g)
        off = rho * (np.cos(g) - np.cos(alpha))
        return E[0] + along * tx + off * nx, E[1] + along * tz + off * nz

    def angle(self, delta):
        """Shackle angle φ [rad] from the vertical at seat deflection ``delta`` [m]."""
        d = np.asarray(delta, dtype=float)
        if not np.all(np.isfinite(d)):
            raise ExleafError("seat deflection must be finite")
        phi = np.full(d.shape, self.shackle.angle)
        h = 1e-7
        for _ in range(_NEWTON_STEPS):
            z = self._seat(phi)[1]
            dz = (self._seat(phi + h)[1] - self._seat(phi - h)[1]) / (2 * h)
            if not (np.all(np.isfinite(z)) and np.all(np.isfinite(dz))):
                raise ExleafError("eye-and-shackle geometry: the seat deflection flattens the spring's arc past straight")
            if np.any(dz == 0):
                raise ExleafError("eye-and-shackle geometry: the shackle no longer moves the seat (singular)")
            step = np.clip((z - d) / dz, -0.05, 0.05)
            for _ in range(40):  # halve steps that would flatten the arc past straight
                bad = ~np.isfinite(self._seat(phi - step)[1])
                if not np.any(bad):
                    break
                step = np.where(bad, 0.5 * step, step)
            phi = phi - step
            if np.max(np.abs(step), initial=0.0) < 1e-13:
                break
        else:
            raise ExleafError(
                "eye-and-shackle geometry did not converge: the seat deflection flattens the "
                "spring's arc past straight, or is beyond the shackle's swing"
            )
        if np.any(np.abs(phi) > math.pi / 2):
            raise ExleafError("eye-and-shackle geometry: the shackle swung past horizontal (deflection too large for the shackle)")
        return phi if d.ndim else float(phi)

    def state(self, delta) -> EyeShackleState:
        """Every kinematic quantity at ``delta`` [m] (:class:`EyeShackleState`)."""
        d = np.asarray(delta, dtype=float)
        phi = np.asarray(self.angle(d), dtype=float)
        sx, sz = self._shackle_eye(phi)
        qx, _ = self._seat(phi)
        E = self.eye_pin
        ex, ez = np.full(d.shape, E[0]), np.full(d.shape, E[1])
        fx, rx = (sx, ex) if self.shackle.end == "front" else (ex, sx)
        a, b = fx - qx, qx - rx
        return EyeShackleState(d, phi, a, b, a + b, qx, ex, ez, sx, sz)

    def spans(self, delta):
        """``(a, b)`` [m] at seat deflection ``delta`` [m], vectorised (the interface of
        :class:`exleaf.laws.epls_variable.EPLSVariable`)."""
        st = self.state(delta)
        if np.ndim(delta) == 0:
            return float(st.a), float(st.b)
        return st.a, st.b

    def loaded_length(self, delta):
        """Eye-to-eye horizontal length ``a + b`` [m] at ``delta`` [m]."""
        a, b = self.spans(delta)
        return a + b

    # forces ----------------------------------------------------------------------------------
    def pin_forces(self, delta, force, seat_couple=0.0, seat_horizontal=0.0) -> dict:
        """Forces of the pins on the spring that balance the seat's loads exactly.

        Parameters
        ----------
        delta : array_like
            Seat deflection [m].
        force : array_like
            Vertical force of the seat on the spring [N] (compression negative: the seat
            pushes the spring down towards the chassis).
        seat_couple : array_like
            Couple of the seat on the spring [N·m], counter-clockwise; 0 for an axle free to turn.
        seat_horizontal : array_like
            Horizontal force of the seat on the spring [N]; 0 for an axle free to slide.

        Returns
        -------
        dict of ndarray
            ``eye_x``, ``eye_z`` (the fixed eye's pin), ``shackle_x``, ``shackle_z`` (the
            shackle's force on the spring eye, equal to the shackle's chassis pin force on the
            link), ``shackle_tension`` [N] (> 0 tension), ``angle`` [rad].
        """
        d = np.asarray(delta, dtype=float)
        F = np.broadcast_to(np.asarray(force, dtype=float), d.shape)
        M = np.broadcast_to(np.asarray(seat_couple, dtype=float), d.shape)
        H = np.broadcast_to(np.asarray(seat_horizontal, dtype=float), d.shape)
        if not (np.all(np.isfinite(F)) and np.all(np.isfinite(M)) and np.all(np.isfinite(H))):
            raise ExleafError("seat force, couple and horizontal force must be finite")
        phi = np.asarray(self.angle(d), dtype=float)
        sx, sz = self._shackle_eye(phi)
        qx, qz = self._seat(phi)
        E = self.eye_pin
        ux, uz = self.shackle.direction(phi)  # pin -> eye; the link pulls the eye along -u
        nx, nz = -ux, -uz
        lever = (sx - E[0]) * nz - (sz - E[1]) * nx
        if np.any(np.abs(lever) < 1e-9):
            raise ExleafError("the shackle points at the fixed eye: the pin forces are indeterminate")
        moment = (qx - E[0]) * F - (qz - E[1]) * H + M
        T = -moment / lever
        return {"eye_x": -T * nx - H, "eye_z": -T * nz - F, "shackle_x": T * nx, "shackle_z": T * nz, "shackle_tension": T, "angle": phi}

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "source": self.source,
            "layout": {"a": self.layout.a, "b": self.layout.b},
            "eye_drop": {"front": self.drop[0], "rear": self.drop[1]},
            "shackle": self.shackle.to_dict(),
        }


def _half_angle(ratio):
    """``α`` in (0, π) with ``sin α / α = ratio`` (a chord over its arc length), Newton's method;
    nan where the ratio is not in (0.3, 1): the chord as long as the arc (a straight leaf) or the
    arc more than about a half circle."""
    r = np.asarray(ratio, dtype=float)
    r = np.where((r < 1.0) & (r > 0.3), r, np.nan)  # nan: a flat (or reversed) arc, or beyond a half circle
    a = np.sqrt(6.0 * (1.0 - r))  # small-angle start: sin a/a ≈ 1 − a²/6
    for _ in range(30):
        fa = np.sin(a) / a - r
        dfa = (a * np.cos(a) - np.sin(a)) / (a * a)
        a = a - fa / dfa
    return a


def _arc_through(E, Q, S):
    """``(ρ, α, f)`` of the circular arc from ``E`` through ``Q`` to ``S``: radius [m], half angle
    [rad], and the arc-length fraction of ``Q`` from ``E``."""
    (x1, y1), (x2, y2), (x3, y3) = E, Q, S
    D = 2 * (x1 * (y2 - y3) + x2 * (y3 - y1) + x3 * (y1 - y2))
    ux = ((x1**2 + y1**2) * (y2 - y3) + (x2**2 + y2**2) * (y3 - y1) + (x3**2 + y3**2) * (y1 - y2)) / D
    uy = ((x1**2 + y1**2) * (x3 - x2) + (x2**2 + y2**2) * (x1 - x3) + (x3**2 + y3**2) * (x2 - x1)) / D
    rho = math.hypot(x1 - ux, y1 - uy)
    C = math.hypot(x3 - x1, y3 - y1)
    alpha = math.asin(min(1.0, 0.5 * C / rho))
    th = [math.atan2(p[1] - uy, p[0] - ux) for p in (E, Q, S)]
    f = abs(th[1] - th[0]) / (abs(th[1] - th[0]) + abs(th[2] - th[1]))
    return rho, alpha, f


def eye_shackle_from_dict(d, name: str = "") -> EyeShackleGeometry:
    """An :class:`EyeShackleGeometry` from its file form; unknown keys refused.

    Keys: ``layout`` ``{"a": m, "b": m}`` (seat to the front and rear eye centres, unloaded),
    ``eye_drop`` ``{"front": m, "rear": m}`` (eye centres below the seat, unloaded; in the
    vehicle, above it) or ``camber_radius`` [m] (the unloaded main leaf a circle with its apex
    at the seat), ``shackle`` (:func:`shackle_from_dict`), ``source``, optional ``name``, ``note``.
    """
    if not isinstance(d, dict):
        raise ExleafError("eye-and-shackle file must hold a JSON object")
    check_keys(d, {"name", "source", "layout", "eye_drop", "camber_radius", "shackle", "note", "kind"}, "eye-and-shackle file")
    if d.get("kind", "eye_shackle") != "eye_shackle":
        raise ExleafError(f"eye-and-shackle file: kind must be 'eye_shackle', got {d.get('kind')!r}")
    lay = d.get("layout")
    if not isinstance(lay, dict) or set(lay) != {"a", "b"}:
        raise ExleafError('eye-and-shackle file needs layout {"a": m, "b": m}')
    layout = Layout(lay["a"], lay["b"])
    if ("eye_drop" in d) == ("camber_radius" in d):
        raise ExleafError('eye-and-shackle file needs exactly one of eye_drop {"front": m, "rear": m} and camber_radius [m]')
    if "eye_drop" in d:
        drop = d["eye_drop"]
        if not isinstance(drop, dict) or set(drop) != {"front", "rear"}:
            raise ExleafError('eye_drop must be {"front": m, "rear": m}')
        drop = (drop["front"], drop["rear"])
    else:
        rho = number("camber_radius [m]", d["camber_radius"], positive=True)
        if rho <= max(layout.a, layout.b):
            raise ExleafError(f"camber_radius {rho:g} m must exceed both spans")
        drop = tuple(rho - math.sqrt(rho * rho - s * s) for s in (layout.a, layout.b))
    if "shackle" not in d:
        raise ExleafError("eye-and-shackle file needs a 'shackle' block")
    source = d.get("source", "")
    if not isinstance(source, str) or not source.strip():
        raise ExleafError("eye-and-shackle file needs a non-empty 'source'")
    return EyeShackleGeometry(layout, drop, shackle_from_dict(d["shackle"]), source, str(d.get("name", name)))


def load_eye_shackle(path) -> EyeShackleGeometry:
    """Read an eye-and-shackle file: a path, or a name in ``data/hangers`` (``eye_shackle_*.json``)."""
    p = Path(path)
    if not p.is_file():
        p = find_data_file(str(path), "hangers")
    return eye_shackle_from_dict(read_json(p, "eye-and-shackle file"), name=p.stem)
