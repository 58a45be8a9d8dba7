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

Limits: contact only at stations (one per element length), stations paired on radial lines
(slips of a few mm against a 50 mm station spacing), Coulomb friction with one coefficient
(no static/dynamic difference, no wear, no liner compliance beyond the penalty), no leaf eyes
or shackles, plane model (no twist, no lateral motion).

Frames and signs (the CSV columns of :func:`run_rig`): ``x`` longitudinal from the rear hanger
towards the front hanger, seat at ``x = 0``; ``y`` up.  ``displacement`` is the seat's vertical
displacement from the unloaded spring, ``force`` the actuator's vertical force on the spring
(both negative when the seat is pushed down).  ``front_force_x/y``, ``rear_force_x/y`` are the
forces of each hanger on the spring (global frame; ``y`` positive = pushing up);
``front_contact_x``, ``rear_contact_x`` the contact points' ``x`` (rear one negative),
``loaded_length`` their distance.
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

import exudyn as exu
from exudyn.itemInterface import (MarkerNodeCoordinate, NodeGenericODE2, NodePoint2DSlope1,
                                  NodePointGround, ObjectANCFCable2D, ObjectConnectorCoordinate,
                                  ObjectGenericODE2)

from ..errors import ExleafError
from ..params import Layout
from ..geometry.stack import SpringStack
from .leafstack_contact import hanger_force, station_force, surface_point, unclip

#: Exudyn static solver verbosity (0 = silent); for debugging a stubborn spring.
VERBOSE = 0
COLUMNS = ("time", "displacement", "force", "front_force_x", "front_force_y", "rear_force_x",
           "rear_force_y", "front_contact_x", "rear_contact_x", "loaded_length")

#: Half-width of the main-leaf stretch a hanger contact searches [m].
HANGER_REACH = 0.12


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
    cy: float = -1e3      # far away until placed
    active: bool = False
    q_prev: list = field(default_factory=list)
    Ft_prev: float = 0.0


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

    @property
    def info(self) -> dict:
        """Model size: leaves, elements, ODE2 coordinates, contact stations."""
        return {"leaves": len(self.leaf_nodes), "elements": sum(len(n) - 1 for n in self.leaf_nodes),
                "ode2_coordinates": self.n_ode2, "contact_stations": len(self.stations)}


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


def build_rig(spec: SpringStack, layout: Layout, hanger_radius: float | None = None,
              hanger_friction: float | None = None, seat_rotation: bool = False) -> LeafStackRig:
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

    Returns
    -------
    LeafStackRig
    """
    R = spec.hangers.radius if hanger_radius is None else float(hanger_radius)
    if not (math.isfinite(R) and R >= 0):
        raise ExleafError(f"hanger radius must be >= 0 m, got {hanger_radius}")
    mu_h = spec.hangers.contact.friction if hanger_friction is None else float(hanger_friction)
    if not (math.isfinite(mu_h) and mu_h >= 0):
        raise ExleafError(f"hanger friction must be >= 0, got {hanger_friction}")
    rho, dphi, counts = _leaf_geometry(spec)
    main_s = spec.leaves[0].half_length
    for name, span in (("a", layout.a), ("b", layout.b)):
        if span + HANGER_REACH * 0.5 > main_s:
            raise ExleafError(f"layout {name} = {span} m leaves too little main leaf beyond the hanger "
                              f"(main leaf half length {main_s} m)")
    n_clamp = int(round(spec.clamp.half_length / spec.element_length))
    if seat_rotation and n_clamp == 0:
        raise ExleafError("a seat rotation needs a clamp at least one element long (the clamp is a pin)")
    y_c = -spec.camber_radius  # centre of the arcs; main leaf's seat point at y = 0

    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    n_ground = mbs.AddNode(NodePointGround(referenceCoordinates=[0, 0, 0]))
    m_ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n_ground, coordinate=0))
    n_seat = mbs.AddNode(NodeGenericODE2(referenceCoordinates=[0.0], initialCoordinates=[0.0],
                                         initialCoordinates_t=[0.0], numberOfODE2Coordinates=1))
    m_seat = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n_seat, coordinate=0))
    drive = {"t": np.array([0.0, 1.0]), "u": np.array([0.0, 0.0]), "theta": np.array([0.0, 0.0])}

    def seat_offset(mbs_, t, item, offset):
        return float(np.interp(t, drive["t"], drive["u"]))

    seat_constraint = mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[m_ground, m_seat],
                                                              offsetUserFunction=seat_offset))
    E, dens = spec.material.E, spec.material.density
    leaf_nodes = []
    for i, (lf, r_i, K) in enumerate(zip(spec.leaves, rho, counts)):
        nodes = [mbs.AddNode(NodePoint2DSlope1(referenceCoordinates=_node_coords(r_i, k * dphi, y_c)))
                 for k in range(-K, K + 1)]
        ell = r_i * dphi
        for e in range(2 * K):
            s_mid = abs((e - K + 0.5) * ell)
            t = lf.thickness_at(s_mid * spec.element_length / ell)
            A, I = lf.width * t, lf.width * t ** 3 / 12.0
            mbs.AddObject(ObjectANCFCable2D(nodeNumbers=[nodes[e], nodes[e + 1]], length=ell,
                                            massPerLength=dens * A, bendingStiffness=E * I,
                                            axialStiffness=E * A,
                                            referenceCurvature=-(1.0 / r_i + lf.nip),
                                            useReducedOrderIntegration=0))
        # clamp
        for k in range(-n_clamp, n_clamp + 1):
            node = nodes[k + K]
            coords = (0, 1) if n_clamp == 0 else (0, 1, 2, 3)
            for c in coords:
                m = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=c))
                m0 = m_seat if c == 1 else m_ground
                if seat_rotation:
                    ref = _node_coords(r_i, k * dphi, y_c)
                    mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[m0, m],
                                                            offsetUserFunction=_rotated_offset(drive, ref, c)))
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
            st = _Station(0, (n_lo, n_up), ref, y_lo, y_up, spec.interleaf.normal_stiffness,
                          spec.interleaf.tangential_stiffness, mu)

            def uf(mbs_, t, item, q, q_t, st=st):
                qa = [a + b for a, b in zip(q, st.ref)]
                return station_force(qa, st.y_lo, st.y_up, st.kn, st.kt, st.mu, st.anchor)[0]

            st.item = mbs.AddObject(ObjectGenericODE2(nodeNumbers=[n_lo, n_up], forceUserFunction=uf))
            stations.append(st)

    hangers = {}
    K0 = counts[0]
    ell0 = rho[0] * dphi
    for name, x_h in (("front", layout.a), ("rear", -layout.b)):
        k_c = int(round(x_h / ell0))
        reach = int(math.ceil((HANGER_REACH + 0.2 * R) / ell0))  # a large radius lets the contact travel
        ks = list(range(max(-K0, k_c - reach), min(K0, k_c + reach) + 1))
        nodes = tuple(leaf_nodes[0][k + K0] for k in ks)
        ref = np.concatenate([_node_coords(rho[0], k * dphi, y_c) for k in ks])
        hc = spec.hangers.contact
        hg = _Hanger(name, 0, nodes, ref, ell0, 0.5 * spec.leaves[0].thickness_at(abs(x_h)), R,
                     hc.normal_stiffness, hc.tangential_stiffness, mu_h)
        hg.q_prev = list(ref)

        def huf(mbs_, t, item, q, q_t, hg=hg):
            if not hg.active:
                return [0.0] * len(q)
            qa = [a + b for a, b in zip(q, hg.ref)]
            return hanger_force(qa, hg.ell, hg.half_t, hg.cx, hg.cy, hg.R, hg.kn, hg.kt, hg.mu,
                                hg.q_prev, hg.Ft_prev)[0]

        hg.item = mbs.AddObject(ObjectGenericODE2(nodeNumbers=list(nodes), forceUserFunction=huf))
        hangers[name] = hg

    rig = LeafStackRig(SC, mbs, spec, layout, seat_constraint, leaf_nodes, stations, hangers, drive, n_seat,
                       seat_rotation=seat_rotation)
    mbs.Assemble()
    rig.n_ode2 = len(mbs.systemData.GetODE2Coordinates())
    return rig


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


# ----------------------------------------------------------------------------- solving

def _node_index(rig, nodes) -> np.ndarray:
    """Global ODE2 indices of the coordinates of ANCF nodes (4 each)."""
    idx = []
    for n in nodes:
        i0 = rig.mbs.GetNodeODE2Index(n)
        idx.extend(range(i0, i0 + 4))
    return np.array(idx)


def _static_settings(n_steps: int, duration: float):
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = 1e10
    ss.staticSolver.numberOfLoadSteps = int(n_steps)
    ss.staticSolver.loadStepDuration = float(duration)
    ss.staticSolver.adaptiveStep = True
    ss.staticSolver.minimumStepSize = 1e-4 * float(duration) / max(n_steps, 1)
    # the numerical Jacobian of the Python contact functions has a noise floor near 1e-8
    # relative: tighter tolerances stall Newton there (docs/exudyn_adapter.md, "The leaf stack")
    ss.staticSolver.newton.relativeTolerance = 1e-6
    ss.staticSolver.newton.absoluteTolerance = 1.0
    ss.staticSolver.adaptiveStepRecoveryIterations = 25
    ss.staticSolver.adaptiveStepRecoverySteps = 2
    ss.staticSolver.adaptiveStepIncrease = 2.0
    ss.staticSolver.newton.maxIterations = 30
    ss.staticSolver.newton.useModifiedNewton = False
    ss.staticSolver.verboseMode = VERBOSE
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    return ss


class _Recorder:
    """Post-step function: commits friction states and records the rig's outputs.

    ``t_offset`` is added to the solver's quasi-time to give the signal's time.
    """

    def __init__(self, rig: LeafStackRig, t_offset: float):
        self.rig = rig
        self.t_offset = t_offset
        self.rows = []
        self.st_idx = [_node_index(rig, st.nodes) for st in rig.stations]
        self.hg_idx = {k: _node_index(rig, h.nodes) for k, h in rig.hangers.items()}
        self.record = False
        self.last_t = -math.inf
        self.error = ""

    def __call__(self, mbs, t):
        q = mbs.systemData.GetODE2Coordinates()
        for st, idx in zip(self.rig.stations, self.st_idx):
            qa = list(q[idx] + st.ref)
            _, _, slip, N, Ft = station_force(qa, st.y_lo, st.y_up, st.kn, st.kt, st.mu, st.anchor)
            st.anchor = slip - unclip(Ft, st.mu * N) / st.kt
        out = {}
        for name, hg in self.rig.hangers.items():
            qa = list(q[self.hg_idx[name]] + hg.ref)
            if hg.active:
                _, (e, xi, gap, N, Ft, px, py, fx, fy) = hanger_force(
                    qa, hg.ell, hg.half_t, hg.cx, hg.cy, hg.R, hg.kn, hg.kt, hg.mu, hg.q_prev, hg.Ft_prev)
                n_el = len(hg.nodes) - 1
                if (e == 0 and xi <= 0.0) or (e == n_el - 1 and xi >= 1.0):
                    self.error = (f"the {name} hanger contact ran off the modelled stretch of the main leaf "
                                  f"(hanger radius too large or displacement too far)")
                    raise ExleafError(self.error)
                hg.Ft_prev = unclip(Ft, hg.mu * N)
            else:
                px = py = fx = fy = 0.0
            hg.q_prev = qa
            out[name] = (fx, fy, px, py)
        if self.record:
            F = mbs.GetObjectOutput(self.rig.seat_constraint, exu.OutputVariableType.Force)
            row = (t + self.t_offset, F, *out["front"][:2], *out["rear"][:2], out["front"][2], out["rear"][2])
            if self.rig.seat_rotation:
                row += self._seat_rotation_and_torque(t, out)
            self.rows.append(row)
        self.last_t = t
        return True

    def _seat_rotation_and_torque(self, t, out):
        """The clamp's rotation [rad] and the couple the seat puts on the spring [N·m]
        (counter-clockwise), from the spring's balance: minus the hangers' moment about the
        seat point (the leaves' contacts are internal)."""
        drive = self.rig.drive
        u = float(np.interp(t, drive["t"], drive["u"]))
        moment = sum(px * fy - (py - u) * fx for fx, fy, px, py in out.values())
        return float(np.interp(t, drive["t"], drive["theta"])), -moment


def _solve(rig: LeafStackRig, n_steps: int, duration: float, t_start: float = 0.0) -> None:
    ss = _static_settings(n_steps, duration)
    ss.staticSolver.loadStepStart = t_start
    try:
        ok = rig.mbs.SolveStatic(ss)
    except Exception as e:  # exudyn raises RuntimeError/SolverError on failure
        ok = False
        msg = str(e).splitlines()[0] if str(e) else type(e).__name__
    else:
        msg = ""
    if not ok:
        raise ExleafError(f"leaf-stack rig: static solver did not converge while settling the assembled "
                          f"spring (nip preload) {msg}".strip())


def settle(rig: LeafStackRig) -> None:
    """Solve the unloaded, assembled spring (nip preload, no hangers) and place the hangers.

    Each hanger circle is put under the main leaf's lower surface at ``x = +a`` / ``x = -b``,
    touching it, the circle's centre on the surface normal there.
    """
    mbs = rig.mbs
    rec = _Recorder(rig, 0.0)
    mbs.SetPostStepUserFunction(rec)
    rig.drive["t"], rig.drive["u"] = np.array([0.0, 1.0]), np.array([0.0, 0.0])
    if len(rig.spec.leaves) > 1:  # one leaf is built stress-free: nothing to settle
        _solve(rig, 2, 1.0)
    q = mbs.systemData.GetODE2Coordinates()
    mbs.systemData.SetODE2Coordinates(q, configuration=exu.ConfigurationType.Initial)
    for name, hg in rig.hangers.items():
        x_target = rig.layout.a if name == "front" else -rig.layout.b
        qa = list(q[_node_index(rig, hg.nodes)] + hg.ref)
        # find the lower-surface point with x = x_target (bisection over the chain)
        n_el = len(hg.nodes) - 1
        found = None
        for e in range(n_el):
            x0 = surface_point(qa, e, 0.0, hg.ell, -hg.half_t)[0]
            x1 = surface_point(qa, e, 1.0, hg.ell, -hg.half_t)[0]
            if (x0 - x_target) * (x1 - x_target) <= 0:
                lo, hi = 0.0, 1.0
                for _ in range(60):
                    mid = 0.5 * (lo + hi)
                    xm = surface_point(qa, e, mid, hg.ell, -hg.half_t)[0]
                    if (x0 - x_target) * (xm - x_target) <= 0:
                        hi = mid
                    else:
                        lo = mid
                found = (e, 0.5 * (lo + hi))
                break
        if found is None:
            raise ExleafError(f"{name} hanger at x={x_target} m is not under the main leaf")
        px, py, tx, ty, *_ = surface_point(qa, found[0], found[1], hg.ell, -hg.half_t)
        nx, ny = -ty, tx
        hg.cx, hg.cy = px - hg.R * nx, py - hg.R * ny
        hg.active = True
        hg.q_prev = qa
        hg.Ft_prev = 0.0


def checked_run_input(spec, layout: Layout, time, displacement):
    """``(SpringStack, t, x)`` for a run, or an :class:`ExleafError` naming what is wrong.

    ``spec`` may be a name or path (:func:`exleaf.geometry.stack.load_spring`); ``time`` must increase
    strictly, both arrays be 1-D, finite and of the same length >= 2.
    """
    if not isinstance(spec, SpringStack):
        from ..geometry.stack import load_spring

        spec = load_spring(spec)
    if not isinstance(layout, Layout):
        raise ExleafError("layout must be an exleaf.params.Layout")
    t = np.asarray(time, dtype=float)
    x = np.asarray(displacement, dtype=float)
    if t.ndim != 1 or t.shape != x.shape or len(t) < 2:
        raise ExleafError("time and displacement must be 1-D arrays of the same length >= 2")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(x))) or np.any(np.diff(t) <= 0):
        raise ExleafError("time must increase strictly and all values be finite")
    return spec, t, x


def run_rig(spec: SpringStack, layout: Layout, time, displacement, hanger_radius: float | None = None,
            friction: float | None = None, noise=None, sample_rate: float | None = None,
            seed: int = 0, return_info: bool = False, seat_rotation=None):
    """Drive the seat of the leaf-stack model through a displacement history (quasi-static).

    Parameters
    ----------
    spec : SpringStack, str or Path
        The spring, or its name/path for :func:`exleaf.geometry.stack.load_spring`.
    layout : Layout
        Hanger spacings [m].
    time, displacement : array_like
        Signal samples [s], [m] (compression negative); time strictly increasing.
    hanger_radius : float, optional
        Hanger face radius [m]; 0 is a knife edge; default from the spring file.
    friction : float, optional
        Friction coefficient on the hangers; default from the spring file.
    noise : tuple (force_std, displacement_std), optional
        Gaussian sensor noise added to the recorded ``force`` [N] and ``displacement`` [m].
    sample_rate : float, optional
        Resample the signal to this rate [Hz] before solving (one load step per sample).
    seed : int
        Seed of the noise generator.
    return_info : bool
        Also return a dict with model size, load steps and wall time.
    seat_rotation : array_like, optional
        Rotation of the clamp about the seat point at each sample [rad], counter-clockwise in
        the rig frame (the front end up): the spring wound up by its seat, as an axle's brake
        torque winds it in a vehicle (where the spring is the rig's upside down).

    Returns
    -------
    pandas.DataFrame
        Columns :data:`COLUMNS` (see the module notes for frames and signs), with a seat
        rotation also ``seat_rotation`` [rad] and ``seat_torque`` [N·m] (the couple of the seat
        on the spring, counter-clockwise); with ``return_info`` a tuple ``(frame, info)``.

    Raises
    ------
    ExleafError
        Bad input, or the solver did not converge (the message names the load step).
    """
    spec, t, x = checked_run_input(spec, layout, time, displacement)
    rotates = seat_rotation is not None
    theta = np.zeros_like(x) if not rotates else np.asarray(seat_rotation, dtype=float)
    if theta.shape != x.shape or not np.all(np.isfinite(theta)):
        raise ExleafError("seat rotation must be finite and have one value per displacement sample")
    if sample_rate is not None:
        if not (sample_rate > 0 and math.isfinite(sample_rate)):
            raise ExleafError(f"sample rate must be positive, got {sample_rate}")
        tn = np.arange(t[0], t[-1] + 0.5 / sample_rate, 1.0 / sample_rate)
        x = np.interp(tn, t, x)
        theta = np.interp(tn, t, theta)
        t = tn
    wall0 = _time.perf_counter()
    rig = build_rig(spec, layout, hanger_radius, friction, seat_rotation=rotates)
    settle(rig)
    # ramp from the unloaded spring to the signal's first value, then the signal itself;
    # the solver's quasi-time runs over both, one load step per sample
    dt = float(np.median(np.diff(t)))
    step_max = max(float(np.max(np.abs(np.diff(x)))), 1e-4)
    n_ramp = max(int(math.ceil(abs(x[0]) / step_max)), 1) + 2
    t_ramp = t[0] - dt * np.arange(n_ramp, 0, -1)
    ramp = 0.5 * (1 - np.cos(np.pi * np.arange(n_ramp) / n_ramp))
    t_all = np.concatenate([t_ramp, t])
    x_all = np.concatenate([x[0] * ramp, x])
    t0 = t_all[0]
    rig.drive["t"], rig.drive["u"] = t_all - t0, x_all
    rig.drive["theta"] = np.concatenate([theta[0] * ramp, theta])
    rec = _Recorder(rig, t0)
    rec.record = True
    rig.mbs.SetPostStepUserFunction(rec)
    ss = _static_settings(len(t_all) - 1, t_all[-1] - t0)
    try:
        ok = rig.mbs.SolveStatic(ss)
        msg = ""
    except Exception as e:
        ok, msg = False, (str(e).splitlines() or [type(e).__name__])[0]
    if not ok:
        # the failing load step is the first sample after the last accepted one
        t_ok = rec.last_t + t0 if math.isfinite(rec.last_t) else t0 - dt
        k_all = min(int(np.searchsorted(t_all, t_ok + 1e-9 * dt, side="right")), len(t_all) - 1)
        k = k_all - n_ramp
        where = "in the ramp to the first sample" if k < 0 else f"at load step {k} of {len(t)}"
        raise ExleafError(f"leaf-stack rig did not converge {where} (t = {t_all[k_all]:.4g} s, "
                          f"x = {x_all[k_all] * 1e3:.2f} mm): {rec.error or msg}")
    rows = np.array(rec.rows)
    wall = _time.perf_counter() - wall0
    # one row per signal sample (adaptive sub-steps dropped by interpolation on time)
    cols = {}
    for j, name in enumerate(("force", "front_force_x", "front_force_y", "rear_force_x", "rear_force_y",
                              "front_contact_x", "rear_contact_x") + (("seat_rotation", "seat_torque") if rotates
                                                                      else ())):
        cols[name] = np.interp(t, rows[:, 0], rows[:, j + 1])
    df = pd.DataFrame({"time": t, "displacement": x, **cols})
    df["loaded_length"] = df["front_contact_x"] - df["rear_contact_x"]
    if noise is not None:
        f_std, x_std = noise
        rng = np.random.default_rng(seed)
        df["force"] += rng.normal(0.0, f_std, len(df))
        df["displacement"] += rng.normal(0.0, x_std, len(df))
    if return_info:
        info = dict(rig.info, load_steps=len(t_all) - 1, solver_steps=len(rows), wall_time_s=wall)
        return df, info
    return df


#: Sample rate of the rig's signals [Hz]: one static load step per sample.
RIG_SAMPLE_RATE = 5.0
#: Default sensor noise of ``--noise``: load cell [N] and displacement transducer [m] (1 sigma).
DEFAULT_NOISE = (30.0, 2e-5)


def run_named(spring, layout, signal: str, noise=None, hanger_radius=None, hanger_friction=None,
              sample_rate: float = RIG_SAMPLE_RATE, seed: int = 0, return_info: bool = False):
    """The rig record of a named spring, layout and signal (what ``exleaf rig`` writes).

    Parameters
    ----------
    spring : str, Path or SpringStack
        Spring name (``multileaf``, ``parabolic``), JSON path, or a description.
    layout : str or Layout
        Layout name (``normal``, ``min``, ``pos1`` ... ``pos5``), ``"A,B"`` or a Layout.
    signal : str
        ``outer``, ``outer_f<ratio>``, ``signal1`` or ``random``, scaled to the spring's
        ``working_range``.
    noise : tuple or None
        (force_std [N], displacement_std [m]); see :data:`DEFAULT_NOISE`.
    hanger_radius, hanger_friction : float, optional
        Override the spring file's hangers.
    sample_rate : float
        Signal sample rate [Hz] at the base frequency (``outer_f2`` has twice as many samples
        per second, the same per cycle).
    seed : int
        Seed of the random signal and of the noise.
    """
    from ..geometry.rig_layouts import get_layout
    from ..analysis.signals import named_signal
    from ..geometry.stack import SpringStack, load_spring

    spec = spring if isinstance(spring, SpringStack) else load_spring(spring)
    lay = layout if isinstance(layout, Layout) else get_layout(layout)
    sig = named_signal(signal, *spec.working_range, fs=sample_rate, seed=seed)
    return run_rig(spec, lay, sig.time, sig.displacement, hanger_radius=hanger_radius,
                   friction=hanger_friction, noise=noise, seed=seed, return_info=return_info)
