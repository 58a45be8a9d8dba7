"""The suspension rung's targets in words: one markdown bullet per verdict, from the metrics."""

from __future__ import annotations

from ..baselines import FRICTION, LINEAR, beats_line

#: Display names of the connector kinds (and of the reference).
LABELS = {
    "reference": "leaf stack (reference)",
    "epls": "EPLS, fixed length",
    "epls_variable": "EPLS, continuous length",
    "masing": "Masing law in the EPLS band (outer loop + signal 1)",
    "network": "network 3-15-1 (outer loop)",
    "network2": "network 3-15-1 (outer loop + signal 1)",
    "linear": "linear spring-damper",
    "exudyn-friction": "native friction spring (Exudyn)",
    "epls_variable+friction": "EPLS, continuous length, hanger friction in the split",
}


def pct(v) -> str:
    """A fraction in per cent, ``0.0123 -> "1.23 %"``."""
    return f"{100 * v:.2f} %"


def reversal_curve_text(p: dict) -> str:
    """The Masing law's reversal curve in words, from its parameter file's dictionary."""
    A, lam, B = p["reversal_force"], p["reversal_length"], p["reversal_stiffness"]
    A2, lam2 = p["slow_force"], p["slow_length"]
    return (
        f"A = {A:.0f} N, λ = {1e3 * lam:.3f} mm, A₂ = {A2:.0f} N, λ₂ = {1e3 * lam2:.2f} mm, "
        f"B = {B / 1e6:.3f} MN/m (initial stiffness {(A / lam + A2 / lam2 + B) / 1e6:.2f} MN/m)"
    )


def verdicts(m: dict, signals) -> list:
    """Markdown bullets on the targets of :func:`exleaf.experiments.suspension.targets`.

    Parameters
    ----------
    m : dict
        The rung's metrics (default case: every connector, random record, friction split).
    signals : sequence of str
        The compared signals (a network that beats EPLS on all of them is said so).
    """
    t = m["targets"]
    ev, el = t["epls_vertical_hanger_nrmse_random_max"], t["epls_longitudinal_hanger_nrmse_random_max"]
    ratio = t["linear_over_epls_nrmse_on_outer_loop"]
    mu = m["reference"]["hanger_friction"]
    hfm = m["hanger_friction_model"]
    instant = max(hfm["instant_switch_nrmse"]["random"].values())
    out = [
        "- **EPLS hanger forces within 5 % NRMSE on the random record, vertical** (worst of the two "
        f"hangers): fixed length {pct(ev['epls'])}, continuous length {pct(ev['epls_variable'])} → "
        + ", ".join(f"{LABELS[k]}: {'met' if v else 'NOT met'}" for k, v in t["epls_within_5pct_vertical"].items())
        + ".",
        f"- **Longitudinal** hanger forces on the random record (worst hanger): fixed {pct(el['epls'])}, "
        f"continuous {pct(el['epls_variable'])} with the hanger module's frictionless normals, "
        f"{pct(el['epls_variable+friction'])} with hanger friction in the split (μ = {mu:g}, stick "
        f"stiffness {hfm['stick_stiffness']:.3g} N/m fitted to the outer loop; an instant switch at "
        f"reversals gives {pct(instant)}) → "
        + ", ".join(f"{LABELS[k]}: {'within' if v else 'NOT within'} 5 %" for k, v in t["epls_within_5pct_all_hanger_forces"].items())
        + ".",
        "- **Linear spring-damper on the loops** (seat-force NRMSE relative to EPLS fixed / "
        "continuous; dissipated-energy error): "
        + "; ".join(
            f"{r}: {ratio['epls'][r]:.1f}× / {ratio['epls_variable'][r]:.1f}×, energy {pct(t['linear_energy_error_outer'][r])}" for r in ratio["epls"]
        )
        + ".  Fitted at 0.5 Hz it matches the loop's energy there; the leaf stack's loop does not "
        "change with rate, the damper's does.",
    ]
    for net in ("network", "network2"):
        if net not in t["network_beats_epls"]:
            out.append(f"- {LABELS[net]}: {m['notes'].get(net, 'not available')}.")
            continue
        wins = t["network_beats_epls"][net]
        by_record = {}
        for w in wins:
            rec, sig = w.split("/")
            by_record.setdefault(rec, []).append(sig)
        text = "; ".join(f"{rec}: " + ("all signals" if len(v) == len(signals) else ", ".join(v)) for rec, v in by_record.items())
        out.append(
            f"- **{LABELS[net]} vs EPLS:** "
            + (
                f"beats both EPLS variants on {text} (the outer loops are its training record)."
                if wins
                else "does not beat EPLS on any record or signal."
            )
            + " Random record: seat-force NRMSE "
            + pct(m["records"]["random"][net]["seat_force"]["nrmse"])
            + "."
        )
        if net in m.get("seed_spread", {}).get("cases", {}):
            case, target = m["seed_spread"]["cases"][net], pct(m["seed_spread"]["target_nrmse"])
            seeds = ", ".join(f"seed {k}: {pct(v)}" for k, v in case["nrmse_by_seed"].items())
            what = "the same network trained with five seeds, 3 initialisations each; the law on the random record's deflection, seat force"
            out.append(
                f"  **Within {target} NRMSE for every seed** ({what}): {seeds} → "
                f"{'met' if case['every_seed_within_target'] else 'NOT met'} (`seed_spread.png`)."
                if case["target"]
                else f"  Five seeds ({what}; no target, the training teaches no minor loops): {seeds}."
            )
    out += baseline_verdicts(m["records"])
    if "chassis_free_seat_within_4pct" in t:
        fr, met = m["chassis_free"], t["chassis_free_seat_within_4pct"]
        judged = [k for k in ("masing", "epls", "epls_variable") if k in met]
        out.append(
            "- **Chassis free: seat force within 4 % NRMSE of the leaf stack**: "
            + ", ".join(f"{LABELS[k]} {pct(fr[k]['seat_force']['nrmse'])}" for k in met)
            + " → "
            + ", ".join(f"{LABELS[k]}: {'met' if met[k] else 'NOT met'}" for k in judged)
            + " (the networks and the linear baseline carry no target here; why EPLS misses: "
            '"Chassis free on its own mass" below).'
        )
    if "compiled_cost" in m:
        cc = m["compiled_cost"]
        kinds = [k for k in cc if k not in ("network_over_epls_compiled", "solver_step_s")]
        agree = all(cc[k]["max_force_difference"] <= 1e-9 for k in kinds)
        out.append(
            "- **Compiled network connectors** (random record, chassis fixed): compiled and Python seat "
            f"forces of {', '.join(LABELS[k] for k in kinds)} agree within 1e-9 of max|F|: "
            f"{'met' if agree else 'NOT met'}. Their costs per simulated second, both ways and against "
            "compiled EPLS, are in `timings.json` (`compiled_cost`): the rest of the suspension step "
            "(sensors, joints, the hanger split) costs about as much as the connector, and at 50 ms steps "
            "a compiled network asks for more Jacobians along its branch, so `exleaf bench` is the measure "
            "of the connector alone. The tables' network rows are the compiled runs, the other "
            "connectors' Python force functions."
        )
    return out


def baseline_verdicts(records: dict) -> list:
    """Per exleaf law (EPLS fixed and continuous, Masing) and baseline (native friction spring,
    linear spring-damper): does the law's seat force beat the baseline's on NRMSE and energy on
    every record (:func:`exleaf.experiments.baselines.beats_line`)?"""
    first = next(iter(records.values()), {})
    out = []
    for base in (FRICTION, LINEAR):
        if base not in first:
            continue
        theirs = {r: per[base]["seat_force"] for r, per in records.items()}
        for k in ("epls", "epls_variable", "masing"):
            if k in first:
                out.append(beats_line(f"**{LABELS[k]}** (seat force)", {r: per[k]["seat_force"] for r, per in records.items()}, theirs, base))
    return out


#: The connectors must be faster than the leaf stack by at least this factor on every record.
SPEED_UP_TARGET = 10.0


def cost_verdict(m) -> str:
    """Whether every connector beats the leaf stack's cost by :data:`SPEED_UP_TARGET` on every
    record: a verdict stable between reruns (the seconds themselves go to ``timings.json``)."""
    ref = m["reference"]["cost_s_per_s"]
    ratios = [ref[rec] / per[rec] for per in m["cost_s_per_s"].values() for rec in per]
    ratios += [ref["random_free"] / mm["cost_s_per_s"] for kind, mm in m["chassis_free"].items() if kind != "reference"]
    return f"every connector is faster than the leaf stack by more than {SPEED_UP_TARGET:g}x on every record: " + (
        "met" if min(ratios) > SPEED_UP_TARGET else "**missed**"
    )
