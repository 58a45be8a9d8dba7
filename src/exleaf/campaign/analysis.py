"""What a campaign's runs add up to: local sensitivities from the finite-difference runs.

A ``[[sensitivity]]`` table expands into a base run and, per parameter ``p``, two runs with
``p`` scaled by ``1 - h`` and ``1 + h`` (:mod:`exleaf.campaign.expand`).  The central
difference of the metric ``m`` gives its sensitivity to the logarithm of the parameter::

    dm/dln p  ≈  (m(p·(1+h)) − m(p·(1−h))) / (2h)

(the change of ``m`` per relative change of ``p``: 0.05 means 1 % more ``p`` adds 0.0005 to
``m``; where the runs record the parameter values they used, the relative steps are taken
from them, as a yield fraction near 1 cannot take the full ``+h``:
:func:`exleaf.experiments.run_spec.scaled`), and the elasticity ``(dm/dln p) / m`` (relative change of ``m`` per relative change of
``p``).  The one-sided differences are kept too: when they disagree strongly, ``m`` is not
smooth at the base point (a kink: a metric switching branch), which the table shows.
"""

from __future__ import annotations

import math

import pandas as pd

from .store import ResultStore


def _metric(store: ResultStore, run_id: str, metric: str) -> float:
    res = store.result(run_id)
    if res is None or res.get("status") != "ok" or not res.get("metrics"):
        return math.nan
    v = res["metrics"].get(metric)
    return math.nan if v is None else float(v)


def _used(store: ResultStore, run_id: str, parameter: str) -> float:
    """The value of ``parameter`` a finished run used (its row), or NaN."""
    res = store.result(run_id)
    v = ((res or {}).get("row") or {}).get(parameter)
    return float(v) if isinstance(v, (int, float)) and v > 0 else math.nan


def sensitivity_table(store: ResultStore) -> pd.DataFrame | None:
    """One row per (sensitivity study, parameter); None when the campaign asks for none."""
    studies = store.manifest().get("sensitivities") or []
    if not studies:
        return None
    rows = []
    for s in studies:
        h = float(s["step"])
        m0 = _metric(store, s["base"], s["metric"])
        for p, ids in s["parameters"].items():
            lo, hi = _metric(store, ids["minus"], s["metric"]), _metric(store, ids["plus"], s["metric"])
            p0, p_lo, p_hi = (_used(store, i, p) for i in (s["base"], ids["minus"], ids["plus"]))
            if all(math.isfinite(v) for v in (p0, p_lo, p_hi)) and p_lo < p0 < p_hi:
                h_lo, h_hi = (p0 - p_lo) / p0, (p_hi - p0) / p0  # h each, unless a step was cut short
            else:
                h_lo = h_hi = h
            d = (hi - lo) / (h_lo + h_hi)
            rows.append(
                {
                    "study": s["label"],
                    "stage": s["stage"],
                    "spring": s["spring"],
                    "layout": s["layout"],
                    "signal": s["signal"],
                    "model": s["model"],
                    "metric": s["metric"],
                    "parameter": p,
                    "step": h,
                    "base_value": m0,
                    "minus_value": lo,
                    "plus_value": hi,
                    "d_metric_d_ln_p": d,
                    "forward": (hi - m0) / h_hi,
                    "backward": (m0 - lo) / h_lo,
                    "elasticity": d / m0 if m0 else math.nan,
                }
            )
    return pd.DataFrame(rows)
