"""Solving the leaf-stack rig of :mod:`exleaf.exudyn.leafstack`: settling the assembled spring,
running a displacement signal through it and recording the rig's outputs.

The rig is quasi-static: Exudyn's static solver, one load step per sample of the displacement
signal (adaptive sub-steps where Newton struggles).  A post-step function commits the friction
states of every contact once per converged load step and records a row.  By default one static
solve runs over the whole signal; after adaptive sub-steps its load steps may fall between the
samples.  With ``sample_steps`` each sample is its own solve from the previous sample's converged
state, and a sample that fails or whose shackle angle jumps (Newton's method running away
where the rig's wind-up mode is nearly singular) is restored and solved again, first with the
chassis rotation held (:mod:`exleaf.exudyn.leafstack_steps`).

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

import exudyn as exu
import numpy as np
import pandas as pd

from ..errors import ExleafError
from ..geometry.stack import SpringStack
from ..params import Layout
from .leafstack import LeafStackRig, build_rig, node_index
from .leafstack_contact import hanger_force, station_force, surface_point, unclip
from .leafstack_steps import solve_by_sample, solve_span

#: Exudyn static solver verbosity (0 = silent); for debugging a stubborn spring.
VERBOSE = 0
COLUMNS = (
    "time",
    "displacement",
    "force",
    "front_force_x",
    "front_force_y",
    "rear_force_x",
    "rear_force_y",
    "front_contact_x",
    "rear_contact_x",
    "loaded_length",
)
#: Largest shackle angle from the vertical the rig accepts [deg]; beyond it the solver has put
#: the shackle over centre (seen with a tension shackle solved in one go: a spurious converged
#: state, the shackle horizontal, where the rig's wind-up mode is nearly singular).
MAX_SHACKLE_SWING = 75.0
#: Largest change of the shackle angle over one signal sample when the rig is solved sample by
#: sample [deg] (the kinematics swing the shackle by about 0.3 deg per mm of seat travel, 4 deg
#: over the random signal's largest step); a larger change is a jump of the solver to another
#: branch and the sample is solved again (:func:`run_rig`, ``sample_steps``).
MAX_SWING_STEP = 10.0
#: Extra columns of a rig on eye and shackle ends (see :func:`run_rig`).
PIN_COLUMNS = ("shackle_angle", "shackle_tension", "seat_x", "chassis_rotation")
#: What a recorder row holds after its time, in order (then :data:`PIN_COLUMNS` on eye and
#: shackle ends, then the seat's rotation and torque when the seat turns).
_ROW_FIELDS = ("force", "front_force_x", "front_force_y", "rear_force_x", "rear_force_y", "front_contact_x", "rear_contact_x")
#: Index of the shackle angle and of the chassis rotation in a recorder row.
_ANGLE, _ROTATION = (1 + len(_ROW_FIELDS) + PIN_COLUMNS.index(c) for c in ("shackle_angle", "chassis_rotation"))


def static_settings(n_steps: int, duration: float):
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = 1e10
    ss.staticSolver.numberOfLoadSteps = int(n_steps)
    ss.staticSolver.loadStepDuration = float(duration)
    ss.staticSolver.adaptiveStep = True
    ss.staticSolver.minimumStepSize = 1e-4 * float(duration) / max(n_steps, 1)
    # the numerical Jacobian of the Python contact functions has a noise floor near 1e-8
    # relative: tighter tolerances stall Newton there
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
        self.st_idx = [node_index(rig, st.nodes) for st in rig.stations]
        self.hg_idx = {k: node_index(rig, h.nodes) for k, h in rig.hangers.items()}
        if rig.pins is not None:
            p = rig.pins
            i0 = rig.mbs.GetNodeODE2Index(p.chassis_node)
            self.pin_idx = np.concatenate(
                [np.arange(i0, i0 + 3), node_index(rig, [p.end_nodes["rear"], p.end_nodes["front"]]), [rig.mbs.GetNodeODE2Index(p.seat_x_node)]]
            )
        self.record = False
        self.last_t = -math.inf
        self.error = ""
        self.swing_from = None  # shackle angle [rad] a converged step may not leave by MAX_SWING_STEP
        self.retried = []  # (load step, attempt) of the samples solved again (solving sample by sample)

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
                    qa, hg.ell, hg.half_t, hg.cx, hg.cy, hg.R, hg.kn, hg.kt, hg.mu, hg.q_prev, hg.Ft_prev
                )
                n_el = len(hg.nodes) - 1
                if (e == 0 and xi <= 0.0) or (e == n_el - 1 and xi >= 1.0):
                    self.error = (
                        f"the {name} hanger contact ran off the modelled stretch of the main leaf (hanger radius too large or displacement too far)"
                    )
                    raise ExleafError(self.error)
                hg.Ft_prev = unclip(Ft, hg.mu * N)
            else:
                px = py = fx = fy = 0.0
            hg.q_prev = qa
            out[name] = (fx, fy, px, py)
        pin_row = ()
        if self.rig.pins is not None:
            out, pin_row = self._pins(q)
        if self.record and not (self.rows and t + self.t_offset <= self.rows[-1][0]):  # a solve's start repeats the last row
            F = mbs.GetObjectOutput(self.rig.seat_constraint, exu.OutputVariableType.Force)
            row = (t + self.t_offset, F, *out["front"][:2], *out["rear"][:2], out["front"][2], out["rear"][2])
            row += pin_row
            if self.rig.seat_rotation:
                row += self._seat_rotation_and_torque(t, out)
            self.rows.append(row)
        self.last_t = t
        return True

    def _pins(self, q):
        """Eye and shackle ends: ``out`` as the hangers give it (pin forces on the spring in the
        chassis frame, end x in the rig frame) and the row's extra values (:data:`PIN_COLUMNS`)."""
        pins = self.rig.pins
        qa = list(q[self.pin_idx] + pins.ref)
        if not pins.active:
            return {"front": (0.0, 0.0, qa[7], qa[8]), "rear": (0.0, 0.0, qa[3], qa[4])}, (0.0,) * 4
        _, info = pins.forces(qa)
        if abs(info["angle"]) > math.radians(MAX_SHACKLE_SWING):
            self.error = (
                f"the shackle swung to {math.degrees(info['angle']):.0f} deg from the vertical "
                "(a load step too large: the solver found the shackle over centre)"
            )
            raise ExleafError(self.error)
        if self.swing_from is not None and abs(info["angle"] - self.swing_from) > math.radians(MAX_SWING_STEP):
            self.error = f"the shackle jumped from {math.degrees(self.swing_from):.1f} to {math.degrees(info['angle']):.1f} deg in one sample"
            raise ExleafError(self.error)
        X, th = info["chassis"]
        cs, sn = math.cos(th), math.sin(th)
        out = {}
        for end, i in (("rear", 3), ("front", 7)):
            fx, fz = info[end]
            out[end] = (cs * fx + sn * fz, -sn * fx + cs * fz, qa[i], qa[i + 1])
        return out, (info["angle"], info["tension"], X, th)

    def _seat_rotation_and_torque(self, t, out):
        """The clamp's rotation [rad] and the couple the seat puts on the spring [N·m]
        (counter-clockwise), from the spring's balance: minus the hangers' moment about the
        seat point (the leaves' contacts are internal)."""
        drive = self.rig.drive
        u = float(np.interp(t, drive["t"], drive["u"]))
        moment = sum(px * fy - (py - u) * fx for fx, fy, px, py in out.values())
        return float(np.interp(t, drive["t"], drive["theta"])), -moment


def _solve(rig: LeafStackRig, n_steps: int, duration: float, t_start: float = 0.0) -> None:
    ok, msg = solve_span(rig, t_start, duration, n_steps, static_settings)
    if not ok:
        raise ExleafError(f"leaf-stack rig: static solver did not converge while settling the assembled spring (nip preload) {msg}".strip())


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
    if rig.pins is not None:
        _place_pins(rig, q)
    for name, hg in rig.hangers.items():
        x_target = rig.layout.a if name == "front" else -rig.layout.b
        qa = list(q[node_index(rig, hg.nodes)] + hg.ref)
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


def _place_pins(rig: LeafStackRig, q) -> None:
    """Put the eye pin at the settled main leaf's fixed-eye end node and the shackle's chassis
    pin a shackle length from the other end node at the design angle; activate them."""
    pins = rig.pins
    i0 = rig.mbs.GetNodeODE2Index(pins.chassis_node)
    idx = np.concatenate(
        [np.arange(i0, i0 + 3), node_index(rig, [pins.end_nodes["rear"], pins.end_nodes["front"]]), [rig.mbs.GetNodeODE2Index(pins.seat_x_node)]]
    )
    qa = q[idx] + pins.ref
    if abs(qa[0]) > 1e-9 or abs(qa[2]) > 1e-9:
        raise ExleafError("leaf-stack rig: the chassis moved while the unloaded spring settled")
    ends = {"rear": np.array(qa[3:5]), "front": np.array(qa[7:9])}
    sh = pins.shackle
    eye_end = "front" if sh.end == "rear" else "rear"
    pins.eye_point = ends[eye_end]
    pins.shackle_pin = ends[sh.end] - sh.length * np.array(sh.direction(sh.angle), dtype=float)
    pins.active = True
    if pins.seat_x_hold is not None:
        rig.mbs.SetObjectParameter(pins.seat_x_hold, "activeConnector", False)


def unloaded_ends(rig: LeafStackRig) -> dict:
    """The settled, unloaded spring's main-leaf end nodes ``{"front": (x, z), "rear": (x, z)}``
    [m], rig frame (after :func:`settle`): the eye centres of an eye-and-shackle rig."""
    q = rig.mbs.systemData.GetODE2Coordinates(configuration=exu.ConfigurationType.Initial)
    out = {}
    for end, k in (("rear", 0), ("front", -1)):
        n = rig.leaf_nodes[0][k]
        i = rig.mbs.GetNodeODE2Index(n)
        ref = rig.mbs.GetNodeParameter(n, "referenceCoordinates")
        out[end] = (float(q[i] + ref[0]), float(q[i + 1] + ref[1]))
    return out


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


def run_rig(
    spec: SpringStack,
    layout: Layout,
    time,
    displacement,
    hanger_radius: float | None = None,
    friction: float | None = None,
    noise=None,
    sample_rate: float | None = None,
    seed: int = 0,
    return_info: bool = False,
    seat_rotation=None,
    ends=None,
    sample_steps: bool = False,
):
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
        Also return a dict with model size, load steps, wall time and, solving sample by
        sample, ``retried``: ``(sample, attempt)`` of the samples solved again (negative: the
        ramp to the first sample; attempt: the index in
        :data:`exleaf.exudyn.leafstack_steps.ATTEMPTS`).
    seat_rotation : array_like, optional
        Rotation of the clamp about the seat point at each sample [rad], counter-clockwise in
        the rig frame (the front end up): the spring wound up by its seat, as an axle's brake
        torque winds it in a vehicle (where the spring is the rig's upside down).
    ends : Shackle, optional
        Hang the spring on an eye and a shackle (:class:`exleaf.geometry.shackle.Shackle`)
        instead of its hangers (:mod:`exleaf.exudyn.leafstack`); ``layout`` is then unused.
        The ``front_*``/``rear_*`` force columns are the pins' forces on the spring in the
        chassis frame, ``*_contact_x`` the end nodes' x, and the columns :data:`PIN_COLUMNS`
        follow: the shackle's angle from the vertical [rad] (positive: eye outboard of its
        pin), its tension [N], the seat's horizontal position [m] and the chassis' rotation
        [rad] relative to the seat's clamp.
    sample_steps : bool
        Solve each sample in its own static solve from the previous sample's converged state,
        solving again a sample that fails or whose shackle angle jumps
        (:func:`exleaf.exudyn.leafstack_steps.solve_by_sample`); default: one static solve
        over the whole signal, whose adaptive sub-steps may leave the samples' instants.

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
    rig = build_rig(spec, layout, hanger_radius, friction, seat_rotation=rotates, ends=ends)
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
    if sample_steps:
        ok, msg = solve_by_sample(rig, rec, t_all - t0, static_settings, _ANGLE, _ROTATION)
    else:
        ok, msg = solve_span(rig, 0.0, t_all[-1] - t0, len(t_all) - 1, static_settings)
    if not ok:
        # the failing load step is the first sample after the last accepted one
        t_ok = rec.last_t + t0 if math.isfinite(rec.last_t) else t0 - dt
        k_all = min(int(np.searchsorted(t_all, t_ok + 1e-9 * dt, side="right")), len(t_all) - 1)
        k = k_all - n_ramp
        where = "in the ramp to the first sample" if k < 0 else f"at load step {k} of {len(t)}"
        raise ExleafError(f"leaf-stack rig did not converge {where} (t = {t_all[k_all]:.4g} s, x = {x_all[k_all] * 1e3:.2f} mm): {rec.error or msg}")
    rows = np.array(rec.rows)
    wall = _time.perf_counter() - wall0
    # one row per signal sample (adaptive sub-steps dropped by interpolation on time)
    cols = {}
    for j, name in enumerate(_ROW_FIELDS + (PIN_COLUMNS if ends is not None else ()) + (("seat_rotation", "seat_torque") if rotates else ())):
        cols[name] = np.interp(t, rows[:, 0], rows[:, j + 1])
    df = pd.DataFrame({"time": t, "displacement": x, **cols})
    df["loaded_length"] = df["front_contact_x"] - df["rear_contact_x"]
    if noise is not None:
        f_std, x_std = noise
        rng = np.random.default_rng(seed)
        df["force"] += rng.normal(0.0, f_std, len(df))
        df["displacement"] += rng.normal(0.0, x_std, len(df))
    if return_info:
        info = dict(
            rig.info, load_steps=len(t_all) - 1, solver_steps=len(rows), wall_time_s=wall, retried=[(k + 1 - n_ramp, a) for k, a in rec.retried]
        )
        return df, info
    return df


#: Sample rate of the rig's signals [Hz]: one static load step per sample.
RIG_SAMPLE_RATE = 5.0
#: Default sensor noise of ``--noise``: load cell [N] and displacement transducer [m] (1 sigma).
DEFAULT_NOISE = (30.0, 2e-5)


def run_named(
    spring,
    layout,
    signal: str,
    noise=None,
    hanger_radius=None,
    hanger_friction=None,
    sample_rate: float = RIG_SAMPLE_RATE,
    seed: int = 0,
    return_info: bool = False,
    ends=None,
    sample_steps: bool = False,
):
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
    ends : Shackle, optional
        Eye and shackle ends instead of the hangers (:func:`run_rig`).
    sample_steps : bool
        One static solve per sample (:func:`run_rig`).
    """
    from ..analysis.signals import named_signal
    from ..geometry.rig_layouts import get_layout
    from ..geometry.stack import SpringStack, load_spring

    spec = spring if isinstance(spring, SpringStack) else load_spring(spring)
    lay = layout if isinstance(layout, Layout) else get_layout(layout)
    sig = named_signal(signal, *spec.working_range, fs=sample_rate, seed=seed)
    return run_rig(
        spec,
        lay,
        sig.time,
        sig.displacement,
        hanger_radius=hanger_radius,
        friction=hanger_friction,
        noise=noise,
        seed=seed,
        return_info=return_info,
        ends=ends,
        sample_steps=sample_steps,
    )
