"""Uncertainty rung: the truck's ride and damage with error bars from its springs' records.

The truck of study 06 (``data/vehicle/truck_4x2.json``: the parabolic spring at the front, the
multileaf spring at the rear) is driven over ISO 8608 roads

* with ``draws`` EPLS parameter sets of both springs drawn from their fit covariance on their
  rig records (:func:`exleaf.fit.covariance.epls_covariance`, :func:`~exleaf.fit.covariance.draw_epls`:
  Gaussian in the fit's log/logit coordinates, so every set is a valid spring, and refused
  unless it explains the record within the 99 % quantile of χ²), both springs drawn at once,
  independently of each other; and
* with each law of :data:`LAWS` whose fit NRMSE on each spring's records is at most
  ``max_nrmse``: EPLS at a fixed loaded length (the drawn law), EPLS with a continuous loaded
  length, the Masing law (the vehicle's parameter files) and the tabulated exponential law of
  Fancher (identified here on each spring's outer-loop record, :func:`exleaf.fit.fancher.identify_fancher`).

Each run gives the seat's a_w and vibration total value a_v [m/s²], the damage-equivalent
vertical load of each of the eight hangers [N] (Wöhler exponent 5, one cycle per second), the
largest main-leaf stress [Pa] and the rainflow damage sum [-] of each axle's spring
(:func:`exleaf.experiments.vehicle.run_metrics`).  :func:`summary` turns the runs into the bands of
:mod:`exleaf.analysis.spread` and the coverage of a reference law by the band of the others.

A high-fidelity truck (its springs the leaf-stack model whose rig records the laws were fitted to)
does not exist in exleaf; the reference of the coverage check is therefore a law left out of
the band (default: EPLS with a continuous loaded length, study 06's reference).

:func:`stage` is one campaign run (one parameter draw or one law on one road);
:func:`run` runs a whole :class:`Config` in this process.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import time
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..analysis import spread as spread_
from ..descriptions.suspension import connector_law
from ..descriptions.vehicle import AXLES, load_vehicle
from ..errors import ExleafError
from ..fit.covariance import check_covariance, draw_epls, epls_covariance
from ..paths import data_dir
from . import Result, load_record, stage_result

#: Laws the truck runs with (connector kinds of :func:`exleaf.descriptions.suspension.connector_law`).
LAWS = ("epls", "epls_variable", "masing", "fancher")
#: The drawn law (its nominal run is the centre of the parameter deviations).
DRAWN_LAW = "epls"
#: The law left out of the band and checked against it (:func:`summary`).
REFERENCE_LAW = "epls_variable"
#: The truck's springs: axle -> spring name of ``data/rig`` and ``data/params``.
AXLE_SPRINGS = {"front": "parabolic", "rear": "multileaf"}
#: Random roads of :func:`exleaf.experiments.vehicle.roads` the rung accepts.
ROADS = tuple(f"ISO-{c} {v} m/s" for c in "ABC" for v in (10, 20))
#: Metrics of a run, in the order of the tables and the figure.
HANGERS = tuple(f"{axle}_{side}_{hanger}" for axle in AXLES for side in ("left", "right") for hanger in ("front", "rear"))
METRICS = ("a_w", "a_v", *(f"del_{h}" for h in HANGERS), "stress_max_front", "stress_max_rear", "damage_front", "damage_rear")
#: Vehicle file of the rung, relative to ``data/``.
VEHICLE = "vehicle/truck_4x2.json"
#: Signals of a spring's other rig records (normal layout) for the ``"records"`` covariance: the
#: excitations other than the outer loop's (its rate variants repeat its path).
OTHER_SIGNALS = ("random", "signal1")


@dataclass(frozen=True)
class Config:
    """A whole uncertainty case.

    Attributes
    ----------
    draws : int
        Parameter sets drawn per spring.
    laws : tuple of str
        Laws of :data:`LAWS` run at their nominal parameters.
    roads : tuple of str
        Drives of :data:`ROADS`.
    duration : float
        Seconds of each road driven [s] (at most 20).
    seed : int
        Seed of the draws.
    max_nrmse : float
        Largest fit NRMSE on a spring's records for a law to enter the band.
    step_size : float
        Solver step [s].
    covariance : str
        Source of the draws' covariance (:func:`spring_covariance`).
    """

    draws: int = 16
    laws: tuple = LAWS
    roads: tuple = ROADS
    duration: float = 20.0
    seed: int = 2027
    max_nrmse: float = 0.05
    step_size: float = 5e-3
    covariance: str = "fit"

    def __post_init__(self):
        bad = [x for x in self.laws if x not in LAWS] + [r for r in self.roads if r not in ROADS]
        if bad:
            raise ExleafError(f"unknown law(s) or road(s) {bad}; laws: {', '.join(LAWS)}; roads: {', '.join(ROADS)}")
        check_covariance(self.covariance)
        if not (0 < float(self.duration) <= 20.0):
            raise ExleafError(f"duration must lie in (0, 20] s, got {self.duration!r}")


@functools.lru_cache(maxsize=None)
def _vehicle():
    return load_vehicle(data_dir() / VEHICLE)


@functools.lru_cache(maxsize=None)
def _record(spring: str):
    df = load_record(f"{spring}_normal_outer")
    return tuple(df[c].to_numpy() for c in ("time", "displacement", "force"))


@functools.lru_cache(maxsize=None)
def spring_covariance(axle: str, kind: str = "fit"):
    """:class:`exleaf.fit.covariance.ParameterCovariance` of the axle's EPLS file (fixed loaded
    length) on its spring's outer-loop rig record (cached per process).

    ``kind`` (:func:`exleaf.fit.covariance.epls_covariance`): ``"fit"`` the white-noise
    covariance, ``"hac"`` the Newey–West one of the autocorrelated residual, ``"records"`` that
    plus the spread of the parameters identified from the spring's records of
    :data:`OTHER_SIGNALS` at the same layout.
    """
    spring = AXLE_SPRINGS[axle]
    others = ()
    if check_covariance(kind) == "records":
        others = [tuple(load_record(f"{spring}_normal_{s}")[c].to_numpy() for c in ("displacement", "force")) for s in OTHER_SIGNALS]
    return epls_covariance(*_record(spring), _vehicle().axles[axle].spring.params, kind=kind, others=others)


@functools.lru_cache(maxsize=None)
def _fancher(axle: str):
    from ..fit.fancher import identify_fancher

    params, report = identify_fancher(*_record(AXLE_SPRINGS[axle]))
    return params, float(report.nrmse)


def law_nrmse(law: str, axle: str) -> float:
    """Fit NRMSE of ``law`` on the axle's spring's rig records (the largest over the records a
    Masing file names; Fancher: its identification here)."""
    if law == "fancher":
        return _fancher(axle)[1]
    stem = {"epls": "epls", "epls_variable": "epls_variable", "masing": "masing"}[law]
    fit = json.loads((data_dir() / "params" / f"{AXLE_SPRINGS[axle]}_{stem}.json").read_text())["fit"]
    return float(np.max(fit["nrmse"]))


def draw_seed(seed: int, axle: str, draw: int) -> list:
    """Seed of one axle's ``draw``-th parameter set: independent of the other draws and axles."""
    return [int(seed), AXLES.index(axle), int(draw)]


def drawn_laws(draw: int, seed: int, covariance: str = "fit") -> tuple[dict, dict]:
    """``({axle: law}, row)``: the ``draw``-th EPLS parameter sets of both springs from their
    ``covariance`` (:func:`spring_covariance`); ``row`` holds their values and record NRMSE."""
    spec = _vehicle()
    laws, row = {}, {}
    for axle in AXLES:
        cov = spring_covariance(axle, covariance)
        (p,) = draw_epls(cov, 1, draw_seed(seed, axle, draw), source=f"draw {draw} of seed {seed}")
        laws[axle] = connector_law(spec.axles[axle].spring, "epls", p)
        theta = cov.coordinates.theta(cov.coordinates.values_of(p))
        row[f"nrmse_{axle}"] = float(cov.record_nrmse(theta))
        for name in ("k", "k_L", "k_UL", "yield_fraction"):
            if getattr(p, name, None) is not None:
                row[f"{axle}_{name}"] = float(getattr(p, name))
    return laws, row


def nominal_laws(law: str) -> tuple[dict, dict]:
    """``({axle: law}, row)``: the nominal law of both springs; ``row`` its fit NRMSE per axle."""
    spec = _vehicle()
    laws, row = {}, {}
    for axle in AXLES:
        mount = spec.axles[axle].spring
        laws[axle] = connector_law(mount, "fancher", _fancher(axle)[0]) if law == "fancher" else connector_law(mount, law)
        row[f"nrmse_{axle}"] = law_nrmse(law, axle)
    return laws, row


def drive(laws: dict, road: str, duration: float, step_size: float = 5e-3) -> dict:
    """The truck with ``laws`` on ``road``'s first ``duration`` seconds: ``{metric: value}`` of
    :data:`METRICS` (SI) and ``a_rms`` [m/s²]."""
    from ..exudyn.vehicle import simulate_vehicle
    from .vehicle import roads, run_metrics
    from .vehicle_stress import spring_stress_points

    spec = _vehicle()
    d = dataclasses.replace(roads()[road], duration=float(duration))
    df, info = simulate_vehicle(spec, laws, d, h=step_size, compiled=True)
    m = run_metrics(df, info, spec, spring_stress_points(spec))
    out = {"a_w": m["a_w"], "a_v": m["a_v"], "a_rms": m["a_rms"]}
    out.update({f"del_{h}": m["del"][f"{h}_vertical"] for h in HANGERS})
    for axle in AXLES:
        out[f"stress_max_{axle}"] = m["stress"][axle]["max"]
        out[f"damage_{axle}"] = m["stress"][axle]["damage"]
    return out


def one_run(
    source: str, law: str, draw: int, road: str, duration: float, seed: int, max_nrmse: float, step_size: float = 5e-3, covariance: str = "fit"
) -> tuple[dict, dict]:
    """``(metrics, row)`` of one run: a parameter draw (``source="parameters"``, from the
    springs' ``covariance``) or a law's nominal parameters (``source="law"``) on one road.
    ``row``: the run's identity, the laws' fit NRMSE and whether it is ``admitted`` (NRMSE at
    most ``max_nrmse`` on both springs); a draw's also its ``covariance``."""
    if road not in ROADS:
        raise ExleafError(f"unknown road {road!r}; known: {', '.join(ROADS)}")
    check_covariance(covariance)
    if source == "parameters":
        laws, row = drawn_laws(int(draw), int(seed), covariance)
        row["covariance"] = covariance
        law = DRAWN_LAW
    elif source == "law":
        if law not in LAWS:
            raise ExleafError(f"unknown law {law!r}; known: {', '.join(LAWS)}")
        laws, row = nominal_laws(law)
    else:
        raise ExleafError(f"unknown source {source!r}; known: parameters, law")
    worst = max(row[f"nrmse_{a}"] for a in AXLES)
    row.update(
        source=source,
        law=law,
        draw=int(draw) if source == "parameters" else -1,
        road=road,
        duration_s=float(duration),
        admitted=bool(worst <= float(max_nrmse)),
    )
    metrics = drive(laws, road, duration, step_size)
    metrics["nrmse"] = worst
    return metrics, row


def run(config: Config = Config(), data=None) -> Result:
    """Every run of ``config`` in this process (``data`` is not used: the rig records of ``data/rig``).

    Returns
    -------
    Result
        ``tables``: ``runs`` (one row per run: identity, metrics), ``summary`` and ``coverage``
        (:func:`summary`); ``metrics``: ``coverage`` (share of roads × metrics of the reference
        inside the band).
    """
    rows = []
    c = config
    for road in c.roads:
        for draw in range(c.draws):
            m, row = one_run("parameters", DRAWN_LAW, draw, road, c.duration, c.seed, c.max_nrmse, c.step_size, c.covariance)
            rows.append({**row, **m})
        for law in c.laws:
            m, row = one_run("law", law, -1, road, c.duration, c.seed, c.max_nrmse, c.step_size)
            rows.append({**row, **m})
    runs = pd.DataFrame(rows)
    table, cover = summary(runs)
    return Result(metrics={"coverage": cover}, tables={"runs": runs, "summary": table})


def summary(runs: pd.DataFrame, reference: str = REFERENCE_LAW, metrics=METRICS) -> tuple[pd.DataFrame, dict]:
    """:func:`exleaf.analysis.spread.spread_table` of the runs, the drawn law :data:`DRAWN_LAW`."""
    return spread_.spread_table(runs, DRAWN_LAW, reference, metrics)


def stage(spec: dict) -> dict:
    """Campaign stage ``uncertainty``: one run of :func:`one_run` from ``spec["options"]``
    (``source``, ``law``, ``draw``, ``road``, ``duration``, ``seed``, ``max_nrmse`` and, for a
    draw, ``covariance``: ``"fit"`` when absent).

    Metrics: :data:`METRICS`, ``a_rms`` and ``nrmse`` (the largest fit NRMSE of the run's laws on
    the springs' records).  Row: the run's identity and ``admitted``.  Cost: the run's wall time.
    The springs, records and parameter files are the vehicle file's (the campaign's spring,
    signal and model only key the run).
    """
    return timed_run(one_run, spec["options"])


def timed_run(run_one, o: dict) -> dict:
    """A stage's result of ``run_one(source, law, draw, road, duration, seed, max_nrmse,
    covariance=...)`` on the options ``o`` (``covariance`` ``"fit"`` when absent), with its wall
    time; the row without the run's identity (the campaign keeps it)."""
    t0 = time.perf_counter()
    args = (o["source"], o["law"], o["draw"], o["road"], float(o["duration"]), int(o["seed"]), float(o["max_nrmse"]))
    metrics, row = run_one(*args, covariance=o.get("covariance", "fit"))
    row = {k: v for k, v in row.items() if k not in ("source", "law", "draw", "road")}
    return stage_result(metrics, time.perf_counter() - t0, row=row)


__all__ = [
    "AXLE_SPRINGS",
    "Config",
    "DRAWN_LAW",
    "LAWS",
    "METRICS",
    "OTHER_SIGNALS",
    "REFERENCE_LAW",
    "ROADS",
    "drive",
    "drawn_laws",
    "law_nrmse",
    "nominal_laws",
    "one_run",
    "run",
    "spring_covariance",
    "stage",
    "summary",
    "timed_run",
]
