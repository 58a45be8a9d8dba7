"""The vehicle's spring files from the springs' rig records: the data chain of the vehicle rung.

The vehicle file (``data/vehicle/truck_4x2.json``) names its springs' parameter and hanger-split
files, and each file names the rig record it was identified from.  :func:`identify_vehicle_springs`
redoes that identification and returns the files' texts; it writes nothing: the face that
regenerates the rig records (study 00) writes them where :func:`vehicle_data_file` says
(:func:`spring_files`), and study 06 checks the shipped files against them
(:func:`parameter_files`).
"""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np

from ..fit.auto import CANDIDATES, TIE, TIE_ABSOLUTE, best_epls
from ..fit.covariance import epls_covariance
from ..fit.identify import identify
from ..fit.reversal import identify_reversal
from ..geometry.hanger_split import fit_vertical_share
from ..geometry.layout_law import continuous_length_from_dict
from ..geometry.stack import load_spring
from ..io import atomic_write_text
from ..laws.epls_variable import EPLSVariable
from ..params import TABLE_3_4, params_to_json
from ..paths import data_dir
from . import load_record, record_path
from .suspension.connectors import MASING_RECORDS

#: The name the files' ``source`` gives the identification (the function is reachable under
#: it: :mod:`exleaf.experiments.vehicle` re-exports it), kept so that the shipped files stay
#: what the identification gives.
IDENTIFIED_BY = "exleaf.experiments.vehicle.identify_vehicle_springs"

#: The vehicle's springs: ``data/params/<spring>_epls.json`` is identified from the rig record
#: ``<spring>_normal_outer`` as the EPLS variant :func:`choose_variant` takes on that record.
VEHICLE_SPRINGS = ("multileaf", "parabolic")


def choose_variant(t, x, F, source: str = ""):
    """The EPLS variant of a spring's outer loop: :func:`exleaf.fit.auto.best_epls` among every
    EPLS formulation, envelope (lines, curves) and transition (linear, exponential) — all carried
    by the continuous-length law (:class:`~exleaf.laws.epls_variable.EPLSVariable`: EPLS in ``ξ``)
    and by the compiled connector, so the truck can take any of them.

    Parameters
    ----------
    t, x, F : numpy.ndarray
        The outer loop: time [s], seat displacement [m], force [N] (compression negative).
    source : str
        Text for the parameters' ``source`` field.

    Returns
    -------
    name : str
        The winner (a key of :data:`exleaf.fit.auto.CANDIDATES`).
    params, report : EPLSParams, FitReport
        Its fit on the whole record.
    choice : dict
        For the file's ``fit`` block: ``chosen``, ``rule`` and ``table`` (NRMSE and parameter
        count of every variant on the record).
    """
    name, fits, table = best_epls(t, x, F, source=source, layout=TABLE_3_4["normal"])
    choice = {
        "chosen": name,
        "by": "exleaf.fit.auto.best_epls",
        "rule": f"lowest NRMSE on the whole record; within {100 * TIE:g} % (or {TIE_ABSOLUTE:g} of the force range) the fewer parameters",
        "table": [{"law": r["law"], "nrmse": round(r["nrmse"], 10), "parameters": r["parameters"]} for r in table],
    }
    return name, *fits[name], choice


def rig_continuous_length(spring: str) -> dict:
    """The ``continuous_length`` block (a parameter file's form) of ``spring``'s rig records: its
    stack, named as in ``data/springs``, on its own hangers at the normal layout."""
    lay = TABLE_3_4["normal"]
    return {
        "hangers": {
            "layout": {"a": lay.a, "b": lay.b},
            "hangers": {"kind": "arc", "radius": load_spring(spring).hangers.radius},
            "source": f"the hangers of data/springs/{spring}.json at the normal layout",
        },
        "beam": {"stack": spring},
    }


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
    params, fit, covariance = identify_reversal(
        band,
        records,
        source=f"identified by {IDENTIFIED_BY}: band the "
        f"fixed-length EPLS data/params/{spring}_epls.json; reversal curve fitted to the "
        f"leaf-stack rig record(s) {' and '.join(names)} (normal layout)",
        covariance=True,
    )
    d = json.loads(params.to_json())
    d["fit"] = {"records": names, "nrmse": [round(v, 10) for v in fit], "covariance": covariance}
    return json.dumps(d, indent=2) + "\n"


def identify_vehicle_springs(data=None) -> dict:
    """The vehicle's EPLS, Masing and hanger-split files, identified from the springs' rig records.

    Each spring of :data:`VEHICLE_SPRINGS` is identified (:func:`exleaf.fit.identify.identify`, as
    the EPLS variant :func:`choose_variant` takes on the record) on its outer loop at the seed's
    normal layout (Table 3.4), the layout of its rig records and of the vehicle's hangers:
    ``<spring>_epls`` for the fixed loaded length, and ``<spring>_epls_variable`` (the same
    variant) on ``ξ = s(x)·x`` of the same record for the continuous loaded
    length (a continuous-length parameter file: it names the rig's hangers, so ``exleaf simulate``
    follows them too) (as study 05 does: the record already holds the loaded length's change, which the
    fixed-length parameters would otherwise count twice); ``<spring>_masing``, the Masing law in
    the fixed-length band (:func:`masing_file`); and ``<spring>_hanger_split``, the
    front hanger's share of the vertical seat force fitted to the same record's hanger forces
    (``data/hanger_splits/<spring>.json``, the vehicle's hanger split: :func:`exleaf.geometry.hanger_split.fit_vertical_share`).

    Parameters
    ----------
    data : path, optional
        Folder of the records (default ``data/rig``).

    Returns
    -------
    dict
        ``{file stem: JSON text of the parameter file}`` (with the fit report under ``fit``).
    """
    texts = {}
    for spring in VEHICLE_SPRINGS:
        name = f"{spring}_normal_outer"
        df = load_record(name, data)
        t, x, F = (df[c].to_numpy() for c in ("time", "displacement", "force"))
        where = record_path(name, data)
        where = f"data/rig/{where.name}" if data is None else str(where)
        what = f"from the leaf-stack rig record {where} (outer loop, {1e3 * x.min():.0f} to {1e3 * x.max():.0f} mm, normal layout)"
        variant, fixed, report, choice = choose_variant(t, x, F)
        chosen = f"{variant}, the EPLS variant exleaf.fit.auto.best_epls takes on the outer loop"
        fixed = replace(fixed, source=f"identified by {IDENTIFIED_BY} ({chosen}; fixed loaded length) {what}")
        if report.covariance is None:
            report.covariance = epls_covariance(t, x, F, fixed).block()
        texts[f"{spring}_epls"] = params_to_json(fixed, {"fit": {**report.to_dict(), "variant": choice}})
        xi = EPLSVariable(fixed, rig_geometry(spring)).xi(x)
        variable, report = identify(
            t,
            xi,
            F,
            layout=TABLE_3_4["normal"],
            source=f"identified by {IDENTIFIED_BY} ({variant}, the fixed-length file's variant; "
            f"continuous loaded length: on xi = s(x) x of the spring's hangers) {what}",
            **CANDIDATES[variant][1],
        )
        if report.covariance is None:
            report.covariance = epls_covariance(t, xi, F, variable).block()
        variable = replace(variable, continuous_length=continuous_length_from_dict(rig_continuous_length(spring), data_dir() / "params"))
        texts[f"{spring}_epls_variable"] = params_to_json(
            variable, {"fit": {**report.to_dict(), "variant": {"chosen": variant, "by": "the fixed-length file's choice"}}}
        )
        texts[f"{spring}_masing"] = masing_file(spring, fixed, df, data)
        share, misfit = fit_vertical_share(F, df["front_force_y"].to_numpy(), df["rear_force_y"].to_numpy())
        texts[f"{spring}_hanger_split"] = (
            json.dumps(
                {
                    "name": spring,
                    "vertical_share": round(share, 10),
                    "fit_nrmse": round(misfit, 10),
                    "source": "the front hanger's share of the vertical seat force, least squares "
                    f"(exleaf.geometry.hanger_split.fit_vertical_share) on the hanger forces of the leaf-stack rig record {where} "
                    f"(identified by {IDENTIFIED_BY})",
                },
                indent=2,
            )
            + "\n"
        )
    return texts


def vehicle_data_file(stem: str):
    """Where the vehicle keeps the file ``stem`` of :func:`identify_vehicle_springs`: parameter files in
    ``data/params/<stem>.json``, hanger splits in ``data/hanger_splits/<spring>.json``."""
    if stem.endswith("_hanger_split"):
        return data_dir() / "hanger_splits" / f"{stem[: -len('_hanger_split')]}.json"
    return data_dir() / "params" / f"{stem}.json"


#: relative tolerance of a number in a parameter file against its fresh identification: a
#: determined fit reproduces to about 1e-7 across linear-algebra kernels
SAME_FIT = 1e-6

#: ... of a standard error (a statistic from a finite-difference Jacobian)
SAME_STD_ERROR = 1e-3


def _covariance_mismatches(shipped, fresh, where: str) -> list[str]:
    try:
        a = np.array(shipped, dtype=float)
        b = np.array(fresh, dtype=float)
    except (TypeError, ValueError):
        return [where]
    if a.shape != b.shape or a.ndim != 2 or not np.array_equal(np.isnan(a), np.isnan(b)):
        return [where]
    scale = np.sqrt(np.abs(np.outer(np.diag(b), np.diag(b))))
    bad = np.abs(np.nan_to_num(a) - np.nan_to_num(b)) > SAME_STD_ERROR * scale + 1e-300
    return [f"{where}[{i}][{j}]" for i, j in zip(*np.nonzero(bad))]


def identification_mismatches(shipped, fresh, where: str = "") -> list[str]:
    """Where the parameter file ``shipped`` differs from the fresh identification ``fresh``.

    Both are parsed JSON.  Text, flags and structure must be equal; a number must agree within
    :data:`SAME_FIT` relative (:data:`SAME_STD_ERROR` for a ``std_error``), with an absolute
    floor of 1e-12 in its unit; a covariance matrix (``...covariance.matrix``, and its
    coordinates' ``matrix``) entry by entry within :data:`SAME_STD_ERROR` of
    ``sqrt(C_ii C_jj)`` (a near-zero correlation has no relative precision).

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
    if where.endswith("matrix") and "covariance" in where and isinstance(shipped, list) and isinstance(fresh, list):
        return _covariance_mismatches(shipped, fresh, where)
    if isinstance(shipped, dict) and isinstance(fresh, dict):
        if set(shipped) != set(fresh):
            return [where or "(keys)"]
        return [m for key in shipped for m in identification_mismatches(shipped[key], fresh[key], f"{where}.{key}" if where else key)]
    if isinstance(shipped, list) and isinstance(fresh, list):
        if len(shipped) != len(fresh):
            return [where]
        return [m for i, (a, b) in enumerate(zip(shipped, fresh)) for m in identification_mismatches(a, b, f"{where}[{i}]")]
    return [] if shipped == fresh else [where]


def parameter_files() -> dict:
    """``{file stem: {"file", "equals_identification", "source"}}`` of the vehicle's parameter
    files; ``equals_identification``: the file is its fresh identification within
    :func:`identification_mismatches`' tolerances."""
    out = {}
    for stem, text in identify_vehicle_springs().items():
        path = vehicle_data_file(stem)
        same = path.is_file() and not identification_mismatches(json.loads(path.read_text()), json.loads(text))
        out[stem] = {"file": f"data/{path.parent.name}/{path.name}", "equals_identification": same, "source": json.loads(text)["source"]}
    return out


def spring_files(data=None) -> dict:
    """``{path: JSON text}``: the files :func:`identify_vehicle_springs` gives, where the vehicle
    file looks for them (:func:`vehicle_data_file`); for the face that writes them."""
    return {vehicle_data_file(stem): text for stem, text in identify_vehicle_springs(data).items()}


def write_spring_files() -> list:
    """Write :func:`spring_files` of the shipped rig records (``data/rig``) where the vehicle file
    looks for them, from the records alone (no rig run): study 00a does it after the rig, and
    ``python studies/00_rig_data.py --springs-only`` does only this.

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    files = spring_files()
    for path, text in files.items():
        atomic_write_text(path, text)
    return list(files)


__all__ = [
    "IDENTIFIED_BY",
    "VEHICLE_SPRINGS",
    "choose_variant",
    "identify_vehicle_springs",
    "masing_file",
    "parameter_files",
    "rig_continuous_length",
    "rig_geometry",
    "spring_files",
    "write_spring_files",
    "vehicle_data_file",
]
