"""The network rung's sub-experiments (seed §5.1), each returning ``(metrics, curves)``.

Each function takes the records (name -> :class:`exleaf.fit.training.Record`), appends its rows
``(experiment, model, record, nrmse)`` to ``rows`` and returns what the figures draw as
curves (forces [N], displacements [m], velocities [m/s]); none draws or writes anything.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from ...analysis.metrics import nrmse
from ...analysis.signals import random_signal
from ...errors import ExleafError
from ...fit.training import TrainingOptions, fit_mlp, graybox_records, train_network
from ...laws import EPLS
from ...laws.network import VelocityNetwork
from ...laws.network_inputs import smoothed_velocity
from .records import STAND_IN, STAND_IN_RANGE, freq_ratio

#: Raw-velocity noise [m/s] the noise experiment adds (through displacement noise).
EXTRA_VELOCITY_NOISE = 8.5e-4
#: Noise on the toy function's training targets [-].
TOY_NOISE = 0.05


def simulate(law, rec) -> np.ndarray:
    """Force [N] of ``law`` run from rest along the record's displacement."""
    return law.simulate(rec.displacement, rec.time)


def error(law, rec) -> float:
    """NRMSE of ``law`` on the record."""
    return nrmse(rec.force, simulate(law, rec))


def train(records, options, kind="velocity", arch=None, **kw):
    """A network law trained on ``records`` (:func:`exleaf.fit.training.train_network`)."""
    return train_network(records, kind, arch, options, **kw)[0]


def outer_vs_all(recs, rows, options, architectures):
    """Figs 3.32-3.33 and 3.43: trained on the outer loop vs on all loops.

    Returns ``(metrics, curves, nets)``; ``nets`` maps ``(arch, label)`` to the trained law.
    """
    res, curves, nets = {}, {}, {}
    for arch in architectures:
        for label, train_set in (("outer loop only", ["outer"]), ("all loops", ["outer", "signal1"])):
            net = train([recs[n] for n in train_set], options, arch=arch)
            nets[(arch, label)] = net
            e = {n: error(net, recs[n]) for n in ("outer", "signal1")}
            res[f"{arch} {label}"] = e
            for n, v in e.items():
                rows.append(("outer_vs_all", f"{arch} trained on {label}", n, v))
            curves[f"{arch} {label}"] = simulate(net, recs["signal1"])
    return res, curves, nets


def noise(recs, rows, options):
    """Figs 3.34-3.35: velocity noise and the four-point moving average."""
    rng = np.random.default_rng(34)
    fs = 1.0 / float(np.median(np.diff(recs["signal1"].time)))
    sigma_x = EXTRA_VELOCITY_NOISE / (np.sqrt(2.0) * fs)  # backward difference of white noise
    noisy = {n: recs[n]._replace(displacement=recs[n].displacement + rng.normal(0, sigma_x, recs[n].time.size)) for n in ("outer", "signal1")}
    res, curves = {}, {}
    measured = recs["signal1"].force
    for w in (1, 4):
        net = train([noisy["outer"], noisy["signal1"]], options, arch="2-15-1", velocity_window=w)
        F = simulate(net, noisy["signal1"])
        curves[f"force_window_{w}"] = F
        roughness = float(np.sqrt(np.mean(np.diff(F, 2) ** 2)) / np.sqrt(np.mean(np.diff(measured, 2) ** 2)))
        res[f"window {w}"] = {"nrmse_signal1": nrmse(measured, F), "roughness_ratio": roughness}
        rows.append(("noise", f"2-15-1 velocity window {w} (extra x noise {sigma_x * 1e6:.0f} um)", "signal1", res[f"window {w}"]["nrmse_signal1"]))
    res["extra_displacement_noise_m"] = float(sigma_x)
    s = noisy["signal1"]
    curves.update(
        time=s.time, velocity_window_1=smoothed_velocity(s.displacement, s.time, 1), velocity_window_4=smoothed_velocity(s.displacement, s.time, 4)
    )
    return res, curves


def toy_function(p):
    """g(p) = 1 + sin(pi p / 4) (Hagan et al. 1996)."""
    return 1 + np.sin(np.pi * p / 4)


def toy():
    """Figs 3.36-3.37: 1-9-1 vs 1-2-1 on :func:`toy_function`, 11 noisy points."""
    g = toy_function
    p_train = np.linspace(-2, 2, 11)
    y_train = g(p_train) + np.random.default_rng(36).normal(0, TOY_NOISE, p_train.size)
    grid = np.linspace(-2, 2, 401)
    wide = np.linspace(-5, 5, 801)
    res = {}
    curves = {"p_train": p_train, "y_train": y_train, "grid": grid, "wide": wide, "g_grid": g(grid), "g_wide": g(wide)}
    for arch in ("1-9-1", "1-2-1"):
        errors = []
        for seed in (1, 2, 3):
            net, _ = fit_mlp(p_train, y_train, arch, TrainingOptions(seed=seed, restarts=1, validation_fraction=0.0, max_epochs=500))
            yg = net(grid[:, None])
            errors.append(float(np.sqrt(np.mean((yg - g(grid)) ** 2))))
            curves[f"{arch} run {seed}"] = yg
        res[arch] = {
            "interpolation_rms_error_runs": errors,
            "training_rms_error_last_run": float(np.sqrt(np.mean((net(p_train[:, None]) - y_train) ** 2))),
        }
    spread = []
    for seed in (1, 2, 3):
        net, _ = fit_mlp(p_train, y_train, "1-2-1", TrainingOptions(seed=seed, restarts=1, validation_fraction=0.0))
        spread.append(net(wide[:, None]))
    spread = np.array(spread)
    curves["wide_runs"] = spread
    inside = np.abs(wide) <= 2
    res["1-2-1 three runs"] = {
        "spread_inside": float(np.max(np.ptp(spread[:, inside], axis=0))),
        "spread_outside": float(np.max(np.ptp(spread[:, ~inside], axis=0))),
        "error_outside_max": float(np.max(np.abs(spread[:, ~inside] - g(wide[~inside])))),
    }
    return res, curves


def neurons(recs, rows, options, hidden):
    """Fig 3.38: neurons reduced from 35 (trained on all loops, judged on signal 1).

    Returns ``(metrics, curves, table)``.
    """
    res, curves = {}, {}
    s = recs["signal1"]
    for H in hidden:
        net = train([recs["outer"], recs["signal1"]], options, arch=f"2-{H}-1")
        curves[H] = simulate(net, s)
        res[H] = nrmse(s.force, curves[H])
        rows.append(("neurons", f"2-{H}-1 trained on all loops", "signal1", res[H]))
    table = pd.DataFrame({"hidden_neurons": list(res), "nrmse_signal1": list(res.values())})
    return {str(k): v for k, v in res.items()}, curves, table


def displacement(recs, rows, net_all):
    """Figs 3.39-3.40: interpolation (unseen random path) and extrapolation (sub-range training)."""
    res = {}
    r = recs["random"]
    lo = min(recs["outer"].displacement.min(), recs["signal1"].displacement.min())
    hi = max(recs["outer"].displacement.max(), recs["signal1"].displacement.max())
    F = simulate(net_all, r)
    inside = (r.displacement >= lo) & (r.displacement <= hi)
    v_train = np.concatenate([smoothed_velocity(q.displacement, q.time) for q in (recs["outer"], recs["signal1"])])
    v = smoothed_velocity(r.displacement, r.time)
    inside_v = inside & (v >= v_train.min()) & (v <= v_train.max())
    span_r = np.ptp(r.force)

    def rms_error(where):
        return float(np.sqrt(np.mean((F - r.force)[where] ** 2)) / span_r)

    res["interpolation_random"] = {
        "nrmse": nrmse(r.force, F),
        "fraction_inside_displacement_range": float(inside.mean()),
        "fraction_inside_displacement_and_velocity_range": float(inside_v.mean()),
        "rms_error_inside_both_ranges": rms_error(inside_v),
        "rms_error_outside": rms_error(~inside_v) if (~inside_v).any() else None,
    }
    rows.append(("displacement", "2-15-1 trained on all loops", "random", res["interpolation_random"]["nrmse"]))
    # extrapolation: train on the outer loop's samples above a cut, three runs, judge the whole loop
    o = recs["outer"]
    x_cut = o.displacement.min() + 0.3 * np.ptp(o.displacement)
    U = np.column_stack([o.displacement, smoothed_velocity(o.displacement, o.time, 4)])
    keep = o.displacement >= x_cut
    below = ~keep
    preds = []
    for seed in (0, 1, 2):
        net, _ = fit_mlp(U[keep], o.force[keep], "2-15-1", TrainingOptions(seed=seed, restarts=1))
        preds.append(simulate(VelocityNetwork(net), o))
    preds = np.array(preds)
    span = np.ptp(o.force)
    res["extrapolation_outer"] = {
        "x_cut_m": float(x_cut),
        "rms_error_inside": float(np.sqrt(np.mean((preds[:, keep] - o.force[keep]) ** 2)) / span),
        "rms_error_outside": float(np.sqrt(np.mean((preds[:, below] - o.force[below]) ** 2)) / span),
        "run_spread_inside": float(np.max(np.ptp(preds[:, keep], axis=0)) / span),
        "run_spread_outside": float(np.max(np.ptp(preds[:, below], axis=0)) / span),
    }
    return res, {"random": F, "extrapolation_runs": preds}


def frequency(recs, rows, models):
    """Figs 3.41-3.42: error against the frequency ratio of every model in ``models``.

    Returns ``(metrics, curves, table)``; curves per record: its frequency ratio and
    displacement, the velocity input (4-point average), the first model's force and the time
    from the first loading -> unloading turning point over the period (``tau``, Fig 3.42).
    """
    names = sorted([n for n in recs if n == "outer" or n.startswith("outer_f")], key=freq_ratio)
    table = []
    for n in names:
        for label, law in models.items():
            e = error(law, recs[n])
            table.append({"record": n, "frequency_ratio": freq_ratio(n), "model": label, "nrmse": e})
            rows.append(("frequency", label, n, e))
    df = pd.DataFrame(table)
    first = next(iter(models.values()))
    curves = {}
    for n in names:
        r = recs[n]
        i_tp = int(np.argmin(r.displacement[: len(r.time) // 2 + 1]))
        curves[n] = {
            "ratio": freq_ratio(n),
            "displacement": r.displacement,
            "tau": (r.time - r.time[i_tp]) / (2.0 * (r.time[i_tp] - r.time[0])),
            "velocity": smoothed_velocity(r.displacement, r.time, 4),
            "force": simulate(first, r),
        }
    pivot = df.pivot(index="frequency_ratio", columns="model", values="nrmse")
    return {m: {f"{k:g}": float(v) for k, v in pivot[m].items()} for m in pivot.columns}, curves, df


def every_record(recs, rows, models):
    """Each model in ``models`` on every record (the rows leave out the frequency variants)."""
    res = {}
    for label, law in models.items():
        res[label] = {n: error(law, r) for n, r in recs.items()}
        for n, v in res[label].items():
            if not n.startswith("outer_f"):
                rows.append(("models", f"{label} trained on all loops", n, v))
    return res


def graybox(recs, rows, options, epls_params, tol):
    """Gray-box: EPLS from the outer loop generates the training set; compare on held-out records.

    Returns ``(metrics, curves)``; curves: ``record``, the held-out record of the highest
    frequency ratio, and ``forces``, the two velocity networks' forces on it.
    """
    o = recs["outer"]
    fs0 = 1.0 / float(np.median(np.diff(recs["signal1"].time)))
    ratios = sorted({1.0, 2.0, 4.0, 8.0} | {freq_ratio(n) for n in recs if n.startswith("outer_f")})
    gen = graybox_records(EPLS(epls_params), float(o.displacement.min()), float(o.displacement.max()), fs=fs0, ratios=ratios)
    measured = [recs["outer"], recs["signal1"]]
    held_out = [n for n in recs if n == "random" or n.startswith("outer_f")]
    nets = {
        "velocity 2-15-1, measured records": train(measured, options, arch="2-15-1"),
        "velocity 2-15-1, gray-box (EPLS data)": train(gen, options, arch="2-15-1"),
        "rate-independent 3-15-1, measured records": train(measured, options, "rate-independent", "3-15-1", reversal_tolerance=tol),
        "rate-independent 3-15-1, gray-box (EPLS data)": train(gen, options, "rate-independent", "3-15-1", reversal_tolerance=tol),
    }
    res = {label: {n: error(net, recs[n]) for n in held_out} for label, net in nets.items()}
    res["EPLS (outer loop)"] = {n: error(EPLS(epls_params), recs[n]) for n in held_out}
    for label, e in res.items():
        for n, v in e.items():
            rows.append(("graybox", label, n, v))
    worst = max((n for n in held_out if n.startswith("outer_f")), key=freq_ratio, default="random")
    curves = {
        "record": worst,
        "forces": {
            label: simulate(nets[label], recs[worst]) for label in ("velocity 2-15-1, measured records", "velocity 2-15-1, gray-box (EPLS data)")
        },
    }
    summary = {label: float(np.mean(list(e.values()))) for label, e in res.items()}
    return {
        "held_out": res,
        "mean_nrmse": summary,
        "training_samples": int(sum(len(g.time) for g in gen)),
        "training_frequency_ratios": ratios,
    }, curves


def time_cli_train() -> dict:
    """Wall time of ``exleaf train`` (2-15-1, defaults) on a 10 000-sample record of the stand-in."""
    law = EPLS(STAND_IN)
    sig = random_signal(*STAND_IN_RANGE, duration=9999 / 20.0, fs=20.0, seed=5)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "random10k.csv"
        pd.DataFrame({"time": sig.time, "displacement": sig.displacement, "force": law.simulate(sig.displacement)}).to_csv(path, index=False)
        t0 = time.perf_counter()
        proc = subprocess.run(
            [sys.executable, "-m", "exleaf.cli", "train", str(path), "--arch", "2-15-1", "-o", str(Path(tmp) / "net.json")],
            capture_output=True,
            text=True,
        )
        wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise ExleafError(f"exleaf train failed: {(proc.stderr.strip().splitlines() or ['no message'])[-1]}")
    return {"samples": len(sig.time), "wall_time_s": wall, "command": "exleaf train random10k.csv --arch 2-15-1 -o net.json"}
