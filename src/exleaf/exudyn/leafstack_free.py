"""The leaf-stack spring under a chassis free on its own mass: a dynamic solve.

The high-fidelity counterpart of the simplified suspension with ``chassis="free"``
(:func:`exleaf.exudyn.suspension.simulate_suspension`).  The leaf-stack rig of
:mod:`exleaf.exudyn.leafstack` is reused as it is built there (ANCF cable leaves, centre clamp on
the driven seat, contact stations with committed friction anchors); what changes:

- A *chassis* coordinate ``w`` (one ODE2 coordinate, the rig frame's vertical displacement of
  both hangers) with the chassis mass and its weight.  The two hanger objects are re-pointed at
  it: each hanger's circle moves with ``w`` and the hanger's reaction acts on it, so the Newton
  Jacobian sees the coupling.  The chassis only heaves (the simplified suspension's ground joint
  leaves only the vertical translation free; pitch is not modelled there either).
- The seat (the axle, prescribed by the actuator) follows the record; the chassis rides on the
  spring.  In the rig frame (``y`` up, the mirror image of the vehicle's height) the chassis'
  weight pushes the hangers *up* into the spring.
- The start is the static equilibrium under the chassis' weight (:func:`settle_weight`): with
  the seat held, the chassis is first held and pushed into the spring in displacement steps,
  then released and the rest of the weight added in load steps, friction committed after each:
  the leaf stack loaded from rest along its loading branch, the same state the simplified
  suspension starts from (:func:`~exleaf.descriptions.suspension.static_deflection`: the law's
  loading curve at the weight).  Then a generalized-alpha solve from that state with zero
  velocities; the axle moves by the record's change from its first sample.

Friction commitment in the dynamic solve: the friction anchors (stations) and the hangers'
start-of-step coordinates and stick forces live in Python and are written only by the
post-step function.  Exudyn calls it once per *accepted* step (after the discontinuous
iterations; a rejected or repeated step never reaches it, and the force functions read only
the committed values, so a retried step starts from the same committed state), and once more
when a solve starts, before any step: that call records but does not commit.  As in the
quasi-static rig, what is committed is the *stick force whose clip is the friction force*
(:func:`~exleaf.exudyn.leafstack_contact.unclip`), not the clipped force itself: re-clipping
the committed force every step lowers it a little inside the friction law's rounded corner,
and over the hundreds of steps per second of a dynamic solve a slipping contact at rest
relaxed to ``(1 - CORNER) * mu * N`` (measured before the fix: the chassis crept 0.4 mm in
0.2 s with the axle held, and the forces depended on the step size by 1-5 % NRMSE between 2.5
and 10 ms).  With ``unclip`` a commit is idempotent.  A hanger's slip is measured relative to the
moving circle: the start-of-step leaf coordinates are shifted by the hanger's vertical motion
over the step (the ANCF position shape functions sum to one, so the shift moves the contact
point by exactly that amount).

Step and numerical damping (study 05's random record, first 2 s, runs at 2.5, 5 and 10 ms
and spectral radius 0.3, 0.6, 0.9): no step is rejected at 2.5-10 ms.  Against 2.5 ms at the
same radius, 5 ms differs by <= 0.5 % NRMSE in the seat and hanger forces, 10 ms by <= 2.5 %.
A spectral radius of 0.9 leaves the leaves' contact modes ringing in the seat force (the
actuator's constraint force: 47 % NRMSE at 5 ms against 2.5 ms at 0.6); 0.3 damps them and
costs fewer Newton iterations; 0.3 and 0.6 agree to 0.5 % at 2.5 ms.  Defaults: 5 ms, 0.3:
the whole 10 s record took 70-95 s (6.8-9.2 s per simulated second, depending on the
machine's load; 2000 steps, none rejected), and differed from 2.5 ms by <= 0.45 % NRMSE.
Forced rejections (a post-Newton function asking for half the step on every 7th step: 57
rejected attempts) left the commits equal to the accepted steps; the forces then differ from
the fixed-step run by 0.7-2 % NRMSE over 1 s (fixed 5 ms vs 2.5 ms: 0.2 %).  That is
generalized-alpha's, not the commit's: a linear two-mass system with a 3.8 kHz mode and no
state at all, under the same forced rejections, was off by 36-39 % in its stiff spring's
force (fixed 5 vs 2.5 ms: 0.09 %); a change of step excites the stiff modes.  So a run whose
step had to be reduced (``info["reduced_steps"]`` > 0) is less accurate than one that was not.

The leaves carry their own mass (ANCF mass per length); their weight is optional
(``leaf_gravity``, off by default: the simplified suspension's connector is massless; with it
on, the seat also carries the leaves' weight, 357 N for the multileaf spring, and the static
sag grows by 0.16 mm, while the hangers still carry the chassis' weight).

Outputs are those of the simplified suspension's frame (:data:`exleaf.exudyn.suspension.COLUMNS`, vehicle frame, forces
of the spring on the chassis at the hangers; see :mod:`exleaf.exudyn.suspension`), at the
record's samples.
"""

from __future__ import annotations

import math
import time as _time

import exudyn as exu
import numpy as np
import pandas as pd
from exudyn.itemInterface import (
    LoadCoordinate,
    LoadMassProportional,
    MarkerBodyMass,
    MarkerNodeCoordinate,
    NodeGenericODE2,
    NodePointGround,
    ObjectConnectorCoordinate,
    ObjectGenericODE2,
)

from ..descriptions.suspension import GRAVITY
from ..errors import ExleafError
from ..geometry.stack import SpringStack
from ..params import Layout
from . import leafstack_run as _leafstack_run
from .leafstack import LeafStackRig, build_rig, node_index
from .leafstack_contact import hanger_force, station_force, unclip
from .leafstack_run import checked_run_input, settle, static_settings
from .suspension import SEAT_DROP

#: Default solver step [s] and spectral radius of generalized-alpha (see the benchmark).
STEP = 5e-3
SPECTRAL_RADIUS = 0.3


class FreeChassisRig:
    """A leaf-stack rig whose hangers ride on a free chassis coordinate (see module notes).

    Attributes
    ----------
    rig : LeafStackRig
        The underlying rig (its hangers re-pointed at the chassis).
    chassis_node : int
        Node of the chassis coordinate ``w`` [m] (rig frame, up = into the spring).
    mass : float
        Chassis mass [kg].
    """

    def __init__(self, rig: LeafStackRig, mass: float, leaf_gravity: bool):
        self.rig = rig
        self.mass = mass
        # weight = start + (m g - start) min(t / end, 1); end 0: the full weight
        self.weight_ramp = {"start": 0.0, "end": 0.0}
        mbs = rig.mbs
        self.chassis_node = mbs.AddNode(
            NodeGenericODE2(referenceCoordinates=[0.0], initialCoordinates=[0.0], initialCoordinates_t=[0.0], numberOfODE2Coordinates=1)
        )
        mbs.AddObject(ObjectGenericODE2(nodeNumbers=[self.chassis_node], massMatrix=[[mass]]))
        m_w = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=self.chassis_node, coordinate=0))
        ramp = self.weight_ramp

        def weight(mbs_, t, load):
            end, f0 = ramp["end"], ramp["start"]
            return f0 + (mass * GRAVITY - f0) * (min(t / end, 1.0) if end > 0 else 1.0)

        # rig frame: the chassis' weight pushes the hangers up, into the spring
        mbs.AddLoad(LoadCoordinate(markerNumber=m_w, load=0.0, loadUserFunction=weight))
        if leaf_gravity:
            for obj in range(mbs.systemData.NumberOfObjects()):
                if mbs.GetObject(obj)["objectType"] == "ANCFCable2D":
                    m = mbs.AddMarker(MarkerBodyMass(bodyNumber=obj))
                    mbs.AddLoad(LoadMassProportional(markerNumber=m, loadVector=[0.0, GRAVITY, 0.0]))
        for hg in rig.hangers.values():
            hg.w_prev = 0.0

            def huf(mbs_, t, item, q, q_t, hg=hg):
                w = q[-1]
                qa = [a + b for a, b in zip(q[:-1], hg.ref)]
                Q, info = hanger_force(
                    qa, hg.ell, hg.half_t, hg.cx, hg.cy + w, hg.R, hg.kn, hg.kt, hg.mu, _shifted(hg.q_prev, w - hg.w_prev), hg.Ft_prev
                )
                Q.append(-info[8])  # the spring's force on the hanger, i.e. on the chassis
                return Q

            mbs.SetObjectParameter(hg.item, "nodeNumbers", list(hg.nodes) + [self.chassis_node])
            mbs.SetObjectParameter(hg.item, "forceUserFunction", huf)
        # the hold: chassis coordinate prescribed while settling (inactive otherwise)
        self._hold_path = {"f": lambda t: 0.0}
        n_ground = mbs.AddNode(NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
        m_ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n_ground, coordinate=0))
        path = self._hold_path
        self.hold_constraint = mbs.AddObject(
            ObjectConnectorCoordinate(
                markerNumbers=[m_ground, m_w], offsetUserFunction=lambda mbs_, t, item, off: float(path["f"](t)), activeConnector=False
            )
        )
        mbs.Assemble()
        self.w_index = mbs.GetNodeODE2Index(self.chassis_node)
        self.seat_index = mbs.GetNodeODE2Index(rig.seat_node)

    def hold(self, path) -> None:
        """Prescribe the chassis coordinate: ``w = path(t)`` [m] (solver time t)."""
        self._hold_path["f"] = path
        self.rig.mbs.SetObjectParameter(self.hold_constraint, "activeConnector", True)

    def release(self) -> None:
        """Let the chassis coordinate move freely again."""
        self.rig.mbs.SetObjectParameter(self.hold_constraint, "activeConnector", False)


def _shifted(q_prev, dw):
    """Absolute node coordinates (4 per node) moved up by ``dw`` (y positions only)."""
    out = list(q_prev)
    for i in range(1, len(out), 4):
        out[i] += dw
    return out


class _Committer:
    """Post-step function: records the outputs, then commits the friction states.

    Called once per accepted step (static load step or dynamic time step).
    """

    def __init__(self, fr: FreeChassisRig, dynamic: bool, stop_at_force: float | None = None):
        self.fr = fr
        self.stop_at_force = stop_at_force  # stop when the next step is predicted to exceed it
        self.stopped = False
        # the solver also calls the post-step function once when it starts (before any step):
        # that call records but must not commit (re-clipping a committed friction force in the
        # rounded corner of the Coulomb law would shrink it)
        self.starting = True
        rig = fr.rig
        self.dynamic = dynamic
        self.st_idx = [node_index(rig, st.nodes) for st in rig.stations]
        self.hg_idx = {k: node_index(rig, h.nodes) for k, h in rig.hangers.items()}
        self.rows = []
        self.commits = 0
        self.error = ""
        self.last_t = -math.inf

    def __call__(self, mbs, t):
        rig = self.fr.rig
        sd = mbs.systemData
        q = sd.GetODE2Coordinates()
        w = float(q[self.fr.w_index])
        out = {}
        for name, hg in rig.hangers.items():
            qa = list(q[self.hg_idx[name]] + hg.ref)
            _, (e, xi, gap, N, Ft, px, py, fx, fy) = hanger_force(
                qa, hg.ell, hg.half_t, hg.cx, hg.cy + w, hg.R, hg.kn, hg.kt, hg.mu, _shifted(hg.q_prev, w - hg.w_prev), hg.Ft_prev
            )
            n_el = len(hg.nodes) - 1
            if (e == 0 and xi <= 0.0) or (e == n_el - 1 and xi >= 1.0):
                self.error = f"the {name} hanger contact ran off the modelled stretch of the main leaf"
                raise ExleafError(self.error)
            out[name] = (fx, fy, px)
            if not self.starting:
                hg.Ft_prev, hg.q_prev, hg.w_prev = unclip(Ft, hg.mu * N), qa, w
        if not self.starting:
            for st, idx in zip(rig.stations, self.st_idx):
                _, _, slip, N, Ft = station_force(list(q[idx] + st.ref), st.y_lo, st.y_up, st.kn, st.kt, st.mu, st.anchor)
                st.anchor = slip - unclip(Ft, st.mu * N) / st.kt
            self.commits += 1
        self.starting = False
        F = mbs.GetObjectOutput(rig.seat_constraint, exu.OutputVariableType.Force)
        if self.dynamic:  # the constraint's force output has the opposite sign in dynamic solves
            F = -F
        w_t = float(sd.GetODE2Coordinates_t()[self.fr.w_index])
        w_tt = float(sd.GetODE2Coordinates_tt()[self.fr.w_index]) if self.dynamic else 0.0
        seat = float(q[self.fr.seat_index])
        self.rows.append((t, F, *out["front"][:2], *out["rear"][:2], out["front"][2], out["rear"][2], seat, w, w_t, w_tt))
        self.last_t = t
        if self.stop_at_force is not None and len(self.rows) >= 2:
            f1, f0 = self.rows[-1][3] + self.rows[-1][5], self.rows[-2][3] + self.rows[-2][5]
            if 2.0 * f1 - f0 >= self.stop_at_force:
                self.stopped = True
                return False
        return True


ROW_NAMES = ("t", "force", "front_fx", "front_fy", "rear_fx", "rear_fy", "front_px", "rear_px", "seat", "w", "w_t", "w_tt")


def build_free_chassis(
    spec: SpringStack, layout: Layout, chassis_mass: float, hanger_radius=None, hanger_friction=None, leaf_gravity: bool = False
) -> FreeChassisRig:
    """Build the leaf stack under a free chassis, settled without load (hangers placed).

    Parameters
    ----------
    spec : SpringStack
    layout : Layout
        Hanger spacings [m].
    chassis_mass : float
        Chassis mass carried by this spring [kg].
    hanger_radius, hanger_friction : float, optional
        Override the spring file's hangers.
    leaf_gravity : bool
        Also load the leaves with their own weight.
    """
    if not (isinstance(chassis_mass, (int, float)) and math.isfinite(chassis_mass) and chassis_mass > 0):
        raise ExleafError(f"chassis mass must be a positive number of kg, got {chassis_mass!r}")
    rig = build_rig(spec, layout, hanger_radius, hanger_friction)
    settle(rig)
    return FreeChassisRig(rig, float(chassis_mass), leaf_gravity)


def settle_weight(fr: FreeChassisRig, step: float = 2e-3, release_steps: int = 4) -> dict:
    """Static equilibrium under the chassis' weight, seat held at 0; becomes the initial state.

    The chassis is first *held* and pushed into the spring in displacement steps of ``step``
    (loading branch, friction committed after each) until the next step would carry more than
    the weight; then it is *released*: the hold is removed and the rest of the weight added in
    ``release_steps`` static load steps, so the spring is loaded monotonically from rest to the
    weight along its loading branch.  (Force control from the unloaded spring does not converge:
    the assembled stack's tangent there lets Newton's first step overshoot far.)

    Returns
    -------
    dict
        ``sag`` (seat deflection at equilibrium [m], negative), ``seat_force`` [N],
        ``hanger_vertical_sum`` [N], ``held_steps``, ``rows`` (records of all load steps, columns
        :data:`ROW_NAMES`).
    """
    rig, mbs = fr.rig, fr.rig.mbs
    weight = fr.mass * GRAVITY
    rig.drive["t"], rig.drive["u"] = np.array([0.0, 1.0]), np.array([0.0, 0.0])
    # held: w(t) = step * t / dt_load, one load step per displacement step, stop before the weight
    n_max = int(math.ceil(0.5 / step))
    fr.hold(lambda t: step * t * n_max)
    rec = _Committer(fr, dynamic=False, stop_at_force=weight)
    mbs.SetPostStepUserFunction(rec)
    _static(fr, rec, n_max, 1.0, "holding the chassis")
    held = len(rec.rows) - 1
    f_held = rec.rows[-1][3] + rec.rows[-1][5]
    # released: the weight from what the held spring carries to m g, in load steps
    fr.release()
    fr.weight_ramp.update(start=f_held, end=1.0)
    rec.stop_at_force = None
    _static(fr, rec, release_steps, 1.0, "releasing the chassis")
    fr.weight_ramp.update(start=0.0, end=0.0)
    _from_current(mbs)
    q = mbs.systemData.GetODE2Coordinates()
    last = rec.rows[-1]
    return {
        "sag": -float(q[fr.w_index]),
        "seat_force": last[1],
        "hanger_vertical_sum": last[3] + last[5],
        "held_steps": held,
        "rows": np.array(rec.rows),
    }


def _from_current(mbs) -> None:
    """Make the current state the initial one (a solver starts from the initial state)."""
    sd = mbs.systemData
    q = sd.GetODE2Coordinates()
    sd.SetODE2Coordinates(q, configuration=exu.ConfigurationType.Initial)
    sd.SetODE2Coordinates_t(0.0 * q, configuration=exu.ConfigurationType.Initial)


def _static(fr, rec, steps, duration, what):
    _from_current(fr.rig.mbs)
    rec.starting = True
    ss = static_settings(steps, duration)
    ss.staticSolver.useLoadFactor = False
    try:
        ok = fr.rig.mbs.SolveStatic(ss)
        msg = ""
    except Exception as e:
        ok, msg = False, (str(e).splitlines() or [type(e).__name__])[0]
    if not ok and not rec.stopped:
        raise ExleafError(
            f"leaf stack under the free chassis: static solve {what} did not converge (t = {rec.last_t:.3g}) {rec.error or msg}".strip()
        )


def _dynamic_settings(steps: int, end_time: float, spectral_radius: float, tolerance: float):
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = 1e10
    ti = ss.timeIntegration
    ti.numberOfSteps = int(steps)
    ti.endTime = float(end_time)
    ti.adaptiveStep = True
    ti.minimumStepSize = 1e-3 * float(end_time) / steps
    ti.verboseMode = _leafstack_run.VERBOSE
    ti.generalizedAlpha.spectralRadius = float(spectral_radius)
    ti.newton.relativeTolerance = float(tolerance)
    ti.newton.absoluteTolerance = 1.0
    ti.newton.maxIterations = 30
    ti.newton.useModifiedNewton = False
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    return ss


def leafstack_suspension_free(
    spec,
    layout: Layout,
    time,
    displacement,
    chassis_mass: float,
    step: float = STEP,
    spectral_radius: float = SPECTRAL_RADIUS,
    tolerance: float = 1e-6,
    hanger_radius: float | None = None,
    hanger_friction: float | None = None,
    leaf_gravity: bool = False,
):
    """Drive the axle seat of the leaf stack under a free chassis through a displacement record.

    The chassis (``chassis_mass``, heave only, under gravity) rides on the spring's hangers;
    the actuator moves the axle seat by the record's displacement from its first value; the
    run starts from the static equilibrium under the chassis' weight (:func:`settle_weight`)
    and is solved by generalized-alpha with the leaves' own inertia.

    Parameters
    ----------
    spec : SpringStack, str or Path
        The spring, or its name/path for :func:`exleaf.geometry.stack.load_spring`.
    layout : Layout
        Hanger spacings [m].
    time, displacement : array_like
        Record times [s] (strictly increasing) and axle displacements [m] in the spring's
        convention (negative: axle pushed into the spring; only the changes from the first
        sample move the axle, as in the simplified suspension with the chassis free).
    chassis_mass : float
        Sprung mass on this spring [kg] (``spec.chassis.mass`` of a suspension file).
    step : float
        Solver step [s] (adaptive: halved where Newton fails, never above ``step``).
    spectral_radius : float
        Generalized-alpha's spectral radius at infinite frequency, in [0, 1]: lower damps the
        leaves' high-frequency contact modes more.
    tolerance : float
        Newton's relative tolerance (the numerical Jacobian of the contact functions has a
        noise floor near 1e-8 relative; tighter stalls).
    hanger_radius, hanger_friction : float, optional
        Override the spring file's hangers.
    leaf_gravity : bool
        Load the leaves with their own weight too (default off, like the massless connector
        of the simplified suspension).

    Returns
    -------
    frame : pandas.DataFrame
        :data:`exleaf.exudyn.suspension.COLUMNS` at the record's samples, in the simplified suspension's convention
        (``seat_deflection`` = axle seat relative to the chassis from the free spring,
        ``seat_force`` = the actuator's force on the spring, ``chassis_z`` and ``axle_z`` as
        positions with the suspension's ``SEAT_DROP``, hanger forces of the spring on the chassis, vertical
        up and longitudinal forward, ``support_force_z`` 0: nothing holds the chassis).
    info : dict
        ``sag`` (static seat deflection under the weight [m]), ``settle_wall_time_s``,
        ``wall_time_s`` (dynamic part), ``simulated_time_s``, ``cost_per_simulated_second``,
        ``steps`` (accepted, one friction commit each), ``reduced_steps`` (accepted steps
        shorter than ``step``: Newton needed a smaller one; see the module notes),
        ``step``, ``spectral_radius`` and the model size.

    Raises
    ------
    ExleafError
        Bad input, or a solver did not converge (the message says where).
    """
    spec, t, x = checked_run_input(spec, layout, time, displacement)
    if not (math.isfinite(step) and step > 0):
        raise ExleafError(f"step must be a positive number of seconds, got {step}")
    if not (math.isfinite(spectral_radius) and 0.0 <= spectral_radius <= 1.0):
        raise ExleafError(f"spectral radius must lie in [0, 1], got {spectral_radius}")
    wall0 = _time.perf_counter()
    fr = build_free_chassis(spec, layout, chassis_mass, hanger_radius, hanger_friction, leaf_gravity)
    eq = settle_weight(fr)
    wall1 = _time.perf_counter()
    tau = t - t[0]
    fr.rig.drive["t"], fr.rig.drive["u"] = tau, x - x[0]  # rig frame: seat down = compression
    rec = _Committer(fr, dynamic=True)
    mbs = fr.rig.mbs
    mbs.SetPostStepUserFunction(rec)
    end = float(tau[-1])
    n_steps = max(int(math.ceil(end / step - 1e-9)), 1)
    ss = _dynamic_settings(n_steps, end, spectral_radius, tolerance)
    try:
        ok = mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
        msg = ""
    except Exception as e:
        ok, msg = False, (str(e).splitlines() or [type(e).__name__])[0]
    if not ok:
        raise ExleafError(
            f"leaf stack under the free chassis: the dynamic solve stopped at t = "
            f"{rec.last_t + t[0]:.4g} s of {t[-1]:.4g} s: {rec.error or msg}".strip()
        )
    wall2 = _time.perf_counter()
    rows = np.array(rec.rows)
    frame = _frame(rows, t, x)
    dt = np.diff(rows[:, 0])
    reduced = int(np.count_nonzero(dt[:-1] < (1.0 - 1e-6) * end / n_steps))
    info = dict(
        fr.rig.info,
        sag=eq["sag"],
        settle_wall_time_s=wall1 - wall0,
        wall_time_s=wall2 - wall1,
        simulated_time_s=end,
        cost_per_simulated_second=(wall2 - wall1) / end,
        steps=rec.commits,
        reduced_steps=reduced,
        step=float(step),
        spectral_radius=float(spectral_radius),
    )
    return frame, info


def _frame(rows: np.ndarray, t: np.ndarray, x: np.ndarray) -> pd.DataFrame:
    """The committer's rows (:data:`ROW_NAMES`) at the record's samples, suspension columns."""
    r = {name: rows[:, j] for j, name in enumerate(ROW_NAMES)}
    # the last row per time wins (a solver may report one time twice)
    times, keep = np.unique(r["t"][::-1], return_index=True)
    tau = t - t[0]

    def at(name):
        return np.interp(tau, times, r[name][::-1][keep])

    delta = at("seat") - at("w")
    return pd.DataFrame(
        {
            "time": t,
            "excitation": x,
            "seat_deflection": delta,
            "seat_force": at("force"),
            "axle_z": -x,
            "chassis_z": -x + SEAT_DROP + delta,
            "chassis_acceleration": -at("w_tt"),
            "front_vertical": at("front_fy"),
            "front_longitudinal": -at("front_fx"),
            "rear_vertical": at("rear_fy"),
            "rear_longitudinal": -at("rear_fx"),
            "loaded_length": at("front_px") - at("rear_px"),
            "support_force_z": np.zeros_like(t),
        }
    )
