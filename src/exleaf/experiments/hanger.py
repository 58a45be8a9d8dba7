"""Rung 3, curved hangers: EPLS with a fixed and with a continuously changing loaded length.

Seed §4.3 leaves open whether EPLS with Eq. 3.8 predicts a *continuous* change of the loaded
length.  Both EPLS formulations are identified from the leaf-stack rig's outer loop on
knife-edge hangers (R = 0), then predict the rig on circular hangers with the same parameters:
``fixed`` (plain EPLS), ``continuous`` (:class:`exleaf.laws.epls_variable.EPLSVariable` with
the spans of the hanger module for the beam as the spring is built), ``continuous-layered``
and ``continuous-design`` (other beams of :func:`exleaf.geometry.hanger_files.geometry_for_spring`) and
``continuous-rigL`` (the spans the rig itself reports, :func:`rig_spans`).

:func:`run` is study 03; :func:`stage` is the campaign stage ``hanger``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..analysis.metrics import all_metrics
from ..errors import ExleafError
from ..exudyn.leafstack_run import run_named
from ..fit.identify import identify
from ..geometry.hanger_files import geometry_for_spring, load_hangers
from ..geometry.stack import load_spring
from ..io import read_record
from ..laws import EPLS
from ..laws.epls_variable import EPLSVariable
from ..params import EPLS_MODELS, TABLE_3_4, params_to_json
from ..paths import data_dir, results_dir
from . import Result, record_path, stage_result

#: Columns of a rig record on hangers: the contact points give the rig's own spans.
RIG_COLUMNS = ("time", "displacement", "force", "front_contact_x", "rear_contact_x")
#: Length model -> beam of :func:`exleaf.geometry.hanger_files.geometry_for_spring`.
MODULE_BEAMS = {"continuous": "stack", "continuous-layered": "layered", "continuous-design": "design"}
LENGTH_MODELS = ("fixed", *MODULE_BEAMS, "continuous-rigL")


#: The records :func:`run` reads from a user's ``data`` folder with the default :class:`Config`, as the
#: study's ``exleaf studies --data`` check reads them (:mod:`exleaf.studykit.needs`, without importing this).
NEEDS = {
    "all": ["{multileaf,parabolic}_normal_outer_R{0,50,100,200}"],
    "columns": ["time", "displacement", "force", "front_contact_x", "rear_contact_x"],
}


@dataclass(frozen=True)
class Config:
    """The hanger case.

    Attributes
    ----------
    springs : tuple of str
        Springs with a stack description in ``data/springs`` (others are left out).
    models : tuple of str
        EPLS formulations.
    hanger_files : tuple of (radius [mm], file stem in data/hangers)
        The first, radius 0 (knife edges), gives the identification record.
    target_change : float
        Loaded-length change over the record above which the target applies.
    target_reduction : float
        Fraction of the fixed length's NRMSE the continuous model must remove.
    rig_folder : str, optional
        Where earlier rig runs ``rig_<spring>_R<mm>.csv`` are looked for (None:
        ``results/hanger``).
    rerun_rig : bool
        Run the rig even where an earlier run is there.
    allow_rig_run : bool
        False: a missing record is an error instead of a rig run (minutes per record).
    source : str
        Who identified the parameters (the start of their ``source`` field).
    """

    springs: tuple = ("multileaf", "parabolic")
    models: tuple = ("elastic-linear", "elastic-nonlinear")
    hanger_files: tuple = ((0, "knife_normal"), (50, "arc_R50_normal"), (100, "arc_R100_normal"), (200, "arc_R200_normal"))
    target_change: float = 0.02
    target_reduction: float = 0.5
    rig_folder: str | None = None
    rerun_rig: bool = False
    allow_rig_run: bool = True
    source: str = "exleaf study 03"

    @property
    def curved(self) -> tuple:
        """The radii [mm] of the curved hangers."""
        return tuple(r for r, _ in self.hanger_files if r > 0)


def record_name(spring: str, radius_mm: int) -> str:
    return f"{spring}_normal_outer_R{radius_mm}"


def get_record(spring: str, radius_mm: int, data, config: Config):
    """The rig record (DataFrame, :data:`RIG_COLUMNS`) of ``spring`` on hangers of radius
    ``radius_mm``, its origin, and whether the rig was run now.

    Looked for in ``data`` (required there), then ``data/rig``, then the earlier rig runs of
    ``config.rig_folder`` (unless ``config.rerun_rig``); otherwise the rig runs now.
    """
    name = record_name(spring, radius_mm)
    path = record_path(name, data)
    if path.is_file():
        return read_record(path, RIG_COLUMNS), f"record {path.name}", False
    if data:
        raise ExleafError(f"--data {data} has no {path.name}")
    own = Path(config.rig_folder or results_dir() / "hanger") / f"rig_{spring}_R{radius_mm}.csv"
    if own.is_file() and not config.rerun_rig:
        return read_record(own, RIG_COLUMNS), f"leaf-stack rig record {own.name} (written by this study)", False
    if not config.allow_rig_run:
        raise ExleafError(f"no rig record {own} (run study 03 once to write it)")
    df = run_named(spring, "normal", "outer", hanger_radius=radius_mm / 1e3)
    return df, f"leaf-stack rig, outer loop, run by this study ({own.name})", True


def rig_spans(df, n_bins: int = 40):
    """Spans as functions of the seat deflection, from the rig's contact points: the mean of
    the loading and unloading branches in bins of displacement, linearly interpolated.

    Returns ``spans(x) -> (a, b)`` [m] for seat displacements ``x`` [m].
    """
    x = df["displacement"].to_numpy()
    a = df["front_contact_x"].to_numpy()
    b = -df["rear_contact_x"].to_numpy()
    edges = np.linspace(x.min(), x.max(), n_bins + 1)
    idx = np.clip(np.digitize(x, edges) - 1, 0, n_bins - 1)
    centres, a_m, b_m = [], [], []
    for k in range(n_bins):
        sel = idx == k
        if sel.any():
            centres.append(x[sel].mean())
            a_m.append(a[sel].mean())
            b_m.append(b[sel].mean())

    def spans(xq):
        xq = np.asarray(xq, dtype=float)
        return np.interp(xq, centres, a_m), np.interp(xq, centres, b_m)

    return spans


def run(config: Config = Config(), data=None) -> Result:
    """Identify on knife edges, predict every curved hanger with every length model.

    Returns
    -------
    Result
        ``metrics[spring]["<model>/<length model>"]["R=<mm>"]``: :func:`exleaf.analysis.metrics.all_metrics`,
        ``loaded_length_change`` and, for the continuous models, ``error_reduction`` (and for
        ``continuous`` ``target_applies``, ``target_met``); ``curves[(spring, R)]`` for the curved
        hangers: ``table`` (dict of arrays, the study's ``curves_<spring>_R<mm>.csv``), ``record``
        (DataFrame), ``hangers``, ``geometry`` {length model: geometry} and ``predicted``
        {model: {length model: force [N]}}; ``tables["rig_<spring>_R<mm>"]``: the rig records
        run now (to keep); ``texts``: the parameter files.
    """
    result = Result()
    for spring in config.springs:
        if not (data_dir() / "springs" / f"{spring}.json").is_file():
            continue
        spec = load_spring(spring)
        hangers = {r: load_hangers(data_dir() / "hangers" / f"{f}.json") for r, f in config.hanger_files}
        records, origins = {}, {}
        for r, _ in config.hanger_files:
            records[r], origins[r], new = get_record(spring, r, data, config)
            if new:
                result.tables[f"rig_{spring}_R{r}"] = records[r]
        r0 = config.hanger_files[0][0]
        df0, origin0 = records[r0], origins[r0]
        t0, x0, F0 = (df0[c].to_numpy() for c in ("time", "displacement", "force"))
        params = {}
        m_spring = result.metrics.setdefault(spring, {})
        for model in config.models:
            p, report = identify(
                t0, x0, F0, model, layout=TABLE_3_4["normal"], source=f"{config.source} from the {spring} knife-edge outer loop ({origin0})"
            )
            params[model] = p
            result.texts[f"params_{spring}_{model}.json"] = params_to_json(p, {"fit": report.to_dict()})
            m_spring.setdefault(f"{model}/fixed", {})[f"R={r0}"] = dict(
                all_metrics(F0, EPLS(p).simulate(x0), x0),
                loaded_length_change=float(np.ptp(df0["front_contact_x"] - df0["rear_contact_x"]) / TABLE_3_4["normal"].loaded_length),
            )
        for r in config.curved:
            df = records[r]
            x, F = df["displacement"].to_numpy(), df["force"].to_numpy()
            L_rig = (df["front_contact_x"] - df["rear_contact_x"]).to_numpy()
            change = float(np.ptp(L_rig) / hangers[r].layout.loaded_length)
            geo = {name: geometry_for_spring(spec, hangers[r], beam) for name, beam in MODULE_BEAMS.items()}
            geo["continuous-rigL"] = rig_spans(df)
            table = {
                "displacement": x,
                "force_rig": F,
                "loaded_length_rig": L_rig,
                "front_contact_x_rig": df["front_contact_x"].to_numpy(),
                "rear_contact_x_rig": df["rear_contact_x"].to_numpy(),
            }
            for name in MODULE_BEAMS:
                a_m, b_m = geo[name].spans(x)
                table[f"loaded_length_{name}"] = a_m + b_m
            predicted = {}
            for model in config.models:
                p = params[model]
                pred = {"fixed": EPLS(p).simulate(x)}
                for name, g in geo.items():
                    pred[name] = EPLSVariable(p, g).simulate(x)
                m = {}
                for name, Fp in pred.items():
                    m[name] = dict(all_metrics(F, Fp, x), loaded_length_change=change)
                    table[f"force_{model}_{name}"] = Fp
                for name in LENGTH_MODELS[1:]:
                    m[name]["error_reduction"] = 1.0 - m[name]["nrmse"] / m["fixed"]["nrmse"]
                applies = change > config.target_change
                m["continuous"]["target_applies"] = applies
                m["continuous"]["target_met"] = bool(m["continuous"]["error_reduction"] >= config.target_reduction) if applies else None
                for name in LENGTH_MODELS:
                    m_spring.setdefault(f"{model}/{name}", {})[f"R={r}"] = m[name]
                predicted[model] = pred
            result.curves[(spring, r)] = {"table": table, "record": df, "hangers": hangers[r], "geometry": geo, "predicted": predicted}
    if not result.metrics:
        raise ExleafError("no spring description found in data/springs")
    return result


def stage(spec: dict) -> dict:
    """Campaign stage ``hanger``: :func:`run` for the run's spring and EPLS formulation on knife
    edges and on hangers of ``options.radius_mm``, from the rig records study 03 keeps (the
    rig is not run: a missing record fails the run).  The run's own record is not used.

    Metrics: those of ``continuous`` with its ``error_reduction`` and ``loaded_length_change``,
    and ``nrmse_<length model>`` for every length model.
    """
    model = spec["model"]["name"]
    if model not in EPLS_MODELS:
        raise ExleafError(f"the hanger stage needs an EPLS formulation, not {model!r}")
    radius = int(spec["options"]["radius_mm"])
    base = Config()
    files = tuple((r, f) for r, f in base.hanger_files if r in (0, radius))
    config = replace(base, springs=(spec["spring"],), models=(model,), hanger_files=files, allow_rig_run=False)
    t0 = time.perf_counter()
    result = run(config)
    cost = time.perf_counter() - t0
    by_length = {name: result.metrics[spec["spring"]][f"{model}/{name}"][f"R={radius}"] for name in LENGTH_MODELS}
    metrics = {k: v for k, v in by_length["continuous"].items() if k not in ("target_applies", "target_met")}
    metrics.update({f"nrmse_{name}": m["nrmse"] for name, m in by_length.items()})
    row = {"radius_mm": radius, "target_met": by_length["continuous"]["target_met"]}
    return stage_result(metrics, cost, row)
