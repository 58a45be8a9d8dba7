"""The Exudyn friction law on Exudyn's own connector (:mod:`exleaf.exudyn.friction_connector`):
the native ``CoordinateSpringDamperExt`` in the displacement-driven rig against the core law,
the static offset that keeps a re-sticking slider from slipping back, the state it reports,
its bench row, and the command line that identifies and simulates such a spring.

Tolerance: the native connector detects a reversal from the velocity at the end of a step and
re-sticks there at the full slip force, where the core law re-sticks at the reversal sample
(its exact return map).  Until the slider slips again the two differ by the sticking spring's
travel over one step next to the reversal, ``k_s·|Δx|``; the static offset adds at most
``STATIC_OFFSET·F_f``.  Inside the sticking range they agree to round-off.
"""

import json

import numpy as np
import pandas as pd
import pytest

from exleaf.analysis.signals import random_signal
from exleaf.laws.friction import ExudynFriction, FrictionParams

exu = pytest.importorskip("exudyn")
from exleaf.exudyn import friction_connector  # noqa: E402
from exleaf.exudyn.rig import build_rig, simulate_record  # noqa: E402

pytestmark = pytest.mark.exudyn

P = FrictionParams(stiffness=7.0e5, offset=-0.004, friction_force=2.0e3, sticking_stiffness=1.0e6)


def signal(seed=3, refine=1):
    sig = random_signal(-0.11, -0.01, duration=60.0, fs=20.0, cutoff=0.5, seed=seed)
    t = np.linspace(sig.time[0], sig.time[-1], (sig.time.size - 1) * refine + 1)
    return t, np.interp(t, sig.time, sig.displacement)


def reversal_bound(x, sticking_stiffness):
    """``k_s`` times the largest step within one sample of a reversal of ``x``."""
    dx = np.diff(x)
    reversals = np.flatnonzero(dx[1:] * dx[:-1] < 0.0) + 1
    steps = np.abs(np.concatenate([[0.0], dx, [0.0]]))
    return sticking_stiffness * max(steps[i - 1 : i + 3].max() for i in reversals)


@pytest.mark.parametrize("seed, refine", [(3, 1), (4, 1), (3, 4)])
def test_native_connector_equals_the_core_law_within_one_step_of_sticking_spring(seed, refine):
    law = ExudynFriction(P)
    t, x = signal(seed, refine)
    F_core = law.simulate(x)
    F = simulate_record(law, t, x, solver="dynamic", compiled=True)
    err = np.abs(F - F_core)
    bound = reversal_bound(x, P.sticking_stiffness) + 1e-6 * P.friction_force + friction_connector.STATIC_OFFSET * P.friction_force
    assert bound < P.friction_force  # tighter than the trivial 2·F_f
    assert err.max() <= bound
    assert err.max() > 1.0  # the native's lag is real (else the bound says nothing)
    assert np.mean(err < 1e-6 * P.friction_force) > 0.6  # slipping and sticking alike elsewhere


def test_native_connector_inside_the_sticking_range_equals_the_core_law_to_round_off():
    law = ExudynFriction(P)
    r = 2.0 * P.friction_force / P.sticking_stiffness
    t = np.linspace(0.0, 20.0, 801)
    x = -0.05 + r * (0.5 - 0.4 * np.cos(2 * np.pi * 0.4 * t))  # up from rest, never back to the start
    F = simulate_record(law, t, x, solver="dynamic", compiled=True)
    assert np.max(np.abs(F - law.simulate(x))) <= 1e-6 * P.friction_force


def test_without_the_static_offset_a_re_sticking_slider_jumps_to_slip_the_other_way(monkeypatch):
    law = ExudynFriction(P)
    t, x = signal(3)
    monkeypatch.setattr(friction_connector, "STATIC_OFFSET", 0.0)
    err = np.abs(simulate_record(law, t, x, solver="dynamic", compiled=True) - law.simulate(x))
    assert err.max() == pytest.approx(2.0 * P.friction_force, rel=1e-6)


def test_the_static_solver_never_slips_the_native_friction():
    """Documented limit (the module notes): with zero velocity the slip force is zero."""
    law = ExudynFriction(P)
    t, x = signal(3)
    F = simulate_record(law, t, x, solver="static", compiled=True)
    f = F - P.stiffness * (x - P.offset)
    assert np.max(np.abs(f)) > 5.0 * P.friction_force


def test_the_spring_reports_the_law_state_and_is_listed():
    from exleaf.exudyn.connector import leaf_springs

    law = ExudynFriction(P)
    t, x = signal(4)
    container = exu.SystemContainer()
    mbs = container.AddSystem()
    spring, _, tau = build_rig(mbs, law, t, x, compiled=True)
    mbs.Assemble()
    ss = exu.SimulationSettings()
    ss.timeIntegration.numberOfSteps = x.size - 1
    ss.timeIntegration.endTime = float(tau[-1])
    ss.timeIntegration.verboseMode = 0
    ss.solution.file.write = False
    mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    assert leaf_springs(mbs) == [spring] and spring.compiled
    assert mbs.GetObject(spring.object)["objectType"] == "ConnectorCoordinateSpringDamperExt"
    state = spring.state(mbs)
    s = law.initial_state(x[0])
    for xi in x:
        _, s = law.force(xi, s)
    assert state[0] == pytest.approx(x[-1], abs=1e-12)
    assert abs(state[1] - s[1]) <= reversal_bound(x, P.sticking_stiffness) + 1e-3


def test_position_markers_are_refused_with_one_line():
    from exleaf.errors import ExleafError
    from exleaf.exudyn.connector import add_leaf_spring

    mbs = exu.SystemContainer().AddSystem()
    nodes = [mbs.AddNode(exu.itemInterface.NodePoint(referenceCoordinates=[0.0, 0.0, float(z)])) for z in (0, 1)]
    markers = [mbs.AddMarker(exu.itemInterface.MarkerNodePosition(nodeNumber=n)) for n in nodes]
    with pytest.raises(ExleafError, match="coordinate markers") as e:
        add_leaf_spring(mbs, ExudynFriction(P), markers=markers, compiled=True)
    assert "\n" not in str(e.value)


def test_bench_has_the_native_friction_row_beside_the_native_spring():
    from exleaf.experiments.bench import run_bench

    report = run_bench(steps=300, variants=["exudyn-friction-native"], repeats=1)
    assert list(report["results"]) == ["native-linear", "exudyn-friction-native"]
    assert report["results"]["exudyn-friction-native"]["ratio_to_native"] > 0


def test_identify_and_simulate_on_the_command_line(tmp_path):
    from exleaf.cli import main

    t = np.arange(241) * 0.2
    x = -0.045 + 0.035 * np.cos(2 * np.pi * t / 24.0)
    pd.DataFrame({"time": t, "displacement": x, "force": ExudynFriction(P).simulate(x)}).to_csv(tmp_path / "rec.csv", index=False)
    model, report = tmp_path / "friction.json", tmp_path / "report.json"
    assert main(["identify", str(tmp_path / "rec.csv"), "--model", "exudyn-friction", "-o", str(model), "--report", str(report), "-q"]) == 0
    d = json.loads(model.read_text())
    assert d["model"] == "exudyn-friction"
    assert d["friction_force"] == pytest.approx(P.friction_force, rel=1e-4)
    assert json.loads(report.read_text())["nrmse"] < 1e-6
    out = tmp_path / "pred.csv"
    assert main(["simulate", str(model), str(tmp_path / "rec.csv"), "-o", str(out)]) == 0
    pred = pd.read_csv(out)
    assert np.allclose(pred["force_predicted"], pred["force"], atol=1e-3 * P.friction_force)
    assert main(["identify", str(tmp_path / "rec.csv"), "--model", "exudyn-friction", "--knots", "4"]) != 0
