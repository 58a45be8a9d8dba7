"""Leaf stress of the vehicle rung: the springs' stress points, each run's stress, the limits.

Each axle's spring is rated by :func:`exleaf.geometry.leaf_stress.stress_points` with the vertical
split its hangers carry (the front share of the vehicle file's hanger split,
:attr:`exleaf.geometry.hanger.HangerGeometry.front_share`), at every leaf between the clamp edges and
the hangers, with the stack's assembly (nip) stress.  A run's stress history is read where its
largest compressive seat force gives the largest stress (:meth:`~exleaf.geometry.leaf_stress.StressPoints.history`);
the stress is linear in the seat force, so the largest over all runs follows from the most
compressive seat force of any run.  Beside it: the load stress alone (no nip) and the pinned
seat's split (``b/L``), which the stress of earlier versions used.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..descriptions.vehicle import AXLES
from ..errors import ExleafError
from ..geometry.leaf_stress import PEAK_LIMIT, STATIC_LIMIT, redesign, stress_points, stress_summary

SIDES = ("left", "right")


def spring_stress_points(spec, pinned: bool = False) -> dict:
    """``{axle: StressPoints}`` of each axle's spring with its hangers' split (``pinned``: the
    pinned seat's ``b/L`` instead)."""
    out = {}
    for axle in AXLES:
        mount = spec.axles[axle].spring
        if mount.stack is None:
            raise ExleafError(f"the {axle} spring has no leaf-stack description (spring.beam.stack): no leaf stress")
        share = None if pinned or mount.geometry is None else mount.geometry.front_share
        out[axle] = stress_points(mount.stack, mount.layout, share)
    return out


def static_force(spec, axle: str) -> float:
    """Seat force [N] of one spring of ``axle`` at rest (compression negative)."""
    return -0.5 * spec.axle_load(axle)


def run_stress(df, spec, points) -> dict:
    """Per axle, leaf stress of the run on the side (left, right) with the larger damage.

    ``points``: :func:`spring_stress_points`.  Per axle the summary of
    :func:`exleaf.geometry.leaf_stress.stress_summary` (``static``, ``max``, ``min`` [Pa], ``damage``,
    ``life_h``, ``warnings``) with the nip, at the point where it peaks (``where``: side, ``s``
    [m], leaf), ``max_load_only`` [Pa] (the largest without the nip) and ``peak_force`` [N] (the
    side's most compressive seat force).
    """
    dur = float(df["time"].iloc[-1])
    out = {}
    for axle in AXLES:
        pts = points[axle]
        static = float(pts.at(static_force(spec, axle)).max())
        sides = []
        for side in SIDES:
            F = df[f"{axle}_{side}_force"].to_numpy()
            history, p = pts.history(F)
            summary = stress_summary(history, dur, static)
            summary.update(where=pts.describe(p), max_load_only=float(pts.history(F, assembly=False)[0].max()), peak_force=float(F.min()))
            sides.append(summary)
        out[axle] = max(sides, key=lambda r: (r["damage"], r["max"]))
    return out


def stress_metrics(spec, points, runs, metrics_static) -> dict:
    """Per axle over all runs: static and largest stress [Pa] with the hangers' split, with and
    without the nip, and with the pinned seat's split (load only); where they occur; the runs'
    warnings; the same-rate redesign that meets the limits
    (:func:`exleaf.geometry.leaf_stress.redesign`); and for the present leaves the deflection [m]
    at which a bump stop would keep the peak within its limit (``metrics_static``:
    :func:`exleaf.descriptions.vehicle.static_ride`)."""
    pinned = spring_stress_points(spec, pinned=True)
    out = {}
    for axle in AXLES:
        stack, pts = spec.axles[axle].spring.stack, points[axle]
        done = [v["stress"][axle] for per in runs.values() for v in per.values() if "stress" in v]
        W = static_force(spec, axle)
        F_peak = min([W] + [v["peak_force"] for v in done])
        at_static, at_peak = pts.at(W), pts.at(F_peak)
        static, peak = float(at_static.max()), float(at_peak.max())
        # stress grows with the seat force, the force with the deflection: a bump stop where the
        # loading envelope reaches the force at which the first point reaches the peak limit
        # keeps the present leaves within it
        loaded = pts.per_newton > 0
        limit_force = float(np.min((PEAK_LIMIT - pts.assembly[loaded]) / pts.per_newton[loaded]))
        stop = float(metrics_static[axle]["static_deflection"]) * limit_force / abs(W)
        out[axle] = {
            "spring": stack.name,
            "front_share": pts.front_share,
            "static": static,
            "peak": peak,
            "static_where": pts.describe(int(np.argmax(at_static))),
            "peak_where": pts.describe(int(np.argmax(at_peak))),
            "peak_force": F_peak,
            "static_load_only": float(pts.at(W, assembly=False).max()),
            "peak_load_only": float(pts.at(F_peak, assembly=False).max()),
            "peak_load_only_where": pts.describe(pts.governing(F_peak, assembly=False)),
            "pinned_front_share": pinned[axle].front_share,
            "static_pinned": float(pinned[axle].at(W, assembly=False).max()),
            "peak_pinned": float(pinned[axle].at(F_peak, assembly=False).max()),
            "nip_at_peak": float(pts.assembly[int(np.argmax(at_peak))]),
            "bump_stop_deflection": stop,
            "warnings": sorted(
                {w for v in done for w in v["warnings"]}
                | ({f"static stress {static / 1e6:.0f} MPa > {STATIC_LIMIT / 1e6:.0f} MPa"} if static > STATIC_LIMIT else set())
            ),
            "redesign": redesign(stack, static, peak),
        }
    return out


def stress_profile(spec, points, stress, step: int = 4) -> pd.DataFrame:
    """The main leaf's stress [MPa] from the rear hanger to the front one at the static load and at
    the largest seat force of the runs (``stress``: :func:`stress_metrics`), with and without the
    nip, at every ``step``-th point; ``s`` [mm] from the seat, front positive."""
    rows = []
    for axle in AXLES:
        pts = points[axle]
        W, F = static_force(spec, axle), stress[axle]["peak_force"]
        for side, sign in (("rear", -1.0), ("front", 1.0)):
            idx = pts.main_leaf(side)[::step]
            idx = idx[::-1] if side == "rear" else idx
            for p in idx:
                rows.append(
                    {
                        "axle": axle,
                        "spring": stress[axle]["spring"],
                        "s [mm]": sign * 1e3 * pts.s[p],
                        "static, load only [MPa]": -W * pts.per_newton[p] / 1e6,
                        "static with nip [MPa]": (-W * pts.per_newton[p] + pts.assembly[p]) / 1e6,
                        "peak, load only [MPa]": -F * pts.per_newton[p] / 1e6,
                        "peak with nip [MPa]": (-F * pts.per_newton[p] + pts.assembly[p]) / 1e6,
                    }
                )
    return pd.DataFrame(rows)


def _where(w) -> str:
    return f"{w['side']}, leaf {w['leaf'] + 1}, {1e3 * w['s']:.0f} mm"


def limits_table(stress) -> pd.DataFrame:
    """One row per axle: static and largest stress [MPa] against the limits, with the hangers'
    split with and without the nip, and with the pinned seat's split (load only)."""
    rows = []
    for axle, s in stress.items():
        met = s["static"] <= STATIC_LIMIT and s["peak"] <= PEAK_LIMIT
        rows.append(
            {
                "axle": axle,
                "spring": s["spring"],
                "front share: hangers / pinned": f"{s['front_share']:.4f} / {s['pinned_front_share']:.4f}",
                "static [MPa]: pinned": s["static_pinned"] / 1e6,
                "static [MPa]: hangers' split": s["static_load_only"] / 1e6,
                "static [MPa]: with nip": s["static"] / 1e6,
                "at (side, leaf, from seat)": _where(s["static_where"]),
                "peak [MPa]: pinned": s["peak_pinned"] / 1e6,
                "peak [MPa]: hangers' split": s["peak_load_only"] / 1e6,
                "peak [MPa]: with nip": s["peak"] / 1e6,
                "peak at": _where(s["peak_where"]),
                f"static <= {STATIC_LIMIT / 1e6:.0f}, peak <= {PEAK_LIMIT / 1e6:.0f} MPa (with nip)": "met" if met else "**missed**",
            }
        )
    return pd.DataFrame(rows)


def stress_table(metrics, connector: str = "epls/compiled") -> pd.DataFrame:
    """One row per road: ``connector``'s leaf stresses [MPa] (with the nip), damage and life per axle."""
    rows = []
    for rname, per in metrics["runs"].items():
        r = per.get(connector, {})
        if "stress" not in r:
            continue
        row = {"road": rname}
        for axle in AXLES:
            st = r["stress"][axle]
            row.update(
                {
                    f"{axle} static [MPa]": st["static"] / 1e6,
                    f"{axle} max [MPa]": st["max"] / 1e6,
                    f"{axle} max, no nip [MPa]": st["max_load_only"] / 1e6,
                    f"{axle} damage": st["damage"],
                    f"{axle} life [h]": st["life_h"],
                }
            )
        row["warnings"] = "; ".join(f"{a}: {w}" for a in AXLES for w in r["stress"][a]["warnings"]) or "none"
        rows.append(row)
    return pd.DataFrame(rows)


def redesign_table(stress) -> pd.DataFrame:
    """One row per axle: the spring's stresses over the runs against the limits, and the
    same-rate redesign that meets them (:func:`exleaf.geometry.leaf_stress.redesign`)."""
    rows = []
    for axle, s in stress.items():
        r = s["redesign"]
        rows.append(
            {
                "axle": axle,
                "spring": s["spring"],
                "static [MPa]": s["static"] / 1e6,
                "largest [MPa]": s["peak"] / 1e6,
                "at": _where(s["peak_where"]),
                f"static <= {STATIC_LIMIT / 1e6:.0f}, peak <= {PEAK_LIMIT / 1e6:.0f} MPa": "met" if not s["warnings"] else "**missed**",
                "proposed thickness [mm]": 1e3 * r["thickness"],
                "now [mm]": 1e3 * r["thickness"] / r["ratio"],
                "leaves at present width": r["leaves"],
                "or width at present count [mm]": 1e3 * r["width"],
                "proposal static / peak [MPa]": f"{r['static'] / 1e6:.0f} / {r['peak'] / 1e6:.0f}",
                "peak only: bump stop at [mm]": 1e3 * s["bump_stop_deflection"],
            }
        )
    return pd.DataFrame(rows)


__all__ = ["limits_table", "redesign_table", "run_stress", "spring_stress_points", "static_force", "stress_metrics", "stress_profile", "stress_table"]
