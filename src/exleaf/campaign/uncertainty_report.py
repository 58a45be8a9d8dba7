"""The campaign report's part for the ``uncertainty`` stage: bands per road, shares, coverage, a figure.

From the runs of the stage (one row per parameter draw or law, per road) it writes

* ``uncertainty.csv``: per road and metric the parameter, law and total bands (median, 5 and
  95 %), the variance shares of the two sources and the reference law's value with whether it
  lies in the band (:func:`exleaf.analysis.spread.spread_table`; SI units), and the bands'
  widths relative to their medians (:func:`band_widths`);
* ``uncertainty_coverage.json``: the share of roads × metrics with the reference inside the
  band, for the total band and for the parameter band alone; and the same with each other law
  that fits the records as the reference in turn (``by_reference``); the source of the draws'
  covariance (``covariance``) and the bands' median relative widths (``width``);
* the figure ``figures/uncertainty.png`` (one panel per metric, in % of the drawn law's nominal
  run; per road the parameter band and the laws side by side, the total band behind them, the
  reference as a cross, the parameters' variance share above), which
  :func:`exleaf.campaign.report.write_report` puts in the HTML report.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from ..analysis.spread import spread_table
from ..io import atomic_write_text, frame_to_csv_text

STAGE = "uncertainty"
#: the law left out of the band and checked against it (EPLS with a continuous loaded length)
REFERENCE = "epls_variable"
#: target share of roads × metrics with the reference inside the 5–95 % band
TARGET = 0.85


def metric_scale(name: str) -> tuple[float, str]:
    """``(factor, unit)`` that turns a metric of the stage into the figure's unit."""
    if name.startswith("a_"):
        return 1.0, "m/s²"
    if name.startswith(("del_", "peak_")):
        return 1e-3, "kN"
    if name.startswith("stress"):
        return 1e-6, "MPa"
    if name.startswith("damage"):
        return 1e9, "1e-9"
    return 1.0, ""


def stage_runs(table: pd.DataFrame) -> pd.DataFrame:
    """The stage's finished runs of a campaign table (empty when there are none)."""
    if "stage" not in table.columns:
        return table.iloc[0:0]
    ok = table[(table["stage"] == STAGE) & (table["status"] == "ok")].copy()
    if not ok.empty:
        ok["admitted"] = ok["admitted"].astype(str).str.lower().isin(("true", "1", "1.0"))
    return ok


def metrics_of(runs: pd.DataFrame) -> list[str]:
    """The stage's metrics present in ``runs``, in the stage's order."""
    head = [m for m in ("a_w", "a_v") if m in runs.columns]
    dels = [c for c in runs.columns if c.startswith("del_") and c.count("_") == 3]
    tail = [c for c in ("stress_max_front", "stress_max_rear", "damage_front", "damage_rear") if c in runs.columns]
    return head + dels + tail


def band_widths(summary: pd.DataFrame) -> tuple[pd.DataFrame, dict]:
    """The bands' widths relative to their medians [-] and where the reference lies.

    Returns
    -------
    table : pandas.DataFrame
        ``summary`` with ``total_width_rel`` and ``parameters_width_rel`` (``(p95 − p5) /
        |median|`` of each band) and ``reference_offset_rel`` (``reference / total median − 1``).
    widths : dict
        ``total``, ``parameters``: the median of each relative width over roads × metrics;
        ``miss_offset``: the median ``|reference_offset_rel|`` of the cases outside the total band
        (NaN for none).
    """
    t = summary.copy()
    if t.empty:
        return t, {}
    for band in ("total", "parameters"):
        t[f"{band}_width_rel"] = (t[f"{band}_p95"] - t[f"{band}_p5"]) / t[f"{band}_median"].abs()
    t["reference_offset_rel"] = t["reference_value"] / t["total_median"] - 1.0
    missed = t.loc[t["reference_value"].notna() & ~t["inside"].astype(bool), "reference_offset_rel"].abs()
    widths = {band: float(np.nanmedian(t[f"{band}_width_rel"])) for band in ("total", "parameters")}
    widths["miss_offset"] = float(missed.median()) if len(missed) else float("nan")
    return t, widths


def draw_covariance(runs: pd.DataFrame) -> list[str]:
    """The sources of the draws' covariance in ``runs`` (``"fit"`` for a run that names none)."""
    draws = runs[runs["source"] == "parameters"]
    kinds = draws["covariance"].fillna("fit") if "covariance" in draws.columns else pd.Series(["fit"] * len(draws), dtype=object)
    return sorted(set(kinds.astype(str)))


def figure(summary: pd.DataFrame, runs: pd.DataFrame, reference: str = REFERENCE):
    """One panel per metric, each value in % of the drawn law's nominal run on its road: per road
    the parameter band (blue: median and 5–95 %), the laws' values (orange dots over their
    range), the total band (grey) and the reference (black cross); above each road the
    parameters' share of the variance.  The nominal values are in the panel titles."""
    metrics = list(dict.fromkeys(summary["metric"]))
    roads = list(dict.fromkeys(summary["road"]))
    cols = 4
    rows = math.ceil(len(metrics) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.0 * cols, 2.8 * rows), squeeze=False)
    x = np.arange(len(roads))
    laws = runs[(runs["source"] == "law") & runs["admitted"] & (runs["law"] != reference)]
    for ax, metric in zip(axes.flat, metrics):
        f, unit = metric_scale(metric)
        s = summary[summary["metric"] == metric].set_index("road").loc[roads]
        nom = s["nominal"].to_numpy(dtype=float)

        def pct(v, nom=nom):
            return 100.0 * (np.asarray(v, dtype=float) / nom - 1.0)

        ax.axhline(0.0, color="0.6", lw=0.8)
        lo, hi = pct(s["total_p5"]), pct(s["total_p95"])
        ax.bar(x, hi - lo, bottom=lo, width=0.7, color="0.88", label="total 5–95 %")
        med = pct(s["parameters_median"])
        ax.errorbar(
            x - 0.15,
            med,
            yerr=[med - pct(s["parameters_p5"]), pct(s["parameters_p95"]) - med],
            fmt="o",
            color="tab:blue",
            capsize=3,
            ms=4,
            label="parameters 5–95 %",
        )
        ax.vlines(x + 0.15, pct(s["laws_min"]), pct(s["laws_max"]), color="tab:orange", lw=2)
        for i, road in enumerate(roads):
            v = laws.loc[laws["road"] == road, metric].to_numpy(dtype=float)
            ax.plot(np.full(v.size, i + 0.15), 100.0 * (v / nom[i] - 1.0), "o", color="tab:orange", ms=3, label="laws" if i == 0 else None)
        ax.plot(x, pct(s["reference_value"]), "x", color="k", ms=7, mew=2, label=f"reference ({reference})")
        tops = np.concatenate([hi, pct(s["reference_value"]), pct(s["laws_max"])])
        top = float(np.nanmax(tops)) if np.isfinite(tops).any() else 0.0  # a metric no run gave: labels at 0
        for i, share in enumerate(s["share_parameters"].to_numpy(dtype=float)):
            ax.text(i, top, f"p {100 * share:.0f} %" if np.isfinite(share) else "", ha="center", va="bottom", fontsize=7, color="tab:blue")
        nominal = ", ".join(f"{f * v:.3g}" for v in nom)
        ax.set_title(f"{metric}: nominal {nominal} {unit}", fontsize=8)
        ax.set_ylabel("vs nominal [%]", fontsize=7)
        ax.set_xticks(x)
        ax.set_xticklabels([r.replace(" m/s", "") for r in roads], fontsize=7)
        ax.tick_params(axis="y", labelsize=7)
        ax.margins(y=0.18)
    for ax in list(axes.flat)[len(metrics) :]:
        ax.axis("off")
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    return fig


def uncertainty_outputs(folder, table: pd.DataFrame, reference: str = REFERENCE) -> tuple[list, list]:
    """Write ``uncertainty.csv`` and ``uncertainty_coverage.json`` into ``folder``.

    Returns
    -------
    files : list of Path
    figures : list of ``(name, title, figure)``
        For the report to save and show (empty without runs of the stage).
    """
    runs = stage_runs(table)
    if runs.empty:
        return [], []
    folder = Path(folder)
    drawn = runs.loc[runs["source"] == "parameters", "law"]
    summary, cover = spread_table(runs, drawn.iloc[0] if len(drawn) else "epls", reference, metrics_of(runs))
    summary, widths = band_widths(summary)
    cover = dict(
        cover,
        covariance=draw_covariance(runs),
        width=widths,
        target=TARGET,
        met=bool(cover["total"] >= TARGET) if cover["cases"] else None,
        draws=int(runs["source"].eq("parameters").sum() // max(runs["road"].nunique(), 1)),
        roads=list(dict.fromkeys(runs["road"])),
    )
    # every other admitted law as the reference in turn (left out of the band each time)
    others = sorted(set(runs.loc[(runs["source"] == "law") & runs["admitted"], "law"]) - set(drawn))
    cover["by_reference"] = {}
    for law in others:
        _, c = spread_table(runs, drawn.iloc[0] if len(drawn) else "epls", law, metrics_of(runs))
        cover["by_reference"][law] = {"total": c["total"], "parameters": c["parameters"], "cases": c["cases"], "laws": c["laws"]}
    atomic_write_text(folder / "uncertainty.csv", frame_to_csv_text(summary))
    atomic_write_text(folder / "uncertainty_coverage.json", json.dumps(cover, indent=2, default=float) + "\n")
    title = (
        f"Uncertainty: parameter draws and laws per road; reference {reference} inside the total band on "
        f"{100 * cover['total']:.0f} % of {cover['cases']} roads × metrics (target {100 * TARGET:.0f} %)"
    )
    return [folder / "uncertainty.csv", folder / "uncertainty_coverage.json"], [("uncertainty.png", title, figure(summary, runs, reference))]


def uncertainty_markdown(cover: dict) -> list[str]:
    """The summary's lines for a coverage dict of :func:`uncertainty_outputs` (empty for none)."""
    if not cover:
        return []
    return [
        "## Uncertainty",
        "",
        f"Bands per road and metric: `uncertainty.csv`; the reference "
        f"{cover.get('reference')} (left out of the band) inside the total 5–95 % band on "
        f"{100 * cover.get('total', float('nan')):.0f} % of {cover.get('cases')} roads × metrics "
        f"(target {100 * cover.get('target', float('nan')):.0f} %), inside the parameter band alone on "
        f"{100 * cover.get('parameters', float('nan')):.0f} %: `uncertainty_coverage.json`. "
        "The reference is another fitted law; the check against the leaf stack itself is the stage "
        "`uncertainty-leafstack` (`campaigns/uncertainty_leafstack.toml`).",
        "",
    ]


__all__ = [
    "REFERENCE",
    "STAGE",
    "TARGET",
    "band_widths",
    "draw_covariance",
    "figure",
    "metric_scale",
    "metrics_of",
    "stage_runs",
    "uncertainty_markdown",
    "uncertainty_outputs",
]
