"""The Masing law in the Exudyn leaf-spring connector, as a Python force function and compiled
(:mod:`exleaf.exudyn.masing_connector`): its turning-point stack is committed only on accepted
steps, under forced step rejections and repeated Newton iterations, and the compiled force is the
core law's on the rig (seed lines, curved envelopes, a shallow stack that forgets loops, the
vehicle's rear spring)."""

import numpy as np
import pytest

from exleaf.analysis.signals import random_signal
from exleaf.laws.epls import EPLS
from exleaf.laws.masing import Masing, MasingParams
from exleaf.params import EPLSParams

exu = pytest.importorskip("exudyn")
from rejection import law_state_after, settings, solve_disturbed  # noqa: E402

pytestmark = pytest.mark.exudyn

LAW = Masing(
    MasingParams(EPLSParams("elastic-linear", k=2.4e6, k_L=0.9e6, k_UL=0.75e6), reversal_force=800.0, reversal_length=2e-4, reversal_stiffness=1.8e6)
)


def closed_loops(law, x):
    """How often a minor loop closed: the stack shrank while the force stayed inside the band."""
    lo, hi = np.sort(np.vstack(EPLS(law.params.band).envelopes(x)), axis=0)
    s, closed = law.initial_state(x[0]), 0
    for i, xi in enumerate(x):
        n_before = s[2]
        F, s = law.force(xi, s)
        closed += int(s[2] < n_before and lo[i] < F < hi[i])
    return closed


def test_rejections_and_repeated_iterations_do_not_change_the_masing_history():
    sig = random_signal(-0.058, -0.050, duration=30.0, fs=5.0, cutoff=0.4, seed=7)
    run = solve_disturbed(LAW, sig)
    spring, mbs, x, F, count = run.spring, run.mbs, run.x, run.F, run.count
    assert count["repeats"] > 20 and count["rejections"] > 5
    assert closed_loops(LAW, x) > 5  # the memory was used
    F_core = LAW.simulate(x)  # the law on the accepted step-end deflections
    assert np.max(np.abs(F - F_core)) <= 1e-6 * np.max(np.abs(F_core))
    np.testing.assert_allclose(spring.state(mbs), law_state_after(LAW, x), rtol=1e-9, atol=1e-12)


def on_envelope(law, x):
    """How many samples of ``x`` the law puts on an envelope (the memory wiped out there)."""
    F = law.simulate(x)
    lo, hi = np.sort(np.vstack(EPLS(law.params.band).envelopes(x)), axis=0)
    return int(np.sum((F <= lo) | (F >= hi)))


def rig_force(law, sig, compiled):
    from exleaf.exudyn.rig import build_rig

    container = exu.SystemContainer()
    mbs = container.AddSystem()
    spring, force_sensor, tau = build_rig(mbs, law, sig.time, sig.displacement, compiled=compiled)
    x_sensor = mbs.AddSensor(
        exu.itemInterface.SensorObject(objectNumber=spring.object, storeInternal=True, outputVariableType=exu.OutputVariableType.Displacement)
    )
    mbs.Assemble()
    mbs.SolveDynamic(settings(len(sig) - 1, tau[-1]), solverType=exu.DynamicSolverType.GeneralizedAlpha)
    return mbs.GetSensorStoredData(x_sensor)[:, 1], mbs.GetSensorStoredData(force_sensor)[:, 1], spring.state(mbs)


def curved_band():
    from exleaf.envelope import Envelope

    return EPLSParams(
        "elastic-linear",
        k=2.6e6,
        envelope=Envelope.from_dict(
            {
                "loading": {"displacement": [-0.12, -0.09, -0.06, -0.04, -0.02], "force": [-1.30e5, -9.0e4, -5.4e4, -3.4e4, -1.6e4]},
                "unloading": {"displacement": [-0.12, -0.08, -0.05, -0.02], "force": [-1.10e5, -6.6e4, -3.8e4, -1.3e4]},
            }
        ),
    )


def vehicle_rear_law():
    from exleaf.descriptions.vehicle import load_vehicle, vehicle_laws
    from exleaf.paths import data_dir

    return vehicle_laws(load_vehicle(data_dir() / "vehicle" / "truck_4x2.json"), "masing")["rear"]


def wandering_small_cycles():
    """Small cycles (up to about 3 mm) on a slow wander over most of the band, 60 s at 20 Hz."""
    from exleaf.analysis.signals import Signal

    slow = random_signal(-0.07, -0.025, duration=60.0, fs=20.0, cutoff=0.15, seed=3)
    fast = random_signal(-0.0015, 0.0015, duration=60.0, fs=20.0, cutoff=2.0, seed=4)
    return Signal(slow.time, slow.displacement + fast.displacement, "wandering small cycles")


CASES = {
    "seed lines": lambda: LAW,
    # a shallow stack: loops are forgotten and a forgotten loop bars closing onto the envelope
    "seed lines, depth 3": lambda: Masing(MasingParams(LAW.params.band, 800.0, 2e-4, 1.8e6, depth=3)),
    "curved band, two lengths": lambda: Masing(MasingParams(curved_band(), 900.0, 2e-4, 1.8e6, slow_force=2500.0, slow_length=3e-3)),
    "vehicle rear spring": vehicle_rear_law,
}


@pytest.mark.parametrize("case", list(CASES))
def test_compiled_masing_equals_the_core_law_on_the_rig(case):
    law = CASES[case]()
    sig = wandering_small_cycles()
    x, F, state = rig_force(law, sig, compiled=True)
    F_core = law.simulate(x)
    assert closed_loops(law, x) > 10 and on_envelope(law, x) > 10  # memory used, and wiped out
    assert np.max(np.abs(F - F_core)) <= 1e-9 * np.ptp(F_core)
    np.testing.assert_allclose(state, law_state_after(law, x), rtol=1e-9, atol=1e-12)


def test_compiled_masing_survives_rejections_and_repeated_iterations():
    sig = random_signal(-0.058, -0.050, duration=30.0, fs=5.0, cutoff=0.4, seed=7)
    run = solve_disturbed(LAW, sig, compiled=True)
    assert run.count["repeats"] > 20 and run.count["rejections"] > 5
    assert closed_loops(LAW, run.x) > 5
    F_core = LAW.simulate(run.x)
    assert np.max(np.abs(run.F - F_core)) <= 1e-9 * np.ptp(F_core)


def test_compiled_masing_refuses_a_reversal_curve_softer_than_the_envelopes():
    from exleaf.errors import ExleafError
    from exleaf.exudyn.connector import add_leaf_spring

    soft = Masing(MasingParams(LAW.params.band, 800.0, 2e-4, 0.5e6))
    mbs = exu.SystemContainer().AddSystem()
    ground = mbs.AddNode(exu.itemInterface.NodePointGround())
    node = mbs.AddNode(exu.itemInterface.Node1D(referenceCoordinates=[0.0]))
    markers = [mbs.AddMarker(exu.itemInterface.MarkerNodeCoordinate(nodeNumber=n, coordinate=0)) for n in (ground, node)]
    with pytest.raises(ExleafError, match="reversal_stiffness"):
        add_leaf_spring(mbs, soft, markers=markers, compiled=True)


def test_a_second_solve_after_sync_repeats_the_first():
    from exleaf.exudyn.connector import sync_leaf_springs
    from exleaf.exudyn.rig import build_rig

    sig = wandering_small_cycles()
    container = exu.SystemContainer()
    mbs = container.AddSystem()
    _, sensor, tau = build_rig(mbs, LAW, sig.time, sig.displacement, compiled=True)
    mbs.Assemble()
    runs = []
    for _ in range(2):
        sync_leaf_springs(mbs)
        mbs.SolveDynamic(settings(len(sig) - 1, tau[-1]), solverType=exu.DynamicSolverType.GeneralizedAlpha)
        runs.append(mbs.GetSensorStoredData(sensor)[:, 1].copy())
    np.testing.assert_array_equal(runs[0], runs[1])
    F_core = LAW.simulate(sig.displacement)
    assert np.max(np.abs(runs[1] - F_core)) <= 1e-9 * np.ptp(F_core)
