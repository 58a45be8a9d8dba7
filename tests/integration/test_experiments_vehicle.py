"""The vehicle rung (exleaf.experiments.vehicle): the study's run; the campaign stage against it on the ladder's
run (``test_experiments_stages.py``)."""

import json
from dataclasses import replace

import pytest

from exleaf.analysis.metrics import nrmse
from exleaf.descriptions.vehicle import load_vehicle, static_ride, vehicle_laws
from exleaf.errors import ExleafError
from exleaf.experiments import load_record
from exleaf.experiments.vehicle import STAGE_CONFIG, Config, run
from exleaf.experiments.vehicle_springs import SAME_FIT, VEHICLE_SPRINGS, identification_mismatches, identify_vehicle_springs, vehicle_data_file
from exleaf.fit.friction import identify_friction
from exleaf.laws.friction import ExudynFriction
from exleaf.paths import data_dir


def test_a_parameter_file_matches_its_identification_within_the_fit_tolerances():
    fresh = {"k": 1.0e6, "source": "rig", "fit": {"parameters": {"k": {"value": 1.0e6, "std_error": 5.0e3}}, "at_bound": [], "refined": True}}
    near = json.loads(json.dumps(fresh))
    near["k"] *= 1 + 0.1 * SAME_FIT
    near["fit"]["parameters"]["k"]["std_error"] *= 1 + 100 * SAME_FIT
    assert identification_mismatches(near, fresh) == []
    far = json.loads(json.dumps(near))
    far["k"] *= 1 + 10 * SAME_FIT
    far["fit"]["refined"] = False
    assert identification_mismatches(far, fresh) == ["k", "fit.refined"]
    assert identification_mismatches({**fresh, "extra": 1}, fresh) == ["(keys)"]


def test_vehicle_parameter_files_are_the_identification_of_the_springs_rig_records():
    texts = identify_vehicle_springs()
    assert set(texts) == {f"{s}_{k}" for s in VEHICLE_SPRINGS for k in ("epls", "epls_variable", "masing", "hanger_split")}
    for stem, text in texts.items():
        shipped = json.loads(vehicle_data_file(stem).read_text())
        assert identification_mismatches(shipped, json.loads(text)) == [], stem
        assert f"data/rig/{stem.split('_')[0]}_normal_outer.csv" in shipped["source"]
    spec = load_vehicle(data_dir() / "vehicle" / "truck_4x2.json")
    # rear springs are the multi-leaf spring, front springs the parabolic one, stack and parameters alike
    for axle, spring in (("rear", "multileaf"), ("front", "parabolic")):
        mount = spec.axles[axle].spring
        assert mount.stack.name == spring and spring in mount.params.source
        assert mount.geometry.front_share == pytest.approx(json.loads(texts[f"{spring}_hanger_split"])["vertical_share"], rel=SAME_FIT)
        assert "continuous loaded length" in mount.params_variable.source
        # the Masing law: the fixed-length EPLS band, its reversal curve fitted to the outer loop and signal 1
        masing = json.loads(texts[f"{spring}_masing"])
        assert masing["band"] == {k: v for k, v in json.loads(texts[f"{spring}_epls"]).items() if k != "fit"}
        assert f"data/rig/{spring}_normal_signal1.csv" in masing["source"]
        assert replace(mount.masing.band, source="") == replace(mount.params, source="")
        assert mount.masing.reversal_force == pytest.approx(masing["reversal_force"], rel=SAME_FIT)
        assert all(v < 0.05 for v in masing["fit"]["nrmse"])
        # on the rig's random record, fitted to none of them, the Masing law and the data chain's EPLS
        # stay within 1 %, and that EPLS beats the native friction spring identified on the same outer loop
        rnd = load_record(f"{spring}_normal_random")
        x, F = rnd["displacement"].to_numpy(), rnd["force"].to_numpy()
        errors = [nrmse(F, vehicle_laws(spec, kind)[axle].simulate(x)) for kind in ("masing", "epls")]
        assert max(errors) < 0.01, errors
        outer = load_record(f"{spring}_normal_outer")
        friction = ExudynFriction(identify_friction(*(outer[c].to_numpy() for c in ("time", "displacement", "force")))[0])
        assert errors[1] < 0.5 * nrmse(F, friction.simulate(x)), errors
        # both files are the variant the data chain chose on the outer loop (curved envelopes or lines)
        chosen = json.loads(texts[f"{spring}_epls"])["fit"]["variant"]["chosen"]
        assert chosen in mount.params.source and chosen in mount.params_variable.source
        assert (mount.params.envelope is not None) == (mount.params_variable.envelope is not None) == ("curve" in chosen)
        # the continuous-length law fits the record it was identified on better than the fixed one
        fits = [json.loads(texts[f"{spring}_{k}"])["fit"]["nrmse"] for k in ("epls", "epls_variable")]
        assert fits[1] < fits[0]
    for axle, s in static_ride(spec, vehicle_laws(spec, "epls")).items():
        lo, hi = s["working_range"]
        # static loads near the middle of the records' range, leaving room both ways
        assert lo + 0.3 * (hi - lo) < s["static_deflection"] < hi - 0.3 * (hi - lo), axle


def test_compiled_epls_agrees_with_python_epls_and_the_native_friction_spring_drives_the_bump():
    # the stage against the study's path: on the ladder's run (test_experiments_stages.py)
    connectors = ("epls/compiled", "epls/python", "linear/python", "exudyn-friction/compiled")
    result = run(Config(connectors=connectors, roads=STAGE_CONFIG.roads, step_check=False))
    runs = result.metrics["runs"]["bump 10 m/s"]
    compiled, python = runs["epls/compiled"], runs["epls/python"]
    for key in ("a_w", "a_rms", "del_rear_axle_vertical_max", "hanger_vertical_range_max"):
        assert python[key] == pytest.approx(compiled[key], rel=1e-6), key
    # the native friction spring beside the linear baseline: fitted to the same EPLS loop, it drives the bump
    # (Exudyn's own connector) and, on the springs' rig records, the vehicle's EPLS is closer to the leaf stack
    assert 0.5 < runs["exudyn-friction/compiled"]["a_w"] / compiled["a_w"] < 2.0
    for axle in ("front", "rear"):
        assert result.metrics["fitted"][f"friction_{axle}"]["fit_nrmse"] < 0.05
        rig = result.metrics["rig_records"][axle]
        assert set(rig["exudyn-friction"]) == set(rig["linear"]) == {"outer", "signal1", "random"}
        for record, m in rig["epls"].items():
            assert m["nrmse"] < rig["exudyn-friction"][record]["nrmse"] < rig["linear"][record]["nrmse"], (axle, record)


def test_masing_connectors_run_in_the_vehicle_compiled_as_in_python():
    result = run(
        Config(connectors=("epls/compiled", "masing/compiled", "masing/python"), roads=("ISO-B 10 m/s",), step_check=False, band_check=False)
    )
    runs = result.metrics["runs"]["ISO-B 10 m/s"]
    compiled, python, epls = runs["masing/compiled"], runs["masing/python"], runs["epls/compiled"]
    # the two take different Newton iterates (the compiled one renews the Jacobian at its events) within
    # the vehicle's relative tolerance of 1e-6: a few 1e-6 apart here, 2e-9 with a tolerance of 1e-9
    for key in ("a_w", "a_rms", "del_rear_axle_vertical_max", "del_front_axle_vertical_max"):
        assert compiled[key] == pytest.approx(python[key], rel=2e-5), key
        assert abs(python[key] / epls[key] - 1) > 1e-3, key  # the small-cycle shape shows in the ride
    comparison = result.metrics["masing_vs_epls"]["ISO-B 10 m/s"]
    assert comparison["a_w"] == [epls["a_w"], python["a_w"]] and comparison["compiled_vs_python_max_rel"] < 2e-5
    assert list(result.tables["masing_vs_epls"]["road"]) == ["ISO-B 10 m/s"]
    # the seat's horizontal vibration and the vibration total value of every run
    for r in runs.values():
        assert r["a_wx"] > 0 and r["a_wy"] > 0
        assert r["a_v"] == pytest.approx(((1.4 * r["a_wx"]) ** 2 + (1.4 * r["a_wy"]) ** 2 + r["a_w"] ** 2) ** 0.5)
    # leaf stress with the hangers' split and the nip: the rear clamp edge of the multi-leaf spring governs,
    # a nipped leaf above the main leaf, and the nip adds to the load stress there
    st = result.metrics["stress"]["rear"]
    spec = load_vehicle(data_dir() / "vehicle" / "truck_4x2.json")
    assert st["front_share"] == spec.axles["rear"].spring.geometry.front_share
    assert st["peak_where"]["side"] == "rear" and st["peak_where"]["leaf"] > 0
    assert st["peak"] > st["peak_load_only"] > st["peak_pinned"]
    assert st["static_load_only"] > st["static_pinned"]
    for r in runs.values():
        assert r["stress"]["rear"]["max"] > r["stress"]["rear"]["max_load_only"]
    assert set(result.tables["stress_profile"]["axle"]) == {"front", "rear"}


def test_a_masing_connector_needs_its_parameter_file(tmp_path):
    from portable import absolute_spring_paths

    from exleaf.descriptions.suspension import connector_law

    d = json.loads((data_dir() / "vehicle" / "truck_4x2.json").read_text())
    for axle in d["axles"].values():
        absolute_spring_paths(axle["spring"], data_dir() / "vehicle")
    bad = json.loads(json.dumps(d))
    bad["axles"]["rear"]["spring"]["params_masing"] = bad["axles"]["rear"]["spring"]["params"]
    (tmp_path / "bad.json").write_text(json.dumps(bad))
    with pytest.raises(ExleafError, match="Masing parameter file"):
        load_vehicle(tmp_path / "bad.json")
    del d["axles"]["rear"]["spring"]["params_masing"]
    (tmp_path / "none.json").write_text(json.dumps(d))
    spec = load_vehicle(tmp_path / "none.json")
    assert spec.axles["front"].spring.masing is not None
    with pytest.raises(ExleafError, match="spring.params_masing"):
        connector_law(spec.axles["rear"].spring, "masing")


def test_bad_cases_are_clear_errors():
    with pytest.raises(ExleafError, match="unknown road"):
        Config(roads=("moon 3 m/s",))
    with pytest.raises(ExleafError, match="step-size check"):
        Config(roads=("bump 10 m/s",))


@pytest.mark.parametrize("repeats", [0, 1.5, True])
def test_vehicle_bench_refuses_a_bad_number_of_rounds(repeats):
    from exleaf.experiments.vehicle import vehicle_bench

    with pytest.raises(ExleafError, match="repeats"):
        vehicle_bench(repeats=repeats)


@pytest.mark.slow
def test_vehicle_bench_times_every_kind_on_one_road():
    from exleaf.experiments.vehicle import BENCH_KINDS, vehicle_bench

    report = vehicle_bench(duration=2.0, repeats=2, masing=True)
    assert report["simulated_seconds"] == 2.0
    assert set(report["results"]) == set(BENCH_KINDS) | {"masing", "masing-python"}
    assert report["repeats"] == 2
    rows = report["results"]
    for kind, r in rows.items():
        assert set(r) == {"cpu_seconds", "wall_seconds", "real_time_factor"}, kind
        assert r["real_time_factor"] == pytest.approx(2.0 / r["wall_seconds"])
    # the compiled connector costs less than the continuous-length law's Python force function
    assert rows["epls"]["cpu_seconds"] < rows["epls-continuous"]["cpu_seconds"]
    assert rows["masing"]["cpu_seconds"] < rows["masing-python"]["cpu_seconds"]
