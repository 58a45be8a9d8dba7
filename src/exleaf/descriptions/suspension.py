r"""The simplified suspension as data: spring mount, rigid parts, file loader, hanger split.

Pure numpy (no Exudyn): what a suspension *is* and the physics that needs no multibody solve.
The Exudyn model built from it is :mod:`exleaf.exudyn.suspension`; the vehicle's description
(:mod:`exleaf.descriptions.vehicle`) reuses the spring mount and the rigid parts.

- :func:`load_suspension` reads a data file into a :class:`SuspensionSpec`.
- :func:`connector_law` gives the force law of one connector kind for a spring mount (through
  :mod:`exleaf.laws.registry`).
- :func:`static_deflection` finds where a law carries a static load.
- :func:`chassis_attachment_forces` splits the seat force between the two hangers, and
  :func:`eye_shackle_attachment_forces` between the eye and shackle pins of a spring on those ends.

Frames and signs
----------------
Vehicle frame: ``x`` forward (front hanger at ``+a`` from the seat, rear at ``−b``), ``z`` up;
the spring hangs below the chassis.  Seat deflection ``δ`` and connector force ``F`` follow the
exleaf convention (compression negative).  Hanger outputs are the forces *of the spring on
the chassis* at each hanger: ``vertical`` positive upwards (the loaded spring lifts the
chassis), ``longitudinal`` positive forwards.  The hanger module works in the leaf-stack rig's
frame (the mirror image in ``z``); :func:`chassis_attachment_forces` does the conversion.

Data file (``data/suspension/*.json``), paths relative to the file
------------------------------------------------------------------
::

    {"name": ..., "source": ...,
     "spring": {"params": "../params/x.json",            # EPLS parameters (any layout)
                "params_variable": "../params/y.json",   # optional, for epls_variable
                "params_masing": "../params/z.json",     # optional, for masing (at the hangers' layout)
                "params_fancher": "../params/w.json",    # optional, for fancher (tables at the hangers' layout)
                "params_friction": "../params/v.json",   # optional, for exudyn-friction (at the hangers' layout)
                "linear": {"k": N/m, "c": N*s/m},        # optional baseline
                "network": "path/to/model.json",          # optional trained network
                "hangers": "../hangers/x.json" | {...},    # hanger file or inline
                "beam": {"camber_radius": m, "seat": "clamped", "clamp_half_length": m}
                        | {"stack": "../springs/x.json"},  # geometry from a leaf-stack file
                        # either may add "vertical_share": the front hanger's measured share (clamped seat)
                "hanger_friction": mu | {"mu": mu, "stick_stiffness": N/m},  # optional, for the split
                "ends": "../hangers/eye_shackle_x.json" | {...}},  # optional: eye-and-shackle ends
                        # instead of the hangers (exleaf.geometry.shackle); the hangers' block stays
                        # for what the leaves need (their stresses), the ends set the loaded length
                        # and where the spring's forces enter the chassis
     "axle": {"mass": kg, "inertia": [Ixx, Iyy, Izz]},
     "chassis": {"mass": kg, "inertia": [Ixx, Iyy, Izz]}}
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..errors import ExleafError
from ..geometry.hanger import HangerGeometry
from ..geometry.hanger_files import geometry_from_dict, hangers_from_value, stack_from_beam
from ..geometry.hanger_friction import HangerFriction
from ..geometry.shackle import EyeShackleGeometry, eye_shackle_from_dict, load_eye_shackle
from ..laws.base import is_force_law
from ..laws.fancher import MODEL as FANCHER_MODEL
from ..laws.fancher import FancherParams
from ..laws.friction import MODEL as FRICTION_MODEL
from ..laws.friction import FrictionParams
from ..laws.masing import MODEL as MASING_MODEL
from ..laws.masing import MasingParams
from ..laws.registry import load_law, make_law
from ..params import EPLSParams, LinearParams, load_params
from ..validate import check_keys, number, read_json_object

GRAVITY = 9.81
CONNECTOR_KINDS = ("epls", "epls_variable", "linear", "network", "masing", "fancher", "exudyn-friction")


@dataclass(frozen=True)
class RigidPart:
    """Mass [kg] and principal inertias ``(Ixx, Iyy, Izz)`` [kg·m²] of a rigid body."""

    mass: float
    inertia: tuple

    def __post_init__(self):
        object.__setattr__(self, "mass", number("mass", self.mass, positive=True))
        inertia = tuple(number("inertia", v, positive=True) for v in self.inertia)
        if len(inertia) != 3:
            raise ExleafError("inertia needs three principal values [Ixx, Iyy, Izz] kg*m^2")
        object.__setattr__(self, "inertia", inertia)

    @classmethod
    def from_dict(cls, d, where: str) -> "RigidPart":
        check_keys(d, {"mass", "inertia"}, where)
        if "mass" not in d or "inertia" not in d:
            raise ExleafError(f"{where} needs 'mass' [kg] and 'inertia' [Ixx, Iyy, Izz]")
        return cls(d["mass"], tuple(d["inertia"]))


@dataclass(frozen=True)
class SpringMount:
    """One leaf spring on its pair of hangers, with the force laws a user may put in it.

    Attributes
    ----------
    params : EPLSParams
        EPLS parameters (at any layout; carried to the hangers' layout by Eq. 3.8).
    geometry : HangerGeometry
        Hangers, free camber and seat model.
    linear : LinearParams or None
        Linear spring-damper baseline at the hangers' layout.
    network : Path or None
        A trained network model file.
    hanger_friction : HangerFriction or None
        Friction between the spring's ends and the hangers, used when splitting the connector
        force (:func:`chassis_attachment_forces`); ``None``: frictionless normals.  A number
        ``μ`` or a dict (:meth:`HangerFriction.from_value`) is accepted.
    stack : exleaf.geometry.stack.SpringStack or None
        The leaf-stack description when the geometry comes from one (``beam.stack``): its
        leaves give the leaf stresses (:mod:`exleaf.geometry.leaf_stress`).
    params_variable : EPLSParams or None
        EPLS parameters of the continuous loaded length (``spring.params_variable``: identified
        on ``ξ = s(x)·x``); ``None``: the connector ``epls_variable`` uses ``params``.
    masing : MasingParams or None
        The Masing law of the connector ``masing`` (``spring.params_masing``:
        :mod:`exleaf.laws.masing`, its band at the hangers' layout); ``None``: no such connector.
    fancher : FancherParams or None
        The tabulated exponential law of the connector ``fancher`` (``spring.params_fancher``:
        :mod:`exleaf.laws.fancher`, tables measured at the hangers' layout); ``None``: no such
        connector.
    friction : FrictionParams or None
        Exudyn's native friction spring for the connector ``exudyn-friction``
        (``spring.params_friction``: :mod:`exleaf.laws.friction`, identified at the hangers'
        layout); ``None``: no such connector.
    ends : EyeShackleGeometry or None
        Eye-and-shackle ends (``spring.ends``) instead of the hangers: then the EPLS laws hold
        at the ends' layout, ``epls_variable`` follows the shackle's loaded length and the
        chassis forces are the pins' (:func:`eye_shackle_attachment_forces`); ``None``: the
        hangers.
    """

    params: EPLSParams
    geometry: HangerGeometry
    linear: LinearParams | None = None
    network: Path | None = None
    hanger_friction: HangerFriction | None = None
    stack: object = None
    params_variable: EPLSParams | None = None
    masing: MasingParams | None = None
    fancher: FancherParams | None = None
    friction: FrictionParams | None = None
    ends: EyeShackleGeometry | None = None

    def __post_init__(self):
        object.__setattr__(self, "hanger_friction", HangerFriction.from_value(self.hanger_friction))
        if self.ends is not None and not isinstance(self.ends, EyeShackleGeometry):
            raise ExleafError("spring ends must be an EyeShackleGeometry (or None: the hangers)")

    @property
    def layout(self):
        """Unloaded spans [m] of the spring's ends: the eyes' with eye-and-shackle ends, else the hangers'."""
        return self.geometry.layout if self.ends is None else self.ends.layout

    @property
    def end_kind(self) -> str:
        """``"hangers"`` or ``"eye_shackle"``."""
        return "hangers" if self.ends is None else "eye_shackle"


def spring_mount_from_dict(d: dict, base: Path) -> SpringMount:
    """Build a :class:`SpringMount` from the ``spring`` block of a data file.

    Relative paths are resolved against ``base`` (the data file's folder).
    """
    check_keys(
        d,
        {
            "params",
            "params_variable",
            "params_masing",
            "params_fancher",
            "params_friction",
            "linear",
            "network",
            "hangers",
            "beam",
            "hanger_friction",
            "ends",
            "note",
        },
        "spring",
    )
    for key in ("params", "hangers", "beam"):
        if key not in d:
            raise ExleafError(f"spring block needs '{key}'")
    params = load_params(base / d["params"])
    if not isinstance(params, EPLSParams):
        raise ExleafError("spring.params must be an EPLS parameter file")
    hangers = hangers_from_value(d["hangers"], base)
    geometry = geometry_from_dict(d["beam"], hangers, base)
    stack = stack_from_beam(d["beam"], base)
    ends = _ends(d["ends"], base) if "ends" in d else None
    params = params.with_layout(hangers.layout if ends is None else ends.layout)
    variable = None
    if "params_variable" in d:
        variable = load_params(base / d["params_variable"])
        if not isinstance(variable, EPLSParams):
            raise ExleafError("spring.params_variable must be an EPLS parameter file")
        variable = variable.with_layout(hangers.layout if ends is None else ends.layout)
    masing = _masing_params(base / d["params_masing"], hangers.layout) if "params_masing" in d else None
    linear = None
    if "linear" in d:
        check_keys(d["linear"], {"k", "c", "source"}, "spring.linear")
        linear = LinearParams(k=d["linear"]["k"], c=d["linear"].get("c", 0.0), layout=hangers.layout, source=d["linear"].get("source", "data file"))
    network = base / d["network"] if "network" in d else None
    fancher = _fancher_params(base / d["params_fancher"]) if "params_fancher" in d else None
    friction = _friction_params(base / d["params_friction"]) if "params_friction" in d else None
    return SpringMount(params, geometry, linear, network, d.get("hanger_friction"), stack, variable, masing, fancher, friction, ends)


def _ends(value, base: Path) -> EyeShackleGeometry:
    """``spring.ends``: an eye-and-shackle file (relative to ``base``) or its inline object."""
    if isinstance(value, str):
        return load_eye_shackle(base / value)
    if isinstance(value, dict):
        return eye_shackle_from_dict(value, name="ends")
    raise ExleafError("spring.ends must be an eye-and-shackle file name or object")


def _friction_params(path: Path) -> FrictionParams:
    """The Exudyn friction parameter file ``spring.params_friction`` (no layout law: it holds at the
    hangers' layout)."""
    d = read_json_object(path, "Exudyn friction parameter file")
    if d.get("model") != FRICTION_MODEL:
        raise ExleafError(
            f"spring.params_friction must be an Exudyn friction parameter file (model {FRICTION_MODEL!r}), {path} holds {d.get('model')!r}"
        )
    return FrictionParams.from_dict(d)


def _fancher_params(path: Path) -> FancherParams:
    """The Fancher parameter file ``spring.params_fancher`` (its tables hold at the hangers'
    layout: a table has no layout law to carry it elsewhere)."""
    d = read_json_object(path, "Fancher parameter file")
    if d.get("model") != FANCHER_MODEL:
        raise ExleafError(f"spring.params_fancher must be a Fancher parameter file (model 'fancher'), {path} holds {d.get('model')!r}")
    return FancherParams.from_dict(d)


def _masing_params(path: Path, layout) -> MasingParams:
    """The Masing parameter file ``spring.params_masing``; its band must be at ``layout`` (a
    reversal curve has no layout law to carry it elsewhere)."""
    d = read_json_object(path, "Masing parameter file")
    if d.get("model") != MASING_MODEL:
        raise ExleafError(f"spring.params_masing must be a Masing parameter file (model 'masing'), {path} holds {d.get('model')!r}")
    p = MasingParams.from_dict(d)
    if not np.allclose((p.band.layout.a, p.band.layout.b), (layout.a, layout.b), rtol=1e-9, atol=0.0):
        raise ExleafError(
            f"spring.params_masing: the band of {path} is at layout a, b = {p.band.layout.a:g}, "
            f"{p.band.layout.b:g} m, the hangers at {layout.a:g}, {layout.b:g} m; a Masing law "
            "cannot be carried to another layout"
        )
    return p


@dataclass(frozen=True)
class SuspensionSpec:
    """A simplified suspension as its data file describes it."""

    name: str
    source: str
    spring: SpringMount
    axle: RigidPart
    chassis: RigidPart


def load_suspension(path) -> SuspensionSpec:
    """Read a suspension data file (``data/suspension/*.json``; see the module notes)."""
    path = Path(path)
    d = read_json_object(path, "suspension file")
    check_keys(d, {"name", "source", "spring", "axle", "chassis", "note"}, str(path))
    if not str(d.get("source", "")).strip():
        raise ExleafError(f"{path}: a suspension file needs a non-empty 'source'")
    for key in ("spring", "axle", "chassis"):
        if key not in d:
            raise ExleafError(f"{path}: missing '{key}'")
    return SuspensionSpec(
        str(d.get("name", path.stem)),
        d["source"],
        spring_mount_from_dict(d["spring"], path.parent),
        RigidPart.from_dict(d["axle"], "axle"),
        RigidPart.from_dict(d["chassis"], "chassis"),
    )


def connector_law(mount: SpringMount, kind: str, params=None):
    """The force law of one connector kind for a spring mount.

    Parameters
    ----------
    mount : SpringMount
    kind : {"epls", "epls_variable", "linear", "network", "masing", "fancher", "exudyn-friction"}
        ``epls``: EPLS at the hangers' free layout (fixed loaded length); ``epls_variable``:
        EPLS whose loaded length follows the hanger contacts (:class:`EPLSVariable`);
        ``linear``: the linear spring-damper; ``network``: the trained network file;
        ``masing``: the Masing law of ``spring.params_masing``; ``fancher``: the tabulated
        exponential law of ``spring.params_fancher``; ``exudyn-friction``: Exudyn's native friction
        spring of ``spring.params_friction`` (with ``compiled=True`` the connector is Exudyn's own).
    params : EPLSParams, LinearParams, MasingParams, FancherParams, FrictionParams or force law, optional
        Override the data file's parameters (e.g. freshly identified ones); a force law is
        used as it is.
    """
    if params is not None and is_force_law(params):
        return params
    if kind not in CONNECTOR_KINDS:
        raise ExleafError(f"unknown connector kind {kind!r}; known: {', '.join(CONNECTOR_KINDS)}")
    if kind in ("epls", "epls_variable"):
        own = mount.params_variable if kind == "epls_variable" and mount.params_variable is not None else mount.params
        p = own if params is None else params
        if not isinstance(p, EPLSParams):
            raise ExleafError(f"connector {kind!r} needs EPLS parameters")
        # the mount's hangers, not the parameter file's own, set the loaded length
        p = replace(p.with_layout(mount.layout), continuous_length=None)
        return make_law(p, (mount.geometry if mount.ends is None else mount.ends) if kind == "epls_variable" else None)
    if kind == "linear":
        p = mount.linear if params is None else params
        if not isinstance(p, LinearParams):
            raise ExleafError("connector 'linear' needs linear parameters (spring.linear in the data file)")
        return make_law(p)
    if kind == "masing":
        p = mount.masing if params is None else params
        if not isinstance(p, MasingParams):
            raise ExleafError("connector 'masing' needs Masing parameters (spring.params_masing in the data file)")
        return make_law(p)
    if kind == "fancher":
        p = mount.fancher if params is None else params
        if not isinstance(p, FancherParams):
            raise ExleafError("connector 'fancher' needs Fancher parameters (spring.params_fancher in the data file)")
        return make_law(p)
    if kind == "exudyn-friction":
        p = mount.friction if params is None else params
        if not isinstance(p, FrictionParams):
            raise ExleafError("connector 'exudyn-friction' needs Exudyn friction parameters (spring.params_friction in the data file)")
        return make_law(p)
    if mount.network is None:
        raise ExleafError("connector 'network' needs spring.network (a trained model file)")
    return load_law(mount.network)


def static_deflection(law, force: float, x_max: float = -0.3) -> float:
    """Deflection [m] at which ``law``, loaded from rest along a ramp, first carries ``force`` [N].

    The law's loading curve is sampled on one slow monotone ramp from 0 to ``x_max`` (so slow
    that rate-dependent laws, a damper or a velocity network, add nothing), the first crossing
    is bracketed there and refined by bisection.  A law whose geometry holds over a limited
    range (``valid_range``, an eye and shackle up to where the spring is flat) is ramped to that
    range's end at most.
    """
    force = float(force)
    if force == 0.0:
        return 0.0
    valid = getattr(law, "valid_range", None)
    if valid is not None:
        x_max = max(float(x_max), float(valid[0]))

    def curve(x_end, n):
        ramp = np.linspace(0.0, x_end, n)
        return ramp, law.simulate(ramp, np.linspace(0.0, 1e9, n))

    xs, Fs = curve(float(x_max), 301)
    hit = np.flatnonzero((Fs[1:] - force) * (Fs[:-1] - force) <= 0)
    if hit.size == 0:
        raise ExleafError(f"the spring cannot carry {force:.6g} N within {x_max} m of deflection (its loading curve reaches {Fs.min():.6g} N)")
    lo, hi = xs[hit[0]], xs[hit[0] + 1]
    f_lo = Fs[hit[0]]
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        f_mid = curve(mid, 301)[1][-1]
        if (f_mid - force) * (f_lo - force) <= 0:
            hi = mid
        else:
            lo, f_lo = mid, f_mid
    return 0.5 * (lo + hi)


def chassis_attachment_forces(geometry: HangerGeometry, delta, force, friction=None) -> dict:
    """Forces of the spring on the chassis at the two hangers (vehicle frame, see module notes).

    Parameters
    ----------
    geometry : HangerGeometry
    delta : array_like
        Seat deflection [m] (compression negative).
    force : array_like
        Connector force [N] (compression negative).
    friction : HangerFriction, float or None
        Friction between spring ends and hangers (:mod:`exleaf.geometry.hanger_friction`; a number is
        ``μ`` with an instant switch at reversals); ``None`` or 0: the hanger module's
        frictionless contact normals.  With friction each hanger force leans from its contact
        normal by up to the friction angle ``atan(μ)``, against the spring end's slip: as the
        spring is compressed and flattens its ends slide outwards, so the force on the spring
        turns inwards (towards the seat) and the force on the chassis outwards; on release the
        other way, after the stick that the friction model's stick stiffness gives.  The split
        is solved again with the leaning directions, so the vertical forces still sum to the
        seat force.  The normal forces that set each hanger's friction capacity are those of
        the frictionless split.

    Returns
    -------
    dict of ndarray
        ``front_vertical``, ``front_longitudinal``, ``rear_vertical``, ``rear_longitudinal``
        [N] (vertical positive up, longitudinal positive forward), ``seat_longitudinal`` [N]
        (the net longitudinal force the guide carries, on the chassis), ``loaded_length`` [m],
        ``front_angle``, ``rear_angle`` [rad] (inclination of each hanger force from the
        vertical, positive when it leans towards the seat).
    """
    d = np.asarray(delta, dtype=float)
    F = np.asarray(force, dtype=float)
    st = geometry.state(d)
    fr = HangerFriction.from_value(friction, "hanger friction")
    if fr is None:
        hf = geometry.hanger_forces(d, F)
    else:
        if d.ndim != 1:
            raise ExleafError("hanger friction needs a deflection history (1-D, in time order)")
        normal = geometry.hanger_forces(d, F)
        hf = geometry.hanger_forces(d, F, lean=fr.lean(d, normal["N_front"]), lean_rear=fr.lean(d, normal["N_rear"]))
    (fx, fz), (rx, rz) = hf["front"], hf["rear"]
    seat_x = hf["seat_x"]
    # rig frame -> vehicle frame (mirror z), then the reaction: the spring's force on the chassis
    zero = 0.0 * d
    return {
        "front_vertical": np.asarray(fz, dtype=float) + zero,
        "front_longitudinal": -np.asarray(fx, dtype=float) + zero,
        "rear_vertical": np.asarray(rz, dtype=float) + zero,
        "rear_longitudinal": -np.asarray(rx, dtype=float) + zero,
        "seat_longitudinal": np.asarray(seat_x, dtype=float) + zero,
        "loaded_length": np.asarray(st.L, dtype=float),
        "front_angle": np.arctan2(fx, fz) + zero,
        "rear_angle": np.arctan2(-np.asarray(rx), rz) + zero,
    }


def eye_shackle_attachment_forces(geometry: EyeShackleGeometry, delta, force) -> dict:
    """Forces of the spring on the chassis at its eye and shackle pins (vehicle frame, see the
    module notes), keyed as :func:`chassis_attachment_forces` keys the hangers'.

    The pins' forces balance the seat force exactly with the seat free to slide and to turn
    (:meth:`~exleaf.geometry.shackle.EyeShackleGeometry.pin_forces`); their reactions on the
    chassis, mirrored from the geometry's frame (``z`` down towards the chassis) to the
    vehicle's.  The fixed eye's pin is the ``front_*`` or ``rear_*`` end the shackle is not on.

    Parameters
    ----------
    geometry : EyeShackleGeometry
    delta, force : array_like
        Seat deflection [m] and connector force [N] (compression negative).

    Returns
    -------
    dict of ndarray
        ``front_vertical``, ``front_longitudinal``, ``rear_vertical``, ``rear_longitudinal``
        [N] (vertical positive up, longitudinal positive forward), ``seat_longitudinal`` [N]
        (zero: the seat slides free), ``loaded_length`` [m], ``front_angle``, ``rear_angle``
        [rad] (inclination of each pin force from the vertical, measured as
        :func:`chassis_attachment_forces` measures the hangers'), ``shackle_angle`` [rad] (the
        link's, from the vertical).
    """
    d = np.asarray(delta, dtype=float)
    F = np.broadcast_to(np.asarray(force, dtype=float), d.shape)
    pins = geometry.pin_forces(d, F)
    ends = {"eye": "front" if geometry.shackle.end == "rear" else "rear", "shackle": geometry.shackle.end}
    out = {"seat_longitudinal": 0.0 * d, "loaded_length": np.asarray(geometry.loaded_length(d), dtype=float), "shackle_angle": pins["angle"]}
    for pin, end in ends.items():
        fx, fz = pins[f"{pin}_x"], pins[f"{pin}_z"]
        sign = 1.0 if end == "front" else -1.0
        out[f"{end}_vertical"] = np.asarray(fz, dtype=float)
        out[f"{end}_longitudinal"] = -np.asarray(fx, dtype=float)
        out[f"{end}_angle"] = np.arctan2(sign * fx, fz)
    return out
