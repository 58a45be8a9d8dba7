"""Study 02: loaded length — EPLS from the normal layout carried to six other layouts by Eq. 3.8.

Question
    The seed measured the spring at seven hanger spacings and validated Eq. 3.8 on four of
    them (Table 3.4): with k, k_L and k_UL identified at the normal layout only, does Eq. 3.8
    predict the loops at the other layouts?  How does the stiffness follow the loaded length,
    predicted against measured?

Source
    Seed §4.1–4.2, Eqs. 3.6–3.8, Table 3.4, Figs 3.26 (multi-leaf) and 3.27 (parabolic).

Data
    ``<spring>_<layout>_outer.csv`` for every layout of ``data/layouts.json``, from
    ``data/rig`` (the leaf-stack rig on flat hangers, standing in for measurements) or from
    ``--data DIR``.

Outputs (``results/loaded_length/``)
    ``loops_<spring>.png`` measured vs predicted loops at every layout, ``stiffness_vs_length.png``
    (k_L identified at each layout vs Eq. 3.8 from the normal layout), ``stiffness.csv``, and
    ``metrics.json`` shaped ``{spring: {formulation: {layout: {metric: value}}}}``.
"""

import sys

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from exleaf.identify import identify
from exleaf.laws import EPLS
from exleaf.metrics import all_metrics
from exleaf.rig_layouts import load_layouts
from exleaf.studykit import StudyOutput, load_record, loop_axes, record_path, study_args

SPRINGS = {"multileaf": ("elastic-linear", "elastic-nonlinear"), "parabolic": ("elastic-linear",)}
TARGET_NRMSE = 0.05


def main(argv=None) -> int:
    args = study_args(__doc__.splitlines()[0], argv)
    out = StudyOutput("loaded_length", args.out)
    layouts = load_layouts()
    metrics, rows, verdicts, stiff_rows = {}, [], [], []
    fig_k, ax_k = plt.subplots(figsize=(6.5, 4.5))
    for spring, models in SPRINGS.items():
        available = {n: l for n, l in layouts.items() if record_path(f"{spring}_{n}_outer", args.data).is_file()}
        if "normal" not in available:
            print(f"{spring}: no normal-layout record; skipped")
            continue
        records = {n: load_record(f"{spring}_{n}_outer", args.data) for n in available}
        metrics[spring] = {}
        ref = records["normal"]
        n_cols = min(4, len(available))
        n_rows = int(np.ceil(len(available) / n_cols))
        fig, axes = plt.subplots(n_rows, n_cols, figsize=(3.6 * n_cols, 3.2 * n_rows), squeeze=False)
        for model in models:
            base, _ = identify(ref["time"], ref["displacement"], ref["force"], model, layout=layouts["normal"],
                               source=f"exleaf study 02: {spring} normal layout")
            metrics[spring][model] = {}
            for (name, layout), ax in zip(available.items(), axes.flat):
                df = records[name]
                x, F = df["displacement"].to_numpy(), df["force"].to_numpy()
                pred = EPLS(base.with_layout(layout)).simulate(x)
                m = all_metrics(F, pred, x)
                metrics[spring][model][name] = m
                rows.append(f"| {spring} | {model} | {name} | {1000 * layout.a:.0f} / {1000 * layout.b:.0f} | "
                            f"{1000 * layout.loaded_length:.0f} | {100 * m['nrmse']:.2f} % | {100 * m['peak_error']:.2f} % |")
                if model == models[0]:
                    ax.plot(x * 1e3, F / 1e3, "k", lw=1.0, label="rig")
                    # the stiffness "measured" at this layout: identified from its own record
                    own, _ = identify(df["time"], x, F, "elastic-linear", layout=layout)
                    stiff_rows.append({"spring": spring, "layout": name, "a": layout.a, "b": layout.b,
                                       "loaded_length": layout.loaded_length, "k_L_measured": own.k_L,
                                       "k_UL_measured": own.k_UL, "k_measured": own.k,
                                       "k_L_eq38": base.with_layout(layout).k_L,
                                       "k_UL_eq38": base.with_layout(layout).k_UL, "k_eq38": base.with_layout(layout).k})
                ls = "--" if model == "elastic-linear" else "-"
                ax.plot(x * 1e3, pred / 1e3, ls=ls, lw=0.9, color="C0" if model == "elastic-linear" else "C3",
                        label=f"Eq. 3.8 + {model}")
                loop_axes(ax, f"{spring} {name} (L = {1000 * layout.loaded_length:.0f} mm)")
                ax.legend(fontsize=6)
            worst = max(v["nrmse"] for k, v in metrics[spring][model].items() if k != "normal")
            verdicts.append(f"- {spring}, {model}: worst NRMSE at the six other layouts {100 * worst:.2f} % — "
                            f"target < {100 * TARGET_NRMSE:.0f} % {'met' if worst < TARGET_NRMSE else '**missed**'}.")
        for ax in list(axes.flat)[len(available):]:
            ax.set_visible(False)
        fig.tight_layout()
        out.save_figure(fig, f"loops_{spring}.png")
        st = pd.DataFrame([r for r in stiff_rows if r["spring"] == spring])
        color = "C0" if spring == "multileaf" else "C2"
        ax_k.plot(st["loaded_length"] * 1e3, st["k_L_measured"] / 1e3, "o", color=color,
                  label=f"{spring}: k_L identified at each layout")
        ax_k.plot(st["loaded_length"] * 1e3, st["k_L_eq38"] / 1e3, "-", color=color,
                  label=f"{spring}: Eq. 3.8 from normal layout")
    ax_k.set_xlabel("loaded length L = a + b [mm]")
    ax_k.set_ylabel("layered stiffness k_L [N/mm]")
    ax_k.set_title("stiffness vs loaded length")
    ax_k.grid(True, alpha=0.3)
    ax_k.legend(fontsize=7)
    out.save_figure(fig_k, "stiffness_vs_length.png")
    out.write_csv(pd.DataFrame(stiff_rows), "stiffness.csv")
    out.write_metrics(metrics)
    source = "your records (--data)" if args.data else "the leaf-stack rig's records on flat hangers (data/rig)"
    page = ["# Study 02: loaded length", "", (__doc__ or "").strip(), "", f"Reference data: {source}.", "",
            "| spring | model | layout | a / b [mm] | L [mm] | NRMSE | peak error |", "|---|---|---|---|---|---|---|",
            *rows, "", "## Against the targets", "", *verdicts, "",
            "Eq. 3.8 is the stiffness ratio of a uniform, pinned beam (Eq. 3.6). Where the target is "
            "missed, compare `stiffness_vs_length.png`: a graduated stack's bending stiffness varies "
            "along the span (more leaves overlap near the seat), so moving the hangers inwards "
            "stiffens it more than a uniform beam would; the rig's curved hangers (R = 40 mm by "
            "default) also shorten the loaded length as the spring deflects.", ""]
    out.write_page("\n".join(page))
    print("\n".join(rows + verdicts))
    return 0


if __name__ == "__main__":
    sys.exit(main())
