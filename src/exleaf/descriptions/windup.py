r"""Axle wind-up: a leaf spring's resistance to the axle's rotation, brake and traction cases.

Pure numpy (no Exudyn; the solve is :mod:`exleaf.exudyn.windup`).

Wind-up stiffness
-----------------
Braking or driving torque on a solid axle (the tyre's longitudinal force ``X`` at the wheel
radius ``R``: ``T = X·R``) twists the axle about its lateral axis, and with it the spring's
centre clamp: the spring winds up into an S.  The spring is the beam of
:mod:`exleaf.geometry.leaf_stress` (hangers at ``a`` in front and ``b`` behind the seat, the clamp of
half-length ``c`` rigid, the leaves' layered ``EI(s)`` outside it).  By the unit-load method
its seat compliances are ::

    f_vv = ∫ m_v²/EI ds,   f_tt = ∫ m_t²/EI ds,    m_v = (b/L)(a − s),  m_t = (a − s)/L  (front)
                                                   m_v = (a/L)(b − s),  m_t = −(b − s)/L (rear)

(``m_v``, ``m_t`` the moments of a unit seat force and a unit seat couple, ``s`` from the seat,
the integrals from the clamp edge to each hanger).  For a uniform beam without clamp
``1/f_tt = 3EI·L²/(a³ + b³)``, and the beam's ratio ``r = f_vv/f_tt`` [m²] is ``ab`` for a = b.

Wind-up law: two half springs
-----------------------------
Wind-up turns the clamp: the front half of the spring is relieved and the rear half pressed
on (braking), each as if its end had moved by the turn times its arm.  So the law is the
spring's own vertical law (identified EPLS) twice, a front half carrying ``b/L`` of the seat
force and a rear half ``a/L`` (the lever rule), each with its own history and both starting
from the static deflection ``δ_s`` on the loading envelope (the spring carries its load)::

    x_f = δ_s + λ·a·θ,   x_r = δ_s − λ·b·θ,   T = λ·(a·(b/L)·F(x_f) − b·(a/L)·F(x_r))

(:class:`HalfSpringWindup`; ``θ`` and ``T`` positive under braking).  ``T = 0`` at ``θ = 0``,
and for small turns ``dT/dθ = λ²·a·b·k``; the arm factor ``λ = √(r/(ab))`` makes that the
beam's ``r·k`` (1 for a uniform beam without clamp).  The halves' friction is preloaded by the
static load, so the wind-up loop is about as wide at ``θ = 0`` as at its ends, as the leaf
stack's (an EPLS law of ``θ`` alone would pass through the origin), and the two halves on
different branches move the vertical seat force: the coupling the stack shows.  This is a
proposal, checked against the leaf stack under seat torque (study 07).

Forces at the hangers
---------------------
:func:`hanger_forces`: the hanger split of the seat force plus the pair that carries the
couple (about ``∓T/L``: braking relieves the front hanger), along the contact normals turned
by the ends' turn and leaned by the hanger friction.

Brake and traction cases
------------------------
:func:`brake_stop` and :func:`traction_launch` give the rear axle's longitudinal tyre force of
a vehicle description over time: a constant deceleration (or acceleration) reached over a
ramp; braking shares the force between the axles in proportion to their dynamic loads (load
transfer ``m·a·h/l``), traction puts it all on the rear (driven) axle.  When the vehicle has
stopped the brake force drops to zero over the same ramp and the wind-up springs back.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from ..errors import ExleafError
from ..geometry.beam import layered_bending_stiffness
from ..geometry.hanger_friction import HangerFriction
from ..laws.base import ForceLaw
from .suspension import GRAVITY


def seat_compliances(spring, layout, n: int = 2001) -> dict:
    """``f_vv`` [m/N], ``f_tt`` [rad/(N·m)] and ``f_vt`` [m/(N·m)] of the spring's seat
    (see the module notes)."""
    c = float(spring.clamp.half_length)
    EI = layered_bending_stiffness(spring.leaves, float(spring.material.E))
    a, b = float(layout.a), float(layout.b)
    L = a + b
    out = {"f_vv": 0.0, "f_tt": 0.0, "f_vt": 0.0}
    for span, share, sign in ((a, b / L, 1.0), (b, a / L, -1.0)):
        if span <= c:
            raise ExleafError(f"a hanger ({span} m) lies inside the clamp ({c} m)")
        s = np.linspace(c, span, n)
        m_v, m_t = share * (span - s), sign * (span - s) / L
        out["f_vv"] += float(np.trapezoid(m_v * m_v / EI(s), s))
        out["f_tt"] += float(np.trapezoid(m_t * m_t / EI(s), s))
        out["f_vt"] += float(np.trapezoid(m_v * m_t / EI(s), s))
    return out


class HalfSpringWindup(ForceLaw):
    """Wind-up law of a leaf spring: torque [N·m] of the clamp's turn [rad], two half springs
    on the spring's vertical law (see the module notes).

    Parameters
    ----------
    law : force law
        The spring's vertical law (seat force [N] of the seat deflection [m], compression
        negative), e.g. its identified EPLS law.
    spring : SpringStack
        The leaf-stack description (leaves, clamp) for the beam's compliance ratio.
    layout : Layout
        Hanger spacings ``a``, ``b`` [m].
    deflection : float
        Static seat deflection ``δ_s`` [m] about which the spring winds up.

    Attributes
    ----------
    arms : tuple of float
        ``(λ·a, λ·b)`` [m], the halves' arms.
    shares : tuple of float
        ``(b/L, a/L)``, the halves' shares of the seat force.
    """

    name = "half-spring wind-up"

    def __init__(self, law, spring, layout, deflection: float):
        f = seat_compliances(spring, layout)
        a, b = float(layout.a), float(layout.b)
        self.ratio = f["f_vv"] / f["f_tt"]
        lam = math.sqrt(self.ratio / (a * b))
        self.law, self.deflection = law, float(deflection)
        self.arms, self.shares = (lam * a, lam * b), (b / (a + b), a / (a + b))
        self._n = law.state_size
        self.state_size = 2 * law.state_size

    def _halves(self, angle):
        return self.deflection + self.arms[0] * angle, self.deflection - self.arms[1] * angle

    def initial_state(self, x0: float, t0: float = 0.0) -> np.ndarray:
        """At rest at the turn ``x0`` [rad]: both halves loaded from the free spring."""
        return np.concatenate([self.law.initial_state(x, t0) for x in self._halves(x0)])

    def force(self, x: float, state, t: float = 0.0):
        """``(T, new_state)``: torque [N·m] at the turn ``x`` [rad] from ``state``."""
        T, new, _ = self.forces(x, state, t)
        return T, new

    def forces(self, x: float, state, t: float = 0.0):
        """``(T, new_state, seat_force)``: also the vertical seat force [N] of both halves."""
        x_f, x_r = self._halves(x)
        F_f, s_f = self.law.force(x_f, state[: self._n], t)
        F_r, s_r = self.law.force(x_r, state[self._n :], t)
        F_f, F_r = self.shares[0] * F_f, self.shares[1] * F_r
        return self.arms[0] * F_f - self.arms[1] * F_r, np.concatenate([s_f, s_r]), F_f + F_r

    def stiffness(self, k: float) -> float:
        """Small-turn wind-up stiffness [N·m/rad] of a vertical stiffness ``k`` [N/m]."""
        return (self.arms[0] ** 2 * self.shares[0] + self.arms[1] ** 2 * self.shares[1]) * k


#: Turn of a hanger end per turn of the clamp: a uniform cantilever of length ℓ propped at its
#: tip, its root turned by θ, bends as ``w = θ·s·(1 − s/ℓ)·(1 − s/2ℓ)``, tip slope ``−θ/2``.
END_SLOPE_TURN = 0.5


def angle_under_torque(law, torque) -> np.ndarray:
    """Quasi-static wind-up angle [rad] of a wind-up law under a seat torque history [N·m].

    At each sample the angle is the root of ``law.force(θ, state) = T`` (the law's torque rises
    with the angle on every branch), then the state is committed; the history starts at rest at
    ``θ = 0``.  No inertia: the counterpart of a quasi-static rig run under the same torque.
    """
    T = np.atleast_1d(np.asarray(torque, dtype=float))
    if T.ndim != 1 or not np.all(np.isfinite(T)):
        raise ExleafError("the torque history must be a finite 1-D array")
    state = law.initial_state(0.0)
    angle, out = 0.0, np.empty_like(T)
    for i, target in enumerate(T):
        if i > 0 and target == T[i - 1]:  # held: the same angle (a fresh root would differ by
            out[i] = angle  # rounding, and a rigid hanger stick reads that as a reversal)
            continue

        def residual(x):
            return law.force(x, state)[0] - target

        step = 1e-6
        lo, hi = angle - step, angle + step
        while residual(lo) > 0.0:
            lo, step = lo - step, 2.0 * step
        while residual(hi) < 0.0:
            hi, step = hi + step, 2.0 * step
        angle = brentq(residual, lo, hi, xtol=1e-14, rtol=1e-12)
        state = law.force(angle, state)[1]
        out[i] = angle
    return out


def hanger_forces(geometry, delta, seat_force, angle, torque, friction=None) -> dict:
    """Forces of one spring on the chassis at its hangers under a seat force and a wind-up couple.

    The seat force is split as by :func:`exleaf.descriptions.suspension.chassis_attachment_forces`
    (the hanger geometry's clamped share, each force along its contact normal leaned by the
    hanger friction); the couple ``T`` adds an opposite pair along the same directions that
    moves the hangers' moment about the seat by ``−T`` from that split's (about ``∓T/L``
    vertically: the front hanger is relieved under braking, the rear one loaded).  Each
    hanger's friction is driven by its own end's travel, the seat's ``δ`` plus the rigid turn
    of the clamp at its span: ``δ + θ·a`` at the front, ``δ − θ·b`` at the rear (braking
    relieves the front end and presses the rear one on), with the normal forces of the
    frictionless split as capacities.  The clamp's turn also turns the ends: a propped
    cantilever whose root turns by ``θ`` turns its tip the other way by ``θ/2`` (uniform
    beam), so the front force leans out by ``θ/2`` more and the rear one by ``θ/2`` less
    (:data:`END_SLOPE_TURN`).  The axle's longitudinal force goes to its guide, not to the
    hangers (the spring rests on arc hangers).

    Parameters
    ----------
    geometry : HangerGeometry
        The spring on its hangers (:func:`exleaf.geometry.hanger_files.geometry_for_spring`).
    delta, seat_force : array_like
        Seat deflection [m] and seat force [N] (compression negative), in time order.
    angle, torque : array_like
        Wind-up angle [rad] and the axle's couple on the spring [N·m], both positive under
        braking (the front of the seat down).
    friction : HangerFriction, float or None
        Hanger friction (:mod:`exleaf.geometry.hanger_friction`); ``None``: frictionless normals.

    Returns
    -------
    dict of ndarray
        ``front_vertical``, ``front_longitudinal``, ``rear_vertical``, ``rear_longitudinal`` [N]
        (vehicle frame, on the chassis: vertical positive up, longitudinal positive forward).
    """
    d = np.atleast_1d(np.asarray(delta, dtype=float))
    F, psi, T = (np.broadcast_to(np.asarray(v, dtype=float), d.shape) for v in (seat_force, angle, torque))
    if d.ndim != 1 or np.any(F == 0.0):
        raise ExleafError("the wind-up hanger split needs a loaded spring (a seat force at every sample)")
    st = geometry.state(d)
    fr = HangerFriction.from_value(friction, "hanger friction")
    turn = END_SLOPE_TURN * psi
    lean = (0.0, 0.0)
    for _ in range(1 if fr is None else 2):
        plain = geometry.hanger_forces(d, F, lean=lean[0], lean_rear=lean[1])
        turned = geometry.hanger_forces(d, F, lean=lean[0] + turn, lean_rear=lean[1] - turn)
        front, rear = _with_couple(st, turned, _moment(st, plain["front"], plain["rear"]) - T)
        if fr is not None:
            lean = fr.lean(d + psi * st.a, np.hypot(*front)), fr.lean(d - psi * st.b, np.hypot(*rear))
    # rig frame (hangers under the spring) -> vehicle frame, reaction on the chassis
    return {"front_vertical": front[1], "front_longitudinal": -front[0], "rear_vertical": rear[1], "rear_longitudinal": -rear[0]}


def _moment(st, front, rear):
    """Moment about the seat of the hanger forces ``front``, ``rear`` ((x, z) on the spring, rig
    frame: ``x`` forward, ``z`` up, counter-clockwise positive)."""
    return sum(x * fz - (z - st.delta) * fx for (fx, fz), (x, z) in ((front, st.front_contact), (rear, st.rear_contact)))


def _with_couple(st, split, moment):
    """The split's hanger force vectors plus the pair, along the same directions and of no net
    vertical force, that brings their moment about the seat to ``moment``."""
    front, rear = (tuple(np.asarray(v, dtype=float) for v in split[h]) for h in ("front", "rear"))
    uf = np.array(front) / split["N_front"]
    ur = np.array(rear) / split["N_rear"]
    ratio = -uf[1] / ur[1]  # dN_f·uf_z + dN_r·ur_z = 0
    none = (0.0, 0.0)
    dN_f = (moment - _moment(st, front, rear)) / (_moment(st, uf, none) + ratio * _moment(st, none, ur))
    dN_r = ratio * dN_f
    return tuple(f + dN_f * u for f, u in zip(front, uf)), tuple(r + dN_r * u for r, u in zip(rear, ur))


def _ramped(t, level, t_on, t_off, ramp):
    up = np.clip((t - t_on) / ramp, 0.0, 1.0)
    down = np.clip((t_off - t) / ramp, 0.0, 1.0) if np.isfinite(t_off) else 1.0
    return level * np.minimum(up, down)


def _vehicle_mass(spec) -> float:
    return spec.chassis.mass + sum(ax.body.mass for ax in spec.axles.values())


def brake_stop(
    spec, decel_g: float = 0.5, speed: float = 60 / 3.6, ramp: float = 0.3, start: float = 0.5, settle: float = 2.0, fs: float = 1000.0
) -> dict:
    """Axle tyre forces of a stop at ``decel_g`` [g] from ``speed`` [m/s].

    Returns
    -------
    dict
        ``time`` [s], ``force`` ({axle: longitudinal tyre force [N], positive rearwards on the
        axle: braking}), ``stop`` [s] (when the vehicle stands), ``deceleration`` [m/s²].
    """
    if not (0 < decel_g < 1.5 and speed > 0 and ramp > 0):
        raise ExleafError("brake_stop needs 0 < decel_g < 1.5, a positive speed and ramp")
    a = decel_g * GRAVITY
    mass = _vehicle_mass(spec)
    transfer = spec.chassis.mass * a * spec.cg_height / spec.wheelbase
    loads = {axle: spec.axle_load(axle) + spec.axles[axle].body.mass * GRAVITY + (transfer if axle == "front" else -transfer) for axle in spec.axles}
    stop = start + 0.5 * ramp + speed / a  # the ramp's mean delay, then the full rate
    t = np.arange(0.0, stop + ramp + settle, 1.0 / fs)
    force = {axle: _ramped(t, mass * a * load / (mass * GRAVITY), start, stop + ramp, ramp) for axle, load in loads.items()}
    return {"time": t, "force": force, "stop": stop, "deceleration": a}


def traction_launch(spec, accel_g: float = 0.2, ramp: float = 0.3, start: float = 0.5, hold: float = 3.0, fs: float = 1000.0) -> dict:
    """Axle tyre forces of a launch at ``accel_g`` [g], all on the rear (driven) axle: the rear
    force is negative (forwards on the axle), the front one zero."""
    if not (0 < accel_g < 1.0 and ramp > 0):
        raise ExleafError("traction_launch needs 0 < accel_g < 1 and a positive ramp")
    t = np.arange(0.0, start + ramp + hold, 1.0 / fs)
    return {
        "time": t,
        "force": {"front": np.zeros(t.size), "rear": _ramped(t, -_vehicle_mass(spec) * accel_g * GRAVITY, start, np.inf, ramp)},
        "acceleration": accel_g * GRAVITY,
    }
