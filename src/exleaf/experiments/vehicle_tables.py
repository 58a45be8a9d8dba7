"""Tables of the vehicle rung's page: the springs' static state, the connectors' comparison,
the Masing law against EPLS, the road band check (the leaf-stress tables:
:mod:`exleaf.experiments.vehicle_stress`)."""

from __future__ import annotations

import pandas as pd

from ..descriptions.vehicle import AXLES, tyre_contact_length


def static_table(spec, metrics) -> pd.DataFrame:
    """One row per axle: spring, parameter file, static state, natural frequencies."""
    rows = []
    for axle in AXLES:
        st, mount = metrics["static"][axle], spec.axles[axle].spring
        files = [metrics["parameter_files"].get(f"{mount.stack.name}_{k}", {}) for k in ("epls", "epls_variable")]
        rows.append(
            {
                "axle": axle,
                "spring": mount.stack.name,
                "model": mount.params.model,
                "parameter files": ", ".join(str(f.get("file")) for f in files),
                "= identification": all(f.get("equals_identification") for f in files),
                "k_L [N/mm]": mount.params.k_L / 1e3,
                "load [kN]": st["spring_load"] / 1e3,
                "static deflection [mm]": st["static_deflection"] * 1e3,
                "working range [mm]": "{:.0f}..{:.0f}".format(*(1e3 * v for v in st["working_range"])),
                "bounce [Hz]": st["bounce_hz"],
                "wheel hop [Hz]": st["wheel_hop_hz"],
                "tyre contact [m]": tyre_contact_length(spec, axle),
                "linear k [N/mm]": metrics["fitted"].get(f"linear_{axle}", {}).get("k", float("nan")) / 1e3,
                "linear c [N·s/m]": metrics["fitted"].get(f"linear_{axle}", {}).get("c", float("nan")),
            }
        )
    return pd.DataFrame(rows)


def comparison_table(metrics, connectors, baseline: str = "epls_variable/python") -> pd.DataFrame:
    """One row per road and connector: ride and load metrics, and their change against
    ``baseline`` on the same road."""
    rows = []
    for rname, per in metrics["runs"].items():
        base = per.get(baseline, {})
        for ck in connectors:
            r = per[ck]
            if "failed" in r:
                rows.append({"road": rname, "connector": ck, "a_rms [m/s²]": f"failed: {r['failed']}"})
                continue
            rel = {k: (r[k] / base[k] - 1) * 100 if k in base else float("nan") for k in ("a_w", "del_rear_axle_vertical_max")}
            rows.append(
                {
                    "road": rname,
                    "connector": ck,
                    "a_rms [m/s²]": r["a_rms"],
                    "a_w [m/s²]": r["a_w"],
                    "Δa_w [%]": rel["a_w"],
                    "a_wx [m/s²]": r.get("a_wx", float("nan")),
                    "a_wy [m/s²]": r.get("a_wy", float("nan")),
                    "a_v [m/s²]": r.get("a_v", float("nan")),
                    "max hanger range [kN]": r["hanger_vertical_range_max"] / 1e3,
                    "DEL rear [kN]": r["del_rear_axle_vertical_max"] / 1e3,
                    "ΔDEL rear [%]": rel["del_rear_axle_vertical_max"],
                    "DEL front [kN]": r["del_front_axle_vertical_max"] / 1e3,
                    "lift-off [s]": r["lift_off_s"],
                }
            )
    return pd.DataFrame(rows)


def masing_table(comparison) -> pd.DataFrame:
    """One row per road of :func:`exleaf.experiments.vehicle.masing_vs_epls`: the change [%] from EPLS to the Masing law."""
    labels = {
        "a_w": "a_w",
        "del_rear": "DEL rear",
        "del_front": "DEL front",
        "stress_max_rear": "rear stress max",
        "stress_max_front": "front stress max",
        "damage_rear": "rear damage",
        "damage_front": "front damage",
    }
    return pd.DataFrame(
        [{"road": rname, **{f"Δ{label} [%]": 100 * (v[key][1] / v[key][0] - 1) for key, label in labels.items()}} for rname, v in comparison.items()]
    )


def band_table(check) -> pd.DataFrame:
    """One row per road of :func:`exleaf.experiments.vehicle.band_check`: cut and whole band, and the change [%]."""
    units = {
        "a_w": ("a_w [m/s²]", 1.0),
        "del_rear": ("DEL rear [kN]", 1e-3),
        "del_front": ("DEL front [kN]", 1e-3),
        "stress_max_rear": ("rear stress max [MPa]", 1e-6),
        "stress_max_front": ("front stress max [MPa]", 1e-6),
    }
    rows = []
    for rname, v in check.items():
        row = {"road": rname}
        for key, (label, scale) in units.items():
            cut, whole = v[key]
            row.update({f"{label}: cut": cut * scale, f"{label}: whole": whole * scale, f"{label}: Δ [%]": 100 * (whole / cut - 1)})
        rows.append(row)
    return pd.DataFrame(rows)


__all__ = ["band_table", "comparison_table", "masing_table", "static_table"]
