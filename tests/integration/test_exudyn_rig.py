"""The spring-only Exudyn rig against the core laws (issue 3, must-show items 1 and 2)."""

import json

import numpy as np
import pytest

from exleaf.analysis.signals import outer_loop, random_signal, signal1
from exleaf.errors import ExleafError
from exleaf.laws import EPLS, LinearSpring
from exleaf.params import EPLSParams, LinearParams, params_to_json

rig = pytest.importorskip("exleaf.exudyn.rig")

pytestmark = pytest.mark.exudyn

MODELS = ("elastic-linear", "elastic-nonlinear")


def heavy_spring(model):
    return EPLSParams(model, k=2.4e6, k_L=0.9e6, k_UL=0.75e6, yield_fraction=0.87)


def records():
    # static loads x amplitudes (minor loops inside the band) and band-limited random input
    yield signal1([-0.07, -0.04], [0.004, 0.012], period=10.0, cycles=1, fs=10.0)
    yield random_signal(-0.08, -0.005, duration=60.0, fs=10.0, cutoff=0.4, seed=3)


@pytest.mark.parametrize("compiled", [False, True], ids=["python", "compiled"])
@pytest.mark.parametrize("solver", rig.SOLVERS)
@pytest.mark.parametrize("model", MODELS)
def test_rig_force_equals_core_law(model, solver, compiled):
    law = EPLS(heavy_spring(model))
    for sig in records():
        F_core = law.simulate(sig.displacement, sig.time)
        F_rig = rig.simulate_record(law, sig.time, sig.displacement, solver=solver, compiled=compiled)
        assert F_rig.shape == F_core.shape
        assert np.max(np.abs(F_rig - F_core)) <= 1e-6 * np.max(np.abs(F_core))


@pytest.mark.parametrize("solver", rig.SOLVERS)
def test_rate_dependent_law_sees_record_times(solver):
    # A damped linear spring keeps (x_prev, t_prev) in its state: its force depends on t.
    # Uneven sampling makes the rig run an even solver clock that maps back to record times.
    law = LinearSpring(LinearParams(k=1.0e5, c=4.0e3))
    sig = random_signal(-0.05, 0.0, duration=20.0, fs=10.0, cutoff=0.5, seed=1)
    t = sig.time + 0.03 * np.sin(sig.time)  # uneven, still increasing
    F_core = law.simulate(sig.displacement, t)
    F_rig = rig.simulate_record(law, t, sig.displacement, solver=solver)
    assert np.max(np.abs(F_rig - F_core)) <= 1e-6 * np.max(np.abs(F_core))


@pytest.mark.parametrize("compiled", [False, True], ids=["python", "compiled"])
@pytest.mark.parametrize("model", MODELS)
def test_dynamic_loop_same_at_two_step_sizes(model, compiled):
    law = EPLS(heavy_spring(model))
    coarse = outer_loop(-0.09, -0.01, period=4.0, cycles=2, fs=25.0)
    fine = outer_loop(-0.09, -0.01, period=4.0, cycles=2, fs=100.0)
    F_coarse = rig.simulate_record(law, coarse.time, coarse.displacement, solver="dynamic", compiled=compiled)
    F_fine = rig.simulate_record(law, fine.time, fine.displacement, solver="dynamic", compiled=compiled)
    np.testing.assert_allclose(fine.displacement[::4], coarse.displacement, atol=1e-15)
    # rate independence: the same points of the loop at both step sizes, so loop area is the same
    assert np.max(np.abs(F_fine[::4] - F_coarse)) <= 1e-9 * np.max(np.abs(F_coarse))
    # Trapezoids on 100 and 400 samples a cycle cut the loop's corners by O(h^2): measured, the
    # coarse area lies 0.09 % below the fine one and the fine one 0.006 % below the core law's on
    # 4000 samples a cycle (no Exudyn), so 0.3 % and 0.03 % leave margin and still catch a lost loop.
    dense = outer_loop(-0.09, -0.01, period=4.0, cycles=2, fs=1000.0)
    F_dense = EPLS(heavy_spring(model)).simulate(dense.displacement, dense.time)
    area_coarse, area_fine, area_dense = (abs(np.trapezoid(F, s.displacement)) for F, s in ((F_coarse, coarse), (F_fine, fine), (F_dense, dense)))
    assert area_coarse == pytest.approx(area_fine, rel=3e-3)
    assert area_fine == pytest.approx(area_dense, rel=3e-4)
    assert area_coarse < area_fine < area_dense


def test_rig_refuses_bad_use():
    law = EPLS(heavy_spring("elastic-linear"))
    sig = outer_loop(-0.05, -0.01, fs=5.0, cycles=1)
    with pytest.raises(ExleafError, match="unknown solver"):
        rig.simulate_record(law, sig.time, sig.displacement, solver="explicit")
    with pytest.raises(TypeError, match="force law"):
        rig.simulate_record(object(), sig.time, sig.displacement)
    with pytest.raises(ExleafError, match="increase"):
        rig.simulate_record(law, sig.time[::-1], sig.displacement)
    with pytest.raises(ExleafError, match="option"):
        rig.simulate_record(law, sig.time, sig.displacement, tolerance=1.0)


def test_cli_simulate_exudyn_engine_matches_core(tmp_path):
    from exleaf.cli import main
    from exleaf.io import read_record

    params = heavy_spring("elastic-nonlinear")
    model = tmp_path / "spring.json"
    model.write_text(params_to_json(params))
    sig = signal1([-0.06], [0.01], period=10.0, cycles=1, fs=5.0)
    rec = tmp_path / "in.csv"
    rec.write_text("time,displacement\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(sig.time, sig.displacement)))
    out = {}
    for engine in ("core", "exudyn"):
        out[engine] = tmp_path / f"{engine}.csv"
        assert main(["simulate", str(model), str(rec), "-o", str(out[engine]), "--engine", engine]) == 0
    F = {e: read_record(p, columns=("time", "displacement", "force_predicted"))["force_predicted"].to_numpy() for e, p in out.items()}
    assert np.max(np.abs(F["exudyn"] - F["core"])) <= 1e-6 * np.max(np.abs(F["core"]))
    json.loads(model.read_text())  # the model file stays as written
