"""Study 06's targets, judged on its committed metrics (the vehicle rung, :mod:`exleaf.experiments.vehicle`).

Each verdict is one line ending in ``met`` or ``**missed**`` (the results front page counts them,
:mod:`exleaf.studykit.report`).  The real-time factors are measured by every run and not committed
(``timings.json``), so they are judged there, not here.
"""

from __future__ import annotations

from ..descriptions.vehicle import AXLES
from ..geometry.leaf_stress import PEAK_LIMIT, STATIC_LIMIT
from .vehicle_baselines import rig_record_lines

#: Largest relative change of a_w and the rear DEL from the shipped step to half of it.
STEP_TOLERANCE = 5e-3
#: Largest relative difference of a compiled connector's metrics from its Python twin's.
COMPILED_TOLERANCE = 1e-4
#: What :func:`compiled_vs_python` (and :func:`exleaf.experiments.vehicle.masing_vs_epls`)
#: compare: key -> getter of one run's metrics.
COMPARED_METRICS = {
    "a_w": lambda r: r["a_w"],
    "del_rear": lambda r: r["del_rear_axle_vertical_max"],
    "del_front": lambda r: r["del_front_axle_vertical_max"],
    **{f"stress_max_{a}": (lambda r, a=a: r["stress"][a]["max"]) for a in AXLES},
    **{f"damage_{a}": (lambda r, a=a: r["stress"][a]["damage"]) for a in AXLES},
}


def compiled_vs_python(per_road: dict, law: str) -> float | None:
    """Largest relative difference of :data:`COMPARED_METRICS` between ``law``'s compiled and
    Python connectors on one road (``metrics["runs"][road]``); None unless both ran."""
    compiled, python = per_road.get(f"{law}/compiled", {}), per_road.get(f"{law}/python", {})
    if "a_w" not in compiled or "a_w" not in python:
        return None
    return max(abs(get(compiled) / get(python) - 1.0) for get in COMPARED_METRICS.values() if get(python) != 0.0)


def _verdict(ok: bool) -> str:
    return "met" if ok else "**missed**"


def vehicle_verdicts(m: dict) -> list[str]:
    """The target lines of study 06's page from its ``metrics.json`` content ``m``."""
    lines = []
    st = m["stress"]
    static = {axle: st[axle]["static"] / 1e6 for axle in st}
    peak = {axle: st[axle]["peak"] / 1e6 for axle in st}

    def without(key):
        parts = [f"{st[a][key] / 1e6:.0f}" for a in st if key in st[a]]
        return f" (without the nip {', '.join(parts)} MPa)" if parts else ""

    lines.append(
        f"static leaf stress at most {STATIC_LIMIT / 1e6:.0f} MPa, the hangers' split with the nip: "
        + ", ".join(f"{a} {v:.0f} MPa" for a, v in static.items())
        + without("static_load_only")
        + f" → {_verdict(max(static.values()) <= STATIC_LIMIT / 1e6)}"
    )
    lines.append(
        f"peak leaf stress over every road and connector at most {PEAK_LIMIT / 1e6:.0f} MPa, the hangers' "
        "split with the nip: "
        + ", ".join(f"{a} {v:.0f} MPa" for a, v in peak.items())
        + without("peak_load_only")
        + f" → {_verdict(max(peak.values()) <= PEAK_LIMIT / 1e6)}"
    )
    files = m["parameter_files"]
    same = sum(bool(v["equals_identification"]) for v in files.values())
    lines.append(
        f"the vehicle's spring files (EPLS fixed and continuous length, Masing, hanger splits) equal the "
        f"identification from the springs' rig records: {same} of {len(files)} → {_verdict(same == len(files))}"
    )
    inside = {axle: s["inside_working_range"] for axle, s in m["static"].items()}
    lines.append(
        "static deflections inside the rig records' working range: "
        + ", ".join(f"{a} {1e3 * s['static_deflection']:.1f} mm" for a, s in m["static"].items())
        + f" → {_verdict(all(inside.values()))}"
    )
    step = m.get("step_check")
    if step:
        moves = {key: abs(step[key][0] - step[key][1]) / abs(step[key][1]) for key in ("a_w", "del_rear_axle_vertical_max")}
        lines.append(
            f"solver step {step['h_s'][0] * 1e3:g} ms against {step['h_s'][1] * 1e3:g} ms within "
            f"{100 * STEP_TOLERANCE:g} %: a_w {100 * moves['a_w']:.2f} %, rear DEL "
            f"{100 * moves['del_rear_axle_vertical_max']:.2f} % → {_verdict(max(moves.values()) <= STEP_TOLERANCE)}"
        )
    lines += rig_record_lines(m.get("rig_records", {}))
    for law, label in (("epls", "EPLS"), ("epls_variable", "continuous-length EPLS"), ("masing", "Masing")):
        diff = max((d for d in (compiled_vs_python(per, law) for per in m["runs"].values()) if d is not None), default=0.0)
        lines.append(
            f"compiled {label} connector gives the Python one's a_w, DELs, peak stresses and damage sums "
            f"within {COMPILED_TOLERANCE:.0e} relative over the roads: {diff:.1e} → "
            f"{_verdict(diff <= COMPILED_TOLERANCE)}"
        )
    return lines


__all__ = ["COMPARED_METRICS", "COMPILED_TOLERANCE", "STEP_TOLERANCE", "compiled_vs_python", "vehicle_verdicts"]
