"""Description of a leaf-spring stack: leaves, clamp, material, contacts, hangers.

A spring is described by a JSON file (``data/springs/<name>.json``, :func:`exleaf.paths.data_dir`) and read into frozen,
validated dataclasses; nothing here imports Exudyn.  The Exudyn model that uses it is
:mod:`exleaf.exudyn.leafstack`.

Geometry conventions (the rig's frame, SI units):

- ``x`` runs along the spring from the rear hanger towards the front hanger, the axle seat at
  ``x = 0``; ``y`` points up, away from the hangers.  The seat is pushed down (negative
  displacement and force) to load the spring.
- Leaves are symmetric about the seat; leaf 0 is the main (longest) leaf, lowest in the stack,
  resting on the hangers with its ends; leaves 1, 2, ... lie above it, each shorter or equal.
- In the assembled, unloaded spring all leaf centre lines are concentric circular arcs: the main
  leaf has radius ``camber_radius`` (centre of curvature below the spring) and each leaf above
  lies at a radius larger by half the sum of the two leaves' thicknesses at the seat.
- A leaf's *nip* is the extra free (stress-free) curvature it has beyond that assembled arc
  [1/m].  A positive nip makes a leaf's ends want to curl down onto the leaf below: the centre
  clamp then presses the leaves together, as in a real assembled spring.

Example
-------
>>> spec = load_spring("multileaf")            # doctest: +SKIP
>>> spec.leaves[0].half_length, spec.working_range   # doctest: +SKIP
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

from ..errors import ExleafError
from ..paths import data_dir
from ..validate import number, read_json

CONTACT_KINDS = ("full", "tip")


@dataclass(frozen=True)
class Material:
    """Leaf material.

    Attributes
    ----------
    E : float
        Young's modulus [Pa].
    density : float
        Mass density [kg/m³] (only for the leaves' mass; the rig is quasi-static).
    """

    E: float = 2.06e11
    density: float = 7850.0

    def __post_init__(self):
        object.__setattr__(self, "E", number("material E", self.E, positive=True))
        object.__setattr__(self, "density", number("material density", self.density, positive=True))


@dataclass(frozen=True)
class Leaf:
    """One leaf, symmetric about the seat.

    Attributes
    ----------
    half_length : float
        Arc length from the seat to each tip [m]; a whole number of ``element_length``.
    width : float
        Leaf width [m].
    thickness : float or tuple of (s, t) pairs
        Constant thickness [m], or a profile: pairs of arc length from the seat [m] and
        thickness [m], linearly interpolated (tapered/parabolic leaves).
    nip : float
        Extra free curvature beyond the assembled arc [1/m] (see the module notes).
    contact : {"full", "tip"}
        How this leaf touches the leaf below: ``full`` = contact stations at every node along
        its length; ``tip`` = only at its tip nodes, through a liner that fills the gap there
        (parabolic springs).  Ignored for the main leaf.
    friction : float or None
        Coulomb coefficient of the contact with the leaf below; ``None`` takes the stack's
        ``interleaf.friction``.
    """

    half_length: float
    width: float
    thickness: float | tuple
    nip: float = 0.0
    contact: str = "full"
    friction: float | None = None

    def __post_init__(self):
        object.__setattr__(self, "half_length", number("leaf half_length", self.half_length, positive=True))
        object.__setattr__(self, "width", number("leaf width", self.width, positive=True))
        object.__setattr__(self, "nip", number("leaf nip", self.nip))
        if isinstance(self.thickness, (list, tuple)):
            pts = []
            for p in self.thickness:
                if not isinstance(p, (list, tuple)) or len(p) != 2:
                    raise ExleafError("leaf thickness profile must be a list of [s, t] pairs")
                pts.append((number("profile s", p[0], nonneg=True), number("profile thickness", p[1], positive=True)))
            if len(pts) < 2 or any(b[0] <= a[0] for a, b in zip(pts, pts[1:])):
                raise ExleafError("leaf thickness profile needs >= 2 points with increasing s")
            if pts[0][0] > 0 or pts[-1][0] < self.half_length - 1e-9:
                raise ExleafError("leaf thickness profile must cover 0 .. half_length")
            object.__setattr__(self, "thickness", tuple(pts))
        else:
            object.__setattr__(self, "thickness", number("leaf thickness", self.thickness, positive=True))
        if self.contact not in CONTACT_KINDS:
            raise ExleafError(f"leaf contact must be one of {CONTACT_KINDS}, got {self.contact!r}")
        if self.friction is not None:
            object.__setattr__(self, "friction", number("leaf friction", self.friction, nonneg=True))

    def thickness_at(self, s: float) -> float:
        """Thickness [m] at arc length ``|s|`` from the seat."""
        if not isinstance(self.thickness, tuple):
            return self.thickness
        s = abs(s)
        pts = self.thickness
        for (s0, t0), (s1, t1) in zip(pts, pts[1:]):
            if s <= s1:
                return t0 + (t1 - t0) * (max(s, s0) - s0) / (s1 - s0)
        return pts[-1][1]


@dataclass(frozen=True)
class Clamp:
    """Centre clamp (U-bolts and axle seat).

    Attributes
    ----------
    half_length : float
        Half the clamped length [m]; leaf nodes with ``|s| <= half_length`` move rigidly with
        the seat.  0 means a point load: only the seat node is held (position, not slope).
    """

    half_length: float = 0.05

    def __post_init__(self):
        object.__setattr__(self, "half_length", number("clamp half_length", self.half_length, nonneg=True))


@dataclass(frozen=True)
class ContactLaw:
    """Penalty contact with Coulomb friction (elastic stick, Jenkins element).

    Attributes
    ----------
    friction : float
        Coulomb coefficient [-].
    normal_stiffness : float
        Penalty stiffness per contact station [N/m].
    tangential_stiffness : float
        Stick stiffness per contact station [N/m] (surface and leaf shear compliance).
    """

    friction: float = 0.2
    normal_stiffness: float = 1e9
    tangential_stiffness: float = 1e8

    def __post_init__(self):
        object.__setattr__(self, "friction", number("friction", self.friction, nonneg=True))
        object.__setattr__(self, "normal_stiffness", number("normal_stiffness", self.normal_stiffness, positive=True))
        object.__setattr__(self, "tangential_stiffness", number("tangential_stiffness", self.tangential_stiffness, positive=True))


@dataclass(frozen=True)
class RigHangers:
    """Default hangers of the rig: circular faces (cylinders) under the main leaf's ends.

    Attributes
    ----------
    radius : float
        Face radius [m]; 0 is a knife edge (fixed contact point).
    contact : ContactLaw
        Contact and friction between the main leaf and the hanger faces.
    """

    radius: float = 0.04
    contact: ContactLaw = field(default_factory=lambda: ContactLaw(0.1, 2e9, 1e8))

    def __post_init__(self):
        object.__setattr__(self, "radius", number("hanger radius", self.radius, nonneg=True))
        if not isinstance(self.contact, ContactLaw):
            raise ExleafError("hanger contact must be a ContactLaw")


@dataclass(frozen=True)
class SpringStack:
    """A leaf spring: its leaves, clamp, material, contacts and default hangers.

    Attributes
    ----------
    name : str
    leaves : tuple of Leaf
        Main leaf first, then upwards; each no longer than the one below.
    camber_radius : float
        Radius of the main leaf's centre line in the assembled, unloaded spring [m].
    element_length : float
        Beam element length along the main leaf [m]; also the spacing of contact stations.
    clamp : Clamp
    material : Material
    interleaf : ContactLaw
        Leaf-to-leaf contact (per station).
    hangers : RigHangers
    working_range : tuple of float
        ``(x_min, x_max)`` seat displacement range [m] the rig's signals span (compression
        negative, ``x_min < x_max <= 0``).
    source : str
        Where the numbers come from.
    """

    name: str
    leaves: tuple
    camber_radius: float
    element_length: float = 0.05
    clamp: Clamp = field(default_factory=Clamp)
    material: Material = field(default_factory=Material)
    interleaf: ContactLaw = field(default_factory=ContactLaw)
    hangers: RigHangers = field(default_factory=RigHangers)
    working_range: tuple = (-0.08, -0.01)
    source: str = ""

    def __post_init__(self):
        leaves = tuple(self.leaves)
        if not leaves or not all(isinstance(lf, Leaf) for lf in leaves):
            raise ExleafError("a spring needs at least one leaf")
        object.__setattr__(self, "leaves", leaves)
        object.__setattr__(self, "camber_radius", number("camber_radius", self.camber_radius, positive=True))
        h = number("element_length", self.element_length, positive=True)
        object.__setattr__(self, "element_length", h)
        for i, lf in enumerate(leaves):
            n = lf.half_length / h
            if abs(n - round(n)) > 1e-6 or round(n) < 1:
                raise ExleafError(f"leaf {i} half_length {lf.half_length} m is not a whole number of element_length {h} m")
            if i and lf.half_length > leaves[i - 1].half_length + 1e-12:
                raise ExleafError(f"leaf {i} is longer than the leaf below it")
        if self.clamp.half_length == 0 and len(leaves) > 1:
            raise ExleafError("a point clamp (half_length 0) holds one leaf only")
        c = self.clamp.half_length / h
        if abs(c - round(c)) > 1e-6:
            raise ExleafError(f"clamp half_length must be a whole number of element_length {h} m")
        if round(c) >= round(leaves[-1].half_length / h):
            raise ExleafError("the clamp is as long as the shortest leaf")
        wr = tuple(number("working_range", v) for v in self.working_range)
        if len(wr) != 2 or not wr[0] < wr[1] <= 0:
            raise ExleafError("working_range must be [x_min, x_max] with x_min < x_max <= 0 (m)")
        object.__setattr__(self, "working_range", wr)

    def friction_of(self, i: int) -> float:
        """Friction coefficient between leaf ``i`` and the leaf below (``i >= 1``)."""
        f = self.leaves[i].friction
        return self.interleaf.friction if f is None else f

    def with_interleaf_friction(self, mu: float) -> "SpringStack":
        """The same spring with every leaf-to-leaf friction coefficient set to ``mu``."""
        leaves = tuple(replace(lf, friction=None) for lf in self.leaves)
        return replace(self, leaves=leaves, interleaf=replace(self.interleaf, friction=mu))


def _contact_from(d, default: ContactLaw, what: str) -> ContactLaw:
    if d is None:
        return default
    if not isinstance(d, dict):
        raise ExleafError(f"{what} must be an object")
    unknown = set(d) - {"friction", "normal_stiffness", "tangential_stiffness"}
    if unknown:
        raise ExleafError(f"unknown key(s) in {what}: {', '.join(sorted(unknown))}")
    return replace(default, **d)


def spring_from_dict(d: dict) -> SpringStack:
    """Build a :class:`SpringStack` from a JSON-like dict; unknown keys are refused."""
    if not isinstance(d, dict):
        raise ExleafError("spring file must hold a JSON object")
    allowed = {"name", "source", "leaves", "camber_radius", "element_length", "clamp", "material", "interleaf", "hangers", "working_range", "notes"}
    unknown = set(d) - allowed
    if unknown:
        raise ExleafError(f"unknown key(s) in spring file: {', '.join(sorted(unknown))}")
    for key in ("name", "leaves", "camber_radius"):
        if key not in d:
            raise ExleafError(f"spring file misses {key!r}")
    try:
        leaves = tuple(Leaf(**lf) for lf in d["leaves"])
        clamp = Clamp(**d.get("clamp", {}))
        material = Material(**d.get("material", {}))
        hd = dict(d.get("hangers", {}))
        hangers = RigHangers(
            radius=hd.pop("radius", RigHangers.radius), contact=_contact_from(hd.pop("contact", None), RigHangers().contact, "hangers.contact")
        )
        if hd:
            raise ExleafError(f"unknown key(s) in hangers: {', '.join(sorted(hd))}")
    except TypeError as e:
        raise ExleafError(f"bad spring description: {e}") from None
    kw = {}
    for key in ("element_length", "working_range", "source"):
        if key in d:
            kw[key] = d[key]
    return SpringStack(
        name=str(d["name"]),
        leaves=leaves,
        camber_radius=d["camber_radius"],
        clamp=clamp,
        material=material,
        interleaf=_contact_from(d.get("interleaf"), ContactLaw(), "interleaf"),
        hangers=hangers,
        **kw,
    )


def load_spring(name_or_path) -> SpringStack:
    """Read a spring by name (a file in ``data/springs``) or by path.

    Parameters
    ----------
    name_or_path : str or Path
        ``"multileaf"``, ``"parabolic"`` or a path to a JSON file.

    Returns
    -------
    SpringStack
    """
    folder = data_dir() / "springs"
    p = Path(name_or_path)
    if not p.suffix and not p.exists():
        p = folder / f"{name_or_path}.json"
    if not p.is_file():
        known = sorted(f.stem for f in folder.glob("*.json")) if folder.is_dir() else []
        raise ExleafError(f"spring not found: {name_or_path} (known: {', '.join(known) or 'none'})")
    return spring_from_dict(read_json(p, "spring file"))
