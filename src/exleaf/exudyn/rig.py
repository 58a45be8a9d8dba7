"""The spring-only test rig in Exudyn (the seed's rig, Chapter 2).

The leaf spring sits between the ground (through the load cell) and the axle seat.  An
actuator prescribes the seat displacement from a record; the load cell reads the spring force.
In Exudyn: a seat coordinate (``Node1D`` with a small mass), an ``ObjectConnectorCoordinate``
whose offset follows the record (the actuator), and the leaf spring from
:func:`~exleaf.exudyn.connector.add_leaf_spring` between a ground coordinate and the seat.

The solver takes one step per record sample, so the spring sees exactly the recorded
displacements.  Records with uneven sampling run on an even solver clock; the law still gets
the record's own times (a rate-dependent law sees the true rates).
"""

from __future__ import annotations

import exudyn as exu
import numpy as np
from exudyn import itemInterface as ii

from ..errors import ExleafError
from ..laws.base import check_history, is_force_law
from .connector import add_leaf_spring

SOLVERS = ("static", "dynamic")


class _RecordClock:
    """Maps the solver's even clock to the record's sample times (for rate-dependent laws)."""

    def __init__(self, law, tau, t):
        self._law = law
        self._tau = tau
        self._t = t
        self.state_size = law.state_size

    def initial_state(self, x0, t0=0.0):
        return self._law.initial_state(x0, float(self._t[0]))

    def force(self, x, state, t=0.0):
        return self._law.force(x, state, float(np.interp(t, self._tau, self._t)))


def build_rig(mbs, law, t, x, seat_mass=1.0, compiled=False):
    """Add the rig to ``mbs``; returns ``(spring, sensor, tau)``.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    law : force law
    t, x : numpy.ndarray
        Record times [s] and seat displacements [m] (compression negative).
    seat_mass : float
        Mass [kg] of the seat and actuator rod (only felt by the actuator, not the load cell).
    compiled : bool
        Use the compiled EPLS connector.

    Returns
    -------
    spring : LeafSpring
    sensor : exudyn.SensorIndex
        Load-cell sensor (spring force, every accepted step).
    tau : numpy.ndarray
        Solver clock [s] at the samples (starts at 0, even steps).
    """
    n = len(x)
    span = float(t[-1] - t[0]) if n > 1 else 1.0
    tau = np.linspace(0.0, span, n)
    n_ground = mbs.AddNode(ii.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    m_ground = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=n_ground, coordinate=0))
    n_seat = mbs.AddNode(ii.Node1D(referenceCoordinates=[0.0], initialCoordinates=[float(x[0])]))
    mbs.AddObject(ii.ObjectMass1D(nodeNumber=n_seat, mass=seat_mass))
    m_seat = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=n_seat, coordinate=0))

    xs = np.ascontiguousarray(x, dtype=float)

    def actuator(mbs, time, itemNumber, offset):
        return float(np.interp(time, tau, xs))

    def actuator_t(mbs, time, itemNumber, offset):
        i = int(np.clip(np.searchsorted(tau, time), 1, n - 1)) if n > 1 else 0
        return float((xs[i] - xs[i - 1]) / (tau[i] - tau[i - 1])) if n > 1 else 0.0

    mbs.AddObject(
        ii.ObjectConnectorCoordinate(
            markerNumbers=[m_ground, m_seat], offset=float(x[0]), offsetUserFunction=actuator, offsetUserFunction_t=actuator_t
        )
    )
    rig_law = law if np.allclose(tau + t[0], t, rtol=0.0, atol=1e-12 * max(1.0, abs(t[-1]))) else _RecordClock(law, tau, t)
    spring = add_leaf_spring(mbs, rig_law if not compiled else law, markers=[m_ground, m_seat], x0=float(x[0]), compiled=compiled)
    sensor = mbs.AddSensor(ii.SensorObject(objectNumber=spring.object, storeInternal=True, outputVariableType=exu.OutputVariableType.Force))
    return spring, sensor, tau


def simulate_record(law, t, x, solver="static", compiled=False, seat_mass=1.0, **options) -> np.ndarray:
    """Force history [N] of ``law`` on the Exudyn rig for a displacement record.

    Same input and output as ``law.simulate(x, t)``: the spring starts at rest at ``x[0]`` on
    its loading envelope; ``F[i]`` is the load-cell force when the seat is at ``x[i]``.

    Parameters
    ----------
    law : force law
        Any exleaf law (state interface).
    t, x : array_like
        Record times [s] (strictly increasing) and seat displacements [m].
    solver : {"static", "dynamic"}
        Quasi-static load steps, or generalized-alpha time integration.
    compiled : bool
        Use the compiled (symbolic) EPLS connector.
    seat_mass : float
        Seat mass [kg] for the dynamic run.
    **options
        ``newton_tolerance`` (relative, default 1e-10), ``spectral_radius`` (generalized-alpha
        rho_inf, default 0.8).

    Returns
    -------
    numpy.ndarray
        Force [N] at each sample, negative in compression.
    """
    if not is_force_law(law):
        raise TypeError(f"{type(law).__name__} is not an exleaf force law")
    if solver not in SOLVERS:
        raise ExleafError(f"unknown solver {solver!r}; use one of {', '.join(SOLVERS)}")
    x, t = check_history(x, t)
    unknown = set(options) - {"newton_tolerance", "spectral_radius"}
    if unknown:
        raise ExleafError(f"unknown rig option(s): {', '.join(sorted(unknown))}")
    if len(x) == 1:
        return law.simulate(x, t)

    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    spring, sensor, tau = build_rig(mbs, law, t, x, seat_mass=seat_mass, compiled=compiled)
    mbs.Assemble()

    steps = len(x) - 1
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = 0.0
    tol = float(options.get("newton_tolerance", 1e-10))
    if solver == "static":
        ss.staticSolver.numberOfLoadSteps = steps
        ss.staticSolver.loadStepDuration = float(tau[-1])
        ss.staticSolver.useLoadFactor = False
        ss.staticSolver.adaptiveStep = False
        ss.staticSolver.verboseMode = 0
        ss.staticSolver.newton.relativeTolerance = tol
        mbs.SolveStatic(ss)
    else:
        ti = ss.timeIntegration
        ti.numberOfSteps = steps
        ti.endTime = float(tau[-1])
        ti.adaptiveStep = False
        ti.verboseMode = 0
        ti.newton.relativeTolerance = tol
        ti.generalizedAlpha.spectralRadius = float(options.get("spectral_radius", 0.8))
        mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    return _samples(mbs.GetSensorStoredData(sensor), tau)


def _samples(data, tau):
    """The sensor's force at each sample time of the solver clock."""
    data = np.atleast_2d(np.asarray(data))
    times, force = data[:, 0], data[:, 1]
    h = tau[1] - tau[0]
    idx = np.rint(times / h).astype(int)
    out = np.full(len(tau), np.nan)
    out[np.clip(idx, 0, len(tau) - 1)] = force  # later rows (accepted steps) overwrite earlier
    if np.isnan(out).any():
        raise ExleafError("the Exudyn rig did not record a force at every sample")
    return out
