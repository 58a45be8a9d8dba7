"""Parameter objects: validated on construction, JSON in and out.

A parameter set that reaches a force law is always valid: every check happens here, where
the numbers enter, and a failed check raises :class:`~exleaf.errors.ExleafError` with a
one-line message naming the parameter.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

from .envelope import Envelope
from .errors import ExleafError
from .geometry.layout import Layout
from .geometry.layout_law import ContinuousLength, LayoutLaw, continuous_length_from_dict, layout_law_from_dict
from .geometry.loaded_length import scale_stiffness
from .validate import number, read_json

EPLS_MODELS = ("elastic-linear", "elastic-nonlinear")
TRANSITIONS = ("linear", "exponential")
MODELS = EPLS_MODELS + ("linear",)


#: The seed's Table 3.4 layouts [m] (front a, rear b); the normal layout is the reference.
#: The table prints L = 908 mm for Pos3, but its a + b = 490 + 458 = 948 mm; exleaf keeps the
#: printed spacings (Eq. 3.8 needs a and b) and so uses L = 948 mm.
TABLE_3_4 = {
    "normal": Layout(0.510, 0.478),
    "min": Layout(0.430, 0.398),
    "pos3": Layout(0.490, 0.458),
    "pos5": Layout(0.530, 0.518),
}


@dataclass(frozen=True)
class EPLSParams:
    """Mechanical properties of the elasto-plastic leaf spring model (seed §2.2).

    Attributes
    ----------
    model : {"elastic-linear", "elastic-nonlinear"}
        Formulation (Table 3.1 or Table 3.3).
    k : float
        Solid-beam stiffness [N/m].
    k_L : float
        Layered-beam stiffness while loading [N/m].  With an ``envelope`` it may be left out
        and is the loading curve's secant at the deepest knot of either table (if given, it
        must equal that).
    k_UL : float
        Layered-beam stiffness while unloading [N/m]; ``k > k_L >= k_UL > 0``.  With an
        ``envelope``: the unloading curve's secant, as ``k_L``.
    yield_fraction : float or None
        Unloading yield fraction f_y of Eq. 3.4, ``0 < f_y <= 1`` (``1``: no elastic branch,
        the transition leaves the turning point at the solid-beam slope); required by the
        elastic-nonlinear formulation, ignored (and stored as ``None``) by the elastic-linear.
    layout : Layout
        Hanger layout at which the properties hold.
    source : str
        Where the numbers come from.
    envelope : Envelope or None
        Curved loading and unloading envelopes (:mod:`exleaf.envelope`); ``None``: the seed's
        lines ``k_L·x`` and ``k_UL·x``.  ``k`` must be steeper than every segment.
    transition : {"linear", "exponential"}
        Elastic-nonlinear transition after yield (:mod:`exleaf.laws.epls`): the seed-like
        linear stiffness ramp, or an exponential approach to the envelope.
    transition_length : float or None
        Decay length [m] of the exponential transition; required by it, refused otherwise.
    lift_off : bool
        The spring rests on hangers and carries no tension: ``F = 0`` for ``x > 0`` (the
        history still evolves there).
    layout_law : LayoutLaw
        How k, k_L and k_UL follow the layout (:mod:`exleaf.geometry.layout_law`; default Eq. 3.8).
    continuous_length : ContinuousLength or None
        Hangers whose contacts move as the spring deflects: the law's loaded length follows
        them (:class:`exleaf.laws.epls_variable.EPLSVariable`); ``None``: a fixed loaded length.
    """

    model: str
    k: float
    k_L: float | None = None
    k_UL: float | None = None
    yield_fraction: float | None = None
    layout: Layout = field(default_factory=lambda: TABLE_3_4["normal"])
    source: str = ""
    envelope: Envelope | None = None
    transition: str = "linear"
    transition_length: float | None = None
    lift_off: bool = False
    layout_law: LayoutLaw = field(default_factory=LayoutLaw)
    continuous_length: ContinuousLength | None = None

    def __post_init__(self):
        if self.model not in EPLS_MODELS:
            raise ExleafError(f"unknown model {self.model!r}; known: {', '.join(EPLS_MODELS)}")
        if self.envelope is not None:
            self._take_envelope()
        for name in ("k", "k_L", "k_UL"):
            if getattr(self, name) is None:
                raise ExleafError(f"{name} missing (or give an envelope)")
            v = number(name, getattr(self, name))
            if v <= 0:
                raise ExleafError(f"{name} must be a positive stiffness, got {v} N/m")
            object.__setattr__(self, name, v)
        if not self.k > self.k_L:
            raise ExleafError(f"need k > k_L (solid stiffer than layered), got k={self.k:g}, k_L={self.k_L:g}")
        if self.k_UL > self.k_L:
            raise ExleafError(f"need k_L >= k_UL, got k_L={self.k_L:g}, k_UL={self.k_UL:g}")
        if self.envelope is not None and not self.k > self.envelope.max_slope():
            raise ExleafError(f"need k steeper than every envelope segment, got k={self.k:g} N/m, steepest segment {self.envelope.max_slope():g} N/m")
        if self.model == "elastic-nonlinear":
            if self.yield_fraction is None:
                raise ExleafError("elastic-nonlinear needs yield_fraction")
            fy = number("yield_fraction", self.yield_fraction)
            if not 0.0 < fy <= 1.0:
                raise ExleafError(f"yield_fraction must lie in (0, 1], got {fy}")
            object.__setattr__(self, "yield_fraction", fy)
        else:
            object.__setattr__(self, "yield_fraction", None)
        self._check_transition()
        if not isinstance(self.lift_off, bool):
            raise ExleafError(f"lift_off must be true or false, got {self.lift_off!r}")
        if not isinstance(self.layout, Layout):
            raise ExleafError("layout must be a Layout")
        if not isinstance(self.layout_law, LayoutLaw):
            raise ExleafError("layout_law must be a LayoutLaw")
        self.layout_law.check(self.layout)
        if self.continuous_length is not None and not isinstance(self.continuous_length, ContinuousLength):
            raise ExleafError("continuous_length must be a ContinuousLength")

    def _take_envelope(self):
        """Fill (or check) k_L and k_UL from the envelope's secants."""
        if not isinstance(self.envelope, Envelope):
            raise ExleafError("envelope must be an Envelope")
        depth = self.envelope.depth()
        for name, curve in (("k_L", self.envelope.loading), ("k_UL", self.envelope.unloading)):
            secant = curve.secant(depth)
            given = getattr(self, name)
            if given is not None and abs(number(name, given) - secant) > 1e-9 * secant:
                raise ExleafError(f"{name} = {given:g} N/m contradicts the envelope (secant {secant:g} N/m); leave it out")
            object.__setattr__(self, name, secant)

    def _check_transition(self):
        if self.transition not in TRANSITIONS:
            raise ExleafError(f"unknown transition {self.transition!r}; known: {', '.join(TRANSITIONS)}")
        if self.transition == "exponential":
            if self.model != "elastic-nonlinear":
                raise ExleafError("an exponential transition needs the elastic-nonlinear model")
            if self.transition_length is None:
                raise ExleafError("an exponential transition needs transition_length [m]")
            object.__setattr__(self, "transition_length", number("transition_length", self.transition_length, positive=True))
        elif self.transition_length is not None:
            raise ExleafError('transition_length needs transition "exponential"')

    def with_layout(self, layout: Layout) -> "EPLSParams":
        """The same spring at another hanger layout, stiffnesses carried by its layout law."""
        return self.with_stiffness_ratio(self.layout_law.scale(self.layout, layout), layout, self.layout_law.label)

    def with_stiffness_ratio(self, ratio: float, layout: Layout, how: str) -> "EPLSParams":
        """The same spring at ``layout`` with k, k_L and k_UL all multiplied by ``ratio`` (> 0),
        worked out by ``how`` (named in ``source``; e.g.
        :func:`exleaf.geometry.loaded_length.scale_stiffness_clamped_stack`).  An envelope's forces are
        multiplied by ``ratio`` too (Eq. 3.8 carries stiffness at equal deflection)."""
        ratio = number("stiffness ratio", ratio)
        if not ratio > 0:
            raise ExleafError(f"stiffness ratio must be positive, got {ratio}")
        if not isinstance(layout, Layout):
            raise ExleafError("layout must be a Layout")
        moved = None if self.continuous_length is None else self.continuous_length.at(layout)
        envelope = None if self.envelope is None else self.envelope.scaled(ratio)
        return replace(
            self,
            k=self.k * ratio,
            k_L=self.k_L * ratio,
            k_UL=self.k_UL * ratio,
            layout=layout,
            envelope=envelope,
            continuous_length=moved,
            source=f"{self.source} ({how} from a={self.layout.a}, b={self.layout.b})".strip(),
        )

    def to_dict(self) -> dict:
        """JSON-ready dict; keys at their defaults (and k_L, k_UL given by an envelope) left out."""
        d = asdict(replace(self, layout_law=LayoutLaw(), continuous_length=None))
        del d["layout_law"], d["continuous_length"]
        if self.envelope is not None:
            d["envelope"] = self.envelope.to_dict()
            del d["k_L"], d["k_UL"]
        for key, default in (
            ("yield_fraction", None),
            ("envelope", None),
            ("transition", "linear"),
            ("transition_length", None),
            ("lift_off", False),
        ):
            if d[key] == default:
                del d[key]
        if self.layout_law.kind != "eq3.8":
            d["layout_law"] = self.layout_law.to_dict()
        if self.continuous_length is not None:
            d["continuous_length"] = self.continuous_length.to_dict()
        return d


@dataclass(frozen=True)
class LinearParams:
    """A linear spring-damper baseline: F = k·x + c·v.

    Attributes
    ----------
    k : float
        Stiffness [N/m], positive.
    c : float
        Viscous damping [N·s/m], non-negative.
    layout : Layout
        Hanger layout at which the stiffness holds.
    source : str
        Where the numbers come from.
    """

    k: float
    c: float = 0.0
    layout: Layout = field(default_factory=lambda: TABLE_3_4["normal"])
    source: str = ""
    model: str = "linear"

    def __post_init__(self):
        k = number("k", self.k)
        c = number("c", self.c)
        if k <= 0:
            raise ExleafError(f"k must be a positive stiffness, got {k} N/m")
        if c < 0:
            raise ExleafError(f"damping c must be non-negative, got {c} N*s/m")
        object.__setattr__(self, "k", k)
        object.__setattr__(self, "c", c)
        if self.model != "linear":
            raise ExleafError(f"LinearParams model must be 'linear', got {self.model!r}")

    def with_layout(self, layout: Layout) -> "LinearParams":
        """The same spring at another hanger layout (Eq. 3.8 on k)."""
        return replace(self, k=scale_stiffness(self.k, self.layout, layout), layout=layout)

    def to_dict(self) -> dict:
        return asdict(self)


def params_from_dict(d: dict, base="."):
    """Build parameters from a JSON-like dict; unknown keys are refused.

    Parameters
    ----------
    d : dict
        Keys as written by :func:`params_to_json`.
    base : str or Path
        Folder that relative paths in ``continuous_length`` start from (the file's folder).

    Returns
    -------
    EPLSParams or LinearParams
    """
    if not isinstance(d, dict):
        raise ExleafError("parameter file must hold a JSON object")
    d = dict(d)
    model = d.get("model")
    if model is None:
        raise ExleafError("parameter file has no 'model' key")
    layout = d.pop("layout", None)
    if layout is not None:
        if not isinstance(layout, dict) or set(layout) - {"a", "b"} or len(layout) != 2:
            raise ExleafError('layout must be an object {"a": m, "b": m}')
        d["layout"] = Layout(layout["a"], layout["b"])
    if d.get("envelope") is not None and model != "linear":
        d["envelope"] = Envelope.from_dict(d["envelope"])
    d.pop("fit", None)  # identification report, informative only
    cls = LinearParams if model == "linear" else EPLSParams
    if cls is EPLSParams:
        d["layout_law"] = layout_law_from_dict(d.pop("layout_law", None))
        if d.get("continuous_length") is not None:
            d["continuous_length"] = continuous_length_from_dict(d["continuous_length"], base)
    allowed = set(cls.__dataclass_fields__)
    unknown = sorted(set(d) - allowed)
    if unknown:
        raise ExleafError(f"unknown parameter key(s) for model {model!r}: {', '.join(unknown)}")
    needed = ("k",) if cls is LinearParams or d.get("envelope") is not None else ("k", "k_L", "k_UL")
    missing = [n for n in needed if n not in d]
    if missing:
        raise ExleafError(f"parameter file misses {', '.join(missing)}")
    return cls(**d)


def load_params(path) -> EPLSParams | LinearParams:
    """Read a parameter JSON file; a clear :class:`ExleafError` on any problem."""
    d = read_json(path, "parameter file")
    return params_from_dict(d, Path(path).parent)


def params_to_json(params, extra: dict | None = None) -> str:
    """JSON text of a parameter set, with optional extra keys (e.g. a fit report)."""
    d = params.to_dict()
    if extra:
        d.update(extra)
    return json.dumps(d, indent=2) + "\n"
