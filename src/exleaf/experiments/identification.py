"""Identification (not a rung: what every rung starts from): EPLS from an outer loop, checked on
a record the identification never saw.

Seed §2.3.2 and §3.1 pick the EPLS properties by hand; :func:`exleaf.fit.identify.identify` does it
automatically.  The records are those kept aside (:mod:`exleaf.experiments.aside`: Fancher-type springs
with sensor noise, not EPLS at all) and, when present, the rig's outer loop and random input.
Each spring is identified as every fit variant of :data:`FIT_VARIANTS` (formulation, envelope,
transition).

:func:`run` is study 00 (identification); :func:`identify_variant` is shared with study 01.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import pandas as pd

from ..analysis.metrics import all_metrics
from ..analysis.signals import Signal
from ..errors import ExleafError
from ..fit.auto import CANDIDATES, EPLS_CANDIDATES, best_epls, fit_kind, identify_auto
from ..fit.identify import identify
from ..laws import EPLS
from ..laws.registry import load_law, make_law
from ..params import params_to_json
from ..paths import data_dir
from . import Result, load_record, record_path
from .aside import ASIDE_SPRINGS, aside_record

#: Fit variants by name: the options of :func:`exleaf.fit.identify.identify` (formulation, envelope
#: lines or curves, linear or exponential transition of elastic-nonlinear).
FIT_VARIANTS = {
    "elastic-linear": {"model": "elastic-linear"},
    "elastic-nonlinear": {"model": "elastic-nonlinear"},
    "elastic-nonlinear-exp": {"model": "elastic-nonlinear", "transition": "exponential"},
    "elastic-linear-curve": {"model": "elastic-linear", "envelope": "curve"},
    "elastic-nonlinear-curve-exp": {"model": "elastic-nonlinear", "envelope": "curve", "transition": "exponential"},
}


def identify_variant(time, displacement, force, variant: str, **options):
    """:func:`exleaf.fit.identify.identify` with the options of fit variant ``variant``
    (:data:`FIT_VARIANTS`, or any EPLS candidate of :data:`exleaf.fit.auto.CANDIDATES`, such as
    the vehicle's ``elastic-nonlinear-curve``); ``options`` (``layout``, ``source``, ...) are passed on.

    Returns
    -------
    params : EPLSParams
    report : FitReport
    """
    if variant not in EPLS_CANDIDATES:
        raise ExleafError(f"unknown fit variant {variant!r}; known: {', '.join(EPLS_CANDIDATES)}")
    return identify(time, displacement, force, **CANDIDATES[variant][1], **options)


#: The records :func:`run` reads from a user's ``data`` folder with the default :class:`Config`, as the
#: study's ``exleaf studies --data`` check reads them (:mod:`exleaf.studykit.needs`, without importing this).
NEEDS = {"any": ["multileaf_normal_{outer,random}", "parabolic_normal_{outer,random}"]}


@dataclass(frozen=True)
class Config:
    """The identification case.

    Attributes
    ----------
    models : tuple of str
        Fit variants (:data:`FIT_VARIANTS`).
    rig_springs : tuple of str
        Springs whose ``<spring>_normal_outer`` and ``_random`` records are used when both exist.
    source : str
        Who identified the parameters (the start of their ``source`` field).
    closest : bool
        Also compare every law kind with the leaf stack on every rig record (:func:`closest_law`).
    """

    models: tuple = tuple(FIT_VARIANTS)
    rig_springs: tuple = ("multileaf", "parabolic")
    source: str = "exleaf study 00"
    closest: bool = True


def records(config: Config, data=None):
    """``(name, (outer Signal, force), (random Signal, force), description)`` of every spring:
    the aside records, then the rig springs with both records in ``data`` (or ``data/rig``)."""
    for name, (_, _, character) in ASIDE_SPRINGS.items():
        yield name, aside_record(name, "outer"), aside_record(name, "random"), f"aside record: {character}"
    for spring in config.rig_springs:
        if all(record_path(f"{spring}_normal_{sig}", data).is_file() for sig in ("outer", "random")):
            pair = []
            for sig in ("outer", "random"):
                df = load_record(f"{spring}_normal_{sig}", data)
                pair.append((Signal(df["time"].to_numpy(), df["displacement"].to_numpy(), sig), df["force"].to_numpy()))
            yield spring, pair[0], pair[1], "leaf-stack rig record" if not data else "user record"


def run(config: Config = Config(), data=None) -> Result:
    """Identify every fit variant from each outer loop; predict the outer loop and random input.

    Returns
    -------
    Result
        ``metrics[spring][variant]``: ``{"outer_fit": ..., "random": ...}`` of
        :func:`exleaf.analysis.metrics.all_metrics`; ``curves[spring]``: ``outer`` and ``random``
        ``(Signal, force)`` and ``predicted`` {variant: (outer force, random force)} [N];
        ``texts``: the parameter files; ``tables["warnings"]``: one row per warning of a fit
        report (spring, variant, warning: a parameter at a bound or not determined by the
        record).
    """
    result = Result()
    warnings = []
    for name, (so, Fo), (sr, Fr), what in records(config, data):
        result.metrics[name] = {}
        result.curves[name] = {"outer": (so, Fo), "random": (sr, Fr), "predicted": {}}
        for variant in config.models:
            params, report = identify_variant(so.time, so.displacement, Fo, variant, source=f"{config.source} from {name} outer loop ({what})")
            result.texts[f"params_{name}_{variant}.json"] = params_to_json(params, {"fit": report.to_dict()})
            Fp_o = EPLS(params).simulate(so.displacement)
            Fp_r = EPLS(params).simulate(sr.displacement)
            result.metrics[name][variant] = {"outer_fit": all_metrics(Fo, Fp_o, so.displacement), "random": all_metrics(Fr, Fp_r, sr.displacement)}
            result.curves[name]["predicted"][variant] = (Fp_o, Fp_r)
            warnings += [{"spring": name, "variant": variant, "warning": w} for w in report.warnings()]
    result.tables["warnings"] = pd.DataFrame(warnings, columns=["spring", "variant", "warning"])
    if config.closest and not data:
        result.tables["closest_law"], result.tables["auto_pick"] = closest_law(config)
    return result


#: The rig records every law is checked on (the first one is the one identified from).
CLOSEST_RECORDS = ("outer", "signal1", "random")


def closest_law(config: Config = Config()):
    """Every law kind identified from the leaf-stack rig's outer loop, checked on every rig record.

    Laws: the vehicle's EPLS (``data/params/<spring>_epls.json``, as the data chain writes it), the
    EPLS variant that :func:`exleaf.fit.auto.best_epls` takes on the outer loop among the six of
    :data:`exleaf.fit.auto.CANDIDATES` (the data chain's rule, so the two rows agree while the
    files are current), the Masing law in that variant's band, Fancher's law and
    Exudyn's native friction spring (each fitted on the whole outer loop by
    :func:`exleaf.fit.auto.fit_kind`).

    Returns
    -------
    table : pandas.DataFrame
        One row per spring, record and law: ``spring``, ``record``, ``law``, ``detail`` (the
        variant or file), ``nrmse``, ``energy_error`` (per cycle; NaN without a complete cycle).
    picks : pandas.DataFrame
        Per spring what ``--model auto`` picks from the outer loop (``winner``, its held-out NRMSE)
        and the variant the vehicle file holds (``vehicle_file``; ``vehicle_rule``, ``vehicle_by``:
        how the data chain chose it, from the file's ``fit.variant``).
    """
    rows, picks = [], []
    for spring in config.rig_springs:
        if not all(record_path(f"{spring}_normal_{r}").is_file() for r in CLOSEST_RECORDS):
            continue
        recs = {r: load_record(f"{spring}_normal_{r}") for r in CLOSEST_RECORDS}
        o = recs["outer"]
        t, x, F = o["time"].to_numpy(), o["displacement"].to_numpy(), o["force"].to_numpy()
        src = f"{config.source} from the {spring} rig outer loop"
        best, epls, _ = best_epls(t, x, F, source=src)
        vehicle_file = data_dir() / "params" / f"{spring}_epls.json"
        laws = [
            ("EPLS, vehicle file", vehicle_file.name, load_law(vehicle_file)),
            ("EPLS, from the outer loop", best, make_law(epls[best][0])),
            ("Masing", "band: best EPLS variant", make_law(fit_kind("masing", t, x, F, src, epls)[0])),
            ("Fancher", "closed form", make_law(fit_kind("fancher", t, x, F, src)[0])),
            ("native friction spring", "exudyn-friction", make_law(fit_kind("exudyn-friction", t, x, F, src)[0])),
        ]
        for record, df in recs.items():
            xr, Fr = df["displacement"].to_numpy(), df["force"].to_numpy()
            for law, detail, model in laws:
                m = all_metrics(Fr, model.simulate(xr), xr)
                rows.append(
                    {"spring": spring, "record": record, "law": law, "detail": detail, "nrmse": m["nrmse"], "energy_error": m["energy_error"]}
                )
        _, fit = identify_auto(t, x, F, source=src)
        won = {r["law"]: r for r in fit["auto"]["table"]}[fit["auto"]["winner"]]
        chosen = json.loads(vehicle_file.read_text())["fit"].get("variant", {})
        picks.append(
            {
                "spring": spring,
                "winner": fit["auto"]["winner"],
                "nrmse_held_out": won["nrmse_held_out"],
                "vehicle_file": chosen.get("chosen", load_law(vehicle_file).params.model),
                "vehicle_rule": chosen.get("rule", "written by hand"),
                "vehicle_by": chosen.get("by", ""),
            }
        )
    return (
        pd.DataFrame(rows, columns=["spring", "record", "law", "detail", "nrmse", "energy_error"]),
        pd.DataFrame(picks, columns=["spring", "winner", "nrmse_held_out", "vehicle_file", "vehicle_rule", "vehicle_by"]),
    )
