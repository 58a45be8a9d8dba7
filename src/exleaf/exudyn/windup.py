"""Axle wind-up in Exudyn: the axle's rotation about its lateral axis on one spring's wind-up law.

One coordinate, the wind-up angle ``θ`` [rad] (a ``Node1D`` whose mass is the axle's pitch
inertia share [kg·m²]), on an exleaf connector whose law is the spring's wind-up law
(:class:`exleaf.descriptions.windup.HalfSpringWindup`), driven by the seat torque ``T(t)`` [N·m] (a
coordinate load).  The chassis is held: the rotation is relative to it.
"""

from __future__ import annotations

import exudyn as exu
import numpy as np
import pandas as pd
from exudyn import itemInterface as ii

from ..errors import ExleafError
from .connector import add_leaf_spring


def simulate_windup(law, inertia: float, time, torque, h: float = 1e-3) -> pd.DataFrame:
    """Wind-up angle of an axle under a seat torque history.

    Parameters
    ----------
    law : force law
        Torque [N·m] of the rotation [rad] (:class:`~exleaf.descriptions.windup.HalfSpringWindup`, or any
        exleaf law).
    inertia : float
        Pitch inertia of the axle share on this spring [kg·m²].
    time, torque : array_like
        The seat torque [N·m] over time [s] (linearly interpolated; positive: braking).
    h : float
        Fixed step [s] (generalized-alpha).

    Returns
    -------
    pandas.DataFrame
        ``time`` [s], ``angle`` [rad], ``spring_torque`` [N·m] (the spring's reaction), ``torque``
        [N·m] (applied), sampled every step.
    """
    t_in, T_in = np.asarray(time, dtype=float), np.asarray(torque, dtype=float)
    if t_in.ndim != 1 or t_in.shape != T_in.shape or t_in.size < 2 or not inertia > 0:
        raise ExleafError("simulate_windup needs equal 1-D time and torque arrays and a positive inertia")
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ground = mbs.AddNode(ii.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    m_ground = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
    node = mbs.AddNode(ii.Node1D(referenceCoordinates=[0.0], initialCoordinates=[0.0]))
    mbs.AddObject(ii.ObjectMass1D(nodeNumber=node, mass=float(inertia)))
    m_angle = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=node, coordinate=0))
    spring = add_leaf_spring(mbs, law, markers=[m_ground, m_angle], name="windup")

    def applied(mbs_, t, load):
        return float(np.interp(t, t_in, T_in))

    mbs.AddLoad(ii.LoadCoordinate(markerNumber=m_angle, load=0.0, loadUserFunction=applied))
    sensors = [
        mbs.AddSensor(ii.SensorNode(nodeNumber=node, storeInternal=True, writeToFile=False, outputVariableType=exu.OutputVariableType.Coordinates)),
        mbs.AddSensor(
            ii.SensorObject(objectNumber=spring.object, storeInternal=True, writeToFile=False, outputVariableType=exu.OutputVariableType.Force)
        ),
    ]
    mbs.Assemble()
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = float(h)
    ti = ss.timeIntegration
    steps = int(round((t_in[-1] - t_in[0]) / h))
    ti.numberOfSteps, ti.endTime, ti.adaptiveStep, ti.verboseMode = steps, steps * h, False, 0
    ti.generalizedAlpha.spectralRadius = 0.8
    try:
        mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    except Exception as e:
        raise ExleafError(f"wind-up solve failed: {(str(e).splitlines() or [type(e).__name__])[0]}") from None
    angle, force = (mbs.GetSensorStoredData(s) for s in sensors)
    return pd.DataFrame({"time": angle[:, 0], "angle": angle[:, 1], "spring_torque": force[:, 1], "torque": np.interp(angle[:, 0], t_in, T_in)})


__all__ = ["simulate_windup"]
