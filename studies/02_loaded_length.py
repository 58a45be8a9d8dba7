"""Study 02: loaded length — EPLS from the normal layout carried to six other layouts by four layout laws.

Question
    The seed validated Eq. 3.8 on four of its rig's seven hanger spacings (Table 3.4): with k,
    k_L and k_UL identified at the normal layout only, which layout law predicts the loops at
    the others: Eq. 3.8 (uniform beam, pinned seat), the effective length of spring-design
    practice (clamp off the spans; leaf-graduation factor of a graduated stack; drawing of
    tapered leaves), beam theory of the clamped stack, or a law calibrated on one more layout?
    Does each do better with the continuous loaded length of the rig's curved hangers, or at
    fixed length with the hanger contacts' spacing at the working deflection (working length)?

Source
    Seed §4.1–4.2, Eqs. 3.6–3.8, Table 3.4, Figs 3.26–3.27.  Rigid U-bolts: the clamp is an
    inactive band as wide as the bolt spacing (factor 1; worked spring at
    https://tutorsglobe.com/question/a-semi-elliptical-laminated-vehicle-spring-to-5284047.aspx;
    SAE HS-788, https://saemobilus.sae.org/content/HS-788, could be searched for its scope only).
    Graduated leaves: deflection 12 F l³/((3 n_f + 2 n_g) E w t³) with n_f extra full-length and
    n_g graduated leaves (https://formuladen.com/en/deflection-at-end-of-leaf-spring-formula/Formula-20815),
    factor (3 n_f + 2 n_g)/(3 n) counted at each hanger.  Tapered leaves: bending stress 6 F x/(w t²)
    (https://www.roymech.co.uk/Useful_Tables/Springs/Springs_Leaf.html), constant where t² falls
    linearly towards the tip; a parabolic spring is two or more leaves tapered from a constant
    centre towards the ends (http://www.customclassictrucks.com/techarticles/1204cct_ford_f350_rear_suspension_upgrade/leaf_springs.html).
    No searchable source gives a tapered leaf's inactive clamp length: the law keeps beam
    theory's rigid clamp (cantilevers from the clamp edge).

Data
    ``<spring>_<layout>_outer.csv`` for every layout of ``data/layouts.json``, from
    ``data/rig`` (the leaf-stack rig on its default R = 40 mm arc hangers, standing in for
    measurements) or from ``--data DIR``.  The laws that need the spring's description (clamp
    length, leaf stack) and the continuous-length rows use ``data/springs``.

Outputs (``results/loaded_length/``)
    ``loops_<spring>.png`` measured vs predicted loops at every layout, ``stiffness_vs_length.png``
    (k_L identified at each layout vs every law from the normal layout), ``stiffness.csv``,
    ``laws.csv``, ``working_length.csv`` (each record's mean deflection and its layout there),
    ``params_<spring>_<formulation>_continuous.json`` (the parameter file of the
    continuous-length law with the smallest worst NRMSE: layout law and hangers included, for
    ``exleaf simulate``), and ``metrics.json`` shaped
    ``{spring: {"<formulation>, <law>": {layout: {metric: value}}}}``.
"""

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from exleaf.experiments import layouts
from exleaf.experiments.layouts import CLAMP_ONLY, CONTINUOUS, GRADUATION_FORCED, WORKING, key
from exleaf.geometry.rig_layouts import load_layouts
from exleaf.studykit.pages import StudyOutput, doc_markdown, loop_axes, run_main, study_args, study_notes

CONFIG = layouts.Config()
PAGES = {name: Path(__file__).parent / "pages" / f"02_{name}.md" for name in ("why", "tapered", "working")}
#: The issue's targets: worst NRMSE of the multi-leaf spring (effective length at all seven
#: layouts, calibrated at the five it was not calibrated on) and of the parabolic spring.
TARGET_MULTILEAF, TARGET_PARABOLIC = 0.04, 0.03
ENERGY_WHY = {"parabolic": "straight lines make the curved loop too wide at any layout, study 01",
              "multileaf": "the loop width comes from the normal layout's fit; a layout law only scales it"}
LAW_STYLE = {"eq3.8": ("--", "C0"), f"effective-length {CLAMP_ONLY}": ((0, (1, 3)), "C1"),
             f"effective-length {GRADUATION_FORCED}": ((0, (1, 3)), "C5"),
             "effective-length": ("-.", "C1"), "clamped-stack": (":", "C2"), "calibrated": ("-", "C3")}


def figure_loops(out, spring, curves, shown):
    n_cols = min(4, len(curves))
    n_rows = int(np.ceil(len(curves) / n_cols))
    fig, axes = plt.subplots(n_rows, n_cols, figsize=(3.6 * n_cols, 3.2 * n_rows), squeeze=False)
    for (name, c), ax in zip(curves.items(), axes.flat):
        x = c["record"]["displacement"].to_numpy()
        ax.plot(x * 1e3, c["record"]["force"] / 1e3, "k", lw=1.0, label="leaf-stack rig (reference)")
        for (label, (k, ls, color)), mark in zip(shown.items(), "osv^D<>"):
            ax.plot(x * 1e3, c["predicted"][k] / 1e3, ls=ls, lw=0.9, color=color, label=label, marker=mark,
                    markevery=0.1, ms=4, mfc="none")
        loop_axes(ax, f"{spring} {name} (L = {1000 * c['layout'].loaded_length:.0f} mm)")
    spare = list(axes.flat)[len(curves):]   # one legend for all panels: in the spare panel, else right
    for ax in spare:
        ax.axis("off")
    fig.tight_layout()
    handles = axes.flat[0].get_legend_handles_labels()
    (spare[0].legend(*handles, loc="center", fontsize=9) if spare else
     fig.legend(*handles, loc="upper left", bbox_to_anchor=(1.0, 0.95), fontsize=9))
    out.save_figure(fig, f"loops_{spring}.png")


def figure_stiffness(out, stiffness):
    springs = list(dict.fromkeys(stiffness["spring"]))
    fig, axes = plt.subplots(1, len(springs), figsize=(6.0 * len(springs), 4.5), squeeze=False)
    for spring, ax in zip(springs, axes.flat):
        st = stiffness[stiffness["spring"] == spring].sort_values("loaded_length")
        L = st["loaded_length"] * 1e3
        ax.plot(L, st["k_L_measured"] / 1e3, "ko", label="k_L identified at each layout")
        for law, (ls, color) in LAW_STYLE.items():
            if f"k_L_{law}" in st:
                ax.plot(L, st[f"k_L_{law}"] / 1e3, ls=ls, color=color, label=f"{law} from the normal layout"
                        + (f" (calibrated with {CONFIG.calibration[1]})" if law == "calibrated" else ""))
        ax.set(xlabel="loaded length L = a + b [mm]", ylabel="layered stiffness k_L [N/mm]",
               title=f"{spring}: stiffness vs loaded length")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    out.save_figure(fig, "stiffness_vs_length.png")


def worst(by_layout, skip=(), metric="nrmse"):  # the value [-] of largest magnitude over the layouts
    return max((v[metric] for k, v in by_layout.items() if k not in skip), key=abs)


def verdicts_for(spring, metrics):
    """The page's bullets against the issue's targets, and those of the other rows (reported)."""
    out, reported = [], []
    for k, by_layout in metrics.items():
        formulation, law = k.split(", ")
        fixed = CONTINUOUS not in formulation and ("(" not in formulation or WORKING in formulation)
        skip = CONFIG.calibration if law == "calibrated" and spring != "parabolic" and fixed else ()
        w, e = worst(by_layout, skip), worst(by_layout, skip, "energy_error")
        where = "the five layouts it was not calibrated on" if skip else "all seven layouts"
        line = (f"- {spring}, {k}: worst NRMSE at {where} {100 * w:.2f} %, largest energy error {100 * e:+.0f} % "
                f"(not a target: {ENERGY_WHY[spring]})")
        target = TARGET_PARABOLIC if spring == "parabolic" else TARGET_MULTILEAF
        # the effective-length target also with the rig's curved hangers (the spring file's own)
        on_hangers = spring != "parabolic" and law == "effective-length" and "(" not in formulation
        if on_hangers or fixed and (spring == "parabolic" or law in ("effective-length", "calibrated")):
            out.append(f"{line} — target at most {100 * target:.0f} % {'met' if w <= target else '**missed**'}.")
        else:
            reported.append(f"{line} (reported).")
    return out, reported


def why(metrics, stiffness, laws, working):
    """The page's explanation (``pages/02_*.md``), with the numbers of this run."""
    st = stiffness.set_index(["spring", "layout"])
    ratio = {sp: {c[4:]: st.loc[(sp, "min"), c] / st.loc[(sp, "normal"), c] for c in stiffness if c.startswith("k_L_")}
             for sp in dict.fromkeys(stiffness["spring"])}
    tapered = working_text = ""
    if "parabolic" in ratio:
        r = ratio["parabolic"]
        forced = max(worst(m) for k, m in metrics["parabolic"].items() if GRADUATION_FORCED in k and CONTINUOUS not in k)
        tapered = PAGES["tapered"].read_text().strip().format(
            eff=r["effective-length"], stack=r["clamped-stack"], measured=r["measured"], eq38=r["eq3.8"],
            clamp_only=r[f"effective-length {CLAMP_ONLY}"], forced=f"worst NRMSE {100 * forced:.2f} %",
            **layouts.master_leaf_shares("parabolic", *(load_layouts()[n] for n in ("normal", "min"))))
    if len(working):
        shift = 1e3 * (working["a"] + working["b"] - working["a_working"] - working["b_working"])
        working_text = PAGES["working"].read_text().strip().format(deflection=1e3 * working["deflection"].mean(),
                                                           shift_min=shift.min(), shift_max=shift.max(), working=WORKING)
    return PAGES["why"].read_text().format(
        ratios="\n".join(f"- {sp}: " + ", ".join(f"{n} {v:.3f}" for n, v in r.items() if v == v) for sp, r in ratio.items()),
        second=CONFIG.calibration[1], tapered=tapered, working=working_text,
        calibrated="; ".join(f"{r.spring}: {r.label}" for r in laws.itertuples() if r.law == "calibrated")).split("\n")


def main(argv=None) -> int:
    args = study_args(__doc__.splitlines()[0], argv)
    out = StudyOutput("loaded_length", args.out)
    result = layouts.run(CONFIG, args.data)
    metrics, rows, verdicts, reported = result.metrics, [], [], []
    for spring, models in CONFIG.cases:
        if spring not in metrics:
            print(f"{spring}: no {CONFIG.reference}-layout record; skipped")
            continue
        curves = {n: c for (s, n), c in result.curves.items() if s == spring}
        for k, by_layout in metrics[spring].items():
            cells = " | ".join(f"{100 * by_layout[n]['nrmse']:.2f} ({100 * by_layout[n]['energy_error']:+.0f})"
                               for n in curves)
            rows.append(f"| {spring} | {k} | {cells} | {100 * worst(by_layout):.2f} | "
                        f"{100 * worst(by_layout, metric='energy_error'):+.0f} |")
        targets, others = verdicts_for(spring, metrics[spring])
        verdicts, reported = verdicts + targets, reported + others
        formulation = models[0]
        shown = {label: (key(formulation, law), ls, color) for label, law, ls, color in (
            ("Eq. 3.8", "eq3.8", "--", "C0"), ("effective length", "effective-length", "-.", "C1"),
            ("clamped stack", "clamped-stack", ":", "C2")) if key(formulation, law) in metrics[spring]}
        continuous = key(f"{formulation} + {CONTINUOUS}", "clamped-stack")
        if continuous in metrics[spring]:
            shown["clamped stack + continuous length"] = (continuous, "-", "C4")
        figure_loops(out, spring, curves, shown)
    figure_stiffness(out, result.tables["stiffness"])
    out.write_csv(result.tables["stiffness"], "stiffness.csv")
    out.write_csv(result.tables["laws"], "laws.csv")
    out.write_csv(result.tables["working"], "working_length.csv")
    out.write_texts(result.texts)
    out.write_metrics(metrics)
    layouts_row = list(curves) if metrics else []
    source = "your records (--data)" if args.data else "the leaf-stack rig's records on R = 40 mm hangers (data/rig)"
    page = ["# Study 02: loaded length", "", doc_markdown(__doc__), "", f"Reference data: {source}.", "",
            "## Laws used", "", *[f"- {r.spring}: {r.label}" for r in result.tables["laws"].itertuples()], "",
            "## NRMSE [%] (energy error per cycle [%]) at each layout", "",
            f"| spring | model, law | {' | '.join(layouts_row)} | worst NRMSE | largest energy error |",
            "|---|---|" + "---|" * len(layouts_row) + "---|---|", *rows, "", "## Against the targets", "", *verdicts,
            "", "The other rows, reported beside them:", "", *reported,
            "", *why(metrics, result.tables["stiffness"], result.tables["laws"], result.tables["working"])]
    out.write_page("\n".join(page), notes=study_notes(__file__))
    print("\n".join(rows + verdicts))
    return 0


if __name__ == "__main__":
    run_main(main)
