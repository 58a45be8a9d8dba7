"""The campaign report's part for the ``uncertainty-leafstack`` stage: the bands against the truth.

From the stage's runs (one row per parameter draw, law or leaf-stack run, per road: one corner
of the truck, :mod:`exleaf.experiments.uncertainty_leafstack`) it writes

* ``uncertainty_leafstack.csv``: per road and metric the parameter, law and total bands (median,
  5 and 95 %), the variance shares and the leaf stack's value with whether it lies in the total
  band (``inside``) and in the parameter band alone (``inside_parameters``), the bands' relative
  widths (:func:`exleaf.campaign.uncertainty_report.band_widths`); SI units;
* ``uncertainty_leafstack_coverage.json``: the share of roads × metrics with the leaf stack
  inside the total band and inside the parameter band, the target, the laws in the band, the
  roads, the draws and the source of their covariance, the bands' median relative widths, and
  the leaf stack's static sag beside each law's static deflection;
* the figure ``figures/uncertainty_leafstack.png`` (:func:`exleaf.campaign.uncertainty_report.figure`
  with the leaf stack as the reference cross).

The leaf stack is never part of the band: it is the spring the laws were fitted to, the truth
the band claims to contain.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from ..analysis.spread import spread_table
from ..io import atomic_write_text, frame_to_csv_text
from .uncertainty_report import TARGET, band_widths, draw_covariance, figure

STAGE = "uncertainty-leafstack"
#: the reference's name in the bands (the leaf stack's runs)
REFERENCE = "leafstack"
#: the stage's metrics (those of :mod:`exleaf.experiments.uncertainty_leafstack`: the campaign package
#: imports no experiment; the stage's test checks that the two agree)
METRICS = ("a_w", "del_seat_force", "del_front_vertical", "del_rear_vertical", "peak_seat_force")


def stage_runs(table: pd.DataFrame) -> pd.DataFrame:
    """The stage's finished runs, the leaf stack's as the law :data:`REFERENCE` (empty when
    there are none)."""
    if "stage" not in table.columns:
        return table.iloc[0:0]
    ok = table[(table["stage"] == STAGE) & (table["status"] == "ok")].copy()
    if ok.empty:
        return ok
    ok["admitted"] = ok["admitted"].astype(str).str.lower().isin(("true", "1", "1.0"))
    stack = ok["source"] == REFERENCE
    ok.loc[stack, "law"], ok.loc[stack, "source"], ok.loc[stack, "admitted"] = REFERENCE, "law", True
    return ok


def _static(runs: pd.DataFrame) -> dict:
    """Static seat deflection [m] of each law and of the leaf stack (first road's run)."""
    if "static_deflection" not in runs.columns:
        return {}
    laws = runs[runs["source"] == "law"].drop_duplicates("law")
    return {str(r["law"]): float(r["static_deflection"]) for _, r in laws.iterrows()}


def _leaf_inertia(runs: pd.DataFrame) -> dict:
    """Per road, the leaf stack's seat force out of balance with its hangers' vertical forces
    (the leaves' inertia): rms [N], as a share of the seat force's DEL, and the same rms of the
    nominal EPLS connector with the leaves' consistent mass (``connector``; absent for runs of a
    massless connector)."""
    if "leaf_inertia_rms" not in runs.columns:
        return {}
    rms = pd.to_numeric(runs["leaf_inertia_rms"], errors="coerce")
    nominal = runs[(runs["source"] == "law") & (runs["law"] == "epls")]
    connector = {str(r["road"]): float(rms[i]) for i, r in nominal.iterrows() if np.isfinite(rms[i])}
    out = {}
    for i, r in runs[runs["law"] == REFERENCE].iterrows():
        if np.isfinite(rms[i]):
            road = str(r["road"])
            out[road] = {"rms": float(rms[i]), "of_seat_force_del": float(rms[i]) / float(r["del_seat_force"])}
            if road in connector:
                out[road]["connector"] = connector[road]
    return out


def _without_each_law(runs: pd.DataFrame, laws, metrics) -> dict:
    """``{law: coverage of the total band without that law}``: how much the check rests on
    each law of the band (the drawn law's nominal run stays: it centres the deviations)."""
    out = {}
    for law in laws:
        if law != "epls":
            out[law] = spread_table(runs[runs["law"] != law], "epls", REFERENCE, metrics)[1]["total"]
    return out


def leafstack_outputs(folder, table: pd.DataFrame) -> tuple[list, list]:
    """Write ``uncertainty_leafstack.csv`` and ``uncertainty_leafstack_coverage.json`` into
    ``folder``.

    Returns
    -------
    files : list of Path
    figures : list of ``(name, title, figure)``
        Empty without runs of the stage or without a leaf-stack run.
    """
    runs = stage_runs(table)
    if runs.empty or not runs["law"].eq(REFERENCE).any():
        return [], []
    folder = Path(folder)
    metrics = [m for m in METRICS if m in runs.columns]
    summary, cover = spread_table(runs, "epls", REFERENCE, metrics)
    summary, widths = band_widths(summary)
    cover = dict(
        cover,
        covariance=draw_covariance(runs),
        width=widths,
        band="total: every admitted law carrying the parameter deviations of the drawn EPLS (exleaf.analysis.spread)",
        target=TARGET,
        met=bool(cover["total"] >= TARGET) if cover["cases"] else None,
        draws=int(runs["source"].eq("parameters").sum() // max(runs["road"].nunique(), 1)),
        roads=list(dict.fromkeys(runs["road"])),
        by_metric={m: float(summary.loc[summary["metric"] == m, "inside"].mean()) for m in metrics},
        static_deflection=_static(runs),
        without_law=_without_each_law(runs, cover["laws"], metrics),
        leaf_inertia=_leaf_inertia(runs),
    )
    atomic_write_text(folder / "uncertainty_leafstack.csv", frame_to_csv_text(summary))
    atomic_write_text(folder / "uncertainty_leafstack_coverage.json", json.dumps(cover, indent=2, default=float) + "\n")
    title = (
        f"Uncertainty on the leaf stack (the truck's rear corner): the leaf stack inside the total 5–95 % band on "
        f"{100 * cover['total']:.0f} % of {cover['cases']} roads × metrics, inside the parameter band on "
        f"{100 * cover['parameters']:.0f} % (target {100 * TARGET:.0f} %)"
    )
    fig = figure(summary, runs, REFERENCE)
    return [folder / "uncertainty_leafstack.csv", folder / "uncertainty_leafstack_coverage.json"], [("uncertainty_leafstack.png", title, fig)]


def _width_text(cover: dict) -> str:
    w = cover.get("width") or {}
    if not w:
        return ""
    return (
        f" Draws from the {'/'.join(cover.get('covariance', ['fit']))} covariance; median band width "
        f"{100 * w['total']:.1f} % of the median (parameters alone {100 * w['parameters']:.1f} %)."
    )


def leafstack_markdown(cover: dict) -> list[str]:
    """The summary's lines for a coverage dict of :func:`leafstack_outputs` (empty for none)."""
    if not cover:
        return []
    worst = sorted((v, m) for m, v in cover.get("by_metric", {}).items())
    static = cover.get("static_deflection", {})
    lines = [
        "## Uncertainty on the leaf stack",
        "",
        "One corner of the truck (its rear spring under the corner's sprung mass, the axle on the "
        "enveloped road), with the connector laws and with the leaf stack itself as the truth. "
        f"The leaf stack inside the total 5–95 % band on {100 * cover['total']:.0f} % of {cover['cases']} "
        f"roads × metrics, inside the parameter band alone on {100 * cover['parameters']:.0f} % "
        f"(target {100 * cover['target']:.0f} %: {'met' if cover.get('met') else '**missed**'}); "
        f"bands: `uncertainty_leafstack.csv`, coverage: `uncertainty_leafstack_coverage.json`." + _width_text(cover),
        "",
    ]
    if cover.get("without_law"):
        lines += [
            "Without one law in the band the share falls to: "
            + ", ".join(f"{100 * v:.0f} % without {law}" for law, v in cover["without_law"].items())
            + ".",
            "",
        ]
    if cover.get("leaf_inertia"):
        lines += [
            "The leaves' own inertia, the seat force's imbalance with both hangers' vertical forces (rms, per road; "
            "the connectors carry the leaves' consistent mass from beam theory): "
            + ", ".join(
                f"{road} {1e-3 * v['rms']:.2f} kN in the leaf stack ({100 * v['of_seat_force_del']:.0f} % of its DEL)"
                + (f", {1e-3 * v['connector']:.2f} kN in EPLS" if "connector" in v else "")
                for road, v in cover["leaf_inertia"].items()
            )
            + ".",
            "",
        ]
    if worst:
        lines += ["Per metric, the share of roads inside: " + ", ".join(f"{m} {100 * v:.0f} %" for v, m in worst) + ".", ""]
    if static:
        lines += [
            "Static seat deflection [mm]: " + ", ".join(f"{k} {1e3 * v:.1f}" for k, v in static.items() if np.isfinite(v)) + ".",
            "",
        ]
    return lines


__all__ = ["METRICS", "REFERENCE", "STAGE", "leafstack_markdown", "leafstack_outputs", "stage_runs"]
