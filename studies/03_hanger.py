"""Study 03: a leaf spring on curved hangers, where the loaded length changes as it deflects.

Question
    The seed (§4.3) shows that Eq. 3.8 carries EPLS from one hanger layout to another, and leaves
    open whether the combined model also predicts a *continuous* change of the loaded length
    ("It should be confirmed..."). On curved hangers the contact points roll inwards as the spring
    flattens, so the loaded length falls with deflection. Does EPLS with a continuously changing
    loaded length (``exleaf.laws.epls_variable``: EPLS in ``ξ = s(x)·x``, with
    ``s = k(a(x), b(x))/k_ref`` by Eq. 3.8 and ``a(x)``, ``b(x)`` from ``exleaf.geometry.hanger``) predict
    the spring on curved hangers better than EPLS with a fixed length, and does the hanger module
    predict where the spring touches?

Source
    Seed §4 (Eqs. 3.6–3.8, Figs 3.24–3.27) and the open question at the end of §4.3; docs/model_decisions.md,
    "Continuous loaded length" and "Hanger geometry".

Method
    1. The high-fidelity leaf-stack rig (``exleaf.exudyn.leafstack``) drives each spring through
       its outer loop at the seed's normal layout (a = 510 mm, b = 478 mm) on knife-edge hangers
       (R = 0: the contact points stay put, the rig's fixed-length reference), and on circular
       hangers of R = 50, 100 and 200 mm (the rig's standard outer loop, ``run_named``). The
       records come from ``--data`` or ``data/rig`` when a file
       ``<spring>_normal_outer_R<mm>.csv`` is there, else from this study's own earlier rig run
       ``results/hanger/rig_<spring>_R<mm>.csv``; otherwise (or with ``--rerun-rig``) the study
       runs the rig and writes that file.
    2. Both EPLS formulations are identified (``exleaf.fit.identify``) from the knife-edge record only.
    3. On every curved hanger, with the same parameters, four predictions: ``fixed`` (plain EPLS,
       the free-state spans); ``continuous`` (EPLS in ξ, spans from the hanger module with the
       beam as the spring is built: the rig's clamped seat, and the layered stack's EI(s) where
       the leaves touch along their length, tip-coupled cantilevers where they touch only at the
       tips, both from the spring file); ``continuous-layered`` (layered EI(s) whatever the
       contact); ``continuous-design`` (the end-slope formulas as written: pinned seat, uniform
       EI); ``continuous-rigL`` (EPLS in ξ with the spans the rig itself reports: it separates
       the force law's proposal from the geometry's prediction).  No number is fitted to the
       curved-hanger records.

    History, stated because it bears on the verdict: the first run (commit e44f926) used the
    layered EI(s) for both springs, chosen before any comparison.  It met the target on the
    multi-leaf spring and missed it on the parabolic spring (error reductions 37-41 %): its
    contact points moved ~25 % more than the rig's.  The parabolic spring's file says its
    leaves touch only at the tips (liners), which contradicts the layered-beam assumption of
    a shared curvature; the tip-coupled beam was added on that ground, and that run's
    numbers stay in the table as ``continuous-layered``.
    4. Metrics against the rig's force (``exleaf.analysis.metrics``), the loaded-length change seen by the
       rig, and the target: where the loaded length changes by more than 2 % over the record,
       ``continuous`` should at least halve the NRMSE of ``fixed``.
    5. Eye-and-shackle ends (``exleaf.experiments.shackle_truck``): EPLS against the rig on an eye and a shackle
       (seat and pin forces, ``data/shackle``; target 5 %), the truck on shackles against it on hangers.

Outputs (``results/hanger/``)
    ``loops_<spring>.png`` (rig vs fixed vs continuous loops), ``loaded_length_<spring>.png``
    (contact points and loaded length vs deflection, hanger module vs rig),
    ``error_vs_radius_<spring>.png`` (NRMSE and energy error), ``curves_<spring>_R<mm>.csv``,
    ``params_<spring>_<model>.json``,
    ``metrics.json`` shaped ``{spring: {formulation: {"R=<mm>": {metric: value}}}}`` with
    formulation ``<model>/<length model>`` (``eye_shackle``: step 5), ``shackle_pin_forces.png``, ``README.md``.
"""

from dataclasses import replace
from itertools import product

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from exleaf.experiments import hanger, shackle_truck
from exleaf.studykit.figures import pin_force_figure
from exleaf.studykit.pages import StudyOutput, doc_markdown, loop_axes, run_main, study_args, study_notes

CONFIG, LENGTH_MODELS = hanger.Config(), hanger.LENGTH_MODELS
MODELS, CURVED, TARGET_CHANGE, TARGET_REDUCTION = CONFIG.models, CONFIG.curved, CONFIG.target_change, CONFIG.target_reduction
GEOMETRY_LABELS = {"continuous": ("-", "module, beam as built"), "continuous-layered": ("--", "module, layered EI"),
                   "continuous-design": (":", "module, pinned uniform beam")}


def figures(out, spring, result):
    fig_loops, ax_loops = plt.subplots(len(MODELS), len(CURVED), figsize=(4.6 * len(CURVED), 7.6), squeeze=False)
    fig_len, ax_len = plt.subplots(1, 3, figsize=(15, 4.3))
    for j, r in enumerate(CURVED):
        c = result.curves[(spring, r)]
        df, lay, geo = c["record"], c["hangers"].layout, c["geometry"]
        x, F = df["displacement"].to_numpy(), df["force"].to_numpy()
        for i, model in enumerate(MODELS):
            ax = ax_loops[i][j]
            ax.plot(x * 1e3, F / 1e3, "k", lw=1.2, label="leaf-stack rig")
            ax.plot(x * 1e3, c["predicted"][model]["fixed"] / 1e3, "C0--", lw=1.0, label="EPLS, fixed length")
            ax.plot(x * 1e3, c["predicted"][model]["continuous"] / 1e3, "C3-", lw=1.0, label="EPLS, continuous length")
            loop_axes(ax, f"{model}, R = {r} mm")
            ax.legend(fontsize=7)
        # geometry figure: the hanger module against the rig's contact points
        xs = np.linspace(x.min(), 0.0, 100)
        for name, (style, label) in GEOMETRY_LABELS.items():
            if name == "continuous-layered" and geo[name].slope_gains == geo["continuous"].slope_gains:
                continue
            st = geo[name].state(xs)
            ax_len[0].plot(xs * 1e3, (st.a - lay.a) * 1e3, f"C{j}{style}", lw=1.0, label=f"R={r} mm, {label}")
            ax_len[1].plot(xs * 1e3, (st.b - lay.b) * 1e3, f"C{j}{style}", lw=1.0)
            ax_len[2].plot(xs * 1e3, st.L * 1e3, f"C{j}{style}", lw=1.0)
        ax_len[0].plot(x * 1e3, (df["front_contact_x"] - lay.a) * 1e3, f"C{j}.", ms=2.5, label=f"R={r} mm, rig")
        ax_len[1].plot(x * 1e3, (-df["rear_contact_x"] - lay.b) * 1e3, f"C{j}.", ms=2.5)
        ax_len[2].plot(x * 1e3, c["table"]["loaded_length_rig"] * 1e3, f"C{j}.", ms=2.5)
    for ax, title, ylabel in zip(ax_len, ("front contact: a(δ) − a", "rear contact: b(δ) − b", "loaded length L(δ)"),
                                 ("contact shift [mm]", "contact shift [mm]", "loaded length [mm]")):
        ax.set(xlabel="seat displacement δ [mm]", ylabel=ylabel, title=f"{spring}: {title}")
        ax.grid(True, alpha=0.3)
    ax_len[0].legend(fontsize=6.5)
    out.save_figure(fig_loops, f"loops_{spring}.png")
    out.save_figure(fig_len, f"loaded_length_{spring}.png")
    fig_e, ax_e = plt.subplots(2, len(MODELS), figsize=(11, 7.6), squeeze=False)
    for (j, (metric, ylabel)), (i, model) in product(enumerate((("nrmse", "NRMSE against the rig [%]"), (
            "energy_error", "energy error per cycle [%]"))), enumerate(MODELS)):
        ax = ax_e[j][i]
        for name, style in zip(LENGTH_MODELS, ("C0o--", "C3s-", "C1v--", "C2^:", "C7d-.")):
            ax.plot(CURVED, [100 * result.metrics[spring][f"{model}/{name}"][f"R={r}"][metric] for r in CURVED],
                    style, label=f"EPLS, {name}")
        ax.set(xlabel="hanger radius R [mm]", ylabel=ylabel, title=f"{spring}, {model}")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig_e.tight_layout()
    out.save_figure(fig_e, f"error_vs_radius_{spring}.png")


def main(argv=None) -> int:
    args = study_args(__doc__.splitlines()[0], argv, extra=lambda p: p.add_argument(
        "--rerun-rig", action="store_true", help="run the leaf-stack rig again instead of reusing its records"))
    out = StudyOutput("hanger", args.out)
    result = hanger.run(replace(CONFIG, rig_folder=str(out.folder), rerun_rig=args.rerun_rig), args.data)
    metrics, rows, verdicts = result.metrics, [], []
    for name, df in result.tables.items():  # the rig records run now
        out.write_csv(df, f"{name}.csv")
    out.write_texts(result.texts)
    rows += ["NRMSE against the rig, with the energy error per cycle in brackets:", "",
             "| spring | model | R [mm] | L change | NRMSE fixed | NRMSE continuous | reduction | NRMSE cont.-layered"
             " | NRMSE cont.-design | NRMSE cont.-rigL | target |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for spring, m_spring in metrics.items():
        for r in CURVED:
            out.write_csv(pd.DataFrame(result.curves[(spring, r)]["table"]), f"curves_{spring}_R{r}.csv")
            for model in MODELS:
                m = {name: m_spring[f"{model}/{name}"][f"R={r}"] for name in LENGTH_MODELS}
                change, red = m["continuous"]["loaded_length_change"], m["continuous"]["error_reduction"]
                applies, met = m["continuous"]["target_applies"], m["continuous"]["target_met"]
                target = ("met" if met else "**missed**") if applies else f"n/a (L change <= {TARGET_CHANGE:.0%})"
                cells = {name: f"{100 * v['nrmse']:.2f} % ({100 * v['energy_error']:+.0f} %)" for name, v in m.items()}
                rows.append(f"| {spring} | {model} | {r} | {100 * change:.1f} % | {cells['fixed']} | "
                            f"{cells['continuous']} | {100 * red:.0f} % | {cells['continuous-layered']} | "
                            f"{cells['continuous-design']} | {cells['continuous-rigL']} | {target} |")
                if applies and not met:
                    verdicts.append(f"{spring}, {model}, R = {r} mm: the loaded length changes by "
                                    f"{100 * change:.1f} % but the continuous model removes only {100 * red:.0f} % "
                                    f"of the fixed-length NRMSE ({100 * m['fixed']['nrmse']:.2f} % -> "
                                    f"{100 * m['continuous']['nrmse']:.2f} %).")
        figures(out, spring, result)
    section = shackle_truck.study_section()
    out.write_metrics({**metrics, "eye_shackle": section["metrics"]})
    pin_force_figure(out, section["curves"])
    if verdicts:
        verdict = "**Target missed** where stated:\n\n" + "\n".join(f"- {v}" for v in verdicts)
    else:
        verdict = ("Target met: wherever the loaded length changed by more than "
                   f"{TARGET_CHANGE:.0%}, the continuous model removed at least {TARGET_REDUCTION:.0%} "
                   "of the fixed-length model's NRMSE.")
    notes = []
    for spring, m_s in metrics.items():
        for model in MODELS:
            for r in CURVED:
                lay, rig_l, fixed = (m_s[f"{model}/{name}"][f"R={r}"] for name in ("continuous-layered",
                                                                                    "continuous-rigL", "fixed"))
                if lay["loaded_length_change"] > TARGET_CHANGE and lay["error_reduction"] < TARGET_REDUCTION:
                    notes.append(f"{spring}, {model}, R = {r} mm: the beam model chosen first (layered leaves) "
                                 f"changes the fixed-length NRMSE by {-100 * lay['error_reduction']:+.0f} %.")
                if rig_l["error_reduction"] < TARGET_REDUCTION and fixed["loaded_length_change"] > TARGET_CHANGE:
                    notes.append(f"{spring}, {model}, R = {r} mm: even with the rig's own spans the law "
                                 f"removes only {100 * rig_l['error_reduction']:.0f} %.")
    residual = max(m_s[f"{model}/continuous-rigL"][f"R={r}"]["nrmse"]
                   for m_s in metrics.values() for model in MODELS for r in CURVED)
    verdict += ("\n\nNot met, or met only with the beam model revised after the first comparison:\n\n"
                + ("\n".join(f"- {n}" for n in notes) if notes else "- nothing") +
                f"\n\nThe force law itself is not exact: with the rig's own contact points "
                f"(``continuous-rigL``) the NRMSE is still up to {100 * residual:.1f} %. Eq. 3.8 is the "
                "stiffness ratio of a pinned, uniform beam, while the rig's spring is a clamped stack, and "
                "on an arc the contact point settles below the free shape (by about R·(θ0 − θ)²/2), which "
                "EPLS in ξ = s(x)·x does not see. Where ``continuous-design`` does best (parabolic spring) "
                "it is by compensating errors: it under-predicts the contact motion (see "
                "``loaded_length_parabolic.png``) while the law with the true motion over-predicts the "
                "stiffening.")
    knife = ", ".join(f"{spring} {model} {100 * m_s[f'{model}/fixed']['R=0']['energy_error']:+.0f} %"
                      for spring, m_s in metrics.items() for model in MODELS)
    verdict += ("\n\nDissipated energy per cycle (the brackets of the table) is not improved: the relative "
                f"energy error of the identified EPLS is already large on the knife-edge record it was fitted to "
                f"({knife}), and scaling the whole band by s(x) widens the predicted loop as the spring stiffens.")
    page = ("# Study 03: curved hangers and a continuously changing loaded length\n\n" + doc_markdown(__doc__) +
            "\n\n## Results\n\n" + "\n".join(rows) + "\n\n## Verdict\n\n" + verdict + "\n\n" + section["page"] + "\n")
    out.write_page(page, notes=study_notes(__file__))
    print("\n".join(rows))
    print(verdict)
    return 0


if __name__ == "__main__":
    run_main(main)
