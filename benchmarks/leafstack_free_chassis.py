"""The leaf stack under a free chassis on study 05's random record: cost, and the EPLS suspension.

Runs :func:`exleaf.exudyn.leafstack_free.leafstack_suspension_free` (the high-fidelity
counterpart of the simplified suspension with ``chassis="free"``) on the record study 05 uses
for its chassis-free run (``random_signal(-0.075, -0.015, duration=10, fs=20, cutoff=1,
seed=1)``), with the chassis mass and hangers of ``data/suspension/multileaf_rig.json`` and the
spring of ``data/springs/multileaf.json``.  Writes its frame (the simplified suspension's
columns plus ``wall_time_s``, as study 05's cached references carry it) to the CSV path given,
prints the wall time and the cost per simulated second.

With ``--compare`` it also runs the simplified suspension with the chassis free and the EPLS
connector (``results/simplified_suspension/params_epls.json``, study 05's identified fixed-length
EPLS; ``steps_per_sample=5`` as in study 05) on the same record, and prints the NRMSE
(:func:`exleaf.analysis.metrics.nrmse`, leaf stack as the reference) of the seat force, the four hanger
forces, the seat deflection and the chassis acceleration, and the cost ratio of the two models
measured in the same run.

With ``--diagnose`` it measures what carries the chassis-free gap between the simplified
suspension and the leaf stack (issue 15 item 5), one candidate at a time, and writes the table
to ``benchmarks/leafstack_free_chassis.md``.  The leaf stack is then run on the record resampled
at 200 Hz (the drive interpolates linearly, so its forces at the record's samples are those of
the 20 Hz run), and the quasi-static leaf stack (``exleaf.exudyn.suspension_leafstack``) is
driven by the free leaf stack's own seat deflection: the spring alone, on the same path, without
inertia.  The connector laws are study 05's (``results/simplified_suspension/params_*.json``):

- leaf inertia: the seat force minus what the hangers carry;
- dynamics and solver of the reference: the quasi-static stack against the dynamic one on the same
  deflection;
- the connector law alone: each law driven by the free stack's deflection (open loop);
- static start: each law's static deflection under the weight against the stack's sag;
- solver step of the simplified suspension: 2, 5 (the study's) and 20 steps per record sample;
- loaded length: fixed against continuous EPLS;
- return-point memory: the Masing law with its memory, and with only the last turning point kept;
- the hanger kinematics: the quasi-static stack's hanger forces against the dynamic stack's;
- the hanger split: the vertical hanger force errors of the suspension, chassis fixed and free;
- the normalisation: the rms seat-force error against the weight.

Run::

    python benchmarks/leafstack_free_chassis.py results/simplified_suspension/reference_random_free.csv --compare
    python benchmarks/leafstack_free_chassis.py /tmp/free.csv --duration 2 --step 0.005
    python benchmarks/leafstack_free_chassis.py /tmp/free_200Hz.csv --diagnose
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

from exleaf.errors import ExleafError
from exleaf.laws.epls import EPLS
from exleaf.paths import data_dir

SUSPENSION = data_dir() / "suspension" / "multileaf_rig.json"
STACK = data_dir() / "springs" / "multileaf.json"
STUDY = Path(__file__).resolve().parents[1] / "results" / "simplified_suspension"
EPLS_PARAMS = STUDY / "params_epls.json"
REPORT = Path(__file__).with_suffix(".md")
#: Resampling rate of the diagnosis [Hz].
DIAGNOSE_RATE = 200.0
SIGNALS = ("seat_force", "front_vertical", "rear_vertical", "front_longitudinal", "rear_longitudinal", "seat_deflection", "chassis_acceleration")


def record(duration: float):
    """Study 05's random record (its ``RECORDS["random"]``), cut to ``duration`` seconds."""
    from exleaf.analysis.signals import random_signal

    sig = random_signal(-0.075, -0.015, duration=10.0, fs=20.0, cutoff=1.0, seed=1)
    keep = sig.time <= duration + 1e-9
    return sig.time[keep], sig.displacement[keep]


def main(argv=None) -> int:
    from exleaf.exudyn.leafstack_free import SPECTRAL_RADIUS, STEP

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("output", help="CSV file to write (the leaf stack's frame)")
    p.add_argument("--duration", type=float, default=10.0, help="seconds of the record (default 10: all)")
    p.add_argument("--step", type=float, default=STEP, help=f"solver step [s] (default {STEP})")
    p.add_argument("--spectral-radius", type=float, default=SPECTRAL_RADIUS, help=f"generalized-alpha spectral radius (default {SPECTRAL_RADIUS})")
    p.add_argument("--compare", action="store_true", help="also run the EPLS suspension and print NRMSEs")
    p.add_argument("--diagnose", action="store_true", help=f"measure what carries the chassis-free gap (writes {REPORT.name})")
    args = p.parse_args(argv)
    try:
        return run(args)
    except ExleafError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2


def run(args) -> int:
    from exleaf.descriptions.suspension import load_suspension
    from exleaf.exudyn.leafstack_free import leafstack_suspension_free
    from exleaf.io import write_csv

    out = Path(args.output)
    if not out.parent.is_dir():
        raise ExleafError(f"output folder {out.parent} does not exist")
    if not 0 < args.duration <= 10.0:
        raise ExleafError(f"duration must lie in (0, 10] s, got {args.duration}")
    spec = load_suspension(SUSPENSION)
    t, x = record(args.duration)
    if args.diagnose:
        t_fine = np.arange(0.0, t[-1] + 0.5 / DIAGNOSE_RATE, 1.0 / DIAGNOSE_RATE)
        t, x = t_fine, np.interp(t_fine, t, x)
    wall0 = time.perf_counter()
    df, info = leafstack_suspension_free(STACK, spec.spring.layout, t, x, spec.chassis.mass, step=args.step, spectral_radius=args.spectral_radius)
    wall = time.perf_counter() - wall0
    df_out = df.copy()
    df_out["wall_time_s"] = wall
    write_csv(df_out, out)
    print(
        f"leaf stack, chassis free ({spec.chassis.mass:g} kg): {t[-1]:g} s of the random record, "
        f"step {args.step:g} s, spectral radius {args.spectral_radius:g}: {info['steps']} steps "
        f"({info['reduced_steps']} reduced), "
        f"wall time {wall:.1f} s (settle {info['settle_wall_time_s']:.1f} s), "
        f"{info['cost_per_simulated_second']:.2f} s per simulated second; static sag "
        f"{info['sag'] * 1e3:.2f} mm; wrote {out}"
    )
    if args.compare:
        compare(spec, t, x, df, info)
    if args.diagnose:
        text = diagnose(spec, t, x, df, info)
        REPORT.write_text(text)
        print(text)
    return 0


def compare(spec, t, x, ref, info) -> None:
    from exleaf.analysis.metrics import nrmse
    from exleaf.descriptions.suspension import connector_law
    from exleaf.exudyn.suspension import simulate_suspension
    from exleaf.params import load_params

    law = connector_law(spec.spring, "epls", load_params(EPLS_PARAMS))
    sim, sinfo = simulate_suspension(spec, law, t, x, chassis="free", steps_per_sample=5)
    print(
        f"EPLS suspension, chassis free: {sinfo['cost_per_simulated_second']:.4f} s per simulated second "
        f"(leaf stack / EPLS: {info['cost_per_simulated_second'] / sinfo['cost_per_simulated_second']:.0f}x); "
        f"static seat deflection {sim['seat_deflection'].iloc[0] * 1e3:.2f} mm"
    )
    print("NRMSE of the EPLS suspension against the leaf stack (rms error / leaf-stack range):")
    for s in SIGNALS:
        r, q = ref[s].to_numpy(), sim[s].to_numpy()
        print(f"  {s:22s} {100 * nrmse(r, q):6.2f} %   (leaf-stack range {np.ptp(r):.4g})")


def _study_laws(spec):
    """Study 05's connector laws from its parameter files: kind -> law."""
    from exleaf.descriptions.suspension import connector_law
    from exleaf.laws.registry import load_law
    from exleaf.params import load_params

    laws = {kind: connector_law(spec.spring, kind, load_params(STUDY / f"params_{kind}.json")) for kind in ("epls", "epls_variable")}
    laws["masing"] = load_law(STUDY / "params_masing.json")
    return laws


class _LastTurningPoint:
    """The Masing law's reversal curve and band remembering only its last turning point (no
    return-point memory), as EPLS does: the diagnosis' memory-off case."""

    state_size = 4  # x_prev, F_prev, x_tp, F_tp (the direction is that of the last step)

    def __init__(self, law):
        p = law.params
        self.name = law.name + " (last turning point only)"
        self.A, self.lam, self.B = p.reversal_force, p.reversal_length, p.reversal_stiffness
        self.A2, self.lam2 = p.slow_force, p.slow_length
        self.band = EPLS(p.band)

    def initial_state(self, x0, t0=0.0):
        F0 = float(self.band.envelopes(x0)[0][0])
        return np.array([x0, F0, x0 + 1.0, F0])  # a turning point far behind: the loading envelope

    def force(self, x, state, t=0.0):
        x_prev, F_prev, x_tp, F_tp = state
        if x == x_prev:
            return F_prev, np.array(state, dtype=float)
        d = 1.0 if x > x_prev else -1.0
        if d * (x_prev - x_tp) < 0.0:  # the last step reversed the motion
            x_tp, F_tp = x_prev, F_prev
        u = d * (x - x_tp)
        R = self.A * (1.0 - np.exp(-u / self.lam)) + self.A2 * (1.0 - np.exp(-u / self.lam2)) + self.B * u
        F = F_tp + d * R if u < 1.0 else d * np.inf
        e1, e2 = (float(e[0]) for e in self.band.envelopes(x))
        F = min(max(F, min(e1, e2)), max(e1, e2))
        return F, np.array([x, F, x_tp, F_tp])

    def simulate(self, x, t=None):
        s, out = self.initial_state(x[0]), np.empty(len(x))
        for i, xi in enumerate(x):
            out[i], s = self.force(xi, s)
        return out


def diagnose(spec, t, x, ref, info) -> str:
    """The chassis-free gap, candidate by candidate (module notes); returns the markdown report.

    ``t, x`` are the record at :data:`DIAGNOSE_RATE` and ``ref`` the free leaf stack's frame on it;
    every NRMSE is taken at the study's 20 Hz samples (the laws are driven at the fine rate, so
    they see the deflection's reversals between those samples).
    """
    from exleaf.analysis.metrics import nrmse
    from exleaf.descriptions.suspension import GRAVITY, static_deflection
    from exleaf.exudyn.suspension import simulate_suspension
    from exleaf.exudyn.suspension_leafstack import leafstack_suspension

    weight = spec.chassis.mass * GRAVITY
    every = int(round(DIAGNOSE_RATE / 20.0))  # the study's 20 Hz samples
    hangers = ("front_vertical", "rear_vertical")
    ref20 = ref.iloc[::every]
    F20, delta = ref20["seat_force"].to_numpy(), ref["seat_deflection"].to_numpy()
    qs, _ = leafstack_suspension(STACK, spec.spring.layout, t, delta)
    laws = _study_laws(spec)
    laws["masing, last turning point only"] = _LastTurningPoint(laws["masing"])
    pct = lambda v: f"{100 * v:.2f} %"
    carried = ref["seat_force"] + ref["front_vertical"] + ref["rear_vertical"]
    rows = [
        (
            "leaf inertia: seat force + vertical hanger forces, rms / seat-force range (at 200 Hz: the leaves' ringing between the study's samples)",
            f"{pct(np.sqrt(np.mean(carried.iloc[::every] ** 2)) / np.ptp(F20))} ({pct(np.sqrt(np.mean(carried**2)) / np.ptp(F20))})",
        ),
        (
            "quasi-static leaf stack driven by the free stack's seat deflection against the dynamic stack: "
            "seat force; front, rear vertical hanger force",
            "; ".join(pct(nrmse(ref20[s].to_numpy(), qs[s].to_numpy()[::every])) for s in ("seat_force",) + hangers),
        ),
    ]
    for kind, law in laws.items():
        rows.append(
            (f"{kind}: the law driven by the free stack's seat deflection (open loop), seat force", pct(nrmse(F20, law.simulate(delta, t)[::every])))
        )
    free = {}
    for kind, law in laws.items():
        cells = []
        for sps in (2, 5, 20):
            sim, _ = simulate_suspension(spec, law, t[::every], x[::every], chassis="free", steps_per_sample=sps)
            cells.append(f"{sps}: {pct(nrmse(F20, sim['seat_force'].to_numpy()))}")
            if sps == 5:
                free[kind] = sim
        rms = float(np.sqrt(np.mean((F20 - free[kind]["seat_force"].to_numpy()) ** 2)))
        rows.append(
            (f"{kind} in the simplified suspension, chassis free: seat force at 2, 5 (the study's), 20 solver steps per sample", ", ".join(cells))
        )
        rows.append(
            (
                "... its static deflection minus the stack's sag; its rms seat-force error / the weight",
                f"{(static_deflection(law, -weight) - info['sag']) * 1e3:+.3f} mm; {pct(rms / weight)}",
            )
        )
    fixed = pd.read_csv(STUDY / "curves_random.csv")
    for kind in ("epls", "masing"):
        cells = []
        for where, err in (
            ("chassis fixed, random record", lambda h: fixed[f"{kind}_{h}"] - fixed[f"reference_{h}"]),
            ("chassis free", lambda h: free[kind][h].to_numpy() - ref20[h].to_numpy()),
        ):
            cells.append(f"{where}: " + ", ".join(f"{float(np.mean(err(h))):+.0f} / {float(np.sqrt(np.mean(err(h) ** 2))):.0f} N" for h in hangers))
        rows.append((f"hanger split of the {kind} run: front, rear vertical hanger force error, mean / rms", "; ".join(cells)))
    lines = [
        "# The chassis-free gap of study 05, candidate by candidate",
        "",
        "Written by `python benchmarks/leafstack_free_chassis.py OUT.csv --diagnose` (module notes): study 05's",
        f"random record, the leaf stack under the free chassis solved at {DIAGNOSE_RATE:g} Hz samples "
        f"({spec.chassis.mass:g} kg, sag {info['sag'] * 1e3:.3f} mm, seat-force range {np.ptp(F20):.0f} N at "
        f"the study's 20 Hz samples against a weight of {weight:.0f} N), study 05's connector laws "
        "(`results/simplified_suspension/params_*.json`). NRMSE = rms error / the leaf stack's range "
        "(`exleaf.analysis.metrics.nrmse`) at the 20 Hz samples.  The reference's own step and numerical damping "
        "(5 ms, spectral radius 0.3) differ from 2.5 ms by at most 0.45 % NRMSE "
        "(`exleaf.exudyn.leafstack_free`'s notes).",
        "",
        "| candidate | measured |",
        "|---|---|",
    ]
    lines += [f"| {a} | {b} |" for a, b in rows]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    raise SystemExit(main())
