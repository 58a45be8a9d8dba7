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

from ..fit.identify import identify
from ..fit.reversal import identify_reversal
from ..geometry.hanger_split import fit_vertical_share
from ..geometry.layout_law import continuous_length_from_dict
from ..geometry.stack import load_spring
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
#: ``<spring>_normal_outer`` with this EPLS formulation, the one with the lower NRMSE on the
#: spring's random record in study 00 (identification): elastic-nonlinear for the multi-leaf
#: spring (2.86 % against 2.96 %), elastic-linear for the parabolic spring (1.84 % against
#: 1.85 %, and the seed's choice for a parabolic spring).
VEHICLE_SPRINGS = {"multileaf": "elastic-nonlinear", "parabolic": "elastic-linear"}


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
    params, fit = identify_reversal(
        band,
        records,
        source=f"identified by {IDENTIFIED_BY}: band the "
        f"fixed-length EPLS data/params/{spring}_epls.json; reversal curve fitted to the "
        f"leaf-stack rig record(s) {' and '.join(names)} (normal layout)",
    )
    d = json.loads(params.to_json())
    d["fit"] = {"records": names, "nrmse": [round(v, 10) for v in fit]}
    return json.dumps(d, indent=2) + "\n"


def identify_vehicle_springs(data=None) -> dict:
    """The vehicle's EPLS, Masing and hanger-split files, identified from the springs' rig records.

    Each spring of :data:`VEHICLE_SPRINGS` is identified (:func:`exleaf.fit.identify.identify`) on
    its outer loop at the seed's normal layout (Table 3.4), the layout of its rig records and
    of the vehicle's hangers: ``<spring>_epls`` for the fixed loaded length, and
    ``<spring>_epls_variable`` on ``ξ = s(x)·x`` of the same record for the continuous loaded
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
    for spring, model in VEHICLE_SPRINGS.items():
        name = f"{spring}_normal_outer"
        df = load_record(name, data)
        t, x, F = (df[c].to_numpy() for c in ("time", "displacement", "force"))
        where = record_path(name, data)
        where = f"data/rig/{where.name}" if data is None else str(where)
        what = f"from the leaf-stack rig record {where} (outer loop, {1e3 * x.min():.0f} to {1e3 * x.max():.0f} mm, normal layout)"
        fixed, report = identify(
            t, x, F, model, layout=TABLE_3_4["normal"], source=f"identified by {IDENTIFIED_BY} ({model}, fixed loaded length) {what}"
        )
        texts[f"{spring}_epls"] = params_to_json(fixed, {"fit": report.to_dict()})
        xi = EPLSVariable(fixed, rig_geometry(spring)).xi(x)
        variable, report = identify(
            t,
            xi,
            F,
            model,
            layout=TABLE_3_4["normal"],
            source=f"identified by {IDENTIFIED_BY} ({model}, continuous loaded length: on xi = s(x) x of the spring's hangers) {what}",
        )
        variable = replace(variable, continuous_length=continuous_length_from_dict(rig_continuous_length(spring), data_dir() / "params"))
        texts[f"{spring}_epls_variable"] = params_to_json(variable, {"fit": report.to_dict()})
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


__all__ = [
    "IDENTIFIED_BY",
    "VEHICLE_SPRINGS",
    "identify_vehicle_springs",
    "masing_file",
    "parameter_files",
    "rig_continuous_length",
    "rig_geometry",
    "spring_files",
    "vehicle_data_file",
]
