"""Study 00: identify EPLS from an outer loop and predict a random record.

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
    ``{spring: {variant: {"outer_fit": {...}, "random": {...}}}}``.  Fit variants:
    elastic-linear, elastic-nonlinear (lines, linear transition), ``-exp`` (exponential
    transition), ``-curve`` (curved envelopes).
"""

import matplotlib.pyplot as plt

from exleaf.experiments import identification
from exleaf.studykit.pages import StudyOutput, doc_markdown, loop_axes, run_main, study_args, study_notes

CONFIG = identification.Config()
STYLES = ("C0--", "C3-", "C1-.", "C2:", "C4-")
#: Issue 12: curved envelopes from a noisy outer loop (progressive aside spring; rig parabolic spring)
TARGETS = {"progressive": ("random", 0.03), "parabolic": ("outer_fit", 0.015)}
TARGET_ENERGY = 0.10


def verdicts(metrics):
    """Curved fits against the issue's targets: energy per outer cycle within ±10 % and an NRMSE bound."""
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


def figures(out, name, curves):
    (so, Fo), (sr, Fr) = curves["outer"], curves["random"]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    fig_t, ax_t = plt.subplots(figsize=(11, 3.8))
    ax_t.plot(sr.time, Fr / 1e3, "k", lw=1.0, label="measured")
    axes[0].plot(so.displacement * 1e3, Fo / 1e3, "k", lw=1.0, label="measured")
    axes[1].plot(sr.displacement * 1e3, Fr / 1e3, "k", lw=0.6, label="measured")
    for (model, (Fp_o, Fp_r)), style in zip(curves["predicted"].items(), STYLES):
        axes[0].plot(so.displacement * 1e3, Fp_o / 1e3, style, lw=1.0, label=f"EPLS {model}")
        axes[1].plot(sr.displacement * 1e3, Fp_r / 1e3, style, lw=0.6, label=f"EPLS {model}")
        ax_t.plot(sr.time, Fp_r / 1e3, style, lw=0.8, label=f"EPLS {model}")
    loop_axes(axes[0], f"{name}: outer loop (identification record)")
    loop_axes(axes[1], f"{name}: random input (unseen)")
    for ax in axes:
        ax.legend(fontsize=8)
    ax_t.set_xlabel("time [s]")
    ax_t.set_ylabel("force [kN]")
    ax_t.set_title(f"{name}: force under random input, measured vs predicted")
    ax_t.grid(True, alpha=0.3)
    ax_t.legend(fontsize=8)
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
        figures(out, name, result.curves[name])
    out.write_metrics(result.metrics)
    page = ["# Study 00b: identification from the outer loop", "", doc_markdown(__doc__), "",
            "Identified from the outer loop (the aside springs' with their sensor noise); the energy error is "
            "that of the energy dissipated per cycle (`exleaf.analysis.metrics.energy_error`), on the outer loop the "
            "fit saw and on the random record it did not.", "", *rows, "", "## Against the targets", "",
            *verdicts(result.metrics), "", "## Fit warnings", "",
            "What each fit report says it could not determine (parameters at a bound or undetermined):", "",
            *(notes or ["- none"]), ""]
    out.write_page("\n".join(page), notes=study_notes(__file__))
    print("\n".join(rows + notes))
    return 0


if __name__ == "__main__":
    run_main(main)
