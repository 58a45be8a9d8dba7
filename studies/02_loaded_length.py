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
    ``data/rig`` (the leaf-stack rig on its default R = 40 mm arc hangers, standing in for
    measurements) or from ``--data DIR``.  On the built-in data the multi-leaf spring is also
    carried by beam theory of its clamped, graduated stack
    (:func:`exleaf.loaded_length.scale_stiffness_clamped_stack`, from ``data/springs``) in place
    of Eq. 3.8, to show how much of the miss at short layouts is the clamp and the graduation.

Outputs (``results/loaded_length/``)
    ``loops_<spring>.png`` measured vs predicted loops at every layout, ``stiffness_vs_length.png``
    (k_L identified at each layout vs Eq. 3.8 from the normal layout), ``stiffness.csv``, and
    ``metrics.json`` shaped ``{spring: {formulation: {layout: {metric: value}}}}``.
"""

import sys

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from exleaf.hanger import layered_bending_stiffness
from exleaf.identify import identify
from exleaf.laws import EPLS
from exleaf.loaded_length import scale_stiffness_clamped_stack
from exleaf.metrics import all_metrics
from exleaf.rig_layouts import load_layouts
from exleaf.studykit import StudyOutput, load_record, loop_axes, record_path, study_args

SPRINGS = {"multileaf": ("elastic-linear", "elastic-nonlinear"), "parabolic": ("elastic-linear",)}
TARGET_NRMSE = 0.05
CLAMPED = "elastic-linear, clamped-stack scaling"


def clamped_stack_carrier(spring: str):
    """``(params, layout) -> params`` by the clamped-stack beam, or None (no full-contact stack
    description of this spring in data/springs)."""
    from exleaf.paths import data_dir
    from exleaf.stack import load_spring

    path = data_dir() / "springs" / f"{spring}.json"
    if not path.is_file():
        return None
    spec = load_spring(str(path))
    if any(getattr(lf, "contact", "full") != "full" for lf in spec.leaves[1:]):
        return None
    EI = layered_bending_stiffness(spec.leaves, spec.material.E)

    def carry(params, layout):
        ratio = scale_stiffness_clamped_stack(1.0, params.layout, layout, EI, spec.clamp.half_length)
        return params.with_stiffness_ratio(ratio, layout, "clamped-stack beam theory")

    return carry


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
        carriers = {model: (model, lambda p, lay: p.with_layout(lay)) for model in models}
        clamped = None if args.data else clamped_stack_carrier(spring)
        if clamped is not None:
            carriers[CLAMPED] = ("elastic-linear", clamped)
        for model, (formulation, carry) in carriers.items():
            base, _ = identify(ref["time"], ref["displacement"], ref["force"], formulation, layout=layouts["normal"],
                               source=f"exleaf study 02: {spring} normal layout")
            metrics[spring][model] = {}
            for (name, layout), ax in zip(available.items(), axes.flat):
                df = records[name]
                x, F = df["displacement"].to_numpy(), df["force"].to_numpy()
                carried = carry(base, layout)
                pred = EPLS(carried).simulate(x)
                m = all_metrics(F, pred, x)
                metrics[spring][model][name] = m
                rows.append(f"| {spring} | {model} | {name} | {1000 * layout.a:.0f} / {1000 * layout.b:.0f} | "
                            f"{1000 * layout.loaded_length:.0f} | {100 * m['nrmse']:.2f} % | {100 * m['peak_error']:.2f} % |")
                if model == models[0]:
                    eq38 = base.with_layout(layout)
                    ax.plot(x * 1e3, F / 1e3, "k", lw=1.0, label="rig")
                    # the stiffness "measured" at this layout: identified from its own record
                    own, _ = identify(df["time"], x, F, "elastic-linear", layout=layout)
                    stiff_rows.append({"spring": spring, "layout": name, "a": layout.a, "b": layout.b,
                                       "loaded_length": layout.loaded_length, "k_L_measured": own.k_L,
                                       "k_UL_measured": own.k_UL, "k_measured": own.k,
                                       "k_L_eq38": eq38.k_L, "k_UL_eq38": eq38.k_UL, "k_eq38": eq38.k})
                if model == CLAMPED:
                    next(r for r in stiff_rows if r["spring"] == spring and r["layout"] == name)[
                        "k_L_clamped_stack"] = carried.k_L
                style = {"elastic-linear": ("--", "C0", "Eq. 3.8 + elastic-linear"),
                         "elastic-nonlinear": ("-", "C3", "Eq. 3.8 + elastic-nonlinear"),
                         CLAMPED: (":", "C1", "clamped stack + elastic-linear")}[model]
                ax.plot(x * 1e3, pred / 1e3, ls=style[0], lw=0.9, color=style[1], label=style[2])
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
        if "k_L_clamped_stack" in st:
            ax_k.plot(st["loaded_length"] * 1e3, st["k_L_clamped_stack"] / 1e3, ":", color=color,
                      label=f"{spring}: clamped-stack beam theory from normal layout")
    ax_k.set_xlabel("loaded length L = a + b [mm]")
    ax_k.set_ylabel("layered stiffness k_L [N/mm]")
    ax_k.set_title("stiffness vs loaded length")
    ax_k.grid(True, alpha=0.3)
    ax_k.legend(fontsize=7)
    out.save_figure(fig_k, "stiffness_vs_length.png")
    out.write_csv(pd.DataFrame(stiff_rows), "stiffness.csv")
    out.write_metrics(metrics)
    source = "your records (--data)" if args.data else "the leaf-stack rig's records on R = 40 mm hangers (data/rig)"
    page = ["# Study 02: loaded length", "", (__doc__ or "").strip(), "", f"Reference data: {source}.", "",
            "| spring | model | layout | a / b [mm] | L [mm] | NRMSE | peak error |", "|---|---|---|---|---|---|---|",
            *rows, "", "## Against the targets", "", *verdicts, "",
            "Eq. 3.8 is the stiffness ratio of a uniform, pinned beam (Eq. 3.6). Where the target is "
            "missed, compare `stiffness_vs_length.png`: a graduated stack's bending stiffness varies "
            "along the span (more leaves overlap near the seat) and the clamp holds its middle "
            "straight, so moving the hangers inwards stiffens it more than a uniform beam would; the "
            "rig's curved hangers (R = 40 mm by default) also shorten the loaded length as the spring "
            "deflects (study 03 carries that with the continuous loaded length). The row "
            f"\"{CLAMPED}\" replaces Eq. 3.8 by the ratio of two cantilevers from the clamp edge with "
            "the stack's layered `EI(s)` (`exleaf.loaded_length.scale_stiffness_clamped_stack`), the "
            "same identified parameters otherwise.", ""]
    out.write_page("\n".join(page))
    print("\n".join(rows + verdicts))
    return 0


if __name__ == "__main__":
    sys.exit(main())
