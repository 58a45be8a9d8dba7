"""The truck's spring laws against the leaf stack: each spring's rig records run by the vehicle's
EPLS and by the baselines the vehicle rung fits (study 06).

The truck has no high-fidelity counterpart, but its springs do: the leaf-stack rig records
``data/rig/<spring>_normal_{outer,signal1,random}.csv``.  The vehicle's fixed-length EPLS (its
parameter file, identified from the outer record) and the baselines fitted to the spring's EPLS
outer loop (:func:`exleaf.experiments.vehicle.build_laws`: the linear spring-damper and Exudyn's
native friction spring) are run on those records by their core laws; NRMSE and the energy error
per cycle against the leaf stack say which law the truck's springs are closest to.
"""

from __future__ import annotations

from ..analysis.metrics import all_metrics
from ..descriptions.vehicle import AXLES
from . import load_record, record_path
from .baselines import BASELINE_LABELS, FRICTION, LINEAR, beats_line

#: The rig records each spring's laws are run on.
RIG_RECORDS = ("outer", "signal1", "random")


def rig_record_metrics(spec, laws: dict) -> dict:
    """NRMSE and energy error of the truck's spring laws on their springs' rig records.

    Parameters
    ----------
    spec : VehicleSpec
    laws : dict
        ``{connector key: {axle: law}}`` (:func:`exleaf.experiments.vehicle.build_laws`); the
        keys ``epls/compiled`` or ``epls/python``, ``linear/python`` and
        ``exudyn-friction/compiled`` that are present are run.

    Returns
    -------
    dict
        ``{axle: {"spring": name, law key: {record: {"nrmse", "energy_error"}}}}`` with law keys
        ``epls``, ``linear``, ``exudyn-friction``; records missing from ``data/rig`` are left out.
    """
    keys = {
        "epls": laws.get("epls/compiled") or laws.get("epls/python"),
        LINEAR: laws.get("linear/python"),
        FRICTION: laws.get(f"{FRICTION}/compiled"),
    }
    out = {}
    for axle in AXLES:
        spring = spec.axles[axle].spring.stack.name
        records = {r: load_record(f"{spring}_normal_{r}") for r in RIG_RECORDS if record_path(f"{spring}_normal_{r}").is_file()}
        out[axle] = {"spring": spring}
        for key, pair in keys.items():
            if pair is None:
                continue
            out[axle][key] = {}
            for r, df in records.items():
                t, x, F = (df[c].to_numpy() for c in ("time", "displacement", "force"))
                m = all_metrics(F, pair[axle].simulate(x, t), x)
                out[axle][key][r] = {"nrmse": m["nrmse"], "energy_error": m["energy_error"]}
    return out


def rig_record_lines(metrics: dict) -> list[str]:
    """Verdict lines of :func:`rig_record_metrics`' result: per axle and baseline, does the
    vehicle's EPLS beat it on NRMSE and energy on every rig record of the spring?"""
    lines = []
    for axle, per in metrics.items():
        for base in (FRICTION, LINEAR):
            if "epls" in per and base in per:
                what = f"{axle} spring ({per['spring']}), the vehicle's EPLS on its rig records"
                lines.append(beats_line(what, per["epls"], per[base], base)[2:])
    return lines


def rig_record_table_rows(metrics: dict) -> list[dict]:
    """One row per axle, record and law of :func:`rig_record_metrics` (NRMSE and energy error in %)."""
    labels = {"epls": "EPLS (vehicle file)", **BASELINE_LABELS}
    return [
        {
            "axle": axle,
            "spring": per["spring"],
            "record": r,
            "law": labels[key],
            "NRMSE [%]": 100 * m["nrmse"],
            "energy error [%]": 100 * m["energy_error"],
        }
        for axle, per in metrics.items()
        for key, by in per.items()
        if key != "spring"
        for r, m in by.items()
    ]


__all__ = ["RIG_RECORDS", "rig_record_lines", "rig_record_metrics", "rig_record_table_rows"]
