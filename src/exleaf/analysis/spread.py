"""Spread of a result over two sources of uncertainty: a model's parameters and the choice of law.

A metric (a ride value, a load, a stress) is computed for

* ``N`` parameter sets drawn from one law's fit covariance (:mod:`exleaf.fit.covariance`), around
  that law's nominal result ``m₀``, and
* the nominal parameters of ``M`` laws that fit the same records.

:func:`band` gives the median and the 5–95 % band of a sample.  :func:`spread` combines the two
sources: the parameter deviations ``d_i = m_i − m₀`` and the law values ``m_ℓ``; their variances
``var_p = var(d)`` and ``var_ℓ = var(m_ℓ)`` (sample variances) and each one's share of
``var_p + var_ℓ`` (the two taken as independent); and the *total* band, the quantiles of every
sum ``m_ℓ + d_i`` (each law carrying the parameter deviations of the drawn one: a first-order
assumption, the deviations taken to be alike across laws).  :func:`coverage` counts a reference
inside its band; :func:`spread_table` does it per road and metric for a table of runs.  Pure
numpy and pandas.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

#: quantiles of the band [%]
LOW, HIGH = 5.0, 95.0


def band(values, low: float = LOW, high: float = HIGH) -> dict:
    """``{"median", "low", "high"}`` of a sample (linear interpolation between order
    statistics); NaN for an empty sample.  Units: those of ``values``."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return {"median": np.nan, "low": np.nan, "high": np.nan}
    q = np.percentile(v, [50.0, low, high])
    return {"median": float(q[0]), "low": float(q[1]), "high": float(q[2])}


def _variance(v) -> float:
    v = np.asarray(v, dtype=float)
    return float(np.var(v, ddof=1)) if v.size >= 2 else 0.0


def spread(parameter_values, nominal: float | None, law_values, low: float = LOW, high: float = HIGH) -> dict:
    """The two sources' spreads of one metric and their shares (module docstring).

    Parameters
    ----------
    parameter_values : array_like
        The metric for each drawn parameter set of the drawn law.
    nominal : float or None
        The metric for that law's nominal parameters (None: the median of the draws).
    law_values : array_like
        The metric for each law's nominal parameters (the drawn law included or not, as the
        caller decides which laws make the band).
    low, high : float
        Quantiles of the bands [%].

    Returns
    -------
    dict
        ``parameters`` and ``laws``: :func:`band` of each sample (``laws`` also ``min``,
        ``max``); ``total``: :func:`band` of every ``m_ℓ + d_i`` (without laws: the draws'
        band; without draws: the laws'); ``var_parameters``, ``var_laws`` (units squared),
        ``share_parameters``, ``share_laws`` (of their sum; NaN when both are 0);
        ``n_parameters``, ``n_laws``.
    """
    p = np.asarray(parameter_values, dtype=float)
    p = p[np.isfinite(p)]
    lv = np.asarray(law_values, dtype=float)
    lv = lv[np.isfinite(lv)]
    m0 = float(np.median(p)) if nominal is None and p.size else nominal
    dev = p - m0 if p.size else np.zeros(0)
    if lv.size and dev.size:
        total = (lv[:, None] + dev[None, :]).ravel()
    elif lv.size:
        total = lv
    else:
        total = p
    vp, vl = _variance(dev), _variance(lv)
    s = vp + vl
    laws = band(lv, low, high)
    laws.update(min=float(lv.min()) if lv.size else np.nan, max=float(lv.max()) if lv.size else np.nan)
    return {
        "parameters": band(p, low, high),
        "laws": laws,
        "total": band(total, low, high),
        "var_parameters": vp,
        "var_laws": vl,
        "share_parameters": vp / s if s > 0 else np.nan,
        "share_laws": vl / s if s > 0 else np.nan,
        "n_parameters": int(p.size),
        "n_laws": int(lv.size),
    }


def inside(value: float, lo: float, hi: float) -> bool:
    """Whether ``lo <= value <= hi`` (False for NaN)."""
    return bool(np.isfinite(value) and lo <= value <= hi)


def coverage(flags) -> float:
    """Share of true values in ``flags`` (NaN for none)."""
    f = np.asarray(list(flags), dtype=bool)
    return float(f.mean()) if f.size else np.nan


def spread_table(runs, drawn_law: str, reference: str, metrics) -> tuple:
    """Bands per road and metric and the reference's coverage.

    Parameters
    ----------
    runs : pandas.DataFrame
        One row per run with ``source`` (``"parameters"`` for a drawn set, ``"law"`` for a law's
        nominal parameters), ``law``, ``road``, ``admitted`` (the law fits the records within the
        stated NRMSE) and the metrics.
    drawn_law : str
        The law whose parameters were drawn (its nominal run centres the deviations).
    reference : str
        The law left out of the band and checked against it.
    metrics : sequence of str

    Returns
    -------
    table : pandas.DataFrame
        Per road and metric: ``nominal`` (the drawn law's nominal run), the parameter, law and
        total bands (``*_median``, ``*_p5``, ``*_p95``; laws also min and max), the variance
        shares, the laws in the band, the reference value and whether it lies in the total band
        (``inside``) and in the parameter band (``inside_parameters``).  SI units.
    coverage : dict
        ``total`` and ``parameters``: share of roads × metrics with the reference inside;
        ``cases``; ``reference``; ``laws``.
    """
    out = []
    draws = runs[runs["source"] == "parameters"]
    laws = runs[(runs["source"] == "law") & runs["admitted"].astype(bool)]
    for road in dict.fromkeys(runs["road"]):
        d = draws[draws["road"] == road]
        lw = laws[laws["road"] == road]
        band_laws = lw[lw["law"] != reference]
        ref = lw[lw["law"] == reference]
        nom = lw[lw["law"] == drawn_law]
        for metric in metrics:
            s = spread(d[metric], float(nom[metric].iloc[0]) if len(nom) else None, band_laws[metric])
            r = float(ref[metric].iloc[0]) if len(ref) else np.nan
            out.append(
                {
                    "road": road,
                    "metric": metric,
                    "nominal": float(nom[metric].iloc[0]) if len(nom) else np.nan,
                    **{
                        f"{k}_{q}": s[k][name]
                        for k in ("parameters", "laws", "total")
                        for q, name in (("median", "median"), ("p5", "low"), ("p95", "high"))
                    },
                    "laws_min": s["laws"]["min"],
                    "laws_max": s["laws"]["max"],
                    "share_parameters": s["share_parameters"],
                    "share_laws": s["share_laws"],
                    "n_draws": s["n_parameters"],
                    "laws_in_band": "+".join(band_laws["law"]),
                    "reference": reference,
                    "reference_value": r,
                    "inside": inside(r, s["total"]["low"], s["total"]["high"]),
                    "inside_parameters": inside(r, s["parameters"]["low"], s["parameters"]["high"]),
                }
            )
    table = pd.DataFrame(out)
    has_ref = table["reference_value"].notna() if len(table) else pd.Series(dtype=bool)
    cover = {
        "reference": reference,
        "cases": int(has_ref.sum()),
        "total": coverage(table.loc[has_ref, "inside"]) if len(table) else np.nan,
        "parameters": coverage(table.loc[has_ref, "inside_parameters"]) if len(table) else np.nan,
        "laws": sorted(set(laws["law"]) - {reference}),
    }
    return table, cover


__all__ = ["HIGH", "LOW", "band", "coverage", "inside", "spread", "spread_table"]
