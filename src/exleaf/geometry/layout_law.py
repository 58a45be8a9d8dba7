r"""Layout laws: how a spring's stiffness follows its hanger layout (a model property).

Seed §4 carries k, k_L and k_UL identified at one layout to another by Eq. 3.8, the stiffness
ratio of a uniform beam on a pinned seat (Eq. 3.6, ``k ∝ L/(a²b²)``).  The seed also says that
the clamping assumption and the clamp length have a considerable effect on a multi-leaf
spring's stiffness.  A parameter file names its law as ``"layout_law": {"kind": ...}``:

``eq3.8`` (default, the seed's)
    ``k2/k1`` by Eq. 3.8 on the spans ``a``, ``b``.  Needs only the spacings.
``effective-length``
    Eq. 3.8 on *effective* spans.  Spring-design practice treats the clamped middle of a leaf
    spring as inactive: the effective length is the loaded length less an *ineffective
    length*, the clamp length ``l_c`` (U-bolt spacing, seat plate length) times a factor
    ``f``.  For U-bolts that hold the centre rigidly, machine-design practice takes the clamp
    as a band as wide as the bolt spacing, the whole of it inactive (e.g. the worked
    semi-elliptic spring at https://tutorsglobe.com/question/a-semi-elliptical-laminated-vehicle-spring-to-5284047.aspx):
    ``f = 1``, :data:`RIGID_CLAMP_FACTOR`.  It is also what beam theory gives for a rigid clamp
    (each side a cantilever from the clamp edge) and what the leaf-stack rig clamps (one leaf
    in its clamp follows f = 1 within 0.6 %: tests/integration/test_effective_length_rig.py).  SAE
    HS-788 (*Manual on Design and Application of Leaf Springs*) defines the inactive length as
    well; its text could not be searched.  Half of it comes off each span: ``a_e = a − f·l_c/2``,
    ``b_e = b − f·l_c/2``, and ``k ∝ (a_e + b_e) / (a_e² b_e²)``.  Keys ``clamp_length`` [m]
    (required), ``factor`` (default 1), ``leaf_half_lengths`` and ``taper``.

    A graduated multi-leaf spring (leaves of one thickness, touching along their length)
    stiffens faster than a uniform beam as the hangers move in, because more of its leaves
    reach them.  Given the leaf half lengths [m] (master first), each side is weighted by its
    leaf-graduation factor ``G`` (:func:`exleaf.geometry.loaded_length.leaf_graduation_factor`, the
    textbook ``(3 n_f + 2 n_g)/(3 n)``): the side compliances of Eq. 3.6's pinned beam,
    ``b_e² a_e³`` and ``a_e² b_e³`` (over ``3 EI L_e²``), are divided by ``G(a)`` and ``G(b)``,
    so ``k ∝ L_e² / (b_e² a_e³ / G(a) + a_e² b_e³ / G(b))``, which is Eq. 3.8 on the effective
    spans when ``G(a) = G(b)``.  The factor assumes uniform leaves sliding on each other; it
    does not describe tapered (parabolic) leaves that touch only at their tips.  It is a count:
    on curved hangers the stiffness ratio steps where a rolling contact passes a leaf tip, and
    the compiled continuous-length connector, which needs a smooth ratio, refuses such a law.

    Tapered (parabolic) leaves are given by their drawing, key ``taper``
    (:class:`exleaf.geometry.leaf_taper.LeafTaper`: centre and end thickness, taper start and end) with
    the ``leaf_half_lengths``.  Such leaves touch only at the clamp and the tips of the shorter
    ones, so the side stiffness is the beam theory of those drawn leaves as cantilevers from the
    clamp edge (``c = f·l_c/2``), coupled at the tips (:func:`exleaf.geometry.beam.tip_coupled_stiffness`),
    ``k = k_side(a) + k_side(b)``: a tapered leaf's compliance ``∫ (l − s)² / EI(s) ds`` is not
    a power of its span, so no effective span of Eq. 3.8 carries it.  For one leaf this is the
    clamped-stack integral of that leaf; for a stack drawn as in its spring file it is the
    clamped-stack law, from the drawing's five numbers and the leaf lengths instead of the file.
``clamped-stack``
    Beam theory of the spring's leaf stack (:mod:`exleaf.geometry.stack`): the clamp holds the seat
    level, each side is a cantilever from the clamp edge to its hanger, and the two act in
    parallel, ``k = k_side(a) + k_side(b)``.  Leaves touching along their length bend with the
    layered ``EI(s)`` (:func:`exleaf.geometry.loaded_length.cantilever_compliance`); leaves touching
    only at their tips (a parabolic spring) are solved as coupled cantilevers
    (:func:`exleaf.geometry.beam.tip_coupled_stiffness`).  Key ``stack``: a spring file of
    ``data/springs`` (name or path).
``calibrated``
    The effective-length law with the ineffective length identified from records at two or
    more layouts (:func:`exleaf.fit.layout_calibration.calibrate_layout_law`).  Keys
    ``ineffective_length`` [m], optional ``clamp_length`` [m] (then ``factor`` is reported),
    ``leaf_half_lengths`` (as for ``effective-length``), ``layouts`` (the records' layouts).

Every law gives a relative stiffness ``k(a, b)`` (:meth:`LayoutLaw.stiffness`); only ratios
are used, so its unit does not matter.  Spans that change continuously (curved hangers,
:class:`exleaf.laws.epls_variable.EPLSVariable`) use the same function (:meth:`LayoutLaw.ratio`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from ..errors import ExleafError
from ..paths import data_dir
from ..validate import check_keys, number
from .beam import layered_bending_stiffness, tip_coupled_stiffness
from .hanger import HangerGeometry, Hangers
from .hanger_files import geometry_from_dict, hangers_from_value
from .layout import Layout
from .leaf_taper import DrawnLeaf, LeafTaper, taper_from_dict
from .loaded_length import cantilever_compliance, leaf_graduation_factor, stiffness_ratio, stiffness_ratio_array
from .shackle import EyeShackleGeometry, eye_shackle_from_dict, load_eye_shackle
from .stack import load_spring

LAW_KINDS = ("eq3.8", "effective-length", "clamped-stack", "calibrated")
#: Ineffective length per unit clamp length of a rigid U-bolt clamp: the whole clamp (see the module notes).
RIGID_CLAMP_FACTOR = 1.0
_KEYS = {
    "eq3.8": set(),
    "effective-length": {"clamp_length", "factor", "leaf_half_lengths", "taper"},
    "clamped-stack": {"stack"},
    "calibrated": {"ineffective_length", "clamp_length", "factor", "leaf_half_lengths", "layouts", "source"},
}
#: Spans [m] at which a clamped stack's side stiffness is tabulated for arrays of spans.
_TABLE_POINTS = 65


@dataclass(frozen=True)
class LayoutLaw:
    """How stiffness follows the hanger layout (see the module notes).

    Attributes
    ----------
    kind : str
        One of :data:`LAW_KINDS`.
    clamp_length : float or None
        Clamp length ``l_c`` [m] (``effective-length``; optional for ``calibrated``).
    factor : float or None
        Ineffective length per clamp length (``effective-length``, default 1).
    stack : str or None
        Spring description, a name in ``data/springs`` or a path (``clamped-stack``).
    ineffective_length : float or None
        ``f·l_c`` [m] as identified (``calibrated``).
    layouts : tuple of Layout
        Layouts of the records a ``calibrated`` law was identified from.
    source : str
        How a ``calibrated`` law was identified.
    leaf_half_lengths : tuple of float
        Half lengths [m] of a graduated spring's leaves, master first (``effective-length``,
        ``calibrated``): the sides are weighted by their leaf-graduation factor.
    taper : LeafTaper or None
        Drawing of tapered leaves (``effective-length``, with ``leaf_half_lengths``): the sides
        are the tip-coupled beam theory of the drawn leaves.
    """

    kind: str = "eq3.8"
    clamp_length: float | None = None
    factor: float | None = None
    stack: str | None = None
    ineffective_length: float | None = None
    layouts: tuple = ()
    source: str = ""
    leaf_half_lengths: tuple = ()
    taper: LeafTaper | None = None

    def __post_init__(self):
        if self.kind not in LAW_KINDS:
            raise ExleafError(f"unknown layout law {self.kind!r}; known: {', '.join(LAW_KINDS)}")
        given = (
            {k for k in ("clamp_length", "factor", "stack", "ineffective_length", "taper") if getattr(self, k) is not None}
            | ({"layouts"} if self.layouts else set())
            | ({"source"} if self.source else set())
            | ({"leaf_half_lengths"} if self.leaf_half_lengths else set())
        )
        extra = sorted(given - _KEYS[self.kind])
        if extra:
            raise ExleafError(f"layout law {self.kind!r} takes no {', '.join(extra)}")
        if self.leaf_half_lengths:
            object.__setattr__(self, "leaf_half_lengths", _leaf_half_lengths(self.leaf_half_lengths))
        if self.taper is not None:
            object.__setattr__(self, "taper", taper_from_dict(self.taper))
            if not self.leaf_half_lengths:
                raise ExleafError("layout law taper needs leaf_half_lengths [m] (one per leaf, master first)")
            self.taper.ends(self.leaf_half_lengths)
        for name in ("clamp_length", "ineffective_length"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, number(f"layout law {name} [m]", getattr(self, name), nonneg=True))
        if self.kind == "effective-length":
            if self.clamp_length is None:
                raise ExleafError("layout law 'effective-length' needs clamp_length [m] (the U-bolt clamp's length)")
            f = RIGID_CLAMP_FACTOR if self.factor is None else self.factor
            object.__setattr__(self, "factor", number("layout law factor", f, nonneg=True))
        if self.kind == "clamped-stack" and not self.stack:
            raise ExleafError("layout law 'clamped-stack' needs a stack description: \"stack\": a spring file of data/springs (name or path)")
        if self.kind == "calibrated":
            if self.ineffective_length is None:
                raise ExleafError("layout law 'calibrated' needs ineffective_length [m] (exleaf identify ... --layout-law calibrated finds it)")
            if self.clamp_length:
                object.__setattr__(self, "factor", self.ineffective_length / self.clamp_length)
            object.__setattr__(self, "layouts", tuple(layout_of(v) for v in self.layouts))

    # what the law does ------------------------------------------------------------------------
    @property
    def inactive(self) -> float:
        """Ineffective length [m] taken off the loaded length (0 for Eq. 3.8 and the stack)."""
        if self.kind == "effective-length":
            return self.factor * self.clamp_length
        if self.kind == "calibrated":
            return self.ineffective_length
        return 0.0

    def check(self, layout: Layout) -> None:
        """Refuse a layout the law cannot carry to (one-line :class:`ExleafError`)."""
        for name, span in (("a", layout.a), ("b", layout.b)):
            if self.clamp_length is not None and self.clamp_length / 2.0 >= span:
                raise ExleafError(
                    f"layout law {self.kind!r}: the clamp ({self.clamp_length:g} m long, half of it "
                    f"each side of the seat) is longer than the span {name} = {span:g} m"
                )
            if self.inactive / 2.0 >= span:
                raise ExleafError(
                    f"layout law {self.kind!r}: the ineffective length {self.inactive:g} m leaves no effective span at {name} = {span:g} m"
                )
        if self.kind == "clamped-stack":
            c = self._stack_side.clamp_half_length
            if c >= min(layout.a, layout.b):
                raise ExleafError(
                    f"layout law 'clamped-stack': the clamp of {self.stack} ({2 * c:g} m long) is "
                    f"longer than a span of a = {layout.a:g} m, b = {layout.b:g} m"
                )

    def stiffness(self, a, b):
        """Relative stiffness ``k(a, b)`` for spans [m] (scalars or arrays); only ratios matter."""
        a = np.asarray(a, dtype=float)
        b = np.asarray(b, dtype=float)
        if self.kind == "clamped-stack" or self.taper is not None:
            side = self._stack_side
            return side(a) + side(b)
        a_e, b_e = a - self.inactive / 2.0, b - self.inactive / 2.0
        if np.any(~(a_e > 0)) or np.any(~(b_e > 0)):
            raise ExleafError(f"layout law {self.kind!r}: an effective span became zero or negative")
        if not self.leaf_half_lengths:
            return (a_e + b_e) / (a_e * b_e) ** 2
        g_a = leaf_graduation_factor(a, self.leaf_half_lengths)
        g_b = leaf_graduation_factor(b, self.leaf_half_lengths)
        return (a_e + b_e) ** 2 / (b_e**2 * a_e**3 / g_a + a_e**2 * b_e**3 / g_b)

    def scale(self, layout_from: Layout, layout_to: Layout) -> float:
        """``k(layout_to) / k(layout_from)``: what carries k, k_L and k_UL between layouts."""
        self.check(layout_from)
        self.check(layout_to)
        if self.kind == "eq3.8":
            return stiffness_ratio(layout_to.a, layout_to.b, layout_from)  # Eq. 3.8 exactly as printed
        if self.kind == "clamped-stack" or self.taper is not None:
            side = self._stack_side.exact
            return (side(layout_to.a) + side(layout_to.b)) / (side(layout_from.a) + side(layout_from.b))
        return float(self.stiffness(layout_to.a, layout_to.b) / self.stiffness(layout_from.a, layout_from.b))

    def ratio(self, a, b, layout_ref: Layout):
        """``k(a, b) / k(layout_ref)`` for spans that change continuously (arrays of spans [m])."""
        if self.kind == "eq3.8":
            return stiffness_ratio_array(a, b, layout_ref)
        return self.stiffness(a, b) / self.stiffness(layout_ref.a, layout_ref.b)

    @property
    def label(self) -> str:
        """The law's name with its numbers, e.g. ``effective-length (l_c = 0.1 m, f = 1)``."""
        graduated = f", {len(self.leaf_half_lengths)} graduated leaves" if self.leaf_half_lengths else ""
        if self.taper is not None:
            graduated = f", {len(self.leaf_half_lengths)} leaves {self.taper.label}"
        if self.kind == "effective-length":
            return f"effective-length (l_c = {self.clamp_length:g} m, f = {self.factor:g}{graduated})"
        if self.kind == "calibrated":
            return f"calibrated (ineffective length {self.ineffective_length * 1e3:.1f} mm{graduated})"
        if self.kind == "clamped-stack":
            return f"clamped-stack ({self.stack})"
        return "Eq. 3.8"

    @cached_property
    def _stack_side(self):
        if self.taper is not None:
            return _StackSide.of_leaves(self.taper.leaves(self.leaf_half_lengths), 1.0, self.inactive / 2.0, "the drawn tapered leaves")
        return _StackSide.of(self.stack)

    # file form ------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        d = {"kind": self.kind}
        for name in sorted(_KEYS[self.kind]):
            v = getattr(self, name)
            if name == "factor" and self.kind == "calibrated":
                continue  # derived from ineffective_length / clamp_length
            if name == "layouts":
                v = [{"a": lay.a, "b": lay.b} for lay in v] or None
            if name == "leaf_half_lengths":
                v = list(v) or None
            if name == "taper" and v is not None:
                v = v.to_dict()
            if v not in (None, ""):
                d[name] = v
        return d


def layout_law_from_dict(d) -> LayoutLaw:
    """A :class:`LayoutLaw` from its file form ``{"kind": ..., ...}``; unknown keys refused."""
    if d is None:
        return LayoutLaw()
    if not isinstance(d, dict) or "kind" not in d:
        raise ExleafError('layout_law must be an object {"kind": ...} with kind one of ' + ", ".join(LAW_KINDS))
    kind = d["kind"]
    if kind not in LAW_KINDS:
        raise ExleafError(f"unknown layout law {kind!r}; known: {', '.join(LAW_KINDS)}")
    unknown = sorted(set(d) - {"kind"} - _KEYS[kind])
    if unknown:
        raise ExleafError(f"layout law {kind!r}: unknown key(s) {', '.join(unknown)}")
    args = {k: v for k, v in d.items() if k != "kind"}
    if kind == "calibrated":
        args.pop("factor", None)  # written for the reader; recomputed
        args["layouts"] = tuple(args.get("layouts") or ())
    return LayoutLaw(kind, **args)


def _leaf_half_lengths(v) -> tuple:
    """Leaf half lengths [m], master first and longest (one-line :class:`ExleafError` otherwise)."""
    if not isinstance(v, (list, tuple)) or not v:
        raise ExleafError("layout law leaf_half_lengths must be a list of leaf half lengths [m], master leaf first")
    lengths = tuple(number("layout law leaf half length [m]", h, positive=True) for h in v)
    if max(lengths) > lengths[0]:
        raise ExleafError(f"layout law leaf_half_lengths: the master leaf (first, {lengths[0]:g} m) must be the longest, got {max(lengths):g} m")
    return lengths


def layout_of(v) -> Layout:
    """A :class:`Layout` from a Layout, ``{"a": m, "b": m}`` or ``(a, b)``."""
    if isinstance(v, Layout):
        return v
    if isinstance(v, dict) and set(v) == {"a", "b"}:
        return Layout(v["a"], v["b"])
    if isinstance(v, (list, tuple)) and len(v) == 2:
        return Layout(*v)
    raise ExleafError(f'a layout must be {{"a": m, "b": m}}, got {v!r}')


def _profile_breaks(leaves) -> tuple:
    """Distances [m] from the seat where a stack's layered ``EI(s)`` steps or kinks: the leaf
    ends, the knots of tabulated thickness profiles, a drawn taper's start and end."""
    points = set()
    for lf in leaves:
        points.add(float(lf.half_length))
        if isinstance(lf, DrawnLeaf):
            points.update((lf.taper.taper_start, lf.taper_end))
        elif isinstance(lf.thickness, tuple):
            points.update(float(s) for s, _ in lf.thickness)
    return tuple(sorted(points))


@dataclass(frozen=True)
class _StackSide:
    """One side's stiffness ``k_side(l)`` [N/m] of a clamped leaf stack, exact and tabulated."""

    exact: object
    clamp_half_length: float
    longest: float
    _table: dict = field(default_factory=dict, repr=False, compare=False)

    @classmethod
    def of(cls, stack: str) -> "_StackSide":
        spec = load_spring(stack)
        return cls.of_leaves(spec.leaves, spec.material.E, float(spec.clamp.half_length), stack)

    @classmethod
    def of_leaves(cls, leaves, E: float, c: float, what: str) -> "_StackSide":
        """The side of ``leaves`` (:class:`exleaf.geometry.stack.Leaf` or drawn ones) of modulus ``E`` [Pa]
        clamped over ``c`` [m] each side of the seat; ``what`` names them in messages."""
        leaves = tuple(leaves)
        kinds = {getattr(lf, "contact", "full") for lf in leaves[1:]}
        if kinds == {"tip"}:
            if c <= 0:
                raise ExleafError(f"layout law: tip-coupled leaves of {what} need a clamp length")

            def exact(span):
                return tip_coupled_stiffness(leaves, E, float(span), c)
        elif kinds <= {"full"}:
            EI = layered_bending_stiffness(leaves, E)
            breaks = _profile_breaks(leaves)

            def exact(span):
                return 1.0 / cantilever_compliance(float(span), EI, c, breaks=breaks)
        else:
            raise ExleafError(f"layout law 'clamped-stack': {what} mixes full and tip contact, which is not modelled")
        return cls(exact, c, float(leaves[0].half_length))

    def __call__(self, span):
        """``k_side`` at spans [m] (array): a cubic spline through :data:`_TABLE_POINTS` exact values."""
        span = np.asarray(span, dtype=float)
        if "spline" not in self._table:
            from scipy.interpolate import CubicSpline

            grid = np.linspace(self.clamp_half_length + 0.2 * (self.longest - self.clamp_half_length), self.longest, _TABLE_POINTS)
            self._table["spline"] = CubicSpline(grid, [self.exact(g) for g in grid])
            self._table["range"] = (grid[0], grid[-1])
        lo, hi = self._table["range"]
        if np.any(span < lo) or np.any(span > hi):
            raise ExleafError(f"layout law: span outside {lo:.3f}-{hi:.3f} m of the leaf stack's table")
        return self._table["spline"](span)


@dataclass(frozen=True)
class ContinuousLength:
    """Hangers named by a parameter file: the loaded length follows the hanger contacts.

    File form (key ``continuous_length`` of a parameter file, paths relative to the file)::

        {"hangers": "arc_R50_normal" | "../hangers/x.json" | {inline hanger file},
         "beam": {"camber_radius": m, "seat": "pinned"|"clamped", "clamp_half_length": m}
                 | {"stack": "multileaf", "beam": "stack"|"layered"|"design"}}

    or, for a spring on an eye and a swinging shackle (:mod:`exleaf.geometry.shackle`)::

        {"eye_shackle": "eye_shackle_multileaf" | "../hangers/x.json" | {inline eye-and-shackle file}}

    The EPLS law of such parameters is :class:`exleaf.laws.epls_variable.EPLSVariable` on
    :attr:`geometry`, its stiffness ratio ``s(x)`` from the parameters' layout law.

    Attributes
    ----------
    hangers : Hangers or None
        Profiles and free spans (the layout where ``s = 1``); None on eye and shackle.
    beam : dict or None
        The ``beam`` block; a stack file is named by its path, or by its name when it is one of
        ``data/springs``.
    eye_shackle : EyeShackleGeometry or None
        The eye-and-shackle ends instead of hangers (its unloaded spans are where ``s = 1``).
    """

    hangers: Hangers | None
    beam: dict | None
    eye_shackle: EyeShackleGeometry | None = None

    @cached_property
    def geometry(self) -> HangerGeometry | EyeShackleGeometry:
        """The hanger geometry (:func:`exleaf.geometry.hanger_files.geometry_from_dict`), or the
        :class:`~exleaf.geometry.shackle.EyeShackleGeometry`."""
        if self.eye_shackle is not None:
            return self.eye_shackle
        return geometry_from_dict(self.beam, self.hangers, ".")

    @property
    def layout(self) -> Layout:
        return self.eye_shackle.layout if self.eye_shackle is not None else self.hangers.layout

    def working_layout(self, deflection: float) -> Layout:
        """The fixed layout of the hanger contacts at seat deflection ``deflection`` [m].

        A parameter file of fixed loaded length holds one layout.  On curved hangers the
        contacts roll as the spring deflects, so the spacing that stands for the spring in
        service is the one at its working (static, or a record's mean) deflection, the loaded
        length of spring-design practice, rather than the hanger pins' spacing at zero load
        (:attr:`layout`).  Study 02 reports both.
        """
        a, b = self.geometry.spans(float(number("working deflection [m]", deflection)))
        return Layout(float(a), float(b))

    def at(self, layout: Layout) -> "ContinuousLength":
        """The same hanger profiles and beam with the hangers moved to ``layout``."""
        if layout == self.layout:
            return self
        if self.eye_shackle is not None:
            raise ExleafError(
                f"an eye-and-shackle spring's spans are fixed by its eyes; it cannot move to layout a = {layout.a:g} m, b = {layout.b:g} m"
            )
        moved = Hangers(layout, self.hangers.front, self.hangers.rear, self.hangers.source, self.hangers.name)
        return ContinuousLength(moved, self.beam)

    def to_dict(self) -> dict:
        if self.eye_shackle is not None:
            return {"eye_shackle": self.eye_shackle.to_dict()}
        return {"hangers": self.hangers.to_dict(), "beam": dict(self.beam)}


def continuous_length_from_dict(d, base=".") -> ContinuousLength:
    """Read a parameter file's ``continuous_length`` block (``base``: the file's folder)."""
    check_keys(d, {"hangers", "beam", "eye_shackle"}, "continuous_length")
    if "eye_shackle" in d:
        if "hangers" in d or "beam" in d:
            raise ExleafError("continuous_length: give either 'eye_shackle' or 'hangers' and 'beam'")
        v = d["eye_shackle"]
        if isinstance(v, dict):
            g = eye_shackle_from_dict(v, name="inline")
        elif isinstance(v, str):
            path = Path(base) / v
            g = load_eye_shackle(path if path.is_file() else v)
        else:
            raise ExleafError("eye_shackle must be an eye-and-shackle file (path or name in data/hangers) or an inline object")
        return ContinuousLength(None, None, g)
    if "hangers" not in d or "beam" not in d:
        raise ExleafError("continuous_length needs 'hangers' (a hanger file or inline) and 'beam'")
    beam = dict(d["beam"]) if isinstance(d["beam"], dict) else d["beam"]
    if isinstance(beam, dict) and isinstance(beam.get("stack"), str) and (Path(base) / beam["stack"]).is_file():
        path = (Path(base) / beam["stack"]).resolve()
        # a shipped spring by its name (portable when written again), any other file by its path
        shipped = path.parent == (data_dir() / "springs").resolve()
        beam["stack"] = path.stem if shipped else str(path)
    cl = ContinuousLength(hangers_from_value(d["hangers"], base), beam)
    _ = cl.geometry  # build once now, so that a bad description fails where it is read
    return cl
