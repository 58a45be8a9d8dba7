"""Study 05: the leaf spring in a simplified suspension; EPLS vs network vs linear at the hangers.

Question
    Durability needs the forces where the spring meets the chassis: the vertical and
    longitudinal force at each hanger.  In a simplified suspension (chassis and axle bodies, the
    axle guided by a joint, one leaf-spring connector between the axle seat and the hangers, the
    hanger module sharing the connector's force between the hangers by the lever arms and giving
    their directions), how close do the connector kinds come to the high-fidelity leaf-stack
    model in the same suspension: EPLS with fixed and with continuously changing loaded length,
    a network, and a linear spring-damper fitted to the same outer loop as a user would
    otherwise do?  What does each cost per simulated second?

Source
    Seed chapter 3 (EPLS, §2.3 identification, §4 loaded length, §5 networks); the validation
    ladder of DESIGN.md, stage 3; issue 7.

Method
    1. Suspension: ``data/suspension/multileaf_rig.json`` (the multileaf spring of
       ``data/springs/multileaf.json`` at the seed's normal layout on R = 40 mm arc hangers).
       Chassis fixed (a rig), the actuator under the axle follows the records: the outer loop
       (2 cycles of 2 s over the working range -75 … -15 mm), the same loop 5x slower and 4x
       faster (0.1 Hz, 2 Hz), and a band-limited random record (10 s, cut-off 1 Hz, same
       range).  A signal-1 record (minor loops about -55 and -35 mm) trains the second network
       only.
    2. Reference: the leaf-stack model with its seat clamped to the driven axle and its hangers
       on the fixed chassis (``exleaf.exudyn.suspension_leafstack``; with the chassis fixed that
       quasi-static rig is the suspension's high-fidelity counterpart).  Its runs are cached in
       ``results/simplified_suspension/reference_<record>.csv`` (``--rerun-reference`` redoes them);
       being quasi-static and rate independent, its forces on the slow and fast loops are those
       of the outer loop on a scaled clock.
    3. Connectors, all fitted to the reference's outer loop only: ``epls`` (elastic-nonlinear
       EPLS identified by ``exleaf.identify`` on x), ``epls_variable`` (EPLS in ξ = s(x)·x with the
       hanger module's spans, identified on ξ), ``network`` (a rate-independent turning-point
       network 3-15-1 trained by ``exleaf.training`` on the same loop), ``network2`` (the same
       trained on the outer loop and signal 1), ``linear`` (k and c by least squares of
       F = k·x + c·v on the 0.5 Hz outer loop).
    4. Each connector in the Exudyn suspension on both records; hanger forces from the hanger
       module; metrics (``exleaf.metrics``) against the reference; cost per simulated second.
       Hanger friction in the split (``exleaf.hanger_friction``): μ from the spring file, the
       stick stiffness fitted to the reference's outer-loop longitudinal hanger forces.
    5. The chassis free on its own mass (random record): every connector against the leaf stack
       in a dynamic solve (``exleaf.exudyn.leafstack_free``, cached in
       ``reference_random_free.csv``): chassis acceleration, seat and hanger forces.

Outputs (``results/simplified_suspension/``)
    ``hangers_random.png``, ``hangers_outer.png`` (hanger forces over time), ``loops_outer.png``,
    ``loops_random.png`` (seat and hanger force loops), ``hanger_split.png`` (front share and
    force inclination vs deflection: hanger module vs leaf stack), ``chassis_free.png``,
    ``curves_<record>.csv``, ``metrics.json`` shaped ``{record: {connector: {signal: {metric}}}}``
    plus ``cost`` and ``targets``, ``README.md``.
"""

import time

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from exleaf.identify import identify
from exleaf.io import read_record
from exleaf.laws.epls_variable import EPLSVariable
from exleaf.metrics import all_metrics, nrmse
from exleaf.params import LinearParams, params_to_json
from exleaf.paths import data_dir
from exleaf.signals import Signal, outer_loop, random_signal, signal1
from exleaf.studykit import StudyOutput, study_args

SPEC = data_dir() / "suspension" / "multileaf_rig.json"
STACK = data_dir() / "springs" / "multileaf.json"
RANGE = (-0.075, -0.015)
RECORDS = {"outer": lambda: outer_loop(*RANGE, period=2.0, cycles=2, fs=30.0),
           "random": lambda: random_signal(*RANGE, duration=10.0, fs=20.0, cutoff=1.0, seed=1),
           "signal1": lambda: signal1([-0.055, -0.035], [0.005, 0.015], period=1.0, cycles=2, fs=30.0)}
#: The outer loop run 5x slower and 4x faster: the leaf stack is quasi-static and rate
#: independent, so its forces at the same displacements are the outer run's.
RATE_VARIANTS = {"outer_0.1Hz": 5.0, "outer_2Hz": 0.25}
#: Records the connectors are evaluated on (signal1 only trains the second network).
EVALUATED = ("outer", "outer_0.1Hz", "outer_2Hz", "random")
SIGNALS = ("seat_force", "front_vertical", "rear_vertical", "front_longitudinal", "rear_longitudinal")
HANGER_SIGNALS = SIGNALS[1:]
CONNECTORS = ("epls", "epls_variable", "network", "network2", "linear")
LABELS = {"reference": "leaf stack (reference)", "epls": "EPLS, fixed length",
          "epls_variable": "EPLS, continuous length", "network": "network 3-15-1 (outer loop)",
          "network2": "network 3-15-1 (outer loop + signal 1)",
          "linear": "linear spring-damper",
          "epls_variable+friction": "EPLS, continuous length, hanger friction in the split"}
COLORS = {"reference": "k", "epls": "C0", "epls_variable": "C2", "network": "C4", "network2": "C5", "linear": "C3",
          "epls_variable+friction": "C1"}
MODEL = "elastic-nonlinear"
TARGET_NRMSE = 0.05


def get_reference(name, sig, out, rerun):
    """The leaf-stack counterpart's frame for a record (cached CSV), and its cost [s/s]."""
    path = out.path(f"reference_{name}.csv")
    if path.is_file() and not rerun:
        df = read_record(path, ("time", "seat_deflection", "seat_force", "front_vertical", "front_longitudinal",
                                "rear_vertical", "rear_longitudinal", "loaded_length", "wall_time_s"))
        if len(df) == len(sig.time) and np.allclose(df["seat_deflection"], sig.displacement, atol=1e-12):
            return df.drop(columns="wall_time_s"), float(df["wall_time_s"].iloc[0]) / sig.time[-1], "cached"
    from exleaf.exudyn.suspension_leafstack import leafstack_suspension
    from exleaf.hanger import hangers_from_dict
    import json

    layout = hangers_from_dict(json.loads(SPEC.read_text())["spring"]["hangers"]).layout
    t0 = time.perf_counter()
    df, info = leafstack_suspension(STACK, layout, sig.time, sig.displacement)
    wall = time.perf_counter() - t0
    print(f"   leaf stack, {name}: {len(df)} steps in {wall:.0f} s", flush=True)
    df_out = df.copy()
    df_out["wall_time_s"] = wall
    out.write_csv(df_out, f"reference_{name}.csv")
    return df, wall / sig.time[-1], "run by this study"


def fit_linear(t, x, F, layout):
    """k [N/m] and c [N·s/m] of F = k·x + c·v by least squares (v from central differences)."""
    v = np.gradient(x, t)
    (k, c), *_ = np.linalg.lstsq(np.column_stack([x, v]), F, rcond=None)
    return LinearParams(k=float(k), c=float(max(c, 0.0)), layout=layout,
                        source="least squares F = k x + c v on the leaf-stack outer loop (study 05)")


FREE_SIGNALS = SIGNALS + ("chassis_acceleration",)


def get_free_reference(sig, spec, out, rerun):
    """The leaf stack under the free chassis (dynamic solve; cached CSV) and its cost [s/s]."""
    path = out.path("reference_random_free.csv")
    cols = ("time", "seat_deflection", "seat_force", "chassis_z", "chassis_acceleration") + HANGER_SIGNALS
    if path.is_file() and not rerun:
        df = read_record(path, cols + ("wall_time_s",))
        if len(df) == len(sig.time) and np.allclose(df["time"], sig.time, atol=1e-12):
            return df.drop(columns="wall_time_s"), float(df["wall_time_s"].iloc[0]) / sig.time[-1], "cached"
    from exleaf.exudyn.leafstack_free import leafstack_suspension_free

    t0 = time.perf_counter()
    df, info = leafstack_suspension_free(STACK, spec.spring.layout, sig.time, sig.displacement, spec.chassis.mass)
    wall = time.perf_counter() - t0
    print(f"   leaf stack, chassis free: {info['steps']} steps in {wall:.0f} s", flush=True)
    df_out = df.loc[:, list(cols)].copy()
    df_out["wall_time_s"] = wall
    out.write_csv(df_out, "reference_random_free.csv")
    return df.loc[:, list(cols)], wall / sig.time[-1], "run by this study"


def free_metrics(ref, df):
    """NRMSE per signal against the free-chassis reference, the rms errors in N (hanger forces
    and seat force) and the static seat deflection."""
    m = {s: {"nrmse": nrmse(ref[s].to_numpy(), df[s].to_numpy()),
             "rms_error": float(np.sqrt(np.mean((ref[s].to_numpy() - df[s].to_numpy()) ** 2))),
             "reference_range": float(np.ptp(ref[s].to_numpy()))} for s in FREE_SIGNALS}
    m["static_seat_deflection_mm"] = float(df["seat_deflection"].iloc[0] * 1e3)
    m["chassis_z_range_mm"] = float(np.ptp(df["chassis_z"]) * 1e3)
    m["chassis_acc_rms"] = float(np.std(df["chassis_acceleration"]))
    return m


def chassis_free_figure(frames, sig, spec, out):
    """Chassis motion, seat force and front vertical hanger force with the chassis free."""
    fig, axes = plt.subplots(3, 1, figsize=(11, 8), sharex=True)
    for kind in ("reference", "epls", "epls_variable", "network2", "linear"):
        if kind not in frames:
            continue
        df = frames[kind]
        lw = 1.6 if kind == "reference" else 0.9
        axes[0].plot(df["time"], df["chassis_acceleration"], color=COLORS[kind], lw=lw, label=LABELS[kind])
        axes[1].plot(df["time"], df["seat_force"] / 1e3, color=COLORS[kind], lw=lw, label=LABELS[kind])
        axes[2].plot(df["time"], df["front_vertical"] / 1e3, color=COLORS[kind], lw=lw, label=LABELS[kind])
    axes[0].set_ylabel("chassis acceleration [m/s²]")
    axes[1].set_ylabel("seat force [kN]")
    axes[2].set_ylabel("front hanger, vertical [kN]")
    axes[2].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, ncol=3)
    fig.suptitle(f"chassis free on its own mass ({spec.chassis.mass:g} kg), random record at the axle")
    out.save_figure(fig, "chassis_free.png")


def fit_hanger_friction(geometry, ref, mu):
    """Stick stiffness of the hanger friction fitted to the reference's outer-loop longitudinal
    hanger forces, split from the reference's own seat force (measured data only)."""
    from exleaf.exudyn.suspension import chassis_attachment_forces
    from exleaf.hanger_friction import HangerFriction, identify_stick_stiffness

    d, F = ref["seat_deflection"].to_numpy(), ref["seat_force"].to_numpy()

    def predict(fr):
        hf = chassis_attachment_forces(geometry, d, F, friction=fr)
        return np.concatenate([hf["front_longitudinal"], hf["rear_longitudinal"]])

    measured = np.concatenate([ref["front_longitudinal"].to_numpy(), ref["rear_longitudinal"].to_numpy()])
    k_s, err = identify_stick_stiffness([(predict, measured)], mu)
    fr = HangerFriction(mu, k_s, source="mu from data/springs/multileaf.json; stick stiffness fitted to the "
                                        "leaf stack's outer-loop longitudinal hanger forces (study 05)")
    return fr, err


#: Seeds of the training runs behind the spread of the second network's random-record error
#: (each run tries 3 initialisations, seeds s .. s+2, and keeps the best on its validation split);
#: the connector compared in the tables is the first, declared before any result was seen.
NETWORK_SEEDS = (0, 3, 6, 9, 12)


def train_network(records, seed=0):
    from exleaf.training import TrainingOptions, train_network as train

    return train(records, kind="rate-independent", architecture="3-15-1",
                 options=TrainingOptions(seed=seed, restarts=3))


def network_seed_spread(ref_outer, ref_signal1, ref_random):
    """Seat-force NRMSE of the second network on the random record (the law on the reference's
    deflection, as the fixed-chassis suspension gives it) for each training seed."""
    records = [(r["time"].to_numpy(), r["seat_deflection"].to_numpy(), r["seat_force"].to_numpy(), name)
               for r, name in ((ref_outer, "outer"), (ref_signal1, "signal1"))]
    x, F = ref_random["seat_deflection"].to_numpy(), ref_random["seat_force"].to_numpy()
    out = {}
    for seed in NETWORK_SEEDS:
        law, _ = train_network(records, seed)
        out[str(seed)] = nrmse(F, law.simulate(x, ref_random["time"].to_numpy()))
    return out


def build_connectors(spec, ref_outer, ref_signal1, out):
    """Fit every connector kind to the reference's outer loop (the second network also to
    signal 1); returns {kind: law}, fit NRMSEs, notes, parameters."""
    from exleaf.exudyn.suspension import connector_law

    t = ref_outer["time"].to_numpy()
    x = ref_outer["seat_deflection"].to_numpy()
    F = ref_outer["seat_force"].to_numpy()
    layout = spec.spring.layout
    laws, notes, fits = {}, {}, {}
    p_fixed, rep = identify(t, x, F, MODEL, layout=layout,
                            source="identified on the leaf-stack outer loop, fixed loaded length (study 05)")
    laws["epls"] = connector_law(spec.spring, "epls", p_fixed)
    fits["epls"] = rep.nrmse
    xi = EPLSVariable(p_fixed, spec.spring.geometry).xi(x)
    p_var, rep_v = identify(t, xi, F, MODEL, layout=layout,
                            source="identified on xi = s(x) x of the leaf-stack outer loop (study 05)")
    laws["epls_variable"] = connector_law(spec.spring, "epls_variable", p_var)
    fits["epls_variable"] = rep_v.nrmse
    s1 = (ref_signal1["time"].to_numpy(), ref_signal1["seat_deflection"].to_numpy(),
          ref_signal1["seat_force"].to_numpy(), "signal1")
    for kind, records in (("network", [(t, x, F, "outer")]), ("network2", [(t, x, F, "outer"), s1])):
        try:
            law, _rep = train_network(records)
            laws[kind] = law
            fits[kind] = nrmse(F, law.simulate(x, t))
        except Exception as e:  # the network part is optional: say why it is missing
            notes[kind] = f"not trained: {e}"
    p_lin = fit_linear(t, x, F, layout)
    laws["linear"] = connector_law(spec.spring, "linear", p_lin)
    fits["linear"] = nrmse(F, laws["linear"].simulate(x, t))
    params = {"epls": p_fixed, "epls_variable": p_var, "linear": p_lin}
    for kind, p in params.items():
        from exleaf.io import atomic_write_text

        atomic_write_text(out.path(f"params_{kind}.json"), params_to_json(p))
    return laws, fits, notes, params


def loops_figure(frames, name, out):
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    for ax, sig, title in zip(axes, ("seat_force", "front_vertical", "rear_vertical"),
                              ("seat force", "front hanger, vertical", "rear hanger, vertical")):
        for kind, df in frames.items():
            y = df[sig] / 1e3 * (-1 if sig == "seat_force" else 1)
            ax.plot(df["seat_deflection"] * 1e3, y, color=COLORS[kind], lw=2.2 if kind == "reference" else 1.1,
                    label=LABELS[kind])
        ax.set_xlabel("seat deflection [mm]")
        ax.set_ylabel(("compressive " if sig == "seat_force" else "") + "force [kN]")
        ax.set_title(f"{title} ({name})")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    out.save_figure(fig, f"loops_{name}.png")


def hangers_figure(frames, name, out):
    fig, axes = plt.subplots(2, 2, figsize=(13, 7), sharex=True)
    for ax, sig in zip(axes.ravel(), HANGER_SIGNALS):
        for kind, df in frames.items():
            ax.plot(df["time"], df[sig] / 1e3, color=COLORS[kind], lw=2.0 if kind == "reference" else 1.0,
                    label=LABELS[kind])
        ax.set_ylabel(f"{sig.replace('_', ' ')} [kN]")
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("time [s]")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(f"forces of the spring on the chassis at the hangers ({name} record)")
    out.save_figure(fig, f"hangers_{name}.png")


def split_figure(ref, frames, out):
    """Front share of the vertical load and force inclinations: hanger module vs leaf stack."""
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.8))
    for kind in ("reference", "epls_variable", "epls_variable+friction"):
        df = frames[kind]
        x = df["seat_deflection"] * 1e3
        tot = df["front_vertical"] + df["rear_vertical"]
        lab = {"reference": "leaf stack", "epls_variable": "hanger module, frictionless",
               "epls_variable+friction": "hanger module, friction"}[kind]
        axes[0].plot(x, df["front_vertical"] / tot, ".", ms=3, color=COLORS[kind], label=lab)
        axes[1].plot(x, np.degrees(np.arctan2(-df["front_longitudinal"], df["front_vertical"])), ".", ms=3,
                     color=COLORS[kind], label=f"front, {lab}")
        axes[1].plot(x, np.degrees(np.arctan2(df["rear_longitudinal"], df["rear_vertical"])), "x", ms=3,
                     color=COLORS[kind], label=f"rear, {lab}")
    axes[0].set_xlabel("seat deflection [mm]")
    axes[0].set_ylabel("front hanger share of the vertical load [-]")
    axes[1].set_xlabel("seat deflection [mm]")
    axes[1].set_ylabel("inclination of the hanger force towards the seat [deg]")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    out.save_figure(fig, "hanger_split.png")


REF_NOTE = "its reference is the leaf stack in the same suspension, not a record"


def main(argv=None) -> int:
    args = study_args(__doc__.splitlines()[0], argv, data_unused=REF_NOTE,
                      extra=lambda p: p.add_argument("--rerun-reference", action="store_true",
                                                     help="run the leaf stack even if cached"))
    out = StudyOutput("simplified_suspension", args.out)
    from exleaf.exudyn.suspension import chassis_attachment_forces, load_suspension, simulate_suspension

    spec = load_suspension(SPEC)
    import hashlib
    import json

    stack_text = STACK.read_text()
    hanger_mu = float(json.loads(stack_text)["hangers"]["contact"]["friction"])
    sigs = {name: make() for name, make in RECORDS.items()}
    refs, ref_cost, origin = {}, {}, {}
    for name, sig in sigs.items():
        refs[name], ref_cost[name], origin[name] = get_reference(name, sig, out, args.rerun_reference)
    laws, fits, notes, params = build_connectors(spec, refs["outer"], refs["signal1"], out)
    friction, friction_fit = fit_hanger_friction(spec.spring.geometry, refs["outer"], hanger_mu)
    for name, factor in RATE_VARIANTS.items():
        base = sigs["outer"]
        sigs[name] = Signal(base.time * factor, base.displacement, name)
        refs[name] = refs["outer"].assign(time=base.time * factor)
        ref_cost[name] = ref_cost["outer"] / factor
        origin[name] = "outer reference on a scaled clock (quasi-static, rate independent)"
    sigs = {k: sigs[k] for k in EVALUATED}

    metrics = {"reference": {"model": "leaf stack (exleaf.exudyn.leafstack) in the fixed-chassis suspension",
                             "origin": origin, "cost_s_per_s": ref_cost,
                             "spring_file_sha1_now": hashlib.sha1(stack_text.encode()).hexdigest(),
                             "hanger_friction": hanger_mu},
               "hanger_friction_model": dict(friction.to_dict(), outer_fit_nrmse=friction_fit),
               "outer_fit_nrmse": fits, "notes": notes, "records": {}, "cost_s_per_s": {}}
    if "network2" in laws:
        metrics["network2_random_nrmse_by_seed"] = network_seed_spread(refs["outer"], refs["signal1"], refs["random"])
    frames_all = {}
    for name, sig in sigs.items():
        frames = {"reference": refs[name]}
        metrics["records"][name] = {}
        for kind, law in laws.items():
            df, info = simulate_suspension(spec, law, sig.time, sig.displacement, compiled=False)
            frames[kind] = df
            metrics["cost_s_per_s"].setdefault(kind, {})[name] = info["cost_per_simulated_second"]
            m = {}
            x = refs[name]["seat_deflection"].to_numpy()
            for s in SIGNALS:
                r, q = refs[name][s].to_numpy(), df[s].to_numpy()
                m[s] = all_metrics(r, q, x) if s == "seat_force" else {"nrmse": nrmse(r, q)}
            metrics["records"][name][kind] = m
        # the same continuous-EPLS run, its force split with hanger friction (stick, then slip)
        base = frames["epls_variable"]
        hf = chassis_attachment_forces(spec.spring.geometry, base["seat_deflection"].to_numpy(),
                                       base["seat_force"].to_numpy(), friction=friction)
        instant = chassis_attachment_forces(spec.spring.geometry, base["seat_deflection"].to_numpy(),
                                            base["seat_force"].to_numpy(), friction=hanger_mu)
        metrics["hanger_friction_model"].setdefault("instant_switch_nrmse", {})[name] = {
            s_: nrmse(refs[name][s_].to_numpy(), instant[s_]) for s_ in ("front_longitudinal", "rear_longitudinal")}
        fr = base.copy()
        for s_ in HANGER_SIGNALS:
            fr[s_] = hf[s_]
        frames["epls_variable+friction"] = fr
        metrics["cost_s_per_s"].setdefault("epls_variable+friction", {})[name] = \
            metrics["cost_s_per_s"]["epls_variable"][name]
        x = refs[name]["seat_deflection"].to_numpy()
        metrics["records"][name]["epls_variable+friction"] = {
            s_: (all_metrics(refs[name][s_].to_numpy(), fr[s_].to_numpy(), x) if s_ == "seat_force"
                 else {"nrmse": nrmse(refs[name][s_].to_numpy(), fr[s_].to_numpy())}) for s_ in SIGNALS}
        frames_all[name] = frames
        loops_figure(frames, name, out)
        hangers_figure(frames, name, out)
        cols = {"time": sig.time, "seat_deflection": sig.displacement}
        for kind, df in frames.items():
            for s in SIGNALS:
                cols[f"{kind}_{s}"] = df[s].to_numpy()
        out.write_csv(pd.DataFrame(cols), f"curves_{name}.csv")
    split_figure(refs["random"], frames_all["random"], out)

    # chassis free on its own mass: the leaf stack in a dynamic solve as the reference
    sig = sigs["random"]
    ref_free, ref_free_cost, origin["random_free"] = get_free_reference(sig, spec, out, args.rerun_reference)
    metrics["reference"]["cost_s_per_s"]["random_free"] = ref_free_cost
    frames_free = {"reference": ref_free}
    free = {}
    for kind, law in laws.items():
        df, info = simulate_suspension(spec, law, sig.time, sig.displacement, chassis="free", steps_per_sample=5)
        frames_free[kind] = df
        free[kind] = free_metrics(ref_free, df)
        free[kind]["cost_s_per_s"] = info["cost_per_simulated_second"]
    split = frames_free["epls_variable"].copy()
    hf = chassis_attachment_forces(spec.spring.geometry, split["seat_deflection"].to_numpy(),
                                   split["seat_force"].to_numpy(), friction=friction)
    for s_ in HANGER_SIGNALS:
        split[s_] = hf[s_]
    frames_free["epls_variable+friction"] = split
    free["epls_variable+friction"] = dict(free_metrics(ref_free, split),
                                          cost_s_per_s=free["epls_variable"]["cost_s_per_s"])
    free["reference"] = {"static_seat_deflection_mm": float(ref_free["seat_deflection"].iloc[0] * 1e3),
                         "chassis_z_range_mm": float(np.ptp(ref_free["chassis_z"]) * 1e3),
                         "chassis_acc_rms": float(np.std(ref_free["chassis_acceleration"])),
                         "cost_s_per_s": ref_free_cost}
    chassis_free_figure(frames_free, sig, spec, out)
    metrics["chassis_free"] = free

    # targets
    rnd = metrics["records"]["random"]
    epls_kinds = ("epls", "epls_variable", "epls_variable+friction")
    worst_epls = {k: max(rnd[k][s]["nrmse"] for s in ("front_vertical", "rear_vertical")) for k in epls_kinds}
    worst_epls_long = {k: max(rnd[k][s]["nrmse"] for s in ("front_longitudinal", "rear_longitudinal"))
                       for k in epls_kinds}
    outer = metrics["records"]["outer"]
    loops = [r for r in EVALUATED if r.startswith("outer")]
    loop_ratio = {k: {r: metrics["records"][r]["linear"]["seat_force"]["nrmse"]
                      / metrics["records"][r][k]["seat_force"]["nrmse"] for r in loops}
                  for k in ("epls", "epls_variable")}
    linear_energy = {r: metrics["records"][r]["linear"]["seat_force"]["energy_error"] for r in loops}
    metrics["targets"] = {
        "epls_vertical_hanger_nrmse_random_max": worst_epls,
        "epls_longitudinal_hanger_nrmse_random_max": worst_epls_long,
        "epls_within_5pct_vertical": {k: v <= TARGET_NRMSE for k, v in worst_epls.items()},
        "epls_within_5pct_all_hanger_forces": {k: max(v, worst_epls_long[k]) <= TARGET_NRMSE
                                               for k, v in worst_epls.items()},
        "linear_over_epls_nrmse_on_outer_loop": loop_ratio,
        "linear_energy_error_outer": linear_energy,
    }
    net_wins = {}
    for net in ("network", "network2"):
        if net not in laws:
            continue
        net_wins[net] = []
        for rec, per in metrics["records"].items():
            for s in SIGNALS:
                best_epls = min(per["epls"][s]["nrmse"], per["epls_variable"][s]["nrmse"])
                if per[net][s]["nrmse"] < best_epls:
                    net_wins[net].append(f"{rec}/{s}")
    metrics["targets"]["network_beats_epls"] = net_wins
    out.write_metrics(metrics)
    out.write_page(page(metrics, spec, params, laws))
    print(f"wrote {out.folder}")
    return 0


def _pct(v):
    return f"{100 * v:.2f} %"


def page(m, spec, params, laws):
    rows = ["| record | connector | seat force | front vertical | rear vertical | front longitudinal | "
            "rear longitudinal | energy error (seat) | cost [s per simulated s] |",
            "|---|---|---|---|---|---|---|---|---|"]
    for rec, per in m["records"].items():
        for kind, mm in per.items():
            rows.append(f"| {rec} | {LABELS[kind]} | " + " | ".join(_pct(mm[s]["nrmse"]) for s in SIGNALS)
                        + f" | {_pct(mm['seat_force']['energy_error'])} | {m['cost_s_per_s'][kind][rec]:.3g} |")
        rows.append(f"| {rec} | {LABELS['reference']} | – | – | – | – | – | – | "
                    f"{m['reference']['cost_s_per_s'][rec]:.3g} |")
    t = m["targets"]
    ev, el = t["epls_vertical_hanger_nrmse_random_max"], t["epls_longitudinal_hanger_nrmse_random_max"]
    ratio = t["linear_over_epls_nrmse_on_outer_loop"]
    mu = m["reference"]["hanger_friction"]
    hfm = m["hanger_friction_model"]
    instant = max(hfm["instant_switch_nrmse"]["random"].values())
    verdict = [
        "- **EPLS hanger forces within 5 % NRMSE on the random record, vertical** (worst of the two "
        f"hangers): fixed length {_pct(ev['epls'])}, continuous length {_pct(ev['epls_variable'])} → "
        + ", ".join(f"{LABELS[k]}: {'met' if v else 'NOT met'}" for k, v in t["epls_within_5pct_vertical"].items())
        + ".",
        f"- **Longitudinal** hanger forces on the random record (worst hanger): fixed {_pct(el['epls'])}, "
        f"continuous {_pct(el['epls_variable'])} with the hanger module's frictionless normals, "
        f"{_pct(el['epls_variable+friction'])} with hanger friction in the split (μ = {mu:g}, stick "
        f"stiffness {hfm['stick_stiffness']:.3g} N/m fitted to the outer loop; an instant switch at "
        f"reversals gives {_pct(instant)}) → "
        + ", ".join(f"{LABELS[k]}: {'within' if v else 'NOT within'} 5 %"
                    for k, v in t["epls_within_5pct_all_hanger_forces"].items()) + ".",
        "- **Linear spring-damper on the loops** (seat-force NRMSE relative to EPLS fixed / "
        "continuous; dissipated-energy error): "
        + "; ".join(f"{r}: {ratio['epls'][r]:.1f}× / {ratio['epls_variable'][r]:.1f}×, energy "
                    f"{_pct(t['linear_energy_error_outer'][r])}" for r in ratio["epls"])
        + ".  Fitted at 0.5 Hz it matches the loop's energy there; the leaf stack's loop does not "
        "change with rate, the damper's does.",
    ]
    for net in ("network", "network2"):
        if net in laws:
            wins = t["network_beats_epls"][net]
            by_record = {}
            for w in wins:
                rec, sig = w.split("/")
                by_record.setdefault(rec, []).append(sig)
            text = "; ".join(f"{rec}: " + ("all signals" if len(v) == len(SIGNALS) else ", ".join(v))
                             for rec, v in by_record.items())
            verdict.append(f"- **{LABELS[net]} vs EPLS:** " + (
                f"beats both EPLS variants on {text} (the outer loops are its training record)." if wins else
                "does not beat EPLS on any record or signal.") + " Random record: seat-force NRMSE "
                + _pct(m["records"]["random"][net]["seat_force"]["nrmse"]) + ".")
            if net == "network2" and "network2_random_nrmse_by_seed" in m:
                spread = m["network2_random_nrmse_by_seed"]
                verdict.append(
                    "  The same network trained with other seeds (each 3 initialisations, best on its own "
                    "validation split; random record unseen): random-record seat-force NRMSE "
                    + ", ".join(f"seed {k}: {_pct(v)}" for k, v in spread.items())
                    + ". Its turning-point memory feeds its own errors back, so whether it drifts on an "
                    "unseen record depends on the training run, not only on the data; EPLS does not drift.")
        else:
            verdict.append(f"- {LABELS[net]}: {m['notes'].get(net, 'not available')}.")
    fr = m["chassis_free"]
    weight = spec.chassis.mass * 9.81
    free_rows = ["| connector | " + " | ".join(FREE_SIGNALS) + " | static seat deflection [mm] | "
                 "cost [s per simulated s] |", "|---" * (len(FREE_SIGNALS) + 3) + "|"]
    for kind, mm in fr.items():
        if kind == "reference":
            continue
        free_rows.append(f"| {LABELS[kind]} | " + " | ".join(_pct(mm[s_]["nrmse"]) for s_ in FREE_SIGNALS)
                         + f" | {mm['static_seat_deflection_mm']:.2f} | {mm['cost_s_per_s']:.3g} |")
    free_rows.append(f"| {LABELS['reference']} | " + " | ".join("–" for _ in FREE_SIGNALS)
                     + f" | {fr['reference']['static_seat_deflection_mm']:.2f} | {fr['reference']['cost_s_per_s']:.3g} |")
    ranges = ", ".join(f"{s_} {fr['epls'][s_]['reference_range'] / 1e3:.2f} kN" for s_ in SIGNALS)
    ev_free = fr["epls_variable+friction"]
    lin = params["linear"]
    fit_rows = "\n".join(f"| {LABELS[k]} | {_pct(v)} |" for k, v in m["outer_fit_nrmse"].items())
    sha = m["reference"]["spring_file_sha1_now"][:10]
    return f"""# Study 05: simplified suspension

{__doc__}

## Results

NRMSE (rms error / reference range) against the leaf-stack counterpart; the hanger columns are
the forces of the spring on the chassis at each hanger.  Cost: wall time per simulated second of
the Exudyn suspension (Python force functions, chassis fixed) on this machine, in one run; the
leaf stack's is its quasi-static solve (runs are cached, so its cost is that of the run that made
the cache: {', '.join(f"{k}: {v}" for k, v in m['reference']['origin'].items())}; spring file
`data/springs/multileaf.json` sha1 {sha}… when this page was written).  The hanger module's
free shape is the assembled spring's (built arc plus the leaves' nip preload,
`exleaf.hanger.nip_preload`).  The row "hanger friction in the split" is the continuous-EPLS run
with its force split by `chassis_attachment_forces(..., friction=HangerFriction(μ, k_s))`
(`exleaf.hanger_friction`: Coulomb friction at each hanger with elastic stick after a
reversal), μ = {mu:g} the spring file's hanger friction and k_s = {hfm['stick_stiffness']:.4g} N/m
fitted to the reference's outer-loop longitudinal forces split from its own seat force (fit
NRMSE {_pct(hfm['outer_fit_nrmse'])}); the random record is not used in the fit.

{chr(10).join(rows)}

Fit to the outer loop (seat force NRMSE on the record the connector was fitted to):

| connector | fit NRMSE |
|---|---|
{fit_rows}

Linear baseline: k = {lin.k:.4g} N/m, c = {lin.c:.4g} N·s/m.

## Verdict

{chr(10).join(verdict)}

## Chassis free on its own mass

The same random record at the axle, the chassis ({spec.chassis.mass:g} kg) riding on the
spring, against the leaf stack in a dynamic solve (`exleaf.exudyn.leafstack_free`:
generalized-alpha, 5 ms steps, the chassis' weight settled first). NRMSE against the leaf
stack (chassis acceleration in m/s², the rest forces):

{chr(10).join(free_rows)}

With the chassis free it follows the axle and the spring force swings little around the
chassis' weight ({weight / 1e3:.1f} kN): the leaf stack's ranges are {ranges}. So an offset that
the fixed-chassis runs hardly show is a large share of these ranges: the rms error of the
continuous-EPLS front vertical hanger force is {ev_free['front_vertical']['rms_error']:.0f} N, rear
{ev_free['rear_vertical']['rms_error']:.0f} N ({100 * ev_free['front_vertical']['rms_error'] / weight:.1f} % and
{100 * ev_free['rear_vertical']['rms_error'] / weight:.1f} % of the weight); the static seat deflections
differ by the EPLS loading envelope's error at the weight (column above). The longitudinal
forces, on a swing of a few kN, are where the friction model's timing shows.

## What the reference is, and what it is not

The reference is the leaf-stack model (`exleaf.exudyn.leafstack.run_rig`) with its seat
clamped to the driven axle and its hangers on the chassis, with the chassis fixed: the
suspension on a rig. That model is quasi-static, so with the axle's motion prescribed the axle
and chassis masses do not enter the hanger forces, and the comparison is exact in arrangement.
With the chassis free the leaf stack is solved dynamically with the chassis as one more
coordinate (heave only, as the simplified suspension's chassis); the leaves' inertia enters,
their weight does not (the connector is massless); its cost is in the table above.

Figures: `loops_outer.png`, `loops_random.png`, `hangers_outer.png`, `hangers_random.png`,
`hanger_split.png`, `chassis_free.png`; data: `curves_*.csv`, `reference_*.csv` (leaf stack;
`reference_random_free.csv` with the chassis free), `params_*.json`,
`metrics.json`.
"""


if __name__ == "__main__":
    raise SystemExit(main())
