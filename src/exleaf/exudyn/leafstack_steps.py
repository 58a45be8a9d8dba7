"""Static solves of the leaf-stack rig (:mod:`exleaf.exudyn.leafstack_run`): one solve over a
stretch of quasi-time, and a signal solved sample by sample.

Solved in one go, Exudyn's adaptive load steps may fall between the signal's samples once they
have been cut.  Solved sample by sample, each sample is a static solve of its own from the
previous sample's converged state, and a sample that fails or whose shackle jumps is restored
(coordinates, friction states, recorded rows) and solved again (:data:`ATTEMPTS`).
"""

from __future__ import annotations

import exudyn as exu
import numpy as np

#: Attempts at a sample when solving sample by sample, in turn: (sub-steps, wind-up held first).
#: Held: the chassis rotation is held (at its value extrapolated from the last two samples) for
#: a first solve, then released for a second at the sample's load (the rig's wind-up mode, the chassis turning about the seat, has
#: a stiffness that passes through zero on loading, near -34 to -38 mm with a tension shackle:
#: there Newton's method, free in that mode, runs away).
ATTEMPTS = ((1, False), (1, True), (4, True), (16, True))


def solve_span(rig, start: float, duration: float, n_steps: int, settings):
    """One static solve over the quasi-time ``[start, start + duration]`` in ``n_steps`` load
    steps, from the present state; ``settings(n_steps, duration)`` gives Exudyn's simulation
    settings.  Returns ``(converged, message)``."""
    ss = settings(n_steps, duration)
    ss.staticSolver.loadStepStart = start
    try:
        return bool(rig.mbs.SolveStatic(ss)), ""
    except Exception as e:  # exudyn raises RuntimeError/SolverError on failure
        return False, (str(e).splitlines() or [type(e).__name__])[0]


def _friction_state(rig):
    """The committed friction states (station anchors, hanger histories), to restore a sample."""
    return [st.anchor for st in rig.stations], {k: (list(h.q_prev), h.Ft_prev) for k, h in rig.hangers.items()}


def _set_friction(rig, friction) -> None:
    anchors, hangers = friction
    for st, a in zip(rig.stations, anchors):
        st.anchor = a
    for k, (q_prev, ft) in hangers.items():
        rig.hangers[k].q_prev, rig.hangers[k].Ft_prev = list(q_prev), ft


def _restore(rig, rec, q, friction, n_rows: int, last_t: float) -> None:
    _set_friction(rig, friction)
    for config in (exu.ConfigurationType.Initial, exu.ConfigurationType.Current):
        rig.mbs.systemData.SetODE2Coordinates(q, configuration=config)
    del rec.rows[n_rows:]
    rec.last_t, rec.error = last_t, ""


def _held_rotation(rig, rec, end: float, rotation_index: int) -> float:
    """The chassis rotation [rad] to hold for a solve to the quasi-time ``end``: extrapolated
    along the seat displacement from the last two recorded rows (the last one alone if there is
    one, or the seat did not move)."""
    rows, drive = rec.rows, rig.drive
    th = rows[-1][rotation_index]
    if len(rows) < 2:
        return float(th)
    u0, u1, u2 = (float(np.interp(t - rec.t_offset, drive["t"], drive["u"])) for t in (rows[-2][0], rows[-1][0], end + rec.t_offset))
    if abs(u1 - u0) < 1e-9:
        return float(th)
    return float(th + (th - rows[-2][rotation_index]) * (u2 - u1) / (u1 - u0))


def _solve_held(rig, rec, start: float, duration: float, n_steps: int, settings, rotation_index: int):
    """:func:`solve_span` with the chassis rotation held (at :func:`_held_rotation`): a start
    for the free solve at the same load, so neither a row nor the friction states it commits
    are kept; ``(converged, message)``."""
    pins = rig.pins
    friction = _friction_state(rig)
    pins.theta_hold = _held_rotation(rig, rec, start + duration, rotation_index)
    rec.record = False
    try:
        ok, msg = solve_span(rig, start, duration, n_steps, settings)
    finally:
        pins.theta_hold, rec.record = None, True
        _set_friction(rig, friction)
    q = rig.mbs.systemData.GetODE2Coordinates()
    rig.mbs.systemData.SetODE2Coordinates(q, configuration=exu.ConfigurationType.Initial)
    return ok, msg


def solve_by_sample(rig, rec, tau, settings, angle_index: int, rotation_index: int):
    """Solve the load steps ``tau`` (quasi-time [s]) one static solve each, every solve starting
    from the previous sample's converged state, so that the load steps stay on the samples.

    A sample that does not converge, or whose converged shackle angle left the previous
    sample's by more than :data:`~exleaf.exudyn.leafstack_run.MAX_SWING_STEP` (a jump of Newton's method to another branch
    of the stiff shackle link), is restored (coordinates, friction states, rows) and solved again
    (:data:`ATTEMPTS`: with the chassis rotation held for a first solve, in more sub-steps).
    ``rec`` is the rig's recorder (post-step function, ``exleaf.exudyn.leafstack_run``), its
    rows' shackle angle at ``angle_index``, the chassis rotation at ``rotation_index``; the samples solved again are appended to its
    ``retried`` as ``(load step, attempt)``.  ``settings``: as for :func:`solve_span`.  Returns
    ``(converged, message)``.
    """
    mbs = rig.mbs
    msg = ""
    for k in range(len(tau) - 1):
        q = np.array(mbs.systemData.GetODE2Coordinates())
        mbs.systemData.SetODE2Coordinates(q, configuration=exu.ConfigurationType.Initial)
        saved = (q, _friction_state(rig), len(rec.rows), rec.last_t)
        if rig.pins is not None and rec.rows:
            rec.swing_from = rec.rows[-1][angle_index]
        for attempt, (n_sub, held) in enumerate(ATTEMPTS):
            if held and rig.pins is None:
                continue
            start, duration = float(tau[k]), float(tau[k + 1] - tau[k])
            ok, msg = _solve_held(rig, rec, start, duration, n_sub, settings, rotation_index) if held else (True, "")
            if ok:
                ok, msg = solve_span(rig, start, duration, 1 if held else n_sub, settings)
            if ok:
                if attempt:
                    rec.retried.append((k, attempt))
                break
            msg = rec.error or msg
            _restore(rig, rec, *saved)
        else:
            return False, msg
    return True, ""
