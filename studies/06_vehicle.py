"""Study 06: a truck-like vehicle on four leaf springs; connectors compared on ride, loads and cost.

Question
    A 3D truck-like vehicle drives over ISO 8608 roads, a bump and a pothole.  How much do the connector kinds
    (EPLS, fixed and continuous loaded length, a network, a linear spring-damper, Exudyn's native friction spring,
    the Masing law of the stack's small cycles) differ in seat acceleration (rms, ISO 2631-1 Wk; Wd laterally and longitudinally, the vibration
    total value), hanger force ranges, damage-equivalent loads and leaf stress; does it run 20 s of road at >= 200x
    real time with compiled EPLS (50x continuous)?

Source
    Validation ladder (docs/model_decisions.md), stage 4; ISO 8608, ISO 2631-1:1997 (Wk, Wd, vibration total value), ASTM
    E1049-85 (rainflow); Bereś 1987 (tyre enveloping); Gomes et al. 2025 (51CrV4 S-N line).

Method
    1. ``data/vehicle/truck_4x2.json``: 9.8 t sprung mass; rear the multileaf, front the parabolic
       spring on their own hangers, EPLS parameters from their rig records (``identify_vehicle_springs``);
       static deflections mid-range; linear dampers; small-angle coordinates (``vehicle_small_angle``); tyres'
       lateral and longitudinal stiffness, the springs' lateral and roll stiffness: every mode has a frequency.
    2. Connectors: ``epls`` and ``epls_variable`` (fixed and continuous loaded length; compiled and Python),
       ``network`` (rate-independent 3-15-1, gray-box: trained on the spring's EPLS outer loop and an EPLS random
       record), ``linear`` (k, c by least squares on it at 1.5 Hz), ``exudyn-friction`` (Exudyn's native friction
       spring identified by ``exleaf.fit.friction`` on the same loop, run as Exudyn's own connector), ``masing``
       (compiled and Python: the fixed-length EPLS band, an extended Masing law: one reversal curve with
       return-point memory fitted to the outer-loop and signal-1 rig records).
    3. Roads: ISO 8608 classes A-C over the whole band (independent tracks), 20 s at 10 and 20 m/s; a 50 mm x
       0.5 m bump at 10 m/s; a 60 mm x 0.8 m pothole (left) at 15 m/s; tyres enveloping over their contact
       length.  Beside them (compiled EPLS) the old input: random roads cut at 1 m, point-contact tyres.
    4. Per run: seat-point acceleration rms and a_w, a_wx, a_wy, a_v, hanger vertical force ranges and DELs (Wöhler
       exponent 5, 1 Hz), lift-off time, leaf stress (the hangers' split, with the nip: static, largest, rainflow
       damage), real-time factor; a step-size check (5 vs 2.5 ms) on class C.  Differences: against EPLS, continuous
       length (no high-fidelity vehicle).

Outputs (``results/vehicle/``)
    ``ride_<road>.png``, ``spectra.png`` (hanger-force spectra, wheel hop marked), ``summary.png``,
    ``stress_main_leaf.png``, one CSV per table, ``metrics.json``, ``README.md``; the real-time factors and wall
    times: ``timings.json`` (git-ignored).
"""

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from scipy.signal import welch

from exleaf.experiments.vehicle import RTF_TARGETS, WOHLER, Config, run
from exleaf.experiments.vehicle_verdicts import vehicle_verdicts
from exleaf.geometry.leaf_stress import PEAK_LIMIT, SPRING_STEEL, STATIC_LIMIT
from exleaf.studykit.pages import StudyOutput, doc_markdown, markdown_table, study_args, study_notes

LABELS = {"epls/compiled": "EPLS fixed length (compiled)", "epls/python": "EPLS fixed length (Python)",
          "epls_variable/compiled": "EPLS continuous length (compiled)", "network/python": "network 3-15-1",
          "epls_variable/python": "EPLS continuous length", "linear/python": "linear spring-damper",
          "masing/compiled": "Masing (compiled)", "masing/python": "Masing (Python)",
          "exudyn-friction/compiled": "native friction spring (Exudyn)"}
BASELINE = "epls_variable/python"
PAGE = Path(__file__).parent / "pages" / "06_vehicle.md"


def main(argv=None) -> int:
    args = study_args(__doc__.splitlines()[0], argv, data_unused="it drives the vehicle over generated roads",
                      extra=lambda p: p.add_argument("--quick", action="store_true",
                                                     help="only the class B road at 20 m/s"))
    out = StudyOutput("vehicle", args.out)
    result = run(Config(roads=("ISO-B 20 m/s",), step_check=False) if args.quick else Config())
    m, keys, tables = result.metrics, result.curves["connectors"], result.tables
    print(markdown_table(tables["comparison"]))
    for rname, frames in result.curves["frames"].items():
        ride_figure(frames, rname, out)
    for name, df in tables.items():
        out.write_csv(df, f"{name}.csv")
    spectra_figure(result.curves, m["static"], out)
    summary_figure(m, keys, out)
    stress_figure(tables["stress_profile"], m["stress"], out)
    out.write_metrics(m)
    out.write_page(page(m, keys, tables), notes=study_notes(__file__))
    print(f"wrote {out.folder}")
    for ck, f in m.get("real_time_factor_20s_ISO_B_20mps", {}).items():  # this run's, not on the page
        target = f" (target {RTF_TARGETS[ck]:g}x)" if ck in RTF_TARGETS else ""
        print(f"  real-time factor {LABELS[ck]}: {f['wall']:.1f}x wall clock, {f['cpu']:.1f}x CPU time{target}")
    return 0


def ride_figure(frames, rname, out):
    fig, axes = plt.subplots(2, 1, figsize=(11, 6.5), sharex=True)
    for ck, df in frames.items():
        axes[0].plot(df["time"], df["seat_acceleration"], lw=0.9, label=LABELS[ck])
        axes[1].plot(df["time"], df["rear_left_front_vertical"] / 1e3, lw=0.9, label=LABELS[ck])
    axes[0].set_ylabel("seat-point vertical acceleration [m/s²]")
    axes[1].set(xlabel="time [s]", ylabel="rear-left spring, front hanger\nvertical force on chassis [kN]")
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, ncol=2)
    fig.suptitle(rname)
    out.save_figure(fig, f"ride_{rname.replace(' ', '_').replace('/', 'p')}.png")


def spectra_figure(curves, static, out):
    frames, cut = curves["frames"], curves["band_check_frames"]
    shown = [r for r in ("ISO-B 20 m/s", "ISO-C 10 m/s") if r in cut]
    if not shown:
        return
    fig, axes = plt.subplots(1, len(shown), figsize=(6.5 * len(shown), 4.5), squeeze=False)
    for ax, rname in zip(axes[0], shown):  # whole band (solid) against the old 1 m cut (dashed)
        for label, df in (("whole band, enveloping tyres", frames[rname]["epls/compiled"]),
                          ("cut at 1 m, point contact", cut[rname])):
            for colour, axle in (("C0", "rear"), ("C1", "front")):
                f, P = welch(df[f"{axle}_left_front_vertical"].to_numpy(), fs=1 / df["time"].diff().iloc[1], nperseg=512)
                ax.semilogy(f, P, lw=1.0, color=colour, ls="-" if label.startswith("whole") else "--",
                            label=f"{axle} spring, {label}")
        for i, (axle, st) in enumerate(static.items()):
            ax.axvline(st["wheel_hop_hz"], color="k", lw=0.7, ls=":")
            ax.text(st["wheel_hop_hz"], 0.97 - 0.06 * i, f" {axle} wheel hop {st['wheel_hop_hz']:.1f} Hz",
                    fontsize=7, va="top", transform=ax.get_xaxis_transform())
        ax.set(xlim=(0, 30), xlabel="frequency [Hz]", ylabel="PSD of the front hanger's vertical force [N²/Hz]",
               title=f"{rname}, compiled EPLS")
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7, loc="lower left")
    out.save_figure(fig, "spectra.png")


def summary_figure(metrics, keys, out):
    runs = list(metrics["runs"])
    fig, axes = plt.subplots(1, 2, figsize=(14, 4.8))
    w = 0.8 / len(keys)
    for i, ck in enumerate(keys):
        xs = np.arange(len(runs)) + i * w
        for ax, key, scale in ((axes[0], "a_w", 1.0), (axes[1], "del_rear_axle_vertical_max", 1e-3)):
            ax.bar(xs, [metrics["runs"][r][ck].get(key, np.nan) * scale for r in runs], w, label=LABELS[ck])
    for ax in axes:
        ax.set_xticks(np.arange(len(runs)) + 0.4 - w / 2, runs, rotation=35, ha="right", fontsize=8)
        ax.grid(alpha=0.3, axis="y")
    axes[0].set_ylabel("Wk-weighted rms seat acceleration a_w [m/s²]")
    axes[1].set_ylabel(f"DEL of rear-axle hanger vertical force (m={WOHLER:g}) [kN]")
    axes[0].legend(fontsize=8)
    out.save_figure(fig, "summary.png")


def stress_figure(profile, stress, out):
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.6), sharey=True)
    for ax, (axle, df) in zip(axes, profile.groupby("axle", sort=False)):
        s = df["s [mm]"]
        for col, style in (("static, load only [MPa]", "C0--"), ("static with nip [MPa]", "C0-"),
                           ("peak, load only [MPa]", "C3--"), ("peak with nip [MPa]", "C3-")):
            ax.plot(s, df[col], style, lw=1.2, label=col.replace(" [MPa]", ""))
        for limit, label in ((STATIC_LIMIT, "static limit"), (PEAK_LIMIT, "peak limit")):
            ax.axhline(limit / 1e6, color="k", lw=0.7, ls=":")
            ax.text(s.min(), limit / 1e6, f" {label} {limit / 1e6:.0f} MPa", fontsize=7, va="bottom")
        st = stress[axle]
        for key, colour in (("static", "C0"), ("peak", "C3")):   # the largest of any leaf, with the nip
            w = st[f"{key}_where"]
            ax.plot((1 if w["side"] == "front" else -1) * 1e3 * w["s"], st[key] / 1e6, "o", color=colour, ms=5,
                    label=f"{key}, largest of any leaf (leaf {w['leaf'] + 1})")
        ax.set_xlabel("distance from the seat [mm] (rear hanger < 0 < front hanger)")
        ax.set_title(f"{axle} axle, {st['spring']} main leaf\nfront share {st['front_share']:.4f}, "
                     f"peak seat force {-st['peak_force'] / 1e3:.1f} kN", fontsize=9)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("main-leaf surface stress, tension face [MPa]")
    axes[0].legend(fontsize=8)
    out.save_figure(fig, "stress_main_leaf.png")


def page(m, keys, tables):
    nets = ", ".join(f"{rec} {100 * x:.2f} %" for k, v in m["fitted"].items() if k.startswith("network_")
                     for rec, x in v.items()) or "no network"
    step = m.get("step_check")
    step_txt = (f"Step-size check (class C, 20 m/s, compiled EPLS), {step['h_s'][0] * 1e3:g} vs "
                f"{step['h_s'][1] * 1e3:g} ms: a_w {step['a_w'][0]:.4f} vs {step['a_w'][1]:.4f} m/s², rear DEL "
                f"{step['del_rear_axle_vertical_max'][0] / 1e3:.3f} vs {step['del_rear_axle_vertical_max'][1] / 1e3:.3f} kN."
                if step else "")
    sources = " ".join(f"`{v['file']}`: {v['source']}." for v in m["parameter_files"].values())
    masing = tables["masing_vs_epls"].set_index("road")     # from EPLS to the Masing law, per road
    spans = ", ".join(f"{c[1:-4]} {masing[c].min():+.1f} to {masing[c].max():+.1f} %" for c in masing.columns)
    agree = max(v.get("compiled_vs_python_max_rel", 0.0) for v in m["masing_vs_epls"].values())
    values = dict(doc=doc_markdown(__doc__), static_table=markdown_table(tables["static"]), sources=sources, step_txt=step_txt,
                  rtf_fixed=RTF_TARGETS["epls/compiled"], rtf_continuous=RTF_TARGETS["epls_variable/compiled"],
                  baseline=LABELS[BASELINE], wohler=WOHLER, nets=nets, notes=m["notes"] or "none", spans=spans,
                  comparison_table=markdown_table(tables["comparison"].replace({"connector": LABELS})), agree=agree,
                  band_table=markdown_table(tables["band_check"]) if "band_check" in tables else "(not run)",
                  steel=SPRING_STEEL.source, stress_table=markdown_table(tables["stress"]),
                  static_limit=STATIC_LIMIT / 1e6, peak_limit=PEAK_LIMIT / 1e6,
                  redesign_table=markdown_table(tables["redesign"]), limits_table=markdown_table(tables["stress_limits"]),
                  modes=", ".join(f"{md['name']} {md['frequency_hz']:.2f} Hz" for md in m["modes"]),
                  targets="\n".join(f"- {line}" for line in vehicle_verdicts(m)), rig_table=markdown_table(tables["rig_records"]),
                  friction_fits="; ".join(f"{k[9:]} k = {v['stiffness'] / 1e3:.1f} N/mm, friction force {v['friction_force']:.0f} N, sticking "
                                          f"stiffness {v['sticking_stiffness'] / 1e3:.1f} N/mm (fit NRMSE {100 * v['fit_nrmse']:.2f} %)"
                                          for k, v in m["fitted"].items() if k.startswith("friction_")) or "not fitted")
    return PAGE.read_text().format(**values)


if __name__ == "__main__":
    raise SystemExit(main())
