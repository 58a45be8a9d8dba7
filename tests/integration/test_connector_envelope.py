"""Curved envelopes, the exponential transition and lift-off in the Exudyn connectors and the
command line (issue 12): Python and compiled connector equal the core law."""

import json
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from exleaf.analysis.signals import piecewise_linear, random_signal
from exleaf.cli import main
from exleaf.descriptions import suspension as sdesc
from exleaf.descriptions import vehicle as vdesc
from exleaf.envelope import Envelope
from exleaf.experiments import spring_only
from exleaf.laws import EPLS
from exleaf.params import EPLSParams, Layout, load_params
from exleaf.paths import data_dir

exu = pytest.importorskip("exudyn")

from portable import absolute_spring_paths
from rejection import law_state_after, solve_disturbed
from stage_specs import stage_spec

from exleaf.exudyn import suspension as exs  # noqa: E402
from exleaf.exudyn import vehicle as veh  # noqa: E402
from exleaf.exudyn.rig import simulate_record  # noqa: E402

pytestmark = pytest.mark.exudyn

#: A progressive envelope: 5 knots, stiffening by about 40 % towards -120 mm.
ENVELOPE = {
    "loading": {"displacement": [-0.12, -0.09, -0.06, -0.04, -0.02], "force": [-1.30e5, -9.0e4, -5.4e4, -3.4e4, -1.6e4]},
    "unloading": {"displacement": [-0.12, -0.08, -0.05, -0.02], "force": [-1.10e5, -6.6e4, -3.8e4, -1.3e4]},
}
KINDS = {
    "linear": dict(model="elastic-linear"),
    "ramp": dict(model="elastic-nonlinear", yield_fraction=0.86),
    "exponential": dict(model="elastic-nonlinear", yield_fraction=0.86, transition="exponential", transition_length=0.003),
    "ramp-lift-off": dict(model="elastic-nonlinear", yield_fraction=0.86, lift_off=True),
    "linear-lift-off": dict(model="elastic-linear", lift_off=True),
    "seed-lines-ramp": dict(model="elastic-nonlinear", yield_fraction=0.86, k_L=1.0e6, k_UL=0.8e6),
    "seed-lines-linear": dict(model="elastic-linear", k_L=1.0e6, k_UL=0.8e6),
}


def curved(kind):
    """The law of ``kind``: curved envelopes, or the seed's lines (through x = 0 all the same)."""
    envelope = None if "k_L" in KINDS[kind] else Envelope.from_dict(ENVELOPE)
    return EPLSParams(k=2.6e6, envelope=envelope, **KINDS[kind])


def zero_crossing_path():
    """Turning points inside the band, across every knot and through x = 0 into tension."""
    return piecewise_linear([0.0, -0.11, -0.05, -0.13, 0.015, -0.07, -0.035, -0.1, 0.01, -0.06], fs=20.0, rate=0.01)


@pytest.mark.parametrize("compiled", [False, True], ids=["python", "compiled"])
@pytest.mark.parametrize("kind", list(KINDS))
def test_connector_equals_core_on_the_prescribed_motion_rig(kind, compiled):
    law = EPLS(curved(kind))
    sig = zero_crossing_path()
    F_core = law.simulate(sig.displacement, sig.time)
    for solver in ("static", "dynamic"):
        F = simulate_record(law, sig.time, sig.displacement, solver=solver, compiled=compiled)
        assert np.max(np.abs(F - F_core)) <= 1e-9 * np.max(np.abs(F_core)), solver
    if law.params.lift_off:
        assert np.all(F[sig.displacement > 0] == 0.0)


@pytest.mark.parametrize("compiled", [False, True], ids=["python", "compiled"])
@pytest.mark.parametrize("kind", ["exponential", "ramp-lift-off", "seed-lines-ramp"])
def test_rejections_and_repeated_iterations_keep_the_curved_history(kind, compiled):
    law = EPLS(curved(kind))
    sig = random_signal(-0.12, 0.01, duration=30.0, fs=5.0, cutoff=0.4, seed=11)
    run = solve_disturbed(law, sig, compiled)
    spring, mbs, x, F, count = run.spring, run.mbs, run.x, run.F, run.count
    assert count["repeats"] > 20 and count["rejections"] > 5
    assert np.any(x > 0)
    F_core = law.simulate(x)  # the law on the accepted step-end deflections
    assert np.max(np.abs(F - F_core)) <= 1e-9 * np.max(np.abs(F_core))
    np.testing.assert_allclose(spring.state(mbs), law_state_after(law, x), rtol=1e-9, atol=1e-12)


def test_curved_parameter_file_runs_through_exleaf_simulate_on_both_engines(tmp_path):
    params = tmp_path / "curved.json"
    params.write_text(
        json.dumps(
            {
                "model": "elastic-nonlinear",
                "k": 2.6e6,
                "yield_fraction": 0.86,
                "envelope": ENVELOPE,
                "transition": "exponential",
                "transition_length": 0.003,
                "lift_off": True,
            }
        )
    )
    sig = zero_crossing_path()
    record = tmp_path / "input.csv"
    pd.DataFrame({"time": sig.time, "displacement": sig.displacement}).to_csv(record, index=False)
    forces = {}
    for engine in ("core", "exudyn"):
        out = tmp_path / f"{engine}.csv"
        assert main(["simulate", str(params), str(record), "-o", str(out), "--engine", engine]) == 0
        forces[engine] = pd.read_csv(out)["force_predicted"].to_numpy()
    F_ref = EPLS(replace(curved("exponential"), lift_off=True)).simulate(sig.displacement)
    np.testing.assert_allclose(forces["core"], F_ref, rtol=1e-9, atol=1e-6)  # CSV precision
    assert np.max(np.abs(forces["exudyn"] - forces["core"])) <= 1e-9 * np.max(np.abs(forces["core"]))
    # and at another layout the curves' forces scale by Eq. 3.8
    out = tmp_path / "moved.csv"
    assert main(["simulate", str(params), str(record), "-o", str(out), "--layout", "0.43,0.398"]) == 0
    moved = pd.read_csv(out)["force_predicted"].to_numpy()
    ratio = curved("exponential").with_layout(Layout(0.43, 0.398)).k / 2.6e6
    np.testing.assert_allclose(moved, forces["core"] * ratio, rtol=1e-9, atol=1e-6)


# -- every builder that takes a parameter file takes curves ----------------------------------


def curved_params_file(folder, base_file, stiffening=0.35, **extra):
    """A curved copy of a shipped parameter file: envelopes through the same deflection range
    whose slopes grow by ``stiffening`` towards -120 mm (k raised to stay the steepest)."""
    base = json.loads(base_file.read_text())
    x = np.array([-0.12, -0.08, -0.04, -0.02])

    def curve(slope):
        return {"displacement": x.tolist(), "force": (slope * x * (1 + stiffening * np.abs(x) / 0.12)).tolist()}

    d = {key: base[key] for key in ("model", "yield_fraction", "layout", "source") if key in base}
    secant = load_params(base_file)  # the shipped file's stiffnesses (its envelopes' secants if curved)
    d.update(k=2.0 * base["k"], envelope={"loading": curve(secant.k_L), "unloading": curve(secant.k_UL)}, **extra)
    path = folder / f"curved_{base_file.name}"
    path.write_text(json.dumps(d))
    return path


def test_spring_only_stage_takes_a_curved_parameter_file(tmp_path):
    params = load_params(curved_params_file(tmp_path, data_dir() / "params/multileaf_epls.json", transition="exponential", transition_length=0.004))
    out = {}
    for engine in ("core", "exudyn"):
        spec = stage_spec("spring-only", {"engine": engine, "solver": "static"}, "multileaf", "normal", "signal1", params)
        out[engine] = spring_only.stage(spec)["metrics"]
    assert np.isfinite(out["core"]["nrmse"]) and out["core"]["nrmse"] > 0
    assert out["exudyn"]["nrmse"] == pytest.approx(out["core"]["nrmse"], rel=1e-9)


def test_suspension_and_vehicle_builders_take_a_curved_parameter_file(tmp_path):
    # the suspension rig: the seat force is the curved law on the prescribed deflection
    sus_file = data_dir() / "suspension" / "multileaf_rig.json"
    d = json.loads(sus_file.read_text())
    d["spring"]["params"] = str(curved_params_file(tmp_path, sus_file.parent / d["spring"]["params"]))
    absolute_spring_paths(d["spring"], sus_file.parent)
    (tmp_path / "suspension.json").write_text(json.dumps(d))
    spec = sdesc.load_suspension(tmp_path / "suspension.json")
    assert spec.spring.params.envelope is not None
    t = np.linspace(0.0, 4.0, 81)
    x = -0.06 + 0.04 * np.cos(2 * np.pi * t / 2.0)
    for kind in ("epls", "epls_variable"):
        law = sdesc.connector_law(spec.spring, kind)
        F = law.simulate(x, t)
        for compiled in (False, True) if kind == "epls" else (False,):
            df, _ = exs.simulate_suspension(spec, law, t, x, compiled=compiled)
            assert np.max(np.abs(df.seat_force - F)) <= 1e-8 * np.ptp(F), (kind, compiled)
    # the vehicle: both springs curved, static equilibrium by the lever rule, compiled = Python
    veh_file = data_dir() / "vehicle" / "truck_4x2.json"
    d = json.loads(veh_file.read_text())
    for axle in d["axles"].values():
        sp = axle["spring"]
        sp["params"] = str(curved_params_file(tmp_path, veh_file.parent / sp["params"]))
        absolute_spring_paths(sp, veh_file.parent)
    (tmp_path / "vehicle.json").write_text(json.dumps(d))
    vspec = vdesc.load_vehicle(tmp_path / "vehicle.json")
    drive = vdesc.flat_drive(0.5)
    runs = [veh.simulate_vehicle(vspec, vdesc.vehicle_laws(vspec, "epls"), drive, compiled=c)[0] for c in (False, True)]
    share = 0.5 * vspec.chassis.mass * 9.81 * vspec.cg_from_front / vspec.wheelbase
    assert np.allclose(-runs[1].rear_left_force, share, rtol=1e-6)
    assert np.max(np.abs(runs[0].rear_left_force - runs[1].rear_left_force)) <= 1e-6 * share
