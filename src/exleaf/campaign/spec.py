"""The campaign file: TOML in, a validated :class:`Campaign` out, errors naming the line.

A campaign file (Python 3.11's :mod:`tomllib` reads it) has these tables; every key is
checked, an unknown key or an impossible value stops the campaign before any run, with
``FILE:LINE: key.path: message``.  Paths are relative to the campaign file.

``[campaign]``
    ``name`` (required; letters, digits, ``_``, ``-``), ``description``, ``records`` (folder
    of the records, default ``.``), ``pattern`` (record file name, default
    ``"{spring}_{layout}_{signal}.csv"``), ``trace_points`` (samples of each run's force
    history kept for the report's figures, default 200, 0 keeps none), ``scaling`` (worker
    counts at which to measure the throughput after the runs, e.g. ``[1, 2]``; default none)
    and ``scaling_sample`` (runs timed at each count, default 24).
``[identification]``
    Where physics-based models get their parameters when no parameter file is given:
    ``signal`` (default ``"outer"``), ``layout`` (default ``"normal"``), ``refine`` (least-squares
    refinement, default true).  The record is ``pattern`` with that signal and layout.
``[layouts.NAME]``
    Layouts beyond the rig's seven of ``data/layouts.json`` (``min``, ``pos1`` ... ``pos5``,
    ``normal``; the same as ``exleaf rig --layout``): ``a`` and ``b`` [m], or
    ``hangers`` = a hanger geometry file (``data/hangers/*.json``; the spring then runs with a
    continuous loaded length, :class:`exleaf.laws.epls_variable.EPLSVariable`).
``[springs.NAME]``
    Optional per spring: ``params`` (``{model = "file.json"}``: parameters instead of an
    identification), ``identification`` (``{signal, layout}`` overriding the global one), and
    for hanger layouts ``camber_radius`` [m], ``seat`` ("pinned"/"clamped"),
    ``clamp_half_length`` [m].
``[[runs]]``
    A group of runs, the Cartesian product of its lists: ``stage`` (required, a registered
    stage), ``springs``, ``layouts`` (default ``["normal"]``), ``signals``, ``models`` (EPLS
    formulation names, ``"linear"``, or model files; ``{spring}`` in a file name is replaced),
    ``parameters`` (``{name = value or [values]}``: absolute values at the identification
    layout), ``factors`` (``{name = [multipliers]}``), ``name`` (a label), and the stage's
    options (spring-only: ``engine`` "core"/"exudyn", ``solver`` "static"/"dynamic"; a list is a
    sweep).
``[[sensitivity]]``
    Local sensitivities of ``metric`` (default ``nrmse``) to the EPLS ``parameters`` (default
    all of the model's) by central differences with relative ``step`` (default 0.01), around
    one configuration: ``stage``, ``spring``, ``layout``, ``signal``, ``model`` and options.
``[[optimise]]``
    Identification by optimisation over a stage: ``stage``, ``spring``, ``layouts``,
    ``signals`` (all their records together), ``model``, ``metric``, ``parameters`` (fitted),
    ``method`` ("Nelder-Mead" or "Powell"), ``max_evaluations`` (default 200), and options.
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10: the same parser as a package
    import tomli as tomllib

from ..errors import ExleafError
from ..params import Layout
from ..rig_layouts import load_layouts
from .lines import KeyLines, format_path
from .stages import get_stage
from .tasks import METRICS, MODEL_PARAMETERS, MODELS

_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
_REQUIRED = object()
PARAMETER_NAMES = sorted({n for names in MODEL_PARAMETERS.values() for n in names})
OPTIMISERS = ("Nelder-Mead", "Powell")


class CampaignError(ExleafError):
    """A mistake in a campaign file, located: ``FILE:LINE: key: message``."""


@dataclass(frozen=True)
class LayoutChoice:
    """A named layout: spans, and optionally the hanger file that gives them."""

    name: str
    layout: Layout
    hangers: Path | None = None


@dataclass(frozen=True)
class SpringChoice:
    """Per-spring settings (all optional)."""

    name: str
    params: dict = field(default_factory=dict)        # model -> Path
    identify_signal: str | None = None
    identify_layout: str | None = None
    camber_radius: float | None = None
    seat: str = "pinned"
    clamp_half_length: float = 0.0


@dataclass(frozen=True)
class RunGroup:
    """One ``[[runs]]`` table; ``where`` is its key path, for error messages."""

    where: tuple
    label: str
    stage: str
    options: dict            # option -> tuple of values
    springs: tuple
    layouts: tuple
    signals: tuple
    models: tuple
    parameters: dict         # name -> tuple of values
    factors: dict            # name -> tuple of values


@dataclass(frozen=True)
class SensitivitySpec:
    where: tuple
    stage: str
    options: dict            # option -> value
    spring: str
    layout: str
    signal: str
    model: str
    metric: str
    parameters: tuple
    step: float


@dataclass(frozen=True)
class OptimiseSpec:
    where: tuple
    stage: str
    options: dict
    spring: str
    layouts: tuple
    signals: tuple
    model: str
    metric: str
    parameters: tuple
    method: str
    max_evaluations: int


@dataclass(frozen=True)
class Campaign:
    """A validated campaign file (see the module docstring for the format)."""

    path: Path
    text: str
    name: str
    description: str
    records: Path
    pattern: str
    trace_points: int
    scaling: tuple
    scaling_sample: int
    identify_signal: str
    identify_layout: str
    refine: bool
    layouts: dict            # name -> LayoutChoice
    springs: dict            # name -> SpringChoice
    groups: tuple
    sensitivities: tuple
    optimisations: tuple
    lines: KeyLines = field(repr=False, compare=False, default=None)

    @property
    def folder(self) -> Path:
        return self.path.parent

    def error(self, path, message: str) -> CampaignError:
        """A :class:`CampaignError` for ``message`` at the key ``path``."""
        return located_error(self.path, self.lines, path, message)

    def spring(self, name: str) -> SpringChoice:
        return self.springs.get(name, SpringChoice(name))

    def record_path(self, spring: str, layout: str, signal: str) -> Path:
        return self.records / self.pattern.format(spring=spring, layout=layout, signal=signal)


def located_error(file, lines: KeyLines | None, path, message: str) -> CampaignError:
    line = lines.line(path) if lines is not None else None
    where = f"{file}:{line}" if line else str(file)
    key = format_path(path)
    return CampaignError(f"{where}: {key}: {message}" if key else f"{where}: {message}")


class _Table:
    """A TOML table being read: typed access by key, then a check for unknown keys."""

    def __init__(self, data, path: tuple, ctx):
        self.path = path
        self.ctx = ctx
        if not isinstance(data, dict):
            raise ctx.error(path, f"must be a table, got {type(data).__name__}")
        self.data = data
        self.used: set = set()

    def error(self, key, message) -> CampaignError:
        return self.ctx.error(self.path + ((key,) if key is not None else ()), message)

    def has(self, key) -> bool:
        return key in self.data

    def get(self, key, default=_REQUIRED):
        self.used.add(key)
        if key not in self.data:
            if default is _REQUIRED:
                raise self.error(None, f"missing required key {key!r}")
            return default
        return self.data[key]

    def string(self, key, default=_REQUIRED, choices=None, name=False) -> str:
        v = self.get(key, default)
        if v is default and default is not _REQUIRED:
            return v
        if not isinstance(v, str):
            raise self.error(key, f"must be a string, got {v!r}")
        if choices is not None and v not in choices:
            raise self.error(key, f"unknown value {v!r}; choose from {', '.join(choices)}")
        if name and not _NAME.match(v):
            raise self.error(key, f"{v!r} is not a valid name (letters, digits, '_', '-', '.')")
        return v

    def strings(self, key, default=_REQUIRED, choices=None) -> tuple:
        v = self.get(key, default)
        if v is default and default is not _REQUIRED:
            return tuple(v)
        values = [v] if isinstance(v, str) else v
        if not isinstance(values, list) or not values or not all(isinstance(s, str) for s in values):
            raise self.error(key, f"must be a string or a non-empty list of strings, got {v!r}")
        if len(set(values)) != len(values):
            raise self.error(key, f"lists a value twice: {values!r}")
        if choices is not None:
            bad = [s for s in values if s not in choices]
            if bad:
                raise self.error(key, f"unknown value {bad[0]!r}; choose from {', '.join(choices)}")
        return tuple(values)

    def number(self, key, default=_REQUIRED, low=None, high=None, integer=False, open_low=False):
        v = self.get(key, default)
        if v is default and default is not _REQUIRED:
            return v
        ok_type = isinstance(v, int) if integer else isinstance(v, (int, float))
        if isinstance(v, bool) or not ok_type or not math.isfinite(v):
            raise self.error(key, f"must be {'an integer' if integer else 'a finite number'}, got {v!r}")
        if low is not None and (v <= low if open_low else v < low) or high is not None and v > high:
            raise self.error(key, f"must lie in {'(' if open_low else '['}{low}, {high}], got {v!r}")
        return v

    def boolean(self, key, default=_REQUIRED) -> bool:
        v = self.get(key, default)
        if not isinstance(v, bool):
            raise self.error(key, f"must be true or false, got {v!r}")
        return v

    def table(self, key, default=_REQUIRED) -> "_Table":
        v = self.get(key, default)
        return _Table(v, self.path + (key,), self.ctx)

    def finish(self) -> None:
        unknown = [k for k in self.data if k not in self.used]
        if unknown:
            known = ", ".join(sorted(self.used)) or "none"
            raise self.error(unknown[0], f"unknown key {unknown[0]!r} in "
                                         f"{format_path(self.path) or 'the top level'} (known: {known})")


class _Context:
    def __init__(self, path, lines):
        self.path, self.lines = path, lines

    def error(self, key_path, message):
        return located_error(self.path, self.lines, key_path, message)


def check_parameter(name: str, value, factor: bool = False) -> str | None:
    """Why a parameter value is impossible, or None (checked where the campaign names it)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        return f"{name} must be a finite number, got {value!r}"
    if factor:
        return None if value > 0 else f"factor for {name} must be positive, got {value!r}"
    if name in ("k", "k_L", "k_UL") and value <= 0:
        return f"{name} must be a positive stiffness, got {value} N/m"
    if name == "c" and value < 0:
        return f"damping c must be non-negative, got {value} N*s/m"
    if name == "yield_fraction" and not 0 < value <= 1:
        return f"yield_fraction must lie in (0, 1], got {value}"
    return None


def _sweep(table: _Table, key, factor: bool) -> dict:
    """``{name: (values...)}`` from a ``parameters``/``factors`` table, each value checked."""
    if not table.has(key):
        table.get(key, None)
        return {}
    sub = table.table(key)
    out = {}
    for name in list(sub.data):
        raw = sub.get(name)
        values = raw if isinstance(raw, list) else [raw]
        if not values:
            raise sub.error(name, "is an empty list")
        if name not in PARAMETER_NAMES:
            raise sub.error(name, f"unknown parameter {name!r}; known: {', '.join(PARAMETER_NAMES)}")
        for v in values:
            problem = check_parameter(name, v, factor)
            if problem:
                raise sub.error(name, problem)
        out[name] = tuple(float(v) for v in values)
    sub.finish()
    absolute = not factor
    if absolute:
        _check_order(sub, out)
    return out


def _check_order(sub: _Table, values: dict) -> None:
    """Absolute stiffnesses given together must satisfy k > k_L >= k_UL in every combination."""
    pairs = [("k", "k_L", lambda a, b: a > b, "k > k_L"), ("k_L", "k_UL", lambda a, b: a >= b, "k_L >= k_UL"),
             ("k", "k_UL", lambda a, b: a > b, "k > k_UL")]
    for hi, lo, ok, text in pairs:
        if hi in values and lo in values:
            for a in values[hi]:
                for b in values[lo]:
                    if not ok(a, b):
                        raise sub.error(lo, f"impossible combination: need {text}, got {hi}={a:g}, {lo}={b:g}")


def _stage_options(table: _Table, stage_name: str, sweep: bool) -> tuple[str, dict]:
    try:
        stage = get_stage(stage_name)
    except ExleafError as e:
        raise table.error("stage", str(e)) from None
    options = {}
    for opt, (allowed, default) in stage.options.items():
        if sweep and allowed:
            options[opt] = table.strings(opt, (default,), choices=allowed)
        elif sweep:
            v = table.get(opt, default)
            options[opt] = tuple(v) if isinstance(v, list) else (v,)
        else:
            options[opt] = table.string(opt, default, choices=allowed) if allowed else table.get(opt, default)
    return stage.name, options


def _model(table: _Table, key, value: str, ctx_folder: Path, springs) -> str:
    """A model name or a model file (checked to exist for every spring)."""
    if value in MODELS:
        return value
    if not (value.endswith(".json") or value.endswith(".npz")):
        raise table.error(key, f"unknown model {value!r}: give one of {', '.join(MODELS)} or a model file "
                               "(.json, .npz)")
    for spring in springs:
        path = ctx_folder / value.format(spring=spring)
        if not path.is_file():
            raise table.error(key, f"model file not found: {path}")
    return value


def load_campaign(path) -> Campaign:
    """Read and validate a campaign file.

    Parameters
    ----------
    path : str or Path
        The TOML file.

    Returns
    -------
    Campaign

    Raises
    ------
    CampaignError
        Broken TOML, an unknown key, a missing or wrong value, an unknown stage, an impossible
        parameter: one line naming the file, the line and the key.  (Records and parameter
        files are checked by :func:`exleaf.campaign.expand.expand`, also before any run.)
    """
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise CampaignError(f"campaign file not found: {path}") from None
    except (OSError, UnicodeDecodeError) as e:
        raise CampaignError(f"cannot read campaign file {path}: {e}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise CampaignError(f"{path}: invalid TOML: {e}") from None
    lines = KeyLines(text)
    ctx = _Context(path, lines)
    folder = path.parent
    top = _Table(data, (), ctx)

    head = top.table("campaign")
    name = head.string("name", name=True)
    description = head.string("description", "")
    records = Path(os.path.normpath(folder / head.string("records", ".")))
    if not records.is_dir():
        raise head.error("records", f"records folder not found: {records}")
    pattern = head.string("pattern", "{spring}_{layout}_{signal}.csv")
    try:
        pattern.format(spring="s", layout="l", signal="g")
    except (KeyError, IndexError, ValueError) as e:
        raise head.error("pattern", f"bad pattern {pattern!r}: use {{spring}}, {{layout}}, {{signal}} ({e})") from None
    trace_points = head.number("trace_points", 200, low=0, high=100000, integer=True)
    scaling = head.get("scaling", [])
    if not isinstance(scaling, list) or not all(isinstance(w, int) and not isinstance(w, bool) and w >= 1
                                                for w in scaling):
        raise head.error("scaling", f"must be a list of worker counts >= 1, got {scaling!r}")
    scaling_sample = head.number("scaling_sample", 24, low=1, high=100000, integer=True)
    head.finish()

    ident = top.table("identification", {})
    identify_signal = ident.string("signal", "outer")
    identify_layout = ident.string("layout", "normal")
    refine = ident.boolean("refine", True)
    ident.finish()

    layouts = {n: LayoutChoice(n, lay) for n, lay in load_layouts().items()}
    lay_table = top.table("layouts", {})
    for lname in list(lay_table.data):
        if lname in layouts:
            raise lay_table.error(lname, f"{lname!r} is a layout of data/layouts.json already; choose another name")
        if not _NAME.match(lname):
            raise lay_table.error(lname, f"{lname!r} is not a valid name")
        lt = lay_table.table(lname)
        if lt.has("hangers"):
            hpath = folder / lt.string("hangers")
            from ..hanger import load_hangers
            try:
                hangers = load_hangers(hpath)
            except ExleafError as e:
                raise lt.error("hangers", str(e)) from None
            layouts[lname] = LayoutChoice(lname, hangers.layout, hpath)
        else:
            a = lt.number("a", low=0, high=100, open_low=True)
            b = lt.number("b", low=0, high=100, open_low=True)
            layouts[lname] = LayoutChoice(lname, Layout(a, b))
        lt.finish()
    lay_table.finish()

    springs = {}
    spring_table = top.table("springs", {})
    for sname in list(spring_table.data):
        st = spring_table.table(sname)
        params = {}
        if st.has("params"):
            pt = st.table("params")
            for model in list(pt.data):
                if model not in MODEL_PARAMETERS:
                    raise pt.error(model, f"unknown model {model!r}; known: {', '.join(MODEL_PARAMETERS)}")
                ppath = folder / pt.string(model)
                _check_params_file(pt, model, ppath)
                params[model] = ppath
            pt.finish()
        sig = lay = None
        if st.has("identification"):
            it = st.table("identification")
            sig = it.string("signal", None)
            lay = it.string("layout", None)
            it.finish()
        springs[sname] = SpringChoice(
            sname, params, sig, lay,
            camber_radius=st.number("camber_radius", None, low=0, high=1e6, open_low=True),
            seat=st.string("seat", "pinned", choices=("pinned", "clamped")),
            clamp_half_length=st.number("clamp_half_length", 0.0, low=0, high=10))
        st.finish()
    spring_table.finish()

    def layout_name(table, key, value):
        if value not in layouts:
            raise table.error(key, f"unknown layout {value!r}; known: {', '.join(layouts)}")
        return value

    for s in springs.values():
        if s.identify_layout is not None and s.identify_layout not in layouts:
            raise ctx.error(("springs", s.name, "identification", "layout"),
                            f"unknown layout {s.identify_layout!r}; known: {', '.join(layouts)}")
    if identify_layout not in layouts:
        raise ident.error("layout", f"unknown layout {identify_layout!r}; known: {', '.join(layouts)}")

    groups = []
    run_list = top.get("runs", [])
    if not isinstance(run_list, list):
        raise top.error("runs", "must be an array of tables: [[runs]]")
    for i, raw in enumerate(run_list):
        g = _Table(raw, ("runs", i), ctx)
        stage, options = _stage_options(g, g.string("stage"), sweep=True)
        g_springs = g.strings("springs")
        g_layouts = tuple(layout_name(g, "layouts", v) for v in g.strings("layouts", ("normal",)))
        g_signals = g.strings("signals")
        g_models = tuple(_model(g, "models", m, folder, g_springs) for m in g.strings("models"))
        parameters = _sweep(g, "parameters", factor=False)
        factors = _sweep(g, "factors", factor=True)
        _check_applicable(g, g_models, parameters, factors)
        label = g.string("name", f"runs[{i}]")
        g.finish()
        groups.append(RunGroup(("runs", i), label, stage, options, g_springs, g_layouts, g_signals,
                               g_models, parameters, factors))

    sensitivities = []
    for i, raw in enumerate(_array(top, "sensitivity")):
        s = _Table(raw, ("sensitivity", i), ctx)
        stage, options = _stage_options(s, s.string("stage"), sweep=False)
        spring = s.string("spring")
        model = s.string("model", choices=tuple(MODEL_PARAMETERS))
        metric = s.string("metric", "nrmse", choices=METRICS)
        names = s.strings("parameters", MODEL_PARAMETERS[model], choices=MODEL_PARAMETERS[model])
        sensitivities.append(SensitivitySpec(
            ("sensitivity", i), stage, options, spring, layout_name(s, "layout", s.string("layout", "normal")),
            s.string("signal"), model, metric, names, float(s.number("step", 0.01, low=0, high=0.5, open_low=True))))
        s.finish()

    optimisations = []
    for i, raw in enumerate(_array(top, "optimise")):
        o = _Table(raw, ("optimise", i), ctx)
        stage, options = _stage_options(o, o.string("stage"), sweep=False)
        model = o.string("model", choices=tuple(MODEL_PARAMETERS))
        optimisations.append(OptimiseSpec(
            ("optimise", i), stage, options, o.string("spring"),
            tuple(layout_name(o, "layouts", v) for v in o.strings("layouts", ("normal",))),
            o.strings("signals"), model, o.string("metric", "nrmse", choices=METRICS),
            o.strings("parameters", MODEL_PARAMETERS[model], choices=MODEL_PARAMETERS[model]),
            o.string("method", "Nelder-Mead", choices=OPTIMISERS),
            int(o.number("max_evaluations", 200, low=1, high=100000, integer=True))))
        o.finish()
    top.get("sensitivity", None)
    top.get("optimise", None)
    top.finish()
    if not groups and not sensitivities and not optimisations:
        raise CampaignError(f"{path}: the campaign has no [[runs]], [[sensitivity]] or [[optimise]] table")

    return Campaign(path=path, text=text, name=name, description=description, records=records,
                    pattern=pattern, trace_points=int(trace_points), scaling=tuple(scaling),
                    scaling_sample=int(scaling_sample), identify_signal=identify_signal,
                    identify_layout=identify_layout, refine=refine, layouts=layouts, springs=springs,
                    groups=tuple(groups), sensitivities=tuple(sensitivities),
                    optimisations=tuple(optimisations), lines=lines)


def _array(top: _Table, key) -> list:
    v = top.data.get(key, [])
    if not isinstance(v, list):
        raise top.error(key, f"must be an array of tables: [[{key}]]")
    return v


def _check_applicable(g: _Table, models, parameters, factors) -> None:
    """Every parameter of a group must belong to every physics model of the group."""
    for key, values in (("parameters", parameters), ("factors", factors)):
        for name in values:
            for m in models:
                if m not in MODEL_PARAMETERS:
                    raise g.ctx.error(g.path + (key, name), f"{name} needs a physics-based model; "
                                                            f"{m!r} is a model file")
                if name not in MODEL_PARAMETERS[m]:
                    raise g.ctx.error(g.path + (key, name), f"{name} does not apply to model {m!r} "
                                                            f"(has {', '.join(MODEL_PARAMETERS[m])})")


def _check_params_file(table: _Table, model: str, path: Path) -> None:
    from ..params import load_params

    try:
        params = load_params(path)
    except ExleafError as e:
        raise table.error(model, str(e)) from None
    if params.model != model:
        raise table.error(model, f"{path} holds a {params.model!r} model, not {model!r}")

