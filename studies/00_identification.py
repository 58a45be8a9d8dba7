"""Study 00b: identify EPLS from an outer loop and predict a random record.

Question
    Does the automatic identification of ``exleaf.fit.identify`` (seed §2.3.2 and §3.1, done by
    hand in the seed's Figs 3.12 and 3.20) give EPLS properties that predict a record the
    identification never saw, for springs that are not EPLS at all?  Which of the seed's
    lines, curved envelopes and the exponential transition does it take, and what
    does each fit report say it could not determine?

Source
    Seed §2.3 (properties k, k_L, k_UL, f_y), §2.4 and §3.2 (validation on random input).

Data
    The records kept aside (``exleaf.experiments.aside``: Fancher-type springs, multi-leaf-like,
    parabolic-like and progressive, with sensor noise), and, when present, the high-fidelity rig's
    ``<spring>_normal_outer.csv`` / ``<spring>_normal_random.csv`` in ``data/rig`` (or in
    ``--data``).

Outputs (``results/identification/``)
    ``loops_<spring>.png`` measured vs predicted loops, ``random_<spring>.png`` force time
    histories, ``params_<spring>_<variant>.json``, ``metrics.json`` shaped
    ``{spring: {variant: {"outer_fit": {...}, "random": {...}}}}``, ``closest_law.csv`` (every law
    kind from the rig outer loop on every rig record: NRMSE, energy error).  Fit variants:
    elastic-linear, elastic-nonlinear (lines, linear transition), ``-exp`` (exponential
    transition), ``-curve`` (curved envelopes).
"""

import matplotlib.pyplot as plt
from matplotlib.patches import Patch

from exleaf.experiments import identification
from exleaf.experiments.baselines import wins as beats
from exleaf.studykit.pages import StudyOutput, doc_markdown, loop_axes, run_main, study_args, study_notes

CONFIG = identification.Config()
STYLES = (("C0", "--", "o"), ("C3", "-", "s"), ("C1", "-.", "^"), ("C2", ":", "v"), ("C4", "-", "D"))
#: Curved envelopes from a noisy outer loop (progressive aside spring; rig parabolic spring)
TARGETS = {"progressive": ("random", 0.03), "parabolic": ("outer_fit", 0.015)}
TARGET_ENERGY = 0.10


def verdicts(metrics):
    """Curved fits against their targets: energy per outer cycle within ±10 % and an NRMSE bound."""
    out = []
    for spring, (record, bound) in TARGETS.items():
        for variant, m in metrics.get(spring, {}).items():
            if "curve" not in variant:
                continue
            energy, error = m["outer_fit"]["energy_error"], m[record]["nrmse"]
            ok = abs(energy) <= TARGET_ENERGY and error <= bound
            out.append(f"- {spring}, {variant}: energy per outer cycle {100 * energy:+.1f} %, NRMSE ({record}) "
                       f"{100 * error:.2f} % — target ±{100 * TARGET_ENERGY:.0f} % at NRMSE <= {100 * bound:.1f} % "
                       f"{'met' if ok else '**missed**'}.")
    return out


def closest_section(result):
    """The closest-law table (every law from the rig outer loop on every rig record) and its verdict."""
    if "closest_law" not in result.tables or result.tables["closest_law"].empty:
        return []
    tab, picks = result.tables["closest_law"], result.tables["auto_pick"]
    laws = list(dict.fromkeys(tab["law"]))
    rows = ["| spring | record | " + " | ".join(laws) + " | closest |", "|---|---|" + "---|" * (len(laws) + 1)]
    wins = {"NRMSE": [], "energy": []}
    for (spring, record), g in tab.groupby(["spring", "record"], sort=False):
        by = g.set_index("law")
        cells = [f"{100 * by.nrmse[law]:.2f} % / {100 * by.energy_error[law]:+.1f} %" for law in laws]
        rows.append(f"| {spring} | {record} | " + " | ".join(cells) + f" | {by.nrmse.idxmin()} |")
        v, f = by.loc["EPLS, vehicle file"], by.loc["native friction spring"]
        on_nrmse, on_energy = beats(v.to_dict(), f.to_dict())
        wins["NRMSE"].append(on_nrmse)
        wins["energy"].append(on_energy)
    n = len(wins["NRMSE"])
    both = all(wins["NRMSE"]) and all(wins["energy"])
    verdict = (f"{'yes' if both else 'no'}: it has the lower NRMSE on {sum(wins['NRMSE'])} of {n} records and the "
               f"smaller energy error on {sum(wins['energy'])} of {n}")
    auto = [f"- {r.spring}: the data chain picked **{r.vehicle_file}** ({r.vehicle_by}: {r.vehicle_rule}, among the six EPLS "
            f"variants, all carried by the truck's continuous-length law and compiled connector); `--model auto` (every law "
            f"kind, held-out NRMSE) would pick {r.winner} ({100 * r.nrmse_held_out:.2f} %)." for r in picks.itertuples()]
    return ["## Which law is closest to the leaf stack", "",
            "Each law identified from the rig outer loop (the vehicle's EPLS is its file "
            "`data/params/<spring>_epls.json`; "
            "the EPLS variant from the outer loop is the one `exleaf.fit.auto.best_epls` takes on that loop, the data chain's rule). Cells: "
            "NRMSE / energy error per cycle.", "", *rows, "",
            f"Does the vehicle's EPLS (the data chain's files) beat the native friction spring on NRMSE and energy "
            f"on every record? {verdict}.", "",
            *auto, ""]


def reference_label(name, data):
    """What the black line is: the leaf-stack rig model, your record, or an aside spring law."""
    if name in CONFIG.rig_springs:
        return "your record (--data)" if data else "rig model (leaf stack)"
    return "aside spring law (with sensor noise)"


def figures(out, name, curves, metrics, data=None):
    """Outer loop (top left) and each variant's error against the reference (bottom left: the
    series that overlap in a narrow loop are told apart there), NRMSE per variant on the fitted
    and the unseen record (right); one legend right of the panels."""
    (so, Fo), (sr, Fr) = curves["outer"], curves["random"]
    ref, x = reference_label(name, data), so.displacement * 1e3
    fig = plt.figure(figsize=(13, 6.8))
    grid = fig.add_gridspec(2, 2, height_ratios=[3, 2], width_ratios=[2, 1])
    loop, err, bars = fig.add_subplot(grid[0, 0]), fig.add_subplot(grid[1, 0]), fig.add_subplot(grid[:, 1])
    fig_t, ax_t = plt.subplots(2, 1, figsize=(12, 6), sharex=True, gridspec_kw={"height_ratios": [3, 2]})
    loop.plot(x, Fo / 1e3, "k", lw=1.4, label=ref)
    ax_t[0].plot(sr.time, Fr / 1e3, "k", lw=1.2, label=ref)
    for ax in (err, ax_t[1]):
        ax.axhline(0.0, color="k", lw=0.8)
    variants = list(curves["predicted"])
    for i, ((model, (Fp_o, Fp_r)), (color, ls, mark)) in enumerate(zip(curves["predicted"].items(), STYLES)):
        style = dict(color=color, ls=ls, marker=mark, markevery=0.06, ms=5, mfc="none")
        loop.plot(x, Fp_o / 1e3, lw=0.9, label=f"EPLS {model}", **style)
        err.plot(x, (Fp_o - Fo) / 1e3, lw=0.8, **style)
        sparse = {**style, "markevery": (i * len(sr) // 60, len(sr) // 12)}     # a few marks: the traces wiggle
        ax_t[0].plot(sr.time, Fp_r / 1e3, lw=0.8, label=f"EPLS {model}", **sparse)
        ax_t[1].plot(sr.time, (Fp_r - Fr) / 1e3, lw=0.7, **sparse)
        for dy, record, hatch in ((-0.2, "outer_fit", None), (0.2, "random", "//")):
            bars.barh(i + dy, 100 * metrics[model][record]["nrmse"], 0.38, color=color, hatch=hatch,
                      edgecolor="k", lw=0.5)
    bars.legend(handles=[Patch(facecolor="w", edgecolor="k", label="outer loop (fitted)"),
                         Patch(facecolor="w", edgecolor="k", hatch="//", label="random (unseen)")], fontsize=8, loc="lower right")
    bars.set_yticks(range(len(variants)), variants, fontsize=8)
    bars.invert_yaxis()
    bars.set(xlabel="NRMSE against the reference [%]", title="error per fit variant")
    loop_axes(loop, f"{name}: outer loop (identification record)").set_xlabel("")
    err.set(xlabel="displacement [mm]", ylabel="prediction − reference [kN]")
    ax_t[0].set(ylabel="force [kN]", title=f"{name}: force under random input (unseen), reference vs predicted")
    ax_t[1].set(xlabel="time [s]", ylabel="prediction − reference [kN]")
    for f, ax in ((fig, loop), (fig_t, ax_t[0])):
        for a in f.axes:
            a.grid(True, alpha=0.3)
        f.tight_layout(rect=(0, 0, 0.8, 1))
        f.legend(*ax.get_legend_handles_labels(), loc="upper left", bbox_to_anchor=(0.8, 0.97), fontsize=8)
    out.save_figure(fig, f"loops_{name}.png")
    out.save_figure(fig_t, f"random_{name}.png")


def main(argv=None) -> int:
    args = study_args(__doc__.splitlines()[0], argv)
    out = StudyOutput("identification", args.out)
    result = identification.run(CONFIG, args.data)
    out.write_texts(result.texts)
    warnings = result.tables["warnings"]
    rows = ["| spring | fit variant | fit NRMSE (outer) | energy error per outer cycle | NRMSE (random) | "
            "energy error (random) | warnings |", "|---|---|---|---|---|---|---|"]
    notes = []
    for name, by_variant in result.metrics.items():
        for variant, m in by_variant.items():
            said = warnings.query("spring == @name and variant == @variant")["warning"].tolist()
            rows.append(f"| {name} | {variant} | {100 * m['outer_fit']['nrmse']:.2f} % | "
                        f"{100 * m['outer_fit']['energy_error']:+.1f} % | {100 * m['random']['nrmse']:.2f} % | "
                        f"{100 * m['random']['energy_error']:+.1f} % | {len(said)} |")
            notes += [f"- {name}, {variant}: {w}" for w in said]
        figures(out, name, result.curves[name], by_variant, args.data)
    out.write_metrics(result.metrics)
    if "closest_law" in result.tables:
        out.write_csv(result.tables["closest_law"], "closest_law.csv")
    page = ["# Study 00b: identification from the outer loop", "", doc_markdown(__doc__), "",
            "Identified from the outer loop (the aside springs' with their sensor noise); the energy error is "
            "that of the energy dissipated per cycle (`exleaf.analysis.metrics.energy_error`), on the outer loop the "
            "fit saw and on the random record it did not.", "", *rows, "", "## Against the targets", "",
            *verdicts(result.metrics), "", *closest_section(result), "## Fit warnings", "",
            "What each fit report says it could not determine (parameters at a bound or undetermined):", "",
            *(notes or ["- none"]), ""]
    out.write_page("\n".join(page), notes=study_notes(__file__))
    print("\n".join(rows + notes))
    return 0


if __name__ == "__main__":
    run_main(main)
