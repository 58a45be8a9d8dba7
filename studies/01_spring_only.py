"""Study 01: the spring alone on the test rig — EPLS identified, then validated in Exudyn.

Question
    Identified from the outer loop only, do the EPLS formulations predict the spring's force
    for sine cycles over static loads and amplitudes (signal 1) and for random input
    (signal 3), run as Exudyn connectors on the spring-only rig?  Is the elastic-nonlinear
    formulation better in the transitions, as the seed found, with the linear stiffness ramp or the exponential
    transition?  Do curved envelopes give the parabolic spring's loop its dissipated energy?  Does EPLS beat the
    baselines fitted to the same outer loop, the linear spring-damper and Exudyn's native friction spring?

Source
    Seed §2.4 (multi-leaf spring, Figs 3.13–3.17) and §3.2 (parabolic spring, elastic-linear,
    Figs 3.21–3.23); the spring-only rig of Chapter 2.

Data
    ``<spring>_normal_{outer,signal1,random}.csv`` from ``data/rig`` (the high-fidelity
    leaf-stack rig, standing in for measurements) or from ``--data DIR`` (your records).

Outputs (``results/spring_only/``)
    Loops and force histories, measured vs predicted (PNG, CSV), the transition error and its compounding over small
    cycles, the identified parameter files, and ``metrics.json`` shaped ``{spring: {fit variant: {signal: {metric:
    value}}}}``.  Fit variants: elastic-linear, elastic-nonlinear (lines, linear transition), ``-exp`` (exponential
    transition), ``-curve`` (curved envelopes; multileaf ``elastic-nonlinear-curve``: the vehicle's); baselines ``linear``,
    ``exudyn-friction``.
"""

import matplotlib.pyplot as plt
import numpy as np

from exleaf.analysis.metrics import transition_mask
from exleaf.experiments import spring_only
from exleaf.studykit.pages import StudyOutput, doc_markdown, legend_outside, loop_axes, run_main, study_args, study_notes

CONFIG = spring_only.Config()
STYLE = {"elastic-linear": ("C0", "--", "EPLS elastic-linear"), "elastic-nonlinear": ("C3", "-", "EPLS elastic-nonlinear, linear ramp"),
         "elastic-nonlinear-exp": ("C1", "-.", "EPLS elastic-nonlinear, exponential"), "exudyn-friction": ("C5", "-.", "native friction spring"),
         "elastic-linear-curve": ("C2", "-", "EPLS elastic-linear, curves"), "elastic-nonlinear-curve": ("C9", "-", "EPLS elastic-nonlinear, curves"),
         "elastic-nonlinear-curve-exp": ("C4", ":", "EPLS elastic-nonlinear, curves, exp."), "linear": ("0.5", "--", "linear spring-damper")}
IDENT, LINES = CONFIG.signals[0], ("elastic-nonlinear", "elastic-nonlinear-exp")  # record; transitions, lines
ENERGY_WHY = "the seed judges EPLS by force; it under-dissipates in small cycles"
TARGET_NRMSE, TARGET_ENERGY, TARGET_FIT_NRMSE = {"multileaf": 0.05, "parabolic": 0.03}, 0.10, 0.015


def figure_loops(out, spring, signal, df, preds):
    fig, ax = plt.subplots(figsize=(6.5, 4.8))
    ax.plot(df["displacement"] * 1e3, df["force"] / 1e3, "k", lw=1.0, label="rig (reference)")
    for model, F in preds.items():
        c, ls, name = STYLE[model]
        ax.plot(df["displacement"] * 1e3, F / 1e3, color=c, ls=ls, lw=0.9, label=f"{name} (Exudyn)")
    legend_outside(loop_axes(ax, f"{spring}, {signal}: force–displacement"))
    out.save_figure(fig, f"loops_{spring}_{signal}.png")


def figure_time(out, spring, signal, df, preds):
    t, mask = df["time"].to_numpy(), transition_mask(df["displacement"].to_numpy())
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(11, 6), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    a1.plot(t, df["force"] / 1e3, "k", lw=1.0, label="rig (reference)")
    for model, F in preds.items():
        c, ls, name = STYLE[model]
        a1.plot(t, F / 1e3, color=c, ls=ls, lw=0.9, label=name)
        a2.plot(t, (F - df["force"]) / 1e3, color=c, ls=ls, lw=0.8)
    a2.fill_between(t, 0, 1, where=mask, color="0.85", transform=a2.get_xaxis_transform(),
                    label="transition samples")
    a1.set(ylabel="force [kN]", title=f"{spring}, {signal}: spring force, rig vs prediction")
    a2.set(xlabel="time [s]", ylabel="prediction − rig [kN]")
    a1.grid(True, alpha=0.3), a2.grid(True, alpha=0.3)
    legend_outside(a1, a2)  # one legend for both panels, outside: it covered the error traces
    out.save_figure(fig, f"force_{spring}_{signal}.png")


def figure_transition(out, spring, df, preds):
    """Zoom on the unloading reversal of largest force: the solid-to-layered transition."""
    x, F = df["displacement"].to_numpy(), df["force"].to_numpy()
    i = int(np.argmin(F))
    j = min(len(F), i + max(20, len(F) // 12))
    fig, ax = plt.subplots(figsize=(9.0, 4.8))
    ax.plot(x[i:j] * 1e3, F[i:j] / 1e3, "k.-", lw=1.0, ms=3, label="rig (reference)")
    for model, Fp in preds.items():
        c, ls, name = STYLE[model]
        ax.plot(x[i:j] * 1e3, Fp[i:j] / 1e3, color=c, ls=ls, lw=1.2, label=name)
    loop_axes(ax, f"{spring}: transition after the turning point (cf. seed Fig. 3.16b)")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    fig.tight_layout()
    out.save_figure(fig, f"transition_{spring}.png")


def figure_compounding(out, spring, df, preds):
    """Random input: error on the smallest cycles, where it compounds (seed Figs 3.15c, 3.17c)."""
    t, x, F = df["time"].to_numpy(), df["displacement"].to_numpy(), df["force"].to_numpy()
    n = len(t)
    win = max(n // 10, 20)
    # the window with the smallest displacement range: small cycles
    ranges = [np.ptp(x[s:s + win]) for s in range(0, n - win, max(win // 4, 1))]
    s = int(np.argmin(ranges)) * max(win // 4, 1)
    sl = slice(s, s + win)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2))
    a1.plot(t[sl], F[sl] / 1e3, "k", lw=1.0, label="rig (reference)")
    a2.plot(x[sl] * 1e3, F[sl] / 1e3, "k", lw=1.0, label="rig (reference)")
    for model, Fp in preds.items():
        c, ls, name = STYLE[model]
        a1.plot(t[sl], Fp[sl] / 1e3, color=c, ls=ls, lw=1.0, label=name)
        a2.plot(x[sl] * 1e3, Fp[sl] / 1e3, color=c, ls=ls, lw=1.0, label=name)
    a1.set(xlabel="time [s]", ylabel="force [kN]", title=f"{spring}, random: smallest cycles")
    a1.grid(True, alpha=0.3)
    loop_axes(a2, "the same stretch, force–displacement")
    legend_outside(a2)  # the same lines on both sides
    out.save_figure(fig, f"compounding_{spring}.png")


def figure_springs(out, outer):
    fig, ax = plt.subplots(figsize=(6.5, 4.8))
    for (spring, df), c in zip(outer.items(), ("k", "C2")):
        ax.plot(df["displacement"] * 1e3, df["force"] / 1e3, color=c, lw=1.0, label=f"{spring} (rig)")
    loop_axes(ax, "outer loops: multi-leaf vs parabolic spring (cf. seed Fig. 3.18)").legend(fontsize=8)
    out.save_figure(fig, "outer_loops_springs.png")


def at_bound(fit):
    return "**at a bound**" if "yield_fraction" in fit["at_bound"].split(", ") else "not at a bound"


def transition_verdicts(ml, fits):
    """The better of the two elastic-nonlinear transitions (by the identification record) vs elastic-linear."""
    error = {v: ml[v][IDENT]["transition_error"] for v in LINES}
    best = min(error, key=error.get)
    shown = ", ".join(f"{v} {100 * e:.2f} %" for v, e in error.items())
    out = [f"- multileaf: the better elastic-nonlinear transition on the identification record ({IDENT}) is "
           f"**{best}** (transition error {shown})."]
    for sig in CONFIG.signals:
        non, lin = ml[best][sig]["transition_error"], ml["elastic-linear"][sig]["transition_error"]
        ok = non < lin and at_bound(fits.loc[best]) == "not at a bound"
        out.append(f"- multileaf, {sig}, transition error: {best} {100 * non:.2f} % vs elastic-linear {100 * lin:.2f} %, "
                   f"f_y {fits.loc[best, 'yield_fraction']:.3f} {at_bound(fits.loc[best])} — target (lower, as the seed "
                   f"found, with f_y not at a bound) {'met' if ok else '**missed**'}.")
    return out


def energy_verdicts(pb, fits):
    """Energy dissipated per outer cycle of the parabolic outer loop: lines vs curved envelopes."""
    out = []
    for variant, fit in fits.iterrows():
        m = pb[variant][IDENT]
        ok = abs(m["energy_error"]) <= TARGET_ENERGY and m["nrmse"] <= TARGET_FIT_NRMSE
        out.append(f"- parabolic, {variant}, {IDENT}: {fit['energy_predicted']:.1f} J dissipated per outer cycle vs "
                   f"{fit['energy_record']:.1f} J in the record ({100 * m['energy_error']:+.1f} %) at NRMSE "
                   f"{100 * m['nrmse']:.2f} % — target (for a curved fit) ±{100 * TARGET_ENERGY:.0f} % at NRMSE <= "
                   f"{100 * TARGET_FIT_NRMSE:.1f} % {'met' if ok else '**missed**' if 'curve' in variant else '(lines, for comparison)'}.")
    return out


def main(argv=None) -> int:
    args = study_args(__doc__.splitlines()[0], argv)
    out = StudyOutput("spring_only", args.out)
    result = spring_only.run(CONFIG, args.data)
    metrics, verdicts, warnings = result.metrics, [], []
    rows = [f"| {spring} | {model if model in models else 'baseline: ' + model} | {sig} | {100 * m['nrmse']:.2f} % | {100 * m['energy_error']:+.1f}"
            f" % | {100 * m['peak_error']:.2f} % | {100 * m['transition_error']:.2f} % | {100 * m['relative_error']:.2f} % |"
            for spring, models in CONFIG.cases for model in (*models, *CONFIG.baselines) for sig, m in metrics[spring][model].items()]
    out.write_texts(result.texts)
    fits = result.tables["identification"].set_index(["spring", "model"])
    for spring, models in CONFIG.cases:
        for model in models:
            fit = fits.loc[(spring, model)]
            if np.isfinite(fit["yield_fraction"]):
                verdicts.append(f"- {spring}, {model}: yield fraction {fit['yield_fraction_initial']:.3f} where the loop "
                                f"leaves the solid line (seed Table 3.2: 0.869, 0.889), {fit['yield_fraction']:.4f} after "
                                f"least squares on the whole loop, {at_bound(fit)}.")
            worst = max(metrics[spring][model][s]["nrmse"] for s in CONFIG.signals)
            e = sorted(100 * metrics[spring][model][s]["energy_error"] for s in CONFIG.signals)
            verdicts.append(f"- {spring}, {model}: worst NRMSE {100 * worst:.2f} % — target < {100 * TARGET_NRMSE[spring]:.0f}"
                            f" % {'met' if worst < TARGET_NRMSE[spring] else '**missed**'}; energy error {e[0]:+.0f} to {e[-1]:+.0f} % "
                            f"(not a target: {ENERGY_WHY}).")
            warnings += [f"- {spring}, {model}: {w}" for w in fit["warnings"].split("; ") if w]
        curves = {sig: result.curves[(spring, sig)] for sig in CONFIG.signals}
        for sig, c in curves.items():
            figure_loops(out, spring, sig, c["record"], c["predicted"])
            figure_time(out, spring, sig, c["record"], c["predicted"])
        figure_transition(out, spring, curves["signal1"]["record"], curves["signal1"]["predicted"])
        figure_compounding(out, spring, curves["random"]["record"], curves["random"]["predicted"])
    figure_springs(out, {s: result.curves[(s, "outer")]["record"] for s, _ in CONFIG.cases})
    verdicts += transition_verdicts(metrics["multileaf"], fits.loc["multileaf"])
    verdicts += energy_verdicts(metrics["parabolic"], fits.loc["parabolic"])
    out.write_metrics(metrics)
    out.write_csv(result.tables["curves"].iloc[::2], "curves.csv")  # decimated: results stay small
    source = "your records (--data)" if args.data else "the high-fidelity leaf-stack rig's records (data/rig)"
    page = ["# Study 01: spring only", "", doc_markdown(__doc__), "", f"Reference data: {source}.", "",
            "Prediction: the EPLS connector on Exudyn's spring-only rig (static solver); baselines fitted to the same outer loop: the "
            "linear spring-damper (static solver) and Exudyn's native friction spring (its own connector, dynamic solver: the static one never "
            "lets it slip); `exudyn_vs_core_max_diff` in metrics.json is each connector's largest difference to its core law.", "",
            "| spring | fit variant | signal | NRMSE | energy error | peak error | transition error | relative error |",
            "|---|---|---|---|---|---|---|---|", *rows, "", "## Against the targets", "", *verdicts, "",
            "## Against the baselines", "", *spring_only.baseline_verdicts(metrics, CONFIG), "",
            "## Fit warnings", "", "What each fit report says it could not determine:", "", *(warnings or ["- none"]), ""]
    out.write_page("\n".join(page), notes=study_notes(__file__))
    print("\n".join(rows + verdicts))
    return 0


if __name__ == "__main__":
    run_main(main)
