"""The reference records (not a rung: what the rungs are validated against): the high-fidelity
leaf-stack rig's datasets and the checks that it behaves like the seed's springs.

No measured data of the seed's springs exist, so the leaf-stack model of each spring on the rig
(:mod:`exleaf.exudyn.leafstack`) stands in for the measurements.  :func:`run` generates every
record of ``data/rig`` (returned, not written) and checks the rig: one leaf against Eq. 3.6,
the loop shapes (two stiffness regimes, wide multi-leaf and narrow parabolic loops), no loop
without friction, rate independence, Eq. 3.8 across layouts, the hanger contact points.

:func:`run` is study 00 (rig data); it took 24 minutes on 2 loaded cores.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..analysis import loop_metrics as lm
from ..analysis.signals import named_signal
from ..exudyn.leafstack_run import run_named, run_rig
from ..geometry.beam import layered_bending_stiffness, solid_bending_stiffness
from ..geometry.loaded_length import beam_stiffness, scale_stiffness, scale_stiffness_clamped_stack
from ..geometry.rig_layouts import load_layouts
from ..geometry.stack import Clamp, ContactLaw, Leaf, RigHangers, SpringStack, load_spring
from ..io import frame_to_csv_text
from ..params import TABLE_3_4
from . import Result


@dataclass(frozen=True)
class Config:
    """The rig-data case.

    Attributes
    ----------
    springs : tuple of str
    normal_signals : tuple of str
        Signals recorded at the normal layout.
    rates : tuple of str
        The outer loop at three rates, a factor 10 apart (the first is the normal one).
    check_fs : float
        Sample rate of the check runs [Hz].
    hanger_radii : tuple of float
        Hanger radii [m] of the contact-point check.
    only_normal : bool
        Only the normal-layout datasets, no checks.
    """

    springs: tuple = ("multileaf", "parabolic")
    normal_signals: tuple = ("outer", "signal1", "random")
    rates: tuple = ("outer", "outer_f3", "outer_f10")
    check_fs: float = 2.0
    hanger_radii: tuple = (0.0, 0.04, 0.15)
    only_normal: bool = False


def dataset(spring: str, layout: str, signal: str):
    """One reference record: ``(file name, DataFrame, info)``; ``info`` is the rig's
    (:func:`exleaf.exudyn.leafstack_run.run_named`) with ``rows`` and the CSV's size ``file_kB``."""
    name = f"{spring}_{layout}_{signal}.csv"
    df, info = run_named(spring, layout, signal, return_info=True)
    size_kB = round(len(frame_to_csv_text(df).encode()) / 1024, 1)
    return name, df, dict(info, rows=len(df), file_kB=size_kB)


def loop_measures(df) -> dict:
    """Shape of a hysteresis loop (:mod:`exleaf.analysis.loop_metrics`): width at mid-stroke,
    secant stiffness, area, branch slopes and their ratios, transition length (SI units)."""
    x, F = df["displacement"].to_numpy(), df["force"].to_numpy()
    width, F_mid = lm.loop_width(x, F)
    slopes = lm.branch_slopes(x, F)
    return {
        "width_mid_N": width,
        "force_mid_N": F_mid,
        "width_relative": width / abs(F_mid),
        "secant_stiffness_N_per_m": lm.secant_stiffness(x, F),
        "loop_area_J": lm.loop_area(x, F),
        **{f"{k}_N_per_m": v for k, v in slopes.items()},
        "solid_to_layered_unload": slopes["solid_unload"] / slopes["layered_unload"],
        "solid_to_layered_load": slopes["solid_load"] / slopes["layered_load"],
        "transition_stroke_fraction": lm.transition_length(x, F),
    }


def check_run(spec, layout, fs: float = 2.0, cycles: float = 2, **kw):
    """The rig on ``cycles`` cycles of the outer loop sampled at ``fs`` [Hz] (a check run)."""
    sig = named_signal("outer", *spec.working_range, fs=fs)
    n = int(round(cycles * 20.0 * fs)) + 1
    return run_rig(spec, layout, sig.time[:n], sig.displacement[:n], **kw)


def clamped_stack_rows(spec, k_knife: dict, layouts: dict, name: str) -> dict:
    """Beam theory of the clamped, graduated stack (layered and solid) carried from normal to
    ``name``, for springs whose leaves touch along their length (see loaded_length)."""
    if any(getattr(lf, "contact", "full") != "full" for lf in spec.leaves[1:]):
        return {}
    c, E = spec.clamp.half_length, spec.material.E
    rows = {}
    for kind, EI in (("layered", layered_bending_stiffness(spec.leaves, E)), ("solid", solid_bending_stiffness(spec.leaves, E))):
        pred = scale_stiffness_clamped_stack(k_knife["normal"], layouts["normal"], layouts[name], EI, c)
        rows[f"clamped_stack_{kind}_from_normal"] = pred
        rows[f"error_clamped_stack_{kind}"] = k_knife[name] / pred - 1
    return rows


def one_leaf_check(layouts: dict = TABLE_3_4) -> dict:
    """One straight leaf, point load, knife edges, no friction vs Eq. 3.6, per layout."""
    lf = Leaf(half_length=0.6, width=0.09, thickness=0.014)
    spec = SpringStack(
        "one leaf", (lf,), camber_radius=1e4, clamp=Clamp(0.0), hangers=RigHangers(0.0, ContactLaw(0.0, 1e10, 1e8)), working_range=(-0.01, -0.001)
    )
    EI = spec.material.E * lf.width * lf.thickness**3 / 12
    out = {}
    t = np.linspace(0, 1, 6)
    for name, lay in layouts.items():
        df = run_rig(spec, lay, t, -0.004 * t)
        k = float(np.polyfit(df["displacement"], df["force"], 1)[0])
        kb = abs(beam_stiffness(lay.a, lay.b, EI))
        out[name] = {"model_N_per_m": k, "eq_3_6_N_per_m": kb, "relative_error": k / kb - 1}
    return out


def rate_difference(ref, faster, factor: float) -> float:
    """Largest force difference at equal phase of a record ``factor`` times faster than ``ref``,
    over the force range of ``ref``."""
    F_on_ref = np.interp(ref["time"] / factor, faster["time"], faster["force"])
    return float(np.max(np.abs(F_on_ref - ref["force"].to_numpy())) / np.ptp(ref["force"]))


def layout_rows(spec, layouts: dict, records: dict, knife: dict) -> dict:
    """Eq. 3.8 from the normal layout against the rig at every layout: on knife edges (``knife``,
    check runs) and on the spring's own hangers (``records``, its outer loops)."""
    k_def = {n: lm.secant_stiffness(d["displacement"], d["force"]) for n, d in records.items()}
    k_knife = {n: lm.secant_stiffness(d["displacement"], d["force"]) for n, d in knife.items()}
    rows = {}
    for n, lay in layouts.items():
        pred_knife = scale_stiffness(k_knife["normal"], layouts["normal"], lay)
        pred_def = scale_stiffness(k_def["normal"], layouts["normal"], lay)
        rows[n] = {
            "a": lay.a,
            "b": lay.b,
            "k_knife_edge": k_knife[n],
            "eq_3_8_from_normal_knife_edge": pred_knife,
            "error_knife_edge": k_knife[n] / pred_knife - 1,
            **clamped_stack_rows(spec, k_knife, layouts, n),
            "k_hanger_R_default": k_def[n],
            "eq_3_8_from_normal_R_default": pred_def,
            "error_R_default": k_def[n] / pred_def - 1,
            "front_contact_x_range_m": [float(records[n]["front_contact_x"].min()), float(records[n]["front_contact_x"].max())],
            "rear_contact_x_range_m": [float(records[n]["rear_contact_x"].min()), float(records[n]["rear_contact_x"].max())],
        }
    return rows


def run(config: Config = Config(), data=None) -> Result:
    """Generate the reference records and check the rig (``data`` is not used).

    Returns
    -------
    Result
        ``tables``: file name -> record (DataFrame) for ``data/rig``; ``metrics``: the checks
        and ``must_show`` (empty with ``only_normal``); ``curves``: ``normal[spring][signal]``,
        ``layouts[spring][layout]``, ``rates[spring][signal]`` (records), ``no_friction`` and
        ``radius[R]`` (check runs), ``layouts_used`` (name -> Layout).
    """
    result = Result()
    infos, metrics = {}, {}
    wall0 = time.perf_counter()

    def record(spring, layout, signal):
        name, df, info = dataset(spring, layout, signal)
        result.tables[name], infos[name] = df, info
        return df

    layouts = load_layouts()
    normal = {s: {g: record(s, "normal", g) for g in config.normal_signals} for s in config.springs}
    result.curves.update(normal=normal, layouts_used=layouts)
    if config.only_normal:
        return result
    lay_recs, rate_recs = {}, {}
    for s in config.springs:
        lay_recs[s] = {n: normal[s]["outer"] if n == "normal" else record(s, n, "outer") for n in layouts}
        rate_recs[s] = {"outer": normal[s]["outer"], **{g: record(s, "normal", g) for g in config.rates[1:]}}

    metrics["runtime_multileaf_outer"] = {
        k: infos["multileaf_normal_outer.csv"][k]
        for k in ("leaves", "elements", "ode2_coordinates", "contact_stations", "load_steps", "solver_steps", "wall_time_s")
    }
    metrics["datasets"] = infos
    metrics["one_leaf_vs_eq_3_6"] = one_leaf_check()
    loops = {s: loop_measures(normal[s]["outer"]) for s in config.springs}
    metrics["outer_loop"] = loops
    metrics["parabolic_width_over_multileaf_width"] = loops["parabolic"]["width_relative"] / loops["multileaf"]["width_relative"]
    ml = load_spring("multileaf")
    d0 = check_run(ml.with_interleaf_friction(0.0), TABLE_3_4["normal"], fs=config.check_fs, friction=0.0)
    metrics["mu0_loop_area_over_dF_dx"] = lm.loop_area(d0["displacement"], d0["force"]) / (np.ptp(d0["force"]) * np.ptp(d0["displacement"]))
    # rates: the faster signals are sampled more densely per cycle (exleaf.analysis.signals.named_signal),
    # so this also checks that the load-step size does not matter; compare at equal phase
    rate_diff = {
        f"{s}_{g}": rate_difference(rate_recs[s]["outer"], rate_recs[s][g], float(g[len("outer_f") :]))
        for s in config.springs
        for g in config.rates[1:]
    }
    # step size (samples per cycle) sensitivity: 2 Hz vs the rig's 5 Hz
    coarse = check_run(ml, TABLE_3_4["normal"], fs=config.check_fs)
    fine = normal["multileaf"]["outer"]
    F_fine_on_coarse = np.interp(coarse["time"], fine["time"], fine["force"])
    rate_diff["multileaf_steps_40_vs_100_per_cycle"] = float(np.max(np.abs(coarse["force"] - F_fine_on_coarse)) / np.ptp(fine["force"]))
    metrics["rate_max_force_difference_over_range"] = rate_diff
    eq38 = {}
    for s in config.springs:
        spec = load_spring(s)
        knife = {n: check_run(spec, lay, fs=config.check_fs, cycles=1, hanger_radius=0.0) for n, lay in layouts.items()}
        eq38[s] = layout_rows(spec, layouts, lay_recs[s], knife)
    metrics["layouts_eq_3_8"] = eq38
    rad = {R: check_run(ml, TABLE_3_4["normal"], fs=config.check_fs, cycles=1, hanger_radius=R) for R in config.hanger_radii}
    metrics["hanger_radius_loaded_length_range_m"] = {
        str(R): [float(d["loaded_length"].min()), float(d["loaded_length"].max())] for R, d in rad.items()
    }
    metrics["study_wall_time_s"] = time.perf_counter() - wall0
    metrics["must_show"] = {
        "one_leaf_within_2pct": all(abs(v["relative_error"]) < 0.02 for v in metrics["one_leaf_vs_eq_3_6"].values()),
        "mu0_area_below_0.5pct": bool(abs(metrics["mu0_loop_area_over_dF_dx"]) < 0.005),
        "multileaf_solid_ge_2x_layered_after_unload_reversal": bool(loops["multileaf"]["solid_to_layered_unload"] >= 2),
        "multileaf_solid_ge_2x_layered_after_load_reversal": bool(loops["multileaf"]["solid_to_layered_load"] >= 2),
        "multileaf_width_ge_10pct": bool(loops["multileaf"]["width_relative"] >= 0.10),
        "parabolic_width_le_third": bool(metrics["parabolic_width_over_multileaf_width"] <= 1 / 3),
        "eq_3_8_within_10pct_knife_edges": all(abs(r["error_knife_edge"]) <= 0.10 for s in config.springs for r in eq38[s].values()),
        "rates_within_1pct": all(v <= 0.01 for k, v in rate_diff.items() if "outer_f" in k),
        "multileaf_outer_under_120s": bool(metrics["runtime_multileaf_outer"]["wall_time_s"] < 120),
    }
    result.metrics.update(metrics)
    result.curves.update(layouts=lay_recs, rates=rate_recs, no_friction=d0, radius=rad)
    return result
