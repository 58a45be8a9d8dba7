"""Study 05: the leaf spring in a simplified suspension; EPLS vs Masing vs network vs linear vs friction at the hangers.

Question
    Durability needs the forces where the spring meets the chassis: the vertical and longitudinal force at each
    hanger.  In a simplified suspension (chassis and axle bodies, the axle guided by a joint, one leaf-spring
    connector between the axle seat and the hangers, the hanger module sharing the connector's force between the
    hangers by the lever arms and giving their directions), how close do the connector kinds come to the
    high-fidelity leaf-stack model in the same suspension: EPLS with fixed and with continuously changing loaded
    length, a network (for every training seed?), and a linear spring-damper and Exudyn's native friction spring
    fitted to the same outer loop as a user would otherwise do?  What does each cost per simulated second?

Source
    Seed chapter 3 (EPLS, §2.3 identification, §4 loaded length, §5 networks); the validation
    ladder (docs/model_decisions.md), stage 3.

Method
    1. Suspension: ``data/suspension/multileaf_rig.json`` (the multileaf spring of ``data/springs/multileaf.json``
       at the seed's normal layout on R = 40 mm arc hangers).  Chassis fixed (a rig), the actuator under the axle
       follows the records: the outer loop (2 cycles of 2 s over the working range -75 … -15 mm), the same loop 5x
       slower and 4x faster (0.1 Hz, 2 Hz), and a band-limited random record (10 s, cut-off 1 Hz, same range).
       A signal-1 record (minor loops about -55 and -35 mm) trains the second network and the Masing law only.
    2. Reference: the leaf-stack model with its seat clamped to the driven axle and its hangers on the fixed
       chassis (``exleaf.exudyn.suspension_leafstack``; with the chassis fixed that quasi-static rig is the
       suspension's high-fidelity counterpart).  Its runs are cached in
       ``results/simplified_suspension/reference_<record>.csv`` (``--rerun-reference`` redoes them); being
       quasi-static and rate independent, its forces on the slow and fast loops are those of the outer loop on a
       scaled clock.
    3. Connectors, fitted to the reference's outer loop (two also to signal 1): ``epls`` (elastic-nonlinear
       EPLS, curved envelopes, exponential transition, identified by ``exleaf.fit.identify`` on x), ``epls_variable`` (EPLS in ξ = s(x)·x with the
       hanger module's spans, identified on ξ), ``network`` (a rate-independent turning-point
       network 3-15-1 trained by ``exleaf.fit.training`` on the same loop), ``network2`` (the same
       trained on the outer loop and signal 1; both also with five seeds, judged on the random record), ``linear``
       (F = k·x + c·v, least squares on the outer loop), ``masing`` (``epls``'s band, a Masing reversal curve
       fitted to the outer loop and signal 1, return-point memory), ``exudyn-friction`` (Exudyn's native friction spring).
    4. Each connector in the Exudyn suspension (networks: compiled connectors) on both records; hanger forces
       from the hanger module; metrics (``exleaf.analysis.metrics``) against the reference; cost per simulated second.
       The front hanger's vertical share from the spring's rig record (the suspension file names it); the
       hanger friction's stick stiffness fitted to the reference's outer loop (μ from the spring file).
    5. The chassis free on its own mass (random record): every connector against the leaf stack in a dynamic
       solve (``exleaf.exudyn.leafstack_free``, cached in ``reference_random_free.csv``): seat, hanger, chassis signals.

Outputs (``results/simplified_suspension/``)
    ``hangers_random.png``, ``hangers_outer.png`` (hanger forces over time), ``loops_outer.png``, ``loops_random.png``
    (seat and hanger force loops), ``hanger_split.png`` (front share and force inclination vs deflection: hanger
    module vs leaf stack), ``chassis_free.png``, ``seed_spread.png`` (the networks' five seeds),
    ``curves_<record>.csv``, ``metrics.json`` (``records``: ``{record: {connector: {signal: {metric}}}}``, ``cost``,
    ``seed_spread``, ``targets``), ``README.md``; costs per simulated second in ``timings.json`` (git-ignored).
"""

import json
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from exleaf.experiments.seeds import spread_table
from exleaf.experiments.suspension import FREE_SIGNALS, HANGER_SIGNALS, SIGNALS, Config, run
from exleaf.experiments.suspension.verdicts import LABELS, cost_verdict, pct, reversal_curve_text, verdicts
from exleaf.io import atomic_write_text
from exleaf.studykit.figures import seed_spread_figure
from exleaf.studykit.pages import SIGN_NOTE, StudyOutput, doc_markdown, legend_outside, study_args, study_notes

PAGE = Path(__file__).parent / "pages" / "05_simplified_suspension.md"
COLORS = {"reference": "k", "epls": "C0", "epls_variable": "C2", "network": "C4", "network2": "C5", "linear": "C3",
          "epls_variable+friction": "C1", "masing": "C6", "exudyn-friction": "C8"}
#: Line style and marker of each kind, so that the nine series of a panel can be told apart
STYLES = {k: dict(ls=ls, marker=m, markevery=(0.011 * i, 0.09), ms=5, mfc="none") for i, (k, ls, m) in enumerate(zip(
    COLORS, ("-", "--", "-.", ":", (0, (5, 1, 1, 1)), "-", "--", "-.", ":"), ("", "o", "s", "^", "v", "x", "D", "P", "*")))}
REF_NOTE = "its reference is the leaf stack in the same suspension, not a record"


def loops_figure(frames, name, out):
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    for ax, sig, title in zip(axes, ("seat_force", "front_vertical", "rear_vertical"),
                              ("seat force", "front hanger, vertical", "rear hanger, vertical")):
        for kind, df in frames.items():
            ax.plot(df["seat_deflection"] * 1e3, df[sig] / 1e3 * (-1 if sig == "seat_force" else 1), color=COLORS[kind],
                    lw=2.2 if kind == "reference" else 1.1, label=LABELS[kind], **STYLES[kind])
        ax.set(xlabel="seat deflection [mm]", ylabel=("compressive " if sig == "seat_force" else "") + "force [kN]",
               title=f"{title} ({name})")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    out.save_figure(fig, f"loops_{name}.png")


def hangers_figure(frames, name, out):
    """Hanger forces over time; the axes follow the reference (a diverging model is clipped and its
    legend entry says so), the legend sits below the panels."""
    fig, axes = plt.subplots(2, 2, figsize=(13, 7), sharex=True)
    off_scale = set()
    for ax, sig in zip(axes.ravel(), HANGER_SIGNALS):
        ref = frames["reference"][sig] / 1e3
        pad = 0.5 * (ref.max() - ref.min()) + 1.0
        lo, hi = ref.min() - pad, ref.max() + pad
        for kind, df in frames.items():
            y = df[sig] / 1e3
            off_scale |= {kind} if y.min() < lo or y.max() > hi else set()
            ax.plot(df["time"], y, color=COLORS[kind], lw=2.4 if kind == "reference" else 1.0, **STYLES[kind])
        ax.set(ylim=(lo, hi), ylabel=f"{sig.replace('_', ' ')} [kN]")
        ax.grid(alpha=0.3)
    axes[1, 0].set_xlabel("time [s]"), axes[1, 1].set_xlabel("time [s]")
    fig.legend(axes[0, 0].get_lines(), [LABELS[k] + (" (off scale, clipped)" if k in off_scale else "") for k in frames],
               loc="upper center", bbox_to_anchor=(0.5, 0.02), ncol=3, fontsize=8)
    fig.suptitle(f"forces of the spring on the chassis at the hangers ({name} record)")
    out.save_figure(fig, f"hangers_{name}.png")


def split_figure(frames, out):
    """Front share of the vertical load and force inclinations: hanger module vs leaf stack."""
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.8))
    for kind, lab in (("reference", "leaf stack"), ("epls_variable", "hanger module, frictionless"),
                      ("epls_variable+friction", "hanger module, friction")):
        df = frames[kind]
        x = df["seat_deflection"] * 1e3
        axes[0].plot(x, df["front_vertical"] / (df["front_vertical"] + df["rear_vertical"]), ".", ms=3,
                     color=COLORS[kind], label=lab)
        axes[1].plot(x, np.degrees(np.arctan2(-df["front_longitudinal"], df["front_vertical"])), ".", ms=3,
                     color=COLORS[kind], label=f"front, {lab}")
        axes[1].plot(x, np.degrees(np.arctan2(df["rear_longitudinal"], df["rear_vertical"])), "x", ms=3,
                     color=COLORS[kind], label=f"rear, {lab}")
    axes[0].set(xlabel="seat deflection [mm]", ylabel="front hanger share of the vertical load [-]")
    axes[1].set(xlabel="seat deflection [mm]", ylabel="inclination of the hanger force towards the seat [deg]")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    out.save_figure(fig, "hanger_split.png")


def chassis_free_figure(frames, mass, out):
    """Chassis motion, seat force and front vertical hanger force with the chassis free."""
    fig, axes = plt.subplots(3, 1, figsize=(11, 8), sharex=True)
    for kind in ("reference", "epls", "masing", "network2", "linear", "exudyn-friction"):
        if kind in frames:
            df, lw = frames[kind], 1.6 if kind == "reference" else 0.9
            for ax, sig, scale in zip(axes, ("chassis_acceleration", "seat_force", "front_vertical"), (1, 1e3, 1e3)):
                ax.plot(df["time"], df[sig] / scale, color=COLORS[kind], lw=lw, label=LABELS[kind], **STYLES[kind])
    for ax, label in zip(axes, ("chassis acceleration [m/s²]", "seat force [kN]", "front hanger, vertical [kN]")):
        ax.set_ylabel(label), ax.grid(alpha=0.3)
    axes[2].set_xlabel("time [s]")
    legend_outside(axes[0])  # inside, it covered the peaks at 4-6 s
    fig.suptitle(f"chassis free on its own mass ({mass:g} kg), random record at the axle")
    out.save_figure(fig, "chassis_free.png")


def main(argv=None) -> int:
    args = study_args(__doc__.splitlines()[0], argv, data_unused=REF_NOTE,
                      extra=lambda p: p.add_argument("--rerun-reference", action="store_true",
                                                     help="run the leaf stack even if cached"))
    out = StudyOutput("simplified_suspension", args.out)
    result = run(Config(reference_cache=str(out.folder), rerun_reference=args.rerun_reference))
    for name, table in result.tables.items():  # a fresh reference_<record> is a cache: it keeps its cost
        out.write_csv(table, f"{name}.csv", keep_timings=name.startswith("reference_"))
    for name, text in result.texts.items():
        atomic_write_text(out.path(name), text)
    for name, frames in result.curves["frames"].items():
        loops_figure(frames, name, out)
        hangers_figure(frames, name, out)
    split_figure(result.curves["frames"]["random"], out)
    chassis_free_figure(result.curves["chassis_free"], result.curves["chassis_mass"], out)
    seed_spread_figure(out, result.metrics["seed_spread"], "Network connectors, five seeds: seat force, random record")
    out.write_metrics(result.metrics)
    out.write_page(page(result.metrics, result.curves["chassis_mass"], result.texts), notes=study_notes(__file__))
    print(f"wrote {out.folder}")
    return 0


def page(m, mass, texts):
    rows = ["| record | connector | seat force | front vertical | rear vertical | front longitudinal | "
            "rear longitudinal | energy error (seat) |", "|---" * 8 + "|"]
    for rec, per in m["records"].items():
        for kind, mm in per.items():
            rows.append(f"| {rec} | {LABELS[kind]} | " + " | ".join(pct(mm[s]["nrmse"]) for s in SIGNALS)
                        + f" | {pct(mm['seat_force']['energy_error'])} |")
    fr = m["chassis_free"]
    free_rows = ["| connector | " + " | ".join(FREE_SIGNALS) + " | static seat deflection [mm] |",
                 "|---" * (len(FREE_SIGNALS) + 2) + "|"]
    for kind, mm in fr.items():
        if kind != "reference":
            free_rows.append(f"| {LABELS[kind]} | " + " | ".join(pct(mm[s]["nrmse"]) for s in FREE_SIGNALS)
                             + f" | {mm['static_seat_deflection_mm']:.2f} |")
    free_rows.append(f"| {LABELS['reference']} | " + " | ".join("–" for _ in FREE_SIGNALS)
                     + f" | {fr['reference']['static_seat_deflection_mm']:.2f} |")
    weight = mass * 9.81
    ev_free = fr["epls_variable+friction"]
    return PAGE.read_text().format(
        doc=doc_markdown(__doc__), sign=SIGN_NOTE, m=m, hfm=m["hanger_friction_model"], split=m["hanger_split_model"],
        mu=m["reference"]["hanger_friction"], mass=mass, origins=", ".join(f"{k}: {v}" for k, v in m["reference"]["origin"].items()),
        sha=m["reference"]["spring_file_sha1_now"][:10], cost_verdict=cost_verdict(m), results_table="\n".join(rows), free_table="\n".join(free_rows),
        fit_rows="\n".join(f"| {LABELS[k]} | {pct(v)} |" for k, v in m["outer_fit_nrmse"].items()),
        linear=json.loads(texts["params_linear.json"]), friction=json.loads(texts["params_exudyn-friction.json"]),
        verdict="\n".join(verdicts(m, SIGNALS)), seed_spread=spread_table(m["seed_spread"]),
        ranges=", ".join(f"{s} {fr['epls'][s]['reference_range'] / 1e3:.2f} kN" for s in SIGNALS),
        weight_kN=weight / 1e3, ev_free=ev_free, fit_nrmse=pct(m["hanger_friction_model"]["outer_fit_nrmse"]),
        masing=reversal_curve_text(json.loads(texts["params_masing.json"])),
        front_share=100 * ev_free["front_vertical"]["rms_error"] / weight,
        rear_share=100 * ev_free["rear_vertical"]["rms_error"] / weight)


if __name__ == "__main__":
    raise SystemExit(main())
