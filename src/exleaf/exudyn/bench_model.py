"""The benchmark model: a quarter vehicle on a leaf spring (2 DOF).

Chassis mass on the leaf spring on the axle mass on a linear tyre spring-damper; the road
excites the tyre.  Vertical coordinates only (``Node1D``), gravity downwards, the start at
rest on the static equilibrium of the loading envelope (leaf) and the tyre.  The road input
is a symbolic (compiled) load ``k_t·r(t) + c_t·r'(t)`` on the axle, equivalent to a tyre
following the road profile ``r(t) = A·sin(2π f t)·sin(2π f_m t)``: an amplitude-modulated
excitation that makes the leaf spring reverse about twice per period with changing
amplitude, so hysteresis branches and minor loops keep occurring.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import NamedTuple

import exudyn as exu
import exudyn.solver as exu_solver
import numpy as np
from exudyn import itemInterface as ii

GRAVITY = 9.81


@dataclass(frozen=True)
class QuarterVehicle:
    """Masses [kg], tyre stiffness [N/m] and damping [N·s/m], road amplitude [m] and frequencies [Hz]."""

    chassis_mass: float = 3000.0
    axle_mass: float = 400.0
    tyre_stiffness: float = 2.0e6
    tyre_damping: float = 2.0e3
    road_amplitude: float = 0.02
    road_frequency: float = 1.5
    modulation_frequency: float = 0.23


def build_quarter_vehicle(mbs, add_spring, vehicle: QuarterVehicle, leaf_k_L: float):
    """Add the quarter vehicle to ``mbs``; ``add_spring(mbs, m_axle, m_chassis, x0)`` adds the leaf.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    add_spring : callable
        Adds the leaf spring between the axle and chassis coordinate markers; deflection is
        ``q_chassis − q_axle``, ``x0`` [m] the static deflection at the start.
    vehicle : QuarterVehicle
    leaf_k_L : float
        Loading-envelope stiffness [N/m], used for the initial equilibrium.

    Returns
    -------
    dict
        ``nodes`` (axle, chassis), ``spring`` (what ``add_spring`` returned), ``keep`` (symbolic
        functions that must stay alive during the solve).
    """
    v = vehicle
    g = GRAVITY
    x_leaf = -v.chassis_mass * g / leaf_k_L
    x_tyre = -(v.chassis_mass + v.axle_mass) * g / v.tyre_stiffness
    n_ground = mbs.AddNode(ii.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    m_ground = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=n_ground, coordinate=0))
    n_axle = mbs.AddNode(ii.Node1D(referenceCoordinates=[0.0], initialCoordinates=[x_tyre]))
    n_chassis = mbs.AddNode(ii.Node1D(referenceCoordinates=[0.0], initialCoordinates=[x_tyre + x_leaf]))
    mbs.AddObject(ii.ObjectMass1D(nodeNumber=n_axle, mass=v.axle_mass))
    mbs.AddObject(ii.ObjectMass1D(nodeNumber=n_chassis, mass=v.chassis_mass))
    m_axle = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=n_axle, coordinate=0))
    m_chassis = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=n_chassis, coordinate=0))
    mbs.AddObject(ii.ObjectConnectorCoordinateSpringDamper(markerNumbers=[m_ground, m_axle], stiffness=v.tyre_stiffness, damping=v.tyre_damping))
    mbs.AddLoad(ii.LoadCoordinate(markerNumber=m_axle, load=-v.axle_mass * g))
    mbs.AddLoad(ii.LoadCoordinate(markerNumber=m_chassis, load=-v.chassis_mass * g))
    road = mbs.AddLoad(ii.LoadCoordinate(markerNumber=m_axle, load=0.0))
    keep = [_road_input(mbs, road, v)]
    spring = add_spring(mbs, m_axle, m_chassis, x_leaf)
    return {"nodes": (n_axle, n_chassis), "spring": spring, "keep": keep}


def _road_input(mbs, load, v: QuarterVehicle):
    """Compiled road load ``k_t·r + c_t·r'`` on the axle."""
    from exudyn.advancedUtilities import CreateSymbolicUserFunction

    esym = exu.symbolic
    w, wm, A = 2.0 * np.pi * v.road_frequency, 2.0 * np.pi * v.modulation_frequency, v.road_amplitude
    k, c = v.tyre_stiffness, v.tyre_damping

    def road_load(mbs, t, load):
        r = A * esym.sin(w * t) * esym.sin(wm * t)
        r_t = A * (w * esym.cos(w * t) * esym.sin(wm * t) + wm * esym.sin(w * t) * esym.cos(wm * t))
        return k * r + c * r_t

    sf = CreateSymbolicUserFunction(mbs, road_load, "loadUserFunction", load)
    mbs.SetLoadParameter(load, "loadUserFunction", sf)
    return sf


def solve_quarter_vehicle(mbs, steps: int, step_size: float, sensor_nodes=None):
    """Generalized-alpha with fixed steps and modified Newton (Exudyn's defaults otherwise)."""
    ss = exu.SimulationSettings()
    ti = ss.timeIntegration
    ti.numberOfSteps = int(steps)
    ti.endTime = steps * step_size
    ti.adaptiveStep = False
    ti.verboseMode = 0
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = 0.0
    mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)


def add_native_spring(mbs, m_axle, m_chassis, stiffness: float):
    """Exudyn's own linear spring [N/m] between the two coordinate markers (the bench's reference)."""
    return mbs.AddObject(ii.ObjectConnectorCoordinateSpringDamper(markerNumbers=[m_axle, m_chassis], stiffness=stiffness, damping=0.0))


class SolveTiming(NamedTuple):
    """One timed solve; ordered by CPU time first, so ``min`` of several is the fastest."""

    cpu: float  #: CPU seconds of the solve
    wall: float  #: wall-clock seconds of the same solve
    newton_per_step: float  #: Newton iterations per time step
    jacobians_per_step: float  #: Jacobian computations per time step


def time_quarter_vehicle(add_spring, vehicle: QuarterVehicle, leaf_k_L: float, steps: int, step_size: float, adjust=None) -> SolveTiming:
    """One timed solve of the quarter vehicle; the model build is excluded.

    ``add_spring(mbs, m_axle, m_chassis, x0)`` adds the leaf spring (:func:`build_quarter_vehicle`);
    ``adjust(mbs)``, if given, is called after the build and before ``mbs.Assemble()``.
    """
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    model = build_quarter_vehicle(mbs, add_spring, vehicle, leaf_k_L)
    if adjust is not None:
        adjust(mbs)
    mbs.Assemble()
    # Exudyn prints a warning on standard output about per-step memory allocations of user
    # functions (known, part of what is measured); it would break ``exleaf bench --json``.
    threshold = exu_solver.solverCheckMemoryAllocationsThreshold
    exu_solver.solverCheckMemoryAllocationsThreshold = float("inf")
    try:
        cpu0, wall0 = time.process_time(), time.perf_counter()
        solve_quarter_vehicle(mbs, steps, step_size)
        cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
    finally:
        exu_solver.solverCheckMemoryAllocationsThreshold = threshold
    del model
    it = mbs.sys["dynamicSolver"].it
    return SolveTiming(cpu, wall, it.newtonStepsCount / steps, it.newtonJacobiCount / steps)
