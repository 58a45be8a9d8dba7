r"""A truck-like vehicle on four leaf springs as data: axles, tyres, file loader, drives.

Pure numpy (no Exudyn); the Exudyn model built from it is :mod:`exleaf.exudyn.vehicle`.
Frames: ``x`` forward, ``y`` left, ``z`` up; front axle at ``x = 0``, rear axle at ``x = −l``.

Data file (``data/vehicle/*.json``), paths relative to the file
---------------------------------------------------------------
::

    {"name", "source",
     "chassis": {"mass", "inertia": [Ixx, Iyy, Izz], "cg_from_front": m, "cg_height": m},
     "wheelbase": m,
     "seat_point": [x, y, z]  (where ride comfort is read, chassis frame from the CG),
     "axles": {"front" | "rear": {"mass", "inertia", "track": m, "spring_track": m,
                                  "wheel_radius": m,
                                  "tyre": {"stiffness": N/m, "damping": N*s/m,
                                           "lateral_stiffness": N/m, "lateral_damping": N*s/m,
                                           "longitudinal_stiffness": N/m,
                                           "longitudinal_damping": N*s/m}   (horizontal: optional),
                                  "spring_lateral_stiffness": N/m   (per spring, optional),
                                  "spring_roll_stiffness": N*m/rad  (per axle, optional),
                                  "damper": {"damping": N*s/m}   (optional, per side),
                                  "spring": {... as in a suspension file ...}}}}
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..analysis.road import RoadProfile, contact_length, enveloped
from ..errors import ExleafError
from ..validate import check_keys, number, read_json_object
from .suspension import GRAVITY, RigidPart, SpringMount, connector_law, spring_mount_from_dict, static_deflection

AXLES = ("front", "rear")


@dataclass(frozen=True)
class Tyre:
    """A tyre (one per side; twin tyres as one): radial stiffness [N/m] and damping [N·s/m]
    (a force law with lift-off), and its linear horizontal stiffnesses [N/m] and dampings
    [N·s/m] at the contact point, lateral (``y``) and longitudinal (``x``); 0: none."""

    stiffness: float
    damping: float = 0.0
    lateral_stiffness: float = 0.0
    lateral_damping: float = 0.0
    longitudinal_stiffness: float = 0.0
    longitudinal_damping: float = 0.0

    def __post_init__(self):
        for name in ("stiffness", "damping", "lateral_stiffness", "lateral_damping", "longitudinal_stiffness", "longitudinal_damping"):
            value = number(f"tyre {name.replace('_', ' ')}", getattr(self, name), positive=name == "stiffness", nonneg=name != "stiffness")
            object.__setattr__(self, name, value)


@dataclass(frozen=True)
class AxleSpec:
    """One solid axle with its two leaf springs and two tyres.

    ``spring_lateral_stiffness`` [N/m] per spring (0: laterally rigid), in series with the
    tyre's lateral stiffness; ``spring_roll_stiffness`` [N·m/rad] the pair's roll stiffness
    beyond their vertical rates, about the roll centre at the spring seats (the leaves' twist and
    lateral bending); see :mod:`exleaf.descriptions.vehicle_small_angle`.
    """

    body: RigidPart
    track: float
    spring_track: float
    wheel_radius: float
    tyre: Tyre
    spring: SpringMount
    damper: float = 0.0
    spring_lateral_stiffness: float = 0.0
    spring_roll_stiffness: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "damper", number("damper [N*s/m]", self.damper, nonneg=True))
        for name in ("spring_lateral_stiffness", "spring_roll_stiffness"):
            object.__setattr__(self, name, number(name, getattr(self, name), nonneg=True))


@dataclass(frozen=True)
class VehicleSpec:
    """A vehicle as its data file describes it."""

    name: str
    source: str
    chassis: RigidPart
    cg_from_front: float
    cg_height: float
    wheelbase: float
    seat_point: tuple
    axles: dict

    def axle_load(self, axle: str) -> float:
        """Static load of the chassis on one axle [N] (lever rule)."""
        share = self.cg_from_front / self.wheelbase
        return self.chassis.mass * GRAVITY * (share if axle == "rear" else 1.0 - share)


def load_vehicle(path) -> VehicleSpec:
    """Read a vehicle data file (see the module notes)."""
    path = Path(path)
    d = read_json_object(path, "vehicle file")
    check_keys(d, {"name", "source", "chassis", "wheelbase", "seat_point", "axles", "note"}, str(path))
    if not str(d.get("source", "")).strip():
        raise ExleafError(f"{path}: a vehicle file needs a non-empty 'source'")
    for key in ("chassis", "wheelbase", "axles"):
        if key not in d:
            raise ExleafError(f"{path}: missing '{key}'")
    ch = dict(d["chassis"])
    check_keys(ch, {"mass", "inertia", "cg_from_front", "cg_height"}, "chassis")
    for key in ("cg_from_front", "cg_height"):
        if key not in ch:
            raise ExleafError(f"chassis needs '{key}' [m]")
    wheelbase = number("wheelbase", d["wheelbase"], positive=True)
    cg_x = number("chassis.cg_from_front", ch.pop("cg_from_front"), positive=True)
    if cg_x >= wheelbase:
        raise ExleafError("chassis.cg_from_front must lie between the axles")
    cg_z = number("chassis.cg_height", ch.pop("cg_height"), positive=True)
    chassis = RigidPart.from_dict(ch, "chassis")
    if not isinstance(d["axles"], dict) or set(d["axles"]) != set(AXLES):
        raise ExleafError("axles needs exactly 'front' and 'rear'")
    axles = {}
    for name in AXLES:
        a = d["axles"][name]
        where = f"axles.{name}"
        check_keys(
            a,
            {
                "mass",
                "inertia",
                "track",
                "spring_track",
                "wheel_radius",
                "tyre",
                "spring",
                "damper",
                "spring_lateral_stiffness",
                "spring_roll_stiffness",
            },
            where,
        )
        for key in ("track", "spring_track", "wheel_radius", "tyre", "spring"):
            if key not in a:
                raise ExleafError(f"{where} needs '{key}'")
        tyre_keys = ("lateral_stiffness", "lateral_damping", "longitudinal_stiffness", "longitudinal_damping")
        check_keys(a["tyre"], {"stiffness", "damping", *tyre_keys}, f"{where}.tyre")
        axles[name] = AxleSpec(
            RigidPart.from_dict({"mass": a.get("mass"), "inertia": a.get("inertia")}, where),
            number(f"{where}.track", a["track"], positive=True),
            number(f"{where}.spring_track", a["spring_track"], positive=True),
            number(f"{where}.wheel_radius", a["wheel_radius"], positive=True),
            Tyre(a["tyre"].get("stiffness"), a["tyre"].get("damping", 0.0), *(a["tyre"].get(k, 0.0) for k in tyre_keys)),
            spring_mount_from_dict(a["spring"], path.parent),
            a.get("damper", {"damping": 0.0}).get("damping", 0.0) if isinstance(a.get("damper", {}), dict) else a["damper"],
            a.get("spring_lateral_stiffness", 0.0),
            a.get("spring_roll_stiffness", 0.0),
        )
    seat = tuple(number("seat_point", v) for v in d.get("seat_point", [0.0, 0.0, 0.0]))
    if len(seat) != 3:
        raise ExleafError("seat_point needs [x, y, z] [m]")
    return VehicleSpec(str(d.get("name", path.stem)), d["source"], chassis, cg_x, cg_z, wheelbase, seat, axles)


@dataclass(frozen=True)
class Drive:
    """A road run: left and right track profiles and the speed.

    Attributes
    ----------
    left, right : RoadProfile
    speed : float
        Driving speed [m/s].
    duration : float
        Simulated time [s].
    name : str
    tyre_enveloping : bool
        The tyres follow the profile averaged over their contact length
        (:func:`wheel_profiles`); ``False``: point contact.
    """

    left: RoadProfile
    right: RoadProfile
    speed: float
    duration: float
    name: str = "drive"
    tyre_enveloping: bool = True

    def __post_init__(self):
        object.__setattr__(self, "speed", number("speed", self.speed, positive=True))
        object.__setattr__(self, "duration", number("duration", self.duration, positive=True))


def vehicle_laws(spec: VehicleSpec, kind: str, overrides: dict | None = None) -> dict:
    """``{"front": law, "rear": law}`` of one connector kind (see :func:`connector_law`)."""
    overrides = overrides or {}
    return {name: connector_law(spec.axles[name].spring, kind, overrides.get(name)) for name in AXLES}


def static_tyre_deflection(spec: VehicleSpec, axle: str) -> float:
    """Static deflection [m] of one tyre of ``axle``: half the axle's share of the chassis and
    half the axle's own weight on the tyre's stiffness."""
    ax = spec.axles[axle]
    return (0.5 * spec.axle_load(axle) + 0.5 * ax.body.mass * GRAVITY) / ax.tyre.stiffness


def tyre_contact_length(spec: VehicleSpec, axle: str) -> float:
    """Static contact length [m] of the tyres of ``axle`` (:func:`exleaf.analysis.road.contact_length`)."""
    return contact_length(spec.axles[axle].wheel_radius, static_tyre_deflection(spec, axle))


def wheel_profiles(spec: VehicleSpec, drive: Drive) -> dict:
    """``{axle: (left, right)}``: the road profiles each axle's tyres follow, enveloped over
    the axle's static contact length (:func:`exleaf.analysis.road.enveloped`) unless the drive asks
    for point contact."""
    out = {}
    for axle in AXLES:
        pair = (drive.left, drive.right)
        if drive.tyre_enveloping:
            length = tyre_contact_length(spec, axle)
            pair = tuple(enveloped(p, length) for p in pair)
        out[axle] = pair
    return out


def flat_drive(duration: float, speed: float = 10.0) -> Drive:
    """A drive on a flat road (for settling and checks)."""
    flat = RoadProfile(np.array([0.0, 1e5]), np.array([0.0, 0.0]), "flat")
    return Drive(flat, flat, speed, duration, "flat")


def static_ride(spec: VehicleSpec, laws: dict) -> dict:
    """Static state and undamped natural frequencies of each axle.

    Each spring carries half its axle's lever-rule share of the chassis
    (:func:`static_deflection` on its law); its rate is the secant ``k_s = |F|/|δ|`` of the
    loading curve there (``k_L`` for the seed's envelopes).  Per axle, two springs and two
    tyres: body bounce ``f_b = √(k_ride/m_s)/2π`` with the springs and tyres in series,
    ``k_ride = 2k_s·2k_t/(2k_s + 2k_t)`` and ``m_s`` the axle's share of the chassis; wheel
    hop ``f_w = √((2k_s + 2k_t)/m_axle)/2π`` (the chassis held).

    Returns
    -------
    dict
        ``{axle: {"spring_load" [N], "static_deflection" [m], "spring_rate" [N/m],
        "working_range" [m] or None, "inside_working_range", "bounce_hz", "wheel_hop_hz"}}``.
    """
    out = {}
    for name in AXLES:
        ax = spec.axles[name]
        load = 0.5 * spec.axle_load(name)
        delta = static_deflection(laws[name], -load)
        k_s, k_t = load / abs(delta), ax.tyre.stiffness
        k_ride = 2 * k_s * 2 * k_t / (2 * k_s + 2 * k_t)
        stack = ax.spring.stack
        rng = tuple(stack.working_range) if stack is not None else None
        out[name] = {
            "spring_load": load,
            "static_deflection": delta,
            "spring_rate": k_s,
            "working_range": rng,
            "inside_working_range": None if rng is None else bool(rng[0] <= delta <= rng[1]),
            "bounce_hz": float(np.sqrt(k_ride / (spec.axle_load(name) / GRAVITY)) / (2 * np.pi)),
            "wheel_hop_hz": float(np.sqrt((2 * k_s + 2 * k_t) / ax.body.mass) / (2 * np.pi)),
        }
    return out
