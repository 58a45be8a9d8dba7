"""Shared solves of the connector tests: solver settings, and a post-Newton function that
disturbs a solve (the connectors' history must survive it)."""

from types import SimpleNamespace

import exudyn as exu


def settings(steps, end_time, adaptive=False):
    """Dynamic-solver settings of the connector tests: no files, sensors stored every step,
    Newton to a relative tolerance of 1e-10."""
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = 0.0
    ti = ss.timeIntegration
    ti.numberOfSteps, ti.endTime, ti.adaptiveStep, ti.verboseMode = steps, end_time, adaptive, 0
    ti.newton.relativeTolerance = 1e-10
    return ss


def disturbing(post_newton):
    """``(function, count)``: ``post_newton`` wrapped so that every step repeats its Newton
    iterations once (an error above tolerance) and every 30th step is rejected (a third of the
    step recommended); ``count`` holds the repeats, rejections and steps seen."""
    count = {"repeats": 0, "rejections": 0, "steps": 0, "t": None}

    def disturbing_post_newton(mbs, t):
        error, h = post_newton(mbs, t)
        if count["t"] is not None and t < count["t"]:
            count["rejections"] += 1
        repeat = t == count["t"]
        count["t"] = t
        if repeat:
            count["repeats"] += 1
            return [error, h]
        count["steps"] += 1
        if count["steps"] % 30 == 0:  # reject: ask for a third of this step
            step = t - mbs.systemData.GetTime(exu.ConfigurationType.StartOfStep)
            return [error + 10.0, step / 3.0]  # (a recommendation needs an error too)
        return [error + 10.0, h]  # error above tolerance: Newton again from the start of step

    return disturbing_post_newton, count


def law_state_after(law, x):
    """The law's state after the deflections ``x`` [m], from rest at ``x[0]``: what a connector
    must have committed after those accepted step ends."""
    s = law.initial_state(x[0])
    for xi in x:
        _, s = law.force(xi, s)
    return s


def solve_disturbed(law, signal, compiled=False):
    """The law on the displacement rig, driven by ``signal`` through an adaptive
    generalized-alpha solve disturbed by :func:`disturbing`.

    Returns
    -------
    SimpleNamespace
        ``spring``, ``mbs`` (its container kept alive as ``container``), the accepted step ends'
        times ``t`` [s], deflections ``x`` [m] and spring forces ``F`` [N], and ``count``.
    """
    from exleaf.exudyn.connector import post_newton
    from exleaf.exudyn.rig import build_rig

    container = exu.SystemContainer()
    mbs = container.AddSystem()
    spring, force_sensor, tau = build_rig(mbs, law, signal.time, signal.displacement, compiled=compiled)
    x_sensor = mbs.AddSensor(
        exu.itemInterface.SensorObject(objectNumber=spring.object, storeInternal=True, outputVariableType=exu.OutputVariableType.Displacement)
    )
    disturbing_post_newton, count = disturbing(post_newton)
    mbs.SetPostNewtonUserFunction(disturbing_post_newton)
    mbs.Assemble()
    mbs.SolveDynamic(settings(len(signal) - 1, tau[-1], adaptive=True), solverType=exu.DynamicSolverType.GeneralizedAlpha)
    t, x = mbs.GetSensorStoredData(x_sensor)[:, :2].T
    return SimpleNamespace(spring=spring, mbs=mbs, container=container, t=t, x=x, F=mbs.GetSensorStoredData(force_sensor)[:, 1], count=count)
