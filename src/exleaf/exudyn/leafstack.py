"""High-fidelity leaf-stack spring on a test rig, in Exudyn: the reference "measurements".

What the model is
-----------------
- Each leaf is a chain of Exudyn ``ObjectANCFCable2D`` elements (geometrically nonlinear
  Euler-Bernoulli beams, nodes ``NodePoint2DSlope1``), built on its assembled circular arc, with a
  stress-free curvature that differs by the leaf's *nip* (so the assembled leaves press on each
  other) and a bending stiffness from its local thickness (tapered leaves: per element).
- The centre clamp: every leaf node within the clamp length is tied rigidly to the axle seat by
  Exudyn coordinate constraints (position and slope); the seat's vertical coordinate is driven
  by the rig actuator (``ObjectConnectorCoordinate`` with a prescribed offset).  Optionally
  (``seat_rotation``) the clamp also turns rigidly about the seat point, every clamp
  constraint's offset following the turned node's position and slope, and the rig reports the
  seat's couple on the spring (axle wind-up).
- Leaf-to-leaf contact is *discrete*: a contact station at every node of the upper leaf of each
  pair (``full`` contact) or at its tip nodes only through a liner (``tip`` contact, parabolic
  springs).  A station is an Exudyn ``ObjectGenericODE2`` on the two facing nodes whose Python
  force function computes the gap and slip of the facing *surfaces* (centre lines offset by
  half thicknesses along the current normals) and applies a penalty normal force and a Coulomb
  friction force through an elastic stick (Jenkins element), with the lever arms that make
  friction bend the leaves (:mod:`exleaf.exudyn.leafstack_contact`).  The stick anchors are
  committed once per converged load step (post-step function), so the friction is rate
  independent and exact in Exudyn's static solver.  What is committed is the stick force whose
  rounded clip is the present friction force (``leafstack_contact.unclip``), so committing a
  step that did not slip leaves the friction force as it was, whatever the load-step size.
- The hangers are fixed circles (radius R, 0 = knife edge) under the main leaf's ends, at
  ``x = +a`` (front) and ``x = -b`` (rear), touching the unloaded spring's lower surface there;
  contact point found on the cubic centre line (the leaf rolls and slides), penalty normal force
  and Coulomb friction with elastic stick.
- The rig is quasi-static: Exudyn's static solver, one load step per sample of the displacement
  signal (adaptive sub-steps where Newton struggles).  Inertia plays no part, so the force does
  not depend on the signal's rate (tested).

Hanger radius: ``R = 0`` is a knife edge, the contact point stays at ``x = a`` / ``-b`` (the
supports of Eq. 3.6/3.8).  A finite ``R`` is a cylinder touching the unloaded leaf at the
nominal point; the leaf rolls on it and the contact point moves (about ``R`` times the change of
end slope, plus rolling along the cambered leaf).  ``R -> inf`` is a flat pad tangent to the
unloaded leaf at the nominal point: on a cambered leaf its contact runs far along the leaf
(the span is then set by the leaf's curvature, not by the hanger's position), so "flat" in the
sense of fixed supports is ``R = 0`` here.  Radii from 0 to 0.3 m were run on both springs
(at 0.3 m the normal layout's loaded length shrinks from 965 to 805 mm over the working range);
at 1 m the contact search leaves the modelled stretch of the main leaf and the run stops with an
error.

Eye and shackle ends (``ends=`` a :class:`exleaf.geometry.shackle.Shackle`): instead of the
hangers, the main leaf's two end nodes hang from a *chassis*, a rigid body of three coordinates
(horizontal position, vertical position, rotation about the unloaded seat point) whose vertical
position is held and whose other two are free, so that relative to the chassis the clamped seat
is pushed vertically and is free to slide and turn (an axle located only by its spring; the
chassis turns about the seat's vertical line, so the seat transmits no couple).  The
fixed eye is a stiff penalty spring (:data:`PIN_STIFFNESS`) between the main leaf's end node
and a chassis point, position only (the leaf turns freely in its eye); the shackle is a stiff
spring of the shackle's length between the other end node and a chassis pin, placed at the
shackle's design angle from the settled, unloaded spring's end, free to swing.  No friction in
the eye or shackle bushes.

Limits: contact only at stations (one per element length), stations paired on radial lines
(slips of a few mm against a 50 mm station spacing), Coulomb friction with one coefficient
(no static/dynamic difference, no wear, no liner compliance beyond the penalty), frictionless
eye and shackle pins, plane model (no twist, no lateral motion).

How the rig is solved and what it records: :mod:`exleaf.exudyn.leafstack_run`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import exudyn as exu
import numpy as np
from exudyn.itemInterface import (
    MarkerNodeCoordinate,
    NodeGenericODE2,
    NodePoint2DSlope1,
    NodePointGround,
    ObjectANCFCable2D,
    ObjectConnectorCoordinate,
    ObjectGenericODE2,
)

from ..errors import ExleafError
from ..geometry.stack import SpringStack
from ..params import Layout
from .leafstack_contact import hanger_force, station_force

#: Half-width of the main-leaf stretch a hanger contact searches [m].
HANGER_REACH = 0.12
#: Penalty stiffness of the eye pin and of the shackle link [N/m] (40 kN: 20 µm).
PIN_STIFFNESS = 2e9
#: Stiffness holding the chassis' free coordinates while the unloaded spring settles [N/m, N·m].
SETTLE_HOLD = 1e8


@dataclass
class _Station:
    item: int
    nodes: tuple
    ref: np.ndarray
    y_lo: float
    y_up: float
    kn: float
    kt: float
    mu: float
    anchor: float = 0.0


@dataclass
class _Hanger:
    name: str
    item: int
    nodes: tuple
    ref: np.ndarray
    ell: float
    half_t: float
    R: float
    kn: float
    kt: float
    mu: float
    cx: float = 0.0
    cy: float = -1e3  # far away until placed
    active: bool = False
    q_prev: list = field(default_factory=list)
    Ft_prev: float = 0.0


@dataclass
class _Pins:
    """Eye and shackle ends: the chassis node and the penalty springs of its two pins."""

    shackle: object  # exleaf.geometry.shackle.Shackle
    item: int
    chassis_node: int
    end_nodes: dict  # {"front": node, "rear": node}
    ref: np.ndarray  # reference coordinates [chassis (3), rear end node (4), front end node (4), seat x]
    eye_point: np.ndarray = field(default_factory=lambda: np.zeros(2))  # on the chassis, at X=Z=Θ=0
    shackle_pin: np.ndarray = field(default_factory=lambda: np.zeros(2))
    active: bool = False
    seat_x_node: int = -1
    seat_x_hold: object = None
    #: Chassis rotation [rad] held by :data:`SETTLE_HOLD` for a solve (``None``: free); the rig
    #: holds it for one solve when its wind-up mode is nearly singular (``leafstack_run``).
    theta_hold: float | None = None

    def forces(self, qa):
        """Generalised forces on ``[chassis (3), rear node (4), front node (4), seat x (1)]`` and
        the pin forces.

        The chassis (held horizontally at ``X``) turns by ``th`` about the point ``(x_s, Z)`` on
        the vertical line of the seat (``x_s`` the clamp's horizontal position), so that the
        seat transmits no couple.  Returns ``(Q, info)``; ``info``: ``{"front": (fx, fz),
        "rear": (fx, fz)}`` the pins' forces on the spring (rig frame), ``tension`` [N],
        ``angle`` [rad] from the chassis' vertical (positive: the eye outboard of the pin),
        ``chassis`` ``(x_s, th)``.
        """
        X, Z, th, xs = qa[0], qa[1], qa[2], qa[11]
        cs, sn = math.cos(th), math.sin(th)
        nodes = {"rear": qa[3:5], "front": qa[7:9]}
        Q = [0.0] * 12
        if not self.active:
            Q[0], Q[2] = -SETTLE_HOLD * X, -SETTLE_HOLD * th
            return Q, None
        eye_end = "front" if self.shackle.end == "rear" else "rear"
        out = {}
        for end, p in ((eye_end, self.eye_point), (self.shackle.end, self.shackle_pin)):
            ax = cs * (p[0] + X - xs) - sn * p[1]
            az = sn * (p[0] + X - xs) + cs * p[1]
            px, pz = xs + ax, Z + az
            rx, rz = nodes[end]
            if end == eye_end:
                fx, fz = PIN_STIFFNESS * (px - rx), PIN_STIFFNESS * (pz - rz)
            else:
                dx, dz = rx - px, rz - pz
                ln = math.hypot(dx, dz)
                T = PIN_STIFFNESS * (ln - self.shackle.length)
                fx, fz = -T * dx / ln, -T * dz / ln
                # angle in the chassis frame: eye relative to pin, rotated back by -th
                ux, uz = cs * dx + sn * dz, -sn * dx + cs * dz
                out["tension"] = T
                out["angle"] = math.atan2(self.shackle.outboard * ux, self.shackle.side * uz)
            out[end] = (fx, fz)
            i = 3 if end == "rear" else 7
            Q[i] += fx
            Q[i + 1] += fz
            # the force on the chassis is -f; dP/dX = R e_x, dP/dZ = e_z, dP/dth = (-az, ax),
            # dP/dx_s = e_x - R e_x
            Q[0] -= cs * fx + sn * fz
            Q[1] -= fz
            Q[2] -= ax * fz - az * fx
            Q[11] -= (1.0 - cs) * fx - sn * fz
        Q[0] -= SETTLE_HOLD * X
        if self.theta_hold is not None:
            Q[2] -= SETTLE_HOLD * (th - self.theta_hold)
        out["chassis"] = (xs, th)
        return Q, out


@dataclass
class LeafStackRig:
    """An assembled Exudyn rig model (see :func:`build_rig`)."""

    SC: object
    mbs: object
    spec: SpringStack
    layout: Layout
    seat_constraint: int
    leaf_nodes: list
    stations: list
    hangers: dict
    drive: dict
    seat_node: int = -1
    n_ode2: int = 0
    seat_rotation: bool = False
    pins: _Pins | None = None

    @property
    def info(self) -> dict:
        """Model size: leaves, elements, ODE2 coordinates, contact stations."""
        return {
            "leaves": len(self.leaf_nodes),
            "elements": sum(len(n) - 1 for n in self.leaf_nodes),
            "ode2_coordinates": self.n_ode2,
            "contact_stations": len(self.stations),
        }


def _leaf_geometry(spec: SpringStack):
    """Radii, node angles and arc-length stations of every leaf in the assembled spring."""
    h = spec.element_length
    rho = [spec.camber_radius]
    for i in range(1, len(spec.leaves)):
        rho.append(rho[-1] + 0.5 * (spec.leaves[i - 1].thickness_at(0.0) + spec.leaves[i].thickness_at(0.0)))
    dphi = h / spec.camber_radius
    counts = [int(round(lf.half_length / h)) for lf in spec.leaves]
    return rho, dphi, counts


def _node_coords(rho, phi, y_centre):
    return [rho * math.sin(phi), y_centre + rho * math.cos(phi), math.cos(phi), -math.sin(phi)]


def build_rig(
    spec: SpringStack,
    layout: Layout,
    hanger_radius: float | None = None,
    hanger_friction: float | None = None,
    seat_rotation: bool = False,
    ends=None,
) -> LeafStackRig:
    """Build the Exudyn model of the spring on the rig (not yet solved).

    Parameters
    ----------
    spec : SpringStack
        The spring.
    layout : Layout
        Hanger spacings a (front) and b (rear) [m].
    hanger_radius : float, optional
        Hanger face radius [m] (0: knife edge); default ``spec.hangers.radius``.
    hanger_friction : float, optional
        Friction coefficient on the hangers; default ``spec.hangers.contact.friction``.
    seat_rotation : bool
        Let the rig also turn the clamp about the seat point by ``drive["theta"]`` [rad]
        (counter-clockwise in the rig frame: the front end up), a rigid rotation of every
        clamped node's position and slope; needs a clamp of at least one element.
    ends : Shackle, optional
        Hang the main leaf's ends from an eye and a shackle (:class:`exleaf.geometry.shackle.Shackle`)
        instead of resting it on hangers (the module notes); ``layout`` is then unused.

    Returns
    -------
    LeafStackRig
    """
    if ends is not None:
        from ..geometry.shackle import Shackle

        if not isinstance(ends, Shackle):
            raise ExleafError("ends must be an exleaf.geometry.shackle.Shackle (eye and shackle) or None (hangers)")
        if seat_rotation:
            raise ExleafError("a prescribed seat rotation and eye-and-shackle ends are not combined (the seat turns freely on its eyes)")
        layout = Layout(spec.leaves[0].half_length, spec.leaves[0].half_length)  # not used: ends at the leaf's ends
    R = spec.hangers.radius if hanger_radius is None else float(hanger_radius)
    if not (math.isfinite(R) and R >= 0):
        raise ExleafError(f"hanger radius must be >= 0 m, got {hanger_radius}")
    mu_h = spec.hangers.contact.friction if hanger_friction is None else float(hanger_friction)
    if not (math.isfinite(mu_h) and mu_h >= 0):
        raise ExleafError(f"hanger friction must be >= 0, got {hanger_friction}")
    rho, dphi, counts = _leaf_geometry(spec)
    main_s = spec.leaves[0].half_length
    for name, span in () if ends is not None else (("a", layout.a), ("b", layout.b)):
        if span + HANGER_REACH * 0.5 > main_s:
            raise ExleafError(f"layout {name} = {span} m leaves too little main leaf beyond the hanger (main leaf half length {main_s} m)")
    n_clamp = int(round(spec.clamp.half_length / spec.element_length))
    if seat_rotation and n_clamp == 0:
        raise ExleafError("a seat rotation needs a clamp at least one element long (the clamp is a pin)")
    y_c = -spec.camber_radius  # centre of the arcs; main leaf's seat point at y = 0

    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    n_ground = mbs.AddNode(NodePointGround(referenceCoordinates=[0, 0, 0]))
    m_ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n_ground, coordinate=0))
    n_seat = mbs.AddNode(NodeGenericODE2(referenceCoordinates=[0.0], initialCoordinates=[0.0], initialCoordinates_t=[0.0], numberOfODE2Coordinates=1))
    m_seat = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n_seat, coordinate=0))
    drive = {"t": np.array([0.0, 1.0]), "u": np.array([0.0, 0.0]), "theta": np.array([0.0, 0.0])}
    m_seat_x, n_seat_x = m_ground, -1
    if ends is not None:
        # the clamp slides horizontally on a free seat coordinate (eye and shackle ends)
        n_seat_x = mbs.AddNode(
            NodeGenericODE2(referenceCoordinates=[0.0], initialCoordinates=[0.0], initialCoordinates_t=[0.0], numberOfODE2Coordinates=1)
        )
        m_seat_x = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n_seat_x, coordinate=0))
        # held while the unloaded spring settles (no pins yet), released when the pins are placed
        seat_x_hold = mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[m_ground, m_seat_x]))

    def seat_offset(mbs_, t, item, offset):
        return float(np.interp(t, drive["t"], drive["u"]))

    seat_constraint = mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[m_ground, m_seat], offsetUserFunction=seat_offset))
    E, dens = spec.material.E, spec.material.density
    leaf_nodes = []
    for lf, r_i, K in zip(spec.leaves, rho, counts):
        nodes = [mbs.AddNode(NodePoint2DSlope1(referenceCoordinates=_node_coords(r_i, k * dphi, y_c))) for k in range(-K, K + 1)]
        ell = r_i * dphi
        for e in range(2 * K):
            s_mid = abs((e - K + 0.5) * ell)
            t = lf.thickness_at(s_mid * spec.element_length / ell)
            A, I = lf.width * t, lf.width * t**3 / 12.0
            mbs.AddObject(
                ObjectANCFCable2D(
                    nodeNumbers=[nodes[e], nodes[e + 1]],
                    length=ell,
                    massPerLength=dens * A,
                    bendingStiffness=E * I,
                    axialStiffness=E * A,
                    referenceCurvature=-(1.0 / r_i + lf.nip),
                    useReducedOrderIntegration=0,
                )
            )
        # clamp
        for k in range(-n_clamp, n_clamp + 1):
            node = nodes[k + K]
            coords = (0, 1) if n_clamp == 0 else (0, 1, 2, 3)
            for c in coords:
                m = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=c))
                m0 = m_seat if c == 1 else (m_seat_x if c == 0 else m_ground)
                if seat_rotation:
                    ref = _node_coords(r_i, k * dphi, y_c)
                    mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[m0, m], offsetUserFunction=_rotated_offset(drive, ref, c)))
                else:
                    mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[m0, m]))
        leaf_nodes.append(nodes)

    stations = []
    for i in range(1, len(spec.leaves)):
        lo, up = spec.leaves[i - 1], spec.leaves[i]
        K_lo, K_up = counts[i - 1], counts[i]
        mu = spec.friction_of(i)
        ks = [k for k in range(-K_up, K_up + 1) if abs(k) > n_clamp]
        if up.contact == "tip":
            ks = [k for k in ks if abs(k) == K_up]
        for k in ks:
            s = abs(k) * spec.element_length
            y_lo = 0.5 * lo.thickness_at(s)
            y_up = 0.5 * up.thickness_at(s)
            if up.contact == "tip":  # liner fills the geometric gap
                y_up = (rho[i] - rho[i - 1]) - y_lo
            n_lo, n_up = leaf_nodes[i - 1][k + K_lo], leaf_nodes[i][k + K_up]
            ref = np.array(_node_coords(rho[i - 1], k * dphi, y_c) + _node_coords(rho[i], k * dphi, y_c))
            st = _Station(0, (n_lo, n_up), ref, y_lo, y_up, spec.interleaf.normal_stiffness, spec.interleaf.tangential_stiffness, mu)

            def uf(mbs_, t, item, q, q_t, st=st):
                qa = [a + b for a, b in zip(q, st.ref)]
                return station_force(qa, st.y_lo, st.y_up, st.kn, st.kt, st.mu, st.anchor)[0]

            st.item = mbs.AddObject(ObjectGenericODE2(nodeNumbers=[n_lo, n_up], forceUserFunction=uf))
            stations.append(st)

    hangers = {}
    K0 = counts[0]
    ell0 = rho[0] * dphi
    pins = None
    if ends is not None:
        pins = _add_pins(mbs, ends, leaf_nodes[0], m_ground, n_seat_x)
        pins.seat_x_hold = seat_x_hold
    for name, x_h in () if ends is not None else (("front", layout.a), ("rear", -layout.b)):
        k_c = int(round(x_h / ell0))
        reach = int(math.ceil((HANGER_REACH + 0.2 * R) / ell0))  # a large radius lets the contact travel
        ks = list(range(max(-K0, k_c - reach), min(K0, k_c + reach) + 1))
        nodes = tuple(leaf_nodes[0][k + K0] for k in ks)
        ref = np.concatenate([_node_coords(rho[0], k * dphi, y_c) for k in ks])
        hc = spec.hangers.contact
        hg = _Hanger(name, 0, nodes, ref, ell0, 0.5 * spec.leaves[0].thickness_at(abs(x_h)), R, hc.normal_stiffness, hc.tangential_stiffness, mu_h)
        hg.q_prev = list(ref)

        def huf(mbs_, t, item, q, q_t, hg=hg):
            if not hg.active:
                return [0.0] * len(q)
            qa = [a + b for a, b in zip(q, hg.ref)]
            return hanger_force(qa, hg.ell, hg.half_t, hg.cx, hg.cy, hg.R, hg.kn, hg.kt, hg.mu, hg.q_prev, hg.Ft_prev)[0]

        hg.item = mbs.AddObject(ObjectGenericODE2(nodeNumbers=list(nodes), forceUserFunction=huf))
        hangers[name] = hg

    rig = LeafStackRig(SC, mbs, spec, layout, seat_constraint, leaf_nodes, stations, hangers, drive, n_seat, seat_rotation=seat_rotation, pins=pins)
    mbs.Assemble()
    rig.n_ode2 = len(mbs.systemData.GetODE2Coordinates())
    return rig


def _add_pins(mbs, shackle, main_nodes, m_ground, n_seat_x) -> _Pins:
    """The chassis node (X, Z, Θ; Z held, X held by a stiff spring), and the eye and shackle
    penalty springs on the main leaf's end nodes (pins placed by
    :func:`exleaf.exudyn.leafstack_run.settle`); ``n_seat_x``: the clamp's horizontal coordinate."""
    n_ch = mbs.AddNode(
        NodeGenericODE2(
            referenceCoordinates=[0.0, 0.0, 0.0], initialCoordinates=[0.0, 0.0, 0.0], initialCoordinates_t=[0.0, 0.0, 0.0], numberOfODE2Coordinates=3
        )
    )
    m_z = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n_ch, coordinate=1))
    mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[m_ground, m_z]))
    rear, front = main_nodes[0], main_nodes[-1]
    ref = np.concatenate(
        [[0.0, 0.0, 0.0], mbs.GetNodeParameter(rear, "referenceCoordinates"), mbs.GetNodeParameter(front, "referenceCoordinates"), [0.0]]
    )
    pins = _Pins(shackle, 0, n_ch, {"front": front, "rear": rear}, ref, seat_x_node=n_seat_x)

    def uf(mbs_, t, item, q, q_t, pins=pins):
        return pins.forces([a + b for a, b in zip(q, pins.ref)])[0]

    pins.item = mbs.AddObject(ObjectGenericODE2(nodeNumbers=[n_ch, rear, front, n_seat_x], forceUserFunction=uf))
    return pins


def _rotated_offset(drive: dict, ref, c: int):
    """Offset function of a clamp constraint on coordinate ``c`` of a node at ``ref``
    (``[x, y, x', y']``, seat point at the origin): the change of that coordinate when the
    clamp turns by ``drive["theta"]`` about the seat point (the seat's vertical motion is the
    constraint's other marker)."""
    pair = (ref[0], ref[1]) if c < 2 else (ref[2], ref[3])
    row = c % 2

    def offset(mbs_, t, item, lOffset):
        th = float(np.interp(t, drive["t"], drive["theta"]))
        cs, sn = math.cos(th), math.sin(th)
        turned = (cs * pair[0] - sn * pair[1], sn * pair[0] + cs * pair[1])
        return turned[row] - pair[row]

    return offset


def node_index(rig, nodes) -> np.ndarray:
    """Global ODE2 indices of the coordinates of ANCF nodes (4 each)."""
    idx = []
    for n in nodes:
        i0 = rig.mbs.GetNodeODE2Index(n)
        idx.extend(range(i0, i0 + 4))
    return np.array(idx)
