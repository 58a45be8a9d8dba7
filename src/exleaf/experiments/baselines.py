"""The baselines an exleaf law is judged against: the linear spring-damper and Exudyn's native
friction spring.

Both are what an Exudyn user reaches for without exleaf: ``ObjectConnectorCoordinateSpringDamper``
with a fitted stiffness and damping, and ``ObjectConnectorCoordinateSpringDamperExt`` with a
friction slider (:mod:`exleaf.laws.friction`, identified by
:func:`exleaf.fit.friction.identify_friction`, as ``exleaf identify --model exudyn-friction``
does).  Studies 01, 05 and 06 fit both to the record they fit the linear baseline to, run them
in the same solver as the exleaf laws and say whether the exleaf law beats each
(:func:`beats_line`).
"""

from __future__ import annotations

import math

from ..fit.friction import identify_friction
from ..laws.friction import ExudynFriction

#: Law key of the native friction spring in the studies' tables (the law kind's name).
FRICTION = "exudyn-friction"
#: ... and of the linear spring-damper.
LINEAR = "linear"
#: Labels of the baselines on the study pages.
BASELINE_LABELS = {LINEAR: "linear spring-damper", FRICTION: "native friction spring"}


def fit_native_friction(time, displacement, force, source: str):
    """Exudyn's native friction spring identified on a record (:func:`exleaf.fit.friction.identify_friction`).

    Parameters
    ----------
    time, displacement, force : array_like
        The record [s], [m], [N] (compression negative).
    source : str
        Text for the parameters' ``source`` field.

    Returns
    -------
    law : ExudynFriction
    params : FrictionParams
    nrmse : float
        The fit's NRMSE on the record [-].
    """
    params, report = identify_friction(time, displacement, force, source=source)
    return ExudynFriction(params), params, report.nrmse


def wins(law: dict, baseline: dict) -> tuple[bool, bool]:
    """Whether the metrics ``law`` (``nrmse``, ``energy_error``) beat ``baseline``'s: the lower
    NRMSE, and the smaller energy error's magnitude (a missing or NaN energy error counts as
    no win for the side that lacks it)."""

    def size(m):
        e = m.get("energy_error")
        return abs(e) if e is not None and math.isfinite(e) else math.inf

    return law["nrmse"] < baseline["nrmse"], size(law) < size(baseline)


def beats_line(what: str, law_metrics: dict, baseline_metrics: dict, baseline: str, judged: bool = True) -> str:
    """A verdict line: does ``what`` beat ``baseline`` on NRMSE and energy on every record?

    Parameters
    ----------
    what : str
        The exleaf law's label.
    law_metrics, baseline_metrics : dict
        ``{record: {"nrmse", "energy_error", ...}}`` of the law and of the baseline, the same records.
    baseline : str
        A key of :data:`BASELINE_LABELS` (or a label).
    judged : bool
        A verdict (``→ met`` or ``**missed**``); else the line ends ``(for comparison)`` and
        counts as no outcome (a law kept on the page beside the judged ones).

    Returns
    -------
    str
        ``"- <what> vs <baseline>: lower NRMSE on n of N records, smaller energy error on m of N;
        beats it on both on every record → met"`` (or ``**missed**``: the page's outcome counter reads it).
    """
    records = [r for r in law_metrics if r in baseline_metrics]
    w = [wins(law_metrics[r], baseline_metrics[r]) for r in records]
    n_e, n_n = sum(e for _, e in w), sum(n for n, _ in w)
    ok = bool(records) and n_n == n_e == len(records)
    return (
        f"- {what} vs the {BASELINE_LABELS.get(baseline, baseline)}: lower NRMSE on {n_n} of {len(records)} records, "
        f"smaller energy error on {n_e} of {len(records)}; beats it on both on every record"
        + (f" → {'met' if ok else '**missed**'}" if judged else f": {'yes' if ok else 'no'} (for comparison)")
    )


__all__ = ["BASELINE_LABELS", "FRICTION", "LINEAR", "beats_line", "fit_native_friction", "wins"]
