"""Five-seed spreads of the networks in studies 04 and 05: metrics, verdicts, the page's table.

A case is one network kind trained on given records, judged on a record it never saw, once
per training seed (:func:`exleaf.fit.training.seed_spread`).  Its metrics (see :func:`spread_case`)
are what ``seed_spread.png`` draws (:func:`exleaf.studykit.figures.seed_spread_figure`).
"""

from __future__ import annotations

#: NRMSE every seed of a network must reach on the unseen record (``docs/model_decisions.md``, validation targets).
TARGET_NRMSE = 0.03


def spread_case(nrmse_by_seed: dict, records: str, network: str, trained_on, judged_on: str, references=None, target: bool = True) -> dict:
    """One case of a seed spread, as the metrics hold it.

    Parameters
    ----------
    nrmse_by_seed : dict
        ``{seed: NRMSE}`` (:func:`exleaf.fit.training.seed_spread`).
    records : str
        Where the training and unseen records come from (a spring, a study's reference).
    network : str
        Kind and architecture, e.g. ``"rate-independent 3-15-1"``.
    trained_on : sequence of str
        Names of the training records.
    judged_on : str
        Name of the unseen record (and signal) the NRMSE is of.
    references : dict, optional
        ``{label: NRMSE}`` of other models on the same record (EPLS), drawn as marks.
    target : bool
        Whether the case carries the target :data:`TARGET_NRMSE` (else it is shown for comparison).

    Returns
    -------
    dict
        ``records``, ``network``, ``trained_on``, ``judged_on``, ``nrmse_by_seed`` (seed as a string key),
        ``worst``, ``target``, ``every_seed_within_target`` (:data:`TARGET_NRMSE`) and ``references``.
    """
    by_seed = {str(s): float(e) for s, e in nrmse_by_seed.items()}
    worst = max(by_seed.values())
    return {
        "records": records,
        "network": network,
        "trained_on": list(trained_on),
        "judged_on": judged_on,
        "nrmse_by_seed": by_seed,
        "worst": worst,
        "target": bool(target),
        "every_seed_within_target": bool(worst <= TARGET_NRMSE),
        "references": {k: float(v) for k, v in (references or {}).items()},
    }


def spread_metrics(cases: dict) -> dict:
    """``{"target_nrmse", "cases": {label: case}}`` of :func:`spread_case` results."""
    return {"target_nrmse": TARGET_NRMSE, "cases": cases}


def spread_table(spread: dict) -> str:
    """The page's table: NRMSE per seed of every case, the worst, met/missed (``-`` for a case
    without the target), the references."""
    cases = spread["cases"]
    seeds = list(next(iter(cases.values()))["nrmse_by_seed"])
    target = f"{100 * spread['target_nrmse']:g} %"
    lines = [
        "| records | network | trained on | judged on | "
        + " | ".join(f"seed {s}" for s in seeds)
        + f" | worst | every seed within {target} | reference |",
        "|---" * (len(seeds) + 7) + "|",
    ]
    for c in cases.values():
        refs = ", ".join(f"{k} {100 * v:.2f} %" for k, v in c["references"].items()) or "–"
        lines.append(
            f"| {c['records']} | {c['network']} | {' + '.join(c['trained_on'])} | {c['judged_on']} | "
            + " | ".join(f"{100 * c['nrmse_by_seed'][s]:.2f} %" for s in seeds)
            + f" | {100 * c['worst']:.2f} % | {verdict(c)} | {refs} |"
        )
    return "\n".join(lines)


def verdict(case: dict) -> str:
    """``met``, ``**missed**`` or, for a case without the target, ``-``."""
    if not case["target"]:
        return "-"
    return "met" if case["every_seed_within_target"] else "**missed**"
