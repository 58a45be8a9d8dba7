"""Automatic choice of the force law: every law kind fitted on part of a record, checked on the rest.

``exleaf identify --model auto`` runs :func:`identify_auto`.  The candidates
(:data:`CANDIDATES`) are the EPLS formulations (elastic-linear and elastic-nonlinear, lines
and curved envelopes, the linear and the exponential transition;
:func:`exleaf.fit.identify.identify`), the extended Masing law (its reversal curve fitted by
:func:`exleaf.fit.reversal.identify_reversal` inside the band of the EPLS candidate that fits
the fit part best), Fancher's tabulated exponential law (:func:`exleaf.fit.fancher.identify_fancher`,
closed form) and Exudyn's native friction spring (:func:`exleaf.fit.friction.identify_friction`).

The split
---------
The record is cut at :data:`FIT_SHARE` (70 %) of its samples: every candidate is identified
on the first part and simulated over the whole record (its state carried from the first
sample through the fit part, on the displacement made monotone between reversals larger than
the noise, as the identification simulates it); the NRMSE of the last 30 % is the held-out
error, and the energy error is that of the energy dissipated per cycle over the held-out
part's complete cycles.  A record too short for that (an outer loop of two cycles holds no
complete cycle in its last 30 %) gives the energy error over the whole record's cycles, and
the table says so (``energy_on``).  When the first 70 % holds fewer than two turning points,
nothing is held out: the fit and the check use the whole record (``held_out`` is then
``False``).

The choice
----------
The lowest held-out NRMSE wins; candidates within :data:`TIE` of it (relative, or
:data:`TIE_ABSOLUTE` of the force range) tie, and the one with the fewest parameters among
them wins (then the lower NRMSE, then the order of :data:`CANDIDATES`).  The winner is refitted
on the whole record, and that fit is the one written.  Every fit is deterministic, so the
choice is too.

Cost per step
-------------
Not measured at each call (the file would not be reproducible): :data:`COST_PER_STEP` holds
the connector's CPU time per step in the quarter vehicle as a ratio to Exudyn's native linear
spring, from ``exleaf bench`` (quoted there; re-measure before relying on it).
"""

from __future__ import annotations

import json
import math

import numpy as np

from ..analysis.metrics import cycle_bounds, energy_error, nrmse, turning_indices
from ..errors import ExleafError
from ..laws.registry import make_law
from .fancher import identify_fancher
from .friction import identify_friction
from .identify import identify
from .noise import monotone_path, noise_std
from .reversal import identify_reversal

#: Share of the record's samples the candidates are fitted on.
FIT_SHARE = 0.7

#: Relative NRMSE difference below which two candidates tie (the one with fewer parameters wins).
TIE = 0.02
#: ... or this absolute NRMSE difference (a share of the force range).
TIE_ABSOLUTE = 2e-4

#: name -> (kind, options): the candidates in table order.
CANDIDATES = {
    "elastic-linear": ("epls", {"model": "elastic-linear"}),
    "elastic-nonlinear": ("epls", {"model": "elastic-nonlinear"}),
    "elastic-nonlinear-exp": ("epls", {"model": "elastic-nonlinear", "transition": "exponential"}),
    "elastic-linear-curve": ("epls", {"model": "elastic-linear", "envelope": "curve"}),
    "elastic-nonlinear-curve": ("epls", {"model": "elastic-nonlinear", "envelope": "curve"}),
    "elastic-nonlinear-curve-exp": ("epls", {"model": "elastic-nonlinear", "envelope": "curve", "transition": "exponential"}),
    "masing": ("masing", {}),
    "fancher": ("fancher", {"approach": "closed-form"}),
    "exudyn-friction": ("friction", {}),
}

#: Connector CPU time per step as a ratio to Exudyn's native linear spring (quarter vehicle,
#: ``exleaf bench --json --steps 30000 --repeats 2``, Exudyn 1.13.6, two shared cores; the curved
#: envelopes and the Masing connector from the figures quoted in docs/exudyn_adapter.md).
COST_PER_STEP = {
    "elastic-linear": 2.09,
    "elastic-nonlinear": 2.40,
    "elastic-nonlinear-exp": 2.40,
    "elastic-linear-curve": 2.25,
    "elastic-nonlinear-curve": 2.8,
    "elastic-nonlinear-curve-exp": 2.8,
    "masing": 2.7,
    "fancher": 2.42,
    "exudyn-friction": 1.43,
}


class _Candidate:
    """One candidate's fit: parameters, report (None for Masing: its band's), parameter count."""

    def __init__(self, params, report, n_parameters: int, undetermined: list):
        self.params, self.report = params, report
        self.n_parameters, self.undetermined = n_parameters, undetermined


def _fit(name: str, time, x, F, source: str, epls_fits: dict | None = None) -> _Candidate:
    """Identify candidate ``name`` on ``(time, x, F)``; ``epls_fits`` {name: (candidate, nrmse)}
    of the EPLS candidates on the same samples gives Masing its band."""
    kind, options = CANDIDATES[name]
    if kind == "epls":
        params, report = identify(time, x, F, source=source, **options)
    elif kind == "fancher":
        params, report = identify_fancher(time, x, F, source=source, **options)
    elif kind == "friction":
        params, report = identify_friction(time, x, F, source=source)
    else:
        if not epls_fits:
            raise ExleafError("the Masing candidate needs an EPLS band fitted first")
        band_name = min(epls_fits, key=lambda n: (epls_fits[n][1], list(CANDIDATES).index(n)))
        band = epls_fits[band_name][0]
        path, _ = monotone_path(x, tol=6.0 * noise_std(x))
        params, _ = identify_reversal(band.params, [(path, F)], source=f"{source}; band: {band_name}")
        return _Candidate(params, None, band.n_parameters + 5, [f"band: {u}" for u in band.undetermined])
    return _reported(params, report)


def _reported(params, report) -> _Candidate:
    """The candidate of a fit with a report: its parameter count and what it left undetermined."""
    return _Candidate(params, report, len(report.parameters), sorted(set(report.undetermined()) | set(report.at_bound)))


def fit_kind(name: str, time, displacement, force, source: str = "", epls_fits: dict | None = None):
    """One candidate of :data:`CANDIDATES` identified on a whole record, as ``--model auto`` fits it.

    Parameters
    ----------
    name : str
        A key of :data:`CANDIDATES`; ``"masing"`` first fits the EPLS candidates and takes the band
        of the one with the lowest NRMSE on the record.
    time, displacement, force : array_like
        The record [s], [m], [N] (compression negative).
    source : str
        Text for the parameters' ``source`` field.
    epls_fits : dict, optional
        ``{name: (EPLSParams, FitReport)}`` of EPLS candidates already identified on this whole
        record with this ``source`` (:func:`best_epls`'s fits): Masing takes them instead of
        identifying them again.

    Returns
    -------
    params : EPLSParams, MasingParams, FancherParams or FrictionParams
    n_parameters : int
        The law's number of fitted parameters (Masing: its band's and five).
    """
    if name not in CANDIDATES:
        raise ExleafError(f"unknown candidate law {name!r}; known: {', '.join(CANDIDATES)}")
    t, x, F = (np.asarray(a, dtype=float) for a in (time, displacement, force))
    bands = {}
    if CANDIDATES[name][0] == "masing":
        path, _ = monotone_path(x, tol=6.0 * noise_std(x))
        for n, (kind, _) in CANDIDATES.items():
            if kind == "epls":
                c = _reported(*epls_fits[n]) if epls_fits and n in epls_fits else _fit(n, t, x, F, source)
                bands[n] = (c, nrmse(F, make_law(c.params).simulate(path)))
    cand = _fit(name, t, x, F, source, bands)
    return cand.params, cand.n_parameters


#: The EPLS candidates of :data:`CANDIDATES` (every formulation, envelope and transition; all of
#: them carried by the continuous-length law and its compiled connector).
EPLS_CANDIDATES = tuple(n for n, (kind, _) in CANDIDATES.items() if kind == "epls")


def best_epls(time, displacement, force, source: str = "", layout=None, candidates=EPLS_CANDIDATES):
    """The EPLS variant that fits a whole record best, by the rule of :func:`choose`.

    Every variant of ``candidates`` is identified on the whole record
    (:func:`exleaf.fit.identify.identify`) and simulated over it; the lowest NRMSE wins, a tie
    (:data:`TIE`) goes to the fewer parameters.  The rule judges the fits themselves, not a
    held-out part: the winner's fit is the one a caller keeps (a variant whose refit on the
    whole record lands far from its fit on 70 % of it cannot win on the other part's promise).

    Parameters
    ----------
    time, displacement, force : array_like
        The record [s], [m], [N] (compression negative).
    source : str
        Text for the parameters' ``source`` field.
    layout : Layout, optional
        Hanger layout of the record (default: the seed's normal layout).
    candidates : sequence of str
        Names of EPLS candidates of :data:`CANDIDATES`.

    Returns
    -------
    winner : str
    fits : dict
        ``{name: (EPLSParams, FitReport)}`` of every candidate.
    table : list of dict
        One row per candidate: ``law``, ``nrmse`` (on the whole record), ``parameters``.
    """
    bad = [n for n in candidates if CANDIDATES.get(n, ("",))[0] != "epls"]
    if bad or not candidates:
        raise ExleafError(f"not EPLS candidate(s): {', '.join(bad) or '(none)'}; known: {', '.join(EPLS_CANDIDATES)}")
    t, x, F = (np.asarray(a, dtype=float) for a in (time, displacement, force))
    fits, table = {}, []
    for name in candidates:
        params, report = identify(t, x, F, source=source, layout=layout, **CANDIDATES[name][1])
        fits[name] = (params, report)
        error = nrmse(F, make_law(params).simulate(x))
        table.append({"law": name, "nrmse": error, "nrmse_held_out": error, "parameters": len(report.parameters)})
    winner = choose(table)
    return winner, fits, [{k: v for k, v in r.items() if k != "nrmse_held_out"} for r in table]


def split_index(x) -> tuple[int, bool]:
    """Where the fit part ends (exclusive) and whether anything is held out (module notes)."""
    n = len(x)
    s = int(round(FIT_SHARE * n))
    sigma = noise_std(x)
    path, _ = monotone_path(x, tol=6.0 * sigma)
    head = path[:s]
    tps = turning_indices(head, tol=max(8.0 * sigma, 0.05 * float(np.ptp(head))))
    if tps.size < 2 or n - s < 8:
        return n, False
    return s, True


def _energy(F_ref, F_pred, path, s: int) -> tuple[float, str]:
    """Energy error per cycle over the held-out part's complete cycles, else the whole record's."""
    if s < len(path) and cycle_bounds(path[s:]):
        return energy_error(F_ref[s:], F_pred[s:], path[s:]), "held-out cycles"
    return energy_error(F_ref, F_pred, path), "whole record"


def _row(name, cand, path, F, s, held_out):
    F_pred = make_law(cand.params).simulate(path)
    fit_nrmse = nrmse(F[:s], F_pred[:s])
    check = nrmse(F[s:], F_pred[s:]) if held_out else fit_nrmse
    energy, on = _energy(F, F_pred, path, s if held_out else len(path))
    return {
        "law": name,
        "nrmse_fit": fit_nrmse,
        "nrmse_held_out": check,
        "energy_error": energy if math.isfinite(energy) else None,
        "energy_on": on,
        "parameters": cand.n_parameters,
        "undetermined": list(cand.undetermined),
        "cost_per_step": COST_PER_STEP[name],
    }


def choose(rows) -> str:
    """The winner of table ``rows`` (module notes: lowest held-out NRMSE, ties to fewer parameters)."""
    ok = [r for r in rows if r.get("error") is None]
    if not ok:
        raise ExleafError("no law could be identified from the record")
    best = min(r["nrmse_held_out"] for r in ok)
    tied = [r for r in ok if r["nrmse_held_out"] <= best * (1.0 + TIE) + TIE_ABSOLUTE]
    order = list(CANDIDATES)
    return min(tied, key=lambda r: (r["parameters"], r["nrmse_held_out"], order.index(r["law"])))["law"]


def identify_auto(time, displacement, force, source: str | None = None, candidates=None, fits: dict | None = None):
    """Fit every law kind on the first part of a record, check it on the rest, keep the best.

    Parameters
    ----------
    time : array_like
        Sample times [s], strictly increasing (the laws are rate independent).
    displacement : array_like
        Seat displacement [m], compression negative.
    force : array_like
        Spring force [N], compression negative.
    source : str, optional
        Text for the parameters' ``source`` field.
    candidates : sequence of str, optional
        Names of :data:`CANDIDATES` to try (default: all, in that order).
    fits : dict, optional
        Filled with ``{name: parameters}`` of every candidate fitted on the fit part.

    Returns
    -------
    params : EPLSParams, MasingParams, FancherParams or FrictionParams
        The winner, refitted on the whole record.
    fit : dict
        The winner's fit report on the whole record (:meth:`FitReport.to_dict`; for Masing the
        band's, with ``model: "masing"`` and its NRMSE) with ``auto``: ``winner``, ``split``
        (samples fitted, held out, and the rule), ``table`` (one row per candidate: ``law``,
        ``nrmse_fit``, ``nrmse_held_out``, ``energy_error``, ``energy_on``, ``parameters``,
        ``undetermined``, ``cost_per_step`` [ratio to the native spring]; a candidate whose fit
        failed has ``error``), ``refit`` (the winner's NRMSE and energy error on the whole record).

    Raises
    ------
    ExleafError
        Bad arrays, or no candidate could be identified.
    """
    t = np.asarray(time, dtype=float)
    x = np.asarray(displacement, dtype=float)
    F = np.asarray(force, dtype=float)
    if not (t.ndim == x.ndim == F.ndim == 1 and t.size == x.size == F.size) or x.size < 16:
        raise ExleafError("identify --model auto needs 1-D time, displacement and force arrays of one length (>= 16)")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(x)) and np.all(np.isfinite(F))):
        raise ExleafError("record contains NaN or infinite values")
    names = list(CANDIDATES) if candidates is None else list(candidates)
    unknown = [n for n in names if n not in CANDIDATES]
    if unknown or not names:
        raise ExleafError(f"unknown candidate law(s) {', '.join(unknown)}; known: {', '.join(CANDIDATES)}")
    names.sort(key=lambda n: (CANDIDATES[n][0] == "masing", list(CANDIDATES).index(n)))  # bands first
    src = source or f"identified by exleaf (auto) from a record of {x.size} samples"
    s, held_out = split_index(x)
    path, _ = monotone_path(x, tol=6.0 * noise_std(x))
    rows, fits_of, epls_fits = {}, {}, {}
    for name in names:
        try:
            cand = _fit(name, t[:s], x[:s], F[:s], src, epls_fits)
        except ExleafError as err:
            rows[name] = {"law": name, "error": str(err)}
            continue
        fits_of[name] = cand
        rows[name] = _row(name, cand, path, F, s, held_out)
        if CANDIDATES[name][0] == "epls":
            epls_fits[name] = (cand, rows[name]["nrmse_fit"])
    table = [rows[n] for n in CANDIDATES if n in rows]
    if fits is not None:
        fits.update({n: c.params for n, c in fits_of.items()})
    winner = choose(table)
    if held_out:
        refit_epls = {}
        if CANDIDATES[winner][0] == "masing":
            for n in epls_fits:
                c = _fit(n, t, x, F, src)
                refit_epls[n] = (c, nrmse(F, make_law(c.params).simulate(path)))
        final = _fit(winner, t, x, F, src, refit_epls)
    else:
        final = fits_of[winner]
    F_final = make_law(final.params).simulate(path)
    refit = {"on": "whole record" if held_out else "whole record (nothing held out)", "nrmse": nrmse(F, F_final)}
    e = energy_error(F, F_final, path)
    refit["energy_error"] = e if math.isfinite(e) else None
    auto = {
        "winner": winner,
        "split": {
            "fitted_samples": int(s),
            "held_out_samples": int(x.size - s) if held_out else 0,
            "rule": (
                f"fitted on the first {100 * FIT_SHARE:.0f} % of the samples, checked on the rest"
                if held_out
                else f"fewer than two turning points in the first {100 * FIT_SHARE:.0f} %: fitted and checked on the whole record"
            ),
        },
        "choice": f"lowest held-out NRMSE; within {100 * TIE:g} % (or {TIE_ABSOLUTE:g} of the force range) the fewer parameters",
        "cost_per_step_unit": "CPU time per step / Exudyn's native linear spring (exleaf bench, static figure)",
        "table": table,
        "refit": refit,
    }
    if final.report is not None:
        fit = final.report.to_dict()
    else:
        fit = {"model": "masing", "nrmse": refit["nrmse"], "energy_error": refit["energy_error"]}
    fit["auto"] = auto
    return final.params, fit


def params_json(params, fit: dict) -> str:
    """The parameter file of any law kind with ``fit`` as its ``fit`` block."""
    if hasattr(params, "to_dict"):
        d = params.to_dict()
    else:
        d = json.loads(params.to_json())
    d["fit"] = fit
    return json.dumps(d, indent=2) + "\n"


def table_text(fit: dict) -> str:
    """The ``auto`` table of :func:`identify_auto`'s ``fit`` as aligned text (percentages)."""
    auto = fit["auto"]
    lines = [f"{'law':28s} {'NRMSE fit':>9s} {'held-out':>9s} {'energy':>8s}  {'n':>3s}  {'cost':>5s}  undetermined"]
    for r in auto["table"]:
        if r.get("error"):
            lines.append(f"{r['law']:28s} failed: {r['error']}")
            continue
        e = "n/a" if r["energy_error"] is None else f"{100 * r['energy_error']:+.1f}%"
        mark = " <- winner" if r["law"] == auto["winner"] else ""
        lines.append(
            f"{r['law']:28s} {100 * r['nrmse_fit']:8.2f}% {100 * r['nrmse_held_out']:8.2f}% {e:>8s}  "
            f"{r['parameters']:3d}  {r['cost_per_step']:4.2f}x  {', '.join(r['undetermined']) or '-'}{mark}"
        )
    sp = auto["split"]
    lines.append(
        f"split: {sp['rule']} ({sp['fitted_samples']} fitted, {sp['held_out_samples']} held out); "
        f"energy error per cycle on the held-out cycles, else the whole record; cost: "
        f"{auto['cost_per_step_unit']}"
    )
    ref = auto["refit"]
    e = "n/a" if ref["energy_error"] is None else f"{100 * ref['energy_error']:+.1f} %"
    lines.append(f"winner {auto['winner']} ({auto['choice']}), refitted on the {ref['on']}: NRMSE {100 * ref['nrmse']:.2f} %, energy error {e}")
    return "\n".join(lines)


__all__ = [
    "CANDIDATES",
    "COST_PER_STEP",
    "EPLS_CANDIDATES",
    "best_epls",
    "FIT_SHARE",
    "TIE",
    "choose",
    "fit_kind",
    "identify_auto",
    "params_json",
    "split_index",
    "table_text",
]
