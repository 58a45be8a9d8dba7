"""Study 00: the high-fidelity leaf-stack rig and its reference datasets.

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
    ``data/rig/<spring>_<layout>_<signal>.csv`` (columns: time, displacement, force, hanger
    forces and contact points; see :mod:`exleaf.exudyn.leafstack`) and ``results/leafstack/``:
    ``metrics.json``, ``README.md`` and the figures.

Run
    ``/tmp/venv/bin/python studies/00_rig_data.py`` (about 15 min on 2 cores);
    ``--only-normal`` regenerates only the six normal-layout datasets.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from exleaf.io import atomic_write_text, write_csv  # noqa: E402
from exleaf.hanger import layered_bending_stiffness, solid_bending_stiffness  # noqa: E402
from exleaf.loaded_length import beam_stiffness, scale_stiffness, scale_stiffness_clamped_stack  # noqa: E402
from exleaf.params import TABLE_3_4  # noqa: E402
from exleaf.rig_layouts import load_layouts  # noqa: E402
from exleaf.signals import named_signal  # noqa: E402
from exleaf.stack import Clamp, ContactLaw, Hangers, Leaf, SpringStack, load_spring  # noqa: E402
from exleaf.exudyn.leafstack import run_named, run_rig  # noqa: E402
from exleaf.exudyn import leafstack_metrics as lm  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "data" / "rig"
OUT = ROOT / "results" / "leafstack"
SPRINGS = ("multileaf", "parabolic")
RATES = ("outer", "outer_f3", "outer_f10")   # three rates, a factor 10 apart
CHECK_FS = 2.0                                # sample rate of the check runs [Hz]


def log(msg: str) -> None:
    print(msg, flush=True)


def dataset(spring: str, layout: str, signal: str, infos: dict):
    """Generate (and write) one reference record."""
    path = DATA / f"{spring}_{layout}_{signal}.csv"
    t0 = time.perf_counter()
    df, info = run_named(spring, layout, signal, return_info=True)
    write_csv(df, path)
    infos[path.name] = dict(info, rows=len(df), file_kB=round(path.stat().st_size / 1024, 1))
    log(f"  {path.name}: {len(df)} rows, {info['solver_steps']} steps, {time.perf_counter() - t0:.1f} s")
    return df


def loop_measures(df) -> dict:
    x, F = df["displacement"].to_numpy(), df["force"].to_numpy()
    width, F_mid = lm.loop_width(x, F)
    slopes = lm.branch_slopes(x, F)
    return {"width_mid_N": width, "force_mid_N": F_mid, "width_relative": width / abs(F_mid),
            "secant_stiffness_N_per_m": lm.secant_stiffness(x, F), "loop_area_J": lm.loop_area(x, F),
            **{f"{k}_N_per_m": v for k, v in slopes.items()},
            "solid_to_layered_unload": slopes["solid_unload"] / slopes["layered_unload"],
            "solid_to_layered_load": slopes["solid_load"] / slopes["layered_load"],
            "transition_stroke_fraction": lm.transition_length(x, F)}


def check_run(spec, layout, fs=CHECK_FS, cycles=2, **kw):
    sig = named_signal("outer", *spec.working_range, fs=fs)
    n = int(round(cycles * 20.0 * fs)) + 1
    return run_rig(spec, layout, sig.time[:n], sig.displacement[:n], **kw)


def clamped_stack_rows(spec, k_knife, layouts, name):
    """Beam theory of the clamped, graduated stack (layered and solid) carried from normal to
    ``name``, for springs whose leaves touch along their length (see loaded_length)."""
    if any(getattr(lf, "contact", "full") != "full" for lf in spec.leaves[1:]):
        return {}
    c, E = spec.clamp.half_length, spec.material.E
    rows = {}
    for kind, EI in (("layered", layered_bending_stiffness(spec.leaves, E)),
                     ("solid", solid_bending_stiffness(spec.leaves, E))):
        pred = scale_stiffness_clamped_stack(k_knife["normal"], layouts["normal"], layouts[name], EI, c)
        rows[f"clamped_stack_{kind}_from_normal"] = pred
        rows[f"error_clamped_stack_{kind}"] = k_knife[name] / pred - 1
    return rows


def one_leaf_check() -> dict:
    """One straight leaf, point load, knife edges, no friction vs Eq. 3.6."""
    lf = Leaf(half_length=0.6, width=0.09, thickness=0.014)
    spec = SpringStack("one leaf", (lf,), camber_radius=1e4, clamp=Clamp(0.0),
                       hangers=Hangers(0.0, ContactLaw(0.0, 1e10, 1e8)), working_range=(-0.01, -0.001))
    EI = spec.material.E * lf.width * lf.thickness ** 3 / 12
    out = {}
    t = np.linspace(0, 1, 6)
    for name, lay in TABLE_3_4.items():
        df = run_rig(spec, lay, t, -0.004 * t)
        k = float(np.polyfit(df["displacement"], df["force"], 1)[0])
        kb = abs(beam_stiffness(lay.a, lay.b, EI))
        out[name] = {"model_N_per_m": k, "eq_3_6_N_per_m": kb, "relative_error": k / kb - 1}
    return out


def fig_loops(records, path, title):
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for label, df in records.items():
        ax.plot(df["displacement"] * 1e3, df["force"] / 1e3, label=label)
    ax.set_xlabel("seat displacement [mm]")
    ax.set_ylabel("seat force [kN]")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only-normal", action="store_true", help="only the six normal-layout datasets")
    args = ap.parse_args(argv)
    DATA.mkdir(parents=True, exist_ok=True)
    OUT.mkdir(parents=True, exist_ok=True)
    layouts = load_layouts()
    infos, metrics = {}, {}
    wall0 = time.perf_counter()

    log("datasets, normal layout")
    normal = {s: {g: dataset(s, "normal", g, infos) for g in ("outer", "signal1", "random")} for s in SPRINGS}
    if args.only_normal:
        return 0
    log("datasets, seven layouts and three rates")
    lay_recs = {s: {} for s in SPRINGS}
    rate_recs = {s: {"outer": normal[s]["outer"]} for s in SPRINGS}
    for s in SPRINGS:
        for name in layouts:
            lay_recs[s][name] = normal[s]["outer"] if name == "normal" else dataset(s, name, "outer", infos)
        for g in RATES[1:]:
            rate_recs[s][g] = dataset(s, "normal", g, infos)

    # ---------------------------------------------------------------- checks
    log("checks")
    metrics["runtime_multileaf_outer"] = {k: infos["multileaf_normal_outer.csv"][k] for k in
                                          ("leaves", "elements", "ode2_coordinates", "contact_stations",
                                           "load_steps", "solver_steps", "wall_time_s")}
    metrics["datasets"] = infos
    metrics["one_leaf_vs_eq_3_6"] = one_leaf_check()
    loops = {s: loop_measures(normal[s]["outer"]) for s in SPRINGS}
    metrics["outer_loop"] = loops
    metrics["parabolic_width_over_multileaf_width"] = (loops["parabolic"]["width_relative"]
                                                       / loops["multileaf"]["width_relative"])
    # friction off
    ml = load_spring("multileaf")
    d0 = check_run(ml.with_interleaf_friction(0.0), TABLE_3_4["normal"], friction=0.0)
    dF = np.ptp(d0["force"])
    dx = np.ptp(d0["displacement"])
    metrics["mu0_loop_area_over_dF_dx"] = lm.loop_area(d0["displacement"], d0["force"]) / (dF * dx)
    # rates: the faster signals are sampled more densely per cycle (exleaf.signals.named_signal),
    # so this also checks that the load-step size does not matter; compare at equal phase
    rate_diff = {}
    for s in SPRINGS:
        ref = rate_recs[s]["outer"]
        for g in RATES[1:]:
            r = rate_recs[s][g]
            factor = float(g[len("outer_f"):])
            F_on_ref = np.interp(ref["time"] / factor, r["time"], r["force"])
            rate_diff[f"{s}_{g}"] = float(np.max(np.abs(F_on_ref - ref["force"].to_numpy())) / np.ptp(ref["force"]))
    # step size (samples per cycle) sensitivity: 2 Hz vs the rig's 5 Hz
    coarse = check_run(ml, TABLE_3_4["normal"], fs=CHECK_FS)
    fine = normal["multileaf"]["outer"]
    F_fine_on_coarse = np.interp(coarse["time"], fine["time"], fine["force"])
    rate_diff["multileaf_steps_40_vs_100_per_cycle"] = float(np.max(np.abs(coarse["force"] - F_fine_on_coarse))
                                                             / np.ptp(fine["force"]))
    metrics["rate_max_force_difference_over_range"] = rate_diff
    # layouts and Eq. 3.8
    eq38 = {}
    knife = {}
    for s in SPRINGS:
        spec = load_spring(s)
        k_def = {n: lm.secant_stiffness(d["displacement"], d["force"]) for n, d in lay_recs[s].items()}
        k_knife = {}
        for n, lay in layouts.items():
            dk = check_run(spec, lay, cycles=1, hanger_radius=0.0)
            k_knife[n] = lm.secant_stiffness(dk["displacement"], dk["force"])
            knife[(s, n)] = dk
        rows = {}
        for n, lay in layouts.items():
            pred_knife = scale_stiffness(k_knife["normal"], layouts["normal"], lay)
            pred_def = scale_stiffness(k_def["normal"], layouts["normal"], lay)
            rows[n] = {"a": lay.a, "b": lay.b,
                       "k_knife_edge": k_knife[n], "eq_3_8_from_normal_knife_edge": pred_knife,
                       "error_knife_edge": k_knife[n] / pred_knife - 1,
                       **clamped_stack_rows(spec, k_knife, layouts, n),
                       "k_hanger_R_default": k_def[n], "eq_3_8_from_normal_R_default": pred_def,
                       "error_R_default": k_def[n] / pred_def - 1,
                       "front_contact_x_range_m": [float(lay_recs[s][n]["front_contact_x"].min()),
                                                   float(lay_recs[s][n]["front_contact_x"].max())],
                       "rear_contact_x_range_m": [float(lay_recs[s][n]["rear_contact_x"].min()),
                                                  float(lay_recs[s][n]["rear_contact_x"].max())]}
        eq38[s] = rows
    metrics["layouts_eq_3_8"] = eq38
    # hanger radius: contact point travel
    radii = (0.0, 0.04, 0.15)
    rad = {R: check_run(ml, TABLE_3_4["normal"], cycles=1, hanger_radius=R) for R in radii}
    metrics["hanger_radius_loaded_length_range_m"] = {
        str(R): [float(d["loaded_length"].min()), float(d["loaded_length"].max())] for R, d in rad.items()}
    metrics["study_wall_time_s"] = time.perf_counter() - wall0
    must = {
        "one_leaf_within_2pct": all(abs(v["relative_error"]) < 0.02 for v in metrics["one_leaf_vs_eq_3_6"].values()),
        "mu0_area_below_0.5pct": abs(metrics["mu0_loop_area_over_dF_dx"]) < 0.005,
        "multileaf_solid_ge_2x_layered_after_unload_reversal": loops["multileaf"]["solid_to_layered_unload"] >= 2,
        "multileaf_solid_ge_2x_layered_after_load_reversal": loops["multileaf"]["solid_to_layered_load"] >= 2,
        "multileaf_width_ge_10pct": loops["multileaf"]["width_relative"] >= 0.10,
        "parabolic_width_le_third": metrics["parabolic_width_over_multileaf_width"] <= 1 / 3,
        "eq_3_8_within_10pct_knife_edges": all(abs(r["error_knife_edge"]) <= 0.10
                                               for s in SPRINGS for r in eq38[s].values()),
        "rates_within_1pct": all(v <= 0.01 for k, v in rate_diff.items() if "outer_f" in k),
        "multileaf_outer_under_120s": metrics["runtime_multileaf_outer"]["wall_time_s"] < 120,
    }
    metrics["must_show"] = must
    atomic_write_text(OUT / "metrics.json", json.dumps(metrics, indent=2, default=float) + "\n")

    # ---------------------------------------------------------------- figures
    log("figures")
    fig_loops({f"{s} (R = {load_spring(s).hangers.radius * 1e3:.0f} mm hangers)": normal[s]["outer"] for s in SPRINGS},
              OUT / "outer_loops_normal.png", "Outer loop, normal layout (a = 510, b = 478 mm)")
    fig, axes = plt.subplots(2, 2, figsize=(10, 7))
    for i, s in enumerate(SPRINGS):
        for j, g in enumerate(("signal1", "random")):
            ax = axes[i, j]
            ax.plot(normal[s]["outer"]["displacement"] * 1e3, normal[s]["outer"]["force"] / 1e3, color="0.7",
                    label="outer loop")
            ax.plot(normal[s][g]["displacement"] * 1e3, normal[s][g]["force"] / 1e3, lw=0.8, label=g)
            ax.set_title(f"{s}, {g}", fontsize=9)
            ax.set_xlabel("seat displacement [mm]")
            ax.set_ylabel("seat force [kN]")
            ax.legend(fontsize=7)
            ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(OUT / "signals_normal.png", dpi=110)
    plt.close(fig)
    for s in SPRINGS:
        fig_loops({f"{n} (a={lay.a * 1e3:.0f}, b={lay.b * 1e3:.0f} mm)": lay_recs[s][n] for n, lay in layouts.items()},
                  OUT / f"layouts_{s}.png", f"{s}: outer loop at the seven layouts")
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    L = [lay.loaded_length * 1e3 for lay in layouts.values()]
    for s, mk in zip(SPRINGS, "os"):
        r = eq38[s]
        ax.plot(L, [r[n]["k_knife_edge"] / 1e3 for n in layouts], mk + "-", label=f"{s}: model, knife edges")
        ax.plot(L, [r[n]["eq_3_8_from_normal_knife_edge"] / 1e3 for n in layouts], "k" + mk, mfc="none",
                label=f"{s}: Eq. 3.8 from normal")
        ax.plot(L, [r[n]["k_hanger_R_default"] / 1e3 for n in layouts], mk + "--", alpha=0.6,
                label=f"{s}: model, R = 40 mm hangers")
        if "clamped_stack_layered_from_normal" in r["normal"]:
            ax.plot(L, [r[n]["clamped_stack_layered_from_normal"] / 1e3 for n in layouts], "r" + mk, mfc="none",
                    label=f"{s}: clamped-stack beam theory (layered) from normal")
    ax.set_xlabel("loaded length a + b [mm]")
    ax.set_ylabel("secant stiffness of the outer loop [kN/m]")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(OUT / "stiffness_vs_layout.png", dpi=110)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for g, d in rate_recs["multileaf"].items():
        ax.plot(d["displacement"] * 1e3, d["force"] / 1e3, lw=3 if g == "outer" else 1,
                label=f"multileaf {g} (period {20 / (1 if g == 'outer' else float(g[7:])):g} s)")
    ax.plot(d0["displacement"] * 1e3, d0["force"] / 1e3, "k:", label="multileaf, friction 0")
    ax.set_xlabel("seat displacement [mm]")
    ax.set_ylabel("seat force [kN]")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(OUT / "rates_and_no_friction.png", dpi=110)
    plt.close(fig)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for R, d in rad.items():
        axes[0].plot(d["displacement"] * 1e3, (d["front_contact_x"] - TABLE_3_4["normal"].a) * 1e3,
                     label=f"front, R = {R * 1e3:.0f} mm")
        axes[0].plot(d["displacement"] * 1e3, (d["rear_contact_x"] + TABLE_3_4["normal"].b) * 1e3, "--",
                     label=f"rear, R = {R * 1e3:.0f} mm")
        axes[1].plot(d["displacement"] * 1e3, d["loaded_length"] * 1e3, label=f"R = {R * 1e3:.0f} mm")
    axes[0].set_ylabel("contact point x minus nominal [mm]")
    axes[1].set_ylabel("loaded length [mm]")
    for ax in axes:
        ax.set_xlabel("seat displacement [mm]")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    fig.suptitle("multileaf, normal layout: hanger contact points vs hanger radius", fontsize=10)
    fig.tight_layout()
    fig.savefig(OUT / "hanger_contact_points.png", dpi=110)
    plt.close(fig)
    write_readme(metrics)
    log(f"done in {time.perf_counter() - wall0:.0f} s; must show: {must}")
    return 0


def write_readme(m: dict) -> None:
    rt = m["runtime_multileaf_outer"]
    ml, pb = m["outer_loop"]["multileaf"], m["outer_loop"]["parabolic"]
    ml38 = m["layouts_eq_3_8"]["multileaf"]
    lines = [
        "# Study 00: the high-fidelity leaf-stack rig (reference datasets)",
        "",
        "Written by `studies/00_rig_data.py`; numbers from `metrics.json`.",
        "",
        "**What the model is.** Each leaf is a chain of Exudyn ANCF cable elements (geometrically",
        "nonlinear Euler-Bernoulli beams), built on its assembled arc, with a free curvature that",
        "differs by its nip; the clamp ties the leaves rigidly to the driven seat. Leaf-to-leaf",
        "contact is *discrete*: one contact station per node of the upper leaf (multi-leaf) or at the",
        "tips through liners (parabolic), each an Exudyn `ObjectGenericODE2` whose Python force",
        "function applies a penalty normal force and Coulomb friction with elastic stick between the",
        "facing surfaces (half-thickness offsets, so bending makes the leaves slide and friction bends",
        "them). The hangers are fixed circles (radius R) under the main leaf's ends with friction;",
        "the leaf rolls and slides on them. Quasi-static: Exudyn's static solver, one load step per",
        "sample. See `src/exleaf/exudyn/leafstack.py` for the limits.",
        "",
        f"**Size and cost** (multileaf, outer loop, 2 cycles): {rt['leaves']} leaves, {rt['elements']} ANCF",
        f"elements, {rt['ode2_coordinates']} ODE2 coordinates, {rt['contact_stations']} contact stations,",
        f"{rt['load_steps']} load steps ({rt['solver_steps']} solver steps), {rt['wall_time_s']:.1f} s wall time.",
        "",
        "| check | value | pass |",
        "|---|---|---|",
        f"| one leaf vs Eq. 3.6 (max rel. error, 4 layouts) | "
        f"{max(abs(v['relative_error']) for v in m['one_leaf_vs_eq_3_6'].values()):.2e} | "
        f"{m['must_show']['one_leaf_within_2pct']} |",
        f"| friction 0: loop area / (dF dx) | {m['mu0_loop_area_over_dF_dx']:.2e} | {m['must_show']['mu0_area_below_0.5pct']} |",
        f"| multileaf loop width at mid-stroke / mean force | {ml['width_relative']:.3f} | {m['must_show']['multileaf_width_ge_10pct']} |",
        f"| multileaf solid/layered slope after the unloading reversal | {ml['solid_to_layered_unload']:.2f} | "
        f"{m['must_show']['multileaf_solid_ge_2x_layered_after_unload_reversal']} |",
        f"| multileaf solid/layered slope after the loading reversal | {ml['solid_to_layered_load']:.2f} | "
        f"{m['must_show']['multileaf_solid_ge_2x_layered_after_load_reversal']} |",
        f"| parabolic width / multileaf width (relative widths) | {m['parabolic_width_over_multileaf_width']:.3f} | "
        f"{m['must_show']['parabolic_width_le_third']} |",
        f"| Eq. 3.8, knife-edge hangers, max error over 7 layouts x 2 springs | "
        f"{max(abs(r['error_knife_edge']) for s in m['layouts_eq_3_8'].values() for r in s.values()):.3f} | "
        f"{m['must_show']['eq_3_8_within_10pct_knife_edges']} |",
        f"| multileaf, clamped-stack beam theory (layered) instead of Eq. 3.8, knife edges (informative) | "
        f"{max(abs(r['error_clamped_stack_layered']) for r in m['layouts_eq_3_8']['multileaf'].values()):.3f} | - |",
        f"| Eq. 3.8, R = 40 mm hangers (informative) | "
        f"{max(abs(r['error_R_default']) for s in m['layouts_eq_3_8'].values() for r in s.values()):.3f} | - |",
        f"| three rates (factor 10): max force difference / range | "
        f"{max(v for k, v in m['rate_max_force_difference_over_range'].items() if 'outer_f' in k):.1e} | "
        f"{m['must_show']['rates_within_1pct']} |",
        f"| 40 vs 100 steps per cycle: max force difference / range | "
        f"{m['rate_max_force_difference_over_range']['multileaf_steps_40_vs_100_per_cycle']:.1e} | - |",
        f"| multileaf outer loop under 2 min | {rt['wall_time_s']:.1f} s | {m['must_show']['multileaf_outer_under_120s']} |",
        "",
        "Rates: `outer_f3` and `outer_f10` (periods 6.7 s and 2 s against 20 s) are built by",
        "`exleaf.signals.named_signal`, which also samples them 3 and 10 times more densely per cycle;",
        "the rig is quasi-static (static solver, no inertia, no velocity in any contact law), so the",
        "difference at equal phase measures only the load-step size, as does the 40-vs-100 line.",
        "",
        "Eq. 3.8 holds within 10 % for the parabolic spring at all seven layouts and for the",
        "multi-leaf spring from pos2 to pos5; the multi-leaf spring is stiffer than Eq. 3.8 predicts",
        "at the short layouts ("
        + ", ".join(f"{n} {100 * ml38[n]['error_knife_edge']:+.1f} %" for n in ("pos1", "min"))
        + ", knife edges). Eq. 3.8 is exact for a uniform beam under a point load on a pinned seat",
        "(the one-leaf check); the graduated stack is stiffer towards the seat and the clamp holds",
        "100 mm of it straight, so shortening the span removes compliant length faster than Eq. 3.8",
        "assumes. Beam theory of this very stack says the same, independently of the leaf-stack",
        "model (`exleaf.loaded_length.scale_stiffness_clamped_stack`: two cantilevers from the",
        "clamp edge, `EI(s)` of the leaves present): carried from normal to min it predicts "
        f"{100 * (ml38['min']['clamped_stack_layered_from_normal'] / ml38['min']['eq_3_8_from_normal_knife_edge'] - 1):+.1f} %",
        "over Eq. 3.8 with the leaves sliding (layered) and "
        f"{100 * (ml38['min']['clamped_stack_solid_from_normal'] / ml38['min']['eq_3_8_from_normal_knife_edge'] - 1):+.1f} %",
        "with them stuck (solid); the leaf stack, which sticks after each reversal and slides on the",
        "envelopes, lies between. The layered clamped-stack scaling follows the leaf stack within "
        f"{100 * max(abs(r['error_clamped_stack_layered']) for r in ml38.values()):.1f} %",
        "at all seven layouts; for a tip-contact (parabolic) stack it does not apply, and Eq. 3.8",
        "happens to hold there. The 10 % band of Eq. 3.8 is missed by the physics of a clamped,",
        "graduated spring, not by the model: the spring was not re-tuned to hide it.",
        "",
        f"Parabolic outer loop: width {pb['width_relative']:.3f} of mean force, solid/layered",
        f"{pb['solid_to_layered_unload']:.2f} after the unloading reversal.",
        "",
        "Figures: `outer_loops_normal.png`, `signals_normal.png`, `layouts_multileaf.png`,",
        "`layouts_parabolic.png`, `stiffness_vs_layout.png`, `rates_and_no_friction.png`,",
        "`hanger_contact_points.png`.",
        "",
    ]
    atomic_write_text(OUT / "README.md", "\n".join(lines))


if __name__ == "__main__":
    if sys.argv[1:] == ["--readme-only"]:  # rewrite README.md from metrics.json
        write_readme(json.loads((OUT / "metrics.json").read_text()))
        sys.exit(0)
    sys.exit(main())
