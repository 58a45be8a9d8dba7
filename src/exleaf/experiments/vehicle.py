"""Vehicle rung: a truck-like vehicle on four leaf springs; connector kinds on ride, loads and cost.

A 3D truck-like vehicle (chassis, two solid axles, four leaf springs on hangers, enveloping
tyres with lift-off) is driven over ISO 8608 roads, a bump and a pothole.  How much do the
connector kinds differ in chassis acceleration (rms, ISO 2631-1 Wk-weighted), hanger force
ranges, damage-equivalent loads and leaf stress; does the vehicle run at >= 200x real time with
compiled EPLS connectors (>= 50x with continuous loaded length)?  Study 06.

- :func:`identify_vehicle_springs` writes the vehicle's EPLS and Masing parameter files from the
  springs' rig records (the data chain: the vehicle file names the files, the files name the records).
- :func:`run` builds each connector kind's laws (:func:`build_laws`: EPLS and the Masing law
  (:mod:`exleaf.laws.masing`: EPLS's band, the stack's small cycles) from the data files,
  the linear spring-damper and a gray-box network fitted to each spring's EPLS outer loop),
  drives every road with each and measures the runs (:func:`run_metrics`, leaf stresses by
  :mod:`exleaf.leaf_stress`); with ``band_check`` it also drives the random roads as the first
  version of the study did (cut at 1 m, point-contact tyres); :func:`masing_vs_epls` compares
  the Masing law with the EPLS whose band it shares.
- :func:`vehicle_bench` is ``exleaf bench --vehicle``; :func:`stage` is the campaign's small
  case: the bump with compiled EPLS and the linear baseline.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from .. import ride, road
from .run_spec import decimate
from ..errors import ExleafError
from ..hanger import fit_vertical_share
from ..fit.reversal import identify_reversal
from ..identify import identify
from ..laws.epls_variable import EPLSVariable
from ..io import atomic_write_text
from ..leaf_stress import PEAK_LIMIT, redesign, stress_factors, stress_summary
from ..layout_law import continuous_length_from_dict
from ..params import TABLE_3_4, params_to_json
from ..descriptions.suspension import connector_law, static_deflection
from ..descriptions.vehicle import AXLES, Drive, load_vehicle, static_ride, tyre_contact_length, vehicle_laws
from ..exudyn.vehicle import simulate_vehicle
from ..paths import data_dir
from ..validate import number
from ..signals import outer_loop, random_signal
from ..stack import load_spring
from . import Result, load_record, record_path, stage_result
from ..fit_linear import fit_linear_spring_damper
from .suspension.connectors import MASING_RECORDS, train_turning_point_network
from .vehicle_verdicts import COMPARED_METRICS, compiled_vs_python

#: Connector keys ``<kind>/<compiled|python>`` in the order they run.
CONNECTORS = ("epls/compiled", "epls/python", "epls_variable/compiled", "epls_variable/python", "masing/compiled",
              "masing/python", "linear/python", "network/python")
#: Wavelength band of the random roads [cycles/m]: the whole ISO 8608 band; the tyres envelop
#: the short waves (:func:`exleaf.road.enveloped`).
BAND = road.ISO_BAND
#: The band of the first vehicle study (wavelengths under 1 m cut, point-contact tyres), run
#: beside the whole band with compiled EPLS to show what the cut left out.
BAND_CUT = (0.011, 1.0)
#: Wöhler exponent of the damage-equivalent loads.
WOHLER = 5.0
#: Real-time factor targets of the compiled EPLS connectors on 20 s of class B road at 20 m/s
#: (issue 15: fixed length; issue 13: continuous length).
RTF_TARGETS = {"epls/compiled": 200.0, "epls_variable/compiled": 50.0}
RTF_ROAD = "ISO-B 20 m/s"
#: Road of the step-size check (compiled EPLS at h and h / 2).
STEP_CHECK_ROAD = "ISO-C 20 m/s"


#: The vehicle's springs: ``data/params/<spring>_epls.json`` is identified from the rig record
#: ``<spring>_normal_outer`` with this EPLS formulation, the one with the lower NRMSE on the
#: spring's random record in study 00 (identification): elastic-nonlinear for the multi-leaf
#: spring (2.86 % against 2.96 %), elastic-linear for the parabolic spring (1.84 % against
#: 1.85 %, and the seed's choice for a parabolic spring).
VEHICLE_SPRINGS = {"multileaf": "elastic-nonlinear", "parabolic": "elastic-linear"}


def rig_continuous_length(spring: str) -> dict:
    """The ``continuous_length`` block (a parameter file's form) of ``spring``'s rig records: its
    stack, named as in ``data/springs``, on its own hangers at the normal layout."""
    lay = TABLE_3_4["normal"]
    return {"hangers": {"layout": {"a": lay.a, "b": lay.b},
                        "hangers": {"kind": "arc", "radius": load_spring(spring).hangers.radius},
                        "source": f"the hangers of data/springs/{spring}.json at the normal layout"},
            "beam": {"stack": spring}}


def rig_geometry(spring: str):
    """The hanger geometry of ``spring``'s rig records (:func:`rig_continuous_length`)."""
    return continuous_length_from_dict(rig_continuous_length(spring), data_dir() / "params").geometry


def masing_file(spring: str, band, outer, data=None) -> str:
    """``data/params/<spring>_masing.json``: the Masing law (:mod:`exleaf.laws.masing`) in the band
    of ``band`` (the spring's fixed-length EPLS), its reversal curve fitted
    (:func:`exleaf.fit.reversal.identify_reversal`) to the rig records of :data:`MASING_RECORDS`
    that exist (``outer``: the outer loop's frame, already loaded), as study 05 does with the
    leaf stack's records."""
    records, names = [], []
    for part in MASING_RECORDS:
        name = f"{spring}_normal_{part}"
        if part == "outer":
            df = outer
        elif record_path(name, data).is_file():
            df = load_record(name, data)
        else:
            continue
        where = record_path(name, data)
        names.append(f"data/rig/{where.name}" if data is None else str(where))
        records.append((df["displacement"].to_numpy(), df["force"].to_numpy()))
    params, fit = identify_reversal(
        band, records, source=f"identified by exleaf.experiments.vehicle.identify_vehicle_springs: band the "
                              f"fixed-length EPLS data/params/{spring}_epls.json; reversal curve fitted to the "
                              f"leaf-stack rig record(s) {' and '.join(names)} (normal layout)")
    d = json.loads(params.to_json())
    d["fit"] = {"records": names, "nrmse": [round(v, 10) for v in fit]}
    return json.dumps(d, indent=2) + "\n"


def identify_vehicle_springs(write: bool = False, data=None) -> dict:
    """The vehicle's EPLS, Masing and hanger-split files, identified from the springs' rig records.

    Each spring of :data:`VEHICLE_SPRINGS` is identified (:func:`exleaf.identify.identify`) on
    its outer loop at the seed's normal layout (Table 3.4), the layout of its rig records and
    of the vehicle's hangers: ``<spring>_epls`` for the fixed loaded length, and
    ``<spring>_epls_variable`` on ``ξ = s(x)·x`` of the same record for the continuous loaded
    length (a continuous-length parameter file: it names the rig's hangers, so ``exleaf simulate``
    follows them too) (as study 05 does: the record already holds the loaded length's change, which the
    fixed-length parameters would otherwise count twice); ``<spring>_masing``, the Masing law in
    the fixed-length band (:func:`masing_file`); and ``<spring>_hanger_split``, the
    front hanger's share of the vertical seat force fitted to the same record's hanger forces
    (``data/hanger_splits/<spring>.json``, the vehicle's hanger split: :func:`exleaf.hanger.fit_vertical_share`).

    Parameters
    ----------
    write : bool
        Also write ``data/params/<name>.json``.
    data : path, optional
        Folder of the records (default ``data/rig``).

    Returns
    -------
    dict
        ``{file stem: JSON text of the parameter file}`` (with the fit report under ``fit``).
    """
    texts = {}
    for spring, model in VEHICLE_SPRINGS.items():
        name = f"{spring}_normal_outer"
        df = load_record(name, data)
        t, x, F = (df[c].to_numpy() for c in ("time", "displacement", "force"))
        where = record_path(name, data)
        where = f"data/rig/{where.name}" if data is None else str(where)
        what = (f"from the leaf-stack rig record {where} (outer loop, {1e3 * x.min():.0f} to "
                f"{1e3 * x.max():.0f} mm, normal layout)")
        fixed, report = identify(t, x, F, model, layout=TABLE_3_4["normal"],
                                 source=f"identified by exleaf.experiments.vehicle.identify_vehicle_springs "
                                        f"({model}, fixed loaded length) {what}")
        texts[f"{spring}_epls"] = params_to_json(fixed, {"fit": report.to_dict()})
        xi = EPLSVariable(fixed, rig_geometry(spring)).xi(x)
        variable, report = identify(t, xi, F, model, layout=TABLE_3_4["normal"],
                                    source=f"identified by exleaf.experiments.vehicle.identify_vehicle_springs "
                                           f"({model}, continuous loaded length: on xi = s(x) x of the spring's "
                                           f"hangers) {what}")
        variable = replace(variable, continuous_length=continuous_length_from_dict(
            rig_continuous_length(spring), data_dir() / "params"))
        texts[f"{spring}_epls_variable"] = params_to_json(variable, {"fit": report.to_dict()})
        texts[f"{spring}_masing"] = masing_file(spring, fixed, df, data)
        share, misfit = fit_vertical_share(F, df["front_force_y"].to_numpy(), df["rear_force_y"].to_numpy())
        texts[f"{spring}_hanger_split"] = json.dumps({
            "name": spring, "vertical_share": round(share, 10), "fit_nrmse": round(misfit, 10),
            "source": "the front hanger's share of the vertical seat force, least squares "
                      f"(exleaf.hanger.fit_vertical_share) on the hanger forces of the leaf-stack rig record {where} "
                      "(identified by exleaf.experiments.vehicle.identify_vehicle_springs)"}, indent=2) + "\n"
    if write:
        for stem, text in texts.items():
            atomic_write_text(vehicle_data_file(stem), text)
    return texts


def vehicle_data_file(stem: str):
    """Where :func:`identify_vehicle_springs` keeps the file ``stem``: parameter files in
    ``data/params/<stem>.json``, hanger splits in ``data/hanger_splits/<spring>.json``."""
    if stem.endswith("_hanger_split"):
        return data_dir() / "hanger_splits" / f"{stem[:-len('_hanger_split')]}.json"
    return data_dir() / "params" / f"{stem}.json"


#: relative tolerance of a number in a parameter file against its fresh identification: a
#: determined fit reproduces to about 1e-7 across linear-algebra kernels
SAME_FIT = 1e-6

#: ... of a standard error (a statistic from a finite-difference Jacobian)
SAME_STD_ERROR = 1e-3


def identification_mismatches(shipped, fresh, where: str = "") -> list[str]:
    """Where the parameter file ``shipped`` differs from the fresh identification ``fresh``.

    Both are parsed JSON.  Text, flags and structure must be equal; a number must agree within
    :data:`SAME_FIT` relative (:data:`SAME_STD_ERROR` for a ``std_error``), with an absolute
    floor of 1e-12 in its unit.

    Returns
    -------
    list of str
        Key paths (``"fit.parameters.k.value"``) that differ; empty when the file is the
        identification.
    """
    def number(v):
        return isinstance(v, (int, float)) and not isinstance(v, bool)

    if number(shipped) and number(fresh):
        rel = SAME_STD_ERROR if where.endswith("std_error") else SAME_FIT
        return [] if math.isclose(shipped, fresh, rel_tol=rel, abs_tol=1e-12) else [where]
    if isinstance(shipped, dict) and isinstance(fresh, dict):
        if set(shipped) != set(fresh):
            return [where or "(keys)"]
        return [m for key in shipped
                for m in identification_mismatches(shipped[key], fresh[key], f"{where}.{key}" if where else key)]
    if isinstance(shipped, list) and isinstance(fresh, list):
        if len(shipped) != len(fresh):
            return [where]
        return [m for i, (a, b) in enumerate(zip(shipped, fresh))
                for m in identification_mismatches(a, b, f"{where}[{i}]")]
    return [] if shipped == fresh else [where]


def parameter_files() -> dict:
    """``{file stem: {"file", "equals_identification", "source"}}`` of the vehicle's parameter
    files; ``equals_identification``: the file is its fresh identification within
    :func:`identification_mismatches`' tolerances."""
    out = {}
    for stem, text in identify_vehicle_springs().items():
        path = vehicle_data_file(stem)
        same = path.is_file() and not identification_mismatches(json.loads(path.read_text()), json.loads(text))
        out[stem] = {"file": f"data/{path.parent.name}/{path.name}", "equals_identification": same,
                     "source": json.loads(text)["source"]}
    return out


def roads(band=BAND, tyre_enveloping: bool = True) -> dict:
    """{name: Drive}: ISO 8608 classes A-C at 10 and 20 m/s (20 s each, wavelengths in
    ``band`` [cycles/m]), a bump, a pothole; tyres enveloping or in point contact."""
    out = {}
    for i, cls in enumerate("ABC"):
        left = road.iso8608_profile(cls, 450.0, 0.05, band=band, seed=10 + i, lead_in=5.0)
        right = road.iso8608_profile(cls, 450.0, 0.05, band=band, seed=20 + i, lead_in=5.0)
        for v in (10.0, 20.0):
            out[f"ISO-{cls} {v:g} m/s"] = Drive(left, right, v, 20.0, f"ISO 8608 class {cls}",
                                                tyre_enveloping)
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
    is fitted on each spring's EPLS outer loop at 1.5 Hz (the body-bounce range); the network
    is a rate-independent 3-15-1 trained on that loop and an EPLS random record over the same
    range (gray-box, seed §5: no measured loop of these springs exists, and an outer loop alone
    teaches no minor loops).  ``fitted``: the linear k, c and the network's fit NRMSE per axle.
    """
    laws, notes, fitted = {}, {}, {}
    for key in connectors:
        kind, how = key.split("/")
        if kind in ("epls", "epls_variable", "masing"):
            laws[key] = vehicle_laws(spec, kind)
    epls_laws = laws.get("epls/python") or vehicle_laws(spec, "epls")
    lin, net = {}, {}
    for axle in AXLES:
        epls = epls_laws[axle]
        t, x, F = spring_outer_loop(epls, spec, axle, period=1 / 1.5)
        if "linear/python" in connectors:
            p = fit_linear_spring_damper(t, x, F, spec.axles[axle].spring.layout,
                           "least squares on the spring's EPLS outer loop at 1.5 Hz (study 06)")
            lin[axle] = connector_law(spec.axles[axle].spring, "linear", p)
            fitted[f"linear_{axle}"] = {"k": p.k, "c": p.c}
        if any(key.startswith("network/") for key in connectors):
            try:
                rnd = random_signal(x.min(), x.max(), duration=60.0, fs=50.0, cutoff=2.0, seed=7)
                F_rnd = epls.simulate(rnd.displacement, rnd.time)
                net[axle], rep = train_turning_point_network(
                    [(t, x, F, f"epls_outer_{axle}"), (rnd.time, rnd.displacement, F_rnd, f"epls_random_{axle}")],
                    restarts=2, max_samples=2000)
                fitted[f"network_{axle}_fit_nrmse"] = rep["fit_nrmse"]
            except Exception as e:  # optional connector: record why it is missing
                notes["network"] = f"not trained: {e}"
    if lin:
        laws["linear/python"] = lin
    if len(net) == len(AXLES):
        laws.update({key: net for key in connectors if key.startswith("network/")})
    return laws, notes, fitted


def spring_stress_factors(spec) -> dict:
    """``{axle: stress_factors(...)}`` of each axle's spring (:mod:`exleaf.leaf_stress`)."""
    out = {}
    for axle in AXLES:
        mount = spec.axles[axle].spring
        if mount.stack is None:
            raise ExleafError(f"the {axle} spring has no leaf-stack description (spring.beam.stack): no leaf stress")
        out[axle] = stress_factors(mount.stack, mount.layout)
    return out


def run_stress(df, spec, factors) -> dict:
    """Per axle, main-leaf stress of the run on the side with the larger damage
    (:func:`exleaf.leaf_stress.stress_summary`: static, max, min [Pa], damage, life_h, warnings)."""
    dur = float(df["time"].iloc[-1])
    out = {}
    for axle in AXLES:
        f = factors[axle]["peak"]
        static = f * 0.5 * spec.axle_load(axle)
        sides = [stress_summary(-f * df[f"{axle}_{side}_force"].to_numpy(), dur, static) for side in ("left", "right")]
        out[axle] = max(sides, key=lambda r: (r["damage"], r["max"]))
    return out


def run_metrics(df, info, spec=None, factors=None) -> dict:
    """Ride and load metrics of one run: seat-point acceleration rms and Wk-weighted rms
    [m/s²], hanger vertical force ranges and damage-equivalent loads [N], lift-off [s], cost,
    and with ``spec`` and ``factors`` (:func:`spring_stress_factors`) the leaf stresses
    (``stress``: :func:`run_stress`)."""
    fs = 1.0 / (df["time"].iloc[1] - df["time"].iloc[0])
    a = df["seat_acceleration"].to_numpy()
    m = {"a_rms": ride.rms(a - a.mean()), "a_w": ride.weighted_rms(a, fs),
         "lift_off_s": info["lift_off_s"], "real_time_factor": info["real_time_factor"],
         "real_time_factor_cpu": info["real_time_factor_cpu"], "wall_time_s": info["wall_time_s"]}
    if factors is not None:
        m["stress"] = run_stress(df, spec, factors)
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
    metrics = {"vehicle": spec.name, "step_size_s": h, "notes": notes, "fitted": fitted,
               "static": static_ride(spec, epls), "parameter_files": parameter_files(), "runs": {}}
    factors = spring_stress_factors(spec)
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
            m = metrics["runs"][rname][ck] = run_metrics(df, info, spec, factors)
            rows.append({"road": rname, "connector": ck, **{k: v for k, v in m.items() if not isinstance(v, dict)},
                         **{f"stress_{a}_{k}": m["stress"][a][k] for a in AXLES for k in ("max", "damage")}})
    metrics["stress"] = stress_metrics(spec, factors, metrics["runs"], metrics["static"])
    if RTF_ROAD in drives:
        runs = metrics["runs"][RTF_ROAD]
        rtf = {ck: {"wall": runs[ck].get("real_time_factor"), "cpu": runs[ck].get("real_time_factor_cpu")}
               for ck in laws}
        metrics["real_time_factor_20s_ISO_B_20mps"] = rtf
        for ck, name in (("epls/compiled", "rtf_target_met_epls"),
                         ("epls_variable/compiled", "rtf_target_met_epls_variable")):
            if ck in rtf and rtf[ck]["wall"] is not None:
                target = RTF_TARGETS[ck]
                metrics[name] = {"wall": rtf[ck]["wall"] >= target, "cpu": rtf[ck]["cpu"] >= target}
    if MASING_PAIR[0] in laws and MASING_PAIR[1] in laws:
        metrics["masing_vs_epls"] = masing_vs_epls(metrics["runs"])
    if c.band_check:
        metrics["band_check"], frames_cut = band_check(spec, laws["epls/compiled"], drives, metrics["runs"], h, factors)
    if c.step_check:
        coarse = metrics["runs"][STEP_CHECK_ROAD]["epls/compiled"]
        df, info = simulate_vehicle(spec, laws["epls/compiled"], drives[STEP_CHECK_ROAD], h=h / 2, compiled=True)
        fine = run_metrics(df, info)
        metrics["step_check"] = {"h_s": [h, h / 2], "a_w": [coarse["a_w"], fine["a_w"]],
                                 "del_rear_axle_vertical_max": [coarse["del_rear_axle_vertical_max"],
                                                                fine["del_rear_axle_vertical_max"]]}
    tables = {"runs": pd.DataFrame(rows), "static": static_table(spec, metrics), "stress": stress_table(metrics),
              "comparison": comparison_table(metrics, list(laws))}
    tables["redesign"] = redesign_table(metrics["stress"])
    if c.band_check:
        tables["band_check"] = band_table(metrics["band_check"])
    if "masing_vs_epls" in metrics:
        tables["masing_vs_epls"] = masing_table(metrics["masing_vs_epls"])
    return Result(metrics=metrics, tables=tables,
                  curves={"frames": frames, "connectors": list(laws),
                          "band_check_frames": frames_cut if c.band_check else {}})


def static_table(spec, metrics) -> pd.DataFrame:
    """One row per axle: spring, parameter file, static state, natural frequencies."""
    rows = []
    for axle in AXLES:
        st, mount = metrics["static"][axle], spec.axles[axle].spring
        files = [metrics["parameter_files"].get(f"{mount.stack.name}_{k}", {}) for k in ("epls", "epls_variable")]
        rows.append({"axle": axle, "spring": mount.stack.name, "model": mount.params.model,
                     "parameter files": ", ".join(str(f.get("file")) for f in files),
                     "= identification": all(f.get("equals_identification") for f in files),
                     "k_L [N/mm]": mount.params.k_L / 1e3, "load [kN]": st["spring_load"] / 1e3,
                     "static deflection [mm]": st["static_deflection"] * 1e3,
                     "working range [mm]": "{:.0f}..{:.0f}".format(*(1e3 * v for v in st["working_range"])),
                     "bounce [Hz]": st["bounce_hz"], "wheel hop [Hz]": st["wheel_hop_hz"],
                     "tyre contact [m]": tyre_contact_length(spec, axle),
                     "linear k [N/mm]": metrics["fitted"].get(f"linear_{axle}", {}).get("k", float("nan")) / 1e3,
                     "linear c [N·s/m]": metrics["fitted"].get(f"linear_{axle}", {}).get("c", float("nan"))})
    return pd.DataFrame(rows)


def comparison_table(metrics, connectors, baseline: str = "epls_variable/python") -> pd.DataFrame:
    """One row per road and connector: ride and load metrics, and their change against
    ``baseline`` on the same road."""
    rows = []
    for rname, per in metrics["runs"].items():
        base = per.get(baseline, {})
        for ck in connectors:
            r = per[ck]
            if "failed" in r:
                rows.append({"road": rname, "connector": ck, "a_rms [m/s²]": f"failed: {r['failed']}"})
                continue
            rel = {k: (r[k] / base[k] - 1) * 100 if k in base else float("nan")
                   for k in ("a_w", "del_rear_axle_vertical_max")}
            rows.append({"road": rname, "connector": ck, "a_rms [m/s²]": r["a_rms"], "a_w [m/s²]": r["a_w"],
                         "Δa_w [%]": rel["a_w"], "max hanger range [kN]": r["hanger_vertical_range_max"] / 1e3,
                         "DEL rear [kN]": r["del_rear_axle_vertical_max"] / 1e3,
                         "ΔDEL rear [%]": rel["del_rear_axle_vertical_max"],
                         "DEL front [kN]": r["del_front_axle_vertical_max"] / 1e3, "lift-off [s]": r["lift_off_s"]})
    return pd.DataFrame(rows)


def stress_table(metrics, connector: str = "epls/compiled") -> pd.DataFrame:
    """One row per road: ``connector``'s main-leaf stresses [MPa], damage and life per axle."""
    rows = []
    for rname, per in metrics["runs"].items():
        r = per.get(connector, {})
        if "stress" not in r:
            continue
        row = {"road": rname}
        for axle in AXLES:
            st = r["stress"][axle]
            row.update({f"{axle} static [MPa]": st["static"] / 1e6, f"{axle} max [MPa]": st["max"] / 1e6,
                        f"{axle} damage": st["damage"], f"{axle} life [h]": st["life_h"]})
        row["warnings"] = "; ".join(f"{a}: {w}" for a in AXLES for w in r["stress"][a]["warnings"]) or "none"
        rows.append(row)
    return pd.DataFrame(rows)


def redesign_table(stress) -> pd.DataFrame:
    """One row per axle: the spring's stresses over the runs against the limits, and the
    same-rate redesign that meets them (:func:`exleaf.leaf_stress.redesign`)."""
    rows = []
    for axle, s in stress.items():
        r = s["redesign"]
        rows.append({"axle": axle, "spring": s["spring"], "static [MPa]": s["static"] / 1e6,
                     "largest [MPa]": s["peak"] / 1e6, "at [mm from seat]": 1e3 * s["peak_s"],
                     "static <= 600, peak <= 1000 MPa": "met" if not s["warnings"] else "**missed**",
                     "proposed thickness [mm]": 1e3 * r["thickness"],
                     "now [mm]": 1e3 * r["thickness"] / r["ratio"], "leaves at present width": r["leaves"],
                     "or width at present count [mm]": 1e3 * r["width"],
                     "proposal static / peak [MPa]": f"{r['static'] / 1e6:.0f} / {r['peak'] / 1e6:.0f}",
                     "peak only: bump stop at [mm]": 1e3 * s["bump_stop_deflection"]})
    return pd.DataFrame(rows)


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



def masing_table(comparison) -> pd.DataFrame:
    """One row per road of :func:`masing_vs_epls`: the change [%] from EPLS to the Masing law."""
    labels = {"a_w": "a_w", "del_rear": "DEL rear", "del_front": "DEL front", "stress_max_rear": "rear stress max",
              "stress_max_front": "front stress max", "damage_rear": "rear damage", "damage_front": "front damage"}
    return pd.DataFrame([{"road": rname, **{f"Δ{label} [%]": 100 * (v[key][1] / v[key][0] - 1)
                                            for key, label in labels.items()}} for rname, v in comparison.items()])


def band_table(check) -> pd.DataFrame:
    """One row per road of :func:`band_check`: cut and whole band, and the change [%]."""
    units = {"a_w": ("a_w [m/s²]", 1.0), "del_rear": ("DEL rear [kN]", 1e-3), "del_front": ("DEL front [kN]", 1e-3),
             "stress_max_rear": ("rear stress max [MPa]", 1e-6), "stress_max_front": ("front stress max [MPa]", 1e-6)}
    rows = []
    for rname, v in check.items():
        row = {"road": rname}
        for key, (label, scale) in units.items():
            cut, whole = v[key]
            row.update({f"{label}: cut": cut * scale, f"{label}: whole": whole * scale,
                        f"{label}: Δ [%]": 100 * (whole / cut - 1)})
        rows.append(row)
    return pd.DataFrame(rows)


def band_check(spec, pair, drives, runs, h, factors):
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
        c, w = run_metrics(df, info, spec, factors), runs[rname]["epls/compiled"]
        out[rname] = {"a_w": [c["a_w"], w["a_w"]],
                      "del_rear": [c["del_rear_axle_vertical_max"], w["del_rear_axle_vertical_max"]],
                      "del_front": [c["del_front_axle_vertical_max"], w["del_front_axle_vertical_max"]],
                      **{f"stress_max_{a}": [c["stress"][a]["max"], w["stress"][a]["max"]] for a in AXLES}}
    return out, frames


def stress_metrics(spec, factors, runs, metrics_static) -> dict:
    """Per axle: the spring, where its stress peaks, static and largest stress over all runs
    [Pa], the runs with warnings, the redesign that meets the limits
    (:func:`exleaf.leaf_stress.redesign`) and, for the present leaves, the deflection [m] at
    which a bump stop would keep the peak within its limit (``metrics_static``:
    :func:`exleaf.descriptions.vehicle.static_ride`)."""
    out = {}
    for axle in AXLES:
        stack = spec.axles[axle].spring.stack
        done = {(r, ck): v["stress"][axle] for r, per in runs.items() for ck, v in per.items() if "stress" in v}
        static = factors[axle]["peak"] * 0.5 * spec.axle_load(axle)
        peak = max([static] + [v["max"] for v in done.values()])
        # stress grows with the seat force, the force with the deflection: a bump stop where the
        # loading envelope reaches the peak limit keeps the present leaves within it
        stop = metrics_static[axle]["static_deflection"] * PEAK_LIMIT / static
        out[axle] = {"spring": stack.name, "static": static, "peak": peak, "bump_stop_deflection": stop,
                     "clamp_edge_per_N": factors[axle]["clamp"], "peak_per_N": factors[axle]["peak"],
                     "peak_s": factors[axle]["peak_s"], "peak_side": factors[axle]["peak_side"],
                     "warnings": sorted({w for v in done.values() for w in v["warnings"]}),
                     "redesign": redesign(stack, static, peak)}
    return out


#: ``exleaf bench --vehicle`` kinds and the connector each runs (the linear baseline's law
#: differentiates the deflection, so it runs as a Python force function).
BENCH_KINDS = {"linear": "linear/python", "epls": "epls/compiled", "epls-continuous": "epls_variable/compiled",
               "network": "network/compiled"}
#: Kinds ``exleaf bench --vehicle --masing`` adds: the Masing law, compiled and as a Python force function.
BENCH_MASING_KINDS = {"masing": "masing/compiled", "masing-python": "masing/python"}


def vehicle_bench(road_name: str = RTF_ROAD, step_size: float = 5e-3, duration: float | None = None,
                  repeats: int = 3, warm_up: float = 1.0, masing: bool = False) -> dict:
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
    return {"simulated_seconds": drive.duration, "road": road_name, "step_size": step_size, "repeats": repeats,
            "results": {kind: results[kind] for kind in kinds}}


#: The campaign's small case: the bump at 10 m/s, compiled EPLS and the linear baseline.
STAGE_CONFIG = Config(connectors=("epls/compiled", "linear/python"), roads=("bump 10 m/s",), step_check=False,
                      band_check=False)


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
        metrics.update({f"{p}_a_w": r["a_w"], f"{p}_a_rms": r["a_rms"], f"{p}_lift_off_s": r["lift_off_s"],
                        f"{p}_del_rear": r["del_rear_axle_vertical_max"],
                        f"{p}_del_front": r["del_front_axle_vertical_max"],
                        f"{p}_hanger_range": r["hanger_vertical_range_max"]})
    metrics["a_w_linear_over_epls"] = runs["linear/python"]["a_w"] / runs["epls/compiled"]["a_w"]
    frames = result.curves["frames"]["bump 10 m/s"]
    df = frames["epls/compiled"]
    accelerations = {f"seat_acceleration_{ck.replace('/', '_')}": f["seat_acceleration"] for ck, f in frames.items()}
    trace = decimate(spec.get("trace_points", 0), time=df["time"], **accelerations)
    return stage_result(metrics, cost, row={"road": "bump 10 m/s", "step_size_s": STAGE_CONFIG.step_size},
                        trace=trace)
