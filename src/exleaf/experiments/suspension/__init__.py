"""Suspension rung: the leaf spring in a simplified suspension; connector kinds at the hangers.

In a simplified suspension (chassis and axle bodies, the axle guided by a joint, one
leaf-spring connector between the axle seat and the hangers, the hanger module sharing the
connector's force between the hangers), how close do the connector kinds come to the leaf
stack in the same suspension, at the seat and at each hanger, and what do they cost?  Study 05.

:func:`run` builds the records, runs (or reads the cached) leaf-stack references
(:mod:`.references`), fits the connectors to the reference's outer loop (:mod:`.connectors`),
runs each in the Exudyn suspension with the chassis fixed and, optionally, free, and measures
them against the reference.  The network connectors run compiled
(:mod:`exleaf.exudyn.network_connector`); :func:`compiled_cost` times them and EPLS both ways,
and the networks' five-seed spread is judged on the random record.  :func:`stage` is the
campaign's small case: EPLS and the linear spring-damper on the outer loop only.
"""

from __future__ import annotations

import hashlib
import json
import time
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ...analysis.metrics import all_metrics, nrmse
from ...analysis.signals import Signal, outer_loop, random_signal, signal1
from ...descriptions.suspension import chassis_attachment_forces, load_suspension
from ...errors import ExleafError
from ...exudyn.network_connector import can_compile
from ...exudyn.suspension import simulate_suspension
from ...fit.training import FIVE_SEEDS
from ...geometry.hanger_split import fit_vertical_share
from ...paths import data_dir
from .. import Result, stage_result
from ..baselines import FRICTION
from ..run_spec import decimate
from .connectors import NETWORK_RECORDS, build_connectors, fit_hanger_friction, network_seed_spread, parameter_files
from .references import HANGER_SIGNALS, fixed_reference, free_reference
from .verdicts import LABELS

#: Signals compared with the reference (seat force and the forces on the chassis at the hangers).
SIGNALS = ("seat_force",) + HANGER_SIGNALS
#: ... and with the chassis free, its acceleration.
FREE_SIGNALS = SIGNALS + ("chassis_acceleration",)
CONNECTORS = ("epls", "epls_variable", "masing", "network", "network2", "linear", FRICTION)
#: The outer loop run 5x slower and 4x faster: the leaf stack is quasi-static and rate
#: independent, so its forces at the same displacements are the outer run's.
RATE_VARIANTS = {"outer_0.1Hz": 5.0, "outer_2Hz": 0.25}
#: Hanger-force NRMSE target of the EPLS connectors on the random record.
TARGET_NRMSE = 0.05
#: Seat-force NRMSE target with the chassis free (``docs/model_decisions.md``, validation targets).
TARGET_FREE_SEAT_NRMSE = 0.04
#: The continuous-EPLS run with its force split with hanger friction.
FRICTION_KIND = "epls_variable+friction"
#: Runs per connector and engine in :func:`compiled_cost` (the fastest counts), and its solver
#: steps per record sample: the study's 50 ms and 5 ms (at coarse steps a compiled network
#: asks for more Jacobians, see :mod:`exleaf.exudyn.network_connector`).
COST_REPEATS = 3
COST_STEPS_PER_SAMPLE = (1, 10)


@dataclass(frozen=True)
class Config:
    """The suspension rung's case (defaults: study 05).

    Attributes
    ----------
    suspension, stack : str
        Suspension file and the leaf-stack spring file of the reference, relative to ``data/``.
    x_range : tuple of float
        Working range of the records [m].
    evaluated : tuple of str
        Records the connectors run on: ``outer`` (2 cycles of 2 s), its rate variants
        (:data:`RATE_VARIANTS`), ``random`` (10 s, cut-off 1 Hz).
    connectors : tuple of str
        Connector kinds (a subset of :data:`CONNECTORS`; ``epls_variable`` adds the friction split).
    network_seeds : tuple of int
        Training seeds of the network connectors' random-record spread (empty: none).
    chassis_free : bool
        Also run the random record with the chassis free on its own mass.
    reference_cache : str
        Folder of cached reference runs (``reference_<record>.csv``); empty: none.
    rerun_reference : bool
        Run the references even if cached.
    """

    suspension: str = "suspension/multileaf_rig.json"
    stack: str = "springs/multileaf.json"
    x_range: tuple = (-0.075, -0.015)
    evaluated: tuple = ("outer", "outer_0.1Hz", "outer_2Hz", "random")
    connectors: tuple = CONNECTORS
    network_seeds: tuple = FIVE_SEEDS
    chassis_free: bool = True
    reference_cache: str = ""
    rerun_reference: bool = False

    def __post_init__(self):
        bad = [k for k in self.connectors if k not in CONNECTORS]
        if bad or not self.connectors:
            raise ExleafError(f"unknown connector kind(s) {bad or '(none given)'}; known: {', '.join(CONNECTORS)}")
        bad = [r for r in self.evaluated if r not in ("outer", "random", *RATE_VARIANTS)]
        if bad or not self.evaluated:
            raise ExleafError(f"unknown record(s) {bad or '(none given)'}; known: outer, random, " + ", ".join(RATE_VARIANTS))
        if (self.chassis_free or self.network_seeds) and ("random" not in self.evaluated or "epls_variable" not in self.connectors):
            raise ExleafError("the chassis-free run and the network seed spread need the random record and the epls_variable connector")


def records(x_range) -> dict:
    """The generated axle records (name -> Signal): outer, random and signal1 (trains network2)."""
    lo, hi = x_range
    return {
        "outer": outer_loop(lo, hi, period=2.0, cycles=2, fs=30.0),
        "random": random_signal(lo, hi, duration=10.0, fs=20.0, cutoff=1.0, seed=1),
        "signal1": signal1([-0.055, -0.035], [0.005, 0.015], period=1.0, cycles=2, fs=30.0),
    }


def signal_metrics(ref, df, x):
    """All metrics of the seat force, NRMSE of the hanger forces, against the reference."""
    return {
        s: all_metrics(ref[s].to_numpy(), df[s].to_numpy(), x) if s == "seat_force" else {"nrmse": nrmse(ref[s].to_numpy(), df[s].to_numpy())}
        for s in SIGNALS
    }


def free_metrics(ref, df):
    """NRMSE per signal against the free-chassis reference, the rms errors in N (hanger forces
    and seat force) and the static seat deflection."""
    m = {
        s: {
            "nrmse": nrmse(ref[s].to_numpy(), df[s].to_numpy()),
            "rms_error": float(np.sqrt(np.mean((ref[s].to_numpy() - df[s].to_numpy()) ** 2))),
            "reference_range": float(np.ptp(ref[s].to_numpy())),
        }
        for s in FREE_SIGNALS
    }
    m["static_seat_deflection_mm"] = float(df["seat_deflection"].iloc[0] * 1e3)
    m["chassis_z_range_mm"] = float(np.ptp(df["chassis_z"]) * 1e3)
    m["chassis_acc_rms"] = float(np.std(df["chassis_acceleration"]))
    return m


def with_friction_split(frame, geometry, friction):
    """``frame`` with its hanger forces split again with hanger friction."""
    hf = chassis_attachment_forces(geometry, frame["seat_deflection"].to_numpy(), frame["seat_force"].to_numpy(), friction=friction)
    return frame.assign(**{s: hf[s] for s in HANGER_SIGNALS})


def run(config: Config = Config(), data=None) -> Result:
    """The suspension rung (``data`` is not used: the reference is the leaf stack, not a record).

    Returns
    -------
    Result
        ``metrics``: study 05's ``metrics.json``; ``tables``: ``curves_<record>`` (every
        signal of every connector and of the reference) and ``reference_<record>`` for each
        reference run afresh (to cache); ``curves``: ``frames`` (record -> kind -> frame),
        ``chassis_free`` (kind -> frame) and ``chassis_mass`` [kg]; ``texts``: the fitted
        ``params_<kind>.json``.
    """
    c = config
    spec = load_suspension(data_dir() / c.suspension)
    stack = data_dir() / c.stack
    stack_text = stack.read_text()
    hanger_mu = float(json.loads(stack_text)["hangers"]["contact"]["friction"])
    geometry, layout = spec.spring.geometry, spec.spring.layout
    sigs = records(c.x_range)
    needed = {"outer"} | ({"random"} if "random" in c.evaluated else set()) | ({"signal1"} if {"network2", "masing"} & set(c.connectors) else set())
    sigs = {k: v for k, v in sigs.items() if k in needed}
    tables, curves = {}, {"frames": {}}
    refs, ref_cost, origin = {}, {}, {}
    for name, sig in sigs.items():
        refs[name], ref_cost[name], origin[name], fresh = fixed_reference(name, sig, stack, layout, c.reference_cache, c.rerun_reference)
        if fresh is not None:
            tables[f"reference_{name}"] = fresh
    outer = refs["outer"]
    split = {
        "vertical_share": geometry.front_share,
        "beam_theory_share": geometry.beam_share,
        # the data file's share is the rig record's; this is the one the reference itself gives
        "reference_outer_share": fit_vertical_share(outer["seat_force"], outer["front_vertical"], outer["rear_vertical"])[0],
    }
    laws, fits, notes, params = build_connectors(spec, refs["outer"], refs.get("signal1"), c.connectors)
    friction, friction_fit = fit_hanger_friction(geometry, refs["outer"], hanger_mu)
    for name, factor in RATE_VARIANTS.items():
        base = sigs["outer"]
        sigs[name] = Signal(base.time * factor, base.displacement, name)
        refs[name] = refs["outer"].assign(time=base.time * factor)
        ref_cost[name] = ref_cost["outer"] / factor
        origin[name] = "outer reference on a scaled clock (quasi-static, rate independent)"
    sigs = {k: sigs[k] for k in c.evaluated}
    metrics = {
        "reference": {
            "model": "leaf stack (exleaf.exudyn.leafstack) in the fixed-chassis suspension",
            "origin": origin,
            "cost_s_per_s": ref_cost,
            "spring_file_sha1_now": hashlib.sha1(stack_text.encode()).hexdigest(),
            "hanger_friction": hanger_mu,
        },
        "hanger_friction_model": dict(friction.to_dict(), outer_fit_nrmse=friction_fit),
        "hanger_split_model": split,
        "outer_fit_nrmse": fits,
        "notes": notes,
        "records": {},
        "cost_s_per_s": {},
    }
    for name, sig in sigs.items():
        frames = {"reference": refs[name]}
        per = metrics["records"][name] = {}
        x = refs[name]["seat_deflection"].to_numpy()
        for kind, law in laws.items():
            df, info = simulate_suspension(spec, law, sig.time, sig.displacement, compiled=compiled(kind, law))
            frames[kind] = df
            metrics["cost_s_per_s"].setdefault(kind, {})[name] = info["cost_per_simulated_second"]
            per[kind] = signal_metrics(refs[name], df, x)
        if "epls_variable" in laws:
            # the same continuous-EPLS run, its force split with hanger friction (stick, then slip)
            base = frames["epls_variable"]
            instant = chassis_attachment_forces(geometry, base["seat_deflection"].to_numpy(), base["seat_force"].to_numpy(), friction=hanger_mu)
            metrics["hanger_friction_model"].setdefault("instant_switch_nrmse", {})[name] = {
                s: nrmse(refs[name][s].to_numpy(), instant[s]) for s in ("front_longitudinal", "rear_longitudinal")
            }
            frames[FRICTION_KIND] = with_friction_split(base, geometry, friction)
            metrics["cost_s_per_s"].setdefault(FRICTION_KIND, {})[name] = metrics["cost_s_per_s"]["epls_variable"][name]
            per[FRICTION_KIND] = signal_metrics(refs[name], frames[FRICTION_KIND], x)
        curves["frames"][name] = frames
        cols = {"time": sig.time, "seat_deflection": sig.displacement}
        for kind, df in frames.items():
            for s in SIGNALS:
                cols[f"{kind}_{s}"] = df[s].to_numpy()
        tables[f"curves_{name}"] = pd.DataFrame(cols)
    nets = [k for k in NETWORK_RECORDS if k in laws]
    if nets and c.network_seeds:
        rnd = metrics["records"]["random"]
        metrics["seed_spread"] = network_seed_spread(
            refs, nets, c.network_seeds, {LABELS[k]: rnd[k]["seat_force"]["nrmse"] for k in ("epls", "epls_variable") if k in rnd}
        )
    if "random" in c.evaluated and any(k in NETWORK_RECORDS and compiled(k, law) for k, law in laws.items()):
        metrics["compiled_cost"] = compiled_cost(spec, laws, sigs["random"])
    if c.chassis_free:
        metrics["chassis_free"], curves["chassis_free"] = _chassis_free(c, spec, stack, laws, sigs["random"], friction, metrics, origin, tables)
        curves["chassis_mass"] = spec.chassis.mass
    if "random" in c.evaluated and {"epls", "epls_variable", "linear"} <= set(laws):
        metrics["targets"] = targets(metrics, laws)
    return Result(metrics=metrics, tables=tables, curves=curves, texts=parameter_files(params))


def _chassis_free(c, spec, stack, laws, sig, friction, metrics, origin, tables):
    """The chassis free on its own mass (random record): every connector against the leaf stack
    in a dynamic solve."""
    ref, ref_cost, origin["random_free"], fresh = free_reference(
        sig, stack, spec.spring.layout, spec.chassis.mass, c.reference_cache, c.rerun_reference
    )
    if fresh is not None:
        tables["reference_random_free"] = fresh
    metrics["reference"]["cost_s_per_s"]["random_free"] = ref_cost
    frames, free = {"reference": ref}, {}
    for kind, law in laws.items():
        df, info = simulate_suspension(spec, law, sig.time, sig.displacement, chassis="free", steps_per_sample=5, compiled=compiled(kind, law))
        frames[kind] = df
        free[kind] = free_metrics(ref, df)
        free[kind]["cost_s_per_s"] = info["cost_per_simulated_second"]
    frames[FRICTION_KIND] = with_friction_split(frames["epls_variable"], spec.spring.geometry, friction)
    free[FRICTION_KIND] = dict(free_metrics(ref, frames[FRICTION_KIND]), cost_s_per_s=free["epls_variable"]["cost_s_per_s"])
    free["reference"] = {
        "static_seat_deflection_mm": float(ref["seat_deflection"].iloc[0] * 1e3),
        "chassis_z_range_mm": float(np.ptp(ref["chassis_z"]) * 1e3),
        "chassis_acc_rms": float(np.std(ref["chassis_acceleration"])),
        "cost_s_per_s": ref_cost,
    }
    return free, frames


def compiled(kind, law) -> bool:
    """Whether the connector ``kind`` runs compiled: the networks that can (EPLS runs as a
    Python force function, as the rest of the study compares it) and the native friction
    spring (Exudyn's own connector, the baseline as an Exudyn user has it)."""
    return (kind in NETWORK_RECORDS and can_compile(law)) or kind == FRICTION


def compiled_cost(spec, laws, sig) -> dict:
    """EPLS (fixed length) and each compiled network connector on ``sig``, chassis fixed, run
    with the Python force function and compiled, at each of :data:`COST_STEPS_PER_SAMPLE`.

    Returns
    -------
    dict
        Per kind: ``cost_s_per_s`` (steps per sample -> engine -> wall time per simulated
        second, the fastest of :data:`COST_REPEATS` runs) and ``max_force_difference``
        (largest seat-force difference between the engines over the largest force, [-], at
        one step per sample); ``network_over_epls_compiled`` (steps per sample -> kind ->
        cost ratio, both compiled); ``solver_step_s`` (steps per sample -> step [s]).
    """
    out = {}
    for kind in [k for k, law in laws.items() if k == "epls" or (k in NETWORK_RECORDS and compiled(k, law))]:
        out[kind] = {"cost_s_per_s": {}}
        for steps in COST_STEPS_PER_SAMPLE:
            runs = {
                engine: [
                    simulate_suspension(spec, laws[kind], sig.time, sig.displacement, steps_per_sample=steps, compiled=engine == "compiled")
                    for _ in range(COST_REPEATS)
                ]
                for engine in ("python", "compiled")
            }
            out[kind]["cost_s_per_s"][str(steps)] = {engine: min(info["cost_per_simulated_second"] for _, info in r) for engine, r in runs.items()}
            if steps == 1:
                F_py, F_c = (runs[e][0][0]["seat_force"].to_numpy() for e in ("python", "compiled"))
                out[kind]["max_force_difference"] = float(np.max(np.abs(F_c - F_py)) / np.max(np.abs(F_py)))
    if "epls" in out:
        out["network_over_epls_compiled"] = {
            str(steps): {
                k: v["cost_s_per_s"][str(steps)]["compiled"] / out["epls"]["cost_s_per_s"][str(steps)]["compiled"]
                for k, v in out.items()
                if k in NETWORK_RECORDS
            }
            for steps in COST_STEPS_PER_SAMPLE
        }
    out["solver_step_s"] = {str(steps): float(sig.time[1] - sig.time[0]) / steps for steps in COST_STEPS_PER_SAMPLE}
    return out


def targets(metrics, laws) -> dict:
    """The rung's targets: EPLS hanger forces within :data:`TARGET_NRMSE` on the random record,
    the linear baseline against EPLS on the loops, where a network beats EPLS, and with the
    chassis free every connector's seat force against :data:`TARGET_FREE_SEAT_NRMSE`."""
    records_ = metrics["records"]
    rnd = records_["random"]
    epls_kinds = [k for k in ("epls", "epls_variable", FRICTION_KIND) if k in rnd]
    worst_epls = {k: max(rnd[k][s]["nrmse"] for s in ("front_vertical", "rear_vertical")) for k in epls_kinds}
    worst_epls_long = {k: max(rnd[k][s]["nrmse"] for s in ("front_longitudinal", "rear_longitudinal")) for k in epls_kinds}
    loops = [r for r in records_ if r.startswith("outer")]
    loop_ratio = {
        k: {r: records_[r]["linear"]["seat_force"]["nrmse"] / records_[r][k]["seat_force"]["nrmse"] for r in loops} for k in ("epls", "epls_variable")
    }
    out = {
        "epls_vertical_hanger_nrmse_random_max": worst_epls,
        "epls_longitudinal_hanger_nrmse_random_max": worst_epls_long,
        "epls_within_5pct_vertical": {k: v <= TARGET_NRMSE for k, v in worst_epls.items()},
        "epls_within_5pct_all_hanger_forces": {k: max(v, worst_epls_long[k]) <= TARGET_NRMSE for k, v in worst_epls.items()},
        "linear_over_epls_nrmse_on_outer_loop": loop_ratio,
        "linear_energy_error_outer": {r: records_[r]["linear"]["seat_force"]["energy_error"] for r in loops},
    }
    out["network_beats_epls"] = {
        net: [
            f"{rec}/{s}"
            for rec, per in records_.items()
            for s in SIGNALS
            if per[net][s]["nrmse"] < min(per["epls"][s]["nrmse"], per["epls_variable"][s]["nrmse"])
        ]
        for net in ("network", "network2")
        if net in laws
    }
    if "chassis_free" in metrics:
        out["chassis_free_seat_within_4pct"] = {
            k: v["seat_force"]["nrmse"] <= TARGET_FREE_SEAT_NRMSE for k, v in metrics["chassis_free"].items() if k != "reference"
        }
    return out


#: The campaign's small case: EPLS and the linear baseline on the outer loop, chassis fixed.
STAGE_CONFIG = Config(evaluated=("outer",), connectors=("epls", "linear"), network_seeds=(), chassis_free=False)


def stage(spec: dict) -> dict:
    """Campaign stage ``suspension``: :data:`STAGE_CONFIG` (the leaf stack run afresh).

    Metrics: ``nrmse`` (the EPLS seat force) and, per connector, the NRMSE of the seat force
    and of each hanger force against the leaf stack; cost: the wall time of the rung.
    """
    t0 = time.perf_counter()
    result = run(STAGE_CONFIG)
    cost = time.perf_counter() - t0
    outer = result.metrics["records"]["outer"]
    metrics = {"nrmse": outer["epls"]["seat_force"]["nrmse"]}
    for kind, per in outer.items():
        metrics.update({f"{kind}_{s}_nrmse": per[s]["nrmse"] for s in SIGNALS})
    frames = result.curves["frames"]["outer"]
    trace = decimate(
        spec.get("trace_points", 0),
        time=frames["reference"]["time"],
        displacement=frames["reference"]["seat_deflection"],
        force=frames["reference"]["seat_force"],
        predicted=frames["epls"]["seat_force"],
    )
    return stage_result(metrics, cost, row={"connectors": "+".join(outer), "n_samples": len(frames["reference"])}, trace=trace)
