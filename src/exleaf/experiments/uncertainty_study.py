"""Study 08's numbers: the uncertainty campaigns' bands, variance shares, widths and coverage.

Three campaigns compute the runs (:mod:`exleaf.experiments.uncertainty`, the truck on ISO 8608
roads; :mod:`exleaf.experiments.uncertainty_leafstack`, one corner of the truck with the leaf
stack itself as the truth, on the first seconds of each drive and, held out, on a later window
of the same drives that was not looked at while the corner was built); their reports write per
road and metric the bands of :func:`exleaf.analysis.spread.spread_table` (``uncertainty.csv``,
``uncertainty_leafstack.csv``) and the coverage (``uncertainty_coverage.json``,
``uncertainty_leafstack_coverage.json``).  :func:`run` reads those files from the
campaigns' results folders and computes what the study shows:

* the coverage of each reference by the total 5–95 % band, counted here from the bands' rows
  (``inside``, ``inside_parameters``) and judged against the target share;
* the variance share of the parameters and of the choice of law, per metric over the roads;
* the widths of the three bands (parameters, laws, total) as fractions of the total band's
  median, per metric over the roads;
* the reference's deviation from the total band's median, as a fraction of that median.

Running the campaigns is the study's job (a face: :mod:`exleaf.studykit.uncertainty`); this
module only reads their results, so it imports no campaign code.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import ExleafError
from . import Result

#: The study reads no records of a ``--data`` folder: its campaigns drive the shipped truck.
NEEDS = None
#: Why ``exleaf studies --data`` does not run the study (one line).
NEEDS_WHY = "needs the shipped truck (data/vehicle/truck_4x2.json, its springs fitted to data/rig): run it without --data"
#: The campaigns: name -> (campaign file in ``campaigns/``, band file, coverage file).
CAMPAIGNS = {
    "truck": ("uncertainty.toml", "uncertainty.csv", "uncertainty_coverage.json"),
    "leafstack": ("uncertainty_leafstack.toml", "uncertainty_leafstack.csv", "uncertainty_leafstack_coverage.json"),
    "leafstack_heldout": ("uncertainty_leafstack_heldout.toml", "uncertainty_leafstack.csv", "uncertainty_leafstack_coverage.json"),
}
#: Target share of roads × metrics with the reference inside the total 5–95 % band, when the
#: coverage file names none.
TARGET = 0.85
#: The three bands of a row: source -> (low, high) columns.
BANDS = {"parameters": ("parameters_p5", "parameters_p95"), "laws": ("laws_p5", "laws_p95"), "total": ("total_p5", "total_p95")}


@dataclass(frozen=True)
class Config:
    """Where the campaigns' results are.

    Attributes
    ----------
    truck : str
        Results folder of ``campaigns/uncertainty.toml`` (holds ``uncertainty.csv``).
    leafstack : str
        Results folder of ``campaigns/uncertainty_leafstack.toml``.
    leafstack_heldout : str
        Results folder of ``campaigns/uncertainty_leafstack_heldout.toml`` (the held-out window).
    """

    truck: str = ""
    leafstack: str = ""
    leafstack_heldout: str = ""


def read_bands(folder, name: str) -> tuple[pd.DataFrame, dict]:
    """``(bands, coverage file)`` of campaign ``name`` (a key of :data:`CAMPAIGNS`) in ``folder``.

    Raises
    ------
    ExleafError
        The folder holds no band file or it has no rows (the campaign did not run, or all its
        runs failed).
    """
    _, csv, js = CAMPAIGNS[name]
    path = Path(folder) / csv
    if not path.is_file():
        raise ExleafError(f"{path} not found: run campaigns/{CAMPAIGNS[name][0]} into {folder} first")
    bands = pd.read_csv(path)
    if bands.empty:
        raise ExleafError(f"{path} has no rows: the campaign's runs failed (see its runs.csv)")
    bands["inside"] = bands["inside"].astype(str).str.lower().isin(("true", "1", "1.0"))
    bands["inside_parameters"] = bands["inside_parameters"].astype(str).str.lower().isin(("true", "1", "1.0"))
    cover = json.loads((Path(folder) / js).read_text()) if (Path(folder) / js).is_file() else {}
    return bands, cover


def coverage(bands: pd.DataFrame, target: float = TARGET) -> dict:
    """The reference's coverage, counted from the band rows that have a reference value.

    Returns
    -------
    dict
        ``cases``, ``inside`` (rows inside the total band), ``share`` (their fraction),
        ``share_parameters`` (inside the parameter band alone), ``target``, ``met``
        (``share >= target``), ``by_metric`` (fraction of roads inside, per metric),
        ``outside`` (``"metric on road"`` of each row outside).
    """
    rows = bands[np.isfinite(bands["reference_value"].astype(float))]
    n = len(rows)
    share = float(rows["inside"].mean()) if n else float("nan")
    return {
        "cases": n,
        "inside": int(rows["inside"].sum()),
        "share": share,
        "share_parameters": float(rows["inside_parameters"].mean()) if n else float("nan"),
        "target": float(target),
        "met": bool(n and share >= target),
        "by_metric": {m: float(g["inside"].mean()) for m, g in rows.groupby("metric", sort=False)},
        "outside": [f"{r.metric} on {r.road}" for r in rows.itertuples() if not r.inside],
    }


def relative_to_median(bands: pd.DataFrame) -> pd.DataFrame:
    """Per row: each band's width and the reference's deviation, as fractions of the total
    band's median (``width_parameters``, ``width_laws``, ``width_total``, ``deviation``)."""
    med = bands["total_median"].astype(float).abs().replace(0.0, np.nan)
    out = bands[["road", "metric"]].copy()
    for source, (lo, hi) in BANDS.items():
        out[f"width_{source}"] = (bands[hi] - bands[lo]) / med
    out["deviation"] = (bands["reference_value"] - bands["total_median"]) / med
    return out


def widths(bands: pd.DataFrame) -> pd.DataFrame:
    """Per metric (in the bands' order), over the roads: the median and largest width of each
    band and the median variance shares, all fractions (of the total band's median for the
    widths)."""
    rel = relative_to_median(bands)
    rows = []
    for metric, g in rel.groupby("metric", sort=False):
        b = bands[bands["metric"] == metric]
        row = {"metric": metric}
        for source in BANDS:
            row[f"width_{source}_median"] = float(g[f"width_{source}"].median())
            row[f"width_{source}_max"] = float(g[f"width_{source}"].max())
        row["share_parameters_median"] = float(b["share_parameters"].median())
        row["share_laws_median"] = float(b["share_laws"].median())
        rows.append(row)
    return pd.DataFrame(rows)


def _summary(bands: pd.DataFrame, cover_file: dict) -> dict:
    """The metrics of one campaign (see :func:`run`)."""
    target = float(cover_file.get("target", TARGET))
    cover = coverage(bands, target)
    rel = relative_to_median(bands)
    shares = bands["share_parameters"].astype(float)
    return {
        "reference": str(bands["reference"].iloc[0]),
        "laws_in_band": sorted({law for text in bands["laws_in_band"].astype(str) for law in text.split("+") if law}),
        "roads": list(dict.fromkeys(bands["road"])),
        "draws": int(bands["n_draws"].max()),
        "coverage": cover,
        "share_parameters": {"median": float(shares.median()), "max": float(shares.max()), "mean": float(shares.mean())},
        "width_total": {"median": float(rel["width_total"].median()), "max": float(rel["width_total"].max())},
        "width_parameters": {"median": float(rel["width_parameters"].median()), "max": float(rel["width_parameters"].max())},
        "deviation": {
            "median_abs": float(rel["deviation"].abs().median()),
            "min": float(rel["deviation"].min()),
            "max": float(rel["deviation"].max()),
        },
        "without_law": dict(cover_file.get("without_law", {})),
        "leaf_inertia": dict(cover_file.get("leaf_inertia", {})),
        "by_reference": {k: v.get("total") for k, v in cover_file.get("by_reference", {}).items()},
    }


def run(config: Config = Config(), data=None) -> Result:
    """Read the campaigns' bands and compute the study's tables and metrics.

    Parameters
    ----------
    config : Config
    data : ignored
        The study needs the shipped truck (:data:`NEEDS_WHY`).

    Returns
    -------
    Result
        ``tables``: per campaign (a key of :data:`CAMPAIGNS`) its band file as read (SI units)
        and ``<name>_widths`` (:func:`widths`); ``leafstack_relative`` and
        ``leafstack_heldout_relative`` (:func:`relative_to_median`); ``metrics``: per campaign
        the reference, the laws in the band, the roads, the draws, the coverage (:func:`coverage`), the parameters' variance
        share, the total and parameter band widths and the reference's deviation (fractions),
        and from the coverage files the coverage without each law, with each law as the
        reference, and the leaf stack's seat force out of balance with its hangers (``leaf_inertia``).
    """
    tables, metrics = {}, {}
    for name in CAMPAIGNS:
        folder = getattr(config, name)
        if not folder:
            raise ExleafError(f"Config.{name}: no results folder of campaigns/{CAMPAIGNS[name][0]} given")
        bands, cover_file = read_bands(folder, name)
        tables[name] = bands
        tables[f"{name}_widths"] = widths(bands)
        metrics[name] = _summary(bands, cover_file)
    for name in ("leafstack", "leafstack_heldout"):
        tables[f"{name}_relative"] = relative_to_median(tables[name])
    return Result(metrics=metrics, tables=tables)


__all__ = ["BANDS", "CAMPAIGNS", "NEEDS", "NEEDS_WHY", "TARGET", "Config", "coverage", "read_bands", "relative_to_median", "run", "widths"]
