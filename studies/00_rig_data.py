"""Study 00a: the high-fidelity leaf-stack rig and its reference datasets.

Question
    No measured data of the seed's springs exist, so a detailed Exudyn model of each spring on
    the rig stands in for the measurements.  Does it behave like the seed's springs (Chapter 3:
    two stiffness regimes, a wide multi-leaf loop and a narrow parabolic one, loaded length per
    Eq. 3.8, rate independence) and does it agree with beam theory where beam theory holds?

Source
    Seed chapter 3: §2 (Figs 3.7-3.8 two regimes of the multi-leaf spring, §3 parabolic spring),
    §4 (Eqs. 3.6-3.8, Table 3.4 layouts); the rig and its signals of Chapter 2 (outer loop,
    input displacement signal 1, random signal 3, frequency variants).

Outputs
    ``data/rig/<spring>_<layout>_<signal>.csv`` (columns: :mod:`exleaf.exudyn.leafstack`), the vehicle's ``data/params``
    identified from them (``experiments.vehicle_springs.identify_vehicle_springs``) and ``results/leafstack/`` (metrics, page, figures).

Run
    ``python studies/00_rig_data.py`` (24 min on 2 loaded cores); ``--only-normal``: only the six normal-layout datasets;
    ``--readme-only``: README.md from metrics.json; ``--springs-only``: the vehicle's files from the shipped records.
"""

import json
from dataclasses import replace

import matplotlib.pyplot as plt

from exleaf.experiments import rig_data, vehicle_springs
from exleaf.geometry.stack import load_spring
from exleaf.io import atomic_write_text, write_csv
from exleaf.params import TABLE_3_4
from exleaf.paths import data_dir
from exleaf.studykit.pages import StudyOutput, run_main, study_args, study_notes

CONFIG = rig_data.Config()
SPRINGS = CONFIG.springs
NORMAL = TABLE_3_4["normal"]


def axes_mm_kN(ax, ylabel="seat force [kN]", fontsize=8, xlabel="seat displacement [mm]"):
    ax.set(xlabel=xlabel, ylabel=ylabel)
    ax.legend(fontsize=fontsize)
    ax.grid(alpha=0.3)


def fig_loops(out, records, filename, title):
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for label, df in records.items():
        ax.plot(df["displacement"] * 1e3, df["force"] / 1e3, label=label)
    ax.set_title(title)
    axes_mm_kN(ax)
    out.save_figure(fig, filename)


def figures(out, result):
    c, m = result.curves, result.metrics
    normal, layouts = c["normal"], c["layouts_used"]
    fig_loops(out, {f"{s} (R = {load_spring(s).hangers.radius * 1e3:.0f} mm hangers)": normal[s]["outer"]
                    for s in SPRINGS}, "outer_loops_normal.png", "Outer loop, normal layout (a = 510, b = 478 mm)")
    fig, axes = plt.subplots(2, 2, figsize=(10, 7))
    for i, s in enumerate(SPRINGS):
        for j, g in enumerate(("signal1", "random")):
            ax = axes[i, j]
            ax.plot(normal[s]["outer"]["displacement"] * 1e3, normal[s]["outer"]["force"] / 1e3, color="0.7",
                    label="outer loop")
            ax.plot(normal[s][g]["displacement"] * 1e3, normal[s][g]["force"] / 1e3, lw=0.8, label=g)
            ax.set_title(f"{s}, {g}", fontsize=9)
            axes_mm_kN(ax, fontsize=7)
    out.save_figure(fig, "signals_normal.png")
    for s in SPRINGS:
        fig_loops(out, {f"{n} (a={lay.a * 1e3:.0f}, b={lay.b * 1e3:.0f} mm)": c["layouts"][s][n]
                        for n, lay in layouts.items()}, f"layouts_{s}.png", f"{s}: outer loop at the seven layouts")
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    L = [lay.loaded_length * 1e3 for lay in layouts.values()]
    for s, mk in zip(SPRINGS, "os"):
        r = m["layouts_eq_3_8"][s]
        ax.plot(L, [r[n]["k_knife_edge"] / 1e3 for n in layouts], mk + "-", label=f"{s}: model, knife edges")
        ax.plot(L, [r[n]["eq_3_8_from_normal_knife_edge"] / 1e3 for n in layouts], "k" + mk, mfc="none",
                label=f"{s}: Eq. 3.8 from normal")
        ax.plot(L, [r[n]["k_hanger_R_default"] / 1e3 for n in layouts], mk + "--", alpha=0.6,
                label=f"{s}: model, R = 40 mm hangers")
        if "clamped_stack_layered_from_normal" in r["normal"]:
            ax.plot(L, [r[n]["clamped_stack_layered_from_normal"] / 1e3 for n in layouts], "r" + mk, mfc="none",
                    label=f"{s}: clamped-stack beam theory (layered) from normal")
    axes_mm_kN(ax, "secant stiffness of the outer loop [kN/m]", 7, "loaded length a + b [mm]")
    out.save_figure(fig, "stiffness_vs_layout.png")
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for g, d in c["rates"]["multileaf"].items():
        ax.plot(d["displacement"] * 1e3, d["force"] / 1e3, lw=3 if g == "outer" else 1,
                label=f"multileaf {g} (period {20 / (1 if g == 'outer' else float(g[7:])):g} s)")
    d0 = c["no_friction"]
    ax.plot(d0["displacement"] * 1e3, d0["force"] / 1e3, "k:", label="multileaf, friction 0")
    axes_mm_kN(ax)
    out.save_figure(fig, "rates_and_no_friction.png")
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for R, d in c["radius"].items():
        x = d["displacement"] * 1e3
        axes[0].plot(x, (d["front_contact_x"] - NORMAL.a) * 1e3, label=f"front, R = {R * 1e3:.0f} mm")
        axes[0].plot(x, (d["rear_contact_x"] + NORMAL.b) * 1e3, "--", label=f"rear, R = {R * 1e3:.0f} mm")
        axes[1].plot(x, d["loaded_length"] * 1e3, label=f"R = {R * 1e3:.0f} mm")
    axes_mm_kN(axes[0], "contact point x minus nominal [mm]", fontsize=7)
    axes_mm_kN(axes[1], "loaded length [mm]", fontsize=7)
    fig.suptitle("multileaf, normal layout: hanger contact points vs hanger radius", fontsize=10)
    out.save_figure(fig, "hanger_contact_points.png")


def main(argv=None) -> int:
    args = study_args(__doc__.splitlines()[0], argv, data_unused="this study generates the records", extra=lambda p: (
        p.add_argument("--only-normal", action="store_true", help="only the six normal-layout datasets"),
        p.add_argument("--readme-only", action="store_true", help="rewrite README.md from metrics.json"),
        p.add_argument("--springs-only", action="store_true", help="only the vehicle's files, from data/rig")))
    out = StudyOutput("leafstack", args.out)
    if args.springs_only or args.readme_only:  # the vehicle's files from the shipped records (no rig run), or the page
        print(*vehicle_springs.write_spring_files(), sep="\n") if args.springs_only else out.write_page(
            readme(json.loads(out.path("metrics.json").read_text())), notes=study_notes(__file__))
        return 0
    result = rig_data.run(replace(CONFIG, only_normal=args.only_normal))
    (data_dir() / "rig").mkdir(parents=True, exist_ok=True)
    for name, df in result.tables.items():
        write_csv(df, data_dir() / "rig" / name)
    vehicle_springs.write_spring_files()  # the vehicle's files
    if args.only_normal:
        return 0
    atomic_write_text(out.path("metrics.json"), json.dumps(result.metrics, indent=2, default=float) + "\n")
    figures(out, result)
    out.write_page(readme(result.metrics), notes=study_notes(__file__))
    print("must show: " + ", ".join(f"{n} {'yes' if ok else 'NO'}" for n, ok in result.metrics["must_show"].items()))
    return 0


def readme(m: dict) -> str:
    rt, must, rates = m["runtime_multileaf_outer"], m["must_show"], m["rate_max_force_difference_over_range"]
    ml, pb = m["outer_loop"]["multileaf"], m["outer_loop"]["parabolic"]
    ml38, eq38 = m["layouts_eq_3_8"]["multileaf"], [r for s in m["layouts_eq_3_8"].values() for r in s.values()]
    over_eq38 = {kind: 100 * (ml38["min"][f"clamped_stack_{kind}_from_normal"]
                              / ml38["min"]["eq_3_8_from_normal_knife_edge"] - 1) for kind in ("layered", "solid")}
    checks = [("one leaf vs Eq. 3.6 (max rel. error, 4 layouts)",
               f"{max(abs(v['relative_error']) for v in m['one_leaf_vs_eq_3_6'].values()):.2e}", "one_leaf_within_2pct"),
              ("friction 0: loop area / (dF dx)", f"{m['mu0_loop_area_over_dF_dx']:.2e}", "mu0_area_below_0.5pct"),
              ("multileaf loop width at mid-stroke / mean force", f"{ml['width_relative']:.3f}", "multileaf_width_ge_10pct"),
              ("multileaf solid/layered slope after the unloading reversal", f"{ml['solid_to_layered_unload']:.2f}",
               "multileaf_solid_ge_2x_layered_after_unload_reversal"),
              ("multileaf solid/layered slope after the loading reversal", f"{ml['solid_to_layered_load']:.2f}",
               "multileaf_solid_ge_2x_layered_after_load_reversal"),
              ("parabolic width / multileaf width (relative widths)",
               f"{m['parabolic_width_over_multileaf_width']:.3f}", "parabolic_width_le_third"),
              ("Eq. 3.8, knife-edge hangers, max error over 7 layouts x 2 springs",
               f"{max(abs(r['error_knife_edge']) for r in eq38):.3f}", "eq_3_8_within_10pct_knife_edges"),
              ("multileaf, clamped-stack beam theory (layered) instead of Eq. 3.8, knife edges (informative)",
               f"{max(abs(r['error_clamped_stack_layered']) for r in ml38.values()):.3f}", None),
              ("Eq. 3.8, R = 40 mm hangers (informative)", f"{max(abs(r['error_R_default']) for r in eq38):.3f}", None),
              ("three rates (factor 10): max force difference / range",
               f"{max(v for k, v in rates.items() if 'outer_f' in k):.1e}", "rates_within_1pct"),
              ("40 vs 100 steps per cycle: max force difference / range",
               f"{rates['multileaf_steps_40_vs_100_per_cycle']:.1e}", None),
              ("multileaf outer loop under 2 min", f"{rt['wall_time_s']:.1f} s", "multileaf_outer_under_120s")]
    lines = [
        "# Study 00a: rig data — the high-fidelity leaf-stack rig (reference records)", "",
        "Written by `studies/00_rig_data.py`; numbers from `metrics.json`.", "",
        "**What the model is.** Each leaf is a chain of Exudyn ANCF cable elements (geometrically nonlinear",
        "Euler-Bernoulli beams), built on its assembled arc, with a free curvature that differs by its nip; the clamp",
        "ties the leaves rigidly to the driven seat. Leaf-to-leaf contact is *discrete*: one contact station per node",
        "of the upper leaf (multi-leaf) or at the tips through liners (parabolic), each an Exudyn `ObjectGenericODE2`",
        "whose Python force function applies a penalty normal force and Coulomb friction with elastic stick between",
        "the facing surfaces (half-thickness offsets, so bending makes the leaves slide and friction bends them). The",
        "hangers are fixed circles (radius R) under the main leaf's ends with friction; the leaf rolls and slides on",
        "them. Quasi-static: Exudyn's static solver, one load step per sample. See `src/exleaf/exudyn/leafstack.py`",
        "for the limits.", "",
        f"**Size and cost** (multileaf, outer loop, 2 cycles): {rt['leaves']} leaves, {rt['elements']} ANCF elements, "
        f"{rt['ode2_coordinates']} ODE2 coordinates, {rt['contact_stations']} contact stations,",
        f"{rt['load_steps']} load steps ({rt['solver_steps']} solver steps), {rt['wall_time_s']:.1f} s wall time.", "",
        "| check | value | pass |", "|---|---|---|",
        *(f"| {label} | {value} | {bool(must[key]) if key else '-'} |" for label, value, key in checks), "",
        "Rates: `outer_f3` and `outer_f10` (periods 6.7 s and 2 s against 20 s) are built by",
        "`exleaf.analysis.signals.named_signal`, which also samples them 3 and 10 times more densely per cycle; the rig is",
        "quasi-static (static solver, no inertia, no velocity in any contact law), so the difference at equal phase",
        "measures only the load-step size, as does the 40-vs-100 line.", "",
        "Eq. 3.8 holds within 10 % for the parabolic spring at all seven layouts and for the multi-leaf spring from",
        "pos2 to pos5; the multi-leaf spring is stiffer than Eq. 3.8 predicts at the short layouts ("
        + ", ".join(f"{n} {100 * ml38[n]['error_knife_edge']:+.1f} %" for n in ("pos1", "min"))
        + ", knife edges). Eq. 3.8 is exact for a uniform beam under a point load on a pinned seat (the one-leaf",
        "check); the graduated stack is stiffer towards the seat and the clamp holds 100 mm of it straight, so",
        "shortening the span removes compliant length faster than Eq. 3.8 assumes. Beam theory of this very stack",
        "says the same, independently of the leaf-stack model (`exleaf.geometry.loaded_length.scale_stiffness_clamped_stack`:",
        f"two cantilevers from the clamp edge, `EI(s)` of the leaves present): carried from normal to min it predicts "
        f"{over_eq38['layered']:+.1f} %",
        f"over Eq. 3.8 with the leaves sliding (layered) and {over_eq38['solid']:+.1f} %",
        "with them stuck (solid); the leaf stack, which sticks after each reversal and slides on the envelopes, lies",
        "between. The layered clamped-stack scaling follows the leaf stack within "
        f"{100 * max(abs(r['error_clamped_stack_layered']) for r in ml38.values()):.1f} %",
        "at all seven layouts; for a tip-contact (parabolic) stack it does not apply, and Eq. 3.8 happens to hold",
        "there. The 10 % band of Eq. 3.8 is missed by the physics of a clamped, graduated spring, not by the model:",
        "the spring was not re-tuned to hide it.", "",
        f"Parabolic outer loop: width {pb['width_relative']:.3f} of mean force, solid/layered "
        f"{pb['solid_to_layered_unload']:.2f} after the unloading reversal.", ""]
    return "\n".join(lines)


if __name__ == "__main__":
    run_main(main)
