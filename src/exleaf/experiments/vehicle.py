"""Vehicle rung: a truck-like vehicle on four leaf springs; connector kinds on ride, loads and cost.

A 3D truck-like vehicle (chassis, two solid axles, four leaf springs on hangers, enveloping
tyres with lift-off) is driven over ISO 8608 roads, a bump and a pothole.  How much do the
connector kinds differ in chassis acceleration (rms, ISO 2631-1 Wk-weighted), hanger force
ranges, damage-equivalent loads and leaf stress; does the vehicle run at >= 200x real time with
compiled EPLS connectors (>= 50x with continuous loaded length)?  Study 06.

- The vehicle's spring files come from the springs' rig records
  (:mod:`exleaf.experiments.vehicle_springs`, re-exported here: :func:`identify_vehicle_springs`).
- :func:`run` builds each connector kind's laws (:func:`build_laws`: EPLS and the Masing law
  (:mod:`exleaf.laws.masing`: an extended Masing law bounded by EPLS's band, the stack's small
  cycles) from the data files, the linear spring-damper, Exudyn's native friction spring and a
  gray-box network fitted to each spring's EPLS outer loop), drives every road with each and
  measures the runs (:func:`run_metrics`; leaf stresses by :mod:`exleaf.experiments.vehicle_stress`;
  each spring's laws on its rig records: :mod:`exleaf.experiments.vehicle_baselines`); with
  ``band_check`` it also drives the random roads as the first version of the study did (cut at
  1 m, point-contact tyres); :func:`masing_vs_epls` compares the Masing law with the EPLS whose
  band it shares.  The page's tables: :mod:`exleaf.experiments.vehicle_tables` and
  :mod:`exleaf.experiments.vehicle_stress`.
- :func:`vehicle_bench` is ``exleaf bench --vehicle``; :func:`stage` is the campaign's small
  case: the bump with compiled EPLS and the linear baseline.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..analysis import ride, road
from ..analysis.signals import outer_loop, random_signal
from ..descriptions.suspension import connector_law, static_deflection
from ..descriptions.vehicle import AXLES, Drive, load_vehicle, static_ride, vehicle_laws
from ..descriptions.vehicle_small_angle import linear_stiffness, modes, small_angle_model
from ..errors import ExleafError
from ..exudyn.vehicle import simulate_vehicle
from ..fit.linear import fit_linear_spring_damper
from ..laws.kinds import VEHICLE_CONNECTORS, ConnectorKind
from ..paths import data_dir
from ..validate import number
from . import Result, stage_result
from .baselines import FRICTION, fit_native_friction
from .run_spec import decimate
from .suspension.connectors import train_turning_point_network
from .vehicle_baselines import rig_record_metrics, rig_record_table_rows
from .vehicle_springs import parameter_files
from .vehicle_stress import limits_table, redesign_table, run_stress, spring_stress_points, stress_metrics, stress_profile, stress_table
from .vehicle_tables import band_table, comparison_table, masing_table, static_table
from .vehicle_verdicts import COMPARED_METRICS, compiled_vs_python

#: Connector keys ``<kind>/<compiled|python>`` in the order they run.
CONNECTORS = tuple(kind.value for kind in VEHICLE_CONNECTORS)
#: ... of Exudyn's native friction spring.
FRICTION_KEY = ConnectorKind.EXUDYN_FRICTION_COMPILED.value
#: Wavelength band of the random roads [cycles/m]: the whole ISO 8608 band; the tyres envelop
#: the short waves (:func:`exleaf.analysis.road.enveloped`).
BAND = road.ISO_BAND
#: The band of the first vehicle study (wavelengths under 1 m cut, point-contact tyres), run
#: beside the whole band with compiled EPLS to show what the cut left out.
BAND_CUT = (0.011, 1.0)
#: Wöhler exponent of the damage-equivalent loads.
WOHLER = 5.0
#: Real-time factor targets of the compiled EPLS connectors on 20 s of class B road at 20 m/s
#: (fixed and continuous length; ``docs/model_decisions.md``, validation targets).
RTF_TARGETS = {"epls/compiled": 200.0, "epls_variable/compiled": 50.0}
RTF_ROAD = "ISO-B 20 m/s"
#: Road of the step-size check (compiled EPLS at h and h / 2).
STEP_CHECK_ROAD = "ISO-C 20 m/s"


def roads(band=BAND, tyre_enveloping: bool = True) -> dict:
    """{name: Drive}: ISO 8608 classes A-C at 10 and 20 m/s (20 s each, wavelengths in
    ``band`` [cycles/m]), a bump, a pothole; tyres enveloping or in point contact."""
    out = {}
    for i, cls in enumerate("ABC"):
        left = road.iso8608_profile(cls, 450.0, 0.05, band=band, seed=10 + i, lead_in=5.0)
        right = road.iso8608_profile(cls, 450.0, 0.05, band=band, seed=20 + i, lead_in=5.0)
        for v in (10.0, 20.0):
            out[f"ISO-{cls} {v:g} m/s"] = Drive(left, right, v, 20.0, f"ISO 8608 class {cls}", tyre_enveloping)
    b = road.bump(0.05, 0.5, start=15.0, total=60.0)
    out["bump 10 m/s"] = Drive(b, b, 10.0, 4.0, b.name)
    hole = road.pothole(0.06, 0.8, edge=0.1, start=20.0, total=80.0)
    flat = road.RoadProfile(np.array([0.0, 1e4]), np.zeros(2), "flat")
    out["pothole 15 m/s"] = Drive(hole, flat, 15.0, 4.0, hole.name + " (left track)")
    return out


#: Names of the drives of :func:`roads`.
ROADS = tuple(roads())


@dataclass(frozen=True)
class Config:
    """The vehicle rung's case (defaults: study 06).

    Attributes
    ----------
    vehicle : str
        Vehicle file, relative to ``data/``.
    connectors : tuple of str
        Connector keys (a subset of :data:`CONNECTORS`).
    roads : tuple of str
        Drives of :func:`roads` to run.
    step_size : float
        Solver step [s].
    step_check : bool
        Also run :data:`STEP_CHECK_ROAD` with compiled EPLS at half the step.
    band_check : bool
        Also run the random roads of ``roads`` cut at :data:`BAND_CUT` with point-contact
        tyres, with compiled EPLS (the first vehicle study's road input).
    """

    vehicle: str = "vehicle/truck_4x2.json"
    connectors: tuple = CONNECTORS
    roads: tuple = ROADS
    step_size: float = 5e-3
    step_check: bool = True
    band_check: bool = True

    def __post_init__(self):
        bad = [k for k in self.connectors if k not in CONNECTORS]
        if bad or not self.connectors:
            raise ExleafError(f"unknown connector(s) {bad or '(none given)'}; known: {', '.join(CONNECTORS)}")
        bad = [r for r in self.roads if r not in ROADS]
        if bad or not self.roads:
            raise ExleafError(f"unknown road(s) {bad or '(none given)'}; known: {', '.join(ROADS)}")
        if self.step_check and not (STEP_CHECK_ROAD in self.roads and "epls/compiled" in self.connectors):
            raise ExleafError(f"the step-size check needs the road {STEP_CHECK_ROAD!r} and epls/compiled")
        if self.band_check and "epls/compiled" not in self.connectors:
            raise ExleafError("the band check compares with epls/compiled: add it or set band_check=False")


def spring_outer_loop(law, spec, axle, period):
    """``(t, x, F)``: the spring's outer loop from 0.1 to 2.5 times its static deflection under
    the axle load, 2 cycles of ``period`` [s], run by ``law``."""
    x0 = static_deflection(law, -0.5 * spec.axle_load(axle))
    sig = outer_loop(2.5 * x0, 0.1 * x0, period=period, cycles=2, fs=200.0 / period)
    return sig.time, sig.displacement, law.simulate(sig.displacement, sig.time)


def build_laws(spec, connectors=CONNECTORS):
    """``({connector key: {"front": law, "rear": law}}, notes, fitted)``.

    EPLS (fixed and continuous loaded length) come from the vehicle file; the linear baseline
    is fitted on each spring's EPLS outer loop at 1.5 Hz (the body-bounce range), and on the same
    loop Exudyn's native friction spring is identified (:func:`exleaf.fit.friction.identify_friction`;
    it runs as Exudyn's own connector); the network
    is a rate-independent 3-15-1 trained on that loop and an EPLS random record over the same
    range (gray-box, seed §5: no measured loop of these springs exists, and an outer loop alone
    teaches no minor loops).  ``fitted``: the linear k, c, the friction spring's parameters and fit NRMSE and the network's fit NRMSE per axle.
    """
    laws, notes, fitted = {}, {}, {}
    for key in connectors:
        kind, how = key.split("/")
        if kind in ("epls", "epls_variable", "masing"):
            laws[key] = vehicle_laws(spec, kind)
    epls_laws = laws.get("epls/python") or vehicle_laws(spec, "epls")
    lin, net, friction = {}, {}, {}
    for axle in AXLES:
        epls = epls_laws[axle]
        t, x, F = spring_outer_loop(epls, spec, axle, period=1 / 1.5)
        if "linear/python" in connectors:
            p = fit_linear_spring_damper(
                t, x, F, spec.axles[axle].spring.layout, "least squares on the spring's EPLS outer loop at 1.5 Hz (study 06)"
            )
            lin[axle] = connector_law(spec.axles[axle].spring, "linear", p)
            fitted[f"linear_{axle}"] = {"k": p.k, "c": p.c}
        if FRICTION_KEY in connectors:
            _, p, fit = fit_native_friction(t, x, F, "exleaf.fit.friction on the spring's EPLS outer loop at 1.5 Hz (study 06)")
            friction[axle] = connector_law(spec.axles[axle].spring, FRICTION, p)
            fitted[f"friction_{axle}"] = {**p.to_dict(), "fit_nrmse": fit}
        if any(key.startswith("network/") for key in connectors):
            try:
                rnd = random_signal(x.min(), x.max(), duration=60.0, fs=50.0, cutoff=2.0, seed=7)
                F_rnd = epls.simulate(rnd.displacement, rnd.time)
                net[axle], rep = train_turning_point_network(
                    [(t, x, F, f"epls_outer_{axle}"), (rnd.time, rnd.displacement, F_rnd, f"epls_random_{axle}")], restarts=2, max_samples=2000
                )
                fitted[f"network_{axle}_fit_nrmse"] = rep["fit_nrmse"]
            except Exception as e:  # optional connector: record why it is missing
                notes["network"] = f"not trained: {e}"
    if lin:
        laws["linear/python"] = lin
    if friction:
        laws[FRICTION_KEY] = friction
    if len(net) == len(AXLES):
        laws.update({key: net for key in connectors if key.startswith("network/")})
    return laws, notes, fitted


def run_metrics(df, info, spec=None, points=None) -> dict:
    """Ride and load metrics of one run: seat-point vertical acceleration rms and Wk-weighted rms
    ``a_w`` [m/s²], the Wd-weighted longitudinal and lateral ones ``a_wx``, ``a_wy`` and the
    vibration total values ``a_v`` (seat surface, health factors 1.4, 1.4, 1) and
    ``a_v_comfort`` (comfort factors 1, 1, 1) of :func:`exleaf.analysis.ride.seat_vibration`,
    hanger vertical force ranges and damage-equivalent loads [N], lift-off [s], cost,
    and with ``spec`` and ``points``
    (:func:`exleaf.experiments.vehicle_stress.spring_stress_points`) the leaf stresses (``stress``:
    :func:`exleaf.experiments.vehicle_stress.run_stress`)."""
    fs = 1.0 / (df["time"].iloc[1] - df["time"].iloc[0])
    a = df["seat_acceleration"].to_numpy()
    seat = ride.seat_vibration(df["seat_acceleration_x"].to_numpy(), df["seat_acceleration_y"].to_numpy(), a, fs)
    m = {
        "a_rms": ride.rms(a - a.mean()),
        "a_w": seat["a_wz"],
        "a_wx": seat["a_wx"],
        "a_wy": seat["a_wy"],
        "a_v": seat["a_v"],
        "a_v_comfort": ride.vibration_total_value(seat["a_wx"], seat["a_wy"], seat["a_wz"], ride.SEAT_COMFORT_FACTORS),
        "lift_off_s": info["lift_off_s"],
        "real_time_factor": info["real_time_factor"],
        "real_time_factor_cpu": info["real_time_factor_cpu"],
        "wall_time_s": info["wall_time_s"],
    }
    if points is not None:
        m["stress"] = run_stress(df, spec, points)
    dur = float(df["time"].iloc[-1])
    ranges, dels = {}, {}
    for axle in ("front", "rear"):
        for hanger in ("front", "rear"):
            for side in ("left", "right"):
                col = f"{axle}_{side}_{hanger}_vertical"
                ranges[col] = float(np.ptp(df[col]))
                dels[col] = ride.damage_equivalent_load(df[col].to_numpy(), m=WOHLER, duration=dur)
            lcol = f"{axle}_left_{hanger}_longitudinal"
            dels[lcol] = ride.damage_equivalent_load(df[lcol].to_numpy(), m=WOHLER, duration=dur)
    m["hanger_vertical_range_max"] = max(ranges.values())
    m["hanger_vertical_range"] = ranges
    m["del"] = dels
    m["del_rear_axle_vertical_max"] = max(v for k, v in dels.items() if k.startswith("rear") and "vertical" in k)
    m["del_front_axle_vertical_max"] = max(v for k, v in dels.items() if k.startswith("front") and "vertical" in k)
    return m


def vehicle_modes(spec, static) -> list:
    """The truck's ten undamped modes at rest, lowest first: ``[{"frequency_hz", "name"}]``
    (:func:`exleaf.descriptions.vehicle_small_angle.modes` on the springs' secant rates of
    ``static``, :func:`exleaf.descriptions.vehicle.static_ride`)."""
    model = small_angle_model(spec)
    K = linear_stiffness(spec, model, {axle: static[axle]["spring_rate"] for axle in AXLES})
    return [{"frequency_hz": md["frequency_hz"], "name": md["name"]} for md in modes(model, K)]


def run(config: Config = Config(), data=None) -> Result:
    """Drive every road of ``config`` with every connector (``data`` is not used: generated roads).

    Returns
    -------
    Result
        ``metrics``: study 06's ``metrics.json``; ``tables``: ``runs`` (one row per road and
        connector); ``curves``: ``frames`` (road -> connector key -> output frame of
        :func:`exleaf.exudyn.vehicle.simulate_vehicle`) and ``connectors`` (the keys run).
        A failed run is ``{"failed": message}`` in the metrics and has no frame.
    """
    c, h = config, config.step_size
    spec = load_vehicle(data_dir() / c.vehicle)
    laws, notes, fitted = build_laws(spec, c.connectors)
    all_roads = roads()
    drives = {k: all_roads[k] for k in c.roads}
    epls = laws.get("epls/compiled") or laws.get("epls/python") or vehicle_laws(spec, "epls")
    metrics = {
        "vehicle": spec.name,
        "step_size_s": h,
        "notes": notes,
        "fitted": fitted,
        "static": static_ride(spec, epls),
        "parameter_files": parameter_files(),
        "runs": {},
    }
    metrics["modes"] = vehicle_modes(spec, metrics["static"])
    metrics["rig_records"] = rig_record_metrics(spec, laws)
    points = spring_stress_points(spec)
    rows, frames = [], {}
    for rname, drive in drives.items():
        frames[rname] = {}
        metrics["runs"][rname] = {}
        for ck, pair in laws.items():
            try:
                df, info = simulate_vehicle(spec, pair, drive, h=h, compiled=ck.endswith("compiled"))
            except ExleafError as e:
                metrics["runs"][rname][ck] = {"failed": str(e)}
                continue
            frames[rname][ck] = df
            m = metrics["runs"][rname][ck] = run_metrics(df, info, spec, points)
            rows.append(
                {
                    "road": rname,
                    "connector": ck,
                    **{k: v for k, v in m.items() if not isinstance(v, dict)},
                    **{f"stress_{a}_{k}": m["stress"][a][k] for a in AXLES for k in ("max", "damage")},
                }
            )
    metrics["stress"] = stress_metrics(spec, points, metrics["runs"], metrics["static"])
    if RTF_ROAD in drives:
        runs = metrics["runs"][RTF_ROAD]
        rtf = {ck: {"wall": runs[ck].get("real_time_factor"), "cpu": runs[ck].get("real_time_factor_cpu")} for ck in laws}
        metrics["real_time_factor_20s_ISO_B_20mps"] = rtf
        for ck, name in (("epls/compiled", "rtf_target_met_epls"), ("epls_variable/compiled", "rtf_target_met_epls_variable")):
            if ck in rtf and rtf[ck]["wall"] is not None:
                target = RTF_TARGETS[ck]
                metrics[name] = {"wall": rtf[ck]["wall"] >= target, "cpu": rtf[ck]["cpu"] >= target}
    if MASING_PAIR[0] in laws and MASING_PAIR[1] in laws:
        metrics["masing_vs_epls"] = masing_vs_epls(metrics["runs"])
    if c.band_check:
        metrics["band_check"], frames_cut = band_check(spec, laws["epls/compiled"], drives, metrics["runs"], h, points)
    if c.step_check:
        coarse = metrics["runs"][STEP_CHECK_ROAD]["epls/compiled"]
        df, info = simulate_vehicle(spec, laws["epls/compiled"], drives[STEP_CHECK_ROAD], h=h / 2, compiled=True)
        fine = run_metrics(df, info)
        metrics["step_check"] = {
            "h_s": [h, h / 2],
            "a_w": [coarse["a_w"], fine["a_w"]],
            "del_rear_axle_vertical_max": [coarse["del_rear_axle_vertical_max"], fine["del_rear_axle_vertical_max"]],
        }
    tables = {
        "runs": pd.DataFrame(rows),
        "static": static_table(spec, metrics),
        "stress": stress_table(metrics),
        "comparison": comparison_table(metrics, list(laws)),
        "rig_records": pd.DataFrame(rig_record_table_rows(metrics["rig_records"])),
    }
    tables["redesign"] = redesign_table(metrics["stress"])
    tables["stress_limits"] = limits_table(metrics["stress"])
    tables["stress_profile"] = stress_profile(spec, points, metrics["stress"])
    if c.band_check:
        tables["band_check"] = band_table(metrics["band_check"])
    if "masing_vs_epls" in metrics:
        tables["masing_vs_epls"] = masing_table(metrics["masing_vs_epls"])
    return Result(
        metrics=metrics, tables=tables, curves={"frames": frames, "connectors": list(laws), "band_check_frames": frames_cut if c.band_check else {}}
    )


#: The Masing law against the EPLS whose band it shares (fixed loaded length).
MASING_PAIR = ("epls/compiled", "masing/python")


def masing_vs_epls(runs) -> dict:
    """Per road of ``runs`` (``metrics["runs"]``), :data:`COMPARED_METRICS` of EPLS and the Masing law
    (:data:`MASING_PAIR`) as ``[EPLS, Masing]``, and where the compiled Masing connector ran, the
    largest relative difference of those metrics between it and the Python one."""
    out = {}
    for rname, per in runs.items():
        epls, masing = (per.get(ck, {}) for ck in MASING_PAIR)
        if "a_w" not in epls or "a_w" not in masing:
            continue
        out[rname] = {key: [get(epls), get(masing)] for key, get in COMPARED_METRICS.items()}
        agree = compiled_vs_python(per, "masing")
        if agree is not None:
            out[rname]["compiled_vs_python_max_rel"] = agree
    return out


def band_check(spec, pair, drives, runs, h, points):
    """The random roads of ``drives`` cut at :data:`BAND_CUT`, point-contact tyres, with
    ``pair`` (compiled EPLS) against the same roads' whole-band enveloped runs in ``runs``.

    Returns ``(metrics, frames)``: per road ``a_w``, ``del_rear``, ``del_front``,
    ``stress_max_rear``, ``stress_max_front`` as ``[cut, whole band]``; the cut runs' frames.
    """
    cut = roads(BAND_CUT, tyre_enveloping=False)
    out, frames = {}, {}
    for rname in drives:
        if not rname.startswith("ISO") or "failed" in runs[rname]["epls/compiled"]:
            continue
        df, info = simulate_vehicle(spec, pair, cut[rname], h=h, compiled=True)
        frames[rname] = df
        c, w = run_metrics(df, info, spec, points), runs[rname]["epls/compiled"]
        out[rname] = {
            "a_w": [c["a_w"], w["a_w"]],
            "del_rear": [c["del_rear_axle_vertical_max"], w["del_rear_axle_vertical_max"]],
            "del_front": [c["del_front_axle_vertical_max"], w["del_front_axle_vertical_max"]],
            **{f"stress_max_{a}": [c["stress"][a]["max"], w["stress"][a]["max"]] for a in AXLES},
        }
    return out, frames


#: ``exleaf bench --vehicle`` kinds and the connector each runs (the linear baseline's law
#: differentiates the deflection, so it runs as a Python force function).
BENCH_KINDS = {"linear": "linear/python", "epls": "epls/compiled", "epls-continuous": "epls_variable/compiled", "network": "network/compiled"}
#: Kinds ``exleaf bench --vehicle --masing`` adds: the Masing law, compiled and as a Python force function.
BENCH_MASING_KINDS = {"masing": "masing/compiled", "masing-python": "masing/python"}


def vehicle_bench(
    road_name: str = RTF_ROAD, step_size: float = 5e-3, duration: float | None = None, repeats: int = 3, warm_up: float = 1.0, masing: bool = False
) -> dict:
    """Cost of the vehicle with each :data:`BENCH_KINDS` connector (and with ``masing`` the
    :data:`BENCH_MASING_KINDS`), in this process, one road.

    The laws are built first (:func:`build_laws`; not timed).  Each kind then drives the
    road's first ``warm_up`` seconds once, untimed: numba compiles (or loads from its cache)
    the functions a compiled spring's post-step calls at its first turning point, which
    without a warm-up would be timed inside the first solve (1.7 s of CPU time for compiled
    EPLS when the cache is cold, ten times its solve).  Then ``repeats`` rounds drive
    ``road_name`` once per kind, kind after kind (:func:`exleaf.exudyn.vehicle.simulate_vehicle`:
    the solve is timed, not the model build); the fastest round of each kind counts (the
    machine may be shared).  ``duration`` [s] shortens the road's 20 s.

    Returns
    -------
    dict
        ``{"simulated_seconds": S, "road": name, "step_size": h, "repeats": R, "results": {kind:
        {"cpu_seconds", "wall_seconds", "real_time_factor"}}}``: the least CPU and wall
        seconds of the rounds; ``real_time_factor`` is ``S / wall_seconds``; a kind that
        failed has ``{"failed": message}``.
    """
    if isinstance(repeats, bool) or not isinstance(repeats, int) or repeats < 1:
        raise ExleafError(f"repeats must be a positive whole number, got {repeats!r}")
    warm_up = number("warm_up", warm_up, nonneg=True)
    kinds = {**BENCH_KINDS, **(BENCH_MASING_KINDS if masing else {})}
    spec = load_vehicle(data_dir() / Config.vehicle)
    laws, notes, _ = build_laws(spec, tuple(kinds.values()))
    drive = roads()[road_name]
    if duration is not None:
        drive = dataclasses.replace(drive, duration=duration)
    warm_drive = dataclasses.replace(drive, duration=min(warm_up, drive.duration))
    results, times = {}, {}
    for kind, ck in kinds.items():
        if ck not in laws:
            results[kind] = {"failed": notes.get(kind, "not built")}
            continue
        try:
            if warm_up > 0:
                simulate_vehicle(spec, laws[ck], warm_drive, h=step_size, compiled=ck.endswith("compiled"))
        except ExleafError as e:
            results[kind] = {"failed": str(e)}
            continue
        times[kind] = []
    for _ in range(repeats):
        for kind in list(times):
            ck = kinds[kind]
            try:
                _, info = simulate_vehicle(spec, laws[ck], drive, h=step_size, compiled=ck.endswith("compiled"))
            except ExleafError as e:
                results[kind] = {"failed": str(e)}
                del times[kind]
                continue
            times[kind].append((info["cpu_time_s"], info["wall_time_s"]))
    for kind, runs in times.items():
        cpu, wall = min(c for c, _ in runs), min(w for _, w in runs)
        results[kind] = {"cpu_seconds": cpu, "wall_seconds": wall, "real_time_factor": drive.duration / wall}
    return {
        "simulated_seconds": drive.duration,
        "road": road_name,
        "step_size": step_size,
        "repeats": repeats,
        "results": {kind: results[kind] for kind in kinds},
    }


#: The campaign's small case: the bump at 10 m/s, compiled EPLS and the linear baseline.
STAGE_CONFIG = Config(connectors=("epls/compiled", "linear/python"), roads=("bump 10 m/s",), step_check=False, band_check=False)


def stage(spec: dict) -> dict:
    """Campaign stage ``vehicle``: :data:`STAGE_CONFIG`.

    Metrics per connector (``epls_compiled_...``, ``linear_python_...``): ``a_w``, ``a_rms``
    [m/s²], ``del_rear`` and ``del_front`` (largest hanger vertical DEL of the axle) [N],
    ``hanger_range`` [N], ``lift_off_s``; and ``a_w_linear_over_epls``.  Cost: the wall time of
    the rung.  Trace: the seat-point acceleration of each connector.
    """
    t0 = time.perf_counter()
    result = run(STAGE_CONFIG)
    cost = time.perf_counter() - t0
    runs = result.metrics["runs"]["bump 10 m/s"]
    failed = {ck: r["failed"] for ck, r in runs.items() if "failed" in r}
    if failed:
        raise ExleafError("vehicle stage: " + "; ".join(f"{ck}: {msg}" for ck, msg in failed.items()))
    metrics = {}
    for ck, r in runs.items():
        p = ck.replace("/", "_")
        metrics.update(
            {
                f"{p}_a_w": r["a_w"],
                f"{p}_a_rms": r["a_rms"],
                f"{p}_lift_off_s": r["lift_off_s"],
                f"{p}_del_rear": r["del_rear_axle_vertical_max"],
                f"{p}_del_front": r["del_front_axle_vertical_max"],
                f"{p}_hanger_range": r["hanger_vertical_range_max"],
            }
        )
    metrics["a_w_linear_over_epls"] = runs["linear/python"]["a_w"] / runs["epls/compiled"]["a_w"]
    frames = result.curves["frames"]["bump 10 m/s"]
    df = frames["epls/compiled"]
    accelerations = {f"seat_acceleration_{ck.replace('/', '_')}": f["seat_acceleration"] for ck, f in frames.items()}
    trace = decimate(spec.get("trace_points", 0), time=df["time"], **accelerations)
    return stage_result(metrics, cost, row={"road": "bump 10 m/s", "step_size_s": STAGE_CONFIG.step_size}, trace=trace)
