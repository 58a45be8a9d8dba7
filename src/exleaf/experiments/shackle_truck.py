"""The truck on eye-and-shackle springs against the truck on hangers.

The two vehicle files differ only in the springs' ends (``data/vehicle/truck_4x2.json``: hangers;
``truck_4x2_shackle.json``: a fixed eye at the front end and a rear compression shackle, the eyes
where the hangers touch the unloaded spring, so both loaded lengths start equal).  With the fixed
loaded length the two trucks carry the same law; with the continuous one (``epls_variable``) each
spring follows its ends' loaded length: the hangers' contacts roll inwards as the spring is
compressed (the length falls, the spring stiffens), the shackle swings outboard (the length
grows, the spring softens).

Checks that could fail (:func:`static_check`): the truck's static deflection against a hand
calculation from the shackle's loaded length alone, and the pin forces' balance with the seat
force at rest.  Compared (:func:`compare`): static deflections, the ten undamped modes, and
``a_w`` and pin or hanger force ranges on the ISO roads.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..descriptions.suspension import eye_shackle_attachment_forces, static_deflection
from ..descriptions.vehicle import AXLES, load_vehicle, static_ride, vehicle_laws
from ..errors import ExleafError
from ..geometry.loaded_length import stiffness_ratio
from ..laws import EPLS
from ..paths import data_dir

VEHICLES = {"hangers": "vehicle/truck_4x2.json", "eye_shackle": "vehicle/truck_4x2_shackle.json"}
#: What the page says of the tension shackle's records (how the rig solves them); ``{swing}``:
#: the largest shackle swing of one sample [deg].
TENSION_NOTE = (
    "The tension shackle's records are solved sample by sample (`exleaf.experiments.shackle.record`): on "
    "loading near −38 mm a stiffness of its rig passes through zero, that of the wind-up mode (the chassis "
    "turning about the seat, the spring's ends moving up and down oppositely). The rig's path goes through it "
    "smoothly, but there Newton's method, free in that mode, ran away to a spurious state (the shackle "
    "horizontal, its link compressed): a sample that fails or whose shackle swings by more than {swing:g}° is "
    "solved again with the chassis rotation held for a first solve (the numbers: `data/shackle/README.md`)."
)


@dataclass(frozen=True)
class Config:
    """The comparison's case.

    Attributes
    ----------
    roads : tuple of str
        Drives of :func:`exleaf.experiments.vehicle.roads`.
    connectors : tuple of str
        Vehicle connector kinds (``epls``: fixed loaded length, ``epls_variable``: continuous).
    compiled : bool
        Compiled connectors.
    """

    roads: tuple = ("ISO-A 20 m/s", "ISO-B 20 m/s", "ISO-C 20 m/s")
    connectors: tuple = ("epls", "epls_variable")
    compiled: bool = True


def hand_static_deflection(mount, load: float) -> float:
    """Static deflection [m] of a continuous-length EPLS spring on eye-and-shackle ends under
    ``load`` [N] (> 0, the spring's share of the chassis), by hand: plain EPLS of the mount's
    ``params_variable`` carries the load at ``ξ*`` on its loading curve; the deflection is where
    the shackle's spans give ``s(δ)·δ = ξ*`` (Eq. 3.8 on the geometry's spans, bisection).
    Independent of :class:`~exleaf.laws.epls_variable.EPLSVariable` and of the connector."""
    if mount.ends is None:
        raise ExleafError("hand_static_deflection needs a spring on eye-and-shackle ends")
    p = mount.params_variable if mount.params_variable is not None else mount.params
    xi_star = static_deflection(EPLS(p), -float(load))
    ref = p.layout

    def xi(d):
        a, b = mount.ends.spans(d)
        return stiffness_ratio(a, b, ref) * d

    lo, hi = mount.ends.deflection_range[0], 0.0
    if not xi(lo) < xi_star:
        raise ExleafError("the spring cannot carry the load before it is flat")
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if xi(mid) < xi_star else (lo, mid)
    return 0.5 * (lo + hi)


def static_check(spec, laws) -> dict:
    """Per axle of a truck on eye-and-shackle springs: its static deflection (the truck's start,
    :func:`static_ride`) against :func:`hand_static_deflection`, and at that deflection the pins'
    vertical forces on the chassis, their sum against the spring's load and the longitudinal sum
    (zero for a seat free to slide)."""
    static = static_ride(spec, laws)
    out = {}
    for axle in AXLES:
        mount, load = spec.axles[axle].spring, 0.5 * spec.axle_load(axle)
        d0 = static[axle]["static_deflection"]
        pins = eye_shackle_attachment_forces(mount.ends, np.array([d0]), np.array([-load]))
        vertical = {end: float(pins[f"{end}_vertical"][0]) for end in ("front", "rear")}
        out[axle] = {
            "static_deflection": d0,
            "hand_static_deflection": hand_static_deflection(mount, load),
            "spring_load": load,
            "pin_vertical": vertical,
            "pin_vertical_sum_error": sum(vertical.values()) - load,
            "pin_longitudinal_sum": float(pins["front_longitudinal"][0] + pins["rear_longitudinal"][0]),
            "shackle_angle_deg": float(np.degrees(pins["shackle_angle"][0])),
            "loaded_length": float(pins["loaded_length"][0]),
        }
    return out


def compare(config: Config = Config()) -> dict:
    """``{end kind: {connector: {"static", "modes", "runs": {road: metrics}}}, "static_check"}``.

    ``static``: :func:`static_ride` per axle; ``modes``: the ten undamped modes
    (:func:`exleaf.experiments.vehicle.vehicle_modes`); ``runs``: per road ``a_w`` [m/s²], the
    largest range of the chassis' vertical end loads [N] and the largest spring deflection
    (most compressed) [m]; a failed run is ``{"failed": message}``.
    """
    from ..exudyn.vehicle import simulate_vehicle
    from .vehicle import roads, run_metrics, vehicle_modes

    drives = roads()
    bad = [r for r in config.roads if r not in drives]
    if bad:
        raise ExleafError(f"unknown road(s) {', '.join(bad)}; known: {', '.join(drives)}")
    out = {}
    for ends, path in VEHICLES.items():
        spec = load_vehicle(data_dir() / path)
        out[ends] = {}
        for kind in config.connectors:
            laws = vehicle_laws(spec, kind)
            static = static_ride(spec, laws)
            case = out[ends][kind] = {"static": static, "modes": vehicle_modes(spec, static), "runs": {}}
            if ends == "eye_shackle" and kind == "epls_variable":
                out["static_check"] = static_check(spec, laws)
            for road in config.roads:
                try:
                    df, info = simulate_vehicle(spec, laws, drives[road], compiled=config.compiled)
                except ExleafError as e:
                    case["runs"][road] = {"failed": str(e)}
                    continue
                m = run_metrics(df, info)
                case["runs"][road] = {
                    "a_w": m["a_w"],
                    "end_vertical_range_max": m["hanger_vertical_range_max"],
                    "deflection_min": float(df.filter(like="_deflection").min().min()),
                    "wall_time_s": info["wall_time_s"],
                }
    return out


def _cell(m) -> str:
    return "—" if m is None else f"{100 * m:.2f} %"


def rig_rows(rig: dict, model: str = "elastic-nonlinear", target: float = 0.05) -> list:
    """Markdown table of :func:`exleaf.experiments.shackle.run`'s metrics: NRMSE of the seat force
    and the four pin forces, leaf-stack rig against EPLS, fixed and continuous loaded length."""
    rows = [
        f"| shackle | record | length | seat force | eye x | eye z | shackle x | shackle z | all < {100 * target:g} % |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for key, case in rig.items():
        for what, label in (("identified", "outer loop (fit)"), ("predicted", "random (predicted)")):
            block = case[model][what]
            if block is None:
                rows.append(f"| {key.replace('_', ', ')} | {label} | — | not made (the rig goes over centre, see below) | | | | | |")
                continue
            for length, m in block.items():
                met = "met" if max(m.values()) < target else "**missed**"
                cells = " | ".join(_cell(m[k]) for k in ("force", "eye_x", "eye_z", "shackle_x", "shackle_z"))
                rows.append(f"| {key.replace('_', ', ')} | {label} | {length} | {cells} | {met} |")
    return rows


def truck_rows(truck: dict, roads) -> list:
    """Markdown table of :func:`compare`: static deflections, the vertical modes and ``a_w``."""
    rows = [
        "| ends | connector | static δ front / rear [mm] | pitch and bounce modes [Hz] | axle modes [Hz] | "
        + " | ".join(f"a_w {r} [m/s²]" for r in roads)
        + " |",
        "|---|---|---|---|---|" + "---|" * len(roads),
    ]
    for ends in VEHICLES:
        for kind, case in truck[ends].items():
            st = case["static"]
            body = ", ".join(f"{m['frequency_hz']:.2f}" for m in case["modes"] if m["name"].split(" + ")[0] in ("z", "pitch"))
            axle = ", ".join(f"{m['frequency_hz']:.1f}" for m in case["modes"] if m["name"].startswith("s_"))
            a_w = " | ".join("failed" if "failed" in case["runs"][r] else f"{case['runs'][r]['a_w']:.3f}" for r in roads)
            rows.append(
                f"| {ends} | {kind} | {1e3 * st['front']['static_deflection']:.1f} / {1e3 * st['rear']['static_deflection']:.1f} "
                f"| {body} | {axle} | {a_w} |"
            )
    return rows


def study_section(folder=None, config: Config = Config()) -> dict:
    """Study 03's eye-and-shackle section: ``{"metrics", "page", "curves"}``.

    ``metrics``: ``{"rig": shackle metrics (the records of ``folder``, default
    ``data/shackle``; none is run), "truck": :func:`compare`}``; ``page``: its markdown;
    ``curves``: the rig records and EPLS predictions per shackle (for the pin-force figure).
    """
    from .shackle import Config as RigConfig
    from .shackle import run as rig_run

    folder = data_dir() / "shackle" if folder is None else folder
    curves = {}
    rig = rig_run(RigConfig(run_rig=False), folder=folder, curves=curves)
    for case in rig.values():
        for m in case.values():
            if isinstance(m, dict):
                m.pop("params", None)
    truck = compare(config)
    check = truck["static_check"]
    worst = max(abs(c["static_deflection"] - c["hand_static_deflection"]) for c in check.values())
    tension_pred = rig.get("rear_tension", {}).get("elastic-nonlinear", {}).get("predicted", 0)
    lines = [
        "## Eye-and-shackle ends",
        "",
        "The multi-leaf spring on a fixed eye and a rear shackle (100 mm, 10° from the vertical; `data/shackle`):",
        "EPLS identified on the rig's outer loop, the pin forces from the predicted seat force by the geometry's",
        "statics (`exleaf.experiments.shackle`). NRMSE against the leaf-stack rig (elastic-nonlinear EPLS):",
        "",
        *rig_rows(rig),
    ]
    if tension_pred is None:
        lines += ["", "The tension shackle's random record is missing from `data/shackle` (its README says why)."]
    elif "rear_tension" in rig:
        from ..exudyn.leafstack_run import MAX_SWING_STEP

        lines += ["", TENSION_NOTE.format(swing=MAX_SWING_STEP)]
    lines += [
        "",
        "The truck (`data/vehicle/truck_4x2.json`, hangers) against the same truck on a fixed eye and a rear "
        "compression shackle per spring (`truck_4x2_shackle.json`, the eyes where the hangers touch the unloaded "
        "spring; `exleaf.experiments.shackle_truck`), compiled connectors; `epls`: fixed loaded length (the same "
        "law on either ends), `epls_variable`: the ends' own loaded length:",
        "",
        *truck_rows(truck, config.roads),
        "",
        f"Static check: the shackle truck's static deflections equal the hand calculation from the shackle's spans "
        f"(Eq. 3.8, bisection) within {1e3 * worst:.1g} mm; at rest the pins' vertical forces sum to the spring's "
        "load ("
        + "; ".join(
            f"{a} axle: eye {c['pin_vertical']['front'] / 1e3:.2f} kN, shackle {c['pin_vertical']['rear'] / 1e3:.2f} kN" for a, c in check.items()
        )
        + "). The shackle's loaded length grows as the spring is compressed (the hangers' falls), so with the "
        "continuous length the shackle truck sits lower and rides softer. Its springs keep the hanger rig's EPLS "
        "parameters: the differences are the loaded length's alone. The shackle's inclined force also bends the "
        "spring (on the rig, EPLS of the compression shackle carried to the tension one by its spans misses by "
        "about 20 %, `data/shackle/README.md`), which a span-only law does not carry.",
    ]
    return {"metrics": {"rig": rig, "truck": truck}, "page": "\n".join(lines), "curves": curves}


if __name__ == "__main__":  # python -m exleaf.experiments.shackle_truck [ROAD ...]
    import json
    import sys

    result = compare(Config(roads=tuple(sys.argv[1:])) if len(sys.argv) > 1 else Config())
    print(json.dumps(result, indent=1, default=float))
