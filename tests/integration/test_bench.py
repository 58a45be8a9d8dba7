"""``exleaf bench``: report shape, variant registry, one JSON object on stdout.

Only the shape and the bookkeeping are tested here; speed is measured by running the bench.
"""

import json

import numpy as np
import pytest

pytest.importorskip("exudyn")

from exleaf.cli import main  # noqa: E402
from exleaf.experiments import bench  # noqa: E402

pytestmark = pytest.mark.exudyn

DEFAULT_ROWS = {"native-linear", "epls-elastic-linear", "epls-elastic-nonlinear"}


def test_ratios_order_the_known_costs_and_are_each_variants_cpu_seconds_over_natives():
    """The ratios carry the costs: the Python force function (a Python call per evaluation)
    costs several times the compiled connector, which costs more than Exudyn's native spring;
    each ratio is the variant's CPU seconds over the native spring's of the same report.  (How
    far a ratio moves between runs on a loaded machine is the bench's to show, not a test's.)"""
    steps = 2000
    names = ["epls-elastic-nonlinear", "epls-elastic-nonlinear-python"]
    report = bench.run_bench(steps=steps, repeats=3, variants=names)
    rows = report["results"]
    assert report["steps"] == steps and list(rows) == [bench.NATIVE, *names]
    assert rows[bench.NATIVE]["ratio_to_native"] == 1.0
    compiled, python = (rows[name]["ratio_to_native"] for name in names)
    # margins far beyond the noise of a shared machine (compiled about 2x native, Python 5-15x compiled)
    assert compiled > 1.2 and python > 2.5 * compiled
    native = rows[bench.NATIVE]["seconds"]
    for row in rows.values():
        assert row["steps_per_s"] * row["seconds"] == pytest.approx(steps)
        assert row["ratio_to_native"] * native == pytest.approx(row["seconds"], rel=1e-12)
        assert row["wall_seconds"] > 0  # CPU time counts; wall-clock time is shown


def test_registered_variant_gets_its_own_row():
    calls = []

    def python_linear(mbs, m_axle, m_chassis, x0):
        from exleaf.exudyn.connector import add_leaf_spring
        from exleaf.laws import LinearSpring
        from exleaf.params import LinearParams

        calls.append(x0)
        return add_leaf_spring(mbs, LinearSpring(LinearParams(k=0.9e6)), markers=[m_axle, m_chassis], x0=x0)

    bench.register_variant("test-python-linear", python_linear, default=False)
    try:
        report = bench.run_bench(steps=200, repeats=1, variants=["test-python-linear"])
        assert set(report["results"]) == {"native-linear", "test-python-linear"}
        assert calls and all(x0 < 0 for x0 in calls)  # the leaf starts compressed by the chassis
        assert "test-python-linear" not in bench.run_bench(steps=50, repeats=1)["results"]
    finally:
        bench.VARIANTS.pop("test-python-linear", None)
        bench.OPTIONAL.discard("test-python-linear")
    with pytest.raises(TypeError):
        bench.register_variant("broken", None)


def test_cli_json_is_one_object_on_stdout(capfd):
    assert main(["bench", "--json", "--steps", "200", "--repeats", "1"]) == 0
    out, _ = capfd.readouterr()
    report = json.loads(out)
    assert report["steps"] == 200
    assert DEFAULT_ROWS <= set(report["results"])
    for row in report["results"].values():
        assert {"seconds", "steps_per_s", "ratio_to_native"} <= set(row)


def test_cli_refuses_bad_arguments(capfd):
    assert main(["bench", "--steps", "0"]) == 2
    assert main(["bench", "--variant", "no-such-spring"]) == 2
    assert main(["bench", "--masing"]) == 2  # the Masing kinds are the vehicle bench's
    _, err = capfd.readouterr()
    assert err.count("exleaf: error:") == 3 and "--masing goes with --vehicle" in err


def test_native_friction_row_runs_and_is_a_friction_spring():
    """The ``native-friction`` row (Exudyn's own stick-slip spring, the reference for a
    hysteretic connector without a Python call) is a default row, runs, and its force is the
    spring's plus a friction force within the slip force."""
    import exudyn as exu
    from exudyn import itemInterface as ii

    from exleaf.exudyn.bench_model import QuarterVehicle, build_quarter_vehicle, solve_quarter_vehicle

    assert "native-friction" in bench.VARIANTS and "native-friction" not in bench.OPTIONAL
    report = bench.run_bench(steps=500, repeats=1, variants=["native-friction"])
    row = report["results"]["native-friction"]
    assert row["seconds"] > 0 and row["ratio_to_native"] > 0 and row["newton_per_step"] >= 1
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    spring = build_quarter_vehicle(mbs, bench.VARIANTS["native-friction"], QuarterVehicle(), bench.BENCH_PARAMS["elastic-linear"].k_L)["spring"]
    OV = exu.OutputVariableType
    sensors = [mbs.AddSensor(ii.SensorObject(objectNumber=spring, storeInternal=True, outputVariableType=v)) for v in (OV.Displacement, OV.Force)]
    mbs.Assemble()
    solve_quarter_vehicle(mbs, 20000, 1e-4)
    x, F = (mbs.GetSensorStoredData(s)[:, 1] for s in sensors)
    friction = F - bench.BENCH_PARAMS["elastic-linear"].k_L * x
    assert np.max(np.abs(friction)) <= 1.001 * bench.NATIVE_FRICTION_FORCE
    assert np.ptp(friction) > 1.5 * bench.NATIVE_FRICTION_FORCE  # it slips both ways
