"""Continuous loaded length as a model kind: parameter files, `exleaf simulate`, the compiled connector, the vehicle."""

from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from exleaf.cli import main
from exleaf.descriptions.vehicle import load_vehicle, vehicle_laws
from exleaf.experiments import layouts
from exleaf.experiments.vehicle import roads
from exleaf.exudyn.rig import simulate_record
from exleaf.exudyn.vehicle import simulate_vehicle
from exleaf.geometry.layout_law import LayoutLaw
from exleaf.io import read_record
from exleaf.laws import make_law
from exleaf.params import load_params
from exleaf.paths import data_dir

TRUCK_REAR = data_dir() / "params" / "multileaf_epls_variable.json"


def simulate_cli(tmp_path, params_path, record, *extra):
    out = tmp_path / "out.csv"
    assert main(["simulate", str(params_path), str(record), "-o", str(out), *extra]) == 0
    return pd.read_csv(out)["force_predicted"].to_numpy()


def test_exleaf_simulate_of_the_trucks_parameter_file_is_the_vehicle_studys_law(tmp_path):
    record = data_dir() / "rig" / "multileaf_normal_outer.csv"
    x = read_record(record)["displacement"].to_numpy()
    study_law = vehicle_laws(load_vehicle(data_dir() / "vehicle" / "truck_4x2.json"), "epls_variable")["rear"]
    expected = study_law.simulate(x)
    F = simulate_cli(tmp_path, TRUCK_REAR, record)
    assert np.max(np.abs(F - expected)) <= 1e-9 * np.ptp(expected)
    # and it is not its parameters' fixed-length law: the curved hangers' xi = s(x) x stiffens it
    fixed = make_law(replace(load_params(TRUCK_REAR), continuous_length=None)).simulate(x)
    assert np.max(np.abs(F - fixed)) > 0.01 * np.ptp(expected)


@pytest.mark.slow
def test_study_02_parameter_file_carries_its_law_and_hangers_to_another_layout(tmp_path):
    config = layouts.Config(cases=(("multileaf", ("elastic-linear",)),), layouts=("min", "normal"))
    result = layouts.run(config)
    name = "params_multileaf_elastic-linear_continuous.json"
    path = tmp_path / name
    path.write_text(result.texts[name])
    # the file holds the continuous-length law with the smallest worst NRMSE
    key = layouts.key(f"elastic-linear + {layouts.CONTINUOUS}", load_params(path).layout_law.kind)
    worst = {k: max(v["nrmse"] for v in m.values()) for k, m in result.metrics["multileaf"].items() if layouts.CONTINUOUS in k}
    assert worst[key] == min(worst.values())
    # at fixed length, the hanger contacts' spacing at the working deflection carries the law better
    # to the short layout than the pins' spacing at zero load
    m = result.metrics["multileaf"]
    assert (
        m[layouts.key(f"elastic-linear {layouts.WORKING}", "effective-length")]["min"]["nrmse"]
        < m[layouts.key("elastic-linear", "effective-length")]["min"]["nrmse"]
    )
    expected = result.curves[("multileaf", "min")]["predicted"][key]
    F = simulate_cli(tmp_path, path, data_dir() / "rig" / "multileaf_min_outer.csv", "--layout", "0.43,0.398")
    assert np.max(np.abs(F - expected)) <= 1e-9 * np.ptp(expected)


@pytest.mark.parametrize("solver", ["static", "dynamic"])
@pytest.mark.parametrize("law_kind", ["eq3.8", "effective-length"])
def test_compiled_continuous_connector_gives_the_laws_forces(solver, law_kind):
    p = load_params(TRUCK_REAR)
    if law_kind == "effective-length":
        p = p.__class__(**{**p.__dict__, "layout_law": LayoutLaw("effective-length", clamp_length=0.1)})
    law = make_law(p)
    df = read_record(data_dir() / "rig" / "multileaf_min_outer.csv")
    t, x = df["time"].to_numpy()[::4], df["displacement"].to_numpy()[::4]
    expected = law.simulate(x)
    F = simulate_record(law, t, x, solver=solver, compiled=True)
    assert np.max(np.abs(F - expected)) <= 1e-9 * np.ptp(expected)


def test_compiled_continuous_spring_reports_the_laws_state_after_a_record():
    # the compiled spring's committed history lives in what it published, not in its data node
    import exudyn as exu

    from exleaf.exudyn.rig import build_rig

    law = make_law(load_params(TRUCK_REAR))
    df = read_record(data_dir() / "rig" / "multileaf_min_outer.csv")
    t, x = df["time"].to_numpy()[::4], df["displacement"].to_numpy()[::4]
    mbs = exu.SystemContainer().AddSystem()
    spring, _, tau = build_rig(mbs, law, t, x, compiled=True)
    mbs.Assemble()
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.timeIntegration.numberOfSteps = len(t) - 1
    ss.timeIntegration.endTime = float(tau[-1])
    ss.timeIntegration.verboseMode = 0
    ss.timeIntegration.newton.relativeTolerance = 1e-10
    mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    s = law.initial_state(x[0])
    for xi in x[1:]:
        _, s = law.force(xi, s)
    assert s[2] != law.initial_state(x[0])[2]  # the record turned: a branch of its own
    np.testing.assert_allclose(spring.state(mbs), s, rtol=1e-9, atol=1e-12)


def test_compiled_continuous_connector_refuses_a_deflection_outside_its_fit():
    law = make_law(load_params(TRUCK_REAR))
    x = np.linspace(0.0, -0.3, 31)
    # raised in the post-step function: Exudyn passes it on inside its own error
    with pytest.raises(Exception, match="outside -0.25 .. 0.1 m"):
        simulate_record(law, np.linspace(0.0, 3.0, 31), x, compiled=True)


@pytest.mark.slow
def test_vehicle_with_compiled_continuous_springs_matches_the_python_connector():
    spec = load_vehicle(data_dir() / "vehicle" / "truck_4x2.json")
    laws = vehicle_laws(spec, "epls_variable")
    drive = roads()["bump 10 m/s"]
    compiled, info_c = simulate_vehicle(spec, laws, drive, compiled=True)
    python, info_p = simulate_vehicle(spec, laws, drive, compiled=False)
    # to the order of Newton's relative tolerance 1e-6: the small-angle truck is linear, so Newton
    # mostly stops after one iteration just inside it (measured, of their ranges: forces 1.6e-6 and
    # 2.9e-6, the seat acceleration 1.6e-6; fixed-length EPLS compiled vs Python 1.2-2.4e-6)
    for column, tolerance in (("seat_acceleration", 1e-5), ("rear_left_force", 1e-5), ("front_right_force", 1e-5)):
        scale = np.ptp(python[column])
        assert np.max(np.abs(compiled[column] - python[column])) <= tolerance * scale
    assert info_c["cpu_time_s"] < info_p["cpu_time_s"]
