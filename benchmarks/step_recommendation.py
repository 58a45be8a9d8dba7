"""Does the connector's step-size recommendation help accuracy per cost?  (issue 3, item 2)

The quarter vehicle of ``exleaf bench`` (chassis on an EPLS leaf spring on axle and tyre) is
run with generalized-alpha and adaptive steps, capped at ``h_max``, with and without
``recommend_step=True`` (the post-Newton function asks for a step that ends on a turning
point of the leaf deflection, and on the kinks of an elastic-linear law).  The reference is
the same model at a fixed step of 1e-5 s.  Error: RMS of the leaf force and of the chassis
displacement against the reference (linear interpolation onto the reference times), relative
to their ranges.  Cost: accepted steps and seconds (rejected attempts show in the seconds).

Run: ``python benchmarks/step_recommendation.py``; prints a table (same process, one after the
other).
"""

from __future__ import annotations

import time

import exudyn as exu
import numpy as np
from exudyn import itemInterface as ii

from exleaf.experiments.bench import BENCH_PARAMS
from exleaf.exudyn.bench_model import QuarterVehicle, build_quarter_vehicle
from exleaf.exudyn.connector import add_leaf_spring
from exleaf.laws import EPLS

END_TIME = 4.0


def run(model, h_max, recommend, adaptive=True):
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    law = EPLS(BENCH_PARAMS[model])

    def leaf(mbs, m_axle, m_chassis, x0):
        return add_leaf_spring(mbs, law, markers=[m_axle, m_chassis], x0=x0, compiled=True, recommend_step=recommend)

    items = build_quarter_vehicle(mbs, leaf, QuarterVehicle(), law.params.k_L)
    s_z = mbs.AddSensor(ii.SensorNode(nodeNumber=items["nodes"][1], storeInternal=True, outputVariableType=exu.OutputVariableType.Coordinates))
    s_F = mbs.AddSensor(ii.SensorObject(objectNumber=items["spring"].object, storeInternal=True, outputVariableType=exu.OutputVariableType.Force))
    mbs.Assemble()
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = 0.0
    ti = ss.timeIntegration
    ti.endTime = END_TIME
    ti.numberOfSteps = int(round(END_TIME / h_max))
    ti.adaptiveStep = adaptive
    ti.verboseMode = 0
    ti.newton.relativeTolerance = 1e-10
    exu.config.suppressWarnings = True
    t0 = time.perf_counter()
    solver = exu.MainSolverImplicitSecondOrder()
    solver.SolveSystem(mbs, ss)
    seconds = time.perf_counter() - t0
    z = mbs.GetSensorStoredData(s_z)
    F = mbs.GetSensorStoredData(s_F)
    return {"t": z[:, 0], "z": z[:, 1], "F": F[:, 1], "seconds": seconds, "steps": len(z) - 1}


def errors(res, ref):
    out = {}
    for key in ("z", "F"):
        ref_at = np.interp(res["t"], ref["t"], ref[key])
        out[key] = np.sqrt(np.mean((res[key] - ref_at) ** 2)) / np.ptp(ref[key])
    return out


def main():
    print(f"{'model':18s} {'h_max [s]':>9s} {'recommend':>9s} {'accepted':>8s} {'seconds':>8s} {'rms err z':>10s} {'rms err F':>10s}")
    for model in ("elastic-linear", "elastic-nonlinear"):
        ref = run(model, 1e-5, False, adaptive=False)
        for h_max in (4e-3, 2e-3, 1e-3):
            for recommend in (False, True):
                r = run(model, h_max, recommend)
                e = errors(r, ref)
                print(f"{model:18s} {h_max:9.0e} {str(recommend):>9s} {r['steps']:8d} {r['seconds']:8.3f} {e['z']:10.2e} {e['F']:10.2e}")


if __name__ == "__main__":
    main()
