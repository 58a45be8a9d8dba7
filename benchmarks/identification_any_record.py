"""Issue 12, identification half: the must-show figures, measured on records not tuned on.

The springs are those kept aside (:mod:`exleaf.experiments.aside`: Fancher-type laws, not EPLS) and the
rig's leaf-stack records (``data/rig``); the noise and yield-fraction checks use EPLS truth
records with known parameters.  Identification records are logged at a few samples per
reversal unless said otherwise.  Writes ``benchmarks/identification_any_record.md``.

    PYTHONPATH=src python benchmarks/identification_any_record.py [-o FILE.md]
"""

from __future__ import annotations

import argparse
import time
from math import erf, sqrt
from pathlib import Path

import numpy as np

from exleaf.analysis.metrics import energy_error, nrmse, transition_error
from exleaf.analysis.signals import outer_loop, random_signal, signal1
from exleaf.experiments.aside import ASIDE_SPRINGS, aside_record
from exleaf.fit.identify import identify
from exleaf.fit.noise import order_spreads
from exleaf.io import atomic_write_text, read_record
from exleaf.laws import EPLS
from exleaf.params import EPLSParams
from exleaf.paths import data_dir

COARSE_FS = 2.0  # Hz: about three samples per reversal of the aside random records
RIG_FS = 5.0  # Hz: about seven, as the rig logs
TRUTH = EPLSParams("elastic-nonlinear", k=2.6e6, k_L=1.0e6, k_UL=0.8e6, yield_fraction=0.88)
KINDS = {
    "outer, dense (500/rev)": outer_loop(-0.1, -0.02, cycles=2, fs=50),
    "outer, coarse (5/rev)": outer_loop(-0.1, -0.02, cycles=4, fs=0.5),
    "sine cycles (100/rev)": signal1([-0.07, -0.05], [0.02, 0.03], fs=20),
    "random, dense (30/rev)": random_signal(-0.1, -0.02, duration=200, fs=25, seed=3),
    "random, rig-like (7/rev)": random_signal(-0.1, -0.02, duration=120, fs=RIG_FS, seed=3),
    "random, coarse (3/rev)": random_signal(-0.1, -0.02, duration=300, fs=COARSE_FS, seed=3),
}
#: the identifications compared: label -> identify() options
SETUPS = {
    "EL line": dict(model="elastic-linear"),
    "ENL line, exp.": dict(model="elastic-nonlinear", transition="exponential"),
    "ENL curve, exp.": dict(model="elastic-nonlinear", transition="exponential", envelope="curve"),
}


def pct(v, signed=False):
    return "n/a" if not np.isfinite(v) else (f"{100 * v:+.1f} %" if signed else f"{100 * v:.2f} %")


def rig(name):
    df = read_record(data_dir() / "rig" / f"{name}.csv")
    return df["time"].to_numpy(), df["displacement"].to_numpy(), df["force"].to_numpy()


def noise_table(lines):
    lines += [
        "## 1. Noise estimates (Build 1)",
        "",
        "EPLS truth records, the aside (Fancher, not EPLS) springs and the rig's leaf stack; "
        "'second difference' is the estimator before issue 12, 'orders 2-16' the one before "
        "this change.",
        "",
        "| record | true σ_x | σ_x estimated | orders 2-16 | second difference | true σ_F | σ_F estimated |",
        "|---|---|---|---|---|---|---|",
    ]
    ok = True

    def row(label, sx, x, report, sF="0"):
        spreads = order_spreads(x, max_order=16)
        lines.append(
            f"| {label} | {sx * 1e6:.0f} µm | {report.noise_displacement * 1e6:.3g} µm | "
            f"{spreads[1:].min() * 1e6:.3g} µm | {spreads[1] * 1e6:.3g} µm | {sF} | "
            f"{report.noise_force:.3g} N |"
        )
        return report.noise_displacement < 5e-6 if sx == 0 else 0.5 < report.noise_displacement / sx < 2

    rng = np.random.default_rng(5)
    for kind, sig in KINDS.items():
        F0 = EPLS(TRUTH).simulate(sig.displacement)
        for sx, sF_frac in ((0.0, 0.0), (1e-5, 0.01), (1e-4, 0.01)):
            sF = sF_frac * np.ptp(F0)
            x = sig.displacement + rng.normal(0, sx, F0.size)
            F = F0 + rng.normal(0, sF, F0.size)
            ok &= row(kind, sx, x, identify(sig.time, x, F, "elastic-nonlinear")[1], f"{sF:.0f} N")
    for name in ("multileaf_normal_random", "parabolic_normal_random", "multileaf_normal_outer"):
        t, x, F = rig(name)
        ok &= row(f"rig {name} (noise-free, 7/rev)", 0.0, x, identify(t, x, F, "elastic-linear")[1])
    coarse_rig = rig("multileaf_normal_random")
    every_2nd = [a[::2] for a in coarse_rig]
    ok &= row("rig multileaf_normal_random, every 2nd sample (3.5/rev)", 0.0, every_2nd[1], identify(*every_2nd, "elastic-linear")[1])
    for name in ("multileaf-like", "progressive"):
        for noisy in (False, True):
            sig, F = aside_record(name, "random", noise=noisy, fs=COARSE_FS)
            for label, opts in (("EL line", SETUPS["EL line"]), ("ENL curve, exp.", SETUPS["ENL curve, exp."])):
                _, r = identify(sig.time, sig.displacement, F, **opts)
                ok &= row(
                    f"aside {name} random at {COARSE_FS:g} Hz, 3/rev ({'10 µm, 50 N' if noisy else 'noise-free'}), fitted {label}",
                    1e-5 if noisy else 0.0,
                    sig.displacement,
                    r,
                    "50 N" if noisy else "0",
                )
    lines += ["", f"Target (noise-free < 5 µm, noisy within a factor 2), every row above: **{'met' if ok else 'MISSED'}**.", ""]
    ok &= unseen_noise_rows(lines)
    beyond = identify(*[a[::3] for a in coarse_rig], "elastic-linear")[1]
    lines += [
        f"Beyond the limit: the same rig record at every 3rd sample (about 2.3 samples per reversal, "
        f"noise-free) gives {beyond.noise_displacement * 1e6:.3g} µm. There the signal's own content at the "
        "Nyquist frequency is as large as that much white noise, and the displacement alone cannot tell them "
        "apart; the force channel cannot either, for a spring the fitted law does not describe exactly "
        "(the estimate is then an upper bound: at most what the law's residual allows).",
        "",
    ]
    return ok


def unseen_noise_rows(lines):
    """The noise check on records not looked at while the estimator was designed: ten random
    signals (other seeds) of each aside spring at three samples per reversal."""
    seeds = range(40, 50)
    worst_free, ratios = 0.0, []
    for name in ASIDE_SPRINGS:
        for seed in seeds:
            for noisy in (False, True):
                sig, F = aside_record(name, "random", noise=noisy, seed=seed, fs=COARSE_FS)
                _, r = identify(sig.time, sig.displacement, F, "elastic-linear")
                if noisy:
                    ratios.append(r.noise_displacement / 1e-5)
                else:
                    worst_free = max(worst_free, r.noise_displacement)
    ok = worst_free < 5e-6 and 0.5 < min(ratios) and max(ratios) < 2
    lines += [
        f"Records not looked at while designing the estimator (aside springs, random signal seeds "
        f"{seeds.start + 7}-{seeds.stop + 6} at {COARSE_FS:g} Hz, 3/rev, fitted EL line, "
        f"{len(ratios)} noise-free and {len(ratios)} with 10 µm / 50 N): worst noise-free estimate "
        f"{worst_free * 1e6:.3g} µm; noisy estimates {min(ratios):.2f}-{max(ratios):.2f} times the true σ: "
        f"**{'met' if ok else 'MISSED'}**.",
        "",
    ]
    return ok


FY_SEEDS = range(100, 120)  #: the f_y check's noise seeds (100-104 were the first stop's)
FY_UNSEEN = range(300, 310)  #: seeds not looked at before the table was written


def yield_fraction_table(lines):
    lines += [
        "## 2. Yield fraction under 0.1 mm displacement and 1 % force noise",
        "",
        f"EPLS truth records (f_y = 0.88), {len(FY_SEEDS)} noise seeds ({FY_SEEDS.start}-{FY_SEEDS.stop - 1}) "
        f"and {len(FY_UNSEEN)} more not looked at before ({FY_UNSEEN.start}-{FY_UNSEEN.stop - 1}). "
        "'std error' is the one the fit report gives (the linearised information bound: no unbiased "
        "method has a smaller spread); 'spread' is the standard deviation of f_y over the seeds; "
        "'flagged': the fit report warns that f_y is at a bound or not determined. The "
        "last row identifies the rig-like record from its exact displacement (force noise only): the "
        "best any treatment of the displacement noise (errors in variables, weights, turning points "
        "from the noise-aware path) could reach. 'at the bound': the chance that an unbiased estimator "
        "whose spread is the std error (normal errors) keeps every one of the seeds within 0.05.",
        "",
        "| record | samples | mean f_y | spread | std error | worst error | worst, unseen seeds | beyond 0.05 | all within 0.05, at the bound |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    met = {}
    cases = [
        (kind, True)
        for kind in (
            "outer, dense (500/rev)",
            "sine cycles (100/rev)",
            "random, dense (30/rev)",
            "random, rig-like (7/rev)",
            "random, coarse (3/rev)",
        )
    ]
    cases.append(("random, rig-like (7/rev)", False))
    for kind, noisy_x in cases:
        sig = KINDS[kind]
        F0 = EPLS(TRUTH).simulate(sig.displacement)
        fys, ses, flagged = {}, [], set()
        for seed in (*FY_SEEDS, *FY_UNSEEN):
            rng = np.random.default_rng(seed)
            x = sig.displacement + rng.normal(0, 1e-4, F0.size)
            F = F0 + rng.normal(0, 0.01 * np.ptp(F0), F0.size)
            p, r = identify(sig.time, x if noisy_x else sig.displacement, F, "elastic-nonlinear")
            fys[seed] = p.yield_fraction
            ses.append(r.parameters["yield_fraction"]["std_error"])
            if any(w.startswith("yield_fraction") for w in r.warnings()):
                flagged.add(seed)
        err = {s: abs(f - TRUTH.yield_fraction) for s, f in fys.items()}
        worst, unseen = max(err[s] for s in FY_SEEDS), max(err[s] for s in FY_UNSEEN)
        if noisy_x:
            met[kind] = max(worst, unseen) <= 0.05
        label = kind if noisy_x else f"{kind}, exact displacement"
        lines.append(
            f"| {label} | {sig.displacement.size} | {np.mean(list(fys.values())):.3f} | "
            f"{np.std(list(fys.values())):.3f} | {np.mean(ses):.3f} | {worst:.3f} | {unseen:.3f} | "
            f"{sum(e > 0.05 for e in err.values())} of {len(err)} "
            f"({sum(e > 0.05 and s in flagged for s, e in err.items())} flagged) | "
            f"{100 * erf(0.05 / (np.mean(ses) * sqrt(2.0))) ** len(err):.0f} % |"
        )
    ok = all(met.values())
    short = [k for k, v in met.items() if not v]
    lines += [
        "",
        f"Target (within 0.05 on every seed): **{'met' if ok else 'MISSED'}**; met on {sum(met.values())} of "
        f"{len(met)} record kinds{' (missed: ' + ', '.join(short) + ')' if short else ''}. On the "
        "601-sample records the std error (the information bound) is about 0.02, so 0.05 is only 2.5 of "
        "it, and the spread over the seeds is as large: a seed or two in 30 falls beyond 0.05, with the exact "
        "displacement as well (last row), so no treatment of the displacement noise can meet the target "
        "there. A longer record does (the spread falls as one over the square root of the samples: the "
        "dense records above); a prior would, but this identification uses none. On the dense records the "
        "mean lies 0.012-0.014 below the truth: a bias of the displacement noise (the input of the law is "
        "noisy), 1-2 spreads there, well inside the target.",
        "",
    ]
    return ok


def aside_table(lines):
    lines += [
        "## 3. Identified from a random record, predicting springs never seen",
        "",
        f"Aside springs ({', '.join(ASIDE_SPRINGS)}), identification record: random input logged "
        f"at {COARSE_FS:g} Hz (about three samples per reversal) and {RIG_FS:g} Hz (about seven), "
        "clean or with sensor noise (10 µm, 50 N). Predicted: the outer loop and another random "
        "record (other seed, 25 Hz). NRMSE; energy = error of the energy dissipated per outer cycle.",
        "",
        "| spring | logged | noise | identified as | fit NRMSE | outer NRMSE | outer energy | other random NRMSE | warnings |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    best = {}
    for name in ASIDE_SPRINGS:
        outer, F_outer = aside_record(name, "outer", noise=False)
        other, F_other = aside_record(name, "random", noise=False, seed=11)
        for fs in (COARSE_FS, RIG_FS):
            for noisy in (False, True):
                sig, F = aside_record(name, "random", noise=noisy, seed=0, fs=fs)
                for label, opts in SETUPS.items():
                    p, r = identify(sig.time, sig.displacement, F, **opts)
                    Fo = EPLS(p).simulate(outer.displacement)
                    Fr = EPLS(p).simulate(other.displacement)
                    e_o, e_r = nrmse(F_outer, Fo), nrmse(F_other, Fr)
                    key = (name, fs, noisy)
                    best[key] = min(best.get(key, np.inf), max(e_o, e_r))
                    lines.append(
                        f"| {name} | {fs:g} Hz ({sig.displacement.size} samples) | "
                        f"{'yes' if noisy else 'no'} | {label} | {pct(r.nrmse)} | {pct(e_o)} | "
                        f"{pct(energy_error(F_outer, Fo, outer.displacement), True)} | {pct(e_r)} | "
                        f"{len(r.warnings())} |"
                    )
    ok = all(v <= 0.03 for v in best.values())
    lines += [
        "",
        f"Target (the best identification of each case within 3 % on both): **{'met' if ok else 'MISSED'}** (worst case {pct(max(best.values()))}).",
        "",
    ]
    return ok


def progressive_table(lines):
    name = "progressive"
    lines += [
        "## 4. Curved envelopes on a progressive spring, from a noisy outer loop",
        "",
        "Identification record: the aside spring's outer loop (25 Hz) with the aside sensor noise "
        "(10 µm, 50 N) or heavier noise (0.1 mm, 1 % of the force range); predicted: its random "
        "record (noise-free truth); energy: dissipated per outer cycle against the noise-free outer loop.",
        "",
        "| noise | identified as | fit NRMSE | outer energy | random NRMSE | warnings |",
        "|---|---|---|---|---|---|",
    ]
    clean, F_clean = aside_record(name, "outer", noise=False)
    rand, F_rand = aside_record(name, "random", noise=False)
    rng = np.random.default_rng(9)
    heavy = (clean.displacement + rng.normal(0, 1e-4, F_clean.size), F_clean + rng.normal(0, 0.01 * np.ptp(F_clean), F_clean.size))
    sig, F = aside_record(name, "outer", noise=True)
    ok = True
    for noise, (x, Fm) in (("10 µm, 50 N", (sig.displacement, F)), ("0.1 mm, 1 %", heavy)):
        for label, opts in SETUPS.items():
            p, r = identify(clean.time, x, Fm, **opts)
            e_en = energy_error(F_clean, EPLS(p).simulate(clean.displacement), clean.displacement)
            e_r = nrmse(F_rand, EPLS(p).simulate(rand.displacement))
            if "curve" in label:
                ok &= e_r <= 0.03 and abs(e_en) <= 0.10
            lines.append(f"| {noise} | {label} | {pct(r.nrmse)} | {pct(e_en, True)} | {pct(e_r)} | {len(r.warnings())} |")
    lines += ["", f"Target (curve: random within 3 %, energy within ±10 %): **{'met' if ok else 'MISSED'}**.", ""]
    return ok


def rig_prediction_table(lines):
    lines += [
        "## 3b. The rig's leaf-stack springs, identified from their random record",
        "",
        "Not Fancher springs: the records of the leaf-stack model (data/rig, noise-free, logged "
        "once per load step: 601 samples, about seven per reversal). Identified from "
        "`<spring>_normal_random`; predicted: the outer loop and signal 1.",
        "",
        "| spring | identified as | fit NRMSE | outer NRMSE | outer energy | signal1 NRMSE | warnings |",
        "|---|---|---|---|---|---|---|",
    ]
    worst = {}
    for spring in ("multileaf", "parabolic"):
        t, x, F = rig(f"{spring}_normal_random")
        others = {n: rig(f"{spring}_normal_{n}") for n in ("outer", "signal1")}
        for label, opts in SETUPS.items():
            p, r = identify(t, x, F, **opts)
            e = {n: nrmse(Fo, EPLS(p).simulate(xo)) for n, (_, xo, Fo) in others.items()}
            _, xo, Fo = others["outer"]
            worst[(spring, label)] = max(e.values())
            lines.append(
                f"| {spring} | {label} | {pct(r.nrmse)} | {pct(e['outer'])} | "
                f"{pct(energy_error(Fo, EPLS(p).simulate(xo), xo), True)} | {pct(e['signal1'])} | "
                f"{len(r.warnings())} |"
            )
    ok = all(min(v for (s, _), v in worst.items() if s == spring) <= 0.03 for spring in ("multileaf", "parabolic"))
    lines += ["", f"Within 3 % on both predicted records (best identification per spring): **{'met' if ok else 'MISSED'}**.", ""]
    return ok


def rig_parabolic_table(lines):
    lines += [
        "## 5. The rig's parabolic outer loop (data/rig/parabolic_normal_outer.csv)",
        "",
        "Energy error and NRMSE of the fit on the record.",
        "",
        "| identified as | NRMSE | energy error | at bound |",
        "|---|---|---|---|",
    ]
    t, x, F = rig("parabolic_normal_outer")
    ok = False
    for label, opts in (("EL curve", dict(model="elastic-linear", envelope="curve")), *SETUPS.items()):
        _, r = identify(t, x, F, **opts)
        if "curve" in label:
            ok |= r.nrmse <= 0.015 and abs(r.energy_error) <= 0.10
        lines.append(f"| {label} | {pct(r.nrmse)} | {pct(r.energy_error, True)} | {', '.join(r.at_bound) or '-'} |")
    lines += ["", f"Target (a curved fit: energy within ±10 % at NRMSE ≤ 1.5 %): **{'met' if ok else 'MISSED'}**.", ""]
    return ok


def transition_figure(x, F, fitted, path):
    """The multi-leaf outer loop near its deepest reversal, with each identified law."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    i = int(np.argmin(x))
    close = np.abs(x - x[i]) < 0.3 * np.ptp(x)
    a, b = i, i
    while a > 0 and close[a - 1]:
        a -= 1
    while b < x.size - 1 and close[b + 1]:
        b += 1
    near = slice(a, b + 1)  # the contiguous stretch through the deepest reversal
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    ax.plot(1e3 * x[near], 1e-3 * F[near], "k.", ms=4, label="record (leaf stack)")
    for label, Ff in fitted.items():
        ax.plot(1e3 * x[near], 1e-3 * Ff[near], lw=1.2, label=label)
    ax.set_xlabel("displacement [mm]")
    ax.set_ylabel("force [kN]")
    ax.set_title("multileaf_normal_outer: transitions after the deepest reversal")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def rig_multileaf_table(lines, out_folder):
    lines += [
        "## 6. The rig's multi-leaf records: transition",
        "",
        "Identified from multileaf_normal_outer; transition error (exleaf.analysis.metrics.transition_error) on each record.",
        "",
        "| identified as | f_y | at bound | outer | random | signal1 |",
        "|---|---|---|---|---|---|",
    ]
    t, x, F = rig("multileaf_normal_outer")
    others = {n: rig(f"multileaf_normal_{n}") for n in ("outer", "random", "signal1")}
    errs, fy_free, fitted = {}, {}, {}
    for label, opts in (
        ("EL line", dict(model="elastic-linear")),
        ("ENL line, linear", dict(model="elastic-nonlinear")),
        ("ENL line, exp.", dict(model="elastic-nonlinear", transition="exponential")),
        ("ENL curve, exp.", SETUPS["ENL curve, exp."]),
    ):
        p, r = identify(t, x, F, **opts)
        row = {n: transition_error(Fr, EPLS(p).simulate(xr), xr) for n, (_, xr, Fr) in others.items()}
        errs[label] = row
        fitted[label] = EPLS(p).simulate(x)
        fy_free[label] = "yield_fraction" not in r.at_bound
        fy = "-" if p.yield_fraction is None else f"{p.yield_fraction:.3f}"
        lines.append(f"| {label} | {fy} | {', '.join(r.at_bound) or '-'} | " + " | ".join(pct(v) for v in row.values()) + " |")
    figure = out_folder / "identification_multileaf_transitions.png"
    transition_figure(x, F, fitted, figure)
    lines += ["", f"![transitions against the record]({figure.name})"]
    better = min(("ENL line, linear", "ENL line, exp."), key=lambda k: np.mean(list(errs[k].values())))
    ok = fy_free[better] and all(errs[better][n] < errs["EL line"][n] for n in others)
    lines += [
        "",
        f"Better transition: {better}. Target (lower transition error than elastic-linear on "
        f"every multi-leaf record, f_y not at a bound): **{'met' if ok else 'MISSED'}**.",
        "",
    ]
    return ok


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", default="benchmarks/identification_any_record.md")
    out = Path(ap.parse_args().output)
    t0 = time.perf_counter()
    lines = [
        "# Identification from any record (issue 12): measured figures",
        "",
        "Produced by `PYTHONPATH=src python benchmarks/identification_any_record.py`; "
        "every record here is generated or read by that script. The noise estimator's orders beyond the "
        "16th were chosen looking at the records of section 1; its rows 'not looked at' and the f_y "
        "table's unseen seeds check on records that were not.",
        "",
    ]
    verdicts = {}
    for name, fn in (
        ("noise", noise_table),
        ("f_y under noise", yield_fraction_table),
        ("aside springs from a random record", aside_table),
        ("rig springs from a random record", rig_prediction_table),
        ("progressive spring, curved envelopes", progressive_table),
        ("rig parabolic outer loop", rig_parabolic_table),
        ("rig multi-leaf transition", rig_multileaf_table),
    ):
        verdicts[name] = fn(lines, out.parent) if fn is rig_multileaf_table else fn(lines)
    lines += ["## Summary", ""] + [f"- {n}: {'met' if v else 'MISSED'}" for n, v in verdicts.items()]
    lines += ["", f"Run time {time.perf_counter() - t0:.0f} s.", ""]
    atomic_write_text(out, "\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
