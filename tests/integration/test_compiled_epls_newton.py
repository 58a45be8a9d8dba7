"""Compiled EPLS springs committed from the post-Newton function: the core law's history with no
publish on the usual step, turning points solved again, and the post-step commit where the
post-Newton one cannot serve."""

import numpy as np
import pytest

from exleaf.analysis.signals import random_signal
from exleaf.laws import EPLS
from exleaf.params import EPLSParams

exu = pytest.importorskip("exudyn")
from exudyn import itemInterface as ii  # noqa: E402
from rejection import settings  # noqa: E402

from exleaf.exudyn import compiled_epls_newton  # noqa: E402
from exleaf.exudyn.bench_model import QuarterVehicle, build_quarter_vehicle, solve_quarter_vehicle  # noqa: E402
from exleaf.exudyn.connector import add_leaf_spring, sync_leaf_springs  # noqa: E402
from exleaf.exudyn.connector_registry import spring_registry  # noqa: E402
from exleaf.exudyn.rig import build_rig  # noqa: E402

pytestmark = pytest.mark.exudyn

MODELS = ["elastic-linear", "elastic-nonlinear"]


def heavy_spring(model):
    return EPLS(EPLSParams(model, k=2.4e6, k_L=0.9e6, k_UL=0.75e6, yield_fraction=0.87))


def quarter_vehicle(law):
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()

    def leaf(mbs, m_axle, m_chassis, x0):
        return add_leaf_spring(mbs, law, markers=[m_axle, m_chassis], x0=x0, compiled=True)

    items = build_quarter_vehicle(mbs, leaf, QuarterVehicle(), law.params.k_L)
    spring = items["spring"]
    sensors = [
        mbs.AddSensor(ii.SensorObject(objectNumber=spring.object, storeInternal=True, outputVariableType=v))
        for v in (exu.OutputVariableType.Displacement, exu.OutputVariableType.Force)
    ]
    return SC, mbs, spring, sensors


@pytest.mark.parametrize("model", MODELS)
def test_bench_vehicle_commits_after_newton_with_the_core_law_and_one_repeat_per_turning_point(model):
    law = heavy_spring(model)
    SC, mbs, spring, sensors = quarter_vehicle(law)
    published, repeats, force_error, last = [], [0], [0.0], [-1.0]
    registry = spring_registry(mbs)
    inner = registry.post_newton
    compiled = registry.compiled[0].compiled

    def watching(mbs, t):
        # at a new step, the force the step was solved with against the core law's step from the
        # committed history (before the commit; a force sensor would see the published state after it)
        new = t > last[0]
        last[0] = t
        state = compiled.state
        x = mbs.GetObjectOutput(spring.object, exu.OutputVariableType.Displacement)
        F = mbs.GetObjectOutput(spring.object, exu.OutputVariableType.Force)
        error, h = inner(mbs, t)
        if new and error == 0.0:
            force_error[0] = max(force_error[0], abs(F - law.force(x, state)[0]))
        repeats[0] += error > 0.0
        return [error, h]

    mbs.SetPostNewtonUserFunction(watching)
    set_x_prev = compiled.set_x_prev
    compiled.set_x_prev = lambda v: (published.append(v), set_x_prev(v))
    mbs.Assemble()
    solve_quarter_vehicle(mbs, 20000, 1e-4)
    x, F = (mbs.GetSensorStoredData(s)[:, 1] for s in sensors)
    assert mbs.GetPostStepUserFunction() in (0, None) or not mbs.GetPostStepUserFunction().get("function")
    turning_points = np.count_nonzero(np.diff(np.sign(np.diff(x))))
    assert turning_points >= 5
    assert repeats[0] <= turning_points  # the turning points on an envelope, no other step
    assert len(published) <= 3 * turning_points + 20  # events only, not every step
    assert force_error[0] <= 1e-9 * np.max(np.abs(F))
    assert np.max(np.abs(F - law.simulate(x))) <= 1e-9 * np.max(np.abs(F))
    it = mbs.sys["dynamicSolver"].it
    assert it.newtonStepsCount <= (1.1 if model == "elastic-linear" else 1.25) * len(x)


@pytest.mark.parametrize("model", MODELS)
def test_too_few_discontinuous_iterations_keep_the_post_step_commit(model, monkeypatch):
    law = heavy_spring(model)
    sig = random_signal(-0.08, -0.01, duration=20.0, fs=5.0, cutoff=0.4, seed=3)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    spring, sensor, tau = build_rig(mbs, law, sig.time, sig.displacement, compiled=True)
    mbs.Assemble()
    ss = settings(len(sig) - 1, tau[-1])
    ss.timeIntegration.discontinuous.maxIterations = compiled_epls_newton.MIN_DISCONTINUOUS_ITERATIONS - 1
    mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    assert not spring_registry(mbs)._newton_commits
    F = mbs.GetSensorStoredData(sensor)[:, 1]
    F_core = law.simulate(sig.displacement)
    assert np.max(np.abs(F - F_core)) <= 1e-6 * np.max(np.abs(F_core))


def test_explicit_solve_after_a_newton_solve_commits_after_each_step_again():
    # the post-Newton commit removed the registry's post-step function; sync_leaf_springs
    # puts it back, so an explicit solver (no post-Newton calls) commits the history again
    law = heavy_spring("elastic-linear")
    SC, mbs, spring, sensors = quarter_vehicle(law)
    mbs.Assemble()
    runs = []
    for solver in (exu.DynamicSolverType.GeneralizedAlpha, exu.DynamicSolverType.RK44):
        sync_leaf_springs(mbs)
        mbs.SolveDynamic(settings(8000, 0.8), solverType=solver)
        runs.append([mbs.GetSensorStoredData(s)[:, 1].copy() for s in sensors])
    for x, F in runs:
        assert np.count_nonzero(np.diff(np.sign(np.diff(x)))) >= 1
        assert np.max(np.abs(F - law.simulate(x))) <= 1e-6 * np.max(np.abs(F))
    assert np.max(np.abs(runs[0][1] - runs[1][1])) <= 1e-3 * np.max(np.abs(runs[0][1]))


def test_frequent_turning_points_hand_the_springs_back_to_the_post_step_commit():
    # a record that reverses every few steps on the envelope: a repeated Newton solve per
    # turning point would cost more than the publishes it saves, so after a few the post-step
    # commit takes over, and the history stays the core law's throughout
    law = heavy_spring("elastic-nonlinear")
    t = np.linspace(0.0, 2.0, 2001)
    x = -0.04 - 0.01 * t - 0.0005 * np.sin(2 * np.pi * 120.0 * t)  # loading, with small reversals
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    spring, sensor, tau = build_rig(mbs, law, t, x, compiled=True)
    registry = spring_registry(mbs)
    inner, committing = registry.post_newton, []

    def watching(mbs, t):
        result = inner(mbs, t)
        committing.append(bool(registry._newton_commits))
        return result

    mbs.SetPostNewtonUserFunction(watching)
    mbs.Assemble()
    mbs.SolveDynamic(settings(len(t) - 1, tau[-1]), solverType=exu.DynamicSolverType.GeneralizedAlpha)
    assert committing[0] and not committing[-1]  # committed after Newton at first, then handed back
    assert mbs.GetPostStepUserFunction()["function"] is registry.post_step
    F = mbs.GetSensorStoredData(sensor)[:, 1]
    F_core = law.simulate(x)
    assert np.max(np.abs(F - F_core)) <= 1e-6 * np.max(np.abs(F_core))
